//! `dynfts run`: the companion logger. An FMI 2.0 Co-Simulation master that steps any FMU
//! and records every input, output and local variable to MCAP (and optionally CSV).

use super::mcap_log::{Group, McapLog};
use super::ros2::level;
use super::simulate::{RigArgs, parse_scenario};
use crate::master::description::{Kind, ModelDescription, ScalarVariable};
use crate::master::{self, Fmu, Instance, LogMessage, check, status_name};
use clap::Args;
use dynfts::beam::Beam;
use dynfts::error::{Error, Result};
use dynfts::io::record::read_table;
use dynfts::rig::Scenario;
use std::collections::BTreeMap;
use std::ffi::{CString, c_int};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicI32, Ordering};
use std::time::Instant;

#[derive(Args, Debug)]
pub struct RunArgs {
    /// The FMI 2.0 Co-Simulation FMU to run.
    #[arg(long)]
    pub fmu: PathBuf,
    /// Drive the FMU's `strain` input from the simulated rig with this test force.
    #[arg(long, value_parser = parse_scenario, required_unless_present = "input", conflicts_with = "input")]
    pub scenario: Option<Scenario>,
    /// Drive the FMU's inputs from a CSV: `time` first (increasing), then columns named
    /// after inputs. Steps go from row to row.
    #[arg(long)]
    pub input: Option<PathBuf>,
    #[command(flatten)]
    pub rig: RigArgs,
    /// Set a parameter before initialisation: NAME=VALUE, type-checked against the
    /// model description (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Parameters from `dynfts identify --write-params`, set by their FMU names before
    /// any --set (so --set overrides them).
    #[arg(long)]
    pub params: Option<PathBuf>,
    /// Run a second instance side by side, with the same parameters plus these
    /// (NAME=VALUE, repeatable; e.g. `--compare-set estimator=1` for the other
    /// estimator), and log its estimates and their errors on `/compare`.
    #[arg(long = "compare-set", value_name = "NAME=VALUE")]
    pub compare_set: Vec<String>,
    /// With --scenario: the estimate's delay in steps when computing its error. Default:
    /// 1 plus the FMU's `estimator.delaySamples` if it has one (DynamicForceSensor: its
    /// output after the step from t_j estimates the sample at t_j, or kalman.lag samples
    /// earlier with the Kalman filter).
    #[arg(long)]
    pub estimate_delay: Option<usize>,
    /// Turn on the FMU's debug logging (all categories).
    #[arg(long)]
    pub debug_logging: bool,
    /// How signals map to channels: `combined` puts every FMU variable in `/fmu` and the
    /// scenario's truth and errors in `/scenario` (two messages a step, the fastest);
    /// `causality` writes `/fmu/inputs`, `/fmu/outputs`, `/fmu/locals`,
    /// `/scenario/truth` and `/scenario/error`.
    #[arg(long, value_enum, default_value = "combined")]
    pub channels: Channels,
    /// Output MCAP file.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write every logged signal as CSV (same values, full precision).
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

/// The channel layout of the signals.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Channels {
    /// `/fmu` and `/scenario`.
    Combined,
    /// One channel per causality, and truth and errors apart.
    Causality,
}

/// The last SIGINT/SIGTERM received (0: none).
static INTERRUPTED: AtomicI32 = AtomicI32::new(0);

extern "C" fn on_signal(sig: c_int) {
    INTERRUPTED.store(sig, Ordering::SeqCst);
}

fn install_signal_handlers() {
    for sig in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
        unsafe {
            let mut sa: libc::sigaction = std::mem::zeroed();
            sa.sa_sigaction = on_signal as *const () as usize;
            libc::sigemptyset(&mut sa.sa_mask);
            libc::sigaction(sig, &sa, std::ptr::null_mut());
        }
    }
}

fn fmu_error(path: &Path) -> impl Fn(String) -> Error + '_ {
    move |m| Error::Data {
        source: path.display().to_string(),
        line: 0,
        message: m,
    }
}

