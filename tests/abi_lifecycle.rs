//! The FMUs driven through their C ABI exactly as an importer does: the release shared libraries
//! are loaded with `libloading`, the 34 FMI 2.0 functions are resolved by name, and instances
//! are created with the test's own callbacks (recording logger, calloc/free).
//!
//! Build the libraries first: `cargo build --release -p altitude-controller-fmu -p probe-fmu`.
//! Expected values are derived by hand from SPEC section 1 and written out in each test.

mod abi_support;

use abi_support::*;
use hoverload::core::Model;
use hoverload::models::controller::AltitudeController;
use hoverload::models::probe::Probe;
use std::ffi::CString;
use std::ptr;

// AltitudeController value references (src/models/controller/variables.rs).
const Z: u32 = 0;
const VZ: u32 = 1;
const Z_REF: u32 = 2;
const VZ_REF: u32 = 3;
const AZ_REF: u32 = 4;
const PHI: u32 = 5;
const THETA: u32 = 6;
const THRUST: u32 = 7;
const M_HAT: u32 = 8;
const D_HAT: u32 = 9;
const S: u32 = 10;
const E: u32 = 11;
const SATURATED: u32 = 12;
const LAW: u32 = 13;
const K1: u32 = 20;
const G: u32 = 24;
const M_HAT_START: u32 = 25;
const D_HAT_START: u32 = 26;
const OBSERVER: u32 = 41;
const Z_HAT: u32 = 46;
const VZ_HAT: u32 = 47;
const OUTPUTS: [u32; 5] = [THRUST, M_HAT, D_HAT, S, E];

// Probe value references (src/models/probe.rs).
const P_U: u32 = 0;
const P_Y: u32 = 1;
const P_STEPS: u32 = 3;
const P_LABEL: u32 = 5;
const P_PANIC_AT_STEP: u32 = 6;

const H: f64 = 0.001;

fn ctrl_guid() -> &'static str {
    AltitudeController::INFO.guid
}

fn probe_guid() -> &'static str {
    Probe::INFO.guid
}

fn new_controller(name: &str) -> Instance {
    controller().instantiate(name, ctrl_guid())
}

fn new_probe(name: &str) -> Instance {
    probe().instantiate(name, probe_guid())
}

/// A controller instance in initialization mode (setupExperiment(0, stop 10) done).
fn controller_in_init(name: &str) -> Instance {
    let inst = new_controller(name);
    assert_eq!(
        inst.setup_experiment(0.0, Some(10.0)),
        OK,
        "{}",
        inst.log_dump()
    );
    assert_eq!(inst.enter_init(), OK, "{}", inst.log_dump());
    inst
}

/// A controller instance in stepComplete at t = 0 with all inputs at their start values.
fn controller_initialized(name: &str) -> Instance {
    let inst = controller_in_init(name);
    assert_eq!(inst.exit_init(), OK, "{}", inst.log_dump());
    inst
}

fn assert_close(what: &str, got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol,
        "{what}: got {got:.17e}, want {want:.17e} (difference {:e} > {tol:e})",
        (got - want).abs()
    );
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

// ----- functions without an instance -------------------------------------------------------------

#[test]
fn version_and_types_platform() {
    for fmu in [controller(), probe()] {
        assert_eq!(fmu.version(), "2.0", "{}: fmi2GetVersion", fmu.name);
        assert_eq!(
            fmu.types_platform(),
            "default",
            "{}: fmi2GetTypesPlatform",
            fmu.name
        );
    }
}

// ----- life cycle ------------------------------------------------------------------------------

/// One hover run: setupExperiment(0, 10), parameters and inputs at exact hover (z = z_ref = 5),
/// 1000 steps of 1 ms, terminate. Returns the outputs after every step.
fn hover_run(inst: &Instance) -> Vec<Vec<u64>> {
    let want = 2.0 * 9.8; // m_hat_start*g/(cos(0)cos(0)) at e = e' = 0 (SPEC section 1)
    assert_eq!(
        inst.setup_experiment(0.0, Some(10.0)),
        OK,
        "{}",
        inst.log_dump()
    );
    assert_eq!(inst.enter_init(), OK, "{}", inst.log_dump());
    // Parameters (the SPEC defaults, set explicitly) and inputs.
    assert_eq!(inst.set_integer(&[LAW], &[1]), OK, "{}", inst.log_dump());
    assert_eq!(
        inst.set_real(&[M_HAT_START, D_HAT_START, G], &[2.0, 0.0, 9.8]),
        OK
    );
    assert_eq!(
        inst.set_real(
            &[Z, VZ, Z_REF, VZ_REF, AZ_REF, PHI, THETA],
            &[5.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0]
        ),
        OK
    );
    assert_eq!(inst.exit_init(), OK, "{}", inst.log_dump());

    let v = inst.reals(&OUTPUTS);
    assert_close("thrust after exitInit", v[0], want, 1e-12);
    assert_eq!(v[1], 2.0, "m_hat after exitInit");
    assert_eq!(v[2], 0.0, "d_hat after exitInit");
    assert_eq!(v[3], 0.0, "s at exact hover");
    assert_eq!(v[4], 0.0, "e at exact hover");
    assert_eq!(
        inst.get_boolean(&[SATURATED]),
        (OK, vec![0]),
        "saturated at hover"
    );

    let mut out = Vec::with_capacity(1000);
    let mut t = 0.0;
    for k in 0..1000 {
        let st = inst.do_step(t, H);
        assert_eq!(st, OK, "doStep {k} at t = {t}; log:\n{}", inst.log_dump());
        t += H;
        let v = inst.reals(&OUTPUTS);
        assert_close(&format!("thrust after step {k}"), v[0], want, 1e-12);
        // At e = e' = 0, s = 0: the estimator does not move.
        assert_close(&format!("m_hat after step {k}"), v[1], 2.0, 1e-12);
        assert_close(&format!("d_hat after step {k}"), v[2], 0.0, 1e-12);
        out.push(bits(&v));
    }
    let (st, last) = inst.get_real_status(LAST_SUCCESSFUL_TIME);
    assert_eq!(
        st,
        OK,
        "fmi2GetRealStatus(fmi2LastSuccessfulTime); log:\n{}",
        inst.log_dump()
    );
    assert_close("fmi2LastSuccessfulTime", last, 1.0, 1e-12);
    let (st, terminated) = inst.get_boolean_status(TERMINATED);
    assert_eq!(st, OK, "fmi2GetBooleanStatus(fmi2Terminated)");
    assert_eq!(terminated, 0, "fmi2Terminated must be false");
    assert_eq!(inst.terminate(), OK, "{}", inst.log_dump());
    // Outputs stay readable after fmi2Terminate and are the last held sample.
    let v = inst.reals(&OUTPUTS);
    assert_eq!(
        Some(&bits(&v)),
        out.last(),
        "outputs changed by fmi2Terminate"
    );
    out
}

