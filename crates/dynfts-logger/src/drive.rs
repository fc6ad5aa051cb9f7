//! What drives a run: typed `NAME=VALUE` settings, and the rows of input values from a
//! CSV or from the simulated rig built on the FMU's own beam.

use super::import::description::{ModelDescription, ScalarVariable};
use super::import::{Instance, check};
use dynfts_core::beam::Beam;
use dynfts_core::error::{Error, Result};
use dynfts_core::model::multi::{Gauge, Load, MultiModel};
use dynfts_core::model::{Damping, ExperimentalModes, GaugeModes, ModalModel, MomentModes};
use dynfts_core::rig::multi::MultiRecord;
use dynfts_core::rig::{RigStream, Scenario};
use dynfts_fmi::types::Status;
use dynfts_fmi::variable::{Causality, Kind, Variability};
use dynfts_io::record::read_table_with_booleans;
use std::collections::BTreeMap;
use std::ffi::{CString, c_int};
use std::path::Path;

/// The Real input a scenario drives with the rig's strain.
pub const STRAIN_INPUT: &str = "strain";

/// The sensor FMU's grey-box ends, in `Boundary`'s field order (read where declared).
pub const BOUNDARY_PARAMETERS: [&str; 4] = [
    "beam.clampRotationCompliance",
    "beam.clampTranslationCompliance",
    "beam.tipMass",
    "beam.tipInertia",
];

/// The parameters a scenario reads to simulate the FMU's beam, in [`Beam`]'s order, then
/// the gauge position h \[m\] and strain per curvature c \[m\] (DynamicForceSensor's names).
pub const BEAM_PARAMETERS: [&str; 6] = [
    "beam.length",
    "beam.EI",
    "beam.massPerLength",
    "beam.damping",
    "gauge.position",
    "gauge.strainPerCurvature",
];

/// The column of an `--input` CSV that holds the true force \[N\] (a rig record's), when
/// the FMU has no input of that name.
pub const TRUTH_COLUMN: &str = "force";
/// The column that holds the true moment [N m] (a several-gauge rig record's).
pub const MOMENT_TRUTH_COLUMN: &str = "moment";

/// A parameter an FMU may declare with its estimate's delay \[samples\] beyond the one
/// step every estimate lags (DynamicForceSensor: the Kalman filter's lag).
pub const DELAY_PARAMETER: &str = "estimator.delaySamples";

/// Records a rig stream on the FMU's plant at a default sampling period \[s\].
pub type RecordStream = dyn Fn(&FmuPlant, f64) -> Result<RigStream>;
/// Records the several-gauge rig on the FMU's plant at a default sampling period \[s\].
pub type RecordMulti = dyn Fn(&FmuPlant, f64) -> Result<MultiRecord>;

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
    /// For an FMI 3.0 integer of any width (set as a double: exact to 2^53 and at the
    /// type's extremes).
    Wide(i128),
}

impl Value {
    /// The value as the message of a refused setting prints it.
    pub fn text(&self) -> String {
        match self {
            Value::Real(v) => format!("{v:?}"),
            Value::Integer(v) => v.to_string(),
            Value::Wide(v) => v.to_string(),
            Value::Boolean(v) => v.to_string(),
            Value::String(v) => v.clone(),
        }
    }
}

/// Parses `NAME=VALUE` against the model description: a parameter or input, typed.
pub fn parse_set(md: &ModelDescription, arg: &str) -> Result<(ScalarVariable, Value)> {
    parse_setting(md, arg, "--set")
}

