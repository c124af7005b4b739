//! Numerical safety (property tests): the controller's outputs stay finite and inside the thrust
//! limits for any finite inputs in wide ranges and any valid parameter set, through the C ABI and
//! directly on `hoverload::models::controller::law`; the thrust points the right way far from
//! the setpoint; the plant either stays finite or refuses the step with fmi2Discard, asks to be
//! terminated and says why. Also: a huge communication step returns in bounded time.
//!
//! Build the libraries first:
//! `cargo build --release -p altitude-controller-fmu -p probe-fmu -p quadrotor-plant-fmu`.

mod abi_support;

use abi_support::closed_loop::{cvr, pvr};
use abi_support::*;
use hoverload::core::Model;
use hoverload::models::controller::AltitudeController;
use hoverload::models::controller::law::{
    self, Adaptation, AntiWindup, DerivativeForm, Inputs, Law, Params, Regressor, States,
};
use hoverload::models::controller::observer::{Observer, Tuning};
use hoverload::models::plant::QuadrotorPlant;
use proptest::prelude::*;
use proptest::test_runner::Config;
use std::f64::consts::FRAC_PI_2;

fn config(cases: u32) -> Config {
    Config {
        cases,
        // No regression files in the source tree; failures print the minimal case instead.
        failure_persistence: None,
        ..Config::default()
    }
}

// ----- strategies ------------------------------------------------------------------------------

/// A valid controller parameter set (every value inside its range in the variable table,
/// m_hat_min <= m_hat_start <= m_hat_max, thrust_min <= thrust_max), in wide ranges.
#[derive(Debug, Clone)]
struct CtrlParams {
    law: i32,
    derivative_form: i32,
    adaptation: i32,
    anti_windup: i32,
    regressor: i32,
    observer: i32,
    /// (vr, value) of every Real parameter.
    reals: Vec<(u32, f64)>,
}

impl CtrlParams {
    fn get(&self, vr: u32) -> f64 {
        self.reals
            .iter()
            .find(|(v, _)| *v == vr)
            .map(|(_, x)| *x)
            .expect("parameter present")
    }

    /// The same parameters as the law's `Params` and the start `States`.
    fn law_params(&self) -> (Params, States) {
        let g = |vr| self.get(vr);
        let p = Params {
            law: if self.law == 2 {
                Law::StSmc
            } else {
                Law::LrSmc
            },
            a0: g(cvr::A0),
            b: g(cvr::B),
            beta: g(cvr::BETA),
            p: g(cvr::P),
            q: g(cvr::Q),
            delta: g(cvr::DELTA),
            k1: g(cvr::K1),
            k2: g(cvr::K2),
            gamma1: g(cvr::GAMMA1),
            gamma2: g(cvr::GAMMA2),
            g: g(cvr::G),
            m_hat_start: g(cvr::M_HAT_START),
            d_hat_start: g(cvr::D_HAT_START),
            m_hat_min: g(cvr::M_HAT_MIN),
            m_hat_max: g(cvr::M_HAT_MAX),
            derivative_form: if self.derivative_form == 2 {
                DerivativeForm::Printed
            } else {
                DerivativeForm::Exact
            },
            adaptation: match self.adaptation {
                2 => Adaptation::Always,
                3 => Adaptation::Off,
                _ => Adaptation::BoundaryLayer,
            },
            anti_windup: if self.anti_windup == 2 {
                AntiWindup::Off
            } else {
                AntiWindup::Freeze
            },
            regressor: if self.regressor == 2 {
                Regressor::Command
            } else {
                Regressor::Desired
            },
            singularity_floor: g(cvr::SINGULARITY_FLOOR),
            beta_st: g(cvr::BETA_ST),
            k3: g(cvr::K3),
            k4: g(cvr::K4),
            m_nominal: g(cvr::M_NOMINAL),
            thrust_min: g(cvr::THRUST_MIN),
            thrust_max: g(cvr::THRUST_MAX),
            cos_tilt_min: g(cvr::COS_TILT_MIN),
            observer: if self.observer == 2 {
                Observer::Off
            } else {
                Observer::Kalman
            },
            tuning: Tuning {
                sigma_z: g(cvr::SIGMA_Z),
                sigma_vz: g(cvr::SIGMA_VZ),
                q_accel: g(cvr::Q_ACCEL),
                q_bias: g(cvr::Q_BIAS),
            },
        };
        let st = States {
            m_hat: g(cvr::M_HAT_START),
            d_hat: g(cvr::D_HAT_START),
            st_integral: 0.0,
        };
        (p, st)
    }
}

