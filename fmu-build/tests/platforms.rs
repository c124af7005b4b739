//! The shipped binaries of each platform, read back from `target/fmu/stage/<id>/` (the files of
//! the `.fmu` archives): linux64 loads on glibc 2.17, win64 imports only Windows' own DLLs, both
//! export exactly the FMI 2.0 functions.
//!
//! A platform whose toolchain is not installed here is skipped with a note, unless
//! `HOVERLOAD_PLATFORMS=1` (set by `.ci/run`), which makes every platform and tool required.

use fmu_build::commands::BuildOptions;
use fmu_build::fmus::Fmi;
use fmu_build::platforms::{self, Linux64Builder, Platform};
use fmu_build::{assemble, commands, compile, fmus, symbols};
use object::Object;

fn required() -> bool {
    std::env::var("HOVERLOAD_PLATFORMS").as_deref() == Ok("1")
}

fn staged(fmi: Fmi, id: &str, platform: Platform) -> Option<Vec<u8>> {
    let path = assemble::stage_dir(&commands::root(), fmi, id).join(platform.archive_path(fmi, id));
    std::fs::read(path).ok()
}

#[test]
fn linux64_binaries_load_on_glibc_2_17_and_export_only_fmi() {
    let root = commands::root();
    let zig = platforms::zigbuild(&root);
    if let Err(why) = &zig {
        assert!(!required(), "HOVERLOAD_PLATFORMS=1 but {why}");
        eprintln!("skipped: the glibc 2.17 floor needs cargo-zigbuild ({why})");
        return;
    }
    for f in fmus::shipped() {
        let binary = staged(f.fmi, f.id, Platform::Linux64).unwrap_or_else(|| {
            panic!(
                "no staged linux64 binary of {}: run `cargo fmu build`",
                f.id
            )
        });
        // The shipped binary is the zigbuild one, not the plain cargo one the other tests load.
        let zig_out = platforms::built_binary(
            &root,
            f.fmi,
            Platform::Linux64,
            Linux64Builder::Zigbuild,
            f.id,
        );
        assert!(
            std::fs::read(&zig_out).ok().as_deref() == Some(binary.as_slice()),
            "{}: the packaged linux64 binary is not {} (stale build?)",
            f.id,
            zig_out.display()
        );
        symbols::check_exports(&binary, f.fmi, f.model_exchange).unwrap();
        assert_eq!(
            symbols::exported(&binary).unwrap().len(),
            symbols::functions(f.fmi, f.model_exchange).len()
        );
        let needs = platforms::elf_version_requirements(&binary).unwrap();
        assert!(!needs.is_empty(), "{}: no .gnu.version_r at all?", f.id);
        let newest = platforms::newest_glibc(&binary)
            .unwrap()
            .expect("some GLIBC_ version");
        eprintln!(
            "{}: .gnu.version_r {:?}; newest glibc {}.{}",
            f.id, needs, newest.0, newest.1
        );
        assert!(
            newest <= platforms::GLIBC_FLOOR,
            "{}: needs glibc {newest:?}",
            f.id
        );
        platforms::check_glibc_floor(&binary).unwrap_or_else(|e| panic!("{}: {e}", f.id));
        // Only old, ubiquitous libraries: no libgcc_s (zig links its unwinder statically).
        let needed: Vec<String> = needs.iter().map(|(l, _)| l.clone()).collect();
        for lib in &needed {
            assert!(
                [
                    "libc.so.6",
                    "libm.so.6",
                    "libdl.so.2",
                    "libpthread.so.0",
                    "ld-linux-x86-64.so.2"
                ]
                .contains(&lib.as_str()),
                "{}: versioned dependency on {lib}",
                f.id
            );
        }
    }
}

#[test]
fn glibc_check_reads_versions_and_rejects_newer_ones() {
    assert_eq!(platforms::glibc_version("GLIBC_2.17"), Some((2, 17)));
    assert_eq!(platforms::glibc_version("GLIBC_2.2.5"), Some((2, 2)));
    assert_eq!(platforms::glibc_version("GCC_3.0"), None);
    // This test executable is linked by plain cargo against the build machine's glibc.
    let me = std::fs::read(std::env::current_exe().unwrap()).unwrap();
    let newest = platforms::newest_glibc(&me)
        .unwrap()
        .expect("a glibc version");
    if newest > platforms::GLIBC_FLOOR {
        let err = platforms::check_glibc_floor(&me).unwrap_err();
        assert!(
            err.contains(&format!("GLIBC_{}.{}", newest.0, newest.1)),
            "{err}"
        );
    } else {
        eprintln!("note: this machine's glibc is old enough that a plain build meets the floor");
    }
}

