//! What `ClosedLoop.ssp`'s `SystemStructure.ssd` and parameter sets say, element by element,
//! where each SSP importer looks for it (fmu-build/src/ssp.rs; schema validity and the runs in
//! fmpy and libcosim are tests/python/test_distribution.py and test_ssp_libcosim.py).

use fmu_build::ssp::{
    self, CONTROLLER, Loop, ME_COMPONENT, ME_SYSTEM, PLANT, S2_PARAMETERS, STEP_SIZE, STOP_TIME,
};
use hoverload::core::Model;
use hoverload::core::variables::{Causality, Kind};
use hoverload::models::controller::AltitudeController;
use hoverload::models::plant::QuadrotorPlant;
use quick_xml::Reader;
use quick_xml::events::{BytesStart, Event};

/// One element: its qualified name, attributes and child elements.
#[derive(Debug)]
struct Node {
    name: String,
    attrs: Vec<(String, String)>,
    children: Vec<Node>,
}

impl Node {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    fn child_names(&self) -> Vec<&str> {
        self.children.iter().map(|c| c.name.as_str()).collect()
    }

    /// The only child called `name`.
    fn one(&self, name: &str) -> &Node {
        let found: Vec<&Node> = self.children.iter().filter(|c| c.name == name).collect();
        assert_eq!(found.len(), 1, "{} has {} {name}", self.name, found.len());
        found[0]
    }

    fn all(&self, name: &str) -> impl Iterator<Item = &Node> {
        self.children.iter().filter(move |c| c.name == name)
    }
}

fn node(e: &BytesStart) -> Node {
    Node {
        name: String::from_utf8(e.name().as_ref().to_vec()).unwrap(),
        attrs: e
            .attributes()
            .map(|a| {
                let a = a.expect("attribute");
                (
                    String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                    a.unescape_value().expect("value").into_owned(),
                )
            })
            .collect(),
        children: Vec::new(),
    }
}

/// The document's root element.
fn parse(xml: &str) -> Node {
    let mut reader = Reader::from_str(xml);
    let mut stack: Vec<Node> = Vec::new();
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) => stack.push(node(&e)),
            Event::Empty(e) => {
                let n = node(&e);
                stack.last_mut().expect("inside the root").children.push(n);
            }
            Event::End(_) => {
                let n = stack.pop().expect("balanced");
                match stack.last_mut() {
                    Some(parent) => parent.children.push(n),
                    None => return n,
                }
            }
            Event::Eof => panic!("no root element"),
            _ => {}
        }
    }
}

fn ssd_of(which: Loop) -> Node {
    let root = parse(&ssp::system_structure_of(which));
    assert_eq!(root.name, "ssd:SystemStructureDescription");
    assert_eq!(root.attr("version"), Some("1.0"));
    assert_eq!(root.attr("name"), Some(which.name()));
    root
}

/// Every `ssd:Component` below `system`, at any depth.
fn components(system: &Node) -> Vec<&Node> {
    let mut out = Vec::new();
    for e in &system.one("ssd:Elements").children {
        match e.name.as_str() {
            "ssd:Component" => out.push(e),
            "ssd:System" => out.extend(components(e)),
            other => panic!("unexpected element {other}"),
        }
    }
    out
}

/// The role (CONTROLLER or PLANT) of a component: its model.
fn role(component: &Node) -> &'static str {
    match component.attr("source") {
        Some("resources/AltitudeController.fmu") => CONTROLLER,
        Some("resources/QuadrotorPlant.fmu") => PLANT,
        other => panic!("unexpected source {other:?}"),
    }
}

/// (causality, is an Enumeration) of a variable of model `M`.
fn variable_of<M: Model>(name: &str) -> (Causality, bool) {
    let v = M::variables()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{} has no variable {name}", M::INFO.model_identifier));
    (v.causality, matches!(v.kind, Kind::Enumeration { .. }))
}

/// (causality, is an Enumeration) of a variable of `component`.
fn variable(component: &str, name: &str) -> (Causality, bool) {
    if component == CONTROLLER {
        variable_of::<AltitudeController>(name)
    } else {
        variable_of::<QuadrotorPlant>(name)
    }
}

#[test]
fn parameters_are_bound_on_each_component_after_its_connectors() {
    for which in Loop::ALL {
        bound_on_each_component(which);
    }
}

