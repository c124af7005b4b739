//! The Probe FMU binary: a test fixture of the FMI layer (not shipped).
#![allow(non_snake_case)]
hoverload::export_fmi2!(hoverload::models::probe::Probe);