#[test]
fn win64_dlls_import_only_system_dlls_and_export_only_fmi() {
    if let Err(why) = platforms::win64_toolchain() {
        assert!(!required(), "HOVERLOAD_PLATFORMS=1 but {why}");
        eprintln!("skipped: {why}");
        return;
    }
    let root = commands::root();
    for f in fmus::shipped() {
        let binary = staged(f.fmi, f.id, Platform::Win64).unwrap_or_else(|| {
            panic!(
                "no binaries/win64/{}.dll in the staged FMU although the win64 toolchain is installed: run `cargo fmu build`",
                f.id
            )
        });
        let built =
            platforms::built_binary(&root, f.fmi, Platform::Win64, Linux64Builder::Cargo, f.id);
        assert!(
            std::fs::read(&built).ok().as_deref() == Some(binary.as_slice()),
            "{}: the packaged DLL is not {}",
            f.id,
            built.display()
        );
        symbols::check_exports(&binary, f.fmi, f.model_exchange).unwrap();
        assert_eq!(
            symbols::exported(&binary).unwrap().len(),
            symbols::functions(f.fmi, f.model_exchange).len()
        );
        let imports = platforms::pe_imports(&binary).unwrap();
        for (dll, functions) in &imports {
            eprintln!("{}.dll imports from {dll}: {}", f.id, functions.join(" "));
        }
        platforms::check_win64_imports(&binary).unwrap_or_else(|e| panic!("{}: {e}", f.id));
        // Exactly what Rust 1.95's std and the MinGW-w64 startup code pull in today (see
        // WIN64_ALLOWED_IMPORTS for why each is a system DLL). A change here is a decision:
        // update this list and the README's Platforms section together.
        let mut dlls: Vec<String> = imports
            .iter()
            .map(|(l, _)| l.to_ascii_lowercase())
            .collect();
        dlls.sort();
        assert_eq!(
            dlls,
            [
                "api-ms-win-core-synch-l1-2-0.dll",
                "kernel32.dll",
                "msvcrt.dll",
                "ntdll.dll"
            ],
            "{}",
            f.id
        );
    }
}

#[test]
fn no_shipped_binary_imports_the_c_librarys_math() {
    // Issue 17: the law's and the plant's sin, cos, exp, pow, ... are compiled in
    // (law/src/math.rs), so a platform's libm cannot change a bit. Every staged binary of
    // every platform built here.
    let mut checked = 0;
    for f in fmus::shipped() {
        for platform in Platform::ALL {
            let Some(binary) = staged(f.fmi, f.id, platform) else {
                continue;
            };
            let imports = platforms::imported_functions(&binary).unwrap();
            assert!(
                !imports.is_empty(),
                "{} {}: no imports read",
                f.id,
                platform.name()
            );
            platforms::check_no_c_math(&binary)
                .unwrap_or_else(|e| panic!("{} {}: {e}", f.id, platform.name()));
            checked += 1;
        }
    }
    assert!(
        checked >= fmus::shipped().len(),
        "run `cargo fmu build` first"
    );
    // The filter itself: the functions and their float / long double variants, nothing else.
    let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    assert_eq!(
        platforms::c_math_among(&names(&[
            "sin", "powf", "expm1l", "_hypot", "malloc", "ceil", "sqrt", "fmodf", "memset"
        ])),
        names(&["sin", "powf", "expm1l", "_hypot"])
    );
}

#[test]
fn pe_import_check_knows_system_dlls_from_runtime_dlls() {
    for ok in [
        "KERNEL32.dll",
        "msvcrt.dll",
        "ntdll.dll",
        "api-ms-win-core-synch-l1-2-0.dll",
        "bcryptprimitives.dll",
        "WS2_32.dll",
    ] {
        assert!(platforms::is_allowed_win64_import(ok), "{ok}");
    }
    for bad in [
        "libgcc_s_seh-1.dll",
        "libwinpthread-1.dll",
        "libstdc++-6.dll",
        "vcruntime140.dll",
    ] {
        assert!(!platforms::is_allowed_win64_import(bad), "{bad}");
    }
    // An ELF file is no PE binary.
    let me = std::fs::read(std::env::current_exe().unwrap()).unwrap();
    assert!(platforms::pe_imports(&me).is_err());
}

