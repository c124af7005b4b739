//! Bad arguments through the C ABI, for the controller and the plant (and the Probe where only
//! it has the variable type): every refusal is checked for its status and for the reason the
//! FMU gives (in its logger, or on stderr where no logger can be reached).
//!
//! Build the libraries first:
//! `cargo build --release -p altitude-controller-fmu -p probe-fmu -p quadrotor-plant-fmu`.

mod abi_support;

use abi_support::closed_loop::{cvr, pvr};
use abi_support::*;
use hoverload::core::Model;
use hoverload::models::controller::AltitudeController;
use hoverload::models::plant::QuadrotorPlant;
use hoverload::models::probe::Probe;
use std::ffi::{CString, c_char};
use std::ptr;

const H: f64 = 1e-3;

/// A call on an instance returning its status.
type Call = Box<dyn Fn(&Instance) -> i32>;

/// The two shipped FMUs with the value references the tests use.
struct Fmus {
    name: &'static str,
    fmu: fn() -> &'static Fmu,
    guid: &'static str,
    other_guid: &'static str,
    input: u32,
    output: u32,
    tunable: u32,
    /// A fixed Real parameter, a value inside its range and a different one.
    fixed: (u32, f64, f64),
    boolean: u32,
}

fn both() -> [Fmus; 2] {
    [
        Fmus {
            name: "AltitudeController",
            fmu: controller,
            guid: AltitudeController::INFO.guid,
            other_guid: QuadrotorPlant::INFO.guid,
            input: cvr::Z,
            output: cvr::THRUST,
            tunable: cvr::K1,
            fixed: (cvr::M_HAT_START, 2.0, 3.0),
            boolean: cvr::SATURATED,
        },
        Fmus {
            name: "QuadrotorPlant",
            fmu: plant,
            guid: QuadrotorPlant::INFO.guid,
            other_guid: AltitudeController::INFO.guid,
            input: pvr::THRUST,
            output: pvr::Z,
            tunable: pvr::KD_Z,
            fixed: (pvr::M_START, 2.0, 3.0),
            boolean: pvr::GROUND,
        },
    ]
}

fn fresh(f: &Fmus, label: &str) -> Instance {
    (f.fmu)().instantiate(label, f.guid)
}

fn in_init(f: &Fmus, label: &str) -> Instance {
    let i = fresh(f, label);
    assert_eq!(i.setup_experiment(0.0, None), OK);
    assert_eq!(i.enter_init(), OK);
    i
}

fn initialized(f: &Fmus, label: &str) -> Instance {
    let i = in_init(f, label);
    assert_eq!(i.exit_init(), OK, "{}", i.log_dump());
    i
}

/// The call returned `status` and one log entry of that status contains `reason`.
#[track_caller]
fn refused(inst: &Instance, what: &str, status: i32, want: i32, reason: &str) {
    assert_eq!(
        status,
        want,
        "{what}: status {status}, want {want}; log:\n{}",
        inst.log_dump()
    );
    let cat = match want {
        ERROR => "logStatusError",
        DISCARD => "logStatusDiscard",
        WARNING => "logStatusWarning",
        _ => "logEvents",
    };
    assert!(
        inst.log()
            .iter()
            .any(|e| e.status == want && e.category == cat && e.message.contains(reason)),
        "{what}: no {cat} message containing {reason:?}; log:\n{}",
        inst.log_dump()
    );
}

// ----- NULL component ------------------------------------------------------------------------------

