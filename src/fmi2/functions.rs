//! The FMI 2.0 function list, written once: each of the 34 Co-Simulation functions and the 10
//! Model Exchange functions with its C signature and the `abi` function that implements it. [`fmi2_functions!`] expands it into
//! the [`Func`] enum (the state machine's and the messages' name of each function), the list
//! of exported names [`FUNCTION_NAMES`] (what `fmu-build` checks a binary against) and, in a
//! model's `cdylib` crate, the `#[unsafe(no_mangle)]` exports ([`export_fmi2!`](crate::export_fmi2)).
#![forbid(unsafe_code)]

/// The list; `fmi2_functions!(@each MODE ARGS)` hands it to the rule `@MODE`.
#[doc(hidden)]
#[macro_export]
macro_rules! fmi2_functions {
    (@each $mode:ident $args:tt) => {
        $crate::fmi2_functions! { @$mode $args
            GetTypesPlatform = fmi2GetTypesPlatform() -> *const ::std::ffi::c_char => (fwd get_types_platform);
            GetVersion = fmi2GetVersion() -> *const ::std::ffi::c_char => (fwd get_version);
            SetDebugLogging = fmi2SetDebugLogging(c: fmi2Component, on: fmi2Boolean, n: usize, cats: *const fmi2String) -> fmi2Status => (fwd set_debug_logging);
            Instantiate = fmi2Instantiate(name: fmi2String, ty: fmi2Type, guid: fmi2String, res: fmi2String, f: *const fmi2CallbackFunctions, visible: fmi2Boolean, logging: fmi2Boolean) -> fmi2Component => (fwd instantiate_exported);
            FreeInstance = fmi2FreeInstance(c: fmi2Component) -> () => (fwd free_instance);
            SetupExperiment = fmi2SetupExperiment(c: fmi2Component, tol_def: fmi2Boolean, tol: fmi2Real, start: fmi2Real, stop_def: fmi2Boolean, stop: fmi2Real) -> fmi2Status => (fwd setup_experiment);
            EnterInitializationMode = fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status => (fwd enter_initialization_mode);
            ExitInitializationMode = fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status => (fwd exit_initialization_mode);
            Terminate = fmi2Terminate(c: fmi2Component) -> fmi2Status => (fwd terminate);
            Reset = fmi2Reset(c: fmi2Component) -> fmi2Status => (fwd reset);
            GetReal = fmi2GetReal(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Real) -> fmi2Status => (fwd get_real);
            GetInteger = fmi2GetInteger(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Integer) -> fmi2Status => (fwd get_integer);
            GetBoolean = fmi2GetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Boolean) -> fmi2Status => (fwd get_boolean);
            GetString = fmi2GetString(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2String) -> fmi2Status => (fwd get_string);
            SetReal = fmi2SetReal(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Real) -> fmi2Status => (fwd set_real);
            SetInteger = fmi2SetInteger(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Integer) -> fmi2Status => (fwd set_integer);
            SetBoolean = fmi2SetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Boolean) -> fmi2Status => (fwd set_boolean);
            SetString = fmi2SetString(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2String) -> fmi2Status => (fwd set_string);
            GetFMUstate = fmi2GetFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status => (fwd get_fmu_state);
            SetFMUstate = fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status => (fwd set_fmu_state);
            FreeFMUstate = fmi2FreeFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status => (fwd free_fmu_state);
            SerializedFMUstateSize = fmi2SerializedFMUstateSize(c: fmi2Component, s: fmi2FMUstate, size: *mut usize) -> fmi2Status => (fwd serialized_fmu_state_size);
            SerializeFMUstate = fmi2SerializeFMUstate(c: fmi2Component, s: fmi2FMUstate, out: *mut fmi2Byte, size: usize) -> fmi2Status => (fwd serialize_fmu_state);
            DeSerializeFMUstate = fmi2DeSerializeFMUstate(c: fmi2Component, data: *const fmi2Byte, size: usize, s: *mut fmi2FMUstate) -> fmi2Status => (fwd deserialize_fmu_state);
            GetDirectionalDerivative = fmi2GetDirectionalDerivative(c: fmi2Component, vu: *const fmi2ValueReference, nu: usize, vk: *const fmi2ValueReference, nk: usize, dk: *const fmi2Real, du: *mut fmi2Real) -> fmi2Status => (fwd get_directional_derivative);
            SetRealInputDerivatives = fmi2SetRealInputDerivatives(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, order: *const fmi2Integer, v: *const fmi2Real) -> fmi2Status => (fwd set_real_input_derivatives);
            GetRealOutputDerivatives = fmi2GetRealOutputDerivatives(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, order: *const fmi2Integer, v: *mut fmi2Real) -> fmi2Status => (fwd get_real_output_derivatives);
            DoStep = fmi2DoStep(c: fmi2Component, t: fmi2Real, h: fmi2Real, no_prior: fmi2Boolean) -> fmi2Status => (fwd do_step);
            CancelStep = fmi2CancelStep(c: fmi2Component) -> fmi2Status => (fwd cancel_step);
            GetStatus = fmi2GetStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Status) -> fmi2Status => (fwd get_status);
            GetRealStatus = fmi2GetRealStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Real) -> fmi2Status => (fwd get_real_status);
            GetIntegerStatus = fmi2GetIntegerStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Integer) -> fmi2Status => (fwd get_integer_status);
            GetBooleanStatus = fmi2GetBooleanStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Boolean) -> fmi2Status => (fwd get_boolean_status);
            GetStringStatus = fmi2GetStringStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2String) -> fmi2Status => (fwd get_string_status);
            // ----- Model Exchange (exported only by a model that offers it: export_fmi2!(M, ModelExchange))
            EnterEventMode = fmi2EnterEventMode(c: fmi2Component) -> fmi2Status => (me enter_event_mode);
            NewDiscreteStates = fmi2NewDiscreteStates(c: fmi2Component, info: *mut fmi2EventInfo) -> fmi2Status => (me new_discrete_states);
            EnterContinuousTimeMode = fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status => (me enter_continuous_time_mode);
            CompletedIntegratorStep = fmi2CompletedIntegratorStep(c: fmi2Component, no_prior: fmi2Boolean, enter_event_mode: *mut fmi2Boolean, terminate: *mut fmi2Boolean) -> fmi2Status => (me completed_integrator_step);
            SetTime = fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status => (me set_time);
            SetContinuousStates = fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status => (me set_continuous_states);
            GetDerivatives = fmi2GetDerivatives(c: fmi2Component, dx: *mut fmi2Real, nx: usize) -> fmi2Status => (me get_derivatives);
            GetEventIndicators = fmi2GetEventIndicators(c: fmi2Component, z: *mut fmi2Real, ni: usize) -> fmi2Status => (me get_event_indicators);
            GetContinuousStates = fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status => (me get_continuous_states);
            GetNominalsOfContinuousStates = fmi2GetNominalsOfContinuousStates(c: fmi2Component, x_nominal: *mut fmi2Real, nx: usize) -> fmi2Status => (me get_nominals_of_continuous_states);
        }
    };

    (@func () $($variant:ident = $name:ident ( $($a:ident : $t:ty),* ) -> $ret:ty => $how:tt;)*) => {
        $crate::core::layer::function_enum! { "Every FMI 2.0 function (Co-Simulation, Model Exchange, the three without an instance)."; $($variant = $name;)* }
    };

    (@exports ($model:ty, $flavour:ident) $($variant:ident = $name:ident ( $($a:ident : $t:ty),* ) -> $ret:ty => $how:tt;)*) => {
        $( $crate::fmi2_functions!(@one $model, $flavour, $how, $name ($($a : $t),*) -> $ret); )*
    };
    // A Co-Simulation-only model exports no Model Exchange function.
    (@one $model:ty, cs, (me $imp:ident), $name:ident ($($a:ident : $t:ty),*) -> $ret:ty) => {};
    (@one $model:ty, $flavour:ident, ($kind:ident $imp:ident), $name:ident ($($a:ident : $t:ty),*) -> $ret:ty) => {
        #[unsafe(no_mangle)]
        #[allow(clippy::unused_unit, clippy::too_many_arguments)]
        pub unsafe extern "C" fn $name($($a: $t),*) -> $ret {
            // SAFETY: the importer upholds the standard's pointer contracts, which is the
            // contract of every `abi` function.
            unsafe { $imp::<$model>($($a),*) }
        }
    };
}

fmi2_functions!(@each func ());

/// The 34 functions a Co-Simulation-only binary exports: the list's first 34 (the 10 Model
/// Exchange functions come last); [`FUNCTION_NAMES`] are the 44 of a binary with both.
pub const CS_FUNCTION_NAMES: &[&str] = FUNCTION_NAMES.split_at(34).0;
/// The 10 Model Exchange functions.
pub const ME_FUNCTION_NAMES: &[&str] = FUNCTION_NAMES.split_at(34).1;

/// Export model `$model` as the 34 FMI 2.0 Co-Simulation functions of this `cdylib`, or with
/// `ModelExchange` as the 44 functions of Co-Simulation and Model Exchange (`fmi2Instantiate`
/// then accepts both `fmuType`s).
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        const _: () = {
            use $crate::fmi2::abi::*;
    $crate::fmi2_functions!(@each exports ($model, cs));
        };
    };
    ($model:ty, ModelExchange) => {
        const _: () = {
            use $crate::fmi2::abi::instantiate_exported_me as instantiate_exported;
            use $crate::fmi2::abi::*;
    $crate::fmi2_functions!(@each exports ($model, me));
        };
    };
}
