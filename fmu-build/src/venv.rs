//! The Python environment of the harness and the Python tests: `.venv` at the repository root,
//! created from `python/requirements.txt` (pinned) when missing or when the pins change.
//!
//! The packages are installed by uv (pinned in the same file, `uv==X`, bootstrapped into the venv
//! by its own pip): ~7 s for the whole file against ~50 s with pip (BENCHMARKS.md). When uv
//! cannot be installed or fails, pip installs the same pins, after a note saying why.

use std::path::{Path, PathBuf};
use std::process::Command;

pub fn python(root: &Path) -> PathBuf {
    root.join(".venv/bin/python")
}

fn run(cmd: &mut Command) -> Result<(), String> {
    let shown = format!("{cmd:?}");
    crate::process::run(cmd, &shown)
}

/// The `uv==X` line of the requirements (the installer's pin lives with the other pins).
pub fn uv_pin(requirements: &str) -> Option<&str> {
    requirements
        .lines()
        .map(str::trim)
        .find(|l| l.starts_with("uv=="))
}

/// `python -m pip install --quiet --disable-pip-version-check ARGS...`.
fn pip_install(py: &Path, args: &[&std::ffi::OsStr]) -> Result<(), String> {
    run(Command::new(py)
        .args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
        ])
        .args(args))
}

/// `.venv/bin/uv pip install --quiet --python .venv/bin/python ARGS...`.
fn uv_install(uv: &Path, py: &Path, args: &[&std::ffi::OsStr]) -> Result<(), String> {
    run(Command::new(uv)
        .args(["pip", "install", "--quiet", "--python"])
        .arg(py)
        .args(args))
}

/// Install the requirements file and the harness package (editable, no dependencies) with
/// `install`.
fn install_all(
    root: &Path,
    req_path: &Path,
    install: &dyn Fn(&[&std::ffi::OsStr]) -> Result<(), String>,
) -> Result<(), String> {
    install(&["-r".as_ref(), req_path.as_os_str()])?;
    install(&[
        "--no-deps".as_ref(),
        "-e".as_ref(),
        root.join("python").as_os_str(),
    ])
}

/// Make sure `.venv` exists with the pinned requirements and the harness package installed.
pub fn ensure(root: &Path) -> Result<PathBuf, String> {
    let req_path = root.join("python/requirements.txt");
    let req =
        std::fs::read_to_string(&req_path).map_err(|e| format!("{}: {e}", req_path.display()))?;
    let pyproject = std::fs::read_to_string(root.join("python/pyproject.toml")).unwrap_or_default();
    let stamp_text = format!("{req}\n---\n{pyproject}");
    let stamp = root.join(".venv/.hoverload-requirements");
    let py = python(root);
    if py.exists() && std::fs::read_to_string(&stamp).ok().as_deref() == Some(stamp_text.as_str()) {
        return Ok(py);
    }
    eprintln!(
        "fmu-build: setting up the Python environment in .venv (pinned python/requirements.txt)"
    );
    let start = std::time::Instant::now();
    let system_python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    if !py.exists() {
        run(Command::new(&system_python)
            .args(["-m", "venv"])
            .arg(root.join(".venv")))?;
    }
    let with_pip = |args: &[&std::ffi::OsStr]| pip_install(&py, args);
    let uv = root.join(".venv/bin/uv");
    let with_uv = |args: &[&std::ffi::OsStr]| uv_install(&uv, &py, args);
    let by_uv = match uv_pin(&req) {
        None => Err(format!("{} pins no uv (a line uv==X)", req_path.display())),
        Some(pin) => {
            pip_install(&py, &[pin.as_ref()]).and_then(|()| install_all(root, &req_path, &with_uv))
        }
    };
    let installer = match by_uv {
        Ok(()) => "uv",
        Err(why) => {
            eprintln!("fmu-build: note: installing with pip instead of uv (slower): {why}");
            install_all(root, &req_path, &with_pip)?;
            "pip"
        }
    };
    println!(
        "fmu-build: .venv set up in {:.1} s (packages installed by {installer})",
        start.elapsed().as_secs_f64()
    );
    std::fs::write(&stamp, stamp_text).map_err(|e| format!("{}: {e}", stamp.display()))?;
    Ok(py)
}

/// The modules every harness process imports (the report's and the campaign's workers too;
/// scipy.stats for the campaign's Sobol design: 5.8 s to import without a bytecode cache).
const WARM_MODULES: &str = "numpy, scipy.stats, matplotlib.pyplot, pyarrow.parquet, fmpy, dask, distributed, \
     hoverload.report.document, hoverload.campaign.report, hoverload.campaign.engine, hoverload.engines";

/// Compile the bytecode of the modules every harness process imports, once, into `.venv`: with
/// `PYTHONDONTWRITEBYTECODE` set (as on CI machines and many containers) each of the demo's
/// processes (the report's workers, the campaign's Dask workers) otherwise compiles them again,
/// ~4 s of CPU each (measured: those imports 6.3 s without a cache, 2.7 s with). Only `.venv`'s
/// own cache is written; run beside the FMUs' compilation. A failure is a note, not an error.
pub fn warm_bytecode(root: &Path) {
    let start = std::time::Instant::now();
    let status = Command::new(python(root))
        .current_dir(root)
        .env_remove("PYTHONDONTWRITEBYTECODE")
        .args(["-c", &format!("import {WARM_MODULES}")])
        .status();
    match status {
        Ok(s) if s.success() => println!(
            "fmu-build: .venv bytecode of the harness's imports: done in {:.1} s",
            start.elapsed().as_secs_f64()
        ),
        Ok(s) => eprintln!(
            "fmu-build: note: compiling .venv's bytecode failed ({s}); the harness compiles it as it imports"
        ),
        Err(e) => eprintln!(
            "fmu-build: note: compiling .venv's bytecode failed ({e}); the harness compiles it as it imports"
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_uv_pin_is_read_from_the_requirements() {
        assert_eq!(
            uv_pin("# x\nattrs==1\n uv==0.13.15 \nzipp==2\n"),
            Some("uv==0.13.15")
        );
        assert_eq!(uv_pin("attrs==1\nuvicorn==1\n"), None);
        let committed = include_str!("../../python/requirements.txt");
        assert!(
            uv_pin(committed).is_some(),
            "python/requirements.txt must pin uv"
        );
    }
}
