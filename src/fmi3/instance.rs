//! One FMI 3.0 Co-Simulation instance in safe Rust: the shared [`LayerInstance`] glue (state
//! check, refusals, life cycle, stepping with the stop time, FMU states) with the [`Fmi3`]
//! layer (an `fmi3Error` moves to Terminated, as the standard's super state "FMU State
//! Setable" says), plus what only FMI 3.0 has: `fmi3EnterInitializationMode` with the
//! experiment, its typed getters and setters with the independent variable `time`,
//! `fmi3DoStep`'s output arguments, and the refusals of what these FMUs do not offer.
#![forbid(unsafe_code)]

use crate::core::capabilities::FMI3;
use crate::core::instance as core_instance;
use crate::core::layer::LayerInstance;
use crate::core::variables::{BaseType, TypeNames, TypeSel};
use crate::core::{Model, Status, time_value_reference};
use crate::fmi3::state_machine::{Fmi3, Func};

pub use crate::core::layer::CallResult;

/// The FMI 3.0 names of the table's types (`BaseType` order).
pub const TYPE_NAMES: TypeNames = [
    "Float64",
    "Int32",
    "Enumeration (Int64)",
    "Boolean",
    "String",
];

/// The name of the independent variable.
pub const TIME: &str = "time";

const fn sel(accepts: u8, name: &'static str) -> TypeSel {
    TypeSel {
        accepts,
        name,
        names: &TYPE_NAMES,
    }
}

/// The get/set function type of each `fmi3Get*`/`fmi3Set*` and the table types it serves:
/// Float64 the Reals, Int32 the Integers, Int64 the Enumerations, Boolean, String; no table
/// variable has any other type (Float32, Int8, ..., Binary).
pub mod types {
    use super::*;
    pub const FLOAT64: TypeSel = sel(BaseType::Real.bit(), "Float64");
    pub const INT32: TypeSel = sel(BaseType::Integer.bit(), "Int32");
    pub const INT64: TypeSel = sel(BaseType::Enumeration.bit(), "Int64");
    pub const BOOLEAN: TypeSel = sel(BaseType::Boolean.bit(), "Boolean");
    pub const STRING: TypeSel = sel(BaseType::String.bit(), "String");
    pub const FLOAT32: TypeSel = sel(0, "Float32");
    pub const INT8: TypeSel = sel(0, "Int8");
    pub const UINT8: TypeSel = sel(0, "UInt8");
    pub const INT16: TypeSel = sel(0, "Int16");
    pub const UINT16: TypeSel = sel(0, "UInt16");
    pub const UINT32: TypeSel = sel(0, "UInt32");
    pub const UINT64: TypeSel = sel(0, "UInt64");
    pub const BINARY: TypeSel = sel(0, "Binary");
}
use types::*;

/// What `fmi3DoStep` reports through its output arguments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Always false: these FMUs have no Event Mode (`hasEventMode` false).
    pub event_handling_needed: bool,
    /// The model cannot go on (a discarded step with a non-finite or impossible state).
    pub terminate_simulation: bool,
    /// Always false: `mightReturnEarlyFromDoStep` is false.
    pub early_return: bool,
    /// The FMU's time when `fmi3DoStep` returns: `tc + h` after a completed step, `tc` after
    /// a discarded one (nothing advanced), the unchanged time after a refused call.
    pub last_successful_time: f64,
}

/// An FMI 3.0 Co-Simulation instance of model `M`: the shared instance glue with the
/// FMI 3.0 layer.
pub type Instance<M> = LayerInstance<M, Fmi3>;

impl<M: Model> Instance<M> {
    // ----- life cycle -----------------------------------------------------------------------

    /// `fmi3EnterInitializationMode`: the experiment's start (and stop) time, then
    /// Initialization Mode. The tolerance is not used (fixed-step models).
    pub fn enter_initialization_mode(&mut self, start: f64, stop: Option<f64>) -> CallResult {
        const F: Func = Func::EnterInitializationMode;
        self.check(F)?;
        self.set_experiment(F, start, stop)?;
        self.begin_initialization(format_args!("entered Initialization Mode at t = {start}"))
    }

