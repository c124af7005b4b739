//! fmu-build: the project's build driver (`cargo fmu ...`). It generates each model's
//! `modelDescription.xml` from its variable table, builds the binaries, checks their exports,
//! writes the documentation and packages reproducible `.fmu` archives; it also runs the test
//! suite and the demo.

pub mod commands;
pub mod description;
pub mod docs;
pub mod fmus;
pub mod package;
pub mod symbols;
pub mod units;
pub mod venv;
