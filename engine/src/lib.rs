//! Hoverload's native co-simulation engine: the master of `python/src/hoverload/master.py` in
//! Rust, flying the shipped FMUs through their C ABI as any importer does.
//!
//! - [`abi`]: the FMU binary loaded with `libloading`, its FMI 2.0 / 3.0 Co-Simulation functions,
//!   one instance and its log (the only module with `unsafe`);
//! - [`closed_loop`]: the Gauss-Seidel communication steps on a row laid out as the record, and
//!   the benchmark's floor (the same FMU calls with nothing of the master around them).
//!
//! The Python side (`hoverload.engine.native`, through the PyO3 module of `engine/python`) plans
//! the flight exactly as the fmpy engine does (grid, parameters, reference, noise drawn by numpy),
//! reads the model descriptions, initialises both FMUs call by call and flies chunk by chunk
//! between its divergence watch and progress, so the two engines' records are the same bit for bit.
#![deny(unsafe_code)]

#[allow(unsafe_code)]
pub mod abi;
pub mod closed_loop;
pub mod csv;

pub use abi::{Instance, Library, LogLine, Version};
pub use closed_loop::{Call, Failure, Port, Schedule, Scratch, Who, Wiring};
