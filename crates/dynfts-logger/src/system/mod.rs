//! `dynfts run --system FILE.ssp`: the logger as the master of a whole system (SSP 1.0).
//!
//! It reads `SystemStructure.ssd` ([`ssd`]), loads every component's FMU from the archive
//! through its C ABI, checks the system before any file exists (every connection's ends
//! exist, have the right causality and the same type; every declared signal connector is
//! connected; every bound parameter is a parameter of its FMU with the value's type), then
//! initialises and steps the components on a fixed communication grid and logs every
//! component's inputs, outputs and locals on its own channel (`/<component>`), the
//! system's inputs and outputs on `/system`, and every FMU's messages on `/fmu/log`.
//!
//! Master algorithms (`--master`), with step `h` from `t_j`:
//! - `jacobi` (default): every component's inputs are set from the outputs all components
//!   had at `t_j`, then all step. A signal crosses one component per step (as in
//!   fmucontainer's parallel mode).
//! - `gauss-seidel`: components step in connection order (a component after the ones that
//!   feed it; the SSD's order breaks ties and loops), each reading its inputs just before
//!   its step, so a signal crosses the chain within the step. Downstream of the plant the
//!   sensor then sees the strain at `t_{j+1}` one step earlier than under Jacobi.
//!
//! System inputs over a step (`--input-hold`): `first` (default) gives every component
//! that declares `canInterpolateInputs` the slope from this sample of a system input to
//! the next with fmi2SetRealInputDerivatives (order 1), so it sees the piecewise-linear
//! signal through the samples (the first-order hold; the inputs are known ahead, so the
//! slope is the coming segment's, not an extrapolation); `zero` holds them (a component
//! that cannot interpolate holds them either way). Connections between components are held: an output's value
//! over the coming step is not known at its start.
//!
//! Initialisation follows the connection order too: each component leaves initialisation
//! mode after the ones that feed it, with its inputs set from their initial outputs, so a
//! chain starts consistent (the sensor at the plant's initial strain).

pub mod ssd;

pub use super::drive::InputHold;
use super::import::Fmu;
use super::import::archive::{Archive, Budget, check_inside};
use super::import::description::ModelDescription;
use dynfts_core::error::{Error, Result};
use dynfts_core::rig::Scenario;
use dynfts_fmi::variable::{Causality, Kind};
use ssd::{ConnectorKind, Endpoint, ParameterValue, Ssd};
use std::path::{Path, PathBuf};

/// The master algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Master {
    /// All components read the outputs of the previous communication point, then step.
    Jacobi,
    /// Components step in connection order, each reading the latest outputs.
    GaussSeidel,
}

/// What drives the system's inputs.
pub enum SystemSource {
    /// A CSV: `time` (increasing, the communication points), then one column per system
    /// input, named after it.
    Csv(PathBuf),
    /// A test force on the system's one Real input, its time scale from the first natural
    /// period of the beam it drives.
    Scenario {
        /// The test force.
        scenario: Scenario,
        /// Peak force \[N\] (default: 20 for the hammer, else 1).
        amplitude: Option<f64>,
        /// Length \[s\] (default: the scenario's).
        duration: Option<f64>,
        /// Communication step \[s\] (default: the components' smallest DefaultExperiment
        /// stepSize).
        dt: Option<f64>,
    },
}

/// A run of a system.
pub struct SystemConfig {
    /// The SSP archive.
    pub ssp: PathBuf,
    /// Its inputs' drive.
    pub source: SystemSource,
    /// The master algorithm.
    pub master: Master,
    /// How system inputs are held over a step.
    pub input_hold: InputHold,
    /// The FMUs' debug logging.
    pub debug_logging: bool,
    /// The MCAP file.
    pub out: PathBuf,
    /// Also every logged signal as CSV.
    pub csv: Option<PathBuf>,
    /// The command line, for the metadata.
    pub command_line: String,
    /// Whether the FMUs run in a supervised child process, and the step timeout.
    pub supervision: crate::supervise::Supervision,
    /// The live view and the pace (`--live`, `--realtime`).
    pub live: crate::live::LiveView,
}

/// A value's route: where it is read and where it is written.
#[derive(Clone, Copy, Debug)]
enum From {
    SystemInput(usize),
    Output(usize, u32, Kind),
}
#[derive(Clone, Copy, Debug)]
enum To {
    Input(usize, u32, Kind),
    SystemOutput(usize),
}

