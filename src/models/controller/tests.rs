//! Unit tests of the AltitudeController: the control laws against values worked out by hand from
//! SPEC section 1 (every expectation below is the SPEC formula evaluated with literal numbers,
//! never a call of the function under test), and the model through the `Model` trait.
// `x * -1.0` spells out sat(s) = -1 in the hand arithmetic; the tables are tuples of closures.
#![allow(clippy::neg_multiply, clippy::type_complexity)]

use super::law::{
    self, Adaptation, AntiWindup, DerivativeForm, Inputs, Law, Params, Regressor, States, sat,
    sign0, signed_pow,
};
use super::variables::TABLE;
use super::{
    ADAPTATION, ANTI_WINDUP, AltitudeController, DERIVATIVE_FORM, LAW, OBSERVER, REGRESSOR,
};
use crate::core::model::StepContext;
use crate::core::variables::check_table;
use crate::core::{Category, Causality, Kind, Model, Status, Variability};
use std::fmt;

/// Relative tolerance of every comparison with a hand-computed value.
const REL: f64 = 1e-12;

#[track_caller]
fn close(actual: f64, expected: f64) {
    assert!(expected != 0.0, "use assert_eq! for an expected exact zero");
    let err = (actual - expected).abs() / expected.abs();
    assert!(
        err <= REL,
        "actual {actual:e}, expected {expected:e} (relative error {err:e})"
    );
}

fn inp(z: f64, vz: f64, z_ref: f64, vz_ref: f64, az_ref: f64, phi: f64, theta: f64) -> Inputs {
    Inputs {
        z,
        vz,
        z_ref,
        vz_ref,
        az_ref,
        phi,
        theta,
    }
}

fn st(m_hat: f64, d_hat: f64) -> States {
    States {
        m_hat,
        d_hat,
        st_integral: 0.0,
    }
}

// ----- helpers of the law ------------------------------------------------------------------

#[test]
fn sat_is_s_over_delta_clamped() {
    assert_eq!(sat(0.5, 1.0), 0.5);
    assert_eq!(sat(0.3, 0.5), 0.6);
    assert_eq!(sat(-0.25, 0.5), -0.5);
    assert_eq!(sat(2.0, 1.0), 1.0);
    assert_eq!(sat(-3.0, 1.0), -1.0);
    assert_eq!(sat(1.0, 1.0), 1.0);
    assert_eq!(sat(-0.75, 0.75), -1.0);
    assert_eq!(sat(0.0, 0.1), 0.0);
    assert_eq!(sat(1e9, 1e-9), 1.0);
}

#[test]
fn sign0_has_sign_of_zero_zero() {
    assert_eq!(sign0(0.0), 0.0);
    assert_eq!(sign0(-0.0), 0.0);
    assert_eq!(sign0(1e-300), 1.0);
    assert_eq!(sign0(-1e-300), -1.0);
    assert_eq!(sign0(2.5), 1.0);
    assert_eq!(sign0(-7.0), -1.0);
    assert_eq!(sign0(f64::INFINITY), 1.0);
}

#[test]
fn signed_pow_preserves_the_sign() {
    assert_eq!(signed_pow(-2.0, 3.0), -8.0);
    assert_eq!(signed_pow(2.0, 3.0), 8.0);
    assert_eq!(signed_pow(-0.25, 0.5), -0.5);
    assert_eq!(signed_pow(0.25, 0.5), 0.5);
    close(signed_pow(-8.0, 1.0 / 3.0), -2.0);
    close(signed_pow(-0.125, 1.0 / 3.0), -0.5);
    close(signed_pow(27.0, 1.0 / 3.0), 3.0);
    assert_eq!(signed_pow(-1.5, 1.0), -1.5);
    assert_eq!(signed_pow(0.0, 3.0), 0.0);
    assert_eq!(signed_pow(0.0, 1.0 / 3.0), 0.0);
    assert_eq!(signed_pow(-0.0, 1.0 / 3.0), 0.0);
}

// ----- LR-SMC ----------------------------------------------------------------------------

#[test]
fn hover_thrust_is_weight_over_tilt() {
    // e = e' = 0: s = 0, D = 0, R = 0, u1z = az_ref + g = 9.8; thrust = (m_hat*9.8 - d_hat)/(cos phi cos theta).
    let p = Params::default();
    for &(phi, theta) in &[
        (0.0, 0.0),
        (0.3, -0.2),
        (-0.5, 0.4),
        (0.0, 0.9),
        (1.0, 0.2),
        (-0.7, -0.7),
    ] {
        let tilt = f64::cos(phi) * f64::cos(theta);
        assert!(tilt >= 0.5, "test point must be above the floor");
        let smp = law::lrsmc(&inp(5.0, 0.0, 5.0, 0.0, 0.0, phi, theta), &p, &st(2.0, 0.0));
        assert_eq!(smp.s, 0.0);
        assert_eq!(smp.e, 0.0);
        close(smp.u1z, 9.8);
        close(smp.thrust, 2.0 * 9.8 / tilt);
        assert!(!smp.tilt_floored && !smp.saturated);

        let smp = law::lrsmc(
            &inp(-3.0, 1.0, -3.0, 1.0, 0.0, phi, theta),
            &p,
            &st(2.5, 1.0),
        );
        close(smp.thrust, (2.5 * 9.8 - 1.0) / tilt);
    }
    // With a feed-forward acceleration: u1z = 0.7 + 9.8.
    let smp = law::lrsmc(&inp(1.0, 0.0, 1.0, 0.0, 0.7, 0.0, 0.0), &p, &st(2.0, 0.0));
    close(smp.u1z, 10.5);
    close(smp.thrust, 2.0 * 10.5);
}

#[test]
fn below_cos_tilt_min_the_floor_is_used() {
    let p = Params::default(); // cos_tilt_min = 0.5
    for &(phi, theta) in &[(1.2, 0.3), (0.0, 1.3), (-1.1, -0.6), (1.5, 1.5), (2.5, 0.0)] {
        assert!(f64::cos(phi) * f64::cos(theta) < 0.5);
        let smp = law::lrsmc(&inp(0.0, 0.0, 0.0, 0.0, 0.0, phi, theta), &p, &st(2.0, 0.0));
        assert!(smp.tilt_floored, "phi {phi} theta {theta}");
        close(smp.thrust, 19.6 / 0.5);
        // The super-twisting law shares the compensation: m_nominal*g/0.5.
        let smp = law::stsmc(
            &inp(0.0, 0.0, 0.0, 0.0, 0.0, phi, theta),
            &p,
            &States::default(),
        );
        assert!(smp.tilt_floored);
        close(smp.thrust, 2.0 * 9.8 / 0.5);
    }
    // Another floor value.
    let p = Params {
        cos_tilt_min: 0.8,
        ..Params::default()
    };
    let smp = law::lrsmc(&inp(0.0, 0.0, 0.0, 0.0, 0.0, 0.7, 0.0), &p, &st(2.0, 0.0));
    assert!(smp.tilt_floored); // cos(0.7) = 0.765 < 0.8
    close(smp.thrust, 19.6 / 0.8);
    let smp = law::lrsmc(&inp(0.0, 0.0, 0.0, 0.0, 0.0, 0.6, 0.0), &p, &st(2.0, 0.0));
    assert!(!smp.tilt_floored); // cos(0.6) = 0.825 >= 0.8
    close(smp.thrust, 19.6 / f64::cos(0.6));
    // Close to the floor on both sides (cos_tilt_min = 0.8): 0.799 is floored, 0.801 is not.
    let zero = |phi: f64| inp(0.0, 0.0, 0.0, 0.0, 0.0, phi, 0.0);
    let smp = law::lrsmc(&zero(f64::acos(0.799)), &p, &st(2.0, 0.0));
    assert!(smp.tilt_floored);
    close(smp.thrust, 19.6 / 0.8);
    let smp = law::lrsmc(&zero(f64::acos(0.801)), &p, &st(2.0, 0.0));
    assert!(!smp.tilt_floored);
    close(smp.thrust, 19.6 / 0.801);
    // Exactly at the floor: not below it, so not floored (same thrust either way).
    let phi = 0.65;
    let pe = Params {
        cos_tilt_min: crate::models::math::cos(phi),
        ..Params::default()
    };
    let smp = law::lrsmc(&zero(phi), &pe, &st(2.0, 0.0));
    assert!(!smp.tilt_floored);
    close(smp.thrust, 19.6 / f64::cos(phi));
}