/// [`parse_set`] of a setting from `origin` (`--set`, or `--params FILE` for a parameter
/// file's `fmu` entries), which the errors name.
pub fn parse_setting(
    md: &ModelDescription,
    arg: &str,
    origin: &str,
) -> Result<(ScalarVariable, Value)> {
    let shown = dynfts_io::record::excerpt(arg);
    let bad = |m: String| Error::Refused(format!("{origin} {shown}: {m}"));
    let (name, text) = arg
        .split_once('=')
        .ok_or_else(|| bad("expected NAME=VALUE, e.g. --set alpha=2".into()))?;
    let name = name.trim();
    let v = md.variable(name).ok_or_else(|| {
        let settable: Vec<&str> = md
            .variables
            .iter()
            .filter(|v| matches!(v.causality, Causality::Parameter | Causality::Input))
            .map(|v| v.name.as_str())
            .collect();
        let hint = match dynfts_core::validate::nearest(name, &settable) {
            Some(n) => format!("; did you mean '{n}'?"),
            None => {
                let list: Vec<&str> = settable.iter().take(20).copied().collect();
                format!(
                    "; its parameters and inputs: {}{}",
                    list.join(", "),
                    if settable.len() > 20 {
                        format!(
                            ", ... ({} in all; the modelDescription.xml lists them)",
                            settable.len()
                        )
                    } else {
                        String::new()
                    }
                )
            }
        };
        let what = if origin == "--set" {
            "the FMU has no".to_string()
        } else {
            "this key of the file's \"fmu\" table names no variable of the FMU".to_string()
        };
        let name = dynfts_io::record::excerpt(name);
        if origin == "--set" {
            bad(format!("{what} '{name}' among its variables{hint}"))
        } else {
            bad(format!("{what} '{name}'{hint}"))
        }
    })?;
    if v.causality == Causality::StructuralParameter {
        return Err(bad(format!(
            "'{}' is a structural parameter (it sizes arrays); this master keeps its start \
             value",
            v.name
        )));
    }
    if !(v.causality == Causality::Parameter || v.causality == Causality::Input)
        || v.variability == Variability::Constant
    {
        return Err(bad(format!(
            "'{}' is a {} {} variable; only parameters and inputs can be set",
            v.name, v.variability, v.causality
        )));
    }
    let t = text.trim();
    // An FMI 3.0 integer takes its type's range (Int8 to UInt64, Enumeration as Int64).
    if let Some((lo, hi)) = v.fmi3.and_then(|s| s.ty.integer_range()) {
        let x = t
            .parse::<i128>()
            .ok()
            .or_else(|| {
                t.parse::<f64>()
                    .ok()
                    .filter(|x| x.fract() == 0.0 && x.is_finite() && x.abs() < 2f64.powi(64))
                    .map(|x| x as i128)
            })
            .filter(|x| (lo..=hi).contains(x))
            .ok_or_else(|| {
                bad(format!(
                    "{} is an {} and takes an integer from {lo} to {hi}, not '{}'",
                    v.name,
                    v.fmi3.expect("FMI 3.0").ty.as_str(),
                    dynfts_io::record::excerpt(t)
                ))
            })?;
        return Ok((v.clone(), Value::Wide(x)));
    }
    let value = match v.kind {
        Kind::Real => Value::Real(t.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(
            || {
                bad(format!(
                    "{} is a Real and takes a finite number, not '{}'",
                    v.name,
                    dynfts_io::record::excerpt(t)
                ))
            },
        )?),
        // An integral number written as a float (3.0, as JSON files hold it) is the integer.
        Kind::Integer | Kind::Enumeration => Value::Integer(
            t.parse::<c_int>()
                .ok()
                .or_else(|| {
                    t.parse::<f64>()
                        .ok()
                        .filter(|x| x.fract() == 0.0 && x.abs() <= c_int::MAX as f64)
                        .map(|x| x as c_int)
                })
                .ok_or_else(|| {
                    bad(format!(
                        "{} is an Integer and takes an integer, not '{}'",
                        v.name,
                        dynfts_io::record::excerpt(t)
                    ))
                })?,
        ),
        Kind::Boolean => Value::Boolean(match t {
            "true" | "1" => true,
            "false" | "0" => false,
            _ => {
                return Err(bad(format!(
                    "{} is a Boolean and takes true or false, not '{}'",
                    v.name,
                    dynfts_io::record::excerpt(t)
                )));
            }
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
        Value::Wide(x) => inst.set_real(&[v.vr], &[*x as f64]),
        Value::Boolean(x) => inst.set_boolean(&[v.vr], &[*x as c_int]),
        Value::String(x) => {
            inst.set_string(&[v.vr], &[CString::new(x.as_str()).unwrap_or_default()])
        }
    }
}

/// How a drive's inputs move over a communication step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum InputHold {
    /// Straight lines between the samples: each sample's slope to the next is sent with
    /// fmi2SetRealInputDerivatives to FMUs that declare canInterpolateInputs.
    First,
    /// Each sample held over the step.
    Zero,
}

impl InputHold {
    /// The flag's value, as the metadata records it.
    pub fn name(self) -> &'static str {
        match self {
            InputHold::First => "first",
            InputHold::Zero => "zero",
        }
    }
}

