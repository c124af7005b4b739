//! The fuzz harness of the FMI 2.0 C API: decodes a byte string into a sequence of FMI calls with
//! arguments and makes them through the generic functions of `hoverload::fmi2::abi` (the very
//! functions `export_fmi2!` exports, one line each), as a C importer would.
//!
//! The harness is a *well-behaved* importer in one respect only: it never passes a pointer that
//! would be undefined behaviour on the importer's side. Arrays really have `nvr` elements (or are
//! NULL), strings are NUL-terminated (or NULL), a component or FMU state is NULL, live, or a live
//! object of *another* model (which the FMU must recognise and refuse). Everything else is fair
//! game: any call in any state, any value reference, any f64 bit pattern, any step size and
//! communication point, corrupted and forged serialized states, wrong GUIDs, NULL callbacks,
//! re-entrant calls from the logger.
//!
//! Oracles (a violation aborts, which libFuzzer reports as a crash):
//! * no panic anywhere, even a caught one (libfuzzer-sys' panic hook aborts); no ASan/LSan report;
//! * every returned status is one of fmi2OK..fmi2Fatal;
//! * the logger gets a valid instance name (the one given), a known category, a status in range,
//!   and a message whose every `%` is escaped as `%%` (safe for a printf-style logger);
//! * fmi2Instantiate returns NULL exactly when an argument is invalid;
//! * a re-entrant call from inside the logger is refused with fmi2Error (the call guard);
//! * a serialized state deserializes (fmi2OK) and re-serializes to the same bytes;
//! * fmi2GetFMUstate + fmi2SetFMUstate leave every Real, Integer and Boolean bit-for-bit unchanged;
//! * fmi2FreeFMUstate that returns fmi2OK sets the handle to NULL; calls with a NULL or foreign
//!   component return fmi2Error; states of another model are refused;
//! * for models that promise it ([`Profile::finite_outputs`]), every Real read is finite.
//!
//! # Input format
//!
//! A sequence of operations, each an opcode byte (`% OPS`) followed by its operands; a missing
//! byte reads as 0 and ends the sequence after that operation. See `scripts/fuzz_seeds.py`,
//! which writes the seed corpus in this format, for the operand layout of each opcode
//! (`Op` below is the same list).
#![allow(clippy::missing_safety_doc)]

pub mod fmi3;
pub mod me;

use hoverload::core::{Kind, Model, Variable};
use hoverload::fmi2::abi::{self, fmi2CallbackFunctions, fmi2Component, fmi2FMUstate};
use std::cell::Cell;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::ptr;

/// What a fuzz target fixes: the model under test and its limits.
pub trait Profile {
    /// The model under test.
    type M: Model;
    /// Another model, whose live components and states are passed to `M`'s functions.
    type F: Model;
    /// Largest communication step the harness passes as it is (the plant's work grows with
    /// h / internal_step): a finite h in (MAX_H, REFUSED_H) is replaced by MAX_H.
    const MAX_H: f64;
    /// From this h on, the model refuses the step without integrating (cheap again).
    const REFUSED_H: f64;
    /// Simulated time per input over all steps (bounds the plant's RK4 work).
    const SIM_BUDGET: f64;
    /// Steps per input over all `DoStep` and `Run` operations.
    const STEP_BUDGET: usize;
    /// Must every Real read with fmi2OK/fmi2Warning be finite?
    fn finite_outputs() -> bool;
}

pub const OK: c_int = 0;
pub const WARNING: c_int = 1;
pub const DISCARD: c_int = 2;
pub const ERROR: c_int = 3;
pub const FATAL: c_int = 4;

const SLOTS: usize = 2;
const STATES: usize = 4;
const BUFS: usize = 2;

/// The opcodes, in opcode order.
#[derive(Clone, Copy, Debug)]
#[repr(u8)]
pub enum Op {
    Instantiate = 0,
    Free,
    Setup,
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    DebugLogging,
    SetReal,
    GetReal,
    SetInteger,
    GetInteger,
    SetBoolean,
    GetBoolean,
    SetString,
    GetString,
    DoStep,
    GetState,
    SetState,
    FreeState,
    Serialize,
    Deserialize,
    Status,
    Unsupported,
    Run,
    Foreign,
    RoundTrip,
    Reenter,
    Platform,
}
pub const OPS: u8 = Op::Platform as u8 + 1;

macro_rules! oracle {
    ($cond:expr, $($arg:tt)*) => {
        if !$cond {
            eprintln!("ORACLE VIOLATED: {}", format!($($arg)*));
            std::process::abort();
        }
    };
}

/// `HOVERLOAD_FUZZ_TRACE=1`: print every operation and status (to check what a seed does).
pub fn trace() -> bool {
    static TRACE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *TRACE.get_or_init(|| std::env::var("HOVERLOAD_FUZZ_TRACE").is_ok_and(|v| v == "1"))
}

fn status_ok(st: c_int, what: &str) -> c_int {
    if trace() {
        eprintln!("    {what} -> {st}");
    }
    oracle!((OK..=FATAL).contains(&st), "{what} returned status {st}");
    st
}

// ----- input cursor -------------------------------------------------------------------------------

pub struct Cur<'a> {
    d: &'a [u8],
    p: usize,
}

impl<'a> Cur<'a> {
    pub fn new(d: &'a [u8]) -> Self {
        Cur { d, p: 0 }
    }
    pub fn done(&self) -> bool {
        self.p >= self.d.len()
    }
    pub fn u8(&mut self) -> u8 {
        let b = self.d.get(self.p).copied().unwrap_or(0);
        self.p += 1;
        b
    }
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }
    pub fn u64(&mut self) -> u64 {
        (self.u32() as u64) | (self.u32() as u64) << 32
    }
    pub fn bytes(&mut self, n: usize) -> &'a [u8] {
        let start = self.p.min(self.d.len());
        let end = self.p.saturating_add(n).min(self.d.len());
        self.p = self.p.saturating_add(n);
        &self.d[start..end]
    }
}

const SPECIAL: &[f64] = &[
    0.0,
    -0.0,
    1.0,
    -1.0,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MAX,
    f64::MIN,
    f64::MIN_POSITIVE,
    5e-324,
    1e-3,
    1e150,
    1e300,
    -1e300,
    9.8,
    2.0,
    1e6,
    -1e6,
    0.5,
    1e-9,
];

/// An f64 for variable `var` (or a time/step-like argument when `None`).
fn real<M>(c: &mut Cur, var: Option<&Variable<M>>) -> f64 {
    let mode = c.u8();
    let range = match var.map(|v| &v.kind) {
        Some(Kind::Real {
            start, min, max, ..
        }) => Some((*start, *min, *max)),
        _ => None,
    };
    match (mode % 8, range) {
        (0, _) => f64::from_bits(c.u64()),
        (1, _) => SPECIAL[c.u8() as usize % SPECIAL.len()],
        (2 | 3, Some((_, min, max))) => {
            let (lo, hi) = (min.max(-1e9), max.min(1e9));
            let frac = c.u16() as f64 / 65535.0;
            if lo <= hi { lo + (hi - lo) * frac } else { lo }
        }
        (4, Some((start, _, _))) => start,
        (5, Some((_, min, max))) => {
            if c.u8() & 1 == 0 {
                min
            } else {
                max
            }
        }
        (6, _) | (2..=5, None) => c.u8() as i8 as f64 / 8.0,
        _ => {
            let m = c.u8() as i8 as f64;
            let e = (c.u8() % 40) as i32 - 20;
            m * 10f64.powi(e)
        }
    }
}

