//! `cargo fmu <command>`: see `fmu_build::commands`.

use fmu_build::commands;
use std::process::ExitCode;

const USAGE: &str = "usage: cargo fmu <command>

commands:
  build [--platforms LIST]      build the FMUs in release and write target/fmu/<model>.fmu and
                                target/fmu/ClosedLoop.ssp; LIST: linux64 or linux64,win64
                                (default: linux64, plus win64 when its toolchain is installed)
  describe                      regenerate modelDescription/<model>.xml from the variable tables
  test                          build, then run every test (Rust, lints, Python)
  demo                          build, fly the scenarios and write the report to out/
  probe-fmu                     package the Probe test fixture as target/fmu/test/Probe.fmu
                                (not shipped; the trivial FMU of `python -m hoverload bench`)";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = commands::root();
    let result = match args.first().map(String::as_str) {
        Some("build") => match args.iter().position(|a| a == "--platforms") {
            Some(i) => match args.get(i + 1) {
                Some(list) => {
                    let platforms: Vec<String> = list.split(',').map(str::to_owned).collect();
                    commands::build(&root, &platforms)
                }
                None => {
                    eprintln!("--platforms needs a list, e.g. --platforms linux64,win64");
                    return ExitCode::from(2);
                }
            },
            None => commands::build_default(&root),
        },
        Some("describe") => commands::describe(&root),
        Some("test") => commands::test(&root),
        Some("demo") => commands::demo(&root),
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
