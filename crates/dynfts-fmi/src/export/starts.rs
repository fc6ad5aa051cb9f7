//! Start values carried in the FMU's resources, `resources/startValues.txt`, applied at
//! fmi2Instantiate and again at fmi2Reset. A system packager (an SSP's copy of an FMU)
//! writes the system's parameter values there, and the same values as the copy's start
//! attributes, so that masters which ignore the SSP's parameter bindings still run the
//! system as designed. Without the file the model's own start values stand.
//!
//! One `name = value` per line; `#` starts a comment. Reals are decimal numbers,
//! Integers whole numbers, Booleans `true` or `false`.

use crate::variable::{Kind, Variable};
use std::path::PathBuf;

/// The file read from the resources folder.
pub const FILE: &str = "startValues.txt";

/// Largest start-value file read [bytes]: a list of parameters, not data.
const MAX_BYTES: u64 = 1 << 20;

/// One start value, typed as its variable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Start {
    /// A Real's value.
    Real(f64),
    /// An Integer's (or Enumeration's) value.
    Integer(i32),
    /// A Boolean's value.
    Boolean(bool),
}

/// The folder a `fmuResourceLocation` names: a `file:` URI (`file:///dir/`,
/// `file:/dir`, `file://localhost/dir`, percent-encoded) or a plain path. None for
/// another scheme.
///
/// ```
/// use dynfts_fmi::export::starts::resource_dir;
/// use std::path::PathBuf;
/// let dir = resource_dir("file:///tmp/fmu%20one/resources/");
/// assert_eq!(dir, Some(PathBuf::from("/tmp/fmu one/resources/")));
/// assert_eq!(resource_dir("file:/tmp/r"), Some(PathBuf::from("/tmp/r")));
/// assert_eq!(resource_dir("http://example.com/r"), None);
/// ```
pub fn resource_dir(location: &str) -> Option<PathBuf> {
    let path = match location.strip_prefix("file:") {
        Some(rest) => {
            let rest = rest.strip_prefix("//localhost").unwrap_or(rest);
            // file:///dir has an empty authority; file:/dir has none.
            rest.strip_prefix("//").unwrap_or(rest)
        }
        None if location.contains("://") => return None,
        None => location,
    };
    percent_decode(path).map(PathBuf::from)
}

fn percent_decode(text: &str) -> Option<String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// The start values of `text` (the file's contents) for `variables`, in file order.
/// Refuses an unknown name, a value of the wrong type, or a variable that cannot be set
/// before initialisation, naming the line.
///
/// ```
/// use dynfts_fmi::export::starts::{Start, parse};
/// use dynfts_fmi::variable::{fixed, integer, output};
/// let vars = [fixed("beam.EI", 2), integer("modes", 7), output("force", 10)];
/// let starts = parse("# the system's values\nbeam.EI = 2.5\nmodes=12\n", &vars).unwrap();
/// assert_eq!(starts, [(2, Start::Real(2.5)), (7, Start::Integer(12))]);
/// let e = parse("force = 1", &vars).unwrap_err();
/// assert!(e.contains("line 1: 'force' (causality output"), "{e}");
/// ```
pub fn parse(text: &str, variables: &[Variable]) -> Result<Vec<(u32, Start)>, String> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let at = |m: String| format!("{FILE}, line {}: {m}", i + 1);
        let (name, value) = line
            .split_once('=')
            .ok_or_else(|| at(format!("expected NAME = VALUE, not '{line}'")))?;
        let (name, value) = (name.trim(), value.trim());
        let v = variables
            .iter()
            .find(|v| v.name == name)
            .ok_or_else(|| at(format!("no variable is named '{name}'")))?;
        if !v.settable(false) {
            return Err(at(format!(
                "'{name}' (causality {}, variability {}) takes no start value: only \
                 parameters and inputs do",
                v.causality, v.variability
            )));
        }
        let start = match v.kind {
            Kind::Real => value
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .map(Start::Real),
            Kind::Integer | Kind::Enumeration => value.parse::<i32>().ok().map(Start::Integer),
            Kind::Boolean => match value {
                "true" => Some(Start::Boolean(true)),
                "false" => Some(Start::Boolean(false)),
                _ => None,
            },
            Kind::String => None,
        }
        .ok_or_else(|| {
            at(format!(
                "'{value}' is not a {:?} value for '{name}'",
                v.kind
            ))
        })?;
        out.push((v.vr, start));
    }
    Ok(out)
}

/// The start values in `location`'s [`FILE`], if the FMU carries one.
pub fn read(location: Option<&str>, variables: &[Variable]) -> Result<Vec<(u32, Start)>, String> {
    let Some(dir) = location.and_then(resource_dir) else {
        return Ok(Vec::new());
    };
    let path = dir.join(FILE);
    let Ok(meta) = std::fs::metadata(&path) else {
        return Ok(Vec::new());
    };
    if meta.len() > MAX_BYTES {
        return Err(format!(
            "{} is {} bytes, more than the {MAX_BYTES} a start-value file may have",
            path.display(),
            meta.len()
        ));
    }
    let text = std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    parse(&text, variables)
}
