//! Unit tests of the v2 estimator (SPEC 2.g anti-windup, 2.h regressor): every branch of the
//! freeze rule (upper and lower limit x sign of the push, for both laws; the tilt division; the
//! gating; projection after a held step), the regressor's effect on the push, the decoding of
//! the two switches, and a property test that `freeze` and `off` are bit-identical wherever no
//! limit is reached. Expected values are SPEC formulas evaluated by hand, never the function
//! under test.
#![allow(clippy::neg_multiply)]

use crate::law::{self, Adaptation, AntiWindup, Inputs, Law, Params, Regressor, States};
use proptest::prelude::*;
use proptest::test_runner::Config;
#[allow(unused_imports)]
use std::prelude::rust_2024::*;
#[allow(unused_imports)]
use std::{eprintln, format, println, vec};

const H: f64 = 1e-3;

fn inp(vz: f64, az_ref: f64, phi: f64) -> Inputs {
    Inputs {
        vz,
        az_ref,
        phi,
        ..Inputs::default()
    }
}

fn st(m_hat: f64, d_hat: f64, st_integral: f64) -> States {
    States {
        m_hat,
        d_hat,
        st_integral,
    }
}

fn params(law: Law, thrust_min: f64, thrust_max: f64, anti_windup: AntiWindup) -> Params {
    Params {
        law,
        thrust_min,
        thrust_max,
        anti_windup,
        ..Params::default()
    }
}

/// a = a0 + (b^|e'| - 1)*|e'| at |e'| = 0.5 with Table 2's gains.
fn a_half() -> f64 {
    10.0 + (f64::powf(3.0, 0.5) - 1.0) * 0.5
}

/// u_hat_1z at e = 0, e' = -0.5 (s = -0.5, inside the layer): about 21.5 m/s2.
fn u1z_neg() -> f64 {
    9.8 + a_half() * 0.5 + 7.5 * f64::sqrt(0.5) * 0.5 + 8.0 * f64::asinh(0.5)
}

/// u_hat_1z at e = 0, e' = +0.5 (s = +0.5) with feed-forward az_ref.
fn u1z_pos(az_ref: f64) -> f64 {
    az_ref + 9.8 - a_half() * 0.5 - 7.5 * f64::sqrt(0.5) * 0.5 - 8.0 * f64::asinh(0.5)
}

#[track_caller]
fn close(actual: f64, expected: f64) {
    let err = (actual - expected).abs() / expected.abs().max(1e-300);
    assert!(err <= 1e-12, "actual {actual:e}, expected {expected:e}");
}

/// One LR-SMC sample and step from (m_hat, d_hat) = (2, 0.1); returns (sample, states after).
fn lr_step(point: Inputs, p: &Params) -> (law::Sample, States) {
    let mut x = st(2.0, 0.1, 0.0);
    let smp = law::sample(&point, p, &x);
    law::advance(&mut x, &smp, p, H);
    (smp, x)
}

/// (m_hat, d_hat) after one free Euler step from (2, 0.1) with s and rho.
fn lr_free(s: f64, rho: f64) -> (f64, f64) {
    (2.0 + H * (-2.0 * s * rho), 0.1 + H * 1.5 * s)
}

#[test]
fn lrsmc_upper_limit_push_up_is_held() {
    // s = -0.5: m_hat' = -2*(-0.5)*9.8 = +9.8, d_hat' = -0.75; push = 9.8*u1z + 0.75 > 0.
    // U = 2*u1z - 0.1 (about 43 N) > thrust_max = 10: held.
    let p = params(Law::LrSmc, 0.0, 10.0, AntiWindup::Freeze);
    let (smp, x) = lr_step(inp(-0.5, 0.0, 0.0), &p);
    close(smp.raw, 2.0 * u1z_neg() - 0.1);
    assert!(smp.saturated && smp.thrust == 10.0);
    assert_eq!(x, st(2.0, 0.1, 0.0));
    // `off`: the same step integrates (v1).
    let p = params(Law::LrSmc, 0.0, 10.0, AntiWindup::Off);
    let (_, x) = lr_step(inp(-0.5, 0.0, 0.0), &p);
    let (m, d) = lr_free(-0.5, 9.8);
    close(x.m_hat, m);
    close(x.d_hat, d);
}

