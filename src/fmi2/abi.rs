//! The C boundary of the FMI 2.0 Co-Simulation API.
//!
//! Every entry point follows one pattern, written once for both versions in
//! [`crate::ffi::layer`] (this module says only what FMI 2.0 calls things, [`CLayer`]): the
//! handle check (NULL, wrong magic), the per-instance call guard (a second concurrent call on
//! the same instance is refused instead of racing), then, inside the panic boundary,
//! pointer/length pairs turned into slices (NULL with a non-zero length, misalignment and
//! impossible lengths are refused) and the safe [`Instance`] method, whose status is returned. A panic becomes `fmi2Fatal` (or a NULL
//! instance) plus a log line; it never unwinds into C.
//!
//! The functions are listed once, in [`crate::fmi2::functions`], which generates the exports.
#![allow(non_camel_case_types, clippy::missing_safety_doc)]

use crate::core::layer::{MeArray, MeGet};
use crate::core::logging::escape_percent;
use crate::core::{Category, LogSink, Model, ModelExchange, Status};
use crate::ffi::layer::{self, CLayer, stderr_note};
use crate::ffi::{self, boundary};
use crate::fmi2::instance::{CallResult, Instance};
use crate::fmi2::state_machine::{Fmi2, Func};
use std::ffi::{CStr, CString, c_char, c_int, c_void};

pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = u32;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2Char = c_char;
pub type fmi2String = *const c_char;
pub type fmi2Byte = c_char;
pub type fmi2Status = c_int;
pub type fmi2Type = c_int;
pub type fmi2StatusKind = c_int;

pub const FMI2_MODEL_EXCHANGE: fmi2Type = 0;
pub const FMI2_CO_SIMULATION: fmi2Type = 1;

/// `fmi2EventInfo`, filled by `fmi2NewDiscreteStates`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct fmi2EventInfo {
    pub new_discrete_states_needed: fmi2Boolean,
    pub terminate_simulation: fmi2Boolean,
    pub nominals_of_continuous_states_changed: fmi2Boolean,
    pub values_of_continuous_states_changed: fmi2Boolean,
    pub next_event_time_defined: fmi2Boolean,
    pub next_event_time: fmi2Real,
}

/// `fmi2CallbackLogger`: variadic, printf-style.
pub type fmi2CallbackLogger = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);
pub type fmi2CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
pub type fmi2CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
pub type fmi2StepFinished = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status);

/// `fmi2CallbackFunctions`, passed by pointer to `fmi2Instantiate`.
#[repr(C)]
pub struct fmi2CallbackFunctions {
    pub logger: Option<fmi2CallbackLogger>,
    pub allocate_memory: Option<fmi2CallbackAllocateMemory>,
    pub free_memory: Option<fmi2CallbackFreeMemory>,
    pub step_finished: Option<fmi2StepFinished>,
    pub component_environment: fmi2ComponentEnvironment,
}

const COMPONENT_MAGIC: u64 = 0x484f_5645_524c_4f41; // "HOVERLOA"

/// The importer's logger callback with its environment and the instance name.
#[derive(Clone)]
pub struct CLogger {
    logger: fmi2CallbackLogger,
    env: fmi2ComponentEnvironment,
    name: CString,
}

// SAFETY: FMI requires the logger to be callable from whichever thread calls into the instance;
// the environment pointer is only handed back to it, never dereferenced here.
unsafe impl Send for CLogger {}
unsafe impl Sync for CLogger {}

impl LogSink for CLogger {
    fn log(&self, status: Status, category: Category, message: &str) {
        let mut text = Vec::with_capacity(message.len() + 8);
        escape_percent(message, &mut text);
        // SAFETY: `text` is NUL-terminated and contains no other NUL; the name and category are
        // C strings; the logger is the importer's non-NULL callback. No variadic arguments are
        // passed and every `%` is escaped, so a printf-style logger reads nothing extra.
        unsafe {
            (self.logger)(
                self.env,
                self.name.as_ptr(),
                status as fmi2Status,
                category.c_name().as_ptr(),
                text.as_ptr().cast(),
            )
        }
    }
}

