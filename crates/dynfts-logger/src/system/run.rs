//! One run of a checked system: instantiate, bind, initialise in connection order, step
//! with the chosen master, log, and score the force estimates against a driven force.

use super::{Checked, Drive, From, InputHold, Master, SystemConfig, SystemSource, To, check};
use super::{csv_drive, data_error, scenario_drive};
use crate::import::{Instance, LogMessage, failed};
use crate::layout::Reader;
use crate::mcap_log::{Group, McapLog};
use crate::session::forward;
use dynfts_core::error::{Error, Result};
use dynfts_core::rig::metrics;
use dynfts_fmi::variable::{Causality, Kind};
use std::collections::BTreeMap;
use std::io::Write;

/// Reads a connection's start.
fn read(from: From, insts: &mut [Instance], inputs: &[f64]) -> std::result::Result<f64, String> {
    match from {
        From::SystemInput(k) => Ok(inputs[k]),
        From::Output(i, vr, kind) => {
            let inst = &mut insts[i];
            let (status, v) = match kind {
                // FMI 3.0's numeric types all read as doubles.
                _ if inst.is_fmi3() => {
                    let mut v = [0.0];
                    (inst.get_real(&[vr], &mut v), v[0])
                }
                Kind::Real => {
                    let mut v = [0.0];
                    (inst.get_real(&[vr], &mut v), v[0])
                }
                Kind::Boolean => {
                    let mut v = [0];
                    (inst.get_boolean(&[vr], &mut v), v[0] as f64)
                }
                _ => {
                    let mut v = [0];
                    (inst.get_integer(&[vr], &mut v), v[0] as f64)
                }
            };
            if failed(status) {
                return Err(format!(
                    "{} of value reference {vr} failed ({status})",
                    inst.call_name("Get")
                ));
            }
            Ok(v)
        }
    }
}

/// Writes a value into a component's input.
fn write(inst: &mut Instance, vr: u32, kind: Kind, v: f64) -> std::result::Result<(), String> {
    let status = match kind {
        _ if inst.is_fmi3() => inst.set_real(&[vr], &[v]),
        Kind::Real => inst.set_real(&[vr], &[v]),
        Kind::Boolean => inst.set_boolean(&[vr], &[(v != 0.0) as i32]),
        _ => inst.set_integer(&[vr], &[v as i32]),
    };
    if failed(status) {
        return Err(format!(
            "{} of value reference {vr} to {v} failed ({status})",
            inst.call_name("Set")
        ));
    }
    Ok(())
}

/// Propagates every connection into component `target` (all components for None).
fn propagate(
    c: &Checked,
    insts: &mut [Instance],
    inputs: &[f64],
    target: Option<usize>,
) -> std::result::Result<(), String> {
    for (from, to) in &c.wires {
        if let To::Input(i, vr, kind) = *to
            && target.is_none_or(|t| t == i)
        {
            let v = read(*from, insts, inputs)?;
            write(&mut insts[i], vr, kind, v)?;
        }
    }
    Ok(())
}

/// The first-order hold of the system inputs: component `target`'s (all for None) Real
/// inputs fed by a system input get the slope from `u` to `next` over `h` \[s\], where the
/// component can interpolate its inputs.
fn slopes(
    c: &Checked,
    insts: &mut [Instance],
    (u, next, h): (&[f64], &[f64], f64),
    target: Option<usize>,
) -> std::result::Result<(), String> {
    for (from, to) in &c.wires {
        if let (From::SystemInput(k), To::Input(i, vr, Kind::Real)) = (*from, *to)
            && target.is_none_or(|t| t == i)
            && c.fmus[i].description.can_interpolate_inputs
        {
            let slope = (next[k] - u[k]) / h;
            let status = insts[i].set_real_input_derivatives(&[vr], &[1], &[slope]);
            if failed(status) {
                return Err(format!(
                    "fmi2SetRealInputDerivatives of value reference {vr} to {slope} failed \
                     ({status})"
                ));
            }
        }
    }
    Ok(())
}

/// The system outputs' current values.
fn system_outputs(
    c: &Checked,
    insts: &mut [Instance],
    inputs: &[f64],
    out: &mut [f64],
) -> std::result::Result<(), String> {
    for (from, to) in &c.wires {
        if let To::SystemOutput(k) = *to {
            out[k] = read(*from, insts, inputs)?;
        }
    }
    Ok(())
}

