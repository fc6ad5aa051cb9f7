//! One logged run: load the FMU, set it up, step it over the drive (with an optional
//! side-by-side instance), and write every signal to MCAP (and CSV), the FMU's log
//! messages and the run's metadata and summary with it.

use super::drive::{Drive, InputHold, Value, apply, has_strain_input, parse_set, parse_setting};
use super::import::description::{ModelDescription, ScalarVariable};
use super::import::{Fmu, Instance, LogMessage, failed};
use super::layout::{Channels, Reader, Row, parameters};
use super::mcap_log::{Group, McapLog};
use super::ros2::level;
use dynfts_core::error::{Error, Result};
use dynfts_core::rig::ErrorSums;
use dynfts_core::rig::{RigStream, Scenario};
use dynfts_fmi::types::Status;
use dynfts_fmi::variable::{Causality, Kind};
use std::collections::BTreeMap;
use std::ffi::c_int;
use std::io::{IsTerminal, Write};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Simulates the rig on the FMU's plant with a default sampling period \[s\].
pub type RecordRig = Box<dyn Fn(&super::drive::FmuPlant, f64) -> Result<RigStream>>;
/// Simulates the several-gauge rig (in memory) on the FMU's plant.
pub type RecordMultiRig =
    Box<dyn Fn(&super::drive::FmuPlant, f64) -> Result<dynfts_core::rig::multi::MultiRecord>>;

/// What drives the FMU's inputs.
pub enum Source {
    /// A CSV: `time` first (increasing), then columns named after inputs.
    Csv(PathBuf),
    /// No drive: the inputs keep their start values, the steps run from the FMU's
    /// DefaultExperiment startTime (or 0) for `duration` \[s\] (or to its stopTime) every
    /// `dt` \[s\] (or its stepSize).
    Free {
        /// How long \[s\]; None: to the DefaultExperiment's stopTime.
        duration: Option<f64>,
        /// The communication step \[s\]; None: the DefaultExperiment's stepSize.
        dt: Option<f64>,
    },
    /// The simulated rig on the FMU's own beam, driving its `strain` input.
    Scenario {
        /// The test force.
        scenario: Scenario,
        /// The gauge noise's seed (for the metadata).
        seed: u64,
        /// Records the rig.
        record: RecordRig,
        /// Records the rig with several gauges or the moment (what the FMU selects).
        record_multi: RecordMultiRig,
    },
}

/// A run of the logger, as `dynfts run` describes it.
pub struct RunConfig {
    /// The FMI 2.0 Co-Simulation FMU.
    pub fmu: PathBuf,
    /// What drives its inputs.
    pub source: Source,
    /// A parameter file's `NAME=VALUE` settings (its path, for messages), set first.
    pub params: Option<(PathBuf, Vec<String>)>,
    /// `NAME=VALUE` settings before initialisation, in order (after the params file's).
    pub set: Vec<String>,
    /// With any: a second instance side by side with these settings on top.
    pub compare_set: Vec<String>,
    /// The estimate's delay \[steps\] against the truth; None for the FMU's own.
    pub estimate_delay: Option<usize>,
    /// The FMU's debug logging (all categories).
    pub debug_logging: bool,
    /// How CSV inputs move over a step (the first-order hold reaches FMUs that declare
    /// canInterpolateInputs).
    pub input_hold: InputHold,
    /// The channel layout.
    pub channels: Channels,
    /// The MCAP file.
    pub out: PathBuf,
    /// Also every logged signal as CSV.
    pub csv: Option<PathBuf>,
    /// The command line, for the metadata.
    pub command_line: String,
    /// Whether the FMU runs in a supervised child process, and its step timeout.
    pub supervision: super::supervise::Supervision,
    /// The live view and the pace (`--live`, `--realtime`).
    pub live: super::live::LiveView,
}

pub(super) fn fmu_error(path: &Path) -> impl Fn(String) -> Error + '_ {
    move |m| Error::Data {
        source: path.display().to_string(),
        line: 0,
        message: m,
    }
}

/// Writes one FMU log message to the log channel at time t, tagged with the FMI call.
pub(super) fn forward(log: &mut McapLog, t: f64, call: &str, m: &LogMessage) -> Result<()> {
    log.log(
        t,
        level_of(m.status),
        &m.instance,
        &format!("[{}] {}", m.category, m.message),
        call,
    )
}

