//! `target/fmu/ClosedLoop.ssp`: the closed loop of the two FMUs as an SSP 1.0 package
//! (System Structure and Parameterization): `SystemStructure.ssd` with both FMUs as
//! components, their connections, each component bound to its part of the parameter set of
//! scenario S2 (`resources/S2_controller.ssv`, `resources/S2_plant.ssv`), and the FMUs
//! themselves under `resources/`.
//!
//! `target/fmu/ClosedLoopME.ssp` ([`Loop::ModelExchange`]) is the same loop with the plant's
//! Model Exchange interface: the plant component (`implementation="ModelExchange"`, SSP's word
//! for which interface of the FMU to use) sits in a sub-system `plant` whose connectors stand for
//! its own, so the top-level connections are those of `ClosedLoop.ssp`; the sub-system carries
//! OMSimulator's `oms:VariableStepSolver description="cvode"`, which makes it a strongly coupled
//! system, the only place OMSimulator runs a Model Exchange FMU (it does not read
//! `implementation`).
//!
//! Where each importer looks (read in their sources, see README "The closed loop as SSP"):
//!
//! - The parameters are bound on each `ssd:Component` (its `ssd:ParameterBindings` after its
//!   `ssd:Connectors`, one parameter set per component, names relative to the component). OSP's
//!   libcosim applies only component bindings (a system-level binding is ignored: the vehicle sat
//!   on the ground); OMSimulator reads both forms.
//! - `ssd:System` ends with OMSimulator's vendor annotation (`ssc:Annotation
//!   type="org.openmodelica"`, `oms:FixedStepMaster description="oms-ma"` with the
//!   communication step): OMSimulator 3.0 takes the master of a system only from it.
//! - `ssd:DefaultExperiment` carries, in this order, OMSimulator's annotation
//!   (`oms:SimulationInformation` with the result file, logging interval and buffer size it would
//!   otherwise default to; without it OMSimulator warns "Wrong/deprecated content detected") and
//!   libcosim's (`com.opensimulationplatform`, `osp:FixedStepAlgorithm` with the base step).
//!   OMSimulator reads only the first `ssc:Annotation` of an `ssd:Annotations`, so its own comes
//!   first; libcosim goes through all of them by type.
//!
//! SSP 1.0 lets any tool put its own elements in an annotation (`xs:any`,
//! `processContents="lax"`), so other importers and the schema ignore them.
//!
//! The controller's reference `z_ref` is an input of the FMU; it is given its constant 5 m as a
//! start value through the parameter binding (SSP 1.0 allows bindings for inputs: "start values
//! of other variables ... causality = input"; libcosim accepts parameters and inputs), and it has
//! no connector, so no master overwrites it with an unconnected connector's value.

use crate::description::real;
use crate::package::{self, Entry};
use crate::units;
use crate::xml::{NONE, Xml};
use hoverload::core::Model;
use hoverload::core::variables::Kind;
use hoverload::models::controller::AltitudeController;
use hoverload::models::plant::QuadrotorPlant;

const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// OMSimulator's namespace for its annotations (as its own SSP export declares it).
const OMS: &str =
    "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";
/// OSP's namespace for libcosim's annotations (its `OSPAnnotations.xsd`).
const OSP: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";

/// The default experiment of the system [s]: S2's 60 s.
pub const STOP_TIME: f64 = 60.0;

/// The communication step of the system [s]: S2's (SPEC section 4), the FMUs' default.
pub const STEP_SIZE: f64 = 0.001;

/// Component names in the system.
pub const CONTROLLER: &str = "controller";
pub const PLANT: &str = "plant";

/// (from element, from connector, to element, to connector).
pub const CONNECTIONS: &[(&str, &str, &str, &str)] = &[
    (PLANT, "z", CONTROLLER, "z"),
    (PLANT, "vz", CONTROLLER, "vz"),
    (PLANT, "phi", CONTROLLER, "phi"),
    (PLANT, "theta", CONTROLLER, "theta"),
    (CONTROLLER, "thrust", PLANT, "thrust"),
];

