//! `cargo fmu <command>`: see `fmu_build::commands`.

use fmu_build::commands;
use std::process::ExitCode;

const USAGE: &str = "usage: cargo fmu <command>

commands:
  build [--platforms linux64]   build the FMUs in release and write target/fmu/<model>.fmu
  describe                      regenerate modelDescription/<model>.xml from the variable tables
  test                          build, then run every test (Rust, lints, Python)
  demo                          build, fly the scenarios and write the report to out/";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = commands::root();
    let result = match args.first().map(String::as_str) {
        Some("build") => {
            let platforms = match args.iter().position(|a| a == "--platforms") {
                Some(i) => match args.get(i + 1) {
                    Some(list) => list.split(',').map(str::to_owned).collect(),
                    None => {
                        eprintln!("--platforms needs a list, e.g. --platforms linux64");
                        return ExitCode::from(2);
                    }
                },
                None => vec!["linux64".to_owned()],
            };
            commands::build(&root, &platforms)
        }
        Some("describe") => commands::describe(&root),
        Some("test") => commands::test(&root),
        Some("demo") => commands::demo(&root),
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