#[test]
fn lrsmc_upper_limit_push_down_integrates() {
    // s = +0.5, az_ref = 3: u1z about 1.1, rho = 12.8; m_hat' = -12.8, d_hat' = +0.75:
    // push = -12.8*u1z - 0.75 < 0 pulls U back below the limit (U about 2.1 > thrust_max = 1).
    let u1z = u1z_pos(3.0);
    assert!(u1z > 1.0);
    let p = params(Law::LrSmc, 0.0, 1.0, AntiWindup::Freeze);
    let (smp, x) = lr_step(inp(0.5, 3.0, 0.0), &p);
    close(smp.raw, 2.0 * u1z - 0.1);
    assert!(smp.saturated && smp.thrust == 1.0);
    let (m, d) = lr_free(0.5, 12.8);
    close(x.m_hat, m);
    close(x.d_hat, d);
}

#[test]
fn lrsmc_lower_limit_push_down_is_held() {
    // The same point (push < 0) with U about 2.1 < thrust_min = 10: held.
    let p = params(Law::LrSmc, 10.0, 1e6, AntiWindup::Freeze);
    let (smp, x) = lr_step(inp(0.5, 3.0, 0.0), &p);
    assert!(smp.saturated && smp.thrust == 10.0);
    assert_eq!(x, st(2.0, 0.1, 0.0));
    let p = params(Law::LrSmc, 10.0, 1e6, AntiWindup::Off);
    let (_, x) = lr_step(inp(0.5, 3.0, 0.0), &p);
    close(x.m_hat, lr_free(0.5, 12.8).0);
}

#[test]
fn lrsmc_lower_limit_push_up_integrates() {
    // s = -0.5 (push > 0), U about 43 < thrust_min = 100: the update lifts U toward the limit.
    let p = params(Law::LrSmc, 100.0, 1e6, AntiWindup::Freeze);
    let (smp, x) = lr_step(inp(-0.5, 0.0, 0.0), &p);
    assert!(smp.saturated && smp.thrust == 100.0);
    let (m, d) = lr_free(-0.5, 9.8);
    close(x.m_hat, m);
    close(x.d_hat, d);
}

#[test]
fn the_rule_judges_the_tilted_command_and_is_strict() {
    // U about 43 N is inside thrust_max = 50, but T = U/cos(phi) with cos(phi) = 0.8 is 53.8: held.
    let phi = f64::acos(0.8);
    let p = params(Law::LrSmc, 0.0, 50.0, AntiWindup::Freeze);
    let (smp, x) = lr_step(inp(-0.5, 0.0, phi), &p);
    close(smp.raw, (2.0 * u1z_neg() - 0.1) / f64::cos(phi));
    assert_eq!(x, st(2.0, 0.1, 0.0));
    // Exactly at the limit (T = thrust_max) is not beyond it: integrates.
    let p0 = params(Law::LrSmc, 0.0, 1e6, AntiWindup::Freeze);
    let t = law::sample(&inp(-0.5, 0.0, 0.0), &p0, &st(2.0, 0.1, 0.0)).raw;
    let p = params(Law::LrSmc, 0.0, t, AntiWindup::Freeze);
    let (smp, x) = lr_step(inp(-0.5, 0.0, 0.0), &p);
    assert!(!smp.saturated);
    close(x.m_hat, lr_free(-0.5, 9.8).0);
}

