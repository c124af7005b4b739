//! Hardening of the FMI 3.0 layer through its C ABI, as `hardening_*.rs` does for FMI 2.0:
//! bad arguments, NaN/Inf inputs, `fmi3DoStep`'s output arguments on success and on a refused
//! or discarded step, FMU states (round trip, another instance, corrupted and foreign bytes),
//! reset and re-run, re-entrant calls, 64 instances on 8 threads, and S2 through FMI 3.0 against
//! the same run through FMI 2.0, bit for bit.
//!
//! Needs the FMI 3.0 binaries in target/release (`lib<id>_fmi3.so`, from `cargo fmu test`)
//! and the FMI 2.0 ones in target/release.

mod abi3_support;
mod abi_support;

use abi3_support::*;
use hoverload::core::{Model, time_value_reference};
use hoverload::models::controller::AltitudeController as C;
use hoverload::models::plant::QuadrotorPlant as P;
use std::ffi::{CString, c_void};
use std::ptr;

// ----- instantiation ----------------------------------------------------------------------

#[test]
fn instantiation_refuses_bad_arguments_with_a_reason() {
    let f = controller();
    let inst: InstantiateCsFn = f.sym("fmi3InstantiateCoSimulation");
    let log: Box<LogBuf> = Box::default();
    let env = (&*log as *const LogBuf).cast_mut().cast::<c_void>();
    let token = CString::new(f.guid).unwrap();
    let call = |name: *const i8, tok: *const i8, event: bool, req: &[u32]| {
        // SAFETY: valid or NULL strings, a valid callback and environment.
        unsafe {
            inst(
                name,
                tok,
                ptr::null(),
                false,
                true,
                event,
                false,
                req.as_ptr(),
                req.len(),
                env,
                Some(logger),
                ptr::null(),
            )
        }
    };
    let cases: [(&str, fmi3Instance); 5] = [
        (
            "instanceName is NULL or empty",
            call(ptr::null(), token.as_ptr(), false, &[]),
        ),
        (
            "instanceName is NULL or empty",
            call(c"  ".as_ptr(), token.as_ptr(), false, &[]),
        ),
        (
            "instantiationToken is NULL",
            call(c"x".as_ptr(), ptr::null(), false, &[]),
        ),
        (
            "does not match this FMU's",
            call(c"x".as_ptr(), c"{wrong}".as_ptr(), false, &[]),
        ),
        (
            "this FMU has no Event Mode",
            call(c"x".as_ptr(), token.as_ptr(), true, &[]),
        ),
    ];
    for (i, (why, c)) in cases.iter().enumerate() {
        assert!(c.is_null(), "case {i}");
        let msgs = log.lock().unwrap();
        assert!(
            msgs[i].2.starts_with("fmi3InstantiateCoSimulation: ") && msgs[i].2.contains(why),
            "case {i}: {:?}",
            msgs[i]
        );
        assert_eq!(msgs[i].0, ERROR);
    }
    assert!(call(c"x".as_ptr(), token.as_ptr(), false, &[0]).is_null());
    assert!(
        log.lock()
            .unwrap()
            .last()
            .unwrap()
            .2
            .contains("intermediateUpdate")
    );
    // A NULL log callback is accepted: the instance works and says nothing.
    // SAFETY: valid strings; NULL callback and environment.
    let c = unsafe {
        inst(
            c"quiet".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            true,
            false,
            false,
            ptr::null(),
            0,
            ptr::null_mut(),
            None,
            ptr::null(),
        )
    };
    assert!(!c.is_null());
    let enter: EnterInitFn = f.sym("fmi3EnterInitializationMode");
    let free: FreeFn = f.sym("fmi3FreeInstance");
    // SAFETY: a live instance, then freed once.
    unsafe {
        assert_eq!(enter(c, false, 0.0, 0.0, false, 0.0), OK);
        free(c);
    }
}