/// Connectors of each component: the connected variables and the outputs worth recording.
const CONTROLLER_CONNECTORS: &[&str] = &[
    "z", "vz", "phi", "theta", "thrust", "m_hat", "d_hat", "s", "e",
];
const PLANT_CONNECTORS: &[&str] = &["thrust", "z", "vz", "az", "phi", "theta", "mass", "d"];

/// Scenario S2 (SPEC section 4): (component, variable, value). The controller's law is its
/// default (lrsmc) and is not bound (it is an Enumeration, which libcosim does not read).
pub const S2_PARAMETERS: &[(&str, &str, f64)] = &[
    (CONTROLLER, "z_ref", 5.0),
    (CONTROLLER, "m_hat_start", 2.0),
    (PLANT, "m_start", 2.0),
    (PLANT, "z_start", 5.0),
    (PLANT, "load_time_1", 20.0),
    (PLANT, "load_delta_1", 1.0),
    (PLANT, "load_time_2", 40.0),
    (PLANT, "load_delta_2", -0.5),
];

/// (kind, SSP type element, unit) of a variable of model `M`.
fn connector_of<M: Model>(name: &str) -> (&'static str, &'static str, &'static str) {
    let v = M::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{} has no variable {name}", M::INFO.model_identifier));
    let kind = v.causality.name();
    match &v.kind {
        Kind::Real { unit, .. } => (kind, "ssc:Real", unit),
        Kind::Integer { .. } => (kind, "ssc:Integer", ""),
        Kind::Boolean { .. } => (kind, "ssc:Boolean", ""),
        Kind::String { .. } => (kind, "ssc:String", ""),
        Kind::Enumeration { .. } => (kind, "ssc:Integer", ""),
    }
}

fn unit_of(component: &str, name: &str) -> &'static str {
    if component == CONTROLLER {
        connector_of::<AltitudeController>(name).2
    } else {
        connector_of::<QuadrotorPlant>(name).2
    }
}

fn units_element(x: &mut Xml, prefix: &str, used: &[&str]) {
    x.open(&format!("{prefix}:Units"), NONE);
    for unit in used {
        x.open("ssc:Unit", &[("name", unit)]);
        let mut attrs: Vec<(&str, String)> = Vec::new();
        if let Some(Some([kg, m, s, rad])) = units::lookup(unit) {
            for (k, e) in [("kg", kg), ("m", m), ("s", s), ("rad", rad)] {
                if e != 0 {
                    attrs.push((k, e.to_string()));
                }
            }
        }
        let attrs: Vec<(&str, &str)> = attrs.iter().map(|(k, v)| (*k, v.as_str())).collect();
        x.empty("ssc:BaseUnit", &attrs);
        x.close("ssc:Unit");
    }
    x.close(&format!("{prefix}:Units"));
}

/// `ssd:Connectors` with the variables `connectors` of model `M`.
fn connectors_element<M: Model>(x: &mut Xml, connectors: &[&str]) {
    x.open("ssd:Connectors", NONE);
    for c in connectors {
        let (kind, ty, unit) = connector_of::<M>(c);
        x.open("ssd:Connector", &[("name", *c), ("kind", kind)]);
        if unit.is_empty() {
            x.empty(ty, NONE);
        } else {
            x.empty(ty, &[("unit", unit)]);
        }
        x.close("ssd:Connector");
    }
    x.close("ssd:Connectors");
}

/// An `ssd:Component` of model `M` called `name`, bound to S2's set of `role` (CONTROLLER or
/// PLANT); `implementation`: SSP's choice of the FMU's interface (None: the importer's).
fn component<M: Model>(
    x: &mut Xml,
    name: &str,
    role: &str,
    connectors: &[&str],
    implementation: Option<&str>,
) {
    let source = format!("resources/{}.fmu", M::INFO.model_identifier);
    let mut attrs = vec![
        ("name", name),
        ("type", "application/x-fmu-sharedlibrary"),
        ("source", source.as_str()),
        ("description", M::INFO.model_name),
    ];
    if let Some(i) = implementation {
        attrs.push(("implementation", i));
    }
    x.open("ssd:Component", &attrs);
    connectors_element::<M>(x, connectors);
    x.open("ssd:ParameterBindings", NONE);
    x.empty(
        "ssd:ParameterBinding",
        &[
            ("type", "application/x-ssp-parameter-set"),
            ("source", &parameter_set_path(role)),
        ],
    );
    x.close("ssd:ParameterBindings");
    x.close("ssd:Component");
}

