//! The small safe trait a model implements to become an FMU.
#![forbid(unsafe_code)]

use crate::fmi2::snapshot::{StateReader, StateWriter};
use crate::fmi2::variables::{EnumType, Variable};
use crate::fmi2::{Category, Status};
use std::fmt;

/// `<DefaultExperiment>` of the model description.
#[derive(Debug, Clone, Copy)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// Facts about a model that are not variables: identity, documentation, default experiment.
#[derive(Debug, Clone, Copy)]
pub struct ModelInfo {
    /// `modelIdentifier`: the binary's name and the prefix of nothing (binary FMU, no prefix).
    pub model_identifier: &'static str,
    pub model_name: &'static str,
    /// The GUID: fixed, changed only when the interface (the variable table) changes.
    pub guid: &'static str,
    pub description: &'static str,
    pub author: &'static str,
    pub version: &'static str,
    pub default_experiment: DefaultExperiment,
}

/// What a model's step asks the layer to answer.
#[derive(Debug, Clone, PartialEq)]
pub enum StepOutcome {
    /// The step was taken; the model's time is now `t + h`.
    Completed,
    /// The step could not be completed (`fmi2Discard`, state `stepFailed`). `terminate` answers
    /// a later `fmi2GetBooleanStatus(fmi2Terminated)`.
    Discard { message: String, terminate: bool },
}

/// Lets a model report warnings and events while it initializes or steps. The layer decides
/// whether the message reaches the importer's logger (category filter) and raises the call's
/// status to `fmi2Warning` when a warning was reported.
pub struct StepContext<'a> {
    emit: &'a mut dyn FnMut(Status, Category, fmt::Arguments<'_>),
    worst: Status,
}

impl<'a> StepContext<'a> {
    pub fn new(emit: &'a mut dyn FnMut(Status, Category, fmt::Arguments<'_>)) -> Self {
        StepContext {
            emit,
            worst: Status::Ok,
        }
    }

    /// Report a warning: logged under `logStatusWarning`, and the call returns `fmi2Warning`.
    pub fn warn(&mut self, args: fmt::Arguments<'_>) {
        self.worst = self.worst.max(Status::Warning);
        (self.emit)(Status::Warning, Category::StatusWarning, args);
    }

    /// Report an event (logged under `logEvents`); the status is unchanged.
    pub fn event(&mut self, args: fmt::Arguments<'_>) {
        (self.emit)(Status::Ok, Category::Events, args);
    }

    /// The most severe status reported so far.
    pub fn worst(&self) -> Status {
        self.worst
    }
}

/// A model the FMI layer can export. Everything here is safe Rust; the layer provides the
/// state machine, the get/set rules, logging, FMU states and the C ABI.
pub trait Model: Clone + Default + Send + 'static {
    const INFO: ModelInfo;

    /// The variable table (value reference = row index).
    fn variables() -> &'static [Variable<Self>];

    /// Enumeration types referenced by the table.
    fn enum_types() -> &'static [&'static EnumType] {
        &[]
    }

    /// Cross-variable consistency of the parameters (single values are range-checked by the
    /// layer from the table). Checked at `fmi2ExitInitializationMode` (`initialized` false) and
    /// whenever a tunable parameter is changed after initialization (`initialized` true).
    fn validate(&self, initialized: bool) -> Result<(), String> {
        let _ = initialized;
        Ok(())
    }

    /// Set the internal states from the parameters and compute the outputs from the current
    /// inputs at `time`, advancing nothing. Called when leaving initialization mode and when
    /// outputs are read during it.
    fn initialize(&mut self, time: f64, ctx: &mut StepContext<'_>);

    /// One communication step from `time` to `time + h` (`h > 0`, finite).
    fn do_step(&mut self, time: f64, h: f64, ctx: &mut StepContext<'_>) -> StepOutcome;

    /// Write the internal state that is not a table variable (estimators, integrators, flags).
    fn write_hidden(&self, w: &mut StateWriter);

    /// Read what [`Model::write_hidden`] wrote.
    fn read_hidden(&mut self, r: &mut StateReader<'_>) -> Result<(), String>;

    /// A model with every variable at its start value.
    fn with_start_values() -> Self {
        let mut m = Self::default();
        for v in Self::variables() {
            v.apply_start(&mut m);
        }
        m
    }
}
