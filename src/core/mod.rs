//! The version-neutral core below both FMI layers: everything about an FMU that FMI 2.0 and
//! FMI 3.0 share. No FFI; state machines and function names only as a [`layer::Layer`]
//! supplies them.
//!
//! * [`variables`]: the variable table, the single source of truth for a model's interface
//!   (drives get/set dispatch here and both `modelDescription.xml` files in `fmu-build`).
//! * [`model`]: the small safe trait a model implements, and its [`ModelInfo`].
//! * [`model_exchange`]: what a model adds to be offered as Model Exchange too
//!   ([`ModelExchange`]: states, derivatives, event indicators, the discrete update).
//! * [`instance`]: [`Core`], one instance's model, time, logging, get/set rules, stepping and
//!   FMU states; refusals are a version-free [`Refusal`].
//! * [`layer`]: the instance glue both layers share ([`layer::LayerInstance`]) over the
//!   [`layer::Layer`] trait each version implements (its functions, states, state table).
//! * [`snapshot`]: FMU states in memory and their versioned, checksummed byte format.
//! * [`logging`]: log categories, filter, sink, `%`-escaping.
//! * [`capabilities`]: the `<CoSimulation>` flags of each version, stated once.
//! * [`status`]: the status values both versions share.
#![forbid(unsafe_code)]

pub mod capabilities;
pub mod instance;
pub mod layer;
pub mod logging;
pub mod model;
pub mod model_exchange;
pub mod snapshot;
pub mod status;
pub mod variables;

pub use instance::{Core, CoreResult, Refusal};
pub use logging::{Category, LogSink};
pub use model::{DefaultExperiment, Model, ModelInfo, StepContext, StepOutcome};
pub use model_exchange::{EventUpdate, MeDescription, ModelExchange};
pub use snapshot::{LayerPhase, Snapshot};
pub use status::Status;
pub use variables::{Causality, EnumType, Kind, Variability, Variable};

/// The value reference of the independent variable `time` in a version that declares one
/// (FMI 3.0): the first after the table's rows, so every table variable keeps its value
/// reference in both versions.
pub fn time_value_reference<M: Model>() -> u32 {
    M::variables().len() as u32
}
