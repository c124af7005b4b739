//! What `cargo fmu build` compiles, and with which tool: the [`Plan`] (linux64 through
//! cargo-zigbuild to the glibc 2.17 floor, or natively when asked; win64 when asked or when its
//! toolchain is there; aarch64-linux (glibc 2.17 too), darwin64 and aarch64-darwin through
//! cargo-zigbuild when asked or when their Rust targets are installed) and the cargo runs that carry it out, one per target triple for both
//! FMI versions.

use crate::fmus::{self, Fmi};
use crate::platforms::{self, Linux64Builder, Platform, Zigbuild};
use crate::process;
use std::path::{Path, PathBuf};
use std::process::Command;

/// How linux64 is built.
#[derive(Debug, Clone)]
pub enum Linux64 {
    /// cargo-zigbuild against the glibc 2.17 stubs: the binaries load on glibc >= 2.17.
    Zig(Zigbuild),
    /// Plain cargo (`--native`): the binaries need the glibc of this machine.
    Native,
}

/// What one `cargo fmu build` compiles.
#[derive(Debug, Clone)]
pub struct Plan {
    pub linux64: Linux64,
    pub win64: bool,
    /// The platforms cargo-zigbuild cross-links (of [`Platform::ZIG_CROSS`]), with the
    /// cargo-zigbuild that does it.
    pub cross: Vec<Platform>,
    pub cross_zig: Option<Zigbuild>,
    /// The FMI versions to build (each FMU of each version).
    pub versions: Vec<Fmi>,
}

/// One binary folder to ship from: the platform and the tool that built it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Built {
    pub platform: Platform,
    pub builder: Linux64Builder,
}

impl Built {
    /// The cdylib of model `id`, FMI version `fmi`.
    pub fn binary(&self, root: &Path, fmi: Fmi, id: &str) -> PathBuf {
        platforms::built_binary(root, fmi, self.platform, self.builder, id)
    }
}

/// Why linux64 cannot reach the glibc floor, and the two ways out.
pub fn floor_unreachable(why: &str) -> String {
    format!(
        "linux64 cannot be built for glibc >= {}.{}: {why}. `cargo fmu build` installs cargo-zigbuild and ziglang into .venv from python/requirements.txt before it builds; if that did not give a working zig, repair .venv (rm -rf .venv and build again) or install cargo-zigbuild and zig on PATH — or pass --native to build linux64 with plain cargo against this machine's glibc (the FMU's documentation and description then name the glibc it needs)",
        platforms::GLIBC_FLOOR.0,
        platforms::GLIBC_FLOOR.1
    )
}

/// The plan for `--platforms` (`None`: linux64, plus win64 and each of
/// [`Platform::ZIG_CROSS`] when its toolchain is installed) and `--native`, given where
/// cargo-zigbuild is looked for (`zigbuild`, the result of [`platforms::zigbuild`]) and whether
/// each zig-linked platform's Rust target is there (`zig_cross`, e.g.
/// [`platforms::zig_cross_toolchain`]). A missing tool for an asked-for platform is an error
/// naming it.
pub fn plan(
    platforms: Option<&[Platform]>,
    native: bool,
    zigbuild: Result<Zigbuild, String>,
    win64_toolchain: Result<(), String>,
    zig_cross: &dyn Fn(Platform) -> Result<(), String>,
    versions: Vec<Fmi>,
) -> Result<Plan, String> {
    let mut cross = Vec::new();
    for p in Platform::ZIG_CROSS {
        let asked = platforms.is_some_and(|list| list.contains(&p));
        let ready = zigbuild
            .as_ref()
            .map_err(|why| format!("{} needs cargo-zigbuild: {why}", p.name()))
            .and_then(|_| zig_cross(p));
        match (platforms.is_none(), asked, ready) {
            (true, _, Ok(())) | (false, true, Ok(())) => cross.push(p),
            (false, true, Err(why)) => return Err(why),
            (true, _, Err(why)) => eprintln!("fmu-build: note: no {} binaries: {why}", p.name()),
            (false, false, _) => {}
        }
    }
    let cross_zig = if cross.is_empty() {
        None
    } else {
        zigbuild.as_ref().ok().cloned()
    };
    let win64 = match platforms {
        None => match win64_toolchain {
            Ok(()) => true,
            Err(why) => {
                eprintln!("fmu-build: note: no win64 binaries: {why}");
                false
            }
        },
        Some(list) => {
            if !list.contains(&Platform::Linux64) {
                return Err("linux64 is always built (the tests and the Python harness load it): use --platforms linux64 or e.g. linux64,win64,aarch64-linux".into());
            }
            if list.contains(&Platform::Win64) {
                win64_toolchain?;
                true
            } else {
                false
            }
        }
    };
    let linux64 = if native {
        Linux64::Native
    } else {
        Linux64::Zig(zigbuild.map_err(|why| floor_unreachable(&why))?)
    };
    Ok(Plan {
        linux64,
        win64,
        cross,
        cross_zig,
        versions,
    })
}