fn integer<M>(c: &mut Cur, var: Option<&Variable<M>>) -> i32 {
    let mode = c.u8();
    match (mode % 5, var.map(|v| &v.kind)) {
        (0, _) => c.u32() as i32,
        (1, Some(Kind::Enumeration { declared_type, .. })) if !declared_type.items.is_empty() => {
            declared_type.items[c.u8() as usize % declared_type.items.len()].1
        }
        (2, Some(Kind::Integer { min, max, .. })) => {
            if c.u8() & 1 == 0 {
                *min
            } else {
                *max
            }
        }
        (3, Some(Kind::Integer { start, .. } | Kind::Enumeration { start, .. })) => *start,
        _ => c.u8() as i8 as i32,
    }
}

fn boolean(c: &mut Cur) -> c_int {
    match c.u8() % 4 {
        0 => 0,
        1 | 2 => 1,
        _ => c.u32() as c_int,
    }
}

fn base_type<M>(v: &Variable<M>) -> u8 {
    match v.kind {
        Kind::Real { .. } => 0,
        Kind::Integer { .. } | Kind::Enumeration { .. } => 1,
        Kind::Boolean { .. } => 2,
        Kind::String { .. } => 3,
    }
}

/// A value reference: mostly one of the wanted type, sometimes any, sometimes far out of range.
fn vr<M: Model>(c: &mut Cur, want: u8) -> u32 {
    let vars = M::variables();
    let n = vars.len() as u32;
    let m = c.u8();
    if m < 150 {
        let typed: Vec<u32> = vars
            .iter()
            .filter(|v| base_type(v) == want)
            .map(|v| v.vr)
            .collect();
        if typed.is_empty() {
            c.u8() as u32 % (n + 2)
        } else {
            typed[c.u8() as usize % typed.len()]
        }
    } else if m < 230 {
        c.u8() as u32 % (n + 2)
    } else {
        match m % 4 {
            0 => u32::MAX,
            1 => c.u32(),
            2 => n + c.u8() as u32,
            _ => 0x8000_0000 | c.u8() as u32,
        }
    }
}

/// The value references of one array operation: `(vrs, vr NULL?, values NULL?)`.
fn vr_array<M: Model>(c: &mut Cur, want: u8) -> (Vec<u32>, bool, bool) {
    let n_mode = c.u8();
    let flags = c.u8();
    let vrs: Vec<u32> = if n_mode >= 240 {
        M::variables()
            .iter()
            .filter(|v| base_type(v) == want)
            .map(|v| v.vr)
            .collect()
    } else {
        (0..n_mode % 9).map(|_| vr::<M>(c, want)).collect()
    };
    (vrs, flags & 0x41 == 0x41, flags & 0x82 == 0x82)
}

fn var_of<M: Model>(vr: u32) -> Option<&'static Variable<M>> {
    M::variables().get(vr as usize)
}

pub fn vr_named<M: Model>(name: &str) -> Option<u32> {
    M::variables().iter().find(|v| v.name == name).map(|v| v.vr)
}

fn arr_ptr<T>(v: &[T], null: bool) -> *const T {
    if null { ptr::null() } else { v.as_ptr() }
}

fn arr_mut<T>(v: &mut [T], null: bool) -> *mut T {
    if null {
        ptr::null_mut()
    } else {
        v.as_mut_ptr()
    }
}

// ----- the importer's callbacks ---------------------------------------------------------------------

/// What the logger of one instance reaches through `componentEnvironment`.
pub struct Env {
    /// The instance name given to fmi2Instantiate (`None`: NULL).
    name: Option<CString>,
    /// The live component of this environment (NULL before fmi2Instantiate returns).
    current: Cell<fmi2Component>,
    /// Re-enter the component once, from inside the next log call.
    reenter: Cell<bool>,
    depth: Cell<u32>,
    reenter_fn: unsafe fn(fmi2Component) -> c_int,
    pub messages: Cell<u64>,
}

impl Env {
    fn new(name: Option<CString>, reenter_fn: unsafe fn(fmi2Component) -> c_int) -> Box<Env> {
        Box::new(Env {
            name,
            current: Cell::new(ptr::null_mut()),
            reenter: Cell::new(false),
            depth: Cell::new(0),
            reenter_fn,
            messages: Cell::new(0),
        })
    }
}

unsafe fn reenter_get_real<M: Model>(c: fmi2Component) -> c_int {
    unsafe { abi::get_real::<M>(c, ptr::null(), 0, ptr::null_mut()) }
}

const CATEGORIES: &[&[u8]] = &[
    b"logEvents",
    b"logStatusWarning",
    b"logStatusDiscard",
    b"logStatusError",
    b"logStatusFatal",
    b"logAll",
];

unsafe extern "C" fn logger(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    oracle!(
        !env.is_null(),
        "logger called with a NULL componentEnvironment"
    );
    // SAFETY: every environment the harness passes is a live `Env`.
    let env = unsafe { &*(env as *const Env) };
    env.messages.set(env.messages.get() + 1);
    oracle!(
        !instance.is_null() && !category.is_null() && !message.is_null(),
        "logger called with a NULL string"
    );
    // SAFETY: the FMU promises NUL-terminated strings; ASan reports a read past the end.
    let (instance, category, message) = unsafe {
        (
            CStr::from_ptr(instance),
            CStr::from_ptr(category),
            CStr::from_ptr(message),
        )
    };
    let want_name: &CStr = env.name.as_deref().unwrap_or(c"(NULL)");
    oracle!(
        instance == want_name,
        "logger got instance name {instance:?}, expected {want_name:?}"
    );
    oracle!((OK..=FATAL).contains(&status), "logger got status {status}");
    oracle!(
        CATEGORIES.contains(&category.to_bytes()),
        "logger got unknown category {category:?}"
    );
    let m = message.to_bytes();
    let mut i = 0;
    while i < m.len() {
        if m[i] == b'%' {
            oracle!(
                m.get(i + 1) == Some(&b'%'),
                "unescaped % in log message {message:?}"
            );
            i += 2;
        } else {
            i += 1;
        }
    }
    let c = env.current.get();
    if env.reenter.get() && env.depth.get() == 0 && !c.is_null() {
        env.reenter.set(false);
        env.depth.set(1);
        // SAFETY: `c` is this environment's live component, busy with the outer call.
        let st = unsafe { (env.reenter_fn)(c) };
        env.depth.set(0);
        oracle!(
            st == ERROR,
            "re-entrant call from the logger returned {st}, expected fmi2Error (call guard)"
        );
    }
}

fn c_logger() -> abi::fmi2CallbackLogger {
    let fixed: unsafe extern "C" fn(
        *mut c_void,
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
    ) = logger;
    // SAFETY: the FMU calls the logger without variadic arguments, for which the fixed and the
    // variadic signature agree on x86_64/aarch64 SysV (as tests/abi_support does).
    unsafe { std::mem::transmute(fixed) }
}

unsafe extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}
unsafe extern "C" fn cb_alloc(n: usize, size: usize) -> *mut c_void {
    unsafe { calloc(n, size) }
}
unsafe extern "C" fn cb_free(p: *mut c_void) {
    unsafe { free(p) }
}

