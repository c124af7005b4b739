//! One FMI 2.0 instance in safe Rust: the shared [`LayerInstance`] glue (state check,
//! refusals, life cycle, stepping, FMU states) with the [`Fmi2`] layer, plus what only FMI 2.0
//! has: `fmi2SetupExperiment`, its typed getters and setters (Integer serves Enumerations), the
//! status functions and the reasons of its unsupported functions. The C boundary (`abi`) only
//! converts pointers to slices and calls in here.
#![forbid(unsafe_code)]

use crate::core::capabilities::FMI2;
use crate::core::instance as core_instance;
use crate::core::layer::LayerInstance;
use crate::core::variables::{BaseType, TypeSel};
use crate::core::{Category, Model, Status};
use crate::fmi2::TYPE_NAMES;
use crate::fmi2::state_machine::{Fmi2, Func};

/// `fmi2StatusKind` values.
pub const STATUS_KIND_DO_STEP: i32 = 0;
pub const STATUS_KIND_PENDING: i32 = 1;
pub const STATUS_KIND_LAST_SUCCESSFUL_TIME: i32 = 2;
pub const STATUS_KIND_TERMINATED: i32 = 3;

pub use crate::core::layer::CallResult;

const fn sel(accepts: u8, name: &'static str) -> TypeSel {
    TypeSel {
        accepts,
        name,
        names: &TYPE_NAMES,
    }
}
const REAL: TypeSel = sel(BaseType::Real.bit(), "Real");
/// `fmi2GetInteger`/`fmi2SetInteger` serve Integers and Enumerations.
const INTEGER: TypeSel = sel(
    BaseType::Integer.bit() | BaseType::Enumeration.bit(),
    "Integer",
);
const BOOLEAN: TypeSel = sel(BaseType::Boolean.bit(), "Boolean");
const STRING: TypeSel = sel(BaseType::String.bit(), "String");

/// An FMI 2.0 instance of model `M`: the shared instance glue with the FMI 2.0 layer.
pub type Instance<M> = LayerInstance<M, Fmi2>;

impl<M: Model> Instance<M> {
    // ----- life cycle -----------------------------------------------------------------------

