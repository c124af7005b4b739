//! The C boundary of the FMI 3.0 API (Co-Simulation).
//!
//! Every entry point follows the pattern of the FMI 2.0 layer, written once for both in
//! [`crate::ffi::layer`] (this module says only what FMI 3.0 calls things, [`CLayer`]): the handle check (NULL, wrong magic: also an FMI 2.0
//! instance or another model's), the per-instance call guard, then inside the panic boundary
//! the pointer/length pairs become slices and the safe [`Instance`] method runs. A panic
//! becomes `fmi3Fatal` (or a NULL instance) plus a log line; it never unwinds into C.
//!
//! `fmi3Boolean` is C's `bool`; it is read here as a byte (0 false, anything else true), so an
//! importer's stray value is never undefined behaviour, and written as 0 or 1.
//!
//! The functions are listed once, in [`crate::fmi3::functions`], which generates the exports.
#![allow(non_camel_case_types, clippy::missing_safety_doc)]

use crate::core::layer::{MeArray, MeGet};
use crate::core::{Category, LogSink, Model, ModelExchange, Status};
use crate::ffi::layer::{self, CLayer, arg, scalar, stderr_note};
use crate::ffi::{self, boundary};
use crate::fmi3::instance::{CallResult, Instance, StepReport, types};
use crate::fmi3::state_machine::{Fmi3, Func};
use std::ffi::{CStr, c_char, c_int, c_void};

pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
/// C `bool`, read as a byte.
pub type fmi3Boolean = u8;
pub type fmi3Char = c_char;
pub type fmi3String = *const c_char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const u8;
/// C `bool`, read as a byte.
pub type fmi3Clock = u8;
pub type fmi3Status = c_int;
pub type fmi3DependencyKind = c_int;
pub type fmi3IntervalQualifier = c_int;

/// `fmi3LogMessageCallback` (not variadic: the message is plain text).
pub type fmi3LogMessageCallback =
    unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);
pub type fmi3IntermediateUpdateCallback = unsafe extern "C" fn(
    fmi3InstanceEnvironment,
    fmi3Float64,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Float64,
);
pub type fmi3ClockUpdateCallback = unsafe extern "C" fn(fmi3InstanceEnvironment);
pub type fmi3LockPreemptionCallback = unsafe extern "C" fn();
pub type fmi3UnlockPreemptionCallback = unsafe extern "C" fn();

const COMPONENT_MAGIC: u64 = 0x484f_5645_524c_4f33; // "HOVERLO3"

/// The importer's log callback with its environment (`None`: the importer passed NULL, and
/// nothing is logged). Unlike FMI 2.0's logger, `fmi3LogMessageCallback` has no instance-name
/// argument (`instanceEnvironment, status, category, message` in `fmi3FunctionTypes.h`): the
/// importer tells its instances apart by the environment pointer it passed to
/// `fmi3InstantiateCoSimulation`, which is handed back with every message.
#[derive(Clone)]
pub struct CLogger {
    log_message: Option<fmi3LogMessageCallback>,
    env: fmi3InstanceEnvironment,
}

// SAFETY: FMI requires the callback to be callable from whichever thread calls into the
// instance; the environment pointer is only handed back to it, never dereferenced here.
unsafe impl Send for CLogger {}
unsafe impl Sync for CLogger {}

impl LogSink for CLogger {
    fn log(&self, status: Status, category: Category, message: &str) {
        let Some(log) = self.log_message else {
            return;
        };
        let text: Vec<u8> = message.bytes().filter(|&b| b != 0).chain([0]).collect();
        // SAFETY: `text` is NUL-terminated with no other NUL; the category is a C string; the
        // callback is the importer's non-NULL function.
        unsafe {
            log(
                self.env,
                status as fmi3Status,
                category.c_name().as_ptr(),
                text.as_ptr().cast(),
            )
        }
    }
}

