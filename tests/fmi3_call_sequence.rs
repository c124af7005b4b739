//! The FMI 3.0 Co-Simulation calling-sequence matrix, through the C ABI: every function of
//! `fmi3Functions.h` in every state an instance can be driven into, against a table
//! transcribed from the standard (FMI 3.0.2, sections 2.3 and 4.2), not from the FMU's own
//! `state_machine.rs`.
//!
//! For each (function, state) a fresh instance is driven into the state through the C API and
//! the function is called with valid arguments:
//! * allowed and offered: the status a correct FMU answers (fmi3OK);
//! * not offered (Model Exchange, Scheduled Execution, Event Mode, Configuration Mode, clocks,
//!   derivatives, per-element dependencies): fmi3Error and a logged "<name>: not supported:
//!   <reason>" in every state of a live instance;
//! * not allowed: fmi3Error and a logged "<name>: illegal call in state <state>".
//!
//! After an fmi3Error the instance is in Terminated (the standard's super state "FMU State
//! Setable": any fmi3Error enters Terminated): fmi3GetFloat64 answers, fmi3DoStep is refused,
//! an FMU state taken before restores it to Step Mode, fmi3Reset brings it back to
//! Instantiated, and a full short run follows. After fmi3Fatal only fmi3FreeInstance works.
//!
//! States: Instantiated (fmi3InstantiateCoSimulation), Initialization Mode
//! (+ fmi3EnterInitializationMode), Step Mode (+ fmi3ExitInitializationMode + one step),
//! Terminated (+ fmi3Terminate), Terminated after an error (Step Mode + an illegal
//! fmi3EnterInitializationMode), fatal (the Probe with `panic_at_step` = 1, then fmi3DoStep).

mod abi3_support;

use abi3_support::*;
use hoverload::core::Model;
use hoverload::models::controller::AltitudeController;
use hoverload::models::plant::QuadrotorPlant;
use hoverload::models::probe::Probe;
use std::ffi::{CStr, c_void};
use std::ptr;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum St {
    Instantiated,
    InitializationMode,
    StepMode,
    Terminated,
    TerminatedByError,
    Fatal,
}

const STATES: [St; 6] = [
    St::Instantiated,
    St::InitializationMode,
    St::StepMode,
    St::Terminated,
    St::TerminatedByError,
    St::Fatal,
];

fn state_name(s: St) -> &'static str {
    match s {
        St::Instantiated => "Instantiated",
        St::InitializationMode => "Initialization Mode",
        St::StepMode => "Step Mode",
        St::Terminated | St::TerminatedByError => "Terminated",
        St::Fatal => "fatal",
    }
}

/// What the standard says a call answers in a state.
#[derive(Debug, PartialEq)]
enum Expect {
    Ok,
    NotSupported,
    Illegal,
}

/// The functions these FMUs do not offer (FMI 3.0.2: Event Mode, clocks, Configuration Mode,
/// derivatives and dependencies per capability flags false; Model Exchange and Scheduled
/// Execution functions of an FMU that has neither interface).
const NOT_OFFERED: [&str; 32] = header::concat(&[
    &["fmi3EnterEventMode", "fmi3GetClock", "fmi3SetClock"],
    header::DEPENDENCIES,
    header::PARTIAL_DERIVATIVES,
    header::CONFIGURATION_MODE,
    header::CLOCK_TIMING,
    &["fmi3EvaluateDiscreteStates", "fmi3UpdateDiscreteStates"],
    header::MODEL_EXCHANGE,
    &["fmi3EnterStepMode", "fmi3GetOutputDerivatives"],
    header::SCHEDULED_EXECUTION,
]);

/// The Model Exchange functions (with fmi3EnterEventMode and fmi3UpdateDiscreteStates): not
/// offered by the controller and the Probe, offered by the plant to its ME instances.
const ME_FUNCTIONS: [&str; 12] = header::concat(&[
    &["fmi3EnterEventMode", "fmi3UpdateDiscreteStates"],
    header::MODEL_EXCHANGE,
]);

