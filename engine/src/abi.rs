//! The C ABI of an FMU as its importer sees it: the binary loaded with `libloading` (dlopen /
//! LoadLibrary), the FMI 2.0 or 3.0 Co-Simulation functions looked up by name, one instance created
//! with this crate's logger, and every call made through the function pointers.
//!
//! This is the only module of the engine with `unsafe`: each call hands the FMU pointers into
//! memory this module owns for the duration of the call (value references, values, the
//! instance's callbacks and log, which live as long as the instance). Everything outside sees
//! safe methods that return the FMI status as an `i32` (0 OK ... 4 Fatal), as the C function did.
//!
//! The log callbacks run inside `catch_unwind` and never unwind into the FMU. The FMI 2.0 logger
//! is variadic in C (`fmi2CallbackLogger`, printf-style); stable Rust cannot define a variadic
//! function, so ours takes the five fixed arguments only, which is the C calling convention of a
//! variadic call on every platform the FMUs ship for (x86-64 System V and Windows x64: the fixed
//! arguments travel in the same registers; the variadic ones are never read). The message is then
//! what a printf-style logger would print for a message without conversions: `%%` becomes `%`
//! (the shipped FMUs escape every `%` and pass no arguments, src/fmi2/abi.rs); any other `%` is
//! kept as it is. FMI 3.0's `fmi3LogMessageCallback` has no variadic part.

use std::collections::VecDeque;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::Mutex;

/// Log lines kept per instance (the oldest are dropped), as the fmpy engine keeps
/// (`hoverload.fmi.LOG_LINES_KEPT`).
pub const LOG_LINES_KEPT: usize = 200;

/// The FMI version of a binary.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Version {
    /// FMI 2.0 Co-Simulation (`fmi2*` functions).
    V2,
    /// FMI 3.0 Co-Simulation (`fmi3*` functions).
    V3,
}

/// One message of the FMU: status, category, text.
pub type LogLine = (i32, String, String);

/// Where the callbacks put the FMU's messages (one per instance, boxed: its address is the
/// environment pointer the FMU hands back).
#[derive(Debug, Default)]
pub struct LogBuffer {
    lines: Mutex<VecDeque<LogLine>>,
}

impl LogBuffer {
    fn push(&self, line: LogLine) {
        let mut lines = self.lines.lock().unwrap_or_else(|e| e.into_inner());
        if lines.len() == LOG_LINES_KEPT {
            lines.pop_front();
        }
        lines.push_back(line);
    }

    /// The messages kept, oldest first.
    pub fn lines(&self) -> Vec<LogLine> {
        let lines = self.lines.lock().unwrap_or_else(|e| e.into_inner());
        lines.iter().cloned().collect()
    }

    /// Forget every message (a reset instance starts a new run).
    pub fn clear(&self) {
        self.lines.lock().unwrap_or_else(|e| e.into_inner()).clear();
    }
}

/// `%%` -> `%`: what printf prints of a message without conversions (see the module comment).
pub fn unescape_percent(message: &str) -> String {
    message.replace("%%", "%")
}

// ------------------------------------------------------------------------------------------
// FMI 2.0 types

type Fmi2Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);
type Fmi2Alloc = unsafe extern "C" fn(usize, usize) -> *mut c_void;
type Fmi2Free = unsafe extern "C" fn(*mut c_void);

/// `fmi2CallbackFunctions` (the logger field declared with the fixed arguments only).
#[repr(C)]
struct Fmi2Callbacks {
    logger: Option<Fmi2Logger>,
    allocate_memory: Option<Fmi2Alloc>,
    free_memory: Option<Fmi2Free>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    component_environment: *mut c_void,
}

unsafe extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

unsafe extern "C" fn fmi2_calloc(n: usize, size: usize) -> *mut c_void {
    // SAFETY: the C library's calloc, as FMI 2.0's allocateMemory is specified.
    unsafe { calloc(n, size) }
}