fn level_of(status: c_int) -> u8 {
    match Status::from_raw(status) {
        Some(Status::Ok) => level::INFO,
        Some(Status::Warning | Status::Discard) => level::WARN,
        Some(Status::Error) => level::ERROR,
        _ => level::FATAL,
    }
}

/// Messages logged before the MCAP file exists, with the call that produced them.
struct Pending<'f> {
    messages: Vec<(String, LogMessage)>,
    fail: &'f dyn Fn(String) -> Error,
}

impl Pending<'_> {
    fn collect(&mut self, inst: &Instance, call: &str) {
        let m = inst.take_log().into_iter().map(|m| (call.to_string(), m));
        self.messages.extend(m);
    }

    fn report(&self) {
        for (call, m) in &self.messages {
            eprintln!(
                "  FMU log ({call}, {}, {}): {}",
                Status::raw_name(m.status),
                m.category,
                m.message
            );
        }
    }

    /// Collects the call's messages; a failed status prints them and becomes an error.
    fn step(&mut self, inst: &Instance, call: &str, s: c_int) -> Result<c_int> {
        self.collect(inst, call);
        if failed(s) {
            self.report();
            return Err((self.fail)(format!(
                "{call} returned {}",
                Status::raw_name(s)
            )));
        }
        Ok(s)
    }

    /// Initialises `inst` from `t0` with row 0 of `drive`; `suffix` tags the calls.
    fn initialise(
        &mut self,
        inst: &mut Instance,
        t0: f64,
        drive: &Drive,
        suffix: &str,
    ) -> Result<()> {
        let s = inst.setup_experiment(t0, None);
        self.step(
            inst,
            &format!("{}{suffix}", inst.call_name("SetupExperiment")),
            s,
        )?;
        let s = inst.enter_initialization_mode();
        self.step(
            inst,
            &format!("{}{suffix}", inst.call_name("EnterInitializationMode")),
            s,
        )?;
        let s = drive.set_inputs(inst);
        self.step(inst, &format!("{}{suffix}", inputs_call(inst)), s)?;
        let s = inst.exit_initialization_mode();
        self.step(
            inst,
            &format!("{}{suffix}", inst.call_name("ExitInitializationMode")),
            s,
        )?;
        Ok(())
    }
}

/// The side-by-side instance: the same settings plus `--compare-set`, the same drive.
struct Twin<'f> {
    inst: Instance<'f>,
    outputs: Reader,
    values: Vec<f64>,
    delay: usize,
    sums: Vec<ErrorSums>,
}

/// Everything one step writes to.
struct Sinks {
    log: McapLog,
    channels: Vec<(Group, Range<usize>)>,
    csv: Option<Csv>,
    line: String,
    /// FMI 3.0 integer columns, spelt as integers in the CSV (`Some(unsigned)`); empty
    /// for FMI 2.0, whose CSV spells every value as a double.
    integers: Vec<Option<bool>>,
}

impl Sinks {
    fn write(&mut self, t: f64, k: usize, row: &[f64]) -> Result<()> {
        for (g, r) in self.channels.iter_mut() {
            self.log.write(g, t, &row[r.clone()])?;
        }
        if let Some((w, _)) = self.csv.as_mut() {
            self.line.clear();
            use std::fmt::Write as _;
            let _ = write!(self.line, "{t:?}");
            for (i, v) in row.iter().enumerate() {
                let _ = match self.integers.get(i).copied().flatten() {
                    // Saturating: a 64-bit extreme, which no double holds, reads back exactly.
                    Some(true) => write!(self.line, ",{}", *v as u64),
                    Some(false) => write!(self.line, ",{}", *v as i64),
                    None => write!(self.line, ",{v:?}"),
                };
            }
            self.line.push('\n');
            w.write_all(self.line.as_bytes())
                .map_err(|e| Error::Io(e.to_string()))?;
        }
        self.log.maybe_flush(t, k.is_multiple_of(1024))
    }
}

/// The CSV being written (under the output policy), with its header.
fn open_csv(p: &Path, names: &[String]) -> Result<Csv> {
    let (f, pending) = dynfts_io::output::create(p)
        .map_err(|e| Error::Io(format!("--csv {}: {e}", p.display())))?;
    let mut w = std::io::BufWriter::with_capacity(1 << 20, f);
    let mut header = vec!["time".to_string()];
    header.extend(names.iter().cloned());
    writeln!(w, "{}", header.join(",")).map_err(|e| Error::Io(e.to_string()))?;
    Ok((w, pending))
}