/// Where the inputs come from: rows of (time, one value per driven input), read in order,
/// one row at a time (a scenario is generated as it goes, in O(1) memory).
pub struct Drive {
    /// Input variables driven, one value each per row.
    pub inputs: Vec<ScalarVariable>,
    /// What drives the run, for the metadata.
    pub describe: String,
    /// Further metadata of the drive.
    pub extra: BTreeMap<String, String>,
    rows: Rows,
    len: u64,
    k: u64,
    time: f64,
    prev_time: f64,
    values: Vec<f64>,
    /// Send each Real input's slope to the next row (CSV rows only).
    first_order_hold: bool,
}

/// The rows behind a drive.
enum Rows {
    /// A CSV, read whole: times, one column per input, and the truth if it has one.
    Table {
        time: Vec<f64>,
        columns: Vec<Vec<f64>>,
        truth: Option<Vec<f64>>,
        moment_truth: Option<Vec<f64>>,
    },
    /// The simulated rig, with the truths the delayed scores still need.
    Rig {
        stream: Box<RigStream>,
        truth: std::collections::VecDeque<f64>,
        first_truth: f64,
        keep: usize,
    },
}

/// Longest estimate delay a streamed drive keeps the truth for \[steps\].
pub const MAX_DELAY_STEPS: usize = 1 << 20;

impl Drive {
    /// No inputs driven: the communication points from `start` to `stop` \[s\] every `step`
    /// \[s\] (the last one short when the step does not divide the span), as a master runs
    /// an FMU that needs no drive. The inputs keep their start values.
    ///
    /// ```
    /// let mut drive = dynfts_logger::drive::Drive::from_times(0.0, 1.0, 0.3)?;
    /// let mut times = vec![drive.time()];
    /// while drive.advance() {
    ///     times.push(drive.time());
    /// }
    /// assert_eq!(times.len() as u64, drive.len());
    /// assert_eq!(times.last(), Some(&1.0)); // the last step is short: 0.9 s to 1 s
    /// # Ok::<(), dynfts_core::error::Error>(())
    /// ```
    pub fn from_times(start: f64, stop: f64, step: f64) -> Result<Drive> {
        let bad = |m: String| Error::Refused(m);
        if !(start.is_finite() && start >= 0.0) {
            return Err(bad(format!(
                "the start time {start} s must be finite and not negative (log time counts \
                 from t = 0)"
            )));
        }
        if !(stop.is_finite() && stop > start) {
            return Err(bad(format!(
                "the stop time {stop} s must be finite and after the start time {start} s"
            )));
        }
        if !(step.is_finite() && step > 0.0) {
            return Err(bad(format!(
                "the step {step} s must be positive and finite"
            )));
        }
        let steps = ((stop - start) / step - 1e-9).ceil().max(1.0);
        if steps > 1e9 {
            return Err(bad(format!(
                "{steps} steps of {step} s from {start} s to {stop} s: too many; give a \
                 coarser --dt or a shorter --duration"
            )));
        }
        let mut time: Vec<f64> = (0..steps as u64).map(|k| start + k as f64 * step).collect();
        time.push(stop);
        let len = time.len() as u64;
        Ok(Drive {
            inputs: Vec::new(),
            describe: format!("no input: {start} s to {stop} s every {step} s"),
            extra: BTreeMap::new(),
            rows: Rows::Table {
                time,
                columns: Vec::new(),
                truth: None,
                moment_truth: None,
            },
            len,
            k: 0,
            time: start,
            prev_time: start,
            values: Vec::new(),
            first_order_hold: false,
        })
    }

