//! SSP 1.0's `SystemStructure.ssd` as this master needs it, parsed with quick-xml by local
//! name (whatever prefixes the file binds to the SSP namespaces): the system's connectors,
//! its components (name, source, declared connectors, inline parameter values) and the
//! connections. What the master cannot run (nested systems, parameter sets in external
//! `.ssv` files) is refused by name.

use dynfts_fmi::variable::Kind;
use quick_xml::Reader;
use quick_xml::events::{BytesStart, Event};
use std::collections::HashMap;

/// A connector's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConnectorKind {
    /// `input`.
    Input,
    /// `output`.
    Output,
    /// `parameter`, `calculatedParameter`, `inout` or anything else: not a signal.
    Other,
}

/// One declared connector.
#[derive(Clone, Debug)]
pub struct Connector {
    /// Its name (a variable of the component's FMU, or the system's own).
    pub name: String,
    /// Its kind.
    pub kind: ConnectorKind,
    /// The type element it declares (ssc:Real, ...), if any.
    pub kind_type: Option<Kind>,
    /// The unit attribute of its ssc:Real, if any.
    pub unit: Option<String>,
}

/// An inline parameter value.
#[derive(Clone, Debug, PartialEq)]
pub enum ParameterValue {
    /// ssv:Real.
    Real(f64),
    /// ssv:Integer.
    Integer(i32),
    /// ssv:Boolean.
    Boolean(bool),
    /// ssv:String.
    String(String),
}

/// One component (an FMU).
#[derive(Clone, Debug)]
pub struct Component {
    /// The element name, unique in the system.
    pub name: String,
    /// The `source` attribute: the FMU's path in the archive.
    pub source: String,
    /// Declared connectors.
    pub connectors: Vec<Connector>,
    /// Inline parameter values, in file order.
    pub parameters: Vec<(String, ParameterValue)>,
}

/// One end of a connection: a component's connector, or the system's (element None).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Endpoint {
    /// The component's name; None for the system itself.
    pub element: Option<String>,
    /// The connector's name.
    pub connector: String,
}

impl std::fmt::Display for Endpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.element {
            Some(e) => write!(f, "{e}.{}", self.connector),
            None => write!(f, "the system's {}", self.connector),
        }
    }
}

/// A directed connection.
#[derive(Clone, Debug)]
pub struct Connection {
    /// Where the value comes from.
    pub start: Endpoint,
    /// Where it goes.
    pub end: Endpoint,
}

/// The system.
#[derive(Clone, Debug, Default)]
pub struct Ssd {
    /// The system's name.
    pub name: String,
    /// The system's own connectors (its inputs and outputs).
    pub connectors: Vec<Connector>,
    /// Its components, in file order.
    pub components: Vec<Component>,
    /// Its connections, in file order.
    pub connections: Vec<Connection>,
    /// DefaultExperiment startTime and stopTime \[s\], if given.
    pub default_start: Option<f64>,
    /// See `default_start`.
    pub default_stop: Option<f64>,
}

fn attributes(e: &BytesStart) -> Result<HashMap<String, String>, String> {
    let mut out = HashMap::new();
    for a in e.attributes() {
        let a = a.map_err(|e| format!("malformed attribute: {e}"))?;
        let key = String::from_utf8_lossy(a.key.local_name().as_ref()).into_owned();
        let value = a
            .unescape_value()
            .map_err(|e| format!("malformed attribute value: {e}"))?;
        out.insert(key, value.into_owned());
    }
    Ok(out)
}

fn required<'a>(a: &'a HashMap<String, String>, key: &str, what: &str) -> Result<&'a str, String> {
    a.get(key)
        .map(|s| s.as_str())
        .ok_or_else(|| format!("<{what}> has no {key} attribute"))
}

fn number<T: std::str::FromStr>(text: &str, what: &str) -> Result<T, String> {
    text.trim()
        .parse()
        .map_err(|_| format!("{what} = {text:?} is not a valid number"))
}

fn type_of(local: &str) -> Option<Kind> {
    match local {
        "Real" => Some(Kind::Real),
        "Integer" => Some(Kind::Integer),
        "Boolean" => Some(Kind::Boolean),
        "String" => Some(Kind::String),
        "Enumeration" => Some(Kind::Enumeration),
        _ => None,
    }
}

/// Where in the file the parser is.
#[derive(Default)]
struct Cursor {
    systems: usize,
    in_component: bool,
    in_parameter: Option<String>,
    stack: Vec<String>,
}

impl Ssd {
    /// Parses the SSD's text; errors say what is missing, malformed or unsupported.
    pub fn parse(xml: &str) -> Result<Ssd, String> {
        let mut reader = Reader::from_str(xml);
        let mut ssd = Ssd::default();
        let mut at = Cursor::default();
        let mut root_seen = false;
        loop {
            let event = reader.read_event().map_err(|e| {
                format!(
                    "is not well-formed XML at byte {}: {e}",
                    reader.buffer_position()
                )
            })?;
            match event {
                Event::Start(e) => {
                    let local = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
                    if !root_seen {
                        if local != "SystemStructureDescription" {
                            return Err(format!(
                                "the root element is <{local}>, not an SSP \
                                 <SystemStructureDescription>"
                            ));
                        }
                        root_seen = true;
                    }
                    ssd.open(&mut at, &local, &attributes(&e)?)?;
                    at.stack.push(local);
                }
                Event::Empty(e) => {
                    let local = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
                    if !root_seen {
                        return Err(format!(
                            "the root element is <{local}>, not an SSP \
                             <SystemStructureDescription> holding a <System>"
                        ));
                    }
                    ssd.open(&mut at, &local, &attributes(&e)?)?;
                    ssd.close(&mut at, &local);
                }
                Event::End(e) => {
                    let local = String::from_utf8_lossy(e.local_name().as_ref()).into_owned();
                    at.stack.pop();
                    ssd.close(&mut at, &local);
                }
                Event::Eof => break,
                _ => {}
            }
        }
        if !root_seen || ssd.name.is_empty() {
            return Err("holds no <System>".into());
        }
        Ok(ssd)
    }

