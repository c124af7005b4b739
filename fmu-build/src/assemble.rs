//! Puts one FMU together from what was built: its files ([`entries`]: model description,
//! binaries, documentation with figures, platforms and licenses, icon), staged unpacked under
//! `target/fmu/stage/[fmi3/]<id>/` and archived from there to `target/fmu/[fmi3/]<id>.fmu`.

use crate::compile::Built;
use crate::fmus::{Fmi, FmuSpec};
use crate::package::{self, Entry};
use crate::platforms::{self, Linux64Builder, Platform};
use crate::{docs, figures, licenses};
use std::path::{Path, PathBuf};

/// The S2 figures of the documentation: (file name, caption, PNG bytes).
pub type Figures = [(String, String, Vec<u8>)];

/// `target/fmu/` (below `$CARGO_TARGET_DIR` when it is set), with FMI 3.0 in `fmi3/`.
pub fn out_dir(root: &Path, fmi: Fmi) -> PathBuf {
    platforms::target_dir(root).join("fmu").join(fmi.subdir())
}

/// Where the archive of FMU `id`, version `fmi`, is written.
pub fn fmu_path(root: &Path, fmi: Fmi, id: &str) -> PathBuf {
    out_dir(root, fmi).join(format!("{id}.fmu"))
}

/// The unpacked contents of the archive of `id`, so a test can check every shipped file on
/// disk: `target/fmu/stage/<id>` (FMI 2.0) and `target/fmu/stage/fmi3/<id>`.
pub fn stage_dir(root: &Path, fmi: Fmi, id: &str) -> PathBuf {
    platforms::target_dir(root)
        .join("fmu/stage")
        .join(fmi.subdir())
        .join(id)
}

/// Every file under [`stage_dir`] as archive entries (binaries executable), in path order.
pub fn staged_entries(root: &Path, fmi: Fmi, id: &str) -> Result<Vec<Entry>, String> {
    fn walk(dir: &Path, base: &Path, out: &mut Vec<Entry>) -> Result<(), String> {
        let rd = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        for e in rd {
            let e = e.map_err(|e| format!("{}: {e}", dir.display()))?;
            let p = e.path();
            if p.is_dir() {
                walk(&p, base, out)?;
            } else {
                let rel = p
                    .strip_prefix(base)
                    .expect("below base")
                    .components()
                    .map(|c| c.as_os_str().to_string_lossy().into_owned())
                    .collect::<Vec<_>>()
                    .join("/");
                out.push(Entry {
                    executable: rel.starts_with("binaries/"),
                    data: std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?,
                    path: rel,
                });
            }
        }
        Ok(())
    }
    let base = stage_dir(root, fmi, id);
    let mut out = Vec::new();
    walk(&base, &base, &mut out)?;
    out.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(out)
}

/// The glibc a linux64 binary needs when it is above the floor (a `--native` build), as
/// "2.39"; `None` for a binary that loads on glibc 2.17.
pub fn glibc_above_floor(binary: &[u8]) -> Option<String> {
    platforms::newest_glibc(binary)
        .ok()
        .flatten()
        .filter(|&v| v > platforms::GLIBC_FLOOR)
        .map(|(a, b)| format!("{a}.{b}"))
}

/// The model description as packaged: the generated one, and for a linux64 binary above the
/// glibc floor (`--native`) its `description` ends with a note naming the glibc it needs, so
/// `fmpy info` and every importer's dialog show it.
pub fn packaged_description(spec: &FmuSpec, linux64_binary: &[u8]) -> String {
    let xml = (spec.model_description)();
    match glibc_above_floor(linux64_binary) {
        Some(glibc) => with_description_note(
            &xml,
            &format!(
                " [native build: the linux64 binary needs glibc {glibc} or newer, not {}.{}]",
                platforms::GLIBC_FLOOR.0,
                platforms::GLIBC_FLOOR.1
            ),
        ),
        None => xml,
    }
}

/// `xml` with `note` appended to the root element's `description` attribute (the first one in
/// the document: the root element is written first and carries one).
pub fn with_description_note(xml: &str, note: &str) -> String {
    let key = " description=\"";
    let start = xml.find(key).expect("the root element has a description") + key.len();
    let end = start + xml[start..].find('"').expect("closing quote");
    let escaped = note
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;");
    format!("{}{escaped}{}", &xml[..end], &xml[end..])
}

