//! The C-boundary glue both FMI layers share, written once over [`CLayer`] (a [`Layer`] plus
//! the names its C API gives to things): the instance behind a handle ([`Inner`]), the one
//! entry path of every instance call ([`entry`]: handle check, call guard, panic boundary),
//! the pointer/length → slice conversions whose refusals fail the call, the getter and setter
//! shapes, `FreeInstance` and the six FMU-state functions. A version's `abi` module keeps its
//! C types, its logger, its instantiate function and one line per function.

use crate::core::layer::{CallResult, Layer, LayerInstance, MeArray, MeGet};
use crate::core::model_exchange::{EventUpdate, ModelExchange};
use crate::core::{Category, LogSink, Model, Status};
use crate::ffi::{self, Handle, HandleKind, StateBox, boundary};
use std::ffi::{CStr, CString, c_char, c_int, c_void};

/// What a version's C API calls things, beside its [`Layer`].
pub trait CLayer: Layer {
    /// The importer's logger, readable while another call runs (to report the refusal).
    type Logger: LogSink;
    /// The magic of this version's handles (xor the model's GUID tag).
    const HANDLE_MAGIC: u64;
    /// The C type of an instance handle (`fmi2Component`, `fmi3Instance`).
    const HANDLE: &'static str;
    /// The getters' and setters' array arguments and the name of their length argument.
    const VRS: &'static str;
    const VALUES: &'static str;
    const COUNT: &'static str;
    /// The length argument of `SetDebugLogging`'s categories.
    const CATEGORIES_COUNT: &'static str;
    /// The FMU-state type in messages (`FMUstate`, `FMUState`) and the length argument of a
    /// serialized state.
    const STATE: &'static str;
    const STATE_SIZE_COUNT: &'static str;
    const FREE_INSTANCE: &'static str;
    const FREE_FMU_STATE: Self::Func;
    const SERIALIZED_FMU_STATE_SIZE: Self::Func;
    const SERIALIZE_FMU_STATE: Self::Func;
    /// The ME array arguments (name and length argument) of `SetContinuousStates` /
    /// `GetContinuousStates`, the derivatives, the nominals and the event indicators.
    const ME_STATES: MeArray;
    const ME_DERIVATIVES: MeArray;
    const ME_NOMINALS: MeArray;
    const ME_INDICATORS: MeArray;
    /// The refusal of `NewDiscreteStates` / `UpdateDiscreteStates` with a NULL output.
    const EVENT_OUTPUT_NULL: &'static str;
}

/// The names of the array `what` reads.
const fn me_names<L: CLayer>(what: MeGet) -> MeArray {
    match what {
        MeGet::ContinuousStates => L::ME_STATES,
        MeGet::Derivatives => L::ME_DERIVATIVES,
        MeGet::Nominals => L::ME_NOMINALS,
        MeGet::EventIndicators => L::ME_INDICATORS,
    }
}

/// The instance behind a handle.
pub struct Inner<M: Model, L: Layer> {
    pub inst: LayerInstance<M, L>,
    /// Keeps the strings returned by the last `GetString` alive until the next call.
    pub strings: Vec<CString>,
}

impl<M: Model, L: CLayer> HandleKind for Inner<M, L> {
    const MAGIC: u64 = L::HANDLE_MAGIC ^ ffi::tag(M::INFO.guid);
}

impl<M: Model, L: Layer> Inner<M, L> {
    pub fn new(inst: LayerInstance<M, L>) -> Self {
        Inner {
            inst,
            strings: Vec::new(),
        }
    }
}

/// What an instance handle points to: the importer's logger and the instance.
pub type Component<M, L> = Handle<<L as CLayer>::Logger, Inner<M, L>>;

/// Last resort when there is no logger to tell (NULL handle, NULL callbacks).
pub fn stderr_note<M: Model>(func: &str, what: &str) {
    eprintln!("{}: {func}: {what}", M::INFO.model_identifier);
}