    fn open(
        &mut self,
        at: &mut Cursor,
        local: &str,
        a: &HashMap<String, String>,
    ) -> Result<(), String> {
        let parent = at.stack.last().map(|s| s.as_str()).unwrap_or("");
        match local {
            "System" => {
                at.systems += 1;
                if at.systems > 1 {
                    return Err(format!(
                        "system {:?} holds the nested system {:?}; this master runs one \
                         level of components (flatten the system)",
                        self.name,
                        a.get("name").cloned().unwrap_or_default()
                    ));
                }
                self.name = required(a, "name", "System")?.to_string();
            }
            "Component" => {
                let name = required(a, "name", "Component")?.to_string();
                let source = required(a, "source", &format!("Component {name:?}"))?;
                if let Some(t) = a.get("type")
                    && t != "application/x-fmu-sharedlibrary"
                {
                    return Err(format!(
                        "component {name:?} has type {t:?}; this master runs FMUs \
                         (application/x-fmu-sharedlibrary)"
                    ));
                }
                self.components.push(Component {
                    name,
                    source: source.to_string(),
                    connectors: Vec::new(),
                    parameters: Vec::new(),
                });
                at.in_component = true;
            }
            "Connector" => {
                let name = required(a, "name", "Connector")?.to_string();
                let kind = match a.get("kind").map(|s| s.as_str()) {
                    Some("input") => ConnectorKind::Input,
                    Some("output") => ConnectorKind::Output,
                    _ => ConnectorKind::Other,
                };
                let c = Connector {
                    name,
                    kind,
                    kind_type: None,
                    unit: None,
                };
                match (at.in_component, self.components.last_mut()) {
                    (true, Some(comp)) => comp.connectors.push(c),
                    _ => self.connectors.push(c),
                }
            }
            "ParameterBinding" => {
                if let Some(src) = a.get("source") {
                    return Err(format!(
                        "a ParameterBinding reads {src:?}; this master takes inline \
                         <ParameterValues> only (copy the .ssv's parameters inline)"
                    ));
                }
                if !at.in_component {
                    return Err(
                        "a ParameterBinding on the system itself; bind parameters on each \
                         component (inline ParameterValues)"
                            .into(),
                    );
                }
            }
            "Parameter" => at.in_parameter = Some(required(a, "name", "Parameter")?.to_string()),
            "Connection" => {
                let end = |element: &str, connector: &str| -> Result<Endpoint, String> {
                    Ok(Endpoint {
                        element: a.get(element).cloned(),
                        connector: required(a, connector, "Connection")?.to_string(),
                    })
                };
                self.connections.push(Connection {
                    start: end("startElement", "startConnector")?,
                    end: end("endElement", "endConnector")?,
                });
            }
            "DefaultExperiment" => {
                if let Some(v) = a.get("startTime") {
                    self.default_start = Some(number(v, "DefaultExperiment startTime")?);
                }
                if let Some(v) = a.get("stopTime") {
                    self.default_stop = Some(number(v, "DefaultExperiment stopTime")?);
                }
            }
            t if parent == "Connector" => {
                let c = match (at.in_component, self.components.last_mut()) {
                    (true, Some(comp)) => comp.connectors.last_mut(),
                    _ => self.connectors.last_mut(),
                };
                if let Some(c) = c {
                    c.kind_type = type_of(t).or(c.kind_type);
                    c.unit = a.get("unit").cloned().or(c.unit.take());
                }
            }
            t if parent == "Parameter" => {
                let name = at.in_parameter.clone().unwrap_or_default();
                let what = format!("parameter {name:?}");
                let text = required(a, "value", &what)?;
                let value = match t {
                    "Real" => ParameterValue::Real(number(text, &what)?),
                    "Integer" => ParameterValue::Integer(number(text, &what)?),
                    "Boolean" => ParameterValue::Boolean(match text {
                        "true" | "1" => true,
                        "false" | "0" => false,
                        _ => return Err(format!("{what} = {text:?} is not a Boolean")),
                    }),
                    "String" => ParameterValue::String(text.to_string()),
                    other => return Err(format!("{what} has the unsupported type {other}")),
                };
                if let Some(comp) = self.components.last_mut() {
                    comp.parameters.push((name, value));
                }
            }
            _ => {}
        }
        Ok(())
    }

    fn close(&mut self, at: &mut Cursor, local: &str) {
        match local {
            "Component" => at.in_component = false,
            "Parameter" => at.in_parameter = None,
            "System" => at.systems -= 1,
            _ => {}
        }
    }

    /// The component named `name`.
    pub fn component(&self, name: &str) -> Option<&Component> {
        self.components.iter().find(|c| c.name == name)
    }
}
