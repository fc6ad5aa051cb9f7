//! `dynfts run`: the arguments of the companion logger; the work is `crate::logger`.

use super::simulate::{RigArgs, parse_scenario};
use crate::error::Result;
use crate::logger::{Channels, RunConfig, Source};
use crate::rig::Scenario;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct RunArgs {
    /// The FMI 2.0 Co-Simulation FMU to run.
    #[arg(long, required_unless_present = "system", conflicts_with = "system")]
    pub fmu: Option<PathBuf>,
    /// Run a whole system instead: an SSP 1.0 archive (SystemStructure.ssd and its FMUs),
    /// every component through its C ABI, each logged on its own channel. --scenario
    /// drives its one input (a force), --input a CSV with a column per system input.
    #[arg(long)]
    pub system: Option<PathBuf>,
    /// With --system: the master algorithm (jacobi: all components read the outputs of
    /// the previous communication point; gauss-seidel: in connection order, each reading
    /// the latest outputs).
    #[arg(long, value_enum, default_value = "jacobi", requires = "system")]
    pub master: crate::logger::system::Master,
    /// How the inputs move over a step (first: straight lines between the samples, each
    /// sample's slope to the next given with fmi2SetRealInputDerivatives to FMUs that
    /// declare canInterpolateInputs, as a rig applies a force; zero: each sample held, as
    /// masters without input derivatives do). For --input CSVs and --system; a --scenario
    /// into a single FMU holds.
    #[arg(long, value_enum, default_value = "first")]
    pub input_hold: crate::logger::InputHold,
    /// Drive the FMU's `strain` input from the simulated rig with this test force.
    /// Without --scenario and --input nothing is driven: the inputs keep their start
    /// values, and the run takes the FMU's DefaultExperiment (start, stop and step; or
    /// --duration and --dt).
    #[arg(long, value_parser = parse_scenario(), conflicts_with = "input")]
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
    /// End the run when one FMU call takes longer than this [s] (an FMU that stops
    /// answering); the log is finished with the reason.
    #[arg(
        long,
        value_name = "SECONDS",
        value_parser = positive("number of seconds"),
        conflicts_with = "in_process",
        allow_hyphen_values = true
    )]
    pub step_timeout: Option<f64>,
    /// Serve the run live over the Foxglove WebSocket protocol while it writes the MCAP,
    /// with the same channels, schemas and messages: ADDR is HOST:PORT, or a port on
    /// loopback; without one, 127.0.0.1:8765 (another interface only when given). In
    /// Foxglove: Open connection, Foxglove WebSocket, ws://ADDR. A client that cannot keep
    /// up loses live messages, never the file's.
    #[cfg(feature = "live")]
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = dynfts_live::DEFAULT_ADDR)]
    pub live: Option<String>,
    /// Pace the run against the wall clock: FACTOR simulated seconds per second (1 = real
    /// time, 0.1 = ten times slower), so that a person can watch it live. Without it the
    /// run goes as fast as it can.
    #[arg(long, value_name = "FACTOR", value_parser = positive("factor (simulated seconds per wall-clock second; 1 is real time)"))]
    pub realtime: Option<f64>,
    /// Run the FMU in this process instead of a supervised child process. Faster to
    /// start and what a debugger or valgrind wants, but a crashing FMU then takes the
    /// run and the unflushed part of the log with it.
    #[arg(long)]
    pub in_process: bool,
}

/// A clap parser of a positive, finite number; `what` completes "is not a positive ...".
fn positive(what: &'static str) -> impl Fn(&str) -> std::result::Result<f64, String> + Clone {
    move |s| match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("'{s}' is not a positive {what}")),
    }
}

/// The live server of `--live` (started before the run, so that a bad address is refused
/// before any file), and the view the logger takes its sink from.
struct Live {
    view: crate::logger::live::LiveView,
    #[cfg(feature = "live")]
    server: Option<dynfts_live::LiveServer>,
}

impl Live {
    fn start(a: &RunArgs) -> Result<Live> {
        #[cfg(feature = "live")]
        let (sink, server) = match &a.live {
            Some(text) => {
                let addr = dynfts_live::parse_addr(text).map_err(crate::Error::Refused)?;
                let mut server =
                    dynfts_live::LiveServer::start(addr).map_err(crate::Error::Refused)?;
                eprintln!(
                    "live: serving the run on ws://{} (Foxglove: Open connection, Foxglove WebSocket)",
                    server.addr()
                );
                let sink = server
                    .take_sink()
                    .map(|s| std::sync::Arc::new(std::sync::Mutex::new(Some(s))));
                (sink, Some(server))
            }
            None => (None, None),
        };
        #[cfg(not(feature = "live"))]
        let sink = None;
        Ok(Live {
            view: crate::logger::live::LiveView {
                sink,
                realtime: a.realtime,
            },
            #[cfg(feature = "live")]
            server,
        })
    }