#[test]
fn null_and_foreign_instance_pointers_are_refused() {
    let f = controller();
    let step: UnitFn = f.sym("fmi3Terminate");
    let get: GetFn = f.sym("fmi3GetFloat64");
    let free: FreeFn = f.sym("fmi3FreeInstance");
    // A live instance of another model (the plant) and of another version (FMI 2.0).
    let other = Inst3::new(plant());
    let fmi2 = abi_support::controller().instantiate("fmi2", C::INFO.guid);
    let junk = Box::into_raw(Box::new([0x5au64; 16])).cast::<c_void>();
    for (what, p) in [
        ("NULL", ptr::null_mut()),
        ("plant", other.c),
        ("FMI 2.0", fmi2.c),
        ("junk", junk),
    ] {
        // SAFETY: the FMU must refuse these pointers without touching more than a magic word.
        unsafe {
            assert_eq!(step(p), ERROR, "{what}");
            let mut v = [0.0];
            assert_eq!(get(p, &0, 1, v.as_mut_ptr().cast(), 1), ERROR, "{what}");
            free(p); // ignored: not an instance of this FMU
        }
    }
    // Still alive and working after the refused frees.
    other.to_step_mode();
    assert_eq!(other.do_step(0.0, 1e-3).0, OK);
    // SAFETY: the box allocated above.
    drop(unsafe { Box::from_raw(junk.cast::<[u64; 16]>()) });
}

// ----- arguments of the calls -------------------------------------------------------------------