/// A CSV output: its writer and what makes it the output.
type Csv = (
    std::io::BufWriter<std::fs::File>,
    dynfts_io::output::Pending,
);

/// The run's metadata: the FMU, its parameter values, the drive and the tool.
fn run_metadata(
    c: &RunConfig,
    md: &ModelDescription,
    params: &Reader,
    param_values: &[f64],
    drive: &Drive,
    t0: f64,
    estimate_delay: usize,
) -> BTreeMap<String, String> {
    let mut meta = BTreeMap::new();
    meta.insert("fmu.path".into(), c.fmu.display().to_string());
    meta.insert("fmu.modelName".into(), md.model_name.clone());
    meta.insert("fmu.guid".into(), md.guid.clone());
    meta.insert("fmu.generationTool".into(), md.generation_tool.clone());
    meta.insert("fmu.fmiVersion".into(), md.fmi_version.clone());
    for (i, (n, v)) in params.names.iter().zip(param_values).enumerate() {
        meta.insert(format!("parameter.{n}"), params.text(i, *v));
    }
    meta.insert("run.drive".into(), drive.describe.clone());
    meta.insert("run.steps".into(), (drive.len() - 1).to_string());
    meta.insert("run.startTime".into(), format!("{t0:?}"));
    meta.insert("run.estimateDelaySteps".into(), estimate_delay.to_string());
    meta.insert("run.timeEpoch".into(), "log_time = publish_time = round(t * 1e9) ns of simulation time t; t = 0 s is shown as the Unix epoch".into());
    meta.insert("tool.name".into(), "dynfts".into());
    meta.insert("tool.version".into(), env!("CARGO_PKG_VERSION").into());
    meta.insert("tool.commandLine".into(), c.command_line.clone());
    meta.insert("inputHold".into(), c.input_hold.name().into());
    meta.extend(drive.extra.clone());
    meta
}

/// The set-up FMU: its instance and the drive, with row 0 set and initialised.
struct Started<'f> {
    inst: Instance<'f>,
    sets: Vec<(ScalarVariable, Value)>,
    drive: Drive,
    t0: f64,
}

/// Steps of a run with no drive and no stepSize, over its span, as fmpy takes them.
const FREE_STEPS: f64 = 500.0;

/// The drive of a run without one: the DefaultExperiment's time grid, or the flags'.
fn free_drive(
    md: &ModelDescription,
    duration: Option<f64>,
    dt: Option<f64>,
) -> std::result::Result<Drive, String> {
    let start = md.default_start.unwrap_or(0.0);
    let stop = match (duration, md.default_stop) {
        (Some(d), _) => start + d,
        (None, Some(stop)) => stop,
        (None, None) => {
            return Err(
                "nothing drives this run and the FMU's DefaultExperiment gives no \
                        stopTime: give --duration (or --input, or --scenario)"
                    .into(),
            );
        }
    };
    // Without a stepSize, fmpy's rule: 500 steps over the span.
    let step = dt
        .or(md.default_step)
        .unwrap_or((stop - start) / FREE_STEPS);
    Drive::from_times(start, stop, step).map_err(|e| e.to_string())
}