fn bind(c: &Checked, i: usize, inst: &mut Instance) -> std::result::Result<(), String> {
    use super::ssd::ParameterValue as P;
    let md = &c.fmus[i].description;
    for (name, value) in &c.ssd.components[i].parameters {
        let v = md.variable(name).expect("checked");
        let status = match value {
            P::Real(x) => inst.set_real(&[v.vr], &[*x]),
            P::Integer(x) => inst.set_integer(&[v.vr], &[*x]),
            P::Boolean(x) => inst.set_boolean(&[v.vr], &[*x as i32]),
            P::String(x) => inst.set_string(
                &[v.vr],
                &[std::ffi::CString::new(x.as_str()).unwrap_or_default()],
            ),
        };
        if failed(status) {
            return Err(format!(
                "component {:?} refused {name} = {value:?} ({status})",
                c.ssd.components[i].name
            ));
        }
    }
    Ok(())
}

/// Messages of every instance, tagged with the call.
fn collect(insts: &[Instance], call: &str, into: &mut Vec<(String, LogMessage)>) {
    for inst in insts {
        into.extend(inst.take_log().into_iter().map(|m| (call.to_string(), m)));
    }
}

/// Instantiates, binds and initialises every component in connection order.
fn initialise<'f>(
    c: &'f Checked,
    cfg: &SystemConfig,
    drive: &Drive,
    pending: &mut Vec<(String, LogMessage)>,
) -> std::result::Result<Vec<Instance<'f>>, String> {
    let (t0, stop) = (drive.times[0], *drive.times.last().expect("two rows"));
    let mut insts = Vec::new();
    for (comp, fmu) in c.ssd.components.iter().zip(&c.fmus) {
        let inst = fmu
            .instantiate(&comp.name, cfg.debug_logging)
            .map_err(|m| format!("component {:?}: {m}", comp.name))?;
        insts.push(inst);
    }
    let named = |i: usize, call: &str, status: i32| {
        format!(
            "component {:?}: {call} failed ({status})",
            c.ssd.components[i].name
        )
    };
    for i in 0..insts.len() {
        let s = insts[i].setup_experiment(t0, Some(stop));
        if failed(s) {
            collect(&insts, "fmi2SetupExperiment", pending);
            return Err(named(i, "fmi2SetupExperiment", s));
        }
        let s = insts[i].enter_initialization_mode();
        if failed(s) {
            collect(&insts, "fmi2EnterInitializationMode", pending);
            return Err(named(i, "fmi2EnterInitializationMode", s));
        }
        bind(c, i, &mut insts[i])?;
    }
    for &i in &c.order {
        propagate(c, &mut insts, &drive.values[0], Some(i))?;
        let s = insts[i].exit_initialization_mode();
        collect(&insts, "fmi2ExitInitializationMode", pending);
        if failed(s) {
            return Err(named(i, "fmi2ExitInitializationMode", s));
        }
    }
    Ok(insts)
}

/// The logged variables of a component: inputs, outputs, locals (not Strings).
fn reader(md: &crate::import::description::ModelDescription) -> Reader {
    Reader::new(md.variables.iter().filter(|v| {
        matches!(
            v.causality,
            Causality::Input | Causality::Output | Causality::Local
        )
    }))
}

/// Running records of the system outputs in newtons, for the score against the force.
struct Scored {
    outputs: Vec<usize>,
    series: Vec<Vec<f64>>,
    truth: Vec<f64>,
}

/// How a feedback loop runs: not iterated to a fixed point.
const LOOP_TREATMENT: &str = "not iterated: each communication step, an input on the loop \
     reads the output of the previous communication point (Jacobi: every connection; \
     Gauss-Seidel: the connection that closes the loop), a delay of one step";

/// Says on stderr how each feedback loop among the components runs.
fn warn_of_loops(c: &Checked, ssp: &std::path::Path) {
    for l in &c.loops {
        eprintln!(
            "warning: {}: the components form a feedback loop ({l}), an algebraic loop where \
             their FMUs feed through; it is {LOOP_TREATMENT}",
            ssp.display()
        );
    }
}

/// Runs the system and writes the log; prints the summary. Under the default supervision
/// the FMUs run in a child process ([`crate::supervise`]).
pub fn run_system(cfg: &SystemConfig) -> Result<()> {
    let outputs: Vec<&std::path::Path> = cfg.csv.iter().map(|p| p.as_path()).collect();
    crate::supervise::run(cfg.supervision, &cfg.live, &outputs, || {
        run_system_here(cfg)
    })
}

