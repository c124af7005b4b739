//! Model Exchange of the QuadrotorPlant through the C ABI, FMI 2.0 and FMI 3.0: the calling
//! sequence matrix of the ME functions in every state (against tables transcribed here from the
//! standards' state tables, FMI 2.0.5 section 3.2.3 and FMI 3.0.2 section 3.2, not from the
//! FMU's own `state_machine.rs`), bad arguments (NULL arrays, wrong nx / nz, NULL output
//! arguments), non-finite states and times, FMU states in ME, the interface checks both ways,
//! a small Euler importer (drop from 1 m: lands, stays), and the one-source claim: the
//! derivatives ME returns are the ones the CS step's RK4 uses (the `der(...)` locals after a CS
//! step equal ME's derivatives at the same state, bit for bit).
//!
//! Build the libraries first: `cargo build --release -p quadrotor-plant-fmu -p quadrotor-plant-fmu3`.
#![allow(non_snake_case)]

mod abi3_support;
mod abi_support;

use hoverload::core::Model;
use hoverload::models::plant::QuadrotorPlant;
use std::ffi::{CString, c_int, c_void};
use std::ptr;

const NX: usize = 13;
const NZ: usize = 2;
const OK: c_int = 0;
const DISCARD: c_int = 2;
const ERROR: c_int = 3;

fn vr(name: &str) -> u32 {
    QuadrotorPlant::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
}

// ----- one ME instance of either version --------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum V {
    Two,
    Three,
}

#[repr(C)]
#[derive(Debug, Default, Clone, Copy)]
struct EventInfo2 {
    new_discrete_states_needed: c_int,
    terminate_simulation: c_int,
    nominals_changed: c_int,
    values_changed: c_int,
    next_event_time_defined: c_int,
    next_event_time: f64,
}

/// What the discrete update returned (both versions).
#[derive(Debug, Default, Clone, Copy)]
struct Update {
    values_changed: bool,
    next_event_time: Option<f64>,
}

type Unit = unsafe extern "C" fn(*mut c_void) -> c_int;
type SetTime = unsafe extern "C" fn(*mut c_void, f64) -> c_int;
type Array = unsafe extern "C" fn(*mut c_void, *mut f64, usize) -> c_int;
type New2 = unsafe extern "C" fn(*mut c_void, *mut EventInfo2) -> c_int;
type Completed2 = unsafe extern "C" fn(*mut c_void, c_int, *mut c_int, *mut c_int) -> c_int;

/// An ME instance: `c` with its version's logger (kept alive by the wrappers).
enum Inst {
    Two(abi_support::Instance),
    Three(abi3_support::Inst3<'static>),
}

fn lib2() -> &'static libloading::Library {
    use std::sync::OnceLock;
    static L: OnceLock<libloading::Library> = OnceLock::new();
    abi_support::plant();
    // SAFETY: our own FMU binary, already loaded by abi_support (the same handle).
    L.get_or_init(|| unsafe { libloading::Library::new(abi_support::PLANT_LIB) }.unwrap())
}

impl Inst {
    fn new(v: V) -> Inst {
        match v {
            V::Two => {
                let i = abi_support::plant().instantiate_raw(
                    Some("me"),
                    abi_support::MODEL_EXCHANGE,
                    Some(QuadrotorPlant::INFO.guid),
                    Some("file:///tmp/hoverload-me-test/resources"),
                    |_| {},
                    true,
                );
                assert!(
                    !i.is_null(),
                    "fmi2Instantiate(ME) failed:\n{}",
                    i.log_dump()
                );
                Inst::Two(i)
            }
            V::Three => {
                let f: abi3_support::InstantiateMeFn =
                    abi3_support::plant().sym("fmi3InstantiateModelExchange");
                let log: Box<abi3_support::LogBuf> = Box::default();
                let (name, token) = (
                    CString::new("me").unwrap(),
                    CString::new(QuadrotorPlant::INFO.guid).unwrap(),
                );
                // SAFETY: valid strings and log callback with its environment.
                let c = unsafe {
                    f(
                        name.as_ptr(),
                        token.as_ptr(),
                        ptr::null(),
                        false,
                        true,
                        (&*log as *const abi3_support::LogBuf).cast_mut().cast(),
                        Some(abi3_support::logger),
                    )
                };
                assert!(!c.is_null(), "fmi3InstantiateModelExchange failed");
                Inst::Three(abi3_support::Inst3 {
                    fmu: abi3_support::plant(),
                    c,
                    log,
                })
            }
        }
    }

