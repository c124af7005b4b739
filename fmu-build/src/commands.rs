//! The `cargo fmu` subcommands: `build`, `describe`, `test`, `demo`.

use crate::compile::{self, Linux64};
use crate::fmus::{self, Fmi, FmuSpec};
use crate::platforms::{self, Platform};
use crate::process::{cargo, run};
use crate::{assemble, engine, figures, firmware, ssp, venv};
use hoverload::core::Model;
use hoverload::models::controller::AltitudeController;
use hoverload::models::plant::QuadrotorPlant;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The workspace root (fmu-build lives one level below it).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("fmu-build has a parent")
        .to_path_buf()
}

/// `modelDescription/<id>.xml` (FMI 2.0) or `modelDescription/fmi3/<id>.xml`.
pub fn committed_description_path(root: &Path, fmi: Fmi, id: &str) -> PathBuf {
    root.join("modelDescription")
        .join(fmi.subdir())
        .join(format!("{id}.xml"))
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

/// Rewrite `modelDescription/[fmi3/]<id>.xml` and the README's variable tables from the
/// variable tables.
pub fn describe(root: &Path) -> Result<(), String> {
    for fmi in Fmi::ALL {
        for f in fmus::of(fmi) {
            let path = committed_description_path(root, fmi, f.id);
            std::fs::create_dir_all(path.parent().expect("in modelDescription/"))
                .map_err(|e| format!("{}: {e}", path.display()))?;
            std::fs::write(&path, (f.model_description)())
                .map_err(|e| format!("{}: {e}", path.display()))?;
            println!("wrote {}", path.display());
        }
    }
    let readme = readme_with_tables(root)?;
    std::fs::write(root.join("README.md"), readme).map_err(|e| format!("README.md: {e}"))?;
    println!("updated the variable tables in README.md");
    Ok(())
}

/// The committed description must equal the generated one.
pub fn check_description(root: &Path, f: &FmuSpec) -> Result<String, String> {
    let generated = (f.model_description)();
    let path = committed_description_path(root, f.fmi, f.id);
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    if committed != generated {
        return Err(format!(
            "{} differs from the {} description generated from the {} variable table; run `cargo fmu describe` and commit the result (and change the GUID if the interface changed)",
            path.display(),
            f.fmi.name(),
            f.id
        ));
    }
    Ok(generated)
}

/// What `cargo fmu build`, `test` and `demo` were asked for on the command line.
#[derive(Debug, Clone, Default)]
pub struct BuildOptions {
    /// `--platforms LIST`; `None`: linux64, plus win64 when its toolchain is installed.
    pub platforms: Option<Vec<Platform>>,
    /// `--native`: linux64 with plain cargo against this machine's glibc instead of
    /// cargo-zigbuild against glibc 2.17.
    pub native: bool,
    /// `--fmi 2|3`: only the FMUs of that version (FMI 2.0 with the SSP); `None`: both.
    pub fmi: Option<Fmi>,
}

impl BuildOptions {
    /// Parse `[--platforms LIST] [--native]`.
    pub fn parse(args: &[String]) -> Result<BuildOptions, String> {
        let mut o = BuildOptions::default();
        let mut it = args.iter();
        while let Some(a) = it.next() {
            match a.as_str() {
                "--native" => o.native = true,
                "--fmi" => {
                    o.fmi = Some(match it.next().map(String::as_str) {
                        Some("2") => Fmi::V2,
                        Some("3") => Fmi::V3,
                        other => return Err(format!("--fmi takes 2 or 3, not {other:?}")),
                    })
                }
                "--platforms" => {
                    let list = it.next().ok_or(
                        "--platforms needs a list, e.g. --platforms linux64,win64".to_owned(),
                    )?;
                    let mut ps = Vec::new();
                    for name in list.split(',') {
                        ps.push(Platform::parse(name).ok_or_else(|| {
                            format!(
                                "unknown platform {name:?} (supported: {})",
                                Platform::ALL.map(Platform::name).join(", ")
                            )
                        })?);
                    }
                    o.platforms = Some(ps);
                }
                other => return Err(format!("unknown option {other:?}")),
            }
        }
        Ok(o)
    }
}

/// `cargo fmu build`: set up `.venv` (the build tools come from it), compile the planned
/// platforms and the native engine's extension (into `.venv`), package every FMU and the SSPs. Writes
/// `target/fmu/<id>.fmu` (FMI 2.0), `target/fmu/fmi3/<id>.fmu` (FMI 3.0), `target/fmu/ClosedLoop.ssp`
/// and `ClosedLoopME.ssp`.
pub fn build(root: &Path, opts: &BuildOptions) -> Result<(), String> {
    build_with(root, opts, compile::Extras::None)
}

/// [`build`], compiling the `extras` too.
fn build_with(root: &Path, opts: &BuildOptions, extras: compile::Extras) -> Result<(), String> {
    venv::ensure(root)?;
    let versions = opts.fmi.map_or(Fmi::ALL.to_vec(), |v| vec![v]);
    for &fmi in &versions {
        for f in fmus::of(fmi) {
            check_description(root, &f)?;
        }
    }
    let plan = compile::plan(
        opts.platforms.as_deref(),
        opts.native,
        platforms::zigbuild(root),
        platforms::win64_toolchain(),
        &|p| platforms::zig_cross_toolchain(p, platforms::rust_sysroot().as_deref()),
        versions,
    )?;
    match &plan.linux64 {
        Linux64::Zig(zig) => println!(
            "fmu-build: linux64 with cargo-zigbuild for glibc >= {}.{} ({}; {})",
            platforms::GLIBC_FLOOR.0,
            platforms::GLIBC_FLOOR.1,
            zig.versions,
            zig.exe.display()
        ),
        Linux64::Native => println!(
            "fmu-build: linux64 with plain cargo (--native): the binaries need this machine's glibc"
        ),
    }
    if plan.win64 {
        println!(
            "fmu-build: win64 with cargo --target {} (linker {})",
            platforms::WIN64_TRIPLE,
            platforms::MINGW_GCC
        );
    }
    for p in &plan.cross {
        println!(
            "fmu-build: {} with cargo-zigbuild --target {}",
            p.name(),
            p.zig_target()
        );
    }
    // The native engine's extension beside the FMUs (engine.rs).
    let engine_root = root.to_path_buf();
    let native = std::thread::spawn(move || engine::build(&engine_root));
    let built = compile::compile(root, &plan, extras);
    let native = native
        .join()
        .unwrap_or_else(|_| Err("the native engine's build panicked".into()));
    let built = built?;
    native?;
    let figures = figures::s2_figures()?;
    let mut fmi2_archives = BTreeMap::new();
    for &fmi in &plan.versions {
        for f in fmus::of(fmi) {
            let entries = assemble::entries(root, &f, &built, &figures)?;
            let bytes = assemble::stage_and_archive(root, &f, &entries)?;
            println!(
                "wrote {} ({}: {})",
                assemble::fmu_path(root, fmi, f.id).display(),
                fmi.name(),
                built
                    .iter()
                    .map(|b| b.platform.folder(fmi))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            if fmi == Fmi::V2 {
                fmi2_archives.insert(f.id, bytes);
            }
        }
    }
    if !plan.versions.contains(&Fmi::V2) {
        return Ok(()); // the SSP holds the FMI 2.0 FMUs
    }
    let mut take = |id: &str| {
        fmi2_archives
            .remove(id)
            .ok_or_else(|| format!("no FMI 2.0 archive of {id} for the SSP"))
    };
    let controller = take(AltitudeController::INFO.model_identifier)?;
    let plant = take(QuadrotorPlant::INFO.model_identifier)?;
    for which in ssp::Loop::ALL {
        let ssp = ssp::archive_of(which, controller.clone(), plant.clone())?;
        let path = assemble::out_dir(root, Fmi::V2).join(which.file_name());
        std::fs::write(&path, ssp).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// Every test: Rust (unit, integration, description drift), lints, and the Python suite.
pub fn test(root: &Path, opts: &BuildOptions) -> Result<(), String> {
    // The shipped FMUs, and what the tests load besides them: the Probe fixture (not shipped)
    // and the plain cargo linux64 build.
    build_with(root, opts, compile::Extras::Tests)?;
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
    law_no_std_build(root)?;
    firmware_lints(root)?;
    run(
        cargo().current_dir(root).args(["test", "--workspace"]),
        "cargo test",
    )?;
    interop_tests(root)?;
    let py = venv::ensure(root)?;
    run(
        Command::new(py)
            .current_dir(root)
            .args(["-m", "pytest", "-q", "tests/python"]),
        "pytest tests/python",
    )?;
    // The README's build from a fresh clone without .venv (issue 12.1): ignored by plain
    // `cargo test` because it builds the workspace once more.
    run(
        cargo().current_dir(root).args([
            "test",
            "--quiet",
            "--package",
            "fmu-build",
            "--test",
            "fresh_clone",
            "--",
            "--ignored",
            "--nocapture",
        ]),
        "the fresh-clone build test (fmu-build/tests/fresh_clone.rs)",
    )?;
    // Bounded smoke of the C-API fuzz targets (fuzz/README.md): only with HOVERLOAD_FUZZ_SMOKE=1
    // (set by .ci/run, which installs cargo-fuzz); the sanitizer build alone takes ~2 minutes.
    run(
        Command::new("bash")
            .current_dir(root)
            .arg("scripts/fuzz_smoke.sh"),
        "fuzz smoke (scripts/fuzz_smoke.sh)",
    )?;
    println!("cargo fmu test: all suites passed");
    Ok(())
}

/// The Cortex-M4F/M7 target the law crate must build for (issue 17).
pub const LAW_NO_STD_TRIPLE: &str = "thumbv7em-none-eabihf";

/// `cargo build -p hoverload-law --release --target thumbv7em-none-eabihf`: the law stays
/// `#![no_std]`, allocation-free and portable (a `std` item or an allocation in it fails here,
/// not on the vehicle). Skipped with a note when the target is not installed, unless
/// `HOVERLOAD_PLATFORMS=1` (set by .ci/run, which installs it) requires it.
pub fn law_no_std_build(root: &Path) -> Result<(), String> {
    let required = std::env::var("HOVERLOAD_PLATFORMS").as_deref() == Ok("1");
    if !platforms::has_rust_target(platforms::rust_sysroot().as_deref(), LAW_NO_STD_TRIPLE) {
        let why = format!(
            "the {LAW_NO_STD_TRIPLE} target is not installed (rustup target add {LAW_NO_STD_TRIPLE})"
        );
        if required {
            return Err(format!("HOVERLOAD_PLATFORMS=1 but {why}"));
        }
        println!("fmu-build: skipped the no_std build of hoverload-law: {why}");
        return Ok(());
    }
    run(
        cargo().current_dir(root).args([
            "build",
            "--quiet",
            "--package",
            "hoverload-law",
            "--release",
            "--target",
            LAW_NO_STD_TRIPLE,
        ]),
        "cargo build -p hoverload-law --release --target thumbv7em-none-eabihf",
    )
}

/// rustfmt and clippy on `firmware/` (its own workspace, for its own target, so the workspace's
/// runs above miss it). Skipped with a note when its Rust target or qemu is missing, unless
/// `HOVERLOAD_PLATFORMS=1` (set by .ci/run) requires it; its L14 run is
/// fmu-build/tests/cosim_driver.rs's.
fn firmware_lints(root: &Path) -> Result<(), String> {
    let missing = firmware::missing_tools();
    if !missing.is_empty() {
        let why = format!("firmware/ needs {}", missing.join(" and "));
        if std::env::var("HOVERLOAD_PLATFORMS").as_deref() == Ok("1") {
            return Err(format!("HOVERLOAD_PLATFORMS=1 but {why}"));
        }
        println!("fmu-build: skipped the firmware's lints: {why}");
        return Ok(());
    }
    firmware::lints(root)
}

/// libclang for bindgen: `LIBCLANG_PATH`, or a libclang shared library where Debian and most
/// distributions put it.
fn libclang_available() -> bool {
    if std::env::var_os("LIBCLANG_PATH").is_some() {
        return true;
    }
    let mut dirs: Vec<PathBuf> = [
        "/usr/lib/x86_64-linux-gnu",
        "/usr/lib64",
        "/usr/lib",
        "/usr/local/lib",
    ]
    .iter()
    .map(PathBuf::from)
    .collect();
    if let Ok(rd) = std::fs::read_dir("/usr/lib") {
        dirs.extend(
            rd.flatten()
                .filter(|e| e.file_name().to_string_lossy().starts_with("llvm-"))
                .map(|e| e.path().join("lib")),
        );
    }
    dirs.iter().any(|d| {
        std::fs::read_dir(d).is_ok_and(|rd| {
            rd.flatten().any(|e| {
                let n = e.file_name().to_string_lossy().into_owned();
                n.starts_with("libclang") && !n.starts_with("libclang-cpp") && n.contains(".so")
            })
        })
    })
}

/// The second Rust importer, `interop/fmi-rs` (the `fmi` crate from crates.io), flying S2 on the
/// built FMUs against our own C master. Its own workspace: fmi-sys runs bindgen at build time,
/// which needs libclang (Debian: libclang1-14 libclang-common-14-dev). Skipped with a note when
/// libclang is missing, unless `HOVERLOAD_PLATFORMS=1` (set by .ci/run) requires it.
pub fn interop_tests(root: &Path) -> Result<(), String> {
    let required = std::env::var("HOVERLOAD_PLATFORMS").as_deref() == Ok("1");
    if !libclang_available() {
        let why = "interop/fmi-rs needs libclang for bindgen (apt-get install libclang1-14 libclang-common-14-dev)";
        if required {
            return Err(format!("HOVERLOAD_PLATFORMS=1 but {why}"));
        }
        println!("fmu-build: skipped the fmi-crate importer test: {why}");
        return Ok(());
    }
    let manifest = root.join("interop/fmi-rs/Cargo.toml");
    run(
        cargo()
            .current_dir(root)
            .arg("fmt")
            .arg("--manifest-path")
            .arg(&manifest)
            .arg("--check"),
        "cargo fmt --check (interop/fmi-rs)",
    )?;
    run(
        cargo()
            .current_dir(root)
            .env("CARGO_TARGET_DIR", root.join("target/interop-fmi-rs"))
            .args(["test", "--locked", "--quiet", "--manifest-path"])
            .arg(&manifest),
        "cargo test (interop/fmi-rs: the fmi crate as importer)",
    )
}

/// The main job: build, fly the scenarios, write the report.
pub fn demo(root: &Path, opts: &BuildOptions) -> Result<(), String> {
    build(root, opts)?;
    let py = venv::ensure(root)?;
    run(
        Command::new(py)
            .current_dir(root)
            .args(["-m", "hoverload", "demo", "--plant", "fmu", "--fmu"])
            .arg(assemble::fmu_path(
                root,
                Fmi::V2,
                AltitudeController::INFO.model_identifier,
            ))
            .arg("--plant-fmu")
            .arg(assemble::fmu_path(
                root,
                Fmi::V2,
                QuadrotorPlant::INFO.model_identifier,
            ))
            .args(["--out", "out"]),
        "python -m hoverload demo",
    )
}