    /// The rows of a CSV: `time` first, then columns named after the FMU's inputs (exactly,
    /// or the one name that matches but for case), and optionally the truth columns
    /// [`TRUTH_COLUMN`] and [`MOMENT_TRUTH_COLUMN`] to score against.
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
        let mut moment_truth = None;
        let mut table_columns = table.columns.into_iter();
        let time = table_columns.next().expect("time column");
        for (col, values) in table.header[1..].iter().zip(table_columns) {
            // The exact name, else the one name that matches but for case.
            let variable = md.variable(col).or_else(|| {
                let mut alike = md
                    .variables
                    .iter()
                    .filter(|v| v.name.eq_ignore_ascii_case(col));
                match (alike.next(), alike.next()) {
                    (Some(v), None) => Some(v),
                    _ => None,
                }
            });
            match variable {
                Some(v) if v.causality == Causality::Input => {
                    inputs.push(v.clone());
                    columns.push(values);
                }
                // A rig record's force, which the FMU estimates: the truth to score against.
                _ if col.eq_ignore_ascii_case(TRUTH_COLUMN) && truth.is_none() => {
                    truth = Some(values)
                }
                // A several-gauge rig record's moment: the truth of the moment outputs.
                _ if col.eq_ignore_ascii_case(MOMENT_TRUTH_COLUMN) && moment_truth.is_none() => {
                    moment_truth = Some(values)
                }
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
        let len = time.len() as u64;
        let (t0, values) = (time[0], columns.iter().map(|c| c[0]).collect());
        Ok(Drive {
            inputs,
            describe: format!("input {name}"),
            extra: BTreeMap::new(),
            rows: Rows::Table {
                time,
                columns,
                truth,
                moment_truth,
            },
            len,
            k: 0,
            time: t0,
            prev_time: t0,
            values,
            first_order_hold: false,
        })
    }

    /// The rig's record on the FMU's beam (read from `inst` in initialisation mode), with
    /// its strain on [`STRAIN_INPUT`] and its force as the truth. `record` simulates the
    /// rig on the FMU's plant with a default sampling period \[s\]; `fail` names the FMU in
    /// an error.
    pub fn from_scenario(
        inst: &mut Instance,
        md: &ModelDescription,
        (scenario, seed): (Scenario, u64),
        (record, record_multi): (&RecordStream, &RecordMulti),
        fail: &dyn Fn(String) -> Error,
    ) -> Result<Drive> {
        let plant = fmu_beam(inst, md).map_err(fail)?;
        let default_dt = md.default_step.unwrap_or(0.0005);
        if plant.gauges.len() > 1 || plant.loads > 1 {
            return Drive::from_multi_record(md, &plant, scenario, seed, record_multi, default_dt);
        }
        let mut rig = record(&plant, default_dt)?;
        let mut extra = BTreeMap::new();
        extra.insert("scenario.plantModes".into(), rig.plant_modes.to_string());
        extra.insert("scenario.dt".into(), format!("{:?}", rig.dt));
        extra.insert("scenario.noise".into(), format!("{:?}", rig.noise));
        extra.insert("scenario.amplitude".into(), format!("{:?}", rig.amplitude));
        extra.insert("scenario.seed".into(), seed.to_string());
        if let Some(adc) = rig.adc {
            extra.insert("scenario.adcBits".into(), adc.bits.to_string());
            extra.insert("scenario.adcRange".into(), format!("{:?}", adc.range));
        }
        let first = rig
            .next_sample()
            .expect("a rig record has 2 samples or more");
        let len = rig.samples;
        Ok(Drive {
            inputs: vec![sensor_variable(md, STRAIN_INPUT).expect("checked").clone()],
            describe: format!("scenario {}", scenario.name()),
            extra,
            rows: Rows::Rig {
                stream: Box::new(rig),
                truth: std::collections::VecDeque::from([first.force]),
                first_truth: first.force,
                keep: 0,
            },
            len,
            k: 0,
            time: first.time,
            prev_time: first.time,
            values: vec![first.strain],
            first_order_hold: false,
        })
    }

    /// The several-gauge rig's record (in memory) on the FMU's plant, as table rows: every
    /// gauge's strain on its input (`strain`, `gauge2.strain`, ...), the force and the
    /// moment as the truths.
    fn from_multi_record(
        md: &ModelDescription,
        plant: &FmuPlant,
        scenario: Scenario,
        seed: u64,
        record: &dyn Fn(&FmuPlant, f64) -> Result<MultiRecord>,
        default_dt: f64,
    ) -> Result<Drive> {
        let rec = record(plant, default_dt)?;
        let mut inputs = Vec::with_capacity(plant.gauges.len());
        for k in 1..=plant.gauges.len() {
            let name = if k == 1 {
                STRAIN_INPUT.to_string()
            } else {
                format!("gauge{k}.strain")
            };
            let v = sensor_variable(md, &name).ok_or_else(|| {
                Error::Refused(format!(
                    "the FMU selects {} gauges but declares no input {name}",
                    plant.gauges.len()
                ))
            })?;
            inputs.push(v.clone());
        }
        let mut extra = BTreeMap::new();
        extra.insert("scenario.gauges".into(), plant.gauges.len().to_string());
        extra.insert("scenario.loads".into(), plant.loads.to_string());
        extra.insert("scenario.seed".into(), seed.to_string());
        extra.insert(
            "scenario.noise".into(),
            format!("{:?}", rec.noise.first().copied().unwrap_or(0.0)),
        );
        let len = rec.time.len() as u64;
        let (t0, values) = (rec.time[0], rec.strain.iter().map(|c| c[0]).collect());
        let mut loads = rec.loads.into_iter();
        let force = loads.next();
        let moment = loads.next();
        Ok(Drive {
            inputs,
            describe: format!(
                "scenario {} on {} gauges",
                scenario.name(),
                plant.gauges.len()
            ),
            extra,
            rows: Rows::Table {
                time: rec.time,
                columns: rec.strain,
                truth: force,
                moment_truth: moment,
            },
            len,
            k: 0,
            time: t0,
            prev_time: t0,
            values,
            first_order_hold: false,
        })
    }

    /// Rows in all.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Whether it has no rows (never: a drive has two or more).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Index of the current row.
    pub fn row(&self) -> u64 {
        self.k
    }

    /// The current row's time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The previous row's time \[s\] (the current one's at row 0).
    pub fn prev_time(&self) -> f64 {
        self.prev_time
    }

    /// The current row's input values.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Whether the rows carry the true moment (then the moment outputs are scored too).
    pub fn has_moment_truth(&self) -> bool {
        matches!(
            &self.rows,
            Rows::Table {
                moment_truth: Some(_),
                truth: Some(_),
                ..
            }
        )
    }

    /// The true moment [N m] `delay` rows before the current one (0 without it).
    pub fn moment_truth_delayed(&self, delay: usize) -> f64 {
        let back = (self.k as usize).min(delay);
        match &self.rows {
            Rows::Table {
                moment_truth: Some(t),
                ..
            } => t[self.k as usize - back],
            _ => 0.0,
        }
    }

    /// Whether the rows carry the true force.
    pub fn has_truth(&self) -> bool {
        match &self.rows {
            Rows::Table { truth, .. } => truth.is_some(),
            Rows::Rig { .. } => true,
        }
    }

    /// Keeps the truth `delay` rows back (call before the first [`Drive::advance`]).
    pub fn keep_truth(&mut self, delay: usize) -> Result<()> {
        if let Rows::Rig { keep, .. } = &mut self.rows {
            if delay > MAX_DELAY_STEPS {
                return Err(Error::InvalidParameter {
                    name: "--estimate-delay".into(),
                    value: delay.to_string(),
                    valid: format!("at most {MAX_DELAY_STEPS} steps"),
                });
            }
            *keep = (*keep).max(delay);
        }
        Ok(())
    }

    /// The true force \[N\] `delay` rows before the current one (row 0's before that).
    pub fn truth_delayed(&self, delay: usize) -> f64 {
        let back = (self.k as usize).min(delay);
        match &self.rows {
            Rows::Table { truth, .. } => truth.as_ref().map_or(0.0, |t| t[self.k as usize - back]),
            Rows::Rig {
                truth, first_truth, ..
            } => {
                if back >= truth.len() {
                    *first_truth
                } else {
                    truth[truth.len() - 1 - back]
                }
            }
        }
    }

    /// Moves to the next row; false after the last.
    pub fn advance(&mut self) -> bool {
        if self.k + 1 >= self.len {
            return false;
        }
        self.k += 1;
        self.prev_time = self.time;
        let k = self.k as usize;
        match &mut self.rows {
            Rows::Table { time, columns, .. } => {
                self.time = time[k];
                for (v, c) in self.values.iter_mut().zip(columns.iter()) {
                    *v = c[k];
                }
            }
            Rows::Rig {
                stream,
                truth,
                keep,
                ..
            } => {
                let x = stream.next_sample().expect("len samples");
                self.time = x.time;
                self.values[0] = x.strain;
                truth.push_back(x.force);
                if truth.len() > *keep + 1 {
                    truth.pop_front();
                }
            }
        }
        true
    }

    /// What the drive learnt by the end of the run, for the summary.
    pub fn summary(&self) -> BTreeMap<String, String> {
        let mut out = BTreeMap::new();
        if let Rows::Rig { stream, .. } = &self.rows
            && stream.adc.is_some()
        {
            out.insert("scenario.adcClipped".into(), stream.clipped.to_string());
        }
        out
    }

    /// With `on`, a CSV drive also sends each Real input's slope to the next row
    /// (fmi2SetRealInputDerivatives, order 1): for an FMU that declares
    /// canInterpolateInputs. A scenario drive holds (its next sample is not drawn yet).
    pub fn set_first_order_hold(&mut self, on: bool) {
        self.first_order_hold = on;
    }

    /// Sets the current row's inputs (and with the first-order hold their slopes); the
    /// worst raw status.
    pub fn set_inputs(&self, inst: &mut Instance) -> c_int {
        let mut worst = Status::Ok as c_int;
        for (v, x) in self.inputs.iter().zip(&self.values) {
            let s = match v.kind {
                // FMI 3.0's numeric types all take doubles (rounded, saturating at the type).
                _ if v.fmi3.is_some() && v.kind != Kind::String => inst.set_real(&[v.vr], &[*x]),
                Kind::Real => inst.set_real(&[v.vr], &[*x]),
                Kind::Integer | Kind::Enumeration => inst.set_integer(&[v.vr], &[*x as c_int]),
                Kind::Boolean => inst.set_boolean(&[v.vr], &[(*x != 0.0) as c_int]),
                Kind::String => Status::Ok as c_int,
            };
            worst = worst.max(s);
        }
        let k = self.k as usize;
        if let Rows::Table { time, columns, .. } = &self.rows
            && self.first_order_hold
            && k + 1 < time.len()
        {
            let h = time[k + 1] - time[k];
            for (v, c) in self.inputs.iter().zip(columns) {
                if v.kind == Kind::Real {
                    let slope = (c[k + 1] - c[k]) / h;
                    worst = worst.max(inst.set_real_input_derivatives(&[v.vr], &[1], &[slope]));
                }
            }
        }
        worst
    }
}

/// The sensor's variable `name` as its FMI 2.0 description spells it. Its FMI 3.0
/// description holds the gauges as arrays: there `strain` and `gauge.position` are element 1
/// of `strain` and `gauge.position`, and `gauge{k}.strain` and `gauge{k}.position` element k.
fn sensor_variable<'a>(md: &'a ModelDescription, name: &str) -> Option<&'a ScalarVariable> {
    md.variable(name).or_else(|| {
        if !md.fmi_version.starts_with("3.") {
            return None;
        }
        let gauge = name
            .strip_prefix("gauge")
            .and_then(|rest| rest.split_once('.'))
            .and_then(|(k, field)| Some((k.parse::<usize>().ok()?, field)));
        let element = match gauge {
            Some((k, "strain")) => format!("strain[{k}]"),
            Some((k, field)) => format!("gauge.{field}[{k}]"),
            None => format!("{name}[1]"),
        };
        md.variable(&element)
    })
}

