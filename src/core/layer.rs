//! The instance glue both FMI layers share, written once over the [`Layer`] trait: a version
//! says only what differs (its function names, its states and state table, the state an
//! `Error` moves to, its messages), and [`LayerInstance`] does the rest: the one state check,
//! the refusals logged as `"fmiXyz: ..."` with their state transition, the panic report, the
//! life-cycle steps, get/set, stepping with the stop time, and FMU states. `fmi2::Instance`
//! and `fmi3::Instance` are this type with their layer; their own methods (the typed getters
//! and setters, `fmi3DoStep`'s output arguments, the status functions) sit beside it.
#![forbid(unsafe_code)]

use crate::core::instance::{Core, CoreResult, Refusal, write_boolean};
use crate::core::model_exchange::{EventUpdate, ModelExchange};
use crate::core::snapshot::{self, LayerPhase, Snapshot};
use crate::core::variables::{Causality, Kind, TypeSel, Variability};
use crate::core::{Category, LogSink, Model, Status};
use std::fmt;

/// Result of an instance operation: `Err` carries the status to return (already logged).
pub type CallResult<T = Status> = Result<T, Status>;

/// What one FMI version's layer says about itself.
pub trait Layer: 'static {
    /// The version's functions (`fmi2::Func`, `fmi3::Func`).
    type Func: Copy;
    /// The version's states (stored in FMU states, hence [`LayerPhase`]).
    type Phase: LayerPhase + PartialEq;

    /// The state after instantiation and after a reset.
    const INSTANTIATED: Self::Phase;
    const INITIALIZATION_MODE: Self::Phase;
    /// The state `ExitInitializationMode` enters (stepComplete, Step Mode).
    const STEPPING: Self::Phase;
    const TERMINATED: Self::Phase;
    /// The state a call returning `Error` moves to (FMI 2.0: error; FMI 3.0: Terminated).
    const AFTER_ERROR: Self::Phase;
    const FATAL: Self::Phase;
    /// The state a discarded step moves to (FMI 2.0: stepFailed; FMI 3.0: none, unchanged).
    const AFTER_DISCARDED_STEP: Option<Self::Phase>;
    /// The function that sets the stop time, named in the refusal of a step past it.
    const STOP_TIME_FUNCTION: &'static str;
    /// What the log says after "initialized at t = ..." (FMI 3.0: ", in Step Mode").
    const INITIALIZED_NOTE: &'static str;
    /// The log line of a reset.
    const RESET_NOTE: &'static str;

    /// The functions whose work is all here.
    const SET_DEBUG_LOGGING: Self::Func;
    const EXIT_INITIALIZATION_MODE: Self::Func;
    const TERMINATE: Self::Func;
    const RESET: Self::Func;
    const DO_STEP: Self::Func;
    const GET_FMU_STATE: Self::Func;
    const SET_FMU_STATE: Self::Func;
    const DESERIALIZE_FMU_STATE: Self::Func;
    /// The independent variable a version declares beside the table (name, type name).
    const INDEPENDENT: Option<(&'static str, &'static str)>;

    // Model Exchange: its two states (which `ExitInitializationMode` and the mode changes
    // enter), what the log says after initialization, and its functions.
    const EVENT_MODE: Self::Phase;
    const CONTINUOUS_TIME_MODE: Self::Phase;
    const ME_INITIALIZED_NOTE: &'static str;
    const ENTER_EVENT_MODE: Self::Func;
    const ENTER_CONTINUOUS_TIME_MODE: Self::Func;
    const UPDATE_DISCRETE_STATES: Self::Func;
    const COMPLETED_INTEGRATOR_STEP: Self::Func;
    const SET_TIME: Self::Func;
    const SET_CONTINUOUS_STATES: Self::Func;
    const GET_CONTINUOUS_STATES: Self::Func;
    const GET_DERIVATIVES: Self::Func;
    const GET_EVENT_INDICATORS: Self::Func;
    const GET_NOMINALS: Self::Func;

    /// The C name of `func`, used in every message.
    fn func_name(func: Self::Func) -> &'static str;
    /// The state table: may `func` be called in `phase`?
    fn allowed(func: Self::Func, phase: Self::Phase) -> bool;
    /// The standard's name of `phase`, used in messages.
    fn phase_name(phase: Self::Phase) -> &'static str;
    /// Whether the instance has left initialization (fixed parameters are frozen).
    fn initialized(phase: Self::Phase) -> bool;
}

