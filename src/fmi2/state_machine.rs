//! The FMI 2.0 state machines: the states of the standard and, for each of the 44 functions,
//! the states it may be called in (the standard's state tables of Co-Simulation, section 4.2.4,
//! and Model Exchange, section 3.2.3: a Co-Simulation instance never enters eventMode or
//! continuousTimeMode, a Model Exchange instance never stepComplete..stepCanceled). The
//! one place the FMI 2.0 layer decides whether a call is legal ([`Func::allowed`], enforced by
//! [`crate::core::layer::LayerInstance::check`]).
#![forbid(unsafe_code)]

use crate::core::LayerPhase;
use crate::core::layer::Layer;
pub use crate::fmi2::functions::Func;

/// The FMI 2.0 layer: what it says of itself to the shared instance glue.
pub struct Fmi2;

impl Layer for Fmi2 {
    const STEPPING: Phase = Phase::StepComplete;
    const AFTER_ERROR: Phase = Phase::Error;
    const AFTER_DISCARDED_STEP: Option<Phase> = Some(Phase::StepFailed);
    const STOP_TIME_FUNCTION: &'static str = "fmi2SetupExperiment";
    const INITIALIZED_NOTE: &'static str = "";
    const RESET_NOTE: &'static str = "reset to the instantiated state";
    const INDEPENDENT: Option<(&'static str, &'static str)> = None;
    const GET_FMU_STATE: Func = Func::GetFMUstate;
    const SET_FMU_STATE: Func = Func::SetFMUstate;
    const DESERIALIZE_FMU_STATE: Func = Func::DeSerializeFMUstate;
    const ME_INITIALIZED_NOTE: &'static str = ", in event mode (Model Exchange)";
    const UPDATE_DISCRETE_STATES: Func = Func::NewDiscreteStates;
    const GET_DERIVATIVES: Func = Func::GetDerivatives;

    crate::core::layer::layer_common!();
}

/// A state of the Co-Simulation state machine. `StartAndEnd` (no instance) is implicit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Phase {
    Instantiated = 0,
    InitializationMode = 1,
    StepComplete = 2,
    /// Never entered: this FMU does not step asynchronously (no `fmi2Pending`).
    StepInProgress = 3,
    StepFailed = 4,
    StepCanceled = 5,
    Terminated = 6,
    Error = 7,
    Fatal = 8,
    /// Model Exchange: Event Mode (after initialization and at every event).
    EventMode = 9,
    /// Model Exchange: Continuous-Time Mode (the importer integrates).
    ContinuousTimeMode = 10,
}

impl Phase {
    pub const ALL: [Phase; 11] = [
        Phase::Instantiated,
        Phase::InitializationMode,
        Phase::StepComplete,
        Phase::StepInProgress,
        Phase::StepFailed,
        Phase::StepCanceled,
        Phase::Terminated,
        Phase::Error,
        Phase::Fatal,
        Phase::EventMode,
        Phase::ContinuousTimeMode,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "instantiated",
            Phase::InitializationMode => "initializationMode",
            Phase::StepComplete => "stepComplete",
            Phase::StepInProgress => "stepInProgress",
            Phase::StepFailed => "stepFailed",
            Phase::StepCanceled => "stepCanceled",
            Phase::Terminated => "terminated",
            Phase::Error => "error",
            Phase::Fatal => "fatal",
            Phase::EventMode => "eventMode",
            Phase::ContinuousTimeMode => "continuousTimeMode",
        }
    }

    pub fn from_u8(b: u8) -> Option<Phase> {
        Phase::ALL.into_iter().find(|p| *p as u8 == b)
    }

    /// Whether the instance has left initialization (fixed parameters are frozen).
    pub fn initialized(self) -> bool {
        !matches!(self, Phase::Instantiated | Phase::InitializationMode)
    }
}

/// FMU states written by this layer carry layer tag 0 (the reserved 0 of the first format).
impl LayerPhase for Phase {
    const LAYER: u16 = 0;
    fn code(self) -> u8 {
        self as u8
    }
    fn from_code(code: u8) -> Option<Self> {
        Phase::from_u8(code)
    }
}

crate::core::layer::phase_set!(Phase, u16);

use Phase::*;