fn connections_element(x: &mut Xml, connections: &[(&str, &str, &str, &str)]) {
    x.open("ssd:Connections", NONE);
    for (a, ac, b, bc) in connections {
        // An empty element: the connector of the enclosing system (SSP 1.0).
        let mut attrs = Vec::new();
        if !a.is_empty() {
            attrs.push(("startElement", *a));
        }
        attrs.push(("startConnector", *ac));
        if !b.is_empty() {
            attrs.push(("endElement", *b));
        }
        attrs.push(("endConnector", *bc));
        x.empty("ssd:Connection", &attrs);
    }
    x.close("ssd:Connections");
}

/// Name of the parameter set of S2 for `component` in the archive.
pub fn parameter_set_path(component: &str) -> String {
    format!("resources/S2_{component}.ssv")
}

fn used_units(units: impl Iterator<Item = &'static str>) -> Vec<&'static str> {
    let mut used: Vec<&str> = Vec::new();
    for u in units.filter(|u| !u.is_empty()) {
        if !used.contains(&u) {
            used.push(u);
        }
    }
    used
}

/// OMSimulator's choice of master for the system: its fixed-step master `oms-ma` at
/// [`STEP_SIZE`], in `ssd:Annotations` (the last child of `ssd:System`).
fn oms_master_annotation(x: &mut Xml) {
    x.open("ssd:Annotations", NONE);
    x.open("ssc:Annotation", &[("type", "org.openmodelica")]);
    x.open("oms:Annotations", NONE);
    x.open("oms:SimulationInformation", NONE);
    x.empty(
        "oms:FixedStepMaster",
        &[("description", "oms-ma"), ("stepSize", &real(STEP_SIZE))],
    );
    x.close("oms:SimulationInformation");
    x.close("oms:Annotations");
    x.close("ssc:Annotation");
    x.close("ssd:Annotations");
}

/// The importers' settings of the default experiment, in `ssd:Annotations` (the only child of
/// `ssd:DefaultExperiment`): OMSimulator's first (it reads only the first `ssc:Annotation`), its
/// `oms:SimulationInformation` with the values OMSimulator itself defaults to (result file
/// `<model>_res.mat`, logging every step, buffer of 10 steps; no signal filter: inputs and outputs
/// are recorded), then libcosim's fixed-step algorithm at [`STEP_SIZE`].
fn default_experiment_annotations(x: &mut Xml, model: &str) {
    let result_file = format!("{model}_res.mat");
    x.open("ssd:Annotations", NONE);
    x.open("ssc:Annotation", &[("type", "org.openmodelica")]);
    x.open("oms:Annotations", NONE);
    x.empty(
        "oms:SimulationInformation",
        &[
            ("resultFile", result_file.as_str()),
            ("loggingInterval", "0"),
            ("bufferSize", "10"),
        ],
    );
    x.close("oms:Annotations");
    x.close("ssc:Annotation");
    x.open("ssc:Annotation", &[("type", "com.opensimulationplatform")]);
    x.open("osp:Algorithm", NONE);
    x.empty(
        "osp:FixedStepAlgorithm",
        &[("baseStepSize", &real(STEP_SIZE))],
    );
    x.close("osp:Algorithm");
    x.close("ssc:Annotation");
    x.close("ssd:Annotations");
}

/// The two closed loops the build ships as SSP.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Loop {
    /// `ClosedLoop.ssp`: both FMUs through their Co-Simulation interface.
    CoSimulation,
    /// `ClosedLoopME.ssp`: the controller (Co-Simulation) and the plant's Model Exchange
    /// interface, the plant in a strongly coupled sub-system [`ME_SYSTEM`] integrated by CVode.
    ModelExchange,
}

impl Loop {
    pub const ALL: [Loop; 2] = [Loop::CoSimulation, Loop::ModelExchange];