/// What FMI 2.0's C API calls things (the shared glue in [`crate::ffi::layer`]).
impl CLayer for Fmi2 {
    type Logger = CLogger;
    const HANDLE_MAGIC: u64 = COMPONENT_MAGIC;
    const HANDLE: &'static str = "fmi2Component";
    const VRS: &'static str = "vr[]";
    const VALUES: &'static str = "value[]";
    const COUNT: &'static str = "nvr";
    const CATEGORIES_COUNT: &'static str = "nvr";
    const STATE: &'static str = "FMUstate";
    const STATE_SIZE_COUNT: &'static str = "nvr";
    const FREE_INSTANCE: &'static str = "fmi2FreeInstance";
    const FREE_FMU_STATE: Func = Func::FreeFMUstate;
    const SERIALIZED_FMU_STATE_SIZE: Func = Func::SerializedFMUstateSize;
    const SERIALIZE_FMU_STATE: Func = Func::SerializeFMUstate;
    const ME_STATES: MeArray = MeArray::new("x[]", "nx");
    const ME_DERIVATIVES: MeArray = MeArray::new("derivatives[]", "nx");
    const ME_NOMINALS: MeArray = MeArray::new("x_nominal[]", "nx");
    const ME_INDICATORS: MeArray = MeArray::new("eventIndicators[]", "ni");
    const EVENT_OUTPUT_NULL: &'static str = "fmi2EventInfo* is NULL";
}

/// The instance behind an `fmi2Component`.
pub type Inner<M> = layer::Inner<M, Fmi2>;

/// What an `fmi2Component` points to: the importer's logger (readable while another call
/// runs, to report the refusal) and the instance.
pub type Component<M> = layer::Component<M, Fmi2>;

// ----- functions without an instance -----------------------------------------------------------

pub fn get_types_platform<M: Model>() -> *const c_char {
    c"default".as_ptr()
}

pub fn get_version<M: Model>() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate` as a binary exports it: installs the binary's panic hook first
/// ([`ffi::panic_hook`]), then [`instantiate`].
///
/// SAFETY: as [`instantiate`].
pub unsafe fn instantiate_exported<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    ffi::panic_hook::install();
    // SAFETY: forwarded caller contract.
    unsafe {
        instantiate::<M>(
            instance_name,
            fmu_type,
            guid,
            resource_location,
            functions,
            visible,
            logging_on,
        )
    }
}

/// How an ME instance of `M` is made (`None`: the model offers Co-Simulation only).
type MakeMe<M> = Option<fn(String, Box<dyn LogSink>, bool) -> Instance<M>>;

/// `fmi2Instantiate` of a model offered as Model Exchange too (`export_fmi2!(M,
/// ModelExchange)`): `fmuType` fmi2ModelExchange (0) or fmi2CoSimulation (1).
///
/// SAFETY: as [`instantiate`].
pub unsafe fn instantiate_exported_me<M: ModelExchange>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    ffi::panic_hook::install();
    let make_me = Some(Instance::<M>::new_model_exchange as _);
    // SAFETY: forwarded caller contract.
    unsafe {
        instantiate_in_boundary::<M>(
            instance_name,
            fmu_type,
            guid,
            resource_location,
            functions,
            logging_on,
            make_me,
        )
    }
}

/// `fmi2Instantiate`.
///
/// SAFETY: every pointer argument must be NULL or point to a valid NUL-terminated string /
/// callback structure, as the standard requires.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    // SAFETY: forwarded caller contract.
    unsafe {
        instantiate_in_boundary::<M>(
            instance_name,
            fmu_type,
            guid,
            resource_location,
            functions,
            logging_on,
            None,
        )
    }
}

/// [`instantiate_checked`] inside the panic boundary (a panic: NULL and a note on stderr).
///
/// SAFETY: as [`instantiate`].
unsafe fn instantiate_in_boundary<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
    make_me: MakeMe<M>,
) -> fmi2Component {
    boundary(
        &mut (),
        // SAFETY: caller contract for every pointer read below.
        |_| unsafe {
            instantiate_checked::<M>(
                instance_name,
                fmu_type,
                guid,
                resource_location,
                functions,
                logging_on,
                make_me,
            )
        },
        |_, what| {
            stderr_note::<M>(
                "fmi2Instantiate",
                &format!("internal error (panic: {what})"),
            )
        },
    )
}