/// A gain: mostly in [lo, hi), sometimes exactly lo or an absurd but valid 1e300.
fn gain(lo: f64, hi: f64) -> impl Strategy<Value = f64> + Clone {
    prop_oneof![8 => lo..hi, 1 => Just(lo), 1 => Just(1e300)]
}

fn ctrl_params() -> impl Strategy<Value = CtrlParams> {
    let gains = (
        gain(0.0, 100.0), // a0
        gain(0.0, 10.0),  // b
        gain(0.0, 10.0),  // beta
        gain(1e-6, 5.0),  // p
        gain(1e-6, 5.0),  // q
        gain(1e-9, 10.0), // delta
        gain(0.0, 50.0),  // k1
        gain(0.0, 50.0),  // k2
        gain(0.0, 20.0),  // gamma1
        gain(0.0, 20.0),  // gamma2
    );
    let rest = (
        0.0..100.0f64,    // g
        0.05..50.0f64,    // m_hat_start
        -100.0..100.0f64, // d_hat_start
        1e-3..0.05f64,    // m_hat_min
        50.0..1e4f64,     // m_hat_max
        1e-9..1.0f64,     // singularity_floor
        (
            gain(0.0, 10.0),
            gain(0.0, 50.0),
            gain(0.0, 50.0),
            gain(0.1, 50.0),
        ), // beta_st, k3, k4, m_nominal
        (-1e3..100.0f64, 0.0..1e6f64), // thrust_min, thrust_max - thrust_min
        1e-3..1.0f64,     // cos_tilt_min
    );
    // The observer's tuning over its whole range (SPEC 2.i), its ends included.
    let sigma = || prop_oneof![6 => 1e-4..1.0f64, 1 => Just(1e-9), 1 => Just(1e9)];
    let intensity = || prop_oneof![6 => 0.0..20.0f64, 1 => Just(0.0), 1 => Just(1e9)];
    let tuning = (sigma(), sigma(), intensity(), intensity());
    let codes = (1..=2i32, 1..=2i32, 1..=3i32, 1..=2i32, 1..=2i32, 1..=2i32);
    (codes, gains, rest, tuning).prop_map(|((law, df, ad, aw, rg, ob), gains, rest, tuning)| {
        let (a0, b, beta, p, q, delta, k1, k2, gamma1, gamma2) = gains;
        let (g, mhs, dhs, mmin, mmax, floor, (bst, k3, k4, mnom), (tmin, span), ctm) = rest;
        CtrlParams {
            law,
            derivative_form: df,
            adaptation: ad,
            anti_windup: aw,
            regressor: rg,
            observer: ob,
            reals: vec![
                (cvr::A0, a0),
                (cvr::B, b),
                (cvr::BETA, beta),
                (cvr::P, p),
                (cvr::Q, q),
                (cvr::DELTA, delta),
                (cvr::K1, k1),
                (cvr::K2, k2),
                (cvr::GAMMA1, gamma1),
                (cvr::GAMMA2, gamma2),
                (cvr::G, g),
                (cvr::M_HAT_START, mhs),
                (cvr::D_HAT_START, dhs),
                (cvr::M_HAT_MIN, mmin),
                (cvr::M_HAT_MAX, mmax),
                (cvr::SINGULARITY_FLOOR, floor),
                (cvr::BETA_ST, bst),
                (cvr::K3, k3),
                (cvr::K4, k4),
                (cvr::M_NOMINAL, mnom),
                (cvr::THRUST_MIN, tmin),
                (cvr::THRUST_MAX, tmin + span),
                (cvr::COS_TILT_MIN, ctm),
                (cvr::SIGMA_Z, tuning.0),
                (cvr::SIGMA_VZ, tuning.1),
                (cvr::Q_ACCEL, tuning.2),
                (cvr::Q_BIAS, tuning.3),
            ],
        }
    })
}

