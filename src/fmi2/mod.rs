//! The FMI 2.0 Co-Simulation layer, generic over any [`Model`].
//!
//! * [`variables`]: the variable table type that is the single source of truth for a model's
//!   interface (drives get/set dispatch here and `modelDescription.xml` in `fmu-build`).
//! * [`model`]: the small safe trait a model implements.
//! * [`state_machine`]: the standard's states and which function is allowed in which.
//! * [`instance`]: one FMU instance in safe Rust (state checks, get/set rules, stepping, logging).
//! * [`snapshot`]: FMU states in memory and their versioned, checksummed byte format.
//! * [`abi`]: the only `unsafe` module: the C boundary and the [`export_fmi2!`](crate::export_fmi2) macro.

pub mod abi;
pub mod instance;
pub mod logging;
pub mod model;
pub mod snapshot;
pub mod state_machine;
pub mod status;
pub mod variables;

pub use instance::Instance;
pub use logging::{Category, LogSink};
pub use model::{Model, ModelInfo, StepContext, StepOutcome};
pub use status::Status;
pub use variables::{Causality, EnumType, Kind, Variability, Variable};