/// An instance of model `M` in the layer `L`: the core and the state (the same layout as the
/// per-version instances had: the core first).
pub struct LayerInstance<M: Model, L: Layer> {
    core: Core<M>,
    phase: L::Phase,
}

impl<M: Model, L: Layer> LayerInstance<M, L> {
    /// A new instance in the instantiated state with every start value applied.
    pub fn new(name: String, sink: Box<dyn LogSink>, logging_on: bool) -> Self {
        let mut core = Core::new(name, sink, logging_on);
        if let Some((name, type_name)) = L::INDEPENDENT {
            core.declare_independent(name, type_name);
        }
        LayerInstance {
            core,
            phase: L::INSTANTIATED,
        }
    }

    /// A new Model Exchange instance (see [`LayerInstance::new`]).
    pub fn new_model_exchange(name: String, sink: Box<dyn LogSink>, logging_on: bool) -> Self
    where
        M: ModelExchange,
    {
        let mut core = Core::new_model_exchange(name, sink, logging_on);
        if let Some((name, type_name)) = L::INDEPENDENT {
            core.declare_independent(name, type_name);
        }
        LayerInstance {
            core,
            phase: L::INSTANTIATED,
        }
    }

    /// Was this instance instantiated for Model Exchange?
    pub fn is_model_exchange(&self) -> bool {
        self.core.is_model_exchange()
    }

    pub fn name(&self) -> &str {
        self.core.name()
    }
    pub fn phase(&self) -> L::Phase {
        self.phase
    }
    pub fn time(&self) -> f64 {
        self.core.time()
    }
    /// The model (for tests and benchmarks that drive an instance without the C ABI).
    pub fn model(&self) -> &M {
        self.core.model()
    }
    /// The core, for a layer's own methods.
    pub(crate) fn core(&self) -> &Core<M> {
        &self.core
    }

    /// Log a message subject to the category filter.
    pub fn log(&mut self, status: Status, category: Category, args: fmt::Arguments<'_>) {
        self.core.log(status, category, args);
    }

    /// Log the reason of a failing call and move to the state the status implies (Error →
    /// [`Layer::AFTER_ERROR`], Fatal → [`Layer::FATAL`]). Returns `Err(status)` for `?`.
    /// Out of line (`cold`): the accepted path of every call stays small.
    #[cold]
    #[inline(never)]
    pub fn fail<T>(
        &mut self,
        func: L::Func,
        status: Status,
        args: fmt::Arguments<'_>,
    ) -> CallResult<T> {
        self.core.log_call(L::func_name(func), status, args);
        match status {
            Status::Fatal => self.phase = L::FATAL,
            Status::Error if self.phase != L::FATAL => self.phase = L::AFTER_ERROR,
            _ => {}
        }
        Err(status)
    }

    /// A core refusal of `func`: an Error fails the call; a Discard is logged and returned,
    /// the state unchanged (a refused value: nothing was set).
    #[cold]
    #[inline(never)]
    pub(crate) fn refused(&mut self, func: L::Func, r: Refusal) -> CallResult {
        match r.status {
            Status::Discard => {
                self.core.log_call(
                    L::func_name(func),
                    Status::Discard,
                    format_args!("{}", r.message),
                );
                Ok(Status::Discard)
            }
            status => self.fail(func, status, format_args!("{}", r.message)),
        }
    }

    /// A panic was caught at the C boundary: the instance is no longer trustworthy.
    pub fn panicked(&mut self, func: L::Func, what: &str) {
        let _ = self.fail::<()>(
            func,
            Status::Fatal,
            format_args!("internal error (panic: {what}); the instance is unusable, free it"),
        );
    }

    /// Is `func` allowed in the current state? Logs and fails with `Error` if not. The one
    /// state check of both layers: every call passes it, through a method of this type or
    /// through [`LayerInstance::call`].
    #[inline]
    pub fn check(&mut self, func: L::Func) -> CallResult<()> {
        if L::allowed(func, self.phase) {
            Ok(())
        } else {
            self.illegal_call(func)
        }
    }