/// Every instance function with a NULL component: fmi2Error (fmi2FreeInstance: nothing) and
/// the reason on stderr (no logger can be reached without an instance).
#[test]
fn null_component_is_refused_by_every_function_with_a_reason() {
    for f in both() {
        let fmu = (f.fmu)();
        let c: fmi2Component = ptr::null_mut();
        let (vr, mut real, mut int) = ([0u32], [0.0f64], [0i32]);
        let mut string: [fmi2String; 1] = [ptr::null()];
        let strings: [fmi2String; 1] = [c"x".as_ptr()];
        let cats: [fmi2String; 1] = [c"logEvents".as_ptr()];
        let mut state: fmi2FMUstate = ptr::null_mut();
        let mut size = 0usize;
        let bytes = [0 as fmi2Byte; 64];
        let (mut status, order) = (0, [1]);
        let mut text: fmi2String = ptr::null();
        let (results, err) = capture_stderr(|| {
            // SAFETY: every pointer argument is valid; only the component is NULL.
            unsafe {
                (fmu.fmi2FreeInstance)(c);
                vec![
                    (
                        "fmi2SetDebugLogging",
                        (fmu.fmi2SetDebugLogging)(c, 1, 1, cats.as_ptr()),
                    ),
                    (
                        "fmi2SetupExperiment",
                        (fmu.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0),
                    ),
                    (
                        "fmi2EnterInitializationMode",
                        (fmu.fmi2EnterInitializationMode)(c),
                    ),
                    (
                        "fmi2ExitInitializationMode",
                        (fmu.fmi2ExitInitializationMode)(c),
                    ),
                    ("fmi2Terminate", (fmu.fmi2Terminate)(c)),
                    ("fmi2Reset", (fmu.fmi2Reset)(c)),
                    (
                        "fmi2GetReal",
                        (fmu.fmi2GetReal)(c, vr.as_ptr(), 1, real.as_mut_ptr()),
                    ),
                    (
                        "fmi2GetInteger",
                        (fmu.fmi2GetInteger)(c, vr.as_ptr(), 1, int.as_mut_ptr()),
                    ),
                    (
                        "fmi2GetBoolean",
                        (fmu.fmi2GetBoolean)(c, vr.as_ptr(), 1, int.as_mut_ptr()),
                    ),
                    (
                        "fmi2GetString",
                        (fmu.fmi2GetString)(c, vr.as_ptr(), 1, string.as_mut_ptr()),
                    ),
                    (
                        "fmi2SetReal",
                        (fmu.fmi2SetReal)(c, vr.as_ptr(), 1, real.as_ptr()),
                    ),
                    (
                        "fmi2SetInteger",
                        (fmu.fmi2SetInteger)(c, vr.as_ptr(), 1, int.as_ptr()),
                    ),
                    (
                        "fmi2SetBoolean",
                        (fmu.fmi2SetBoolean)(c, vr.as_ptr(), 1, int.as_ptr()),
                    ),
                    (
                        "fmi2SetString",
                        (fmu.fmi2SetString)(c, vr.as_ptr(), 1, strings.as_ptr()),
                    ),
                    ("fmi2GetFMUstate", (fmu.fmi2GetFMUstate)(c, &mut state)),
                    ("fmi2SetFMUstate", (fmu.fmi2SetFMUstate)(c, state)),
                    ("fmi2FreeFMUstate", (fmu.fmi2FreeFMUstate)(c, &mut state)),
                    (
                        "fmi2SerializedFMUstateSize",
                        (fmu.fmi2SerializedFMUstateSize)(c, state, &mut size),
                    ),
                    (
                        "fmi2SerializeFMUstate",
                        (fmu.fmi2SerializeFMUstate)(c, state, bytes.as_ptr().cast_mut(), 64),
                    ),
                    (
                        "fmi2DeSerializeFMUstate",
                        (fmu.fmi2DeSerializeFMUstate)(c, bytes.as_ptr(), 64, &mut state),
                    ),
                    (
                        "fmi2GetDirectionalDerivative",
                        (fmu.fmi2GetDirectionalDerivative)(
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
                        (fmu.fmi2SetRealInputDerivatives)(
                            c,
                            vr.as_ptr(),
                            1,
                            order.as_ptr(),
                            real.as_ptr(),
                        ),
                    ),
                    (
                        "fmi2GetRealOutputDerivatives",
                        (fmu.fmi2GetRealOutputDerivatives)(
                            c,
                            vr.as_ptr(),
                            1,
                            order.as_ptr(),
                            real.as_mut_ptr(),
                        ),
                    ),
                    ("fmi2DoStep", (fmu.fmi2DoStep)(c, 0.0, H, 1)),
                    ("fmi2CancelStep", (fmu.fmi2CancelStep)(c)),
                    ("fmi2GetStatus", (fmu.fmi2GetStatus)(c, 0, &mut status)),
                    (
                        "fmi2GetRealStatus",
                        (fmu.fmi2GetRealStatus)(c, 2, real.as_mut_ptr()),
                    ),
                    (
                        "fmi2GetIntegerStatus",
                        (fmu.fmi2GetIntegerStatus)(c, 0, int.as_mut_ptr()),
                    ),
                    (
                        "fmi2GetBooleanStatus",
                        (fmu.fmi2GetBooleanStatus)(c, 3, int.as_mut_ptr()),
                    ),
                    (
                        "fmi2GetStringStatus",
                        (fmu.fmi2GetStringStatus)(c, 1, &mut text),
                    ),
                ]
            }
        });
        assert_eq!(results.len(), 30);
        for (name, st) in results {
            assert_eq!(st, ERROR, "{}: {name}(NULL) returned {st}", f.name);
            let want = format!("{}: {name}: NULL or invalid fmi2Component", f.name);
            assert!(
                err.contains(&want),
                "{}: no {want:?} on stderr:\n{err}",
                f.name
            );
        }
        assert!(state.is_null(), "a state was created for a NULL component");
    }
}

// ----- NULL arrays, unknown and mistyped value references --------------------------------------------

/// One refused call on a fresh instance in initialization mode: status, reason, and the
/// instance recovers with fmi2Reset.
fn one(f: &Fmus, what: &str, want: i32, reason: &str, call: impl FnOnce(&Instance) -> i32) {
    let inst = in_init(f, what);
    inst.clear_log();
    let st = call(&inst);
    refused(&inst, &format!("{}: {what}", f.name), st, want, reason);
    assert_eq!(inst.reset(), OK, "{}: fmi2Reset after {what}", f.name);
}

#[test]
fn null_arrays_with_nvr_are_refused_and_named() {
    for f in both() {
        let vr = [f.input];
        let (mut r, mut i) = ([0.0], [0]);
        let mut s: [fmi2String; 1] = [ptr::null()];
        let strs: [fmi2String; 1] = [c"x".as_ptr()];
        let nv: *const u32 = ptr::null();
        let (r, i, s) = (r.as_mut_ptr(), i.as_mut_ptr(), s.as_mut_ptr());
        // SAFETY (all closures): the non-NULL pointers are valid for one element.
        unsafe {
            let fu = (f.fmu)();
            let cases: Vec<(&str, &str, Call)> = vec![
                (
                    "GetReal vr",
                    "fmi2GetReal: vr[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2GetReal)(x.c, nv, 1, r)),
                ),
                (
                    "GetReal value",
                    "fmi2GetReal: value[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2GetReal)(x.c, vr.as_ptr(), 1, ptr::null_mut())),
                ),
                (
                    "GetInteger vr",
                    "fmi2GetInteger: vr[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2GetInteger)(x.c, nv, 1, i)),
                ),
                (
                    "GetInteger value",
                    "fmi2GetInteger: value[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2GetInteger)(x.c, vr.as_ptr(), 1, ptr::null_mut())),
                ),
                (
                    "GetBoolean vr",
                    "fmi2GetBoolean: vr[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2GetBoolean)(x.c, nv, 1, i)),
                ),
                (
                    "GetBoolean value",
                    "fmi2GetBoolean: value[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2GetBoolean)(x.c, vr.as_ptr(), 1, ptr::null_mut())),
                ),
                (
                    "GetString vr",
                    "fmi2GetString: vr[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2GetString)(x.c, nv, 1, s)),
                ),
                (
                    "GetString value",
                    "fmi2GetString: value[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2GetString)(x.c, vr.as_ptr(), 1, ptr::null_mut())),
                ),
                (
                    "SetReal vr",
                    "fmi2SetReal: vr[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2SetReal)(x.c, nv, 1, [1.0].as_ptr())),
                ),
                (
                    "SetReal value",
                    "fmi2SetReal: value[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2SetReal)(x.c, vr.as_ptr(), 1, ptr::null())),
                ),
                (
                    "SetInteger vr",
                    "fmi2SetInteger: vr[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2SetInteger)(x.c, nv, 1, [1].as_ptr())),
                ),
                (
                    "SetInteger value",
                    "fmi2SetInteger: value[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2SetInteger)(x.c, vr.as_ptr(), 1, ptr::null())),
                ),
                (
                    "SetBoolean vr",
                    "fmi2SetBoolean: vr[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2SetBoolean)(x.c, nv, 1, [1].as_ptr())),
                ),
                (
                    "SetBoolean value",
                    "fmi2SetBoolean: value[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2SetBoolean)(x.c, vr.as_ptr(), 1, ptr::null())),
                ),
                (
                    "SetString vr",
                    "fmi2SetString: vr[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2SetString)(x.c, nv, 1, strs.as_ptr())),
                ),
                (
                    "SetString value",
                    "fmi2SetString: value[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2SetString)(x.c, vr.as_ptr(), 1, ptr::null())),
                ),
                (
                    "SetString NULL string",
                    "fmi2SetString: a value[] string is NULL",
                    Box::new(move |x| {
                        (fu.fmi2SetString)(x.c, vr.as_ptr(), 1, [ptr::null()].as_ptr())
                    }),
                ),
                (
                    "SetDebugLogging categories",
                    "fmi2SetDebugLogging: categories[] is NULL but nvr = 1",
                    Box::new(move |x| (fu.fmi2SetDebugLogging)(x.c, 1, 1, ptr::null())),
                ),
                (
                    "SetDebugLogging NULL name",
                    "fmi2SetDebugLogging: a category name is NULL",
                    Box::new(move |x| (fu.fmi2SetDebugLogging)(x.c, 1, 1, [ptr::null()].as_ptr())),
                ),
                (
                    "GetFMUstate NULL",
                    "fmi2GetFMUstate: FMUstate* is NULL",
                    Box::new(move |x| (fu.fmi2GetFMUstate)(x.c, ptr::null_mut())),
                ),
                (
                    "SetFMUstate NULL",
                    "fmi2SetFMUstate: FMUstate is NULL, freed, or does not belong to this FMU",
                    Box::new(move |x| (fu.fmi2SetFMUstate)(x.c, ptr::null_mut())),
                ),
                (
                    "FreeFMUstate NULL",
                    "fmi2FreeFMUstate: FMUstate* is NULL",
                    Box::new(move |x| (fu.fmi2FreeFMUstate)(x.c, ptr::null_mut())),
                ),
                (
                    "SerializedFMUstateSize NULL size",
                    "fmi2SerializedFMUstateSize: size* is NULL",
                    Box::new(move |x| {
                        let mut st = ptr::null_mut();
                        assert_eq!(x.get_fmu_state(&mut st), OK);
                        (fu.fmi2SerializedFMUstateSize)(x.c, st, ptr::null_mut())
                    }),
                ),
                (
                    "SerializeFMUstate NULL buffer",
                    "fmi2SerializeFMUstate: serializedState[] is NULL but nvr = ",
                    Box::new(move |x| {
                        let mut st = ptr::null_mut();
                        assert_eq!(x.get_fmu_state(&mut st), OK);
                        (fu.fmi2SerializeFMUstate)(x.c, st, ptr::null_mut(), 100_000)
                    }),
                ),
                (
                    "DeSerializeFMUstate NULL data",
                    "fmi2DeSerializeFMUstate: serializedState[] is NULL but nvr = 64",
                    Box::new(move |x| {
                        let mut st = ptr::null_mut();
                        (fu.fmi2DeSerializeFMUstate)(x.c, ptr::null(), 64, &mut st)
                    }),
                ),
                (
                    "DeSerializeFMUstate NULL state",
                    "fmi2DeSerializeFMUstate: FMUstate* is NULL",
                    Box::new(move |x| {
                        let b = [0 as fmi2Byte; 64];
                        (fu.fmi2DeSerializeFMUstate)(x.c, b.as_ptr(), 64, ptr::null_mut())
                    }),
                ),
            ];
            for (what, reason, call) in cases {
                one(&f, what, ERROR, reason, call);
            }
        }
        // The status functions (after initialization): NULL value pointers.
        let inst = initialized(&f, "status_null");
        // SAFETY: NULL out pointers are what is being tested.
        let st =
            unsafe { (inst.fmu.fmi2GetRealStatus)(inst.c, LAST_SUCCESSFUL_TIME, ptr::null_mut()) };
        refused(
            &inst,
            "GetRealStatus NULL",
            st,
            ERROR,
            "fmi2GetRealStatus: value* is NULL",
        );
        let inst = initialized(&f, "status_null");
        // SAFETY: as above.
        let st = unsafe { (inst.fmu.fmi2GetBooleanStatus)(inst.c, TERMINATED, ptr::null_mut()) };
        refused(
            &inst,
            "GetBooleanStatus NULL",
            st,
            ERROR,
            "fmi2GetBooleanStatus: value* is NULL",
        );
        // FreeFMUstate of a NULL handle is a no-op (as free(NULL)).
        let inst = initialized(&f, "free_null_handle");
        let mut none: fmi2FMUstate = ptr::null_mut();
        assert_eq!(inst.free_fmu_state(&mut none), OK);
    }
}

#[test]
fn unknown_and_mistyped_value_references() {
    for f in both() {
        let n = if f.name == "AltitudeController" {
            cvr::NAMES.len() as u32
        } else {
            QuadrotorPlant::variables().len() as u32
        };
        for vr in [n, 999, u32::MAX] {
            let want = format!("unknown value reference {vr} (this model has 0..{n})");
            one(
                &f,
                "GetReal unknown",
                ERROR,
                &format!("fmi2GetReal: {want}"),
                |x| x.get_real(&[vr]).0,
            );
            one(
                &f,
                "SetReal unknown",
                ERROR,
                &format!("fmi2SetReal: {want}"),
                |x| x.set_real(&[vr], &[1.0]),
            );
            one(
                &f,
                "GetInteger unknown",
                ERROR,
                &format!("fmi2GetInteger: {want}"),
                |x| x.get_integer(&[vr]).0,
            );
            one(
                &f,
                "SetBoolean unknown",
                ERROR,
                &format!("fmi2SetBoolean: {want}"),
                |x| x.set_boolean(&[vr], &[true]),
            );
            one(
                &f,
                "GetString unknown",
                ERROR,
                &format!("fmi2GetString: {want}"),
                |x| x.get_string(&[vr]).0,
            );
        }
        // A Real through the Integer, Boolean and String functions, a Boolean through Real.
        let inp = f.input;
        one(
            &f,
            "GetInteger of a Real",
            ERROR,
            "is of type Real, not Integer",
            |x| x.get_integer(&[inp]).0,
        );
        one(
            &f,
            "SetInteger of a Real",
            ERROR,
            "is of type Real, not Integer",
            |x| x.set_integer(&[inp], &[1]),
        );
        one(
            &f,
            "GetBoolean of a Real",
            ERROR,
            "is of type Real, not Boolean",
            |x| x.get_boolean(&[inp]).0,
        );
        one(
            &f,
            "SetBoolean of a Real",
            ERROR,
            "is of type Real, not Boolean",
            |x| x.set_boolean(&[inp], &[true]),
        );
        one(
            &f,
            "SetString of a Real",
            ERROR,
            "is of type Real, not String",
            |x| x.set_string(&[inp], &["1"]),
        );
        let b = f.boolean;
        one(
            &f,
            "GetReal of a Boolean",
            ERROR,
            "is of type Boolean, not Real",
            |x| x.get_real(&[b]).0,
        );
        // A valid entry before the bad one: nothing is applied (all or nothing).
        let inst = in_init(&f, "all_or_nothing");
        assert_eq!(inst.set_real(&[inp], &[0.25]), OK);
        assert_eq!(inst.set_real(&[inp, 999], &[0.5, 1.0]), ERROR);
        assert_eq!(inst.real(inp), 0.25, "{}: partially applied", f.name);
        // Setting an output.
        let out = f.output;
        one(
            &f,
            "SetReal of an output",
            ERROR,
            "is not an input or a parameter",
            |x| x.set_real(&[out], &[1.0]),
        );
    }
}

// ----- huge nvr ------------------------------------------------------------------------------------

/// nvr = usize::MAX or isize::MAX/8 + 1 with valid one-element arrays: refused with fmi2Error
/// before anything is read or written. The arrays are the first element of larger buffers
/// filled with valid value references and sentinels: an FMU that reads past element 0 finds
/// valid entries and goes on (and a getter writes into the sentinels), so reading shows as a
/// wrong reason or a changed sentinel.
#[test]
fn huge_nvr_is_refused_without_touching_memory() {
    for f in both() {
        let (int_vr, bool_vr) = if f.name == "AltitudeController" {
            (cvr::LAW, cvr::SATURATED)
        } else {
            (pvr::Z, pvr::GROUND) // the plant has no Integer: the type error would come after reading
        };
        for n in [usize::MAX, isize::MAX as usize / 8 + 1] {
            let reason = format!("nvr = {n} is larger than any array can be");
            let fu = (f.fmu)();
            let check = |what: &str, call: &dyn Fn(&Instance) -> i32| {
                let inst = in_init(&f, what);
                inst.clear_log();
                let st = call(&inst);
                refused(
                    &inst,
                    &format!("{}: {what} n = {n}", f.name),
                    st,
                    ERROR,
                    &reason,
                );
            };
            let reals = [f.input; 4];
            let ints = [int_vr; 4];
            let bools = [bool_vr; 4];
            check("GetReal", &|x| {
                let mut v = [7.5f64; 4];
                // SAFETY: one valid element; the FMU must not read or write beyond it.
                let st = unsafe { (fu.fmi2GetReal)(x.c, reals.as_ptr(), n, v.as_mut_ptr()) };
                assert_eq!(v, [7.5; 4], "GetReal wrote into the buffer");
                st
            });
            check("SetReal", &|x| {
                let v = [1.0f64; 4];
                // SAFETY: as above.
                unsafe { (fu.fmi2SetReal)(x.c, reals.as_ptr(), n, v.as_ptr()) }
            });
            check("GetInteger", &|x| {
                let mut v = [-7i32; 4];
                // SAFETY: as above.
                let st = unsafe { (fu.fmi2GetInteger)(x.c, ints.as_ptr(), n, v.as_mut_ptr()) };
                assert_eq!(v, [-7; 4], "GetInteger wrote into the buffer");
                st
            });
            check("SetInteger", &|x| {
                let v = [1i32; 4];
                // SAFETY: as above.
                unsafe { (fu.fmi2SetInteger)(x.c, ints.as_ptr(), n, v.as_ptr()) }
            });
            check("GetBoolean", &|x| {
                let mut v = [-7i32; 4];
                // SAFETY: as above.
                let st = unsafe { (fu.fmi2GetBoolean)(x.c, bools.as_ptr(), n, v.as_mut_ptr()) };
                assert_eq!(v, [-7; 4], "GetBoolean wrote into the buffer");
                st
            });
            check("SetBoolean", &|x| {
                let v = [1i32; 4];
                // SAFETY: as above.
                unsafe { (fu.fmi2SetBoolean)(x.c, bools.as_ptr(), n, v.as_ptr()) }
            });
            check("GetString", &|x| {
                let mut v: [fmi2String; 4] = [ptr::null(); 4];
                // SAFETY: as above.
                let st = unsafe { (fu.fmi2GetString)(x.c, reals.as_ptr(), n, v.as_mut_ptr()) };
                assert!(
                    v.iter().all(|p| p.is_null()),
                    "GetString wrote into the buffer"
                );
                st
            });
            check("SetString", &|x| {
                let v: [fmi2String; 4] = [c"x".as_ptr(); 4];
                // SAFETY: as above.
                unsafe { (fu.fmi2SetString)(x.c, reals.as_ptr(), n, v.as_ptr()) }
            });
            check("SetDebugLogging", &|x| {
                let v: [fmi2String; 4] = [c"logEvents".as_ptr(); 4];
                // SAFETY: as above.
                unsafe { (fu.fmi2SetDebugLogging)(x.c, 1, n, v.as_ptr()) }
            });
            check("DeSerializeFMUstate", &|x| {
                let b = [0 as fmi2Byte; 64];
                let mut st = ptr::null_mut();
                // SAFETY: as above.
                let r = unsafe { (fu.fmi2DeSerializeFMUstate)(x.c, b.as_ptr(), n, &mut st) };
                assert!(st.is_null(), "a state was created");
                r
            });
            check("SerializeFMUstate", &|x| {
                let mut st = ptr::null_mut();
                assert_eq!(x.get_fmu_state(&mut st), OK);
                let mut size = 0;
                // SAFETY: valid pointers.
                assert_eq!(
                    unsafe { (fu.fmi2SerializedFMUstateSize)(x.c, st, &mut size) },
                    OK
                );
                // A buffer of exactly the needed size, declared as n bytes long.
                let mut buf = vec![0x5a as fmi2Byte; size];
                // SAFETY: as above.
                let r = unsafe { (fu.fmi2SerializeFMUstate)(x.c, st, buf.as_mut_ptr(), n) };
                assert!(buf.iter().all(|&b| b == 0x5a), "SerializeFMUstate wrote");
                r
            });
        }
    }
}

// ----- values: NaN/Inf, ranges, enumerations, fixed parameters ----------------------------------------

#[test]
fn non_finite_reals_are_discarded_and_the_value_kept() {
    for f in both() {
        for phase in ["initializationMode", "stepComplete"] {
            let inst = if phase == "stepComplete" {
                initialized(&f, "nan")
            } else {
                in_init(&f, "nan")
            };
            assert_eq!(
                inst.set_real(&[f.input, f.tunable], &[0.75, 0.5]),
                OK,
                "{}",
                inst.log_dump()
            );
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                for vr in [f.input, f.tunable] {
                    inst.clear_log();
                    let st = inst.set_real(&[vr], &[bad]);
                    refused(
                        &inst,
                        &format!("{}: {phase}: vr {vr} = {bad}", f.name),
                        st,
                        DISCARD,
                        "refused: not a finite number",
                    );
                }
                // All or nothing: a good value beside the bad one is not applied either.
                assert_eq!(inst.set_real(&[f.input, f.tunable], &[9.0, bad]), DISCARD);
                assert_eq!(
                    inst.reals(&[f.input, f.tunable]),
                    vec![0.75, 0.5],
                    "{}: {phase}: value not kept",
                    f.name
                );
            }
            // A Discard is not an error: the instance goes on.
            assert_eq!(inst.set_real(&[f.input], &[1.0]), OK);
        }
    }
}

