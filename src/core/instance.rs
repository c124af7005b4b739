//! The version-neutral part of an FMU instance: the model, time, logging, the get/set rules of
//! the variable table, stepping and FMU states. Both FMI layers wrap a [`Core`] with their own
//! state machine; the core knows no state machine and no function names. A call it refuses
//! returns a [`Refusal`] (status and message) that the layer logs under its function's name and
//! turns into its state transition.
#![forbid(unsafe_code)]

use crate::core::logging::LogFilter;
use crate::core::model::{Model, StepContext, StepOutcome};
use crate::core::model_exchange::{EventUpdate, ModelExchange};
use crate::core::snapshot::{self, LayerPhase, Snapshot};
use crate::core::variables::{Causality, Kind, TypeSel, Variable};
use crate::core::{Category, LogSink, Status};
use std::fmt::{self, Write as _};

/// Why the core refused a call: `Error` (the call is wrong: argument, value reference, type,
/// causality, state of the parameters) or `Discard` (a value was refused and nothing was set,
/// or the model could not complete a step). The message names the problem, not the function.
#[derive(Debug, Clone, PartialEq)]
pub struct Refusal {
    pub status: Status,
    pub message: String,
}

impl Refusal {
    #[cold]
    #[inline(never)]
    pub fn error(args: fmt::Arguments<'_>) -> Refusal {
        Refusal {
            status: Status::Error,
            message: args.to_string(),
        }
    }

    #[cold]
    #[inline(never)]
    pub fn discard(args: fmt::Arguments<'_>) -> Refusal {
        Refusal {
            status: Status::Discard,
            message: args.to_string(),
        }
    }
}

/// Result of a core operation: the status to return, or the refusal.
pub type CoreResult<T = Status> = Result<T, Refusal>;

/// The version-neutral state of one instance of model `M`.
pub struct Core<M: Model> {
    name: String,
    sink: Box<dyn LogSink>,
    initial_filter: LogFilter,
    filter: LogFilter,
    model: M,
    time: f64,
    start_time: f64,
    /// The experiment's stop time (+inf if none is defined): a step past it is refused by the
    /// layer.
    stop_time: f64,
    /// The latest end a step may have: `stop_time` plus its tolerance (computed once, when the
    /// stop time is set), +inf without a stop time.
    step_end_limit: f64,
    last_successful_time: f64,
    outputs_stale: bool,
    terminate_requested: bool,
    /// Reused buffer of the last log message (no allocation per message).
    message: String,
    /// A layer's independent variable (FMI 3.0 `time`): its name and type name; its value
    /// reference is the first after the table's rows.
    independent: Option<(&'static str, &'static str)>,
    /// A Model Exchange instance: how the model recomputes its outputs from its states and the
    /// time ([`crate::core::ModelExchange::refresh`]); `None` for Co-Simulation.
    me_refresh: Option<fn(&mut M, f64)>,
}

/// Write a message into the reusable buffer and hand it to the sink, if the filter lets it pass.
fn emit(
    sink: &dyn LogSink,
    filter: &LogFilter,
    buf: &mut String,
    status: Status,
    category: Category,
    args: fmt::Arguments<'_>,
) {
    if filter.passes(status, category) {
        buf.clear();
        let _ = buf.write_fmt(args);
        sink.log(status, category, buf);
    }
}

impl<M: Model> Core<M> {
    /// A new instance with every start value applied.
    pub fn new(name: String, sink: Box<dyn LogSink>, logging_on: bool) -> Self {
        let filter = LogFilter::new(logging_on);
        Core {
            name,
            sink,
            initial_filter: filter,
            filter,
            model: M::with_start_values(),
            time: 0.0,
            start_time: 0.0,
            stop_time: f64::INFINITY,
            step_end_limit: f64::INFINITY,
            last_successful_time: 0.0,
            outputs_stale: true,
            terminate_requested: false,
            message: String::new(),
            independent: None,
            me_refresh: None,
        }
    }