/// Instantiates, applies the settings, and initialises on row 0 of the drive.
fn start<'f>(c: &RunConfig, fmu: &'f Fmu, pending: &mut Pending) -> Result<Started<'f>> {
    let md = &fmu.description;
    let fail = fmu_error(&c.fmu);
    let from_params = c.params.iter().flat_map(|(path, sets)| {
        let origin = format!("--params {}", path.display());
        sets.iter().map(move |s| parse_setting(md, s, &origin))
    });
    let sets: Vec<(ScalarVariable, Value)> = from_params
        .chain(c.set.iter().map(|s| parse_set(md, s)))
        .collect::<Result<_>>()?;
    let csv_input = match &c.source {
        Source::Csv(p) => Some(Drive::from_csv(md, p)?),
        Source::Free { duration, dt } => Some(free_drive(md, *duration, *dt).map_err(&fail)?),
        Source::Scenario { .. } => None,
    };
    if let Source::Scenario { scenario, .. } = &c.source
        && !has_strain_input(md)
    {
        return Err(fail(format!(
            "--scenario {} drives a Real input 'strain', which this FMU lacks (use --input)",
            scenario.name()
        )));
    }
    let mut inst = fmu
        .instantiate(&md.model_name, c.debug_logging)
        .map_err(&fail)?;
    pending.collect(&inst, &inst.call_name("Instantiate"));
    for (v, value) in &sets {
        let s = apply(&mut inst, v, value);
        pending.collect(&inst, &inst.call_name("Set"));
        if failed(s) {
            pending.report();
            return Err(fail(format!(
                "setting {} = {} returned {}",
                v.name,
                value.text(),
                Status::raw_name(s)
            )));
        }
    }
    // The drive: rows of input values from the CSV, or the rig built on the FMU's beam.
    let t0 = csv_input.as_ref().map_or(0.0, |d| d.time());
    let s = inst.setup_experiment(t0, None);
    pending.step(&inst, &inst.call_name("SetupExperiment"), s)?;
    let s = inst.enter_initialization_mode();
    pending.step(&inst, &inst.call_name("EnterInitializationMode"), s)?;
    let mut drive = match (&c.source, csv_input) {
        (_, Some(d)) => d,
        (
            Source::Scenario {
                scenario,
                seed,
                record,
                record_multi,
            },
            None,
        ) => Drive::from_scenario(
            &mut inst,
            md,
            (*scenario, *seed),
            (record.as_ref(), record_multi.as_ref()),
            &fail,
        )?,
        (Source::Csv(_) | Source::Free { .. }, None) => {
            unreachable!("a CSV or free drive was made above")
        }
    };
    drive.set_first_order_hold(c.input_hold == InputHold::First && md.can_interpolate_inputs);
    let s = drive.set_inputs(&mut inst);
    pending.step(&inst, inputs_call(&inst), s)?;
    let s = inst.exit_initialization_mode();
    pending.step(&inst, &inst.call_name("ExitInitializationMode"), s)?;
    Ok(Started {
        inst,
        sets,
        drive,
        t0,
    })
}

/// The side-by-side instance, initialised like the first.
fn start_twin<'f>(
    c: &RunConfig,
    fmu: &'f Fmu,
    started: &Started,
    pending: &mut Pending,
    params: &mut Reader,
) -> Result<Option<Twin<'f>>> {
    if c.compare_set.is_empty() {
        return Ok(None);
    }
    let md = &fmu.description;
    let extra: Vec<(ScalarVariable, Value)> = c
        .compare_set
        .iter()
        .map(|s| parse_set(md, s))
        .collect::<Result<_>>()?;
    let mut t = fmu
        .instantiate(&format!("{} (compare)", md.model_name), c.debug_logging)
        .map_err(fmu_error(&c.fmu))?;
    pending.collect(&t, "fmi2Instantiate (compare)");
    for (v, value) in started.sets.iter().chain(&extra) {
        let s = apply(&mut t, v, value);
        pending.step(&t, "fmi2Set (compare)", s)?;
    }
    pending.initialise(&mut t, started.t0, &started.drive, " (compare)")?;
    let outputs = Reader::new(md.with_causality(Causality::Output));
    let values = vec![0.0; outputs.names.len()];
    let mut tp = vec![0.0; params.names.len()];
    params.read(&mut t, &mut tp).map_err(fmu_error(&c.fmu))?;
    Ok(Some(Twin {
        inst: t,
        outputs,
        values,
        delay: params.estimate_delay(&tp, c.estimate_delay),
        sums: Vec::new(),
    }))
}

/// Logs and writes everything; with the run's figures for the report. Under the default
/// supervision the FMU runs in a child process ([`super::supervise`]).
pub fn run(c: &RunConfig) -> Result<()> {
    let outputs: Vec<&Path> = c.csv.iter().map(|p| p.as_path()).collect();
    super::supervise::run(c.supervision, &c.live, &outputs, || run_here(c))
}