#[test]
fn out_of_range_values_and_enumerations_are_discarded() {
    // Controller: enumeration codes outside their items are fmi2Error (the standard's Error
    // state), each on a fresh instance; the message names the variable and the allowed items,
    // and the previous value is kept.
    let f = &both()[0];
    for (vr, bad, ty) in [
        (cvr::LAW, 0, "Law"),
        (cvr::LAW, 3, "Law"),
        (cvr::LAW, i32::MIN, "Law"),
        (cvr::DERIVATIVE_FORM, 3, "DerivativeForm"),
        (cvr::ADAPTATION, 4, "Adaptation"),
        (cvr::ADAPTATION, -1, "Adaptation"),
        (cvr::ANTI_WINDUP, 3, "AntiWindup (allowed: freeze=1, off=2)"),
        (
            cvr::REGRESSOR,
            0,
            "Regressor (allowed: desired=1, command=2)",
        ),
    ] {
        let inst = in_init(f, "enums");
        let st = inst.set_integer(&[vr], &[bad]);
        refused(
            &inst,
            &format!("enumeration vr {vr} = {bad}"),
            st,
            ERROR,
            &format!("no item of {ty}"),
        );
        assert_eq!(
            inst.get_integer(&[
                cvr::LAW,
                cvr::DERIVATIVE_FORM,
                cvr::ADAPTATION,
                cvr::ANTI_WINDUP,
                cvr::REGRESSOR
            ]),
            (OK, vec![1, 1, 1, 1, 1]),
            "values not kept"
        );
    }
    let inst = in_init(f, "enums");
    for (vr, bad) in [
        (cvr::G, 100.5),
        (cvr::G, -1.0),
        (cvr::P, 0.0),
        (cvr::COS_TILT_MIN, 1.5),
        (cvr::DELTA, 0.0),
    ] {
        inst.clear_log();
        let st = inst.set_real(&[vr], &[bad]);
        refused(&inst, &format!("vr {vr} = {bad}"), st, DISCARD, "outside [");
    }
    assert_eq!(
        inst.reals(&[cvr::G, cvr::P, cvr::COS_TILT_MIN, cvr::DELTA]),
        vec![9.8, 1.0, 0.5, 1.0]
    );
    // After initialization, a tunable change that makes the parameters inconsistent.
    assert_eq!(inst.exit_init(), OK);
    inst.clear_log();
    let st = inst.set_real(&[cvr::THRUST_MIN], &[2e6]);
    refused(
        &inst,
        "thrust_min > thrust_max",
        st,
        DISCARD,
        "the parameters would be inconsistent",
    );
    assert_eq!(inst.real(cvr::THRUST_MIN), 0.0);

    // Plant: Reals outside their ranges.
    let f = &both()[1];
    let inst = in_init(f, "ranges");
    for (vr, bad) in [
        (pvr::M_START, 0.0),
        (pvr::M_START, -1.0),
        (pvr::G, 101.0),
        (pvr::INTERNAL_STEP, 2.0),
        (pvr::MOTOR_TAU, -0.1),
    ] {
        inst.clear_log();
        let st = inst.set_real(&[vr], &[bad]);
        refused(
            &inst,
            &format!("plant vr {vr} = {bad}"),
            st,
            DISCARD,
            "outside [",
        );
    }
    assert_eq!(
        inst.reals(&[pvr::M_START, pvr::G, pvr::INTERNAL_STEP, pvr::MOTOR_TAU]),
        vec![2.0, 9.8, 1e-3, 0.0]
    );
}