// The refusals of [`entry`] live out of line (`cold`), so that the accepted path of every call
// stays a few straight-line instructions around the call guard.

#[cold]
#[inline(never)]
fn invalid_handle<M: Model, L: CLayer>(func: L::Func) -> c_int {
    stderr_note::<M>(
        L::func_name(func),
        &format!("NULL or invalid {}", L::HANDLE),
    );
    Status::Error as c_int
}

#[cold]
#[inline(never)]
fn refuse_concurrent<L: CLayer>(logger: &L::Logger, func: L::Func) -> c_int {
    let msg = format!(
        "{}: refused, another call on this instance is still running (concurrent calls on one instance are not allowed)",
        L::func_name(func)
    );
    boundary(
        &mut (),
        |_| logger.log(Status::Error, Category::StatusError, &msg),
        |_, _| {},
    );
    Status::Error as c_int
}

/// The message of a process-wide barrier that failed when a second thread revoked the guard's
/// bias (src/ffi/guard.rs): not a refusal, the call goes on.
pub fn barrier_failed_message(func: &str, e: &std::io::Error) -> String {
    format!(
        "{func}: membarrier(MEMBARRIER_CMD_PRIVATE_EXPEDITED) failed ({e}) as a second thread took over this instance; the call goes on, and every call on this instance now takes the compare-exchange path of the call guard"
    )
}

#[cold]
#[inline(never)]
fn barrier_failed<L: CLayer>(logger: &L::Logger, func: &str, e: &std::io::Error) {
    let msg = barrier_failed_message(func, e);
    boundary(
        &mut (),
        |_| logger.log(Status::Warning, Category::StatusWarning, &msg),
        |_, _| {},
    );
}

/// The one wrapper every instance function goes through: the handle check, the call guard,
/// then `body` inside the panic boundary; its status is returned.
///
/// SAFETY: `c` must be NULL or a pointer returned by this model's instantiate function of
/// this version and not yet freed (a pointer of another model or version is recognised by its
/// magic and refused); `body` must uphold the pointer contracts of the arguments it converts.
#[inline(always)]
pub unsafe fn entry<M: Model, L: CLayer>(
    c: *mut c_void,
    func: L::Func,
    body: impl FnOnce(&mut Inner<M, L>) -> CallResult,
) -> c_int {
    // SAFETY: forwarded caller contract.
    unsafe {
        ffi::enter::<L::Logger, Inner<M, L>, c_int>(
            c,
            || invalid_handle::<M, L>(func),
            |logger| refuse_concurrent::<L>(logger, func),
            |logger, e| barrier_failed::<L>(logger, L::func_name(func), e),
            |inner| match body(inner) {
                Ok(s) | Err(s) => s as c_int,
            },
            |inner, what| inner.inst.panicked(func, what),
        )
    }
}

/// Fail `func` with `Error` and `why` unless `r` is Ok.
#[inline(always)]
pub fn arg<T, M: Model, L: Layer>(
    inst: &mut LayerInstance<M, L>,
    func: L::Func,
    r: Result<T, String>,
) -> CallResult<T> {
    match r {
        Ok(v) => Ok(v),
        Err(why) => arg_failed(inst, func, why),
    }
}

#[cold]
#[inline(never)]
fn arg_failed<T, M: Model, L: Layer>(
    inst: &mut LayerInstance<M, L>,
    func: L::Func,
    why: String,
) -> CallResult<T> {
    inst.fail(func, Status::Error, format_args!("{why}"))
}

/// Every variable of these FMUs is a scalar: `nValues` must equal `nValueReferences` (FMI
/// 3.0; FMI 2.0 passes its one length twice, and the comparison folds away).
#[inline(always)]
pub fn scalar<M: Model, L: Layer>(
    inst: &mut LayerInstance<M, L>,
    func: L::Func,
    nvr: usize,
    n_values: usize,
) -> CallResult<()> {
    if nvr == n_values {
        Ok(())
    } else {
        not_scalar(inst, func, nvr, n_values)
    }
}