/// [`run_system`] in this process.
fn run_system_here(cfg: &SystemConfig) -> Result<()> {
    let c = check(&cfg.ssp)?;
    warn_of_loops(&c, &cfg.ssp);
    let drive = match &cfg.source {
        SystemSource::Csv(p) => csv_drive(&c, p)?,
        SystemSource::Scenario {
            scenario,
            amplitude,
            duration,
            dt,
        } => scenario_drive(&c, *scenario, *amplitude, *duration, *dt)
            .map_err(|m| data_error(&cfg.ssp, m))?,
    };
    let mut pending = Vec::new();
    let fail = |m: String| data_error(&cfg.ssp, m);
    let mut insts = match initialise(&c, cfg, &drive, &mut pending) {
        Ok(i) => i,
        Err(m) => {
            let log: Vec<String> = pending.iter().map(|(_, m)| m.message.clone()).collect();
            return Err(fail(format!(
                "{m}{}",
                if log.is_empty() {
                    String::new()
                } else {
                    format!("; the FMU said: {}", log.join(" | "))
                }
            )));
        }
    };
    let mut readers: Vec<Reader> = c.fmus.iter().map(|f| reader(&f.description)).collect();
    // Everything is checked: open the outputs.
    let (mut log, mut groups, mut system, system_names, mut csv) =
        open_outputs(&c, cfg, &drive, &readers)?;
    let t0 = drive.times[0];
    for (call, m) in pending.drain(..) {
        forward(&mut log, t0, &call, &m)?;
    }
    let mut values: Vec<Vec<f64>> = readers.iter().map(|r| vec![0.0; r.names.len()]).collect();
    let mut sys = vec![0.0; system_names.len()];
    let ni = c.inputs.len();
    let newtons: Vec<usize> = c
        .outputs
        .iter()
        .enumerate()
        .filter(|(_, (_, u))| u.as_deref() == Some("N"))
        .map(|(k, _)| k)
        .collect();
    let mut scored = Scored {
        series: vec![Vec::with_capacity(drive.times.len()); newtons.len()],
        outputs: newtons,
        truth: Vec::with_capacity(drive.times.len()),
    };
    let mut error: Option<String> = None;
    let steps = drive.times.len();
    let _signals = crate::supervise::SignalGuard::interrupts();
    let pace = crate::live::Pace::new(cfg.live.realtime, drive.times[0]);
    for j in 0..steps {
        let t = drive.times[j];
        if let Some(name) = crate::supervise::interrupted() {
            error = Some(format!("interrupted by {name} at t = {t} s"));
            break;
        }
        let u = &drive.values[j];
        // Record the state at t_j (the inputs held from t_j).
        let recorded = (|| -> std::result::Result<(), String> {
            sys[..ni].copy_from_slice(u);
            system_outputs(&c, &mut insts, u, &mut sys[ni..])?;
            for (i, r) in readers.iter_mut().enumerate() {
                r.read(&mut insts[i], &mut values[i])?;
            }
            Ok(())
        })();
        if let Err(m) = recorded {
            error = Some(format!("at t = {t} s: {m}"));
            break;
        }
        pace.wait(t);
        for (g, v) in groups.iter_mut().zip(&values) {
            log.write(g, t, v)?;
        }
        log.write(&mut system, t, &sys)?;
        if let Some((w, _)) = csv.as_mut() {
            let mut row = vec![format!("{t}")];
            row.extend(
                sys.iter()
                    .chain(values.iter().flatten())
                    .map(|v| format!("{v:e}")),
            );
            writeln!(w, "{}", row.join(",")).map_err(|e| Error::Io(e.to_string()))?;
        }
        if let Some(k) = drive.truth {
            scored.truth.push(u[k]);
        }
        for (s, k) in scored.series.iter_mut().zip(&scored.outputs) {
            s.push(sys[ni + k]);
        }
        if j + 1 == steps {
            break;
        }
        let h = drive.times[j + 1] - t;
        let next = (cfg.input_hold == InputHold::First).then(|| &drive.values[j + 1][..]);
        if let Err(m) = step(&c, cfg.master, &mut insts, (u, next), t, h) {
            collect(&insts, "fmi2DoStep", &mut pending);
            error = Some(format!("at t = {t} s: {m}"));
        } else {
            collect(&insts, "fmi2DoStep", &mut pending);
        }
        for (call, m) in pending.drain(..) {
            forward(&mut log, drive.times[j + 1], &call, &m)?;
        }
        log.maybe_flush(t, j % 4096 == 0)?;
        if error.is_some() {
            break;
        }
    }
    for inst in insts.iter_mut() {
        inst.terminate();
    }
    let summary = summary(&c, &scored, cfg.master);
    log.metadata("dynfts.summary", summary.clone())?;
    let bytes = log.finish()?;
    if let Some((w, pending)) = csv {
        let f = w.into_inner().map_err(|e| Error::Io(e.to_string()))?;
        dynfts_io::output::sync(&f);
        pending.commit()?;
    }
    println!(
        "system {:?}: {} components, {} steps of {} master; wrote {} ({bytes} bytes)",
        c.ssd.name,
        c.fmus.len(),
        drive.times.len() - 1,
        match cfg.master {
            Master::Jacobi => "the Jacobi",
            Master::GaussSeidel => "the Gauss-Seidel",
        },
        cfg.out.display()
    );
    for (k, v) in &summary {
        println!("  {k}: {v}");
    }
    match error {
        Some(m) => Err(fail(format!(
            "{m}; the log holds every step up to the failure"
        ))),
        None => Ok(()),
    }
}