// ----- the harness state ----------------------------------------------------------------------------

struct Slot {
    c: fmi2Component,
    env: Box<Env>,
    /// The time the FMU should be at (tracked from the calls' results).
    t: f64,
}

struct Harness<P: Profile> {
    slots: Vec<Slot>,
    states: [fmi2FMUstate; STATES],
    states_t: [f64; STATES],
    bufs: [Vec<u8>; BUFS],
    foreign: fmi2Component,
    foreign_env: Option<Box<Env>>,
    foreign_state: fmi2FMUstate,
    sim_time: f64,
    steps: usize,
    _p: std::marker::PhantomData<P>,
}

fn new_callbacks(env: &Env, logger: bool, mem: bool) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: logger.then(c_logger),
        allocate_memory: if mem { Some(cb_alloc) } else { None },
        free_memory: if mem { Some(cb_free) } else { None },
        step_finished: None,
        component_environment: env as *const Env as *mut c_void,
    }
}

fn guid_c<M: Model>() -> CString {
    CString::new(M::INFO.guid).expect("GUID has no NUL")
}

/// Instantiate a well-formed instance of `X` (for cleanup and the foreign component).
unsafe fn plain_instance<X: Model>(name: &str) -> (fmi2Component, Box<Env>) {
    let cname = CString::new(name).expect("no NUL");
    let env = Env::new(Some(cname.clone()), reenter_get_real::<X>);
    let cb = new_callbacks(&env, true, true);
    let guid = guid_c::<X>();
    // SAFETY: valid strings and callbacks.
    let c = unsafe {
        abi::instantiate::<X>(
            cname.as_ptr(),
            abi::FMI2_CO_SIMULATION,
            guid.as_ptr(),
            c"file:///tmp".as_ptr(),
            &cb,
            0,
            0,
        )
    };
    oracle!(
        !c.is_null(),
        "a well-formed fmi2Instantiate of {} failed",
        X::INFO.model_identifier
    );
    env.current.set(c);
    (c, env)
}

/// Recompute the recorded length and the CRC of a serialized state so that it passes the
/// integrity checks and reaches the semantic ones.
fn refix(buf: &mut [u8]) {
    if buf.len() >= 20 {
        let n = buf.len();
        buf[12..16].copy_from_slice(&(n as u32).to_le_bytes());
        let crc = crc32fast::hash(&buf[..n - 4]);
        buf[n - 4..].copy_from_slice(&crc.to_le_bytes());
    }
}

/// The time recorded in a serialized state, if the bytes are long enough to hold it.
fn time_of(buf: &[u8]) -> f64 {
    let glen = buf
        .get(16..20)
        .map(|b| u32::from_le_bytes(b.try_into().expect("4")) as usize)
        .unwrap_or(usize::MAX);
    let at = 20usize.saturating_add(glen).saturating_add(2);
    match buf.get(at..at.saturating_add(8)) {
        Some(b) => f64::from_bits(u64::from_le_bytes(b.try_into().expect("8"))),
        None => f64::NAN,
    }
}

impl<P: Profile> Harness<P> {
    fn new() -> Self {
        Harness {
            slots: (0..SLOTS)
                .map(|_| Slot {
                    c: ptr::null_mut(),
                    env: Env::new(None, reenter_get_real::<P::M>),
                    t: 0.0,
                })
                .collect(),
            states: [ptr::null_mut(); STATES],
            states_t: [0.0; STATES],
            bufs: Default::default(),
            foreign: ptr::null_mut(),
            foreign_env: None,
            foreign_state: ptr::null_mut(),
            sim_time: 0.0,
            steps: 0,
            _p: std::marker::PhantomData,
        }
    }

    fn slot(&self, c: &mut Cur) -> usize {
        c.u8() as usize % SLOTS
    }

    /// Component of a slot, or NULL (a legal argument: must give fmi2Error).
    fn comp(&self, s: usize) -> fmi2Component {
        self.slots[s].c
    }

    fn finite_check(&self, what: &str, st: c_int, vrs: &[u32], v: &[f64]) {
        if st <= WARNING && P::finite_outputs() {
            for (r, x) in vrs.iter().zip(v) {
                oracle!(
                    x.is_finite(),
                    "{what}: {} = {x} is not finite (status {st})",
                    var_of::<P::M>(*r).map(|v| v.name).unwrap_or("?")
                );
            }
        }
    }

    unsafe fn free_slot(&mut self, s: usize) {
        let c = self.slots[s].c;
        if !c.is_null() {
            // SAFETY: a live component of M, not used again.
            unsafe { abi::free_instance::<P::M>(c) };
            self.slots[s].c = ptr::null_mut();
            self.slots[s].env.current.set(ptr::null_mut());
        }
    }

    unsafe fn ensure_foreign(&mut self) {
        if self.foreign.is_null() {
            let (c, env) = unsafe { plain_instance::<P::F>("foreign") };
            self.foreign = c;
            self.foreign_env = Some(env);
            let mut s: fmi2FMUstate = ptr::null_mut();
            let st = unsafe { abi::get_fmu_state::<P::F>(c, &mut s) };
            oracle!(
                st == OK && !s.is_null(),
                "fmi2GetFMUstate of the foreign model: {st}"
            );
            self.foreign_state = s;
        }
    }

    unsafe fn instantiate(&mut self, c: &mut Cur) {
        let s = self.slot(c);
        unsafe { self.free_slot(s) };
        let flags = c.u8();
        let name: Option<CString> = match c.u8() % 6 {
            0 | 1 => Some(CString::new(format!("inst{s}")).expect("no NUL")),
            2 => None,
            3 => Some(c"".to_owned()),
            4 => Some(c" \t".to_owned()),
            _ => {
                let n = c.u8() as usize % 24;
                let b: Vec<u8> = c
                    .bytes(n)
                    .iter()
                    .map(|&b| if b == 0 { b'%' } else { b })
                    .collect();
                Some(CString::new(b).expect("NULs replaced"))
            }
        };
        let guid_mode = c.u8() % 5;
        let guid: Option<CString> = match guid_mode {
            0..=2 => Some(guid_c::<P::M>()),
            3 => Some(guid_c::<P::F>()),
            _ => None,
        };
        let resource: Option<&CStr> = match c.u8() % 6 {
            0..=2 => Some(c"file:///tmp/hoverload-fuzz/resources"),
            3 => None,
            4 => Some(c""),
            _ => Some(c"http://example.invalid/r"),
        };
        let fmu_type: c_int = match c.u8() % 4 {
            0..=2 => abi::FMI2_CO_SIMULATION,
            _ => c.u8() as i8 as c_int,
        };
        let logging_on = boolean(c);
        let visible = boolean(c);
        let (no_functions, no_logger, no_mem) = (
            flags & 0x31 == 0x31,
            flags & 0x52 == 0x52,
            flags & 0x94 == 0x94,
        );

        let env = Env::new(name.clone(), reenter_get_real::<P::M>);
        let cb = new_callbacks(&env, !no_logger, !no_mem);
        // SAFETY: every pointer is NULL or valid for the call.
        let comp = unsafe {
            abi::instantiate::<P::M>(
                name.as_ref().map_or(ptr::null(), |n| n.as_ptr()),
                fmu_type,
                guid.as_ref().map_or(ptr::null(), |g| g.as_ptr()),
                resource.map_or(ptr::null(), |r| r.as_ptr()),
                if no_functions { ptr::null() } else { &cb },
                visible,
                logging_on,
            )
        };
        let name_ok = name
            .as_ref()
            .is_some_and(|n| !n.to_bytes().iter().all(u8::is_ascii_whitespace));
        let res_ok = resource.is_none_or(|r| r.is_empty() || r.to_bytes().starts_with(b"file:"));
        let valid = !no_functions
            && !no_logger
            && !no_mem
            && name_ok
            && guid_mode <= 2
            && fmu_type == abi::FMI2_CO_SIMULATION
            && res_ok;
        oracle!(
            comp.is_null() != valid,
            "fmi2Instantiate returned {comp:?} for {} arguments",
            if valid { "valid" } else { "invalid" }
        );
        env.current.set(comp);
        self.slots[s] = Slot {
            c: comp,
            env,
            t: 0.0,
        };
    }