/// [`run`] in this process.
fn run_here(c: &RunConfig) -> Result<()> {
    let fmu = Fmu::load(&c.fmu).map_err(fmu_error(&c.fmu))?;
    let md = fmu.description.clone();
    let fail = fmu_error(&c.fmu);
    let mut pending = Pending {
        messages: Vec::new(),
        fail: &fail,
    };
    let mut started = start(c, &fmu, &mut pending)?;
    let mut params = parameters(&md);
    let mut twin = start_twin(c, &fmu, &started, &mut pending, &mut params)?;

    // Everything is checked: open the outputs.
    let outputs = Reader::new(md.with_causality(Causality::Output));
    let locals = Reader::new(md.with_causality(Causality::Local));
    let mut param_values = vec![0.0; params.names.len()];
    params
        .read(&mut started.inst, &mut param_values)
        .map_err(&fail)?;
    let estimate_delay = params.estimate_delay(&param_values, c.estimate_delay);
    // String parameters go to the metadata (a JointState carries numbers only).
    let mut strings = Vec::new();
    for v in md.variables.iter().filter(|v| {
        v.kind == Kind::String
            && matches!(
                v.causality,
                Causality::Parameter | Causality::CalculatedParameter
            )
    }) {
        let value = started.inst.get_string(v.vr).map_err(&fail)?;
        strings.push((v.name.clone(), value));
    }
    let drive = &started.drive;
    let row = Row::new(&md, drive, &outputs, &locals, twin.is_some());
    if let Some(t) = twin.as_mut() {
        t.sums = vec![ErrorSums::default(); row.estimates.len()];
    }
    let twin_delay = twin.as_ref().map_or(0, |t| t.delay);
    started.drive.keep_truth(estimate_delay.max(twin_delay))?;
    let drive = &started.drive;
    let t0 = started.t0;
    // The CSV first: a refused output leaves no MCAP behind.
    let csv = match &c.csv {
        Some(p) => Some(open_csv(p, &row.names)?),
        None => None,
    };
    // A refused run leaves every output as it was (their temporary files go with them).
    let mut log = McapLog::create(&c.out, t0, &c.live)?;
    let mut channels: Vec<(Group, Range<usize>)> = Vec::new();
    let opened = (|| -> Result<()> {
        for (topic, r) in row.channels(c.channels, drive.has_truth(), twin.is_some()) {
            channels.push((log.group(topic, row.names[r.clone()].to_vec())?, r));
        }
        let mut meta = run_metadata(c, &md, &params, &param_values, drive, t0, estimate_delay);
        meta.extend(
            strings
                .iter()
                .map(|(n, v)| (format!("parameter.{n}"), v.clone())),
        );
        log.metadata("dynfts.run", meta)?;
        log.attach(
            "modelDescription.xml",
            "application/xml",
            fmu.description_xml.as_bytes(),
        )?;
        for (call, m) in pending.messages.drain(..) {
            forward(&mut log, t0, &call, &m)?;
        }
        Ok(())
    })();
    opened?;
    let mut sinks = Sinks {
        log,
        channels,
        csv,
        line: String::new(),
        integers: if fmu.is_fmi3() {
            let inputs = drive.inputs.iter().map(|v| {
                v.fmi3
                    .and_then(|s| s.ty.integer_range())
                    .map(|(lo, _)| lo == 0)
            });
            inputs
                .chain(outputs.integer_spelling())
                .chain(locals.integer_spelling())
                .collect()
        } else {
            Vec::new()
        },
    };
    let mut stepper = Stepper {
        inst: &mut started.inst,
        twin: twin.as_mut(),
        drive: &mut started.drive,
        row: &row,
        outputs,
        locals,
        estimate_delay,
        sums: vec![ErrorSums::default(); row.estimates.len()],
        t0,
        last_message_t: t0,
        strings: md
            .variables
            .iter()
            .filter(|v| {
                v.kind == Kind::String
                    && matches!(v.causality, Causality::Output | Causality::Local)
            })
            .map(|v| (v.vr, v.name.clone(), None))
            .collect(),
        instance_name: md.model_name.clone(),
    };
    let wall = Instant::now();
    let (outcome, steps_done, last_t) =
        stepper.run(&mut sinks, &super::live::Pace::new(c.live.realtime, t0))?;
    // A failed step's messages are stamped at its end: the error they caused follows them.
    let error_t = stepper.last_message_t.max(last_t);
    let elapsed = wall.elapsed().as_secs_f64();
    let sums = std::mem::take(&mut stepper.sums);
    let drive_summary = stepper.drive.summary();
    finish(
        c,
        &md,
        &mut started.inst,
        twin.as_ref(),
        sinks,
        &row,
        Finished {
            outcome,
            steps_done,
            last_t,
            error_t,
            t0,
            elapsed,
            sums,
            drive_summary,
        },
    )
}

