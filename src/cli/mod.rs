//! Argument parsing and the subcommands. Every flag is validated here with its own
//! name, before any output file is created.

// The reports go through `console` (standard output and error, or a front end's buffers).
macro_rules! out {
    ($($t:tt)*) => { $crate::cli::console::out(format_args!($($t)*)) };
}
macro_rules! outln {
    () => { $crate::cli::console::out(format_args!("\n")) };
    ($($t:tt)*) => { $crate::cli::console::out(format_args!("{}\n", format_args!($($t)*))) };
}
macro_rules! errln {
    ($($t:tt)*) => { $crate::cli::console::err(format_args!("{}\n", format_args!($($t)*))) };
}

mod compare;
pub mod console;
mod design;
mod identify;
mod invert;
mod recover;
mod run;
mod simulate;

pub use crate::app::config::AlphaSetting;
use crate::app::config::{BeamPreset, EstimatorKind, SensorConfig, Settings, Spelling};
use crate::error::{Error, Result};
use crate::estimate::theta::MAX_INVERTER_MODES;
use crate::model::multi::Load;
use clap::{Args, Parser, Subcommand, ValueEnum};

/// Dynamic force sensing on a cantilever: gauge placement, simulation and inversion.
///
/// Without a subcommand it runs the demo on the embedded defaults (the steel beam).
#[derive(Parser, Debug)]
#[command(name = "dynfts", version, about, long_about = None)]
pub struct Cli {
    /// The subcommand; none runs the main job on the defaults (`demo`).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Gauge placement: sigma_min(M(h)), minimum phase, admissible intervals, h*.
    Design(design::DesignArgs),
    /// Plant plus inverse in process on a test force; reports the error metrics.
    Simulate(simulate::SimulateArgs),
    /// Invert a recorded strain signal (CSV with time and strain columns) offline.
    Invert(invert::InvertArgs),
    /// Run an FMI 2.0 Co-Simulation FMU and log every signal to MCAP.
    Run(run::RunArgs),
    /// Every estimator and the quasi-static baseline on the same data, with sweeps of
    /// sample rate and noise.
    Compare(compare::CompareArgs),
    /// Fit EI, damping and gauge factor to a hammer test (time,force,strain).
    Identify(identify::IdentifyArgs),
    /// Rebuild an MCAP file whose writer died, keeping every finished chunk.
    Recover(recover::RecoverArgs),
    /// The demo: design and a hammer simulation on the defaults, plots in target/dynfts-demo.
    Demo(ModelArgs),
}

/// The named beams.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum BeamName {
    /// 0.2 m steel strip, 20 mm x 2 mm, gauge at 0.1 m, 2 kHz (the seed's experiment).
    Steel,
    /// L = EI = m = 1, xi = 0.001, c = 1, gauge at 0.5 (the seed's simulations).
    Unit,
}

