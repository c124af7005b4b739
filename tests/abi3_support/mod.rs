//! Importer-side helpers for the FMI 3.0 C-ABI tests: load an FMU's FMI 3.0 shared library
//! (`target/release/lib<id>_fmi3.so`, built by `cargo fmu test`) with `libloading`, resolve the
//! functions of `fmi3Functions.h` by name, and drive instances through them as a C importer
//! would (own log callback, own arrays).
//!
//! Nothing here uses the `hoverload` crate's FMI 3.0 ABI types: the declarations are written
//! from the FMI 3.0.2 headers. Functions with the same C shape share one pointer type (array
//! element types as `void*`), so every one of them can be called with valid arguments.
#![allow(
    dead_code,
    non_camel_case_types,
    non_snake_case,
    clippy::missing_safety_doc
)]

pub mod header;

use hoverload::core::Model;
use hoverload::models::controller::AltitudeController;
use hoverload::models::plant::QuadrotorPlant;
use hoverload::models::probe::Probe;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::ptr;
use std::sync::{Mutex, OnceLock};

pub type fmi3Instance = *mut c_void;
pub type fmi3Status = c_int;
pub type fmi3Boolean = bool;
pub type fmi3String = *const c_char;

pub const OK: fmi3Status = 0;
pub const WARNING: fmi3Status = 1;
pub const DISCARD: fmi3Status = 2;
pub const ERROR: fmi3Status = 3;
pub const FATAL: fmi3Status = 4;

pub type LogFn = unsafe extern "C" fn(*mut c_void, fmi3Status, fmi3String, fmi3String);
pub type InstantiateCsFn = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    *const u32,
    usize,
    *mut c_void,
    Option<LogFn>,
    *const c_void,
) -> fmi3Instance;
pub type InstantiateMeFn = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    *mut c_void,
    Option<LogFn>,
) -> fmi3Instance;
pub type InstantiateSeFn = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    *mut c_void,
    Option<LogFn>,
    *const c_void,
    *const c_void,
    *const c_void,
) -> fmi3Instance;
pub type FreeFn = unsafe extern "C" fn(fmi3Instance);
pub type VersionFn = unsafe extern "C" fn() -> *const c_char;
/// `fmi3X(instance)`.
pub type UnitFn = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
pub type SetDebugLoggingFn =
    unsafe extern "C" fn(fmi3Instance, fmi3Boolean, usize, *const fmi3String) -> fmi3Status;
pub type EnterInitFn =
    unsafe extern "C" fn(fmi3Instance, fmi3Boolean, f64, f64, fmi3Boolean, f64) -> fmi3Status;
/// Every `fmi3Get<Type>` but Binary and Clock (values as `void*`).
pub type GetFn =
    unsafe extern "C" fn(fmi3Instance, *const u32, usize, *mut c_void, usize) -> fmi3Status;
/// Every `fmi3Set<Type>` but Binary and Clock.
pub type SetFn =
    unsafe extern "C" fn(fmi3Instance, *const u32, usize, *const c_void, usize) -> fmi3Status;
pub type GetBinaryFn = unsafe extern "C" fn(
    fmi3Instance,
    *const u32,
    usize,
    *mut usize,
    *mut c_void,
    usize,
) -> fmi3Status;
pub type SetBinaryFn = unsafe extern "C" fn(
    fmi3Instance,
    *const u32,
    usize,
    *const usize,
    *const c_void,
    usize,
) -> fmi3Status;
/// `fmi3GetClock`/`fmi3SetClock`, `fmi3GetShiftDecimal`, `fmi3SetIntervalDecimal`, ...: an
/// instance, value references and one array.
pub type VrArrayFn =
    unsafe extern "C" fn(fmi3Instance, *const u32, usize, *mut c_void) -> fmi3Status;
/// `fmi3GetIntervalDecimal`, `fmi3GetShiftFraction`, `fmi3SetIntervalFraction`, ...: two arrays.
pub type VrArray2Fn =
    unsafe extern "C" fn(fmi3Instance, *const u32, usize, *mut c_void, *mut c_void) -> fmi3Status;