unsafe extern "C" fn fmi2_free(p: *mut c_void) {
    // SAFETY: `p` came from fmi2_calloc (or is NULL), as the standard requires.
    unsafe { free(p) }
}

/// A C string argument as text (NULL: empty), invalid UTF-8 replaced.
///
/// SAFETY: `p` is NULL or a NUL-terminated string valid for the call.
unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: as the function's contract.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

unsafe extern "C" fn fmi2_logger(
    env: *mut c_void,
    _instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: `env` is the componentEnvironment we passed: a LogBuffer alive while the
        // instance is; the strings are the FMU's, valid for the call.
        let (sink, category, message) =
            unsafe { (&*(env as *const LogBuffer), text(category), text(message)) };
        sink.push((status, category, unescape_percent(&message)));
    }));
}

unsafe extern "C" fn fmi3_logger(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: `env` is the instanceEnvironment we passed (a LogBuffer alive while the
        // instance is); the strings are valid for the call.
        let (sink, category, message) =
            unsafe { (&*(env as *const LogBuffer), text(category), text(message)) };
        sink.push((status, category, message));
    }));
}

type Comp = *mut c_void;
type Vr = *const u32;
/// A function of the instance alone (`fmi2Terminate`, `fmi3Reset`, ...).
type UnitFn = unsafe extern "C" fn(Comp) -> c_int;

/// The functions whose C signature is the same in FMI 2.0 and 3.0 (only the prefix differs),
/// looked up once per binary and called without a version match.
struct CommonFns {
    exit_initialization_mode: UnitFn,
    terminate: UnitFn,
    reset: UnitFn,
    free_instance: unsafe extern "C" fn(Comp),
}

struct Fmi2Fns {
    instantiate: unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const Fmi2Callbacks,
        c_int,
        c_int,
    ) -> Comp,
    set_debug_logging: unsafe extern "C" fn(Comp, c_int, usize, *const *const c_char) -> c_int,
    setup_experiment: unsafe extern "C" fn(Comp, c_int, f64, f64, c_int, f64) -> c_int,
    enter_initialization_mode: unsafe extern "C" fn(Comp) -> c_int,
    set_real: unsafe extern "C" fn(Comp, Vr, usize, *const f64) -> c_int,
    get_real: unsafe extern "C" fn(Comp, Vr, usize, *mut f64) -> c_int,
    set_integer: unsafe extern "C" fn(Comp, Vr, usize, *const c_int) -> c_int,
    set_boolean: unsafe extern "C" fn(Comp, Vr, usize, *const c_int) -> c_int,
    get_boolean: unsafe extern "C" fn(Comp, Vr, usize, *mut c_int) -> c_int,
    set_string: unsafe extern "C" fn(Comp, Vr, usize, *const *const c_char) -> c_int,
    do_step: unsafe extern "C" fn(Comp, f64, f64, c_int) -> c_int,
}

type Fmi3LogFn = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

struct Fmi3Fns {
    instantiate: unsafe extern "C" fn(
        *const c_char,
        *const c_char,
        *const c_char,
        bool,
        bool,
        bool,
        bool,
        Vr,
        usize,
        *mut c_void,
        Option<Fmi3LogFn>,
        *const c_void,
    ) -> Comp,
    set_debug_logging: unsafe extern "C" fn(Comp, bool, usize, *const *const c_char) -> c_int,
    enter_initialization_mode: unsafe extern "C" fn(Comp, bool, f64, f64, bool, f64) -> c_int,
    set_float64: unsafe extern "C" fn(Comp, Vr, usize, *const f64, usize) -> c_int,
    get_float64: unsafe extern "C" fn(Comp, Vr, usize, *mut f64, usize) -> c_int,
    set_int32: unsafe extern "C" fn(Comp, Vr, usize, *const i32, usize) -> c_int,
    set_int64: unsafe extern "C" fn(Comp, Vr, usize, *const i64, usize) -> c_int,
    set_boolean: unsafe extern "C" fn(Comp, Vr, usize, *const bool, usize) -> c_int,
    get_boolean: unsafe extern "C" fn(Comp, Vr, usize, *mut bool, usize) -> c_int,
    set_string: unsafe extern "C" fn(Comp, Vr, usize, *const *const c_char, usize) -> c_int,
    #[allow(clippy::type_complexity)]
    do_step: unsafe extern "C" fn(
        Comp,
        f64,
        f64,
        bool,
        *mut bool,
        *mut bool,
        *mut bool,
        *mut f64,
    ) -> c_int,
}