#[test]
fn lifecycle_hover_run_reset_and_identical_second_run() {
    let mut inst = new_controller("hover");
    let first = hover_run(&inst);
    // After terminate no step is possible.
    assert_eq!(inst.do_step(1.0, H), ERROR, "doStep after fmi2Terminate");
    assert_eq!(inst.terminate(), ERROR, "fmi2Terminate twice");
    assert_eq!(inst.reset(), OK, "{}", inst.log_dump());
    let second = hover_run(&inst);
    assert_eq!(
        first, second,
        "the run after fmi2Reset differs from the first"
    );
    // Every message reached this instance's logger with this instance's name.
    let log = inst.log();
    assert!(!log.is_empty(), "logging is on, yet nothing was logged");
    assert!(
        log.iter().all(|e| e.instance == "hover"),
        "foreign instance name in log:\n{}",
        inst.log_dump()
    );
    inst.free();
    assert!(inst.is_null());
}

#[test]
fn tilt_compensation() {
    let want = 2.0 * 9.8 / (0.3f64.cos() * 0.2f64.cos());
    // In initialization mode the outputs follow the inputs set so far.
    let inst = controller_in_init("tilt");
    assert_eq!(
        inst.set_real(&[Z, Z_REF, PHI, THETA], &[5.0, 5.0, 0.3, 0.2]),
        OK
    );
    assert_close(
        "thrust in init mode, phi=0.3, theta=0.2",
        inst.real(THRUST),
        want,
        1e-12,
    );
    assert_eq!(inst.set_real(&[PHI, THETA], &[0.0, 0.0]), OK);
    assert_close("thrust in init mode, level", inst.real(THRUST), 19.6, 1e-12);
    assert_eq!(inst.set_real(&[PHI, THETA], &[0.3, 0.2]), OK);
    assert_eq!(inst.exit_init(), OK, "{}", inst.log_dump());
    assert_close(
        "thrust after exitInit, phi=0.3, theta=0.2",
        inst.real(THRUST),
        want,
        1e-12,
    );
    assert_eq!(inst.do_step(0.0, H), OK);
    assert_close(
        "thrust after a step, phi=0.3, theta=0.2",
        inst.real(THRUST),
        want,
        1e-12,
    );
}

/// The v2 law's first two steps (`observer = off`: the law on the raw inputs, SPEC v2).
#[test]
fn first_two_steps_match_spec_by_hand() {
    // Table 2 defaults (SPEC section 1).
    let (a0, b, beta, p, q, delta, g) = (10.0f64, 3.0f64, 1.5f64, 1.0f64, 3.0f64, 1.0f64, 9.8f64);
    let (k1, k2, gamma1, gamma2) = (7.5f64, 8.0f64, 1.5f64, 2.0f64);
    let (m_hat0, d_hat0) = (2.0f64, 0.0f64);
    let r = q / p; // 3
    // Inputs: z = 0, z_ref = 0, vz = 0.1, vz_ref = 0, az_ref = 0, level.
    let e = 0.0f64 - 0.0; // z - z_ref
    let ed = 0.1f64 - 0.0; // vz - vz_ref
    let pe = 0.0; // P(e) = sign(e)|e|^r = 0 at e = 0
    let a = a0 + (b.powf(ed.abs()) - 1.0) * ed.abs(); // a = a0 + alpha|e'|, alpha = b^|e'| - 1
    let s = ed + a * e + beta * pe; // = 0.1
    let d = beta * r * e.abs().powf(r - 1.0) * ed; // = 0 at e = 0
    let sat = (s / delta).clamp(-1.0, 1.0); // = 0.1
    let reach = -k1 * s.abs().sqrt() * sat - k2 * s.asinh();
    let u1z = 0.0 + g - a * ed - d + reach; // az_ref + g - a e' - D + R
    let thrust0 = (m_hat0 * u1z - d_hat0) / (0.0f64.cos() * 0.0f64.cos());
    assert!(
        thrust0 > 10.0 && thrust0 < 19.6,
        "hand computation itself is off: {thrust0}"
    );
    // One explicit Euler step of eq. 26 (|s| <= delta: the estimator integrates) with the default
    // regressor rho = g + az_ref (SPEC 2.h; no limit is reached, so anti-windup does nothing).
    let rho = g + 0.0;
    let m_hat1 = m_hat0 + H * (-gamma2 * s * rho);
    let d_hat1 = d_hat0 + H * gamma1 * s;
    let thrust1 = m_hat1 * u1z - d_hat1;

    let inst = controller_in_init("by_hand");
    assert_eq!(inst.set_integer(&[OBSERVER], &[2]), OK);
    assert_eq!(inst.set_real(&[Z, VZ, Z_REF], &[0.0, 0.1, 0.0]), OK);
    assert_eq!(inst.exit_init(), OK, "{}", inst.log_dump());
    let v = inst.reals(&OUTPUTS);
    assert_close("thrust(0)", v[0], thrust0, 1e-12);
    assert_eq!(v[1], m_hat0, "m_hat(0)");
    assert_eq!(v[2], d_hat0, "d_hat(0)");
    assert_close("s(0)", v[3], 0.1, 1e-15);
    assert_eq!(v[4], 0.0, "e(0)");

    // doStep(0, h): the held outputs are the sample at t = 0.
    assert_eq!(inst.do_step(0.0, H), OK, "{}", inst.log_dump());
    let w = inst.reals(&OUTPUTS);
    assert_eq!(
        w[0].to_bits(),
        v[0].to_bits(),
        "thrust after the first step must be the sample at t = 0"
    );
    assert_eq!(w[1], m_hat0, "m_hat held over the first step");
    assert_eq!(w[2], d_hat0, "d_hat held over the first step");

    // doStep(h, h): sampled with the estimates advanced to t = h.
    assert_eq!(inst.do_step(H, H), OK, "{}", inst.log_dump());
    let x = inst.reals(&OUTPUTS);
    assert_close("m_hat(h)", x[1], m_hat1, 1e-12);
    assert_close("d_hat(h)", x[2], d_hat1, 1e-12);
    assert_close("thrust(h)", x[0], thrust1, 1e-12);
    assert!(x[1] < m_hat0, "m_hat must decrease for s > 0, rho > 0");
}