/// [`scalar`]'s refusal, formatted out of line (the hot path only compares).
#[cold]
#[inline(never)]
fn not_scalar<M: Model, L: Layer>(
    inst: &mut LayerInstance<M, L>,
    func: L::Func,
    nvr: usize,
    n_values: usize,
) -> CallResult<()> {
    inst.fail(
        func,
        Status::Error,
        format_args!(
            "nValues = {n_values} differs from nValueReferences = {nvr} (every variable of this FMU is a scalar)"
        ),
    )
}

/// The value references and the values of a getter or setter as slices, refusals logged.
///
/// SAFETY: as [`ffi::slice`] for both arrays.
#[inline(always)]
unsafe fn arrays<'a, M: Model, L: CLayer, T>(
    inst: &mut LayerInstance<M, L>,
    func: L::Func,
    vr: *const u32,
    nvr: usize,
    values: *const T,
    n_values: usize,
) -> CallResult<(&'a [u32], &'a [T])> {
    // SAFETY: forwarded caller contract.
    let vrs = arg(inst, func, unsafe { ffi::slice(vr, nvr, L::VRS, L::COUNT) })?;
    scalar(inst, func, nvr, n_values)?;
    let vals = arg(inst, func, unsafe {
        ffi::slice(values, n_values, L::VALUES, L::COUNT)
    })?;
    Ok((vrs, vals))
}

/// Mutable counterpart of [`arrays`] (a getter's values).
///
/// SAFETY: as [`ffi::slice_mut`] for the values, [`ffi::slice`] for the value references.
#[inline(always)]
unsafe fn arrays_mut<'a, M: Model, L: CLayer, T>(
    inst: &mut LayerInstance<M, L>,
    func: L::Func,
    vr: *const u32,
    nvr: usize,
    values: *mut T,
    n_values: usize,
) -> CallResult<(&'a [u32], &'a mut [T])> {
    // SAFETY: forwarded caller contract.
    let vrs = arg(inst, func, unsafe { ffi::slice(vr, nvr, L::VRS, L::COUNT) })?;
    scalar(inst, func, nvr, n_values)?;
    let vals = arg(inst, func, unsafe {
        ffi::slice_mut(values, n_values, L::VALUES, L::COUNT)
    })?;
    Ok((vrs, vals))
}

/// The shape of every getter: both arrays as slices (`nValues` checked), then `get`.
///
/// SAFETY: `c` as in [`entry`]; `vr` and `values` point to `nvr` and `n_values` elements (or
/// are NULL with a zero length).
#[inline(always)]
pub unsafe fn getter<M: Model, L: CLayer, T>(
    c: *mut c_void,
    func: L::Func,
    vr: *const u32,
    nvr: usize,
    values: *mut T,
    n_values: usize,
    get: impl FnOnce(&mut LayerInstance<M, L>, &[u32], &mut [T]) -> CallResult,
) -> c_int {
    unsafe {
        entry::<M, L>(c, func, |s| {
            let (vrs, out) = arrays_mut(&mut s.inst, func, vr, nvr, values, n_values)?;
            get(&mut s.inst, vrs, out)
        })
    }
}

/// The shape of every setter.
///
/// SAFETY: as [`getter`].
#[inline(always)]
pub unsafe fn setter<M: Model, L: CLayer, T>(
    c: *mut c_void,
    func: L::Func,
    vr: *const u32,
    nvr: usize,
    values: *const T,
    n_values: usize,
    set: impl FnOnce(&mut LayerInstance<M, L>, &[u32], &[T]) -> CallResult,
) -> c_int {
    unsafe {
        entry::<M, L>(c, func, |s| {
            let (vrs, vals) = arrays(&mut s.inst, func, vr, nvr, values, n_values)?;
            set(&mut s.inst, vrs, vals)
        })
    }
}