/// The observer's parameters (SPEC 2.i): sigma_z, sigma_vz <= 0 (below their 1 nm floor),
/// negative q_accel, q_bias, and non-finite values are refused with a Discard naming the
/// variable and the allowed range, before and after initialization (they are tunable); the
/// previous value is kept and the instance goes on. The observer code 3 is no item (Error).
#[test]
fn observer_parameters_out_of_range_are_refused_naming_the_range() {
    let f = &both()[0];
    let cases: [(u32, &str, f64, &str); 4] = [
        (cvr::SIGMA_Z, "sigma_z", 0.01, "[0.000000001, 1000000000]"),
        (cvr::SIGMA_VZ, "sigma_vz", 0.02, "[0.000000001, 1000000000]"),
        (cvr::Q_ACCEL, "q_accel", 0.5, "[0, 1000000000]"),
        (cvr::Q_BIAS, "q_bias", 2.0, "[0, 1000000000]"),
    ];
    for phase in ["initializationMode", "stepComplete"] {
        let inst = if phase == "stepComplete" {
            initialized(f, "observer")
        } else {
            in_init(f, "observer")
        };
        for (vr, name, default, range) in cases {
            let sigma = name.starts_with("sigma");
            let mut bads = vec![
                -1.0,
                -1e-300,
                1e10,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ];
            if sigma {
                bads.extend([0.0, -0.0, 1e-10]);
            }
            for bad in bads {
                inst.clear_log();
                let st = inst.set_real(&[vr], &[bad]);
                let why = if bad.is_finite() {
                    format!("{name} = {bad} refused: outside {range}; nothing was set")
                } else {
                    format!("{name} = {bad} refused: not a finite number (allowed: {range})")
                };
                refused(
                    &inst,
                    &format!("{phase}: {name} = {bad}"),
                    st,
                    DISCARD,
                    &why,
                );
                assert_eq!(inst.real(vr), default, "{phase}: {name} kept");
            }
            // The edges are accepted: q_* = 0 (no process noise), sigma_* at the 1 nm floor.
            let edge = if sigma { 1e-9 } else { 0.0 };
            assert_eq!(inst.set_real(&[vr], &[edge]), OK, "{}", inst.log_dump());
            assert_eq!(inst.set_real(&[vr], &[default]), OK);
        }
        let st = inst.set_integer(&[cvr::OBSERVER], &[3]);
        refused(
            &inst,
            &format!("{phase}: observer = 3"),
            st,
            ERROR,
            "observer = 3 refused: no item of Observer (allowed: kalman=1, off=2); observer keeps 1",
        );
    }
    // The instance steps on with the kept values.
    let inst = initialized(f, "observer-steps");
    assert_eq!(inst.set_real(&[cvr::SIGMA_Z], &[0.0]), DISCARD);
    assert_eq!(inst.do_step(0.0, 1e-3), OK, "{}", inst.log_dump());
    assert!(inst.real(cvr::Z_HAT).is_finite());
}