/// The checked system: its components' FMUs and the resolved connections.
struct Checked {
    ssd: Ssd,
    fmus: Vec<Fmu>,
    wires: Vec<(From, To)>,
    /// Component indices in connection order.
    order: Vec<usize>,
    /// The feedback loops among the components (an algebraic loop where the FMUs feed
    /// through): run with the previous communication point's values on the loop.
    loops: Vec<String>,
    inputs: Vec<String>,
    outputs: Vec<(String, Option<String>)>,
    _scratch: Scratch,
}

/// A temporary folder removed when dropped.
struct Scratch(PathBuf);
impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn data_error(ssp: &Path, message: String) -> Error {
    Error::Data {
        source: ssp.display().to_string(),
        line: 0,
        message,
    }
}

/// Reads the SSD and every FMU the archive holds for it.
fn open(ssp: &Path) -> Result<(Ssd, Vec<Fmu>, Scratch)> {
    let fail = |m: String| data_error(ssp, m);
    let mut budget = Budget::default();
    let mut zip = Archive::open(ssp, "SSP").map_err(&fail)?;
    let text = zip
        .text("SystemStructure.ssd", &mut budget)
        .map_err(|m| fail(format!("SystemStructure.ssd: {m}")))?
        .ok_or_else(|| fail("holds no SystemStructure.ssd".into()))?;
    let ssd = Ssd::parse(&text).map_err(|m| fail(format!("SystemStructure.ssd {m}")))?;
    if ssd.components.is_empty() {
        return Err(fail(format!("system {:?} has no components", ssd.name)));
    }
    static COUNTER: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("dynfts-ssp-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| fail(format!("{}: {e}", dir.display())))?;
    let scratch = Scratch(dir.clone());
    let mut fmus = Vec::new();
    for (i, c) in ssd.components.iter().enumerate() {
        if ssd.components[..i].iter().any(|o| o.name == c.name) {
            return Err(fail(format!("two components are named {:?}", c.name)));
        }
        check_inside(&c.source).map_err(|m| fail(format!("component {:?}: {m}", c.name)))?;
        let path = dir.join(format!("{i}.fmu"));
        let found = zip
            .copy_to(&c.source, &path, &mut budget)
            .map_err(|m| fail(format!("component {:?}: {m}", c.name)))?;
        if !found {
            return Err(fail(format!(
                "component {:?}: its source {:?} is not in the archive (a missing resource)",
                c.name, c.source
            )));
        }
        let fmu = Fmu::load_within(&path, &mut budget)
            .map_err(|m| fail(format!("component {:?} ({}): {}", c.name, c.source, m)))?;
        fmus.push(fmu);
    }
    Ok((ssd, fmus, scratch))
}

fn kind_name(k: Kind) -> &'static str {
    match k {
        Kind::Real => "Real",
        Kind::Integer => "Integer",
        Kind::Boolean => "Boolean",
        Kind::String => "String",
        Kind::Enumeration => "Enumeration",
    }
}

/// Resolves one end: (component index or None, value reference, kind).
fn resolve(
    ssd: &Ssd,
    fmus: &[Fmu],
    end: &Endpoint,
    start: bool,
) -> std::result::Result<(Option<usize>, u32, Kind), String> {
    let role = if start { "start" } else { "end" };
    match &end.element {
        None => {
            let (i, c) = ssd
                .connectors
                .iter()
                .enumerate()
                .find(|(_, c)| c.name == end.connector)
                .ok_or_else(|| {
                    format!(
                        "a connection's {role} is the system connector {:?}, which the system \
                         does not declare",
                        end.connector
                    )
                })?;
            let wanted = if start {
                ConnectorKind::Input
            } else {
                ConnectorKind::Output
            };
            if c.kind != wanted {
                return Err(format!(
                    "{end} is a connection's {role} but is not a system {}",
                    if start { "input" } else { "output" }
                ));
            }
            Ok((None, i as u32, c.kind_type.unwrap_or(Kind::Real)))
        }
        Some(name) => {
            let i = ssd
                .components
                .iter()
                .position(|c| &c.name == name)
                .ok_or_else(|| {
                    format!("a connection's {role} names the unknown component {name:?}")
                })?;
            let v = fmus[i]
                .description
                .variable(&end.connector)
                .ok_or_else(|| {
                    format!(
                        "{end}: {} has no variable {:?}",
                        fmus[i].description.model_name, end.connector
                    )
                })?;
            let wanted = if start {
                Causality::Output
            } else {
                Causality::Input
            };
            if v.causality != wanted {
                return Err(format!(
                    "{end} is a connection's {role} but is not an {} of {}",
                    if start { "output" } else { "input" },
                    fmus[i].description.model_name
                ));
            }
            let declared = ssd.components[i]
                .connectors
                .iter()
                .find(|c| c.name == end.connector)
                .and_then(|c| c.kind_type);
            if let Some(k) = declared
                && k != v.kind
            {
                return Err(format!(
                    "{end} is declared {} in the SSD but the FMU's variable is {}",
                    kind_name(k),
                    kind_name(v.kind)
                ));
            }
            Ok((Some(i), v.vr, v.kind))
        }
    }
}