/// What FMI 3.0's C API calls things (the shared glue in [`crate::ffi::layer`]).
impl CLayer for Fmi3 {
    type Logger = CLogger;
    const HANDLE_MAGIC: u64 = COMPONENT_MAGIC;
    const HANDLE: &'static str = "fmi3Instance";
    const VRS: &'static str = "valueReferences[]";
    const VALUES: &'static str = "values[]";
    const COUNT: &'static str = "nValueReferences";
    const CATEGORIES_COUNT: &'static str = "nCategories";
    const STATE: &'static str = "FMUState";
    const STATE_SIZE_COUNT: &'static str = "size";
    const FREE_INSTANCE: &'static str = "fmi3FreeInstance";
    const FREE_FMU_STATE: Func = Func::FreeFMUState;
    const SERIALIZED_FMU_STATE_SIZE: Func = Func::SerializedFMUStateSize;
    const SERIALIZE_FMU_STATE: Func = Func::SerializeFMUState;
    const ME_STATES: MeArray = MeArray::new("continuousStates[]", "nContinuousStates");
    const ME_DERIVATIVES: MeArray = MeArray::new("derivatives[]", "nContinuousStates");
    const ME_NOMINALS: MeArray = MeArray::new("nominals[]", "nContinuousStates");
    const ME_INDICATORS: MeArray = MeArray::new("eventIndicators[]", "nEventIndicators");
    const EVENT_OUTPUT_NULL: &'static str = "an output argument (discreteStatesNeedUpdate, terminateSimulation, nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged, nextEventTimeDefined, nextEventTime) is NULL";
}

/// The instance behind an `fmi3Instance`.
pub type Inner<M> = layer::Inner<M, Fmi3>;

/// What an `fmi3Instance` points to.
pub type Component<M> = layer::Component<M, Fmi3>;

// ----- functions without an instance ------------------------------------------------------------

pub fn get_version<M: Model>() -> *const c_char {
    c"3.0".as_ptr()
}

/// Log `message` through a logger the importer passed to an instantiate function that fails
/// before an instance exists (or to stderr without one).
fn refuse_instantiation<M: Model>(
    log_message: Option<fmi3LogMessageCallback>,
    env: fmi3InstanceEnvironment,
    func: &str,
    why: &str,
) -> fmi3Instance {
    let text = format!("{func}: {why}");
    match log_message {
        Some(_) => CLogger { log_message, env }.log(Status::Error, Category::StatusError, &text),
        None => stderr_note::<M>(func, why),
    }
    std::ptr::null_mut()
}

/// `fmi3InstantiateModelExchange`: these FMUs implement Co-Simulation only.
pub unsafe fn instantiate_model_exchange<M: Model>(
    _instance_name: fmi3String,
    _token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    _logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log_message: Option<fmi3LogMessageCallback>,
) -> fmi3Instance {
    boundary(
        &mut (),
        |_| {
            refuse_instantiation::<M>(
                log_message,
                env,
                "fmi3InstantiateModelExchange",
                "this FMU implements Co-Simulation only (no <ModelExchange> in modelDescription.xml); use fmi3InstantiateCoSimulation",
            )
        },
        |_, _| {},
    )
}

/// `fmi3InstantiateModelExchange` of a model exported with Model Exchange
/// (`export_fmi3!(M, ModelExchange)`).
///
/// SAFETY: every pointer argument must be NULL or point to a valid NUL-terminated string, as
/// the standard requires.
pub unsafe fn instantiate_model_exchange_offered<M: ModelExchange>(
    instance_name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log_message: Option<fmi3LogMessageCallback>,
) -> fmi3Instance {
    ffi::panic_hook::install();
    const F: &str = "fmi3InstantiateModelExchange";
    boundary(
        &mut (),
        // SAFETY: caller contract for every pointer read below.
        |_| unsafe {
            instantiate_checked::<M>(
                F,
                instance_name,
                token,
                logging_on,
                0,
                0,
                env,
                log_message,
                Instance::<M>::new_model_exchange,
            )
        },
        |_, what| stderr_note::<M>(F, &format!("internal error (panic: {what})")),
    )
}

