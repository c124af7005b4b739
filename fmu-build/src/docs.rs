//! Writes `documentation/index.html`: the model's hand-written prose (`fmu-build/docs/<id>.html`)
//! followed by tables generated from the variable table, so the variable list cannot go stale.

use crate::description::real;
use crate::fmus::Fmi;
use hoverload::core::Model;
use hoverload::core::variables::{BaseType, Causality, Kind};

fn esc(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn start_text<M>(kind: &Kind<M>) -> String {
    match kind {
        Kind::Real { start, .. } => real(*start),
        Kind::Integer { start, .. } => start.to_string(),
        Kind::Enumeration {
            declared_type,
            start,
            ..
        } => {
            format!(
                "{} ({start})",
                declared_type.item_name(*start).unwrap_or("?")
            )
        }
        Kind::Boolean { start, .. } => start.to_string(),
        Kind::String { start, .. } => format!("\"{start}\""),
    }
}

fn range_text<M>(kind: &Kind<M>) -> String {
    match kind {
        Kind::Real { min, max, .. } if min.is_finite() || max.is_finite() => {
            let lo = if min.is_finite() {
                real(*min)
            } else {
                "-∞".into()
            };
            let hi = if max.is_finite() {
                real(*max)
            } else {
                "∞".into()
            };
            format!("[{lo}, {hi}]")
        }
        Kind::Integer { min, max, .. } => format!("[{min}, {max}]"),
        Kind::Enumeration { declared_type, .. } => declared_type
            .items
            .iter()
            .map(|(n, v, _)| format!("{n}={v}"))
            .collect::<Vec<_>>()
            .join(", "),
        _ => String::new(),
    }
}

/// The name of a base type in FMI version `fmi` (FMI 3.0 names the width).
fn type_name(fmi: Fmi, t: BaseType) -> &'static str {
    match (fmi, t) {
        (Fmi::V3, BaseType::Real) => "Float64",
        (Fmi::V3, BaseType::Integer) => "Int32",
        (_, t) => hoverload::fmi2::TYPE_NAMES[t as usize],
    }
}

fn unit_text<M>(kind: &Kind<M>) -> &'static str {
    match kind {
        Kind::Real { unit, .. } => unit,
        _ => "",
    }
}

