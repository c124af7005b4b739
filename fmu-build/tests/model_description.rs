//! The committed `modelDescription/*.xml` must be exactly what the variable tables generate,
//! and the generated XML must say what the standard and the SPEC require.

use fmu_build::fmus::Fmi;
use fmu_build::{commands, fmus};
use hoverload::core::Model;
use quick_xml::Reader;
use quick_xml::events::Event;

fn generated(id: &str) -> String {
    let f = fmus::all()
        .into_iter()
        .find(|f| f.id == id)
        .expect("shipped FMU");
    (f.model_description)()
}

#[test]
fn committed_descriptions_match_the_variable_tables() {
    let root = commands::root();
    for f in fmus::all() {
        if let Err(e) = commands::check_description(&root, &f) {
            panic!("{e}");
        }
    }
}

/// (element name, attributes) of every start or empty element, in document order.
fn elements(xml: &str) -> Vec<(String, Vec<(String, String)>)> {
    let mut reader = Reader::from_str(xml);
    let mut out = Vec::new();
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                let attrs = e
                    .attributes()
                    .map(|a| {
                        let a = a.expect("attribute");
                        (
                            String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                            a.unescape_value().expect("value").into_owned(),
                        )
                    })
                    .collect();
                out.push((name, attrs));
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

fn attr<'a>(attrs: &'a [(String, String)], key: &str) -> Option<&'a str> {
    attrs
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
}

