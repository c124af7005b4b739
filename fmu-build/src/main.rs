//! `cargo fmu <command>`: see `fmu_build::commands`.

use fmu_build::commands;
use std::process::ExitCode;

const USAGE: &str = "usage: cargo fmu <command>

commands:
  build [OPTIONS]               set up .venv, build the FMUs in release and write
                                target/fmu/<model>.fmu (FMI 2.0), target/fmu/fmi3/<model>.fmu
                                (FMI 3.0), target/fmu/ClosedLoop.ssp and ClosedLoopME.ssp
  describe                      regenerate modelDescription/[fmi3/]<model>.xml and the README's
                                tables from the variable tables, and the law's C header
                                law-c/include/hoverload_law.h (cbindgen)
  test [OPTIONS]                build, then run every test (Rust, lints, Python)
  demo [OPTIONS]                build, fly the scenarios and write the report to out/
  firmware                      build firmware/ (closed loop L14 with hoverload-law) for
                                qemu-system-arm's MPS2 AN500 (Cortex-M7) and AN386 (Cortex-M4F)
                                boards, print each footprint, run both; the last line is the
                                M4F's L14 hash (fails if the boards' hashes differ)
  probe-fmu                     package the Probe test fixture as target/fmu/test/Probe.fmu
                                (not shipped; the trivial FMU of `python -m hoverload bench`)

OPTIONS of build, test and demo:
  --platforms LIST              linux64 and any of win64, aarch64-linux, darwin64,
                                aarch64-darwin, comma-separated (default: linux64, plus each
                                other platform whose toolchain is installed: win64 MinGW-w64
                                and its Rust target, the others their Rust target); a listed
                                platform whose tools are missing is an error naming them
  --fmi 2|3                     only the FMUs of that FMI version (default both; the SSP
                                comes with FMI 2.0)
  --native                      build linux64 with plain cargo against this machine's glibc
                                instead of cargo-zigbuild against glibc 2.17 (without it, a
                                build that cannot reach glibc 2.17 fails); the FMU's
                                documentation and description then name the glibc it needs";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = commands::root();
    let result = match args.first().map(String::as_str) {
        Some(verb @ ("build" | "test" | "demo")) => {
            let opts = match commands::BuildOptions::parse(&args[1..]) {
                Ok(o) => o,
                Err(e) => {
                    eprintln!("cargo fmu {verb}: {e}\n\n{USAGE}");
                    return ExitCode::from(2);
                }
            };
            match verb {
                "build" => commands::build(&root, &opts),
                "test" => commands::test(&root, &opts),
                _ => commands::demo(&root, &opts),
            }
        }
        Some("describe") => commands::describe(&root),
        Some("firmware") => fmu_build::firmware::command(&root),
        Some("probe-fmu") => {
            fmu_build::probe_fmu::write(&root).map(|p| println!("wrote {}", p.display()))
        }
        Some("-h") | Some("--help") | Some("help") => {
            println!("{USAGE}");
            return ExitCode::SUCCESS;
        }
        other => {
            eprintln!("unknown command {other:?}\n\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("cargo fmu: {e}");
            ExitCode::FAILURE
        }
    }
}
