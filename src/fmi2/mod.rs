//! The FMI 2.0 Co-Simulation layer over the version-neutral [`crate::core`]: only what is
//! FMI 2.0's own.
//!
//! * [`functions`]: the 34 functions, listed once ([`Func`], [`FUNCTION_NAMES`], the exports).
//! * [`state_machine`]: the standard's states and which function is allowed in which.
//! * [`instance`]: [`Instance`], a thin instance over [`crate::core::Core`]: the state check,
//!   the state transitions, and the refusals logged under the function's name.
//! * [`snapshot`]: the core's FMU states with this layer's phase.
//! * [`abi`]: the C boundary (with [`crate::ffi`], the only `unsafe`) and the
//!   [`export_fmi2!`](crate::export_fmi2) macro.

pub mod abi;
pub mod functions;
pub mod instance;
pub mod snapshot;
pub mod state_machine;

pub use functions::{CS_FUNCTION_NAMES, FUNCTION_NAMES, Func, ME_FUNCTION_NAMES};
pub use instance::Instance;
pub use state_machine::Phase;

/// The FMI 2.0 names of the table's types (`BaseType` order): Enumerations are Integers.
pub const TYPE_NAMES: crate::core::variables::TypeNames =
    ["Real", "Integer", "Integer", "Boolean", "String"];
