//! The `cargo fmu` subcommands: `build`, `describe`, `test`, `demo`.

use crate::fmus::{self, FmuSpec};
use crate::package::{self, Entry};
use crate::platforms::{self, Linux64Builder, Platform};
use crate::{docs, figures, licenses, ssp, venv};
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

/// The archive of one FMU from its files (in any order; see [`package::archive`]).
pub fn fmu_archive(entries: Vec<Entry>) -> Result<Vec<u8>, String> {
    package::archive(entries)
}

/// The unpacked contents of `target/fmu/<id>.fmu`, written by [`build`] and archived from
/// there, so a test can check every file of the shipped archive on disk.
pub fn stage_dir(root: &Path, id: &str) -> PathBuf {
    root.join("target/fmu/stage").join(id)
}

/// Every file under [`stage_dir`] as archive entries (binaries executable).
pub fn staged_entries(root: &Path, id: &str) -> Result<Vec<Entry>, String> {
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
    let base = stage_dir(root, id);
    let mut out = Vec::new();
    walk(&base, &base, &mut out)?;
    out.sort_by(|a, b| a.path.cmp(&b.path));
    Ok(out)
}

/// The platforms to build (their toolchains already checked).
struct Request {
    linux64: bool,
    win64: bool,
}

/// `cargo fmu build` without `--platforms`: linux64, and win64 when its toolchain is installed.
pub fn build_default(root: &Path) -> Result<(), String> {
    let win64 = match platforms::win64_toolchain() {
        Ok(()) => true,
        Err(why) => {
            eprintln!("fmu-build: note: no win64 binaries: {why}");
            false
        }
    };
    build_request(
        root,
        Request {
            linux64: true,
            win64,
        },
    )
}

/// Build exactly the listed platforms (`cargo fmu build --platforms linux64,win64`); a platform
/// whose toolchain is missing is an error naming what to install.
pub fn build(root: &Path, platform_names: &[String]) -> Result<(), String> {
    let mut req = Request {
        linux64: false,
        win64: false,
    };
    for name in platform_names {
        match Platform::parse(name) {
            Some(Platform::Linux64) => req.linux64 = true,
            Some(Platform::Win64) => {
                platforms::win64_toolchain()?;
                req.win64 = true;
            }
            None => {
                return Err(format!(
                    "unknown platform {name:?} (supported: linux64, win64)"
                ));
            }
        }
    }
    if !req.linux64 {
        return Err("linux64 is always built (the tests and the Python harness load it): use --platforms linux64 or linux64,win64".into());
    }
    build_request(root, req)
}

/// One binary to ship: platform, file it was built to, what built it.
struct Built {
    platform: Platform,
    builder: Linux64Builder,
}