    /// Run `body` if `func` is allowed now (for the C layer's functions whose work is pointer
    /// handling: the FMU-state handles, `fmi2CancelStep`).
    #[inline(always)]
    pub fn call<T>(
        &mut self,
        func: L::Func,
        body: impl FnOnce(&mut Self) -> CallResult<T>,
    ) -> CallResult<T> {
        self.check(func)?;
        body(self)
    }

    #[cold]
    #[inline(never)]
    fn illegal_call(&mut self, func: L::Func) -> CallResult<()> {
        let phase = L::phase_name(self.phase);
        self.fail(
            func,
            Status::Error,
            format_args!("illegal call in state {phase}"),
        )
    }

    /// Run a core operation of `func` after the state check; its refusal is logged.
    #[inline(always)]
    fn checked(
        &mut self,
        func: L::Func,
        op: impl FnOnce(&mut Core<M>) -> CoreResult,
    ) -> CallResult {
        self.check(func)?;
        op(&mut self.core).or_else(|r| self.refused(func, r))
    }

    // ----- life cycle -----------------------------------------------------------------------

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&[u8]]) -> CallResult {
        self.checked(L::SET_DEBUG_LOGGING, |core| {
            core.set_debug_logging(on, categories)
        })
    }

    /// The experiment's start and stop time (FMI 2.0's `fmi2SetupExperiment`, the first part
    /// of FMI 3.0's `fmi3EnterInitializationMode`); the state check is the caller's. A step
    /// past the stop time is refused ([`LayerInstance::step`]).
    pub(crate) fn set_experiment(
        &mut self,
        func: L::Func,
        start: f64,
        stop: Option<f64>,
    ) -> CallResult {
        self.core
            .set_experiment(start, stop)
            .or_else(|r| self.refused(func, r))
    }

    /// Enter Initialization Mode (the state check is the caller's), logging `note`.
    pub(crate) fn begin_initialization(&mut self, note: fmt::Arguments<'_>) -> CallResult {
        self.phase = L::INITIALIZATION_MODE;
        self.core.begin_initialization();
        self.log(Status::Ok, Category::Events, note);
        Ok(Status::Ok)
    }

    /// Leave Initialization Mode: check the parameters, compute the outputs, enter
    /// [`Layer::STEPPING`].
    pub fn exit_initialization_mode(&mut self) -> CallResult {
        let func = L::EXIT_INITIALIZATION_MODE;
        self.check(func)?;
        let worst = match self.core.end_initialization() {
            Ok(worst) => worst,
            Err(r) => return self.refused(func, r),
        };
        let note = if self.core.is_model_exchange() {
            self.phase = L::EVENT_MODE;
            L::ME_INITIALIZED_NOTE
        } else {
            self.phase = L::STEPPING;
            L::INITIALIZED_NOTE
        };
        let time = self.core.time();
        self.log(
            Status::Ok,
            Category::Events,
            format_args!("initialized at t = {time}{note}"),
        );
        Ok(worst)
    }

    pub fn terminate(&mut self) -> CallResult {
        self.check(L::TERMINATE)?;
        self.phase = L::TERMINATED;
        let t = self.core.time();
        self.log(
            Status::Ok,
            Category::Events,
            format_args!("terminated at t = {t}"),
        );
        Ok(Status::Ok)
    }

    /// Back to the instantiated state (stop time forgotten).
    pub fn reset(&mut self) -> CallResult {
        self.check(L::RESET)?;
        self.core.reset();
        self.phase = L::INSTANTIATED;
        self.log(
            Status::Ok,
            Category::Events,
            format_args!("{}", L::RESET_NOTE),
        );
        Ok(Status::Ok)
    }

    // ----- get / set ------------------------------------------------------------------------

    /// A getter of `func` for the variables of `sel`: `read` converts a table value, `special`
    /// answers the value references outside the table (FMI 3.0's `time`).
    #[inline(always)]
    pub(crate) fn get_values<T>(
        &mut self,
        func: L::Func,
        sel: &TypeSel,
        vrs: &[u32],
        values: &mut [T],
        read: impl Fn(&Kind<M>, &mut M) -> T,
        special: impl Fn(&Core<M>, u32) -> Option<T>,
    ) -> CallResult {
        self.check(func)?;
        let init = self.phase == L::INITIALIZATION_MODE;
        self.core
            .get(sel, init, vrs, values, read, special)
            .or_else(|r| self.refused(func, r))
    }

    /// Strings are handed to `out` one by one (the C layer keeps them alive).
    pub fn get_strings(
        &mut self,
        func: L::Func,
        sel: &TypeSel,
        vrs: &[u32],
        out: impl FnMut(usize, &str),
    ) -> CallResult {
        self.check(func)?;
        let init = self.phase == L::INITIALIZATION_MODE;
        self.core
            .get_strings(sel, init, vrs, out)
            .or_else(|r| self.refused(func, r))
    }

    /// A setter of `func` for the variables of `sel`: `check_value` refuses a value,
    /// `write` stores it (all or nothing).
    #[inline(always)]
    pub(crate) fn set_values<T: Copy + fmt::Display>(
        &mut self,
        func: L::Func,
        sel: &TypeSel,
        vrs: &[u32],
        values: &[T],
        check_value: impl Fn(&Kind<M>, T) -> Result<(), String>,
        write: impl Fn(&Kind<M>, &mut M, T),
    ) -> CallResult {
        self.check(func)?;
        if self.phase == L::CONTINUOUS_TIME_MODE {
            self.continuous_inputs_only(func, vrs)?;
        }
        let initialized = L::initialized(self.phase);
        self.core
            .set(sel, initialized, vrs, values, check_value, write)
            .or_else(|r| self.refused(func, r))
    }

    /// In Continuous-Time Mode only continuous inputs may be set (both versions' state
    /// tables): a parameter, or any variable of a setter without continuous variables, waits
    /// for Event Mode.
    fn continuous_inputs_only(&mut self, func: L::Func, vrs: &[u32]) -> CallResult<()> {
        let rows = M::variables();
        for &vr in vrs {
            if let Some(v) = rows.get(vr as usize) {
                let continuous_input = v.causality == Causality::Input
                    && v.variability == Variability::Continuous
                    && matches!(v.kind, Kind::Real { .. });
                if !continuous_input {
                    let name = v.name;
                    return self.fail(
                        func,
                        Status::Error,
                        format_args!(
                            "{name} cannot be set in Continuous-Time Mode (only continuous Real inputs; set it in Event Mode)"
                        ),
                    );
                }
            }
        }
        Ok(())
    }

    /// A setter of C booleans (`fmi2Boolean`, `fmi3Boolean`): 0 is false, any other value
    /// true (every value is accepted).
    #[inline(always)]
    pub(crate) fn set_c_booleans<T: Copy + fmt::Display + PartialEq + Default>(
        &mut self,
        func: L::Func,
        sel: &TypeSel,
        vrs: &[u32],
        values: &[T],
    ) -> CallResult {
        self.set_values(
            func,
            sel,
            vrs,
            values,
            |_, _| Ok(()),
            |k, m, x| write_boolean(k, m, x != T::default()),
        )
    }

    /// `values[i]` is `Err` for bytes that are not UTF-8.
    pub fn set_strings(
        &mut self,
        func: L::Func,
        sel: &TypeSel,
        vrs: &[u32],
        values: &[Result<&str, &[u8]>],
    ) -> CallResult {
        self.check(func)?;
        if self.phase == L::CONTINUOUS_TIME_MODE {
            self.continuous_inputs_only(func, vrs)?;
        }
        let initialized = L::initialized(self.phase);
        self.core
            .set_strings(sel, initialized, vrs, values)
            .or_else(|r| self.refused(func, r))
    }

    // ----- stepping -------------------------------------------------------------------------

    /// A step from `tc` with step `h`: the state check, the stop time, the core's step. A
    /// refused step: an Error (bad arguments, past the stop time) fails the call; a Discard
    /// (the model could not complete it) moves to [`Layer::AFTER_DISCARDED_STEP`].
    #[inline(always)]
    pub(crate) fn step(&mut self, tc: f64, h: f64) -> CallResult {
        self.check(L::DO_STEP)?;
        // One comparison against the limit computed once (false for a NaN end).
        let end = tc + h;
        if end > self.core.step_end_limit() {
            return self.past_stop_time(tc, h, end);
        }
        match self.core.do_step(tc, h) {
            Ok(s) => Ok(s),
            Err(r) => self.step_refused(r),
        }
    }

    /// A refused step (out of line).
    #[cold]
    #[inline(never)]
    fn step_refused(&mut self, r: Refusal) -> CallResult {
        if let (Status::Discard, Some(phase)) = (r.status, L::AFTER_DISCARDED_STEP) {
            self.phase = phase;
        }
        self.refused(L::DO_STEP, r)
    }

    /// A step that would end past the stop time: refused (out of line).
    #[cold]
    #[inline(never)]
    fn past_stop_time(&mut self, tc: f64, h: f64, end: f64) -> CallResult {
        let stop = self.core.stop_time();
        let set_by = L::STOP_TIME_FUNCTION;
        self.fail(
            L::DO_STEP,
            Status::Error,
            format_args!(
                "the step from {tc} with communicationStepSize {h} ends at {end}, past stopTime {stop} of {set_by}"
            ),
        )
    }

    // ----- FMU state ------------------------------------------------------------------------

    /// Copy the instance's state into `into` (reused) or a new snapshot.
    pub fn get_fmu_state(
        &mut self,
        into: Option<&mut Snapshot<M, L::Phase>>,
    ) -> CallResult<Option<Snapshot<M, L::Phase>>> {
        self.check(L::GET_FMU_STATE)?;
        Ok(self.core.snapshot(self.phase, into))
    }

    pub fn set_fmu_state(&mut self, snap: &Snapshot<M, L::Phase>) -> CallResult {
        self.check(L::SET_FMU_STATE)?;
        if let Err(r) = self.core.check_interface(snap) {
            return self.refused(L::SET_FMU_STATE, r);
        }
        self.core.restore(snap);
        self.phase = snap.phase;
        let (phase, time) = (L::phase_name(snap.phase), snap.time);
        self.log(
            Status::Ok,
            Category::Events,
            format_args!("FMU state restored (state {phase}, t = {time})"),
        );
        Ok(Status::Ok)
    }

    /// Serialize a snapshot into `buf` (reused).
    pub fn serialize(
        &mut self,
        func: L::Func,
        snap: &Snapshot<M, L::Phase>,
        buf: Vec<u8>,
    ) -> CallResult<Vec<u8>> {
        self.check(func)?;
        Ok(snapshot::encode(snap, buf))
    }

    pub fn deserialize(&mut self, data: &[u8]) -> CallResult<Snapshot<M, L::Phase>> {
        let func = L::DESERIALIZE_FMU_STATE;
        self.check(func)?;
        match self.core.decode(data).and_then(|s| {
            self.core.check_interface(&s)?;
            Ok(s)
        }) {
            Ok(s) => Ok(s),
            Err(r) => self.fail(func, r.status, format_args!("{}", r.message)),
        }
    }
}