use header::{GETTERS, SETTERS, STATE_FUNCTIONS};

/// The standard's answer for `name` in `st` (instance functions only).
fn standard(name: &str, st: St) -> Expect {
    use St::*;
    let live = st != Fatal;
    let allowed = match name {
        "fmi3SetDebugLogging" | "fmi3Reset" => live,
        "fmi3EnterInitializationMode" => st == Instantiated,
        "fmi3ExitInitializationMode" => st == InitializationMode,
        "fmi3Terminate" | "fmi3DoStep" => st == StepMode,
        n if GETTERS.contains(&n) => live,
        n if SETTERS.contains(&n) => matches!(st, Instantiated | InitializationMode | StepMode),
        n if STATE_FUNCTIONS.contains(&n) => live,
        n if NOT_OFFERED.contains(&n) => {
            return if live {
                Expect::NotSupported
            } else {
                Expect::Illegal
            };
        }
        other => panic!("{other} is not in the transcribed table"),
    };
    if allowed { Expect::Ok } else { Expect::Illegal }
}

/// A variable of each FMI 3.0 type the model has, for getters and setters with one value.
struct Vars {
    float64_out: u32,
    float64_in: u32,
    int32: Option<u32>,
    int64: Option<u32>,
    boolean: Option<u32>,
    boolean_in: Option<u32>,
    string: Option<u32>,
}

fn vars<M: Model>() -> Vars {
    use hoverload::core::{Causality, Kind};
    let find = |pred: &dyn Fn(&hoverload::core::Variable<M>) -> bool| {
        M::variables().iter().find(|v| pred(v)).map(|v| v.vr)
    };
    Vars {
        float64_out: find(&|v| {
            matches!(v.kind, Kind::Real { .. }) && v.causality == Causality::Output
        })
        .expect("a Real output"),
        float64_in: find(&|v| {
            matches!(v.kind, Kind::Real { .. }) && v.causality == Causality::Input
        })
        .expect("a Real input"),
        int32: find(&|v| matches!(v.kind, Kind::Integer { .. })),
        int64: find(&|v| matches!(v.kind, Kind::Enumeration { .. })),
        boolean: find(&|v| matches!(v.kind, Kind::Boolean { .. })),
        boolean_in: find(&|v| {
            matches!(v.kind, Kind::Boolean { .. }) && v.causality == Causality::Input
        }),
        string: find(&|v| matches!(v.kind, Kind::String { .. })),
    }
}