#[test]
fn fixed_parameters_after_initialization_are_refused() {
    for f in both() {
        let (vr, start, other) = f.fixed;
        let inst = in_init(&f, "fixed");
        assert_eq!(
            inst.set_real(&[vr], &[other]),
            OK,
            "fixed parameter in initializationMode"
        );
        assert_eq!(inst.set_real(&[vr], &[start]), OK);
        assert_eq!(inst.exit_init(), OK);
        inst.clear_log();
        let st = inst.set_real(&[vr], &[other]);
        refused(
            &inst,
            &format!("{}: fixed vr {vr}", f.name),
            st,
            ERROR,
            "is a fixed parameter and cannot be changed after initialization",
        );
        // fmi2GetReal is allowed in error: the value is the one from initialization.
        assert_eq!(inst.real(vr), start);
        // A tunable parameter may change (on a fresh instance: this one is in error now).
        let inst = initialized(&f, "tunable");
        assert_eq!(
            inst.set_real(&[f.tunable], &[0.25]),
            OK,
            "{}",
            inst.log_dump()
        );
    }
    // Enumeration and Boolean fixed parameters.
    let f = &both()[0];
    let inst = initialized(f, "fixed_law");
    let st = inst.set_integer(&[cvr::LAW], &[2]);
    refused(
        &inst,
        "law after init",
        st,
        ERROR,
        "law is a fixed parameter",
    );
    let f = &both()[1];
    let inst = initialized(f, "fixed_ground");
    let st = inst.set_boolean(&[pvr::GROUND], &[false]);
    refused(
        &inst,
        "ground after init",
        st,
        ERROR,
        "ground is a fixed parameter",
    );
}

