//! The observer of SPEC 2.i through the model: a_prev with the clamped thrust, the floored tilt
//! and super-twisting's nominal mass set through the codes and parameters, and retuning between
//! steps. The filter's own tests (an independent computation, the Riccati steady state,
//! noise-free tracking) and the sample sequence's (first-sample rule, off and on, `observer =
//! off` is v2 bit for bit) are in the law crate (law/src/tests/observer_tests.rs,
//! controller_tests.rs).

use super::AltitudeController;
use crate::core::model::StepContext;
use crate::core::{Category, Model, Status};
use std::fmt;

// ----- the observer in the model -------------------------------------------------------------

fn ctx_run<R>(f: impl FnOnce(&mut StepContext<'_>) -> R) -> R {
    let mut emit = |_: Status, _: Category, _: fmt::Arguments<'_>| {};
    let mut ctx = StepContext::new(&mut emit);
    f(&mut ctx)
}

#[test]
fn model_a_prev_uses_the_clamped_thrust_the_floored_tilt_and_stsmc_nominal_mass() {
    // Tilt below the floor (cos = 0.27 < 0.5) and a thrust limit reached.
    let mut m = AltitudeController::with_start_values();
    m.inputs.phi = 1.3;
    m.inputs.z = -1.0; // far below the reference: the command saturates at thrust_max
    m.params.thrust_max = 30.0;
    ctx_run(|c| m.initialize(0.0, c));
    ctx_run(|c| m.do_step(0.0, 1e-3, c));
    assert!(m.outputs.saturated);
    assert_eq!(m.outputs.thrust, 30.0);
    assert_eq!(m.state.filter.a_prev, (30.0 * 0.5 + 0.0) / 2.0 - 9.8);
    // Super-twisting: m_nominal and 0, whatever m_hat_start / d_hat_start say.
    let mut m = AltitudeController::with_start_values();
    m.codes.law = 2;
    m.params.m_nominal = 2.5;
    m.params.m_hat_start = 4.0;
    m.params.d_hat_start = 3.0;
    m.inputs.z = 0.1;
    ctx_run(|c| m.initialize(0.0, c));
    ctx_run(|c| m.do_step(0.0, 1e-3, c));
    assert_eq!(m.state.filter.a_prev, m.outputs.thrust / 2.5 - 9.8);
}

#[test]
fn model_retuned_noise_acts_at_the_next_update() {
    // Two models with the same history; one gets sigma_z = 1 m before the last step: it trusts
    // the altitude sample less, so a 0.1 m jump moves its z_hat less.
    let run = |sigma_last: f64| {
        let mut m = AltitudeController::with_start_values();
        m.inputs.z = 5.0;
        m.inputs.z_ref = 5.0;
        ctx_run(|c| m.initialize(0.0, c));
        for k in 0..100 {
            ctx_run(|c| m.do_step(k as f64 * 1e-3, 1e-3, c));
        }
        m.params.tuning.sigma_z = sigma_last;
        m.inputs.z = 5.1;
        ctx_run(|c| m.do_step(0.1, 1e-3, c));
        m.outputs.z_hat - 5.0
    };
    let (default, loose) = (run(0.01), run(1.0));
    assert!(
        default > 0.0 && loose > 0.0 && loose < 0.1 * default,
        "{default} {loose}"
    );
}
