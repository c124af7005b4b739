//! fmu-build: the project's build driver (`cargo fmu ...`). It generates each model's
//! `modelDescription.xml` from its variable table, builds the binaries, checks their exports,
//! writes the documentation (figures, licenses, icon) and packages reproducible `.fmu` archives
//! for linux64 and win64 and the SSP of the closed loop; it also runs the test
//! suite and the demo.

pub mod assemble;
pub mod commands;
pub mod compile;
pub mod description;
pub mod description3;
pub mod docs;
pub mod engine;
pub mod figures;
pub mod firmware;
pub mod fmus;
pub mod licenses;
pub mod package;
pub mod platforms;
pub mod probe_fmu;
pub mod process;
pub mod ssp;
pub mod symbols;
pub mod units;
pub mod venv;
pub mod xml;
