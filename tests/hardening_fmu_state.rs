//! FMU states through the C ABI: taken at seeded random points of the closed-loop scenarios S2
//! and E1 (SPEC section 4), restored in memory into the same instances, restored into other
//! instances, and serialized/deserialized into fresh instances: the rest of every trajectory is
//! bit-identical to the uninterrupted run. Foreign, wrong-version, truncated, bit-flipped and
//! crafted bytes are refused with fmi2Error; the instance's values stay as they were and it
//! recovers with fmi2SetFMUstate.
//!
//! Build the libraries first:
//! `cargo build --release -p altitude-controller-fmu -p probe-fmu -p quadrotor-plant-fmu`.

mod abi_support;

use abi_support::closed_loop::{Record, Scenario, cvr, first_difference, pvr};
use abi_support::*;
use hoverload::core::{Kind, Model, Variable};
use hoverload::models::controller::AltitudeController;
use hoverload::models::plant::QuadrotorPlant;
use std::ptr;

fn plant_lib() -> &'static Fmu {
    plant()
}

fn controller_lib() -> &'static Fmu {
    controller()
}

fn ctrl_guid() -> &'static str {
    AltitudeController::INFO.guid
}

fn plant_guid() -> &'static str {
    QuadrotorPlant::INFO.guid
}

/// The value references the tests use are the tables' (by SPEC name).
#[test]
fn value_references_match_the_variable_tables() {
    fn check<M: Model>(names: &[(&str, u32)]) {
        let table: &[Variable<M>] = M::variables();
        for &(name, vr) in names {
            let v = table
                .iter()
                .find(|v| v.name == name)
                .unwrap_or_else(|| panic!("{}: no variable {name}", M::INFO.model_identifier));
            assert_eq!(v.vr, vr, "{}: {name}", M::INFO.model_identifier);
        }
    }
    check::<AltitudeController>(cvr::NAMES);
    check::<QuadrotorPlant>(pvr::NAMES);
}

/// Every Real, Integer and Boolean variable of model M, read through the C ABI, as bits.
fn all_values<M: Model>(inst: &Instance) -> Vec<(String, u64)> {
    let mut out = Vec::new();
    for v in M::variables() {
        let bits = match &v.kind {
            Kind::Real { .. } => inst.real(v.vr).to_bits(),
            Kind::Integer { .. } | Kind::Enumeration { .. } => {
                let (st, x) = inst.get_integer(&[v.vr]);
                assert_eq!(st, OK);
                x[0] as u64
            }
            Kind::Boolean { .. } => {
                let (st, x) = inst.get_boolean(&[v.vr]);
                assert_eq!(st, OK);
                x[0] as u64
            }
            Kind::String { .. } => continue,
        };
        out.push((v.name.to_owned(), bits));
    }
    out
}

struct Taken {
    k: usize,
    ctrl_state: fmi2FMUstate,
    plant_state: fmi2FMUstate,
    ctrl_bytes: Vec<u8>,
    plant_bytes: Vec<u8>,
}

/// The tail `k..` flown from the given instances, compared with the reference.
fn tail_matches(
    sc: &Scenario,
    how: &str,
    ctrl: &Instance,
    plant: &Instance,
    k: usize,
    reference: &[Record],
) {
    let mut tail = Vec::with_capacity(sc.steps - k);
    sc.run(ctrl, plant, k, sc.steps, |_, r| tail.push(*r));
    if let Some(d) = first_difference(&tail, &reference[k..]) {
        panic!(
            "{}: {how} at step {k}: the continued run differs: {d}",
            sc.name
        );
    }
}