/// Connection order of the components: each after those that feed it (SSD order for ties
/// and loops).
fn connection_order(n: usize, wires: &[(From, To)]) -> Vec<usize> {
    let mut feeds = vec![vec![false; n]; n];
    for (from, to) in wires {
        if let (From::Output(a, ..), To::Input(b, ..)) = (from, to)
            && a != b
        {
            feeds[*a][*b] = true;
        }
    }
    let mut done = vec![false; n];
    let mut order = Vec::with_capacity(n);
    while order.len() < n {
        let ready = (0..n)
            .find(|&b| !done[b] && (0..n).all(|a| done[a] || !feeds[a][b]))
            .or_else(|| (0..n).find(|&b| !done[b]))
            .expect("some component is left");
        done[ready] = true;
        order.push(ready);
    }
    order
}

/// The feedback loops among the components (each as its components' names in order, the
/// first repeated at the end), self-loops included: strongly connected parts of the
/// connection graph, found by depth-first search from each component.
fn feedback_loops(names: &[String], wires: &[(From, To)]) -> Vec<String> {
    let n = names.len();
    let mut feeds = vec![Vec::new(); n];
    for (from, to) in wires {
        if let (From::Output(a, ..), To::Input(b, ..)) = (from, to)
            && !feeds[*a].contains(b)
        {
            feeds[*a].push(*b);
        }
    }
    // reach[a][b]: b is reachable from a over one or more connections.
    let mut reach = vec![vec![false; n]; n];
    for (a, row) in reach.iter_mut().enumerate() {
        let mut stack = feeds[a].clone();
        while let Some(b) = stack.pop() {
            if !row[b] {
                row[b] = true;
                stack.extend(feeds[b].iter().copied());
            }
        }
    }
    let mut seen = vec![false; n];
    let mut loops = Vec::new();
    for a in 0..n {
        if seen[a] || !reach[a][a] {
            continue;
        }
        let members: Vec<usize> = (0..n).filter(|&b| reach[a][b] && reach[b][a]).collect();
        for &m in &members {
            seen[m] = true;
        }
        let mut text: Vec<&str> = members.iter().map(|&m| names[m].as_str()).collect();
        text.push(names[members[0]].as_str());
        loops.push(text.join(" -> "));
    }
    loops
}