#[test]
fn bad_array_arguments_are_errors_naming_the_function() {
    let f = controller();
    let get: GetFn = f.sym("fmi3GetFloat64");
    let set: SetFn = f.sym("fmi3SetFloat64");
    let thrust = vr_of::<C>("thrust");
    type Case = Box<dyn Fn(&Inst3<'_>) -> i32>;
    let cases: Vec<(&str, Case)> = vec![
        (
            "fmi3GetFloat64: valueReferences[] is NULL but nValueReferences = 1",
            Box::new(move |i| {
                let mut v = [0.0];
                // SAFETY: NULL with a length: the FMU refuses it before reading.
                unsafe { get(i.c, ptr::null(), 1, v.as_mut_ptr().cast(), 1) }
            }),
        ),
        (
            "fmi3GetFloat64: values[] is NULL but nValueReferences = 1",
            Box::new(move |i| {
                // SAFETY: as above.
                unsafe { get(i.c, &thrust, 1, ptr::null_mut(), 1) }
            }),
        ),
        (
            "fmi3GetFloat64: nValues = 2 differs from nValueReferences = 1",
            Box::new(move |i| {
                let mut v = [0.0; 2];
                // SAFETY: arrays long enough for either length.
                unsafe { get(i.c, &thrust, 1, v.as_mut_ptr().cast(), 2) }
            }),
        ),
        (
            "fmi3GetFloat64: nValueReferences = 2305843009213693952 is larger than any array can be",
            Box::new(move |i| {
                let mut v = [0.0];
                // SAFETY: the impossible length is refused before anything is read.
                unsafe { get(i.c, &thrust, 1 << 61, v.as_mut_ptr().cast(), 1 << 61) }
            }),
        ),
        (
            "fmi3SetFloat64: unknown value reference 4000",
            Box::new(move |i| {
                // SAFETY: arrays of length 1.
                unsafe { set(i.c, &4000, 1, [1.0f64].as_ptr().cast(), 1) }
            }),
        ),
        (
            "fmi3SetFloat64: value reference 13 (law) is of type Enumeration (Int64), not Float64",
            Box::new(move |i| {
                // SAFETY: arrays of length 1.
                unsafe { set(i.c, &vr_of::<C>("law"), 1, [1.0f64].as_ptr().cast(), 1) }
            }),
        ),
        (
            "fmi3SetFloat64: thrust is not an input or a parameter",
            Box::new(move |i| {
                // SAFETY: arrays of length 1.
                unsafe { set(i.c, &thrust, 1, [1.0f64].as_ptr().cast(), 1) }
            }),
        ),
        (
            "fmi3GetFloat32: value reference 7 (thrust) is of type Float64, not Float32",
            Box::new(move |i| {
                let g: GetFn = i.fmu.sym("fmi3GetFloat32");
                let mut v = [0.0f32];
                // SAFETY: arrays of length 1.
                unsafe { g(i.c, &thrust, 1, v.as_mut_ptr().cast(), 1) }
            }),
        ),
        (
            "fmi3SetDebugLogging: unknown log category \"logNothing\"",
            Box::new(move |i| {
                let s: SetDebugLoggingFn = i.fmu.sym("fmi3SetDebugLogging");
                let cat = c"logNothing".as_ptr();
                // SAFETY: one category name.
                unsafe { s(i.c, true, 1, &cat) }
            }),
        ),
        (
            "fmi3DoStep: an output argument",
            Box::new(move |i| {
                let d: DoStepFn = i.fmu.sym("fmi3DoStep");
                let (mut a, mut b, mut t) = (false, false, 0.0);
                // SAFETY: one output pointer is NULL: refused before anything is written.
                unsafe {
                    d(
                        i.c,
                        0.0,
                        1e-3,
                        false,
                        &mut a,
                        &mut b,
                        ptr::null_mut(),
                        &mut t,
                    )
                }
            }),
        ),
    ];
    for (want, call) in cases {
        let i = Inst3::new(f);
        i.to_step_mode();
        i.clear_log();
        assert_eq!(call(&i), ERROR, "{want}: {}", i.log_dump());
        assert!(
            i.log_contains(want),
            "expected \"{want}\" in\n{}",
            i.log_dump()
        );
        // fmi3Error: the instance is in Terminated (getters answer, steps are refused).
        assert_eq!(i.get_f64(&[thrust]).0, OK);
        assert_eq!(i.do_step(0.0, 1e-3).0, ERROR);
    }
}

#[test]
fn step_arguments_are_checked_and_the_outputs_say_where_the_fmu_is() {
    let f = probe();
    for (t, h, why) in [
        (0.0, 0.0, "communicationStepSize 0 must be finite and > 0"),
        (0.0, -1.0, "communicationStepSize -1 must be finite and > 0"),
        (
            0.0,
            f64::NAN,
            "communicationStepSize NaN must be finite and > 0",
        ),
        (
            0.0,
            f64::INFINITY,
            "communicationStepSize inf must be finite and > 0",
        ),
        (0.5, 1e-3, "currentCommunicationPoint 0.5 does not continue"),
        (
            f64::NAN,
            1e-3,
            "currentCommunicationPoint NaN does not continue",
        ),
    ] {
        let i = Inst3::new(f);
        i.to_step_mode();
        let (s, flags, last) = i.do_step(t, h);
        assert_eq!(s, ERROR, "{why}");
        assert!(
            i.log_contains(&format!("fmi3DoStep: {why}")),
            "{why}: {}",
            i.log_dump()
        );
        assert_eq!(flags, [false; 3], "{why}");
        assert_eq!(last, 0.0, "{why}: the FMU is still at the start");
    }
    // Past the stop time of fmi3EnterInitializationMode.
    let i = Inst3::new(f);
    assert_eq!(i.enter_init(1.0, Some(1.002)), OK);
    assert_eq!(i.exit_init(), OK);
    assert_eq!(i.do_step(1.0, 1e-3), (OK, [false; 3], 1.0 + 1e-3));
    let (s, _, t2) = i.do_step(1.0 + 1e-3, 1e-3);
    assert_eq!((s, t2), (OK, 1.0 + 1e-3 + 1e-3));
    let (s, _, last) = i.do_step(t2, 1e-3);
    assert_eq!(s, ERROR);
    assert!(i.log_contains("past stopTime 1.002"), "{}", i.log_dump());
    assert_eq!(last, t2, "the FMU stays where the last step ended");
}

#[test]
fn a_step_the_plant_cannot_complete_is_discarded_and_says_terminate() {
    let i = Inst3::new(plant());
    assert_eq!(i.enter_init(0.0, None), OK);
    assert_eq!(i.set_f64(&[vr_of::<P>("z_start")], &[5.0]), OK);
    assert_eq!(i.exit_init(), OK);
    assert_eq!(i.do_step(0.0, 1e-3).0, OK);
    let z = i.real(vr_of::<P>("z"));
    // Torques of 1e300 N.m drive the attitude rates to inf/NaN within the step.
    assert_eq!(
        i.set_f64(&["tau_x", "tau_y"].map(vr_of::<P>), &[1e300, 1e300]),
        OK
    );
    let (s, [ev, term, early], last) = i.do_step(1e-3, 1e-3);
    assert_eq!(s, DISCARD, "{}", i.log_dump());
    assert!(
        !ev && term && !early,
        "eventHandlingNeeded false, terminateSimulation true, earlyReturn false"
    );
    assert_eq!(last, 1e-3, "nothing advanced");
    assert!(i.log_contains("fmi3DoStep: step from t = 0.001 with h = 0.001 discarded"));
    // The FMU is as before the call (Step Mode, t = 1 ms, the same outputs) and can terminate.
    assert_eq!(i.real(vr_of::<P>("z")).to_bits(), z.to_bits());
    assert_eq!(i.real(time_value_reference::<P>()), 1e-3);
    assert_eq!(i.unit("fmi3Terminate"), OK);
}

#[test]
fn non_finite_and_out_of_range_values_are_discarded_and_nothing_is_set() {
    let i = Inst3::new(controller());
    i.to_step_mode();
    let (z, z_ref, k1) = (vr_of::<C>("z"), vr_of::<C>("z_ref"), vr_of::<C>("k1"));
    assert_eq!(i.set_f64(&[z, z_ref], &[1.0, 2.0]), OK);
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        i.clear_log();
        // A good value first, then the bad one: all or nothing.
        assert_eq!(i.set_f64(&[z, z_ref], &[7.0, bad]), DISCARD);
        assert!(
            i.log_contains("refused: not a finite number; nothing was set"),
            "{}",
            i.log_dump()
        );
        let (s, v) = i.get_f64(&[z, z_ref]);
        assert_eq!((s, v), (OK, vec![1.0, 2.0]), "previous values kept");
    }
    // A tunable parameter outside its range: Discard, value kept, still in Step Mode.
    let before = i.real(k1);
    assert_eq!(i.set_f64(&[k1], &[-1.0]), DISCARD);
    assert_eq!(i.real(k1), before);
    assert_eq!(i.do_step(0.0, 1e-3).0, OK);
    // Finite inputs of any size give finite outputs.
    assert_eq!(i.set_f64(&[z, vr_of::<C>("vz")], &[1e300, -1e300]), OK);
    assert_eq!(i.do_step(1e-3, 1e-3).0, OK);
    for name in ["thrust", "m_hat", "d_hat", "s", "e", "z_hat", "vz_hat"] {
        assert!(i.real(vr_of::<C>(name)).is_finite(), "{name}");
    }
    // The observer's parameters (SPEC 2.i): out of range or non-finite, refused naming the
    // variable and its range; the previous value kept.
    for (name, bad, range) in [
        ("sigma_z", 0.0, "[0.000000001, 1000000000]"),
        ("sigma_vz", -0.02, "[0.000000001, 1000000000]"),
        ("q_accel", -1.0, "[0, 1000000000]"),
        ("q_bias", f64::NAN, "[0, 1000000000]"),
    ] {
        let vr = vr_of::<C>(name);
        let before = i.real(vr);
        i.clear_log();
        assert_eq!(i.set_f64(&[vr], &[bad]), DISCARD, "{name}");
        let why = if bad.is_finite() {
            format!("{name} = {bad} refused: outside {range}; nothing was set")
        } else {
            format!("{name} = {bad} refused: not a finite number (allowed: {range})")
        };
        assert!(i.log_contains(&why), "{}", i.log_dump());
        assert_eq!(i.real(vr).to_bits(), before.to_bits(), "{name} kept");
    }
    assert_eq!(i.do_step(2e-3, 1e-3).0, OK);
    for name in ["z_hat", "vz_hat"] {
        assert!(i.real(vr_of::<C>(name)).is_finite(), "{name}");
    }
    // An enumeration code that is no item is an fmi3Error naming the items, value kept.
    let j = Inst3::new(controller());
    assert_eq!(j.set_i64(&[vr_of::<C>("law")], &[7]), ERROR);
    assert!(
        j.log_contains("law = 7 refused: no item of Law (allowed: lrsmc=1, stsmc=2); law keeps 1"),
        "{}",
        j.log_dump()
    );
}

