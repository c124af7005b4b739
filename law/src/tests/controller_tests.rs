//! One sample in SPEC section 1's order (`controller::initialize` / `step`): the observer's
//! first-sample rule and what it predicts with (a_prev, h_prev), switching the observer off and
//! on, and a property test that `observer = off` is the v2 law (sample, then advance) bit for
//! bit. The FMU adapter's own tests (codes, the tilt warning, the table) are in
//! src/models/controller/ of the hoverload crate.
#[allow(unused_imports)]
use std::prelude::rust_2024::*;
#[allow(unused_imports)]
use std::vec;

use crate::controller::{self, State};
use crate::law::{self, Adaptation, AntiWindup, Inputs, Law, Params, Regressor, States};
use crate::math;
use crate::observer::{Observer, Tuning};
use proptest::prelude::*;
use proptest::test_runner::Config;

#[test]
fn first_sample_rule_and_what_it_predicts_with() {
    let p = Params::DEFAULT;
    assert_eq!(p.observer, Observer::Kalman);
    let mut inp = Inputs {
        z: 4.99,
        vz: 0.01,
        z_ref: 5.0,
        phi: 0.2,
        ..Inputs::default()
    };
    let (mut s, _, out) = controller::initialize(&p, &inp);
    // After initialization: x = (z, vz, 0), nothing sampled; the law ran on the inputs.
    assert_eq!((out.z_hat, out.vz_hat), (4.99, 0.01));
    assert!(!s.filter.sampled);
    let v2 = law::sample(&inp, &p, &s.estimates);
    assert_eq!(out.thrust.to_bits(), v2.thrust.to_bits());
    // The first step: the filter starts at the inputs of that step.
    inp.z = 4.98;
    let (m_hat, d_hat) = (s.estimates.m_hat, s.estimates.d_hat);
    let (_, out) = controller::step(&mut s, &p, &inp, 2e-3);
    assert!(s.filter.sampled);
    assert_eq!(s.filter.x, [4.98, 0.01, 0.0]);
    assert_eq!((out.z_hat, out.vz_hat), (4.98, 0.01));
    assert_eq!(out.e, 4.98 - 5.0);
    // a_prev = (T*tilt + d_hat)/m_hat - g with the estimates used for T (before the update).
    let a = (out.thrust * math::cos(0.2) + d_hat) / m_hat - 9.8;
    assert_eq!(s.filter.a_prev, a);
    assert_eq!(s.filter.h_prev, 2e-3);
    assert_ne!(
        s.estimates.m_hat, m_hat,
        "the estimator advanced after a_prev was taken"
    );
    // The second step predicts with them: compare with the filter stepped by hand.
    let mut f = s.filter;
    let expect = f.sample(4.985, 0.02, &p.tuning);
    inp.z = 4.985;
    inp.vz = 0.02;
    let (_, out) = controller::step(&mut s, &p, &inp, 1e-3);
    assert_eq!((out.z_hat, out.vz_hat), expect);
    assert_eq!(out.e, expect.0 - 5.0);
    assert_eq!(s.filter.h_prev, 1e-3);
}

#[test]
fn switching_the_observer_off_and_on() {
    let mut p = Params::DEFAULT;
    let mut inp = Inputs {
        z: 1.0,
        ..Inputs::default()
    };
    let (mut s, _, _) = controller::initialize(&p, &inp);
    for k in 0..10 {
        inp.z = 1.0 + 0.001 * k as f64;
        controller::step(&mut s, &p, &inp, 1e-3);
    }
    assert!(s.filter.sampled);
    // Off: the law on the raw inputs; z_hat, vz_hat are the inputs; the filter is no longer sampled.
    p.observer = Observer::Off;
    inp.z = 1.5;
    inp.vz = 0.25;
    let before = s.estimates;
    let (_, out) = controller::step(&mut s, &p, &inp, 1e-3);
    assert_eq!((out.z_hat, out.vz_hat), (1.5, 0.25));
    let v2 = law::sample(&inp, &p, &before);
    assert_eq!(out.thrust.to_bits(), v2.thrust.to_bits());
    assert!(!s.filter.sampled);
    // On again: the next sample restarts it from the measurement (x = (z, vz, 0), P diagonal).
    p.observer = Observer::Kalman;
    inp.z = 1.75;
    inp.vz = -0.5;
    let (_, out) = controller::step(&mut s, &p, &inp, 1e-3);
    assert_eq!(s.filter.x, [1.75, -0.5, 0.0]);
    assert_eq!(s.filter.p[2][2], 1.0);
    assert_eq!(s.filter.p[0][0], 0.01 * 0.01);
    assert_eq!((out.z_hat, out.vz_hat), (1.75, -0.5));
}