/// Model flags shared by every subcommand.
#[derive(Args, Debug, Clone)]
pub struct ModelArgs {
    /// Beam preset; the flags below override its fields.
    #[arg(long, value_enum, default_value = "steel")]
    pub beam: BeamName,
    /// Beam length L [m].
    #[arg(long, allow_hyphen_values = true)]
    pub length: Option<f64>,
    /// Bending stiffness EI [N m^2].
    #[arg(long, allow_hyphen_values = true)]
    pub ei: Option<f64>,
    /// Mass per unit length m [kg/m].
    #[arg(long, allow_hyphen_values = true)]
    pub mass_per_length: Option<f64>,
    /// Structural damping xi of PDE (1) [N m^2 s].
    #[arg(long, allow_hyphen_values = true)]
    pub damping: Option<f64>,
    /// Modal damping: one damping ratio per mode [1], comma-separated, each in [0, 1) (0: undamped),
    /// replacing PDE (1)'s xi (modes beyond the list take its last ratio).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub damping_ratio: Vec<f64>,
    /// Gauge position h [m], in (0, L); several gauges as h1,h2,... Default: the preset's.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub gauge_position: Vec<f64>,
    /// Gauge distance from the neutral axis c [m] (strain = c * curvature); one per gauge
    /// as c1,c2,... (negative for a gauge on the other surface), or one for all.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub strain_per_curvature: Vec<f64>,
    /// The tip loads to estimate: force, moment, or force,moment.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "force")]
    pub loads: Vec<LoadName>,
    /// Number of modes N of the model.
    #[arg(long, default_value_t = 3, allow_hyphen_values = true)]
    pub modes: i64,
    /// Regularisation alpha of eq. (12), >= 1/2 (1/2 is backward Euler), or `auto`: the
    /// alpha that minimises the predicted force error for the record's noise level.
    /// Implies `--estimator seed`. Default: 0.5.
    #[arg(long, allow_hyphen_values = true, value_parser = parse_alpha)]
    pub alpha: Option<AlphaSetting>,
    /// Gauge noise standard deviation [strain] for --alpha auto. Default: estimated from
    /// the record (its A/D step, or its spectral floor).
    #[arg(long, allow_hyphen_values = true)]
    pub noise_std: Option<f64>,
    /// Beam and gauge parameters from `dynfts identify --write-params` (JSON); the flags
    /// above override its values.
    #[arg(long)]
    pub params: Option<std::path::PathBuf>,
    /// The force estimator: kalman (the augmented Kalman filter on the exactly sampled
    /// model, tuned by maximum likelihood from the record; stable at any gauge position)
    /// or seed (the paper's eq. (12), which needs a minimum-phase gauge position).
    /// Default: kalman, or seed when --alpha is given.
    #[arg(long, value_enum)]
    pub estimator: Option<EstimatorName>,
    /// Kalman: delay of the estimate [samples], >= 1 (above 1 a fixed-lag smoother).
    /// Default: 1, and 5 for force and moment together (which it tells apart).
    #[arg(long, allow_hyphen_values = true)]
    pub lag: Option<i64>,
    /// Kalman: force-rate standard deviation [N/s]. Default: maximum likelihood.
    #[arg(long, allow_hyphen_values = true)]
    pub force_rate_std: Option<f64>,
}

/// The loads the CLI names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LoadName {
    /// The tip force F [N].
    Force,
    /// The tip moment T [N m].
    Moment,
}

/// The estimators the CLI offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum EstimatorName {
    /// The seed's regularised backward Euler, eq. (12).
    Seed,
    /// The augmented Kalman filter (crate::estimate::kalman).
    Kalman,
}

fn parse_alpha(text: &str) -> std::result::Result<AlphaSetting, String> {
    if text == "auto" {
        return Ok(AlphaSetting::Auto);
    }
    text.parse::<f64>()
        .map(AlphaSetting::Fixed)
        .map_err(|_| format!("'{text}' is neither a number nor 'auto'"))
}

impl ModelArgs {
    /// The flags as the library's settings.
    pub fn settings(&self) -> Settings {
        Settings {
            beam: match self.beam {
                BeamName::Steel => BeamPreset::Steel,
                BeamName::Unit => BeamPreset::Unit,
            },
            length: self.length,
            ei: self.ei,
            mass_per_length: self.mass_per_length,
            damping: self.damping,
            damping_ratio: self.damping_ratio.clone(),
            gauge_position: self.gauge_position.clone(),
            strain_per_curvature: self.strain_per_curvature.clone(),
            loads: self
                .loads
                .iter()
                .map(|l| match l {
                    LoadName::Force => Load::Force,
                    LoadName::Moment => Load::Moment,
                })
                .collect(),
            modes: self.modes,
            alpha: self.alpha,
            noise_std: self.noise_std,
            params: self.params.clone(),
            estimator: self.estimator.map(|e| match e {
                EstimatorName::Seed => EstimatorKind::Seed,
                EstimatorName::Kalman => EstimatorKind::Kalman,
            }),
            lag: self.lag,
            force_rate_std: self.force_rate_std,
        }
    }

