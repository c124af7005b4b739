//! What both benchmarks measure, written once: the plain-Rust calls (the floor) and the same work
//! through the C ABI of the BUILT libraries (`target/release/lib*.so`, from `cargo fmu test`),
//! loaded with libloading and driven through the resolved `fmi2*` function pointers exactly as
//! an importer does (the loader and the FMI declarations are `tests/abi_support`).
//!
//! Inputs are S2-like (SPEC section 4): hover at 5 m with m = 2 kg. The controller cases replay
//! the measured altitude and velocity of a plain-Rust closed loop of S2 (0-25 s at 1 ms, the
//! +1 kg payload event at 20 s included), cycling through it; the plant cases close the loop
//! with a one-line PD thrust so that the plant stays near 5 m however many steps a benchmark
//! takes. Instances are set up like the harness's: logging off except `logStatus*`. The FMI 3.0
//! controller tick (`fmi3.rs`) is the same tick through the FMI 3.0 library.
#![allow(dead_code)]

#[path = "../../tests/abi_support/mod.rs"]
pub mod abi_support;
pub mod bare_c;
pub mod fmi3;
pub mod timing;

use abi_support::{DoStepFn, Fmu, GetRealFn, Instance, OK, SetRealFn, fmi2Component, fmi2FMUstate};
use hoverload::core::model::StepContext;
use hoverload::core::{Category, Model, Status};
use hoverload::models::controller::AltitudeController;
use hoverload::models::controller::law::{self, Inputs, Params, States};
use hoverload::models::plant::QuadrotorPlant;
use std::ffi::c_char;
use std::hint::black_box;

/// Communication step of every case [s].
pub const H: f64 = 1e-3;
/// Length of the replayed S2 input sequence (25 s at 1 ms).
pub const S2_STEPS: usize = 25_000;

/// Value reference of `name` in model `M`'s table (the same table the XML is written from).
pub fn vr<M: Model>(name: &str) -> u32 {
    M::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{} has no variable {name}", M::INFO.model_identifier))
        .vr
}

/// S2's plant parameters (SPEC section 4; python/src/hoverload/scenarios.py).
pub const S2_PLANT: &[(&str, f64)] = &[
    ("z_start", 5.0),
    ("vz_start", 0.0),
    ("m_start", 2.0),
    ("load_time_1", 20.0),
    ("load_delta_1", 1.0),
    ("load_time_2", 40.0),
    ("load_delta_2", -0.5),
];