    unsafe fn do_step(&mut self, c: &mut Cur) {
        let s = self.slot(c);
        let t = self.slots[s].t;
        let tc = match c.u8() % 5 {
            0..=2 => t,
            3 => t + (c.u8() as i8 as f64) * 1e-10 * t.abs().max(1.0),
            _ => real::<P::M>(c, None),
        };
        let mut h = match c.u8() % 6 {
            0 | 1 => 1e-3,
            2 => c.u16() as f64 * 1e-5,
            3 => real::<P::M>(c, None),
            4 => 1e-3 * (1.0 + c.u8() as f64),
            _ => 10f64.powf(c.u8() as i8 as f64 / 16.0),
        };
        if h.is_finite() && h > P::MAX_H && h < P::REFUSED_H {
            h = P::MAX_H;
        }
        if h.is_finite() && h > 0.0 && h <= P::MAX_H {
            if self.sim_time + h > P::SIM_BUDGET || self.steps >= P::STEP_BUDGET {
                return;
            }
            self.sim_time += h;
            self.steps += 1;
        }
        let no_prior = boolean(c);
        let st = status_ok(
            unsafe { abi::do_step::<P::M>(self.comp(s), tc, h, no_prior) },
            "fmi2DoStep",
        );
        match st {
            OK | WARNING => self.slots[s].t = tc + h,
            DISCARD => self.slots[s].t = tc,
            _ => {}
        }
    }

    /// A closed-loop run of many steps with physically meaningful inputs.
    unsafe fn run(&mut self, c: &mut Cur) {
        let s = self.slot(c);
        let mut n = 1 + c.u8() as usize;
        let flags = c.u8();
        if flags & 1 != 0 {
            n *= 8;
        }
        let h: f64 = [1e-3, 1e-3, 5e-4, 2e-3, 1e-2][c.u8() as usize % 5];
        let h = h.min(P::MAX_H);
        let z_ref = c.u8() as f64 / 10.0;
        let mass = 0.5 + c.u8() as f64 / 25.0;
        let comp = self.comp(s);
        type M<P> = <P as Profile>::M;
        let (thrust, z, vz) = (
            vr_named::<M<P>>("thrust"),
            vr_named::<M<P>>("z"),
            vr_named::<M<P>>("vz"),
        );
        let controller = thrust.is_some_and(|v| {
            var_of::<M<P>>(v).unwrap().causality == hoverload::core::Causality::Output
        });
        let (mut zs, mut vzs) = (0.0f64, 0.0f64);
        for k in 0..n {
            if self.sim_time + h > P::SIM_BUDGET || self.steps >= P::STEP_BUDGET {
                return;
            }
            self.sim_time += h;
            self.steps += 1;
            let t = self.slots[s].t;
            let st = unsafe {
                match (controller, thrust, z, vz) {
                    (true, Some(th), Some(z), Some(vz)) => {
                        let zr = vr_named::<M<P>>("z_ref").unwrap_or(z);
                        let vrs = [z, vz, zr];
                        let vals = [zs, vzs, z_ref];
                        let st = abi::set_real::<M<P>>(comp, vrs.as_ptr(), 3, vals.as_ptr());
                        if status_ok(st, "fmi2SetReal") > WARNING {
                            return;
                        }
                        let st = status_ok(abi::do_step::<M<P>>(comp, t, h, 1), "fmi2DoStep");
                        let mut u = [0.0];
                        let g = abi::get_real::<M<P>>(comp, &th, 1, u.as_mut_ptr());
                        self.finite_check(
                            "run: fmi2GetReal",
                            status_ok(g, "fmi2GetReal"),
                            &[th],
                            &u,
                        );
                        let d = if flags & 2 != 0 && k > n / 2 {
                            -5.0
                        } else {
                            0.0
                        };
                        let a = (u[0] + d) / mass - 9.8;
                        vzs += a * h;
                        zs += vzs * h;
                        if !zs.is_finite() || !vzs.is_finite() {
                            zs = 0.0;
                            vzs = 0.0;
                        }
                        st
                    }
                    (false, Some(th), Some(z), Some(vz)) => {
                        let vrs = [z, vz];
                        let mut y = [0.0; 2];
                        let g = abi::get_real::<M<P>>(comp, vrs.as_ptr(), 2, y.as_mut_ptr());
                        if status_ok(g, "fmi2GetReal") > WARNING {
                            return;
                        }
                        self.finite_check("run: fmi2GetReal", g, &vrs, &y);
                        let u = (2.0 * 9.8 + 8.0 * (z_ref - y[0]) - 4.0 * y[1]).clamp(0.0, 1e3);
                        let st = abi::set_real::<M<P>>(comp, &th, 1, &u);
                        if status_ok(st, "fmi2SetReal") > WARNING {
                            return;
                        }
                        status_ok(abi::do_step::<M<P>>(comp, t, h, 1), "fmi2DoStep")
                    }
                    _ => {
                        let (u, y) = (
                            vr_named::<M<P>>("u").unwrap_or(0),
                            vr_named::<M<P>>("y").unwrap_or(1),
                        );
                        let x = k as f64;
                        status_ok(abi::set_real::<M<P>>(comp, &u, 1, &x), "fmi2SetReal");
                        let st = status_ok(abi::do_step::<M<P>>(comp, t, h, 1), "fmi2DoStep");
                        let mut out = 0.0;
                        status_ok(abi::get_real::<M<P>>(comp, &y, 1, &mut out), "fmi2GetReal");
                        st
                    }
                }
            };
            match st {
                OK | WARNING => self.slots[s].t = t + h,
                DISCARD => {
                    self.slots[s].t = t;
                    return;
                }
                _ => return,
            }
        }
    }

    unsafe fn get_state(&mut self, c: &mut Cur) {
        let s = self.slot(c);
        let k = c.u8() as usize % STATES;
        let mode = c.u8() % 8;
        let comp = self.comp(s);
        if mode == 7 {
            let st = unsafe { abi::get_fmu_state::<P::M>(comp, ptr::null_mut()) };
            oracle!(
                status_ok(st, "fmi2GetFMUstate") == ERROR,
                "fmi2GetFMUstate(NULL) returned {st}"
            );
            return;
        }
        let st = status_ok(
            unsafe { abi::get_fmu_state::<P::M>(comp, &mut self.states[k]) },
            "fmi2GetFMUstate",
        );
        if st == OK {
            oracle!(
                !self.states[k].is_null(),
                "fmi2GetFMUstate: OK but the handle is NULL"
            );
            self.states_t[k] = self.slots[s].t;
        }
    }