    /// Checks every flag by its own name; `max_modes` is the subcommand's N range.
    pub fn resolve(&self, max_modes: usize) -> Result<SensorConfig> {
        self.settings().resolve(max_modes, Spelling::Flags)
    }
}

/// A report as JSON with sorted keys, as every subcommand's `--json` prints it.
pub fn pretty_json(report: &impl serde::Serialize) -> String {
    let value = serde_json::to_value(report).expect("a report of finite values");
    serde_json::to_string_pretty(&value).expect("JSON of finite values")
}

/// Refuses outputs that are one of the inputs (`--params` of `model` and `inputs`).
pub fn check_outputs(
    model: Option<&ModelArgs>,
    outputs: &[(&str, Option<&std::path::Path>)],
    inputs: &[(&str, &std::path::Path)],
) -> Result<()> {
    let mut all: Vec<(&str, &std::path::Path)> = inputs.to_vec();
    if let Some(p) = model.and_then(|m| m.params.as_deref()) {
        all.push(("--params", p));
    }
    let outputs: Vec<(&str, &std::path::Path)> = outputs
        .iter()
        .filter_map(|(f, p)| p.map(|p| (*f, p)))
        .collect();
    crate::io::paths::check_outputs(&outputs, &all)
}

/// How a record file is read: the flags that `invert` and `identify` share.
#[derive(Args, Debug, Clone, Default)]
pub struct RecordArgs {
    /// The sampling rate [Hz], overriding the timestamps (jittered, coarse or in another
    /// unit): sample j is at the first time plus j / rate.
    #[arg(long, allow_hyphen_values = true)]
    pub sample_rate: Option<f64>,
    /// Fill gaps of up to N samples by linear interpolation, and report each: rows missing
    /// from the time column, and empty or non-finite (NaN) samples. 0 refuses every gap.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub fill_gaps: usize,
}

impl RecordArgs {
    fn reading(&self) -> crate::io::record::Reading {
        crate::io::record::Reading {
            sample_rate: self.sample_rate,
            fill_gaps: self.fill_gaps,
        }
    }
}

/// Reads the columns `names` of `input` as `record` says, warns of a suspicious time
/// unit and reports each filled gap; returns the time, the columns and the period [s].
pub fn read_record(
    input: &std::path::Path,
    names: &[&str],
    record: &RecordArgs,
) -> Result<(Vec<f64>, Vec<Vec<f64>>, f64)> {
    let name = input.display().to_string();
    let file = console::open(input)?;
    let read = crate::io::record::read_named_columns_with(&name, file, names, &record.reading())?;
    for gap in &read.filled {
        errln!("{name}: filled {} (linear)", gap.describe());
    }
    if let Some(w) = crate::io::record::time_unit_warning(read.tau) {
        errln!("warning: {name}: {w}");
    }
    Ok((read.time, read.columns, read.tau))
}

