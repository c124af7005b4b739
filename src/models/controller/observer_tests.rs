//! The observer of SPEC 2.i through the model: the first-sample rule, what the model predicts
//! with (a_prev, h_prev), switching the observer off and on, retuning, and a property test that
//! `observer = off` is the v2 model bit for bit. The filter's own tests (against an independent
//! computation, the Riccati steady state, noise-free tracking) are in the law crate
//! (law/src/tests/observer_tests.rs).
#![allow(clippy::needless_range_loop)]

use super::AltitudeController;
use super::law::{self, Adaptation, AntiWindup, Inputs, Law, Params, Regressor, States};
use super::observer::{Observer, Tuning};
use crate::core::model::StepContext;
use crate::core::{Category, Model, Status};
use proptest::prelude::*;
use proptest::test_runner::Config;
use std::fmt;

// ----- the observer in the model -------------------------------------------------------------

fn ctx_run<R>(f: impl FnOnce(&mut StepContext<'_>) -> R) -> R {
    let mut emit = |_: Status, _: Category, _: fmt::Arguments<'_>| {};
    let mut ctx = StepContext::new(&mut emit);
    f(&mut ctx)
}

#[test]
fn model_first_sample_rule_and_what_it_predicts_with() {
    let mut m = AltitudeController::with_start_values();
    assert_eq!(m.params.observer, Observer::Kalman);
    m.inputs.z = 4.99;
    m.inputs.vz = 0.01;
    m.inputs.z_ref = 5.0;
    m.inputs.phi = 0.2;
    ctx_run(|c| m.initialize(0.0, c));
    // After initialization: x = (z, vz, 0), nothing sampled; the law ran on the inputs.
    assert_eq!((m.outputs.z_hat, m.outputs.vz_hat), (4.99, 0.01));
    assert!(!m.state.filter.sampled);
    let v2 = law::sample(&m.inputs, &m.params, &m.state.estimates);
    assert_eq!(m.outputs.thrust.to_bits(), v2.thrust.to_bits());
    // The first step: the filter starts at the inputs of that step.
    m.inputs.z = 4.98;
    let (m_hat, d_hat) = (m.state.estimates.m_hat, m.state.estimates.d_hat);
    ctx_run(|c| m.do_step(0.0, 2e-3, c));
    assert!(m.state.filter.sampled);
    assert_eq!(m.state.filter.x, [4.98, 0.01, 0.0]);
    assert_eq!((m.outputs.z_hat, m.outputs.vz_hat), (4.98, 0.01));
    assert_eq!(m.outputs.e, 4.98 - 5.0);
    // a_prev = (T*tilt + d_hat)/m_hat - g with the estimates used for T (before the update).
    let tilt = crate::models::math::cos(0.2); // the cos the law uses (models::math)
    let a = (m.outputs.thrust * tilt + d_hat) / m_hat - 9.8;
    assert_eq!(m.state.filter.a_prev, a);
    assert_eq!(m.state.filter.h_prev, 2e-3);
    assert_ne!(
        m.state.estimates.m_hat, m_hat,
        "the estimator advanced after a_prev was taken"
    );
    // The second step predicts with them: compare with the filter stepped by hand.
    let mut f = m.state.filter;
    let expect = f.sample(4.985, 0.02, &m.params.tuning);
    m.inputs.z = 4.985;
    m.inputs.vz = 0.02;
    ctx_run(|c| m.do_step(2e-3, 1e-3, c));
    assert_eq!((m.outputs.z_hat, m.outputs.vz_hat), expect);
    assert_eq!(m.outputs.e, expect.0 - 5.0);
    // The law ran on (z_hat, vz_hat).
    assert_eq!(m.state.filter.h_prev, 1e-3);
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
fn model_switching_the_observer_off_and_on() {
    let mut m = AltitudeController::with_start_values();
    m.inputs.z = 1.0;
    ctx_run(|c| m.initialize(0.0, c));
    for k in 0..10 {
        m.inputs.z = 1.0 + 0.001 * k as f64;
        ctx_run(|c| m.do_step(k as f64 * 1e-3, 1e-3, c));
    }
    assert!(m.state.filter.sampled);
    // Off: the law on the raw inputs; z_hat, vz_hat are the inputs; the filter is no longer sampled.
    m.codes.observer = 2;
    m.inputs.z = 1.5;
    m.inputs.vz = 0.25;
    let before = (m.inputs, m.state.estimates);
    ctx_run(|c| m.do_step(0.01, 1e-3, c));
    assert_eq!((m.outputs.z_hat, m.outputs.vz_hat), (1.5, 0.25));
    let v2 = law::sample(&before.0, &m.params, &before.1);
    assert_eq!(m.outputs.thrust.to_bits(), v2.thrust.to_bits());
    assert!(!m.state.filter.sampled);
    // On again: the next sample restarts it from the measurement (x = (z, vz, 0), P diagonal).
    m.codes.observer = 1;
    m.inputs.z = 1.75;
    m.inputs.vz = -0.5;
    ctx_run(|c| m.do_step(0.011, 1e-3, c));
    assert_eq!(m.state.filter.x, [1.75, -0.5, 0.0]);
    assert_eq!(m.state.filter.p[2][2], 1.0);
    assert_eq!(m.state.filter.p[0][0], 0.01 * 0.01);
    assert_eq!((m.outputs.z_hat, m.outputs.vz_hat), (1.75, -0.5));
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

// ----- property: observer = off is the v2 model, bit for bit --------------------------------

/// The v2 model's step (SPEC v2 section 1): the law on the raw inputs, then the estimators.
fn v2_step(inputs: &Inputs, p: &Params, st: &mut States, h: f64) -> law::Sample {
    let smp = law::sample(inputs, p, st);
    law::advance(st, &smp, p, h);
    smp
}

fn point() -> impl Strategy<Value = Inputs> {
    (
        prop_oneof![3 => 4.9..5.1f64, 1 => -20.0..20.0f64],
        prop_oneof![3 => -0.3..0.3f64, 1 => -10.0..10.0f64],
        prop_oneof![3 => Just(5.0f64), 1 => -20.0..20.0f64],
        -3.0..3.0f64,
        -5.0..5.0f64,
        -0.8..1.4f64,
        -0.8..0.8f64,
    )
        .prop_map(|(z, vz, z_ref, vz_ref, az_ref, phi, theta)| Inputs {
            z,
            vz,
            z_ref,
            vz_ref,
            az_ref,
            phi,
            theta,
        })
}

proptest! {
    #![proptest_config(Config { cases: 300, failure_persistence: None, ..Config::default() })]

    #[test]
    fn observer_off_is_v2_bit_for_bit(
        law_code in 1..=2i32,
        adaptation in 1..=3i32,
        anti_windup in 1..=2i32,
        regressor in 1..=2i32,
        limits in prop_oneof![Just((0.0, 1e6)), Just((5.0, 28.8)), Just((-1e12, 1e12))],
        sigmas in (1e-3..1.0f64, 1e-3..1.0f64, 0.0..5.0f64, 0.0..5.0f64),
        m_hat_start in 0.5..5.0f64,
        d_hat_start in -5.0..5.0f64,
        seq in prop::collection::vec((point(), 1e-4..0.05f64), 1..80),
    ) {
        let mut m = AltitudeController::with_start_values();
        m.codes.law = law_code;
        m.codes.adaptation = adaptation;
        m.codes.anti_windup = anti_windup;
        m.codes.regressor = regressor;
        m.codes.observer = 2;
        (m.params.thrust_min, m.params.thrust_max) = limits;
        // The observer's tuning must not matter when it is off.
        m.params.tuning = Tuning { sigma_z: sigmas.0, sigma_vz: sigmas.1, q_accel: sigmas.2, q_bias: sigmas.3 };
        m.params.m_hat_start = m_hat_start;
        m.params.d_hat_start = d_hat_start;
        m.inputs = seq[0].0;
        ctx_run(|c| m.initialize(0.0, c));
        let p = Params {
            law: if law_code == 2 { Law::StSmc } else { Law::LrSmc },
            adaptation: match adaptation { 2 => Adaptation::Always, 3 => Adaptation::Off, _ => Adaptation::BoundaryLayer },
            anti_windup: if anti_windup == 2 { AntiWindup::Off } else { AntiWindup::Freeze },
            regressor: if regressor == 2 { Regressor::Command } else { Regressor::Desired },
            thrust_min: limits.0,
            thrust_max: limits.1,
            ..Params::default()
        };
        let mut st = States { m_hat: m_hat_start, d_hat: d_hat_start, st_integral: 0.0 };
        let init = law::sample(&seq[0].0, &p, &st);
        prop_assert_eq!(m.outputs.thrust.to_bits(), init.thrust.to_bits());
        let mut t = 0.0;
        for (inputs, h) in &seq {
            m.inputs = *inputs;
            let (m_hat, d_hat) = match p.law { Law::LrSmc => (st.m_hat, st.d_hat), Law::StSmc => (p.m_nominal, 0.0) };
            let smp = v2_step(inputs, &p, &mut st, *h);
            ctx_run(|c| m.do_step(t, *h, c));
            t += h;
            let o = &m.outputs;
            prop_assert_eq!(o.thrust.to_bits(), smp.thrust.to_bits());
            prop_assert_eq!(o.s.to_bits(), smp.s.to_bits());
            prop_assert_eq!(o.e.to_bits(), smp.e.to_bits());
            prop_assert_eq!(o.saturated, smp.saturated);
            prop_assert_eq!((o.m_hat.to_bits(), o.d_hat.to_bits()), (m_hat.to_bits(), d_hat.to_bits()));
            prop_assert_eq!((o.z_hat.to_bits(), o.vz_hat.to_bits()), (inputs.z.to_bits(), inputs.vz.to_bits()));
            prop_assert_eq!(
                [m.state.estimates.m_hat.to_bits(), m.state.estimates.d_hat.to_bits(), m.state.estimates.st_integral.to_bits()],
                [st.m_hat.to_bits(), st.d_hat.to_bits(), st.st_integral.to_bits()]
            );
        }
    }
}