// ----- fmi2DoStep arguments ----------------------------------------------------------------------

#[test]
fn do_step_sizes_and_time_continuity() {
    for f in both() {
        for h in [0.0, -0.0, -H, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let inst = initialized(&f, "h");
            inst.clear_log();
            let st = inst.do_step(0.0, h);
            refused(
                &inst,
                &format!("{}: h = {h}", f.name),
                st,
                ERROR,
                &format!("fmi2DoStep: communicationStepSize {h} must be finite and > 0"),
            );
            assert_eq!(inst.reset(), OK);
        }
        for tc in [0.5, H, -H, f64::NAN, f64::INFINITY] {
            let inst = initialized(&f, "tc");
            assert_eq!(inst.do_step(0.0, H), OK);
            assert_eq!(inst.do_step(H, H), OK);
            // t is 2 ms now: going back (H, -H) is as discontinuous as jumping ahead.
            inst.clear_log();
            let st = inst.do_step(tc, H);
            refused(
                &inst,
                &format!("{}: tc = {tc}", f.name),
                st,
                ERROR,
                &format!(
                    "currentCommunicationPoint {tc} does not continue the previous step, which ended at 0.002"
                ),
            );
            // Nothing was stepped: restoring a state taken before shows the time unchanged.
            assert_eq!(inst.reset(), OK);
        }
        // Within the tolerance (1e-9 relative) a rounding difference is accepted.
        let inst = initialized(&f, "tol");
        assert_eq!(inst.do_step(0.0, 0.1), OK);
        assert_eq!(inst.do_step(0.1 + 1e-12, 0.1), OK, "{}", inst.log_dump());
    }
}

