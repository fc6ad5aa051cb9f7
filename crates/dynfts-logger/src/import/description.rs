//! `modelDescription.xml` as a master needs it, parsed with quick-xml.

use super::scalar3::Scalar3;
use dynfts_fmi::variable::{Causality, Kind, Variability};
use quick_xml::Reader;
use quick_xml::events::{BytesStart, Event};
use std::collections::HashMap;

/// One ScalarVariable.
#[derive(Clone, Debug)]
pub struct ScalarVariable {
    /// Variable name.
    pub name: String,
    /// Value reference.
    pub vr: u32,
    /// Base type.
    pub kind: Kind,
    /// Causality (default local).
    pub causality: Causality,
    /// Variability (default continuous).
    pub variability: Variability,
    /// The start attribute, as written.
    pub start: Option<String>,
    /// The unit attribute (Real variables).
    pub unit: Option<String>,
    /// The description attribute, as written.
    pub description: Option<String>,
    /// FMI 3.0: the typed value's place in the FMU (then `vr` is this scalar's place in
    /// [`ModelDescription::variables`], the handle the master's calls take).
    pub fmi3: Option<Scalar3>,
}

/// The parts of a model description the logger uses.
#[derive(Clone, Debug, Default)]
pub struct ModelDescription {
    /// fmiVersion ("2.0" or "3.0" once parsed).
    pub fmi_version: String,
    /// modelName.
    pub model_name: String,
    /// guid (FMI 2.0) or instantiationToken (FMI 3.0), passed back at instantiation.
    pub guid: String,
    /// generationTool.
    pub generation_tool: String,
    /// modelIdentifier of the CoSimulation element; None if the FMU has no CS interface.
    pub model_identifier: Option<String>,
    /// canHandleVariableCommunicationStepSize.
    pub can_handle_variable_step: bool,
    /// canInterpolateInputs: the FMU takes fmi2SetRealInputDerivatives.
    pub can_interpolate_inputs: bool,
    /// DefaultExperiment startTime \[s\].
    pub default_start: Option<f64>,
    /// DefaultExperiment stopTime \[s\].
    pub default_stop: Option<f64>,
    /// DefaultExperiment stepSize \[s\].
    pub default_step: Option<f64>,
    /// Every ScalarVariable, in file order (FMI 3.0 arrays element by element).
    pub variables: Vec<ScalarVariable>,
    /// FMI 3.0: the FMU declares a ScheduledExecution interface.
    pub scheduled_execution: bool,
    /// FMI 3.0: its Clock variables, by name.
    pub clocks: Vec<String>,
    /// FMI 3.0: its variables that tick with clocks (name and clocks attribute).
    pub clocked: Vec<String>,
}

pub(super) fn attributes(e: &BytesStart) -> Result<HashMap<String, String>, String> {
    let mut out = HashMap::new();
    for a in e.attributes() {
        let a = a.map_err(|e| format!("malformed attribute: {e}"))?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        let value = a
            .unescape_value()
            .map_err(|e| format!("malformed attribute value: {e}"))?;
        out.insert(key, value.into_owned());
    }
    Ok(out)
}

/// The refusal of a model description that is neither FMI 2.0 nor 3.0, with what to do
/// instead.
fn version_refused(version: &str) -> String {
    let hint = if version.starts_with("1.") {
        "; export the model as FMI 2.0 or 3.0 Co-Simulation"
    } else {
        ""
    };
    format!("fmiVersion is '{version}'; this master runs FMI 2.0 and 3.0{hint}")
}