fn build_request(root: &Path, req: Request) -> Result<(), String> {
    // The pinned build tools (cargo-zigbuild, ziglang) live in .venv: bring it up to date when it
    // exists (a build never creates it; without it linux64 falls back to plain cargo).
    if venv::python(root).exists() {
        venv::ensure(root)?;
    }
    let specs = fmus::all();
    // linux64 with plain cargo: always (the workspace's C-ABI tests load target/release/*.so).
    let mut cmd = cargo();
    cmd.current_dir(root)
        .args(["build", "--release", "--quiet"]);
    for f in &specs {
        cmd.args(["--package", f.package]);
    }
    run(&mut cmd, "cargo build --release")?;
    let mut built = Vec::new();
    if req.linux64 {
        let builder = match platforms::zigbuild(root) {
            Ok(zig) => {
                println!(
                    "fmu-build: linux64 with cargo-zigbuild for glibc >= {}.{} ({}; {})",
                    platforms::GLIBC_FLOOR.0,
                    platforms::GLIBC_FLOOR.1,
                    zig.versions,
                    zig.exe.display()
                );
                let mut cmd = zig.command();
                cmd.current_dir(root).args([
                    "--release",
                    "--quiet",
                    "--target",
                    platforms::ZIG_TARGET,
                    "--package",
                    "probe-fmu",
                ]);
                for f in &specs {
                    cmd.args(["--package", f.package]);
                }
                run(&mut cmd, "cargo zigbuild --release")?;
                Linux64Builder::Zigbuild
            }
            Err(why) => {
                eprintln!(
                    "fmu-build: warning: {why}; linux64 is built with plain cargo and needs the glibc of this machine, not {}.{}",
                    platforms::GLIBC_FLOOR.0,
                    platforms::GLIBC_FLOOR.1
                );
                Linux64Builder::Cargo
            }
        };
        built.push(Built {
            platform: Platform::Linux64,
            builder,
        });
    }
    if req.win64 {
        println!(
            "fmu-build: win64 with cargo --target {} (linker {})",
            platforms::WIN64_TRIPLE,
            platforms::MINGW_GCC
        );
        let mut cmd = cargo();
        cmd.current_dir(root).args([
            "build",
            "--release",
            "--quiet",
            "--target",
            platforms::WIN64_TRIPLE,
            "--package",
            "probe-fmu",
        ]);
        for f in &specs {
            cmd.args(["--package", f.package]);
        }
        run(
            &mut cmd,
            "cargo build --release --target x86_64-pc-windows-gnu",
        )?;
        built.push(Built {
            platform: Platform::Win64,
            builder: Linux64Builder::Cargo,
        });
    }

    let out_dir = root.join("target/fmu");
    std::fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    let figures = figures::s2_figures()?;
    let mut archives = Vec::new();
    for f in &specs {
        let description = check_description(root, f)?;
        let mut entries = vec![Entry {
            path: "modelDescription.xml".into(),
            data: description.into_bytes(),
            executable: false,
        }];
        let mut platform_notes = Vec::new();
        let mut triples = Vec::new();
        for b in &built {
            let path = platforms::built_binary(root, b.platform, b.builder, f.id);
            let binary = std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            let warnings = platforms::check_binary(&binary, b.platform, b.builder)
                .map_err(|e| format!("{}: {e}", path.display()))?;
            for w in &warnings {
                eprintln!("fmu-build: warning: {}: {w}", path.display());
            }
            platform_notes.push(platform_note(&binary, b));
            triples.push(match b.platform {
                Platform::Linux64 => platforms::LINUX64_TRIPLE,
                Platform::Win64 => platforms::WIN64_TRIPLE,
            });
            entries.push(Entry {
                path: b.platform.archive_path(f.id),
                data: binary,
                executable: true,
            });
        }
        let mut sections = String::new();
        sections.push_str("<h2>Scenario S2</h2>\n");
        for (file, caption, png) in &figures {
            sections.push_str(&format!(
                "<figure>\n<img src=\"{file}\" alt=\"S2 figure {file}\" style=\"max-width: 100%\">\n<figcaption>{caption}</figcaption>\n</figure>\n"
            ));
            entries.push(Entry {
                path: format!("documentation/{file}"),
                data: png.clone(),
                executable: false,
            });
        }
        sections.push_str("<h2>Platforms</h2>\n<ul>\n");
        for n in &platform_notes {
            sections.push_str(&format!("<li>{n}</li>\n"));
        }
        sections.push_str("</ul>\n<h2>Licenses</h2>\n<p>MIT OR Apache-2.0. The licenses of the crates and runtime parts linked into the binaries are listed in <a href=\"licenses/README.txt\">licenses/README.txt</a>, with their texts in <code>licenses/</code>.</p>\n");
        entries.push(Entry {
            path: "documentation/index.html".into(),
            data: docs::insert_before_body_end(&(f.index_html)(), &sections).into_bytes(),
            executable: false,
        });
        entries.extend(licenses::license_entries(root, f.package, &triples)?);
        entries.push(Entry {
            path: "model.png".into(),
            data: figures::icon_png(f.id)?,
            executable: false,
        });
        // Stage, then archive what was staged.
        let stage = stage_dir(root, f.id);
        if stage.exists() {
            std::fs::remove_dir_all(&stage).map_err(|e| format!("{}: {e}", stage.display()))?;
        }
        for e in &entries {
            let p = stage.join(&e.path);
            std::fs::create_dir_all(p.parent().expect("inside stage"))
                .map_err(|err| format!("{}: {err}", p.display()))?;
            std::fs::write(&p, &e.data).map_err(|err| format!("{}: {err}", p.display()))?;
        }
        let bytes = fmu_archive(staged_entries(root, f.id)?)?;
        let path = out_dir.join(format!("{}.fmu", f.id));
        std::fs::write(&path, &bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        println!(
            "wrote {} ({})",
            path.display(),
            built
                .iter()
                .map(|b| b.platform.name())
                .collect::<Vec<_>>()
                .join(", ")
        );
        archives.push(bytes);
    }
    let plant = archives.pop().expect("two FMUs");
    let controller = archives.pop().expect("two FMUs");
    let ssp = ssp::archive(controller, plant)?;
    let path = out_dir.join("ClosedLoop.ssp");
    std::fs::write(&path, ssp).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

/// One line of the documentation's platform list.
fn platform_note(binary: &[u8], b: &Built) -> String {
    match (b.platform, b.builder) {
        (Platform::Linux64, Linux64Builder::Zigbuild) => format!(
            "<code>linux64</code>: x86_64 Linux with glibc {}.{} or newer (linked with cargo-zigbuild against glibc {}.{}; needs libc, libm, libdl, libpthread and the dynamic loader only).",
            platforms::GLIBC_FLOOR.0,
            platforms::GLIBC_FLOOR.1,
            platforms::GLIBC_FLOOR.0,
            platforms::GLIBC_FLOOR.1
        ),
        (Platform::Linux64, Linux64Builder::Cargo) => {
            let glibc = platforms::newest_glibc(binary)
                .ok()
                .flatten()
                .map(|(a, b)| format!("{a}.{b}"))
                .unwrap_or_else(|| "?".into());
            format!(
                "<code>linux64</code>: x86_64 Linux with glibc {glibc} or newer (built with plain cargo on the build machine)."
            )
        }
        (Platform::Win64, _) => {
            let dlls = platforms::pe_imports(binary)
                .map(|i| i.into_iter().map(|(l, _)| l).collect::<Vec<_>>().join(", "))
                .unwrap_or_default();
            format!(
                "<code>win64</code>: x86_64 Windows 10 or newer (cross-compiled with MinGW-w64; imports only the system DLLs {dlls})."
            )
        }
    }
}

/// Every test: Rust (unit, integration, description drift), lints, and the Python suite.
pub fn test(root: &Path) -> Result<(), String> {
    build_default(root)?;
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
    interop_tests(root)?;
    let py = venv::ensure(root)?;
    run(
        Command::new(py)
            .current_dir(root)
            .args(["-m", "pytest", "-q", "tests/python"]),
        "pytest tests/python",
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
pub fn demo(root: &Path) -> Result<(), String> {
    build_default(root)?;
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