    /// A new Model Exchange instance (see [`Core::new`]).
    pub fn new_model_exchange(name: String, sink: Box<dyn LogSink>, logging_on: bool) -> Self
    where
        M: ModelExchange,
    {
        let mut core = Core::new(name, sink, logging_on);
        core.me_refresh = Some(|m: &mut M, t| m.refresh(t));
        core
    }

    /// Was this instance instantiated for Model Exchange?
    pub fn is_model_exchange(&self) -> bool {
        self.me_refresh.is_some()
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    /// Declare the layer's independent variable (name, type name) for the refusals: its value
    /// reference is [`crate::core::time_value_reference`]; reading it is the layer's job.
    pub fn declare_independent(&mut self, name: &'static str, type_name: &'static str) {
        self.independent = Some((name, type_name));
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn start_time(&self) -> f64 {
        self.start_time
    }
    /// The stop time of the experiment (+inf if none is defined).
    pub fn stop_time(&self) -> f64 {
        self.stop_time
    }
    /// The latest end a step may have (the stop time and its tolerance; +inf without one).
    #[inline(always)]
    pub fn step_end_limit(&self) -> f64 {
        self.step_end_limit
    }
    pub fn last_successful_time(&self) -> f64 {
        self.last_successful_time
    }
    /// The model asked to end the simulation when it discarded its last step.
    pub fn terminate_requested(&self) -> bool {
        self.terminate_requested
    }
    /// The model (for tests and benchmarks that drive an instance without the C ABI).
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Log a message subject to the category filter.
    pub fn log(&mut self, status: Status, category: Category, args: fmt::Arguments<'_>) {
        emit(
            &*self.sink,
            &self.filter,
            &mut self.message,
            status,
            category,
            args,
        );
    }

    /// Log `"{func}: {args}"` under the category of `status` (Error and Fatal always pass).
    #[cold]
    #[inline(never)]
    pub fn log_call(&mut self, func: &str, status: Status, args: fmt::Arguments<'_>) {
        self.message.clear();
        let _ = write!(self.message, "{func}: {args}");
        if self.filter.passes(status, status.category()) {
            self.sink.log(status, status.category(), &self.message);
        }
    }

    fn context_run<R>(&mut self, f: impl FnOnce(&mut M, &mut StepContext<'_>) -> R) -> (R, Status) {
        let Core {
            sink,
            filter,
            message,
            model,
            ..
        } = self;
        let mut sink_fn = |status: Status, category: Category, args: fmt::Arguments<'_>| {
            emit(&**sink, filter, message, status, category, args)
        };
        let mut ctx = StepContext::new(&mut sink_fn);
        let r = f(model, &mut ctx);
        let worst = ctx.worst();
        (r, worst)
    }

    // ----- life cycle -----------------------------------------------------------------------

    /// Switch categories on or off: all of them when `categories` is empty.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&[u8]]) -> CoreResult {
        if categories.is_empty() {
            self.filter.set_all(on);
            return Ok(Status::Ok);
        }
        // Validate every name before changing anything.
        for name in categories {
            if Category::from_name(name).is_none() {
                let name = String::from_utf8_lossy(name).into_owned();
                return Err(Refusal::error(format_args!(
                    "unknown log category \"{name}\""
                )));
            }
        }
        for name in categories {
            if let Some(c) = Category::from_name(name) {
                self.filter.set(c, on);
            }
        }
        Ok(Status::Ok)
    }

    /// The experiment's start (and optional stop) time; the stop time is kept for the layers'
    /// step check ([`Core::step_end_limit`]).
    pub fn set_experiment(&mut self, start: f64, stop: Option<f64>) -> CoreResult {
        if !start.is_finite() {
            return Err(Refusal::error(format_args!(
                "startTime {start} is not finite"
            )));
        }
        if let Some(stop) = stop {
            if stop.is_nan() || stop < start {
                return Err(Refusal::error(format_args!(
                    "stopTime {stop} is before startTime {start}"
                )));
            }
        }
        self.start_time = start;
        self.time = start;
        self.last_successful_time = start;
        self.stop_time = stop.unwrap_or(f64::INFINITY);
        self.step_end_limit = stop.map_or(f64::INFINITY, |stop| stop + 1e-9 * stop.abs().max(1.0));
        Ok(Status::Ok)
    }

    /// Entering initialization mode: outputs follow the inputs from now on.
    pub fn begin_initialization(&mut self) {
        self.outputs_stale = true;
    }

    /// Leaving initialization mode: check the parameters, set the states, compute the outputs.
    pub fn end_initialization(&mut self) -> CoreResult {
        if let Err(why) = self.model.validate(false) {
            return Err(Refusal::error(format_args!(
                "inconsistent parameters: {why}"
            )));
        }
        let time = self.time;
        let ((), worst) = self.context_run(|m, ctx| m.initialize(time, ctx));
        self.outputs_stale = false;
        Ok(worst)
    }

    /// Back to the state after instantiation (logging as requested at instantiation).
    pub fn reset(&mut self) {
        self.model = M::with_start_values();
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = f64::INFINITY;
        self.step_end_limit = f64::INFINITY;
        self.last_successful_time = 0.0;
        self.outputs_stale = true;
        self.terminate_requested = false;
        self.filter = self.initial_filter;
    }

    // ----- get / set ------------------------------------------------------------------------

    #[inline(always)]
    fn lookup(&self, vr: u32, sel: &TypeSel, setting: bool) -> CoreResult<&'static Variable<M>> {
        match M::variables().get(vr as usize) {
            Some(v) if sel.accepts & v.kind.base_type().bit() != 0 => Ok(v),
            _ => Err(self.lookup_failed(vr, sel, setting)),
        }
    }

