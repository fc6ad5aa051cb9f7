//! `modelDescription/<Model>/fmi3/modelDescription.xml` is the source of truth for each
//! FMU under FMI 3.0: the model's FMI 3.0 table (names, types, causalities,
//! variabilities, array shapes), the start values, the instantiationToken, the log
//! categories and the model structure must agree with it, and the FMI 3.0 table must
//! cover the model's FMI 2.0 scalars exactly once each.

use dynfts::beam_fmu::CantileverBeamFmu;
use dynfts::fmi::export::fmi3::Fmi3Model;
use dynfts::fmi::export::{LOG_CATEGORIES, Model};
use dynfts::fmi::fmi3::{Shape, Type};
use dynfts::fmi::variable::{Causality, Kind, Variability};
use dynfts::fmu::ForceSensorFmu;
use quick_xml::Reader;
use quick_xml::events::Event;
use std::collections::{BTreeSet, HashMap};

#[derive(Debug, Default, Clone)]
struct XmlVar {
    element: String,
    attrs: HashMap<String, String>,
    /// Each `<Dimension>`: its start or its valueReference.
    dimensions: Vec<(Option<usize>, Option<u32>)>,
}

struct Description {
    root: HashMap<String, String>,
    cosim: HashMap<String, String>,
    vars: Vec<XmlVar>,
    categories: Vec<String>,
    outputs: Vec<u32>,
    initial_unknowns: Vec<u32>,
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

fn parse<M: Model>() -> Description {
    let path = format!(
        "{}/modelDescription/{}/fmi3/modelDescription.xml",
        env!("CARGO_MANIFEST_DIR"),
        M::MODEL_IDENTIFIER
    );
    let text = std::fs::read_to_string(&path).unwrap();
    let mut r = Reader::from_str(&text);
    let mut d = Description {
        root: HashMap::new(),
        cosim: HashMap::new(),
        vars: Vec::new(),
        categories: Vec::new(),
        outputs: Vec::new(),
        initial_unknowns: Vec::new(),
    };
    let mut in_variables = false;
    loop {
        match r.read_event().unwrap() {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                let a = attrs(&e);
                match name.as_str() {
                    "fmiModelDescription" => d.root = a,
                    "CoSimulation" => d.cosim = a,
                    "Category" => d.categories.push(a["name"].clone()),
                    "ModelVariables" => in_variables = true,
                    "Dimension" => d.vars.last_mut().unwrap().dimensions.push((
                        a.get("start").map(|s| s.parse().unwrap()),
                        a.get("valueReference").map(|s| s.parse().unwrap()),
                    )),
                    "Output" => d.outputs.push(a["valueReference"].parse().unwrap()),
                    "InitialUnknown" => d
                        .initial_unknowns
                        .push(a["valueReference"].parse().unwrap()),
                    _ if in_variables => d.vars.push(XmlVar {
                        element: name,
                        attrs: a,
                        dimensions: Vec::new(),
                    }),
                    _ => {}
                }
            }
            Event::End(e) if e.name().as_ref() == b"ModelVariables" => in_variables = false,
            Event::Eof => break,
            _ => {}
        }
    }
    d
}

fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::StructuralParameter => "structuralParameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn every_variable_agrees<M: Fmi3Model>() {
    let d = parse::<M>();
    let table = M::variables3();
    assert_eq!(d.vars.len(), table.len(), "{}", M::MODEL_IDENTIFIER);
    for (x, v) in d.vars.iter().zip(table) {
        let who = format!("{} {}", M::MODEL_IDENTIFIER, v.name);
        assert_eq!(x.attrs["name"], v.name, "{who}");
        assert_eq!(x.attrs["valueReference"], v.vr.to_string(), "{who}");
        assert_eq!(x.element, v.ty.as_str(), "{who}");
        assert_eq!(x.attrs["causality"], causality_name(v.causality), "{who}");
        assert_eq!(
            x.attrs["variability"],
            variability_name(v.variability),
            "{who}"
        );
        match v.shape {
            Shape::Scalar => assert!(x.dimensions.is_empty(), "{who}"),
            Shape::Fixed => assert_eq!(x.dimensions, [(Some(v.elements.len()), None)], "{who}"),
            Shape::Structural(size) => {
                assert_eq!(x.dimensions, [(None, Some(size))], "{who}");
                let s = M::variable3(size).unwrap();
                assert_eq!(s.causality, Causality::StructuralParameter, "{who}");
                assert_eq!(s.ty, Type::UInt64, "{who}");
            }
        }
    }
    assert!(
        table.windows(2).all(|w| w[0].vr < w[1].vr),
        "sorted for lookup"
    );
    assert_eq!(table[0].causality, Causality::Independent);
    assert_eq!(table[0].name, "time");
}

