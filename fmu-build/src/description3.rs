//! Writes the FMI 3.0 `modelDescription.xml` from the same variable table and [`ModelInfo`] as
//! the FMI 2.0 one ([`crate::description`]): the same names, value references, units, start
//! values, ranges and descriptions, in FMI 3.0's form (FMI 3.0.2, section 2.4):
//!
//! * `Real` rows are `<Float64>`, `Integer` rows `<Int32>`, `Boolean` and `String` rows keep
//!   their names; enumerations are `<Enumeration declaredType=...>` of an `<EnumerationType>`
//!   (set and got with `fmi3SetInt64`/`fmi3GetInt64`).
//! * The GUID is the `instantiationToken`.
//! * One `causality="independent"` `<Float64>` variable, `time` [s], at the value reference
//!   after the table's last row ([`time_value_reference`]): FMI 3.0 allows leaving it implicit,
//!   but it can then not be read, and fmpy's validation requires exactly one.
//! * `<ModelStructure>` lists one `<Output>` per output and one `<InitialUnknown>` per output,
//!   with dependencies given by value references (FMI 2.0 uses 1-based indices): outputs change
//!   only in `fmi3DoStep`, so `<Output dependencies="">`; in Initialization Mode an output
//!   follows the inputs named in its row and any parameter.
//! * The `<CoSimulation>` capability flags say exactly what the layer does ([`capabilities`]).

use crate::description::{
    check_me, checked_info, default_experiment, generation_tool, kind_attributes, log_categories,
    me_attributes, type_definitions, unit_definitions, units_used,
};
use crate::fmus::Fmi;
use crate::xml::{NONE, Xml};
use hoverload::core::variables::{Causality, Kind, Variable};
use hoverload::core::{MeDescription, Model, ModelExchange};

/// The `<CoSimulation>` attributes come from the layer's own flags,
/// [`hoverload::core::capabilities::FMI3`] (stated once, also quoted by the layer's refusals),
/// every one written out (also where it equals the schema's default) so that a reader sees
/// what is and is not offered:
///
/// * offered: variable communication step sizes; FMU states, in memory and serialized;
/// * not offered: Event Mode (`hasEventMode`: there are no events or clocks to handle, every
///   event of the plant is resolved inside `fmi3DoStep`), intermediate updates and early return
///   (a step is short and atomic), directional and adjoint derivatives (the laws are not
///   differentiated), per-element dependencies (no arrays), output derivatives.
pub fn capabilities() -> Vec<(&'static str, String)> {
    hoverload::core::capabilities::FMI3.attributes()
}

/// The value reference of the independent variable `time`: the layer's, one past the table's
/// last row.
pub use hoverload::core::time_value_reference;

/// The value reference of table variable `name`.
fn vr_of<M: Model>(name: &str) -> u32 {
    M::variables()
        .iter()
        .find(|w| w.name == name)
        .expect("checked by check_me / check_table")
        .vr
}

fn variable<M: Model>(x: &mut Xml, v: &Variable<M>, me: Option<&MeDescription>) {
    let mut a: Vec<(&str, String)> = vec![
        ("name", v.name.into()),
        ("valueReference", v.vr.to_string()),
        ("description", v.description.into()),
        ("causality", v.causality.name().into()),
        ("variability", v.variability.name().into()),
    ];
    let has_start = !matches!(v.causality, Causality::Output | Causality::Local);
    match v.causality {
        Causality::Parameter | Causality::Input => a.push(("initial", "exact".into())),
        Causality::Output | Causality::Local => a.push(("initial", "calculated".into())),
    }
    let mut typed = kind_attributes(&v.kind, has_start);
    typed.extend(me_attributes(me, v, |state| vr_of::<M>(state).to_string()));
    let element = match &v.kind {
        Kind::Real { .. } => "Float64",
        Kind::Integer { .. } => "Int32",
        Kind::Enumeration { .. } => "Enumeration",
        Kind::Boolean { .. } => "Boolean",
        Kind::String { .. } => {
            // FMI 3.0: a String's start value is a child element.
            let start = typed
                .iter()
                .position(|(k, _)| *k == "start")
                .map(|i| typed.remove(i));
            a.extend(typed);
            x.open("String", &a);
            if let Some((_, value)) = start {
                x.empty("Start", &[("value", value)]);
            }
            x.close("String");
            return;
        }
    };
    a.extend(typed);
    x.empty(element, &a);
}