    fn v(&self) -> V {
        match self {
            Inst::Two(_) => V::Two,
            Inst::Three(_) => V::Three,
        }
    }

    fn c(&self) -> *mut c_void {
        match self {
            Inst::Two(i) => i.c,
            Inst::Three(i) => i.c,
        }
    }

    fn sym<T: Copy>(&self, name: &str) -> T {
        match self {
            Inst::Two(_) => {
                let mut n = name.as_bytes().to_vec();
                n.push(0);
                // SAFETY: the caller names the header's signature.
                *unsafe { lib2().get::<T>(&n) }.unwrap_or_else(|e| panic!("{name}: {e}"))
            }
            Inst::Three(_) => abi3_support::plant().sym(name),
        }
    }

    /// The version's name of a function ("fmi2" / "fmi3" + `tail`, with the two that differ).
    fn name(&self, tail: &str) -> String {
        match (self.v(), tail) {
            (V::Two, "UpdateDiscreteStates") => "fmi2NewDiscreteStates".into(),
            (V::Two, "GetContinuousStateDerivatives") => "fmi2GetDerivatives".into(),
            (V::Two, t) => format!("fmi2{t}"),
            (V::Three, t) => format!("fmi3{t}"),
        }
    }

    fn log_contains(&self, needle: &str) -> bool {
        match self {
            Inst::Two(i) => i.log_contains(needle),
            Inst::Three(i) => i.log_contains(needle),
        }
    }

    fn log_dump(&self) -> String {
        match self {
            Inst::Two(i) => i.log_dump(),
            Inst::Three(i) => i.log_dump(),
        }
    }

    fn unit(&self, tail: &str) -> c_int {
        let f: Unit = self.sym(&self.name(tail));
        // SAFETY: a live instance.
        unsafe { f(self.c()) }
    }

    fn enter_init(&self) -> c_int {
        match self {
            Inst::Two(i) => {
                assert_eq!(i.setup_experiment(0.0, None), OK);
                i.enter_init()
            }
            Inst::Three(i) => i.enter_init(0.0, None),
        }
    }

    fn set_real(&self, name: &str, x: f64) -> c_int {
        match self {
            Inst::Two(i) => i.set_real(&[vr(name)], &[x]),
            Inst::Three(i) => i.set_f64(&[vr(name)], &[x]),
        }
    }

    fn real(&self, name: &str) -> f64 {
        match self {
            Inst::Two(i) => i.real(vr(name)),
            Inst::Three(i) => i.real(vr(name)),
        }
    }

    fn update(&self) -> (c_int, Update) {
        match self.v() {
            V::Two => {
                let f: New2 = self.sym("fmi2NewDiscreteStates");
                let mut info = EventInfo2::default();
                // SAFETY: a live instance and a writable event info.
                let s = unsafe { f(self.c(), &mut info) };
                (
                    s,
                    Update {
                        values_changed: info.values_changed != 0,
                        next_event_time: (info.next_event_time_defined != 0)
                            .then_some(info.next_event_time),
                    },
                )
            }
            V::Three => {
                let f: abi3_support::UpdateDiscreteStatesFn = self.sym("fmi3UpdateDiscreteStates");
                let mut b = [false; 5];
                let mut t = 0.0;
                let [a, bb, cc, d, e] = &mut b;
                // SAFETY: six writable outputs.
                let s = unsafe { f(self.c(), a, bb, cc, d, e, &mut t) };
                (
                    s,
                    Update {
                        values_changed: b[3],
                        next_event_time: b[4].then_some(t),
                    },
                )
            }
        }
    }

    fn completed(&self) -> c_int {
        match self.v() {
            V::Two => {
                let f: Completed2 = self.sym("fmi2CompletedIntegratorStep");
                let (mut a, mut b) = (7, 7);
                // SAFETY: writable outputs.
                let s = unsafe { f(self.c(), 1, &mut a, &mut b) };
                if s == OK {
                    assert_eq!((a, b), (0, 0));
                }
                s
            }
            V::Three => {
                let f: abi3_support::CompletedIntegratorStepFn =
                    self.sym("fmi3CompletedIntegratorStep");
                let (mut a, mut b) = (true, true);
                // SAFETY: writable outputs.
                let s = unsafe { f(self.c(), true, &mut a, &mut b) };
                if s == OK {
                    assert_eq!((a, b), (false, false));
                }
                s
            }
        }
    }