    /// Why `vr` is refused for a get or set of type `sel` (out of line).
    #[cold]
    #[inline(never)]
    pub fn lookup_failed(&self, vr: u32, sel: &TypeSel, setting: bool) -> Refusal {
        let rows = M::variables();
        match (rows.get(vr as usize), self.independent) {
            (Some(v), _) => {
                let ty = sel.names[v.kind.base_type() as usize];
                Refusal::error(format_args!(
                    "value reference {vr} ({}) is of type {ty}, not {}",
                    v.name, sel.name
                ))
            }
            (None, Some((name, ty))) if vr as usize == rows.len() => {
                if setting {
                    Refusal::error(format_args!(
                        "value reference {vr} ({name}) is the independent variable; it cannot be set (it advances with the steps)"
                    ))
                } else {
                    Refusal::error(format_args!(
                        "value reference {vr} ({name}) is of type {ty}, not {}",
                        sel.name
                    ))
                }
            }
            (None, independent) => Refusal::error(format_args!(
                "unknown value reference {vr} (this model has 0..{})",
                rows.len() + independent.is_some() as usize
            )),
        }
    }

    /// In initialization mode outputs follow the inputs and parameters set so far; in Model
    /// Exchange they also follow the time, the states and the inputs after initialization.
    #[inline(always)]
    fn refresh_outputs(&mut self, init_mode: bool) -> Status {
        if self.outputs_stale && (init_mode || self.me_refresh.is_some()) {
            self.recompute_outputs(init_mode)
        } else {
            Status::Ok
        }
    }

    /// The recomputation of [`Core::refresh_outputs`] (out of line).
    #[inline(never)]
    fn recompute_outputs(&mut self, init_mode: bool) -> Status {
        match self.me_refresh {
            Some(refresh) if !init_mode => {
                refresh(&mut self.model, self.time);
                self.outputs_stale = false;
                Status::Ok
            }
            _ => self.recompute_initial_outputs(),
        }
    }

    /// The initialization-mode part of [`Core::refresh_outputs`] (out of line: outputs are
    /// read far more often after initialization).
    #[inline(never)]
    fn recompute_initial_outputs(&mut self) -> Status {
        match self.model.validate(false) {
            Ok(()) => {
                let time = self.time;
                let ((), worst) = self.context_run(|m, ctx| m.initialize(time, ctx));
                self.outputs_stale = false;
                worst
            }
            Err(why) => {
                self.log(
                    Status::Warning,
                    Category::StatusWarning,
                    format_args!("outputs not computed yet, parameters inconsistent: {why}"),
                );
                Status::Warning
            }
        }
    }