#[test]
fn the_push_uses_the_selected_regressor() {
    // s = +0.5 at az_ref = 0: u1z about -1.7 < 0, so U = 2*u1z - 0.1 < thrust_min = 0.
    // desired: rho = 9.8, push = -0.5*(2*9.8*u1z + 1.5) > 0 (m_hat falls, U rises): integrates.
    // command: rho = u1z, push = -0.5*(2*u1z^2 + 1.5) < 0: held.
    let u1z = u1z_pos(0.0);
    assert!(u1z < -0.5);
    let mut p = params(Law::LrSmc, 0.0, 1e6, AntiWindup::Freeze);
    let (smp, x) = lr_step(inp(0.5, 0.0, 0.0), &p);
    assert!(smp.saturated && smp.thrust == 0.0);
    let (m, d) = lr_free(0.5, 9.8);
    close(x.m_hat, m);
    close(x.d_hat, d);
    p.regressor = Regressor::Command;
    let (smp, x) = lr_step(inp(0.5, 0.0, 0.0), &p);
    close(smp.rho, u1z);
    assert_eq!(x, st(2.0, 0.1, 0.0));
}

#[test]
fn outside_the_layer_nothing_moves_whatever_the_limit() {
    // Gating first: s about -237 on a 5 m step is outside the layer; nothing to hold or integrate.
    for tmax in [10.0, 1e6] {
        let p = params(Law::LrSmc, 0.0, tmax, AntiWindup::Freeze);
        let point = Inputs {
            z_ref: 5.0,
            ..Inputs::default()
        };
        let (_, x) = lr_step(point, &p);
        assert_eq!(x, st(2.0, 0.1, 0.0));
    }
}

#[test]
fn projection_applies_after_a_held_step() {
    // A held step (upper limit, push > 0) with m_hat above a lowered m_hat_max: clamped anyway;
    // d_hat (not projected) stays held.
    let p = Params {
        m_hat_max: 1.5,
        ..params(Law::LrSmc, 0.0, 10.0, AntiWindup::Freeze)
    };
    let (smp, x) = lr_step(inp(-0.5, 0.0, 0.0), &p);
    assert!(smp.saturated);
    assert_eq!(x, st(1.5, 0.1, 0.0));
    // And below a raised m_hat_min (lower limit, push < 0: held).
    let p = Params {
        m_hat_min: 2.5,
        ..params(Law::LrSmc, 10.0, 1e6, AntiWindup::Freeze)
    };
    let (_, x) = lr_step(inp(0.5, 3.0, 0.0), &p);
    assert_eq!(x, st(2.5, 0.1, 0.0));
}

/// One ST-SMC sample and step from I = 0.2; returns (sample, I after).
fn st_step(vz: f64, thrust_min: f64, thrust_max: f64, aw: AntiWindup) -> (law::Sample, f64) {
    let p = params(Law::StSmc, thrust_min, thrust_max, aw);
    let mut x = st(2.0, 0.0, 0.2);
    let smp = law::sample(&inp(vz, 0.0, 0.0), &p, &x);
    law::advance(&mut x, &smp, &p, H);
    assert_eq!((x.m_hat, x.d_hat), (2.0, 0.0));
    (smp, x.st_integral)
}

#[test]
fn stsmc_every_branch_of_the_rule() {
    // e = 0, e' = -0.5: s = -0.5, U = 2*(9.8 + 1.25*0.5 + 3.5*sqrt(0.5) - 6*0.2) (about 22.3 N).
    // I pushes U by -k4*m_nominal*sign(s) > 0 for s < 0.
    let u_neg = 2.0 * (9.8 + 0.625 + 3.5 * f64::sqrt(0.5) - 1.2);
    // e' = +0.5: s = +0.5, U = 2*(9.8 - 0.625 - 3.5*sqrt(0.5) - 1.2) (about 11.0 N), push < 0.
    let u_pos = 2.0 * (9.8 - 0.625 - 3.5 * f64::sqrt(0.5) - 1.2);
    // upper limit, s < 0 (push up): held.
    let (smp, i) = st_step(-0.5, 0.0, 10.0, AntiWindup::Freeze);
    close(smp.raw, u_neg);
    assert_eq!(i, 0.2);
    // upper limit, s > 0 (push down): integrates.
    let (smp, i) = st_step(0.5, 0.0, 10.0, AntiWindup::Freeze);
    close(smp.raw, u_pos);
    assert!(smp.saturated);
    close(i, 0.2 + H);
    // lower limit, s > 0 (push down): held.
    let (smp, i) = st_step(0.5, 20.0, 1e6, AntiWindup::Freeze);
    assert!(smp.saturated);
    assert_eq!(i, 0.2);
    // lower limit, s < 0 (push up): integrates.
    let (_, i) = st_step(-0.5, 30.0, 1e6, AntiWindup::Freeze);
    close(i, 0.2 - H);
    // `off`: both held cases integrate (v1).
    close(st_step(-0.5, 0.0, 10.0, AntiWindup::Off).1, 0.2 - H);
    close(st_step(0.5, 20.0, 1e6, AntiWindup::Off).1, 0.2 + H);
    // Within the limits: integrates.
    close(st_step(-0.5, 0.0, 1e6, AntiWindup::Freeze).1, 0.2 - H);
}

