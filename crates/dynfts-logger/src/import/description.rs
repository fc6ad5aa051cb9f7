//! `modelDescription.xml` as a master needs it, parsed with quick-xml.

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
}

/// The parts of a model description the logger uses.
#[derive(Clone, Debug, Default)]
pub struct ModelDescription {
    /// fmiVersion (always "2.0" once parsed).
    pub fmi_version: String,
    /// modelName.
    pub model_name: String,
    /// guid, passed back to fmi2Instantiate.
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
    /// Every ScalarVariable, in file order.
    pub variables: Vec<ScalarVariable>,
}

fn attributes(e: &BytesStart) -> Result<HashMap<String, String>, String> {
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

/// The refusal of a model description that is not FMI 2.0, with what to do instead.
fn version_refused(version: &str) -> String {
    let hint = if version.starts_with("3.") {
        "; FMI 3.0 import is not implemented yet: export the model as FMI 2.0 \
         Co-Simulation (most tools offer both)"
    } else if version.starts_with("1.") {
        "; export the model as FMI 2.0 Co-Simulation"
    } else {
        ""
    };
    format!("fmiVersion is '{version}'; this master runs FMI 2.0 only{hint}")
}

impl ModelDescription {
    /// Parses the XML text; errors say what is missing or malformed and where.
    ///
    /// ```
    /// use dynfts_logger::import::description::ModelDescription;
    /// let xml = r#"<fmiModelDescription fmiVersion="2.0" modelName="Gain" guid="{1}">
    ///   <CoSimulation modelIdentifier="Gain" canHandleVariableCommunicationStepSize="true"/>
    ///   <DefaultExperiment startTime="0" stopTime="2" stepSize="0.01"/>
    ///   <ModelVariables>
    ///     <ScalarVariable name="u" valueReference="1" causality="input">
    ///       <Real start="0" unit="N"/></ScalarVariable>
    ///     <ScalarVariable name="y" valueReference="2" causality="output"><Real/></ScalarVariable>
    ///   </ModelVariables>
    /// </fmiModelDescription>"#;
    /// let md = ModelDescription::parse(xml).unwrap();
    /// assert_eq!(md.model_identifier.as_deref(), Some("Gain"));
    /// assert_eq!((md.default_stop, md.default_step), (Some(2.0), Some(0.01)));
    /// assert_eq!(md.variable("u").unwrap().unit.as_deref(), Some("N"));
    /// // FMI 3.0 (an instantiationToken where 2.0 has a guid) is named, not mistaken for
    /// // a broken 2.0 file.
    /// let v3 = xml
    ///     .replace("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\"")
    ///     .replace("guid=", "instantiationToken=");
    /// let e = ModelDescription::parse(&v3).unwrap_err();
    /// assert!(e.contains("fmiVersion is '3.0'") && e.contains("FMI 2.0 only"), "{e}");
    /// ```
    pub fn parse(xml: &str) -> Result<ModelDescription, String> {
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
                            // where 2.0 has a guid, and the version is what is wrong.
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
