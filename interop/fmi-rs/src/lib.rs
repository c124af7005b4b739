//! Nothing here: the importer test is `tests/fmi_crate.rs`.