/// What an ME function needs to know of the arguments' C names (for its length refusals).
#[derive(Debug, Clone, Copy)]
pub struct MeArray {
    pub array: &'static str,
    pub count: &'static str,
}

impl MeArray {
    /// The array argument `array` whose length argument is `count`.
    pub const fn new(array: &'static str, count: &'static str) -> Self {
        MeArray { array, count }
    }
}

/// The four ME functions that fill an array of doubles.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeGet {
    ContinuousStates,
    Derivatives,
    EventIndicators,
    Nominals,
}

/// Model Exchange: the mode changes, the time and the states, the evaluations and the event
/// iteration, written once for both versions. Every function checks its state (the layer's
/// table), then that the instance is one of Model Exchange, then the array length.
impl<M: ModelExchange, L: Layer> LayerInstance<M, L> {
    /// The state check of an ME function plus the interface check.
    fn check_me(&mut self, func: L::Func) -> CallResult<()> {
        self.check(func)?;
        if self.core.is_model_exchange() {
            Ok(())
        } else {
            self.fail(
                func,
                Status::Error,
                format_args!(
                    "this instance was instantiated for Co-Simulation, not Model Exchange"
                ),
            )
        }
    }

    /// The length of an ME array argument (`nx` or `nz`) must be the model's.
    fn check_len(
        &mut self,
        func: L::Func,
        arg: MeArray,
        got: usize,
        want: usize,
    ) -> CallResult<()> {
        if got == want {
            Ok(())
        } else {
            let MeArray { array, count } = arg;
            self.fail(
                func,
                Status::Error,
                format_args!("{count} = {got}, but this FMU has {want} ({array})"),
            )
        }
    }