/// `GetString`: the strings are kept alive in the instance until its next call.
///
/// SAFETY: as [`getter`].
pub unsafe fn get_string<M: Model, L: CLayer>(
    c: *mut c_void,
    func: L::Func,
    vr: *const u32,
    nvr: usize,
    values: *mut *const c_char,
    n_values: usize,
    get: impl FnOnce(&mut LayerInstance<M, L>, &[u32], &mut dyn FnMut(usize, &str)) -> CallResult,
) -> c_int {
    unsafe {
        entry::<M, L>(c, func, |s| {
            let (vrs, out) = arrays_mut(&mut s.inst, func, vr, nvr, values, n_values)?;
            let strings = &mut s.strings;
            strings.clear();
            let status = get(&mut s.inst, vrs, &mut |_, text| {
                strings.push(CString::new(text).unwrap_or_default());
            })?;
            for (o, cs) in out.iter_mut().zip(strings.iter()) {
                *o = cs.as_ptr();
            }
            Ok(status)
        })
    }
}

/// `SetString`: every pointer non-NULL; bytes that are not UTF-8 are the core's refusal.
///
/// SAFETY: as [`getter`]; every non-NULL string is NUL-terminated.
pub unsafe fn set_string<M: Model, L: CLayer>(
    c: *mut c_void,
    func: L::Func,
    vr: *const u32,
    nvr: usize,
    values: *const *const c_char,
    n_values: usize,
    set: impl FnOnce(&mut LayerInstance<M, L>, &[u32], &[Result<&str, &[u8]>]) -> CallResult,
) -> c_int {
    unsafe {
        entry::<M, L>(c, func, |s| {
            let (vrs, ptrs) = arrays(&mut s.inst, func, vr, nvr, values, n_values)?;
            let mut texts: Vec<Result<&str, &[u8]>> = Vec::with_capacity(ptrs.len());
            for &p in ptrs {
                if p.is_null() {
                    let what = L::VALUES;
                    return s.inst.fail(
                        func,
                        Status::Error,
                        format_args!("a {what} string is NULL"),
                    );
                }
                let bytes = CStr::from_ptr(p).to_bytes();
                texts.push(std::str::from_utf8(bytes).map_err(|_| bytes));
            }
            set(&mut s.inst, vrs, &texts)
        })
    }
}

/// `SetDebugLogging`: the category names as byte strings.
///
/// SAFETY: `c` as in [`entry`]; `categories` points to `n` NUL-terminated strings (or is NULL
/// with `n == 0`).
pub unsafe fn set_debug_logging<M: Model, L: CLayer>(
    c: *mut c_void,
    logging_on: bool,
    n: usize,
    categories: *const *const c_char,
) -> c_int {
    let func = L::SET_DEBUG_LOGGING;
    unsafe {
        entry::<M, L>(c, func, |s| {
            let cats = arg(
                &mut s.inst,
                func,
                ffi::slice(categories, n, "categories[]", L::CATEGORIES_COUNT),
            )?;
            let mut names: Vec<&[u8]> = Vec::with_capacity(cats.len());
            for &p in cats {
                if p.is_null() {
                    return s.inst.fail(
                        func,
                        Status::Error,
                        format_args!("a category name is NULL"),
                    );
                }
                names.push(CStr::from_ptr(p).to_bytes());
            }
            s.inst.set_debug_logging(logging_on, &names)
        })
    }
}

