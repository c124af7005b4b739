//! The FMI 3.0 function list, written once: every function `fmi3Functions.h` declares, with
//! its C signature and how it is answered: `fwd f` forwards the arguments to `abi::f`,
//! `me f` forwards them for a model exported with Model Exchange and is refused otherwise,
//! `refuse` answers `fmi3Error` with the logged reason (`abi::unsupported`: Scheduled
//! Execution, Configuration Mode, clocks, directional derivatives...).
//! [`fmi3_functions!`] expands it into [`Func`], [`FUNCTION_NAMES`] (what `fmu-build` checks a
//! binary against) and, in a model's `cdylib` crate, the exports
//! ([`export_fmi3!`](crate::export_fmi3)).
#![forbid(unsafe_code)]

/// The list; `fmi3_functions!(@each MODE ARGS)` hands it to the rule `@MODE`.
#[doc(hidden)]
#[macro_export]
macro_rules! fmi3_functions {
    (@each $mode:ident $args:tt) => {
        $crate::fmi3_functions! { @$mode $args
            // ----- common functions
            GetVersion = fmi3GetVersion() -> *const ::std::ffi::c_char => (fwd get_version);
            SetDebugLogging = fmi3SetDebugLogging(instance: fmi3Instance, logging_on: fmi3Boolean, n_categories: usize, categories: *const fmi3String) -> fmi3Status => (fwd set_debug_logging);
            InstantiateModelExchange = fmi3InstantiateModelExchange(instance_name: fmi3String, token: fmi3String, resource_path: fmi3String, visible: fmi3Boolean, logging_on: fmi3Boolean, env: fmi3InstanceEnvironment, log_message: Option<fmi3LogMessageCallback>) -> fmi3Instance => (fwd instantiate_model_exchange);
            InstantiateCoSimulation = fmi3InstantiateCoSimulation(instance_name: fmi3String, token: fmi3String, resource_path: fmi3String, visible: fmi3Boolean, logging_on: fmi3Boolean, event_mode_used: fmi3Boolean, early_return_allowed: fmi3Boolean, required: *const fmi3ValueReference, n_required: usize, env: fmi3InstanceEnvironment, log_message: Option<fmi3LogMessageCallback>, intermediate_update: Option<fmi3IntermediateUpdateCallback>) -> fmi3Instance => (fwd instantiate_co_simulation_exported);
            InstantiateScheduledExecution = fmi3InstantiateScheduledExecution(instance_name: fmi3String, token: fmi3String, resource_path: fmi3String, visible: fmi3Boolean, logging_on: fmi3Boolean, env: fmi3InstanceEnvironment, log_message: Option<fmi3LogMessageCallback>, clock_update: Option<fmi3ClockUpdateCallback>, lock_preemption: Option<fmi3LockPreemptionCallback>, unlock_preemption: Option<fmi3UnlockPreemptionCallback>) -> fmi3Instance => (fwd instantiate_scheduled_execution);
            FreeInstance = fmi3FreeInstance(instance: fmi3Instance) -> () => (fwd free_instance);
            EnterInitializationMode = fmi3EnterInitializationMode(instance: fmi3Instance, tolerance_defined: fmi3Boolean, tolerance: fmi3Float64, start_time: fmi3Float64, stop_time_defined: fmi3Boolean, stop_time: fmi3Float64) -> fmi3Status => (fwd enter_initialization_mode);
            ExitInitializationMode = fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status => (fwd exit_initialization_mode);
            EnterEventMode = fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status => (me enter_event_mode);
            Terminate = fmi3Terminate(instance: fmi3Instance) -> fmi3Status => (fwd terminate);
            Reset = fmi3Reset(instance: fmi3Instance) -> fmi3Status => (fwd reset);
            // ----- getters
            GetFloat32 = fmi3GetFloat32(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Float32, n_values: usize) -> fmi3Status => (fwd get_float32);
            GetFloat64 = fmi3GetFloat64(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Float64, n_values: usize) -> fmi3Status => (fwd get_float64);
            GetInt8 = fmi3GetInt8(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int8, n_values: usize) -> fmi3Status => (fwd get_int8);
            GetUInt8 = fmi3GetUInt8(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt8, n_values: usize) -> fmi3Status => (fwd get_uint8);
            GetInt16 = fmi3GetInt16(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int16, n_values: usize) -> fmi3Status => (fwd get_int16);
            GetUInt16 = fmi3GetUInt16(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt16, n_values: usize) -> fmi3Status => (fwd get_uint16);
            GetInt32 = fmi3GetInt32(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int32, n_values: usize) -> fmi3Status => (fwd get_int32);
            GetUInt32 = fmi3GetUInt32(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt32, n_values: usize) -> fmi3Status => (fwd get_uint32);
            GetInt64 = fmi3GetInt64(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Int64, n_values: usize) -> fmi3Status => (fwd get_int64);
            GetUInt64 = fmi3GetUInt64(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3UInt64, n_values: usize) -> fmi3Status => (fwd get_uint64);
            GetBoolean = fmi3GetBoolean(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Boolean, n_values: usize) -> fmi3Status => (fwd get_boolean);
            GetString = fmi3GetString(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3String, n_values: usize) -> fmi3Status => (fwd get_string);
            GetBinary = fmi3GetBinary(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, value_sizes: *mut usize, values: *mut fmi3Binary, n_values: usize) -> fmi3Status => (fwd get_binary);
            GetClock = fmi3GetClock(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *mut fmi3Clock) -> fmi3Status => (refuse);
            // ----- setters
            SetFloat32 = fmi3SetFloat32(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Float32, n_values: usize) -> fmi3Status => (fwd set_float32);
            SetFloat64 = fmi3SetFloat64(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Float64, n_values: usize) -> fmi3Status => (fwd set_float64);
            SetInt8 = fmi3SetInt8(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int8, n_values: usize) -> fmi3Status => (fwd set_int8);
            SetUInt8 = fmi3SetUInt8(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt8, n_values: usize) -> fmi3Status => (fwd set_uint8);
            SetInt16 = fmi3SetInt16(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int16, n_values: usize) -> fmi3Status => (fwd set_int16);
            SetUInt16 = fmi3SetUInt16(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt16, n_values: usize) -> fmi3Status => (fwd set_uint16);
            SetInt32 = fmi3SetInt32(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int32, n_values: usize) -> fmi3Status => (fwd set_int32);
            SetUInt32 = fmi3SetUInt32(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt32, n_values: usize) -> fmi3Status => (fwd set_uint32);
            SetInt64 = fmi3SetInt64(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Int64, n_values: usize) -> fmi3Status => (fwd set_int64);
            SetUInt64 = fmi3SetUInt64(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3UInt64, n_values: usize) -> fmi3Status => (fwd set_uint64);
            SetBoolean = fmi3SetBoolean(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Boolean, n_values: usize) -> fmi3Status => (fwd set_boolean);
            SetString = fmi3SetString(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3String, n_values: usize) -> fmi3Status => (fwd set_string);
            SetBinary = fmi3SetBinary(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, value_sizes: *const usize, values: *const fmi3Binary, n_values: usize) -> fmi3Status => (fwd set_binary);
            SetClock = fmi3SetClock(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, values: *const fmi3Clock) -> fmi3Status => (refuse);
            // ----- dependencies
            GetNumberOfVariableDependencies = fmi3GetNumberOfVariableDependencies(instance: fmi3Instance, vr: fmi3ValueReference, n_dependencies: *mut usize) -> fmi3Status => (refuse);
            GetVariableDependencies = fmi3GetVariableDependencies(instance: fmi3Instance, dependent: fmi3ValueReference, element_indices_of_dependent: *mut usize, independents: *mut fmi3ValueReference, element_indices_of_independents: *mut usize, dependency_kinds: *mut fmi3DependencyKind, n_dependencies: usize) -> fmi3Status => (refuse);
            // ----- FMU states
            GetFMUState = fmi3GetFMUState(instance: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status => (fwd get_fmu_state);
            SetFMUState = fmi3SetFMUState(instance: fmi3Instance, state: fmi3FMUState) -> fmi3Status => (fwd set_fmu_state);
            FreeFMUState = fmi3FreeFMUState(instance: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status => (fwd free_fmu_state);
            SerializedFMUStateSize = fmi3SerializedFMUStateSize(instance: fmi3Instance, state: fmi3FMUState, size: *mut usize) -> fmi3Status => (fwd serialized_fmu_state_size);
            SerializeFMUState = fmi3SerializeFMUState(instance: fmi3Instance, state: fmi3FMUState, serialized_state: *mut fmi3Byte, size: usize) -> fmi3Status => (fwd serialize_fmu_state);
            DeserializeFMUState = fmi3DeserializeFMUState(instance: fmi3Instance, serialized_state: *const fmi3Byte, size: usize, state: *mut fmi3FMUState) -> fmi3Status => (fwd deserialize_fmu_state);
            // ----- derivatives
            GetDirectionalDerivative = fmi3GetDirectionalDerivative(instance: fmi3Instance, unknowns: *const fmi3ValueReference, n_unknowns: usize, knowns: *const fmi3ValueReference, n_knowns: usize, seed: *const fmi3Float64, n_seed: usize, sensitivity: *mut fmi3Float64, n_sensitivity: usize) -> fmi3Status => (refuse);
            GetAdjointDerivative = fmi3GetAdjointDerivative(instance: fmi3Instance, unknowns: *const fmi3ValueReference, n_unknowns: usize, knowns: *const fmi3ValueReference, n_knowns: usize, seed: *const fmi3Float64, n_seed: usize, sensitivity: *mut fmi3Float64, n_sensitivity: usize) -> fmi3Status => (refuse);
            // ----- configuration mode, clocks, discrete states
            EnterConfigurationMode = fmi3EnterConfigurationMode(instance: fmi3Instance) -> fmi3Status => (refuse);
            ExitConfigurationMode = fmi3ExitConfigurationMode(instance: fmi3Instance) -> fmi3Status => (refuse);
            GetIntervalDecimal = fmi3GetIntervalDecimal(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status => (refuse);
            GetIntervalFraction = fmi3GetIntervalFraction(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier) -> fmi3Status => (refuse);
            GetShiftDecimal = fmi3GetShiftDecimal(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, shifts: *mut fmi3Float64) -> fmi3Status => (refuse);
            GetShiftFraction = fmi3GetShiftFraction(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64) -> fmi3Status => (refuse);
            SetIntervalDecimal = fmi3SetIntervalDecimal(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, intervals: *const fmi3Float64) -> fmi3Status => (refuse);
            SetIntervalFraction = fmi3SetIntervalFraction(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64) -> fmi3Status => (refuse);
            SetShiftDecimal = fmi3SetShiftDecimal(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, shifts: *const fmi3Float64) -> fmi3Status => (refuse);
            SetShiftFraction = fmi3SetShiftFraction(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64) -> fmi3Status => (refuse);
            EvaluateDiscreteStates = fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status => (refuse);
            UpdateDiscreteStates = fmi3UpdateDiscreteStates(instance: fmi3Instance, discrete_states_need_update: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean, nominals_changed: *mut fmi3Boolean, values_changed: *mut fmi3Boolean, next_event_time_defined: *mut fmi3Boolean, next_event_time: *mut fmi3Float64) -> fmi3Status => (me update_discrete_states);
            // ----- Model Exchange
            EnterContinuousTimeMode = fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status => (me enter_continuous_time_mode);
            CompletedIntegratorStep = fmi3CompletedIntegratorStep(instance: fmi3Instance, no_set_prior: fmi3Boolean, enter_event_mode: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean) -> fmi3Status => (me completed_integrator_step);
            SetTime = fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status => (me set_time);
            SetContinuousStates = fmi3SetContinuousStates(instance: fmi3Instance, states: *const fmi3Float64, n_states: usize) -> fmi3Status => (me set_continuous_states);
            GetContinuousStateDerivatives = fmi3GetContinuousStateDerivatives(instance: fmi3Instance, derivatives: *mut fmi3Float64, n_states: usize) -> fmi3Status => (me get_continuous_state_derivatives);
            GetEventIndicators = fmi3GetEventIndicators(instance: fmi3Instance, indicators: *mut fmi3Float64, n_indicators: usize) -> fmi3Status => (me get_event_indicators);
            GetContinuousStates = fmi3GetContinuousStates(instance: fmi3Instance, states: *mut fmi3Float64, n_states: usize) -> fmi3Status => (me get_continuous_states);
            GetNominalsOfContinuousStates = fmi3GetNominalsOfContinuousStates(instance: fmi3Instance, nominals: *mut fmi3Float64, n_states: usize) -> fmi3Status => (me get_nominals_of_continuous_states);
            GetNumberOfEventIndicators = fmi3GetNumberOfEventIndicators(instance: fmi3Instance, n_indicators: *mut usize) -> fmi3Status => (me get_number_of_event_indicators);
            GetNumberOfContinuousStates = fmi3GetNumberOfContinuousStates(instance: fmi3Instance, n_states: *mut usize) -> fmi3Status => (me get_number_of_continuous_states);
            // ----- Co-Simulation
            EnterStepMode = fmi3EnterStepMode(instance: fmi3Instance) -> fmi3Status => (refuse);
            GetOutputDerivatives = fmi3GetOutputDerivatives(instance: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, orders: *const fmi3Int32, values: *mut fmi3Float64, n_values: usize) -> fmi3Status => (refuse);
            DoStep = fmi3DoStep(instance: fmi3Instance, current_communication_point: fmi3Float64, communication_step_size: fmi3Float64, no_set_prior: fmi3Boolean, event_handling_needed: *mut fmi3Boolean, terminate_simulation: *mut fmi3Boolean, early_return: *mut fmi3Boolean, last_successful_time: *mut fmi3Float64) -> fmi3Status => (fwd do_step);
            // ----- Scheduled Execution
            ActivateModelPartition = fmi3ActivateModelPartition(instance: fmi3Instance, clock_reference: fmi3ValueReference, activation_time: fmi3Float64) -> fmi3Status => (refuse);
        }
    };

    (@func () $($variant:ident = $name:ident ( $($a:ident : $t:ty),* ) -> $ret:ty => $how:tt;)*) => {
        $crate::core::layer::function_enum! { "Every function `fmi3Functions.h` declares."; $($variant = $name;)* }
    };

    (@exports ($model:ty, $flavour:ident) $($variant:ident = $name:ident ( $($a:ident : $t:ty),* ) -> $ret:ty => $how:tt;)*) => {
        $(
            #[unsafe(no_mangle)]
            #[allow(clippy::unused_unit, clippy::too_many_arguments, unused_variables)]
            pub unsafe extern "C" fn $name($($a: $t),*) -> $ret {
                $crate::fmi3_functions!(@call $model, $flavour, $variant, ($($a),*), $how)
            }
        )*
    };

    // Model Exchange functions: forwarded for a model that offers it, refused otherwise.
    (@call $model:ty, me, $variant:ident, ($($a:ident),*), (me $imp:ident)) => {
        // SAFETY: as below.
        unsafe { $imp::<$model>($($a),*) }
    };
    (@call $model:ty, cs, $variant:ident, ($c:ident $(, $a:ident)*), (me $imp:ident)) => {
        // SAFETY: as below; only the instance pointer is read.
        unsafe { unsupported::<$model>($c, $crate::fmi3::Func::$variant) }
    };
    (@call $model:ty, $flavour:ident, $variant:ident, ($($a:ident),*), (fwd $imp:ident)) => {
        // SAFETY: the importer upholds the standard's pointer contracts, which is the
        // contract of every `abi` function.
        unsafe { $imp::<$model>($($a),*) }
    };
    (@call $model:ty, $flavour:ident, $variant:ident, ($c:ident $(, $a:ident)*), (refuse)) => {
        // SAFETY: as above; only the instance pointer is read.
        unsafe { unsupported::<$model>($c, $crate::fmi3::Func::$variant) }
    };
}

fmi3_functions!(@each func ());

/// Export model `$model` as the FMI 3.0 functions of this `cdylib`: Co-Simulation, or with
/// `ModelExchange` Co-Simulation and Model Exchange (every function of the header is exported
/// either way; what is not offered answers `fmi3Error`).
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        const _: () = {
            use $crate::fmi3::abi::*;
    $crate::fmi3_functions!(@each exports ($model, cs));
        };
    };
    ($model:ty, ModelExchange) => {
        const _: () = {
            use $crate::fmi3::abi::instantiate_model_exchange_offered as instantiate_model_exchange;
            use $crate::fmi3::abi::*;
    $crate::fmi3_functions!(@each exports ($model, me));
        };
    };
}
