//! `modelDescription/<Model>/modelDescription.xml` is the source of truth for each FMU
//! (DynamicForceSensor, CantileverBeam): the Rust variable table, the start values, the
//! GUID, the log categories and the model structure must agree with it.

use dynfts::beam_fmu::CantileverBeamFmu;
use dynfts::fmi::export::{LOG_CATEGORIES, Model};
use dynfts::fmi::variable::{Causality, Kind, Variability};
use dynfts::fmu::ForceSensorFmu;
use quick_xml::Reader;
use quick_xml::events::Event;
use std::collections::HashMap;

#[derive(Debug, Default, Clone)]
struct XmlVar {
    name: String,
    vr: u32,
    causality: String,
    variability: String,
    kind: String,
    start: Option<String>,
}

struct Description {
    root: HashMap<String, String>,
    cosim: HashMap<String, String>,
    vars: Vec<XmlVar>,
    categories: Vec<String>,
    outputs: Vec<usize>,
    initial_unknowns: Vec<usize>,
}

fn attrs(e: &quick_xml::events::BytesStart) -> HashMap<String, String> {
    e.attributes()
        .map(|a| {
            let a = a.unwrap();
            (
                String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                a.unescape_value().unwrap().into_owned(),
            )
        })
        .collect()
}

fn parse_model<M: Model>() -> Description {
    let text = std::fs::read_to_string(format!(
        "{}/modelDescription/{}/modelDescription.xml",
        env!("CARGO_MANIFEST_DIR"),
        M::MODEL_IDENTIFIER
    ))
    .unwrap();
    let mut r = Reader::from_str(&text);
    let mut d = Description {
        root: HashMap::new(),
        cosim: HashMap::new(),
        vars: Vec::new(),
        categories: Vec::new(),
        outputs: Vec::new(),
        initial_unknowns: Vec::new(),
    };
    let mut section = String::new();
    loop {
        match r.read_event().unwrap() {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                let a = attrs(&e);
                match name.as_str() {
                    "fmiModelDescription" => d.root = a,
                    "CoSimulation" => d.cosim = a,
                    "Category" => d.categories.push(a["name"].clone()),
                    "ScalarVariable" => d.vars.push(XmlVar {
                        name: a["name"].clone(),
                        vr: a["valueReference"].parse().unwrap(),
                        causality: a.get("causality").cloned().unwrap_or_default(),
                        variability: a.get("variability").cloned().unwrap_or_default(),
                        ..XmlVar::default()
                    }),
                    "Real" | "Integer" | "Boolean" => {
                        let v = d.vars.last_mut().unwrap();
                        v.kind = name.clone();
                        v.start = a.get("start").cloned();
                    }
                    "Outputs" | "InitialUnknowns" => section = name,
                    "Unknown" => {
                        let i = a["index"].parse().unwrap();
                        if section == "Outputs" {
                            d.outputs.push(i)
                        } else {
                            d.initial_unknowns.push(i)
                        }
                    }
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    d
}

fn parse() -> Description {
    parse_model::<ForceSensorFmu>()
}

#[test]
fn every_variable_agrees_with_the_rust_table() {
    variables_agree::<ForceSensorFmu>();
    variables_agree::<CantileverBeamFmu>();
}

fn variables_agree<M: Model>() {
    let d = parse_model::<M>();
    let table = M::variables();
    assert_eq!(d.vars.len(), table.len(), "variable count");
    for (x, v) in d.vars.iter().zip(table) {
        assert_eq!(x.name, v.name);
        assert_eq!(x.vr, v.vr, "{}", v.name);
        let kind = match v.kind {
            Kind::Real => "Real",
            Kind::Integer => "Integer",
            Kind::Boolean => "Boolean",
            Kind::String => "String",
            Kind::Enumeration => "Enumeration",
        };
        assert_eq!(x.kind, kind, "{}", v.name);
        let causality = match v.causality {
            Causality::Parameter => "parameter",
            Causality::StructuralParameter => "structuralParameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        };
        assert_eq!(x.causality, causality, "{}", v.name);
        let variability = match v.variability {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        };
        assert_eq!(x.variability, variability, "{}", v.name);
    }
}

#[test]
fn the_variable_table_is_sorted_by_value_reference_for_lookup() {
    sorted::<ForceSensorFmu>();
    sorted::<CantileverBeamFmu>();
}

fn sorted<M: Model>() {
    let vrs: Vec<u32> = M::variables().iter().map(|v| v.vr).collect();
    assert!(vrs.windows(2).all(|w| w[0] < w[1]), "{vrs:?}");
    for v in M::variables() {
        assert_eq!(M::variable(v.vr, v.kind), Some(v));
    }
    assert_eq!(M::variable(999, Kind::Real), None);
    assert_eq!(M::variable(7, Kind::Real), None, "modes is an Integer");
}

#[test]
fn start_values_are_the_models_start_values() {
    start_values::<ForceSensorFmu>();
    start_values::<CantileverBeamFmu>();
}

fn start_values<M: Model>() {
    let d = parse_model::<M>();
    let m = M::new();
    for (x, v) in d.vars.iter().zip(M::variables()) {
        let Some(start) = &x.start else {
            assert!(
                matches!(
                    v.causality,
                    Causality::Output | Causality::CalculatedParameter | Causality::Local
                ),
                "{} needs a start value",
                v.name
            );
            continue;
        };
        match v.kind {
            Kind::Real => assert_eq!(
                start.parse::<f64>().unwrap(),
                m.get_real(v.vr),
                "{}",
                v.name
            ),
            Kind::Integer => assert_eq!(
                start.parse::<i32>().unwrap(),
                m.get_integer(v.vr),
                "{}",
                v.name
            ),
            Kind::Boolean => assert_eq!(start == "true", m.get_boolean(v.vr), "{}", v.name),
            Kind::String | Kind::Enumeration => panic!("{} has a type the FMU lacks", v.name),
        }
    }
}

#[test]
fn the_names_the_logger_reads_are_declared() {
    use dynfts::logger::drive::{BEAM_PARAMETERS, DELAY_PARAMETER, STRAIN_INPUT};
    let d = parse();
    let find = |n: &str| {
        d.vars
            .iter()
            .find(|v| v.name == n)
            .unwrap_or_else(|| panic!("{n}"))
    };
    for n in BEAM_PARAMETERS {
        let v = find(n);
        assert_eq!(
            (v.kind.as_str(), v.causality.as_str()),
            ("Real", "parameter"),
            "{n}"
        );
    }
    assert_eq!(find(DELAY_PARAMETER).kind, "Integer");
    let strain = find(STRAIN_INPUT);
    assert_eq!(
        (strain.kind.as_str(), strain.causality.as_str()),
        ("Real", "input")
    );
}

#[test]
fn identity_capabilities_and_structure_match() {
    let d = identity::<ForceSensorFmu>();
    assert_eq!(d.root["guid"], dynfts::fmu::GUID.to_str().unwrap());
    let index_of = |name: &str| d.vars.iter().position(|v| v.name == name).unwrap() + 1;
    assert_eq!(
        d.outputs,
        vec![
            index_of("force"),
            index_of("forceQuasiStatic"),
            index_of("moment"),
            index_of("momentQuasiStatic"),
            index_of("forceStd"),
            index_of("momentStd")
        ]
    );
    let d = identity::<CantileverBeamFmu>();
    assert_eq!(d.root["guid"], dynfts::beam_fmu::GUID.to_str().unwrap());
    let names: Vec<&str> = d
        .outputs
        .iter()
        .map(|i| d.vars[i - 1].name.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "strain",
            "tipDeflection",
            "tipSlope",
            "gauge2.strain",
            "gauge3.strain",
            "gauge4.strain"
        ]
    );
}

/// GUID, names, capabilities, log categories and the model structure's shape of M.
fn identity<M: Model>() -> Description {
    let d = parse_model::<M>();
    assert_eq!(d.root["guid"], M::GUID);
    assert_eq!(d.root["modelName"], M::MODEL_IDENTIFIER);
    assert_eq!(d.cosim["modelIdentifier"], M::MODEL_IDENTIFIER);
    for cap in [
        "canHandleVariableCommunicationStepSize",
        "canGetAndSetFMUstate",
        "canSerializeFMUstate",
        "canNotUseMemoryManagementFunctions",
    ] {
        assert_eq!(d.cosim[cap], "true", "{cap}");
    }
    // fmi2SetRealInputDerivatives is honoured exactly when the XML says so.
    let interpolates = M::INPUT_DERIVATIVE_ORDER > 0;
    assert_eq!(d.cosim["canInterpolateInputs"], interpolates.to_string());
    assert_eq!(d.cosim["maxOutputDerivativeOrder"], "0");
    assert_eq!(d.categories, LOG_CATEGORIES);
    // ModelStructure indices are 1-based positions in ModelVariables; every output, by
    // causality, is in Outputs.
    let outputs: Vec<usize> = d
        .vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == "output")
        .map(|(i, _)| i + 1)
        .collect();
    assert_eq!(d.outputs, outputs);
    let mut expected: Vec<usize> = d
        .vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == "output" || v.causality == "calculatedParameter")
        .map(|(i, _)| i + 1)
        .collect();
    expected.sort();
    assert_eq!(d.initial_unknowns, expected);
    d
}