/// `FreeInstance`: NULL is ignored; a handle with a call running is not freed.
///
/// SAFETY: `c` as in [`entry`]; it must not be used again.
pub unsafe fn free_instance<M: Model, L: CLayer>(c: *mut c_void) {
    boundary(
        &mut (),
        // SAFETY: caller contract.
        |_| match unsafe {
            Component::<M, L>::free(c, |logger, e| {
                barrier_failed::<L>(logger, L::FREE_INSTANCE, e)
            })
        } {
            Ok(()) => {}
            Err(Some(busy)) => busy.shared().log(
                Status::Error,
                Category::StatusError,
                &format!(
                    "{}: another call on this instance is still running; not freed",
                    L::FREE_INSTANCE
                ),
            ),
            Err(None) if !c.is_null() => stderr_note::<M>(
                L::FREE_INSTANCE,
                &format!("invalid {}, not freed", L::HANDLE),
            ),
            Err(None) => {}
        },
        |_, _| {},
    )
}

// ----- FMU states --------------------------------------------------------------------------------

fn bad_state<M: Model, L: CLayer>(inst: &mut LayerInstance<M, L>, func: L::Func) -> CallResult {
    let state = L::STATE;
    inst.fail(
        func,
        Status::Error,
        format_args!("{state} is NULL, freed, or does not belong to this FMU"),
    )
}

fn null_state_ptr<M: Model, L: CLayer>(
    inst: &mut LayerInstance<M, L>,
    func: L::Func,
) -> CallResult {
    let state = L::STATE;
    inst.fail(func, Status::Error, format_args!("{state}* is NULL"))
}

/// `GetFMUState`: into the state `*state` points to (reused) or a new one.
///
/// SAFETY: `c` as in [`entry`]; `state` is NULL or points to a state pointer (NULL, or one
/// this library handed out).
pub unsafe fn get_fmu_state<M: Model, L: CLayer>(c: *mut c_void, state: *mut *mut c_void) -> c_int {
    let func = L::GET_FMU_STATE;
    unsafe {
        entry::<M, L>(c, func, |s| {
            s.inst.call(func, |inst| {
                if state.is_null() {
                    return null_state_ptr(inst, func);
                }
                if let Some(existing) = StateBox::<M, L::Phase>::from_ptr(*state) {
                    inst.get_fmu_state(Some(&mut existing.snap))?;
                    existing.snapshot_changed();
                } else if let Some(snap) = inst.get_fmu_state(None)? {
                    *state = StateBox::into_raw(snap);
                }
                Ok(Status::Ok)
            })
        })
    }
}

/// SAFETY: `c` as in [`entry`]; `state` is NULL or a state pointer.
pub unsafe fn set_fmu_state<M: Model, L: CLayer>(c: *mut c_void, state: *mut c_void) -> c_int {
    let func = L::SET_FMU_STATE;
    unsafe {
        entry::<M, L>(c, func, |s| {
            match StateBox::<M, L::Phase>::from_ptr(state) {
                Some(b) => s.inst.set_fmu_state(&b.snap),
                None => s.inst.call(func, |inst| bad_state(inst, func)),
            }
        })
    }
}

/// SAFETY: as [`get_fmu_state`]; the freed state is not used again.
pub unsafe fn free_fmu_state<M: Model, L: CLayer>(
    c: *mut c_void,
    state: *mut *mut c_void,
) -> c_int {
    let func = L::FREE_FMU_STATE;
    unsafe {
        entry::<M, L>(c, func, |s| {
            s.inst.call(func, |inst| {
                if state.is_null() {
                    return null_state_ptr(inst, func);
                }
                if (*state).is_null() {
                    return Ok(Status::Ok); // nothing to free, as free(NULL)
                }
                match StateBox::<M, L::Phase>::from_ptr(*state) {
                    Some(b) => {
                        StateBox::free(b);
                        *state = std::ptr::null_mut();
                        Ok(Status::Ok)
                    }
                    None => bad_state(inst, func),
                }
            })
        })
    }
}