/// `fmi3InstantiateScheduledExecution`: these FMUs implement Co-Simulation only.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_scheduled_execution<M: Model>(
    _instance_name: fmi3String,
    _token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    _logging_on: fmi3Boolean,
    env: fmi3InstanceEnvironment,
    log_message: Option<fmi3LogMessageCallback>,
    _clock_update: Option<fmi3ClockUpdateCallback>,
    _lock_preemption: Option<fmi3LockPreemptionCallback>,
    _unlock_preemption: Option<fmi3UnlockPreemptionCallback>,
) -> fmi3Instance {
    boundary(
        &mut (),
        |_| {
            refuse_instantiation::<M>(
                log_message,
                env,
                "fmi3InstantiateScheduledExecution",
                "this FMU does not implement Scheduled Execution (no <ScheduledExecution> in modelDescription.xml); use fmi3InstantiateCoSimulation",
            )
        },
        |_, _| {},
    )
}

/// `fmi3InstantiateCoSimulation` as a binary exports it: installs the binary's panic hook
/// first ([`ffi::panic_hook`]), then [`instantiate_co_simulation`].
///
/// SAFETY: as [`instantiate_co_simulation`].
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation_exported<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    resource_path: fmi3String,
    visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    early_return_allowed: fmi3Boolean,
    required: *const fmi3ValueReference,
    n_required: usize,
    env: fmi3InstanceEnvironment,
    log_message: Option<fmi3LogMessageCallback>,
    intermediate_update: Option<fmi3IntermediateUpdateCallback>,
) -> fmi3Instance {
    ffi::panic_hook::install();
    // SAFETY: forwarded caller contract.
    unsafe {
        instantiate_co_simulation::<M>(
            instance_name,
            token,
            resource_path,
            visible,
            logging_on,
            event_mode_used,
            early_return_allowed,
            required,
            n_required,
            env,
            log_message,
            intermediate_update,
        )
    }
}

/// `fmi3InstantiateCoSimulation`.
///
/// SAFETY: every pointer argument must be NULL or point to a valid NUL-terminated string /
/// array of `n_required` value references, as the standard requires.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate_co_simulation<M: Model>(
    instance_name: fmi3String,
    token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required: *const fmi3ValueReference,
    n_required: usize,
    env: fmi3InstanceEnvironment,
    log_message: Option<fmi3LogMessageCallback>,
    _intermediate_update: Option<fmi3IntermediateUpdateCallback>,
) -> fmi3Instance {
    boundary(
        &mut (),
        // SAFETY: caller contract for every pointer read below.
        |_| unsafe {
            instantiate_checked::<M>(
                "fmi3InstantiateCoSimulation",
                instance_name,
                token,
                logging_on,
                event_mode_used,
                n_required,
                env,
                log_message,
                Instance::<M>::new,
            )
        },
        |_, what| {
            stderr_note::<M>(
                "fmi3InstantiateCoSimulation",
                &format!("internal error (panic: {what})"),
            )
        },
    )
}

/// The checks both instantiate functions make (`F` names the function; Model Exchange passes
/// no event mode and no required variables) and the instance `make` creates.
#[allow(clippy::too_many_arguments)]
unsafe fn instantiate_checked<M: Model>(
    #[allow(non_snake_case)] F: &str,
    instance_name: fmi3String,
    token: fmi3String,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    n_required: usize,
    env: fmi3InstanceEnvironment,
    log_message: Option<fmi3LogMessageCallback>,
    make: fn(String, Box<dyn LogSink>, bool) -> Instance<M>,
) -> fmi3Instance {
    let refuse = |why: String| refuse_instantiation::<M>(log_message, env, F, &why);
    let name = if instance_name.is_null() {
        None
    } else {
        // SAFETY: non-NULL, caller contract: NUL-terminated.
        Some(
            unsafe { CStr::from_ptr(instance_name) }
                .to_string_lossy()
                .into_owned(),
        )
    };
    let name = match name {
        Some(n) if !n.bytes().all(|b| b.is_ascii_whitespace()) => n,
        _ => return refuse("instanceName is NULL or empty".into()),
    };
    if token.is_null() {
        return refuse(format!(
            "instantiationToken is NULL (expected {})",
            M::INFO.guid
        ));
    }
    // SAFETY: non-NULL, caller contract.
    let token = unsafe { CStr::from_ptr(token) };
    if token.to_bytes() != M::INFO.guid.as_bytes() {
        return refuse(format!(
            "instantiationToken \"{}\" does not match this FMU's \"{}\" (modelDescription.xml and binary from different builds?)",
            token.to_string_lossy(),
            M::INFO.guid
        ));
    }
    if event_mode_used != 0 {
        return refuse(
            "eventModeUsed = true, but this FMU has no Event Mode (hasEventMode = false)".into(),
        );
    }
    if n_required != 0 {
        return refuse(format!(
            "{n_required} requiredIntermediateVariables given, but no variable of this FMU has intermediateUpdate = true (providesIntermediateUpdate = false)"
        ));
    }
    let log = CLogger { log_message, env };
    let mut inst = make(name, Box::new(log.clone()), logging_on != 0);
    inst.log(
        Status::Ok,
        Category::Events,
        format_args!(
            "{F}: {} instantiated (instantiationToken {})",
            M::INFO.model_identifier,
            M::INFO.guid
        ),
    );
    Component::<M>::into_raw(log, Inner::new(inst))
}