/// Call `name` on `inst` with valid arguments; the FMU state `good` (taken in Step Mode) is
/// used by the FMU-state functions that need one.
fn call<M: Model>(inst: &Inst3<'_>, name: &str, good: *mut c_void) -> i32 {
    let f = inst.fmu;
    let c = inst.c;
    let v = vars::<M>();
    let nul = ptr::null_mut::<c_void>();
    // SAFETY (every call below): a live instance (or the documented NULL), arrays of the
    // lengths passed, valid output pointers.
    unsafe {
        match name {
            "fmi3SetDebugLogging" => {
                let cat = c"logEvents".as_ptr();
                f.sym::<SetDebugLoggingFn>(name)(c, true, 1, &cat)
            }
            "fmi3EnterInitializationMode" => inst.enter_init(0.0, None),
            "fmi3ExitInitializationMode" | "fmi3Terminate" | "fmi3Reset" => inst.unit(name),
            "fmi3GetFloat64" => {
                let mut x = [0.0f64];
                f.sym::<GetFn>(name)(c, &v.float64_out, 1, x.as_mut_ptr().cast(), 1)
            }
            "fmi3GetInt32" | "fmi3GetInt64" | "fmi3GetBoolean" | "fmi3GetString" => {
                let vr = match name {
                    "fmi3GetInt32" => v.int32,
                    "fmi3GetInt64" => v.int64,
                    "fmi3GetBoolean" => v.boolean,
                    _ => v.string,
                };
                let mut buf = [0u64; 1];
                match vr {
                    Some(vr) => f.sym::<GetFn>(name)(c, &vr, 1, buf.as_mut_ptr().cast(), 1),
                    None => f.sym::<GetFn>(name)(c, ptr::null(), 0, nul, 0),
                }
            }
            "fmi3GetBinary" => {
                f.sym::<GetBinaryFn>(name)(c, ptr::null(), 0, ptr::null_mut(), nul, 0)
            }
            n if GETTERS.contains(&n) => f.sym::<GetFn>(n)(c, ptr::null(), 0, nul, 0),
            "fmi3SetFloat64" => {
                let x = [0.5f64];
                f.sym::<SetFn>(name)(c, &v.float64_in, 1, x.as_ptr().cast(), 1)
            }
            "fmi3SetBoolean" => match v.boolean_in {
                Some(vr) => f.sym::<SetFn>(name)(c, &vr, 1, [1u8].as_ptr().cast(), 1),
                None => f.sym::<SetFn>(name)(c, ptr::null(), 0, ptr::null(), 0),
            },
            "fmi3SetBinary" => {
                f.sym::<SetBinaryFn>(name)(c, ptr::null(), 0, ptr::null(), ptr::null(), 0)
            }
            n if SETTERS.contains(&n) => f.sym::<SetFn>(n)(c, ptr::null(), 0, ptr::null(), 0),
            "fmi3GetFMUState" => {
                let mut s = ptr::null_mut();
                let st = inst.get_state(&mut s);
                if !s.is_null() {
                    inst.free_state(&mut s);
                }
                st
            }
            "fmi3SetFMUState" => inst.set_state(good),
            "fmi3FreeFMUState" => {
                let mut s = ptr::null_mut();
                inst.free_state(&mut s)
            }
            "fmi3SerializedFMUStateSize" => {
                let mut n = 0usize;
                f.sym::<StateSizeFn>(name)(c, good, &mut n)
            }
            "fmi3SerializeFMUState" => {
                let mut buf = vec![0u8; 65536];
                f.sym::<SerializeFn>(name)(c, good, buf.as_mut_ptr(), buf.len())
            }
            "fmi3DeserializeFMUState" => {
                // The bytes of a state serialized by another instance of the same FMU.
                let other = Inst3::new(f);
                other.to_step_mode();
                let mut s = ptr::null_mut();
                assert_eq!(other.get_state(&mut s), OK);
                let (st, bytes) = other.serialize(s);
                assert_eq!(st, OK);
                other.free_state(&mut s);
                let mut mine = ptr::null_mut();
                let r = inst.deserialize(&bytes, &mut mine);
                if !mine.is_null() {
                    inst.free_state(&mut mine);
                }
                r
            }
            "fmi3DoStep" => {
                // The current time, read as `time` (allowed in every live state; in fatal the
                // read is refused and the step as well).
                let (_, t) = inst.get_f64(&[hoverload::core::time_value_reference::<M>()]);
                inst.do_step(if t[0].is_finite() { t[0] } else { 0.0 }, 1e-3)
                    .0
            }
            // ----- the functions not offered, with valid arguments
            "fmi3EnterEventMode"
            | "fmi3EnterConfigurationMode"
            | "fmi3ExitConfigurationMode"
            | "fmi3EvaluateDiscreteStates"
            | "fmi3EnterContinuousTimeMode"
            | "fmi3EnterStepMode" => inst.unit(name),
            "fmi3GetClock"
            | "fmi3SetClock"
            | "fmi3GetShiftDecimal"
            | "fmi3SetIntervalDecimal"
            | "fmi3SetShiftDecimal" => f.sym::<VrArrayFn>(name)(c, ptr::null(), 0, nul),
            "fmi3GetIntervalDecimal"
            | "fmi3GetShiftFraction"
            | "fmi3SetIntervalFraction"
            | "fmi3SetShiftFraction" => f.sym::<VrArray2Fn>(name)(c, ptr::null(), 0, nul, nul),
            "fmi3GetIntervalFraction" => {
                f.sym::<VrArray3Fn>(name)(c, ptr::null(), 0, nul, nul, nul)
            }
            "fmi3GetNumberOfVariableDependencies" => {
                let mut n = 0usize;
                f.sym::<NumberOfDepsFn>(name)(c, v.float64_out, &mut n)
            }
            "fmi3GetVariableDependencies" => f.sym::<DepsFn>(name)(
                c,
                v.float64_out,
                ptr::null_mut(),
                ptr::null_mut(),
                ptr::null_mut(),
                ptr::null_mut(),
                0,
            ),
            "fmi3GetDirectionalDerivative" | "fmi3GetAdjointDerivative" => {
                let mut out = [0.0];
                f.sym::<DerivativeFn>(name)(
                    c,
                    &v.float64_out,
                    1,
                    &v.float64_in,
                    1,
                    [1.0].as_ptr(),
                    1,
                    out.as_mut_ptr(),
                    1,
                )
            }
            "fmi3UpdateDiscreteStates" => {
                let (mut a, mut b, mut d, mut e, mut g, mut t) =
                    (false, false, false, false, false, 0.0);
                f.sym::<UpdateDiscreteStatesFn>(name)(
                    c, &mut a, &mut b, &mut d, &mut e, &mut g, &mut t,
                )
            }
            "fmi3CompletedIntegratorStep" => {
                let (mut a, mut b) = (false, false);
                f.sym::<CompletedIntegratorStepFn>(name)(c, true, &mut a, &mut b)
            }
            "fmi3SetTime" => f.sym::<SetTimeFn>(name)(c, 0.0),
            "fmi3SetContinuousStates"
            | "fmi3GetContinuousStateDerivatives"
            | "fmi3GetEventIndicators"
            | "fmi3GetContinuousStates"
            | "fmi3GetNominalsOfContinuousStates" => f.sym::<ArrayFn>(name)(c, ptr::null_mut(), 0),
            "fmi3GetNumberOfEventIndicators" | "fmi3GetNumberOfContinuousStates" => {
                let mut n = 0usize;
                f.sym::<CountFn>(name)(c, &mut n)
            }
            "fmi3GetOutputDerivatives" => {
                let mut out = [0.0];
                f.sym::<OutputDerivativesFn>(name)(
                    c,
                    &v.float64_out,
                    1,
                    [1].as_ptr(),
                    out.as_mut_ptr(),
                    1,
                )
            }
            "fmi3ActivateModelPartition" => f.sym::<ActivateFn>(name)(c, 0, 0.0),
            other => panic!("no valid call of {other}"),
        }
    }
}