fn bound_on_each_component(which: Loop) {
    let root = ssd_of(which);
    let system = root.one("ssd:System");
    // Nothing bound at the system level (libcosim reads only component bindings).
    assert!(!system.child_names().contains(&"ssd:ParameterBindings"));
    let components = components(system);
    assert_eq!(components.len(), 2);
    let mut bound: Vec<(String, String, f64)> = Vec::new();
    for c in components {
        let name = c.attr("name").unwrap();
        let role = role(c);
        // SSP 1.0 order of a component's children: Connectors, then ParameterBindings.
        assert_eq!(
            c.child_names(),
            ["ssd:Connectors", "ssd:ParameterBindings"],
            "{name}"
        );
        // One parameter set per component.
        let bindings: Vec<&Node> = c
            .one("ssd:ParameterBindings")
            .all("ssd:ParameterBinding")
            .collect();
        assert_eq!(bindings.len(), 1, "{name}");
        let source = bindings[0].attr("source").unwrap();
        assert_eq!(source, ssp::parameter_set_path(role));
        assert_eq!(
            bindings[0].attr("type"),
            Some("application/x-ssp-parameter-set")
        );
        // No prefix: the set's names are the component's own variables.
        assert_eq!(bindings[0].attr("prefix"), None);
        let set = parse(&ssp::s2_parameter_set(role));
        assert_eq!(set.name, "ssv:ParameterSet");
        assert_eq!(set.attr("name"), Some("S2"));
        for p in set.one("ssv:Parameters").all("ssv:Parameter") {
            let var = p.attr("name").unwrap();
            assert!(!var.contains('.'), "{name}: {var} is not relative");
            let (causality, enumeration) = variable(role, var);
            // libcosim applies a binding to parameters and inputs only, and sees no
            // Enumeration variable at all.
            assert!(
                matches!(causality, Causality::Parameter | Causality::Input),
                "{name}.{var}"
            );
            assert!(!enumeration, "{name}.{var} is an Enumeration");
            let value: f64 = p.one("ssv:Real").attr("value").unwrap().parse().unwrap();
            bound.push((role.to_owned(), var.to_owned(), value));
        }
    }
    // Together the two sets are scenario S2, each value once.
    let mut expected: Vec<(String, String, f64)> = S2_PARAMETERS
        .iter()
        .map(|(c, n, v)| ((*c).to_owned(), (*n).to_owned(), *v))
        .collect();
    bound.sort_by(|a, b| (&a.0, &a.1).cmp(&(&b.0, &b.1)));
    expected.sort_by(|a, b| (&a.0, &a.1).cmp(&(&b.0, &b.1)));
    assert_eq!(bound, expected, "{which:?}");
    assert!(S2_PARAMETERS.iter().any(|(c, _, _)| *c == CONTROLLER));
    assert!(S2_PARAMETERS.iter().any(|(c, _, _)| *c == PLANT));
}

/// (start element, start connector, end element, end connector) of each `ssd:Connection`.
fn connections(system: &Node) -> Vec<(String, String, String, String)> {
    system
        .one("ssd:Connections")
        .all("ssd:Connection")
        .map(|c| {
            let get = |k: &str| c.attr(k).unwrap_or("").to_owned();
            (
                get("startElement"),
                get("startConnector"),
                get("endElement"),
                get("endConnector"),
            )
        })
        .collect()
}

/// (name, kind, type element, unit) of each connector of an element.
fn connector_list(element: &Node) -> Vec<(String, String, String, String)> {
    element
        .one("ssd:Connectors")
        .all("ssd:Connector")
        .map(|c| {
            assert_eq!(c.children.len(), 1);
            let ty = &c.children[0];
            (
                c.attr("name").unwrap().to_owned(),
                c.attr("kind").unwrap().to_owned(),
                ty.name.clone(),
                ty.attr("unit").unwrap_or("").to_owned(),
            )
        })
        .collect()
}

#[test]
fn me_loop_wires_the_plants_model_exchange_interface_in_a_cvode_subsystem() {
    let cs = ssd_of(Loop::CoSimulation);
    let me = ssd_of(Loop::ModelExchange);
    let (cs_system, me_system) = (cs.one("ssd:System"), me.one("ssd:System"));
    // The same loop at the top: the controller, then the plant (here a sub-system of that
    // name, its connectors those of the plant component of ClosedLoop), the same connections.
    assert_eq!(connections(me_system), connections(cs_system));
    let cs_plant = &cs_system.one("ssd:Elements").children[1];
    let elements = &me_system.one("ssd:Elements").children;
    assert_eq!(elements[0].attr("name"), Some(CONTROLLER));
    let sub = &elements[1];
    assert_eq!(sub.name, "ssd:System");
    assert_eq!(sub.attr("name"), Some(ME_SYSTEM));
    assert_eq!(connector_list(sub), connector_list(cs_plant));
    // SSP 1.0 order of a system's children.
    assert_eq!(
        sub.child_names(),
        [
            "ssd:Connectors",
            "ssd:Elements",
            "ssd:Connections",
            "ssd:Annotations"
        ]
    );
    let inner: Vec<&Node> = sub.one("ssd:Elements").all("ssd:Component").collect();
    assert_eq!(inner.len(), 1);
    let quadrotor = inner[0];
    assert_eq!(quadrotor.attr("name"), Some(ME_COMPONENT));
    assert_eq!(quadrotor.attr("source"), cs_plant.attr("source"));
    // SSP's choice of the FMU's interface; ClosedLoop leaves it to the importer.
    assert_eq!(quadrotor.attr("implementation"), Some("ModelExchange"));
    assert_eq!(cs_plant.attr("implementation"), None);
    assert_eq!(connector_list(quadrotor), connector_list(cs_plant));
    // Each connector passes through: inputs from the sub-system to the component, outputs back.
    let mut through = connections(sub);
    through.sort();
    let mut expected: Vec<(String, String, String, String)> = connector_list(cs_plant)
        .into_iter()
        .map(|(name, kind, _, _)| {
            if kind == "input" {
                (String::new(), name.clone(), ME_COMPONENT.to_owned(), name)
            } else {
                (ME_COMPONENT.to_owned(), name.clone(), String::new(), name)
            }
        })
        .collect();
    expected.sort();
    assert_eq!(through, expected);
    // OMSimulator: a strongly coupled system (its only home for Model Exchange FMUs), CVode,
    // steps no longer than the communication step.
    let annotations = sub.one("ssd:Annotations");
    assert_eq!(annotation_types(annotations), ["org.openmodelica"]);
    let solver = annotations.children[0]
        .one("oms:Annotations")
        .one("oms:SimulationInformation")
        .one("oms:VariableStepSolver");
    assert_eq!(solver.attr("description"), Some("cvode"));
    let max: f64 = solver.attr("maximumStepSize").unwrap().parse().unwrap();
    assert_eq!(max, STEP_SIZE);
    let rtol: f64 = solver.attr("relativeTolerance").unwrap().parse().unwrap();
    assert_eq!(rtol, ssp::ME_RELATIVE_TOLERANCE);
    for k in ["minimumStepSize", "initialStepSize"] {
        let v: f64 = solver.attr(k).unwrap().parse().unwrap();
        assert!(v > 0.0 && v <= STEP_SIZE, "{k}");
    }
}