// ----- fmi2Instantiate arguments ---------------------------------------------------------------------

#[test]
fn instantiate_refusals_with_reasons() {
    for f in both() {
        let fmu = (f.fmu)();
        let res = Some("file:///tmp/hoverload");
        let good = Some(f.guid);
        let try_inst = |name: Option<&str>, guid: Option<&str>, res: Option<&str>| {
            fmu.instantiate_raw(name, CO_SIMULATION, guid, res, |_| {}, true)
        };
        let reason = |inst: &Instance, what: &str, needle: &str| {
            assert!(inst.is_null(), "{}: {what} accepted", f.name);
            assert!(
                inst.log().iter().any(|e| e.status == ERROR
                    && e.category == "logStatusError"
                    && e.message.starts_with("fmi2Instantiate: ")
                    && e.message.contains(needle)),
                "{}: {what}: no reason containing {needle:?}:\n{}",
                f.name,
                inst.log_dump()
            );
        };
        for name in [None, Some(""), Some("   "), Some("\t\n")] {
            reason(
                &try_inst(name, good, res),
                &format!("instance name {name:?}"),
                "instanceName is NULL or empty",
            );
        }
        reason(
            &try_inst(Some("g"), None, res),
            "NULL GUID",
            &format!("fmuGUID is NULL (expected {})", f.guid),
        );
        reason(
            &try_inst(Some("g"), Some(f.other_guid), res),
            "the other FMU's GUID",
            &format!(
                "fmuGUID \"{}\" does not match this FMU's \"{}\"",
                f.other_guid, f.guid
            ),
        );
        reason(
            &try_inst(Some("g"), Some(""), res),
            "empty GUID",
            "does not match",
        );
        for uri in [
            "http://example.org/resources",
            "ftp://x/",
            "/tmp/plain/path",
            "resources",
        ] {
            reason(
                &try_inst(Some("r"), good, Some(uri)),
                &format!("resource {uri}"),
                &format!("fmuResourceLocation \"{uri}\" is not a file URI"),
            );
        }
        // NULL or empty: accepted, with a warning saying so.
        for uri in [None, Some("")] {
            let inst = try_inst(Some("r"), good, uri);
            assert!(!inst.is_null(), "{}: resource {uri:?} refused", f.name);
            assert!(
                inst.log().iter().any(|e| e.status == WARNING
                    && e.message.contains("fmuResourceLocation is NULL or empty")),
                "{}",
                inst.log_dump()
            );
        }
        let inst = fmu.instantiate_raw(Some("me"), MODEL_EXCHANGE, good, res, |_| {}, true);
        if f.name == "QuadrotorPlant" {
            // The plant offers Model Exchange (tests/me_hardening.rs); another type is refused.
            assert!(!inst.is_null(), "{}", inst.log_dump());
            let inst = fmu.instantiate_raw(Some("se"), 2, good, res, |_| {}, true);
            reason(&inst, "fmuType 2", "fmuType 2 requested");
        } else {
            reason(&inst, "fmi2ModelExchange", "fmuType 0 requested");
        }
        let inst = fmu.instantiate_raw(
            Some("alloc"),
            CO_SIMULATION,
            good,
            res,
            |cb| cb.freeMemory = None,
            true,
        );
        reason(
            &inst,
            "NULL freeMemory",
            "functions->allocateMemory or ->freeMemory is NULL",
        );
    }
}

/// No logger (or no callbacks at all): NULL instance, and the reason on stderr.
#[test]
fn null_logger_and_null_callbacks() {
    for f in both() {
        let fmu = (f.fmu)();
        let (inst, err) = capture_stderr(|| {
            fmu.instantiate_raw(
                Some("nolog"),
                CO_SIMULATION,
                Some(f.guid),
                None,
                |cb| cb.logger = None,
                true,
            )
        });
        assert!(inst.is_null(), "{}: NULL logger accepted", f.name);
        assert!(
            err.contains(&format!(
                "{}: fmi2Instantiate: functions->logger is NULL",
                f.name
            )),
            "stderr: {err}"
        );
        let (inst, err) = capture_stderr(|| {
            fmu.instantiate_raw(
                Some("nocb"),
                CO_SIMULATION,
                Some(f.guid),
                None,
                |_| {},
                false,
            )
        });
        assert!(inst.is_null(), "{}: NULL callbacks accepted", f.name);
        assert!(
            err.contains(&format!(
                "{}: fmi2Instantiate: functions (fmi2CallbackFunctions*) is NULL",
                f.name
            )),
            "stderr: {err}"
        );
    }
}

// ----- `%` and non-UTF-8 bytes on their way to the logger -----------------------------------------

/// Every message a printf-style logger receives must be valid UTF-8 with every `%` doubled, and
/// printf must turn it back into the text with single `%`.
#[track_caller]
fn all_messages_printf_safe(inst: &Instance, what: &str) {
    let log = inst.log();
    assert!(!log.is_empty(), "{what}: nothing logged");
    for e in &log {
        let text = std::str::from_utf8(&e.raw)
            .unwrap_or_else(|err| panic!("{what}: message is not UTF-8 ({err}): {:?}", e.raw));
        assert!(percent_escaped(&e.raw), "{what}: unescaped % in {text:?}");
        let printed = e.printed.as_ref().expect("escaped messages are printed");
        assert_eq!(
            String::from_utf8_lossy(printed),
            text.replace("%%", "%"),
            "{what}: printf output"
        );
    }
}