enum Fns {
    V2(Fmi2Fns),
    V3(Fmi3Fns),
}

/// A loaded FMU binary and its Co-Simulation functions.
pub struct Library {
    common: CommonFns,
    fns: Fns,
    // Last: the function pointers above point into it.
    _lib: libloading::Library,
}

// SAFETY: the library handle and plain function pointers may be used from any thread (FMI
// requires an FMU's functions to be callable from whichever thread the importer uses).
unsafe impl Send for Library {}

macro_rules! symbols {
    ($lib:expr, $prefix:literal, $ty:ident { $($field:ident = $name:literal),* $(,)? }) => {{
        $ty { $($field: {
            let name = concat!($prefix, $name);
            // SAFETY: the symbol is the FMI function of that name, whose C signature the field's
            // type declares (FMI 2.0 / 3.0 headers).
            let sym = unsafe { $lib.get(concat!($prefix, $name, "\0").as_bytes()) }
                .map_err(|e| format!("the FMU binary exports no {name}: {e}"))?;
            *sym
        }),* }
    }};
}

/// [`CommonFns`] of the version `$prefix` ("fmi2", "fmi3").
macro_rules! common_symbols {
    ($lib:expr, $prefix:literal) => {
        symbols!($lib, $prefix, CommonFns {
            exit_initialization_mode = "ExitInitializationMode",
            terminate = "Terminate",
            reset = "Reset",
            free_instance = "FreeInstance",
        })
    };
}

impl Library {
    /// Load the binary at `path` (FMI `version`) and look up its Co-Simulation functions.
    pub fn load(path: &Path, version: Version) -> Result<Library, String> {
        // SAFETY: loading a shared library runs its initialisers; an FMU binary is made to be
        // loaded by an importer in its process.
        let lib = unsafe { libloading::Library::new(path) }
            .map_err(|e| format!("cannot load {}: {e}", path.display()))?;
        let (common, fns) = match version {
            Version::V2 => (
                common_symbols!(lib, "fmi2"),
                Fns::V2(symbols!(lib, "fmi2", Fmi2Fns {
                    instantiate = "Instantiate",
                    set_debug_logging = "SetDebugLogging",
                    setup_experiment = "SetupExperiment",
                    enter_initialization_mode = "EnterInitializationMode",
                    set_real = "SetReal",
                    get_real = "GetReal",
                    set_integer = "SetInteger",
                    set_boolean = "SetBoolean",
                    get_boolean = "GetBoolean",
                    set_string = "SetString",
                    do_step = "DoStep",
                })),
            ),
            Version::V3 => (
                common_symbols!(lib, "fmi3"),
                Fns::V3(symbols!(lib, "fmi3", Fmi3Fns {
                    instantiate = "InstantiateCoSimulation",
                    set_debug_logging = "SetDebugLogging",
                    enter_initialization_mode = "EnterInitializationMode",
                    set_float64 = "SetFloat64",
                    get_float64 = "GetFloat64",
                    set_int32 = "SetInt32",
                    set_int64 = "SetInt64",
                    set_boolean = "SetBoolean",
                    get_boolean = "GetBoolean",
                    set_string = "SetString",
                    do_step = "DoStep",
                })),
            ),
        };
        Ok(Library {
            common,
            fns,
            _lib: lib,
        })
    }

    /// The FMI version of the functions loaded.
    pub fn version(&self) -> Version {
        match self.fns {
            Fns::V2(_) => Version::V2,
            Fns::V3(_) => Version::V3,
        }
    }
}