/// SAFETY: `c` as in [`entry`]; `state` is NULL or a state pointer; `size` is NULL or
/// writable.
pub unsafe fn serialized_fmu_state_size<M: Model, L: CLayer>(
    c: *mut c_void,
    state: *mut c_void,
    size: *mut usize,
) -> c_int {
    let func = L::SERIALIZED_FMU_STATE_SIZE;
    unsafe {
        entry::<M, L>(c, func, |s| {
            s.inst.call(func, |inst| {
                if size.is_null() {
                    return inst.fail(func, Status::Error, format_args!("size* is NULL"));
                }
                match StateBox::<M, L::Phase>::from_ptr(state) {
                    Some(b) => {
                        *size = b.encoding().len();
                        Ok(Status::Ok)
                    }
                    None => bad_state(inst, func),
                }
            })
        })
    }
}

/// SAFETY: `c` as in [`entry`]; `state` is NULL or a state pointer; `out` points to `size`
/// writable bytes (or is NULL).
pub unsafe fn serialize_fmu_state<M: Model, L: CLayer>(
    c: *mut c_void,
    state: *mut c_void,
    out: *mut u8,
    size: usize,
) -> c_int {
    let func = L::SERIALIZE_FMU_STATE;
    unsafe {
        entry::<M, L>(c, func, |s| {
            s.inst.call(func, |inst| {
                let Some(b) = StateBox::<M, L::Phase>::from_ptr(state) else {
                    return bad_state(inst, func);
                };
                let bytes = b.encoding();
                if size < bytes.len() {
                    let need = bytes.len();
                    let ask = L::func_name(L::SERIALIZED_FMU_STATE_SIZE);
                    return inst.fail(
                        func,
                        Status::Error,
                        format_args!("size {size} is smaller than the serialized state ({need} bytes; ask {ask})"),
                    );
                }
                // The whole declared buffer is checked (NULL, impossible size such as usize::MAX)
                // before a byte is written; only the state's bytes are written.
                let dst = arg(
                    inst,
                    func,
                    ffi::slice_mut(out, size, "serializedState[]", L::STATE_SIZE_COUNT),
                )?;
                dst[..bytes.len()].copy_from_slice(bytes);
                Ok(Status::Ok)
            })
        })
    }
}