/// The open outputs of a run: the MCAP log, a group per component, the system's group
/// (with its signal names) and the CSV.
type Outputs = (
    McapLog,
    Vec<Group>,
    Group,
    Vec<String>,
    Option<(
        std::io::BufWriter<std::fs::File>,
        dynfts_io::output::Pending,
    )>,
);

/// Creates the MCAP log with its channels, metadata and attachments, and the CSV.
fn open_outputs(
    c: &Checked,
    cfg: &SystemConfig,
    drive: &Drive,
    readers: &[Reader],
) -> Result<Outputs> {
    let mut log = McapLog::create(&cfg.out, drive.times[0], &cfg.live)?;
    let mut groups: Vec<Group> = Vec::new();
    for (comp, r) in c.ssd.components.iter().zip(readers) {
        groups.push(log.group(&format!("/{}", comp.name), r.names.clone())?);
    }
    let mut system_names = c.inputs.clone();
    system_names.extend(c.outputs.iter().map(|(n, _)| n.clone()));
    let system = log.group("/system", system_names.clone())?;
    log.metadata("dynfts.system", metadata(c, cfg, drive))?;
    for (comp, fmu) in c.ssd.components.iter().zip(&c.fmus) {
        log.attach(
            &format!("{}/modelDescription.xml", comp.name),
            "application/xml",
            fmu.description_xml.as_bytes(),
        )?;
    }
    let csv = match &cfg.csv {
        Some(p) => {
            let (f, pending) = dynfts_io::output::create(p)?;
            let mut w = std::io::BufWriter::new(f);
            let mut head = vec!["time".to_string()];
            head.extend(system_names.iter().map(|n| format!("system.{n}")));
            for (comp, r) in c.ssd.components.iter().zip(readers) {
                head.extend(r.names.iter().map(|n| format!("{}.{n}", comp.name)));
            }
            writeln!(w, "{}", head.join(",")).map_err(|e| Error::Io(e.to_string()))?;
            Some((w, pending))
        }
        None => None,
    };
    Ok((log, groups, system, system_names, csv))
}

/// One communication step from t of length h with the system inputs `u` (and, for the
/// first-order hold, the next sample's).
fn step(
    c: &Checked,
    master: Master,
    insts: &mut [Instance],
    (u, next): (&[f64], Option<&[f64]>),
    t: f64,
    h: f64,
) -> std::result::Result<(), String> {
    let do_step = |i: usize, insts: &mut [Instance]| {
        let s = insts[i].do_step(t, h);
        if failed(s) {
            Err(format!(
                "component {:?}: fmi2DoStep failed ({s})",
                c.ssd.components[i].name
            ))
        } else {
            Ok(())
        }
    };
    match master {
        Master::Jacobi => {
            propagate(c, insts, u, None)?;
            if let Some(next) = next {
                slopes(c, insts, (u, next, h), None)?;
            }
            for i in 0..insts.len() {
                do_step(i, insts)?;
            }
        }
        Master::GaussSeidel => {
            for &i in &c.order {
                propagate(c, insts, u, Some(i))?;
                if let Some(next) = next {
                    slopes(c, insts, (u, next, h), Some(i))?;
                }
                do_step(i, insts)?;
            }
        }
    }
    Ok(())
}