    /// FMI 3.0's `GetNumberOfContinuousStates` / `GetNumberOfEventIndicators`.
    pub fn number_of(&mut self, func: L::Func, event_indicators: bool) -> CallResult<usize> {
        self.check_me(func)?;
        Ok(if event_indicators { M::NZ } else { M::NX })
    }

    pub fn enter_event_mode(&mut self) -> CallResult {
        self.check_me(L::ENTER_EVENT_MODE)?;
        self.phase = L::EVENT_MODE;
        let t = self.core.time();
        self.log(
            Status::Ok,
            Category::Events,
            format_args!("entered Event Mode at t = {t}"),
        );
        Ok(Status::Ok)
    }

    pub fn enter_continuous_time_mode(&mut self) -> CallResult {
        self.check_me(L::ENTER_CONTINUOUS_TIME_MODE)?;
        self.phase = L::CONTINUOUS_TIME_MODE;
        Ok(Status::Ok)
    }

    /// `fmi2NewDiscreteStates` / `fmi3UpdateDiscreteStates`.
    pub fn update_discrete_states(&mut self) -> CallResult<(Status, EventUpdate)> {
        self.check_me(L::UPDATE_DISCRETE_STATES)?;
        Ok(self.core.update_discrete_states())
    }

    /// `CompletedIntegratorStep`: no step events (`enterEventMode`, `terminateSimulation`
    /// both false).
    pub fn completed_integrator_step(&mut self) -> CallResult<(bool, bool)> {
        self.check_me(L::COMPLETED_INTEGRATOR_STEP)?;
        Ok((false, false))
    }