fn c_string(s: &str, what: &str) -> Result<CString, String> {
    CString::new(s).map_err(|_| format!("{what} {s:?} contains a NUL byte"))
}

/// One instance of a loaded FMU (or none yet: [`Instance::instantiate`] creates it).
pub struct Instance {
    lib: Library,
    component: Comp,
    log: Box<LogBuffer>,
    callbacks: Box<Fmi2Callbacks>,
    // fmi3DoStep's output arguments.
    event_handling_needed: bool,
    terminate_simulation: bool,
    early_return: bool,
    last_successful_time: f64,
    // fmi2GetBoolean's values (fmi2Boolean is a C int).
    int_scratch: Vec<c_int>,
}

// SAFETY: the component pointer is only used through this struct (one thread at a time, as
// `&mut self` enforces), which FMI permits from any thread.
unsafe impl Send for Instance {}
// SAFETY: no `&self` method calls into the FMU or writes anything but the log, which is behind a
// mutex; every FMI call takes `&mut self`.
unsafe impl Sync for Instance {}

impl Instance {
    /// An instance of `lib`, not yet instantiated.
    pub fn new(lib: Library) -> Instance {
        let log = Box::<LogBuffer>::default();
        let callbacks = Box::new(Fmi2Callbacks {
            logger: Some(fmi2_logger),
            allocate_memory: Some(fmi2_calloc),
            free_memory: Some(fmi2_free),
            step_finished: None,
            component_environment: &*log as *const LogBuffer as *mut c_void,
        });
        Instance {
            lib,
            component: std::ptr::null_mut(),
            log,
            callbacks,
            event_handling_needed: false,
            terminate_simulation: false,
            early_return: false,
            last_successful_time: 0.0,
            int_scratch: Vec::new(),
        }
    }

    /// The FMI version of the instance's functions.
    pub fn version(&self) -> Version {
        self.lib.version()
    }

    /// Whether an instance exists (instantiated and not freed).
    pub fn instantiated(&self) -> bool {
        !self.component.is_null()
    }

    /// The FMU's messages kept, oldest first.
    pub fn log(&self) -> &LogBuffer {
        &self.log
    }

    /// `fmi2Instantiate(name, fmi2CoSimulation, guid, resources, callbacks, visible, loggingOn)`
    /// or `fmi3InstantiateCoSimulation(name, token, resources, visible, loggingOn, false, false,
    /// NULL, 0, log, logMessage, NULL)`; `Err` when the FMU returned NULL (or an argument has a NUL).
    pub fn instantiate(
        &mut self,
        name: &str,
        token: &str,
        resources: &str,
        visible: bool,
        logging_on: bool,
    ) -> Result<(), String> {
        if self.instantiated() {
            return Err("the instance exists already".into());
        }
        let (name, token, resources) = (
            c_string(name, "instance name")?,
            c_string(token, "GUID / instantiation token")?,
            c_string(resources, "resource location")?,
        );
        let env = &*self.log as *const LogBuffer as *mut c_void;
        let component = match &self.lib.fns {
            // SAFETY: the strings and the callbacks struct outlive the call (the callbacks and
            // the log buffer live as long as `self`, which frees the instance before them).
            Fns::V2(f) => unsafe {
                (f.instantiate)(
                    name.as_ptr(),
                    1,
                    token.as_ptr(),
                    resources.as_ptr(),
                    &*self.callbacks,
                    c_int::from(visible),
                    c_int::from(logging_on),
                )
            },
            // SAFETY: as above; no required intermediate variables, no intermediate update.
            Fns::V3(f) => unsafe {
                (f.instantiate)(
                    name.as_ptr(),
                    token.as_ptr(),
                    resources.as_ptr(),
                    visible,
                    logging_on,
                    false,
                    false,
                    std::ptr::null(),
                    0,
                    env,
                    Some(fmi3_logger),
                    std::ptr::null(),
                )
            },
        };
        if component.is_null() {
            return Err("the FMU returned NULL".into());
        }
        self.component = component;
        Ok(())
    }