#[test]
fn the_kept_ln_b_follows_a_retuned_b() {
    let mut p = Params::DEFAULT;
    let inp = Inputs {
        z: 4.0,
        vz: 1.5,
        z_ref: 5.0,
        ..Inputs::default()
    };
    p.observer = Observer::Off;
    let (mut s, _, _) = controller::initialize(&p, &inp);
    controller::step(&mut s, &p, &inp, 1e-3);
    p.b = 7.0;
    let before = s.estimates;
    let (smp, _) = controller::step(&mut s, &p, &inp, 1e-3);
    let fresh = law::sample(&inp, &p, &before);
    assert_eq!(smp.thrust.to_bits(), fresh.thrust.to_bits());
    // A copy of the state (its cache included) compares equal whatever the cache holds.
    assert_eq!(
        s,
        State {
            ln_b: Default::default(),
            ..s
        }
    );
}

// ----- property: observer = off is the v2 law, bit for bit ---------------------------------

/// The v2 step (SPEC v2 section 1): the law on the raw inputs, then the estimators.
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
        .prop_map(super::inputs)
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
        let p = Params {
            law: if law_code == 2 { Law::StSmc } else { Law::LrSmc },
            adaptation: match adaptation { 2 => Adaptation::Always, 3 => Adaptation::Off, _ => Adaptation::BoundaryLayer },
            anti_windup: if anti_windup == 2 { AntiWindup::Off } else { AntiWindup::Freeze },
            regressor: if regressor == 2 { Regressor::Command } else { Regressor::Desired },
            thrust_min: limits.0,
            thrust_max: limits.1,
            m_hat_start,
            d_hat_start,
            observer: Observer::Off,
            // The observer's tuning must not matter when it is off.
            tuning: Tuning { sigma_z: sigmas.0, sigma_vz: sigmas.1, q_accel: sigmas.2, q_bias: sigmas.3 },
            ..Params::default()
        };
        let (mut s, _, out) = controller::initialize(&p, &seq[0].0);
        let mut st = States { m_hat: m_hat_start, d_hat: d_hat_start, st_integral: 0.0 };
        let init = law::sample(&seq[0].0, &p, &st);
        prop_assert_eq!(out.thrust.to_bits(), init.thrust.to_bits());
        for (inputs, h) in &seq {
            let (m_hat, d_hat) = match p.law { Law::LrSmc => (st.m_hat, st.d_hat), Law::StSmc => (p.m_nominal, 0.0) };
            let smp = v2_step(inputs, &p, &mut st, *h);
            let (_, o) = controller::step(&mut s, &p, inputs, *h);
            prop_assert_eq!(o.thrust.to_bits(), smp.thrust.to_bits());
            prop_assert_eq!(o.s.to_bits(), smp.s.to_bits());
            prop_assert_eq!(o.e.to_bits(), smp.e.to_bits());
            prop_assert_eq!(o.saturated, smp.saturated);
            prop_assert_eq!((o.m_hat.to_bits(), o.d_hat.to_bits()), (m_hat.to_bits(), d_hat.to_bits()));
            prop_assert_eq!((o.z_hat.to_bits(), o.vz_hat.to_bits()), (inputs.z.to_bits(), inputs.vz.to_bits()));
            let e = &s.estimates;
            prop_assert_eq!(
                [e.m_hat.to_bits(), e.d_hat.to_bits(), e.st_integral.to_bits()],
                [st.m_hat.to_bits(), st.d_hat.to_bits(), st.st_integral.to_bits()]
            );
        }
    }
}