    // ----- get / set ------------------------------------------------------------------------

    /// `fmi3GetFloat64`: the Reals and the independent variable `time`.
    pub fn get_float64(&mut self, vrs: &[u32], values: &mut [f64]) -> CallResult {
        self.get_values(
            Func::GetFloat64,
            &FLOAT64,
            vrs,
            values,
            core_instance::read_real,
            |c, vr| (vr == time_value_reference::<M>()).then(|| c.time()),
        )
    }

    pub fn get_int32(&mut self, vrs: &[u32], values: &mut [i32]) -> CallResult {
        self.get_values(
            Func::GetInt32,
            &INT32,
            vrs,
            values,
            core_instance::read_integer,
            core_instance::no_special,
        )
    }

    /// `fmi3GetInt64`: the Enumerations.
    pub fn get_int64(&mut self, vrs: &[u32], values: &mut [i64]) -> CallResult {
        self.get_values(
            Func::GetInt64,
            &INT64,
            vrs,
            values,
            |k, m| i64::from(core_instance::read_integer(k, m)),
            core_instance::no_special,
        )
    }

    /// Booleans as `fmi3Boolean` (1 = true, 0 = false).
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [u8]) -> CallResult {
        self.get_values(
            Func::GetBoolean,
            &BOOLEAN,
            vrs,
            values,
            |k, m| core_instance::read_boolean(k, m) as u8,
            core_instance::no_special,
        )
    }

    /// Strings are handed to `out` one by one (the C layer keeps them alive).
    pub fn get_string(&mut self, vrs: &[u32], out: impl FnMut(usize, &str)) -> CallResult {
        self.get_strings(Func::GetString, &STRING, vrs, out)
    }

    /// A get or set of a type no variable of these FMUs has (Float32, Int8, ..., Binary):
    /// `fmi3OK` for no value references, otherwise the first is refused naming its type.
    pub fn no_variables_of(&mut self, func: Func, sel: &TypeSel, vrs: &[u32]) -> CallResult {
        self.check(func)?;
        match vrs.first() {
            None => Ok(Status::Ok),
            Some(&vr) => {
                let setting = func.name().starts_with("fmi3Set");
                let r = self.core().lookup_failed(vr, sel, setting);
                self.refused(func, r)
            }
        }
    }

    pub fn set_float64(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        self.set_values(
            Func::SetFloat64,
            &FLOAT64,
            vrs,
            values,
            core_instance::check_real,
            core_instance::write_real,
        )
    }

    pub fn set_int32(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.set_values(
            Func::SetInt32,
            &INT32,
            vrs,
            values,
            |k, x| core_instance::check_integer(k, Some(x)),
            core_instance::write_integer,
        )
    }

    /// `fmi3SetInt64`: the Enumerations (a value beyond `i32` is no item of any).
    pub fn set_int64(&mut self, vrs: &[u32], values: &[i64]) -> CallResult {
        self.set_values(
            Func::SetInt64,
            &INT64,
            vrs,
            values,
            |k, x| core_instance::check_integer(k, i32::try_from(x).ok()),
            |k, m, x| core_instance::write_integer(k, m, x as i32),
        )
    }

    /// Booleans as `fmi3Boolean`: 0 is false, any other value true.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[u8]) -> CallResult {
        self.set_c_booleans(Func::SetBoolean, &BOOLEAN, vrs, values)
    }

    /// `values[i]` is `Err` for bytes that are not UTF-8.
    pub fn set_string(&mut self, vrs: &[u32], values: &[Result<&str, &[u8]>]) -> CallResult {
        self.set_strings(Func::SetString, &STRING, vrs, values)
    }

    // ----- stepping -------------------------------------------------------------------------

    /// `fmi3DoStep` from `tc` with step `h`: the status and the output arguments (set on
    /// success and on a refused step alike, see [`StepReport`]).
    #[inline(always)]
    pub fn do_step(&mut self, tc: f64, h: f64) -> (CallResult, StepReport) {
        let r = self.step(tc, h);
        let report = StepReport {
            event_handling_needed: false,
            terminate_simulation: r == Ok(Status::Discard) && self.core().terminate_requested(),
            early_return: false,
            last_successful_time: self.time(),
        };
        (r, report)
    }

    /// Functions these FMUs do not offer: `fmi3Error` naming the capability that is missing.
    /// A Model Exchange function of a Co-Simulation-only model is refused so in every live
    /// state (its state table is that of an interface the model does not have).
    pub fn unsupported(&mut self, func: Func) -> CallResult {
        if !func.is_model_exchange() || self.phase() == crate::fmi3::Phase::Fatal {
            self.check(func)?;
        }
        let why = unsupported_reason(func);
        self.fail(func, Status::Error, format_args!("not supported: {why}"))
    }
}

