//! The AltitudeController model: the LR-SMC law with its estimator and the super-twisting
//! baseline (see [`law`]) behind the Kalman observer of SPEC 2.i (see [`observer`]), wrapped as
//! an FMI model with the sample-and-hold semantics of SPEC section 1: `fmi2DoStep(tc, h)` samples
//! the inputs, filters them, computes thrust(tc) and holds it, then advances the estimators to
//! tc + h.
#![forbid(unsafe_code)]

pub mod law;
pub mod observer;
mod variables;

use crate::core::model::{DefaultExperiment, ModelInfo, StepContext, StepOutcome};
use crate::core::snapshot::{StateReader, StateWriter};
use crate::core::{EnumType, Model, Variable};
use law::{Adaptation, AntiWindup, DerivativeForm, Inputs, Law, Params, Regressor, Sample, States};
use observer::{Filter, Observer};

/// The held outputs of the last sample.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Outputs {
    /// thrust [N]: commanded total thrust.
    pub thrust: f64,
    /// m_hat [kg]: the mass estimate used for this sample (m_nominal under ST-SMC).
    pub m_hat: f64,
    /// d_hat [N]: the disturbance estimate used for this sample (0 under ST-SMC).
    pub d_hat: f64,
    /// s [m/s]: sliding variable.
    pub s: f64,
    /// e [m]: altitude error.
    pub e: f64,
    /// The command hit a thrust limit.
    pub saturated: bool,
    /// z_hat [m]: the altitude the law ran on (the observer's estimate; z with `observer=off`).
    pub z_hat: f64,
    /// vz_hat [m/s]: the vertical velocity the law ran on (vz with `observer=off`).
    pub vz_hat: f64,
}

/// Enumeration parameters as the FMI integers the table stores; decoded into [`Params`] at
/// each sample (the layer refuses any code that is not an item).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Codes {
    pub law: i32,
    pub derivative_form: i32,
    pub adaptation: i32,
    pub anti_windup: i32,
    pub regressor: i32,
    pub observer: i32,
}

/// The controller as an FMI model: table variables plus hidden states.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AltitudeController {
    pub inputs: Inputs,
    pub outputs: Outputs,
    /// Parameters; the enumeration fields follow `codes`.
    pub params: Params,
    pub codes: Codes,
    /// m_hat_start [kg], d_hat_start [N]: initial estimates (fixed parameters).
    pub m_hat_start: f64,
    pub d_hat_start: f64,
    /// Hidden: estimator and integrator states at the current time.
    pub states: States,
    /// Hidden: the observer's state (SPEC 2.i).
    pub filter: Filter,
    /// Hidden: the tilt-floor warning has been logged.
    pub tilt_warned: bool,
}

pub static LAW: EnumType = EnumType {
    name: "Law",
    description: "Control law computing the thrust",
    items: &[
        (
            "lrsmc",
            1,
            "Learning-rate sliding-mode control with mass and disturbance estimation (the paper's controller)",
        ),
        (
            "stsmc",
            2,
            "Super-twisting sliding-mode baseline with fixed nominal mass (eq. 29)",
        ),
    ],
};

pub static DERIVATIVE_FORM: EnumType = EnumType {
    name: "DerivativeForm",
    description: "Form of the time derivative of the power term beta*P(e)",
    items: &[
        (
            "exact",
            1,
            "beta*r*|e|^(r-1)*e', the true derivative (default)",
        ),
        (
            "printed",
            2,
            "beta*r*e^r*e' as eqs. 15/21 print it (diverges on reference steps)",
        ),
    ],
};

pub static ADAPTATION: EnumType = EnumType {
    name: "Adaptation",
    description: "When the estimator of eq. 26 integrates",
    items: &[
        ("boundary_layer", 1, "Only while |s| <= delta (default)"),
        (
            "always",
            2,
            "Always, the paper as printed (diverges on reference steps)",
        ),
        (
            "off",
            3,
            "Never: m_hat and d_hat stay at their start values",
        ),
    ],
};

pub static ANTI_WINDUP: EnumType = EnumType {
    name: "AntiWindup",
    description: "What a thrust limit does to the estimators (m_hat, d_hat; the super-twisting integral)",
    items: &[
        (
            "freeze",
            1,
            "Hold them over a step where the unlimited command is beyond a limit and their update would push it further (default)",
        ),
        (
            "off",
            2,
            "Integrate whatever the limit (v1; winds up at a limit)",
        ),
    ],
};

pub static REGRESSOR: EnumType = EnumType {
    name: "Regressor",
    description: "Regressor rho of the mass law m_hat' = -gamma2*s*rho",
    items: &[
        (
            "desired",
            1,
            "rho = g + az_ref, on the reference trajectory: unbiased by sensor noise (default)",
        ),
        (
            "command",
            2,
            "rho = u_hat_1z, eq. 26 as printed (v1; sensor noise makes m_hat drift up)",
        ),
    ],
};

pub static OBSERVER: EnumType = EnumType {
    name: "Observer",
    description: "State observer in front of the law: what z and vz the law runs on",
    items: &[
        (
            "kalman",
            1,
            "Three-state Kalman filter (altitude, vertical velocity, acceleration bias) predicted with the law's own command (default)",
        ),
        (
            "off",
            2,
            "The law on the measured z and vz (v2; for a master that already feeds filtered estimates)",
        ),
    ],
};