    /// Says what the live view sent once the run is over.
    fn report(&self) {
        #[cfg(feature = "live")]
        if let Some(s) = &self.server {
            eprintln!("{}", s.report());
        }
    }
}

fn supervision(a: &RunArgs) -> crate::logger::supervise::Supervision {
    crate::logger::supervise::Supervision {
        isolate: !a.in_process,
        step_timeout: a.step_timeout,
    }
}

/// Runs the logger on the parsed arguments.
pub fn run(a: &RunArgs) -> Result<()> {
    let Some(fmu) = &a.fmu else {
        return run_system(a);
    };
    let mut inputs = vec![("--fmu", fmu.as_path())];
    inputs.extend(a.input.as_deref().map(|p| ("--input", p)));
    inputs.extend(a.params.as_deref().map(|p| ("--params", p)));
    super::check_outputs(
        None,
        &[("--out", Some(&a.out)), ("--csv", a.csv.as_deref())],
        &inputs,
    )?;
    let params = match &a.params {
        Some(p) => Some((p.clone(), crate::io::params::read(p)?.fmu_settings())),
        None => None,
    };
    let source = match (a.scenario, &a.input) {
        (_, Some(p)) => Source::Csv(p.clone()),
        (Some(scenario), None) => {
            let rig = a.rig.clone();
            let multi_rig = a.rig.clone();
            Source::Scenario {
                scenario,
                seed: a.rig.seed,
                record: Box::new(move |plant, dt| rig.stream(scenario, plant, dt)),
                record_multi: Box::new(move |plant, dt| {
                    multi_rig.record_multi(scenario, plant, dt)
                }),
            }
        }
        (None, None) => Source::Free {
            duration: a.rig.duration,
            dt: a.rig.dt,
        },
    };
    let live = Live::start(a)?;
    let r = crate::logger::run(&RunConfig {
        fmu: fmu.clone(),
        source,
        params,
        set: a.set.clone(),
        compare_set: a.compare_set.clone(),
        estimate_delay: a.estimate_delay,
        debug_logging: a.debug_logging,
        input_hold: a.input_hold,
        channels: a.channels,
        out: a.out.clone(),
        csv: a.csv.clone(),
        command_line: std::env::args().collect::<Vec<_>>().join(" "),
        supervision: supervision(a),
        live: live.view.clone(),
    });
    live.report();
    r
}

/// `dynfts run --system`: the system's own flags; the single FMU's are refused.
fn run_system(a: &RunArgs) -> Result<()> {
    use crate::logger::system::{SystemConfig, SystemSource, run_system};
    let ssp = a.system.clone().expect("clap requires --fmu or --system");
    let refused = [
        ("--set", !a.set.is_empty()),
        ("--params", a.params.is_some()),
        ("--compare-set", !a.compare_set.is_empty()),
        ("--estimate-delay", a.estimate_delay.is_some()),
    ];
    if let Some((flag, _)) = refused.iter().find(|(_, given)| *given) {
        return Err(crate::Error::InvalidParameter {
            name: (*flag).into(),
            value: "given with --system".into(),
            valid: "parameters of a system are set in its SSD (ParameterBindings); \
                    --set, --params, --compare-set and --estimate-delay go with --fmu"
                .into(),
        });
    }
    let mut inputs = vec![("--system", ssp.as_path())];
    inputs.extend(a.input.as_deref().map(|p| ("--input", p)));
    super::check_outputs(
        None,
        &[("--out", Some(&a.out)), ("--csv", a.csv.as_deref())],
        &inputs,
    )?;
    let source = match (a.scenario, &a.input) {
        (_, Some(p)) => SystemSource::Csv(p.clone()),
        (Some(scenario), None) => SystemSource::Scenario {
            scenario,
            amplitude: a.rig.amplitude,
            duration: a.rig.duration,
            dt: a.rig.dt,
        },
        (None, None) => {
            return Err(crate::error::Error::Refused(
                "--system needs a drive: give --scenario (the rig on the plant's force) or \
                 --input (a CSV of the system's inputs); a single --fmu runs without one"
                    .into(),
            ));
        }
    };
    let live = Live::start(a)?;
    let r = run_system(&SystemConfig {
        ssp,
        source,
        master: a.master,
        input_hold: a.input_hold,
        debug_logging: a.debug_logging,
        out: a.out.clone(),
        csv: a.csv.clone(),
        command_line: std::env::args().collect::<Vec<_>>().join(" "),
        supervision: supervision(a),
        live: live.view.clone(),
    });
    live.report();
    r
}