    /// Read `vrs` into `values` (same length) with `read`; `init_mode`: the layer is in
    /// initialization mode (outputs are recomputed from the inputs set so far). `special`
    /// answers a value reference that is no row of this type (a layer's own variable, such as
    /// FMI 3.0's `time`), consulted only off the accepted path.
    #[inline(always)]
    pub fn get<T>(
        &mut self,
        sel: &TypeSel,
        init_mode: bool,
        vrs: &[u32],
        values: &mut [T],
        read: impl Fn(&Kind<M>, &mut M) -> T,
        special: impl Fn(&Self, u32) -> Option<T>,
    ) -> CoreResult {
        let status = if vrs.is_empty() {
            Status::Ok
        } else {
            self.refresh_outputs(init_mode)
        };
        for (vr, out) in vrs.iter().zip(values.iter_mut()) {
            match M::variables().get(*vr as usize) {
                Some(v) if sel.accepts & v.kind.base_type().bit() != 0 => {
                    *out = read(&v.kind, &mut self.model)
                }
                _ => match special(self, *vr) {
                    Some(x) => *out = x,
                    None => return Err(self.lookup_failed(*vr, sel, false)),
                },
            }
        }
        Ok(status)
    }

    /// Strings are handed to `out` one by one (the C layer keeps them alive).
    pub fn get_strings(
        &mut self,
        sel: &TypeSel,
        init_mode: bool,
        vrs: &[u32],
        mut out: impl FnMut(usize, &str),
    ) -> CoreResult {
        let status = if vrs.is_empty() {
            Status::Ok
        } else {
            self.refresh_outputs(init_mode)
        };
        for (i, vr) in vrs.iter().enumerate() {
            let v = self.lookup(*vr, sel, false)?;
            if let Kind::String { access, .. } = &v.kind {
                out(i, access(&mut self.model));
            }
        }
        Ok(status)
    }

    /// The common part of every set: value reference, type, causality/variability and value
    /// checks for all entries first; nothing is applied unless every entry passes.
    /// `initialized`: the layer has left initialization mode.
    #[inline(always)]
    pub fn set<T: Copy + fmt::Display>(
        &mut self,
        sel: &TypeSel,
        initialized: bool,
        vrs: &[u32],
        values: &[T],
        check_value: impl Fn(&Kind<M>, T) -> Result<(), String>,
        write: impl Fn(&Kind<M>, &mut M, T),
    ) -> CoreResult {
        let mut touches_parameter = false;
        for (vr, value) in vrs.iter().zip(values.iter()) {
            let v = self.lookup(*vr, sel, true)?;
            if let Err(why) = v.settable(initialized) {
                return Err(Refusal::error(format_args!("{} {why}", v.name)));
            }
            if let Err(why) = check_value(&v.kind, *value) {
                return Err(self.value_refused(v, &format!("{value}"), &why));
            }
            touches_parameter |= v.causality == Causality::Parameter;
        }
        if initialized && touches_parameter {
            // A tunable change after initialization must leave the parameters consistent.
            let backup = self.model.clone();
            for (vr, value) in vrs.iter().zip(values.iter()) {
                write(&M::variables()[*vr as usize].kind, &mut self.model, *value);
            }
            if let Err(why) = self.model.validate(true) {
                self.model = backup;
                return Err(Refusal::discard(format_args!(
                    "refused, the parameters would be inconsistent: {why}; nothing was set"
                )));
            }
        } else {
            for (vr, value) in vrs.iter().zip(values.iter()) {
                write(&M::variables()[*vr as usize].kind, &mut self.model, *value);
            }
        }
        if !vrs.is_empty() {
            self.outputs_stale = true;
        }
        Ok(Status::Ok)
    }