#[test]
fn percent_and_invalid_utf8_reach_the_logger_escaped() {
    for f in both() {
        let fmu = (f.fmu)();
        // A category name with %s and the bytes 0xff 0xfe.
        let inst = fresh(&f, "cat");
        let cat = CString::new(b"log%s\xff\xfeEvents%n".to_vec()).unwrap();
        let cats: [*const c_char; 1] = [cat.as_ptr()];
        // SAFETY: a valid array of one C string.
        let st = unsafe { (fmu.fmi2SetDebugLogging)(inst.c, 1, 1, cats.as_ptr()) };
        refused(
            &inst,
            "category %s 0xff",
            st,
            ERROR,
            "unknown log category \"log%%s\u{fffd}\u{fffd}Events%%n\"",
        );
        all_messages_printf_safe(&inst, "category");
        let e = inst.log().into_iter().find(|e| e.status == ERROR).unwrap();
        assert_eq!(
            String::from_utf8_lossy(e.printed.as_ref().unwrap()),
            "fmi2SetDebugLogging: unknown log category \"log%s\u{fffd}\u{fffd}Events%n\""
        );
        // Still usable: fmi2Reset recovers.
        assert_eq!(inst.reset(), OK);

        // A GUID and a resource URI with % and invalid UTF-8 (both end up in refusal messages).
        let inst = fmu.instantiate_bytes(
            Some(b"g%d"),
            CO_SIMULATION,
            Some(b"{%s%s%s\xff}"),
            None,
            |_| {},
            true,
        );
        assert!(inst.is_null());
        assert!(
            inst.log_contains("\"{%%s%%s%%s\u{fffd}}\""),
            "{}",
            inst.log_dump()
        );
        all_messages_printf_safe(&inst, "GUID");
        // The instance name is handed to the logger as its own argument, verbatim.
        assert_eq!(inst.log()[0].instance, "g%d");
        let inst = fmu.instantiate_bytes(
            Some(b"r"),
            CO_SIMULATION,
            Some(f.guid.as_bytes()),
            Some(b"http://%s/\xfe%x"),
            |_| {},
            true,
        );
        assert!(inst.is_null());
        assert!(
            inst.log_contains("\"http://%%s/\u{fffd}%%x\" is not a file URI"),
            "{}",
            inst.log_dump()
        );
        all_messages_printf_safe(&inst, "resource");

        // An instance whose name has % and invalid UTF-8: every later message is still safe.
        let inst = fmu.instantiate_bytes(
            Some(b"n%s\xff"),
            CO_SIMULATION,
            Some(f.guid.as_bytes()),
            Some(b"file:///t"),
            |_| {},
            true,
        );
        assert!(!inst.is_null(), "{}", inst.log_dump());
        assert_eq!(inst.do_step(0.0, H), ERROR);
        assert_eq!(inst.reset(), OK);
        all_messages_printf_safe(&inst, "instance name");
    }
    // A String value that is not UTF-8 (only the Probe has a String variable).
    let inst = probe().instantiate("str", Probe::INFO.guid);
    let v = CString::new(b"50% \xff%s".to_vec()).unwrap();
    let vals: [*const c_char; 1] = [v.as_ptr()];
    // SAFETY: one valid value reference and one C string.
    let st = unsafe { (inst.fmu.fmi2SetString)(inst.c, [5u32].as_ptr(), 1, vals.as_ptr()) };
    refused(
        &inst,
        "non-UTF-8 String",
        st,
        DISCARD,
        "label = \"50%% \u{fffd}%%s\" refused: not UTF-8",
    );
    assert_eq!(inst.setup_experiment(0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    assert_eq!(
        inst.get_string(&[5]),
        (OK, vec![Some("probe".to_owned())]),
        "value kept"
    );
    all_messages_printf_safe(&inst, "String value");
}

// ----- the plant: a mass that would reach zero ---------------------------------------------------------

/// Payload events that make the mass <= 0: refused when the parameters are fixed at
/// fmi2ExitInitializationMode (fmi2Error) or changed later (fmi2Discard, nothing set). Where
/// two events lie closer than the plant's time tolerance the validation may not see the
/// intermediate mass; then the step that reaches it must be discarded with fmi2Terminated true
/// and a reason naming the mass.
#[test]
fn plant_negative_mass_is_refused_or_discarded() {
    let f = &both()[1];
    let inst = in_init(f, "mass_init");
    assert_eq!(
        inst.set_real(&[pvr::LOAD_TIME_1, pvr::LOAD_DELTA_1], &[0.002, -3.0]),
        OK
    );
    inst.clear_log();
    let st = inst.exit_init();
    refused(
        &inst,
        "mass -1 kg at 2 ms",
        st,
        ERROR,
        "would be -1 kg (must stay > 0)",
    );

    let inst = initialized(f, "mass_later");
    inst.clear_log();
    let st = inst.set_real(&[pvr::LOAD_TIME_1, pvr::LOAD_DELTA_1], &[0.5, -2.0]);
    refused(
        &inst,
        "mass 0 kg at 0.5 s, set after init",
        st,
        DISCARD,
        "the parameters would be inconsistent",
    );
    assert_eq!(
        inst.reals(&[pvr::LOAD_TIME_1, pvr::LOAD_DELTA_1]),
        vec![0.0, 0.0]
    );
    assert_eq!(inst.do_step(0.0, 1.0), OK, "{}", inst.log_dump());
    assert_eq!(inst.real(pvr::MASS), 2.0);

    // -3 kg at 1 s and +3 kg half a tolerance later: the mass is -1 kg for 0.5 ns.
    let inst = in_init(f, "mass_gap");
    assert_eq!(
        inst.set_real(
            &[
                pvr::LOAD_TIME_1,
                pvr::LOAD_DELTA_1,
                pvr::LOAD_TIME_2,
                pvr::LOAD_DELTA_2
            ],
            &[1.0, -3.0, 1.0 + 0.5e-9, 3.0]
        ),
        OK
    );
    inst.clear_log();
    let st = inst.exit_init();
    if st == ERROR {
        assert!(
            inst.log_contains("mass"),
            "refused, but not for the mass:\n{}",
            inst.log_dump()
        );
        return;
    }
    assert_eq!(st, OK, "{}", inst.log_dump());
    let st = inst.do_step(0.0, 1.0 - 0.75e-9);
    refused(
        &inst,
        "the step ending inside the gap",
        st,
        DISCARD,
        "the mass is -1 kg (not positive)",
    );
    assert_eq!(inst.get_boolean_status(TERMINATED), (OK, 1));
    assert_eq!(inst.get_real_status(LAST_SUCCESSFUL_TIME), (OK, 0.0));
}
