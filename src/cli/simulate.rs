//! `dynfts simulate`: plant, sensor and inverse in process (Figs. 4-7).

use super::{ModelArgs, write_text};
use crate::app::config::SensorConfig;
use crate::app::invert::inverse_model;
use crate::error::{Error, Result};
use crate::estimate::theta::{MAX_INVERTER_MODES, SAMPLE_PERIOD, quasi_static_force};
use crate::io::plot::{self, Panel, Series};
use crate::model::MAX_MODES;
use crate::rig::{Metrics, Rig, RigRecord, RigStream, Scenario, impact_errors, metrics};
use crate::validate::{Bound, check_count};
use clap::Args;

#[derive(Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The test force.
    #[arg(long, value_parser = parse_scenario())]
    pub scenario: Scenario,
    #[command(flatten)]
    pub rig: RigArgs,
    /// Invert even when h is not minimum phase for N (the estimate may diverge).
    #[arg(long)]
    pub allow_unstable: bool,
    /// Emit the metrics as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write `time,force,strain,force_dynamic,force_quasi_static`: the first three as
    /// the rig records them (force through its A/D), then the two estimates.
    #[arg(long)]
    pub csv: Option<std::path::PathBuf>,
    /// Plot the true, dynamic and quasi-static forces and the strain (SVG).
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
}

/// The simulated test rig: plant, gauge noise and A/D converters. Defaults depend on
/// the scenario: `hammer` is the seed's experiment (12-mode truth, 20 N, 12-bit A/D on
/// force and strain, gauge noise of half an LSB); `f1` and `f2` are the seed's
/// simulations (4-mode plant, 1 N, no noise, no A/D).
#[derive(Args, Debug, Clone, Default)]
pub struct RigArgs {
    /// Modes of the plant that generates the strain ("truth"). Default: 12 for hammer, else 4.
    #[arg(long)]
    pub plant_modes: Option<usize>,
    /// Sampling period [s]. Default: the preset's (steel 0.5 ms, unit 1 ms).
    #[arg(long, allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Duration [s]. Default: 4 first natural periods (hammer: 90.5, the whole train).
    #[arg(long, allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Peak force [N]. Default: 20 for hammer, else 1.
    #[arg(long, allow_hyphen_values = true)]
    pub amplitude: Option<f64>,
    /// Gauge noise, standard deviation [strain]. Default: half an LSB of the strain A/D
    /// for hammer, else 0.
    #[arg(long, allow_hyphen_values = true)]
    pub noise: Option<f64>,
    /// A/D resolution of the strain [bits], 0 for none. Default: 12 for hammer, else none.
    #[arg(long)]
    pub adc_bits: Option<i64>,
    /// A/D full scale, +/- this strain. Default: 1.25 x the noise-free peak strain.
    #[arg(long, allow_hyphen_values = true)]
    pub adc_range: Option<f64>,
    /// A/D resolution of the recorded force [bits], 0 for none, over +/- 1.25 x the
    /// amplitude. Default: as --adc-bits.
    #[arg(long)]
    pub force_adc_bits: Option<i64>,
    /// Seed of the gauge noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Where the moment is estimated (a sensor with moment outputs): the moment drive's
    /// amplitude [N m] (a slow sine of period 8 T1 and three smooth pulses). Default:
    /// 0.1 x amplitude x L.
    #[arg(long, allow_hyphen_values = true)]
    pub moment_amplitude: Option<f64>,
}

/// The rig's length errors in the flags' names.
fn duration_flags(e: Error) -> Error {
    match e {
        Error::InvalidParameter { name, value, valid }
            if name == "samples" || name == "duration" =>
        {
            Error::InvalidParameter {
                name: "--duration / --dt".into(),
                value,
                valid,
            }
        }
        other => other,
    }
}

/// An A/D resolution flag: 0 means none.
fn adc_bits(name: &str, bits: Option<i64>) -> Result<Option<u32>> {
    match bits {
        None | Some(0) => Ok(None),
        Some(b) => Ok(Some(check_count(name, b, 1, 32)? as u32)),
    }
}

impl RigArgs {
    /// Checks the flags (by their names) and records `scenario` on the setup's structure
    /// (its beam with its damping, or its experimental modal model with every listed
    /// mode); the preset's sampling period applies when --dt is absent.
    pub fn record(&self, scenario: Scenario, s: &SensorConfig) -> Result<RigRecord> {
        let rig = self.rig(scenario, s.preset.sample_period)?;
        rig.record_plant(scenario, s.model_with(rig.plant_modes)?)
            .map_err(duration_flags)
    }

