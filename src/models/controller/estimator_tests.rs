//! The v2 estimator's switches (SPEC 2.g anti-windup, 2.h regressor) through the model: both
//! decoded from their enumeration codes at every sample. The estimator's own tests (every branch
//! of the freeze rule, the regressor's push, the freeze = off property) are in the law crate
//! (law/src/tests/estimator_tests.rs).
#![allow(clippy::neg_multiply)]

use super::AltitudeController;
use super::law::{AntiWindup, Regressor};
use crate::core::Model;
use crate::core::model::StepContext;
use crate::core::{Category, Status};
use std::fmt;

const H: f64 = 1e-3;

/// a = a0 + (b^|e'| - 1)*|e'| at |e'| = 0.5 with Table 2's gains.
fn a_half() -> f64 {
    10.0 + (f64::powf(3.0, 0.5) - 1.0) * 0.5
}

/// u_hat_1z at e = 0, e' = -0.5 (s = -0.5, inside the layer): about 21.5 m/s2.
fn u1z_neg() -> f64 {
    9.8 + a_half() * 0.5 + 7.5 * f64::sqrt(0.5) * 0.5 + 8.0 * f64::asinh(0.5)
}

#[track_caller]
fn close(actual: f64, expected: f64) {
    let err = (actual - expected).abs() / expected.abs().max(1e-300);
    assert!(err <= 1e-12, "actual {actual:e}, expected {expected:e}");
}

#[test]
fn the_model_decodes_both_switches_at_every_sample() {
    let mut m = AltitudeController::with_start_values();
    m.codes.observer = 2; // the v2 law on the raw inputs
    assert_eq!(
        (m.params.anti_windup, m.params.regressor),
        (AntiWindup::Freeze, Regressor::Desired)
    );
    m.params.thrust_max = 10.0;
    m.inputs.vz = -0.5;
    let mut emit = |_: Status, _: Category, _: fmt::Arguments<'_>| {};
    let mut ctx = StepContext::new(&mut emit);
    m.initialize(0.0, &mut ctx);
    m.do_step(0.0, H, &mut ctx);
    assert_eq!(
        (m.state.estimates.m_hat, m.state.estimates.d_hat),
        (2.0, 0.0),
        "freeze: held"
    );
    // Tuned mid-run: v1 (off + command) integrates with rho = u_hat_1z.
    m.codes.anti_windup = 2;
    m.codes.regressor = 2;
    m.do_step(H, H, &mut ctx);
    assert_eq!(
        (m.params.anti_windup, m.params.regressor),
        (AntiWindup::Off, Regressor::Command)
    );
    close(m.state.estimates.m_hat, 2.0 + H * (-2.0 * -0.5 * u1z_neg()));
}