    /// The model (and top system) name.
    pub fn name(self) -> &'static str {
        match self {
            Loop::CoSimulation => "ClosedLoop",
            Loop::ModelExchange => "ClosedLoopME",
        }
    }

    /// The file under `target/fmu/`.
    pub fn file_name(self) -> String {
        format!("{}.ssp", self.name())
    }
}

/// `ClosedLoopME`: the sub-system holding the plant, whose connectors stand for the plant's to
/// the rest of the loop (so [`CONNECTIONS`] hold as they are), and the component in it.
pub const ME_SYSTEM: &str = PLANT;
pub const ME_COMPONENT: &str = "quadrotor";

/// OMSimulator's choice for the sub-system: strongly coupled (its Model Exchange FMUs), CVode
/// with this relative tolerance, steps up to the communication step.
pub const ME_RELATIVE_TOLERANCE: f64 = 1e-8;

/// The sub-system of `ClosedLoopME`: its connectors are the plant's, connected through to the
/// Model Exchange component; OMSimulator's `oms:VariableStepSolver` (CVode) last.
fn me_subsystem(x: &mut Xml) {
    x.open(
        "ssd:System",
        &[
            ("name", ME_SYSTEM),
            (
                "description",
                "QuadrotorPlant through its Model Exchange interface, integrated by the importer (CVode) between communication points",
            ),
        ],
    );
    connectors_element::<QuadrotorPlant>(x, PLANT_CONNECTORS);
    x.open("ssd:Elements", NONE);
    component::<QuadrotorPlant>(
        x,
        ME_COMPONENT,
        PLANT,
        PLANT_CONNECTORS,
        Some("ModelExchange"),
    );
    x.close("ssd:Elements");
    let through: Vec<(&str, &str, &str, &str)> = PLANT_CONNECTORS
        .iter()
        .map(|c| {
            if connector_of::<QuadrotorPlant>(c).0 == "input" {
                ("", *c, ME_COMPONENT, *c)
            } else {
                (ME_COMPONENT, *c, "", *c)
            }
        })
        .collect();
    connections_element(x, &through);
    x.open("ssd:Annotations", NONE);
    x.open("ssc:Annotation", &[("type", "org.openmodelica")]);
    x.open("oms:Annotations", NONE);
    x.open("oms:SimulationInformation", NONE);
    x.empty(
        "oms:VariableStepSolver",
        &[
            ("description", "cvode"),
            ("relativeTolerance", &real(ME_RELATIVE_TOLERANCE)),
            ("minimumStepSize", &real(1e-12)),
            ("maximumStepSize", &real(STEP_SIZE)),
            ("initialStepSize", &real(1e-6)),
        ],
    );
    x.close("oms:SimulationInformation");
    x.close("oms:Annotations");
    x.close("ssc:Annotation");
    x.close("ssd:Annotations");
    x.close("ssd:System");
}

/// `SystemStructure.ssd` of `ClosedLoop.ssp`.
pub fn system_structure() -> String {
    system_structure_of(Loop::CoSimulation)
}