/// Drive a fresh instance into `st`; returns it with an FMU state taken in Step Mode.
fn drive(fmu: &Fmu3, st: St) -> (Inst3<'_>, *mut c_void) {
    let inst = Inst3::new(fmu);
    let mut good = ptr::null_mut();
    if st == St::Fatal {
        assert_eq!(inst.set_i32(&[vr_of::<Probe>("panic_at_step")], &[1]), OK);
    }
    if st != St::Instantiated {
        assert_eq!(inst.enter_init(0.0, None), OK, "{}", inst.log_dump());
    }
    if matches!(
        st,
        St::StepMode | St::Terminated | St::TerminatedByError | St::Fatal
    ) {
        assert_eq!(inst.exit_init(), OK, "{}", inst.log_dump());
        assert_eq!(inst.get_state(&mut good), OK);
        let (s, _, _) = inst.do_step(0.0, 1e-3);
        if st == St::Fatal {
            assert_eq!(s, FATAL, "the forced panic: {}", inst.log_dump());
        } else {
            assert_eq!(s, OK, "{}", inst.log_dump());
        }
    } else {
        // An FMU state of the same FMU taken in Step Mode by another instance: the
        // FMU-state functions need one in every state.
        let other = Inst3::new(fmu);
        other.to_step_mode();
        let mut s = ptr::null_mut();
        assert_eq!(other.get_state(&mut s), OK);
        let (st2, bytes) = other.serialize(s);
        assert_eq!(st2, OK);
        other.free_state(&mut s);
        assert_eq!(
            inst.deserialize(&bytes, &mut good),
            OK,
            "{}",
            inst.log_dump()
        );
    }
    match st {
        St::Terminated => assert_eq!(inst.unit("fmi3Terminate"), OK),
        St::TerminatedByError => {
            assert_eq!(inst.enter_init(0.0, None), ERROR);
            assert!(inst.log_contains("illegal call in state Step Mode"));
        }
        _ => {}
    }
    inst.clear_log();
    (inst, good)
}