pub type VrArray3Fn = unsafe extern "C" fn(
    fmi3Instance,
    *const u32,
    usize,
    *mut c_void,
    *mut c_void,
    *mut c_void,
) -> fmi3Status;
pub type NumberOfDepsFn = unsafe extern "C" fn(fmi3Instance, u32, *mut usize) -> fmi3Status;
pub type DepsFn = unsafe extern "C" fn(
    fmi3Instance,
    u32,
    *mut usize,
    *mut u32,
    *mut usize,
    *mut c_int,
    usize,
) -> fmi3Status;
pub type GetStateFn = unsafe extern "C" fn(fmi3Instance, *mut *mut c_void) -> fmi3Status;
pub type SetStateFn = unsafe extern "C" fn(fmi3Instance, *mut c_void) -> fmi3Status;
pub type StateSizeFn = unsafe extern "C" fn(fmi3Instance, *mut c_void, *mut usize) -> fmi3Status;
pub type SerializeFn =
    unsafe extern "C" fn(fmi3Instance, *mut c_void, *mut u8, usize) -> fmi3Status;
pub type DeserializeFn =
    unsafe extern "C" fn(fmi3Instance, *const u8, usize, *mut *mut c_void) -> fmi3Status;
pub type DerivativeFn = unsafe extern "C" fn(
    fmi3Instance,
    *const u32,
    usize,
    *const u32,
    usize,
    *const f64,
    usize,
    *mut f64,
    usize,
) -> fmi3Status;
pub type UpdateDiscreteStatesFn = unsafe extern "C" fn(
    fmi3Instance,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut f64,
) -> fmi3Status;
pub type CompletedIntegratorStepFn =
    unsafe extern "C" fn(fmi3Instance, fmi3Boolean, *mut bool, *mut bool) -> fmi3Status;
pub type SetTimeFn = unsafe extern "C" fn(fmi3Instance, f64) -> fmi3Status;
/// `fmi3SetContinuousStates`, `fmi3GetContinuousStates`, ...: one array and its length.
pub type ArrayFn = unsafe extern "C" fn(fmi3Instance, *mut f64, usize) -> fmi3Status;
pub type CountFn = unsafe extern "C" fn(fmi3Instance, *mut usize) -> fmi3Status;
pub type OutputDerivativesFn = unsafe extern "C" fn(
    fmi3Instance,
    *const u32,
    usize,
    *const i32,
    *mut f64,
    usize,
) -> fmi3Status;
pub type DoStepFn = unsafe extern "C" fn(
    fmi3Instance,
    f64,
    f64,
    fmi3Boolean,
    *mut bool,
    *mut bool,
    *mut bool,
    *mut f64,
) -> fmi3Status;
pub type ActivateFn = unsafe extern "C" fn(fmi3Instance, u32, f64) -> fmi3Status;

pub const CONTROLLER_LIB: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/target/release/libAltitudeController_fmi3.so"
);
pub const PLANT_LIB: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/target/release/libQuadrotorPlant_fmi3.so"
);
pub const PROBE_LIB: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/target/release/libProbe_fmi3.so"
);

/// The AltitudeController's FMI 3.0 library (loaded once, never unloaded; missing: a failure
/// naming the build command, never a skip).
pub fn controller() -> &'static Fmu3 {
    static F: OnceLock<Fmu3> = OnceLock::new();
    F.get_or_init(|| {
        Fmu3::load(
            "AltitudeController",
            AltitudeController::INFO.guid,
            CONTROLLER_LIB,
            "altitude-controller-fmu3",
        )
    })
}

/// The QuadrotorPlant's FMI 3.0 library (loaded once).
pub fn plant() -> &'static Fmu3 {
    static F: OnceLock<Fmu3> = OnceLock::new();
    F.get_or_init(|| {
        Fmu3::load(
            "QuadrotorPlant",
            QuadrotorPlant::INFO.guid,
            PLANT_LIB,
            "quadrotor-plant-fmu3",
        )
    })
}

/// The Probe's FMI 3.0 library (loaded once).
pub fn probe() -> &'static Fmu3 {
    static F: OnceLock<Fmu3> = OnceLock::new();
    F.get_or_init(|| Fmu3::load("Probe", Probe::INFO.guid, PROBE_LIB, "probe-fmu3"))
}