fn check(ssp: &Path) -> Result<Checked> {
    let (ssd, fmus, scratch) = open(ssp)?;
    let fail = |m: String| data_error(ssp, format!("SystemStructure.ssd: {m}"));
    let inputs: Vec<String> = ssd
        .connectors
        .iter()
        .filter(|c| c.kind == ConnectorKind::Input)
        .map(|c| c.name.clone())
        .collect();
    let outputs: Vec<(String, Option<String>)> = ssd
        .connectors
        .iter()
        .filter(|c| c.kind == ConnectorKind::Output)
        .map(|c| (c.name.clone(), c.unit.clone()))
        .collect();
    // A system connector's place among the inputs or the outputs.
    let place = |e: &Endpoint, input: bool| {
        if input {
            inputs.iter().position(|n| *n == e.connector)
        } else {
            outputs.iter().position(|(n, _)| *n == e.connector)
        }
        .expect("resolved as a system connector of that kind")
    };
    let mut wires = Vec::new();
    let mut fed: Vec<Endpoint> = Vec::new();
    for c in &ssd.connections {
        let (a, avr, ak) = resolve(&ssd, &fmus, &c.start, true).map_err(fail)?;
        let (b, bvr, bk) = resolve(&ssd, &fmus, &c.end, false).map_err(fail)?;
        if ak != bk {
            return Err(fail(format!(
                "the connection {} -> {} joins a {} to a {}; connected variables must have \
                 the same type",
                c.start,
                c.end,
                kind_name(ak),
                kind_name(bk)
            )));
        }
        if ak == Kind::String {
            return Err(fail(format!(
                "the connection {} -> {} carries a String, which this master does not pass",
                c.start, c.end
            )));
        }
        if fed.contains(&c.end) {
            return Err(fail(format!("{} is the end of two connections", c.end)));
        }
        fed.push(c.end.clone());
        let from = match a {
            None => From::SystemInput(place(&c.start, true)),
            Some(i) => From::Output(i, avr, ak),
        };
        let to = match b {
            None => To::SystemOutput(place(&c.end, false)),
            Some(i) => To::Input(i, bvr, bk),
        };
        wires.push((from, to));
    }
    // Every declared signal connector is connected.
    let touches = |e: &Endpoint| ssd.connections.iter().any(|c| &c.start == e || &c.end == e);
    let declared = ssd
        .connectors
        .iter()
        .map(|c| (None, c))
        .chain(ssd.components.iter().flat_map(|comp| {
            comp.connectors
                .iter()
                .map(move |c| (Some(comp.name.clone()), c))
        }));
    for (element, c) in declared {
        let e = Endpoint {
            element,
            connector: c.name.clone(),
        };
        if c.kind != ConnectorKind::Other && !touches(&e) {
            return Err(fail(format!(
                "{e} is declared as a{} but no connection reaches it (an unconnected \
                 connector): connect it or remove it",
                if c.kind == ConnectorKind::Input {
                    "n input"
                } else {
                    "n output"
                }
            )));
        }
    }
    for (comp, fmu) in ssd.components.iter().zip(&fmus) {
        for (name, value) in &comp.parameters {
            check_parameter(&fmu.description, &comp.name, name, value).map_err(fail)?;
        }
    }
    let order = connection_order(fmus.len(), &wires);
    let names: Vec<String> = ssd.components.iter().map(|c| c.name.clone()).collect();
    let loops = feedback_loops(&names, &wires);
    Ok(Checked {
        ssd,
        fmus,
        wires,
        order,
        loops,
        inputs,
        outputs,
        _scratch: scratch,
    })
}

fn check_parameter(
    md: &ModelDescription,
    component: &str,
    name: &str,
    value: &ParameterValue,
) -> std::result::Result<(), String> {
    let v = md.variable(name).ok_or_else(|| {
        format!(
            "component {component:?} binds the parameter {name:?}, which {} does not have",
            md.model_name
        )
    })?;
    if !matches!(v.causality, Causality::Parameter | Causality::Input) {
        return Err(format!(
            "component {component:?} binds {name:?}, which is not a parameter of {}",
            md.model_name
        ));
    }
    let ok = matches!(
        (value, v.kind),
        (ParameterValue::Real(_), Kind::Real)
            | (
                ParameterValue::Integer(_),
                Kind::Integer | Kind::Enumeration
            )
            | (ParameterValue::Boolean(_), Kind::Boolean)
            | (ParameterValue::String(_), Kind::String)
    );
    if !ok {
        return Err(format!(
            "component {component:?} binds {name:?} with a value of the wrong type ({} \
             declares it {})",
            md.model_name,
            kind_name(v.kind)
        ));
    }
    Ok(())
}

/// The drive: the communication points and the system inputs held from each.
struct Drive {
    times: Vec<f64>,
    /// values[j][k]: system input k over [t_j, t_j+1).
    values: Vec<Vec<f64>>,
    /// The force the scenario drives (its truth), if it is one.
    truth: Option<usize>,
}

/// The first natural period \[s\] of the beam the system input drives, from its FMU's
/// beam.* parameters (bound in the SSD, or their start values).
fn first_period(c: &Checked, input: &str) -> std::result::Result<f64, String> {
    let driven = c.wires.iter().find_map(|(f, t)| match (f, t) {
        (From::SystemInput(k), To::Input(i, ..)) if c.inputs[*k] == input => Some(*i),
        _ => None,
    });
    let i = driven.ok_or("the system input drives no component")?;
    let comp = &c.ssd.components[i];
    let value = |name: &str| -> std::result::Result<f64, String> {
        let bound = comp.parameters.iter().find_map(|(n, v)| match v {
            ParameterValue::Real(x) if n == name => Some(*x),
            _ => None,
        });
        bound
            .or_else(|| {
                c.fmus[i]
                    .description
                    .variable(name)
                    .and_then(|v| v.start.as_deref()?.parse().ok())
            })
            .ok_or_else(|| {
                format!(
                    "--scenario needs the beam the system input drives: component {:?} has \
                     no {name}; drive the system with --input FILE.csv",
                    comp.name
                )
            })
    };
    let (l, ei, m) = (
        value("beam.length")?,
        value("beam.EI")?,
        value("beam.massPerLength")?,
    );
    let omega = 1.875_104_068_711_961_f64.powi(2) * (ei / (m * l.powi(4))).sqrt();
    Ok(std::f64::consts::TAU / omega)
}

