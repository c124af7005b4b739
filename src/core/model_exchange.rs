//! The Model Exchange capability of a model, version-neutral: what a model implements so that
//! both FMI layers can offer it as Model Exchange beside Co-Simulation (continuous states, their
//! derivatives, event indicators, time events, the discrete update of Event Mode). The layers
//! keep the state machines (`fmi2::state_machine`, `fmi3::state_machine`); the model description
//! generator (`fmu-build`) writes `<ModelExchange>`, the `derivative` attributes and the
//! `<ModelStructure>` lists from [`MeDescription`].
#![forbid(unsafe_code)]

use crate::core::Model;
use crate::core::model::StepContext;

/// Which table variables are the continuous states, their derivatives and the event
/// indicators (by name; `fmu-build` checks each name against the table).
#[derive(Debug, Clone, Copy)]
pub struct MeDescription {
    /// `(state, derivative)` pairs in the order of the state vector.
    pub states: &'static [(&'static str, &'static str)],
    /// The variables holding the event indicators, in the order of the indicator vector
    /// (FMI 3.0 lists them as `<EventIndicator>`; FMI 2.0 only counts them).
    pub event_indicators: &'static [&'static str],
    /// The states an event may re-initialize (`reinit="true"`).
    pub reinit: &'static [&'static str],
}

/// What the discrete update of Event Mode reports (`fmi2NewDiscreteStates`' `fmi2EventInfo`,
/// `fmi3UpdateDiscreteStates`' output arguments).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventUpdate {
    /// Another update at the same instant is needed (super-dense time).
    pub discrete_states_need_update: bool,
    pub terminate_simulation: bool,
    pub nominals_changed: bool,
    /// A continuous state was re-initialized (the integrator must restart from the new values).
    pub values_changed: bool,
    /// The next time event, if any.
    pub next_event_time: Option<f64>,
}

/// A model that can be integrated by the importer (Model Exchange). The Co-Simulation step of
/// the same model integrates these same equations internally.
pub trait ModelExchange: Model {
    /// The states, derivatives and event indicators.
    const ME: MeDescription;
    /// Number of continuous states (`nx`).
    const NX: usize = Self::ME.states.len();
    /// Number of event indicators (`nz`).
    const NZ: usize = Self::ME.event_indicators.len();

    /// The continuous state vector, `x.len() == NX`.
    fn continuous_states(&self, x: &mut [f64]);
    /// Take a new continuous state vector (every value finite; checked by the core).
    fn set_continuous_states(&mut self, x: &[f64]);
    /// Typical magnitudes of the states (the importer's absolute tolerances scale with them).
    fn nominals(&self, out: &mut [f64]);
    /// The state derivatives at `time` with the current inputs and discrete states.
    fn derivatives(&self, time: f64, dx: &mut [f64]);
    /// The event indicators at `time`: an event is due where one changes sign.
    fn event_indicators(&self, time: f64, z: &mut [f64]);
    /// Recompute the outputs (and every other calculated variable) from the states at `time`:
    /// called before a value is read after the time, the states or the inputs changed.
    fn refresh(&mut self, time: f64);
    /// The discrete update at `time` in Event Mode (also the first one after initialization):
    /// time events due, state events (the sign of the indicators), re-initialized states.
    fn update_discrete_states(&mut self, time: f64, ctx: &mut StepContext<'_>) -> EventUpdate;
}