/// Whether the FMU has the Real input a scenario drives.
pub fn has_strain_input(md: &ModelDescription) -> bool {
    matches!(sensor_variable(md, STRAIN_INPUT),
        Some(v) if v.causality == Causality::Input && v.kind == Kind::Real)
}

/// The structure the FMU models, as a scenario's rig simulates it: the beam and gauge,
/// with DynamicForceSensor's damping ratios or experimental modal model when it declares
/// and selects them.
#[derive(Clone, Debug)]
pub struct FmuPlant {
    /// The beam \[SI\].
    pub beam: Beam,
    /// Gauge position h \[m\].
    pub h: f64,
    /// Strain per curvature c \[m\].
    pub c: f64,
    /// The beam's damping.
    pub damping: Damping,
    /// The experimental modal model, replacing the beam.
    pub modal: Option<ExperimentalModes>,
    /// Every gauge (the first is h, c), and the number of loads (1 force, 2 with the
    /// moment), when the FMU declares `gauges` and `loads`.
    pub gauges: Vec<Gauge>,
    /// See `gauges`.
    pub loads: usize,
}

impl FmuPlant {
    /// The several-gauge plant with `plant_modes` modes.
    pub fn multi_model(&self, plant_modes: usize) -> Result<MultiModel> {
        let loads: &[Load] = if self.loads == 2 {
            &[Load::Force, Load::Moment]
        } else {
            &[Load::Force]
        };
        match &self.modal {
            // An experimental model gives its own modes, as for one gauge.
            Some(m) => MultiModel::from_modes(m, &self.gauges, loads, m.modes()),
            None => MultiModel::new(&self.beam, &self.gauges, loads, plant_modes, &self.damping),
        }
    }