/// A loaded FMI 3.0 binary.
pub struct Fmu3 {
    pub name: &'static str,
    pub guid: &'static str,
    lib: libloading::Library,
}

impl Fmu3 {
    /// Load the library at `path`; panics with a clear message if it is missing.
    pub fn load(name: &'static str, guid: &'static str, path: &str, package: &str) -> Fmu3 {
        if !std::path::Path::new(path).exists() {
            panic!(
                "{path} not found: run `cargo fmu test` (or cargo build --release -p {package}) first"
            );
        }
        // SAFETY: loading our own FMU binary; its initialisers are Rust's, with no side effects.
        let lib = unsafe { libloading::Library::new(path) }
            .unwrap_or_else(|e| panic!("cannot load {path}: {e}"));
        Fmu3 { name, guid, lib }
    }

    /// The exported function `name` as a `T` (a function pointer type of the right shape).
    pub fn sym<T: Copy>(&self, name: &str) -> T {
        let mut c = name.as_bytes().to_vec();
        c.push(0);
        // SAFETY: the caller names the pointer type that matches the header's declaration.
        let s = unsafe { self.lib.get::<T>(&c) }
            .unwrap_or_else(|e| panic!("{} does not export {name}: {e}", self.name));
        *s
    }

    pub fn has(&self, name: &str) -> bool {
        let mut c = name.as_bytes().to_vec();
        c.push(0);
        // SAFETY: only the symbol's presence is inspected.
        unsafe { self.lib.get::<*const c_void>(&c) }.is_ok()
    }
}

/// Everything the FMU logged for one instance: (status, category, message).
pub type LogBuf = Mutex<Vec<(fmi3Status, String, String)>>;

pub unsafe extern "C" fn logger(
    env: *mut c_void,
    status: fmi3Status,
    cat: fmi3String,
    msg: fmi3String,
) {
    let text = |p: fmi3String| {
        if p.is_null() {
            "(NULL)".to_owned()
        } else {
            // SAFETY: the FMU passes NUL-terminated strings.
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        }
    };
    // SAFETY: `env` is the `LogBuf` of the instance, alive while the instance is.
    let buf = unsafe { &*(env as *const LogBuf) };
    buf.lock().unwrap().push((status, text(cat), text(msg)));
}

/// One FMI 3.0 instance driven through the C API.
pub struct Inst3<'a> {
    pub fmu: &'a Fmu3,
    pub c: fmi3Instance,
    pub log: Box<LogBuf>,
}

