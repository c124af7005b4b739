//! One sample of the controller in the order of SPEC section 1 (sample and hold) and 2.i: the
//! observer turns the measured z, vz into z_hat, vz_hat, the selected law computes the thrust
//! from them, the observer is told the acceleration of that command, then the estimators (or the
//! super-twisting integral) advance over the step. [`State`] is everything kept between samples:
//! plain data, what the FMU's state (`fmi2GetFMUstate`) serializes and a flight computer keeps in
//! RAM. Every user of the law (the FMU, the C API, the firmware) steps it through here.
#![forbid(unsafe_code)]

use crate::law::{self, Inputs, Law, LnB, Params, Sample, States};
use crate::observer::{Filter, Observer};

/// Everything the controller keeps between samples.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct State {
    /// m_hat, d_hat and the super-twisting integral I at the current time.
    pub estimates: States,
    /// The observer's state (SPEC 2.i).
    pub filter: Filter,
    /// ln b of the learning rate, kept while b does not change (a cache: not part of the FMU
    /// state; any two compare equal).
    pub ln_b: LnB,
}

/// What a sample holds until the next one (SPEC section 3's outputs).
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

impl State {
    /// The state at initialization (`fmi2ExitInitializationMode`): the estimates at m_hat_start,
    /// d_hat_start, I = 0, the filter at x = (z, vz, 0) with no sample taken.
    pub fn initial(p: &Params, z: f64, vz: f64) -> State {
        State {
            estimates: States {
                m_hat: p.m_hat_start,
                d_hat: p.d_hat_start,
                st_integral: 0.0,
            },
            filter: Filter::unsampled(z, vz),
            ln_b: LnB::default(),
        }
    }
}

/// The sample of the selected law on `z_hat`, `vz_hat` in place of the measured z, vz, and the
/// outputs it holds.
#[inline]
fn sample_and_hold(
    inputs: &Inputs,
    p: &Params,
    st: &States,
    ln_b: &mut LnB,
    z_hat: f64,
    vz_hat: f64,
) -> (Sample, Outputs) {
    let seen = Inputs {
        z: z_hat,
        vz: vz_hat,
        ..*inputs
    };
    let smp = law::sample_kept(&seen, p, st, ln_b);
    let (m_hat, d_hat) = match p.law {
        Law::LrSmc => (st.m_hat, st.d_hat),
        Law::StSmc => (p.m_nominal, 0.0),
    };
    let out = Outputs {
        thrust: smp.thrust,
        m_hat,
        d_hat,
        s: smp.s,
        e: smp.e,
        saturated: smp.saturated,
        z_hat,
        vz_hat,
    };
    (smp, out)
}

/// Initialization: the state of [`State::initial`] and the outputs of the law on the raw
/// inputs, advancing nothing (SPEC 2.i: the first step samples).
pub fn initialize(p: &Params, inputs: &Inputs) -> (State, Sample, Outputs) {
    let mut state = State::initial(p, inputs.z, inputs.vz);
    let (smp, out) = sample_and_hold(
        inputs,
        p,
        &state.estimates,
        &mut state.ln_b,
        inputs.z,
        inputs.vz,
    );
    (state, smp, out)
}

/// One sample at the start of a step of length `h` [s]: observer, law, the command's
/// acceleration for the observer's next prediction, then the estimators advanced to the end of
/// the step. Returns the sample (its flags, e.g. `tilt_floored`, for a caller that logs) and
/// the outputs to hold over the step.
pub fn step(state: &mut State, p: &Params, inputs: &Inputs, h: f64) -> (Sample, Outputs) {
    let (z, vz) = (inputs.z, inputs.vz);
    let kalman = p.observer == Observer::Kalman;
    let (z_hat, vz_hat) = if kalman {
        state.filter.sample(z, vz, &p.tuning)
    } else {
        // Off: the raw inputs; switched on again, the filter restarts at that sample.
        state.filter.sampled = false;
        (z, vz)
    };
    let (smp, out) = sample_and_hold(inputs, p, &state.estimates, &mut state.ln_b, z_hat, vz_hat);
    if kalman {
        let a = law::commanded_acceleration(&smp, &state.estimates, p);
        state.filter.commanded(a, h);
    }
    law::advance(&mut state.estimates, &smp, p, h);
    (smp, out)
}