unsafe fn instantiate_checked<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
    make_me: MakeMe<M>,
) -> fmi2Component {
    const F: &str = "fmi2Instantiate";
    if functions.is_null() {
        stderr_note::<M>(F, "functions (fmi2CallbackFunctions*) is NULL");
        return std::ptr::null_mut();
    }
    // SAFETY: non-NULL, caller contract.
    let functions = unsafe { &*functions };
    let Some(logger) = functions.logger else {
        stderr_note::<M>(
            F,
            "functions->logger is NULL (the standard requires a logger)",
        );
        return std::ptr::null_mut();
    };
    let name = if instance_name.is_null() {
        None
    } else {
        // SAFETY: non-NULL, caller contract: NUL-terminated.
        Some(unsafe { CStr::from_ptr(instance_name) }.to_owned())
    };
    let log = CLogger {
        logger,
        env: functions.component_environment,
        name: name.clone().unwrap_or_else(|| c"(NULL)".to_owned()),
    };
    let refuse = |why: String| {
        log.log(Status::Error, Category::StatusError, &format!("{F}: {why}"));
        std::ptr::null_mut()
    };
    let name = match name {
        Some(n) if !n.to_bytes().iter().all(u8::is_ascii_whitespace) => n,
        _ => return refuse("instanceName is NULL or empty".into()),
    };
    let make = match (fmu_type, make_me) {
        (FMI2_CO_SIMULATION, _) => Instance::<M>::new,
        (FMI2_MODEL_EXCHANGE, Some(make)) => make,
        (_, Some(_)) => {
            return refuse(format!(
                "fmuType {fmu_type} requested, but this FMU implements Model Exchange (fmi2ModelExchange = 0) and Co-Simulation (fmi2CoSimulation = 1)"
            ));
        }
        (_, None) => {
            return refuse(format!(
                "fmuType {fmu_type} requested, but this FMU implements Co-Simulation (fmi2CoSimulation = 1) only"
            ));
        }
    };
    if guid.is_null() {
        return refuse(format!("fmuGUID is NULL (expected {})", M::INFO.guid));
    }
    // SAFETY: non-NULL, caller contract.
    let guid = unsafe { CStr::from_ptr(guid) };
    if guid.to_bytes() != M::INFO.guid.as_bytes() {
        return refuse(format!(
            "fmuGUID \"{}\" does not match this FMU's \"{}\" (modelDescription.xml and binary from different builds?)",
            guid.to_string_lossy(),
            M::INFO.guid
        ));
    }
    if functions.allocate_memory.is_none() || functions.free_memory.is_none() {
        return refuse(
            "functions->allocateMemory or ->freeMemory is NULL (both are required by FMI 2.0)"
                .into(),
        );
    }
    // The models need no resources: the location is checked, not kept.
    let resource = if resource_location.is_null() {
        None
    } else {
        // SAFETY: non-NULL, caller contract.
        Some(unsafe { CStr::from_ptr(resource_location) }.to_string_lossy())
    };
    let note_resource = match resource.as_deref() {
        None | Some("") => {
            Some("fmuResourceLocation is NULL or empty; this FMU needs no resources, continuing")
        }
        Some(r) if r.starts_with("file:") => None,
        Some(r) => {
            return refuse(format!(
                "fmuResourceLocation \"{r}\" is not a file URI (file:///...)"
            ));
        }
    };
    let display_name = name.to_string_lossy().into_owned();
    let mut inst = make(display_name, Box::new(log.clone()), logging_on != 0);
    if let Some(note) = note_resource {
        inst.log(
            Status::Warning,
            Category::StatusWarning,
            format_args!("{F}: {note}"),
        );
    }
    inst.log(
        Status::Ok,
        Category::Events,
        format_args!(
            "{F}: {} instantiated for {} (GUID {})",
            M::INFO.model_identifier,
            if inst.is_model_exchange() {
                "Model Exchange"
            } else {
                "Co-Simulation"
            },
            M::INFO.guid
        ),
    );
    Component::<M>::into_raw(log, Inner::new(inst))
}

/// `fmi2FreeInstance`.
///
/// SAFETY: `c` as in [`layer::entry`]; it must not be used again.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    // SAFETY: forwarded caller contract.
    unsafe { layer::free_instance::<M, Fmi2>(c) }
}

// ----- instance functions ------------------------------------------------------------------------

/// SAFETY (for every function below): `c` as in [`layer::entry`]; array pointers must
/// point to at least `nvr` elements (or be NULL with `nvr == 0`), as the standard requires.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    unsafe { layer::set_debug_logging::<M, Fmi2>(c, logging_on != 0, n, categories) }
}

pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    unsafe {
        layer::entry::<M, Fmi2>(c, Func::SetupExperiment, |s| {
            s.inst
                .setup_experiment(start_time, (stop_time_defined != 0).then_some(stop_time))
        })
    }
}

pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        layer::entry::<M, Fmi2>(c, Func::EnterInitializationMode, |s| {
            s.inst.enter_initialization_mode()
        })
    }
}

pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        layer::entry::<M, Fmi2>(c, Func::ExitInitializationMode, |s| {
            s.inst.exit_initialization_mode()
        })
    }
}

pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { layer::entry::<M, Fmi2>(c, Func::Terminate, |s| s.inst.terminate()) }
}

pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { layer::entry::<M, Fmi2>(c, Func::Reset, |s| s.inst.reset()) }
}

/// `accessor!(HELPER name = Func(*mut T))`: the getter or setter `name` of `Func` through
/// [`layer`]`::HELPER` (the arguments as slices; FMI 2.0 has one length, `nvr`, for both
/// arrays), answered by the instance's method of the same name.
macro_rules! accessor {
    ($helper:ident $name:ident = $func:ident($ptr:ty)) => {
        pub unsafe fn $name<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: $ptr,
        ) -> fmi2Status {
            unsafe {
                layer::$helper::<M, Fmi2, _>(c, Func::$func, vr, nvr, value, nvr, |i, v, x| {
                    i.$name(v, x)
                })
            }
        }
    };
}

accessor!(getter get_real = GetReal(*mut fmi2Real));
accessor!(getter get_integer = GetInteger(*mut fmi2Integer));
accessor!(getter get_boolean = GetBoolean(*mut fmi2Boolean));

pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    let get =
        |i: &mut Instance<M>, v: &[u32], out: &mut dyn FnMut(usize, &str)| i.get_string(v, out);
    unsafe { layer::get_string::<M, Fmi2>(c, Func::GetString, vr, nvr, value, nvr, get) }
}

accessor!(setter set_real = SetReal(*const fmi2Real));
accessor!(setter set_integer = SetInteger(*const fmi2Integer));
accessor!(setter set_boolean = SetBoolean(*const fmi2Boolean));

pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    let set = |i: &mut Instance<M>, v: &[u32], x: &[Result<&str, &[u8]>]| i.set_string(v, x);
    unsafe { layer::set_string::<M, Fmi2>(c, Func::SetString, vr, nvr, value, nvr, set) }
}

// The FMU-state functions: the shared glue ([`layer`]), with FMI 2.0's byte type.

pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe { layer::get_fmu_state::<M, Fmi2>(c, state) }
}

pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe { layer::set_fmu_state::<M, Fmi2>(c, state) }
}

pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe { layer::free_fmu_state::<M, Fmi2>(c, state) }
}

pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    unsafe { layer::serialized_fmu_state_size::<M, Fmi2>(c, state, size) }
}

pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    out: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    unsafe { layer::serialize_fmu_state::<M, Fmi2>(c, state, out.cast(), size) }
}

pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    data: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    unsafe { layer::deserialize_fmu_state::<M, Fmi2>(c, data.cast(), size, state) }
}

/// Refused: a function this FMU does not provide (`fmi2Error` with the capability flag).
///
/// SAFETY: `c` as in [`layer::entry`].
unsafe fn unsupported<M: Model>(c: fmi2Component, func: Func) -> fmi2Status {
    unsafe { layer::entry::<M, Fmi2>(c, func, |s| s.inst.unsupported(func)) }
}

pub unsafe fn get_directional_derivative<M: Model>(
    c: fmi2Component,
    _vu: *const fmi2ValueReference,
    _nu: usize,
    _vk: *const fmi2ValueReference,
    _nk: usize,
    _dk: *const fmi2Real,
    _du: *mut fmi2Real,
) -> fmi2Status {
    unsafe { unsupported::<M>(c, Func::GetDirectionalDerivative) }
}

pub unsafe fn set_real_input_derivatives<M: Model>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const fmi2Integer,
    _v: *const fmi2Real,
) -> fmi2Status {
    unsafe { unsupported::<M>(c, Func::SetRealInputDerivatives) }
}

pub unsafe fn get_real_output_derivatives<M: Model>(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const fmi2Integer,
    _v: *mut fmi2Real,
) -> fmi2Status {
    unsafe { unsupported::<M>(c, Func::GetRealOutputDerivatives) }
}

pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_prior: fmi2Boolean,
) -> fmi2Status {
    unsafe { layer::entry::<M, Fmi2>(c, Func::DoStep, |s| s.inst.do_step(t, h)) }
}

pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe {
        layer::entry::<M, Fmi2>(c, Func::CancelStep, |s| {
            s.inst.call(Func::CancelStep, |_| Ok(Status::Ok))
        })
    }
}

pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    const F: Func = Func::GetStatus;
    unsafe {
        layer::entry::<M, Fmi2>(c, F, |s| {
            let _ = value;
            s.inst.get_status(kind)
        })
    }
}