#[test]
fn platform_requests_name_what_is_missing() {
    // Nothing installed: both pieces named, with how to get them.
    let empty = std::env::temp_dir().join("hoverload-no-sysroot");
    let missing = platforms::win64_missing(Some(&empty), std::ffi::OsStr::new(""));
    assert_eq!(missing.len(), 2, "{missing:?}");
    assert!(
        missing[0].contains("rustup target add x86_64-pc-windows-gnu"),
        "{missing:?}"
    );
    assert!(missing[1].contains("x86_64-w64-mingw32-gcc"), "{missing:?}");
    assert!(
        missing[1].contains("apt-get install gcc-mingw-w64-x86-64"),
        "{missing:?}"
    );
    // The real toolchain: nothing missing exactly when win64_toolchain() is Ok.
    let here = platforms::win64_missing(
        platforms::rust_sysroot().as_deref(),
        &std::env::var_os("PATH").unwrap_or_default(),
    );
    assert_eq!(here.is_empty(), platforms::win64_toolchain().is_ok());
    let err = BuildOptions::parse(&["--platforms".into(), "linux64,mac64".into()]).unwrap_err();
    assert!(err.contains("unknown platform \"mac64\""), "{err}");
    let both = [Platform::Linux64, Platform::Win64];
    let err = compile::plan(
        Some(&[Platform::Win64]),
        true,
        Err("no zig".into()),
        Ok(()),
        &|_| Ok(()),
        vec![Fmi::V2],
    )
    .unwrap_err();
    assert!(err.contains("linux64 is always built"), "{err}");
    if let Err(why) = platforms::win64_toolchain() {
        let err = compile::plan(
            Some(&both),
            true,
            Err("no zig".into()),
            platforms::win64_toolchain(),
            &|_| Ok(()),
            vec![Fmi::V2],
        )
        .unwrap_err();
        assert_eq!(err, why);
        assert!(
            err.contains("rustup target add x86_64-pc-windows-gnu")
                || err.contains("gcc-mingw-w64-x86-64"),
            "{err}"
        );
    }
}

#[test]
fn a_build_that_cannot_reach_the_glibc_floor_fails_unless_native() {
    // No cargo-zigbuild anywhere: an empty root (no .venv) and an empty PATH.
    let nowhere = std::env::temp_dir().join(format!("hoverload-no-venv-{}", std::process::id()));
    let why = platforms::zigbuild_in(&nowhere, std::ffi::OsStr::new("")).unwrap_err();
    assert!(why.contains("cargo-zigbuild not found"), "{why}");
    let err = compile::plan(
        Some(&[Platform::Linux64]),
        false,
        Err(why.clone()),
        Ok(()),
        &|_| Ok(()),
        vec![Fmi::V2],
    )
    .unwrap_err();
    assert!(err.contains("glibc >= 2.17"), "{err}");
    assert!(err.contains(&why), "names what is missing: {err}");
    assert!(err.contains("--native"), "names the way out: {err}");
    // A zig that cannot run is named as well.
    let fake = nowhere.join(".venv/bin");
    std::fs::create_dir_all(&fake).unwrap();
    std::fs::write(fake.join("cargo-zigbuild"), "#!/bin/sh\nexit 1\n").unwrap();
    let why = platforms::zigbuild_in(&nowhere, std::ffi::OsStr::new("")).unwrap_err();
    assert!(why.contains("no zig"), "{why}");
    let _ = std::fs::remove_dir_all(&nowhere);
    // With --native the same machine plans a plain cargo build.
    let plan = compile::plan(
        Some(&[Platform::Linux64]),
        true,
        Err(why),
        Ok(()),
        &|_| Ok(()),
        vec![Fmi::V2],
    )
    .unwrap();
    assert!(matches!(plan.linux64, compile::Linux64::Native) && !plan.win64);
    // And the options parse as the README writes them.
    let o =
        BuildOptions::parse(&["--native".into(), "--platforms".into(), "linux64".into()]).unwrap();
    assert!(o.native && o.platforms == Some(vec![Platform::Linux64]));
    assert!(BuildOptions::parse(&["--nativ".into()]).is_err());
}

