//! No heap allocation per step: `fmi2SetReal`, `fmi2DoStep` and `fmi2GetReal` of both models
//! allocate nothing once an instance runs, shown with a counting `#[global_allocator]`.
//!
//! The models are driven through the safe `hoverload::fmi2::Instance<M>` (the trait path) with a
//! `LogSink` that does nothing and the logging an importer such as the harness switches on
//! (`logStatus*`), over the closed loop of S2 (SPEC section 4) at 1 ms: 1 s of warm-up, then
//! 59 s counted, the two payload events included. The same is shown for the C entry points of
//! `hoverload::fmi2::abi` (monomorphised into this test binary, so that their allocations go
//! through the counting allocator too), and for FMU states got and set into existing handles.
//!
//! Allocations are counted per thread (only while the counting thread has armed it), so tests
//! running in parallel do not see each other's.

use hoverload::core::{Category, LogSink, Model, Status};
use hoverload::fmi2::Instance;
use hoverload::fmi2::abi::{self, fmi2CallbackFunctions, fmi2Component};
use hoverload::fmi2::snapshot::Snapshot;
use hoverload::models::controller::AltitudeController as Ctl;
use hoverload::models::plant::QuadrotorPlant as Plant;
use std::ffi::{CString, c_char, c_void};

mod alloc_support;
use alloc_support::heap_ops;

#[test]
fn the_counter_sees_allocations() {
    let (v, n) = heap_ops(|| std::hint::black_box(vec![1u8; 100]));
    drop(v);
    assert_eq!(n, 1);
}

// ----- fixtures -------------------------------------------------------------------------------------

struct Quiet;

impl LogSink for Quiet {
    fn log(&self, _: Status, _: Category, _: &str) {}
}

const H: f64 = 1e-3;
const WARM_UP: usize = 1_000;
const STEPS: usize = 60_000;
const HARNESS_CATEGORIES: [&[u8]; 4] = [
    b"logStatusWarning",
    b"logStatusDiscard",
    b"logStatusError",
    b"logStatusFatal",
];

fn vr<M: Model>(name: &str) -> u32 {
    M::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
}

fn instance<M: Model>(params: &[(&str, f64)], inputs: &[(&str, f64)]) -> Instance<M> {
    let mut inst = Instance::<M>::new("alloc".into(), Box::new(Quiet), false);
    assert_eq!(
        inst.set_debug_logging(true, &HARNESS_CATEGORIES),
        Ok(Status::Ok)
    );
    assert_eq!(inst.setup_experiment(0.0, None), Ok(Status::Ok));
    assert_eq!(inst.enter_initialization_mode(), Ok(Status::Ok));
    for &(name, value) in params.iter().chain(inputs) {
        assert_eq!(inst.set_real(&[vr::<M>(name)], &[value]), Ok(Status::Ok));
    }
    assert!(inst.exit_initialization_mode().is_ok());
    inst
}

const S2_PLANT: &[(&str, f64)] = &[
    ("z_start", 5.0),
    ("m_start", 2.0),
    ("load_time_1", 20.0),
    ("load_delta_1", 1.0),
    ("load_time_2", 40.0),
    ("load_delta_2", -0.5),
];

/// The per-step calls of a Gauss-Seidel master (python/src/hoverload/master.py), array sizes
/// included: controller set 7, step, get 5 (+ the Boolean), plant set 1, step, get 7.
struct Loop {
    ctrl: Instance<Ctl>,
    plant: Instance<Plant>,
    c_in: [u32; 7],
    c_out: [u32; 5],
    c_sat: [u32; 1],
    p_in: [u32; 1],
    p_out: [u32; 7],
    plant_out: [f64; 7],
    ctrl_out: [f64; 5],
    k: usize,
}