#[test]
fn lrsmc_general_point_by_hand() {
    // z = 4.8, z_ref = 5 (e = 4.8 - 5), vz = 0.3, vz_ref = 0.2 (e' = 0.3 - 0.2), az_ref = 0.4,
    // phi = 0.1, theta = 0.05, m_hat = 2.3, d_hat = 0.7, Table 2 gains (r = 3).
    let p = Params::default();
    let e = 4.8 - 5.0;
    let ed = 0.3 - 0.2;
    let a = 10.0 + (f64::powf(3.0, ed) - 1.0) * ed; // eq. 5 with |e'| = ed > 0
    let pe = -f64::powi(5.0 - 4.8, 3); // P(e) = sign(e)|e|^3 with |e| = 5 - 4.8
    let s = ed + a * e + 1.5 * pe; // eq. 4
    assert!(s < -1.0); // so sat(s) = -1
    let d = 1.5 * 3.0 * (e * e) * ed; // beta r |e|^2 e'
    let r = -7.5 * f64::sqrt(-s) * -1.0 - 8.0 * f64::asinh(s); // eq. 9
    let u1z = 0.4 + 9.8 - a * ed - d + r; // eq. 19
    let thrust = (2.3 * u1z - 0.7) / (f64::cos(0.1) * f64::cos(0.05)); // eqs. 21, 28
    let smp = law::lrsmc(&inp(4.8, 0.3, 5.0, 0.2, 0.4, 0.1, 0.05), &p, &st(2.3, 0.7));
    close(smp.e, e);
    close(smp.s, s);
    close(smp.u1z, u1z);
    close(smp.thrust, thrust);
    assert!(!smp.saturated && !smp.tilt_floored);
    // Through the dispatcher too.
    assert_eq!(
        law::sample(&inp(4.8, 0.3, 5.0, 0.2, 0.4, 0.1, 0.05), &p, &st(2.3, 0.7)),
        smp
    );
}

#[test]
fn learning_rate_a() {
    // a = a0 + (b^|e'| - 1)|e'|, observed through s = e' + a*e + beta*P(e) at e = 1 (P = 1).
    let p = Params::default();
    // e' = -2: a = 10 + (9 - 1)*2 = 26, s = -2 + 26 + 1.5 = 25.5.
    let smp = law::lrsmc(&inp(1.0, -2.0, 0.0, 0.0, 0.0, 0.0, 0.0), &p, &st(2.0, 0.0));
    close(smp.s, 25.5);
    // e' = +2: a = 26, s = 2 + 26 + 1.5 = 29.5 (|e'|, not e').
    let smp = law::lrsmc(&inp(1.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0), &p, &st(2.0, 0.0));
    close(smp.s, 29.5);
    // e' = 0: a = a0 = 10, s = 11.5.
    let smp = law::lrsmc(&inp(1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), &p, &st(2.0, 0.0));
    close(smp.s, 11.5);
    // b = 1: alpha = 0, a = a0 whatever e'.
    let p1 = Params {
        b: 1.0,
        ..Params::default()
    };
    let smp = law::lrsmc(&inp(1.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0), &p1, &st(2.0, 0.0));
    close(smp.s, 13.5);
    // b = 2, a0 = 4, e' = -0.5, e = 1: a = 4 + (2^0.5 - 1)*0.5.
    let p2 = Params {
        b: 2.0,
        a0: 4.0,
        ..Params::default()
    };
    let smp = law::lrsmc(&inp(1.0, -0.5, 0.0, 0.0, 0.0, 0.0, 0.0), &p2, &st(2.0, 0.0));
    close(smp.s, -0.5 + (4.0 + (f64::sqrt(2.0) - 1.0) * 0.5) + 1.5);
    // The a*e' term of eq. 19: e = 0, e' = -2 (s = -2, sat = -1, D = 0 for r = 3):
    // u1z = 9.8 - 26*(-2) - 0 + 7.5*sqrt(2) + 8*asinh(2).
    let smp = law::lrsmc(&inp(0.0, -2.0, 0.0, 0.0, 0.0, 0.0, 0.0), &p, &st(2.0, 0.0));
    close(smp.s, -2.0);
    close(
        smp.u1z,
        9.8 + 52.0 + 7.5 * f64::sqrt(2.0) + 8.0 * f64::asinh(2.0),
    );
}

#[test]
fn reaching_law_inside_the_boundary_layer() {
    // e = 0, e' = 0.3, delta = 1: s = 0.3, sat = 0.3, R = -7.5*sqrt(0.3)*0.3 - 8*asinh(0.3).
    let p = Params::default();
    let a = 10.0 + (f64::powf(3.0, 0.3) - 1.0) * 0.3;
    let r = -7.5 * f64::sqrt(0.3) * 0.3 - 8.0 * f64::asinh(0.3);
    let smp = law::lrsmc(&inp(0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0), &p, &st(2.0, 0.0));
    close(smp.s, 0.3);
    close(smp.u1z, 9.8 - a * 0.3 + r);
    // delta = 0.6: sat = 0.5.
    let p6 = Params {
        delta: 0.6,
        ..Params::default()
    };
    let smp = law::lrsmc(&inp(0.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0), &p6, &st(2.0, 0.0));
    close(
        smp.u1z,
        9.8 - a * 0.3 - 7.5 * f64::sqrt(0.3) * 0.5 - 8.0 * f64::asinh(0.3),
    );
}

#[test]
fn exponent_r3_default() {
    // e = 0.5 (above the reference), e' = -0.2 (moving down).
    // P = 0.125, D = 1.5*3*0.25*(-0.2) = -0.225, a = 10 + (3^0.2 - 1)*0.2.
    let p = Params::default();
    let a = 10.0 + (f64::powf(3.0, 0.2) - 1.0) * 0.2;
    let s = -0.2 + a * 0.5 + 1.5 * 0.125;
    let d = 1.5 * 3.0 * 0.25 * -0.2;
    let r = -7.5 * f64::sqrt(s) * 1.0 - 8.0 * f64::asinh(s);
    let u1z = 9.8 - a * -0.2 - d + r;
    let smp = law::lrsmc(&inp(0.5, -0.2, 0.0, 0.0, 0.0, 0.0, 0.0), &p, &st(2.0, 0.0));
    close(smp.s, s);
    close(smp.u1z, u1z);
    // r = 3 is not floored: at e = 1e-4 the term |e|^2 = 1e-8 stays (no singularity_floor).
    let e: f64 = 1e-4;
    let a = 10.0 + (f64::powf(3.0, 0.5) - 1.0) * 0.5;
    let s = 0.5 + a * e + 1.5 * e * e * e;
    let d = 1.5 * 3.0 * (e * e) * 0.5;
    let u1z = 9.8 - a * 0.5 - d - 7.5 * f64::sqrt(s) * s - 8.0 * f64::asinh(s);
    let smp = law::lrsmc(&inp(e, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0), &p, &st(2.0, 0.0));
    close(smp.s, s);
    close(smp.u1z, u1z);
}

