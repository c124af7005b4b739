//! The AltitudeController model: the LR-SMC law with its estimator and the super-twisting
//! baseline (see [`law`]) behind the Kalman observer of SPEC 2.i (see [`observer`]), wrapped as
//! an FMI model with the sample-and-hold semantics of SPEC section 1: `fmi2DoStep(tc, h)` samples
//! the inputs, filters them, computes thrust(tc) and holds it, then advances the estimators to
//! tc + h.
#![forbid(unsafe_code)]

pub use hoverload_law::controller::Outputs;
pub use hoverload_law::params::Codes;
pub use hoverload_law::{law, observer};
mod variables;

use crate::core::model::{DefaultExperiment, ModelInfo, StepContext, StepOutcome};
use crate::core::snapshot::{StateReader, StateWriter};
use crate::core::{EnumType, Model, Variable};
use hoverload_law::controller::{self, State};
use hoverload_law::law::{
    Adaptation, AntiWindup, DerivativeForm, Inputs, Law, Params, Regressor, Sample,
};
use hoverload_law::observer::Observer;
use hoverload_law::params;

/// The controller as an FMI model: table variables plus hidden states.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AltitudeController {
    pub inputs: Inputs,
    pub outputs: Outputs,
    /// Parameters; the enumeration fields follow `codes`.
    pub params: Params,
    /// The enumeration parameters as the FMI integers the table stores; decoded into `params`
    /// at each sample (the layer refuses any code that is not an item).
    pub codes: Codes,
    /// Hidden: the law's state between samples (estimates and observer).
    pub state: State,
    /// Hidden: the tilt-floor warning has been logged.
    pub tilt_warned: bool,
}

/// An enumeration type of the model description, from the law crate's items of the switch.
macro_rules! enum_type {
    ($name:ident, $t:ty) => {
        pub static $name: EnumType = EnumType {
            name: <$t>::TYPE_NAME,
            description: <$t>::DESCRIPTION,
            items: <$t>::ITEMS,
        };
    };
}

enum_type!(LAW, Law);
enum_type!(DERIVATIVE_FORM, DerivativeForm);
enum_type!(ADAPTATION, Adaptation);
enum_type!(ANTI_WINDUP, AntiWindup);
enum_type!(REGRESSOR, Regressor);
enum_type!(OBSERVER, Observer);

impl AltitudeController {
    /// Decode the enumeration codes into `params` (a code that is no item cannot get in: the
    /// layer refuses it; were one there, the switch would keep its previous variant).
    fn decode_codes(&mut self) {
        let _ = self.codes.apply(&mut self.params);
    }

    /// `params` with the switches of `codes` (validation reads the codes, which may have been
    /// set after the last sample).
    fn decoded(&self) -> Params {
        let mut p = self.params;
        let _ = self.codes.apply(&mut p);
        p
    }

    /// Hold the outputs of a sample, logging the tilt floor's warning once.
    fn hold(&mut self, smp: &Sample, out: Outputs, ctx: &mut StepContext<'_>) {
        if smp.tilt_floored && !self.tilt_warned {
            self.tilt_warned = true;
            ctx.warn(format_args!(
                "cos(phi)*cos(theta) = {:.6} is below cos_tilt_min = {}; the thrust is computed with the floor (logged once)",
                law::tilt_factor(self.inputs.phi, self.inputs.theta),
                self.params.cos_tilt_min
            ));
        }
        self.outputs = out;
    }
}

impl Model for AltitudeController {
    const INFO: ModelInfo = ModelInfo {
        model_identifier: "AltitudeController",
        model_name: "AltitudeController",
        guid: "{3b8f1e6c-d2a7-4c59-9e04-5f7a2c61b8d3}",
        description: "Quadrotor altitude controller for variable payloads: learning-rate sliding-mode control (LR-SMC) with online mass and disturbance estimation, and a super-twisting baseline",
        author: "Hoverload",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: DefaultExperiment {
            start_time: 0.0,
            stop_time: 10.0,
            step_size: 0.001,
        },
    };

    fn variables() -> &'static [Variable<Self>] {
        variables::TABLE
    }

    fn enum_types() -> &'static [&'static EnumType] {
        static TYPES: [&EnumType; 6] = [
            &LAW,
            &DERIVATIVE_FORM,
            &ADAPTATION,
            &ANTI_WINDUP,
            &REGRESSOR,
            &OBSERVER,
        ];
        &TYPES
    }

    fn validate(&self, initialized: bool) -> Result<(), String> {
        params::consistency(&self.decoded(), initialized).map_err(|why| why.to_string())
    }

    fn initialize(&mut self, _time: f64, ctx: &mut StepContext<'_>) {
        self.decode_codes();
        // SPEC 2.i: the outputs with x = (z, vz, 0), advancing nothing; the first step samples.
        let (state, smp, out) = controller::initialize(&self.params, &self.inputs);
        self.state = state;
        self.hold(&smp, out, ctx);
    }

    fn do_step(&mut self, _time: f64, h: f64, ctx: &mut StepContext<'_>) -> StepOutcome {
        self.decode_codes();
        let (smp, out) = controller::step(&mut self.state, &self.params, &self.inputs, h);
        self.hold(&smp, out, ctx);
        StepOutcome::Completed
    }

    /// The hidden state, after the table variables (the snapshot's GUID identifies this layout:
    /// the observer's fields came with the v3 GUID, so a v2 state is refused as foreign):
    /// m_hat, d_hat, I, the tilt warning flag, then the observer's x (3), P (9, row-major),
    /// a_prev, h_prev and its `sampled` flag.
    fn write_hidden(&self, w: &mut StateWriter) {
        w.f64(self.state.estimates.m_hat);
        w.f64(self.state.estimates.d_hat);
        w.f64(self.state.estimates.st_integral);
        w.bool(self.tilt_warned);
        let f = &self.state.filter;
        for v in f.x.iter().chain(f.p.iter().flatten()) {
            w.f64(*v);
        }
        w.f64(f.a_prev);
        w.f64(f.h_prev);
        w.bool(f.sampled);
    }

    fn read_hidden(&mut self, r: &mut StateReader<'_>) -> Result<(), String> {
        for (name, x) in [
            ("m_hat", &mut self.state.estimates.m_hat),
            ("d_hat", &mut self.state.estimates.d_hat),
            ("st_integral", &mut self.state.estimates.st_integral),
        ] {
            *x = r.f64()?;
            if !x.is_finite() {
                return Err(format!("estimator state {name} = {x} is not finite"));
            }
        }
        self.tilt_warned = r.bool()?;
        let f = &mut self.state.filter;
        for (i, x) in f.x.iter_mut().chain(f.p.iter_mut().flatten()).enumerate() {
            *x = r.f64()?;
            if !x.is_finite() {
                let name = if i < 3 { "x" } else { "P" };
                return Err(format!("observer state {name} = {x} is not finite"));
            }
        }
        for (name, x) in [("a_prev", &mut f.a_prev), ("h_prev", &mut f.h_prev)] {
            *x = r.f64()?;
            if !x.is_finite() {
                return Err(format!("observer state {name} = {x} is not finite"));
            }
        }
        f.sampled = r.bool()?;
        Ok(())
    }
}

#[cfg(test)]
mod estimator_tests;
#[cfg(test)]
mod observer_tests;
#[cfg(test)]
mod tests;