// ----- property: freeze == off, bit for bit, where no limit is reached ----------------------

fn point() -> impl Strategy<Value = Inputs> {
    (
        -20.0..20.0f64,
        -10.0..10.0f64,
        -20.0..20.0f64,
        -3.0..3.0f64,
        -5.0..5.0f64,
        -0.8..0.8f64,
        -0.8..0.8f64,
    )
        .prop_map(super::inputs)
}

/// Small errors around a hover (inside the layer, where the estimators integrate), or anything.
fn near_hover() -> impl Strategy<Value = Inputs> {
    (-0.05..0.05f64, -0.3..0.3f64, -1.0..1.0f64).prop_map(|(e, ed, az_ref)| Inputs {
        z: 5.0 + e,
        vz: ed,
        z_ref: 5.0,
        az_ref,
        ..Inputs::default()
    })
}

fn run(p: &Params, start: States, seq: &[(Inputs, f64)]) -> (Vec<law::Sample>, States) {
    let mut x = start;
    let mut out = Vec::with_capacity(seq.len());
    for (point, h) in seq {
        let smp = law::sample(point, p, &x);
        law::advance(&mut x, &smp, p, *h);
        out.push(smp);
    }
    (out, x)
}

fn bits(x: &States) -> [u64; 3] {
    [
        x.m_hat.to_bits(),
        x.d_hat.to_bits(),
        x.st_integral.to_bits(),
    ]
}

proptest! {
    #![proptest_config(Config { cases: 400, failure_persistence: None, ..Config::default() })]

    #[test]
    fn freeze_and_off_are_bit_identical_within_the_limits(
        law_code in 1..=2i32,
        command in any::<bool>(),
        adaptation in 1..=3i32,
        wide in any::<bool>(),
        seq in prop::collection::vec(
            (prop_oneof![3 => near_hover(), 1 => point()], 1e-4..0.05f64), 1..60),
        m_hat in 0.5..5.0f64,
        d_hat in -5.0..5.0f64,
    ) {
        let mut p = Params {
            law: if law_code == 2 { Law::StSmc } else { Law::LrSmc },
            regressor: if command { Regressor::Command } else { Regressor::Desired },
            adaptation: match adaptation {
                2 => Adaptation::Always,
                3 => Adaptation::Off,
                _ => Adaptation::BoundaryLayer,
            },
            anti_windup: AntiWindup::Off,
            ..Params::default()
        };
        if wide {
            // No command of these inputs comes near +-1e12 N: no limit is ever reached.
            p.thrust_min = -1e12;
            p.thrust_max = 1e12;
        }
        let start = st(m_hat, d_hat, 0.0);
        let (off, x_off) = run(&p, start, &seq);
        // With the default limits [0, 1e6] a sequence may reach thrust_min: then the premise fails.
        prop_assume!(off.iter().all(|s| !s.saturated));
        p.anti_windup = AntiWindup::Freeze;
        let (freeze, x_freeze) = run(&p, start, &seq);
        prop_assert_eq!(bits(&x_off), bits(&x_freeze));
        for (a, b) in off.iter().zip(&freeze) {
            prop_assert_eq!(a.thrust.to_bits(), b.thrust.to_bits());
            prop_assert_eq!(a.s.to_bits(), b.s.to_bits());
        }
    }
}
