//! The altitude control law of Hoverload as plain, portable Rust: what a control engineer
//! verifies in co-simulation and what flies (issue 17). `#![no_std]`, no allocation, no FFI, no
//! FMI, no `unsafe`: the same source builds into the controller FMU (an adapter over
//! [`controller`]), the C API for a flight stack (crate `hoverload-law-c`) and bare-metal
//! firmware (`thumbv7em-none-eabihf`).
//!
//! * [`law`]: the LR-SMC law and its estimator (SPEC section 1 and 2.a-2.h), the super-twisting
//!   baseline (eq. 29), their parameters [`law::Params`].
//! * [`observer`]: the three-state Kalman observer of SPEC 2.i.
//! * [`controller`]: one sample in SPEC section 1's order (observer, law, the command's
//!   acceleration for the observer, the estimators), on a plain-data [`controller::State`].
//! * [`params`]: the parameters' ranges and consistency rules, with the messages the FMU logs.
//! * [`math`]: every elementary function the law and the plant evaluate (the pinned `libm`
//!   crate compiled in, never the platform's C library: the same bits everywhere).
#![no_std]
#![forbid(unsafe_code)]

#[cfg(test)]
extern crate std;

pub mod controller;
pub mod law;
pub mod math;
pub mod observer;
pub mod params;

pub use controller::{Outputs, State};
pub use law::{Inputs, Params};

#[cfg(test)]
mod tests;