    unsafe fn set_state(&mut self, c: &mut Cur) {
        let s = self.slot(c);
        let k = c.u8() as usize % STATES;
        let st = status_ok(
            unsafe { abi::set_fmu_state::<P::M>(self.comp(s), self.states[k]) },
            "fmi2SetFMUstate",
        );
        if self.states[k].is_null() {
            oracle!(st >= ERROR, "fmi2SetFMUstate(NULL) returned {st}");
        }
        if st == OK {
            self.slots[s].t = self.states_t[k];
        }
    }

    unsafe fn free_state(&mut self, c: &mut Cur) {
        let s = self.slot(c);
        let k = c.u8() as usize % STATES;
        let mode = c.u8() % 8;
        let comp = self.comp(s);
        if mode == 7 {
            let st = unsafe { abi::free_fmu_state::<P::M>(comp, ptr::null_mut()) };
            oracle!(
                status_ok(st, "fmi2FreeFMUstate") >= ERROR,
                "fmi2FreeFMUstate(NULL) returned {st}"
            );
            return;
        }
        let st = status_ok(
            unsafe { abi::free_fmu_state::<P::M>(comp, &mut self.states[k]) },
            "fmi2FreeFMUstate",
        );
        if st == OK {
            oracle!(
                self.states[k].is_null(),
                "fmi2FreeFMUstate: OK but the handle is not NULL"
            );
        }
    }

    unsafe fn serialize(&mut self, c: &mut Cur) {
        let s = self.slot(c);
        let k = c.u8() as usize % STATES;
        let b = c.u8() as usize % BUFS;
        let mode = c.u8();
        let comp = self.comp(s);
        let state = self.states[k];
        if mode % 8 == 7 {
            let st =
                unsafe { abi::serialized_fmu_state_size::<P::M>(comp, state, ptr::null_mut()) };
            oracle!(
                status_ok(st, "fmi2SerializedFMUstateSize") >= ERROR,
                "size* NULL gave {st}"
            );
            return;
        }
        let mut size = usize::MAX;
        let st = status_ok(
            unsafe { abi::serialized_fmu_state_size::<P::M>(comp, state, &mut size) },
            "fmi2SerializedFMUstateSize",
        );
        if st != OK {
            return;
        }
        oracle!(
            (20..1 << 20).contains(&size),
            "implausible serialized size {size}"
        );
        let (give, null) = match mode % 8 {
            0..=3 => (size, false),
            4 => (size.saturating_sub(1 + c.u8() as usize % 8), false),
            5 => (size + c.u8() as usize, false),
            _ => (size, true),
        };
        let mut buf = vec![0xA5u8; give.max(size)];
        let out = if null {
            ptr::null_mut()
        } else {
            buf.as_mut_ptr().cast()
        };
        let st = status_ok(
            unsafe { abi::serialize_fmu_state::<P::M>(comp, state, out, give) },
            "fmi2SerializeFMUstate",
        );
        if give < size || null {
            oracle!(
                st >= ERROR,
                "fmi2SerializeFMUstate with size {give} < {size} or NULL gave {st}"
            );
            return;
        }
        if st != OK {
            return;
        }
        buf.truncate(size);
        if mode & 0x80 != 0 {
            unsafe { self.round_trip_bytes(comp, &buf) };
        }
        self.bufs[b] = buf;
    }

    /// The bytes of a state just serialized must deserialize and re-serialize identically.
    unsafe fn round_trip_bytes(&mut self, comp: fmi2Component, bytes: &[u8]) {
        let mut fresh: fmi2FMUstate = ptr::null_mut();
        let st = unsafe {
            abi::deserialize_fmu_state::<P::M>(comp, bytes.as_ptr().cast(), bytes.len(), &mut fresh)
        };
        oracle!(
            st == OK && !fresh.is_null(),
            "deserializing freshly serialized bytes gave {st}"
        );
        let mut size = 0usize;
        let st = unsafe { abi::serialized_fmu_state_size::<P::M>(comp, fresh, &mut size) };
        oracle!(
            st == OK && size == bytes.len(),
            "re-serialized size {size} (status {st}) != {}",
            bytes.len()
        );
        let mut again = vec![0u8; size];
        let st = unsafe {
            abi::serialize_fmu_state::<P::M>(comp, fresh, again.as_mut_ptr().cast(), size)
        };
        oracle!(
            st == OK && again == bytes,
            "re-serialized bytes differ (status {st})"
        );
        let st = unsafe { abi::free_fmu_state::<P::M>(comp, &mut fresh) };
        oracle!(
            st == OK && fresh.is_null(),
            "fmi2FreeFMUstate of a fresh state gave {st}"
        );
    }

    unsafe fn deserialize(&mut self, c: &mut Cur) {
        let s = self.slot(c);
        let k = c.u8() as usize % STATES;
        let b = c.u8() as usize % BUFS;
        let mode = c.u8();
        let mut data: Option<Vec<u8>> = Some(self.bufs[b].clone());
        let mut size_for_null = 0usize;
        match mode % 8 {
            0 => {}
            1 | 2 => {
                let d = data.as_mut().expect("set");
                for _ in 0..1 + c.u8() % 4 {
                    let pos = c.u16() as usize;
                    let x = c.u8();
                    if !d.is_empty() {
                        let n = d.len();
                        d[pos % n] ^= x;
                    }
                }
                if mode % 8 == 2 {
                    refix(d);
                }
            }
            3 | 4 => {
                let d = data.as_mut().expect("set");
                let n = c.u16() as usize;
                let keep = if d.is_empty() { 0 } else { n % (d.len() + 1) };
                d.truncate(keep);
                if mode % 8 == 4 {
                    refix(d);
                }
            }
            5 | 6 => {
                // Forged from scratch: a valid header, a fuzz-chosen body, a valid checksum.
                let mut d = Vec::new();
                d.extend_from_slice(b"HVLSTATE");
                let version: u16 = if c.u8() < 240 { 1 } else { c.u16() };
                d.extend_from_slice(&version.to_le_bytes());
                d.extend_from_slice(&0u16.to_le_bytes());
                d.extend_from_slice(&0u32.to_le_bytes());
                let guid: &[u8] = if c.u8() < 230 {
                    P::M::INFO.guid.as_bytes()
                } else {
                    P::F::INFO.guid.as_bytes()
                };
                d.extend_from_slice(&(guid.len() as u32).to_le_bytes());
                d.extend_from_slice(guid);
                let n = c.u16() as usize % 1024;
                d.extend_from_slice(c.bytes(n));
                d.extend_from_slice(&[0; 4]);
                if mode % 8 == 5 {
                    refix(&mut d);
                }
                data = Some(d);
            }
            _ => {
                data = None;
                size_for_null = if c.u8() & 1 == 0 {
                    0
                } else {
                    1 + c.u8() as usize
                };
            }
        }
        let state_null = mode & 0x80 != 0 && c.u8() < 64;
        let comp = self.comp(s);
        let (ptr_, len) = match &data {
            Some(d) => (d.as_ptr().cast::<c_char>(), d.len()),
            None => (ptr::null(), size_for_null),
        };
        // An empty Vec's pointer is dangling but non-NULL; with size 0 nothing is read.
        let target: *mut fmi2FMUstate = if state_null {
            ptr::null_mut()
        } else {
            &mut self.states[k]
        };
        let st = status_ok(
            unsafe { abi::deserialize_fmu_state::<P::M>(comp, ptr_, len, target) },
            "fmi2DeSerializeFMUstate",
        );
        if state_null {
            oracle!(
                st >= ERROR,
                "fmi2DeSerializeFMUstate(state* NULL) gave {st}"
            );
        }
        if st == OK {
            oracle!(
                !self.states[k].is_null(),
                "fmi2DeSerializeFMUstate: OK but the handle is NULL"
            );
            self.states_t[k] = data.as_deref().map_or(f64::NAN, time_of);
        }
    }