#[test]
fn controller_description_has_the_spec_interface() {
    let xml = generated("AltitudeController");
    let els = elements(&xml);
    let root = &els[0];
    assert_eq!(root.0, "fmiModelDescription");
    assert_eq!(attr(&root.1, "fmiVersion"), Some("2.0"));
    let cs = els
        .iter()
        .find(|(n, _)| n == "CoSimulation")
        .expect("CoSimulation");
    for (k, v) in [
        ("modelIdentifier", "AltitudeController"),
        ("canHandleVariableCommunicationStepSize", "true"),
        ("canGetAndSetFMUstate", "true"),
        ("canSerializeFMUstate", "true"),
        ("providesDirectionalDerivative", "false"),
    ] {
        assert_eq!(attr(&cs.1, k), Some(v), "{k}");
    }
    let de = els
        .iter()
        .find(|(n, _)| n == "DefaultExperiment")
        .expect("DefaultExperiment");
    assert_eq!(attr(&de.1, "stepSize"), Some("0.001"));

    // Variables: names and causalities of SPEC section 3, every one with a description.
    let mut vars = Vec::new();
    for (i, (n, a)) in els.iter().enumerate() {
        if n == "ScalarVariable" {
            let ty = &els[i + 1];
            vars.push((
                attr(a, "name").unwrap().to_owned(),
                attr(a, "causality").unwrap().to_owned(),
                attr(a, "description").unwrap_or("").to_owned(),
                ty.0.clone(),
                attr(&ty.1, "unit").map(str::to_owned),
            ));
        }
    }
    let names = |c: &str| -> Vec<String> {
        vars.iter()
            .filter(|v| v.1 == c)
            .map(|v| v.0.clone())
            .collect()
    };
    assert_eq!(
        names("input"),
        ["z", "vz", "z_ref", "vz_ref", "az_ref", "phi", "theta"]
    );
    assert_eq!(
        names("output"),
        [
            "thrust",
            "m_hat",
            "d_hat",
            "s",
            "e",
            "saturated",
            "z_hat",
            "vz_hat"
        ]
    );
    let params = [
        "law",
        "a0",
        "b",
        "beta",
        "p",
        "q",
        "delta",
        "k1",
        "k2",
        "gamma1",
        "gamma2",
        "g",
        "m_hat_start",
        "d_hat_start",
        "m_hat_min",
        "m_hat_max",
        "derivative_form",
        "adaptation",
        "singularity_floor",
        "beta_st",
        "k3",
        "k4",
        "m_nominal",
        "thrust_min",
        "thrust_max",
        "cos_tilt_min",
        "anti_windup",
        "regressor",
        "observer",
        "sigma_z",
        "sigma_vz",
        "q_accel",
        "q_bias",
    ];
    let mut got = names("parameter");
    got.sort();
    let mut want: Vec<String> = params.iter().map(|s| s.to_string()).collect();
    want.sort();
    assert_eq!(got, want);
    for v in &vars {
        assert!(!v.2.trim().is_empty(), "{} has no description", v.0);
        if v.3 == "Real" {
            assert!(v.4.is_some(), "{} has no unit", v.0);
        }
    }
    for e in [
        "law",
        "derivative_form",
        "adaptation",
        "anti_windup",
        "regressor",
        "observer",
    ] {
        assert_eq!(
            vars.iter().find(|v| v.0 == e).unwrap().3,
            "Enumeration",
            "{e}"
        );
    }

    // Every unit used is defined.
    let defined: Vec<&str> = els
        .iter()
        .filter(|(n, _)| n == "Unit")
        .filter_map(|(_, a)| attr(a, "name"))
        .collect();
    for v in &vars {
        if let Some(u) = &v.4 {
            assert!(
                defined.contains(&u.as_str()),
                "unit {u} of {} not defined",
                v.0
            );
        }
    }

    // ModelStructure: Outputs and InitialUnknowns list exactly the outputs (indices 8..=13, and
    // the v3 z_hat, vz_hat after the parameters: 47, 48).
    let structure_start = els.iter().position(|(n, _)| n == "ModelStructure").unwrap();
    let mut section = "";
    let (mut outputs, mut initial) = (Vec::new(), Vec::new());
    for (n, a) in &els[structure_start + 1..] {
        match n.as_str() {
            "Outputs" | "InitialUnknowns" => section = if n == "Outputs" { "o" } else { "i" },
            "Unknown" => {
                let idx: usize = attr(a, "index").unwrap().parse().unwrap();
                if section == "o" {
                    outputs.push(idx)
                } else {
                    initial.push(idx)
                }
            }
            _ => {}
        }
    }
    assert_eq!(outputs, [8, 9, 10, 11, 12, 13, 47, 48]);
    assert_eq!(initial, [8, 9, 10, 11, 12, 13, 47, 48]);
    // In initialization mode thrust depends on all seven inputs, e on z and z_ref only, m_hat on
    // no input, z_hat on z and vz_hat on vz (the observer's x = (z, vz, 0) there; each also on
    // the parameters, indices 14..=46); after it (Outputs) nothing depends directly on an input
    // (sample and hold).
    let deps = |section: &str, idx: &str| -> String {
        let start = els.iter().position(|(n, _)| n == section).unwrap();
        els[start..]
            .iter()
            .find(|(n, a)| n == "Unknown" && attr(a, "index") == Some(idx))
            .and_then(|(_, a)| attr(a, "dependencies"))
            .unwrap()
            .to_owned()
    };
    let params: Vec<String> = (14..=46).map(|i| i.to_string()).collect();
    let with_params = |inputs: &str| {
        let mut v: Vec<String> = inputs.split_whitespace().map(str::to_owned).collect();
        v.extend(params.iter().cloned());
        v.join(" ")
    };
    assert_eq!(deps("InitialUnknowns", "8"), with_params("1 2 3 4 5 6 7"));
    assert_eq!(deps("InitialUnknowns", "12"), with_params("1 3"));
    assert_eq!(deps("InitialUnknowns", "9"), with_params(""));
    assert_eq!(deps("InitialUnknowns", "47"), with_params("1"));
    assert_eq!(deps("InitialUnknowns", "48"), with_params("2"));
    for idx in ["8", "9", "10", "11", "12", "13", "47", "48"] {
        assert_eq!(
            deps("Outputs", idx),
            "",
            "output {idx} has no direct feedthrough"
        );
    }
    // Never an empty container element.
    assert!(
        !xml.contains("<Outputs/>")
            && !xml.contains("<InitialUnknowns/>")
            && !xml.contains("<ModelVariables/>")
    );
}

#[test]
fn readme_variable_tables_match_the_variable_tables() {
    let root = commands::root();
    let committed = std::fs::read_to_string(root.join("README.md")).unwrap();
    let generated = commands::readme_with_tables(&root).unwrap();
    assert!(
        committed == generated,
        "README.md variable tables are stale: run `cargo fmu describe`"
    );
}

// ----- FMI 3.0 ---------------------------------------------------------------------------------

fn generated3(id: &str) -> String {
    let f = fmus::of(Fmi::V3)
        .into_iter()
        .find(|f| f.id == id)
        .expect("shipped FMU");
    (f.model_description)()
}

