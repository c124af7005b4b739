//! The models shipped as FMUs. Safe Rust only: each model is a struct that implements
//! [`crate::core::Model`]; the FMI layer does everything else.
#![forbid(unsafe_code)]

pub mod controller;
/// The elementary functions of the law and the plant: one source, the law crate's.
pub use hoverload_law::math;
pub mod plant;
pub mod probe;