    /// As [`RigArgs::record`], generated sample by sample (no length limit).
    pub fn stream(
        &self,
        scenario: Scenario,
        plant: &crate::logger::FmuPlant,
        default_dt: f64,
    ) -> Result<RigStream> {
        let rig = self.rig(scenario, default_dt)?;
        rig.stream_plant(scenario, plant.model(rig.plant_modes)?)
            .map_err(duration_flags)
    }

    /// The several-gauge rig's record on the FMU's plant (the logger's scenario with
    /// gauges > 1 or loads = 2), in memory.
    pub fn record_multi(
        &self,
        scenario: Scenario,
        plant: &crate::logger::FmuPlant,
        default_dt: f64,
    ) -> Result<crate::rig::multi::MultiRecord> {
        let base = self.rig(scenario, default_dt)?;
        let model = plant.multi_model(base.plant_modes)?;
        let t1 = 2.0 * std::f64::consts::PI / model.omega[0];
        let rig = crate::rig::multi::MultiRig {
            force_scenario: scenario,
            dt: base.dt,
            duration: base.duration.unwrap_or(scenario.default_periods() * t1),
            force_amplitude: base.amplitude,
            moment_amplitude: Bound::open(-f64::MAX, f64::MAX).check(
                "--moment-amplitude",
                self.moment_amplitude
                    .unwrap_or(0.1 * base.amplitude * plant.beam.length),
                "N m",
            )?,
            adc_bits: base.adc_bits,
            seed: base.seed,
        };
        rig.record(&model).map_err(duration_flags)
    }

    /// The rig the flags describe, checked by their names.
    pub fn rig(&self, scenario: Scenario, default_dt: f64) -> Result<Rig> {
        let defaults = Rig::defaults(scenario);
        let plant_modes = check_count(
            "--plant-modes",
            self.plant_modes.unwrap_or(defaults.plant_modes) as i64,
            1,
            MAX_MODES,
        )?;
        let dt = SAMPLE_PERIOD.check("--dt", self.dt.unwrap_or(default_dt), "s")?;
        let duration = self
            .duration
            .map(|d| Bound::POSITIVE.check("--duration", d, "s"))
            .transpose()?;
        let amplitude = Bound::open(-f64::MAX, f64::MAX).check(
            "--amplitude",
            self.amplitude.unwrap_or(defaults.amplitude),
            "N",
        )?;
        let noise = self
            .noise
            .map(|n| Bound::NON_NEGATIVE.check("--noise", n, "(strain)"))
            .transpose()?;
        let strain_bits = match self.adc_bits {
            Some(b) => adc_bits("--adc-bits", Some(b))?,
            None => defaults.adc_bits,
        };
        let force_bits = match self.force_adc_bits {
            Some(b) => adc_bits("--force-adc-bits", Some(b))?,
            None => strain_bits,
        };
        let adc_range = self
            .adc_range
            .map(|r| Bound::POSITIVE.check("--adc-range", r, "(strain)"))
            .transpose()?;
        Ok(Rig {
            plant_modes,
            dt,
            duration,
            amplitude,
            noise,
            adc_bits: strain_bits,
            adc_range,
            force_adc_bits: force_bits,
            seed: self.seed,
        })
    }
}

/// The `--scenario` values, each with what it is, so that help and errors list them.
pub fn parse_scenario() -> impl clap::builder::TypedValueParser<Value = Scenario> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    PossibleValuesParser::new(
        Scenario::ALL.map(|s| PossibleValue::new(s.name()).help(s.description())),
    )
    .map(|name| Scenario::from_name(&name).expect("a listed scenario"))
}