#[test]
fn committed_fmi3_descriptions_match_the_variable_tables() {
    let root = commands::root();
    for f in fmus::of(Fmi::V3) {
        assert!(
            commands::committed_description_path(&root, Fmi::V3, f.id)
                .ends_with(format!("modelDescription/fmi3/{}.xml", f.id))
        );
        if let Err(e) = commands::check_description(&root, &f) {
            panic!("{e}");
        }
    }
}

/// (name, attributes of the variable element, element name) of a model variable.
type Var = (String, Vec<(String, String)>, String);

/// Every model variable of an FMI 2.0 description (attributes of ScalarVariable and its type).
fn fmi2_variables(xml: &str) -> Vec<Var> {
    let els = elements(xml);
    els.iter()
        .enumerate()
        .filter(|(_, (n, _))| n == "ScalarVariable")
        .map(|(i, (_, a))| {
            let (ty, ta) = &els[i + 1];
            let mut all = a.clone();
            all.extend(ta.iter().cloned());
            (attr(a, "name").unwrap().to_owned(), all, ty.clone())
        })
        .collect()
}

/// Every model variable of an FMI 3.0 description.
fn fmi3_variables(xml: &str) -> Vec<Var> {
    let els = elements(xml);
    let start = els.iter().position(|(n, _)| n == "ModelVariables").unwrap();
    let end = els.iter().position(|(n, _)| n == "ModelStructure").unwrap();
    els[start + 1..end]
        .iter()
        .filter(|(n, _)| n != "Start")
        .map(|(n, a)| (attr(a, "name").unwrap().to_owned(), a.clone(), n.clone()))
        .collect()
}

#[test]
fn fmi3_descriptions_say_what_the_fmi2_descriptions_say() {
    for f in fmus::all() {
        let v2 = fmi2_variables(&(f.model_description)());
        let xml3 = generated3(f.id);
        let v3 = fmi3_variables(&xml3);
        // The table's variables plus `time`, in the same order.
        assert_eq!(v3.len(), v2.len() + 1, "{}", f.id);
        assert_eq!(v3[0].0, "time");
        let time = &v3[0].1;
        assert_eq!(attr(time, "causality"), Some("independent"));
        assert_eq!(attr(time, "variability"), Some("continuous"));
        assert_eq!(attr(time, "unit"), Some("s"));
        assert_eq!(
            attr(time, "start"),
            None,
            "an independent variable has no start"
        );
        assert_eq!(
            attr(time, "valueReference"),
            Some(v2.len().to_string().as_str()),
            "time follows the table's last value reference"
        );
        for ((n2, a2, ty2), (n3, a3, ty3)) in v2.iter().zip(&v3[1..]) {
            assert_eq!(n2, n3, "{}", f.id);
            let ty = match ty2.as_str() {
                "Real" => "Float64",
                "Integer" => "Int32",
                other => other,
            };
            assert_eq!(ty3, ty, "{}: {n3}", f.id);
            for key in [
                "valueReference",
                "description",
                "causality",
                "variability",
                "unit",
                "min",
                "max",
                "declaredType",
            ] {
                assert_eq!(attr(a2, key), attr(a3, key), "{}: {n3}.{key}", f.id);
            }
            // FMI 2.0 writes Boolean starts as "true"/"false" too; Real starts with the same
            // shortest round-trip text.
            assert_eq!(attr(a2, "start"), attr(a3, "start"), "{}: {n3}.start", f.id);
            let initial = match attr(a2, "causality").unwrap() {
                "output" | "local" => "calculated",
                _ => "exact",
            };
            assert_eq!(attr(a3, "initial"), Some(initial), "{}: {n3}.initial", f.id);
        }
    }
}