// ----- FMU states ------------------------------------------------------------------------------

/// The S2 records from step `k0` on, continued in `(ctrl, plant)`.
fn continue_s2(ctrl: &Inst3<'_>, plant: &Inst3<'_>, from: usize, to: usize) -> Vec<s2::Record> {
    (from..to).map(|k| s2::step(ctrl, plant, k)).collect()
}

/// The FMU states of a closed loop's controller and plant, taken together.
type LoopStates = [*mut c_void; 2];

fn take_states(ctrl: &Inst3<'_>, plant: &Inst3<'_>) -> LoopStates {
    let (mut cs, mut ps) = (ptr::null_mut(), ptr::null_mut());
    assert_eq!(ctrl.get_state(&mut cs), OK);
    assert_eq!(plant.get_state(&mut ps), OK);
    [cs, ps]
}

fn restore_states(ctrl: &Inst3<'_>, plant: &Inst3<'_>, [cs, ps]: LoopStates) {
    assert_eq!(ctrl.set_state(cs), OK, "{}", ctrl.log_dump());
    assert_eq!(plant.set_state(ps), OK, "{}", plant.log_dump());
}

/// Both states serialized and deserialized into a fresh controller and plant that never ran,
/// and applied there: the new pair, its states and the controller's bytes.
fn into_fresh_pair(
    c: &Inst3<'_>,
    p: &Inst3<'_>,
    [cs, ps]: LoopStates,
) -> (Inst3<'static>, Inst3<'static>, LoopStates, Vec<u8>) {
    let (s1, cb) = c.serialize(cs);
    let (s2_, pb) = p.serialize(ps);
    assert_eq!((s1, s2_), (OK, OK));
    let (c2, p2) = (Inst3::new(controller()), Inst3::new(plant()));
    let (mut cs2, mut ps2) = (ptr::null_mut(), ptr::null_mut());
    assert_eq!(c2.deserialize(&cb, &mut cs2), OK, "{}", c2.log_dump());
    assert_eq!(p2.deserialize(&pb, &mut ps2), OK, "{}", p2.log_dump());
    restore_states(&c2, &p2, [cs2, ps2]);
    (c2, p2, [cs2, ps2], cb)
}