    fn set_time(&self, t: f64) -> c_int {
        let f: SetTime = self.sym(&self.name("SetTime"));
        // SAFETY: a live instance.
        unsafe { f(self.c(), t) }
    }

    /// An array function (`GetContinuousStates`, ...) with `n` elements at `p`.
    fn array_raw(&self, tail: &str, p: *mut f64, n: usize) -> c_int {
        let f: Array = self.sym(&self.name(tail));
        // SAFETY: `p` points to `n` doubles or is NULL (the refusals under test).
        unsafe { f(self.c(), p, n) }
    }

    fn array(&self, tail: &str, n: usize) -> (c_int, Vec<f64>) {
        let mut v = vec![f64::NAN; n];
        let s = self.array_raw(tail, v.as_mut_ptr(), n);
        (s, v)
    }

    fn set_states(&self, x: &[f64]) -> c_int {
        self.array_raw("SetContinuousStates", x.as_ptr().cast_mut(), x.len())
    }

    fn get_state(&self, s: &mut *mut c_void) -> c_int {
        match self {
            Inst::Two(i) => i.get_fmu_state(s),
            Inst::Three(i) => i.get_state(s),
        }
    }

    fn set_state(&self, s: *mut c_void) -> c_int {
        match self {
            Inst::Two(i) => i.set_fmu_state(s),
            Inst::Three(i) => i.set_state(s),
        }
    }

    fn free_state(&self, s: &mut *mut c_void) -> c_int {
        match self {
            Inst::Two(i) => i.free_fmu_state(s),
            Inst::Three(i) => i.free_state(s),
        }
    }

    /// Instantiated → Event Mode (after the first discrete update).
    fn to_event_mode(&self) {
        assert_eq!(self.enter_init(), OK);
        assert_eq!(
            self.unit("ExitInitializationMode"),
            OK,
            "{}",
            self.log_dump()
        );
        assert_eq!(self.update().0, OK);
    }

    fn to_continuous_time_mode(&self) {
        self.to_event_mode();
        assert_eq!(self.unit("EnterContinuousTimeMode"), OK);
    }
}

impl Drop for Inst {
    fn drop(&mut self) {
        if let Inst::Three(i) = self {
            let f: abi3_support::FreeFn = abi3_support::plant().sym("fmi3FreeInstance");
            // SAFETY: a live instance, not used again.
            unsafe { f(i.c) };
            i.c = ptr::null_mut();
        }
    }
}

// ----- the calling-sequence matrix ----------------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum St {
    Instantiated,
    InitializationMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    /// FMI 2.0's error state (FMI 3.0: an error moves to Terminated).
    Error,
}

const STATES: [St; 6] = [
    St::Instantiated,
    St::InitializationMode,
    St::EventMode,
    St::ContinuousTimeMode,
    St::Terminated,
    St::Error,
];

fn state_name(v: V, s: St) -> &'static str {
    match (v, s) {
        (V::Two, St::Instantiated) => "instantiated",
        (V::Two, St::InitializationMode) => "initializationMode",
        (V::Two, St::EventMode) => "eventMode",
        (V::Two, St::ContinuousTimeMode) => "continuousTimeMode",
        (V::Two, St::Terminated) => "terminated",
        (V::Two, St::Error) => "error",
        (V::Three, St::Instantiated) => "Instantiated",
        (V::Three, St::InitializationMode) => "Initialization Mode",
        (V::Three, St::EventMode) => "Event Mode",
        (V::Three, St::ContinuousTimeMode) => "Continuous-Time Mode",
        (V::Three, St::Terminated | St::Error) => "Terminated",
    }
}

fn drive(v: V, s: St) -> Inst {
    let i = Inst::new(v);
    match s {
        St::Instantiated => {}
        St::InitializationMode => assert_eq!(i.enter_init(), OK),
        St::EventMode => i.to_event_mode(),
        St::ContinuousTimeMode => i.to_continuous_time_mode(),
        St::Terminated => {
            i.to_event_mode();
            assert_eq!(i.unit("Terminate"), OK);
        }
        St::Error => {
            // An illegal call: FMI 2.0 enters error, FMI 3.0 Terminated.
            i.to_continuous_time_mode();
            assert_eq!(i.unit("ExitInitializationMode"), ERROR);
        }
    }
    i
}