    fn comp(&self) -> Result<Comp, i32> {
        if self.component.is_null() {
            Err(4)
        } else {
            Ok(self.component)
        }
    }

    /// `fmi2SetDebugLogging` / `fmi3SetDebugLogging` with these categories.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> i32 {
        let Ok(c) = self.comp() else { return 4 };
        let owned: Vec<CString> = categories
            .iter()
            .filter_map(|s| CString::new(s.as_str()).ok())
            .collect();
        let ptrs: Vec<*const c_char> = owned.iter().map(|s| s.as_ptr()).collect();
        match &self.lib.fns {
            // SAFETY: `ptrs` holds `ptrs.len()` strings alive for the call.
            Fns::V2(f) => unsafe {
                (f.set_debug_logging)(c, c_int::from(on), ptrs.len(), ptrs.as_ptr())
            },
            // SAFETY: as above.
            Fns::V3(f) => unsafe { (f.set_debug_logging)(c, on, ptrs.len(), ptrs.as_ptr()) },
        }
    }

    /// FMI 2.0: `fmi2SetupExperiment(no tolerance, start, stop)` then
    /// `fmi2EnterInitializationMode`; FMI 3.0: `fmi3EnterInitializationMode(no tolerance, start,
    /// stop)`. `Err((function, status))` names the call that failed.
    pub fn enter_initialization(
        &mut self,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), (&'static str, i32)> {
        let c = self.comp().map_err(|s| ("fmi2SetupExperiment", s))?;
        let (defined, stop) = (stop.is_some(), stop.unwrap_or(0.0));
        match &self.lib.fns {
            Fns::V2(f) => {
                // SAFETY: a live instance; scalar arguments.
                let s =
                    unsafe { (f.setup_experiment)(c, 0, 0.0, start, c_int::from(defined), stop) };
                if s > 1 {
                    return Err(("fmi2SetupExperiment", s));
                }
                // SAFETY: a live instance.
                let s = unsafe { (f.enter_initialization_mode)(c) };
                if s > 1 {
                    return Err(("fmi2EnterInitializationMode", s));
                }
            }
            Fns::V3(f) => {
                // SAFETY: a live instance; scalar arguments.
                let s =
                    unsafe { (f.enter_initialization_mode)(c, false, 0.0, start, defined, stop) };
                if s > 1 {
                    return Err(("fmi3EnterInitializationMode", s));
                }
            }
        }
        Ok(())
    }

    /// A [`CommonFns`] function `pick` chooses, on the instance.
    fn call_common(&mut self, pick: fn(&CommonFns) -> UnitFn) -> i32 {
        let Ok(c) = self.comp() else { return 4 };
        // SAFETY: a live instance, the function's only argument.
        unsafe { pick(&self.lib.common)(c) }
    }

    /// `fmi2ExitInitializationMode` / `fmi3ExitInitializationMode`.
    pub fn exit_initialization(&mut self) -> i32 {
        self.call_common(|f| f.exit_initialization_mode)
    }

    /// `fmi2Reset` / `fmi3Reset`.
    pub fn reset(&mut self) -> i32 {
        self.call_common(|f| f.reset)
    }

    /// `fmi2Terminate` / `fmi3Terminate`.
    pub fn terminate(&mut self) -> i32 {
        self.call_common(|f| f.terminate)
    }

    /// `fmi2FreeInstance` / `fmi3FreeInstance` (nothing when there is no instance).
    pub fn free_instance(&mut self) {
        let Ok(c) = self.comp() else { return };
        self.component = std::ptr::null_mut();
        // SAFETY: a live instance, freed once (the pointer is cleared above).
        unsafe { (self.lib.common.free_instance)(c) }
    }

    /// `fmi2SetReal` / `fmi3SetFloat64` of `values` at `vrs` (equal lengths).
    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> i32 {
        let Ok(c) = self.comp() else { return 4 };
        let n = vrs.len().min(values.len());
        match &self.lib.fns {
            // SAFETY: `n` value references and values, alive for the call.
            Fns::V2(f) => unsafe { (f.set_real)(c, vrs.as_ptr(), n, values.as_ptr()) },
            // SAFETY: as above.
            Fns::V3(f) => unsafe { (f.set_float64)(c, vrs.as_ptr(), n, values.as_ptr(), n) },
        }
    }

    /// `fmi2GetReal` / `fmi3GetFloat64` into `values` (equal lengths).
    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> i32 {
        let Ok(c) = self.comp() else { return 4 };
        let n = vrs.len().min(values.len());
        match &self.lib.fns {
            // SAFETY: `n` value references and `n` writable values, alive for the call.
            Fns::V2(f) => unsafe { (f.get_real)(c, vrs.as_ptr(), n, values.as_mut_ptr()) },
            // SAFETY: as above.
            Fns::V3(f) => unsafe { (f.get_float64)(c, vrs.as_ptr(), n, values.as_mut_ptr(), n) },
        }
    }

    /// `fmi2GetBoolean` / `fmi3GetBoolean`; each value as the master stores it in its row: the
    /// fmi2Boolean C int as a double (0.0 / 1.0 from these FMUs), fmi3Boolean as 0.0 / 1.0.
    #[inline]
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [f64]) -> i32 {
        let Ok(c) = self.comp() else { return 4 };
        let n = vrs.len().min(values.len());
        match &self.lib.fns {
            Fns::V2(f) => {
                self.int_scratch.resize(n, 0);
                // SAFETY: `n` value references and `n` writable C ints.
                let s =
                    unsafe { (f.get_boolean)(c, vrs.as_ptr(), n, self.int_scratch.as_mut_ptr()) };
                for (v, &b) in values.iter_mut().zip(&self.int_scratch) {
                    *v = f64::from(b);
                }
                s
            }
            Fns::V3(f) => {
                let mut bools = [false; 8];
                let mut status = 0;
                for (vrs, values) in vrs[..n].chunks(8).zip(values.chunks_mut(8)) {
                    let m = vrs.len();
                    // SAFETY: `m` value references and `m` writable one-byte booleans.
                    let s = unsafe { (f.get_boolean)(c, vrs.as_ptr(), m, bools.as_mut_ptr(), m) };
                    for (v, &b) in values.iter_mut().zip(&bools[..m]) {
                        *v = if b { 1.0 } else { 0.0 };
                    }
                    status = status.max(s);
                    if s > 1 {
                        break;
                    }
                }
                status
            }
        }
    }

    /// `fmi2SetInteger` / `fmi3SetInt32` of one value.
    pub fn set_integer(&mut self, vr: u32, value: i32) -> i32 {
        let Ok(c) = self.comp() else { return 4 };
        match &self.lib.fns {
            // SAFETY: one value reference and one value.
            Fns::V2(f) => unsafe { (f.set_integer)(c, &vr, 1, &value) },
            // SAFETY: as above.
            Fns::V3(f) => unsafe { (f.set_int32)(c, &vr, 1, &value, 1) },
        }
    }

    /// `fmi3SetInt64` of one value (FMI 3.0 enumerations); FMI 2.0: `fmi2SetInteger`.
    pub fn set_int64(&mut self, vr: u32, value: i64) -> i32 {
        let Ok(c) = self.comp() else { return 4 };
        match &self.lib.fns {
            Fns::V2(f) => {
                let Ok(v) = c_int::try_from(value) else {
                    return 3;
                };
                // SAFETY: one value reference and one value.
                unsafe { (f.set_integer)(c, &vr, 1, &v) }
            }
            // SAFETY: one value reference and one value.
            Fns::V3(f) => unsafe { (f.set_int64)(c, &vr, 1, &value, 1) },
        }
    }

    /// `fmi2SetBoolean` / `fmi3SetBoolean` of one value.
    pub fn set_boolean(&mut self, vr: u32, value: bool) -> i32 {
        let Ok(c) = self.comp() else { return 4 };
        match &self.lib.fns {
            // SAFETY: one value reference and one value.
            Fns::V2(f) => unsafe { (f.set_boolean)(c, &vr, 1, &c_int::from(value)) },
            // SAFETY: as above.
            Fns::V3(f) => unsafe { (f.set_boolean)(c, &vr, 1, &value, 1) },
        }
    }

    /// `fmi2SetString` / `fmi3SetString` of one value.
    pub fn set_string(&mut self, vr: u32, value: &str) -> i32 {
        let Ok(c) = self.comp() else { return 4 };
        let Ok(s) = CString::new(value) else { return 3 };
        let p = s.as_ptr();
        match &self.lib.fns {
            // SAFETY: one value reference and one string alive for the call.
            Fns::V2(f) => unsafe { (f.set_string)(c, &vr, 1, &p) },
            // SAFETY: as above.
            Fns::V3(f) => unsafe { (f.set_string)(c, &vr, 1, &p, 1) },
        }
    }

    /// `fmi2DoStep(tc, h, noSetFMUStatePriorToCurrentPoint = true)` / `fmi3DoStep(tc, h, true,
    /// ...)` (FMI 3.0's output flags are kept in the instance, as the fmpy engine does).
    #[inline]
    pub fn do_step(&mut self, tc: f64, h: f64) -> i32 {
        let Ok(c) = self.comp() else { return 4 };
        match &self.lib.fns {
            // SAFETY: a live instance; scalar arguments.
            Fns::V2(f) => unsafe { (f.do_step)(c, tc, h, 1) },
            // SAFETY: a live instance; the four output arguments point into `self`.
            Fns::V3(f) => unsafe {
                (f.do_step)(
                    c,
                    tc,
                    h,
                    true,
                    &mut self.event_handling_needed,
                    &mut self.terminate_simulation,
                    &mut self.early_return,
                    &mut self.last_successful_time,
                )
            },
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // The instance goes before the callbacks and the log it points to.
        self.free_instance();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_printf_escaped_message_reads_as_printf_would_print_it() {
        assert_eq!(unescape_percent("100%% of 5 %%s"), "100% of 5 %s");
        assert_eq!(unescape_percent("no percent"), "no percent");
    }

    #[test]
    fn the_log_keeps_the_newest_lines() {
        let log = LogBuffer::default();
        for i in 0..LOG_LINES_KEPT + 5 {
            log.push((1, "c".into(), format!("{i}")));
        }
        let lines = log.lines();
        assert_eq!(lines.len(), LOG_LINES_KEPT);
        assert_eq!(lines[0].2, "5");
        log.clear();
        assert!(log.lines().is_empty());
    }

    #[test]
    fn a_missing_binary_is_an_error_naming_it() {
        let err = Library::load(Path::new("/nonexistent/x.so"), Version::V2)
            .err()
            .expect("no such file");
        assert!(err.contains("/nonexistent/x.so"), "{err}");
    }

    #[test]
    fn the_loggers_ignore_a_null_environment() {
        // SAFETY: NULL strings and environment: the loggers must just return.
        unsafe {
            fmi2_logger(
                std::ptr::null_mut(),
                std::ptr::null(),
                3,
                std::ptr::null(),
                std::ptr::null(),
            );
            fmi3_logger(std::ptr::null_mut(), 3, std::ptr::null(), std::ptr::null());
        }
        let log = LogBuffer::default();
        let env = &log as *const LogBuffer as *mut c_void;
        let msg = c"at 50%% thrust";
        // SAFETY: a live LogBuffer and valid strings.
        unsafe {
            fmi2_logger(
                env,
                std::ptr::null(),
                3,
                c"logStatusError".as_ptr(),
                msg.as_ptr(),
            )
        };
        assert_eq!(
            log.lines(),
            vec![(3, "logStatusError".into(), "at 50% thrust".into())]
        );
    }
}