fn free_states(ctrl: &Inst3<'_>, plant: &Inst3<'_>, [cs, ps]: LoopStates) {
    for (i, mut s) in [(ctrl, cs), (plant, ps)] {
        assert_eq!(i.free_state(&mut s), OK);
        assert!(s.is_null());
    }
}

#[test]
fn fmu_states_round_trip_in_memory_and_as_bytes_into_another_instance() {
    let (c, p) = (Inst3::new(controller()), Inst3::new(plant()));
    s2::init(&c, &p);
    continue_s2(&c, &p, 0, 300);
    let states = take_states(&c, &p);
    let first = continue_s2(&c, &p, 300, 600);
    // In memory: back to step 300, the same records bit for bit.
    restore_states(&c, &p, states);
    assert_eq!(continue_s2(&c, &p, 300, 600), first);
    // As bytes, into fresh instances that never ran.
    let (c2, p2, states2, cb) = into_fresh_pair(&c, &p, states);
    assert_eq!(continue_s2(&c2, &p2, 300, 600), first);
    // Serialize is deterministic: the re-serialized bytes are the same.
    assert_eq!(c2.serialize(states2[0]).1, cb);
    free_states(&c, &p, states);
    free_states(&c2, &p2, states2);
}

/// The observer's state (SPEC 2.i: x, P, a_prev, h_prev, sampled) mid-flight under E1's RTK
/// noise, both laws: restored in memory and from bytes into a fresh instance, the rest of the
/// flight (z_hat, vz_hat and the thrust included) is bit-identical; the same point with the filter
/// restarted (switched off for one step and on again) flies differently, so what the round trip
/// carries matters.
#[test]
fn observer_state_round_trips_mid_flight_under_noise() {
    let seed = 0x0b5e_0003;
    for law in [1i64, 2] {
        let noisy = |c: &Inst3<'_>, p: &Inst3<'_>, from: usize, to: usize| -> Vec<s2::Record> {
            (from..to)
                .map(|k| s2::step_with(c, p, k, Some(seed)))
                .collect()
        };
        let (c, p) = (Inst3::new(controller()), Inst3::new(plant()));
        s2::init_law(&c, &p, law);
        noisy(&c, &p, 0, 1234);
        let states = take_states(&c, &p);
        let first = noisy(&c, &p, 1234, 1734);
        // The observer is on (default) and filtering: z_hat differs from the noisy z it was given.
        let z_hat = f64::from_bits(first[0][5]);
        assert!(
            z_hat.is_finite() && (z_hat - 5.0).abs() < 0.01,
            "law {law}: {z_hat}"
        );
        restore_states(&c, &p, states);
        assert_eq!(noisy(&c, &p, 1234, 1734), first, "law {law}: in memory");
        let (c2, p2, states2, cb) = into_fresh_pair(&c, &p, states);
        assert_eq!(noisy(&c2, &p2, 1234, 1734), first, "law {law}: from bytes");
        assert_eq!(
            c2.serialize(states2[0]).1,
            cb,
            "law {law}: bytes round trip"
        );
        // Switched off and on at the restored point, the filter restarts: another flight.
        restore_states(&c2, &p2, states2);
        let obs = vr_of::<C>("observer");
        assert_eq!(c2.set_i64(&[obs], &[2]), OK);
        noisy(&c2, &p2, 1234, 1235);
        assert_eq!(c2.set_i64(&[obs], &[1]), OK);
        let restarted = noisy(&c2, &p2, 1235, 1734);
        assert_ne!(
            restarted,
            first[1..],
            "law {law}: the restart changes the flight"
        );
        free_states(&c, &p, states);
        free_states(&c2, &p2, states2);
    }
}