/// A status function with a value: `get` answers `kind`; on `fmi2OK` the value is written
/// through `value` (refused if NULL).
///
/// SAFETY: `c` as in [`layer::entry`]; `value` is NULL or writable.
unsafe fn status_value<M: Model, V: Default, T>(
    c: fmi2Component,
    func: Func,
    kind: fmi2StatusKind,
    value: *mut T,
    get: impl FnOnce(&mut Instance<M>, fmi2StatusKind, &mut V) -> CallResult,
    out: impl FnOnce(V) -> T,
) -> fmi2Status {
    unsafe {
        layer::entry::<M, Fmi2>(c, func, |s| {
            let mut v = V::default();
            let st = get(&mut s.inst, kind, &mut v)?;
            if st == Status::Ok {
                if value.is_null() {
                    return s
                        .inst
                        .fail(func, Status::Error, format_args!("value* is NULL"));
                }
                *value = out(v);
            }
            Ok(st)
        })
    }
}

pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    unsafe {
        status_value::<M, f64, _>(
            c,
            Func::GetRealStatus,
            kind,
            value,
            |i, k, v| i.get_real_status(k, v),
            |v| v,
        )
    }
}

pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    unsafe {
        layer::entry::<M, Fmi2>(c, Func::GetIntegerStatus, |s| {
            s.inst.get_integer_status(kind)
        })
    }
}

pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe {
        status_value::<M, bool, _>(
            c,
            Func::GetBooleanStatus,
            kind,
            value,
            |i, k, v| i.get_boolean_status(k, v),
            |v| v as fmi2Boolean,
        )
    }
}

pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    unsafe { layer::entry::<M, Fmi2>(c, Func::GetStringStatus, |s| s.inst.get_string_status(kind)) }
}

// ----- Model Exchange ------------------------------------------------------------------------------
// One line each over [`layer`]'s ME functions (FMI 2.0's array names in its [`CLayer`]).

pub unsafe fn enter_event_mode<M: ModelExchange>(c: fmi2Component) -> fmi2Status {
    unsafe { layer::enter_event_mode::<M, Fmi2>(c) }
}

pub unsafe fn enter_continuous_time_mode<M: ModelExchange>(c: fmi2Component) -> fmi2Status {
    unsafe { layer::enter_continuous_time_mode::<M, Fmi2>(c) }
}

/// `fmi2NewDiscreteStates`: the event info written on success (NULL refused first).
pub unsafe fn new_discrete_states<M: ModelExchange>(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    unsafe {
        layer::update_discrete_states::<M, Fmi2>(c, info.is_null(), |u| {
            *info = fmi2EventInfo {
                new_discrete_states_needed: u.discrete_states_need_update.into(),
                terminate_simulation: u.terminate_simulation.into(),
                nominals_of_continuous_states_changed: u.nominals_changed.into(),
                values_of_continuous_states_changed: u.values_changed.into(),
                next_event_time_defined: u.next_event_time.is_some().into(),
                next_event_time: u.next_event_time.unwrap_or(0.0),
            }
        })
    }
}

pub unsafe fn completed_integrator_step<M: ModelExchange>(
    c: fmi2Component,
    _no_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate: *mut fmi2Boolean,
) -> fmi2Status {
    unsafe { layer::completed_integrator_step::<M, Fmi2, _>(c, enter_event_mode, terminate) }
}

pub unsafe fn set_time<M: ModelExchange>(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    unsafe { layer::set_time::<M, Fmi2>(c, time) }
}

pub unsafe fn set_continuous_states<M: ModelExchange>(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    unsafe { layer::set_continuous_states::<M, Fmi2>(c, x, nx) }
}

/// `me_getter!(name(array, count) = What)`: an ME array getter, one line over
/// [`layer::me_getter`].
macro_rules! me_getter {
    ($name:ident($a:ident, $n:ident) = $what:ident) => {
        pub unsafe fn $name<M: ModelExchange>(
            c: fmi2Component,
            $a: *mut fmi2Real,
            $n: usize,
        ) -> fmi2Status {
            unsafe { layer::me_getter::<M, Fmi2>(c, MeGet::$what, $a, $n) }
        }
    };
}

me_getter!(get_derivatives(dx, nx) = Derivatives);
me_getter!(get_event_indicators(z, ni) = EventIndicators);
me_getter!(get_continuous_states(x, nx) = ContinuousStates);
me_getter!(get_nominals_of_continuous_states(x_nominal, nx) = Nominals);