#[test]
fn fmi3_controller_description_has_the_standard_form() {
    let xml = generated3("AltitudeController");
    let els = elements(&xml);
    let root = &els[0].1;
    assert_eq!(els[0].0, "fmiModelDescription");
    assert_eq!(attr(root, "fmiVersion"), Some("3.0"));
    assert_eq!(
        attr(root, "instantiationToken"),
        Some(hoverload::models::controller::AltitudeController::INFO.guid)
    );
    assert_eq!(attr(root, "guid"), None);
    // Exactly one interface: Co-Simulation, with the flags of what the layer does.
    assert!(
        !els.iter()
            .any(|(n, _)| n == "ModelExchange" || n == "ScheduledExecution")
    );
    let cs = &els.iter().find(|(n, _)| n == "CoSimulation").unwrap().1;
    for (k, v) in [
        ("modelIdentifier", "AltitudeController"),
        ("canHandleVariableCommunicationStepSize", "true"),
        ("canGetAndSetFMUState", "true"),
        ("canSerializeFMUState", "true"),
        ("hasEventMode", "false"),
        ("providesIntermediateUpdate", "false"),
        ("mightReturnEarlyFromDoStep", "false"),
        ("providesDirectionalDerivatives", "false"),
        ("providesAdjointDerivatives", "false"),
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
    ] {
        assert_eq!(attr(cs, k), Some(v), "{k}");
    }
    // FMI 2.0 spelling must not leak in (FMUstate, not FMUState, is FMI 2.0's).
    assert!(
        !xml.contains("FMUstate") && !xml.contains("fmi2"),
        "FMI 2.0 words in:\n{xml}"
    );
    // Enumeration types are EnumerationType with the SPEC's items.
    let items = |ty: &str| -> Vec<(String, String)> {
        let start = els
            .iter()
            .position(|(n, a)| n == "EnumerationType" && attr(a, "name") == Some(ty))
            .unwrap_or_else(|| panic!("no EnumerationType {ty}"));
        els[start + 1..]
            .iter()
            .take_while(|(n, _)| n == "Item")
            .map(|(_, a)| {
                (
                    attr(a, "name").unwrap().to_owned(),
                    attr(a, "value").unwrap().to_owned(),
                )
            })
            .collect()
    };
    let pairs = |v: &[(&str, &str)]| -> Vec<(String, String)> {
        v.iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect()
    };
    assert_eq!(items("Law"), pairs(&[("lrsmc", "1"), ("stsmc", "2")]));
    assert_eq!(
        items("Adaptation"),
        pairs(&[("boundary_layer", "1"), ("always", "2"), ("off", "3")])
    );
    // ModelStructure by value reference: the outputs (vr 7..=12, and z_hat, vz_hat at 46, 47) with
    // no direct feedthrough, and in Initialization Mode thrust on all seven inputs (vr 0..=6), e on
    // z and z_ref, each also on every parameter (vr 13..=45: SPEC 3's 33, v2's anti_windup and
    // regressor, then v3's observer, sigma_z, sigma_vz, q_accel, q_bias).
    let unknowns = |element: &str| -> Vec<(String, String)> {
        els.iter()
            .filter(|(n, _)| n == element)
            .map(|(_, a)| {
                (
                    attr(a, "valueReference").unwrap().to_owned(),
                    attr(a, "dependencies").unwrap().to_owned(),
                )
            })
            .collect()
    };
    let outputs = unknowns("Output");
    assert_eq!(
        outputs.iter().map(|o| o.0.as_str()).collect::<Vec<_>>(),
        ["7", "8", "9", "10", "11", "12", "46", "47"]
    );
    assert!(outputs.iter().all(|o| o.1.is_empty()));
    let initial = unknowns("InitialUnknown");
    let params: Vec<String> = (13..=45).map(|i| i.to_string()).collect();
    let with_params = |inputs: &[u32]| {
        let mut v: Vec<String> = inputs.iter().map(u32::to_string).collect();
        v.extend(params.iter().cloned());
        v.join(" ")
    };
    assert_eq!(initial.len(), 8);
    assert_eq!(initial[6], ("46".into(), with_params(&[0])));
    assert_eq!(initial[7], ("47".into(), with_params(&[1])));
    assert_eq!(
        initial[0],
        ("7".into(), with_params(&[0, 1, 2, 3, 4, 5, 6]))
    );
    assert_eq!(initial[4], ("11".into(), with_params(&[0, 2])));
    assert_eq!(initial[1], ("8".into(), with_params(&[])));
    // Every unit used is defined, `s` of `time` included.
    let defined: Vec<&str> = els
        .iter()
        .filter(|(n, _)| n == "Unit")
        .filter_map(|(_, a)| attr(a, "name"))
        .collect();
    for (_, a, _) in fmi3_variables(&xml) {
        if let Some(u) = attr(&a, "unit") {
            assert!(defined.contains(&u), "unit {u} not defined");
        }
    }
}