    unsafe fn status(&mut self, c: &mut Cur) {
        let s = self.slot(c);
        let which = c.u8() % 5;
        let kind: c_int = if c.u8() < 200 {
            c.u8() as c_int % 5
        } else {
            c.u32() as c_int
        };
        let null = c.u8() >= 224;
        let comp = self.comp(s);
        unsafe {
            match which {
                0 => {
                    let mut v: c_int = -7;
                    let p = if null { ptr::null_mut() } else { &mut v };
                    status_ok(abi::get_status::<P::M>(comp, kind, p), "fmi2GetStatus");
                }
                1 => {
                    let mut v = f64::NAN;
                    let p = if null { ptr::null_mut() } else { &mut v };
                    let st = status_ok(
                        abi::get_real_status::<P::M>(comp, kind, p),
                        "fmi2GetRealStatus",
                    );
                    if st == OK && !null {
                        oracle!(v.is_finite(), "fmi2LastSuccessfulTime = {v}");
                    }
                }
                2 => {
                    let mut v: c_int = -7;
                    let p = if null { ptr::null_mut() } else { &mut v };
                    status_ok(
                        abi::get_integer_status::<P::M>(comp, kind, p),
                        "fmi2GetIntegerStatus",
                    );
                }
                3 => {
                    let mut v: c_int = -7;
                    let p = if null { ptr::null_mut() } else { &mut v };
                    let st = status_ok(
                        abi::get_boolean_status::<P::M>(comp, kind, p),
                        "fmi2GetBooleanStatus",
                    );
                    if st == OK && !null {
                        oracle!(v == 0 || v == 1, "fmi2Terminated = {v}");
                    }
                }
                _ => {
                    let mut v: *const c_char = ptr::null();
                    let p = if null { ptr::null_mut() } else { &mut v };
                    status_ok(
                        abi::get_string_status::<P::M>(comp, kind, p),
                        "fmi2GetStringStatus",
                    );
                }
            }
        }
    }

    unsafe fn unsupported(&mut self, c: &mut Cur) {
        let s = self.slot(c);
        let comp = self.comp(s);
        let st = unsafe {
            match c.u8() % 4 {
                0 => abi::get_directional_derivative::<P::M>(
                    comp,
                    std::ptr::null(),
                    0,
                    std::ptr::null(),
                    0,
                    std::ptr::null(),
                    std::ptr::null_mut(),
                ),
                1 => abi::set_real_input_derivatives::<P::M>(
                    comp,
                    std::ptr::null(),
                    0,
                    std::ptr::null(),
                    std::ptr::null(),
                ),
                2 => abi::get_real_output_derivatives::<P::M>(
                    comp,
                    std::ptr::null(),
                    0,
                    std::ptr::null(),
                    std::ptr::null_mut(),
                ),
                _ => abi::cancel_step::<P::M>(comp),
            }
        };
        oracle!(
            status_ok(st, "unsupported function") >= ERROR,
            "an unsupported function returned {st}"
        );
    }

    unsafe fn foreign(&mut self, c: &mut Cur) {
        unsafe { self.ensure_foreign() };
        let s = self.slot(c);
        let comp = self.comp(s);
        let f = self.foreign;
        let which = c.u8() % 9;
        unsafe {
            match which {
                0 => {
                    let r = [0u32];
                    let mut v = [0.0];
                    let st = abi::get_real::<P::M>(ptr::null_mut(), r.as_ptr(), 1, v.as_mut_ptr());
                    oracle!(st == ERROR, "fmi2GetReal(NULL component) gave {st}");
                }
                1 => {
                    let st = abi::do_step::<P::M>(f, 0.0, 1e-3, 1);
                    oracle!(st == ERROR, "fmi2DoStep(foreign component) gave {st}");
                }
                2 => {
                    abi::free_instance::<P::M>(f);
                    abi::free_instance::<P::M>(ptr::null_mut());
                    // Still alive: ASan would report a use after free here.
                    let st = abi::set_debug_logging::<P::F>(f, 0, 0, ptr::null());
                    oracle!(st == OK, "the foreign instance after a refused free: {st}");
                }
                3 => {
                    let st = abi::set_fmu_state::<P::M>(comp, self.foreign_state);
                    oracle!(st >= ERROR, "fmi2SetFMUstate(foreign state) gave {st}");
                }
                4 => {
                    let mut fs = self.foreign_state;
                    let st = abi::free_fmu_state::<P::M>(comp, &mut fs);
                    oracle!(
                        st >= ERROR && fs == self.foreign_state,
                        "fmi2FreeFMUstate(foreign state) gave {st}"
                    );
                }
                5 => {
                    let mut size = 0usize;
                    let st =
                        abi::serialized_fmu_state_size::<P::M>(comp, self.foreign_state, &mut size);
                    oracle!(
                        st >= ERROR,
                        "fmi2SerializedFMUstateSize(foreign state) gave {st}"
                    );
                }
                6 | 7 => {
                    // A foreign handle in *state is not ours: the FMU may only replace it.
                    let mut fs = self.foreign_state;
                    let st = if which == 6 {
                        abi::get_fmu_state::<P::M>(comp, &mut fs)
                    } else {
                        let b = &self.bufs[c.u8() as usize % BUFS];
                        abi::deserialize_fmu_state::<P::M>(
                            comp,
                            b.as_ptr().cast(),
                            b.len(),
                            &mut fs,
                        )
                    };
                    status_ok(st, "fmi2GetFMUstate/DeSerialize(foreign handle)");
                    if fs != self.foreign_state && !fs.is_null() {
                        // A new state of M: keep it in a free pool slot or free it now.
                        match self.states.iter().position(|p| p.is_null()) {
                            Some(k) => {
                                self.states[k] = fs;
                                self.states_t[k] = self.slots[s].t;
                            }
                            None => {
                                let st = abi::free_fmu_state::<P::M>(comp, &mut fs);
                                oracle!(
                                    st == OK,
                                    "freeing a new state right after creating it: {st}"
                                );
                            }
                        }
                    }
                }
                _ => {
                    let st = abi::enter_initialization_mode::<P::M>(f);
                    oracle!(
                        st == ERROR,
                        "fmi2EnterInitializationMode(foreign component) gave {st}"
                    );
                }
            }
        }
    }