#[test]
fn exponent_r_one_third_and_singularity_floor() {
    // p = 3, q = 1: r = 1/3.
    let p = Params {
        p: 3.0,
        q: 1.0,
        ..Params::default()
    };
    // e = 0.125 = 2^-3: P(e) = 0.5, |e|^(r-1) = 0.125^(-2/3) = 4, D = 1.5*(1/3)*4*e' = 2*e'.
    let ed = 0.1;
    let a = 10.0 + (f64::powf(3.0, 0.1) - 1.0) * 0.1;
    let s = ed + a * 0.125 + 1.5 * 0.5;
    let d = 2.0 * ed;
    let u1z = 9.8 - a * ed - d - 7.5 * f64::sqrt(s) * 1.0 - 8.0 * f64::asinh(s);
    let smp = law::lrsmc(&inp(0.125, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0), &p, &st(2.0, 0.0));
    close(smp.s, s);
    close(smp.u1z, u1z);
    // e = -0.125: P = -0.5, D still 2*e' (|e|).
    let s = ed - a * 0.125 - 1.5 * 0.5;
    let u1z = 9.8 - a * ed - d - 7.5 * f64::sqrt(-s) * -1.0 - 8.0 * f64::asinh(s);
    let smp = law::lrsmc(
        &inp(-0.125, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0),
        &p,
        &st(2.0, 0.0),
    );
    close(smp.s, s);
    close(smp.u1z, u1z);

    // e = 0: |e| is floored at singularity_floor = 1e-3, (1e-3)^(-2/3) = 100,
    // D = 1.5*(1/3)*100*0.1 = 5; s = e' = 0.1 (P(0) = 0), inside the layer (sat = 0.1).
    let r = -7.5 * f64::sqrt(0.1) * 0.1 - 8.0 * f64::asinh(0.1);
    let smp = law::lrsmc(&inp(0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0), &p, &st(2.0, 0.0));
    assert!(smp.u1z.is_finite() && smp.thrust.is_finite());
    close(smp.s, 0.1);
    close(smp.u1z, 9.8 - a * 0.1 - 5.0 + r);
    // 0 < |e| < floor: still the floor (|e|^(r-1) = 100), s has the tiny e terms.
    let e: f64 = 1e-6; // cube root 1e-2
    let s = 0.1 + a * e + 1.5 * 1e-2;
    let smp = law::lrsmc(&inp(e, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0), &p, &st(2.0, 0.0));
    close(smp.s, s);
    close(
        smp.u1z,
        9.8 - a * 0.1 - 5.0 - 7.5 * f64::sqrt(s) * s - 8.0 * f64::asinh(s),
    );
    // |e| above the floor is not floored: e = 8e-3 (> 1e-3): 8e-3^(-2/3) = 25, D = 0.5*25*0.1 = 1.25.
    let e: f64 = 8e-3;
    let s = 0.1 + a * e + 1.5 * 0.2;
    let smp = law::lrsmc(&inp(e, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0), &p, &st(2.0, 0.0));
    close(smp.s, s);
    close(
        smp.u1z,
        9.8 - a * 0.1 - 1.25 - 7.5 * f64::sqrt(s) * s - 8.0 * f64::asinh(s),
    );
    // Another floor value: 1e-6 -> (1e-6)^(-2/3) = 1e4, D = 0.5*1e4*0.1 = 500.
    let pf = Params {
        singularity_floor: 1e-6,
        ..p
    };
    let smp = law::lrsmc(&inp(0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0), &pf, &st(2.0, 0.0));
    close(smp.u1z, 9.8 - a * 0.1 - 500.0 + r);
}

#[test]
fn derivative_forms_differ_in_sign_below_the_setpoint() {
    // e = -0.5 < 0, e' = 0.4 > 0, r = 3.
    // exact:   D = 1.5*3*|e|^2*e'        = 1.5*3*0.25*0.4    = +0.45
    // printed: D = 1.5*3*sign(e)|e|^3*e' = 1.5*3*(-0.125)*0.4 = -0.225
    let a = 10.0 + (f64::powf(3.0, 0.4) - 1.0) * 0.4;
    let s = 0.4 + a * -0.5 + 1.5 * -0.125;
    assert!(s < -1.0);
    let r = -7.5 * f64::sqrt(-s) * -1.0 - 8.0 * f64::asinh(s);
    let x = inp(-0.5, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0);
    let exact = law::lrsmc(&x, &Params::default(), &st(2.0, 0.0));
    let printed = law::lrsmc(
        &x,
        &Params {
            derivative_form: DerivativeForm::Printed,
            ..Params::default()
        },
        &st(2.0, 0.0),
    );
    close(exact.s, s);
    assert_eq!(exact.s, printed.s, "the form changes D, not s");
    close(exact.u1z, 9.8 - a * 0.4 - 0.45 + r);
    close(printed.u1z, 9.8 - a * 0.4 + 0.225 + r);
    // D_exact = +0.45 and D_printed = -0.225: opposite signs, u1z differs by 0.675.
    close(printed.u1z - exact.u1z, 0.675);
    // The printed form with r = 1/3 (p = 3, q = 1) at e = -0.125, e' = 0.4:
    // D = 1.5*(1/3)*(-0.5)*0.4 = -0.1.
    let pp = Params {
        p: 3.0,
        q: 1.0,
        derivative_form: DerivativeForm::Printed,
        ..Params::default()
    };
    let s = 0.4 + a * -0.125 + 1.5 * -0.5;
    let smp = law::lrsmc(
        &inp(-0.125, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0),
        &pp,
        &st(2.0, 0.0),
    );
    close(smp.s, s);
    close(
        smp.u1z,
        9.8 - a * 0.4 + 0.1 - 7.5 * f64::sqrt(-s) * -1.0 - 8.0 * f64::asinh(s),
    );
}