fn metadata(c: &Checked, cfg: &SystemConfig, drive: &Drive) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("ssp".into(), cfg.ssp.display().to_string());
    m.insert("system".into(), c.ssd.name.clone());
    m.insert(
        "master".into(),
        match cfg.master {
            Master::Jacobi => "jacobi",
            Master::GaussSeidel => "gauss-seidel",
        }
        .to_string(),
    );
    m.insert("inputHold".into(), cfg.input_hold.name().into());
    if !c.loops.is_empty() {
        m.insert("feedbackLoops".into(), c.loops.join("; "));
        m.insert("feedbackLoops.treatment".into(), LOOP_TREATMENT.into());
    }
    m.insert("commandLine".into(), cfg.command_line.clone());
    m.insert("startTime".into(), format!("{}", drive.times[0]));
    m.insert(
        "stopTime".into(),
        format!("{}", drive.times.last().expect("rows")),
    );
    m.insert("steps".into(), format!("{}", drive.times.len() - 1));
    let order: Vec<&str> = c
        .order
        .iter()
        .map(|i| c.ssd.components[*i].name.as_str())
        .collect();
    m.insert("connectionOrder".into(), order.join(","));
    for (comp, fmu) in c.ssd.components.iter().zip(&c.fmus) {
        m.insert(
            format!("{}.model", comp.name),
            fmu.description.model_name.clone(),
        );
        for (name, value) in &comp.parameters {
            m.insert(format!("{}.{name}", comp.name), format!("{value:?}"));
        }
    }
    m
}

/// Samples either side of an impact over which its impulse and peak are compared: wide
/// enough that a filter's spread and lag do not read as a lost impulse.
const IMPACT_WINDOW: usize = 10;

/// (impulse ratio, peak ratio) of `estimate` (delayed by `delay`) over each impact of
/// `truth`: the rig's impact score, in windows of [`IMPACT_WINDOW`] samples either side.
fn impacts(truth: &[f64], estimate: &[f64], delay: usize) -> Vec<(f64, f64)> {
    // tau = 1: the ratios do not depend on it, and the sums stay those of the samples.
    dynfts_core::rig::impact_errors_at(truth, estimate, 1.0, delay, IMPACT_WINDOW)
        .iter()
        .map(|i| (i.impulse_ratio, i.peak_ratio))
        .collect()
}

/// Each newton output against the driven force at the delay that fits it best (0 to 8
/// samples: the chain's steps and the estimator's lag), with the hammer's impacts.
fn summary(c: &Checked, s: &Scored, master: Master) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert(
        "master".into(),
        match master {
            Master::Jacobi => "jacobi",
            Master::GaussSeidel => "gauss-seidel",
        }
        .to_string(),
    );
    if s.truth.len() < 2 {
        return m;
    }
    for (series, k) in s.series.iter().zip(&s.outputs) {
        let name = &c.outputs[*k].0;
        let (delay, best) = (0..=8usize)
            .map(|d| (d, metrics(&s.truth, series, d)))
            .min_by(|a, b| a.1.rel_rms.total_cmp(&b.1.rel_rms))
            .expect("nine delays");
        m.insert(format!("{name}.delaySamples"), format!("{delay}"));
        m.insert(format!("{name}.relRms"), format!("{:.6}", best.rel_rms));
        m.insert(
            format!("{name}.peakError"),
            format!("{:.6}", best.peak_error),
        );
        let impacts = impacts(&s.truth, series, delay);
        if impacts.len() > 1 {
            let worst = |f: fn(&(f64, f64)) -> f64| {
                impacts
                    .iter()
                    .map(|i| (f(i) - 1.0).abs())
                    .fold(0.0, f64::max)
            };
            m.insert(format!("{name}.impacts"), format!("{}", impacts.len()));
            m.insert(
                format!("{name}.worstImpulseError"),
                format!("{:.6}", worst(|i| i.0)),
            );
            m.insert(
                format!("{name}.worstPeakError"),
                format!("{:.6}", worst(|i| i.1)),
            );
        }
        let last = series.last().copied().unwrap_or(f64::NAN);
        m.insert(format!("{name}.final"), format!("{last}"));
    }
    m
}