/// A --set value, typed by the model description.
#[derive(Clone, Debug)]
enum Value {
    Real(f64),
    Integer(c_int),
    Boolean(bool),
    String(String),
}

impl Value {
    fn text(&self) -> String {
        match self {
            Value::Real(v) => format!("{v:?}"),
            Value::Integer(v) => v.to_string(),
            Value::Boolean(v) => v.to_string(),
            Value::String(v) => v.clone(),
        }
    }
}

fn parse_set(md: &ModelDescription, arg: &str) -> Result<(ScalarVariable, Value)> {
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
            .with_causality("parameter")
            .map(|v| v.name.as_str())
            .collect();
        bad(format!(
            "a variable of the FMU; it has no '{}' (its parameters: {})",
            name.trim(),
            params.join(", ")
        ))
    })?;
    if !(v.causality == "parameter" || v.causality == "input") || v.variability == "constant" {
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

fn apply(inst: &mut Instance, v: &ScalarVariable, value: &Value) -> c_int {
    match value {
        Value::Real(x) => inst.set_real(&[v.vr], &[*x]),
        Value::Integer(x) => inst.set_integer(&[v.vr], &[*x]),
        Value::Boolean(x) => inst.set_boolean(&[v.vr], &[*x as c_int]),
        Value::String(x) => {
            inst.set_string(&[v.vr], &[CString::new(x.as_str()).unwrap_or_default()])
        }
    }
}

/// Reads a set of variables of mixed kinds into f64 values.
struct Reader {
    reals: Vec<u32>,
    real_slots: Vec<usize>,
    ints: Vec<u32>,
    int_slots: Vec<usize>,
    bools: Vec<u32>,
    bool_slots: Vec<usize>,
    real_buf: Vec<f64>,
    int_buf: Vec<c_int>,
    names: Vec<String>,
}

impl Reader {
    fn new<'a>(vars: impl Iterator<Item = &'a ScalarVariable>) -> Reader {
        let mut r = Reader {
            reals: vec![],
            real_slots: vec![],
            ints: vec![],
            int_slots: vec![],
            bools: vec![],
            bool_slots: vec![],
            real_buf: vec![],
            int_buf: vec![],
            names: vec![],
        };
        for v in vars {
            let slot = r.names.len();
            match v.kind {
                Kind::Real => (r.reals.push(v.vr), r.real_slots.push(slot)),
                Kind::Integer | Kind::Enumeration => (r.ints.push(v.vr), r.int_slots.push(slot)),
                Kind::Boolean => (r.bools.push(v.vr), r.bool_slots.push(slot)),
                Kind::String => continue,
            };
            r.names.push(v.name.clone());
        }
        r.real_buf = vec![0.0; r.reals.len()];
        r.int_buf = vec![0; r.ints.len().max(r.bools.len())];
        r
    }

    fn read(&mut self, inst: &mut Instance, out: &mut [f64]) -> std::result::Result<(), String> {
        if !self.reals.is_empty() {
            check(
                "fmi2GetReal",
                inst.get_real(&self.reals, &mut self.real_buf),
            )?;
            for (s, v) in self.real_slots.iter().zip(&self.real_buf) {
                out[*s] = *v;
            }
        }
        if !self.ints.is_empty() {
            check(
                "fmi2GetInteger",
                inst.get_integer(&self.ints, &mut self.int_buf),
            )?;
            for (s, v) in self.int_slots.iter().zip(&self.int_buf) {
                out[*s] = *v as f64;
            }
        }
        if !self.bools.is_empty() {
            check(
                "fmi2GetBoolean",
                inst.get_boolean(&self.bools, &mut self.int_buf),
            )?;
            for (s, v) in self.bool_slots.iter().zip(&self.int_buf) {
                out[*s] = (*v != 0) as u8 as f64;
            }
        }
        Ok(())
    }
}

/// Where the inputs come from: rows of (time, one value per driven input).
struct Drive {
    time: Vec<f64>,
    /// Input variables driven, with one column each.
    inputs: Vec<ScalarVariable>,
    columns: Vec<Vec<f64>>,
    /// For scenarios: the true force per row.
    truth: Option<Vec<f64>>,
    describe: String,
    extra: BTreeMap<String, String>,
}