#[test]
fn every_fmi3_variable_agrees_with_the_rust_table() {
    every_variable_agrees::<ForceSensorFmu>();
    every_variable_agrees::<CantileverBeamFmu>();
}

/// Each FMI 2.0 scalar is an element of exactly one FMI 3.0 variable, of its kind,
/// causality (a structural parameter being a parameter) and variability.
fn covers_the_fmi2_scalars<M: Fmi3Model>() {
    let mut seen = BTreeSet::new();
    for v in M::variables3() {
        for &e in v.elements {
            assert!(seen.insert(e), "{}: scalar {e} twice", M::MODEL_IDENTIFIER);
            let s = M::variable(e, v.ty.kind())
                .unwrap_or_else(|| panic!("{}: {e} is no {:?}", v.name, v.ty.kind()));
            let causality = match v.causality {
                Causality::StructuralParameter => Causality::Parameter,
                c => c,
            };
            assert_eq!(s.causality, causality, "{} ({})", v.name, s.name);
            assert_eq!(s.variability, v.variability, "{} ({})", v.name, s.name);
        }
    }
    let all: BTreeSet<u32> = M::variables().iter().map(|v| v.vr).collect();
    assert_eq!(seen, all, "{}", M::MODEL_IDENTIFIER);
}

#[test]
fn the_fmi3_variables_hold_every_fmi2_scalar_once() {
    covers_the_fmi2_scalars::<ForceSensorFmu>();
    covers_the_fmi2_scalars::<CantileverBeamFmu>();
}

/// The XML's start values are the fresh model's: every element of a fixed array, the
/// first `gauges` elements of a gauge array.
fn starts_agree<M: Fmi3Model>() {
    let d = parse::<M>();
    let m = M::new();
    for (x, v) in d.vars.iter().zip(M::variables3()) {
        let n = match v.shape {
            Shape::Scalar => 1,
            Shape::Fixed => v.elements.len(),
            Shape::Structural(size) => {
                m.get_integer(M::variable3(size).unwrap().elements[0]) as usize
            }
        };
        let Some(start) = x.attrs.get("start") else {
            assert!(
                !matches!(
                    v.causality,
                    Causality::Parameter | Causality::StructuralParameter | Causality::Input
                ),
                "{} needs a start",
                v.name
            );
            continue;
        };
        let words: Vec<&str> = start.split_whitespace().collect();
        assert_eq!(words.len(), n, "{}", v.name);
        for (w, &e) in words.iter().zip(v.elements) {
            match v.ty.kind() {
                Kind::Real => assert_eq!(w.parse::<f64>().unwrap(), m.get_real(e), "{}", v.name),
                Kind::Integer => {
                    assert_eq!(w.parse::<i32>().unwrap(), m.get_integer(e), "{}", v.name)
                }
                Kind::Boolean => assert_eq!(*w == "true", m.get_boolean(e), "{}", v.name),
                _ => unreachable!(),
            }
        }
    }
}

#[test]
fn fmi3_start_values_are_the_models_start_values() {
    starts_agree::<ForceSensorFmu>();
    starts_agree::<CantileverBeamFmu>();
}

fn identity<M: Fmi3Model>() {
    let d = parse::<M>();
    assert_eq!(d.root["fmiVersion"], "3.0");
    assert_eq!(d.root["modelName"], M::MODEL_IDENTIFIER);
    assert_eq!(d.root["instantiationToken"], M::GUID);
    assert_eq!(d.cosim["modelIdentifier"], M::MODEL_IDENTIFIER);
    for (flag, value) in [
        ("canGetAndSetFMUState", "true"),
        ("canSerializeFMUState", "true"),
        ("hasEventMode", "false"),
        ("providesIntermediateUpdate", "false"),
    ] {
        assert_eq!(d.cosim[flag], value, "{flag}");
    }
    assert_eq!(d.categories, LOG_CATEGORIES);
    let table = M::variables3();
    let outputs: Vec<u32> = table
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.vr)
        .collect();
    assert_eq!(d.outputs, outputs);
    let initial: Vec<u32> = table
        .iter()
        .filter(|v| {
            matches!(
                v.causality,
                Causality::Output | Causality::CalculatedParameter
            )
        })
        .map(|v| v.vr)
        .collect();
    assert_eq!(d.initial_unknowns, initial);
}

#[test]
fn fmi3_identity_capabilities_and_structure_match() {
    identity::<ForceSensorFmu>();
    identity::<CantileverBeamFmu>();
}