#[test]
fn aarch64_linux_and_darwin_binaries_export_only_fmi_and_import_only_the_system() {
    // Issue 17: cross-linked by cargo-zigbuild when their Rust target is installed (.ci/run
    // installs them). aarch64-linux also runs L14 under qemu-user (cosim_driver.rs); the darwin
    // ones are only built and checked here.
    let sysroot = platforms::rust_sysroot();
    for p in Platform::ZIG_CROSS {
        if let Err(why) = platforms::zig_cross_toolchain(p, sysroot.as_deref()) {
            assert!(!required(), "HOVERLOAD_PLATFORMS=1 but {why}");
            eprintln!("skipped: {why}");
            continue;
        }
        for f in fmus::shipped() {
            let binary = staged(f.fmi, f.id, p).unwrap_or_else(|| {
                panic!(
                    "no {} in the staged FMU {} although the Rust target {} is installed: run `cargo fmu build`",
                    p.archive_path(f.fmi, f.id),
                    f.id,
                    p.triple()
                )
            });
            let exported = symbols::exported(&binary).unwrap();
            if p.is_darwin() {
                // The standard's functions and only the listed linker/runtime extras.
                let extra: Vec<&String> = exported
                    .iter()
                    .filter(|n| !symbols::functions(f.fmi, f.model_exchange).contains(&n.as_str()))
                    .collect();
                eprintln!(
                    "{} {}: exports besides the standard's: {extra:?}",
                    f.id,
                    p.name()
                );
                assert!(
                    extra.iter().all(|n| symbols::is_darwin_extra_export(n)),
                    "{extra:?}"
                );
                assert!(extra.len() <= symbols::DARWIN_EXTRA_EXPORTS.len());
                symbols::check_exports_besides(
                    &binary,
                    f.fmi,
                    f.model_exchange,
                    symbols::is_darwin_extra_export,
                )
                .unwrap_or_else(|e| panic!("{} {}: {e}", f.id, p.name()));
            } else {
                symbols::check_exports(&binary, f.fmi, f.model_exchange)
                    .unwrap_or_else(|e| panic!("{} {}: {e}", f.id, p.name()));
                assert_eq!(
                    exported.len(),
                    symbols::functions(f.fmi, f.model_exchange).len()
                );
            }
            platforms::check_binary(
                &binary,
                f.fmi,
                f.model_exchange,
                p,
                Linux64Builder::Zigbuild,
            )
            .unwrap_or_else(|e| panic!("{} {}: {e}", f.id, p.name()));
            let file = object::File::parse(&*binary).unwrap();
            if p.is_linux() {
                assert_eq!(file.architecture(), object::Architecture::Aarch64);
                let needs = platforms::elf_version_requirements(&binary).unwrap();
                for (lib, _) in &needs {
                    assert!(
                        [
                            "libc.so.6",
                            "libm.so.6",
                            "libdl.so.2",
                            "libpthread.so.0",
                            "ld-linux-aarch64.so.1"
                        ]
                        .contains(&lib.as_str()),
                        "{} {}: versioned dependency on {lib}",
                        f.id,
                        p.name()
                    );
                }
                let newest = platforms::newest_glibc(&binary)
                    .unwrap()
                    .expect("a GLIBC_ version");
                eprintln!(
                    "{} {}: newest glibc {}.{}",
                    f.id,
                    p.name(),
                    newest.0,
                    newest.1
                );
                assert!(newest <= platforms::GLIBC_FLOOR);
            } else {
                let arch = if p == Platform::Darwin64 {
                    object::Architecture::X86_64
                } else {
                    object::Architecture::Aarch64
                };
                assert_eq!(file.architecture(), arch, "{} {}", f.id, p.name());
                let dylibs = platforms::macho_dylibs(&binary).unwrap();
                eprintln!("{} {}: loads {dylibs:?}", f.id, p.name());
                assert!(dylibs.iter().any(|d| d == "/usr/lib/libSystem.B.dylib"));
                platforms::check_darwin_imports(&binary).unwrap();
            }
        }
    }
}