/// Controller inputs: |e| <= 1e6 m, |e'| <= 1e4 m/s, references in wide ranges, tilts in
/// [-pi/2, pi/2]. Returned as the seven input values in table order.
fn ctrl_inputs() -> impl Strategy<Value = [f64; 7]> {
    (
        -1e6..1e6f64,           // e
        -1e4..1e4f64,           // e'
        -1e3..1e3f64,           // z_ref
        -100.0..100.0f64,       // vz_ref
        -100.0..100.0f64,       // az_ref
        -FRAC_PI_2..=FRAC_PI_2, // phi
        -FRAC_PI_2..=FRAC_PI_2, // theta
    )
        .prop_map(|(e, ed, z_ref, vz_ref, az_ref, phi, theta)| {
            [z_ref + e, vz_ref + ed, z_ref, vz_ref, az_ref, phi, theta]
        })
}

/// Exact extremes mixed in: the proptest ranges rarely hit the end points.
fn edge_inputs() -> impl Strategy<Value = [f64; 7]> {
    let e = prop_oneof![Just(0.0), Just(1e6), Just(-1e6), Just(1e-300), -1e6..1e6f64];
    let ed = prop_oneof![Just(0.0), Just(1e4), Just(-1e4), -1e4..1e4f64];
    let ang = prop_oneof![
        Just(FRAC_PI_2),
        Just(-FRAC_PI_2),
        Just(0.0),
        -FRAC_PI_2..=FRAC_PI_2
    ];
    (e, ed, ang.clone(), ang).prop_map(|(e, ed, phi, theta)| [e, ed, 0.0, 0.0, 0.0, phi, theta])
}

/// A communication step: mostly 1e-4..0.1 s, sometimes absurdly long (still valid: h > 0).
fn step_size() -> impl Strategy<Value = f64> {
    prop_oneof![8 => 1e-4..0.1f64, 1 => Just(1e300), 1 => Just(f64::MAX)]
}

const INPUTS: [u32; 7] = [
    cvr::Z,
    cvr::VZ,
    cvr::Z_REF,
    cvr::VZ_REF,
    cvr::AZ_REF,
    cvr::PHI,
    cvr::THETA,
];
const OUTPUTS: [u32; 7] = [
    cvr::THRUST,
    cvr::M_HAT,
    cvr::D_HAT,
    cvr::S,
    cvr::E,
    cvr::Z_HAT,
    cvr::VZ_HAT,
];

fn ctrl_guid() -> &'static str {
    AltitudeController::INFO.guid
}

fn plant_guid() -> &'static str {
    QuadrotorPlant::INFO.guid
}

/// The checks on one set of controller outputs [thrust, m_hat, d_hat, s, e, z_hat, vz_hat].
fn check_outputs(out: &[f64], tmin: f64, tmax: f64, when: &str) -> Result<(), TestCaseError> {
    let names = ["thrust", "m_hat", "d_hat", "s", "e", "z_hat", "vz_hat"];
    for (n, v) in names.iter().zip(out) {
        prop_assert!(
            v.is_finite(),
            "{when}: {n} = {v} is not finite; outputs {out:?}"
        );
    }
    prop_assert!(
        tmin <= out[0] && out[0] <= tmax,
        "{when}: thrust {} outside [{tmin}, {tmax}]",
        out[0]
    );
    Ok(())
}