impl AltitudeController {
    /// Decode the enumeration codes into `params`.
    fn decode_codes(&mut self) {
        let (c, p) = (&self.codes, &mut self.params);
        p.law = if c.law == Law::StSmc as i32 {
            Law::StSmc
        } else {
            Law::LrSmc
        };
        p.derivative_form = if c.derivative_form == DerivativeForm::Printed as i32 {
            DerivativeForm::Printed
        } else {
            DerivativeForm::Exact
        };
        p.adaptation = match c.adaptation {
            2 => Adaptation::Always,
            3 => Adaptation::Off,
            _ => Adaptation::BoundaryLayer,
        };
        p.anti_windup = if c.anti_windup == AntiWindup::Off as i32 {
            AntiWindup::Off
        } else {
            AntiWindup::Freeze
        };
        p.regressor = if c.regressor == Regressor::Command as i32 {
            Regressor::Command
        } else {
            Regressor::Desired
        };
        p.observer = if c.observer == Observer::Off as i32 {
            Observer::Off
        } else {
            Observer::Kalman
        };
    }

    /// Compute the sample at the current inputs and states, and hold it as the outputs. The law
    /// runs on `z_hat`, `vz_hat` in place of the measured z, vz.
    fn sample_and_hold(&mut self, z_hat: f64, vz_hat: f64, ctx: &mut StepContext<'_>) -> Sample {
        let p = &self.params;
        let seen = Inputs {
            z: z_hat,
            vz: vz_hat,
            ..self.inputs
        };
        let smp = law::sample(&seen, p, &self.states);
        if smp.tilt_floored && !self.tilt_warned {
            self.tilt_warned = true;
            ctx.warn(format_args!(
                "cos(phi)*cos(theta) = {:.6} is below cos_tilt_min = {}; the thrust is computed with the floor (logged once)",
                law::tilt_factor(self.inputs.phi, self.inputs.theta),
                p.cos_tilt_min
            ));
        }
        let (m_hat, d_hat) = match p.law {
            Law::LrSmc => (self.states.m_hat, self.states.d_hat),
            Law::StSmc => (p.m_nominal, 0.0),
        };
        self.outputs = Outputs {
            thrust: smp.thrust,
            m_hat,
            d_hat,
            s: smp.s,
            e: smp.e,
            saturated: smp.saturated,
            z_hat,
            vz_hat,
        };
        smp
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
        let r = &self.params;
        let mut problems = Vec::new();
        if r.thrust_min > r.thrust_max {
            problems.push(format!(
                "thrust_min = {} > thrust_max = {}",
                r.thrust_min, r.thrust_max
            ));
        }
        if r.m_hat_min > r.m_hat_max {
            problems.push(format!(
                "m_hat_min = {} > m_hat_max = {}",
                r.m_hat_min, r.m_hat_max
            ));
        }
        if !initialized
            && self.codes.law == Law::LrSmc as i32
            && !(r.m_hat_min <= self.m_hat_start && self.m_hat_start <= r.m_hat_max)
        {
            problems.push(format!(
                "m_hat_start = {} outside [m_hat_min, m_hat_max] = [{}, {}]",
                self.m_hat_start, r.m_hat_min, r.m_hat_max
            ));
        }
        if problems.is_empty() {
            Ok(())
        } else {
            Err(problems.join("; "))
        }
    }

    fn initialize(&mut self, _time: f64, ctx: &mut StepContext<'_>) {
        self.states = States {
            m_hat: self.m_hat_start,
            d_hat: self.d_hat_start,
            st_integral: 0.0,
        };
        // SPEC 2.i: the outputs with x = (z, vz, 0), advancing nothing; the first step samples.
        let (z, vz) = (self.inputs.z, self.inputs.vz);
        self.filter = Filter::unsampled(z, vz);
        self.decode_codes();
        self.sample_and_hold(z, vz, ctx);
    }

    fn do_step(&mut self, _time: f64, h: f64, ctx: &mut StepContext<'_>) -> StepOutcome {
        self.decode_codes();
        let (z, vz) = (self.inputs.z, self.inputs.vz);
        let kalman = self.params.observer == Observer::Kalman;
        let (z_hat, vz_hat) = if kalman {
            self.filter.sample(z, vz, &self.params.tuning)
        } else {
            // Off: the raw inputs; switched on again, the filter restarts at that sample.
            self.filter.sampled = false;
            (z, vz)
        };
        let smp = self.sample_and_hold(z_hat, vz_hat, ctx);
        if kalman {
            let a = law::commanded_acceleration(&smp, &self.states, &self.params);
            self.filter.commanded(a, h);
        }
        law::advance(&mut self.states, &smp, &self.params, h);
        StepOutcome::Completed
    }

    /// The hidden state, after the table variables (the snapshot's GUID identifies this layout:
    /// the observer's fields came with the v3 GUID, so a v2 state is refused as foreign):
    /// m_hat, d_hat, I, the tilt warning flag, then the observer's x (3), P (9, row-major),
    /// a_prev, h_prev and its `sampled` flag.
    fn write_hidden(&self, w: &mut StateWriter) {
        w.f64(self.states.m_hat);
        w.f64(self.states.d_hat);
        w.f64(self.states.st_integral);
        w.bool(self.tilt_warned);
        let f = &self.filter;
        for v in f.x.iter().chain(f.p.iter().flatten()) {
            w.f64(*v);
        }
        w.f64(f.a_prev);
        w.f64(f.h_prev);
        w.bool(f.sampled);
    }

    fn read_hidden(&mut self, r: &mut StateReader<'_>) -> Result<(), String> {
        for (name, x) in [
            ("m_hat", &mut self.states.m_hat),
            ("d_hat", &mut self.states.d_hat),
            ("st_integral", &mut self.states.st_integral),
        ] {
            *x = r.f64()?;
            if !x.is_finite() {
                return Err(format!("estimator state {name} = {x} is not finite"));
            }
        }
        self.tilt_warned = r.bool()?;
        let f = &mut self.filter;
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
mod math_tests;
#[cfg(test)]
mod observer_tests;
#[cfg(test)]
mod tests;
