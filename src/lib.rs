//! Hoverload: a learning-rate sliding-mode altitude controller (and, later, a quadrotor plant) as
//! FMI 2.0 Co-Simulation models.
//!
//! * [`fmi2`] is the generic FMI layer: a model implements the safe [`fmi2::Model`] trait and
//!   [`export_fmi2!`] turns it into the 34 C functions of the standard. Only `fmi2::abi` contains
//!   `unsafe` code.
//! * [`models`] holds the models themselves: plain structs and functions, no FFI.
#![deny(unsafe_op_in_unsafe_fn)]

pub mod fmi2;
pub mod models;
