//! The FMI 3.0 Co-Simulation state machine of these FMUs (FMI 3.0.2, sections 2.3 and 4.2)
//! and, for each function of `fmi3Functions.h`, the states it may be called in: the one place
//! the FMI 3.0 layer decides whether a call is legal ([`Func::allowed`], enforced by
//! [`crate::core::layer::LayerInstance::check`]).
//!
//! States these FMUs can be in: Instantiated, Initialization Mode, Step Mode and Terminated
//! (entered by `fmi3Terminate`, and, as the standard's super state "FMU State Setable" says,
//! by any call that returns `fmi3Error`), plus `Fatal` for an instance after `fmi3Fatal`
//! (only `fmi3FreeInstance` remains). Event Mode, Configuration and Reconfiguration Mode,
//! Intermediate Update Mode and Clock Activation Mode are never entered: the functions that
//! would enter them return `fmi3Error` with the reason (`hasEventMode` is false, no structural
//! parameters, no intermediate update, Co-Simulation only).
#![forbid(unsafe_code)]

use crate::core::LayerPhase;
use crate::core::layer::Layer;
pub use crate::fmi3::functions::Func;

/// The FMI 3.0 layer: what it says of itself to the shared instance glue.
pub struct Fmi3;

impl Layer for Fmi3 {
    const STEPPING: Phase = Phase::StepMode;
    /// The super state "FMU State Setable": an `fmi3Error` moves to Terminated.
    const AFTER_ERROR: Phase = Phase::Terminated;
    const AFTER_DISCARDED_STEP: Option<Phase> = None;
    const STOP_TIME_FUNCTION: &'static str = "fmi3EnterInitializationMode";
    const INITIALIZED_NOTE: &'static str = ", in Step Mode";
    const RESET_NOTE: &'static str = "reset to Instantiated";
    const INDEPENDENT: Option<(&'static str, &'static str)> =
        Some((crate::fmi3::instance::TIME, "Float64"));
    const GET_FMU_STATE: Func = Func::GetFMUState;
    const SET_FMU_STATE: Func = Func::SetFMUState;
    const DESERIALIZE_FMU_STATE: Func = Func::DeserializeFMUState;
    const ME_INITIALIZED_NOTE: &'static str = ", in Event Mode (Model Exchange)";
    const UPDATE_DISCRETE_STATES: Func = Func::UpdateDiscreteStates;
    const GET_DERIVATIVES: Func = Func::GetContinuousStateDerivatives;

    crate::core::layer::layer_common!();
}

/// A state of the FMI 3.0 Co-Simulation state machine (as far as these FMUs enter it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Phase {
    Instantiated = 0,
    InitializationMode = 1,
    StepMode = 2,
    Terminated = 3,
    /// After `fmi3Fatal` (a caught panic): only `fmi3FreeInstance` is accepted.
    Fatal = 4,
    /// Model Exchange: Event Mode (after initialization and at every event).
    EventMode = 5,
    /// Model Exchange: Continuous-Time Mode (the importer integrates).
    ContinuousTimeMode = 6,
}

impl Phase {
    pub const ALL: [Phase; 7] = [
        Phase::Instantiated,
        Phase::InitializationMode,
        Phase::StepMode,
        Phase::Terminated,
        Phase::Fatal,
        Phase::EventMode,
        Phase::ContinuousTimeMode,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "Instantiated",
            Phase::InitializationMode => "Initialization Mode",
            Phase::StepMode => "Step Mode",
            Phase::Terminated => "Terminated",
            Phase::Fatal => "fatal (after fmi3Fatal)",
            Phase::EventMode => "Event Mode",
            Phase::ContinuousTimeMode => "Continuous-Time Mode",
        }
    }

    /// Whether the instance has left initialization (fixed parameters are frozen).
    pub fn initialized(self) -> bool {
        !matches!(self, Phase::Instantiated | Phase::InitializationMode)
    }
}

/// FMU states written by this layer carry layer tag 3. A state is never taken in `Fatal`
/// (`fmi3GetFMUState` is refused there), so that code is refused when decoding.
impl LayerPhase for Phase {
    const LAYER: u16 = 3;
    fn code(self) -> u8 {
        self as u8
    }
    fn from_code(code: u8) -> Option<Self> {
        Phase::ALL
            .into_iter()
            .find(|p| *p as u8 == code && *p != Phase::Fatal)
    }
}

crate::core::layer::phase_set!(Phase, u8);

use Phase::*;

