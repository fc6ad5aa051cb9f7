//! What drives a run: typed `NAME=VALUE` settings, and the rows of input values from a
//! CSV or from the simulated rig built on the FMU's own beam.

use super::import::description::{ModelDescription, ScalarVariable};
use super::import::{Instance, check};
use crate::beam::Beam;
use crate::error::{Error, Result};
use crate::fmi::types::Status;
use crate::fmi::variable::{Causality, Kind, Variability};
use crate::io::record::read_table_with_booleans;
use crate::rig::{RigRecord, Scenario};
use std::collections::BTreeMap;
use std::ffi::{CString, c_int};
use std::path::Path;

/// The Real input a scenario drives with the rig's strain.
pub const STRAIN_INPUT: &str = "strain";

/// The parameters a scenario reads to simulate the FMU's beam, in [`Beam`]'s order, then
/// the gauge position h [m] and strain per curvature c [m] (DynamicForceSensor's names).
pub const BEAM_PARAMETERS: [&str; 6] = [
    "beam.length",
    "beam.EI",
    "beam.massPerLength",
    "beam.damping",
    "gauge.position",
    "gauge.strainPerCurvature",
];

/// The column of an `--input` CSV that holds the true force [N] (a rig record's), when
/// the FMU has no input of that name.
pub const TRUTH_COLUMN: &str = "force";

/// A parameter an FMU may declare with its estimate's delay [samples] beyond the one
/// step every estimate lags (DynamicForceSensor: the Kalman filter's lag).
pub const DELAY_PARAMETER: &str = "estimator.delaySamples";

/// A --set value, typed by the model description.
#[derive(Clone, Debug)]
pub enum Value {
    /// For a Real.
    Real(f64),
    /// For an Integer or Enumeration.
    Integer(c_int),
    /// For a Boolean.
    Boolean(bool),
    /// For a String.
    String(String),
}

impl Value {
    /// The value as the message of a refused setting prints it.
    pub fn text(&self) -> String {
        match self {
            Value::Real(v) => format!("{v:?}"),
            Value::Integer(v) => v.to_string(),
            Value::Boolean(v) => v.to_string(),
            Value::String(v) => v.clone(),
        }
    }
}

/// Parses `NAME=VALUE` against the model description: a parameter or input, typed.
pub fn parse_set(md: &ModelDescription, arg: &str) -> Result<(ScalarVariable, Value)> {
    let bad = |m: String| Error::InvalidParameter {
        name: "--set".into(),
        value: arg.into(),
        valid: m,
    };
    let (name, text) = arg
        .split_once('=')
        .ok_or_else(|| bad("NAME=VALUE, e.g. --set alpha=2".into()))?;
    let v = md.variable(name.trim()).ok_or_else(|| {
        let params: Vec<&str> = md
            .with_causality(Causality::Parameter)
            .map(|v| v.name.as_str())
            .collect();
        bad(format!(
            "a variable of the FMU; it has no '{}' (its parameters: {})",
            name.trim(),
            params.join(", ")
        ))
    })?;
    if !(v.causality == Causality::Parameter || v.causality == Causality::Input)
        || v.variability == Variability::Constant
    {
        return Err(bad(format!(
            "a parameter or input; '{}' is a {} {} variable",
            v.name, v.variability, v.causality
        )));
    }
    let t = text.trim();
    let value = match v.kind {
        Kind::Real => Value::Real(
            t.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("a finite number: {} is a Real", v.name)))?,
        ),
        Kind::Integer | Kind::Enumeration => Value::Integer(
            t.parse::<c_int>()
                .map_err(|_| bad(format!("an integer: {} is an Integer", v.name)))?,
        ),
        Kind::Boolean => Value::Boolean(match t {
            "true" | "1" => true,
            "false" | "0" => false,
            _ => return Err(bad(format!("true or false: {} is a Boolean", v.name))),
        }),
        Kind::String => Value::String(t.to_string()),
    };
    Ok((v.clone(), value))
}

/// Sets one typed value; the raw fmi2Status.
pub fn apply(inst: &mut Instance, v: &ScalarVariable, value: &Value) -> c_int {
    match value {
        Value::Real(x) => inst.set_real(&[v.vr], &[*x]),
        Value::Integer(x) => inst.set_integer(&[v.vr], &[*x]),
        Value::Boolean(x) => inst.set_boolean(&[v.vr], &[*x as c_int]),
        Value::String(x) => {
            inst.set_string(&[v.vr], &[CString::new(x.as_str()).unwrap_or_default()])
        }
    }
}

/// Where the inputs come from: rows of (time, one value per driven input).
pub struct Drive {
    /// Row times [s], increasing.
    pub time: Vec<f64>,
    /// Input variables driven, with one column each.
    pub inputs: Vec<ScalarVariable>,
    /// One column of values per input.
    pub columns: Vec<Vec<f64>>,
    /// For scenarios: the true force per row [N].
    pub truth: Option<Vec<f64>>,
    /// What drives the run, for the metadata.
    pub describe: String,
    /// Further metadata of the drive.
    pub extra: BTreeMap<String, String>,
}