fn csv_drive(md: &ModelDescription, path: &Path) -> Result<Drive> {
    let name = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| Error::Io(format!("{name}: {e}")))?;
    let table = read_table(&name, std::io::BufReader::new(file), None)?;
    let mut inputs = Vec::new();
    for col in &table.header[1..] {
        match md.variable(col) {
            Some(v) if v.causality == "input" => inputs.push(v.clone()),
            _ => {
                let names: Vec<&str> = md
                    .with_causality("input")
                    .map(|v| v.name.as_str())
                    .collect();
                return Err(Error::Data {
                    source: name,
                    line: 1,
                    message: format!(
                        "column '{col}' matches no input of the FMU (its inputs: {})",
                        names.join(", ")
                    ),
                });
            }
        }
    }
    if table.columns[0].len() < 2 {
        return Err(Error::Data {
            source: name,
            line: 0,
            message: "at least 2 rows are needed".into(),
        });
    }
    if table.columns[0][0] < 0.0 {
        return Err(Error::Data {
            source: name,
            line: 2,
            message: "time must start at or after 0 s (log time counts from t = 0)".into(),
        });
    }
    let mut columns = table.columns.into_iter();
    let time = columns.next().expect("time column");
    Ok(Drive {
        time,
        inputs,
        columns: columns.collect(),
        truth: None,
        describe: format!("input {name}"),
        extra: BTreeMap::new(),
    })
}