/// `<Output>` and `<InitialUnknown>` of every output (see the module comment); with Model
/// Exchange (`me`) the outputs give no `dependencies` (they follow the states and, for `az` and
/// `d`, the inputs directly), and `<ContinuousStateDerivative>`, the states and derivatives
/// among the `<InitialUnknown>`s and the `<EventIndicator>`s are added.
fn model_structure<M: Model>(x: &mut Xml, me: Option<&MeDescription>) {
    let table = M::variables();
    let outputs: Vec<&Variable<M>> = table
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    for v in &outputs {
        let mut a = vec![("valueReference", v.vr.to_string())];
        if me.is_none() {
            a.push(("dependencies", "".into()));
        }
        x.empty("Output", &a);
    }
    if let Some(me) = me {
        for (_, d) in me.states {
            x.empty(
                "ContinuousStateDerivative",
                &[("valueReference", vr_of::<M>(d).to_string())],
            );
        }
    }
    let initial: Vec<&Variable<M>> = table
        .iter()
        .filter(|v| {
            v.causality == Causality::Output
                || me.is_some_and(|me| me.states.iter().any(|(s, d)| *s == v.name || *d == v.name))
        })
        .collect();
    for v in &initial {
        // A Model Exchange state or derivative that is no output follows every input.
        let inputs: Vec<&str> = if v.causality == Causality::Output {
            v.depends_on.to_vec()
        } else {
            table
                .iter()
                .filter(|w| w.causality == Causality::Input)
                .map(|w| w.name)
                .collect()
        };
        let mut deps: Vec<u32> = inputs
            .iter()
            .map(|d| {
                table
                    .iter()
                    .find(|w| w.name == *d)
                    .expect("dependency checked by check_table")
                    .vr
            })
            .chain(
                table
                    .iter()
                    .filter(|p| p.causality == Causality::Parameter)
                    .map(|p| p.vr),
            )
            .collect();
        deps.sort_unstable();
        let deps: Vec<String> = deps.iter().map(u32::to_string).collect();
        x.empty(
            "InitialUnknown",
            &[
                ("valueReference", v.vr.to_string()),
                ("dependencies", deps.join(" ")),
            ],
        );
    }
    if let Some(me) = me {
        for z in me.event_indicators {
            x.empty(
                "EventIndicator",
                &[("valueReference", vr_of::<M>(z).to_string())],
            );
        }
    }
}

/// The complete FMI 3.0 `modelDescription.xml` of model `M` (Co-Simulation).
pub fn model_description<M: Model>() -> String {
    model_description_with::<M>(None)
}

/// The complete FMI 3.0 `modelDescription.xml` of model `M` offered as Model Exchange beside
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
            ("fmiVersion", "3.0".to_owned()),
            ("modelName", info.model_name.into()),
            ("instantiationToken", info.guid.into()),
            ("description", info.description.into()),
            ("author", info.author.into()),
            ("version", info.version.into()),
            ("generationTool", generation_tool()),
            ("variableNamingConvention", "flat".into()),
        ],
    );
    if me.is_some() {
        let mut a = vec![("modelIdentifier", info.model_identifier.to_owned())];
        a.extend(hoverload::core::capabilities::fmi3_model_exchange());
        x.empty("ModelExchange", &a);
    }
    let mut cs = vec![("modelIdentifier", info.model_identifier.to_owned())];
    cs.extend(capabilities());
    x.empty("CoSimulation", &cs);
    // `time` is in seconds, whether or not a row of the table is.
    let mut used = units_used::<M>();
    if !used.contains(&"s") {
        used.push("s");
    }
    unit_definitions(&mut x, &used);
    type_definitions::<M>(&mut x, Fmi::V3);
    log_categories(&mut x, Fmi::V3);
    default_experiment(&mut x, info);
    x.open("ModelVariables", NONE);
    x.empty(
        "Float64",
        &[
            ("name", "time".to_owned()),
            ("valueReference", time_value_reference::<M>().to_string()),
            (
                "description",
                "Simulation time (the independent variable)".into(),
            ),
            ("causality", "independent".into()),
            ("variability", "continuous".into()),
            ("unit", "s".into()),
        ],
    );
    for v in M::variables() {
        variable(&mut x, v, me);
    }
    x.close("ModelVariables");
    x.open("ModelStructure", NONE);
    model_structure::<M>(&mut x, me);
    x.close("ModelStructure");
    x.close("fmiModelDescription");
    x.finish()
}
