//! Writes the FMI 2.0 `modelDescription.xml` from a model's variable table and [`ModelInfo`],
//! and the parts both versions share (numbers, units, log categories, default experiment; the
//! FMI 3.0 description is [`crate::description3`]). The committed copies in
//! `modelDescription/` are their output.

use crate::fmus::Fmi;
use crate::units;
use crate::xml::{NONE, Xml};
use hoverload::core::model::ModelInfo;
use hoverload::core::variables::{Causality, Kind, Variable};
use hoverload::core::{Category, MeDescription, Model, ModelExchange};

/// Shortest decimal text that reads back as the same f64 (Rust's float formatting guarantees
/// the round trip); exponent form for very large and very small magnitudes.
pub fn real(x: f64) -> String {
    if x != 0.0 && (x.abs() >= 1e7 || x.abs() < 1e-4) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

fn s(x: &str) -> String {
    x.to_owned()
}

/// `generationTool` of every file fmu-build writes.
pub fn generation_tool() -> String {
    format!("Hoverload fmu-build {}", env!("CARGO_PKG_VERSION"))
}

/// `<UnitDefinitions>` with the SI base-unit exponents of each unit in `used` (FMI 2.0 and 3.0
/// write them alike); nothing when no unit is used.
pub fn unit_definitions(x: &mut Xml, used: &[&str]) {
    if used.is_empty() {
        return;
    }
    x.open("UnitDefinitions", NONE);
    for &unit in used {
        match units::lookup(unit).flatten() {
            Some([kg, m, sec, rad]) => {
                x.open("Unit", &[("name", unit)]);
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
            None => x.empty("Unit", &[("name", unit)]),
        }
    }
    x.close("UnitDefinitions");
}

/// `<LogCategories>`: every category the layer logs under, its description naming the status
/// of FMI version `fmi` (`fmi2Warning` / `fmi3Warning`).
pub fn log_categories(x: &mut Xml, fmi: Fmi) {
    x.open("LogCategories", NONE);
    for c in Category::ALL {
        let description = match fmi {
            Fmi::V2 => c.description("fmi2"),
            Fmi::V3 => c.description("fmi3"),
        };
        x.empty(
            "Category",
            &[("name", c.name()), ("description", &description)],
        );
    }
    x.close("LogCategories");
}

/// `<DefaultExperiment>` of the model.
pub fn default_experiment(x: &mut Xml, info: &ModelInfo) {
    let de = info.default_experiment;
    x.empty(
        "DefaultExperiment",
        &[
            ("startTime", real(de.start_time)),
            ("stopTime", real(de.stop_time)),
            ("stepSize", real(de.step_size)),
        ],
    );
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

/// What Model Exchange adds to a variable's type element: `derivative` (the 1-based index, FMI
/// 2.0, or the value reference, FMI 3.0, of the state a derivative belongs to, from `number`)
/// and `reinit` on the states an event may re-initialize.
pub fn me_attributes<M: Model>(
    me: Option<&MeDescription>,
    v: &Variable<M>,
    number: impl Fn(&str) -> String,
) -> Vec<(&'static str, String)> {
    let mut a = Vec::new();
    if let Some(me) = me {
        if let Some((state, _)) = me.states.iter().find(|(_, d)| *d == v.name) {
            a.push(("derivative", number(state)));
        }
        if me.reinit.contains(&v.name) {
            a.push(("reinit", s("true")));
        }
    }
    a
}

/// Every name of `me` is a Real variable of the table (a broken list is a bug of the model).
pub fn check_me<M: Model>(me: &MeDescription) {
    let names = me
        .states
        .iter()
        .flat_map(|(x, d)| [x, d])
        .chain(me.event_indicators)
        .chain(me.reinit);
    for name in names {
        assert!(
            M::variables()
                .iter()
                .any(|v| v.name == *name && matches!(v.kind, Kind::Real { .. })),
            "{}: Model Exchange names {name}, which is no Real variable of the table",
            M::INFO.model_identifier
        );
    }
}

fn scalar_variable<M: Model>(x: &mut Xml, v: &Variable<M>, me: Option<&MeDescription>) {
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
    let element = match v.kind {
        Kind::Enumeration { .. } => "Enumeration",
        _ => hoverload::fmi2::TYPE_NAMES[v.kind.base_type() as usize],
    };
    let mut typed = kind_attributes(&v.kind, has_start);
    typed.extend(me_attributes(me, v, |state| {
        index_of::<M>(state).to_string()
    }));
    x.empty(element, &typed);
    x.close("ScalarVariable");
}

/// The attributes a variable's type gives it, in both versions: `declaredType` of an
/// enumeration, `unit`, finite `min`/`max`, and `start` when `has_start` (a String's start
/// too, which FMI 3.0 writes as a child element instead).
pub fn kind_attributes<M>(kind: &Kind<M>, has_start: bool) -> Vec<(&'static str, String)> {
    let mut a = Vec::new();
    let start = match kind {
        Kind::Real {
            unit,
            start,
            min,
            max,
            ..
        } => {
            a.push(("unit", s(unit)));
            if min.is_finite() {
                a.push(("min", real(*min)));
            }
            if max.is_finite() {
                a.push(("max", real(*max)));
            }
            real(*start)
        }
        Kind::Integer {
            start, min, max, ..
        } => {
            if *min != i32::MIN {
                a.push(("min", min.to_string()));
            }
            if *max != i32::MAX {
                a.push(("max", max.to_string()));
            }
            start.to_string()
        }
        Kind::Enumeration {
            declared_type,
            start,
            ..
        } => {
            a.push(("declaredType", s(declared_type.name)));
            start.to_string()
        }
        Kind::Boolean { start, .. } => start.to_string(),
        Kind::String { start, .. } => s(start),
    };
    if has_start {
        a.push(("start", start));
    }
    a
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
///
/// With Model Exchange (`me`), the outputs follow the states and, for `az` and `d`, the inputs
/// directly, so `<Outputs>` and `<Derivatives>` give no `dependencies` (the unknown may depend
/// on every known), and `<InitialUnknowns>` also lists the states that are not outputs and
/// the state derivatives (computed from the inputs and parameters).
fn unknowns<M: Model>(
    x: &mut Xml,
    element: &str,
    with_dependencies: bool,
    me: Option<&MeDescription>,
) {
    let listed = |v: &Variable<M>| {
        v.causality == Causality::Output
            || (with_dependencies
                && me.is_some_and(|me| me.states.iter().any(|(s, d)| *s == v.name || *d == v.name)))
    };
    let outputs: Vec<&Variable<M>> = M::variables().iter().filter(|v| listed(v)).collect();
    if outputs.is_empty() {
        return; // never an empty element
    }
    x.open(element, NONE);
    for v in outputs {
        if me.is_some() && !with_dependencies {
            x.empty("Unknown", &[("index", (v.vr as usize + 1).to_string())]);
            continue;
        }
        // A Model Exchange state or derivative that is no output follows every input.
        let inputs: Vec<&str> = if v.causality == Causality::Output {
            v.depends_on.to_vec()
        } else {
            M::variables()
                .iter()
                .filter(|w| w.causality == Causality::Input)
                .map(|w| w.name)
                .collect()
        };
        let mut deps: Vec<usize> = if with_dependencies {
            // In initialization mode the knowns are the inputs and the variables with
            // initial="exact" (every parameter here): an output follows its inputs and may
            // follow any parameter.
            inputs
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

/// `<TypeDefinitions>` with every enumeration type of `M` (FMI 2.0: `<SimpleType>` with an
/// `<Enumeration>`; FMI 3.0: `<EnumerationType>`); nothing when there is none.
pub fn type_definitions<M: Model>(x: &mut Xml, fmi: Fmi) {
    if M::enum_types().is_empty() {
        return;
    }
    x.open("TypeDefinitions", NONE);
    for t in M::enum_types() {
        let outer = match fmi {
            Fmi::V2 => "SimpleType",
            Fmi::V3 => "EnumerationType",
        };
        x.open(outer, &[("name", t.name), ("description", t.description)]);
        if fmi == Fmi::V2 {
            x.open("Enumeration", NONE);
        }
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
        if fmi == Fmi::V2 {
            x.close("Enumeration");
        }
        x.close(outer);
    }
    x.close("TypeDefinitions");
}

/// The model's [`ModelInfo`], after checking its variable table (a broken table is a bug of
/// the model: the build stops with every problem named).
pub fn checked_info<M: Model>() -> &'static ModelInfo {
    let problems = hoverload::core::variables::check_table(M::variables());
    assert!(
        problems.is_empty(),
        "{}: variable table problems: {problems:?}",
        M::INFO.model_identifier
    );
    &M::INFO
}

/// The complete FMI 2.0 `modelDescription.xml` of model `M` (Co-Simulation).
pub fn model_description<M: Model>() -> String {
    model_description_with::<M>(None)
}

/// The complete FMI 2.0 `modelDescription.xml` of model `M` offered as Model Exchange beside
/// Co-Simulation.
pub fn model_description_me<M: ModelExchange>() -> String {
    check_me::<M>(&M::ME);
    model_description_with::<M>(Some(&M::ME))
}

fn model_description_with<M: Model>(me: Option<&MeDescription>) -> String {
    let info = checked_info::<M>();
    let mut x = Xml::new();
    x.open(
        "fmiModelDescription",
        &[
            ("fmiVersion", s("2.0")),
            ("modelName", s(info.model_name)),
            ("guid", s(info.guid)),
            ("description", s(info.description)),
            ("author", s(info.author)),
            ("version", s(info.version)),
            ("generationTool", generation_tool()),
            ("variableNamingConvention", s("flat")),
            (
                "numberOfEventIndicators",
                me.map_or(0, |me| me.event_indicators.len()).to_string(),
            ),
        ],
    );
    if me.is_some() {
        x.empty(
            "ModelExchange",
            &[("modelIdentifier", s(info.model_identifier))]
                .into_iter()
                .chain(hoverload::core::capabilities::fmi2_model_exchange())
                .collect::<Vec<_>>(),
        );
    }
    x.empty(
        "CoSimulation",
        // The flags are the layer's own (hoverload::core::capabilities), stated once.
        &[("modelIdentifier", s(info.model_identifier))]
            .into_iter()
            .chain(hoverload::core::capabilities::FMI2.attributes())
            .collect::<Vec<_>>(),
    );
    unit_definitions(&mut x, &units_used::<M>());
    type_definitions::<M>(&mut x, Fmi::V2);
    log_categories(&mut x, Fmi::V2);
    default_experiment(&mut x, info);
    x.open("ModelVariables", NONE);
    for v in M::variables() {
        scalar_variable(&mut x, v, me);
    }
    x.close("ModelVariables");
    x.open("ModelStructure", NONE);
    unknowns::<M>(&mut x, "Outputs", false, me);
    if let Some(me) = me {
        x.open("Derivatives", NONE);
        for (_, d) in me.states {
            x.empty("Unknown", &[("index", index_of::<M>(d).to_string())]);
        }
        x.close("Derivatives");
    }
    unknowns::<M>(&mut x, "InitialUnknowns", true, me);
    x.close("ModelStructure");
    x.close("fmiModelDescription");
    x.finish()
}