/// The full page for model `M` as an FMU of version `fmi`, with its prose fragment.
pub fn index_html<M: Model>(fmi: Fmi, prose: &str) -> String {
    let info = M::INFO;
    let (token, prefix) = match fmi {
        Fmi::V2 => ("GUID", "fmi2"),
        Fmi::V3 => ("instantiation token", "fmi3"),
    };
    let mut h = String::new();
    h.push_str(&format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{id} — {fmi} Co-Simulation FMU</title>\n<style>\nbody {{ font-family: sans-serif; max-width: 60em; margin: 2em auto; line-height: 1.45; padding: 0 1em; }}\ntable {{ border-collapse: collapse; margin: 1em 0; }}\nth, td {{ border: 1px solid #bbb; padding: 0.25em 0.5em; vertical-align: top; text-align: left; }}\nth {{ background: #eee; }}\ncode, pre {{ background: #f4f4f4; }}\npre {{ padding: 0.5em; overflow-x: auto; }}\n</style>\n</head>\n<body>\n<h1>{id}</h1>\n<p>{desc}</p>\n<p>{fmi} Co-Simulation, {token} <code>{guid}</code>, version {ver}. Default experiment: {start} s to {stop} s, step {step} s.</p>\n",
        id = esc(info.model_identifier),
        fmi = fmi.name(),
        desc = esc(info.description),
        guid = esc(info.guid),
        ver = esc(info.version),
        start = real(info.default_experiment.start_time),
        stop = real(info.default_experiment.stop_time),
        step = real(info.default_experiment.step_size),
    ));
    match fmi {
        Fmi::V2 => h.push_str(prose),
        Fmi::V3 => {
            h.push_str(&fmi3_prose(prose));
            h.push_str(FMI3_SCOPE);
        }
    }
    for (title, causality) in [
        ("Inputs", Causality::Input),
        ("Outputs", Causality::Output),
        ("Parameters", Causality::Parameter),
    ] {
        let rows: Vec<_> = M::variables()
            .iter()
            .filter(|v| v.causality == causality)
            .collect();
        if rows.is_empty() {
            continue;
        }
        h.push_str(&format!(
            "<h2>{title}</h2>\n<table>\n<tr><th>name</th><th>vr</th><th>type</th><th>variability</th><th>unit</th><th>start</th><th>range / items</th><th>meaning</th></tr>\n"
        ));
        for v in rows {
            let ty = match &v.kind {
                Kind::Enumeration { declared_type, .. } => declared_type.name,
                k => type_name(fmi, k.base_type()),
            };
            let start = if matches!(causality, Causality::Output) {
                String::new()
            } else {
                start_text(&v.kind)
            };
            h.push_str(&format!(
                "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                esc(v.name),
                v.vr,
                esc(ty),
                v.variability.name(),
                esc(unit_text(&v.kind)),
                esc(&start),
                esc(&range_text(&v.kind)),
                esc(v.description)
            ));
        }
        h.push_str("</table>\n");
    }
    h.push_str(&format!("<h2>Robustness</h2>\n<p>Every function checks the instance pointer, the state machine of the standard and its arguments; a refused call returns <code>{prefix}Error</code> (or <code>{prefix}Discard</code> for a refused value, whose previous value is kept) and logs why, naming the function. Non-finite Real values and values outside a variable's range are refused with <code>{prefix}Discard</code> and a message naming the variable and its allowed range; an enumeration code that is no item of its type is refused with <code>{prefix}Error</code> and a message naming the variable and its allowed items, and the variable keeps its previous value. FMU states are copies of the model (in memory) or a versioned, checksummed byte format (serialized); foreign, truncated or corrupted bytes are refused. A panic inside the FMU is caught at the C boundary and answered with <code>{prefix}Fatal</code>.</p>\n"));
    h.push_str("</body>\n</html>\n");
    h
}

/// A model's prose (written with FMI 2.0's function names) in FMI 3.0's names: the functions
/// and statuses keep their names but for the prefix; FMI 2.0's `fmi2Terminated` status is
/// FMI 3.0's `terminateSimulation` output argument of `fmi3DoStep`.
pub fn fmi3_prose(prose: &str) -> String {
    prose
        .replace(
            "<code>fmi2Terminated</code> is true",
            "<code>fmi3DoStep</code> sets <code>terminateSimulation</code>",
        )
        .replace("fmi2", "fmi3")
}

/// What the FMI 3.0 FMUs offer of the standard and what not, and why (the capability flags
/// of `modelDescription.xml` say the same in machine-readable form).
const FMI3_SCOPE: &str = "<h2>FMI 3.0: what this FMU offers and what not</h2>
<p>Offered: Co-Simulation with variable communication step sizes (<code>canHandleVariableCommunicationStepSize</code>), FMU states in memory and serialized (<code>canGetAndSetFMUState</code>, <code>canSerializeFMUState</code>), any number of instances per process. The variables, value references, units, start values and ranges are those of the FMI 2.0 FMU; a Real is a <code>Float64</code>, an enumeration is set and got with <code>fmi3SetInt64</code>/<code>fmi3GetInt64</code>, and the independent variable <code>time</code> can be read. Every step gives the same values, bit for bit, as the FMI 2.0 FMU.</p>
<p>Not offered, each answered with <code>fmi3Error</code> and a log message naming the function:</p>
<ul>
<li><b>Model Exchange and Scheduled Execution</b> (<code>fmi3InstantiateModelExchange</code>, <code>fmi3InstantiateScheduledExecution</code> return NULL): the controller is a sampled-data law whose sample and hold is defined on communication steps (SPEC section 1), and the plant integrates its payload events exactly inside the step; neither is a set of continuous-time equations for an importer's solver, nor has partitions to schedule.</li>
<li><b>Event Mode</b> (<code>hasEventMode=\"false\"</code>, <code>fmi3EnterEventMode</code>, <code>fmi3UpdateDiscreteStates</code>) and <b>clocks</b>: the FMUs have no clocks and no event an importer must handle; the plant's payload events are at parameter times and resolved inside <code>fmi3DoStep</code>.</li>
<li><b>Configuration Mode</b> (<code>fmi3EnterConfigurationMode</code>): there are no structural parameters; every array is a scalar.</li>
<li><b>Intermediate update and early return</b> (<code>providesIntermediateUpdate</code>, <code>mightReturnEarlyFromDoStep</code> false): a step is short and atomic; <code>fmi3DoStep</code> sets <code>earlyReturn</code> to false and <code>lastSuccessfulTime</code> to the end of the step, or to its start when the step is refused.</li>
<li><b>Directional and adjoint derivatives, output derivatives</b>: the laws are not differentiated (<code>providesDirectionalDerivatives</code>, <code>providesAdjointDerivatives</code> false, <code>maxOutputDerivativeOrder=\"0\"</code>).</li>
<li><b>Types the tables do not use</b> (<code>Float32</code>, the 8/16/64-bit and unsigned integers, <code>Binary</code>, <code>Clock</code>): the get and set functions of these types refuse every value reference, since none has that type.</li>
</ul>
";

/// The variable table as Markdown, for the README block between
/// `<!-- variables:<id>:begin -->` and `<!-- variables:<id>:end -->`.
pub fn markdown_table<M: Model>() -> String {
    let mut t = String::from(
        "| name | causality | type | unit | start | meaning |\n|---|---|---|---|---|---|\n",
    );
    for v in M::variables() {
        let ty = match &v.kind {
            Kind::Enumeration { declared_type, .. } => declared_type.name,
            k => hoverload::fmi2::TYPE_NAMES[k.base_type() as usize],
        };
        let start = if v.causality == Causality::Output {
            String::new()
        } else {
            start_text(&v.kind)
        };
        t.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | {} |\n",
            v.name,
            v.causality.name(),
            ty,
            unit_text(&v.kind),
            start,
            v.description.replace('|', "\\|")
        ));
    }
    t
}

/// Replace the generated block of model `id` in `readme`; `None` if the markers are missing.
pub fn splice_readme(readme: &str, id: &str, table: &str) -> Option<String> {
    let begin = format!("<!-- variables:{id}:begin -->\n");
    let end = format!("<!-- variables:{id}:end -->");
    let b = readme.find(&begin)? + begin.len();
    let e = readme[b..].find(&end)? + b;
    Some(format!("{}{}{}", &readme[..b], table, &readme[e..]))
}

/// `html` with `sections` inserted just before `</body>`.
pub fn insert_before_body_end(html: &str, sections: &str) -> String {
    match html.rfind("</body>") {
        Some(i) => format!("{}{}{}", &html[..i], sections, &html[i..]),
        None => format!("{html}{sections}"),
    }
}
