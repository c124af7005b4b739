//! Unit tests of the AltitudeController adapter through the `Model` trait: sample and hold, the
//! tilt warning, the variable table against SPEC section 3, start values, accessors, codes and
//! the hidden state. The law's own tests (values worked out by hand from SPEC section 1) are in
//! the law crate (law/src/tests/).
// `x * -1.0` spells out sat(s) = -1 in the hand arithmetic; the tables are tuples of closures.
#![allow(clippy::neg_multiply, clippy::type_complexity)]

use super::law::{AntiWindup, Inputs, Params, Regressor, States};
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

/// u1z at the gating point (e = 0, e' = -0.5) for a boundary-layer thickness delta
/// (sat(-0.5) = max(-0.5/delta, -1)).
fn gating_u1z(delta: f64) -> f64 {
    let a = 10.0 + (f64::powf(3.0, 0.5) - 1.0) * 0.5;
    let satv = (-0.5 / delta).max(-1.0);
    9.8 - a * -0.5 - 7.5 * f64::sqrt(0.5) * satv - 8.0 * f64::asinh(-0.5)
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
    assert_eq!(
        (m.state.estimates.m_hat, m.state.estimates.d_hat),
        (2.0, 0.0)
    );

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
    close(m.state.estimates.m_hat, m1);
    close(m.state.estimates.d_hat, d1);

    // do_step(h, h) with the same inputs: thrust(h) uses the advanced estimates.
    with_ctx(&mut log, |ctx| m.do_step(h, h, ctx));
    close(m.outputs.thrust, m1 * u1z - d1);
    close(m.outputs.m_hat, m1);
    close(m.outputs.d_hat, d1);
    close(m.state.estimates.m_hat, m1 + h * (-2.0 * -0.5 * 9.8));
    close(m.state.estimates.d_hat, d1 + h * 1.5 * -0.5);

    // New inputs act on the very next sample (no delay): e = 0 and e' = 0 -> u1z = 9.8.
    m.inputs.vz = 0.0;
    let (m2, d2) = (m.state.estimates.m_hat, m.state.estimates.d_hat);
    with_ctx(&mut log, |ctx| m.do_step(2.0 * h, h, ctx));
    close(m.outputs.thrust, m2 * 9.8 - d2);
    assert_eq!(m.outputs.s, 0.0);
    // s = 0: the estimates are unchanged by the Euler step.
    assert_eq!((m.state.estimates.m_hat, m.state.estimates.d_hat), (m2, d2));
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
    m.params.m_hat_start = 5.0;
    m.params.d_hat_start = 1.5;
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
    close(m.state.estimates.st_integral, -0.1);
    with_ctx(&mut log, |ctx| m.do_step(0.1, 0.1, ctx));
    close(
        m.outputs.thrust,
        3.0 * (9.8 + 3.5 * f64::sqrt(0.5) + 6.0 * 0.1),
    );
    assert_eq!((m.outputs.m_hat, m.outputs.d_hat), (3.0, 0.0));
    close(m.state.estimates.st_integral, -0.2);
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
        bad.params.m_hat_start = start;
        let why = bad.validate(false).unwrap_err();
        assert!(why.contains("m_hat_start"), "{why}");
        // After initialization m_hat_start no longer matters (it is fixed and already used).
        assert_eq!(bad.validate(true), Ok(()));
    }
    let mut ok = m.clone();
    ok.params.m_hat_start = 0.05; // at the bound
    assert_eq!(ok.validate(false), Ok(()));
    ok.params.m_hat_start = 1000.0;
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

/// The law crate's parameter list (what its own checks and the C API refuse by) is the table's:
/// the same real parameters, the same ranges, the same fields, the same refusal words.
#[test]
fn real_parameters_are_the_law_crates() {
    use crate::core::instance::check_real;
    use hoverload_law::params::{REALS, check_range};
    let rows: Vec<_> = TABLE
        .iter()
        .filter(|v| v.causality == Causality::Parameter && matches!(v.kind, Kind::Real { .. }))
        .collect();
    assert_eq!(
        rows.iter().map(|v| v.name).collect::<Vec<_>>(),
        REALS.iter().map(|r| r.name).collect::<Vec<_>>()
    );
    for (v, r) in rows.iter().zip(REALS) {
        let Kind::Real {
            min, max, access, ..
        } = &v.kind
        else {
            unreachable!()
        };
        assert_eq!((*min, *max), r.range, "{}", v.name);
        let mut m = AltitudeController::with_start_values();
        *access(&mut m) = 0.375;
        assert_eq!(
            (r.get)(&m.params),
            0.375,
            "{} reaches another field",
            v.name
        );
        for x in [r.range.0 - 1.0, r.range.1 + 1.0, f64::NAN, f64::INFINITY] {
            let fmu = check_real(&v.kind, x).err();
            let law = check_range(x, r.range).err().map(|why| why.to_string());
            assert_eq!(fmu, law, "{} = {x}", v.name);
        }
    }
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
    assert_eq!((m.params.m_hat_start, m.params.d_hat_start), (2.0, 0.0));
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
        ("m_hat_start", |m| m.params.m_hat_start),
        ("d_hat_start", |m| m.params.d_hat_start),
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
        assert_eq!(m.state.estimates.m_hat != 2.0, adapts, "adaptation {code}");
        assert_eq!(m.state.estimates.d_hat != 0.0, adapts, "adaptation {code}");
    }
    // adaptation off (3) inside the layer: nothing moves.
    let mut m = AltitudeController::with_start_values();
    m.codes.adaptation = 3;
    m.inputs.vz = -0.5;
    with_ctx(&mut log, |ctx| m.initialize(0.0, ctx));
    with_ctx(&mut log, |ctx| m.do_step(0.0, 0.01, ctx));
    assert_eq!(
        (m.state.estimates.m_hat, m.state.estimates.d_hat),
        (2.0, 0.0)
    );
    assert!(log.is_empty());
}

#[test]
fn hidden_state_round_trips() {
    use crate::core::snapshot::{StateReader, StateWriter};
    let mut m = AltitudeController::with_start_values();
    m.state.estimates = States {
        m_hat: 2.25,
        d_hat: -0.125,
        st_integral: 0.375,
    };
    m.tilt_warned = true;
    // The observer's state (SPEC 2.i), every field distinct.
    m.state.filter = super::observer::Filter {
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
    assert_eq!(back.state.estimates, m.state.estimates);
    assert!(back.tilt_warned);
    assert_eq!(back.state.filter, m.state.filter);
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