impl Func {
    /// The functions of the Model Exchange interface (section 3.2 of FMI 3.0.2), with
    /// `fmi3EnterEventMode` and `fmi3UpdateDiscreteStates`.
    pub fn is_model_exchange(self) -> bool {
        use Func::*;
        matches!(
            self,
            EnterEventMode
                | UpdateDiscreteStates
                | EnterContinuousTimeMode
                | CompletedIntegratorStep
                | SetTime
                | SetContinuousStates
                | GetContinuousStateDerivatives
                | GetEventIndicators
                | GetContinuousStates
                | GetNominalsOfContinuousStates
                | GetNumberOfEventIndicators
                | GetNumberOfContinuousStates
        )
    }
}

/// Why a function is not offered, quoting the capability flags ([`FMI3`]) and the interface
/// types the model description declares (Co-Simulation only).
pub fn unsupported_reason(func: Func) -> &'static str {
    use Func::*;
    match func {
        EnterEventMode | UpdateDiscreteStates if !FMI3.has_event_mode => {
            "hasEventMode is false: these FMUs have no Event Mode (instantiate with eventModeUsed = false)"
        }
        EvaluateDiscreteStates if !FMI3.provides_evaluate_discrete_states => {
            "providesEvaluateDiscreteStates is false"
        }
        EnterStepMode if !FMI3.has_event_mode => {
            "there is no Event Mode to leave: fmi3ExitInitializationMode enters Step Mode (hasEventMode is false)"
        }
        GetClock | SetClock | GetIntervalDecimal | GetIntervalFraction | GetShiftDecimal
        | GetShiftFraction | SetIntervalDecimal | SetIntervalFraction | SetShiftDecimal
        | SetShiftFraction => "these FMUs declare no clocks",
        EnterConfigurationMode | ExitConfigurationMode => {
            "these FMUs have no structural parameters (no Configuration Mode)"
        }
        GetNumberOfVariableDependencies | GetVariableDependencies
            if !FMI3.provides_per_element_dependencies =>
        {
            "providesPerElementDependencies is false (the dependencies are in modelDescription.xml)"
        }
        GetDirectionalDerivative if !FMI3.provides_directional_derivatives => {
            "providesDirectionalDerivatives is false"
        }
        GetAdjointDerivative if !FMI3.provides_adjoint_derivatives => {
            "providesAdjointDerivatives is false"
        }
        GetOutputDerivatives if FMI3.max_output_derivative_order == 0 => {
            "maxOutputDerivativeOrder is 0"
        }
        f if f.is_model_exchange() => {
            "Model Exchange: this FMU implements Co-Simulation only (no <ModelExchange>)"
        }
        ActivateModelPartition => {
            "Scheduled Execution: these FMUs implement Co-Simulation only (no <ScheduledExecution>)"
        }
        _ => "not offered by these FMUs",
    }
}

#[cfg(test)]
#[path = "instance_tests.rs"]
mod tests;