fn quiet_emit(_: Status, _: Category, _: std::fmt::Arguments<'_>) {}

/// A closed loop of S2 in plain Rust (models stepped directly): the controller's (z, vz) per step.
pub fn s2_inputs() -> Vec<(f64, f64)> {
    let mut ctrl = AltitudeController::with_start_values();
    let mut plant = QuadrotorPlant::with_start_values();
    for &(name, value) in S2_PLANT {
        set_plant_param(&mut plant, name, value);
    }
    let mut emit = quiet_emit;
    let mut ctx = StepContext::new(&mut emit);
    ctrl.inputs.z = 5.0;
    ctrl.inputs.z_ref = 5.0;
    ctrl.initialize(0.0, &mut ctx);
    plant.inputs.thrust = ctrl.outputs.thrust;
    plant.initialize(0.0, &mut ctx);
    let mut out = Vec::with_capacity(S2_STEPS);
    for k in 0..S2_STEPS {
        let t = k as f64 * H;
        ctrl.inputs.z = plant.outputs.z;
        ctrl.inputs.vz = plant.outputs.vz;
        out.push((ctrl.inputs.z, ctrl.inputs.vz));
        ctrl.do_step(t, H, &mut ctx);
        plant.inputs.thrust = ctrl.outputs.thrust;
        plant.do_step(t, H, &mut ctx);
    }
    out
}

fn set_plant_param(plant: &mut QuadrotorPlant, name: &str, value: f64) {
    let v = &QuadrotorPlant::variables()[vr::<QuadrotorPlant>(name) as usize];
    match &v.kind {
        hoverload::core::Kind::Real { access, .. } => *access(plant) = value,
        _ => panic!("{name} is not Real"),
    }
}

/// The PD thrust that holds the plant near 5 m in the plant cases (a few flops).
#[inline(always)]
pub fn pd_thrust(z: f64, vz: f64) -> f64 {
    2.0 * 9.8 - 40.0 * (z - 5.0) - 12.0 * vz
}

/// `z` with a data dependency on `prev` and no numerical effect: `prev`'s bits are masked by a
/// zero the compiler cannot see through. In a closed loop a tick cannot start before the previous
/// tick's thrust has gone through the plant; replayed inputs let the CPU overlap consecutive
/// ticks of the plain law, which no closed loop can. The `*_chained` cases measure that floor.
#[inline(always)]
pub fn chained(z: f64, prev: f64) -> f64 {
    f64::from_bits(z.to_bits() | (prev.to_bits() & black_box(0u64)))
}

// ----- plain Rust ---------------------------------------------------------------------------------

/// The controller law as plain functions: `law::sample` + `law::advance`.
pub struct PlainLaw {
    pub inputs: Vec<(f64, f64)>,
    pub k: usize,
    pub inp: Inputs,
    pub p: Params,
    pub st: States,
}

impl PlainLaw {
    pub fn new(inputs: Vec<(f64, f64)>) -> Self {
        PlainLaw {
            inputs,
            k: 0,
            inp: Inputs {
                z_ref: 5.0,
                ..Inputs::default()
            },
            p: Params::default(),
            st: States {
                m_hat: 2.0,
                d_hat: 0.0,
                st_integral: 0.0,
            },
        }
    }
    /// One sample: the same 3 inputs in, the same 4 outputs out as the C-ABI tick.
    #[inline(always)]
    pub fn tick(&mut self) -> [f64; 4] {
        let (z, vz) = self.inputs[self.k];
        self.k = if self.k + 1 == self.inputs.len() {
            0
        } else {
            self.k + 1
        };
        self.inp.z = black_box(z);
        self.inp.vz = black_box(vz);
        self.inp.z_ref = black_box(5.0);
        let smp = law::sample(&self.inp, &self.p, &self.st);
        let out = [smp.thrust, self.st.m_hat, self.st.d_hat, smp.s];
        law::advance(&mut self.st, &smp, &self.p, H);
        black_box(out)
    }
    /// [`PlainLaw::tick`] with `z` depending on the previous tick's thrust (see [`chained`]).
    #[inline(always)]
    pub fn tick_chained(&mut self, prev: &mut f64) {
        let k = self.k;
        self.inputs[k].0 = chained(self.inputs[k].0, *prev);
        *prev = self.tick()[0];
    }
}

/// The controller struct stepped through `Model::do_step` (the trait path, no FMI layer).
pub struct PlainController {
    pub inputs: Vec<(f64, f64)>,
    pub k: usize,
    pub m: AltitudeController,
    pub t: f64,
}

impl PlainController {
    pub fn new(inputs: Vec<(f64, f64)>) -> Self {
        let mut m = AltitudeController::with_start_values();
        m.inputs.z = 5.0;
        m.inputs.z_ref = 5.0;
        let mut emit = quiet_emit;
        m.initialize(0.0, &mut StepContext::new(&mut emit));
        PlainController {
            inputs,
            k: 0,
            m,
            t: 0.0,
        }
    }
    #[inline(always)]
    pub fn tick(&mut self) -> [f64; 4] {
        let (z, vz) = self.inputs[self.k];
        self.k = if self.k + 1 == self.inputs.len() {
            0
        } else {
            self.k + 1
        };
        self.m.inputs.z = black_box(z);
        self.m.inputs.vz = black_box(vz);
        self.m.inputs.z_ref = black_box(5.0);
        let mut emit = quiet_emit;
        let mut ctx = StepContext::new(&mut emit);
        black_box(self.m.do_step(self.t, H, &mut ctx));
        self.t += H;
        let o = &self.m.outputs;
        black_box([o.thrust, o.m_hat, o.d_hat, o.s])
    }
}

/// The plant struct stepped through `Model::do_step` (RK4 sub-step and outputs included).
pub struct PlainPlant {
    pub m: QuadrotorPlant,
    pub t: f64,
}

impl PlainPlant {
    pub fn new() -> Self {
        let mut m = QuadrotorPlant::with_start_values();
        for &(name, value) in S2_PLANT {
            set_plant_param(&mut m, name, value);
        }
        m.inputs.thrust = 19.6;
        let mut emit = quiet_emit;
        m.initialize(0.0, &mut StepContext::new(&mut emit));
        PlainPlant { m, t: 0.0 }
    }
    /// Set thrust, one 1 ms step, read z and vz.
    #[inline(always)]
    pub fn step(&mut self) -> [f64; 2] {
        self.m.inputs.thrust = black_box(pd_thrust(self.m.outputs.z, self.m.outputs.vz));
        let mut emit = quiet_emit;
        let mut ctx = StepContext::new(&mut emit);
        black_box(self.m.do_step(self.t, H, &mut ctx));
        self.t += H;
        black_box([self.m.outputs.z, self.m.outputs.vz])
    }
}

impl Default for PlainPlant {
    fn default() -> Self {
        Self::new()
    }
}

// ----- through the C ABI --------------------------------------------------------------------------

/// An instance set up like the harness's: fmi2Instantiate, logging switched off but for the
/// `logStatus*` categories, fmi2SetupExperiment, fmi2EnterInitializationMode.
fn harness_instance(fmu: &'static Fmu, name: &str, guid: &str) -> Instance {
    let inst = fmu.instantiate(name, guid);
    assert_eq!(inst.set_debug_logging(false, &[]), OK);
    let cats = [
        "logStatusWarning",
        "logStatusDiscard",
        "logStatusError",
        "logStatusFatal",
    ];
    assert_eq!(inst.set_debug_logging(true, &cats), OK);
    assert_eq!(inst.setup_experiment(0.0, None), OK);
    assert_eq!(inst.enter_init(), OK);
    inst
}

fn check(status: i32, what: &str, inst: &Instance) {
    assert!(
        status <= 1,
        "{what} returned {status}; log:\n{}",
        inst.log_dump()
    );
}

/// The controller tick of every C-ABI case, whatever library implements it: fmi2SetReal(z, vz,
/// z_ref) + fmi2DoStep + fmi2GetReal(thrust, m_hat, d_hat, s) through resolved function pointers,
/// the inputs replayed from S2.
pub struct ControllerTicks {
    pub set_real: SetRealFn,
    pub do_step: DoStepFn,
    pub get_real: GetRealFn,
    pub c: fmi2Component,
    pub inputs: Vec<(f64, f64)>,
    pub k: usize,
    pub t: f64,
    pub in_vr: [u32; 3],
    pub out_vr: [u32; 4],
    pub in_val: [f64; 3],
    pub out_val: [f64; 4],
}

impl ControllerTicks {
    /// The ticks of the FMU `fmu`'s instance `c`, with the AltitudeController's value references.
    pub fn of_fmu(fmu: &Fmu, c: fmi2Component, inputs: Vec<(f64, f64)>) -> Self {
        type C = AltitudeController;
        ControllerTicks {
            set_real: fmu.fmi2SetReal,
            do_step: fmu.fmi2DoStep,
            get_real: fmu.fmi2GetReal,
            c,
            inputs,
            k: 0,
            t: 0.0,
            in_vr: [vr::<C>("z"), vr::<C>("vz"), vr::<C>("z_ref")],
            out_vr: [
                vr::<C>("thrust"),
                vr::<C>("m_hat"),
                vr::<C>("d_hat"),
                vr::<C>("s"),
            ],
            in_val: [0.0, 0.0, 5.0],
            out_val: [0.0; 4],
        }
    }
    /// fmi2SetReal(z, vz, z_ref) + fmi2DoStep + fmi2GetReal(thrust, m_hat, d_hat, s).
    #[inline(always)]
    pub fn tick(&mut self) -> [f64; 4] {
        let (z, vz) = self.inputs[self.k];
        self.k = if self.k + 1 == self.inputs.len() {
            0
        } else {
            self.k + 1
        };
        self.in_val = [z, vz, 5.0];
        let c = self.c;
        // SAFETY: a live instance of the library these functions come from; arrays of the
        // lengths passed.
        let s = unsafe {
            (self.set_real)(c, self.in_vr.as_ptr(), 3, self.in_val.as_ptr())
                | (self.do_step)(c, self.t, H, 1)
                | (self.get_real)(c, self.out_vr.as_ptr(), 4, self.out_val.as_mut_ptr())
        };
        debug_assert_eq!(s, OK);
        black_box(s);
        self.t += H;
        black_box(self.out_val)
    }
    /// [`ControllerTicks::tick`] with `z` depending on the previous tick's thrust.
    #[inline(always)]
    pub fn tick_chained(&mut self, prev: &mut f64) {
        let k = self.k;
        self.inputs[k].0 = chained(self.inputs[k].0, *prev);
        *prev = self.tick()[0];
    }
}

/// One AltitudeController instance driven through the library's exported functions.
pub struct AbiController {
    pub inst: Instance,
    pub ticks: ControllerTicks,
}

impl AbiController {
    pub fn new(inputs: Vec<(f64, f64)>) -> Self {
        Self::with_fmu(abi_support::controller(), inputs)
    }
    /// [`AbiController::new`] on another build of the library (e.g. a "before" build loaded
    /// beside the current one, for before/after ratios in one process).
    pub fn with_fmu(fmu: &'static Fmu, inputs: Vec<(f64, f64)>) -> Self {
        Self::with_fmu_guid(fmu, AltitudeController::INFO.guid, inputs)
    }
    /// [`AbiController::with_fmu`] for a build with another GUID (before a change of the
    /// interface, e.g. SPEC v2's).
    pub fn with_fmu_guid(fmu: &'static Fmu, guid: &str, inputs: Vec<(f64, f64)>) -> Self {
        type C = AltitudeController;
        let inst = harness_instance(fmu, "ctrl", guid);
        let ticks = ControllerTicks::of_fmu(fmu, inst.c, inputs);
        check(
            inst.set_real(&[vr::<C>("m_hat_start")], &[2.0]),
            "set m_hat_start",
            &inst,
        );
        check(
            inst.set_real(&ticks.in_vr, &[5.0, 0.0, 5.0]),
            "set inputs",
            &inst,
        );
        check(inst.exit_init(), "exit init", &inst);
        AbiController { inst, ticks }
    }
    /// [`AbiController::with_fmu`] with the call guard's bias to this thread revoked: one call
    /// from another thread first, so that every call takes the guard's compare-exchange path
    /// (src/ffi/guard.rs), as everywhere the bias is not available. The same library, the
    /// same code path as a build without `membarrier`.
    pub fn revoked(fmu: &'static Fmu, inputs: Vec<(f64, f64)>) -> Self {
        let x = Self::with_fmu(fmu, inputs);
        let (c, vr) = (x.inst.c as usize, x.ticks.out_vr[0]);
        let status = std::thread::spawn(move || {
            let mut v = 0.0;
            // SAFETY: a live instance, one value reference and room for one value; no other
            // call runs on it meanwhile (this thread is joined before the next).
            unsafe { (fmu.fmi2GetReal)(c as fmi2Component, &vr, 1, &mut v) }
        })
        .join()
        .expect("the revoking call");
        assert_eq!(status, OK, "the call from another thread was refused");
        x
    }
    #[inline(always)]
    pub fn tick(&mut self) -> [f64; 4] {
        self.ticks.tick()
    }
    #[inline(always)]
    pub fn tick_chained(&mut self, prev: &mut f64) {
        self.ticks.tick_chained(prev)
    }
}

/// One QuadrotorPlant instance (S2 parameters) driven through the library's exported functions.
pub struct AbiPlant {
    pub inst: Instance,
    pub t: f64,
    pub thrust_vr: [u32; 1],
    pub out_vr: [u32; 2],
    pub out_val: [f64; 2],
}

impl AbiPlant {
    pub fn new() -> Self {
        type P = QuadrotorPlant;
        let inst = harness_instance(abi_support::plant(), "plant", P::INFO.guid);
        for &(name, value) in S2_PLANT {
            check(inst.set_real(&[vr::<P>(name)], &[value]), name, &inst);
        }
        let thrust_vr = [vr::<P>("thrust")];
        check(inst.set_real(&thrust_vr, &[19.6]), "set thrust", &inst);
        check(inst.exit_init(), "exit init", &inst);
        let out_vr = [vr::<P>("z"), vr::<P>("vz")];
        let mut out_val = [0.0; 2];
        check(
            inst.get_real_into(&out_vr, &mut out_val),
            "get z, vz",
            &inst,
        );
        AbiPlant {
            inst,
            t: 0.0,
            thrust_vr,
            out_vr,
            out_val,
        }
    }
    /// fmi2SetReal(thrust) + fmi2DoStep(1 ms) + fmi2GetReal(z, vz).
    #[inline(always)]
    pub fn step(&mut self) -> [f64; 2] {
        let thrust = [pd_thrust(self.out_val[0], self.out_val[1])];
        let f = self.inst.fmu;
        let c = self.inst.c;
        // SAFETY: a live instance of this library; arrays of the lengths passed.
        let s = unsafe {
            (f.fmi2SetReal)(c, self.thrust_vr.as_ptr(), 1, thrust.as_ptr())
                | (f.fmi2DoStep)(c, self.t, H, 1)
                | (f.fmi2GetReal)(c, self.out_vr.as_ptr(), 2, self.out_val.as_mut_ptr())
        };
        debug_assert_eq!(s, OK);
        black_box(s);
        self.t += H;
        black_box(self.out_val)
    }
}

impl Default for AbiPlant {
    fn default() -> Self {
        Self::new()
    }
}

/// FMU-state calls on one instance, with the state handle and byte buffer reused as importers
/// do (one fmi2GetFMUstate to make the handle, outside any timing).
pub struct AbiStates {
    pub fmu: &'static Fmu,
    pub c: abi_support::fmi2Component,
    pub state: fmi2FMUstate,
    pub bytes: Vec<c_char>,
}

impl AbiStates {
    pub fn new(inst: &Instance) -> Self {
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        check(inst.get_fmu_state(&mut state), "fmi2GetFMUstate", inst);
        let mut size = 0usize;
        // SAFETY: a live instance and a state of it.
        let st = unsafe { (inst.fmu.fmi2SerializedFMUstateSize)(inst.c, state, &mut size) };
        check(st, "fmi2SerializedFMUstateSize", inst);
        AbiStates {
            fmu: inst.fmu,
            c: inst.c,
            state,
            bytes: vec![0; size],
        }
    }
    /// fmi2GetFMUstate into the existing handle + fmi2SetFMUstate from it.
    #[inline(always)]
    pub fn get_set(&mut self) -> i32 {
        let f = self.fmu;
        // SAFETY: a live instance and a state handle of it.
        black_box(unsafe {
            (f.fmi2GetFMUstate)(self.c, &mut self.state) | (f.fmi2SetFMUstate)(self.c, self.state)
        })
    }
    /// fmi2SerializedFMUstateSize + fmi2SerializeFMUstate + fmi2DeSerializeFMUstate into the
    /// existing handle (which drops the cached encoding, so every round encodes anew).
    #[inline(always)]
    pub fn serialize_round_trip(&mut self) -> i32 {
        let f = self.fmu;
        let mut size = 0usize;
        // SAFETY: a live instance, a state handle of it, a buffer of the size asked for.
        black_box(unsafe {
            let mut s = (f.fmi2SerializedFMUstateSize)(self.c, self.state, &mut size);
            if size > self.bytes.len() {
                self.bytes.resize(size, 0);
            }
            s |= (f.fmi2SerializeFMUstate)(self.c, self.state, self.bytes.as_mut_ptr(), size);
            s | (f.fmi2DeSerializeFMUstate)(self.c, self.bytes.as_ptr(), size, &mut self.state)
        })
    }
}

/// A Probe instance (the trivial model): the cost of the FMI layer alone for the same three
/// calls as the controller tick.
pub struct AbiProbe {
    pub inst: Instance,
    pub t: f64,
    pub in_vr: [u32; 3],
    pub out_vr: [u32; 4],
    pub in_val: [f64; 3],
    pub out_val: [f64; 4],
}

impl AbiProbe {
    pub fn new() -> Self {
        use hoverload::models::probe::Probe;
        let inst = harness_instance(abi_support::probe(), "probe", Probe::INFO.guid);
        check(inst.exit_init(), "exit init", &inst);
        let (u, y) = (vr::<Probe>("u"), vr::<Probe>("y"));
        AbiProbe {
            inst,
            t: 0.0,
            in_vr: [u; 3],
            out_vr: [y, u, y, u],
            in_val: [1.0, 2.0, 3.0],
            out_val: [0.0; 4],
        }
    }
    #[inline(always)]
    pub fn tick(&mut self) -> [f64; 4] {
        let f = self.inst.fmu;
        let c = self.inst.c;
        // SAFETY: a live instance of this library; arrays of the lengths passed.
        let s = unsafe {
            (f.fmi2SetReal)(c, self.in_vr.as_ptr(), 3, self.in_val.as_ptr())
                | (f.fmi2DoStep)(c, self.t, H, 1)
                | (f.fmi2GetReal)(c, self.out_vr.as_ptr(), 4, self.out_val.as_mut_ptr())
        };
        black_box(s);
        self.t += H;
        black_box(self.out_val)
    }
}

impl Default for AbiProbe {
    fn default() -> Self {
        Self::new()
    }
}