pub fn run(a: &SimulateArgs) -> Result<()> {
    super::check_outputs(
        Some(&a.model),
        &[("--csv", a.csv.as_deref()), ("--plot", a.plot.as_deref())],
        &[],
    )?;
    let s = a.model.resolve(MAX_INVERTER_MODES)?;
    if s.gauges.len() > 1 || s.loads != [crate::model::multi::Load::Force] {
        let multi = super::multi::SimulateMulti {
            scenario: a.scenario,
            base: a.rig.rig(a.scenario, s.preset.sample_period)?,
            moment_amplitude: a.rig.moment_amplitude,
            single_gauge_flags: a.rig.noise.is_some()
                || a.rig.adc_range.is_some()
                || a.rig.force_adc_bits.is_some(),
            json: a.json,
            csv: a.csv.as_deref(),
            plot: a.plot.as_deref(),
        };
        return super::multi::simulate(&multi, &s);
    }
    let inverse = inverse_model(&s, a.allow_unstable)?;
    let RigRecord {
        time,
        force,
        force_measured,
        strain,
        adc,
        force_adc,
        clipped,
        plant_modes,
        dt,
        noise,
        amplitude,
    } = a.rig.record(a.scenario, &s)?;
    let samples = time.len();
    let estimated = s.run_estimator(&inverse, dt, &strain)?;
    let dynamic = estimated.force.clone();
    let label = estimated.estimator.label();
    let quasi: Vec<f64> = strain
        .iter()
        .map(|y| quasi_static_force(&inverse, *y))
        .collect();
    if dynamic.iter().any(|v| !v.is_finite()) {
        return Err(Error::Numerical(
            "the dynamic estimate became non-finite (the inverse diverged)".into(),
        ));
    }
    let md = metrics(&force, &dynamic, 0);
    let mq = metrics(&force, &quasi, 0);
    let impacts = if a.scenario == Scenario::Hammer {
        let d = impact_errors(&force_measured, &dynamic, dt);
        let q = impact_errors(&force_measured, &quasi, dt);
        d.into_iter().zip(q).collect::<Vec<_>>()
    } else {
        Vec::new()
    };

    if let Some(path) = &a.csv {
        super::console::write_table(
            path,
            &[
                "time",
                "force",
                "strain",
                "force_dynamic",
                "force_quasi_static",
            ],
            &[&time, &force_measured, &strain, &dynamic, &quasi],
        )?;
    }
    if let Some(path) = &a.plot {
        let label = label.as_str();
        plot(
            path,
            a,
            &s,
            &time,
            [&force, &dynamic, &quasi, &strain],
            plant_modes,
            label,
        )?;
    }
    let o = Outcome {
        estimated: &estimated,
        label: &label,
        plant_modes,
        dt,
        samples,
        noise,
        amplitude,
        adc,
        force_adc,
        clipped,
        md,
        mq,
        impacts: &impacts,
    };
    if a.json {
        print_json(a, &s, o);
    } else {
        print_text(a, &s, o);
    }
    if clipped > 0 {
        errln!("warning: {clipped} strain samples clipped at the A/D range; raise --adc-range");
    }
    Ok(())
}

/// Draws the forces and the strain of a simulated record.
#[allow(clippy::too_many_arguments)]
fn plot(
    path: &std::path::Path,
    a: &SimulateArgs,
    s: &SensorConfig,
    time: &[f64],
    [force, dynamic, quasi, strain]: [&[f64]; 4],
    plant_modes: usize,
    label: &str,
) -> Result<()> {
    let series = |name: &str, y: &[f64]| Series {
        name: name.into(),
        x: time.to_vec(),
        y: y.to_vec(),
    };
    let forces = Panel {
        title: format!(
            "{}: {}-mode plant, {}-mode model, h = {} m, {label}",
            a.scenario.name(),
            plant_modes,
            s.modes,
            s.h,
        ),
        xlabel: "time [s]".into(),
        ylabel: "force [N]".into(),
        series: vec![
            series("true", force),
            series(label, dynamic),
            series("quasi-static", quasi),
        ],
        ..Panel::default()
    };
    let gauge = Panel {
        title: "gauge strain".into(),
        xlabel: "time [s]".into(),
        ylabel: "strain [1]".into(),
        series: vec![series("strain", strain)],
        ..Panel::default()
    };
    write_text(path, &plot::render(&[forces, gauge]))
}

/// What a simulation produced, for the report.
#[derive(Clone, Copy)]
struct Outcome<'a> {
    estimated: &'a crate::estimate::Estimated,
    label: &'a str,
    plant_modes: usize,
    dt: f64,
    samples: usize,
    noise: f64,
    amplitude: f64,
    adc: Option<crate::rig::Adc>,
    force_adc: Option<crate::rig::Adc>,
    clipped: usize,
    md: Metrics,
    mq: Metrics,
    impacts: &'a [(crate::rig::ImpactError, crate::rig::ImpactError)],
}