impl ModelDescription {
    /// Parses an FMI 2.0 description; errors say what is missing or malformed and
    /// where ([`ModelDescription::parse`] takes either standard).
    pub fn parse_fmi2(xml: &str) -> Result<ModelDescription, String> {
        let mut reader = Reader::from_str(xml);
        let mut md = ModelDescription::default();
        let mut in_variable = false;
        let mut saw_root = false;
        loop {
            let pos = reader.buffer_position();
            let event = reader
                .read_event()
                .map_err(|e| format!("XML error at byte {pos}: {e}"))?;
            match event {
                Event::Start(e) | Event::Empty(e) => {
                    let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                    let a = attributes(&e).map_err(|m| format!("<{name}> at byte {pos}: {m}"))?;
                    let get = |k: &str| a.get(k).cloned();
                    match name.as_str() {
                        "fmiModelDescription" => {
                            saw_root = true;
                            md.fmi_version = get("fmiVersion").unwrap_or_default();
                            // Before any 2.0 attribute: FMI 3.0 has an instantiationToken
                            // where 2.0 has a guid, and typed variables.
                            if md.fmi_version != "2.0" {
                                return Err(version_refused(&md.fmi_version));
                            }
                            md.model_name = get("modelName").unwrap_or_default();
                            md.guid = get("guid").ok_or("fmiModelDescription has no guid")?;
                            md.generation_tool = get("generationTool").unwrap_or_default();
                        }
                        "CoSimulation" => {
                            md.model_identifier = get("modelIdentifier");
                            md.can_handle_variable_step =
                                get("canHandleVariableCommunicationStepSize").as_deref()
                                    == Some("true");
                            md.can_interpolate_inputs =
                                get("canInterpolateInputs").as_deref() == Some("true");
                        }
                        "DefaultExperiment" => {
                            let num = |k: &str| get(k).and_then(|v| v.parse().ok());
                            md.default_start = num("startTime");
                            md.default_stop = num("stopTime");
                            md.default_step = num("stepSize");
                        }
                        "ScalarVariable" => {
                            let vr = get("valueReference")
                                .and_then(|v| v.parse().ok())
                                .ok_or_else(|| {
                                    format!(
                                        "ScalarVariable at byte {pos} has no valid valueReference"
                                    )
                                })?;
                            md.variables.push(ScalarVariable {
                                name: get("name").ok_or_else(|| {
                                    format!("ScalarVariable at byte {pos} has no name")
                                })?,
                                vr,
                                kind: Kind::Real,
                                causality: match get("causality") {
                                    None => Causality::Local,
                                    Some(c) => Causality::parse(&c).map_err(|m| {
                                        format!("ScalarVariable at byte {pos}: {m}")
                                    })?,
                                },
                                variability: match get("variability") {
                                    None => Variability::Continuous,
                                    Some(v) => Variability::parse(&v).map_err(|m| {
                                        format!("ScalarVariable at byte {pos}: {m}")
                                    })?,
                                },
                                start: None,
                                unit: None,
                                description: get("description"),
                                fmi3: None,
                            });
                            in_variable = true;
                        }
                        "Real" | "Integer" | "Boolean" | "String" | "Enumeration"
                            if in_variable =>
                        {
                            let v = md.variables.last_mut().expect("inside a ScalarVariable");
                            v.kind = match name.as_str() {
                                "Real" => Kind::Real,
                                "Integer" => Kind::Integer,
                                "Boolean" => Kind::Boolean,
                                "String" => Kind::String,
                                _ => Kind::Enumeration,
                            };
                            v.start = get("start");
                            v.unit = get("unit");
                        }
                        _ => {}
                    }
                }
                Event::End(e) if e.name().as_ref() == b"ScalarVariable" => in_variable = false,
                Event::Eof => break,
                _ => {}
            }
        }
        if !saw_root {
            return Err("no <fmiModelDescription> element".into());
        }
        Ok(md)
    }

    /// The variable called `name`.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// Variables of one causality, in file order.
    pub fn with_causality(
        &self,
        causality: Causality,
    ) -> impl Iterator<Item = &ScalarVariable> + '_ {
        self.variables
            .iter()
            .filter(move |v| v.causality == causality)
    }
}

/// The fmiVersion of the root element, read without parsing the rest; None if there is no
/// readable root.
pub fn fmi_version(xml: &str) -> Option<String> {
    let mut reader = Reader::from_str(xml);
    loop {
        match reader.read_event().ok()? {
            Event::Start(e) | Event::Empty(e) => {
                return attributes(&e).ok()?.remove("fmiVersion");
            }
            Event::Eof => return None,
            _ => {}
        }
    }
}