/// `fmi3FreeInstance`: NULL is ignored, as the standard says.
///
/// SAFETY: `c` as in [`layer::entry`]; it must not be used again.
pub unsafe fn free_instance<M: Model>(c: fmi3Instance) {
    // SAFETY: forwarded caller contract.
    unsafe { layer::free_instance::<M, Fmi3>(c) }
}

// ----- instance functions ------------------------------------------------------------------------

/// Refused: a function these FMUs do not offer (`fmi3Error` with the reason).
///
/// SAFETY (for every function below): `c` as in [`layer::entry`]; array pointers must point to at
/// least as many elements as their length arguments say (or be NULL with length 0).
pub unsafe fn unsupported<M: Model>(c: fmi3Instance, func: Func) -> fmi3Status {
    unsafe { layer::entry::<M, Fmi3>(c, func, |s| s.inst.unsupported(func)) }
}

pub unsafe fn set_debug_logging<M: Model>(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    unsafe { layer::set_debug_logging::<M, Fmi3>(c, logging_on != 0, n, categories) }
}

pub unsafe fn enter_initialization_mode<M: Model>(
    c: fmi3Instance,
    _tolerance_defined: fmi3Boolean,
    _tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    unsafe {
        layer::entry::<M, Fmi3>(c, Func::EnterInitializationMode, |s| {
            s.inst.enter_initialization_mode(
                start_time,
                (stop_time_defined != 0).then_some(stop_time),
            )
        })
    }
}

pub unsafe fn exit_initialization_mode<M: Model>(c: fmi3Instance) -> fmi3Status {
    unsafe {
        layer::entry::<M, Fmi3>(c, Func::ExitInitializationMode, |s| {
            s.inst.exit_initialization_mode()
        })
    }
}

pub unsafe fn terminate<M: Model>(c: fmi3Instance) -> fmi3Status {
    unsafe { layer::entry::<M, Fmi3>(c, Func::Terminate, |s| s.inst.terminate()) }
}

pub unsafe fn reset<M: Model>(c: fmi3Instance) -> fmi3Status {
    unsafe { layer::entry::<M, Fmi3>(c, Func::Reset, |s| s.inst.reset()) }
}

/// `accessor!(HELPER name = Func(*mut T))`: the getter or setter `name` of `Func` through
/// [`layer`]`::HELPER` (the arguments as slices, `nValues` checked), answered by the instance's
/// method of the same name, or by the closure given after a comma.
macro_rules! accessor {
    ($helper:ident $name:ident = $func:ident($ptr:ty)) => {
        accessor!($helper $name = $func($ptr), |i, v, x| i.$name(v, x));
    };
    ($helper:ident $name:ident = $func:ident($ptr:ty), $answer:expr) => {
        pub unsafe fn $name<M: Model>(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            values: $ptr,
            n_values: usize,
        ) -> fmi3Status {
            unsafe { layer::$helper::<M, Fmi3, _>(c, Func::$func, vr, nvr, values, n_values, $answer) }
        }
    };
}