    pub fn set_time(&mut self, time: f64) -> CallResult {
        let func = L::SET_TIME;
        self.check_me(func)?;
        self.core.set_time(time).or_else(|r| self.refused(func, r))
    }

    pub fn set_continuous_states(&mut self, arg: MeArray, x: &[f64]) -> CallResult {
        let func = L::SET_CONTINUOUS_STATES;
        self.check_me(func)?;
        self.check_len(func, arg, x.len(), M::NX)?;
        self.core
            .set_continuous_states(x)
            .or_else(|r| self.refused(func, r))
    }

    /// The function of `what`.
    pub fn me_get_func(what: MeGet) -> L::Func {
        match what {
            MeGet::ContinuousStates => L::GET_CONTINUOUS_STATES,
            MeGet::Derivatives => L::GET_DERIVATIVES,
            MeGet::EventIndicators => L::GET_EVENT_INDICATORS,
            MeGet::Nominals => L::GET_NOMINALS,
        }
    }

    /// One of the four array getters.
    pub fn me_get(&mut self, what: MeGet, arg: MeArray, out: &mut [f64]) -> CallResult {
        match what {
            MeGet::ContinuousStates => self.get_continuous_states(arg, out),
            MeGet::Derivatives => self.get_derivatives(arg, out),
            MeGet::EventIndicators => self.get_event_indicators(arg, out),
            MeGet::Nominals => self.get_nominals(arg, out),
        }
    }

    pub fn get_continuous_states(&mut self, arg: MeArray, x: &mut [f64]) -> CallResult {
        let func = L::GET_CONTINUOUS_STATES;
        self.check_me(func)?;
        self.check_len(func, arg, x.len(), M::NX)?;
        let init = self.phase == L::INITIALIZATION_MODE;
        self.core
            .continuous_states(init, x)
            .or_else(|r| self.refused(func, r))
    }

    pub fn get_nominals(&mut self, arg: MeArray, out: &mut [f64]) -> CallResult {
        let func = L::GET_NOMINALS;
        self.check_me(func)?;
        self.check_len(func, arg, out.len(), M::NX)?;
        self.core.nominals(out).or_else(|r| self.refused(func, r))
    }

    pub fn get_derivatives(&mut self, arg: MeArray, dx: &mut [f64]) -> CallResult {
        let func = L::GET_DERIVATIVES;
        self.check_me(func)?;
        self.check_len(func, arg, dx.len(), M::NX)?;
        let init = self.phase == L::INITIALIZATION_MODE;
        self.core
            .derivatives(init, dx)
            .or_else(|r| self.refused(func, r))
    }

    pub fn get_event_indicators(&mut self, arg: MeArray, z: &mut [f64]) -> CallResult {
        let func = L::GET_EVENT_INDICATORS;
        self.check_me(func)?;
        self.check_len(func, arg, z.len(), M::NZ)?;
        let init = self.phase == L::INITIALIZATION_MODE;
        self.core
            .event_indicators(init, z)
            .or_else(|r| self.refused(func, r))
    }
}

