//! `cargo fmu probe-fmu`: the Probe test fixture (`src/models/probe.rs`, a model that only
//! copies its input) packaged as `target/fmu/test/Probe.fmu`, with the model description
//! generated from its variable table like the shipped FMUs'. It is the trivial FMU against which
//! `python -m hoverload bench` measures fmpy's own call floor (BENCHMARKS.md). Not shipped: the
//! Probe is not in [`crate::fmus::all`], and the archive has no documentation.

use crate::compile::cargo_release;
use crate::description;
use crate::fmus::{Fmi, probe_package};
use crate::package::{self, Entry};
use crate::platforms::{Linux64Builder, Platform, built_binary};
use crate::symbols;
use hoverload::models::probe::Probe;
use std::path::{Path, PathBuf};

/// Where the archive is written.
pub fn path(root: &Path) -> PathBuf {
    crate::platforms::target_dir(root).join("fmu/test/Probe.fmu")
}

/// Build `target/release/libProbe.so` (`cargo build --release -p probe-fmu`) and write
/// [`path`]; returns it.
pub fn write(root: &Path) -> Result<PathBuf, String> {
    let mut build = crate::process::cargo();
    build.arg("build");
    cargo_release(
        root,
        build,
        None,
        &[probe_package(Fmi::V2)],
        "the Probe fixture",
    )?;
    let so = built_binary(
        root,
        Fmi::V2,
        Platform::Linux64,
        Linux64Builder::Cargo,
        "Probe",
    );
    let binary = std::fs::read(&so).map_err(|e| format!("{}: {e}", so.display()))?;
    symbols::check_exports(&binary, Fmi::V2, false)
        .map_err(|e| format!("{}: {e}", so.display()))?;
    let bytes = package::archive(vec![
        Entry {
            path: "modelDescription.xml".into(),
            data: description::model_description::<Probe>().into_bytes(),
            executable: false,
        },
        Entry {
            path: "binaries/linux64/Probe.so".into(),
            data: binary,
            executable: true,
        },
    ])?;
    let out = path(root);
    let dir = out.parent().expect("target/fmu/test");
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    std::fs::write(&out, bytes).map_err(|e| format!("{}: {e}", out.display()))?;
    Ok(out)
}