/// The getter and setter of each type the table's variables have, answered by the instance's
/// methods of the same names.
macro_rules! present_type {
    ($($get:ident, $set:ident, $t:ty, $gf:ident, $sf:ident;)*) => {
        $(
            accessor!(getter $get = $gf(*mut $t));
            accessor!(setter $set = $sf(*const $t));
        )*
    };
}

present_type! {
    get_float64, set_float64, fmi3Float64, GetFloat64, SetFloat64;
    get_int32, set_int32, fmi3Int32, GetInt32, SetInt32;
    get_int64, set_int64, fmi3Int64, GetInt64, SetInt64;
    get_boolean, set_boolean, fmi3Boolean, GetBoolean, SetBoolean;
}

pub unsafe fn get_string<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3String,
    n_values: usize,
) -> fmi3Status {
    let get =
        |i: &mut Instance<M>, v: &[u32], out: &mut dyn FnMut(usize, &str)| i.get_string(v, out);
    unsafe { layer::get_string::<M, Fmi3>(c, Func::GetString, vr, nvr, values, n_values, get) }
}

pub unsafe fn set_string<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3String,
    n_values: usize,
) -> fmi3Status {
    let set = |i: &mut Instance<M>, v: &[u32], x: &[Result<&str, &[u8]>]| i.set_string(v, x);
    unsafe { layer::set_string::<M, Fmi3>(c, Func::SetString, vr, nvr, values, n_values, set) }
}

/// The getters and setters of the types no variable has: the arguments are checked like any
/// other's, then the first value reference (if any) is refused naming its type.
macro_rules! absent_type {
    ($($get:ident, $set:ident, $t:ty, $gf:ident, $sf:ident, $sel:ident;)*) => {
        $(
            accessor!(getter $get = $gf(*mut $t), |i, v, _| {
                i.no_variables_of(Func::$gf, &types::$sel, v)
            });
            accessor!(setter $set = $sf(*const $t), |i, v, _| {
                i.no_variables_of(Func::$sf, &types::$sel, v)
            });
        )*
    };
}

absent_type! {
    get_float32, set_float32, fmi3Float32, GetFloat32, SetFloat32, FLOAT32;
    get_int8, set_int8, fmi3Int8, GetInt8, SetInt8, INT8;
    get_uint8, set_uint8, fmi3UInt8, GetUInt8, SetUInt8, UINT8;
    get_int16, set_int16, fmi3Int16, GetInt16, SetInt16, INT16;
    get_uint16, set_uint16, fmi3UInt16, GetUInt16, SetUInt16, UINT16;
    get_uint32, set_uint32, fmi3UInt32, GetUInt32, SetUInt32, UINT32;
    get_uint64, set_uint64, fmi3UInt64, GetUInt64, SetUInt64, UINT64;
}

/// `fmi3GetBinary` and `fmi3SetBinary`: the arguments are checked like any getter's or
/// setter's (a getter's arrays pass the same checks read-only: nothing is written), then the
/// first value reference, if any, is refused naming its type (no variable is Binary).
///
/// SAFETY: `c` as in [`layer::entry`]; the arrays point to as many elements as their lengths say.
unsafe fn binary<M: Model>(
    c: fmi3Instance,
    func: Func,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value_sizes: *const usize,
    values: *const fmi3Binary,
    n_values: usize,
) -> fmi3Status {
    unsafe {
        layer::entry::<M, Fmi3>(c, func, |s| {
            let vrs = arg(
                &mut s.inst,
                func,
                ffi::slice(vr, nvr, Fmi3::VRS, Fmi3::COUNT),
            )?;
            scalar(&mut s.inst, func, nvr, n_values)?;
            let sizes = ffi::slice(value_sizes, n_values, "valueSizes[]", Fmi3::COUNT);
            arg(&mut s.inst, func, sizes)?;
            let vals = ffi::slice(values, n_values, Fmi3::VALUES, Fmi3::COUNT);
            arg(&mut s.inst, func, vals)?;
            s.inst.no_variables_of(func, &types::BINARY, vrs)
        })
    }
}