/// A controller through the C ABI with `params`, initial inputs `first`, exitInit done.
fn controller_with(params: &CtrlParams, first: &[f64; 7]) -> Result<Instance, TestCaseError> {
    let c = controller().instantiate("numerics", ctrl_guid());
    prop_assert_eq!(c.setup_experiment(0.0, None), OK);
    prop_assert_eq!(c.enter_init(), OK);
    let ints = [
        params.law,
        params.derivative_form,
        params.adaptation,
        params.anti_windup,
        params.regressor,
        params.observer,
    ];
    let vrs = [
        cvr::LAW,
        cvr::DERIVATIVE_FORM,
        cvr::ADAPTATION,
        cvr::ANTI_WINDUP,
        cvr::REGRESSOR,
        cvr::OBSERVER,
    ];
    prop_assert_eq!(c.set_integer(&vrs, &ints), OK, "{}", c.log_dump());
    for &(vr, v) in &params.reals {
        prop_assert_eq!(
            c.set_real(&[vr], &[v]),
            OK,
            "vr {} = {}: {}",
            vr,
            v,
            c.log_dump()
        );
    }
    prop_assert_eq!(c.set_real(&INPUTS, first), OK, "{}", c.log_dump());
    let st = c.exit_init();
    // fmi2Warning: the tilt floor was hit (logged once).
    prop_assert!(
        st == OK || st == WARNING,
        "exitInit {}: {}",
        st,
        c.log_dump()
    );
    Ok(c)
}

