//! Unit tests of the AltitudeController: the control laws against values worked out by hand from
//! SPEC section 1 (every expectation below is the SPEC formula evaluated with literal numbers,
//! never a call of the function under test), and the model through the `Model` trait.
// `x * -1.0` spells out sat(s) = -1 in the hand arithmetic; the tables are tuples of closures.
#![allow(clippy::neg_multiply, clippy::type_complexity)]

use crate::law::{
    self, Adaptation, DerivativeForm, Inputs, Law, Params, Regressor, States, sat, sign0,
    signed_pow,
};
#[allow(unused_imports)]
use std::prelude::rust_2024::*;
#[allow(unused_imports)]
use std::{eprintln, format, println, vec};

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
    super::inputs((z, vz, z_ref, vz_ref, az_ref, phi, theta))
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
        cos_tilt_min: crate::math::cos(phi),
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