impl Drive {
    /// Reads a CSV: `time` first, then columns named after inputs of the FMU.
    pub fn from_csv(md: &ModelDescription, path: &Path) -> Result<Drive> {
        let name = path.display().to_string();
        let file = std::fs::File::open(path).map_err(|e| Error::Io(format!("{name}: {e}")))?;
        let booleans: Vec<&str> = md
            .with_causality(Causality::Input)
            .filter(|v| v.kind == Kind::Boolean)
            .map(|v| v.name.as_str())
            .collect();
        let table =
            read_table_with_booleans(&name, std::io::BufReader::new(file), None, &booleans)?;
        let mut inputs = Vec::new();
        let mut columns = Vec::new();
        let mut truth = None;
        let mut table_columns = table.columns.into_iter();
        let time = table_columns.next().expect("time column");
        for (col, values) in table.header[1..].iter().zip(table_columns) {
            match md.variable(col) {
                Some(v) if v.causality == Causality::Input => {
                    inputs.push(v.clone());
                    columns.push(values);
                }
                // A rig record's force, which the FMU estimates: the truth to score against.
                _ if col == TRUTH_COLUMN && truth.is_none() => truth = Some(values),
                _ => {
                    let names: Vec<&str> = md
                        .with_causality(Causality::Input)
                        .map(|v| v.name.as_str())
                        .collect();
                    return Err(Error::Data {
                        source: name,
                        line: 1,
                        message: format!(
                            "column '{col}' matches no input of the FMU (its inputs: {}; a \
                             '{TRUTH_COLUMN}' column is the true force to score against)",
                            names.join(", ")
                        ),
                    });
                }
            }
        }
        if time.len() < 2 {
            return Err(Error::Data {
                source: name,
                line: 0,
                message: "at least 2 rows are needed".into(),
            });
        }
        if time[0] < 0.0 {
            return Err(Error::Data {
                source: name,
                line: 2,
                message: "time must start at or after 0 s (log time counts from t = 0)".into(),
            });
        }
        Ok(Drive {
            time,
            inputs,
            columns,
            truth,
            describe: format!("input {name}"),
            extra: BTreeMap::new(),
        })
    }

    /// The rig's record on the FMU's beam (read from `inst` in initialisation mode), with
    /// its strain on [`STRAIN_INPUT`] and its force as the truth. `record` simulates the
    /// rig on (beam, h [m], c [m], default sampling period [s]); `fail` names the FMU in
    /// an error.
    pub fn from_scenario(
        inst: &mut Instance,
        md: &ModelDescription,
        scenario: Scenario,
        seed: u64,
        record: &dyn Fn(&Beam, f64, f64, f64) -> Result<RigRecord>,
        fail: &dyn Fn(String) -> Error,
    ) -> Result<Drive> {
        let (beam, h, c) = fmu_beam(inst, md).map_err(fail)?;
        let default_dt = md.default_step.unwrap_or(0.0005);
        let rig = record(&beam, h, c, default_dt)?;
        let mut extra = BTreeMap::new();
        extra.insert("scenario.plantModes".into(), rig.plant_modes.to_string());
        extra.insert("scenario.dt".into(), format!("{:?}", rig.dt));
        extra.insert("scenario.noise".into(), format!("{:?}", rig.noise));
        extra.insert("scenario.amplitude".into(), format!("{:?}", rig.amplitude));
        extra.insert("scenario.seed".into(), seed.to_string());
        if let Some(adc) = rig.adc {
            extra.insert("scenario.adcBits".into(), adc.bits.to_string());
            extra.insert("scenario.adcRange".into(), format!("{:?}", adc.range));
            extra.insert("scenario.adcClipped".into(), rig.clipped.to_string());
        }
        Ok(Drive {
            time: rig.time,
            inputs: vec![md.variable(STRAIN_INPUT).expect("checked").clone()],
            columns: vec![rig.strain],
            truth: Some(rig.force),
            describe: format!("scenario {}", scenario.name()),
            extra,
        })
    }

    /// Sets the inputs of row `row` (copied into `buf`); the worst raw status.
    pub fn set_inputs(&self, inst: &mut Instance, row: usize, buf: &mut [f64]) -> c_int {
        for (b, c) in buf.iter_mut().zip(&self.columns) {
            *b = c[row];
        }
        let mut worst = Status::Ok as c_int;
        for (v, x) in self.inputs.iter().zip(buf.iter()) {
            let s = match v.kind {
                Kind::Real => inst.set_real(&[v.vr], &[*x]),
                Kind::Integer | Kind::Enumeration => inst.set_integer(&[v.vr], &[*x as c_int]),
                Kind::Boolean => inst.set_boolean(&[v.vr], &[(*x != 0.0) as c_int]),
                Kind::String => Status::Ok as c_int,
            };
            worst = worst.max(s);
        }
        worst
    }
}

/// Whether the FMU has the Real input a scenario drives.
pub fn has_strain_input(md: &ModelDescription) -> bool {
    matches!(md.variable(STRAIN_INPUT),
        Some(v) if v.causality == Causality::Input && v.kind == Kind::Real)
}

/// The beam the FMU models, read in initialisation mode (parameters set by then).
fn fmu_beam(
    inst: &mut Instance,
    md: &ModelDescription,
) -> std::result::Result<(Beam, f64, f64), String> {
    let mut v = [0.0; 6];
    for (i, n) in BEAM_PARAMETERS.iter().enumerate() {
        let var = md.variable(n).ok_or_else(|| format!("--scenario needs the FMU parameter {n} to simulate its beam; this FMU has none (use --input)"))?;
        check("fmi2GetReal", inst.get_real(&[var.vr], &mut v[i..i + 1]))?;
    }
    Ok((
        Beam {
            length: v[0],
            ei: v[1],
            mass_per_length: v[2],
            damping: v[3],
        },
        v[4],
        v[5],
    ))
}