    /// Why a value was refused (out of line). A value outside a range is a Discard (nothing
    /// set); an enumeration code that is no item is an importer's programming error, not a
    /// value the model could not take: an Error, naming the value the variable keeps.
    #[cold]
    #[inline(never)]
    fn value_refused(&mut self, v: &Variable<M>, value: &str, why: &str) -> Refusal {
        let name = v.name;
        match &v.kind {
            Kind::Enumeration { access, .. } => {
                let kept = *access(&mut self.model);
                Refusal::error(format_args!(
                    "{name} = {value} refused: {why}; {name} keeps {kept}, nothing was set"
                ))
            }
            _ => Refusal::discard(format_args!(
                "{name} = {value} refused: {why}; nothing was set"
            )),
        }
    }

    /// `values[i]` is `Err` for bytes that are not UTF-8.
    pub fn set_strings(
        &mut self,
        sel: &TypeSel,
        initialized: bool,
        vrs: &[u32],
        values: &[Result<&str, &[u8]>],
    ) -> CoreResult {
        for (vr, value) in vrs.iter().zip(values.iter()) {
            let v = self.lookup(*vr, sel, true)?;
            if let Err(why) = v.settable(initialized) {
                return Err(Refusal::error(format_args!("{} {why}", v.name)));
            }
            if let Err(bytes) = value {
                let shown = String::from_utf8_lossy(bytes).into_owned();
                return Err(Refusal::discard(format_args!(
                    "{} = \"{shown}\" refused: not UTF-8; nothing was set",
                    v.name
                )));
            }
        }
        for (vr, value) in vrs.iter().zip(values.iter()) {
            if let (Kind::String { access, .. }, Ok(s)) =
                (&M::variables()[*vr as usize].kind, value)
            {
                let dst = access(&mut self.model);
                dst.clear();
                dst.push_str(s);
            }
        }
        if !vrs.is_empty() {
            self.outputs_stale = true;
        }
        Ok(Status::Ok)
    }

    // ----- stepping -------------------------------------------------------------------------

    /// One communication step from `tc` (which must continue the last one) of length `h`.
    /// A step the model cannot complete is a `Discard` refusal; the time stays at `tc`.
    pub fn do_step(&mut self, tc: f64, h: f64) -> CoreResult {
        if !h.is_finite() || h <= 0.0 {
            return Err(Refusal::error(format_args!(
                "communicationStepSize {h} must be finite and > 0"
            )));
        }
        let tolerance = 1e-9 * self.time.abs().max(1.0);
        if !tc.is_finite() || (tc - self.time).abs() > tolerance {
            let now = self.time;
            return Err(Refusal::error(format_args!(
                "currentCommunicationPoint {tc} does not continue the previous step, which ended at {now}"
            )));
        }
        if !(tc + h).is_finite() {
            return Err(Refusal::error(format_args!(
                "the step from {tc} with communicationStepSize {h} ends past the largest finite time"
            )));
        }
        let (outcome, worst) = self.context_run(|m, ctx| m.do_step(tc, h, ctx));
        match outcome {
            StepOutcome::Completed => {
                self.time = tc + h;
                self.last_successful_time = self.time;
                Ok(worst)
            }
            StepOutcome::Discard { message, terminate } => {
                Err(self.step_discarded(tc, h, &message, terminate))
            }
        }
    }

    /// The model could not complete the step from `tc` (out of line).
    #[cold]
    #[inline(never)]
    fn step_discarded(&mut self, tc: f64, h: f64, message: &str, terminate: bool) -> Refusal {
        self.time = tc;
        self.last_successful_time = tc;
        self.terminate_requested = terminate;
        Refusal::discard(format_args!(
            "step from t = {tc} with h = {h} discarded: {message}"
        ))
    }

    // ----- FMU state ------------------------------------------------------------------------

    /// The instance's state with the layer's `phase`, into `into` (reused) or a new snapshot.
    pub fn snapshot<P: LayerPhase>(
        &self,
        phase: P,
        into: Option<&mut Snapshot<M, P>>,
    ) -> Option<Snapshot<M, P>> {
        let snap = Snapshot {
            phase,
            outputs_stale: self.outputs_stale,
            terminate_requested: self.terminate_requested,
            model_exchange: self.is_model_exchange(),
            time: self.time,
            last_successful_time: self.last_successful_time,
            start_time: self.start_time,
            model: self.model.clone(),
        };
        match into {
            Some(slot) => {
                *slot = snap;
                None
            }
            None => Some(snap),
        }
    }