/// Seeded random points of a scenario: take the states there during the reference run, then
/// continue from each point (a) after SetFMUstate into the same instances, (b) after
/// SetFMUstate of those in-memory states into other instances, (c) after DeSerializeFMUstate +
/// SetFMUstate into fresh instances; each tail must be bit-identical to the reference.
fn restore_at_random_points(sc: &Scenario, seed: u64, points: usize) {
    let mut rng = SplitMix64(seed);
    let mut ks: Vec<usize> = (0..points)
        .map(|_| 1 + rng.below(sc.steps as u64 - 2) as usize)
        .collect();
    ks.sort_unstable();
    ks.dedup();
    let ctrl = controller_lib().instantiate("ctrl", ctrl_guid());
    let plant = plant_lib().instantiate("plant", plant_guid());
    sc.init(&ctrl, &plant);
    let mut reference = Vec::with_capacity(sc.steps);
    let mut taken = Vec::new();
    for k in 0..sc.steps {
        if ks.contains(&k) {
            let (mut cs, mut ps) = (ptr::null_mut(), ptr::null_mut());
            assert_eq!(ctrl.get_fmu_state(&mut cs), OK);
            assert_eq!(plant.get_fmu_state(&mut ps), OK);
            taken.push(Taken {
                k,
                ctrl_bytes: ctrl.serialize(cs),
                plant_bytes: plant.serialize(ps),
                ctrl_state: cs,
                plant_state: ps,
            });
        }
        reference.push(sc.step(&ctrl, &plant, k));
    }
    assert!(taken.len() >= 2, "{}: too few points", sc.name);
    for t in &mut taken {
        // (a) the same instances, which are at the end of the run now.
        assert_eq!(ctrl.set_fmu_state(t.ctrl_state), OK, "{}", ctrl.log_dump());
        assert_eq!(
            plant.set_fmu_state(t.plant_state),
            OK,
            "{}",
            plant.log_dump()
        );
        tail_matches(
            sc,
            "SetFMUstate, same instances",
            &ctrl,
            &plant,
            t.k,
            &reference,
        );
        // (b) the in-memory states into two other instances (fresh: instantiated).
        let c2 = controller_lib().instantiate("ctrl_b", ctrl_guid());
        let p2 = plant_lib().instantiate("plant_b", plant_guid());
        assert_eq!(c2.set_fmu_state(t.ctrl_state), OK, "{}", c2.log_dump());
        assert_eq!(p2.set_fmu_state(t.plant_state), OK, "{}", p2.log_dump());
        tail_matches(
            sc,
            "SetFMUstate into other instances",
            &c2,
            &p2,
            t.k,
            &reference,
        );
        // (c) bytes, deserialized by fresh instances of the same FMUs.
        let c3 = controller_lib().instantiate("ctrl_c", ctrl_guid());
        let p3 = plant_lib().instantiate("plant_c", plant_guid());
        let (mut cs, mut ps) = (ptr::null_mut(), ptr::null_mut());
        assert_eq!(
            c3.deserialize(&t.ctrl_bytes, &mut cs),
            OK,
            "{}",
            c3.log_dump()
        );
        assert_eq!(
            p3.deserialize(&t.plant_bytes, &mut ps),
            OK,
            "{}",
            p3.log_dump()
        );
        // A deserialized state serializes to the same bytes.
        assert_eq!(
            c3.serialize(cs),
            t.ctrl_bytes,
            "controller bytes round trip"
        );
        assert_eq!(p3.serialize(ps), t.plant_bytes, "plant bytes round trip");
        assert_eq!(c3.set_fmu_state(cs), OK);
        assert_eq!(p3.set_fmu_state(ps), OK);
        tail_matches(
            sc,
            "DeSerializeFMUstate into fresh instances",
            &c3,
            &p3,
            t.k,
            &reference,
        );
        assert_eq!(c3.free_fmu_state(&mut cs), OK);
        assert_eq!(p3.free_fmu_state(&mut ps), OK);
        assert_eq!(ctrl.free_fmu_state(&mut t.ctrl_state), OK);
        assert_eq!(plant.free_fmu_state(&mut t.plant_state), OK);
        assert!(t.ctrl_state.is_null() && t.plant_state.is_null());
    }
}

#[test]
fn s2_restore_at_random_points_is_bit_identical() {
    restore_at_random_points(&Scenario::s2(60.0), 0x5eed_0002, 4);
}