#[test]
fn corrupted_truncated_and_foreign_state_bytes_are_refused_and_nothing_is_applied() {
    let c = Inst3::new(controller());
    c.to_step_mode();
    assert_eq!(c.do_step(0.0, 1e-3).0, OK);
    let mut good = ptr::null_mut();
    assert_eq!(c.get_state(&mut good), OK);
    let (_, bytes) = c.serialize(good);
    let thrust = vr_of::<C>("thrust");
    let mut rejected = 0;
    let mut tried = Vec::new();
    for pos in (0..bytes.len()).step_by(3) {
        let mut b = bytes.clone();
        b[pos] ^= 0x41;
        tried.push(b);
    }
    tried.push(bytes[..bytes.len() - 1].to_vec());
    tried.push(bytes[..10].to_vec());
    tried.push(Vec::new());
    let mut longer = bytes.clone();
    longer.push(0);
    tried.push(longer);
    // The plant's bytes and the FMI 2.0 layer's bytes of the same controller.
    let p = Inst3::new(plant());
    let mut ps = ptr::null_mut();
    assert_eq!(p.get_state(&mut ps), OK);
    tried.push(p.serialize(ps).1);
    let fmi2 = abi_support::controller().instantiate("fmi2", C::INFO.guid);
    let mut s2state = ptr::null_mut();
    assert_eq!(fmi2.get_fmu_state(&mut s2state), 0);
    tried.push(fmi2.serialize(s2state));
    for b in &tried {
        let i = Inst3::new(controller());
        i.to_step_mode();
        assert_eq!(i.do_step(0.0, 1e-3).0, OK);
        let before = i.real(thrust);
        let mut s = ptr::null_mut();
        let st = i.deserialize(b, &mut s);
        assert_eq!(st, ERROR, "accepted bytes of length {}", b.len());
        assert!(s.is_null(), "no state handed out");
        assert!(
            i.log_contains("fmi3DeserializeFMUState: "),
            "{}",
            i.log_dump()
        );
        // Nothing applied; the error moved the instance to Terminated, a good state restores.
        assert_eq!(i.real(thrust).to_bits(), before.to_bits());
        assert_eq!(i.real(time_value_reference::<C>()), 1e-3);
        assert_eq!(i.set_state(good), OK);
        assert_eq!(i.do_step(1e-3, 1e-3).0, OK);
        rejected += 1;
    }
    assert_eq!(rejected, tried.len());
    assert!(tried.len() > 100);
    let mut g = good;
    assert_eq!(c.free_state(&mut g), OK);
    // A state of another FMU is refused by fmi3SetFMUState and fmi3FreeFMUState.
    assert_eq!(c.set_state(ps), ERROR);
    assert!(c.log_contains("FMUState is NULL, freed, or does not belong to this FMU"));
    assert_eq!(p.free_state(&mut ps), OK);
}