/// The same two steps with the default observer (SPEC 2.i), its scalars worked out by hand: the
/// first sample starts the filter at the measurement (the v2 numbers), the second predicts with
/// the command of the first and updates with the unchanged measurement.
#[test]
fn first_two_steps_with_the_observer_by_hand() {
    let (g, a0, b, beta, k1, k2, gamma1, gamma2) = (9.8f64, 10.0, 3.0f64, 1.5, 7.5, 8.0, 1.5, 2.0);
    let (sz, svz, qa, qb) = (0.01f64, 0.02f64, 0.5f64, 2.0f64);
    // The law at e = 0, e' (any), m_hat, d_hat; level; delta = 1, r = 3, az_ref = 0.
    let law = |e: f64, ed: f64, m_hat: f64, d_hat: f64| -> (f64, f64) {
        let a = a0 + (b.powf(ed.abs()) - 1.0) * ed.abs();
        let s = ed + a * e + beta * e.signum() * e.abs().powi(3);
        let d = beta * 3.0 * e * e * ed;
        let reach = -k1 * s.abs().sqrt() * s.clamp(-1.0, 1.0) - k2 * s.asinh();
        let u1z = g - a * ed - d + reach;
        (m_hat * u1z - d_hat, s)
    };
    // First sample: x = (0, 0.1, 0), the law on the measurement.
    let (thrust0, s0) = law(0.0, 0.1, 2.0, 0.0);
    let (m_hat1, d_hat1) = (2.0 + H * (-gamma2 * s0 * g), H * gamma1 * s0);
    // a_prev = (thrust*tilt + d_hat)/m_hat - g with the estimates of the first sample.
    let acc = thrust0 / 2.0 - g;
    let h = H;
    let xm = [h * 0.1 + h * h / 2.0 * acc, 0.1 + h * acc, 0.0];
    // P- = F diag(sz^2, svz^2, 1) F' + Q(h).
    let (p00, p11, p22) = (sz * sz, svz * svz, 1.0);
    let m00 = p00 + h * h * p11 + h.powi(4) / 4.0 * p22;
    let m01 = h * p11 + h.powi(3) / 2.0 * p22;
    let m02 = h * h / 2.0 * p22;
    let m11 = p11 + h * h * p22 + qa * qa * h;
    let m12 = h * p22;
    let (s00, s01, s11) = (m00 + sz * sz, m01, m11 + svz * svz);
    let det = s00 * s11 - s01 * s01;
    let gain = |c0: f64, c1: f64| ((c0 * s11 - c1 * s01) / det, (c1 * s00 - c0 * s01) / det);
    let (k00, k01) = gain(m00, m01);
    let (k10, k11) = gain(m01, m11);
    let _ = (m02, m12, qb); // the bias row does not reach z_hat, vz_hat at this sample
    let (r0, r1) = (0.0 - xm[0], 0.1 - xm[1]);
    let z_hat = xm[0] + k00 * r0 + k01 * r1;
    let vz_hat = xm[1] + k10 * r0 + k11 * r1;
    let (thrust1, _) = law(z_hat, vz_hat, m_hat1, d_hat1);

    let inst = controller_in_init("observer_by_hand");
    assert_eq!(inst.set_real(&[Z, VZ, Z_REF], &[0.0, 0.1, 0.0]), OK);
    assert_eq!(inst.exit_init(), OK, "{}", inst.log_dump());
    assert_eq!(inst.reals(&[Z_HAT, VZ_HAT]), vec![0.0, 0.1]);
    assert_close("thrust(0)", inst.real(THRUST), thrust0, 1e-12);
    assert_eq!(inst.do_step(0.0, H), OK, "{}", inst.log_dump());
    assert_eq!(inst.reals(&[Z_HAT, VZ_HAT]), vec![0.0, 0.1]);
    assert_close("thrust(0)", inst.real(THRUST), thrust0, 1e-12);
    assert_eq!(inst.do_step(H, H), OK, "{}", inst.log_dump());
    let got = inst.reals(&[Z_HAT, VZ_HAT, E, THRUST]);
    assert_close("z_hat(h)", got[0], z_hat, 1e-12);
    assert_close("vz_hat(h)", got[1], vz_hat, 1e-12);
    assert_close("e(h)", got[2], z_hat, 1e-12);
    assert_close("thrust(h)", got[3], thrust1, 1e-12);
    // The command of the first sample decelerates (thrust0 < m_hat*g): the filter believes it.
    assert!(acc < 0.0 && vz_hat < 0.1, "{acc} {vz_hat}");
}