/// `phase_set!(Phase, u16)`: the bit-mask set of a layer's phases, `Phases` (`Phases::of`,
/// `contains`), and `Phase::bit`, for the layer's state table (`Func::allowed`). A macro
/// because the masks are built in `const` items.
macro_rules! phase_set {
    ($phase:ident, $bits:ty) => {
        impl $phase {
            const fn bit(self) -> $bits {
                1 << (self as u8)
            }
        }

        /// A set of phases as a bit mask.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct Phases($bits);

        impl Phases {
            pub const fn of(phases: &[$phase]) -> Phases {
                let mut bits = 0;
                let mut i = 0;
                while i < phases.len() {
                    bits |= phases[i].bit();
                    i += 1;
                }
                Phases(bits)
            }

            pub fn contains(self, p: $phase) -> bool {
                self.0 & p.bit() != 0
            }
        }
    };
}
pub(crate) use phase_set;

/// Inside `impl Layer for ...`: what every layer's impl says alike, given the types `Func`
/// (with `name`, `allowed`) and `Phase` (with `name`, `initialized`) in scope where it is
/// invoked, and the function and state names both versions share.
macro_rules! layer_common {
    () => {
        type Func = Func;
        type Phase = Phase;
        const INSTANTIATED: Phase = Phase::Instantiated;
        const INITIALIZATION_MODE: Phase = Phase::InitializationMode;
        const TERMINATED: Phase = Phase::Terminated;
        const FATAL: Phase = Phase::Fatal;
        const SET_DEBUG_LOGGING: Self::Func = Func::SetDebugLogging;
        const EXIT_INITIALIZATION_MODE: Self::Func = Func::ExitInitializationMode;
        const TERMINATE: Self::Func = Func::Terminate;
        const RESET: Self::Func = Func::Reset;
        const DO_STEP: Self::Func = Func::DoStep;
        const EVENT_MODE: Phase = Phase::EventMode;
        const CONTINUOUS_TIME_MODE: Phase = Phase::ContinuousTimeMode;
        const ENTER_EVENT_MODE: Self::Func = Func::EnterEventMode;
        const ENTER_CONTINUOUS_TIME_MODE: Self::Func = Func::EnterContinuousTimeMode;
        const COMPLETED_INTEGRATOR_STEP: Self::Func = Func::CompletedIntegratorStep;
        const SET_TIME: Self::Func = Func::SetTime;
        const SET_CONTINUOUS_STATES: Self::Func = Func::SetContinuousStates;
        const GET_CONTINUOUS_STATES: Self::Func = Func::GetContinuousStates;
        const GET_EVENT_INDICATORS: Self::Func = Func::GetEventIndicators;
        const GET_NOMINALS: Self::Func = Func::GetNominalsOfContinuousStates;

        fn func_name(func: Self::Func) -> &'static str {
            func.name()
        }
        #[inline(always)]
        fn allowed(func: Self::Func, phase: Self::Phase) -> bool {
            func.allowed().contains(phase)
        }
        fn phase_name(phase: Self::Phase) -> &'static str {
            phase.name()
        }
        #[inline(always)]
        fn initialized(phase: Self::Phase) -> bool {
            phase.initialized()
        }
    };
}
pub(crate) use layer_common;

/// `function_enum!("doc"; Variant = cName; ...)`: a version's `Func` enum (`ALL`, `name`) and its
/// `FUNCTION_NAMES`, from the function list of its `fmiN_functions!`.
macro_rules! function_enum {
    ($doc:literal; $($variant:ident = $name:ident;)*) => {
        #[doc = $doc]
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum Func {
            $($variant,)*
        }

        impl Func {
            /// Every function, in the order of the standard's header.
            pub const ALL: &'static [Func] = &[$(Func::$variant,)*];

            /// The C name, used in every message.
            pub fn name(self) -> &'static str {
                match self {
                    $(Func::$variant => stringify!($name),)*
                }
            }
        }

        /// The names a binary exports: exactly these.
        pub const FUNCTION_NAMES: &[&str] = &[$(stringify!($name),)*];
    };
}
pub(crate) use function_enum;