// ----- reset, re-entry, threads, FMI 2.0 ---------------------------------------------------------

#[test]
fn reset_and_re_run_give_the_first_run_bit_for_bit() {
    let (c, p) = (Inst3::new(controller()), Inst3::new(plant()));
    let first = s2::trajectory(&c, &p, 2000);
    // Change everything a run can change, then reset both.
    assert_eq!(c.set_f64(&[vr_of::<C>("k1")], &[3.0]), OK);
    assert_eq!(c.unit("fmi3Terminate"), OK);
    assert_eq!(c.unit("fmi3Reset"), OK);
    assert_eq!(p.unit("fmi3Reset"), OK);
    assert_eq!(s2::trajectory(&c, &p, 2000), first);
    // Reset from Terminated after an error too.
    assert_eq!(c.enter_init(0.0, None), ERROR);
    assert_eq!(c.unit("fmi3Reset"), OK);
    assert_eq!(p.unit("fmi3Reset"), OK);
    assert_eq!(s2::trajectory(&c, &p, 2000), first);
}

/// A log callback that calls back into the instance that is logging: the nested call must be
/// refused (the instance is busy), not race or deadlock.
unsafe extern "C" fn reentering_logger(
    env: *mut c_void,
    _status: i32,
    _cat: fmi3String,
    _msg: fmi3String,
) {
    // SAFETY: `env` is the Reentry of the test, alive while the instance is.
    let r = unsafe { &*(env as *const Reentry) };
    let inst = r.instance.load(std::sync::atomic::Ordering::SeqCst);
    if !inst.is_null() && r.depth.fetch_add(1, std::sync::atomic::Ordering::SeqCst) == 0 {
        // SAFETY: a live instance; the nested call is what is tested.
        let s = unsafe { (r.terminate)(inst) };
        r.nested.store(s, std::sync::atomic::Ordering::SeqCst);
    }
}

struct Reentry {
    instance: std::sync::atomic::AtomicPtr<c_void>,
    depth: std::sync::atomic::AtomicUsize,
    nested: std::sync::atomic::AtomicI32,
    terminate: UnitFn,
}