/// The ME functions with the states each may be called in, transcribed from the standards.
fn table(v: V) -> Vec<(&'static str, Vec<St>)> {
    use St::*;
    let eval2 = vec![
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
        Terminated,
        Error,
    ];
    let eval3 = vec![
        InitializationMode,
        EventMode,
        ContinuousTimeMode,
        Terminated,
        Error,
    ];
    match v {
        V::Two => vec![
            ("EnterEventMode", vec![EventMode, ContinuousTimeMode]),
            ("UpdateDiscreteStates", vec![EventMode]),
            ("EnterContinuousTimeMode", vec![EventMode]),
            ("CompletedIntegratorStep", vec![ContinuousTimeMode]),
            ("SetTime", vec![EventMode, ContinuousTimeMode]),
            ("SetContinuousStates", vec![ContinuousTimeMode]),
            (
                "GetContinuousStateDerivatives",
                vec![EventMode, ContinuousTimeMode, Terminated, Error],
            ),
            ("GetEventIndicators", eval2.clone()),
            ("GetContinuousStates", eval2),
            (
                "GetNominalsOfContinuousStates",
                vec![
                    Instantiated,
                    EventMode,
                    ContinuousTimeMode,
                    Terminated,
                    Error,
                ],
            ),
        ],
        V::Three => vec![
            ("EnterEventMode", vec![ContinuousTimeMode]),
            ("UpdateDiscreteStates", vec![EventMode]),
            ("EnterContinuousTimeMode", vec![EventMode]),
            ("CompletedIntegratorStep", vec![ContinuousTimeMode]),
            ("SetTime", vec![EventMode, ContinuousTimeMode]),
            ("SetContinuousStates", vec![ContinuousTimeMode]),
            ("GetContinuousStateDerivatives", eval3.clone()),
            ("GetEventIndicators", eval3.clone()),
            ("GetContinuousStates", eval3.clone()),
            ("GetNominalsOfContinuousStates", eval3),
        ],
    }
}

/// Call `tail` with valid arguments.
fn call(i: &Inst, tail: &str) -> c_int {
    match tail {
        "EnterEventMode" | "EnterContinuousTimeMode" => i.unit(tail),
        "UpdateDiscreteStates" => i.update().0,
        "CompletedIntegratorStep" => i.completed(),
        "SetTime" => i.set_time(0.0),
        "SetContinuousStates" => {
            let mut x = [0.0; NX];
            x[2] = 1.0;
            i.set_states(&x)
        }
        "GetEventIndicators" => i.array(tail, NZ).0,
        _ => i.array(tail, NX).0,
    }
}