proptest! {
    #![proptest_config(config(256))]

    /// Through the C ABI: the outputs after exitInit and after each of several steps with new
    /// random inputs are finite and the thrust is within the limits.
    #[test]
    fn controller_outputs_finite_and_limited_through_the_abi(
        params in ctrl_params(),
        first in prop_oneof![ctrl_inputs(), edge_inputs()],
        steps in proptest::collection::vec((prop_oneof![ctrl_inputs(), edge_inputs()], step_size()), 1..6),
    ) {
        let (tmin, tmax) = (params.get(cvr::THRUST_MIN), params.get(cvr::THRUST_MAX));
        let c = controller_with(&params, &first)?;
        let mut out = [0.0; 7];
        prop_assert_eq!(c.get_real_into(&OUTPUTS, &mut out), OK);
        check_outputs(&out, tmin, tmax, "after exitInit")?;
        let mut t = 0.0;
        for (k, (inp, h)) in steps.iter().enumerate() {
            if !(t + h).is_finite() {
                continue; // a step ending at t = inf (after a 1e300 s one): not a valid request
            }
            prop_assert_eq!(c.set_real(&INPUTS, inp), OK, "{}", c.log_dump());
            let st = c.do_step(t, *h);
            prop_assert!(st == OK || st == WARNING, "doStep {}: {}: {}", k, st, c.log_dump());
            t += h;
            prop_assert_eq!(c.get_real_into(&OUTPUTS, &mut out), OK);
            check_outputs(&out, tmin, tmax, &format!("after step {k}"))?;
            let (st, sat) = c.get_boolean(&[cvr::SATURATED]);
            prop_assert_eq!(st, OK);
            prop_assert!(sat[0] == 0 || sat[0] == 1, "saturated = {}", sat[0]);
        }
    }

    /// Directly on the law functions, from random estimator states: sample, advance, sample.
    #[test]
    fn law_functions_finite_and_limited(
        params in ctrl_params(),
        a in prop_oneof![ctrl_inputs(), edge_inputs()],
        b in prop_oneof![ctrl_inputs(), edge_inputs()],
        d_hat in -1e3..1e3f64,
        integral in -1e3..1e3f64,
        h in step_size(),
    ) {
        let (p, mut st) = params.law_params();
        st.d_hat = d_hat;
        st.st_integral = integral;
        let inp = |x: &[f64; 7]| Inputs {
            z: x[0], vz: x[1], z_ref: x[2], vz_ref: x[3], az_ref: x[4], phi: x[5], theta: x[6],
        };
        for (when, x) in [("first sample", &a), ("second sample", &b)] {
            let smp = law::sample(&inp(x), &p, &st);
            let fields = [smp.thrust, smp.s, smp.e, smp.u1z];
            prop_assert!(fields.iter().all(|v| v.is_finite()),
                "{}: sample not finite: {:?}", when, smp);
            prop_assert!(p.thrust_min <= smp.thrust && smp.thrust <= p.thrust_max,
                "{}: thrust {} outside [{}, {}]", when, smp.thrust, p.thrust_min, p.thrust_max);
            law::advance(&mut st, &smp, &p, h);
            prop_assert!(st.m_hat.is_finite() && st.d_hat.is_finite() && st.st_integral.is_finite(),
                "{}: states not finite after advance: {:?}", when, st);
            prop_assert!(p.m_hat_min <= st.m_hat && st.m_hat <= p.m_hat_max,
                "{}: m_hat {} outside its projection bounds", when, st.m_hat);
        }
    }

    /// e' = 0 and the vehicle far below the setpoint (e < -10): full thrust; far above
    /// (e > 10): minimum thrust. Default gains, random start estimates, tilt and reference.
    /// The limit is small: 100 N for the LR-SMC; 30 N for the super-twisting baseline, whose
    /// command at e = -10 is only m_nominal*(g + k3*sqrt(12.5)) = 44 N at level attitude.
    #[test]
    fn thrust_points_the_right_way_far_from_the_setpoint(
        stsmc in any::<bool>(),
        m_hat_start in 0.5..5.0f64,
        d_hat_start in -5.0..5.0f64,
        dist in 10.0f64..1e6,
        below in any::<bool>(),
        z_ref in -1e3..1e3f64,
        vz_ref in -100.0..100.0f64,
        phi in -FRAC_PI_2..=FRAC_PI_2,
        theta in -FRAC_PI_2..=FRAC_PI_2,
        tmax_frac in 0.05..1.0f64,
    ) {
        let tmax = tmax_frac * if stsmc { 30.0 } else { 100.0 };
        let e = if below { -dist } else { dist };
        let dist_ok = e.abs() > 10.0;
        prop_assume!(dist_ok);
        let c = controller().instantiate("direction", ctrl_guid());
        prop_assert_eq!(c.setup_experiment(0.0, None), OK);
        prop_assert_eq!(c.enter_init(), OK);
        prop_assert_eq!(c.set_integer(&[cvr::LAW], &[if stsmc { 2 } else { 1 }]), OK);
        prop_assert_eq!(
            c.set_real(
                &[cvr::M_HAT_START, cvr::D_HAT_START, cvr::THRUST_MIN, cvr::THRUST_MAX],
                &[m_hat_start, d_hat_start, 0.0, tmax]
            ),
            OK
        );
        // e' = vz - vz_ref = 0 exactly.
        let inputs = [z_ref + e, vz_ref, z_ref, vz_ref, 0.0, phi, theta];
        prop_assert_eq!(c.set_real(&INPUTS, &inputs), OK);
        let st = c.exit_init();
        prop_assert!(st == OK || st == WARNING, "{}", c.log_dump());
        let thrust = c.real(cvr::THRUST);
        let want = if below { tmax } else { 0.0 };
        prop_assert_eq!(thrust, want, "e = {}, law {}, thrust_max {}", e, if stsmc { "stsmc" } else { "lrsmc" }, tmax);
        prop_assert_eq!(c.get_boolean(&[cvr::SATURATED]), (OK, vec![1]));
        // The same through the law functions.
        let p = Params {
            law: if stsmc { Law::StSmc } else { Law::LrSmc },
            thrust_min: 0.0,
            thrust_max: tmax,
            ..Params::default()
        };
        let smp = law::sample(
            &Inputs { z: inputs[0], vz: inputs[1], z_ref, vz_ref, az_ref: 0.0, phi, theta },
            &p,
            &States { m_hat: m_hat_start, d_hat: d_hat_start, st_integral: 0.0 },
        );
        prop_assert_eq!(smp.thrust, want);
    }
}