    /// Continue from `snap` (the layer restores its phase from `snap.phase`).
    pub fn restore<P: LayerPhase>(&mut self, snap: &Snapshot<M, P>) {
        self.outputs_stale = snap.outputs_stale;
        self.terminate_requested = snap.terminate_requested;
        self.time = snap.time;
        self.last_successful_time = snap.last_successful_time;
        self.start_time = snap.start_time;
        self.model.clone_from(&snap.model);
    }

    /// Refuse a snapshot taken from an instance of the other interface type.
    pub fn check_interface<P: LayerPhase>(&self, snap: &Snapshot<M, P>) -> CoreResult<()> {
        let (mine, theirs) = (self.is_model_exchange(), snap.model_exchange);
        if mine == theirs {
            Ok(())
        } else {
            let name = |me: bool| {
                if me {
                    "Model Exchange"
                } else {
                    "Co-Simulation"
                }
            };
            Err(Refusal::error(format_args!(
                "the FMU state was taken from a {} instance; this one is {}",
                name(theirs),
                name(mine)
            )))
        }
    }

    /// Decode serialized bytes of this model and layer; nothing is applied here.
    pub fn decode<P: LayerPhase>(&self, data: &[u8]) -> CoreResult<Snapshot<M, P>> {
        snapshot::decode::<M, P>(data).map_err(|why| Refusal::error(format_args!("refused: {why}")))
    }
}

// ----- Model Exchange ------------------------------------------------------------------------

impl<M: ModelExchange> Core<M> {
    /// The model and its outputs brought up to date (initialization mode: from the
    /// parameters and inputs set so far) before an ME evaluation.
    fn up_to_date(&mut self, init_mode: bool) -> Status {
        if init_mode {
            self.outputs_stale = true;
        }
        self.refresh_outputs(init_mode)
    }

    /// `SetTime`: the independent variable the importer's integrator is at.
    pub fn set_time(&mut self, time: f64) -> CoreResult {
        if !time.is_finite() {
            return Err(Refusal::error(format_args!("time {time} is not finite")));
        }
        self.time = time;
        self.last_successful_time = time;
        self.outputs_stale = true;
        Ok(Status::Ok)
    }

    /// `SetContinuousStates`: every value finite (else a Discard, nothing set: the
    /// integrator can retry with a smaller step).
    pub fn set_continuous_states(&mut self, x: &[f64]) -> CoreResult {
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            let (name, value) = (M::ME.states[i].0, x[i]);
            return Err(Refusal::discard(format_args!(
                "state {i} ({name}) = {value} refused: not a finite number; nothing was set"
            )));
        }
        self.model.set_continuous_states(x);
        self.outputs_stale = true;
        Ok(Status::Ok)
    }

    pub fn continuous_states(&mut self, init_mode: bool, x: &mut [f64]) -> CoreResult {
        let status = self.up_to_date(init_mode);
        self.model.continuous_states(x);
        Ok(status)
    }

    pub fn nominals(&mut self, out: &mut [f64]) -> CoreResult {
        self.model.nominals(out);
        Ok(Status::Ok)
    }

    /// The state derivatives; a non-finite one is a Discard (the values are still written).
    pub fn derivatives(&mut self, init_mode: bool, dx: &mut [f64]) -> CoreResult {
        let status = self.up_to_date(init_mode);
        self.model.derivatives(self.time, dx);
        match dx.iter().position(|v| !v.is_finite()) {
            None => Ok(status),
            Some(i) => Err(self.not_finite("derivative of state", i, M::ME.states[i].0, dx[i])),
        }
    }

    /// The event indicators; a non-finite one is a Discard (the values are still written).
    pub fn event_indicators(&mut self, init_mode: bool, z: &mut [f64]) -> CoreResult {
        let status = self.up_to_date(init_mode);
        self.model.event_indicators(self.time, z);
        match z.iter().position(|v| !v.is_finite()) {
            None => Ok(status),
            Some(i) => Err(self.not_finite("event indicator", i, M::ME.event_indicators[i], z[i])),
        }
    }

    #[cold]
    #[inline(never)]
    fn not_finite(&self, what: &str, i: usize, name: &str, value: f64) -> Refusal {
        let t = self.time;
        Refusal::discard(format_args!(
            "{what} {i} ({name}) is {value} at t = {t}: the states or inputs are out of range"
        ))
    }

    /// The discrete update of Event Mode at the current time.
    pub fn update_discrete_states(&mut self) -> (Status, EventUpdate) {
        let time = self.time;
        let (update, worst) = self.context_run(|m, ctx| m.update_discrete_states(time, ctx));
        self.outputs_stale = false;
        (worst, update)
    }
}