/// `SystemStructure.ssd` of either loop.
pub fn system_structure_of(which: Loop) -> String {
    let mut x = Xml::new();
    let generation_tool = format!("Hoverload fmu-build {}", env!("CARGO_PKG_VERSION"));
    x.open(
        "ssd:SystemStructureDescription",
        &[
            ("xmlns:ssc", SSC),
            ("xmlns:ssd", SSD),
            ("xmlns:ssv", SSV),
            ("xmlns:oms", OMS),
            ("xmlns:osp", OSP),
            ("version", "1.0"),
            ("name", which.name()),
            ("generationTool", &generation_tool),
        ],
    );
    let description = match which {
        Loop::CoSimulation => {
            "Quadrotor altitude loop: AltitudeController (LR-SMC) closing the loop around QuadrotorPlant, parameterised for scenario S2 (hover at 5 m, +1 kg at 20 s, -0.5 kg at 40 s)"
        }
        Loop::ModelExchange => {
            "Quadrotor altitude loop: AltitudeController (LR-SMC, Co-Simulation) closing the loop around QuadrotorPlant as Model Exchange (in the sub-system plant, integrated by the importer), parameterised for scenario S2 (hover at 5 m, +1 kg at 20 s, -0.5 kg at 40 s)"
        }
    };
    x.open(
        "ssd:System",
        &[("name", which.name()), ("description", description)],
    );
    x.open("ssd:Elements", NONE);
    component::<AltitudeController>(&mut x, CONTROLLER, CONTROLLER, CONTROLLER_CONNECTORS, None);
    match which {
        Loop::CoSimulation => {
            component::<QuadrotorPlant>(&mut x, PLANT, PLANT, PLANT_CONNECTORS, None)
        }
        Loop::ModelExchange => me_subsystem(&mut x),
    }
    x.close("ssd:Elements");
    connections_element(&mut x, CONNECTIONS);
    oms_master_annotation(&mut x);
    x.close("ssd:System");
    let units = used_units(
        CONTROLLER_CONNECTORS
            .iter()
            .map(|c| unit_of(CONTROLLER, c))
            .chain(PLANT_CONNECTORS.iter().map(|c| unit_of(PLANT, c))),
    );
    units_element(&mut x, "ssd", &units);
    x.open(
        "ssd:DefaultExperiment",
        &[("startTime", "0"), ("stopTime", &real(STOP_TIME))],
    );
    default_experiment_annotations(&mut x, which.name());
    x.close("ssd:DefaultExperiment");
    x.close("ssd:SystemStructureDescription");
    x.finish()
}

/// `resources/S2_<component>.ssv`: the part of scenario S2's parameter set that `component`
/// takes, names relative to the component (SSP 1.0: a component's binding names its own
/// variables).
pub fn s2_parameter_set(component: &str) -> String {
    let mut x = Xml::new();
    x.open(
        "ssv:ParameterSet",
        &[
            ("xmlns:ssc", SSC),
            ("xmlns:ssv", SSV),
            ("version", "1.0"),
            ("name", "S2"),
        ],
    );
    let mine = || S2_PARAMETERS.iter().filter(|(c, _, _)| *c == component);
    x.open("ssv:Parameters", NONE);
    for (_, name, value) in mine() {
        let value = real(*value);
        x.open("ssv:Parameter", &[("name", *name)]);
        x.empty(
            "ssv:Real",
            &[
                ("value", value.as_str()),
                ("unit", unit_of(component, name)),
            ],
        );
        x.close("ssv:Parameter");
    }
    x.close("ssv:Parameters");
    let units = used_units(mine().map(|(c, n, _)| unit_of(c, n)));
    units_element(&mut x, "ssv", &units);
    x.close("ssv:ParameterSet");
    x.finish()
}

/// The SSP archive of `ClosedLoop.ssp` around the two FMU archives (reproducible like the FMUs).
pub fn archive(controller_fmu: Vec<u8>, plant_fmu: Vec<u8>) -> Result<Vec<u8>, String> {
    archive_of(Loop::CoSimulation, controller_fmu, plant_fmu)
}

/// The SSP archive of either loop (the same FMUs: the plant FMU carries both interfaces).
pub fn archive_of(
    which: Loop,
    controller_fmu: Vec<u8>,
    plant_fmu: Vec<u8>,
) -> Result<Vec<u8>, String> {
    package::archive(vec![
        Entry {
            path: "SystemStructure.ssd".into(),
            data: system_structure_of(which).into_bytes(),
            executable: false,
        },
        Entry {
            path: parameter_set_path(CONTROLLER),
            data: s2_parameter_set(CONTROLLER).into_bytes(),
            executable: false,
        },
        Entry {
            path: parameter_set_path(PLANT),
            data: s2_parameter_set(PLANT).into_bytes(),
            executable: false,
        },
        Entry {
            path: format!(
                "resources/{}.fmu",
                AltitudeController::INFO.model_identifier
            ),
            data: controller_fmu,
            executable: false,
        },
        Entry {
            path: format!("resources/{}.fmu", QuadrotorPlant::INFO.model_identifier),
            data: plant_fmu,
            executable: false,
        },
    ])
}