/// How the step loop ended.
struct Finished {
    outcome: std::result::Result<(), String>,
    steps_done: usize,
    last_t: f64,
    /// When the run's error is stamped \[s\]: after every FMU message.
    error_t: f64,
    t0: f64,
    elapsed: f64,
    sums: Vec<ErrorSums>,
    /// What the drive learnt by the end (the A/D's clipped samples).
    drive_summary: BTreeMap<String, String>,
}

/// The step loop's state.
struct Stepper<'a, 'f> {
    inst: &'a mut Instance<'f>,
    twin: Option<&'a mut Twin<'f>>,
    drive: &'a mut Drive,
    row: &'a Row,
    outputs: Reader,
    locals: Reader,
    estimate_delay: usize,
    sums: Vec<ErrorSums>,
    t0: f64,
    /// The latest time an FMU message was stamped with \[s\].
    last_message_t: f64,
    /// String outputs and locals (value reference, name, last value), logged on change.
    strings: Vec<(u32, String, Option<String>)>,
    /// The instance name the String values are logged under.
    instance_name: String,
}

/// The call that sets a drive's inputs, as messages name it.
fn inputs_call(inst: &Instance) -> &'static str {
    if inst.is_fmi3() {
        "fmi3Set"
    } else {
        "fmi2SetReal"
    }
}

impl Stepper<'_, '_> {
    /// Steps both instances from the previous row to the drive's current one and sets
    /// its inputs on the twin; Err(why) stops, Ok(Some(t)) is the FMU ending the run at t
    /// \[s\] (fmi2Discard with fmi2Terminated, as the standard lets an FMU stop).
    fn advance(&mut self, log: &mut McapLog) -> Result<std::result::Result<Option<f64>, String>> {
        let (t_prev, t) = (self.drive.prev_time(), self.drive.time());
        let s = self.inst.do_step(t_prev, t - t_prev);
        for m in self.inst.take_log() {
            forward(log, t, &self.inst.call_name("DoStep"), &m)?;
            self.last_message_t = t;
        }
        if s == Status::Discard as i32 && self.inst.terminated() {
            let end = self
                .inst
                .last_successful_time()
                .filter(|e| (t_prev..=t).contains(e))
                .unwrap_or(t_prev);
            let call = self.inst.call_name("DoStep");
            let text = format!(
                "the FMU ended the simulation at t = {end} s ({call} from t = {t_prev} s {})",
                self.inst.end_words()
            );
            log.log(end, level::INFO, &self.instance_name, &text, &call)?;
            return Ok(Ok(Some(end)));
        }
        if failed(s) {
            return Ok(Err(format!(
                "{} from t = {t_prev} s returned {}",
                self.inst.call_name("DoStep"),
                Status::raw_name(s)
            )));
        }
        if let Some(tw) = self.twin.as_mut() {
            let s = tw.inst.do_step(t_prev, t - t_prev);
            for m in tw.inst.take_log() {
                forward(log, t, "fmi2DoStep (compare)", &m)?;
                self.last_message_t = t;
            }
            let s2 = if failed(s) {
                s
            } else {
                self.drive.set_inputs(&mut tw.inst)
            };
            if failed(s2) {
                return Ok(Err(format!(
                    "the compare instance's step from t = {t_prev} s returned {}",
                    Status::raw_name(s2)
                )));
            }
        }
        Ok(Ok(None))
    }

    /// Logs each String output or local whose value changed (a JointState carries numbers
    /// only) on the log channel; Err(why) stops.
    fn log_strings(
        &mut self,
        t: f64,
        log: &mut McapLog,
    ) -> Result<std::result::Result<(), String>> {
        for (vr, name, last) in self.strings.iter_mut() {
            let value = match self.inst.get_string(*vr) {
                Ok(v) => v,
                Err(m) => return Ok(Err(format!("{m} for {name} at t = {t} s"))),
            };
            if last.as_deref() != Some(value.as_str()) {
                let text = format!("{name} = {value}");
                let call = self.inst.call_name("GetString");
                log.log(t, level::INFO, &self.instance_name, &text, &call)?;
                *last = Some(value);
            }
        }
        Ok(Ok(()))
    }