#[test]
fn e1_restore_at_random_points_is_bit_identical() {
    // Loads +1 kg at 10 s and -1.5 kg at 30 s; one point is forced just before each event.
    let sc = Scenario::e1(45.0, 0xe1e1_0001);
    restore_at_random_points(&sc, 0x5eed_00e1, 4);
    // Right at the events (the step that crosses them starts at 9.999 s and 29.999 s).
    let ctrl = controller_lib().instantiate("ctrl", ctrl_guid());
    let plant = plant_lib().instantiate("plant", plant_guid());
    let reference = sc.trajectory(&ctrl, &plant);
    for k in [9_999usize, 10_000, 29_999, 30_000] {
        let c = controller_lib().instantiate("c", ctrl_guid());
        let p = plant_lib().instantiate("p", plant_guid());
        sc.init(&c, &p);
        sc.run(&c, &p, 0, k, |_, _| {});
        let (mut cs, mut ps) = (ptr::null_mut(), ptr::null_mut());
        assert_eq!(c.get_fmu_state(&mut cs), OK);
        assert_eq!(p.get_fmu_state(&mut ps), OK);
        let (cb, pb) = (c.serialize(cs), p.serialize(ps));
        let c2 = controller_lib().instantiate("c2", ctrl_guid());
        let p2 = plant_lib().instantiate("p2", plant_guid());
        let (mut cs2, mut ps2) = (ptr::null_mut(), ptr::null_mut());
        assert_eq!(c2.deserialize(&cb, &mut cs2), OK);
        assert_eq!(p2.deserialize(&pb, &mut ps2), OK);
        assert_eq!(c2.set_fmu_state(cs2), OK);
        assert_eq!(p2.set_fmu_state(ps2), OK);
        let mut tail = Vec::new();
        sc.run(&c2, &p2, k, (k + 2000).min(sc.steps), |_, r| tail.push(*r));
        assert_eq!(
            first_difference(&tail, &reference[k..k + tail.len()]),
            None,
            "E1 restored at step {k}"
        );
        for (i, s) in [
            (&c, &mut cs),
            (&p, &mut ps),
            (&c2, &mut cs2),
            (&p2, &mut ps2),
        ] {
            assert_eq!(i.free_fmu_state(s), OK);
        }
    }
}

/// fmi2GetFMUstate into an existing state overwrites it; the old encoding is not reused.
#[test]
fn get_fmu_state_into_an_existing_state_overwrites_it() {
    let sc = Scenario::s2(1.0);
    let ctrl = controller_lib().instantiate("ctrl", ctrl_guid());
    let plant = plant_lib().instantiate("plant", plant_guid());
    sc.init(&ctrl, &plant);
    let mut ps = ptr::null_mut();
    assert_eq!(plant.get_fmu_state(&mut ps), OK);
    let first = plant.serialize(ps);
    sc.run(&ctrl, &plant, 0, 500, |_, _| {});
    let same = ps;
    assert_eq!(plant.get_fmu_state(&mut ps), OK);
    assert_eq!(
        ps, same,
        "a new state was allocated instead of reusing the given one"
    );
    let second = plant.serialize(ps);
    assert_ne!(
        first, second,
        "the serialization of the overwritten state is stale"
    );
    assert_eq!(plant.free_fmu_state(&mut ps), OK);
}

// ----- refused bytes ------------------------------------------------------------------------------

/// Recompute the CRC-32 (the last 4 bytes) over everything before it.
fn fix_crc(b: &mut [u8]) {
    let n = b.len() - 4;
    let crc = crc32(&b[..n]);
    b[n..].copy_from_slice(&crc.to_le_bytes());
}