pub unsafe fn get_binary<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value_sizes: *mut usize,
    values: *mut fmi3Binary,
    n_values: usize,
) -> fmi3Status {
    let (sizes, vals) = (value_sizes.cast_const(), values.cast_const());
    unsafe { binary::<M>(c, Func::GetBinary, vr, nvr, sizes, vals, n_values) }
}

pub unsafe fn set_binary<M: Model>(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    value_sizes: *const usize,
    values: *const fmi3Binary,
    n_values: usize,
) -> fmi3Status {
    unsafe { binary::<M>(c, Func::SetBinary, vr, nvr, value_sizes, values, n_values) }
}

// ----- stepping ------------------------------------------------------------------------------------

/// `fmi3DoStep`. The output arguments are written on every answer but a NULL one (refused
/// first, nothing stepped): see [`StepReport`].
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: Model>(
    c: fmi3Instance,
    t: fmi3Float64,
    h: fmi3Float64,
    _no_set_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    const F: Func = Func::DoStep;
    unsafe {
        layer::entry::<M, Fmi3>(c, F, |s| {
            // The four NULL checks as one test: NULL is address 0, so the least of the four
            // addresses is 0 exactly when one of them is NULL (compiles to three cmov and one
            // branch, where four `is_null` became a vector compare and shuffles).
            let least = (event_handling_needed as usize)
                .min(terminate_simulation as usize)
                .min(early_return as usize)
                .min(last_successful_time as usize);
            if least == 0 {
                return null_step_output(&mut s.inst);
            }
            let (status, report): (CallResult, StepReport) = s.inst.do_step(t, h);
            *event_handling_needed = report.event_handling_needed as fmi3Boolean;
            *terminate_simulation = report.terminate_simulation as fmi3Boolean;
            *early_return = report.early_return as fmi3Boolean;
            *last_successful_time = report.last_successful_time;
            status
        })
    }
}

/// `fmi3DoStep` with a NULL output argument: refused before anything is stepped (out of line).
#[cold]
#[inline(never)]
fn null_step_output<M: Model>(inst: &mut Instance<M>) -> CallResult {
    inst.fail(
        Func::DoStep,
        Status::Error,
        format_args!("an output argument (eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime) is NULL"),
    )
}

// ----- FMU states: the shared glue ([`layer`]) ---------------------------------------------------

pub unsafe fn get_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    unsafe { layer::get_fmu_state::<M, Fmi3>(c, state) }
}

pub unsafe fn set_fmu_state<M: Model>(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    unsafe { layer::set_fmu_state::<M, Fmi3>(c, state) }
}

pub unsafe fn free_fmu_state<M: Model>(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    unsafe { layer::free_fmu_state::<M, Fmi3>(c, state) }
}

pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    unsafe { layer::serialized_fmu_state_size::<M, Fmi3>(c, state, size) }
}

pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi3Instance,
    state: fmi3FMUState,
    out: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    unsafe { layer::serialize_fmu_state::<M, Fmi3>(c, state, out, size) }
}

pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi3Instance,
    data: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    unsafe { layer::deserialize_fmu_state::<M, Fmi3>(c, data, size, state) }
}

// ----- Model Exchange ------------------------------------------------------------------------------
// One line each over [`layer`]'s ME functions (FMI 3.0's array names in its [`CLayer`]), and
// the two counts FMI 2.0 does not have.

pub unsafe fn enter_event_mode<M: ModelExchange>(c: fmi3Instance) -> fmi3Status {
    unsafe { layer::enter_event_mode::<M, Fmi3>(c) }
}

pub unsafe fn enter_continuous_time_mode<M: ModelExchange>(c: fmi3Instance) -> fmi3Status {
    unsafe { layer::enter_continuous_time_mode::<M, Fmi3>(c) }
}