    /// GetReal/Integer/Boolean all, GetFMUstate, SetFMUstate, again: nothing may change.
    unsafe fn round_trip(&mut self, c: &mut Cur) {
        let s = self.slot(c);
        let comp = self.comp(s);
        let all = |t: u8| -> Vec<u32> {
            P::M::variables()
                .iter()
                .filter(|v| base_type(v) == t)
                .map(|v| v.vr)
                .collect()
        };
        let (rv, iv, bv) = (all(0), all(1), all(2));
        let read = |comp| unsafe {
            let mut r = vec![0.0f64; rv.len()];
            let mut i = vec![0 as c_int; iv.len()];
            let mut b = vec![0 as c_int; bv.len()];
            let s1 = abi::get_real::<P::M>(comp, rv.as_ptr(), rv.len(), r.as_mut_ptr());
            let s2 = abi::get_integer::<P::M>(comp, iv.as_ptr(), iv.len(), i.as_mut_ptr());
            let s3 = abi::get_boolean::<P::M>(comp, bv.as_ptr(), bv.len(), b.as_mut_ptr());
            (
                (s1, s2, s3),
                r.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                i,
                b,
            )
        };
        let before = read(comp);
        let (s1, s2, s3) = before.0;
        if s1.max(s2).max(s3) > WARNING {
            return;
        }
        let mut st_ptr: fmi2FMUstate = ptr::null_mut();
        unsafe {
            let st = abi::get_fmu_state::<P::M>(comp, &mut st_ptr);
            oracle!(st == OK, "fmi2GetFMUstate after successful reads gave {st}");
            let st = abi::set_fmu_state::<P::M>(comp, st_ptr);
            oracle!(st == OK, "fmi2SetFMUstate of a state just taken gave {st}");
            let after = read(comp);
            // A status may drop from fmi2Warning to fmi2OK: in initialization mode the first read
            // computes the outputs and reports the model's warnings once.
            let (a1, a2, a3) = after.0;
            oracle!(
                a1.max(a2).max(a3) <= WARNING,
                "reads after SetFMUstate failed: {:?}",
                after.0
            );
            if (&after.1, &after.2, &after.3) != (&before.1, &before.2, &before.3) {
                let names = |t: u8| -> Vec<&str> {
                    P::M::variables()
                        .iter()
                        .filter(|v| base_type(v) == t)
                        .map(|v| v.name)
                        .collect()
                };
                let (rn, in_, bn) = (names(0), names(1), names(2));
                let mut diff = Vec::new();
                for (i, (a, b)) in before.1.iter().zip(&after.1).enumerate() {
                    if a != b {
                        diff.push(format!(
                            "{} {} -> {}",
                            rn[i],
                            f64::from_bits(*a),
                            f64::from_bits(*b)
                        ));
                    }
                }
                for (i, (a, b)) in before.2.iter().zip(&after.2).enumerate() {
                    if a != b {
                        diff.push(format!("{} {a} -> {b}", in_[i]));
                    }
                }
                for (i, (a, b)) in before.3.iter().zip(&after.3).enumerate() {
                    if a != b {
                        diff.push(format!("{} {a} -> {b}", bn[i]));
                    }
                }
                oracle!(
                    false,
                    "values changed across GetFMUstate/SetFMUstate: statuses {:?} -> {:?}; {}",
                    before.0,
                    after.0,
                    diff.join(", ")
                );
            }
            let st = abi::free_fmu_state::<P::M>(comp, &mut st_ptr);
            oracle!(st == OK, "fmi2FreeFMUstate gave {st}");
        }
    }