// ----- the plant -----------------------------------------------------------------------------------

#[derive(Debug, Clone)]
struct PlantCase {
    reals: Vec<(u32, f64)>,
    ground: bool,
    /// Per step: (thrust, tau_x, tau_y, tau_z, d_ext, h).
    steps: Vec<([f64; 5], f64)>,
}

fn force() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1e3..1e3f64,
        2 => -1e7..1e7f64,
        1 => Just(1e300),
        1 => Just(-1e300),
        1 => Just(f64::MAX),
        1 => Just(0.0),
    ]
}

fn plant_case() -> impl Strategy<Value = PlantCase> {
    let params = (
        0.01..100.0f64,                                             // m_start
        (1e-3..10.0f64, 1e-3..10.0f64, 1e-3..10.0f64),              // inertias
        (0.0..10.0f64, 0.0..1.0f64),                                // kd_z, kd rotational (all)
        0.0..100.0f64,                                              // g
        (0.0..100.0f64, -1e3..1e3f64),                              // z_start (>= 0), vz_start
        (-3.2..3.2f64, -3.2..3.2f64),                               // phi_start, theta_start
        proptest::collection::vec((0.0..1.0f64, -0.9..10.0f64), 3), // events: (time, delta as fraction of m_start)
        (-1e3..1e3f64, -1e3..1e3f64, 0.0..100.0f64),                // d_bias, d_amplitude, d_omega
        (0.0..1e7f64, 0.0..1.0f64, 1e-4..1e-2f64), // thrust_max, motor_tau, internal_step
    );
    let steps = proptest::collection::vec(
        (
            (force(), force(), force(), force(), force()),
            prop_oneof![Just(1e-3), 1e-4..0.05f64],
        ),
        1..25,
    );
    (params, any::<bool>(), steps).prop_map(|(p, ground, steps)| {
        let (
            m,
            (ixx, iyy, izz),
            (kdz, kdr),
            g,
            (z0, vz0),
            (phi0, th0),
            ev,
            (db, da, dw),
            (tm, tau, is),
        ) = p;
        let mut reals = vec![
            (pvr::M_START, m),
            (pvr::IXX, ixx),
            (pvr::IYY, iyy),
            (pvr::IZZ, izz),
            (pvr::KD_Z, kdz),
            (pvr::KD_PHI, kdr),
            (pvr::KD_THETA, kdr),
            (pvr::KD_PSI, kdr),
            (pvr::G, g),
            (pvr::Z_START, z0),
            (pvr::VZ_START, vz0),
            (pvr::PHI_START, phi0),
            (pvr::THETA_START, th0),
            (pvr::D_BIAS, db),
            (pvr::D_AMPLITUDE, da),
            (pvr::D_OMEGA, dw),
            (pvr::THRUST_MAX, tm),
            (pvr::MOTOR_TAU, tau),
            (pvr::INTERNAL_STEP, is),
        ];
        // Events that keep the mass positive (each delta >= -0.9 * m_start / 3 in total).
        let times = [pvr::LOAD_TIME_1, pvr::LOAD_TIME_2, pvr::LOAD_TIME_3];
        let deltas = [pvr::LOAD_DELTA_1, pvr::LOAD_DELTA_2, pvr::LOAD_DELTA_3];
        for (i, (t, frac)) in ev.iter().enumerate() {
            reals.push((times[i], *t));
            reals.push((deltas[i], frac * m / 3.0));
        }
        let steps = steps
            .into_iter()
            .map(|((a, b, c, d, e), h)| ([a, b, c, d, e], h))
            .collect();
        PlantCase {
            reals,
            ground,
            steps,
        }
    })
}