#[test]
fn a_call_from_inside_a_callback_is_refused() {
    let f = controller();
    let r = Box::new(Reentry {
        instance: Default::default(),
        depth: Default::default(),
        nested: std::sync::atomic::AtomicI32::new(-1),
        terminate: f.sym("fmi3Terminate"),
    });
    let inst: InstantiateCsFn = f.sym("fmi3InstantiateCoSimulation");
    let token = CString::new(f.guid).unwrap();
    let env = (&*r as *const Reentry).cast_mut().cast();
    // SAFETY: valid strings, the re-entering callback and its environment.
    let c = unsafe {
        inst(
            c"re".as_ptr(),
            token.as_ptr(),
            ptr::null(),
            false,
            true,
            false,
            false,
            ptr::null(),
            0,
            env,
            Some(reentering_logger),
            ptr::null(),
        )
    };
    assert!(!c.is_null());
    r.instance.store(c, std::sync::atomic::Ordering::SeqCst);
    let enter: EnterInitFn = f.sym("fmi3EnterInitializationMode");
    // SAFETY: a live instance; its event log calls back into it.
    assert_eq!(unsafe { enter(c, false, 0.0, 0.0, false, 0.0) }, OK);
    assert_eq!(
        r.nested.load(std::sync::atomic::Ordering::SeqCst),
        ERROR,
        "the nested call was refused"
    );
    r.instance
        .store(ptr::null_mut(), std::sync::atomic::Ordering::SeqCst);
    let exit: UnitFn = f.sym("fmi3ExitInitializationMode");
    let free: FreeFn = f.sym("fmi3FreeInstance");
    // SAFETY: the instance was not disturbed by the refused call; freed once.
    unsafe {
        assert_eq!(exit(c), OK);
        free(c);
    }
}

#[test]
fn s2_through_fmi3_is_bit_identical_to_fmi2() {
    let steps = 25_000; // 25 s: the +1 kg payload event at 20 s included
    let (c, p) = (Inst3::new(controller()), Inst3::new(plant()));
    let three = s2::trajectory(&c, &p, steps);
    let scen = abi_support::closed_loop::Scenario::s2(steps as f64 * 1e-3);
    let c2 = abi_support::controller().instantiate("c", C::INFO.guid);
    let p2 = abi_support::plant().instantiate("p", P::INFO.guid);
    let two = scen.trajectory(&c2, &p2);
    assert_eq!(two.len(), three.len());
    if let Some(k) = (0..steps).find(|&k| two[k] != three[k]) {
        panic!(
            "first difference at step {k}: FMI 2.0 {:?} vs FMI 3.0 {:?}",
            two[k], three[k]
        );
    }
    // The payload event happened inside the run: m_hat moved towards the new mass.
    assert!(f64::from_bits(three[steps - 1][1]) > 2.5);
}

#[test]
fn sixty_four_instances_on_eight_threads_match_the_serial_run() {
    let steps = 1500;
    let (c, p) = (Inst3::new(controller()), Inst3::new(plant()));
    let serial = s2::trajectory(&c, &p, steps);
    let results: Vec<Vec<s2::Record>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..8)
            .map(|_| {
                scope.spawn(|| {
                    let pairs: Vec<_> = (0..8)
                        .map(|_| (Inst3::new(controller()), Inst3::new(plant())))
                        .collect();
                    for (c, p) in &pairs {
                        s2::init(c, p);
                    }
                    // Interleave the eight loops of this thread step by step.
                    let mut out: Vec<Vec<s2::Record>> =
                        (0..8).map(|_| Vec::with_capacity(steps)).collect();
                    for k in 0..steps {
                        for (j, (c, p)) in pairs.iter().enumerate() {
                            out[j].push(s2::step(c, p, k));
                        }
                    }
                    out
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a loop thread panicked"))
            .collect()
    });
    assert_eq!(results.len(), 64);
    for (i, r) in results.iter().enumerate() {
        assert!(
            r == &serial,
            "instance pair {i} differs from the serial run"
        );
    }
}