/// `fmi3UpdateDiscreteStates`: the six output arguments written on success (a NULL one
/// refused first).
#[allow(clippy::too_many_arguments)]
pub unsafe fn update_discrete_states<M: ModelExchange>(
    c: fmi3Instance,
    discrete_states_need_update: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    nominals_changed: *mut fmi3Boolean,
    values_changed: *mut fmi3Boolean,
    next_event_time_defined: *mut fmi3Boolean,
    next_event_time: *mut fmi3Float64,
) -> fmi3Status {
    // The six NULL checks as one test, as in `do_step`.
    let least = (discrete_states_need_update as usize)
        .min(terminate_simulation as usize)
        .min(nominals_changed as usize)
        .min(values_changed as usize)
        .min(next_event_time_defined as usize)
        .min(next_event_time as usize);
    unsafe {
        layer::update_discrete_states::<M, Fmi3>(c, least == 0, |u| {
            *discrete_states_need_update = u.discrete_states_need_update.into();
            *terminate_simulation = u.terminate_simulation.into();
            *nominals_changed = u.nominals_changed.into();
            *values_changed = u.values_changed.into();
            *next_event_time_defined = u.next_event_time.is_some().into();
            *next_event_time = u.next_event_time.unwrap_or(0.0);
        })
    }
}

pub unsafe fn completed_integrator_step<M: ModelExchange>(
    c: fmi3Instance,
    _no_set_prior: fmi3Boolean,
    enter_event_mode: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
) -> fmi3Status {
    unsafe {
        layer::completed_integrator_step::<M, Fmi3, _>(c, enter_event_mode, terminate_simulation)
    }
}

pub unsafe fn set_time<M: ModelExchange>(c: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    unsafe { layer::set_time::<M, Fmi3>(c, time) }
}

pub unsafe fn set_continuous_states<M: ModelExchange>(
    c: fmi3Instance,
    states: *const fmi3Float64,
    n_states: usize,
) -> fmi3Status {
    unsafe { layer::set_continuous_states::<M, Fmi3>(c, states, n_states) }
}

/// `GetNumberOfContinuousStates` / `GetNumberOfEventIndicators`: the count written on
/// success (NULL refused).
///
/// SAFETY: `c` as in [`layer::entry`]; `n` NULL or writable.
unsafe fn number_of<M: ModelExchange>(c: fmi3Instance, func: Func, n: *mut usize) -> fmi3Status {
    unsafe {
        layer::entry::<M, Fmi3>(c, func, |s| {
            s.inst.check(func)?;
            if n.is_null() {
                return s
                    .inst
                    .fail(func, Status::Error, format_args!("the count* is NULL"));
            }
            let count = s
                .inst
                .number_of(func, func == Func::GetNumberOfEventIndicators)?;
            *n = count;
            Ok(Status::Ok)
        })
    }
}

pub unsafe fn get_number_of_event_indicators<M: ModelExchange>(
    c: fmi3Instance,
    n_indicators: *mut usize,
) -> fmi3Status {
    unsafe { number_of::<M>(c, Func::GetNumberOfEventIndicators, n_indicators) }
}

pub unsafe fn get_number_of_continuous_states<M: ModelExchange>(
    c: fmi3Instance,
    n_states: *mut usize,
) -> fmi3Status {
    unsafe { number_of::<M>(c, Func::GetNumberOfContinuousStates, n_states) }
}

/// `me_getter!(name(array, count) = What)`: an ME array getter, one line over
/// [`layer::me_getter`].
macro_rules! me_getter {
    ($name:ident($a:ident, $n:ident) = $what:ident) => {
        pub unsafe fn $name<M: ModelExchange>(
            c: fmi3Instance,
            $a: *mut fmi3Float64,
            $n: usize,
        ) -> fmi3Status {
            unsafe { layer::me_getter::<M, Fmi3>(c, MeGet::$what, $a, $n) }
        }
    };
}

me_getter!(get_continuous_state_derivatives(derivatives, n_states) = Derivatives);
me_getter!(get_event_indicators(indicators, n_indicators) = EventIndicators);
me_getter!(get_continuous_states(states, n_states) = ContinuousStates);
me_getter!(get_nominals_of_continuous_states(nominals, n_states) = Nominals);
