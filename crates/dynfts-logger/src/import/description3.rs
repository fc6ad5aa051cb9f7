//! An FMI 3.0 `modelDescription.xml`, read into the same [`ModelDescription`] as 2.0: each
//! typed variable becomes one scalar, and each array one scalar per element, named
//! `name[i]` (`name[i,j]` for a matrix; 1-based, row-major as FMI 3.0 serialises arrays).
//! A scalar's `vr` is its place in [`ModelDescription::variables`]; its [`Scalar3`] keeps
//! the FMU's value reference and the element's place in its array.

use super::description::{ModelDescription, ScalarVariable, attributes};
use super::scalar3::{Scalar3, Type3};
use dynfts_fmi::variable::{Causality, Kind, Variability};
use quick_xml::Reader;
use quick_xml::events::Event;

/// A variable as declared, before its arrays are sized.
struct Declared {
    var: ScalarVariable,
    ty: Type3,
    vr: u32,
    /// Each `<Dimension>`: a fixed size, or the value reference of a structural parameter.
    dims: Vec<Dim>,
}

enum Dim {
    Fixed(usize),
    Structural(u32),
}

/// The largest array this master expands, element by element.
const MAX_ELEMENTS: usize = 1 << 16;

/// Parses an FMI 3.0 model description; errors say what is malformed and where.
pub fn parse(xml: &str) -> Result<ModelDescription, String> {
    let mut reader = Reader::from_str(xml);
    let mut md = ModelDescription::default();
    let mut declared: Vec<Declared> = Vec::new();
    // The typed element being read (its <Dimension> and <Start> children follow).
    let mut open: Option<String> = None;
    let mut in_variables = false;
    loop {
        let pos = reader.buffer_position();
        let event = reader
            .read_event()
            .map_err(|e| format!("XML error at byte {pos}: {e}"))?;
        let (e, empty) = match event {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(e) => {
                let name = e.name();
                if open.as_deref().map(str::as_bytes) == Some(name.as_ref()) {
                    open = None;
                } else if name.as_ref() == b"ModelVariables" {
                    in_variables = false;
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
        let a = attributes(&e).map_err(|m| format!("<{name}> at byte {pos}: {m}"))?;
        let get = |k: &str| a.get(k).cloned();
        let at = |what: &str| {
            format!(
                "<{name} name=\"{}\"> at byte {pos}: {what}",
                a.get("name").map_or("", |s| s.as_str())
            )
        };
        match name.as_str() {
            "fmiModelDescription" => {
                md.fmi_version = get("fmiVersion").unwrap_or_default();
                md.model_name = get("modelName").unwrap_or_default();
                md.guid = get("instantiationToken").ok_or(
                    "fmiModelDescription has no instantiationToken (FMI 3.0 requires one)",
                )?;
                md.generation_tool = get("generationTool").unwrap_or_default();
            }
            "CoSimulation" => {
                md.model_identifier = get("modelIdentifier");
                md.can_handle_variable_step =
                    get("canHandleVariableCommunicationStepSize").as_deref() == Some("true");
            }
            "ScheduledExecution" => md.scheduled_execution = true,
            "DefaultExperiment" => {
                let num = |k: &str| get(k).and_then(|v| v.parse().ok());
                md.default_start = num("startTime");
                md.default_stop = num("stopTime");
                md.default_step = num("stepSize");
            }
            "ModelVariables" => in_variables = !empty,
            "Clock" if in_variables => md.clocks.push(get("name").unwrap_or_default()),
            "Dimension" if open.is_some() => {
                let d = declared.last_mut().expect("inside a variable");
                let dim = match (get("start"), get("valueReference")) {
                    (Some(s), None) => Dim::Fixed(
                        s.parse()
                            .map_err(|_| at(&format!("<Dimension start=\"{s}\"> is not a size")))?,
                    ),
                    (None, Some(v)) => Dim::Structural(v.parse().map_err(|_| {
                        at(&format!(
                            "<Dimension valueReference=\"{v}\"> is not a value reference"
                        ))
                    })?),
                    _ => {
                        return Err(at(
                            "a <Dimension> has exactly one of start and valueReference",
                        ));
                    }
                };
                d.dims.push(dim);
            }
            "Start" if open.is_some() => {
                let d = declared.last_mut().expect("inside a variable");
                let v = get("value").unwrap_or_default();
                match &mut d.var.start {
                    Some(s) => {
                        s.push('\u{1f}');
                        s.push_str(&v);
                    }
                    None => d.var.start = Some(v),
                }
            }
            typed if in_variables && open.is_none() => {
                let Some(ty) = Type3::parse(typed) else {
                    continue;
                };
                let vr = get("valueReference")
                    .and_then(|v| v.parse().ok())
                    .ok_or_else(|| at("no valid valueReference"))?;
                let causality = match get("causality") {
                    None => Causality::Local,
                    Some(c) => Causality::parse(&c).map_err(|m| at(&m))?,
                };
                let variability = match get("variability") {
                    None if ty.kind() == Kind::Real => Variability::Continuous,
                    None => Variability::Discrete,
                    Some(v) => Variability::parse(&v).map_err(|m| at(&m))?,
                };
                if let Some(c) = get("clocks") {
                    md.clocked.push(format!(
                        "{} (clocks=\"{c}\")",
                        get("name").unwrap_or_default()
                    ));
                }
                declared.push(Declared {
                    var: ScalarVariable {
                        name: get("name").ok_or_else(|| at("no name"))?,
                        vr: 0,
                        kind: ty.kind(),
                        causality,
                        variability,
                        start: get("start"),
                        unit: get("unit"),
                        description: get("description"),
                        fmi3: None,
                    },
                    ty,
                    vr,
                    dims: Vec::new(),
                });
                if !empty {
                    open = Some(name.clone());
                }
            }
            _ => {}
        }
    }
    if md.fmi_version.is_empty() {
        return Err("no <fmiModelDescription> element".into());
    }
    expand(&mut md, &declared)?;
    Ok(md)
}

/// Adds each declared variable to `md`, arrays element by element.
fn expand(md: &mut ModelDescription, declared: &[Declared]) -> Result<(), String> {
    // Arrays sized by their dimensions; a structural parameter's size is its start value.
    let size_of = |vr: u32| -> Option<usize> {
        declared
            .iter()
            .find(|d| d.vr == vr && d.var.causality == Causality::StructuralParameter)
            .and_then(|d| d.var.start.as_deref()?.trim().parse().ok())
    };
    for d in declared {
        let mut sizes = Vec::with_capacity(d.dims.len());
        for dim in &d.dims {
            sizes.push(match dim {
                Dim::Fixed(n) => *n,
                Dim::Structural(vr) => size_of(*vr).ok_or_else(|| {
                    format!(
                        "{}: its <Dimension valueReference=\"{vr}\"> names no structural \
                         parameter with a start value",
                        d.var.name
                    )
                })?,
            });
        }
        let len = sizes.iter().try_fold(1usize, |n, s| n.checked_mul(*s));
        let len = match len {
            Some(n) if n <= MAX_ELEMENTS => n,
            _ => {
                return Err(format!(
                    "{}: an array of {sizes:?} elements; this master logs at most {MAX_ELEMENTS}",
                    d.var.name
                ));
            }
        };
        let starts: Option<Vec<String>> = d.var.start.as_deref().map(|s| {
            if matches!(d.ty, Type3::String | Type3::Binary) {
                s.split('\u{1f}').map(str::to_string).collect()
            } else {
                s.split_whitespace().map(str::to_string).collect()
            }
        });
        for index in 0..len {
            let mut v = d.var.clone();
            if !sizes.is_empty() {
                v.name = format!("{}[{}]", d.var.name, element(index, &sizes));
            }
            v.start = match &starts {
                Some(s) if s.len() == len => Some(s[index].clone()),
                Some(s) if s.len() == 1 => Some(s[0].clone()),
                _ => None,
            };
            v.vr = md.variables.len() as u32;
            v.fmi3 = Some(Scalar3 {
                ty: d.ty,
                vr: d.vr,
                index,
                len,
            });
            md.variables.push(v);
        }
    }
    Ok(())
}

/// The 1-based, comma-separated subscripts of row-major element `index` of `sizes`.
fn element(mut index: usize, sizes: &[usize]) -> String {
    let mut subscripts = vec![0; sizes.len()];
    for (k, n) in sizes.iter().enumerate().rev() {
        subscripts[k] = index % n + 1;
        index /= n;
    }
    subscripts
        .iter()
        .map(|s| s.to_string())
        .collect::<Vec<_>>()
        .join(",")
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{t}">
      <CoSimulation modelIdentifier="M"/>
      <ModelVariables>
        <Float64 name="time" valueReference="0" causality="independent"/>
        <UInt64 name="n" valueReference="1" causality="structuralParameter" variability="tunable" start="2"/>
        <Float64 name="A" valueReference="4" causality="parameter" variability="tunable" start="1 2 3 4 5 6">
          <Dimension valueReference="1"/><Dimension start="3"/>
        </Float64>
        <String name="s" valueReference="5" causality="input"><Start value="a b"/></String>
        <Int8 name="i" valueReference="6" causality="output"/>
      </ModelVariables>
    </fmiModelDescription>"#;

    #[test]
    fn arrays_expand_row_major_with_their_start_values() {
        let md = parse(XML).unwrap();
        let names: Vec<&str> = md.variables.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "time", "n", "A[1,1]", "A[1,2]", "A[1,3]", "A[2,1]", "A[2,2]", "A[2,3]", "s", "i"
            ]
        );
        let a23 = md.variable("A[2,3]").unwrap();
        assert_eq!(a23.start.as_deref(), Some("6"));
        assert_eq!(
            a23.fmi3,
            Some(Scalar3 {
                ty: Type3::Float64,
                vr: 4,
                index: 5,
                len: 6
            })
        );
        // A string's start keeps its spaces; the handle is the place in the list.
        let s = md.variable("s").unwrap();
        assert_eq!(
            (s.start.as_deref(), s.vr, s.kind),
            (Some("a b"), 8, Kind::String)
        );
        assert_eq!(md.variable("i").unwrap().variability, Variability::Discrete);
        assert_eq!(md.guid, "{t}");
    }

    #[test]
    fn a_dimension_without_its_structural_parameter_is_refused() {
        let e =
            parse(&XML.replace("valueReference=\"1\"/>", "valueReference=\"9\"/>")).unwrap_err();
        assert!(e.contains("A: its <Dimension valueReference=\"9\">"), "{e}");
    }

    #[test]
    fn hostile_arrays_are_refused_by_name_before_anything_is_allocated() {
        // A structural size of 10^12 (an FMU would have the master log a terabyte).
        let e = parse(&XML.replace("start=\"2\"/>", "start=\"1000000000000\"/>")).unwrap_err();
        assert!(
            e.contains("A: an array of [1000000000000, 3] elements") && e.contains("at most 65536"),
            "{e}"
        );
        // Sizes whose product overflows usize.
        let e = parse(&XML.replace(
            "<Dimension start=\"3\"/>",
            "<Dimension start=\"18446744073709551615\"/>",
        ))
        .unwrap_err();
        assert!(e.contains("A: an array of"), "{e}");
        // A size that is no number, and a dimension with both attributes.
        let e = parse(&XML.replace("<Dimension start=\"3\"/>", "<Dimension start=\"three\"/>"))
            .unwrap_err();
        assert!(
            e.contains("<Dimension start=\"three\"> is not a size"),
            "{e}"
        );
        let e = parse(&XML.replace(
            "<Dimension start=\"3\"/>",
            "<Dimension start=\"3\" valueReference=\"1\"/>",
        ))
        .unwrap_err();
        assert!(e.contains("exactly one of start and valueReference"), "{e}");
        // A zero-sized array has no elements and no names.
        let md = parse(&XML.replace("start=\"2\"/>", "start=\"0\"/>")).unwrap();
        assert!(md.variables.iter().all(|v| !v.name.starts_with("A[")));
    }

    #[test]
    fn clocks_and_the_token_are_read() {
        let e = parse(&XML.replace("instantiationToken=\"{t}\"", "")).unwrap_err();
        assert!(e.contains("no instantiationToken"), "{e}");
        let md = parse(&XML.replace(
            "<Int8 name=\"i\" valueReference=\"6\" causality=\"output\"/>",
            "<Clock name=\"tick\" valueReference=\"7\" causality=\"input\"/>\
             <Int8 name=\"i\" valueReference=\"6\" causality=\"output\" clocks=\"7\"/>",
        ))
        .unwrap();
        assert_eq!(md.clocks, ["tick"]);
        assert_eq!(md.clocked, ["i (clocks=\"7\")"]);
    }
}