/// SAFETY: `c` as in [`entry`]; `data` points to `size` bytes (or is NULL); `state` as in
/// [`get_fmu_state`].
pub unsafe fn deserialize_fmu_state<M: Model, L: CLayer>(
    c: *mut c_void,
    data: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> c_int {
    let func = L::DESERIALIZE_FMU_STATE;
    unsafe {
        entry::<M, L>(c, func, |s| {
            s.inst.call(func, |inst| {
                if state.is_null() {
                    return null_state_ptr(inst, func);
                }
                let bytes = arg(
                    inst,
                    func,
                    ffi::slice(data, size, "serializedState[]", L::STATE_SIZE_COUNT),
                )?;
                let snap = inst.deserialize(bytes)?;
                if let Some(existing) = StateBox::<M, L::Phase>::from_ptr(*state) {
                    existing.replace(snap);
                } else {
                    *state = StateBox::into_raw(snap);
                }
                Ok(Status::Ok)
            })
        })
    }
}

// ----- Model Exchange ----------------------------------------------------------------------------

/// `EnterEventMode`.
///
/// SAFETY: `c` as in [`entry`].
pub unsafe fn enter_event_mode<M: ModelExchange, L: CLayer>(c: *mut c_void) -> c_int {
    unsafe { entry::<M, L>(c, L::ENTER_EVENT_MODE, |s| s.inst.enter_event_mode()) }
}

/// `EnterContinuousTimeMode`.
///
/// SAFETY: `c` as in [`entry`].
pub unsafe fn enter_continuous_time_mode<M: ModelExchange, L: CLayer>(c: *mut c_void) -> c_int {
    unsafe {
        entry::<M, L>(c, L::ENTER_CONTINUOUS_TIME_MODE, |s| {
            s.inst.enter_continuous_time_mode()
        })
    }
}

/// `SetTime`.
///
/// SAFETY: `c` as in [`entry`].
pub unsafe fn set_time<M: ModelExchange, L: CLayer>(c: *mut c_void, time: f64) -> c_int {
    unsafe { entry::<M, L>(c, L::SET_TIME, |s| s.inst.set_time(time)) }
}

/// `NewDiscreteStates` / `UpdateDiscreteStates`: the state check, a NULL output refused
/// (`any_null`: the version's output pointers, one or six, tested by its caller), then the
/// update, whose [`EventUpdate`] `write` stores on success.
///
/// SAFETY: `c` as in [`entry`]; `write` upholds the contracts of the pointers it writes.
pub unsafe fn update_discrete_states<M: ModelExchange, L: CLayer>(
    c: *mut c_void,
    any_null: bool,
    write: impl FnOnce(&EventUpdate),
) -> c_int {
    let func = L::UPDATE_DISCRETE_STATES;
    unsafe {
        entry::<M, L>(c, func, |s| {
            s.inst.check(func)?;
            if any_null {
                let why = L::EVENT_OUTPUT_NULL;
                return s.inst.fail(func, Status::Error, format_args!("{why}"));
            }
            let (status, u) = s.inst.update_discrete_states()?;
            write(&u);
            Ok(status)
        })
    }
}

/// An ME function that reads an array of doubles (the states, the derivatives, the event
/// indicators, the nominals): the state check, the array as a slice (NULL with a non-zero
/// length refused), then `get` (which checks the length against the model's).
///
/// SAFETY: `c` as in [`entry`]; `values` points to `n` writable doubles (or is NULL).
pub unsafe fn me_getter<M: ModelExchange, L: CLayer>(
    c: *mut c_void,
    what: MeGet,
    values: *mut f64,
    n: usize,
) -> c_int {
    let func = LayerInstance::<M, L>::me_get_func(what);
    let names = me_names::<L>(what);
    unsafe {
        entry::<M, L>(c, func, |s| {
            s.inst.check(func)?;
            let out = arg(
                &mut s.inst,
                func,
                ffi::slice_mut(values, n, names.array, names.count),
            )?;
            s.inst.me_get(what, names, out)
        })
    }
}

/// `SetContinuousStates`: as [`me_getter`] for an input array.
///
/// SAFETY: `c` as in [`entry`]; `values` points to `n` doubles (or is NULL).
pub unsafe fn set_continuous_states<M: ModelExchange, L: CLayer>(
    c: *mut c_void,
    values: *const f64,
    n: usize,
) -> c_int {
    let func = L::SET_CONTINUOUS_STATES;
    let names = L::ME_STATES;
    unsafe {
        entry::<M, L>(c, func, |s| {
            s.inst.check(func)?;
            let x = arg(
                &mut s.inst,
                func,
                ffi::slice(values, n, names.array, names.count),
            )?;
            s.inst.set_continuous_states(names, x)
        })
    }
}

/// `CompletedIntegratorStep`: both output arguments written (NULL refused first).
///
/// SAFETY: `c` as in [`entry`]; both pointers NULL or writable; `T` is the version's boolean.
pub unsafe fn completed_integrator_step<M: ModelExchange, L: CLayer, T: From<bool>>(
    c: *mut c_void,
    enter_event_mode: *mut T,
    terminate_simulation: *mut T,
) -> c_int {
    let func = L::COMPLETED_INTEGRATOR_STEP;
    unsafe {
        entry::<M, L>(c, func, |s| {
            s.inst.check(func)?;
            if enter_event_mode.is_null() || terminate_simulation.is_null() {
                return s.inst.fail(
                    func,
                    Status::Error,
                    format_args!("enterEventMode* or terminateSimulation* is NULL"),
                );
            }
            let (enter, terminate) = s.inst.completed_integrator_step()?;
            *enter_event_mode = T::from(enter);
            *terminate_simulation = T::from(terminate);
            Ok(Status::Ok)
        })
    }
}

#[cfg(test)]
#[path = "layer_tests.rs"]
mod tests;