/// The `--json` report.
fn print_json(a: &SimulateArgs, s: &SensorConfig, o: Outcome) {
    let Outcome {
        estimated,
        label: _,
        plant_modes,
        dt,
        samples,
        noise,
        amplitude,
        adc,
        force_adc,
        clipped,
        md,
        mq,
        impacts,
    } = o;
    let m = |m: Metrics| serde_json::json!({"rel_rms": m.rel_rms, "peak_error": m.peak_error});
    let out = serde_json::json!({
        "scenario": a.scenario,
        "beam": s.beam_json(),
        "h": s.h,
        "modes": s.modes,
        "plant_modes": plant_modes,
        "estimator": s.estimator_json(estimated),
        "alpha": estimated.alpha,
        "alpha_auto": estimated.alpha_choice.as_ref().map(|c| serde_json::json!({
            "predicted_rms_error": c.predicted_rms_error,
            "noise": c.noise,
        })),
        "dt": dt,
        "samples": samples,
        "noise": noise,
        "amplitude": amplitude,
        "adc": adc.map(|a| serde_json::json!({"bits": a.bits, "range": a.range, "clipped_samples": clipped})),
        "force_adc": force_adc.map(|a| serde_json::json!({"bits": a.bits, "range": a.range})),
        "dynamic": m(md),
        "quasi_static": m(mq),
        "impacts": impacts.iter().map(|(d, q)| serde_json::json!({
            "time": d.time,
            "duration": d.duration,
            "peak": d.peak,
            "impulse": d.impulse,
            "dynamic": {"peak_ratio": d.peak_ratio, "impulse_ratio": d.impulse_ratio},
            "quasi_static": {"peak_ratio": q.peak_ratio, "impulse_ratio": q.impulse_ratio},
        })).collect::<Vec<_>>(),
    });
    outln!(
        "{}",
        serde_json::to_string_pretty(&out).expect("JSON of finite values")
    );
}

/// The text report.
fn print_text(a: &SimulateArgs, s: &SensorConfig, o: Outcome) {
    let Outcome {
        estimated,
        label,
        plant_modes,
        dt,
        samples,
        noise: _,
        amplitude: _,
        adc,
        force_adc: _,
        clipped,
        md,
        mq,
        impacts,
    } = o;
    outln!(
        "simulate {}: {} beam, h = {} m, {}-mode plant, {}-mode model, {label}, dt = {dt} s, {samples} samples",
        a.scenario.name(),
        s.preset.name,
        s.h,
        plant_modes,
        s.modes,
    );
    if let Some(line) = crate::app::invert::describe_estimated(estimated, s.spelling) {
        outln!("{line}");
    }
    if let Some(adc) = adc {
        outln!(
            "A/D: {} bits over +/-{:.4e}, LSB {:.3e}, {clipped} clipped samples",
            adc.bits,
            adc.range,
            adc.lsb()
        );
    }
    outln!("{:>14} {:>10} {:>11}", "estimate", "rel_rms", "peak_error");
    outln!(
        "{:>14} {:>10.4} {:>11.4}",
        "dynamic",
        md.rel_rms,
        md.peak_error
    );
    outln!(
        "{:>14} {:>10.4} {:>11.4}",
        "quasi-static",
        mq.rel_rms,
        mq.peak_error
    );
    if !impacts.is_empty() {
        outln!(
            "per impact (estimate over hammer; window of 2 samples either side):\n{:>9} {:>8} {:>8} | {:>9} {:>9} | {:>9} {:>9}",
            "t [s]",
            "width[ms]",
            "peak [N]",
            "est peak",
            "est impl",
            "qs peak",
            "qs impl"
        );
        let t1 = s.first_period();
        for (i, (d, q)) in impacts.iter().enumerate() {
            // The scenario's own pulse width while the impacts are the train's.
            let width = if impacts.len() == crate::rig::HAMMER_IMPACTS {
                crate::rig::hammer_impact(i).width * t1
            } else {
                d.duration
            };
            outln!(
                "{:>9.4} {:>8.1} {:>8.2} | {:>9.3} {:>9.3} | {:>9.3} {:>9.3}",
                d.time,
                width * 1e3,
                d.peak,
                d.peak_ratio,
                d.impulse_ratio,
                q.peak_ratio,
                q.impulse_ratio
            );
        }
    }
}
