//! The capability flags of the `<CoSimulation>` element, stated once per FMI version. The
//! description generator (`fmu-build`) writes them from here, and the layers' refusals of the
//! functions these FMUs do not offer quote them, so the XML and the binary cannot disagree.
//! The same flags hold for every model of this crate: what they describe is the layer.
#![forbid(unsafe_code)]

/// FMI 2.0 Co-Simulation capability flags (attribute order of the FMI 2.0 schema).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fmi2Capabilities {
    pub needs_execution_tool: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_run_asynchronuously: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

/// What the FMI 2.0 layer offers: any step size, FMU states in memory and as bytes; no input
/// interpolation, output derivatives, asynchronous steps or directional derivatives.
pub const FMI2: Fmi2Capabilities = Fmi2Capabilities {
    needs_execution_tool: false,
    can_handle_variable_communication_step_size: true,
    can_interpolate_inputs: false,
    max_output_derivative_order: 0,
    can_run_asynchronuously: false,
    can_be_instantiated_only_once_per_process: false,
    can_not_use_memory_management_functions: true,
    can_get_and_set_fmu_state: true,
    can_serialize_fmu_state: true,
    provides_directional_derivative: false,
};

impl Fmi2Capabilities {
    /// The `<CoSimulation>` attributes after `modelIdentifier`, as written in the XML.
    pub fn attributes(&self) -> Vec<(&'static str, String)> {
        vec![
            ("needsExecutionTool", self.needs_execution_tool.to_string()),
            (
                "canHandleVariableCommunicationStepSize",
                self.can_handle_variable_communication_step_size.to_string(),
            ),
            (
                "canInterpolateInputs",
                self.can_interpolate_inputs.to_string(),
            ),
            (
                "maxOutputDerivativeOrder",
                self.max_output_derivative_order.to_string(),
            ),
            (
                "canRunAsynchronuously",
                self.can_run_asynchronuously.to_string(),
            ),
            (
                "canBeInstantiatedOnlyOncePerProcess",
                self.can_be_instantiated_only_once_per_process.to_string(),
            ),
            (
                "canNotUseMemoryManagementFunctions",
                self.can_not_use_memory_management_functions.to_string(),
            ),
            (
                "canGetAndSetFMUstate",
                self.can_get_and_set_fmu_state.to_string(),
            ),
            (
                "canSerializeFMUstate",
                self.can_serialize_fmu_state.to_string(),
            ),
            (
                "providesDirectionalDerivative",
                self.provides_directional_derivative.to_string(),
            ),
        ]
    }
}

/// FMI 3.0 Co-Simulation capability flags (attribute order of the FMI 3.0 schema:
/// fmi3InterfaceType, then fmi3CoSimulation's own).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fmi3Capabilities {
    pub needs_execution_tool: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivatives: bool,
    pub provides_adjoint_derivatives: bool,
    pub provides_per_element_dependencies: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub max_output_derivative_order: u32,
    pub provides_intermediate_update: bool,
    pub might_return_early_from_do_step: bool,
    pub can_return_early_after_intermediate_update: bool,
    pub has_event_mode: bool,
    pub provides_evaluate_discrete_states: bool,
}

/// What the FMI 3.0 layer offers: Co-Simulation with any step size and FMU states in memory
/// and as bytes. No Event Mode (so no clocks and no `fmi3EvaluateDiscreteStates`), no
/// intermediate update, no early return, no derivatives of any kind; no Model Exchange and
/// no Scheduled Execution.
pub const FMI3: Fmi3Capabilities = Fmi3Capabilities {
    needs_execution_tool: false,
    can_be_instantiated_only_once_per_process: false,
    can_get_and_set_fmu_state: true,
    can_serialize_fmu_state: true,
    provides_directional_derivatives: false,
    provides_adjoint_derivatives: false,
    provides_per_element_dependencies: false,
    can_handle_variable_communication_step_size: true,
    max_output_derivative_order: 0,
    provides_intermediate_update: false,
    might_return_early_from_do_step: false,
    can_return_early_after_intermediate_update: false,
    has_event_mode: false,
    provides_evaluate_discrete_states: false,
};

impl Fmi3Capabilities {
    /// The `<CoSimulation>` attributes after `modelIdentifier`, as written in the XML.
    pub fn attributes(&self) -> Vec<(&'static str, String)> {
        vec![
            ("needsExecutionTool", self.needs_execution_tool.to_string()),
            (
                "canBeInstantiatedOnlyOncePerProcess",
                self.can_be_instantiated_only_once_per_process.to_string(),
            ),
            (
                "canGetAndSetFMUState",
                self.can_get_and_set_fmu_state.to_string(),
            ),
            (
                "canSerializeFMUState",
                self.can_serialize_fmu_state.to_string(),
            ),
            (
                "providesDirectionalDerivatives",
                self.provides_directional_derivatives.to_string(),
            ),
            (
                "providesAdjointDerivatives",
                self.provides_adjoint_derivatives.to_string(),
            ),
            (
                "providesPerElementDependencies",
                self.provides_per_element_dependencies.to_string(),
            ),
            (
                "canHandleVariableCommunicationStepSize",
                self.can_handle_variable_communication_step_size.to_string(),
            ),
            (
                "maxOutputDerivativeOrder",
                self.max_output_derivative_order.to_string(),
            ),
            (
                "providesIntermediateUpdate",
                self.provides_intermediate_update.to_string(),
            ),
            (
                "mightReturnEarlyFromDoStep",
                self.might_return_early_from_do_step.to_string(),
            ),
            (
                "canReturnEarlyAfterIntermediateUpdate",
                self.can_return_early_after_intermediate_update.to_string(),
            ),
            ("hasEventMode", self.has_event_mode.to_string()),
            (
                "providesEvaluateDiscreteStates",
                self.provides_evaluate_discrete_states.to_string(),
            ),
        ]
    }
}

/// The `<ModelExchange>` element of FMI 2.0 (for a model offered as Model Exchange too): the
/// importer need not call `fmi2CompletedIntegratorStep` (no step events), FMU states as in
/// Co-Simulation, no directional derivatives.
pub fn fmi2_model_exchange() -> Vec<(&'static str, String)> {
    vec![
        ("needsExecutionTool", FMI2.needs_execution_tool.to_string()),
        ("completedIntegratorStepNotNeeded", "true".into()),
        (
            "canBeInstantiatedOnlyOncePerProcess",
            FMI2.can_be_instantiated_only_once_per_process.to_string(),
        ),
        (
            "canNotUseMemoryManagementFunctions",
            FMI2.can_not_use_memory_management_functions.to_string(),
        ),
        (
            "canGetAndSetFMUstate",
            FMI2.can_get_and_set_fmu_state.to_string(),
        ),
        (
            "canSerializeFMUstate",
            FMI2.can_serialize_fmu_state.to_string(),
        ),
        (
            "providesDirectionalDerivative",
            FMI2.provides_directional_derivative.to_string(),
        ),
    ]
}

/// The `<ModelExchange>` element of FMI 3.0: the flags of [`FMI3`] both interfaces share
/// (fmi3InterfaceType), then `needsCompletedIntegratorStep` (false: no step events) and
/// `providesEvaluateDiscreteStates` (false).
pub fn fmi3_model_exchange() -> Vec<(&'static str, String)> {
    let mut a: Vec<(&'static str, String)> = FMI3.attributes().into_iter().take(7).collect();
    a.push(("needsCompletedIntegratorStep", "false".into()));
    a.push((
        "providesEvaluateDiscreteStates",
        FMI3.provides_evaluate_discrete_states.to_string(),
    ));
    a
}