/// One line of the documentation's platform list (the platform named by its folder in an FMU of
/// version `fmi`).
pub fn platform_note(binary: &[u8], b: &Built, fmi: Fmi) -> String {
    let folder = b.platform.folder(fmi);
    match (b.platform, b.builder) {
        (Platform::Linux64, Linux64Builder::Zigbuild) => format!(
            "<code>{folder}</code>: x86_64 Linux with glibc {a}.{b} or newer (linked with cargo-zigbuild against glibc {a}.{b}; needs libc, libm, libdl, libpthread and the dynamic loader only).",
            a = platforms::GLIBC_FLOOR.0,
            b = platforms::GLIBC_FLOOR.1
        ),
        (Platform::Linux64, Linux64Builder::Cargo) => {
            let glibc = platforms::newest_glibc(binary)
                .ok()
                .flatten()
                .map(|(a, b)| format!("{a}.{b}"))
                .unwrap_or_else(|| "?".into());
            format!(
                "<code>{folder}</code>: x86_64 Linux with <b>glibc {glibc} or newer</b> (a native build, <code>cargo fmu build --native</code>, linked against the build machine's glibc; the portable build needs only glibc {}.{}).",
                platforms::GLIBC_FLOOR.0,
                platforms::GLIBC_FLOOR.1
            )
        }
        (Platform::Aarch64Linux, _) => format!(
            "<code>{folder}</code>: aarch64 (arm64) Linux with glibc {a}.{b} or newer (cross-linked with cargo-zigbuild against glibc {a}.{b}; needs libc, libm, libdl, libpthread and the dynamic loader only).",
            a = platforms::GLIBC_FLOOR.0,
            b = platforms::GLIBC_FLOOR.1
        ),
        (Platform::Darwin64 | Platform::Aarch64Darwin, _) => {
            let arch = if b.platform == Platform::Darwin64 {
                "x86_64"
            } else {
                "aarch64 (Apple silicon)"
            };
            let dylibs = platforms::macho_dylibs(binary)
                .map(|d| d.join(", "))
                .unwrap_or_default();
            format!(
                "<code>{folder}</code>: {arch} macOS (cross-linked with cargo-zigbuild; loads only {dylibs}). Built and checked here (exports, imports), not run: no macOS in the tests."
            )
        }
        (Platform::Win64, _) => {
            let dlls = platforms::pe_imports(binary)
                .map(|i| i.into_iter().map(|(l, _)| l).collect::<Vec<_>>().join(", "))
                .unwrap_or_default();
            format!(
                "<code>{folder}</code>: x86_64 Windows 10 or newer (cross-compiled with MinGW-w64; imports only the system DLLs {dlls})."
            )
        }
    }
}

/// The generated sections of `documentation/index.html` after the model's own text: the S2
/// figures, the platforms of the binaries shipped, the licenses.
pub fn documentation_sections(figures: &Figures, platform_notes: &[String]) -> String {
    let mut s = String::from("<h2>Scenario S2</h2>\n");
    for (file, caption, _) in figures {
        s.push_str(&format!(
            "<figure>\n<img src=\"{file}\" alt=\"S2 figure {file}\" style=\"max-width: 100%\">\n<figcaption>{caption}</figcaption>\n</figure>\n"
        ));
    }
    s.push_str("<h2>Platforms</h2>\n<ul>\n");
    for n in platform_notes {
        s.push_str(&format!("<li>{n}</li>\n"));
    }
    s.push_str("</ul>\n<h2>Licenses</h2>\n<p>MIT OR Apache-2.0. The licenses of the crates and runtime parts linked into the binaries are listed in <a href=\"licenses/README.txt\">licenses/README.txt</a>, with their texts in <code>licenses/</code>.</p>\n");
    s
}

/// Every file of the FMU `spec` from the binaries in `built`. Each binary passes
/// [`platforms::check_binary`] first.
pub fn entries(
    root: &Path,
    spec: &FmuSpec,
    built: &[Built],
    figures: &Figures,
) -> Result<Vec<Entry>, String> {
    let mut entries = Vec::new();
    let mut notes = Vec::new();
    let mut triples = Vec::new();
    let mut description = None;
    for b in built {
        let path = b.binary(root, spec.fmi, spec.id);
        let binary = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        platforms::check_binary(
            &binary,
            spec.fmi,
            spec.model_exchange,
            b.platform,
            b.builder,
        )
        .map_err(|e| format!("{}: {e}", path.display()))?;
        if b.platform == Platform::Linux64 {
            description = Some(packaged_description(spec, &binary));
        }
        notes.push(platform_note(&binary, b, spec.fmi));
        triples.push(b.platform.triple());
        entries.push(Entry {
            path: b.platform.archive_path(spec.fmi, spec.id),
            data: binary,
            executable: true,
        });
    }
    entries.push(Entry {
        path: "modelDescription.xml".into(),
        data: description
            .ok_or("no linux64 binary: it is always built")?
            .into_bytes(),
        executable: false,
    });
    for (file, _, png) in figures {
        entries.push(Entry {
            path: format!("documentation/{file}"),
            data: png.clone(),
            executable: false,
        });
    }
    let html = docs::insert_before_body_end(
        &(spec.index_html)(),
        &documentation_sections(figures, &notes),
    );
    entries.push(Entry {
        path: "documentation/index.html".into(),
        data: html.into_bytes(),
        executable: false,
    });
    entries.extend(licenses::license_entries(root, spec.package, &triples)?);
    entries.push(Entry {
        path: "model.png".into(),
        data: figures::icon_png(spec.id)?,
        executable: false,
    });
    Ok(entries)
}

/// Write `entries` to [`stage_dir`] (replacing what was there), archive what was staged to
/// [`fmu_path`] and return the archive's bytes.
pub fn stage_and_archive(
    root: &Path,
    spec: &FmuSpec,
    entries: &[Entry],
) -> Result<Vec<u8>, String> {
    let stage = stage_dir(root, spec.fmi, spec.id);
    if stage.exists() {
        std::fs::remove_dir_all(&stage).map_err(|e| format!("{}: {e}", stage.display()))?;
    }
    for e in entries {
        let p = stage.join(&e.path);
        std::fs::create_dir_all(p.parent().expect("inside stage"))
            .map_err(|err| format!("{}: {err}", p.display()))?;
        std::fs::write(&p, &e.data).map_err(|err| format!("{}: {err}", p.display()))?;
    }
    let bytes = package::archive(staged_entries(root, spec.fmi, spec.id)?)?;
    let path = fmu_path(root, spec.fmi, spec.id);
    std::fs::create_dir_all(path.parent().expect("in target/fmu"))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    std::fs::write(&path, &bytes).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(bytes)
}