impl<'a> Inst3<'a> {
    /// `fmi3InstantiateCoSimulation` with valid arguments (logging on).
    pub fn new(fmu: &'a Fmu3) -> Inst3<'a> {
        Self::try_new(fmu, fmu.guid, false).expect("instantiated")
    }

    pub fn try_new(fmu: &'a Fmu3, token: &str, event_mode_used: bool) -> Option<Inst3<'a>> {
        let log: Box<LogBuf> = Box::default();
        let f: InstantiateCsFn = fmu.sym("fmi3InstantiateCoSimulation");
        let name = CString::new("inst").unwrap();
        let token = CString::new(token).unwrap();
        let res = CString::new("/tmp/resources/").unwrap();
        // SAFETY: valid strings, a valid log callback and its environment.
        let c = unsafe {
            f(
                name.as_ptr(),
                token.as_ptr(),
                res.as_ptr(),
                false,
                true,
                event_mode_used,
                false,
                ptr::null(),
                0,
                (&*log as *const LogBuf).cast_mut().cast(),
                Some(logger),
                ptr::null(),
            )
        };
        (!c.is_null()).then_some(Inst3 { fmu, c, log })
    }

    pub fn log_dump(&self) -> String {
        self.log
            .lock()
            .unwrap()
            .iter()
            .map(|(s, c, m)| format!("[{s} {c}] {m}"))
            .collect::<Vec<_>>()
            .join("\n")
    }

    pub fn log_contains(&self, needle: &str) -> bool {
        self.log
            .lock()
            .unwrap()
            .iter()
            .any(|(_, _, m)| m.contains(needle))
    }

    pub fn clear_log(&self) {
        self.log.lock().unwrap().clear();
    }

    pub fn unit(&self, name: &str) -> fmi3Status {
        let f: UnitFn = self.fmu.sym(name);
        // SAFETY: a live instance.
        unsafe { f(self.c) }
    }

    pub fn enter_init(&self, start: f64, stop: Option<f64>) -> fmi3Status {
        let f: EnterInitFn = self.fmu.sym("fmi3EnterInitializationMode");
        // SAFETY: a live instance.
        unsafe {
            f(
                self.c,
                false,
                0.0,
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn exit_init(&self) -> fmi3Status {
        self.unit("fmi3ExitInitializationMode")
    }

    /// `fmi3GetFloat64`.
    pub fn get_f64(&self, vrs: &[u32]) -> (fmi3Status, Vec<f64>) {
        let mut v = vec![f64::NAN; vrs.len()];
        let f: GetFn = self.fmu.sym("fmi3GetFloat64");
        // SAFETY: arrays of the declared lengths.
        let s = unsafe {
            f(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                v.as_mut_ptr().cast(),
                v.len(),
            )
        };
        (s, v)
    }

    pub fn real(&self, vr: u32) -> f64 {
        let (s, v) = self.get_f64(&[vr]);
        assert_eq!(s, OK, "fmi3GetFloat64({vr}): {}", self.log_dump());
        v[0]
    }

    pub fn set_f64(&self, vrs: &[u32], values: &[f64]) -> fmi3Status {
        let f: SetFn = self.fmu.sym("fmi3SetFloat64");
        // SAFETY: arrays of the declared lengths.
        unsafe {
            f(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr().cast(),
                values.len(),
            )
        }
    }

    pub fn get_i64(&self, vrs: &[u32]) -> (fmi3Status, Vec<i64>) {
        let mut v = vec![i64::MIN; vrs.len()];
        let f: GetFn = self.fmu.sym("fmi3GetInt64");
        // SAFETY: arrays of the declared lengths.
        let s = unsafe {
            f(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                v.as_mut_ptr().cast(),
                v.len(),
            )
        };
        (s, v)
    }

    pub fn set_i64(&self, vrs: &[u32], values: &[i64]) -> fmi3Status {
        let f: SetFn = self.fmu.sym("fmi3SetInt64");
        // SAFETY: arrays of the declared lengths.
        unsafe {
            f(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr().cast(),
                values.len(),
            )
        }
    }

    pub fn set_i32(&self, vrs: &[u32], values: &[i32]) -> fmi3Status {
        let f: SetFn = self.fmu.sym("fmi3SetInt32");
        // SAFETY: arrays of the declared lengths.
        unsafe {
            f(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr().cast(),
                values.len(),
            )
        }
    }

    pub fn get_bool(&self, vrs: &[u32]) -> (fmi3Status, Vec<u8>) {
        let mut v = vec![7u8; vrs.len()];
        let f: GetFn = self.fmu.sym("fmi3GetBoolean");
        // SAFETY: arrays of the declared lengths (bytes, as C's bool).
        let s = unsafe {
            f(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                v.as_mut_ptr().cast(),
                v.len(),
            )
        };
        (s, v)
    }

    /// `fmi3DoStep`; returns the status and the four output arguments.
    pub fn do_step(&self, t: f64, h: f64) -> (fmi3Status, [bool; 3], f64) {
        let f: DoStepFn = self.fmu.sym("fmi3DoStep");
        let (mut ev, mut term, mut early, mut last) = (true, true, true, f64::NAN);
        // SAFETY: a live instance and four valid output pointers.
        let s = unsafe {
            f(
                self.c, t, h, false, &mut ev, &mut term, &mut early, &mut last,
            )
        };
        (s, [ev, term, early], last)
    }

    pub fn get_state(&self, state: &mut *mut c_void) -> fmi3Status {
        let f: GetStateFn = self.fmu.sym("fmi3GetFMUState");
        // SAFETY: a valid pointer to a state slot.
        unsafe { f(self.c, state) }
    }

    pub fn set_state(&self, state: *mut c_void) -> fmi3Status {
        let f: SetStateFn = self.fmu.sym("fmi3SetFMUState");
        // SAFETY: a live instance; the state pointer is checked by the FMU.
        unsafe { f(self.c, state) }
    }

    pub fn free_state(&self, state: &mut *mut c_void) -> fmi3Status {
        let f: GetStateFn = self.fmu.sym("fmi3FreeFMUState");
        // SAFETY: a valid pointer to a state slot.
        unsafe { f(self.c, state) }
    }

    /// Serialize `state` (size, then bytes).
    pub fn serialize(&self, state: *mut c_void) -> (fmi3Status, Vec<u8>) {
        let size_f: StateSizeFn = self.fmu.sym("fmi3SerializedFMUStateSize");
        let ser: SerializeFn = self.fmu.sym("fmi3SerializeFMUState");
        let mut n = 0usize;
        // SAFETY: valid pointers.
        let s = unsafe { size_f(self.c, state, &mut n) };
        if s != OK {
            return (s, Vec::new());
        }
        let mut buf = vec![0u8; n];
        // SAFETY: a buffer of `n` bytes.
        let s = unsafe { ser(self.c, state, buf.as_mut_ptr(), n) };
        (s, buf)
    }

    pub fn deserialize(&self, bytes: &[u8], state: &mut *mut c_void) -> fmi3Status {
        let f: DeserializeFn = self.fmu.sym("fmi3DeserializeFMUState");
        // SAFETY: a byte array of the given length and a valid state slot.
        unsafe { f(self.c, bytes.as_ptr(), bytes.len(), state) }
    }

    /// Drive a fresh instance into Step Mode (start time 0).
    pub fn to_step_mode(&self) {
        assert_eq!(self.enter_init(0.0, None), OK, "{}", self.log_dump());
        assert_eq!(self.exit_init(), OK, "{}", self.log_dump());
    }
}

impl Drop for Inst3<'_> {
    fn drop(&mut self) {
        if !self.c.is_null() {
            let f: FreeFn = self.fmu.sym("fmi3FreeInstance");
            // SAFETY: a live instance, freed once.
            unsafe { f(self.c) };
        }
    }
}

/// The value reference of the variable `name` of model `M`.
pub fn vr_of<M: hoverload::core::Model>(name: &str) -> u32 {
    M::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{}: no variable {name}", M::INFO.model_identifier))
        .vr
}

/// The S2 closed loop (SPEC section 4) through the FMI 3.0 binaries, in the order the FMI 2.0
/// master of `tests/abi_support/closed_loop.rs` uses: plant initialized first, the controller
/// from the plant's initial outputs; per 1 ms step the controller samples the plant, steps, and
/// its thrust drives the plant over the same step. A record is the same 12 values as FMI 2.0's
/// (thrust, m_hat, d_hat, s, e, z, vz, az, mass, d, phi, theta) as bits.
pub mod s2 {
    use super::*;
    use hoverload::models::controller::AltitudeController as C;
    use hoverload::models::plant::QuadrotorPlant as P;

    /// thrust, m_hat, d_hat, s, e, z_hat, vz_hat, then the plant's z, vz, az, mass, d, phi,
    /// theta, as bits.
    pub type Record = [u64; 14];

    pub fn init(ctrl: &Inst3<'_>, plant: &Inst3<'_>) {
        init_law(ctrl, plant, 1);
    }

    /// S2's set-up with the controller's `law` (1: lrsmc, 2: stsmc).
    pub fn init_law(ctrl: &Inst3<'_>, plant: &Inst3<'_>, law: i64) {
        let ok = |what: &str, i: &Inst3<'_>, s: fmi3Status| {
            assert!(s == OK, "{what}: {s}: {}", i.log_dump());
        };
        ok("plant enterInit", plant, plant.enter_init(0.0, None));
        for (name, v) in [
            ("m_start", 2.0),
            ("z_start", 5.0),
            ("load_time_1", 20.0),
            ("load_delta_1", 1.0),
            ("load_time_2", 40.0),
            ("load_delta_2", -0.5),
        ] {
            ok(name, plant, plant.set_f64(&[vr_of::<P>(name)], &[v]));
        }
        ok("plant exitInit", plant, plant.exit_init());
        let (s, y) = plant.get_f64(&plant_sensors());
        ok("plant get", plant, s);
        ok("ctrl enterInit", ctrl, ctrl.enter_init(0.0, None));
        ok("law", ctrl, ctrl.set_i64(&[vr_of::<C>("law")], &[law]));
        for (name, v) in [("m_hat_start", 2.0), ("z_ref", 5.0)] {
            ok(name, ctrl, ctrl.set_f64(&[vr_of::<C>(name)], &[v]));
        }
        ok("ctrl inputs", ctrl, ctrl.set_f64(&ctrl_inputs(), &y));
        ok("ctrl exitInit", ctrl, ctrl.exit_init());
    }

    fn plant_sensors() -> [u32; 4] {
        ["z", "vz", "phi", "theta"].map(vr_of::<P>)
    }

    fn ctrl_inputs() -> [u32; 4] {
        ["z", "vz", "phi", "theta"].map(vr_of::<C>)
    }

    /// Step `k` (from t = k * 1 ms).
    pub fn step(ctrl: &Inst3<'_>, plant: &Inst3<'_>, k: usize) -> Record {
        step_with(ctrl, plant, k, None)
    }

    /// E1's RTK noise (0.01 m, 0.02 m/s) at step `k` of `seed`: a pure function of both, so a
    /// run continued from restored states sees the same noise.
    pub fn noise_at(seed: u64, k: usize) -> (f64, f64) {
        let mut state = seed ^ (k as u64).wrapping_mul(0xd1b5_4a32_d192_ed03);
        let mut uniform = || {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            (((z ^ (z >> 31)) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (u1, u2) = (uniform(), uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let a = 2.0 * std::f64::consts::PI * u2;
        (0.01 * r * a.cos(), 0.02 * r * a.sin())
    }

    /// Step `k`, with the noise of `noise` (a seed) added to what the controller measures.
    pub fn step_with(ctrl: &Inst3<'_>, plant: &Inst3<'_>, k: usize, noise: Option<u64>) -> Record {
        let h = 1e-3;
        let tc = k as f64 * h;
        let (s, mut y) = plant.get_f64(&plant_sensors());
        assert_eq!(s, OK);
        if let Some(seed) = noise {
            let (nz, nvz) = noise_at(seed, k);
            y[0] += nz;
            y[1] += nvz;
        }
        assert_eq!(ctrl.set_f64(&ctrl_inputs(), &y), OK);
        let (s, flags, last) = ctrl.do_step(tc, h);
        assert_eq!(
            (s, flags),
            (OK, [false; 3]),
            "ctrl step {k}: {}",
            ctrl.log_dump()
        );
        assert_eq!(last, tc + h);
        let (s, u) = ctrl
            .get_f64(&["thrust", "m_hat", "d_hat", "s", "e", "z_hat", "vz_hat"].map(vr_of::<C>));
        assert_eq!(s, OK);
        assert_eq!(plant.set_f64(&[vr_of::<P>("thrust")], &u[..1]), OK);
        let (s, flags, _) = plant.do_step(tc, h);
        assert_eq!(
            (s, flags),
            (OK, [false; 3]),
            "plant step {k}: {}",
            plant.log_dump()
        );
        let (s, p) = plant.get_f64(&["z", "vz", "az", "mass", "d", "phi", "theta"].map(vr_of::<P>));
        assert_eq!(s, OK);
        let mut r = [0u64; 14];
        for (o, v) in r.iter_mut().zip(u.iter().chain(p.iter())) {
            *o = v.to_bits();
        }
        r
    }

    /// The first `steps` records of S2 on fresh (or reset) instances.
    pub fn trajectory(ctrl: &Inst3<'_>, plant: &Inst3<'_>, steps: usize) -> Vec<Record> {
        init(ctrl, plant);
        (0..steps).map(|k| step(ctrl, plant, k)).collect()
    }
}