#[test]
fn thrust_saturation_and_flag() {
    let p = Params::default(); // [0, 1e6]
    // e = 2, e' = 0: s = 20 + 1.5*8 = 32, u1z = 9.8 - 7.5*sqrt(32) - 8*asinh(32) < 0.
    let u1z = 9.8 - 7.5 * f64::sqrt(32.0) - 8.0 * f64::asinh(32.0);
    assert!(u1z < 0.0);
    let smp = law::lrsmc(&inp(2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), &p, &st(2.0, 0.0));
    close(smp.s, 32.0);
    close(smp.u1z, u1z);
    assert_eq!(smp.thrust, 0.0);
    assert!(smp.saturated);
    // A negative lower limit is honoured.
    let pm = Params {
        thrust_min: -500.0,
        ..Params::default()
    };
    let smp = law::lrsmc(&inp(2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), &pm, &st(2.0, 0.0));
    close(smp.thrust, 2.0 * u1z);
    assert!(!smp.saturated);
    let pm = Params {
        thrust_min: -50.0,
        ..Params::default()
    };
    let smp = law::lrsmc(&inp(2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), &pm, &st(2.0, 0.0));
    assert_eq!(smp.thrust, -50.0);
    assert!(smp.saturated);
    // e = -2: u1z = 9.8 + 7.5*sqrt(32) + 8*asinh(32) = about 85 -> 2*u1z = about 171 N.
    let u1z = 9.8 + 7.5 * f64::sqrt(32.0) + 8.0 * f64::asinh(32.0);
    let smp = law::lrsmc(&inp(-2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), &p, &st(2.0, 0.0));
    close(smp.thrust, 2.0 * u1z);
    assert!(!smp.saturated);
    let px = Params {
        thrust_max: 28.8,
        ..Params::default()
    };
    let smp = law::lrsmc(&inp(-2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), &px, &st(2.0, 0.0));
    assert_eq!(smp.thrust, 28.8);
    assert!(smp.saturated);
    // The estimator's regressor is u1z, not the clamp.
    close(smp.u1z, u1z);
    // Inside the limits: not saturated; exactly at a limit: not saturated (not outside).
    let smp = law::lrsmc(&inp(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), &px, &st(2.0, 0.0));
    close(smp.thrust, 19.6);
    assert!(!smp.saturated);
    let pe = Params {
        thrust_max: 19.6,
        ..Params::default()
    };
    let smp = law::lrsmc(&inp(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), &pe, &st(2.0, 0.0));
    assert_eq!(smp.thrust, 19.6);
    assert!(!smp.saturated);
    // Tilt is applied before the limit: 19.6/0.5 = 39.2 > 28.8.
    let smp = law::lrsmc(&inp(0.0, 0.0, 0.0, 0.0, 0.0, 1.4, 0.0), &px, &st(2.0, 0.0));
    assert_eq!(smp.thrust, 28.8);
    assert!(smp.saturated && smp.tilt_floored);
    // Super-twisting: e = -2, e' = 0, s = -2.5, acc = 9.8 + 3.5*sqrt(2.5) = 15.33 -> 30.7 N > 28.8.
    let ps = Params {
        law: Law::StSmc,
        thrust_max: 28.8,
        ..Params::default()
    };
    let smp = law::stsmc(
        &inp(-2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        &ps,
        &States::default(),
    );
    assert_eq!(smp.thrust, 28.8);
    assert!(smp.saturated);
    let ps = Params {
        law: Law::StSmc,
        thrust_max: 40.0,
        ..Params::default()
    };
    let smp = law::stsmc(
        &inp(-2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        &ps,
        &States::default(),
    );
    close(smp.thrust, 2.0 * (9.8 + 3.5 * f64::sqrt(2.5)));
    assert!(!smp.saturated);
}

// ----- estimator: gating and projection ---------------------------------------------------

/// e = 0, e' = -0.5 (s = -0.5 exactly, D = 0 for r = 3): the point used by the gating tests.
fn gating_point() -> Inputs {
    inp(0.0, -0.5, 0.0, 0.0, 0.0, 0.0, 0.0)
}

/// u1z at the gating point for a boundary-layer thickness delta (sat(-0.5) = max(-0.5/delta, -1)).
fn gating_u1z(delta: f64) -> f64 {
    let a = 10.0 + (f64::powf(3.0, 0.5) - 1.0) * 0.5;
    let satv = (-0.5 / delta).max(-1.0);
    9.8 - a * -0.5 - 7.5 * f64::sqrt(0.5) * satv - 8.0 * f64::asinh(-0.5)
}

#[test]
fn boundary_layer_integrates_inside() {
    let h = 1e-3;
    for &delta in &[1.0, 0.5] {
        // |s| = 0.5 <= delta (0.5 = delta exactly at the boundary).
        let u1z = gating_u1z(delta);
        // rho: desired = g + az_ref = 9.8 (default, SPEC 2.h); command = u_hat_1z (eq. 26 printed).
        for (regressor, rho) in [(Regressor::Desired, 9.8), (Regressor::Command, u1z)] {
            let p = Params {
                delta,
                regressor,
                ..Params::default()
            };
            let mut x = st(2.0, 0.0);
            let smp = law::lrsmc(&gating_point(), &p, &x);
            assert_eq!(smp.s, -0.5);
            close(smp.u1z, u1z);
            close(smp.rho, rho);
            law::advance(&mut x, &smp, &p, h);
            close(x.d_hat, 1e-3 * 1.5 * -0.5); // d_hat' = gamma1*s
            close(x.m_hat, 2.0 + 1e-3 * (-2.0 * -0.5 * rho)); // m_hat' = -gamma2*s*rho
            assert_eq!(x.st_integral, 0.0);
        }
    }
}

#[test]
fn boundary_layer_holds_outside() {
    // delta = 0.49: |s| = 0.5 > delta: held.
    let p = Params {
        delta: 0.49,
        ..Params::default()
    };
    let mut x = st(2.0, 0.3);
    let smp = law::lrsmc(&gating_point(), &p, &x);
    law::advance(&mut x, &smp, &p, 1e-3);
    assert_eq!(x, st(2.0, 0.3));
    // Far outside: the 5 m step of SPEC 2.e (e = -5): held.
    let p = Params::default();
    let smp = law::lrsmc(&inp(0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0), &p, &x);
    assert!(smp.s < -200.0);
    law::advance(&mut x, &smp, &p, 1e-3);
    assert_eq!(x, st(2.0, 0.3));
}

#[test]
fn always_integrates_outside_too() {
    // The paper as printed: adaptation always, regressor u_hat_1z (eq. 26).
    let p = Params {
        delta: 0.49,
        adaptation: Adaptation::Always,
        regressor: Regressor::Command,
        ..Params::default()
    };
    let mut x = st(2.0, 0.0);
    let smp = law::lrsmc(&gating_point(), &p, &x);
    law::advance(&mut x, &smp, &p, 1e-3);
    let u1z = gating_u1z(0.49);
    close(x.d_hat, 1e-3 * 1.5 * -0.5);
    close(x.m_hat, 2.0 + 1e-3 * (-2.0 * -0.5 * u1z));
    // And on the 5 m step: s = -(10*5 + 1.5*125) = -237.5, u1z = 9.8 + 7.5*sqrt(237.5) + 8*asinh(237.5).
    let mut x = st(2.0, 0.0);
    let p = Params {
        adaptation: Adaptation::Always,
        regressor: Regressor::Command,
        ..Params::default()
    };
    let smp = law::lrsmc(&inp(0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0), &p, &x);
    close(smp.s, -237.5);
    let u1z = 9.8 + 7.5 * f64::sqrt(237.5) + 8.0 * f64::asinh(237.5);
    close(smp.u1z, u1z);
    law::advance(&mut x, &smp, &p, 1e-3);
    close(x.d_hat, 1e-3 * 1.5 * -237.5);
    close(x.m_hat, 2.0 + 1e-3 * (-2.0 * -237.5 * u1z));
    // This is SPEC 2.e's "m_hat' about +8e4 kg/s".
    assert!((x.m_hat - 2.0) / 1e-3 > 7e4 && (x.m_hat - 2.0) / 1e-3 < 9e4);
}

#[test]
fn off_never_integrates() {
    let p = Params {
        adaptation: Adaptation::Off,
        ..Params::default()
    };
    let mut x = st(2.0, 0.25);
    for point in [
        gating_point(),
        inp(0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0),
        inp(0.01, 0.02, 0.0, 0.0, 0.0, 0.0, 0.0),
    ] {
        let smp = law::lrsmc(&point, &p, &x);
        assert!(smp.s != 0.0);
        law::advance(&mut x, &smp, &p, 0.01);
        assert_eq!(x, st(2.0, 0.25));
    }
}

#[test]
fn projection_of_m_hat() {
    // With the printed regressor rho = u_hat_1z (its sign is set by az_ref below).
    // Gating point: m_hat' = -2*(-0.5)*u1z = u1z (about 21.5 kg/s), h = 0.01 -> about +0.215.
    let u1z = gating_u1z(1.0);
    let h = 0.01;
    let free = 2.0 + h * (-2.0 * -0.5 * u1z);
    assert!(free > 2.2 && free < 2.3);
    let p = Params {
        adaptation: Adaptation::Always,
        m_hat_max: 2.1,
        regressor: Regressor::Command,
        ..Params::default()
    };
    let mut x = st(2.0, 0.0);
    let smp = law::lrsmc(&gating_point(), &p, &x);
    law::advance(&mut x, &smp, &p, h);
    assert_eq!(x.m_hat, 2.1);
    close(x.d_hat, h * 1.5 * -0.5); // d_hat is not projected
    // Inside the bounds: no effect.
    let p = Params {
        adaptation: Adaptation::Always,
        m_hat_max: 2.3,
        regressor: Regressor::Command,
        ..Params::default()
    };
    let mut x = st(2.0, 0.0);
    let smp = law::lrsmc(&gating_point(), &p, &x);
    law::advance(&mut x, &smp, &p, h);
    close(x.m_hat, free);
    // Lower bound: e = 0, e' = +0.5 (s = +0.5); u1z = 9.8 - a*0.5 - 7.5*sqrt(0.5)*0.5 - 8*asinh(0.5).
    let a = 10.0 + (f64::powf(3.0, 0.5) - 1.0) * 0.5;
    let u1z = 9.8 - a * 0.5 - 7.5 * f64::sqrt(0.5) * 0.5 - 8.0 * f64::asinh(0.5);
    // That u1z is about -1.1 (m_hat would rise); az_ref = 3 makes it about +1.1 (m_hat falls).
    let u1z3 = u1z + 3.0;
    assert!(u1z3 > 1.0);
    let point = inp(0.0, 0.5, 0.0, 0.0, 3.0, 0.0, 0.0);
    let free = 2.0 + 0.1 * (-2.0 * 0.5 * u1z3);
    assert!(free < 1.9);
    let p = Params {
        m_hat_min: 1.9,
        regressor: Regressor::Command,
        ..Params::default()
    };
    let mut x = st(2.0, 0.0);
    let smp = law::lrsmc(&point, &p, &x);
    close(smp.u1z, u1z3);
    law::advance(&mut x, &smp, &p, 0.1);
    assert_eq!(x.m_hat, 1.9);
    let p = Params {
        m_hat_min: 0.05,
        regressor: Regressor::Command,
        ..Params::default()
    };
    let mut x = st(2.0, 0.0);
    law::advance(&mut x, &smp, &p, 0.1);
    close(x.m_hat, free);
}

// ----- super-twisting ----------------------------------------------------------------------

#[test]
fn stsmc_by_hand() {
    // e = -0.2 (z = 0.8, z_ref = 1), e' = 0.1, az_ref = 0.3, phi = 0.2, theta = -0.1, I = 0.05,
    // m_nominal = 3; the estimator states are ignored.
    let p = Params {
        law: Law::StSmc,
        m_nominal: 3.0,
        ..Params::default()
    };
    let e = 0.8 - 1.0;
    let s = 0.1 + 1.25 * e; // about -0.15
    assert!(s < 0.0);
    let acc = 9.8 + 0.3 - 1.25 * 0.1 - 3.5 * f64::sqrt(-s) * -1.0 - 6.0 * 0.05;
    let thrust = 3.0 * acc / (f64::cos(0.2) * f64::cos(-0.1));
    let x = States {
        m_hat: 7.0,
        d_hat: 4.0,
        st_integral: 0.05,
    };
    let smp = law::stsmc(&inp(0.8, 0.1, 1.0, 0.0, 0.3, 0.2, -0.1), &p, &x);
    close(smp.s, s);
    close(smp.e, e);
    close(smp.thrust, thrust);
    assert!(!smp.saturated);
    assert_eq!(
        law::sample(&inp(0.8, 0.1, 1.0, 0.0, 0.3, 0.2, -0.1), &p, &x),
        smp
    );
    // s = 0 (e = e' = 0): sign(0) = 0, the k3 term vanishes: thrust = 3*(9.8 - 6*0.05).
    let smp = law::stsmc(&inp(2.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0), &p, &x);
    assert_eq!(smp.s, 0.0);
    close(smp.thrust, 3.0 * (9.8 - 0.3));
    // Positive s: e = 0.4, e' = 0.5 -> s = 1.0, acc = 9.8 - 0.625 - 3.5 - 0.3.
    let smp = law::stsmc(&inp(0.4, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0), &p, &x);
    close(smp.s, 1.0);
    close(smp.thrust, 3.0 * (9.8 - 1.25 * 0.5 - 3.5 - 0.3));
}

#[test]
fn stsmc_integral_uses_sign_with_sign_zero_zero() {
    let p = Params {
        law: Law::StSmc,
        ..Params::default()
    };
    let mut x = States {
        m_hat: 2.0,
        d_hat: 0.5,
        st_integral: 0.0,
    };
    // s > 0 (h = 0.01), s < 0 (h = 0.02), s = 0 (h = 0.03), s > 0 (h = 0.005), s < 0 (h = 0.001).
    let steps: [(Inputs, f64, f64); 5] = [
        (inp(0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), 0.01, 0.01),
        (inp(-0.4, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), 0.02, 0.01 - 0.02),
        (inp(1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0), 0.03, 0.01 - 0.02),
        (
            inp(0.0, 0.2, 0.0, 0.0, 0.0, 0.0, 0.0),
            0.005,
            0.01 - 0.02 + 0.005,
        ),
        (
            inp(0.0, -1e-9, 0.0, 0.0, 0.0, 0.0, 0.0),
            0.001,
            0.01 - 0.02 + 0.005 - 0.001,
        ),
    ];
    for (i, (point, h, expected)) in steps.iter().enumerate() {
        let smp = law::stsmc(point, &p, &x);
        law::advance(&mut x, &smp, &p, *h);
        assert!(
            (x.st_integral - expected).abs() <= 1e-15,
            "step {i}: I = {}, expected {expected}",
            x.st_integral
        );
        // The LR-SMC estimates are not touched by the super-twisting law.
        assert_eq!((x.m_hat, x.d_hat), (2.0, 0.5));
    }
    // The integral enters the thrust: e = e' = 0, I = -0.006: thrust = 2*(9.8 + 6*0.006).
    let smp = law::stsmc(&inp(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), &p, &x);
    close(
        smp.thrust,
        2.0 * (9.8 - 6.0 * (0.01 - 0.02 + 0.005 - 0.001)),
    );
    // And the LR-SMC law does not touch I.
    let pl = Params::default();
    let smp = law::lrsmc(&gating_point(), &pl, &x);
    let before = x.st_integral;
    law::advance(&mut x, &smp, &pl, 0.01);
    assert_eq!(x.st_integral, before);
}

// ----- the model through the Model trait ----------------------------------------------------

type Log = Vec<(Status, Category, String)>;

/// Run `f` with a StepContext that records every message; returns f's result and the worst status.
fn with_ctx<R>(log: &mut Log, f: impl FnOnce(&mut StepContext<'_>) -> R) -> (R, Status) {
    let mut emit = |s: Status, c: Category, a: fmt::Arguments<'_>| log.push((s, c, a.to_string()));
    let mut ctx = StepContext::new(&mut emit);
    let r = f(&mut ctx);
    let worst = ctx.worst();
    (r, worst)
}

fn var(name: &str) -> &'static crate::core::Variable<AltitudeController> {
    TABLE
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
}

/// A model at its start values with the observer off (the v2 law on the raw inputs: the
/// tests of the law through the model below; the observer's are in observer_tests.rs).
fn v2_model() -> AltitudeController {
    let mut m = AltitudeController::with_start_values();
    m.codes.observer = 2;
    m
}

#[test]
fn sample_and_hold_semantics() {
    let mut m = v2_model();
    // The gating point: e = 0, e' = -0.5 -> s = -0.5 (inside the layer), u1z by hand.
    m.inputs.vz = -0.5;
    let u1z = gating_u1z(1.0);
    let mut log = Log::new();
    let ((), w) = with_ctx(&mut log, |ctx| m.initialize(0.0, ctx));
    assert_eq!(w, Status::Ok);
    // After initialization: outputs from the initial inputs, nothing advanced.
    close(m.outputs.thrust, 2.0 * u1z);
    assert_eq!((m.outputs.m_hat, m.outputs.d_hat), (2.0, 0.0));
    assert_eq!(m.outputs.s, -0.5);
    assert_eq!(m.outputs.e, 0.0);
    assert!(!m.outputs.saturated);
    assert_eq!((m.states.m_hat, m.states.d_hat), (2.0, 0.0));

    // do_step(0, h): outputs are the sample at t = 0; the estimator advanced by one Euler step.
    let h = 0.01;
    let (out, w) = with_ctx(&mut log, |ctx| m.do_step(0.0, h, ctx));
    assert_eq!(out, crate::core::StepOutcome::Completed);
    assert_eq!(w, Status::Ok);
    close(m.outputs.thrust, 2.0 * u1z);
    assert_eq!((m.outputs.m_hat, m.outputs.d_hat), (2.0, 0.0));
    // m_hat' = -gamma2*s*rho with the default regressor rho = g + az_ref = 9.8 (SPEC 2.h).
    let m1 = 2.0 + h * (-2.0 * -0.5 * 9.8);
    let d1 = h * 1.5 * -0.5;
    close(m.states.m_hat, m1);
    close(m.states.d_hat, d1);

    // do_step(h, h) with the same inputs: thrust(h) uses the advanced estimates.
    with_ctx(&mut log, |ctx| m.do_step(h, h, ctx));
    close(m.outputs.thrust, m1 * u1z - d1);
    close(m.outputs.m_hat, m1);
    close(m.outputs.d_hat, d1);
    close(m.states.m_hat, m1 + h * (-2.0 * -0.5 * 9.8));
    close(m.states.d_hat, d1 + h * 1.5 * -0.5);

    // New inputs act on the very next sample (no delay): e = 0 and e' = 0 -> u1z = 9.8.
    m.inputs.vz = 0.0;
    let (m2, d2) = (m.states.m_hat, m.states.d_hat);
    with_ctx(&mut log, |ctx| m.do_step(2.0 * h, h, ctx));
    close(m.outputs.thrust, m2 * 9.8 - d2);
    assert_eq!(m.outputs.s, 0.0);
    // s = 0: the estimates are unchanged by the Euler step.
    assert_eq!((m.states.m_hat, m.states.d_hat), (m2, d2));
    assert!(log.is_empty(), "no messages expected: {log:?}");
}

#[test]
fn tilt_warning_is_emitted_once() {
    let mut m = AltitudeController::with_start_values();
    m.inputs.phi = 1.3; // cos(1.3) = 0.27 < 0.5
    let mut log = Log::new();
    let ((), w) = with_ctx(&mut log, |ctx| m.initialize(0.0, ctx));
    assert_eq!(w, Status::Warning);
    close(m.outputs.thrust, 19.6 / 0.5);
    for k in 0..5 {
        let (_, w) = with_ctx(&mut log, |ctx| m.do_step(k as f64 * 0.01, 0.01, ctx));
        assert_eq!(w, Status::Ok, "step {k}");
    }
    m.inputs.theta = 1.4;
    with_ctx(&mut log, |ctx| m.do_step(0.05, 0.01, ctx));
    assert_eq!(log.len(), 1, "{log:?}");
    assert_eq!(log[0].0, Status::Warning);
    assert_eq!(log[0].1, Category::StatusWarning);
    assert!(log[0].2.contains("cos_tilt_min"), "{}", log[0].2);
    // A fresh model warns again.
    let mut m = AltitudeController::with_start_values();
    m.inputs.theta = -1.3;
    let mut log = Log::new();
    with_ctx(&mut log, |ctx| m.do_step(0.0, 0.01, ctx));
    assert_eq!(log.len(), 1);
    // Not floored: no warning.
    let mut m = AltitudeController::with_start_values();
    m.inputs.phi = 1.0; // cos = 0.54
    let mut log = Log::new();
    with_ctx(&mut log, |ctx| m.initialize(0.0, ctx));
    assert!(log.is_empty());
}

#[test]
fn stsmc_outputs_nominal_mass_and_zero_disturbance() {
    let mut m = v2_model();
    m.codes.law = 2;
    m.params.m_nominal = 3.0;
    m.m_hat_start = 5.0;
    m.d_hat_start = 1.5;
    m.inputs.z = -0.4; // e = -0.4, e' = 0: s = -0.5
    let mut log = Log::new();
    with_ctx(&mut log, |ctx| m.initialize(0.0, ctx));
    let thrust0 = 3.0 * (9.8 + 3.5 * f64::sqrt(0.5));
    close(m.outputs.thrust, thrust0);
    assert_eq!((m.outputs.m_hat, m.outputs.d_hat), (3.0, 0.0));
    close(m.outputs.s, -0.5);
    with_ctx(&mut log, |ctx| m.do_step(0.0, 0.1, ctx));
    close(m.outputs.thrust, thrust0);
    assert_eq!((m.outputs.m_hat, m.outputs.d_hat), (3.0, 0.0));
    close(m.states.st_integral, -0.1);
    with_ctx(&mut log, |ctx| m.do_step(0.1, 0.1, ctx));
    close(
        m.outputs.thrust,
        3.0 * (9.8 + 3.5 * f64::sqrt(0.5) + 6.0 * 0.1),
    );
    assert_eq!((m.outputs.m_hat, m.outputs.d_hat), (3.0, 0.0));
    close(m.states.st_integral, -0.2);
}

#[test]
fn validate_refuses_inconsistent_parameters() {
    let m = AltitudeController::with_start_values();
    assert_eq!(m.validate(false), Ok(()));
    assert_eq!(m.validate(true), Ok(()));

    let mut bad = m.clone();
    bad.params.thrust_min = 30.0;
    bad.params.thrust_max = 28.8;
    let why = bad.validate(false).unwrap_err();
    assert!(why.contains("thrust_min"), "{why}");
    assert!(bad.validate(true).is_err());
    // Equal limits are consistent.
    bad.params.thrust_min = 28.8;
    assert_eq!(bad.validate(false), Ok(()));

    for &start in &[0.04, 1000.5] {
        let mut bad = m.clone();
        bad.m_hat_start = start;
        let why = bad.validate(false).unwrap_err();
        assert!(why.contains("m_hat_start"), "{why}");
        // After initialization m_hat_start no longer matters (it is fixed and already used).
        assert_eq!(bad.validate(true), Ok(()));
    }
    let mut ok = m.clone();
    ok.m_hat_start = 0.05; // at the bound
    assert_eq!(ok.validate(false), Ok(()));
    ok.m_hat_start = 1000.0;
    assert_eq!(ok.validate(false), Ok(()));
    // Narrowing the bounds below the start value is refused before initialization.
    let mut bad = m.clone();
    bad.params.m_hat_max = 1.5;
    assert!(bad.validate(false).is_err());
    let mut bad = m.clone();
    bad.params.m_hat_min = 3.0;
    bad.params.m_hat_max = 2.5;
    assert!(bad.validate(true).is_err());
}

#[test]
fn table_has_no_problems() {
    let problems = check_table(TABLE);
    assert!(problems.is_empty(), "{problems:#?}");
}

#[test]
fn table_matches_spec_section_3() {
    let inputs = [
        ("z", "m"),
        ("vz", "m/s"),
        ("z_ref", "m"),
        ("vz_ref", "m/s"),
        ("az_ref", "m/s2"),
        ("phi", "rad"),
        ("theta", "rad"),
    ];
    for (name, u) in inputs {
        let v = var(name);
        assert_eq!(v.causality, Causality::Input, "{name}");
        assert_eq!(v.variability, Variability::Continuous, "{name}");
        match &v.kind {
            Kind::Real { unit, start, .. } => {
                assert_eq!(*unit, u, "{name}");
                assert_eq!(*start, 0.0, "{name}");
            }
            _ => panic!("{name} is not Real"),
        }
    }
    let outputs = [
        ("thrust", "N"),
        ("m_hat", "kg"),
        ("d_hat", "N"),
        ("s", "m/s"),
        ("e", "m"),
        ("z_hat", "m"),
        ("vz_hat", "m/s"),
    ];
    for (name, u) in outputs {
        let v = var(name);
        assert_eq!(v.causality, Causality::Output, "{name}");
        match &v.kind {
            Kind::Real { unit, .. } => assert_eq!(*unit, u, "{name}"),
            _ => panic!("{name} is not Real"),
        }
    }
    let sat_v = var("saturated");
    assert_eq!(sat_v.causality, Causality::Output);
    assert!(matches!(sat_v.kind, Kind::Boolean { .. }));

    // Parameters and their Table 2 / SPEC default start values.
    let reals: [(&str, f64); 27] = [
        ("a0", 10.0),
        ("b", 3.0),
        ("beta", 1.5),
        ("p", 1.0),
        ("q", 3.0),
        ("delta", 1.0),
        ("k1", 7.5),
        ("k2", 8.0),
        ("gamma1", 1.5),
        ("gamma2", 2.0),
        ("g", 9.8),
        ("m_hat_start", 2.0),
        ("d_hat_start", 0.0),
        ("m_hat_min", 0.05),
        ("m_hat_max", 1000.0),
        ("singularity_floor", 1e-3),
        ("beta_st", 1.25),
        ("k3", 3.5),
        ("k4", 6.0),
        ("m_nominal", 2.0),
        ("thrust_min", 0.0),
        ("thrust_max", 1e6),
        ("cos_tilt_min", 0.5),
        ("sigma_z", 0.01),
        ("sigma_vz", 0.02),
        ("q_accel", 0.5),
        ("q_bias", 2.0),
    ];
    for (name, value) in reals {
        let v = var(name);
        assert_eq!(v.causality, Causality::Parameter, "{name}");
        assert!(
            matches!(v.variability, Variability::Fixed | Variability::Tunable),
            "{name}"
        );
        match &v.kind {
            Kind::Real { start, unit, .. } => {
                assert_eq!(*start, value, "{name}");
                assert!(!unit.is_empty(), "{name}");
            }
            _ => panic!("{name} is not Real"),
        }
    }
    let enums: [(&str, &crate::core::EnumType, &[(&str, i32)]); 6] = [
        ("law", &LAW, &[("lrsmc", 1), ("stsmc", 2)]),
        (
            "derivative_form",
            &DERIVATIVE_FORM,
            &[("exact", 1), ("printed", 2)],
        ),
        (
            "adaptation",
            &ADAPTATION,
            &[("boundary_layer", 1), ("always", 2), ("off", 3)],
        ),
        ("anti_windup", &ANTI_WINDUP, &[("freeze", 1), ("off", 2)]),
        ("regressor", &REGRESSOR, &[("desired", 1), ("command", 2)]),
        ("observer", &OBSERVER, &[("kalman", 1), ("off", 2)]),
    ];
    for (name, ty, items) in enums {
        let v = var(name);
        assert_eq!(v.causality, Causality::Parameter, "{name}");
        match &v.kind {
            Kind::Enumeration {
                declared_type,
                start,
                ..
            } => {
                assert!(std::ptr::eq(*declared_type, ty), "{name}");
                assert_eq!(*start, 1, "{name}: default is the first item");
            }
            _ => panic!("{name} is not an Enumeration"),
        }
        let got: Vec<(&str, i32)> = ty.items.iter().map(|&(n, v, _)| (n, v)).collect();
        assert_eq!(got, items.to_vec(), "{name}");
        assert!(
            AltitudeController::enum_types()
                .iter()
                .any(|t| std::ptr::eq(*t, ty)),
            "{name}"
        );
    }
    // Exactly these 7 + 8 + 33 variables.
    assert_eq!(
        TABLE.len(),
        inputs.len() + outputs.len() + 1 + reals.len() + enums.len()
    );
    // The law is fixed; m_hat_start and d_hat_start are fixed (they only matter at initialization).
    assert_eq!(var("law").variability, Variability::Fixed);
    assert_eq!(var("m_hat_start").variability, Variability::Fixed);
    assert_eq!(var("d_hat_start").variability, Variability::Fixed);
    // The v2 switches are tunable (SPEC 3, issue 9).
    assert_eq!(var("anti_windup").variability, Variability::Tunable);
    assert_eq!(var("regressor").variability, Variability::Tunable);
    // So are the v3 observer and its tuning (SPEC 2.i: switching it on mid-run restarts it).
    for name in ["observer", "sigma_z", "sigma_vz", "q_accel", "q_bias"] {
        assert_eq!(var(name).variability, Variability::Tunable, "{name}");
    }
    // Ranges (SPEC 2.i): sigma_* > 0 (floored at 1 nm), q_* >= 0.
    for (name, lo) in [
        ("sigma_z", 1e-9),
        ("sigma_vz", 1e-9),
        ("q_accel", 0.0),
        ("q_bias", 0.0),
    ] {
        match &var(name).kind {
            Kind::Real { min, max, .. } => assert_eq!((*min, *max), (lo, 1e9), "{name}"),
            _ => panic!("{name} is not Real"),
        }
    }
}

#[test]
fn start_values_are_the_law_defaults() {
    let m = AltitudeController::with_start_values();
    assert_eq!(m.params, Params::default());
    assert_eq!(m.inputs, Inputs::default());
    assert_eq!((m.m_hat_start, m.d_hat_start), (2.0, 0.0));
    assert_eq!(
        (
            m.codes.law,
            m.codes.derivative_form,
            m.codes.adaptation,
            m.codes.anti_windup,
            m.codes.regressor,
            m.codes.observer
        ),
        (1, 1, 1, 1, 1, 1)
    );
    assert_eq!(
        (m.params.anti_windup, m.params.regressor),
        (AntiWindup::Freeze, Regressor::Desired)
    );
    // Table 2 literally.
    let p = &m.params;
    assert_eq!(
        [
            p.a0,
            p.b,
            p.beta,
            p.p,
            p.q,
            p.delta,
            p.g,
            p.k1,
            p.k2,
            p.gamma1,
            p.gamma2,
            p.beta_st,
            p.k3,
            p.k4,
            p.m_nominal
        ],
        [
            10.0, 3.0, 1.5, 1.0, 3.0, 1.0, 9.8, 7.5, 8.0, 1.5, 2.0, 1.25, 3.5, 6.0, 2.0
        ]
    );
    assert_eq!(p.cos_tilt_min, 0.5);
}

#[test]
fn every_accessor_reaches_its_own_field() {
    // Write a distinct value through each Real accessor and check the field of the same name.
    let fields: &[(&str, fn(&AltitudeController) -> f64)] = &[
        ("z", |m| m.inputs.z),
        ("vz", |m| m.inputs.vz),
        ("z_ref", |m| m.inputs.z_ref),
        ("vz_ref", |m| m.inputs.vz_ref),
        ("az_ref", |m| m.inputs.az_ref),
        ("phi", |m| m.inputs.phi),
        ("theta", |m| m.inputs.theta),
        ("thrust", |m| m.outputs.thrust),
        ("m_hat", |m| m.outputs.m_hat),
        ("d_hat", |m| m.outputs.d_hat),
        ("s", |m| m.outputs.s),
        ("e", |m| m.outputs.e),
        ("z_hat", |m| m.outputs.z_hat),
        ("vz_hat", |m| m.outputs.vz_hat),
        ("a0", |m| m.params.a0),
        ("b", |m| m.params.b),
        ("beta", |m| m.params.beta),
        ("p", |m| m.params.p),
        ("q", |m| m.params.q),
        ("delta", |m| m.params.delta),
        ("k1", |m| m.params.k1),
        ("k2", |m| m.params.k2),
        ("gamma1", |m| m.params.gamma1),
        ("gamma2", |m| m.params.gamma2),
        ("g", |m| m.params.g),
        ("m_hat_start", |m| m.m_hat_start),
        ("d_hat_start", |m| m.d_hat_start),
        ("m_hat_min", |m| m.params.m_hat_min),
        ("m_hat_max", |m| m.params.m_hat_max),
        ("singularity_floor", |m| m.params.singularity_floor),
        ("beta_st", |m| m.params.beta_st),
        ("k3", |m| m.params.k3),
        ("k4", |m| m.params.k4),
        ("m_nominal", |m| m.params.m_nominal),
        ("thrust_min", |m| m.params.thrust_min),
        ("thrust_max", |m| m.params.thrust_max),
        ("cos_tilt_min", |m| m.params.cos_tilt_min),
        ("sigma_z", |m| m.params.tuning.sigma_z),
        ("sigma_vz", |m| m.params.tuning.sigma_vz),
        ("q_accel", |m| m.params.tuning.q_accel),
        ("q_bias", |m| m.params.tuning.q_bias),
    ];
    let mut m = AltitudeController::default();
    for (i, v) in TABLE.iter().enumerate() {
        if let Kind::Real { access, .. } = &v.kind {
            *access(&mut m) = 100.0 + i as f64;
        }
    }
    let mut seen = 0;
    for (name, read) in fields {
        let i = TABLE.iter().position(|v| v.name == *name).unwrap();
        assert_eq!(read(&m), 100.0 + i as f64, "{name}");
        seen += 1;
    }
    let n_real = TABLE
        .iter()
        .filter(|v| matches!(v.kind, Kind::Real { .. }))
        .count();
    assert_eq!(seen, n_real);
    let ints: &[(&str, fn(&AltitudeController) -> i32)] = &[
        ("law", |m| m.codes.law),
        ("derivative_form", |m| m.codes.derivative_form),
        ("adaptation", |m| m.codes.adaptation),
        ("anti_windup", |m| m.codes.anti_windup),
        ("regressor", |m| m.codes.regressor),
        ("observer", |m| m.codes.observer),
    ];
    for (i, v) in TABLE.iter().enumerate() {
        if let Kind::Enumeration { access, .. } = &v.kind {
            *access(&mut m) = 50 + i as i32;
        }
    }
    for (name, read) in ints {
        let i = TABLE.iter().position(|v| v.name == *name).unwrap();
        assert_eq!(read(&m), 50 + i as i32, "{name}");
    }
    if let Kind::Boolean { access, .. } = &var("saturated").kind {
        *access(&mut m) = true;
    }
    assert!(m.outputs.saturated);
}

#[test]
fn enumeration_codes_select_the_variants() {
    // derivative_form = 2 (printed) through the model: the derivative_forms point at e = -0.5, e' = 0.4.
    let a = 10.0 + (f64::powf(3.0, 0.4) - 1.0) * 0.4;
    let s = 0.4 + a * -0.5 + 1.5 * -0.125;
    let r = -7.5 * f64::sqrt(-s) * -1.0 - 8.0 * f64::asinh(s);
    let mut log = Log::new();
    for (code, d) in [(1, 0.45), (2, -0.225)] {
        let mut m = AltitudeController::with_start_values();
        m.codes.derivative_form = code;
        m.inputs.z = -0.5;
        m.inputs.vz = 0.4;
        with_ctx(&mut log, |ctx| m.initialize(0.0, ctx));
        close(m.outputs.thrust, 2.0 * (9.8 - a * 0.4 - d + r));
    }
    // adaptation codes at the gating point with delta = 0.49 (|s| = 0.5 outside).
    for (code, adapts) in [(1, false), (2, true), (3, false)] {
        let mut m = AltitudeController::with_start_values();
        m.codes.adaptation = code;
        m.params.delta = 0.49;
        m.inputs.vz = -0.5;
        with_ctx(&mut log, |ctx| m.initialize(0.0, ctx));
        with_ctx(&mut log, |ctx| m.do_step(0.0, 0.01, ctx));
        assert_eq!(m.states.m_hat != 2.0, adapts, "adaptation {code}");
        assert_eq!(m.states.d_hat != 0.0, adapts, "adaptation {code}");
    }
    // adaptation off (3) inside the layer: nothing moves.
    let mut m = AltitudeController::with_start_values();
    m.codes.adaptation = 3;
    m.inputs.vz = -0.5;
    with_ctx(&mut log, |ctx| m.initialize(0.0, ctx));
    with_ctx(&mut log, |ctx| m.do_step(0.0, 0.01, ctx));
    assert_eq!((m.states.m_hat, m.states.d_hat), (2.0, 0.0));
    assert!(log.is_empty());
}

#[test]
fn hidden_state_round_trips() {
    use crate::core::snapshot::{StateReader, StateWriter};
    let mut m = AltitudeController::with_start_values();
    m.states = States {
        m_hat: 2.25,
        d_hat: -0.125,
        st_integral: 0.375,
    };
    m.tilt_warned = true;
    // The observer's state (SPEC 2.i), every field distinct.
    m.filter = super::observer::Filter {
        x: [5.0625, -0.03125, 0.5],
        p: [[1e-4, 2e-5, 3e-6], [2e-5, 4e-4, 5e-5], [3e-6, 5e-5, 0.75]],
        a_prev: 0.125,
        h_prev: 1e-3,
        sampled: true,
    };
    let mut w = StateWriter::new(Vec::new());
    m.write_hidden(&mut w);
    let bytes = w.into_inner();
    // m_hat, d_hat, I, x (3), P (9), a_prev, h_prev: 17 f64; two flags.
    assert_eq!(bytes.len(), 17 * 8 + 2);
    let mut back = AltitudeController::with_start_values();
    let mut r = StateReader::new(&bytes);
    back.read_hidden(&mut r).unwrap();
    assert_eq!(r.remaining(), 0);
    assert_eq!(back.states, m.states);
    assert!(back.tilt_warned);
    assert_eq!(back.filter, m.filter);
    // A non-finite observer state is refused (x[1] at byte 3*8 + 1 + 8, a_prev after P).
    for (at, what) in [
        (25, "x"),
        (25 + 2 * 8 + 4 * 8, "P"),
        (25 + 12 * 8, "a_prev"),
    ] {
        let mut bad = bytes.clone();
        bad[at..at + 8].copy_from_slice(&f64::NAN.to_bits().to_le_bytes());
        let mut r = StateReader::new(&bad);
        let why = AltitudeController::default()
            .read_hidden(&mut r)
            .unwrap_err();
        assert!(why.contains(what), "{why}");
    }
    // Truncated hidden state is refused.
    for n in 0..bytes.len() {
        let mut r = StateReader::new(&bytes[..n]);
        assert!(
            AltitudeController::default().read_hidden(&mut r).is_err(),
            "length {n}"
        );
    }
}
