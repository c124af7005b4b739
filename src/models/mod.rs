//! The models shipped as FMUs. Safe Rust only: each model is a struct that implements
//! [`crate::core::Model`]; the FMI layer does everything else.
#![forbid(unsafe_code)]

pub mod controller;
pub mod math;
pub mod plant;
pub mod probe;