const ANY_LIVE: Phases = Phases::of(&[
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
/// FreeInstance, Reset and the FMU-state functions. `Fatal` is added for FreeInstance only,
/// so that an importer can always release the memory.
const LIFE: Phases = Phases::of(&[
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
const GETTERS: Phases = Phases::of(&[
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
/// Setters; in continuousTimeMode only continuous inputs (checked by the instance).
const SETTERS: Phases = Phases::of(&[
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    StepComplete,
]);
/// The ME evaluations (states, event indicators).
const ME_EVALUATE: Phases = Phases::of(&[
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
]);
const STATUS: Phases = Phases::of(&[StepComplete, StepInProgress, StepFailed, Terminated]);

impl Func {
    /// The phases this function may be called in (none for the three functions without an
    /// instance).
    pub fn allowed(self) -> Phases {
        match self {
            Func::GetTypesPlatform | Func::GetVersion | Func::Instantiate => Phases(0),
            Func::SetDebugLogging => ANY_LIVE,
            Func::FreeInstance => Phases(LIFE.0 | Fatal.bit()),
            Func::SetupExperiment | Func::EnterInitializationMode => Phases::of(&[Instantiated]),
            Func::ExitInitializationMode => Phases::of(&[InitializationMode]),
            Func::Terminate => {
                Phases::of(&[StepComplete, StepFailed, EventMode, ContinuousTimeMode])
            }
            Func::Reset
            | Func::GetFMUstate
            | Func::SetFMUstate
            | Func::FreeFMUstate
            | Func::SerializedFMUstateSize
            | Func::SerializeFMUstate
            | Func::DeSerializeFMUstate => LIFE,
            Func::GetReal | Func::GetInteger | Func::GetBoolean | Func::GetString => GETTERS,
            Func::GetDirectionalDerivative => GETTERS,
            Func::SetReal | Func::SetInteger | Func::SetBoolean | Func::SetString => SETTERS,
            Func::SetRealInputDerivatives => {
                Phases::of(&[Instantiated, InitializationMode, StepComplete])
            }
            Func::GetRealOutputDerivatives => {
                Phases::of(&[StepComplete, StepFailed, StepCanceled, Terminated, Error])
            }
            Func::DoStep => Phases::of(&[StepComplete]),
            Func::CancelStep => Phases::of(&[StepInProgress]),
            Func::GetStatus
            | Func::GetRealStatus
            | Func::GetIntegerStatus
            | Func::GetBooleanStatus
            | Func::GetStringStatus => STATUS,
            Func::EnterEventMode => Phases::of(&[EventMode, ContinuousTimeMode]),
            Func::NewDiscreteStates | Func::EnterContinuousTimeMode => Phases::of(&[EventMode]),
            Func::CompletedIntegratorStep | Func::SetContinuousStates => {
                Phases::of(&[ContinuousTimeMode])
            }
            Func::SetTime => Phases::of(&[EventMode, ContinuousTimeMode]),
            Func::GetEventIndicators | Func::GetContinuousStates => ME_EVALUATE,
            Func::GetDerivatives => Phases::of(&[EventMode, ContinuousTimeMode, Terminated, Error]),
            Func::GetNominalsOfContinuousStates => Phases::of(&[
                Instantiated,
                EventMode,
                ContinuousTimeMode,
                Terminated,
                Error,
            ]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phase_bytes_round_trip() {
        for p in Phase::ALL {
            assert_eq!(Phase::from_u8(p as u8), Some(p));
        }
        assert_eq!(Phase::from_u8(200), None);
    }

    #[test]
    fn masks_follow_the_standard_for_key_calls() {
        assert!(Func::DoStep.allowed().contains(StepComplete));
        assert!(!Func::DoStep.allowed().contains(Instantiated));
        assert!(Func::Reset.allowed().contains(Error));
        assert!(!Func::Reset.allowed().contains(Fatal));
        assert!(Func::FreeInstance.allowed().contains(Fatal));
        assert!(!Func::GetReal.allowed().contains(Instantiated));
        assert!(Func::SetReal.allowed().contains(Instantiated));
        assert!(!Func::SetReal.allowed().contains(Terminated));
        assert!(!Func::Terminate.allowed().contains(Terminated));
    }
}