fn scenario_drive(
    c: &Checked,
    scenario: Scenario,
    amplitude: Option<f64>,
    duration: Option<f64>,
    dt: Option<f64>,
) -> std::result::Result<Drive, String> {
    let reals: Vec<usize> = (0..c.inputs.len()).collect();
    if reals.len() != 1 {
        return Err(format!(
            "--scenario drives a system with one input (a force); this one has {} ({}): use \
             --input FILE.csv",
            reals.len(),
            c.inputs.join(", ")
        ));
    }
    let t1 = first_period(c, &c.inputs[0])?;
    let dt = match dt {
        Some(dt) => dt,
        None => c
            .fmus
            .iter()
            .filter_map(|f| f.description.default_step)
            .fold(f64::INFINITY, f64::min),
    };
    if !(dt.is_finite() && dt > 0.0) {
        return Err(format!(
            "--dt = {dt} s: the communication step must be positive (no component gives a \
             DefaultExperiment stepSize, so pass --dt)"
        ));
    }
    let amplitude = amplitude.unwrap_or(if scenario == Scenario::Hammer {
        20.0
    } else {
        1.0
    });
    let duration = duration.unwrap_or(scenario.default_periods() * t1);
    if !(duration.is_finite() && duration > dt) {
        return Err(format!(
            "--duration = {duration} s must exceed --dt = {dt} s"
        ));
    }
    let n = (duration / dt).round() as usize + 1;
    let times: Vec<f64> = (0..n).map(|j| j as f64 * dt).collect();
    let values = times
        .iter()
        .map(|t| vec![scenario.force(*t, t1, amplitude)])
        .collect();
    Ok(Drive {
        times,
        values,
        truth: Some(0),
    })
}

fn csv_drive(c: &Checked, path: &Path) -> Result<Drive> {
    let text =
        std::fs::read_to_string(path).map_err(|e| Error::Io(format!("{}: {e}", path.display())))?;
    let fail = |line: usize, message: String| Error::Data {
        source: path.display().to_string(),
        line,
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or_else(|| fail(1, "is empty".into()))?;
    let names: Vec<&str> = header.split(',').map(|s| s.trim()).collect();
    if names.first() != Some(&"time") {
        return Err(fail(1, "the first column must be `time`".into()));
    }
    let mut columns = Vec::new();
    for input in &c.inputs {
        let k = names.iter().position(|n| n == input).ok_or_else(|| {
            fail(
                1,
                format!(
                    "has no column for the system input {input:?} (columns: {})",
                    names.join(", ")
                ),
            )
        })?;
        columns.push(k);
    }
    if let Some(extra) = names[1..]
        .iter()
        .find(|n| !c.inputs.iter().any(|i| i == *n))
    {
        return Err(fail(
            1,
            format!(
                "column {extra:?} is not a system input (inputs: {})",
                c.inputs.join(", ")
            ),
        ));
    }
    let (mut times, mut values) = (Vec::new(), Vec::new());
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').map(|s| s.trim()).collect();
        let num = |k: usize| -> Result<f64> {
            let cell = cells.get(k).copied().unwrap_or("");
            cell.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    fail(
                        i + 1,
                        format!("{} = {cell:?} is not a finite number", names[k]),
                    )
                })
        };
        let t = num(0)?;
        if let Some(last) = times.last()
            && t <= *last
        {
            return Err(fail(i + 1, format!("time {t} s does not increase")));
        }
        times.push(t);
        values.push(
            columns
                .iter()
                .map(|k| num(*k))
                .collect::<Result<Vec<_>>>()?,
        );
    }
    if times.len() < 2 {
        return Err(fail(1, "needs at least two rows (one step)".into()));
    }
    let truth = (c.inputs.len() == 1).then_some(0);
    Ok(Drive {
        times,
        values,
        truth,
    })
}

mod run;
pub use run::run_system;
