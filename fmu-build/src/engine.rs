//! The native engine's Python extension (`engine/python`, module `hoverload_engine`): built by
//! maturin (pinned in `python/requirements.txt`, so it is in `.venv`) and installed into `.venv`,
//! so that `cargo fmu build` alone sets up both engines of the harness.
//!
//! The wheel goes to `target/wheels/`; it is installed (uv, no dependencies) only when it differs
//! from the one installed last (a copy kept as `.venv/.hoverload-engine.whl`), so a build that
//! changed nothing costs cargo's up-to-date check and maturin's packaging (~1 s). It is compiled in
//! the `engine` profile (release without whole-program LTO, Cargo.toml), in a thread beside the
//! FMUs' compilation (whose fat-LTO link leaves a core idle) and beside the rest of `.venv`'s
//! set-up, which only its installation waits for.

use crate::process::run;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Build the extension's wheel and install it into `.venv` when it changed.
pub fn build(root: &Path) -> Result<(), String> {
    let wheel = compile(root)?;
    install(root, &wheel)
}

/// Build the extension's wheel (maturin: only `.venv`'s maturin and interpreter are needed, not
/// the rest of its packages); returns its path.
pub fn compile(root: &Path) -> Result<PathBuf, String> {
    let maturin = root.join(".venv/bin/maturin");
    if !maturin.exists() {
        return Err(format!(
            "{} is missing: python/requirements.txt pins maturin; delete .venv and run `cargo fmu build` again",
            maturin.display()
        ));
    }
    let wheels = root.join("target/wheels");
    run(
        Command::new(&maturin)
            .current_dir(root)
            .args(["build", "--quiet", "--profile", "engine", "--manifest-path"])
            .arg(root.join("engine/python/Cargo.toml"))
            .arg("--interpreter")
            .arg(crate::venv::python(root))
            .arg("--out")
            .arg(&wheels)
            // its cargo output would interleave with the FMUs' compilation running beside it
            .env("CARGO_TERM_PROGRESS_WHEN", "never"),
        "maturin build (the native engine, engine/python)",
    )?;
    newest_wheel(&wheels)
}

/// Install `wheel` into `.venv` (uv, no dependencies) unless it is the one installed last.
pub fn install(root: &Path, wheel: &Path) -> Result<(), String> {
    let installed = root.join(".venv/.hoverload-engine.whl");
    let bytes = std::fs::read(wheel).map_err(|e| format!("{}: {e}", wheel.display()))?;
    if std::fs::read(&installed).ok().as_deref() == Some(bytes.as_slice()) {
        return Ok(());
    }
    run(
        Command::new(root.join(".venv/bin/uv"))
            .args([
                "pip",
                "install",
                "--quiet",
                "--reinstall",
                "--no-deps",
                "--python",
            ])
            .arg(crate::venv::python(root))
            .arg(wheel),
        "install the native engine into .venv",
    )?;
    std::fs::write(&installed, bytes).map_err(|e| format!("{}: {e}", installed.display()))
}

/// The most recently written `hoverload_engine-*.whl` of `dir`.
fn newest_wheel(dir: &Path) -> Result<PathBuf, String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    entries
        .flatten()
        .filter(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.starts_with("hoverload_engine-") && name.ends_with(".whl")
        })
        .filter_map(|e| Some((e.metadata().ok()?.modified().ok()?, e.path())))
        .max()
        .map(|(_, p)| p)
        .ok_or_else(|| {
            format!(
                "maturin wrote no hoverload_engine wheel into {}",
                dir.display()
            )
        })
}