    /// Fills `values` with the current row; Err(why) stops.
    fn read_row(&mut self, values: &mut [f64]) -> std::result::Result<(), String> {
        let r = self.row;
        let t = self.drive.time();
        values[..r.o0].copy_from_slice(self.drive.values());
        let (out_values, rest) = values[r.o0..].split_at_mut(r.no);
        self.outputs
            .read(self.inst, out_values)
            .and_then(|()| self.locals.read(self.inst, &mut rest[..r.nl]))
            .map_err(|m| format!("{m} at t = {t} s"))?;
        let truth = self.drive.has_truth();
        if truth {
            let aligned = [
                self.drive.truth_delayed(self.estimate_delay),
                self.drive.moment_truth_delayed(self.estimate_delay),
            ];
            values[r.t0i] = self.drive.truth_delayed(0);
            if r.nt > 1 {
                values[r.t0i + 1] = self.drive.moment_truth_delayed(0);
            }
            for (j, (i, s)) in r.estimates.iter().zip(self.sums.iter_mut()).enumerate() {
                let al = aligned[r.truth_of[j]];
                let e = values[r.o0 + i] - al;
                values[r.e0 + j] = e;
                s.add(e, al);
            }
        }
        if let Some(tw) = self.twin.as_mut() {
            tw.outputs
                .read(&mut tw.inst, &mut tw.values)
                .map_err(|m| format!("{m} (compare instance) at t = {t} s"))?;
            let aligned = truth.then(|| {
                [
                    self.drive.truth_delayed(tw.delay),
                    self.drive.moment_truth_delayed(tw.delay),
                ]
            });
            let n = r.estimates.len();
            for (j, i) in r.estimates.iter().enumerate() {
                values[r.c0 + j] = tw.values[*i];
                if let Some(al) = aligned.map(|a| a[r.truth_of[j]]) {
                    let e = tw.values[*i] - al;
                    values[r.c0 + n + j] = e;
                    tw.sums[j].add(e, al);
                }
            }
        }
        Ok(())
    }

    /// Every row; (outcome, steps done, the last time logged \[s\]).
    fn run(
        &mut self,
        sinks: &mut Sinks,
        pace: &super::live::Pace,
    ) -> Result<(std::result::Result<(), String>, usize, f64)> {
        let _signals = super::supervise::SignalGuard::interrupts();
        let n = self.drive.len();
        let progress = std::io::stderr().is_terminal().then(|| {
            let bar = indicatif::ProgressBar::new(n);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} steps, {per_sec}, eta {eta}",
                )
                .expect("valid template"),
            );
            bar
        });
        let mut values = vec![0.0; self.row.names.len()];
        let mut outcome = Ok(());
        let mut steps_done = 0usize;
        let mut last_t = self.t0;
        let mut ended = None;
        for k in 0..n {
            if k > 0 {
                if let Some(name) = super::supervise::interrupted() {
                    outcome = Err(format!("interrupted by {name} at t = {last_t} s"));
                    break;
                }
                self.drive.advance();
                match self.advance(&mut sinks.log)? {
                    Err(m) => {
                        outcome = Err(m);
                        break;
                    }
                    Ok(Some(end)) => {
                        // The FMU's last state, at the time it says it reached.
                        if end > last_t {
                            if let Err(m) = self.read_row(&mut values) {
                                outcome = Err(m);
                                break;
                            }
                            sinks.write(end, k as usize, &values)?;
                            steps_done += 1;
                            last_t = end;
                        }
                        ended = Some(end);
                        break;
                    }
                    Ok(None) => {}
                }
                steps_done += 1;
                let s = self.drive.set_inputs(self.inst);
                if failed(s) {
                    outcome = Err(format!(
                        "setting the inputs at t = {} s returned {}",
                        self.drive.time(),
                        Status::raw_name(s)
                    ));
                    break;
                }
            }
            if let Err(m) = self.read_row(&mut values) {
                outcome = Err(m);
                break;
            }
            let t = self.drive.time();
            if let Err(m) = self.log_strings(t, &mut sinks.log)? {
                outcome = Err(m);
                break;
            }
            pace.wait(t);
            sinks.write(t, k as usize, &values)?;
            if let Some(p) = progress.as_ref().filter(|_| k % 4096 == 0) {
                p.set_position(k);
            }
            last_t = t;
        }
        if let Some(p) = &progress {
            p.finish_and_clear();
        }
        if let Some(end) = ended {
            let said = if self.inst.is_fmi3() {
                "terminateSimulation"
            } else {
                "fmi2Terminated"
            };
            eprintln!("the FMU ended the simulation at t = {end} s ({said})");
        }
        Ok((outcome, steps_done, last_t))
    }
}