impl Loop {
    fn new() -> Self {
        let ctrl = instance::<Ctl>(&[("m_hat_start", 2.0)], &[("z", 5.0), ("z_ref", 5.0)]);
        let mut c_out_vals = [0.0; 5];
        let mut c = ctrl;
        let c_out = ["thrust", "m_hat", "d_hat", "s", "e"].map(vr::<Ctl>);
        assert_eq!(c.get_real(&c_out, &mut c_out_vals), Ok(Status::Ok));
        let mut plant = instance::<Plant>(S2_PLANT, &[("thrust", c_out_vals[0])]);
        let p_out = ["z", "vz", "az", "mass", "d", "phi", "theta"].map(vr::<Plant>);
        let mut plant_out = [0.0; 7];
        assert_eq!(plant.get_real(&p_out, &mut plant_out), Ok(Status::Ok));
        Loop {
            ctrl: c,
            plant,
            c_in: ["phi", "theta", "z", "vz", "z_ref", "vz_ref", "az_ref"].map(vr::<Ctl>),
            c_out,
            c_sat: [vr::<Ctl>("saturated")],
            p_in: [vr::<Plant>("thrust")],
            p_out,
            plant_out,
            ctrl_out: c_out_vals,
            k: 0,
        }
    }

    fn step(&mut self) {
        let tc = self.k as f64 * H;
        let o = self.plant_out;
        let inputs = [o[5], o[6], o[0], o[1], 5.0, 0.0, 0.0];
        assert_eq!(self.ctrl.set_real(&self.c_in, &inputs), Ok(Status::Ok));
        assert_eq!(self.ctrl.do_step(tc, H), Ok(Status::Ok));
        assert_eq!(
            self.ctrl.get_real(&self.c_out, &mut self.ctrl_out),
            Ok(Status::Ok)
        );
        let mut sat = [0];
        assert_eq!(self.ctrl.get_boolean(&self.c_sat, &mut sat), Ok(Status::Ok));
        assert_eq!(
            self.plant.set_real(&self.p_in, &self.ctrl_out[..1]),
            Ok(Status::Ok)
        );
        assert_eq!(self.plant.do_step(tc, H), Ok(Status::Ok));
        assert_eq!(
            self.plant.get_real(&self.p_out, &mut self.plant_out),
            Ok(Status::Ok)
        );
        self.k += 1;
    }
}

// ----- the safe Instance<M> -------------------------------------------------------------------------

#[test]
fn set_step_get_of_both_models_allocate_nothing_over_s2() {
    let mut l = Loop::new();
    for _ in 0..WARM_UP {
        l.step();
    }
    let ((), n) = heap_ops(|| {
        for _ in WARM_UP..STEPS {
            l.step();
        }
    });
    assert_eq!(
        n,
        0,
        "{n} heap operations in {} steps of S2",
        STEPS - WARM_UP
    );
    // The loop really flew S2: the payload events happened (mass 2 + 1 - 0.5 kg) and the
    // controller holds the altitude.
    assert_eq!(l.plant_out[3], 2.5);
    assert!(
        (l.plant_out[0] - 5.0).abs() < 0.01,
        "z = {}",
        l.plant_out[0]
    );
}

#[test]
fn fmu_states_into_existing_snapshots_allocate_nothing() {
    let mut l = Loop::new();
    for _ in 0..WARM_UP {
        l.step();
    }
    let mut cs: Snapshot<Ctl> = l.ctrl.get_fmu_state(None).unwrap().unwrap();
    let mut ps: Snapshot<Plant> = l.plant.get_fmu_state(None).unwrap().unwrap();
    let mut cbuf = l
        .ctrl
        .serialize(
            hoverload::fmi2::state_machine::Func::SerializeFMUstate,
            &cs,
            Vec::new(),
        )
        .unwrap();
    let mut pbuf = l
        .plant
        .serialize(
            hoverload::fmi2::state_machine::Func::SerializeFMUstate,
            &ps,
            Vec::new(),
        )
        .unwrap();
    let ((), n) = heap_ops(|| {
        for _ in 0..1_000 {
            l.step();
            assert!(matches!(l.ctrl.get_fmu_state(Some(&mut cs)), Ok(None)));
            assert_eq!(l.ctrl.set_fmu_state(&cs), Ok(Status::Ok));
            assert!(matches!(l.plant.get_fmu_state(Some(&mut ps)), Ok(None)));
            assert_eq!(l.plant.set_fmu_state(&ps), Ok(Status::Ok));
            let f = hoverload::fmi2::state_machine::Func::SerializeFMUstate;
            cbuf = l.ctrl.serialize(f, &cs, std::mem::take(&mut cbuf)).unwrap();
            pbuf = l
                .plant
                .serialize(f, &ps, std::mem::take(&mut pbuf))
                .unwrap();
            cs = l.ctrl.deserialize(&cbuf).unwrap();
            ps = l.plant.deserialize(&pbuf).unwrap();
        }
    });
    assert_eq!(n, 0, "{n} heap operations in 1000 state round trips");
}