    /// `fmi2SetupExperiment`: the start time and the stop time a step may not pass.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> CallResult {
        const F: Func = Func::SetupExperiment;
        self.check(F)?;
        self.set_experiment(F, start, stop)
    }

    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.check(Func::EnterInitializationMode)?;
        let t = self.time();
        self.begin_initialization(format_args!("entered initialization mode at t = {t}"))
    }

    // ----- get / set ------------------------------------------------------------------------

    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> CallResult {
        self.get_values(
            Func::GetReal,
            &REAL,
            vrs,
            values,
            core_instance::read_real,
            core_instance::no_special,
        )
    }

    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> CallResult {
        self.get_values(
            Func::GetInteger,
            &INTEGER,
            vrs,
            values,
            core_instance::read_integer,
            core_instance::no_special,
        )
    }

    /// Booleans as `fmi2Boolean` (1 = true, 0 = false).
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [i32]) -> CallResult {
        self.get_values(
            Func::GetBoolean,
            &BOOLEAN,
            vrs,
            values,
            |k, m| core_instance::read_boolean(k, m) as i32,
            core_instance::no_special,
        )
    }

    /// Strings are handed to `out` one by one (the C layer keeps them alive).
    pub fn get_string(&mut self, vrs: &[u32], out: impl FnMut(usize, &str)) -> CallResult {
        self.get_strings(Func::GetString, &STRING, vrs, out)
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        self.set_values(
            Func::SetReal,
            &REAL,
            vrs,
            values,
            core_instance::check_real,
            core_instance::write_real,
        )
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.set_values(
            Func::SetInteger,
            &INTEGER,
            vrs,
            values,
            |k, x| core_instance::check_integer(k, Some(x)),
            core_instance::write_integer,
        )
    }

    /// Booleans as `fmi2Boolean`: 0 is false, any other value true (C convention).
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.set_c_booleans(Func::SetBoolean, &BOOLEAN, vrs, values)
    }

    /// `values[i]` is `Err` for bytes that are not UTF-8.
    pub fn set_string(&mut self, vrs: &[u32], values: &[Result<&str, &[u8]>]) -> CallResult {
        self.set_strings(Func::SetString, &STRING, vrs, values)
    }

    // ----- stepping -------------------------------------------------------------------------

    /// `fmi2DoStep`: a discarded step moves to stepFailed, one past the stop time is an error.
    pub fn do_step(&mut self, tc: f64, h: f64) -> CallResult {
        self.step(tc, h)
    }

    /// The state check of a Co-Simulation-only function (the status functions), plus the
    /// interface check: terminated is a state of both interface types.
    fn check_cs(&mut self, func: Func) -> CallResult<()> {
        self.check(func)?;
        if self.is_model_exchange() {
            return self.fail(
                func,
                Status::Error,
                format_args!(
                    "a Co-Simulation function; this instance was instantiated for Model Exchange"
                ),
            );
        }
        Ok(())
    }

    fn unsupported_status(&mut self, func: Func, kind: i32) -> CallResult {
        self.check_cs(func)?;
        let what = match kind {
            STATUS_KIND_DO_STEP => "fmi2DoStepStatus (this FMU never returns fmi2Pending)",
            STATUS_KIND_PENDING => "fmi2PendingStatus (this FMU never returns fmi2Pending)",
            STATUS_KIND_LAST_SUCCESSFUL_TIME => "fmi2LastSuccessfulTime (ask fmi2GetRealStatus)",
            STATUS_KIND_TERMINATED => "fmi2Terminated (ask fmi2GetBooleanStatus)",
            _ => "an unknown status kind",
        };
        self.log(
            Status::Discard,
            Category::StatusDiscard,
            format_args!(
                "{}: status kind {kind} is {what}; not provided",
                func.name()
            ),
        );
        Ok(Status::Discard)
    }

    pub fn get_status(&mut self, kind: i32) -> CallResult {
        self.unsupported_status(Func::GetStatus, kind)
    }
    pub fn get_integer_status(&mut self, kind: i32) -> CallResult {
        self.unsupported_status(Func::GetIntegerStatus, kind)
    }
    pub fn get_string_status(&mut self, kind: i32) -> CallResult {
        self.unsupported_status(Func::GetStringStatus, kind)
    }

    pub fn get_real_status(&mut self, kind: i32, value: &mut f64) -> CallResult {
        if kind == STATUS_KIND_LAST_SUCCESSFUL_TIME {
            self.check_cs(Func::GetRealStatus)?;
            *value = self.core().last_successful_time();
            Ok(Status::Ok)
        } else {
            self.unsupported_status(Func::GetRealStatus, kind)
        }
    }

    pub fn get_boolean_status(&mut self, kind: i32, value: &mut bool) -> CallResult {
        if kind == STATUS_KIND_TERMINATED {
            self.check_cs(Func::GetBooleanStatus)?;
            *value = self.core().terminate_requested();
            Ok(Status::Ok)
        } else {
            self.unsupported_status(Func::GetBooleanStatus, kind)
        }
    }

    /// Functions of the standard this FMU does not provide (capability flags false).
    pub fn unsupported(&mut self, func: Func) -> CallResult {
        self.check(func)?;
        let why = match func {
            Func::GetDirectionalDerivative if !FMI2.provides_directional_derivative => {
                "providesDirectionalDerivative is false"
            }
            Func::SetRealInputDerivatives if !FMI2.can_interpolate_inputs => {
                "canInterpolateInputs is false"
            }
            Func::GetRealOutputDerivatives if FMI2.max_output_derivative_order == 0 => {
                "maxOutputDerivativeOrder is 0"
            }
            _ => "not supported by this FMU",
        };
        self.fail(func, Status::Error, format_args!("not supported: {why}"))
    }
}

#[cfg(test)]
#[path = "instance_tests.rs"]
mod tests;