/// The beam the FMU models, read in initialisation mode (parameters set by then).
fn fmu_beam(
    inst: &mut Instance,
    md: &ModelDescription,
) -> std::result::Result<(Beam, f64, f64), String> {
    let names = [
        "beam.length",
        "beam.EI",
        "beam.massPerLength",
        "beam.damping",
        "gauge.position",
        "gauge.strainPerCurvature",
    ];
    let mut v = [0.0; 6];
    for (i, n) in names.iter().enumerate() {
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

/// Writes one FMU log message to the log channel at time t, tagged with the FMI call.
fn forward(log: &mut McapLog, t: f64, call: &str, m: &LogMessage) -> Result<()> {
    log.log(
        t,
        level_of(m.status),
        &m.instance,
        &format!("[{}] {}", m.category, m.message),
        call,
    )
}

fn level_of(status: c_int) -> u8 {
    match status {
        master::OK => level::INFO,
        master::WARNING | master::DISCARD => level::WARN,
        master::ERROR => level::ERROR,
        _ => level::FATAL,
    }
}

/// Running error sums of one estimate against the truth.
#[derive(Clone, Copy, Default)]
struct ErrorSums {
    e2: f64,
    t2: f64,
    emax: f64,
    tmax: f64,
}

impl ErrorSums {
    fn add(&mut self, e: f64, t: f64) {
        self.e2 += e * e;
        self.t2 += t * t;
        self.emax = self.emax.max(e.abs());
        self.tmax = self.tmax.max(t.abs());
    }
    fn rel_rms(&self) -> f64 {
        (self.e2 / self.t2).sqrt()
    }
    fn peak(&self) -> f64 {
        self.emax / self.tmax
    }
}

pub fn run(a: &RunArgs) -> Result<()> {
    let fmu = Fmu::load(&a.fmu).map_err(fmu_error(&a.fmu))?;
    let md = fmu.description.clone();
    let from_params = match &a.params {
        Some(p) => dynfts::io::params::read(p)?.fmu_settings(),
        None => Vec::new(),
    };
    let sets: Vec<(ScalarVariable, Value)> = from_params
        .iter()
        .chain(&a.set)
        .map(|s| parse_set(&md, s))
        .collect::<Result<_>>()?;
    let csv_input = match &a.input {
        Some(p) => Some(csv_drive(&md, p)?),
        None => None,
    };
    if let Some(s) = a.scenario {
        match md.variable("strain") {
            Some(v) if v.causality == "input" && v.kind == Kind::Real => {}
            _ => {
                return Err(fmu_error(&a.fmu)(format!(
                    "--scenario {} drives a Real input 'strain', which this FMU lacks (use --input)",
                    s.name()
                )));
            }
        }
    }
    let fail = fmu_error(&a.fmu);
    let mut inst = fmu
        .instantiate(&md.model_name, a.debug_logging)
        .map_err(&fail)?;
    let mut pending_log: Vec<(String, LogMessage)> = Vec::new();
    let collect = |inst: &Instance, call: &str, pending: &mut Vec<(String, LogMessage)>| {
        pending.extend(inst.take_log().into_iter().map(|m| (call.to_string(), m)));
    };
    let report = |pending: &[(String, LogMessage)]| {
        for (call, m) in pending {
            eprintln!(
                "  FMU log ({call}, {}, {}): {}",
                status_name(m.status),
                m.category,
                m.message
            );
        }
    };
    for (v, value) in &sets {
        let s = apply(&mut inst, v, value);
        collect(&inst, "fmi2Set", &mut pending_log);
        if s > master::WARNING {
            report(&pending_log);
            return Err(fail(format!(
                "setting {} = {} returned {}",
                v.name,
                value.text(),
                status_name(s)
            )));
        }
    }
    // The drive: rows of input values from the CSV, or the rig built on the FMU's beam.
    let t0 = csv_input.as_ref().map_or(0.0, |d| d.time[0]);
    let step = |inst: &mut Instance,
                call: &str,
                s: c_int,
                pending: &mut Vec<(String, LogMessage)>|
     -> Result<c_int> {
        collect(inst, call, pending);
        if s > master::WARNING {
            report(pending);
            return Err(fail(format!("{call} returned {}", status_name(s))));
        }
        Ok(s)
    };
    let s = inst.setup_experiment(t0, None);
    step(&mut inst, "fmi2SetupExperiment", s, &mut pending_log)?;
    let s = inst.enter_initialization_mode();
    step(
        &mut inst,
        "fmi2EnterInitializationMode",
        s,
        &mut pending_log,
    )?;
    let drive = match (a.scenario, csv_input) {
        (_, Some(d)) => d,
        (Some(scenario), None) => {
            let (beam, h, c) = fmu_beam(&mut inst, &md).map_err(&fail)?;
            let default_dt = md.default_step.unwrap_or(0.0005);
            let rig = a.rig.record(scenario, &beam, h, c, default_dt)?;
            let mut extra = BTreeMap::new();
            extra.insert("scenario.plantModes".into(), rig.plant_modes.to_string());
            extra.insert("scenario.dt".into(), format!("{:?}", rig.dt));
            extra.insert("scenario.noise".into(), format!("{:?}", rig.noise));
            extra.insert("scenario.amplitude".into(), format!("{:?}", rig.amplitude));
            extra.insert("scenario.seed".into(), a.rig.seed.to_string());
            if let Some(adc) = rig.adc {
                extra.insert("scenario.adcBits".into(), adc.bits.to_string());
                extra.insert("scenario.adcRange".into(), format!("{:?}", adc.range));
                extra.insert("scenario.adcClipped".into(), rig.clipped.to_string());
            }
            Drive {
                time: rig.time,
                inputs: vec![md.variable("strain").expect("checked").clone()],
                columns: vec![rig.strain],
                truth: Some(rig.force),
                describe: format!("scenario {}", scenario.name()),
                extra,
            }
        }
        (None, None) => unreachable!("clap requires --scenario or --input"),
    };
    let mut input_row = vec![0.0; drive.inputs.len()];
    let set_inputs = |inst: &mut Instance, row: usize, buf: &mut [f64]| -> c_int {
        for (b, c) in buf.iter_mut().zip(&drive.columns) {
            *b = c[row];
        }
        let mut worst = master::OK;
        for (v, x) in drive.inputs.iter().zip(buf.iter()) {
            let s = match v.kind {
                Kind::Real => inst.set_real(&[v.vr], &[*x]),
                Kind::Integer | Kind::Enumeration => inst.set_integer(&[v.vr], &[*x as c_int]),
                Kind::Boolean => inst.set_boolean(&[v.vr], &[(*x != 0.0) as c_int]),
                Kind::String => master::OK,
            };
            worst = worst.max(s);
        }
        worst
    };
    let s = set_inputs(&mut inst, 0, &mut input_row);
    step(&mut inst, "fmi2SetReal", s, &mut pending_log)?;
    let s = inst.exit_initialization_mode();
    step(&mut inst, "fmi2ExitInitializationMode", s, &mut pending_log)?;
    // The side-by-side instance: the same settings, then --compare-set, the same drive.
    let mut twin = if a.compare_set.is_empty() {
        None
    } else {
        let extra: Vec<(ScalarVariable, Value)> = a
            .compare_set
            .iter()
            .map(|s| parse_set(&md, s))
            .collect::<Result<_>>()?;
        let mut t = fmu
            .instantiate(&format!("{} (compare)", md.model_name), a.debug_logging)
            .map_err(&fail)?;
        for (v, value) in sets.iter().chain(&extra) {
            let s = apply(&mut t, v, value);
            step(&mut t, "fmi2Set (compare)", s, &mut pending_log)?;
        }
        let s = t.setup_experiment(t0, None);
        step(&mut t, "fmi2SetupExperiment (compare)", s, &mut pending_log)?;
        let s = t.enter_initialization_mode();
        step(
            &mut t,
            "fmi2EnterInitializationMode (compare)",
            s,
            &mut pending_log,
        )?;
        let s = set_inputs(&mut t, 0, &mut input_row);
        step(&mut t, "fmi2SetReal (compare)", s, &mut pending_log)?;
        let s = t.exit_initialization_mode();
        step(
            &mut t,
            "fmi2ExitInitializationMode (compare)",
            s,
            &mut pending_log,
        )?;
        Some(t)
    };

    // Everything is checked: open the outputs.
    let mut outputs = Reader::new(md.with_causality("output"));
    let mut locals = Reader::new(md.with_causality("local"));
    let mut params = Reader::new(
        md.variables
            .iter()
            .filter(|v| v.causality == "parameter" || v.causality == "calculatedParameter"),
    );
    let mut param_values = vec![0.0; params.names.len()];
    params.read(&mut inst, &mut param_values).map_err(&fail)?;
    // One step, plus the FMU's own estimate delay when it declares one (DynamicForceSensor:
    // estimator.delaySamples, the Kalman filter's lag).
    let estimate_delay = a.estimate_delay.unwrap_or_else(|| {
        1 + params
            .names
            .iter()
            .position(|n| n == "estimator.delaySamples")
            .map_or(0, |i| param_values[i].max(0.0) as usize)
    });
    let estimates: Vec<usize> = md
        .with_causality("output")
        .filter(|v| v.kind != Kind::String)
        .enumerate()
        .filter(|(_, v)| v.kind == Kind::Real && v.unit.as_deref() == Some("N"))
        .map(|(i, _)| i)
        .collect();
    // One row per step: [inputs | outputs | locals | true force | errors].
    let truth = drive.truth.as_ref();
    let (ni, no, nl) = (drive.inputs.len(), outputs.names.len(), locals.names.len());
    let ne = if truth.is_some() { estimates.len() } else { 0 };
    let mut names: Vec<String> = drive.inputs.iter().map(|v| v.name.clone()).collect();
    names.extend(outputs.names.iter().cloned());
    names.extend(locals.names.iter().cloned());
    if truth.is_some() {
        names.push("force_true".into());
        names.extend(
            estimates
                .iter()
                .map(|i| format!("{}_error", outputs.names[*i])),
        );
    }
    let (o0, l0, t0i, e0) = (ni, ni + no, ni + no + nl, ni + no + nl + 1);
    // The twin's estimates (and their errors) follow everything else.
    let c0 = names.len();
    let mut twin_outputs = Reader::new(md.with_causality("output"));
    let mut twin_values = vec![0.0; no];
    let mut twin_delay = 1;
    let mut twin_sums = vec![ErrorSums::default(); estimates.len()];
    if let Some(t) = twin.as_mut() {
        for i in &estimates {
            names.push(format!("compare.{}", outputs.names[*i]));
        }
        if truth.is_some() {
            for i in &estimates {
                names.push(format!("compare.{}_error", outputs.names[*i]));
            }
        }
        let mut tp = vec![0.0; params.names.len()];
        params.read(t, &mut tp).map_err(&fail)?;
        twin_delay = a.estimate_delay.unwrap_or_else(|| {
            1 + params
                .names
                .iter()
                .position(|n| n == "estimator.delaySamples")
                .map_or(0, |i| tp[i].max(0.0) as usize)
        });
    }
    let mut ranges: Vec<(&str, std::ops::Range<usize>)> = match a.channels {
        Channels::Combined => vec![("/fmu", 0..t0i), ("/scenario", t0i..t0i + 1 + ne)],
        Channels::Causality => vec![
            ("/fmu/inputs", 0..o0),
            ("/fmu/outputs", o0..l0),
            ("/fmu/locals", l0..t0i),
            ("/scenario/truth", t0i..t0i + 1),
            ("/scenario/error", e0..e0 + ne),
        ],
    };
    if truth.is_none() {
        ranges.retain(|(t, _)| !t.starts_with("/scenario"));
    }
    if twin.is_some() {
        ranges.push(("/compare", c0..names.len()));
    }
    ranges.retain(|(_, r)| !r.is_empty());
    let mut log = McapLog::create(&a.out, t0)?;
    let mut channels: Vec<(Group, std::ops::Range<usize>)> = Vec::new();
    for (topic, r) in ranges {
        channels.push((log.group(topic, names[r.clone()].to_vec())?, r));
    }
    let mut row = vec![0.0; names.len()];
    // Metadata of the run and the model description.
    let mut meta = BTreeMap::new();
    meta.insert("fmu.path".into(), a.fmu.display().to_string());
    meta.insert("fmu.modelName".into(), md.model_name.clone());
    meta.insert("fmu.guid".into(), md.guid.clone());
    meta.insert("fmu.generationTool".into(), md.generation_tool.clone());
    meta.insert("fmu.fmiVersion".into(), md.fmi_version.clone());
    for (i, (n, v)) in params.names.iter().zip(&param_values).enumerate() {
        // Each in its own type's spelling: 3 for an Integer, true for a Boolean.
        let text = if params.bool_slots.contains(&i) {
            (*v != 0.0).to_string()
        } else if params.int_slots.contains(&i) {
            format!("{}", *v as i64)
        } else {
            format!("{v:?}")
        };
        meta.insert(format!("parameter.{n}"), text);
    }
    meta.insert("run.drive".into(), drive.describe.clone());
    meta.insert("run.steps".into(), (drive.time.len() - 1).to_string());
    meta.insert("run.startTime".into(), format!("{t0:?}"));
    meta.insert("run.estimateDelaySteps".into(), estimate_delay.to_string());
    meta.insert("run.timeEpoch".into(), "log_time = publish_time = round(t * 1e9) ns of simulation time t; t = 0 s is shown as the Unix epoch".into());
    meta.insert("tool.name".into(), "dynfts".into());
    meta.insert("tool.version".into(), env!("CARGO_PKG_VERSION").into());
    meta.insert(
        "tool.commandLine".into(),
        std::env::args().collect::<Vec<_>>().join(" "),
    );
    meta.extend(drive.extra.clone());
    log.metadata("dynfts.run", meta)?;
    log.attach(
        "modelDescription.xml",
        "application/xml",
        fmu.description_xml.as_bytes(),
    )?;
    for (call, m) in pending_log.drain(..) {
        forward(&mut log, t0, &call, &m)?;
    }

    let mut csv = match &a.csv {
        Some(p) => {
            let tmp = p.with_file_name(format!(
                ".{}.tmp{}",
                p.file_name().and_then(|n| n.to_str()).unwrap_or("run.csv"),
                std::process::id()
            ));
            let f = std::fs::File::create(&tmp)
                .map_err(|e| Error::Io(format!("{}: {e}", tmp.display())))?;
            let mut w = std::io::BufWriter::with_capacity(1 << 20, f);
            let mut header = vec!["time".to_string()];
            header.extend(names.iter().cloned());
            writeln!(w, "{}", header.join(",")).map_err(|e| Error::Io(e.to_string()))?;
            Some((w, tmp, p.clone()))
        }
        None => None,
    };

    install_signal_handlers();
    let n = drive.time.len();
    let progress = std::io::stderr().is_terminal().then(|| {
        let bar = indicatif::ProgressBar::new(n as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} steps, {per_sec}, eta {eta}",
            )
            .expect("valid template"),
        );
        bar
    });
    let wall = Instant::now();
    let mut sums = vec![ErrorSums::default(); estimates.len()];
    let mut line = String::new();
    let mut outcome: std::result::Result<(), String> = Ok(());
    let mut steps_done = 0usize;
    let mut last_t = t0;
    for k in 0..n {
        let t = drive.time[k];
        if k > 0 {
            let sig = INTERRUPTED.load(Ordering::Relaxed);
            if sig != 0 {
                let name = if sig == libc::SIGINT {
                    "SIGINT"
                } else {
                    "SIGTERM"
                };
                outcome = Err(format!("interrupted by {name} at t = {last_t} s"));
                break;
            }
            let s = inst.do_step(drive.time[k - 1], t - drive.time[k - 1]);
            for m in inst.take_log() {
                forward(&mut log, t, "fmi2DoStep", &m)?;
            }
            if s > master::WARNING {
                outcome = Err(format!(
                    "fmi2DoStep from t = {} s returned {}",
                    drive.time[k - 1],
                    status_name(s)
                ));
                break;
            }
            if let Some(tw) = twin.as_mut() {
                let s = tw.do_step(drive.time[k - 1], t - drive.time[k - 1]);
                for m in tw.take_log() {
                    forward(&mut log, t, "fmi2DoStep (compare)", &m)?;
                }
                let s2 = if s <= master::WARNING {
                    set_inputs(tw, k, &mut input_row)
                } else {
                    s
                };
                if s2 > master::WARNING {
                    outcome = Err(format!(
                        "the compare instance's step from t = {} s returned {}",
                        drive.time[k - 1],
                        status_name(s2)
                    ));
                    break;
                }
            }
            steps_done += 1;
            let s = set_inputs(&mut inst, k, &mut input_row);
            if s > master::WARNING {
                outcome = Err(format!(
                    "setting the inputs at t = {t} s returned {}",
                    status_name(s)
                ));
                break;
            }
        }
        row[..o0].copy_from_slice(&input_row);
        let (out_values, rest) = row[o0..].split_at_mut(no);
        if let Err(m) = outputs
            .read(&mut inst, out_values)
            .and_then(|()| locals.read(&mut inst, &mut rest[..nl]))
        {
            outcome = Err(format!("{m} at t = {t} s"));
            break;
        }
        if let Some(truth) = truth {
            let aligned = truth[k.saturating_sub(estimate_delay)];
            row[t0i] = truth[k];
            for (j, (i, s)) in estimates.iter().zip(sums.iter_mut()).enumerate() {
                let e = row[o0 + i] - aligned;
                row[e0 + j] = e;
                s.add(e, aligned);
            }
        }
        if let Some(tw) = twin.as_mut() {
            if let Err(m) = twin_outputs.read(tw, &mut twin_values) {
                outcome = Err(format!("{m} (compare instance) at t = {t} s"));
                break;
            }
            let aligned = truth.map(|tr| tr[k.saturating_sub(twin_delay)]);
            for (j, i) in estimates.iter().enumerate() {
                row[c0 + j] = twin_values[*i];
                if let Some(al) = aligned {
                    let e = twin_values[*i] - al;
                    row[c0 + estimates.len() + j] = e;
                    twin_sums[j].add(e, al);
                }
            }
        }
        for (g, r) in channels.iter_mut() {
            log.write(g, t, &row[r.clone()])?;
        }
        if let Some((w, _, _)) = csv.as_mut() {
            line.clear();
            use std::fmt::Write as _;
            let _ = write!(line, "{t:?}");
            for v in &row {
                let _ = write!(line, ",{v:?}");
            }
            line.push('\n');
            w.write_all(line.as_bytes())
                .map_err(|e| Error::Io(e.to_string()))?;
        }
        log.maybe_flush(t, k % 1024 == 0)?;
        if let Some(p) = progress.as_ref().filter(|_| k % 4096 == 0) {
            p.set_position(k as u64);
        }
        last_t = t;
    }
    if let Some(p) = &progress {
        p.finish_and_clear();
    }
    let elapsed = wall.elapsed().as_secs_f64();
    if outcome.is_ok() {
        let s = inst.terminate();
        for m in inst.take_log() {
            forward(&mut log, last_t, "fmi2Terminate", &m)?;
        }
        if s > master::WARNING {
            outcome = Err(format!("fmi2Terminate returned {}", status_name(s)));
        }
    }
    if let Err(m) = &outcome {
        log.log(last_t, level::ERROR, "dynfts", m, "run")?;
    }
    let mut summary = BTreeMap::new();
    summary.insert("steps".into(), steps_done.to_string());
    summary.insert("simulatedEnd".into(), format!("{last_t:?}"));
    summary.insert("wallSeconds".into(), format!("{elapsed:.6}"));
    summary.insert(
        "status".into(),
        match &outcome {
            Ok(()) => "completed".into(),
            Err(m) => m.clone(),
        },
    );
    for (i, s) in estimates.iter().zip(&sums) {
        summary.insert(
            format!("{}.relRms", outputs.names[*i]),
            format!("{:?}", s.rel_rms()),
        );
        summary.insert(
            format!("{}.peakError", outputs.names[*i]),
            format!("{:?}", s.peak()),
        );
    }
    if twin.is_some() {
        for (i, s) in estimates.iter().zip(&twin_sums) {
            summary.insert(
                format!("compare.{}.relRms", outputs.names[*i]),
                format!("{:?}", s.rel_rms()),
            );
        }
        summary.insert("compare.set".into(), a.compare_set.join(" "));
    }
    log.metadata("dynfts.summary", summary)?;
    let out_path = log.path.clone();
    let size = log.finish()?;
    if let Some((w, tmp, path)) = csv {
        let f = w.into_inner().map_err(|e| Error::Io(e.to_string()))?;
        f.sync_all().map_err(|e| Error::Io(e.to_string()))?;
        std::fs::rename(&tmp, &path).map_err(|e| Error::Io(format!("{}: {e}", path.display())))?;
    }
    drop(inst);
    eprintln!(
        "{} steps, {:.6} s simulated in {elapsed:.3} s wall ({:.0} steps/s); wrote {} ({size} bytes)",
        steps_done,
        last_t - t0,
        steps_done as f64 / elapsed.max(1e-9),
        out_path.display()
    );
    for (i, s) in estimates.iter().zip(&sums) {
        eprintln!(
            "  {}: rel. RMS error {:.4}, peak error {:.4}",
            outputs.names[*i],
            s.rel_rms(),
            s.peak()
        );
    }
    if twin.is_some() {
        for (i, s) in estimates.iter().zip(&twin_sums) {
            eprintln!(
                "  compare.{} ({}): rel. RMS error {:.4}, peak error {:.4}",
                outputs.names[*i],
                a.compare_set.join(" "),
                s.rel_rms(),
                s.peak()
            );
        }
    }
    match outcome {
        Ok(()) => Ok(()),
        Err(m) => {
            let code_hint = if INTERRUPTED.load(Ordering::Relaxed) != 0 {
                " (the file is finished and valid)"
            } else {
                "; the file is finished with what was logged and the error is in /fmu/log"
            };
            Err(Error::Data {
                source: a.fmu.display().to_string(),
                line: 0,
                message: format!("{m}{code_hint}"),
            })
        }
    }
}