/// `<base> --release --quiet [--target T] --package P...` in `root`, into the workspace's target
/// directory; the one way fmu-build runs a release build. `what` says what it builds, for the
/// timing line.
pub fn cargo_release(
    root: &Path,
    mut base: Command,
    target: Option<&str>,
    packages: &[&str],
    what: &str,
) -> Result<(), String> {
    base.current_dir(root)
        .env("CARGO_TARGET_DIR", platforms::target_dir(root))
        .args(["--release", "--quiet"]);
    if let Some(t) = target {
        base.args(["--target", t]);
    }
    for p in packages {
        base.args(["--package", p]);
    }
    let shown = format!(
        "{} --release{} ({what}: {} packages)",
        std::path::Path::new(base.get_program())
            .file_name()
            .unwrap_or_default()
            .to_string_lossy(),
        target.map(|t| format!(" --target {t}")).unwrap_or_default(),
        packages.len()
    );
    process::run(&mut base, &shown)
}

fn cargo_build() -> Command {
    let mut c = process::cargo();
    c.arg("build");
    c
}

/// The packages of one build: every FMU of `versions`, and with `fixtures` the Probe fixture of
/// each version.
pub fn packages(versions: &[Fmi], fixtures: bool) -> Vec<&'static str> {
    let mut p = Vec::new();
    for &fmi in versions {
        p.extend(fmus::of(fmi).iter().map(|f| f.package));
        if fixtures {
            p.push(fmus::probe_package(fmi));
        }
    }
    p
}

/// What `compile` builds besides the shipped binaries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Extras {
    /// Nothing: `cargo fmu build` and `demo`.
    None,
    /// What the tests load (`cargo fmu test`): the Probe fixture on every planned platform and
    /// the plain cargo linux64 build in `target/release` (the C-ABI tests, the benches and
    /// the Python memory test load it; `fmu-build/tests/cosim_driver.rs` checks that the
    /// shipped zigbuild binaries fly S2 bit for bit like it).
    Tests,
}

/// Carry out `plan`: one cargo run per target triple, every FMI version and FMU in it (the
/// FMI 3.0 cdylibs have their own file names, [`fmus::lib_name`], so the dependencies are
/// compiled once and the cdylibs link in parallel): linux64 through cargo-zigbuild (plain
/// cargo with `--native`), win64 when planned, and the `extras`. Returns the binary folders
/// to ship from.
pub fn compile(root: &Path, plan: &Plan, extras: Extras) -> Result<Vec<Built>, String> {
    let fixtures = extras == Extras::Tests;
    let pk = packages(&plan.versions, fixtures);
    let what = if fixtures {
        "the FMUs and the Probe fixture"
    } else {
        "the FMUs"
    };
    match &plan.linux64 {
        Linux64::Zig(zig) => {
            let target = Platform::Linux64.zig_target();
            cargo_release(root, zig.command(), Some(&target), &pk, what)?;
            if fixtures {
                cargo_release(root, cargo_build(), None, &pk, "what the C-ABI tests load")?;
            }
        }
        Linux64::Native => cargo_release(root, cargo_build(), None, &pk, what)?,
    }
    if plan.win64 {
        cargo_release(
            root,
            cargo_build(),
            Some(platforms::WIN64_TRIPLE),
            &pk,
            what,
        )?;
    }
    if let Some(zig) = &plan.cross_zig {
        for p in &plan.cross {
            cargo_release(root, zig.command(), Some(&p.zig_target()), &pk, what)?;
        }
    }
    let mut built = vec![Built {
        platform: Platform::Linux64,
        builder: match plan.linux64 {
            Linux64::Zig(_) => Linux64Builder::Zigbuild,
            Linux64::Native => Linux64Builder::Cargo,
        },
    }];
    if plan.win64 {
        built.push(Built {
            platform: Platform::Win64,
            builder: Linux64Builder::Cargo,
        });
    }
    built.extend(plan.cross.iter().map(|&platform| Built {
        platform,
        builder: Linux64Builder::Zigbuild,
    }));
    Ok(built)
}