/// A record's time, its `leading` columns (such as `force`), one strain column per gauge,
/// and the sampling period [s]: `strain` for one gauge, else `strain_1..strain_p` or
/// `strain[1]..strain[p]`; a header with none of them is reported as for the first.
pub fn read_strain_columns(
    input: &std::path::Path,
    leading: &[&str],
    gauges: usize,
    record: &RecordArgs,
) -> Result<(Vec<f64>, Vec<Vec<f64>>, f64)> {
    let read = |cols: &[String]| -> Result<(Vec<f64>, Vec<Vec<f64>>, f64)> {
        let names: Vec<&str> = leading
            .iter()
            .copied()
            .chain(cols.iter().map(|c| c.as_str()))
            .collect();
        read_record(input, &names, record)
    };
    let mut spellings: Vec<Vec<String>> = Vec::new();
    if gauges == 1 {
        spellings.push(vec!["strain".into()]);
    }
    spellings.push((1..=gauges).map(|i| format!("strain_{i}")).collect());
    spellings.push((1..=gauges).map(|i| format!("strain[{i}]")).collect());
    let mut first = None;
    for cols in &spellings {
        match read(cols) {
            Ok(r) => return Ok(r),
            Err(Error::Data { line: 1, .. }) if first.is_some() => {}
            Err(e @ Error::Data { line: 1, .. }) => first = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(first.expect("at least one spelling was tried"))
}

/// Writes `text` to `path` atomically (a temporary file renamed).
pub fn write_text(path: &std::path::Path, text: &str) -> Result<()> {
    crate::io::record::write_atomically(path, |w| std::io::Write::write_all(w, text.as_bytes()))
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Some(Command::Design(a)) => design::run(&a),
        Some(Command::Simulate(a)) => simulate::run(&a),
        Some(Command::Invert(a)) => invert::run(&a),
        Some(Command::Run(a)) => run::run(&a),
        Some(Command::Recover(a)) => recover::run(&a),
        Some(Command::Identify(a)) => identify::run(&a),
        Some(Command::Compare(a)) => compare::run(&a),
        Some(Command::Demo(m)) => demo(&m),
        None => demo(&ModelArgs::parse_defaults()),
    }
}

impl ModelArgs {
    fn parse_defaults() -> ModelArgs {
        #[derive(Parser)]
        struct Only {
            #[command(flatten)]
            m: ModelArgs,
        }
        Only::parse_from(["dynfts"]).m
    }
}

/// The main job on the defaults: the design study and a hammer simulation.
fn demo(model: &ModelArgs) -> Result<()> {
    let dir = std::path::Path::new("target/dynfts-demo");
    std::fs::create_dir_all(dir).map_err(|e| Error::Io(format!("{}: {e}", dir.display())))?;
    let design = design::DesignArgs {
        model: model.clone(),
        tolerance: 0.05,
        points: 200,
        h: Vec::new(),
        json: false,
        plot: Some(dir.join("design.svg")),
        evaluate: false,
        min_spacing: 0.02,
        tasks: false,
        evaluate_tasks: None,
        from_tasks: None,
    };
    design::run(&design)?;
    outln!();
    let sim = simulate::SimulateArgs {
        model: model.clone(),
        scenario: crate::rig::Scenario::Hammer,
        rig: simulate::RigArgs {
            seed: 1,
            ..simulate::RigArgs::default()
        },
        allow_unstable: false,
        json: false,
        csv: Some(dir.join("hammer.csv")),
        plot: Some(dir.join("hammer.svg")),
    };
    simulate::run(&sim)?;
    outln!();
    let mut written = vec!["design.svg", "hammer.csv", "hammer.svg"];
    let setup = model.resolve(MAX_INVERTER_MODES)?;
    match demo_fmu() {
        Ok(fmu) => {
            // Eq. (12) first (the FMU's default is the filter), the filter beside it.
            let set = vec![
                "estimator=0".to_string(),
                format!("beam.length={:?}", setup.beam.length),
                format!("beam.EI={:?}", setup.beam.ei),
                format!("beam.massPerLength={:?}", setup.beam.mass_per_length),
                format!("beam.damping={:?}", setup.beam.damping),
                format!("gauge.position={:?}", setup.h),
                format!("gauge.strainPerCurvature={:?}", setup.c),
                format!("modes={}", setup.modes),
                match setup.alpha {
                    AlphaSetting::Fixed(a) => format!("alpha={a:?}"),
                    AlphaSetting::Auto => "alphaAuto=true".into(),
                },
            ];
            // The Kalman filter side by side, tuned by maximum likelihood on the same rig.
            let rig = sim.rig.record(crate::rig::Scenario::Hammer, &setup)?;
            let model = setup.model()?;
            let tuning = crate::estimate::kalman::tune(
                &model,
                rig.dt,
                &rig.strain,
                None,
                1,
                crate::model::sampled::Hold::First,
                true,
            )?;
            let compare_set = vec![
                "estimator=1".to_string(),
                format!("gauge.noiseStd={:?}", tuning.noise_std),
                format!("kalman.forceRateStd={:?}", tuning.force_rate_std),
            ];
            let out = dir.join("hammer.mcap");
            let logger = run::RunArgs {
                fmu: Some(fmu),
                system: None,
                master: crate::logger::system::Master::Jacobi,
                input_hold: crate::logger::InputHold::First,
                scenario: Some(crate::rig::Scenario::Hammer),
                input: None,
                rig: sim.rig.clone(),
                set,
                params: None,
                compare_set,
                estimate_delay: None,
                debug_logging: false,
                channels: crate::logger::Channels::Combined,
                out: out.clone(),
                csv: None,
                step_timeout: None,
                #[cfg(feature = "live")]
                live: None,
                realtime: None,
                in_process: false,
            };
            outln!(
                "logging the FMU on the 12-mode, 12-bit hammer rig to {}, with the Kalman filter \
                 (noise {:.3e}, force rate {:.0} N/s by maximum likelihood) side by side on /compare:",
                out.display(),
                tuning.noise_std,
                tuning.force_rate_std
            );
            run::run(&logger)?;
            outln!(
                "\nopen it with `rerun {}` or in Foxglove with examples/foxglove-layout.json",
                out.display()
            );
            written.push("hammer.mcap");
            if demo_system(dir)? {
                written.push("system.mcap");
            }
        }
        Err(why) => outln!("(skipping the FMU log: {why})"),
    }
    outln!("\nwrote {}/{{{}}}", dir.display(), written.join(", "));
    Ok(())
}

/// The main job's last part: the packaged system (the sensor on the 12-mode plant, SSP)
/// on the hammer, with dynfts as its master. Whether it ran (the SSP exists).
fn demo_system(dir: &std::path::Path) -> Result<bool> {
    let ssp = std::path::PathBuf::from("target/fmu/SensorOnBeam.ssp");
    if !ssp.exists() {
        outln!("(skipping the system: no {})", ssp.display());
        return Ok(false);
    }
    let out = dir.join("system.mcap");
    outln!(
        "\nrunning the system {} (the sensor on a 12-mode plant FMU) on the hammer, Jacobi \
         master, to {}:",
        ssp.display(),
        out.display()
    );
    let system = run::RunArgs {
        fmu: None,
        system: Some(ssp),
        master: crate::logger::system::Master::Jacobi,
        input_hold: crate::logger::InputHold::First,
        scenario: Some(crate::rig::Scenario::Hammer),
        input: None,
        rig: simulate::RigArgs::default(),
        set: Vec::new(),
        params: None,
        compare_set: Vec::new(),
        estimate_delay: None,
        debug_logging: false,
        channels: crate::logger::Channels::Combined,
        out: out.clone(),
        csv: None,
        step_timeout: None,
        #[cfg(feature = "live")]
        live: None,
        realtime: None,
        in_process: false,
    };
    run::run(&system)?;
    outln!(
        "open it in Foxglove with examples/foxglove-layout-system.json, or `rerun {}`",
        out.display()
    );
    Ok(true)
}

/// The packaged FMU, built with fmu_build when this is a source checkout and it is missing.
fn demo_fmu() -> std::result::Result<std::path::PathBuf, String> {
    let fmu = std::path::PathBuf::from("target/fmu/DynamicForceSensor.fmu");
    if fmu.exists() {
        return Ok(fmu);
    }
    if !std::path::Path::new("fmu_build/Cargo.toml").exists() {
        return Err("no target/fmu/DynamicForceSensor.fmu, and this is not the source tree".into());
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    // The demo's FMU runs here: without cargo-zigbuild it is built for this machine.
    let args = [
        "run",
        "--quiet",
        "--release",
        "-p",
        "fmu_build",
        "--",
        "--native-without-zig",
    ];
    outln!("building the FMU: {cargo} {}", args.join(" "));
    let status = std::process::Command::new(&cargo)
        .args(args)
        .status()
        .map_err(|e| format!("cannot run {cargo}: {e}"))?;
    if status.success() && fmu.exists() {
        Ok(fmu)
    } else {
        Err(format!("fmu_build failed ({status})"))
    }
}