proptest! {
    #![proptest_config(config(192))]

    /// Any inputs (up to f64::MAX) and valid parameters: each step either completes with every
    /// output finite, or is refused with fmi2Discard, fmi2Terminated true and a logged reason.
    #[test]
    fn plant_stays_finite_or_discards_and_asks_to_terminate(case in plant_case()) {
        let p = plant().instantiate("numerics", plant_guid());
        prop_assert_eq!(p.setup_experiment(0.0, None), OK);
        prop_assert_eq!(p.enter_init(), OK);
        for &(vr, v) in &case.reals {
            prop_assert_eq!(p.set_real(&[vr], &[v]), OK, "vr {} = {}: {}", vr, v, p.log_dump());
        }
        prop_assert_eq!(p.set_boolean(&[pvr::GROUND], &[case.ground]), OK);
        prop_assert_eq!(p.exit_init(), OK, "{}", p.log_dump());
        let mut out = [0.0; 15];
        prop_assert_eq!(p.get_real_into(&pvr::OUTPUTS, &mut out), OK);
        prop_assert!(out.iter().all(|v| v.is_finite()), "initial outputs {:?}", out);
        let mut t = 0.0;
        for (k, (inp, h)) in case.steps.iter().enumerate() {
            prop_assert_eq!(
                p.set_real(&[pvr::THRUST, pvr::TAU_X, pvr::TAU_Y, pvr::TAU_Z, pvr::D_EXT], inp),
                OK
            );
            p.clear_log();
            let st = p.do_step(t, *h);
            if st == DISCARD {
                let (s, terminated) = p.get_boolean_status(TERMINATED);
                prop_assert_eq!(s, OK, "{}", p.log_dump());
                prop_assert_eq!(terminated, 1, "fmi2Terminated after a discarded step");
                prop_assert!(
                    p.log().iter().any(|e| e.status == DISCARD
                        && e.category == "logStatusDiscard"
                        && e.message.contains("fmi2DoStep")
                        && e.message.contains("discarded")),
                    "no reason logged for the discarded step:\n{}", p.log_dump()
                );
                let (s, last) = p.get_real_status(LAST_SUCCESSFUL_TIME);
                prop_assert_eq!(s, OK);
                prop_assert_eq!(last, t, "fmi2LastSuccessfulTime after a discard");
                return Ok(());
            }
            prop_assert!(st == OK || st == WARNING, "doStep {} returned {}: {}", k, st, p.log_dump());
            t += h;
            prop_assert_eq!(p.get_real_into(&pvr::OUTPUTS, &mut out), OK);
            prop_assert!(out.iter().all(|v| v.is_finite()),
                "step {} completed with non-finite outputs {:?}", k, out);
        }
    }
}

/// A communication step of 1e300 s must come back (any status) in bounded time, not loop over
/// ~1e303 RK4 sub-steps. The call runs on its own thread; if it has not returned after 10 s the
/// test fails (the thread is left running until the test binary exits).
#[test]
fn plant_huge_step_returns_in_bounded_time() {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let p = plant().instantiate("huge_h", plant_guid());
        assert_eq!(p.setup_experiment(0.0, None), OK);
        assert_eq!(p.enter_init(), OK);
        assert_eq!(p.exit_init(), OK);
        let st = p.do_step(0.0, 1e300);
        let mut out = [0.0; 15];
        let got = p.get_real_into(&pvr::OUTPUTS, &mut out);
        let _ = tx.send((st, got, out, p.log_dump()));
    });
    match rx.recv_timeout(std::time::Duration::from_secs(10)) {
        Ok((st, got, out, log)) => {
            assert!((0..=4).contains(&st), "status {st}");
            if st == OK || st == WARNING {
                assert_eq!(got, OK);
                assert!(
                    out.iter().all(|v| v.is_finite()),
                    "outputs {out:?} after an accepted 1e300 s step"
                );
            } else {
                assert!(
                    log.contains("fmi2DoStep"),
                    "refused without a reason:\n{log}"
                );
            }
        }
        Err(_) => panic!(
            "fmi2DoStep(plant, 0, h = 1e300) has not returned after 10 s: the plant splits the \
             step into ceil(h/internal_step) RK4 sub-steps (saturating to u64::MAX) with no bound"
        ),
    }
}
