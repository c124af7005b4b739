//! The functions `fmi3Functions.h` (FMI 3.0.2) declares, transcribed from the header (not from
//! the FMU's own list) once, section by section in the header's order: the calling-sequence
//! matrix (tests/fmi3_call_sequence.rs) takes its groups from here, and fmu-build's export
//! check compares the layer's list with [`HEADER`] (fmu-build/src/symbols.rs includes this file).
#![allow(dead_code)]

/// Inquire version numbers and set the debug logging.
pub const VERSION_AND_LOGGING: &[&str] = &["fmi3GetVersion", "fmi3SetDebugLogging"];

/// Creation and destruction of instances.
pub const INSTANTIATION: &[&str] = &[
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
];

/// Enter and exit Initialization Mode, enter Event Mode, terminate and reset.
pub const MODES: &[&str] = &[
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
];

/// The getters of `fmi3GetFloat32` to `fmi3GetBinary` (the header puts `fmi3GetClock` after).
pub const GETTERS: &[&str] = &[
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
];

/// The setters of `fmi3SetFloat32` to `fmi3SetBinary` (then `fmi3SetClock`).
pub const SETTERS: &[&str] = &[
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
];

/// Getting variable dependency information.
pub const DEPENDENCIES: &[&str] = &[
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
];

/// Getting and setting the internal FMU state.
pub const STATE_FUNCTIONS: &[&str] = &[
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
];

/// Getting partial derivatives.
pub const PARTIAL_DERIVATIVES: &[&str] =
    &["fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative"];

/// Entering and exiting the Configuration or Reconfiguration Mode.
pub const CONFIGURATION_MODE: &[&str] =
    &["fmi3EnterConfigurationMode", "fmi3ExitConfigurationMode"];

/// The clock-related functions of intervals and shifts.
pub const CLOCK_TIMING: &[&str] = &[
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
];

/// The functions for Model Exchange.
pub const MODEL_EXCHANGE: &[&str] = &[
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
];

/// The functions for Co-Simulation.
pub const CO_SIMULATION: &[&str] = &[
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
];

/// The functions for Scheduled Execution.
pub const SCHEDULED_EXECUTION: &[&str] = &["fmi3ActivateModelPartition"];

/// The sections one after another (`N` their total length, checked).
pub const fn concat<const N: usize>(parts: &[&[&'static str]]) -> [&'static str; N] {
    let mut out = [""; N];
    let (mut k, mut i) = (0, 0);
    while i < parts.len() {
        let mut j = 0;
        while j < parts[i].len() {
            out[k] = parts[i][j];
            k += 1;
            j += 1;
        }
        i += 1;
    }
    assert!(k == N, "the sections do not add up to N");
    out
}

/// The 75 functions in the header's order: the common ones, Model Exchange, Co-Simulation and
/// Scheduled Execution. An FMI 3.0 binary exports all of them, whichever interfaces it offers
/// (those it does not offer answer `fmi3Error`).
pub const HEADER: [&str; 75] = concat(&[
    VERSION_AND_LOGGING,
    INSTANTIATION,
    MODES,
    GETTERS,
    &["fmi3GetClock"],
    SETTERS,
    &["fmi3SetClock"],
    DEPENDENCIES,
    STATE_FUNCTIONS,
    PARTIAL_DERIVATIVES,
    CONFIGURATION_MODE,
    CLOCK_TIMING,
    &["fmi3EvaluateDiscreteStates", "fmi3UpdateDiscreteStates"],
    MODEL_EXCHANGE,
    CO_SIMULATION,
    SCHEDULED_EXECUTION,
]);