    unsafe fn op(&mut self, c: &mut Cur) {
        let code = c.u8() % OPS;
        if trace() {
            eprintln!("op {code}");
        }
        // SAFETY (every arm): the harness's pointer discipline, see the module comment.
        unsafe {
            match code {
                x if x == Op::Instantiate as u8 => self.instantiate(c),
                x if x == Op::Free as u8 => {
                    let s = self.slot(c);
                    self.free_slot(s)
                }
                x if x == Op::Setup as u8 => {
                    let s = self.slot(c);
                    let tol_def = boolean(c);
                    let tol = real::<P::M>(c, None);
                    let start = if c.u8() < 128 {
                        0.0
                    } else {
                        real::<P::M>(c, None)
                    };
                    let stop_def = boolean(c);
                    let stop = real::<P::M>(c, None);
                    let st = status_ok(
                        abi::setup_experiment::<P::M>(
                            self.comp(s),
                            tol_def,
                            tol,
                            start,
                            stop_def,
                            stop,
                        ),
                        "fmi2SetupExperiment",
                    );
                    if st == OK {
                        self.slots[s].t = start;
                    }
                }
                x if x == Op::EnterInit as u8 => {
                    let s = self.slot(c);
                    status_ok(
                        abi::enter_initialization_mode::<P::M>(self.comp(s)),
                        "fmi2EnterInitializationMode",
                    );
                }
                x if x == Op::ExitInit as u8 => {
                    let s = self.slot(c);
                    status_ok(
                        abi::exit_initialization_mode::<P::M>(self.comp(s)),
                        "fmi2ExitInitializationMode",
                    );
                }
                x if x == Op::Terminate as u8 => {
                    let s = self.slot(c);
                    status_ok(abi::terminate::<P::M>(self.comp(s)), "fmi2Terminate");
                }
                x if x == Op::Reset as u8 => {
                    let s = self.slot(c);
                    if status_ok(abi::reset::<P::M>(self.comp(s)), "fmi2Reset") == OK {
                        self.slots[s].t = 0.0;
                    }
                }
                x if x == Op::DebugLogging as u8 => {
                    let s = self.slot(c);
                    let on = boolean(c);
                    let n = c.u8() as usize % 9;
                    let null_arr = n > 0 && c.u8() >= 240;
                    let names: [&CStr; 8] = [
                        c"logEvents",
                        c"logStatusWarning",
                        c"logStatusDiscard",
                        c"logStatusError",
                        c"logStatusFatal",
                        c"logAll",
                        c"logBogus",
                        c"",
                    ];
                    let arr: Vec<*const c_char> = (0..n)
                        .map(|_| {
                            let i = c.u8() as usize;
                            if i % 10 == 9 {
                                ptr::null()
                            } else {
                                names[i % 10 % 8].as_ptr()
                            }
                        })
                        .collect();
                    status_ok(
                        abi::set_debug_logging::<P::M>(
                            self.comp(s),
                            on,
                            n,
                            arr_ptr(&arr, null_arr),
                        ),
                        "fmi2SetDebugLogging",
                    );
                }
                x if x == Op::SetReal as u8 => {
                    let s = self.slot(c);
                    let (vrs, vn, valn) = vr_array::<P::M>(c, 0);
                    let vals: Vec<f64> = vrs.iter().map(|r| real(c, var_of::<P::M>(*r))).collect();
                    status_ok(
                        abi::set_real::<P::M>(
                            self.comp(s),
                            arr_ptr(&vrs, vn),
                            vrs.len(),
                            arr_ptr(&vals, valn),
                        ),
                        "fmi2SetReal",
                    );
                }
                x if x == Op::GetReal as u8 => {
                    let s = self.slot(c);
                    let (vrs, vn, valn) = vr_array::<P::M>(c, 0);
                    let mut v = vec![0.0f64; vrs.len()];
                    let st = status_ok(
                        abi::get_real::<P::M>(
                            self.comp(s),
                            arr_ptr(&vrs, vn),
                            vrs.len(),
                            arr_mut(&mut v, valn),
                        ),
                        "fmi2GetReal",
                    );
                    if !vn && !valn {
                        self.finite_check("fmi2GetReal", st, &vrs, &v);
                    }
                }
                x if x == Op::SetInteger as u8 => {
                    let s = self.slot(c);
                    let (vrs, vn, valn) = vr_array::<P::M>(c, 1);
                    let vals: Vec<c_int> =
                        vrs.iter().map(|r| integer(c, var_of::<P::M>(*r))).collect();
                    status_ok(
                        abi::set_integer::<P::M>(
                            self.comp(s),
                            arr_ptr(&vrs, vn),
                            vrs.len(),
                            arr_ptr(&vals, valn),
                        ),
                        "fmi2SetInteger",
                    );
                }
                x if x == Op::GetInteger as u8 => {
                    let s = self.slot(c);
                    let (vrs, vn, valn) = vr_array::<P::M>(c, 1);
                    let mut v = vec![0 as c_int; vrs.len()];
                    status_ok(
                        abi::get_integer::<P::M>(
                            self.comp(s),
                            arr_ptr(&vrs, vn),
                            vrs.len(),
                            arr_mut(&mut v, valn),
                        ),
                        "fmi2GetInteger",
                    );
                }
                x if x == Op::SetBoolean as u8 => {
                    let s = self.slot(c);
                    let (vrs, vn, valn) = vr_array::<P::M>(c, 2);
                    let vals: Vec<c_int> = vrs.iter().map(|_| boolean(c)).collect();
                    status_ok(
                        abi::set_boolean::<P::M>(
                            self.comp(s),
                            arr_ptr(&vrs, vn),
                            vrs.len(),
                            arr_ptr(&vals, valn),
                        ),
                        "fmi2SetBoolean",
                    );
                }
                x if x == Op::GetBoolean as u8 => {
                    let s = self.slot(c);
                    let (vrs, vn, valn) = vr_array::<P::M>(c, 2);
                    let mut v = vec![-9 as c_int; vrs.len()];
                    let st = status_ok(
                        abi::get_boolean::<P::M>(
                            self.comp(s),
                            arr_ptr(&vrs, vn),
                            vrs.len(),
                            arr_mut(&mut v, valn),
                        ),
                        "fmi2GetBoolean",
                    );
                    if st <= WARNING && !valn {
                        oracle!(
                            v.iter().all(|&b| b == 0 || b == 1),
                            "fmi2GetBoolean gave {v:?}"
                        );
                    }
                }
                x if x == Op::SetString as u8 => {
                    let s = self.slot(c);
                    let (vrs, vn, valn) = vr_array::<P::M>(c, 3);
                    let owned: Vec<Option<CString>> = vrs
                        .iter()
                        .map(|_| {
                            let n = c.u8() as usize;
                            if n >= 250 {
                                None
                            } else {
                                let b: Vec<u8> = c
                                    .bytes(n % 40)
                                    .iter()
                                    .map(|&b| if b == 0 { 0xC3 } else { b })
                                    .collect();
                                Some(CString::new(b).expect("NULs replaced"))
                            }
                        })
                        .collect();
                    let ptrs: Vec<*const c_char> = owned
                        .iter()
                        .map(|o| o.as_ref().map_or(ptr::null(), |s| s.as_ptr()))
                        .collect();
                    status_ok(
                        abi::set_string::<P::M>(
                            self.comp(s),
                            arr_ptr(&vrs, vn),
                            vrs.len(),
                            arr_ptr(&ptrs, valn),
                        ),
                        "fmi2SetString",
                    );
                }
                x if x == Op::GetString as u8 => {
                    let s = self.slot(c);
                    let (vrs, vn, valn) = vr_array::<P::M>(c, 3);
                    let mut v: Vec<*const c_char> = vec![ptr::null(); vrs.len()];
                    let st = status_ok(
                        abi::get_string::<P::M>(
                            self.comp(s),
                            arr_ptr(&vrs, vn),
                            vrs.len(),
                            arr_mut(&mut v, valn),
                        ),
                        "fmi2GetString",
                    );
                    if st <= WARNING && !valn {
                        for p in &v {
                            oracle!(!p.is_null(), "fmi2GetString: OK but a NULL string");
                            // SAFETY: valid until the next call on the instance; ASan checks.
                            let _ = CStr::from_ptr(*p).to_bytes().len();
                        }
                    }
                }
                x if x == Op::DoStep as u8 => self.do_step(c),
                x if x == Op::GetState as u8 => self.get_state(c),
                x if x == Op::SetState as u8 => self.set_state(c),
                x if x == Op::FreeState as u8 => self.free_state(c),
                x if x == Op::Serialize as u8 => self.serialize(c),
                x if x == Op::Deserialize as u8 => self.deserialize(c),
                x if x == Op::Status as u8 => self.status(c),
                x if x == Op::Unsupported as u8 => self.unsupported(c),
                x if x == Op::Run as u8 => self.run(c),
                x if x == Op::Foreign as u8 => self.foreign(c),
                x if x == Op::RoundTrip as u8 => self.round_trip(c),
                x if x == Op::Reenter as u8 => {
                    let s = self.slot(c);
                    self.slots[s].env.reenter.set(true);
                }
                _ => {
                    oracle!(
                        CStr::from_ptr(abi::get_types_platform::<P::M>()) == c"default",
                        "fmi2GetTypesPlatform"
                    );
                    oracle!(
                        CStr::from_ptr(abi::get_version::<P::M>()) == c"2.0",
                        "fmi2GetVersion"
                    );
                }
            }
        }
    }

    /// Free everything the input created (LeakSanitizer checks that nothing is left).
    unsafe fn cleanup(&mut self) {
        unsafe {
            if self.states.iter().any(|p| !p.is_null()) {
                let (c, _env) = plain_instance::<P::M>("cleanup");
                for k in 0..STATES {
                    if !self.states[k].is_null() {
                        let st = abi::free_fmu_state::<P::M>(c, &mut self.states[k]);
                        oracle!(
                            st == OK && self.states[k].is_null(),
                            "cleanup: fmi2FreeFMUstate gave {st}"
                        );
                    }
                }
                abi::free_instance::<P::M>(c);
            }
            for s in 0..SLOTS {
                self.free_slot(s);
            }
            if !self.foreign.is_null() {
                let st = abi::free_fmu_state::<P::F>(self.foreign, &mut self.foreign_state);
                oracle!(st == OK, "cleanup: foreign fmi2FreeFMUstate gave {st}");
                abi::free_instance::<P::F>(self.foreign);
                self.foreign = ptr::null_mut();
            }
        }
    }
}

/// Run one fuzz input against model `P::M`.
pub fn run<P: Profile>(data: &[u8]) {
    let mut h = Harness::<P>::new();
    let mut c = Cur::new(data);
    let mut ops = 0;
    while !c.done() && ops < 1024 {
        // SAFETY: see the module comment; every pointer passed is NULL or valid.
        unsafe { h.op(&mut c) };
        ops += 1;
    }
    // SAFETY: as above.
    unsafe { h.cleanup() };
}

/// Strict finiteness for every model when `HOVERLOAD_FUZZ_FINITE=1` (exploration runs).
pub fn strict_finite() -> bool {
    static STRICT: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *STRICT.get_or_init(|| std::env::var("HOVERLOAD_FUZZ_FINITE").is_ok_and(|v| v == "1"))
}
