//! Writes the `.fmu` archive: a zip with fixed timestamps, fixed permissions and sorted
//! entries, so that the same inputs always give the same bytes.

use std::io::{Cursor, Write};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

/// One file of the archive: path inside the FMU and its bytes.
pub struct Entry {
    pub path: String,
    pub data: Vec<u8>,
    pub executable: bool,
}

/// The archive bytes for `entries` (in path order, whatever order they come in).
pub fn archive(mut entries: Vec<Entry>) -> Result<Vec<u8>, String> {
    entries.sort_by(|a, b| a.path.cmp(&b.path));
    let mut zip = ZipWriter::new(Cursor::new(Vec::new()));
    for e in &entries {
        let options = SimpleFileOptions::default()
            .compression_method(CompressionMethod::Deflated)
            .compression_level(Some(9))
            .last_modified_time(DateTime::default())
            .unix_permissions(if e.executable { 0o755 } else { 0o644 });
        zip.start_file(e.path.as_str(), options)
            .map_err(|err| format!("{}: {err}", e.path))?;
        zip.write_all(&e.data)
            .map_err(|err| format!("{}: {err}", e.path))?;
    }
    let cursor = zip
        .finish()
        .map_err(|e| format!("finishing the archive: {e}"))?;
    Ok(cursor.into_inner())
}
