//! The `cargo fmu` subcommands: `build`, `describe`, `test`, `demo`.

use crate::fmus::{self, FmuSpec};
use crate::package::{self, Entry};
use crate::{symbols, venv};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The workspace root (fmu-build lives one level below it).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("fmu-build has a parent")
        .to_path_buf()
}

fn cargo() -> Command {
    Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
}

fn run(cmd: &mut Command, what: &str) -> Result<(), String> {
    let status = cmd
        .status()
        .map_err(|e| format!("{what}: cannot start: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}

pub fn committed_description_path(root: &Path, id: &str) -> PathBuf {
    root.join("modelDescription").join(format!("{id}.xml"))
}

/// The README with every generated variable table brought up to date.
pub fn readme_with_tables(root: &Path) -> Result<String, String> {
    let path = root.join("README.md");
    let mut readme =
        std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    for f in fmus::all() {
        readme =
            crate::docs::splice_readme(&readme, f.id, &(f.markdown_table)()).ok_or_else(|| {
                format!(
                    "README.md has no <!-- variables:{}:begin/end --> block",
                    f.id
                )
            })?;
    }
    Ok(readme)
}

/// Rewrite `modelDescription/<id>.xml` and the README's variable tables from the variable tables.
pub fn describe(root: &Path) -> Result<(), String> {
    for f in fmus::all() {
        let path = committed_description_path(root, f.id);
        std::fs::write(&path, (f.model_description)())
            .map_err(|e| format!("{}: {e}", path.display()))?;
        println!("wrote {}", path.display());
    }
    let readme = readme_with_tables(root)?;
    std::fs::write(root.join("README.md"), readme).map_err(|e| format!("README.md: {e}"))?;
    println!("updated the variable tables in README.md");
    Ok(())
}

/// The committed description must equal the generated one.
pub fn check_description(root: &Path, f: &FmuSpec) -> Result<String, String> {
    let generated = (f.model_description)();
    let path = committed_description_path(root, f.id);
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed != generated {
        return Err(format!(
            "{} differs from the description generated from the {} variable table; run `cargo fmu describe` and commit the result (and change the GUID if the interface changed)",
            path.display(),
            f.id
        ));
    }
    Ok(generated)
}

/// The archive of one FMU from its parts.
pub fn fmu_archive(f: &FmuSpec, description: String, linux64: Vec<u8>) -> Result<Vec<u8>, String> {
    package::archive(vec![
        Entry {
            path: "modelDescription.xml".into(),
            data: description.into_bytes(),
            executable: false,
        },
        Entry {
            path: format!("binaries/linux64/{}.so", f.id),
            data: linux64,
            executable: true,
        },
        Entry {
            path: "documentation/index.html".into(),
            data: (f.index_html)().into_bytes(),
            executable: false,
        },
    ])
}

/// Build every FMU in release and write `target/fmu/<id>.fmu`.
pub fn build(root: &Path, platforms: &[String]) -> Result<(), String> {
    for p in platforms {
        if p != "linux64" {
            return Err(format!(
                "platform {p} is not supported yet (supported: linux64)"
            ));
        }
    }
    let specs = fmus::all();
    let mut cmd = cargo();
    cmd.current_dir(root)
        .args(["build", "--release", "--quiet"]);
    for f in &specs {
        cmd.args(["--package", f.package]);
    }
    run(&mut cmd, "cargo build --release")?;
    let out_dir = root.join("target/fmu");
    std::fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    for f in &specs {
        let description = check_description(root, f)?;
        let so = root.join(format!("target/release/lib{}.so", f.id));
        let binary = std::fs::read(&so).map_err(|e| format!("{}: {e}", so.display()))?;
        symbols::check_exports(&binary).map_err(|e| format!("{}: {e}", so.display()))?;
        let bytes = fmu_archive(f, description, binary)?;
        let path = out_dir.join(format!("{}.fmu", f.id));
        std::fs::write(&path, bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// Every test: Rust (unit, integration, description drift), lints, and the Python suite.
pub fn test(root: &Path) -> Result<(), String> {
    build(root, &["linux64".into()])?;
    // Test fixtures loaded through the C ABI by the integration tests (not shipped).
    run(
        cargo()
            .current_dir(root)
            .args(["build", "--release", "--quiet", "--package", "probe-fmu"]),
        "cargo build --release -p probe-fmu",
    )?;
    run(
        cargo().current_dir(root).args(["fmt", "--all", "--check"]),
        "cargo fmt --check",
    )?;
    run(
        cargo().current_dir(root).args([
            "clippy",
            "--workspace",
            "--all-targets",
            "--quiet",
            "--",
            "-D",
            "warnings",
        ]),
        "cargo clippy",
    )?;
    run(
        cargo().current_dir(root).args(["test", "--workspace"]),
        "cargo test",
    )?;
    let py = venv::ensure(root)?;
    run(
        Command::new(py)
            .current_dir(root)
            .args(["-m", "pytest", "-q", "tests/python"]),
        "pytest tests/python",
    )?;
    println!("cargo fmu test: all suites passed");
    Ok(())
}

/// The main job: build, fly the scenarios, write the report.
pub fn demo(root: &Path) -> Result<(), String> {
    build(root, &["linux64".into()])?;
    let py = venv::ensure(root)?;
    run(
        Command::new(py).current_dir(root).args([
            "-m",
            "hoverload",
            "demo",
            "--plant",
            "fmu",
            "--fmu",
            "target/fmu/AltitudeController.fmu",
            "--plant-fmu",
            "target/fmu/QuadrotorPlant.fmu",
            "--out",
            "out",
        ]),
        "python -m hoverload demo",
    )
}