/// Every function of the list in every state of `states`.
fn matrix<M: Model>(fmu: &Fmu3, states: &[St]) {
    let mut checked = 0;
    for name in header::HEADER {
        if name == "fmi3GetVersion" || header::INSTANTIATION.contains(&name) {
            continue; // no instance: `functions_without_an_instance`
        }
        for &st in states {
            let label = format!("{}: {name} in {st:?}", fmu.name);
            let (inst, good) = drive(fmu, st);
            let status = call::<M>(&inst, name, good);
            let log = inst.log_dump();
            match standard(name, st) {
                Expect::Ok => {
                    assert_eq!(status, OK, "{label}: {log}");
                    assert!(!log.contains("illegal call"), "{label}: {log}");
                }
                Expect::NotSupported
                    if fmu.name == "QuadrotorPlant" && ME_FUNCTIONS.contains(&name) =>
                {
                    // The plant offers Model Exchange: a Co-Simulation instance refuses its
                    // functions by the ME state table (none of its states is Event or
                    // Continuous-Time Mode) or, in a state both interfaces share, by its
                    // interface type (tests/me_hardening.rs has the ME matrix).
                    assert_eq!(status, ERROR, "{label}: {log}");
                    assert!(
                        log.contains(&format!("{name}: illegal call in state "))
                            || log.contains(&format!(
                                "{name}: this instance was instantiated for Co-Simulation, not Model Exchange"
                            )),
                        "{label}: {log}"
                    );
                }
                Expect::NotSupported => {
                    assert_eq!(status, ERROR, "{label}: {log}");
                    assert!(
                        log.contains(&format!("{name}: not supported: ")),
                        "{label}: {log}"
                    );
                }
                Expect::Illegal => {
                    assert_eq!(status, ERROR, "{label}: {log}");
                    let want = format!("{name}: illegal call in state {}", state_name(st));
                    assert!(
                        log.contains(&want),
                        "{label}: expected \"{want}\" in\n{log}"
                    );
                }
            }
            if status == ERROR {
                after_error::<M>(&inst, good, st, &label);
            }
            if !good.is_null() && st != St::Fatal {
                let mut g = good;
                let _ = inst.free_state(&mut g);
            }
            checked += 1;
        }
    }
    assert!(checked >= 70 * states.len(), "{checked} cases");
}

/// After an fmi3Error: Terminated (getters answer, stepping is refused), an FMU state taken
/// before restores Step Mode, fmi3Reset and a new run work. After fmi3Fatal only freeing does.
fn after_error<M: Model>(inst: &Inst3<'_>, good: *mut c_void, st: St, label: &str) {
    let out = vars::<M>().float64_out;
    if st == St::Fatal {
        assert_eq!(inst.get_f64(&[out]).0, ERROR, "{label}: fatal stays fatal");
        assert_eq!(inst.unit("fmi3Reset"), ERROR, "{label}");
        return;
    }
    assert_eq!(
        inst.get_f64(&[out]).0,
        OK,
        "{label}: Terminated answers getters"
    );
    assert_eq!(
        inst.do_step(0.0, 1e-3).0,
        ERROR,
        "{label}: Terminated refuses steps"
    );
    assert_eq!(inst.set_state(good), OK, "{label}: {}", inst.log_dump());
    let t = inst.real(hoverload::core::time_value_reference::<M>());
    assert_eq!(
        inst.do_step(t, 1e-3).0,
        OK,
        "{label}: restored to Step Mode: {}",
        inst.log_dump()
    );
    assert_eq!(inst.unit("fmi3Reset"), OK, "{label}");
    inst.to_step_mode();
    assert_eq!(inst.do_step(0.0, 1e-3).0, OK, "{label}: a run after reset");
}