fn matrix(v: V) {
    let mut failures = Vec::new();
    for (tail, allowed) in table(v) {
        for s in STATES {
            let i = drive(v, s);
            let status = call(&i, tail);
            let name = i.name(tail);
            if allowed.contains(&s) {
                if status != OK {
                    failures.push(format!(
                        "{name} in {s:?}: {status}, expected OK\n{}",
                        i.log_dump()
                    ));
                }
            } else {
                let needle = format!("{name}: illegal call in state {}", state_name(v, s));
                if status != ERROR || !i.log_contains(&needle) {
                    failures.push(format!(
                        "{name} in {s:?}: {status}, expected Error logging \"{needle}\"\n{}",
                        i.log_dump()
                    ));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn fmi2_me_calling_sequence_matrix() {
    matrix(V::Two);
}

#[test]
fn fmi3_me_calling_sequence_matrix() {
    matrix(V::Three);
}

/// fmi3GetNumberOf*: every live state; the counts are the model description's.
#[test]
fn fmi3_counts_in_every_live_state() {
    for s in STATES {
        let i = drive(V::Three, s);
        for (f, want) in [
            ("fmi3GetNumberOfContinuousStates", NX),
            ("fmi3GetNumberOfEventIndicators", NZ),
        ] {
            let g: abi3_support::CountFn = i.sym(f);
            let mut n = 99;
            // SAFETY: a writable count.
            assert_eq!(unsafe { g(i.c(), &mut n) }, OK, "{f} in {s:?}");
            assert_eq!(n, want);
            // SAFETY: NULL is the refusal under test.
            assert_eq!(unsafe { g(i.c(), ptr::null_mut()) }, ERROR);
        }
    }
}

// ----- Co-Simulation and Model Exchange keep to their own functions -------------------------------

#[test]
fn the_interfaces_refuse_each_others_functions() {
    for v in [V::Two, V::Three] {
        // A CS instance in Initialization Mode and Terminated (states both interfaces have).
        let cs = match v {
            V::Two => Inst::Two(abi_support::plant().instantiate("cs", QuadrotorPlant::INFO.guid)),
            V::Three => Inst::Three(abi3_support::Inst3::new(abi3_support::plant())),
        };
        assert_eq!(cs.enter_init(), OK);
        let (s, _) = cs.array("GetContinuousStates", NX);
        assert_eq!(s, ERROR);
        assert!(
            cs.log_contains("instantiated for Co-Simulation, not Model Exchange"),
            "{}",
            cs.log_dump()
        );
        // An ME instance never steps: fmi2DoStep / fmi3DoStep in Event Mode is illegal.
        let me = Inst::new(v);
        me.to_event_mode();
        let status = match &me {
            Inst::Two(i) => i.do_step(0.0, 1e-3),
            Inst::Three(i) => i.do_step(0.0, 1e-3).0,
        };
        assert_eq!(status, ERROR);
        assert!(
            me.log_contains("DoStep: illegal call in state"),
            "{}",
            me.log_dump()
        );
    }
    // fmi2's status functions belong to Co-Simulation (terminated is a state of both).
    let me = Inst::new(V::Two);
    me.to_event_mode();
    assert_eq!(me.unit("Terminate"), OK);
    if let Inst::Two(i) = &me {
        assert_eq!(
            i.get_real_status(abi_support::LAST_SUCCESSFUL_TIME).0,
            ERROR
        );
        assert!(i.log_contains("instantiated for Model Exchange"));
    }
}

// ----- bad arguments ------------------------------------------------------------------------------

#[test]
fn null_arrays_and_wrong_lengths_are_refused() {
    for v in [V::Two, V::Three] {
        let i = Inst::new(v);
        i.to_continuous_time_mode();
        for (tail, n) in [
            ("GetContinuousStates", NX),
            ("GetContinuousStateDerivatives", NX),
            ("GetNominalsOfContinuousStates", NX),
            ("GetEventIndicators", NZ),
            ("SetContinuousStates", NX),
        ] {
            let name = i.name(tail);
            // A fresh instance per refusal: an Error moves FMI 3.0 to Terminated.
            let fresh = || {
                let i = Inst::new(v);
                i.to_continuous_time_mode();
                i
            };
            let j = fresh();
            assert_eq!(j.array_raw(tail, ptr::null_mut(), n), ERROR, "{name} NULL");
            assert!(
                j.log_contains(&format!("{name}: ")) && j.log_contains("NULL"),
                "{}",
                j.log_dump()
            );
            for wrong in [0, n - 1, n + 1] {
                let j = fresh();
                let mut buf = vec![0.0; wrong.max(1)];
                assert_eq!(
                    j.array_raw(tail, buf.as_mut_ptr(), wrong),
                    ERROR,
                    "{name} with {wrong}"
                );
                assert!(
                    j.log_contains(&format!("= {wrong}, but this FMU has {n}")),
                    "{}",
                    j.log_dump()
                );
            }
        }
        // NULL output arguments of the discrete update and of CompletedIntegratorStep.
        let i = Inst::new(v);
        i.to_event_mode();
        let s = match v {
            V::Two => {
                let f: New2 = i.sym("fmi2NewDiscreteStates");
                // SAFETY: NULL is the refusal under test.
                unsafe { f(i.c(), ptr::null_mut()) }
            }
            V::Three => {
                let f: abi3_support::UpdateDiscreteStatesFn = i.sym("fmi3UpdateDiscreteStates");
                let mut b = [false; 4];
                let [a, bb, c, d] = &mut b;
                // SAFETY: one NULL output is the refusal under test.
                unsafe { f(i.c(), a, bb, c, d, ptr::null_mut(), ptr::null_mut()) }
            }
        };
        assert_eq!(s, ERROR);
        assert!(i.log_contains("NULL"), "{}", i.log_dump());
    }
}

#[test]
fn non_finite_states_and_times_are_refused() {
    for v in [V::Two, V::Three] {
        let i = Inst::new(v);
        i.to_continuous_time_mode();
        let (_, before) = i.array("GetContinuousStates", NX);
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut x = before.clone();
            x[5] = bad;
            assert_eq!(i.set_states(&x), DISCARD, "{bad}");
            assert!(i.log_contains("state 5 (vz)"), "{}", i.log_dump());
            let (s, now) = i.array("GetContinuousStates", NX);
            assert_eq!(s, OK);
            assert_eq!(now, before, "a refused state vector changed the states");
        }
        // Finite but huge: the derivative overflows and is reported (Discard), not hidden.
        let mut x = before.clone();
        x[9] = 1e300; // omega_x
        x[10] = 1e300;
        x[11] = 1e300;
        assert_eq!(i.set_states(&x), OK);
        let (s, _) = i.array("GetContinuousStateDerivatives", NX);
        assert_eq!(s, DISCARD, "{}", i.log_dump());
        assert!(i.log_contains("is inf") || i.log_contains("is -inf") || i.log_contains("NaN"));
        let i = Inst::new(v);
        i.to_continuous_time_mode();
        assert_eq!(i.set_time(f64::NAN), ERROR);
        assert!(i.log_contains("time NaN is not finite"), "{}", i.log_dump());
    }
}

#[test]
fn continuous_time_mode_sets_only_continuous_inputs() {
    for v in [V::Two, V::Three] {
        let i = Inst::new(v);
        i.to_continuous_time_mode();
        assert_eq!(i.set_real("thrust", 25.0), OK);
        assert_eq!(i.set_real("kd_z", 0.02), ERROR); // a tunable parameter: Event Mode only
        assert!(
            i.log_contains("kd_z cannot be set in Continuous-Time Mode"),
            "{}",
            i.log_dump()
        );
        let i = Inst::new(v);
        i.to_event_mode();
        assert_eq!(i.set_real("kd_z", 0.02), OK);
    }
}

// ----- FMU states ---------------------------------------------------------------------------------

#[test]
fn fmu_state_round_trip_in_model_exchange() {
    for v in [V::Two, V::Three] {
        let i = Inst::new(v);
        i.to_continuous_time_mode();
        let mut x = [0.0; NX];
        x[2] = 3.0;
        x[5] = -1.0;
        assert_eq!(i.set_time(0.5), OK);
        assert_eq!(i.set_states(&x), OK);
        let mut st = ptr::null_mut();
        assert_eq!(i.get_state(&mut st), OK);
        let (_, dx0) = i.array("GetContinuousStateDerivatives", NX);
        // Move on, then restore: states, time and derivatives are back, in Continuous-Time Mode.
        x[2] = 1.0;
        assert_eq!(i.set_time(0.9), OK);
        assert_eq!(i.set_states(&x), OK);
        assert_eq!(i.unit("EnterEventMode"), OK);
        assert_eq!(i.set_state(st), OK, "{}", i.log_dump());
        let (_, back) = i.array("GetContinuousStates", NX);
        assert_eq!(back[2], 3.0);
        assert_eq!(i.array("GetContinuousStateDerivatives", NX).1, dx0);
        assert_eq!(i.completed(), OK, "not back in Continuous-Time Mode");
        // A CS instance refuses the ME state.
        let cs = match v {
            V::Two => Inst::Two(abi_support::plant().instantiate("cs", QuadrotorPlant::INFO.guid)),
            V::Three => Inst::Three(abi3_support::Inst3::new(abi3_support::plant())),
        };
        assert_eq!(cs.set_state(st), ERROR);
        assert!(
            cs.log_contains("taken from a Model Exchange instance"),
            "{}",
            cs.log_dump()
        );
        assert_eq!(i.free_state(&mut st), OK);
    }
}

// ----- a small importer ---------------------------------------------------------------------------

/// Explicit Euler at 1e-4 s with event detection on the indicators' signs, as an importer
/// integrates: a drop from 1 m with no thrust lands (touch-down: z, vz re-initialized to 0,
/// valuesOfContinuousStatesChanged) near the free-fall time and stays at z = 0.
#[test]
fn euler_importer_drop_lands_and_stays() {
    for v in [V::Two, V::Three] {
        let i = Inst::new(v);
        assert_eq!(i.set_real("z_start", 1.0), OK);
        i.to_continuous_time_mode();
        let dt = 1e-4;
        let (_, mut x) = i.array("GetContinuousStates", NX);
        let (_, mut z_prev) = i.array("GetEventIndicators", NZ);
        let mut t = 0.0;
        let mut landed_at = None;
        for k in 1..=10_000 {
            let (s, dx) = i.array("GetContinuousStateDerivatives", NX);
            assert_eq!(s, OK);
            for j in 0..NX {
                x[j] += dt * dx[j];
            }
            t = k as f64 * dt;
            assert_eq!(i.set_time(t), OK);
            assert_eq!(i.set_states(&x), OK);
            let (_, z) = i.array("GetEventIndicators", NZ);
            assert_eq!(i.completed(), OK);
            if z.iter().zip(&z_prev).any(|(a, b)| (*a > 0.0) != (*b > 0.0)) {
                assert_eq!(i.unit("EnterEventMode"), OK);
                let (s, u) = i.update();
                assert_eq!(s, OK);
                if landed_at.is_none() {
                    assert!(u.values_changed, "the touch-down re-initializes z and vz");
                    landed_at = Some(t);
                }
                assert_eq!(i.unit("EnterContinuousTimeMode"), OK);
                x = i.array("GetContinuousStates", NX).1;
                z_prev = i.array("GetEventIndicators", NZ).1;
            } else {
                z_prev = z;
            }
        }
        let t_land = landed_at.expect("never landed");
        // Free fall from 1 m (drag 0.01 N.s/m on 2 kg changes it by 1e-3 relative); Euler's
        // error in the landing time at dt = 1e-4 is of order dt.
        assert!((t_land - (2.0 / 9.8f64).sqrt()).abs() < 2e-3, "{t_land}");
        assert_eq!(x[2], 0.0);
        assert_eq!(x[5], 0.0);
        assert_eq!(i.real("z"), 0.0);
        assert_eq!(i.real("az"), 0.0);
        assert!(t > 0.99);
    }
}

/// The payload events are time events: the first update names the first load time, the mass
/// changes only in Event Mode at it, and the next one is announced.
#[test]
fn payload_events_are_time_events() {
    for v in [V::Two, V::Three] {
        let i = Inst::new(v);
        for (n, x) in [
            ("load_time_1", 20.0),
            ("load_delta_1", 1.0),
            ("load_time_2", 40.0),
            ("load_delta_2", -0.5),
            ("z_start", 5.0),
        ] {
            assert_eq!(i.set_real(n, x), OK);
        }
        assert_eq!(i.enter_init(), OK);
        assert_eq!(i.unit("ExitInitializationMode"), OK);
        let (_, u) = i.update();
        assert_eq!(u.next_event_time, Some(20.0));
        assert_eq!(i.unit("EnterContinuousTimeMode"), OK);
        assert_eq!(i.set_time(20.0), OK);
        assert_eq!(i.real("mass"), 2.0, "the mass changes only in Event Mode");
        assert_eq!(i.unit("EnterEventMode"), OK);
        let (_, u) = i.update();
        assert_eq!(i.real("mass"), 3.0);
        assert_eq!(u.next_event_time, Some(40.0));
        assert!(!u.values_changed);
    }
}

/// One source of the dynamics: after a CS step the `der(...)` locals are the derivatives ME
/// returns for the same state, time and inputs, bit for bit.
#[test]
fn cs_integrates_what_me_exposes() {
    for v in [V::Two, V::Three] {
        let cs = match v {
            V::Two => Inst::Two(abi_support::plant().instantiate("cs", QuadrotorPlant::INFO.guid)),
            V::Three => Inst::Three(abi3_support::Inst3::new(abi3_support::plant())),
        };
        let me = Inst::new(v);
        for i in [&cs, &me] {
            for (n, x) in [
                ("z_start", 3.0),
                ("phi_start", 0.1),
                ("thrust", 21.0),
                ("tau_y", 0.01),
                ("motor_tau", 0.05),
            ] {
                assert_eq!(i.set_real(n, x), OK);
            }
        }
        assert_eq!(cs.enter_init(), OK);
        assert_eq!(cs.unit("ExitInitializationMode"), OK);
        let steps = 37;
        for k in 0..steps {
            let s = match &cs {
                Inst::Two(i) => i.do_step(k as f64 * 1e-3, 1e-3),
                Inst::Three(i) => i.do_step(k as f64 * 1e-3, 1e-3).0,
            };
            assert_eq!(s, OK);
        }
        // The state and derivative variables as the model description pairs them.
        let pairs = <QuadrotorPlant as hoverload::core::ModelExchange>::ME.states;
        let states: Vec<f64> = pairs.iter().map(|(x, _)| cs.real(x)).collect();
        let ders: Vec<f64> = pairs.iter().map(|(_, d)| cs.real(d)).collect();
        me.to_continuous_time_mode();
        assert_eq!(me.set_time(steps as f64 * 1e-3), OK);
        assert_eq!(me.set_states(&states), OK);
        let (_, dx) = me.array("GetContinuousStateDerivatives", NX);
        for j in 0..NX {
            assert_eq!(
                dx[j].to_bits(),
                ders[j].to_bits(),
                "state {j}: ME {} CS {}",
                dx[j],
                ders[j]
            );
        }
    }
}

/// Finite states whose derivatives overflow (rates of 1e300 rad/s): the evaluation says
/// Discard, and an FMU state taken then still serializes and deserializes (its calculated
/// variables are kept as the instance held them).
#[test]
fn fmu_state_with_overflowing_derivatives_round_trips() {
    for v in [V::Two, V::Three] {
        let i = Inst::new(v);
        i.to_continuous_time_mode();
        let mut x = [0.0; NX];
        x[9] = 1e300;
        x[10] = 1e300;
        assert_eq!(i.set_states(&x), OK);
        assert_eq!(i.array("GetContinuousStateDerivatives", NX).0, DISCARD);
        let _ = i.real("az"); // the outputs refreshed: der(omega_*) are inf now
        let mut st = ptr::null_mut();
        assert_eq!(i.get_state(&mut st), OK);
        let mut d = ptr::null_mut();
        let (bytes, back) = match &i {
            Inst::Two(j) => {
                let b = j.serialize(st);
                (b.len(), j.deserialize(&b, &mut d))
            }
            Inst::Three(j) => {
                let (s, b) = j.serialize(st);
                assert_eq!(s, OK);
                (b.len(), j.deserialize(&b, &mut d))
            }
        };
        assert!(bytes > 0);
        assert_eq!(back, OK, "{}", i.log_dump());
        assert_eq!(i.free_state(&mut d), OK);
        assert_eq!(i.set_state(st), OK);
        assert_eq!(i.free_state(&mut st), OK);
    }
}

/// The FMU Compliance Checker's importer (explicit Euler, a crossing only where
/// z * z_prev < 0, z_prev taken at the last event): lifted off by a thrust of 30 N from rest,
/// then the thrust cut at 1 s, the vehicle lands and stays. (Without the indicators' offsets
/// the ground gap is exactly 0 after the lift-off and this importer misses the touch-down.)
#[test]
fn strict_sign_importer_sees_lift_off_and_touch_down() {
    for v in [V::Two, V::Three] {
        let i = Inst::new(v);
        i.to_continuous_time_mode();
        let dt = 1e-3;
        let (_, mut x) = i.array("GetContinuousStates", NX);
        let (_, mut z_prev) = i.array("GetEventIndicators", NZ);
        let (mut events, mut z_min) = (0, 0.0f64);
        for k in 1..=4000 {
            let t = k as f64 * dt;
            assert_eq!(i.set_real("thrust", if t <= 1.0 { 30.0 } else { 0.0 }), OK);
            let (s, dx) = i.array("GetContinuousStateDerivatives", NX);
            assert_eq!(s, OK);
            for j in 0..NX {
                x[j] += dt * dx[j];
            }
            assert_eq!(i.set_time(t), OK);
            assert_eq!(i.set_states(&x), OK);
            let (_, z) = i.array("GetEventIndicators", NZ);
            assert_eq!(i.completed(), OK);
            if z.iter().zip(&z_prev).any(|(a, b)| a * b < 0.0) {
                events += 1;
                assert_eq!(i.unit("EnterEventMode"), OK);
                assert_eq!(i.update().0, OK);
                x = i.array("GetContinuousStates", NX).1;
                z_prev = i.array("GetEventIndicators", NZ).1;
                assert_eq!(i.unit("EnterContinuousTimeMode"), OK);
            }
            z_min = z_min.min(x[2]);
        }
        assert!(events >= 2, "lift-off and touch-down: {events} events");
        assert_eq!((x[2], x[5]), (0.0, 0.0), "not resting at the end");
        // Euler overshoots the ground by at most one step: |vz| dt <= sqrt(2 g 4 m) * 1 ms.
        assert!(z_min > -0.009, "fell {z_min} m through the ground");
    }
}