    /// The rig's plant with `plant_modes` modes (an experimental model gives its own).
    pub fn model(&self, plant_modes: usize) -> Result<ModalModel> {
        match &self.modal {
            Some(m) => ModalModel::from_modes(m, self.h, m.modes()),
            None => {
                ModalModel::with_damping(&self.beam, self.h, self.c, plant_modes, &self.damping)
            }
        }
    }
}

/// The array parameter `name[1..=count]`, read by `real`.
fn entries(
    real: &mut impl FnMut(&str) -> std::result::Result<f64, String>,
    name: &str,
    count: usize,
) -> std::result::Result<Vec<f64>, String> {
    (1..=count).map(|k| real(&format!("{name}[{k}]"))).collect()
}

/// The plant the FMU models, read in initialisation mode (parameters set by then).
fn fmu_beam(inst: &mut Instance, md: &ModelDescription) -> std::result::Result<FmuPlant, String> {
    let mut v = [0.0; 6];
    for (i, n) in BEAM_PARAMETERS.iter().enumerate() {
        let var = sensor_variable(md, n).ok_or_else(|| format!("--scenario needs the FMU parameter {n} to simulate its beam; this FMU has none (use --input)"))?;
        check("fmi2GetReal", inst.get_real(&[var.vr], &mut v[i..i + 1]))?;
    }
    let mut integer = |name: &str| -> std::result::Result<Option<i32>, String> {
        let Some(var) = sensor_variable(md, name) else {
            return Ok(None);
        };
        let mut out = [0];
        check("fmi2GetInteger", inst.get_integer(&[var.vr], &mut out))?;
        Ok(Some(out[0]))
    };
    let (damping_model, model_kind, modes) = (
        integer("damping.model")?,
        integer("model.kind")?,
        integer("modes")?,
    );
    let (p, m) = (
        integer("gauges")?.unwrap_or(1).clamp(1, 4) as usize,
        integer("loads")?.unwrap_or(1).clamp(1, 2) as usize,
    );
    // A real parameter by name (an array entry's name holds its [k]).
    let mut real = |name: &str| -> std::result::Result<f64, String> {
        let var = md.variable(name).ok_or_else(|| {
            format!("the FMU selects the model that reads {name} but declares no {name}")
        })?;
        let mut x = [0.0];
        check("fmi2GetReal", inst.get_real(&[var.vr], &mut x))?;
        Ok(x[0])
    };

    let n = modes.unwrap_or(1).max(1) as usize;
    let damping = match damping_model {
        Some(1) => Damping::Ratios(entries(&mut real, "damping.ratio", n)?),
        _ => Damping::Structural,
    };
    let modal = match model_kind {
        Some(1) => {
            let natural_frequency_hz = entries(&mut real, "modal.frequency", n)?;
            let damping_ratio = entries(&mut real, "modal.dampingRatio", n)?;
            let static_gain = entries(&mut real, "modal.staticGain", n)?;
            let static_residual = real("modal.staticResidual")?;
            // Gauges 2..p and the moment: their own entries (gaugeK.modal.*, modal.moment*).
            let mut residuals = Vec::new();
            let mut moment_gains = Vec::new();
            if m == 2 {
                moment_gains.push(real("modal.momentStaticGain")?);
            }
            for k in 2..=p {
                residuals.push(real(&format!("gauge{k}.modal.staticResidual"))?);
                if m == 2 {
                    moment_gains.push(real(&format!("gauge{k}.modal.momentStaticGain"))?);
                }
            }
            let mut further_gauges = Vec::new();
            for (k, static_residual) in (2..=p).zip(residuals) {
                further_gauges.push(GaugeModes {
                    static_gain: entries(&mut real, &format!("gauge{k}.modal.staticGain"), n)?,
                    static_residual,
                });
            }
            let moment = match m {
                2 => Some(MomentModes {
                    static_gain_errors: vec![0.0; p],
                    static_gain: moment_gains,
                    slope_per_deflection: entries(&mut real, "modal.slopePerDeflection", n)?,
                }),
                _ => None,
            };
            Some(ExperimentalModes {
                natural_frequency_hz,
                damping_ratio,
                static_gain,
                static_residual,
                further_gauges,
                moment,
            })
        }
        _ => None,
    };
    let mut gauges = vec![Gauge {
        position: v[4],
        strain_per_curvature: v[5],
    }];
    for k in 2..=p {
        let mut g = [0.0; 2];
        for (i, field) in ["position", "strainPerCurvature"].iter().enumerate() {
            let n = format!("gauge{k}.{field}");
            let var = sensor_variable(md, &n)
                .ok_or_else(|| format!("the FMU selects {p} gauges but declares no {n}"))?;
            check("fmi2GetReal", inst.get_real(&[var.vr], &mut g[i..i + 1]))?;
        }
        gauges.push(Gauge {
            position: g[0],
            strain_per_curvature: g[1],
        });
    }
    // The grey-box ends, where the FMU declares them (0: rigid clamp, free tip).
    let mut ends = [0.0; 4];
    for (i, n) in BOUNDARY_PARAMETERS.iter().enumerate() {
        if let Some(var) = sensor_variable(md, n) {
            check("fmi2GetReal", inst.get_real(&[var.vr], &mut ends[i..i + 1]))?;
        }
    }
    Ok(FmuPlant {
        gauges,
        loads: m,
        beam: Beam {
            length: v[0],
            ei: v[1],
            mass_per_length: v[2],
            damping: v[3],
            boundary: dynfts_core::beam::Boundary::from_array(ends),
        },
        h: v[4],
        c: v[5],
        damping,
        modal,
    })
}