const LIVE: [St; 5] = [
    St::Instantiated,
    St::InitializationMode,
    St::StepMode,
    St::Terminated,
    St::TerminatedByError,
];

#[test]
fn call_sequence_matrix_controller() {
    matrix::<AltitudeController>(controller(), &LIVE);
}

#[test]
fn call_sequence_matrix_plant() {
    matrix::<QuadrotorPlant>(plant(), &LIVE);
}

#[test]
fn call_sequence_matrix_probe_with_fatal() {
    matrix::<Probe>(probe(), &STATES);
}

/// The plant: fmi3InstantiateScheduledExecution still refuses (Co-Simulation and Model Exchange).
fn continue_with_se(fmu: &Fmu3, log: &LogBuf, env: *mut c_void, token: &std::ffi::CString) {
    let se: InstantiateSeFn = fmu.sym("fmi3InstantiateScheduledExecution");
    // SAFETY: valid strings and callback.
    let c = unsafe {
        se(
            c"x".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            true,
            env,
            Some(logger),
            ptr::null(),
            ptr::null(),
            ptr::null(),
        )
    };
    assert!(c.is_null());
    assert!(
        log.lock().unwrap()[0]
            .2
            .starts_with("fmi3InstantiateScheduledExecution: ")
    );
}

#[test]
fn functions_without_an_instance() {
    for fmu in [controller(), plant(), probe()] {
        for name in header::HEADER {
            assert!(fmu.has(name), "{} does not export {name}", fmu.name);
        }
        let v: VersionFn = fmu.sym("fmi3GetVersion");
        // SAFETY: a static C string.
        assert_eq!(unsafe { CStr::from_ptr(v()) }, c"3.0");
        let log: Box<LogBuf> = Box::default();
        let env = (&*log as *const LogBuf).cast_mut().cast();
        let me: InstantiateMeFn = fmu.sym("fmi3InstantiateModelExchange");
        let se: InstantiateSeFn = fmu.sym("fmi3InstantiateScheduledExecution");
        let token = std::ffi::CString::new(fmu.guid).unwrap();
        // SAFETY: valid strings and callback; both return NULL, but the plant's ME instance.
        unsafe {
            let c = me(
                c"x".as_ptr(),
                token.as_ptr(),
                ptr::null(),
                false,
                true,
                env,
                Some(logger),
            );
            if fmu.name == "QuadrotorPlant" {
                assert!(!c.is_null(), "the plant offers Model Exchange");
                let free: FreeFn = fmu.sym("fmi3FreeInstance");
                free(c);
                log.lock().unwrap().clear();
                continue_with_se(fmu, &log, env, &token);
                continue;
            }
            assert!(c.is_null());
            assert!(
                se(
                    c"x".as_ptr(),
                    token.as_ptr(),
                    ptr::null(),
                    false,
                    true,
                    env,
                    Some(logger),
                    ptr::null(),
                    ptr::null(),
                    ptr::null()
                )
                .is_null()
            );
        }
        let msgs: Vec<String> = log.lock().unwrap().iter().map(|r| r.2.clone()).collect();
        assert!(
            msgs[0].starts_with(
                "fmi3InstantiateModelExchange: this FMU implements Co-Simulation only"
            ),
            "{msgs:?}"
        );
        assert!(
            msgs[1].starts_with(
                "fmi3InstantiateScheduledExecution: this FMU does not implement Scheduled Execution"
            ),
            "{msgs:?}"
        );
        let free: FreeFn = fmu.sym("fmi3FreeInstance");
        // SAFETY: NULL is ignored, as the standard says.
        unsafe { free(ptr::null_mut()) };
    }
}