/// Terminates, writes the summary, finishes the files and reports.
fn finish(
    c: &RunConfig,
    md: &ModelDescription,
    inst: &mut Instance,
    twin: Option<&Twin>,
    sinks: Sinks,
    row: &Row,
    f: Finished,
) -> Result<()> {
    let Finished {
        mut outcome,
        steps_done,
        last_t,
        error_t,
        t0,
        elapsed,
        sums,
        drive_summary,
    } = f;
    let Sinks { mut log, csv, .. } = sinks;
    // Error scores exist only against a truth.
    let scored: &[usize] = if row.ne > 0 { &row.estimates } else { &[] };
    let outputs = Reader::new(md.with_causality(Causality::Output));
    if outcome.is_ok() {
        let s = inst.terminate();
        for m in inst.take_log() {
            forward(&mut log, last_t, &inst.call_name("Terminate"), &m)?;
        }
        if failed(s) {
            outcome = Err(format!(
                "{} returned {}",
                inst.call_name("Terminate"),
                Status::raw_name(s)
            ));
        }
    }
    if let Err(m) = &outcome {
        log.log(error_t, level::ERROR, "dynfts", m, "run")?;
    }
    let mut summary = BTreeMap::new();
    summary.insert("steps".into(), steps_done.to_string());
    summary.insert("simulatedEnd".into(), format!("{last_t:?}"));
    summary.insert("wallSeconds".into(), format!("{elapsed:.6}"));
    summary.extend(drive_summary);
    summary.insert(
        "status".into(),
        match &outcome {
            Ok(()) => "completed".into(),
            Err(m) => m.clone(),
        },
    );
    for (i, s) in scored.iter().zip(&sums) {
        let name = &outputs.names[*i];
        summary.insert(format!("{name}.relRms"), format!("{:?}", s.rel_rms()));
        summary.insert(format!("{name}.peakError"), format!("{:?}", s.peak()));
    }
    if let Some(tw) = twin {
        for (i, s) in scored.iter().zip(&tw.sums) {
            summary.insert(
                format!("compare.{}.relRms", outputs.names[*i]),
                format!("{:?}", s.rel_rms()),
            );
        }
        summary.insert("compare.set".into(), c.compare_set.join(" "));
    }
    log.metadata("dynfts.summary", summary)?;
    let out_path = log.target().to_path_buf();
    let size = log.finish()?;
    if let Some((w, pending)) = csv {
        let f = w.into_inner().map_err(|e| Error::Io(e.to_string()))?;
        dynfts_io::output::sync(&f);
        pending.commit()?;
    }
    eprintln!(
        "{} steps, {:.6} s simulated in {elapsed:.3} s wall ({:.0} steps/s); wrote {} ({size} bytes)",
        steps_done,
        last_t - t0,
        steps_done as f64 / elapsed.max(1e-9),
        out_path.display()
    );
    for (i, s) in scored.iter().zip(&sums) {
        eprintln!(
            "  {}: rel. RMS error {:.4}, peak error {:.4}",
            outputs.names[*i],
            s.rel_rms(),
            s.peak()
        );
    }
    if let Some(tw) = twin {
        for (i, s) in scored.iter().zip(&tw.sums) {
            eprintln!(
                "  compare.{} ({}): rel. RMS error {:.4}, peak error {:.4}",
                outputs.names[*i],
                c.compare_set.join(" "),
                s.rel_rms(),
                s.peak()
            );
        }
    }
    outcome.map_err(|m| {
        let code_hint = if super::supervise::interrupted().is_some() {
            " (the file is finished and valid)"
        } else {
            "; the file is finished with what was logged and the error is in /fmu/log"
        };
        Error::Data {
            source: c.fmu.display().to_string(),
            line: 0,
            message: format!("{m}{code_hint}"),
        }
    })
}