/// CRC-32 (IEEE 802.3, reflected, as zlib), written out here so that the test does not share
/// the FMU's implementation.
fn crc32(data: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in data {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xedb8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// Offset of the first byte after the header and the GUID (phase byte).
fn body_start(b: &[u8]) -> usize {
    let glen = u32::from_le_bytes(b[16..20].try_into().unwrap()) as usize;
    20 + glen
}

/// One FMU's refusal checks. `donor` makes a state of the same FMU at stepComplete, `other`
/// the bytes of the other FMU.
fn refusals<M: Model>(
    make: impl Fn(&str) -> Instance,
    step: impl Fn(&Instance, usize),
    other: &[u8],
) {
    let name = M::INFO.model_identifier;
    let inst = make("victim");
    for k in 0..50 {
        step(&inst, k);
    }
    let mut good = ptr::null_mut();
    assert_eq!(inst.get_fmu_state(&mut good), OK);
    let bytes = inst.serialize(good);
    // The continuation after the good state, for comparison after recovery.
    let continuation: Vec<Vec<(String, u64)>> = (50..60)
        .map(|k| {
            step(&inst, k);
            all_values::<M>(&inst)
        })
        .collect();
    assert_eq!(inst.set_fmu_state(good), OK);
    let before = all_values::<M>(&inst);

    let mut version = bytes.clone();
    version[8..10].copy_from_slice(&2u16.to_le_bytes());
    fix_crc(&mut version);
    let diff: Vec<usize> = (0..bytes.len())
        .filter(|&i| bytes[i] != version[i])
        .collect();
    assert!(
        diff.iter().all(|&i| i == 8 || i >= bytes.len() - 4),
        "{name}: the version patch changed more than the version and the CRC: {diff:?}"
    );
    assert_eq!(
        crc32(&bytes[..bytes.len() - 4]).to_le_bytes(),
        bytes[bytes.len() - 4..],
        "{name}: the FMU's checksum is CRC-32 (IEEE)"
    );

    // Crafted: valid CRC, but a non-finite time, and a non-finite Real variable value.
    let at = body_start(&bytes);
    let mut nan_time = bytes.clone();
    nan_time[at + 2..at + 10].copy_from_slice(&f64::NAN.to_bits().to_le_bytes());
    fix_crc(&mut nan_time);
    let mut nan_value = bytes.clone();
    let first_real = at + 2 + 24; // the first table variable (a Real input of both models)
    nan_value[first_real..first_real + 8].copy_from_slice(&f64::INFINITY.to_bits().to_le_bytes());
    fix_crc(&mut nan_value);
    let mut nan_hidden = bytes.clone();
    // The controller's hidden state: m_hat, d_hat, I, the tilt flag, then the observer's x (3),
    // P (9), a_prev, h_prev and its flag (138 bytes); the plant's: 13 states, then Model
    // Exchange's mass (f64) and resting flag (u8).
    let ctrl = name == "AltitudeController";
    let hidden_at = bytes.len() - 4 - if ctrl { 17 * 8 + 2 } else { 13 * 8 + 8 + 1 };
    nan_hidden[hidden_at..hidden_at + 8].copy_from_slice(&f64::NAN.to_bits().to_le_bytes());
    fix_crc(&mut nan_hidden);
    // The controller's observer: an infinite z_hat (x[0], after m_hat, d_hat, I and the flag).
    let mut inf_filter = bytes.clone();
    if ctrl {
        let x0 = hidden_at + 3 * 8 + 1;
        inf_filter[x0..x0 + 8].copy_from_slice(&f64::INFINITY.to_bits().to_le_bytes());
        fix_crc(&mut inf_filter);
    }

    let mut cases: Vec<(String, Vec<u8>, &str)> = vec![
        (
            "bytes of the other FMU".into(),
            other.to_vec(),
            "state belongs to another model",
        ),
        (
            "format version 2".into(),
            version,
            "format version 2 is not supported (this FMU reads version 1)",
        ),
        (
            "truncated by one byte".into(),
            bytes[..bytes.len() - 1].to_vec(),
            "does not match the recorded length",
        ),
        (
            "truncated to the header".into(),
            bytes[..19].to_vec(),
            "19 bytes are too few for an FMU state",
        ),
        ("empty".into(), Vec::new(), "0 bytes are too few"),
        (
            "one byte appended".into(),
            [bytes.clone(), vec![0]].concat(),
            "does not match the recorded length",
        ),
        (
            "NaN time, valid CRC".into(),
            nan_time,
            "time NaN is not finite",
        ),
        (
            "infinite input value, valid CRC".into(),
            nan_value,
            "is not a valid value",
        ),
        (
            "NaN hidden state, valid CRC".into(),
            nan_hidden,
            "not finite",
        ),
    ];
    if ctrl {
        cases.push((
            "infinite observer state, valid CRC".into(),
            inf_filter,
            "observer state x = inf is not finite",
        ));
        // A state written by the v2 controller (its GUID; its hidden state had no observer) is
        // another model's: the GUID identifies the hidden layout.
        let (v3, v2) = (
            AltitudeController::INFO.guid.as_bytes(),
            b"{9d3e7a52-4c1b-4f08-a6d2-7e51b0c8f3a9}",
        );
        assert_eq!(v3.len(), v2.len());
        let at = (0..bytes.len() - v3.len())
            .find(|&i| &bytes[i..i + v3.len()] == v3)
            .expect("the GUID in the header");
        let mut old = bytes.clone();
        old[at..at + v2.len()].copy_from_slice(v2);
        fix_crc(&mut old);
        cases.push((
            "the v2 controller's GUID, valid CRC".into(),
            old,
            "state belongs to another model",
        ));
    }
    let mut rng = SplitMix64(0xb17f_11b5 ^ bytes.len() as u64);
    for _ in 0..12 {
        let bit = rng.below(bytes.len() as u64 * 8) as usize;
        let mut b = bytes.clone();
        b[bit / 8] ^= 1 << (bit % 8);
        cases.push((format!("bit {bit} flipped"), b, "refused: "));
    }
    // Deserialize into a new state and into an existing one; neither may change anything.
    let mut existing = ptr::null_mut();
    assert_eq!(inst.get_fmu_state(&mut existing), OK);
    let existing_bytes = inst.serialize(existing);
    for (what, b, reason) in &cases {
        for into_existing in [false, true] {
            inst.clear_log();
            let mut s = if into_existing {
                existing
            } else {
                ptr::null_mut()
            };
            let st = inst.deserialize(b, &mut s);
            let msg = format!(
                "{name}: {what} (into {} state)",
                if into_existing {
                    "an existing"
                } else {
                    "a new"
                }
            );
            assert_eq!(st, ERROR, "{msg}: accepted;\n{}", inst.log_dump());
            assert!(
                inst.log().iter().any(|e| e.status == ERROR
                    && e.message.starts_with("fmi2DeSerializeFMUstate: refused: ")
                    && e.message.contains(reason)),
                "{msg}: no reason containing {reason:?}:\n{}",
                inst.log_dump()
            );
            if into_existing {
                assert_eq!(s, existing, "{msg}: the state handle changed");
                assert_eq!(
                    inst.serialize(existing),
                    existing_bytes,
                    "{msg}: the existing state changed"
                );
            } else {
                assert!(s.is_null(), "{msg}: a state was handed out");
            }
            // fmi2GetReal & co. are allowed in error: nothing changed.
            assert_eq!(
                all_values::<M>(&inst),
                before,
                "{msg}: the instance's values changed"
            );
            // Recovery.
            assert_eq!(
                inst.set_fmu_state(good),
                OK,
                "{msg}: SetFMUstate after the refusal"
            );
        }
    }
    // After all that, the instance continues exactly as after the good state.
    for (i, want) in continuation.iter().enumerate() {
        step(&inst, 50 + i);
        assert_eq!(
            &all_values::<M>(&inst),
            want,
            "{name}: continuation step {}",
            50 + i
        );
    }
    assert_eq!(inst.free_fmu_state(&mut existing), OK);
    assert_eq!(inst.free_fmu_state(&mut good), OK);
}

fn ctrl_make(label: &str) -> Instance {
    let c = controller_lib().instantiate(label, ctrl_guid());
    assert_eq!(c.setup_experiment(0.0, None), OK);
    assert_eq!(c.enter_init(), OK);
    assert_eq!(c.set_real(&[cvr::Z_REF, cvr::M_HAT_START], &[5.0, 1.7]), OK);
    assert_eq!(c.exit_init(), OK);
    c
}

fn ctrl_step(c: &Instance, k: usize) {
    let t = k as f64 * 1e-3;
    assert_eq!(c.set_real(&[cvr::Z, cvr::VZ], &[4.0 + t, 0.5 - t]), OK);
    assert_eq!(c.do_step(t, 1e-3), OK, "{}", c.log_dump());
}

fn plant_make(label: &str) -> Instance {
    let p = plant_lib().instantiate(label, plant_guid());
    assert_eq!(p.setup_experiment(0.0, None), OK);
    assert_eq!(p.enter_init(), OK);
    assert_eq!(
        p.set_real(
            &[pvr::MOTOR_TAU, pvr::LOAD_TIME_1, pvr::LOAD_DELTA_1],
            &[0.02, 0.03, 0.5]
        ),
        OK
    );
    assert_eq!(p.exit_init(), OK);
    p
}

fn plant_step(p: &Instance, k: usize) {
    let t = k as f64 * 1e-3;
    assert_eq!(
        p.set_real(&[pvr::THRUST, pvr::TAU_X], &[30.0 + 100.0 * t, 0.01]),
        OK
    );
    assert_eq!(p.do_step(t, 1e-3), OK, "{}", p.log_dump());
}

fn bytes_of(make: fn(&str) -> Instance, step: fn(&Instance, usize)) -> Vec<u8> {
    let i = make("other");
    step(&i, 0);
    let mut s = ptr::null_mut();
    assert_eq!(i.get_fmu_state(&mut s), OK);
    let b = i.serialize(s);
    assert_eq!(i.free_fmu_state(&mut s), OK);
    b
}

#[test]
fn controller_refuses_bad_bytes_keeps_its_values_and_recovers() {
    let other = bytes_of(plant_make, plant_step);
    refusals::<AltitudeController>(ctrl_make, ctrl_step, &other);
}

#[test]
fn plant_refuses_bad_bytes_keeps_its_values_and_recovers() {
    let other = bytes_of(ctrl_make, ctrl_step);
    refusals::<QuadrotorPlant>(plant_make, plant_step, &other);
}

/// A state pointer of the other FMU (a foreign fmi2FMUstate, not bytes) is refused too.
#[test]
fn foreign_state_handles_are_refused() {
    let c = ctrl_make("c");
    let p = plant_make("p");
    let (mut cs, mut ps) = (ptr::null_mut(), ptr::null_mut());
    assert_eq!(c.get_fmu_state(&mut cs), OK);
    assert_eq!(p.get_fmu_state(&mut ps), OK);
    for (inst, foreign) in [(&c, ps), (&p, cs)] {
        inst.clear_log();
        assert_eq!(inst.set_fmu_state(foreign), ERROR);
        assert!(
            inst.log_contains(
                "fmi2SetFMUstate: FMUstate is NULL, freed, or does not belong to this FMU"
            ),
            "{}",
            inst.log_dump()
        );
        let mut size = 0usize;
        // SAFETY: a live (foreign) state pointer and a valid out pointer.
        let st = unsafe { (inst.fmu.fmi2SerializedFMUstateSize)(inst.c, foreign, &mut size) };
        assert_eq!(st, ERROR);
        let mut f = foreign;
        assert_eq!(inst.free_fmu_state(&mut f), ERROR, "a foreign state freed");
        assert_eq!(f, foreign);
    }
    assert_eq!(c.free_fmu_state(&mut cs), OK);
    assert_eq!(p.free_fmu_state(&mut ps), OK);
}