/// The `ssc:Annotation` children of an `ssd:Annotations`, by type, in order.
fn annotation_types(annotations: &Node) -> Vec<&str> {
    assert!(
        annotations
            .children
            .iter()
            .all(|a| a.name == "ssc:Annotation"),
        "{annotations:?}"
    );
    annotations
        .children
        .iter()
        .map(|a| a.attr("type").unwrap())
        .collect()
}

#[test]
fn system_ends_with_omsimulators_master() {
    for which in Loop::ALL {
        system_master(which);
    }
}

fn system_master(which: Loop) {
    let root = ssd_of(which);
    let system = root.one("ssd:System");
    assert_eq!(
        system.child_names(),
        ["ssd:Elements", "ssd:Connections", "ssd:Annotations"]
    );
    let annotations = system.one("ssd:Annotations");
    assert_eq!(annotation_types(annotations), ["org.openmodelica"]);
    let master = annotations.children[0]
        .one("oms:Annotations")
        .one("oms:SimulationInformation")
        .one("oms:FixedStepMaster");
    assert_eq!(master.attr("description"), Some("oms-ma"));
    let step: f64 = master.attr("stepSize").unwrap().parse().unwrap();
    assert_eq!(step, STEP_SIZE);
}

#[test]
fn default_experiment_carries_omsimulators_then_libcosims_annotation() {
    for which in Loop::ALL {
        default_experiment(which);
    }
}

fn default_experiment(which: Loop) {
    let root = ssd_of(which);
    // SSP 1.0 order: System, Enumerations?, Units?, DefaultExperiment?, Annotations?.
    assert_eq!(
        root.child_names(),
        ["ssd:System", "ssd:Units", "ssd:DefaultExperiment"]
    );
    let experiment = root.one("ssd:DefaultExperiment");
    assert_eq!(experiment.attr("startTime"), Some("0"));
    let stop: f64 = experiment.attr("stopTime").unwrap().parse().unwrap();
    assert_eq!(stop, STOP_TIME);
    assert_eq!(experiment.child_names(), ["ssd:Annotations"]);
    let annotations = experiment.one("ssd:Annotations");
    // OMSimulator reads only the first ssc:Annotation of the default experiment: its own.
    assert_eq!(
        annotation_types(annotations),
        ["org.openmodelica", "com.opensimulationplatform"]
    );
    let info = annotations.children[0]
        .one("oms:Annotations")
        .one("oms:SimulationInformation");
    // What OMSimulator reads from it, each set to what it defaults to without the annotation
    // (an attribute left out would read as "" or 0: no result file, no buffer).
    let result_file = format!("{}_res.mat", which.name());
    assert_eq!(info.attr("resultFile"), Some(result_file.as_str()));
    assert_eq!(info.attr("loggingInterval"), Some("0"));
    assert_eq!(info.attr("bufferSize"), Some("10"));
    assert_eq!(info.attr("signalFilter"), None);
    let fixed = annotations.children[1]
        .one("osp:Algorithm")
        .one("osp:FixedStepAlgorithm");
    let step: f64 = fixed.attr("baseStepSize").unwrap().parse().unwrap();
    assert_eq!(step, STEP_SIZE);
}

#[test]
fn vendor_namespaces_are_declared() {
    for which in Loop::ALL {
        namespaces(which);
    }
}

fn namespaces(which: Loop) {
    let root = ssd_of(which);
    for (prefix, uri) in [
        (
            "xmlns:oms",
            "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
        ),
        (
            "xmlns:osp",
            "http://opensimulationplatform.com/SSP/OSPAnnotations",
        ),
    ] {
        assert_eq!(root.attr(prefix), Some(uri));
    }
}