#[test]
fn reset_restores_start_values() {
    // A run that moves the estimator, then reset, then a plain run: it must match a fresh
    // instance's plain run bit for bit.
    let plain = |inst: &Instance| -> Vec<Vec<u64>> {
        assert_eq!(inst.setup_experiment(0.0, Some(10.0)), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.set_real(&[VZ], &[0.1]), OK);
        assert_eq!(inst.exit_init(), OK, "{}", inst.log_dump());
        (0..50)
            .map(|k| {
                assert_eq!(inst.do_step(k as f64 * H, H), OK, "{}", inst.log_dump());
                bits(&inst.reals(&OUTPUTS))
            })
            .collect()
    };
    let fresh = new_controller("fresh");
    let want = plain(&fresh);

    let inst = new_controller("reused");
    assert_eq!(inst.setup_experiment(2.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(
        inst.set_real(
            &[Z, VZ, Z_REF, M_HAT_START, K1],
            &[0.3, -0.2, 0.1, 3.0, 1.0]
        ),
        OK
    );
    assert_eq!(inst.exit_init(), OK, "{}", inst.log_dump());
    for k in 0..30 {
        assert_eq!(
            inst.do_step(2.0 + k as f64 * H, H),
            OK,
            "{}",
            inst.log_dump()
        );
    }
    assert_eq!(inst.reset(), OK, "{}", inst.log_dump());
    assert_eq!(
        plain(&inst),
        want,
        "after fmi2Reset the instance does not behave like a fresh one"
    );
}

// ----- fmi2Instantiate refusals -------------------------------------------------------------------

#[test]
fn instantiate_refusals() {
    let fmu = controller();
    let res = Some("file:///tmp");
    let good = Some(ctrl_guid());

    let wrong = "{00000000-1111-2222-3333-444444444444}";
    let inst = fmu.instantiate_raw(
        Some("wrong_guid"),
        CO_SIMULATION,
        Some(wrong),
        res,
        |_| {},
        true,
    );
    assert!(inst.is_null(), "wrong GUID accepted");
    assert!(
        inst.log_contains(wrong),
        "no message naming the wrong GUID:\n{}",
        inst.log_dump()
    );
    assert!(
        inst.log()
            .iter()
            .any(|e| e.status == ERROR && e.instance == "wrong_guid")
    );

    let inst = fmu.instantiate_raw(Some("null_guid"), CO_SIMULATION, None, res, |_| {}, true);
    assert!(inst.is_null(), "NULL GUID accepted");
    assert!(inst.log_contains("GUID"), "{}", inst.log_dump());

    let inst = fmu.instantiate_raw(None, CO_SIMULATION, good, res, |_| {}, true);
    assert!(inst.is_null(), "NULL instance name accepted");
    assert!(inst.log_contains("instanceName"), "{}", inst.log_dump());

    let inst = fmu.instantiate_raw(Some(""), CO_SIMULATION, good, res, |_| {}, true);
    assert!(inst.is_null(), "empty instance name accepted");
    assert!(inst.log_contains("instanceName"), "{}", inst.log_dump());

    let inst = fmu.instantiate_raw(Some("me"), MODEL_EXCHANGE, good, res, |_| {}, true);
    assert!(
        inst.is_null(),
        "fmi2ModelExchange accepted by a Co-Simulation-only FMU"
    );
    assert!(inst.log_contains("fmuType"), "{}", inst.log_dump());

    let inst = fmu.instantiate_raw(
        Some("no_callbacks"),
        CO_SIMULATION,
        good,
        res,
        |_| {},
        false,
    );
    assert!(inst.is_null(), "NULL callback struct accepted");

    let inst = fmu.instantiate_raw(
        Some("no_logger"),
        CO_SIMULATION,
        good,
        res,
        |cb| cb.logger = None,
        true,
    );
    assert!(inst.is_null(), "NULL logger accepted");

    let inst = fmu.instantiate_raw(
        Some("no_alloc"),
        CO_SIMULATION,
        good,
        res,
        |cb| cb.allocateMemory = None,
        true,
    );
    assert!(inst.is_null(), "NULL allocateMemory accepted");
    assert!(inst.log_contains("allocateMemory"), "{}", inst.log_dump());

    let inst = fmu.instantiate_raw(
        Some("http"),
        CO_SIMULATION,
        good,
        Some("http://x"),
        |_| {},
        true,
    );
    assert!(inst.is_null(), "resource location http://x accepted");
    assert!(inst.log_contains("http://x"), "{}", inst.log_dump());

    // NULL resource location: this FMU needs no resources; a warning is allowed.
    let inst = fmu.instantiate_raw(
        Some("no_resources"),
        CO_SIMULATION,
        good,
        None,
        |_| {},
        true,
    );
    assert!(
        !inst.is_null(),
        "NULL resource location refused:\n{}",
        inst.log_dump()
    );
    assert!(
        inst.log().iter().all(|e| e.status <= WARNING),
        "{}",
        inst.log_dump()
    );
    assert_eq!(inst.setup_experiment(0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.do_step(0.0, H), OK);

    // A proper file: URI: no warning at all.
    let inst = fmu.instantiate_raw(
        Some("file_uri"),
        CO_SIMULATION,
        good,
        Some("file:///tmp/r/"),
        |_| {},
        true,
    );
    assert!(!inst.is_null());
    assert!(
        inst.log().iter().all(|e| e.status == OK),
        "{}",
        inst.log_dump()
    );

    // The probe refuses the controller's GUID (and the other way round).
    let inst = probe().instantiate_raw(Some("cross"), CO_SIMULATION, good, res, |_| {}, true);
    assert!(inst.is_null(), "Probe accepted the controller's GUID");
}

// ----- NULL and foreign components -----------------------------------------------------------------

#[test]
fn null_component_is_refused_by_every_function() {
    let f = controller();
    let c: fmi2Component = ptr::null_mut();
    let vr = [0u32];
    let mut real = [0.0f64];
    let mut int = [0i32];
    let mut string: [fmi2String; 1] = [ptr::null()];
    let text = CString::new("x").unwrap();
    let strings = [text.as_ptr()];
    let cats = [c"logEvents".as_ptr()];
    let order = [1i32];
    let mut state: fmi2FMUstate = ptr::null_mut();
    let mut size = 0usize;
    let bytes = [0 as fmi2Byte; 64];
    let mut status = 0;
    // SAFETY: every pointer argument is valid; only the component is NULL.
    let results: Vec<(&str, fmi2Status)> = unsafe {
        vec![
            (
                "fmi2SetDebugLogging",
                (f.fmi2SetDebugLogging)(c, 1, 1, cats.as_ptr()),
            ),
            (
                "fmi2SetupExperiment",
                (f.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 1, 1.0),
            ),
            (
                "fmi2EnterInitializationMode",
                (f.fmi2EnterInitializationMode)(c),
            ),
            (
                "fmi2ExitInitializationMode",
                (f.fmi2ExitInitializationMode)(c),
            ),
            ("fmi2Terminate", (f.fmi2Terminate)(c)),
            ("fmi2Reset", (f.fmi2Reset)(c)),
            (
                "fmi2GetReal",
                (f.fmi2GetReal)(c, vr.as_ptr(), 1, real.as_mut_ptr()),
            ),
            (
                "fmi2GetInteger",
                (f.fmi2GetInteger)(c, vr.as_ptr(), 1, int.as_mut_ptr()),
            ),
            (
                "fmi2GetBoolean",
                (f.fmi2GetBoolean)(c, vr.as_ptr(), 1, int.as_mut_ptr()),
            ),
            (
                "fmi2GetString",
                (f.fmi2GetString)(c, vr.as_ptr(), 1, string.as_mut_ptr()),
            ),
            (
                "fmi2SetReal",
                (f.fmi2SetReal)(c, vr.as_ptr(), 1, real.as_ptr()),
            ),
            (
                "fmi2SetInteger",
                (f.fmi2SetInteger)(c, vr.as_ptr(), 1, int.as_ptr()),
            ),
            (
                "fmi2SetBoolean",
                (f.fmi2SetBoolean)(c, vr.as_ptr(), 1, int.as_ptr()),
            ),
            (
                "fmi2SetString",
                (f.fmi2SetString)(c, vr.as_ptr(), 1, strings.as_ptr()),
            ),
            ("fmi2GetFMUstate", (f.fmi2GetFMUstate)(c, &mut state)),
            ("fmi2SetFMUstate", (f.fmi2SetFMUstate)(c, state)),
            ("fmi2FreeFMUstate", (f.fmi2FreeFMUstate)(c, &mut state)),
            (
                "fmi2SerializedFMUstateSize",
                (f.fmi2SerializedFMUstateSize)(c, state, &mut size),
            ),
            (
                "fmi2SerializeFMUstate",
                (f.fmi2SerializeFMUstate)(c, state, string.as_mut_ptr().cast(), 0),
            ),
            (
                "fmi2DeSerializeFMUstate",
                (f.fmi2DeSerializeFMUstate)(c, bytes.as_ptr(), bytes.len(), &mut state),
            ),
            (
                "fmi2GetDirectionalDerivative",
                (f.fmi2GetDirectionalDerivative)(
                    c,
                    vr.as_ptr(),
                    1,
                    vr.as_ptr(),
                    1,
                    real.as_ptr(),
                    real.as_mut_ptr(),
                ),
            ),
            (
                "fmi2SetRealInputDerivatives",
                (f.fmi2SetRealInputDerivatives)(c, vr.as_ptr(), 1, order.as_ptr(), real.as_ptr()),
            ),
            (
                "fmi2GetRealOutputDerivatives",
                (f.fmi2GetRealOutputDerivatives)(
                    c,
                    vr.as_ptr(),
                    1,
                    order.as_ptr(),
                    real.as_mut_ptr(),
                ),
            ),
            ("fmi2DoStep", (f.fmi2DoStep)(c, 0.0, H, 1)),
            ("fmi2CancelStep", (f.fmi2CancelStep)(c)),
            (
                "fmi2GetStatus",
                (f.fmi2GetStatus)(c, DO_STEP_STATUS, &mut status),
            ),
            (
                "fmi2GetRealStatus",
                (f.fmi2GetRealStatus)(c, LAST_SUCCESSFUL_TIME, real.as_mut_ptr()),
            ),
            (
                "fmi2GetIntegerStatus",
                (f.fmi2GetIntegerStatus)(c, PENDING_STATUS, int.as_mut_ptr()),
            ),
            (
                "fmi2GetBooleanStatus",
                (f.fmi2GetBooleanStatus)(c, TERMINATED, int.as_mut_ptr()),
            ),
            (
                "fmi2GetStringStatus",
                (f.fmi2GetStringStatus)(c, PENDING_STATUS, string.as_mut_ptr()),
            ),
        ]
    };
    assert_eq!(
        results.len(),
        30,
        "every instance function except fmi2FreeInstance"
    );
    let wrong: Vec<_> = results.iter().filter(|(_, st)| *st != ERROR).collect();
    assert!(
        wrong.is_empty(),
        "with a NULL component these did not return fmi2Error (3): {wrong:?}"
    );
    assert!(state.is_null(), "a NULL-component call wrote an FMU state");
    // SAFETY: NULL is a valid argument of fmi2FreeInstance (no-op).
    unsafe { (f.fmi2FreeInstance)(ptr::null_mut()) };
}

#[test]
fn component_of_another_model_is_refused() {
    // A Probe component handed to the AltitudeController's functions (both libraries loaded).
    let probe_inst = new_probe("foreign");
    let f = controller();
    let mut v = [0.0f64];
    // SAFETY: the pointer is a live component (of the other library); the FMU must recognise it.
    unsafe {
        assert_eq!(
            (f.fmi2SetupExperiment)(probe_inst.c, 0, 0.0, 0.0, 0, 0.0),
            ERROR
        );
        assert_eq!(
            (f.fmi2GetReal)(probe_inst.c, [0u32].as_ptr(), 1, v.as_mut_ptr()),
            ERROR
        );
        assert_eq!((f.fmi2DoStep)(probe_inst.c, 0.0, H, 1), ERROR);
        assert_eq!((f.fmi2Reset)(probe_inst.c), ERROR);
        (f.fmi2FreeInstance)(probe_inst.c); // must refuse, not free
    }
    // The probe instance is untouched and still in state instantiated.
    assert_eq!(
        probe_inst.setup_experiment(0.0, None),
        OK,
        "{}",
        probe_inst.log_dump()
    );
    assert_eq!(probe_inst.enter_init(), OK);
    assert_eq!(probe_inst.set_real(&[P_U], &[4.25]), OK);
    assert_eq!(probe_inst.exit_init(), OK);
    assert_eq!(probe_inst.do_step(0.0, H), OK);
    assert_eq!(probe_inst.real(P_Y), 4.25);
}

// ----- NULL arrays ------------------------------------------------------------------------------

#[test]
fn null_arrays_with_nvr_are_refused_and_named() {
    type Call = fn(&Fmu, fmi2Component, bool, bool, usize) -> fmi2Status;
    fn vrp(null: bool, vr: &[u32; 1]) -> *const u32 {
        if null { ptr::null() } else { vr.as_ptr() }
    }
    // (function name, call(fmu, c, vr NULL?, value NULL?, nvr)); buffers live in each call.
    // SAFETY (all calls): non-NULL arrays hold one element; NULL ones are what is tested.
    let calls: [(&str, Call); 8] = [
        ("fmi2GetReal", |f, c, nv, nx, n| {
            let mut v = [0.0f64];
            let p = if nx { ptr::null_mut() } else { v.as_mut_ptr() };
            unsafe { (f.fmi2GetReal)(c, vrp(nv, &[Z]), n, p) }
        }),
        ("fmi2GetInteger", |f, c, nv, nx, n| {
            let mut v = [0i32];
            let p = if nx { ptr::null_mut() } else { v.as_mut_ptr() };
            unsafe { (f.fmi2GetInteger)(c, vrp(nv, &[LAW]), n, p) }
        }),
        ("fmi2GetBoolean", |f, c, nv, nx, n| {
            let mut v = [0i32];
            let p = if nx { ptr::null_mut() } else { v.as_mut_ptr() };
            unsafe { (f.fmi2GetBoolean)(c, vrp(nv, &[SATURATED]), n, p) }
        }),
        ("fmi2GetString", |f, c, nv, nx, n| {
            let mut v: [fmi2String; 1] = [ptr::null()];
            let p = if nx { ptr::null_mut() } else { v.as_mut_ptr() };
            unsafe { (f.fmi2GetString)(c, vrp(nv, &[Z]), n, p) }
        }),
        ("fmi2SetReal", |f, c, nv, nx, n| {
            let v = [1.0f64];
            let p = if nx { ptr::null() } else { v.as_ptr() };
            unsafe { (f.fmi2SetReal)(c, vrp(nv, &[Z]), n, p) }
        }),
        ("fmi2SetInteger", |f, c, nv, nx, n| {
            let v = [1i32];
            let p = if nx { ptr::null() } else { v.as_ptr() };
            unsafe { (f.fmi2SetInteger)(c, vrp(nv, &[LAW]), n, p) }
        }),
        ("fmi2SetBoolean", |f, c, nv, nx, n| {
            let v = [1i32];
            let p = if nx { ptr::null() } else { v.as_ptr() };
            unsafe { (f.fmi2SetBoolean)(c, vrp(nv, &[SATURATED]), n, p) }
        }),
        ("fmi2SetString", |f, c, nv, nx, n| {
            let v = [c"x".as_ptr()];
            let p = if nx { ptr::null() } else { v.as_ptr() };
            unsafe { (f.fmi2SetString)(c, vrp(nv, &[Z]), n, p) }
        }),
    ];
    let f = controller();
    for (name, call) in &calls {
        for (null_vr, null_value) in [(true, false), (false, true), (true, true)] {
            let inst = controller_in_init(&format!("null_{name}"));
            inst.clear_log();
            let st = call(f, inst.c, null_vr, null_value, 1);
            assert_eq!(
                st, ERROR,
                "{name} with vr NULL = {null_vr}, value NULL = {null_value}, nvr = 1"
            );
            assert!(
                inst.log()
                    .iter()
                    .any(|e| e.status == ERROR && e.message.contains(name)),
                "{name}: no error message naming the function:\n{}",
                inst.log_dump()
            );
        }
        // nvr = 0 with NULL arrays: nothing to do, fmi2OK.
        let inst = controller_in_init(&format!("empty_{name}"));
        assert_eq!(
            call(f, inst.c, true, true, 0),
            OK,
            "{name} with nvr = 0 and NULL arrays:\n{}",
            inst.log_dump()
        );
        // ... and the instance is still usable.
        assert_eq!(inst.exit_init(), OK, "{name}: {}", inst.log_dump());
    }
    // fmi2SetDebugLogging with NULL categories and n > 0.
    let inst = new_controller("null_categories");
    // SAFETY: NULL array with n = 1 is what is being tested; the FMU must not read it.
    let st = unsafe { (f.fmi2SetDebugLogging)(inst.c, 1, 1, ptr::null()) };
    assert_eq!(st, ERROR);
    assert!(
        inst.log_contains("fmi2SetDebugLogging"),
        "{}",
        inst.log_dump()
    );
    let inst = new_controller("null_categories_0");
    // SAFETY: n = 0.
    assert_eq!(
        unsafe { (f.fmi2SetDebugLogging)(inst.c, 1, 0, ptr::null()) },
        OK
    );
}

// ----- the state machine ------------------------------------------------------------------------

/// FMI 2.0, fmi2SetupExperiment: with stopTimeDefined, "if the environment tries to compute
/// past stopTime the FMU has to return fmi2Error". Steps ending at the stop time are accepted
/// (within the 1e-9 max(1, |stopTime|) of the step's end: 1.0 + 1e-3 + 1e-3 is not exactly
/// 1.002), the step past it is refused before anything is stepped and the instance is in state
/// error; fmi2Reset forgets the stop time, and without one there is no limit.
#[test]
fn a_step_past_the_stop_time_of_setup_experiment_is_an_error() {
    let inst = new_controller("stop_time");
    assert_eq!(inst.setup_experiment(1.0, Some(1.002)), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.set_real(&[Z, Z_REF], &[5.0, 5.0]), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.do_step(1.0, 1e-3), OK, "{}", inst.log_dump());
    let t1 = 1.0 + 1e-3;
    assert_eq!(inst.do_step(t1, 1e-3), OK, "{}", inst.log_dump());
    let t2 = t1 + 1e-3;
    // A new input, sampled by the next step that runs: the refused one must not.
    let e = inst.real(E);
    assert_eq!(inst.set_real(&[Z], &[4.0]), OK);
    assert_eq!(inst.do_step(t2, 1e-3), ERROR, "{}", inst.log_dump());
    assert!(
        inst.log_contains(&format!(
            "fmi2DoStep: the step from {t2} with communicationStepSize 0.001 ends at {}, past stopTime 1.002 of fmi2SetupExperiment",
            t2 + 1e-3
        )),
        "{}",
        inst.log_dump()
    );
    assert_eq!(inst.real(E), e, "nothing was stepped");
    assert_eq!(inst.do_step(t2, 1e-3), ERROR);
    assert!(
        inst.log_contains("fmi2DoStep: illegal call in state error"),
        "{}",
        inst.log_dump()
    );
    // After a reset without a stop time, the same steps and more run (and sample the input).
    assert_eq!(inst.reset(), OK, "{}", inst.log_dump());
    assert_eq!(inst.setup_experiment(1.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.set_real(&[Z, Z_REF], &[5.0, 5.0]), OK);
    assert_eq!(inst.exit_init(), OK);
    for k in 0..10 {
        if k == 3 {
            assert_eq!(inst.real(E), e);
            assert_eq!(inst.set_real(&[Z], &[4.0]), OK);
        }
        let tc = 1.0 + k as f64 * 1e-3;
        assert_eq!(inst.do_step(tc, 1e-3), OK, "{}", inst.log_dump());
    }
    assert_ne!(inst.real(E), e, "the new input was sampled");
}

#[test]
fn illegal_calls_are_refused_and_reset_recovers() {
    let inst = new_controller("illegal");
    assert_eq!(
        inst.do_step(0.0, H),
        ERROR,
        "fmi2DoStep right after fmi2Instantiate"
    );
    assert!(
        inst.log_contains("fmi2DoStep: illegal call in state instantiated"),
        "{}",
        inst.log_dump()
    );
    // The instance is in state error now: a further step is refused too.
    assert_eq!(inst.do_step(0.0, H), ERROR);
    assert_eq!(
        inst.reset(),
        OK,
        "fmi2Reset from the error state:\n{}",
        inst.log_dump()
    );
    assert_eq!(
        inst.setup_experiment(0.0, Some(1.0)),
        OK,
        "{}",
        inst.log_dump()
    );
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.set_real(&[Z, Z_REF], &[5.0, 5.0]), OK);
    assert_eq!(inst.exit_init(), OK);
    for k in 0..10 {
        assert_eq!(inst.do_step(k as f64 * H, H), OK, "{}", inst.log_dump());
    }
    assert_close("thrust after recovery", inst.real(THRUST), 19.6, 1e-12);

    let inst = new_controller("get_in_instantiated");
    assert_eq!(
        inst.get_real(&[THRUST]).0,
        ERROR,
        "fmi2GetReal in state instantiated"
    );
    assert!(
        inst.log_contains("fmi2GetReal: illegal call in state instantiated"),
        "{}",
        inst.log_dump()
    );

    let inst = new_controller("exit_in_instantiated");
    assert_eq!(
        inst.exit_init(),
        ERROR,
        "fmi2ExitInitializationMode in state instantiated"
    );

    let inst = controller_initialized("setup_twice");
    assert_eq!(
        inst.setup_experiment(0.0, None),
        ERROR,
        "fmi2SetupExperiment in stepComplete"
    );
}

// ----- value references and values -----------------------------------------------------------------

#[test]
fn value_reference_type_and_value_checks() {
    let inst = controller_in_init("unknown_vr");
    assert_eq!(inst.get_real(&[9999]).0, ERROR, "unknown value reference");
    assert!(inst.log_contains("9999"), "{}", inst.log_dump());

    let inst = controller_in_init("unknown_vr_set");
    assert_eq!(
        inst.set_real(&[9999], &[1.0]),
        ERROR,
        "set of an unknown value reference"
    );
    assert!(inst.log_contains("9999"), "{}", inst.log_dump());

    let inst = controller_in_init("wrong_type");
    assert_eq!(
        inst.get_real(&[LAW]).0,
        ERROR,
        "Integer (enumeration) vr 13 read with fmi2GetReal"
    );
    assert!(inst.log_contains("law"), "{}", inst.log_dump());

    let inst = controller_in_init("wrong_type_bool");
    assert_eq!(
        inst.get_boolean(&[THRUST]).0,
        ERROR,
        "Real vr read with fmi2GetBoolean"
    );

    let inst = controller_in_init("set_output");
    assert_eq!(
        inst.set_real(&[THRUST], &[1.0]),
        ERROR,
        "an output set with fmi2SetReal"
    );

    // NaN into an input: discarded, previous value kept (read back after exitInit via e).
    let inst = new_controller("nan");
    assert_eq!(inst.set_real(&[Z], &[1.5]), OK);
    assert_eq!(
        inst.set_real(&[Z], &[f64::NAN]),
        DISCARD,
        "NaN into input z"
    );
    assert_eq!(
        inst.set_real(&[Z], &[f64::INFINITY]),
        DISCARD,
        "+inf into input z"
    );
    // Nothing of a refused multi-value call is applied.
    assert_eq!(inst.set_real(&[Z_REF, Z], &[0.25, f64::NAN]), DISCARD);
    assert_eq!(inst.setup_experiment(0.0, None), OK, "{}", inst.log_dump());
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(
        inst.real(E),
        1.5,
        "e = z - z_ref: z must keep 1.5 and z_ref its start 0"
    );

    // Out-of-range enumeration: fmi2Error naming the variable and its items; value kept.
    let inst = controller_in_init("law7");
    assert_eq!(
        inst.set_integer(&[LAW], &[7]),
        ERROR,
        "law = 7 is no item of Law"
    );
    assert!(
        inst.log_contains("law = 7 refused: no item of Law (allowed: lrsmc=1, stsmc=2)"),
        "{}",
        inst.log_dump()
    );
    assert_eq!(
        inst.get_integer(&[LAW]),
        (OK, vec![1]),
        "law must keep its start value"
    );

    // Fixed parameter after initialization: error; tunable one: OK and effective.
    let inst = controller_initialized("fixed");
    assert_eq!(
        inst.set_integer(&[LAW], &[2]),
        ERROR,
        "fixed parameter law set after exitInit"
    );
    assert!(inst.log_contains("law"), "{}", inst.log_dump());

    let inst = controller_in_init("tunable");
    assert_eq!(inst.set_real(&[VZ], &[0.1]), OK);
    assert_eq!(inst.exit_init(), OK);
    let before = inst.real(THRUST);
    assert_eq!(
        inst.set_real(&[K1], &[0.0]),
        OK,
        "tunable k1 after exitInit:\n{}",
        inst.log_dump()
    );
    assert_eq!(inst.real(K1), 0.0);
    assert_eq!(inst.do_step(0.0, H), OK, "{}", inst.log_dump());
    let after = inst.real(THRUST);
    // With k1 = 0 the -k1*sqrt(|s|)*sat(s) term (s = 0.1: -7.5*sqrt(0.1)*0.1 per kg) vanishes.
    let k1_term = 2.0 * 7.5 * 0.1f64.sqrt() * 0.1;
    assert_close("thrust change from k1 = 0", after - before, k1_term, 1e-12);
}

// ----- fmi2DoStep arguments ------------------------------------------------------------------------

#[test]
fn do_step_argument_checks() {
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let inst = controller_initialized("bad_h");
        assert_eq!(inst.do_step(0.0, h), ERROR, "doStep with h = {h}");
        assert!(
            inst.log_contains("communicationStepSize"),
            "h = {h}:\n{}",
            inst.log_dump()
        );
    }

    let inst = controller_initialized("bad_tc");
    assert_eq!(inst.do_step(0.0, H), OK);
    assert_eq!(
        inst.do_step(0.5, H),
        ERROR,
        "doStep at tc = 0.5 when the time is 0.001"
    );
    assert!(
        inst.log_contains("does not continue"),
        "{}",
        inst.log_dump()
    );

    let inst = controller_initialized("nan_tc");
    assert_eq!(inst.do_step(f64::NAN, H), ERROR, "doStep at tc = NaN");

    // Round-off within 1e-10 of the expected time is accepted.
    let inst = controller_initialized("close_tc");
    assert_eq!(inst.do_step(0.0, H), OK);
    assert_eq!(
        inst.do_step(H + 1e-10, H),
        OK,
        "tc 1e-10 after the time:\n{}",
        inst.log_dump()
    );
    assert_eq!(
        inst.do_step(2.0 * H + 1e-10 - 1e-10, H),
        OK,
        "tc 1e-10 before the time:\n{}",
        inst.log_dump()
    );
    let (st, t) = inst.get_real_status(LAST_SUCCESSFUL_TIME);
    assert_eq!(st, OK);
    assert_close("time after three steps", t, 3.0 * H, 1e-9);

    // Variable step sizes are accepted.
    let inst = controller_initialized("variable_h");
    assert_eq!(inst.do_step(0.0, 0.01), OK);
    assert_eq!(inst.do_step(0.01, 0.0005), OK, "{}", inst.log_dump());
}

// ----- FMU state ----------------------------------------------------------------------------------

/// Deterministic, non-trivial inputs for step k (|s| stays below delta: the estimator moves).
fn wobble(inst: &Instance, k: usize) {
    let t = k as f64;
    let z = 0.05 * (0.1 * t).sin();
    let vz = 0.2 * (0.07 * t).cos();
    assert_eq!(inst.set_real(&[Z, VZ], &[z, vz]), OK, "{}", inst.log_dump());
}

/// Steps k = from..to starting at tc = from*h; the outputs after each.
fn continue_run(inst: &Instance, from: usize, to: usize) -> Vec<Vec<u64>> {
    (from..to)
        .map(|k| {
            wobble(inst, k);
            assert_eq!(
                inst.do_step(k as f64 * H, H),
                OK,
                "step {k}:\n{}",
                inst.log_dump()
            );
            bits(&inst.reals(&OUTPUTS))
        })
        .collect()
}

#[test]
fn fmu_state_get_set_and_free() {
    let inst = controller_initialized("state");
    continue_run(&inst, 0, 10);
    let mut state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(inst.get_fmu_state(&mut state), OK, "{}", inst.log_dump());
    assert!(!state.is_null(), "fmi2GetFMUstate gave no state");
    let first = continue_run(&inst, 10, 30);
    assert_ne!(
        first[0][1], first[19][1],
        "m_hat did not move: the test would prove nothing"
    );

    assert_eq!(inst.set_fmu_state(state), OK, "{}", inst.log_dump());
    // Time restored: the continuation from t = 0.01 is accepted.
    let again = continue_run(&inst, 10, 30);
    assert_eq!(first, again, "continuation after fmi2SetFMUstate differs");

    // Reusing the handle: fmi2GetFMUstate into an existing state updates it in place.
    let old = state;
    assert_eq!(inst.get_fmu_state(&mut state), OK);
    assert_eq!(state, old, "an existing state handle should be reused");
    continue_run(&inst, 30, 35);
    assert_eq!(inst.set_fmu_state(state), OK);
    assert_eq!(
        inst.do_step(30.0 * H, H),
        OK,
        "state updated in place must be at t = 0.03:\n{}",
        inst.log_dump()
    );

    assert_eq!(inst.free_fmu_state(&mut state), OK);
    assert!(
        state.is_null(),
        "fmi2FreeFMUstate must set the handle to NULL"
    );
    assert_eq!(
        inst.free_fmu_state(&mut state),
        OK,
        "freeing a NULL state is a no-op"
    );
    assert_eq!(inst.set_fmu_state(state), ERROR, "fmi2SetFMUstate(NULL)");
}

#[test]
fn fmu_state_serialization_round_trip_and_refusals() {
    let inst = controller_initialized("ser_a");
    continue_run(&inst, 0, 10);
    let mut state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(inst.get_fmu_state(&mut state), OK);
    let bytes = inst.serialize(state);
    let first = continue_run(&inst, 10, 30);

    // Too small a buffer.
    let mut small = vec![0u8; bytes.len() - 1];
    // SAFETY: buffer of small.len() bytes.
    let st = unsafe {
        (inst.fmu.fmi2SerializeFMUstate)(inst.c, state, small.as_mut_ptr().cast(), small.len())
    };
    assert_eq!(
        st, ERROR,
        "fmi2SerializeFMUstate into a buffer one byte short"
    );

    // Into a second, fresh instance: identical continuation.
    let b = new_controller("ser_b");
    let mut state_b: fmi2FMUstate = ptr::null_mut();
    assert_eq!(b.deserialize(&bytes, &mut state_b), OK, "{}", b.log_dump());
    assert!(!state_b.is_null());
    assert_eq!(
        b.serialize(state_b),
        bytes,
        "serialize(deserialize(bytes)) != bytes"
    );
    assert_eq!(b.set_fmu_state(state_b), OK, "{}", b.log_dump());
    assert_eq!(
        continue_run(&b, 10, 30),
        first,
        "continuation in the second instance differs"
    );

    // Corrupt bytes, each into an existing handle that must stay untouched.
    let c = new_controller("ser_c");
    let mut state_c: fmi2FMUstate = ptr::null_mut();
    assert_eq!(c.deserialize(&bytes, &mut state_c), OK);
    let check_refused = |what: &str, data: &[u8], needle: &str| {
        c.clear_log();
        let mut handle = state_c;
        assert_eq!(c.deserialize(data, &mut handle), ERROR, "{what} accepted");
        assert_eq!(handle, state_c, "{what}: handle changed");
        assert!(
            c.log()
                .iter()
                .any(|e| e.status == ERROR && e.message.contains("fmi2DeSerializeFMUstate")),
            "{what}: no error message:\n{}",
            c.log_dump()
        );
        assert!(
            c.log_contains(needle),
            "{what}: message does not mention {needle:?}:\n{}",
            c.log_dump()
        );
    };
    check_refused("truncated bytes", &bytes[..bytes.len() - 1], "length");
    check_refused("empty bytes", &bytes[..0], "bytes");
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 0x10;
    check_refused("one flipped bit", &flipped, "checksum");
    let mut flipped_crc = bytes.clone();
    *flipped_crc.last_mut().unwrap() ^= 0x01;
    check_refused("flipped bit in the checksum", &flipped_crc, "checksum");

    // A Probe state fed to the controller.
    let p = new_probe("ser_probe");
    assert_eq!(p.setup_experiment(0.0, None), OK);
    assert_eq!(p.enter_init(), OK);
    assert_eq!(p.exit_init(), OK);
    let mut probe_state: fmi2FMUstate = ptr::null_mut();
    assert_eq!(p.get_fmu_state(&mut probe_state), OK);
    let probe_bytes = p.serialize(probe_state);
    check_refused("a Probe state", &probe_bytes, "another model");
    // ... and the in-memory Probe state handle.
    assert_eq!(
        c.set_fmu_state(probe_state),
        ERROR,
        "a Probe FMUstate accepted by the controller"
    );

    // The untouched handle still restores the right state (the instance is in error now;
    // fmi2SetFMUstate is allowed there and brings it back to stepComplete at t = 0.01).
    assert_eq!(c.set_fmu_state(state_c), OK, "{}", c.log_dump());
    assert_eq!(
        continue_run(&c, 10, 30),
        first,
        "state survived the refused deserializations incorrectly"
    );

    for (i, s) in [
        (&inst, &mut state),
        (&b, &mut state_b),
        (&c, &mut state_c),
        (&p, &mut probe_state),
    ] {
        assert_eq!(i.free_fmu_state(s), OK);
        assert!(s.is_null());
    }
}

// ----- Probe: forced panic, strings, % escaping ------------------------------------------------------

#[test]
fn forced_panic_becomes_fatal_and_the_process_survives() {
    let mut inst = new_probe("panicky");
    assert_eq!(
        inst.set_integer(&[P_PANIC_AT_STEP], &[3]),
        OK,
        "{}",
        inst.log_dump()
    );
    assert_eq!(inst.setup_experiment(0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(inst.do_step(0.0, H), OK);
    assert_eq!(inst.do_step(H, H), OK);
    assert_eq!(inst.get_integer(&[P_STEPS]), (OK, vec![2]));
    assert_eq!(
        inst.do_step(2.0 * H, H),
        FATAL,
        "the third step panics: fmi2Fatal expected"
    );
    let fatal: Vec<_> = inst
        .log()
        .into_iter()
        .filter(|e| e.message.contains("panic"))
        .collect();
    assert!(
        !fatal.is_empty(),
        "no log message mentions the panic:\n{}",
        inst.log_dump()
    );
    assert!(
        fatal.iter().any(|e| e.status == FATAL),
        "the panic message is not logged as fmi2Fatal"
    );
    // The instance is unusable now; every call but fmi2FreeInstance is refused.
    assert_eq!(inst.do_step(2.0 * H, H), ERROR, "doStep after fmi2Fatal");
    assert_eq!(inst.do_step(3.0 * H, H), ERROR, "doStep after fmi2Fatal");
    assert_eq!(
        inst.get_integer(&[P_STEPS]).0,
        ERROR,
        "fmi2GetInteger after fmi2Fatal"
    );
    assert_eq!(inst.reset(), ERROR, "fmi2Reset after fmi2Fatal");
    inst.free();
    assert!(inst.is_null());

    // The process and the library still work.
    let ok = new_probe("after_panic");
    assert_eq!(ok.setup_experiment(0.0, None), OK);
    assert_eq!(ok.enter_init(), OK);
    assert_eq!(ok.exit_init(), OK);
    for k in 0..5 {
        assert_eq!(ok.do_step(k as f64 * H, H), OK);
    }
    assert_eq!(ok.get_integer(&[P_STEPS]), (OK, vec![5]));
}

#[test]
fn probe_string_parameter() {
    let inst = new_probe("strings");
    let label = "höhe: 100% & \"quoted\"";
    assert_eq!(
        inst.set_string(&[P_LABEL], &[label]),
        OK,
        "fmi2SetString in instantiated:\n{}",
        inst.log_dump()
    );
    assert_eq!(inst.setup_experiment(0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(
        inst.get_string(&[P_LABEL]),
        (OK, vec![Some(label.to_owned())])
    );
    assert_eq!(inst.set_string(&[P_LABEL], &[""]), OK);
    assert_eq!(inst.get_string(&[P_LABEL]), (OK, vec![Some(String::new())]));
    assert_eq!(inst.set_string(&[P_LABEL], &["final"]), OK);
    assert_eq!(inst.exit_init(), OK);
    assert_eq!(
        inst.get_string(&[P_LABEL]),
        (OK, vec![Some("final".to_owned())])
    );
    // label is a fixed parameter.
    assert_eq!(
        inst.set_string(&[P_LABEL], &["late"]),
        ERROR,
        "fixed String parameter set after exitInit"
    );
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.setup_experiment(0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(
        inst.get_string(&[P_LABEL]),
        (OK, vec![Some("probe".to_owned())]),
        "start value after reset"
    );

    // Integer range of n: [-10, 10].
    assert_eq!(inst.set_integer(&[2], &[10]), OK);
    assert_eq!(
        inst.set_integer(&[2], &[11]),
        DISCARD,
        "n = 11 outside [-10, 10]"
    );
    assert_eq!(inst.get_integer(&[2]), (OK, vec![10]));
}

#[test]
fn percent_reaches_a_printf_logger_escaped() {
    let inst = new_probe("50%_probe");
    // An error whose message carries user text with '%'.
    assert_eq!(
        inst.set_debug_logging(true, &["log%sEvents"]),
        ERROR,
        "unknown category accepted"
    );
    let log = inst.log();
    let err = log
        .iter()
        .find(|e| e.status == ERROR && e.message.contains("fmi2SetDebugLogging"))
        .unwrap_or_else(|| panic!("no error message:\n{}", inst.log_dump()));
    assert!(
        err.message.contains("log%%sEvents"),
        "the '%' of the message must arrive doubled (printf-safe): {:?}",
        err.message
    );
    assert_eq!(err.category, "logStatusError");
    // The instance name is a plain argument, not a format string: it arrives verbatim.
    assert_eq!(err.instance, "50%_probe");
    // No message contains an unescaped '%'.
    for e in &log {
        assert!(
            !e.message.replace("%%", "").contains('%'),
            "unescaped '%' in {:?}",
            e.message
        );
    }
}

// ----- debug logging ----------------------------------------------------------------------------

#[test]
fn debug_logging_categories() {
    let inst = new_controller("cats");
    assert_eq!(
        inst.set_debug_logging(true, &["logNope"]),
        ERROR,
        "unknown category accepted"
    );
    assert!(inst.log_contains("logNope"), "{}", inst.log_dump());

    let inst = new_controller("cats_ok");
    assert_eq!(
        inst.set_debug_logging(true, &["logEvents"]),
        OK,
        "{}",
        inst.log_dump()
    );
    assert_eq!(
        inst.set_debug_logging(true, &["logEvents", "logStatusWarning"]),
        OK
    );

    // The filter is effective: all off, then only logEvents on.
    assert_eq!(inst.set_debug_logging(false, &[]), OK);
    inst.clear_log();
    assert_eq!(inst.setup_experiment(0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert!(
        inst.log().is_empty(),
        "events logged with logging off:\n{}",
        inst.log_dump()
    );
    assert_eq!(inst.set_debug_logging(true, &["logEvents"]), OK);
    assert_eq!(inst.exit_init(), OK);
    assert!(
        inst.log()
            .iter()
            .any(|e| e.category == "logEvents" && e.status == OK),
        "no logEvents message with logEvents on:\n{}",
        inst.log_dump()
    );
    // Errors are delivered even with logging off.
    assert_eq!(inst.set_debug_logging(false, &[]), OK);
    inst.clear_log();
    assert_eq!(inst.do_step(0.5, H), ERROR);
    assert!(
        inst.log().iter().any(|e| e.status == ERROR),
        "error not delivered with logging off"
    );
}