/// The value check of a Real set: finite and inside the variable's range.
pub fn check_real<M>(kind: &Kind<M>, x: f64) -> Result<(), String> {
    match kind {
        Kind::Real { min, max, .. } => {
            if !x.is_finite() {
                if min.is_finite() || max.is_finite() {
                    Err(format!("not a finite number (allowed: [{min}, {max}])"))
                } else {
                    Err("not a finite number".into())
                }
            } else if x < *min || x > *max {
                Err(format!("outside [{min}, {max}]"))
            } else {
                Ok(())
            }
        }
        _ => Err("not a Real".into()),
    }
}

/// The value check of an Integer or Enumeration set (`x` already converted to the table's
/// `i32`; `None`: the importer's value does not fit one).
pub fn check_integer<M>(kind: &Kind<M>, x: Option<i32>) -> Result<(), String> {
    match (kind, x) {
        (Kind::Integer { min, max, .. }, Some(x)) if x < *min || x > *max => {
            Err(format!("outside [{min}, {max}]"))
        }
        (Kind::Integer { min, max, .. }, None) => Err(format!("outside [{min}, {max}]")),
        (Kind::Enumeration { declared_type, .. }, x)
            if !x.is_some_and(|x| declared_type.contains(x)) =>
        {
            let items: Vec<String> = declared_type
                .items
                .iter()
                .map(|(n, v, _)| format!("{n}={v}"))
                .collect();
            Err(format!(
                "no item of {} (allowed: {})",
                declared_type.name,
                items.join(", ")
            ))
        }
        _ => Ok(()),
    }
}

/// For [`Core::get`]: the layer has no variables of its own.
#[inline(always)]
pub fn no_special<M: Model, T>(_: &Core<M>, _: u32) -> Option<T> {
    None
}

/// Read a Real row.
#[inline(always)]
pub fn read_real<M>(kind: &Kind<M>, m: &mut M) -> f64 {
    match kind {
        Kind::Real { access, .. } => *access(m),
        _ => f64::NAN, // unreachable: the type is checked by the lookup
    }
}

/// Read an Integer or Enumeration row.
#[inline(always)]
pub fn read_integer<M>(kind: &Kind<M>, m: &mut M) -> i32 {
    match kind {
        Kind::Integer { access, .. } | Kind::Enumeration { access, .. } => *access(m),
        _ => 0, // unreachable: the type is checked by the lookup
    }
}

/// Read a Boolean row.
#[inline(always)]
pub fn read_boolean<M>(kind: &Kind<M>, m: &mut M) -> bool {
    match kind {
        Kind::Boolean { access, .. } => *access(m),
        _ => false, // unreachable: the type is checked by the lookup
    }
}

/// Write a Real row.
#[inline(always)]
pub fn write_real<M>(kind: &Kind<M>, m: &mut M, x: f64) {
    if let Kind::Real { access, .. } = kind {
        *access(m) = x
    }
}

/// Write an Integer or Enumeration row.
#[inline(always)]
pub fn write_integer<M>(kind: &Kind<M>, m: &mut M, x: i32) {
    if let Kind::Integer { access, .. } | Kind::Enumeration { access, .. } = kind {
        *access(m) = x
    }
}

/// Write a Boolean row.
#[inline(always)]
pub fn write_boolean<M>(kind: &Kind<M>, m: &mut M, x: bool) {
    if let Kind::Boolean { access, .. } = kind {
        *access(m) = x
    }
}