/// The super state "FMU State Setable": every state of a live instance.
const LIVE: Phases = Phases::of(&[
    Instantiated,
    InitializationMode,
    StepMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
]);
const WITH_FATAL: Phases = Phases(LIVE.0 | Fatal.bit());
/// Getters: Instantiated (start values), Initialization Mode, Step Mode, Terminated.
const GETTERS: Phases = LIVE;
/// Setters: Instantiated and Initialization Mode (non-constant variables with initial exact
/// or approx, inputs), Step Mode (inputs, tunable parameters). Not in Terminated.
/// Model Exchange: Event Mode (inputs, tunable parameters) and Continuous-Time Mode
/// (continuous inputs only, checked by the instance).
const SETTERS: Phases = Phases::of(&[
    Instantiated,
    InitializationMode,
    StepMode,
    EventMode,
    ContinuousTimeMode,
]);
/// The ME evaluations (derivatives, event indicators, states, nominals).
const ME_EVALUATE: Phases = Phases::of(&[
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
]);

impl Func {
    /// The phases this function may be called in (none for the functions without an
    /// instance). The functions these FMUs do not offer are accepted in every live state and
    /// answered with `fmi3Error` naming the capability that is missing.
    pub fn allowed(self) -> Phases {
        use Func::*;
        match self {
            GetVersion
            | InstantiateModelExchange
            | InstantiateCoSimulation
            | InstantiateScheduledExecution => Phases(0),
            FreeInstance => WITH_FATAL,
            SetDebugLogging | Reset => LIVE,
            EnterInitializationMode => Phases::of(&[Instantiated]),
            ExitInitializationMode => Phases::of(&[InitializationMode]),
            DoStep => Phases::of(&[StepMode]),
            Terminate => Phases::of(&[StepMode, EventMode, ContinuousTimeMode]),
            // Model Exchange (section 3.2 of FMI 3.0.2). A Co-Simulation instance never enters
            // Event Mode or Continuous-Time Mode; in the states both share, the instance
            // refuses an ME function naming its interface type.
            EnterEventMode => Phases::of(&[ContinuousTimeMode]),
            UpdateDiscreteStates | EnterContinuousTimeMode => Phases::of(&[EventMode]),
            CompletedIntegratorStep | SetContinuousStates => Phases::of(&[ContinuousTimeMode]),
            SetTime => Phases::of(&[EventMode, ContinuousTimeMode]),
            GetContinuousStateDerivatives
            | GetEventIndicators
            | GetContinuousStates
            | GetNominalsOfContinuousStates => ME_EVALUATE,
            GetNumberOfEventIndicators | GetNumberOfContinuousStates => LIVE,
            GetFloat32 | GetFloat64 | GetInt8 | GetUInt8 | GetInt16 | GetUInt16 | GetInt32
            | GetUInt32 | GetInt64 | GetUInt64 | GetBoolean | GetString | GetBinary => GETTERS,
            SetFloat32 | SetFloat64 | SetInt8 | SetUInt8 | SetInt16 | SetUInt16 | SetInt32
            | SetUInt32 | SetInt64 | SetUInt64 | SetBoolean | SetString | SetBinary => SETTERS,
            GetFMUState
            | SetFMUState
            | FreeFMUState
            | SerializedFMUStateSize
            | SerializeFMUState
            | DeserializeFMUState => LIVE,
            // Not offered (see `Instance::unsupported`): refused with the reason in every
            // live state.
            GetClock
            | SetClock
            | GetNumberOfVariableDependencies
            | GetVariableDependencies
            | GetDirectionalDerivative
            | GetAdjointDerivative
            | EnterConfigurationMode
            | ExitConfigurationMode
            | GetIntervalDecimal
            | GetIntervalFraction
            | GetShiftDecimal
            | GetShiftFraction
            | SetIntervalDecimal
            | SetIntervalFraction
            | SetShiftDecimal
            | SetShiftFraction
            | EvaluateDiscreteStates
            | EnterStepMode
            | GetOutputDerivatives
            | ActivateModelPartition => LIVE,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phase_codes_round_trip_and_fatal_is_never_decoded() {
        for p in Phase::ALL {
            let back = Phase::from_code(p.code());
            if p == Fatal {
                assert_eq!(back, None);
            } else {
                assert_eq!(back, Some(p));
            }
        }
        assert_eq!(Phase::from_code(200), None);
    }

    #[test]
    fn masks_follow_the_standard_for_key_calls() {
        assert!(Func::DoStep.allowed().contains(StepMode));
        assert!(!Func::DoStep.allowed().contains(Terminated));
        assert!(Func::GetFloat64.allowed().contains(Terminated));
        assert!(!Func::SetFloat64.allowed().contains(Terminated));
        assert!(Func::Reset.allowed().contains(Terminated));
        assert!(!Func::Reset.allowed().contains(Fatal));
        assert!(Func::FreeInstance.allowed().contains(Fatal));
        assert!(!Func::Terminate.allowed().contains(InitializationMode));
        assert!(!Func::EnterInitializationMode.allowed().contains(StepMode));
    }
}
