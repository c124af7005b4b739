//! What `ClosedLoop.ssp`'s `SystemStructure.ssd` and parameter sets say, element by element,
//! where each SSP importer looks for it (fmu-build/src/ssp.rs; schema validity and the runs in
//! fmpy and libcosim are tests/python/test_distribution.py and test_ssp_libcosim.py).

use fmu_build::ssp::{self, CONTROLLER, PLANT, S2_PARAMETERS, STEP_SIZE, STOP_TIME};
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

fn ssd() -> Node {
    let root = parse(&ssp::system_structure());
    assert_eq!(root.name, "ssd:SystemStructureDescription");
    assert_eq!(root.attr("version"), Some("1.0"));
    root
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
    let root = ssd();
    let system = root.one("ssd:System");
    // Nothing bound at the system level (libcosim reads only component bindings).
    assert!(!system.child_names().contains(&"ssd:ParameterBindings"));
    let components: Vec<&Node> = system.one("ssd:Elements").all("ssd:Component").collect();
    assert_eq!(components.len(), 2);
    let mut bound: Vec<(String, String, f64)> = Vec::new();
    for c in components {
        let name = c.attr("name").unwrap();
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
        assert_eq!(source, ssp::parameter_set_path(name));
        assert_eq!(
            bindings[0].attr("type"),
            Some("application/x-ssp-parameter-set")
        );
        // No prefix: the set's names are the component's own variables.
        assert_eq!(bindings[0].attr("prefix"), None);
        let set = parse(&ssp::s2_parameter_set(name));
        assert_eq!(set.name, "ssv:ParameterSet");
        assert_eq!(set.attr("name"), Some("S2"));
        for p in set.one("ssv:Parameters").all("ssv:Parameter") {
            let var = p.attr("name").unwrap();
            assert!(!var.contains('.'), "{name}: {var} is not relative");
            let (causality, enumeration) = variable(name, var);
            // libcosim applies a binding to parameters and inputs only, and sees no
            // Enumeration variable at all.
            assert!(
                matches!(causality, Causality::Parameter | Causality::Input),
                "{name}.{var}"
            );
            assert!(!enumeration, "{name}.{var} is an Enumeration");
            let value: f64 = p.one("ssv:Real").attr("value").unwrap().parse().unwrap();
            bound.push((name.to_owned(), var.to_owned(), value));
        }
    }
    // Together the two sets are scenario S2, each value once.
    let mut expected: Vec<(String, String, f64)> = S2_PARAMETERS
        .iter()
        .map(|(c, n, v)| ((*c).to_owned(), (*n).to_owned(), *v))
        .collect();
    bound.sort_by(|a, b| (&a.0, &a.1).cmp(&(&b.0, &b.1)));
    expected.sort_by(|a, b| (&a.0, &a.1).cmp(&(&b.0, &b.1)));
    assert_eq!(bound, expected);
    assert!(S2_PARAMETERS.iter().any(|(c, _, _)| *c == CONTROLLER));
    assert!(S2_PARAMETERS.iter().any(|(c, _, _)| *c == PLANT));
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
    let root = ssd();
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
    let root = ssd();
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
    assert_eq!(info.attr("resultFile"), Some("ClosedLoop_res.mat"));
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
    let root = ssd();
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
