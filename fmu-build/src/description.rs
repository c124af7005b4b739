//! Writes `modelDescription.xml` from a model's variable table and [`ModelInfo`]: the one
//! place the XML is made. The committed copies in `modelDescription/` are its output.

use crate::units;
use hoverload::fmi2::model::ModelInfo;
use hoverload::fmi2::variables::{Causality, Kind, Variable};
use hoverload::fmi2::{Category, Model};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use std::io::Cursor;

/// Shortest decimal text that reads back as the same f64 (Rust's float formatting guarantees
/// the round trip); exponent form for very large and very small magnitudes.
pub fn real(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e7 || x.abs() < 1e-4) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

struct Xml {
    w: Writer<Cursor<Vec<u8>>>,
}

impl Xml {
    fn open(&mut self, name: &str, attrs: &[(&str, String)]) {
        let mut e = BytesStart::new(name);
        for (k, v) in attrs {
            e.push_attribute((*k, v.as_str()));
        }
        self.w
            .write_event(Event::Start(e))
            .expect("write to memory");
    }
    fn empty(&mut self, name: &str, attrs: &[(&str, String)]) {
        let mut e = BytesStart::new(name);
        for (k, v) in attrs {
            e.push_attribute((*k, v.as_str()));
        }
        self.w
            .write_event(Event::Empty(e))
            .expect("write to memory");
    }
    fn close(&mut self, name: &str) {
        self.w
            .write_event(Event::End(BytesEnd::new(name)))
            .expect("write to memory");
    }
}

fn s(x: &str) -> String {
    x.to_owned()
}

/// The units a table uses, in first-use order. Panics on a unit missing from [`units::UNITS`].
pub fn units_used<M: Model>() -> Vec<&'static str> {
    let mut used: Vec<&'static str> = Vec::new();
    for v in M::variables() {
        if let Kind::Real { unit, .. } = &v.kind {
            assert!(
                units::lookup(unit).is_some(),
                "{}: unit \"{unit}\" of {} is not in fmu-build/src/units.rs",
                M::INFO.model_identifier,
                v.name
            );
            if !used.contains(unit) {
                used.push(unit);
            }
        }
    }
    used
}

fn scalar_variable<M: Model>(x: &mut Xml, v: &Variable<M>) {
    let mut attrs = vec![
        ("name", s(v.name)),
        ("valueReference", v.vr.to_string()),
        ("description", s(v.description)),
        ("causality", s(v.causality.name())),
        ("variability", s(v.variability.name())),
    ];
    let has_start = !matches!(v.causality, Causality::Output | Causality::Local);
    if v.causality == Causality::Parameter {
        attrs.push(("initial", s("exact")));
    }
    x.open("ScalarVariable", &attrs);
    match &v.kind {
        Kind::Real {
            unit,
            start,
            min,
            max,
            ..
        } => {
            let mut a = vec![("unit", s(unit))];
            if min.is_finite() {
                a.push(("min", real(*min)));
            }
            if max.is_finite() {
                a.push(("max", real(*max)));
            }
            if has_start {
                a.push(("start", real(*start)));
            }
            x.empty("Real", &a);
        }
        Kind::Integer {
            start, min, max, ..
        } => {
            let mut a = vec![];
            if *min != i32::MIN {
                a.push(("min", min.to_string()));
            }
            if *max != i32::MAX {
                a.push(("max", max.to_string()));
            }
            if has_start {
                a.push(("start", start.to_string()));
            }
            x.empty("Integer", &a);
        }
        Kind::Enumeration {
            declared_type,
            start,
            ..
        } => {
            let mut a = vec![("declaredType", s(declared_type.name))];
            if has_start {
                a.push(("start", start.to_string()));
            }
            x.empty("Enumeration", &a);
        }
        Kind::Boolean { start, .. } => {
            let a = if has_start {
                vec![("start", s(if *start { "true" } else { "false" }))]
            } else {
                vec![]
            };
            x.empty("Boolean", &a);
        }
        Kind::String { start, .. } => {
            let a = if has_start {
                vec![("start", s(start))]
            } else {
                vec![]
            };
            x.empty("String", &a);
        }
    }
    x.close("ScalarVariable");
}

/// 1-based `index` of a variable in `<ModelVariables>`.
fn index_of<M: Model>(name: &str) -> usize {
    M::variables()
        .iter()
        .position(|v| v.name == name)
        .expect("dependency checked by check_table")
        + 1
}