// ----- the C entry points ----------------------------------------------------------------------------

unsafe extern "C" fn quiet_logger(
    _env: *mut c_void,
    _instance: *const c_char,
    _status: i32,
    _category: *const c_char,
    _message: *const c_char,
) {
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    unsafe extern "C" {
        fn calloc(n: usize, size: usize) -> *mut c_void;
    }
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn release(p: *mut c_void) {
    unsafe extern "C" {
        fn free(p: *mut c_void);
    }
    unsafe { free(p) }
}

/// An instance made by `abi::instantiate` (logging as the harness sets it), initialised.
fn c_instance<M: Model>(cb: &fmi2CallbackFunctions, params: &[(&str, f64)]) -> fmi2Component {
    let name = CString::new("alloc").unwrap();
    let guid = CString::new(M::INFO.guid).unwrap();
    let res = CString::new("file:///tmp").unwrap();
    // SAFETY: valid C strings and callbacks that outlive the instance.
    let c =
        unsafe { abi::instantiate::<M>(name.as_ptr(), 1, guid.as_ptr(), res.as_ptr(), cb, 0, 0) };
    assert!(!c.is_null());
    let cats: Vec<CString> = HARNESS_CATEGORIES
        .iter()
        .map(|b| CString::new(*b).unwrap())
        .collect();
    let ptrs: Vec<*const c_char> = cats.iter().map(|c| c.as_ptr()).collect();
    // SAFETY: a live component; arrays of the lengths passed.
    unsafe {
        assert_eq!(
            abi::set_debug_logging::<M>(c, 1, ptrs.len(), ptrs.as_ptr()),
            0
        );
        assert_eq!(abi::setup_experiment::<M>(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(abi::enter_initialization_mode::<M>(c), 0);
        for &(name, value) in params {
            assert_eq!(abi::set_real::<M>(c, &vr::<M>(name), 1, &value), 0);
        }
        assert!(abi::exit_initialization_mode::<M>(c) <= 1);
    }
    c
}

#[test]
fn c_entry_points_allocate_nothing_over_s2() {
    let logger: unsafe extern "C" fn(
        *mut c_void,
        *const c_char,
        i32,
        *const c_char,
        *const c_char,
    ) = quiet_logger;
    let cb = fmi2CallbackFunctions {
        // SAFETY: the FMU calls the logger with no variadic arguments, for which the fixed and
        // the variadic signature agree (as in tests/abi_support).
        logger: Some(unsafe {
            std::mem::transmute::<
                unsafe extern "C" fn(*mut c_void, *const c_char, i32, *const c_char, *const c_char),
                abi::fmi2CallbackLogger,
            >(logger)
        }),
        allocate_memory: Some(allocate),
        free_memory: Some(release),
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let ctrl = c_instance::<Ctl>(&cb, &[("m_hat_start", 2.0), ("z", 5.0), ("z_ref", 5.0)]);
    let plant_init: Vec<(&str, f64)> = S2_PLANT.iter().copied().chain([("thrust", 19.6)]).collect();
    let plant = c_instance::<Plant>(&cb, &plant_init);
    let c_in = ["phi", "theta", "z", "vz", "z_ref", "vz_ref", "az_ref"].map(vr::<Ctl>);
    let c_out = ["thrust", "m_hat", "d_hat", "s", "e"].map(vr::<Ctl>);
    let c_sat = [vr::<Ctl>("saturated")];
    let p_in = [vr::<Plant>("thrust")];
    let p_out = ["z", "vz", "az", "mass", "d", "phi", "theta"].map(vr::<Plant>);
    let mut po = [0.0; 7];
    let mut co = [0.0; 5];
    let mut sat = [0];
    // SAFETY: live components; arrays of the lengths passed.
    let mut step = |k: usize| unsafe {
        let tc = k as f64 * H;
        assert_eq!(
            abi::get_real::<Plant>(plant, p_out.as_ptr(), 7, po.as_mut_ptr()),
            0
        );
        let inputs = [po[5], po[6], po[0], po[1], 5.0, 0.0, 0.0];
        assert_eq!(
            abi::set_real::<Ctl>(ctrl, c_in.as_ptr(), 7, inputs.as_ptr()),
            0
        );
        assert_eq!(abi::do_step::<Ctl>(ctrl, tc, H, 1), 0);
        assert_eq!(
            abi::get_real::<Ctl>(ctrl, c_out.as_ptr(), 5, co.as_mut_ptr()),
            0
        );
        assert_eq!(
            abi::get_boolean::<Ctl>(ctrl, c_sat.as_ptr(), 1, sat.as_mut_ptr()),
            0
        );
        assert_eq!(
            abi::set_real::<Plant>(plant, p_in.as_ptr(), 1, co.as_ptr()),
            0
        );
        assert_eq!(abi::do_step::<Plant>(plant, tc, H, 1), 0);
    };
    for k in 0..WARM_UP {
        step(k);
    }
    let ((), n) = heap_ops(|| {
        for k in WARM_UP..STEPS {
            step(k);
        }
    });
    assert_eq!(n, 0, "{n} heap operations in {} steps", STEPS - WARM_UP);
    // FMU states with the handle and the byte buffer reused, as importers do: after the first
    // round (which makes the handle and sizes the buffers) nothing allocates.
    let (c_ops, p_ops) = (
        state_round_trips::<Ctl>(ctrl),
        state_round_trips::<Plant>(plant),
    );
    assert_eq!(
        (c_ops, p_ops),
        (0, 0),
        "heap operations in 1000 FMU-state round trips"
    );
    // SAFETY: live components, not used again.
    unsafe {
        assert_eq!(
            abi::get_real::<Plant>(plant, p_out.as_ptr(), 7, po.as_mut_ptr()),
            0
        );
        abi::free_instance::<Ctl>(ctrl);
        abi::free_instance::<Plant>(plant);
    }
    assert_eq!(po[3], 2.5, "the payload events happened");
}

/// Heap operations of 1000 rounds of fmi2GetFMUstate + fmi2SetFMUstate +
/// fmi2SerializedFMUstateSize + fmi2SerializeFMUstate + fmi2DeSerializeFMUstate into the
/// existing handle, after one warm-up round.
fn state_round_trips<M: Model>(c: fmi2Component) -> u64 {
    let mut state: abi::fmi2FMUstate = std::ptr::null_mut();
    let mut bytes: Vec<c_char> = Vec::new();
    // SAFETY: a live component, a state handle of it, a buffer of the size asked for.
    let mut round = |bytes: &mut Vec<c_char>| unsafe {
        assert_eq!(abi::get_fmu_state::<M>(c, &mut state), 0);
        assert_eq!(abi::set_fmu_state::<M>(c, state), 0);
        let mut size = 0;
        assert_eq!(abi::serialized_fmu_state_size::<M>(c, state, &mut size), 0);
        if bytes.len() < size {
            bytes.resize(size, 0);
        }
        assert_eq!(
            abi::serialize_fmu_state::<M>(c, state, bytes.as_mut_ptr(), size),
            0
        );
        assert_eq!(
            abi::deserialize_fmu_state::<M>(c, bytes.as_ptr(), size, &mut state),
            0
        );
    };
    round(&mut bytes);
    let ((), n) = heap_ops(|| {
        for _ in 0..1_000 {
            round(&mut bytes);
        }
    });
    // SAFETY: a live component and a state handle of it.
    unsafe { assert_eq!(abi::free_fmu_state::<M>(c, &mut state), 0) };
    n
}
