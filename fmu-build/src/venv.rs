//! The Python environment of the harness and the Python tests: `.venv` at the repository root,
//! created from `python/requirements.txt` (pinned) when missing or when the pins change.
//!
//! The packages are installed by uv (pinned in the same file, `uv==X`, bootstrapped into the venv
//! by the system Python's pip, the venv being created without its own): ~7 s for the whole file
//! against ~50 s with pip (BENCHMARKS.md). When uv cannot be installed or fails, pip installs the
//! same pins, after a note saying why. [`begin`] installs only the build tools and leaves the rest
//! ([`Rest`]) to be installed beside the compilation that needs them.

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

/// The pins of the tools the compilation itself runs (cargo-zigbuild and its zig, maturin):
/// installed first, so that the FMUs' compilation can start while the rest is installed.
pub fn build_tool_pins(requirements: &str) -> Vec<&str> {
    requirements
        .lines()
        .map(str::trim)
        .filter(|l| {
            ["cargo-zigbuild==", "ziglang==", "maturin=="]
                .iter()
                .any(|p| l.starts_with(p))
        })
        .collect()
}

/// What is left of `.venv`'s set-up once its build tools are in ([`begin`]): the other pins and
/// the harness package, which no compilation needs; [`Rest::finish`] installs them (beside the
/// FMUs' compilation) and marks `.venv` up to date.
pub struct Rest {
    root: PathBuf,
    req_path: PathBuf,
    stamp_text: String,
    start: std::time::Instant,
}

impl Rest {
    /// Install the whole requirements file and the harness package with uv, then write the stamp.
    pub fn finish(self) -> Result<(), String> {
        let py = python(&self.root);
        let uv = self.root.join(".venv/bin/uv");
        install_all(&self.root, &self.req_path, &|args| {
            uv_install(&uv, &py, args)
        })?;
        println!(
            "fmu-build: .venv set up in {:.1} s (packages installed by uv)",
            self.start.elapsed().as_secs_f64()
        );
        write_stamp(&self.root, &self.stamp_text)
    }
}

fn write_stamp(root: &Path, text: &str) -> Result<(), String> {
    let stamp = root.join(".venv/.hoverload-requirements");
    std::fs::write(&stamp, text).map_err(|e| format!("{}: {e}", stamp.display()))
}

/// uv into `.venv`: by the system Python's pip (`pip --python .venv/bin/python`, so the venv is
/// created without its own pip: `python -m venv` with pip took 8.9 s, without 0.2 s), else by the
/// venv's own pip after `ensurepip`.
fn bootstrap_uv(system_python: &str, py: &Path, pin: &str) -> Result<(), String> {
    let by_system_pip = run(Command::new(system_python).args([
        "-m",
        "pip",
        "--python",
        &py.to_string_lossy(),
        "install",
        "--quiet",
        "--disable-pip-version-check",
        pin,
    ]));
    if let Err(why) = by_system_pip {
        eprintln!("fmu-build: note: installing uv with .venv's own pip ({why})");
        ensure_pip(py)?;
        pip_install(py, &[pin.as_ref()])?;
    }
    Ok(())
}

/// `.venv/bin/python -m ensurepip` when the venv has no pip (it is created without one).
fn ensure_pip(py: &Path) -> Result<(), String> {
    let has_pip = Command::new(py)
        .args(["-m", "pip", "--version"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if has_pip {
        return Ok(());
    }
    run(Command::new(py).args(["-m", "ensurepip", "--default-pip"]))
}

/// Make sure `.venv` exists with the pinned requirements and the harness package installed.
pub fn ensure(root: &Path) -> Result<PathBuf, String> {
    if let Some(rest) = begin(root)? {
        rest.finish()?;
    }
    Ok(python(root))
}

/// Set up `.venv` up to its build tools ([`build_tool_pins`]) and return what is left
/// ([`Rest`]); `None`: nothing is left (`.venv` was up to date, or pip, the fallback when uv
/// cannot be installed or fails, installed everything).
pub fn begin(root: &Path) -> Result<Option<Rest>, String> {
    let req_path = root.join("python/requirements.txt");
    let req =
        std::fs::read_to_string(&req_path).map_err(|e| format!("{}: {e}", req_path.display()))?;
    let pyproject = std::fs::read_to_string(root.join("python/pyproject.toml")).unwrap_or_default();
    let stamp_text = format!("{req}\n---\n{pyproject}");
    let stamp = root.join(".venv/.hoverload-requirements");
    let py = python(root);
    if py.exists() && std::fs::read_to_string(&stamp).ok().as_deref() == Some(stamp_text.as_str()) {
        return Ok(None);
    }
    eprintln!(
        "fmu-build: setting up the Python environment in .venv (pinned python/requirements.txt)"
    );
    let start = std::time::Instant::now();
    let system_python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    if !py.exists() {
        run(Command::new(&system_python)
            .args(["-m", "venv", "--without-pip"])
            .arg(root.join(".venv")))?;
    }
    let uv = root.join(".venv/bin/uv");
    let tools: Vec<&std::ffi::OsStr> = build_tool_pins(&req)
        .into_iter()
        .map(AsRef::as_ref)
        .collect();
    let by_uv = match uv_pin(&req) {
        None => Err(format!("{} pins no uv (a line uv==X)", req_path.display())),
        Some(pin) => {
            bootstrap_uv(&system_python, &py, pin).and_then(|()| uv_install(&uv, &py, &tools))
        }
    };
    match by_uv {
        Ok(()) => Ok(Some(Rest {
            root: root.to_path_buf(),
            req_path,
            stamp_text,
            start,
        })),
        Err(why) => {
            eprintln!("fmu-build: note: installing with pip instead of uv (slower): {why}");
            ensure_pip(&py)?;
            install_all(root, &req_path, &|args| pip_install(&py, args))?;
            println!(
                "fmu-build: .venv set up in {:.1} s (packages installed by pip)",
                start.elapsed().as_secs_f64()
            );
            write_stamp(root, &stamp_text)?;
            Ok(None)
        }
    }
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

    #[test]
    fn the_build_tools_are_the_pins_the_compilation_runs() {
        assert_eq!(
            build_tool_pins(
                "attrs==1\ncargo-zigbuild==0.24.1\n ziglang==0.15 \nmaturin==1.16.0\nuv==1\n"
            ),
            vec!["cargo-zigbuild==0.24.1", "ziglang==0.15", "maturin==1.16.0"]
        );
        let committed = include_str!("../../python/requirements.txt");
        assert_eq!(
            build_tool_pins(committed).len(),
            3,
            "python/requirements.txt must pin cargo-zigbuild, ziglang and maturin"
        );
    }
}