/// `<Outputs>` and `<InitialUnknowns>`. In the layer, outputs change only in `fmi2DoStep` (and
/// follow the inputs in initialization mode), so after initialization no output depends directly
/// on an input set after the step: `<Outputs>` lists `dependencies=""` (no direct feedthrough, no
/// algebraic loop for a master), while `<InitialUnknowns>` lists the inputs each output is computed
/// from during initialization (`depends_on`) and every parameter.
fn unknowns<M: Model>(x: &mut Xml, element: &str, with_dependencies: bool) {
    let outputs: Vec<&Variable<M>> = M::variables()
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    if outputs.is_empty() {
        return; // never an empty element
    }
    x.open(element, &[]);
    for v in outputs {
        let mut deps: Vec<usize> = if with_dependencies {
            // In initialization mode the knowns are the inputs and the variables with
            // initial="exact" (every parameter here): an output follows its inputs and may
            // follow any parameter.
            v.depends_on
                .iter()
                .map(|d| index_of::<M>(d))
                .chain(
                    M::variables()
                        .iter()
                        .filter(|p| p.causality == Causality::Parameter)
                        .map(|p| p.vr as usize + 1),
                )
                .collect()
        } else {
            Vec::new()
        };
        deps.sort_unstable();
        let deps: Vec<String> = deps.iter().map(|d| d.to_string()).collect();
        x.empty(
            "Unknown",
            &[
                ("index", (v.vr as usize + 1).to_string()),
                ("dependencies", deps.join(" ")),
            ],
        );
    }
    x.close(element);
}

/// The complete `modelDescription.xml` of model `M`.
pub fn model_description<M: Model>() -> String {
    let problems = hoverload::fmi2::variables::check_table(M::variables());
    assert!(
        problems.is_empty(),
        "{}: variable table problems: {problems:?}",
        M::INFO.model_identifier
    );
    let info: &ModelInfo = &M::INFO;
    let mut x = Xml {
        w: Writer::new_with_indent(Cursor::new(Vec::new()), b' ', 2),
    };
    x.w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .expect("write");
    x.open(
        "fmiModelDescription",
        &[
            ("fmiVersion", s("2.0")),
            ("modelName", s(info.model_name)),
            ("guid", s(info.guid)),
            ("description", s(info.description)),
            ("author", s(info.author)),
            ("version", s(info.version)),
            (
                "generationTool",
                format!("Hoverload fmu-build {}", env!("CARGO_PKG_VERSION")),
            ),
            ("variableNamingConvention", s("flat")),
            ("numberOfEventIndicators", s("0")),
        ],
    );
    x.empty(
        "CoSimulation",
        &[
            ("modelIdentifier", s(info.model_identifier)),
            ("needsExecutionTool", s("false")),
            ("canHandleVariableCommunicationStepSize", s("true")),
            ("canInterpolateInputs", s("false")),
            ("maxOutputDerivativeOrder", s("0")),
            ("canRunAsynchronuously", s("false")),
            ("canBeInstantiatedOnlyOncePerProcess", s("false")),
            ("canNotUseMemoryManagementFunctions", s("true")),
            ("canGetAndSetFMUstate", s("true")),
            ("canSerializeFMUstate", s("true")),
            ("providesDirectionalDerivative", s("false")),
        ],
    );
    let used = units_used::<M>();
    if !used.is_empty() {
        x.open("UnitDefinitions", &[]);
        for unit in used {
            match units::lookup(unit).flatten() {
                Some([kg, m, sec, rad]) => {
                    x.open("Unit", &[("name", s(unit))]);
                    let mut a = vec![];
                    for (k, e) in [("kg", kg), ("m", m), ("s", sec), ("rad", rad)] {
                        if e != 0 {
                            a.push((k, e.to_string()));
                        }
                    }
                    if a.is_empty() {
                        a.push(("factor", s("1")));
                    }
                    x.empty("BaseUnit", &a);
                    x.close("Unit");
                }
                None => x.empty("Unit", &[("name", s(unit))]),
            }
        }
        x.close("UnitDefinitions");
    }
    if !M::enum_types().is_empty() {
        x.open("TypeDefinitions", &[]);
        for t in M::enum_types() {
            x.open(
                "SimpleType",
                &[("name", s(t.name)), ("description", s(t.description))],
            );
            x.open("Enumeration", &[]);
            for (name, value, description) in t.items {
                x.empty(
                    "Item",
                    &[
                        ("name", s(name)),
                        ("value", value.to_string()),
                        ("description", s(description)),
                    ],
                );
            }
            x.close("Enumeration");
            x.close("SimpleType");
        }
        x.close("TypeDefinitions");
    }
    x.open("LogCategories", &[]);
    for c in Category::ALL {
        x.empty(
            "Category",
            &[("name", s(c.name())), ("description", s(c.description()))],
        );
    }
    x.close("LogCategories");
    let de = info.default_experiment;
    x.empty(
        "DefaultExperiment",
        &[
            ("startTime", real(de.start_time)),
            ("stopTime", real(de.stop_time)),
            ("stepSize", real(de.step_size)),
        ],
    );
    x.open("ModelVariables", &[]);
    for v in M::variables() {
        scalar_variable(&mut x, v);
    }
    x.close("ModelVariables");
    x.open("ModelStructure", &[]);
    unknowns::<M>(&mut x, "Outputs", false);
    unknowns::<M>(&mut x, "InitialUnknowns", true);
    x.close("ModelStructure");
    x.close("fmiModelDescription");
    let mut out = String::from_utf8(x.w.into_inner().into_inner()).expect("UTF-8");
    out.push('\n');
    out
}
