//! `dynfts simulate`: plant, sensor and inverse in process (Figs. 4-7), for any gauges and
//! loads. The flags become an [`crate::app::simulate::Request`]; its report is printed and
//! written here.

use super::{ModelArgs, write_text};
use crate::app::config::{SensorConfig, Spelling};
use crate::app::simulate::{OneGauge, Report, Request, RigSettings, Several};
use crate::error::Result;
use crate::estimate::theta::MAX_INVERTER_MODES;
use crate::io::plot::{self, Panel, Series};
use crate::rig::{Rig, RigRecord, RigStream, Scenario};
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
    /// Invert even when eq. (12) is unstable: the gauges not minimum phase for N (or,
    /// with several, its recursion's spectral radius above 1). The estimate may diverge.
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

impl RigArgs {
    /// The flags as the library's rig settings.
    pub fn settings(&self) -> RigSettings {
        RigSettings {
            plant_modes: self.plant_modes,
            dt: self.dt,
            duration: self.duration,
            amplitude: self.amplitude,
            noise: self.noise,
            adc_bits: self.adc_bits,
            adc_range: self.adc_range,
            force_adc_bits: self.force_adc_bits,
            seed: self.seed,
            moment_amplitude: self.moment_amplitude,
        }
    }

    /// Checks the flags (by their names) and records `scenario` on the setup's structure
    /// (its beam with its damping, or its experimental modal model with every listed
    /// mode); the preset's sampling period applies when --dt is absent.
    pub fn record(&self, scenario: Scenario, s: &SensorConfig) -> Result<RigRecord> {
        self.settings().record(scenario, s)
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
            .map_err(|e| RigSettings::length_names(e, Spelling::Flags))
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
        let rig = self.settings().multi_rig(
            scenario,
            &base,
            &model,
            plant.beam.length,
            Spelling::Flags,
        )?;
        rig.record(&model)
            .map_err(|e| RigSettings::length_names(e, Spelling::Flags))
    }

    /// The rig the flags describe, checked by their names.
    pub fn rig(&self, scenario: Scenario, default_dt: f64) -> Result<Rig> {
        self.settings().rig(scenario, default_dt, Spelling::Flags)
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
    let request = Request {
        scenario: a.scenario,
        rig: a.rig.settings(),
        allow_unstable: a.allow_unstable,
    };
    match crate::app::simulate::simulate(&s, &request)? {
        Report::One(r) => one(a, &s, &r),
        Report::Several(r) => several(a, &s, &r),
    }
}

fn one(a: &SimulateArgs, s: &SensorConfig, r: &OneGauge) -> Result<()> {
    let rec = &r.record;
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
            &[
                &rec.time,
                &rec.force_measured,
                &rec.strain,
                &rec.dynamic,
                &rec.quasi_static,
            ],
        )?;
    }
    if let Some(path) = &a.plot {
        plot(path, a, s, r)?;
    }
    if a.json {
        outln!("{}", super::pretty_json(r));
    } else {
        print_text(a, s, r);
    }
    if r.clipped > 0 {
        errln!(
            "warning: {} strain samples clipped at the A/D range; raise --adc-range",
            r.clipped
        );
    }
    Ok(())
}

/// Draws the forces and the strain of a simulated record.
fn plot(path: &std::path::Path, a: &SimulateArgs, s: &SensorConfig, r: &OneGauge) -> Result<()> {
    let rec = &r.record;
    let label = r.label.as_str();
    let series = |name: &str, y: &[f64]| Series {
        name: name.into(),
        x: rec.time.clone(),
        y: y.to_vec(),
    };
    let forces = Panel {
        title: format!(
            "{}: {}-mode plant, {}-mode model, h = {} m, {label}",
            a.scenario.name(),
            r.plant_modes,
            s.modes,
            s.h,
        ),
        xlabel: "time [s]".into(),
        ylabel: "force [N]".into(),
        series: vec![
            series("true", &rec.force),
            series(label, &rec.dynamic),
            series("quasi-static", &rec.quasi_static),
        ],
        ..Panel::default()
    };
    let gauge = Panel {
        title: "gauge strain".into(),
        xlabel: "time [s]".into(),
        ylabel: "strain [1]".into(),
        series: vec![series("strain", &rec.strain)],
        ..Panel::default()
    };
    write_text(path, &plot::render(&[forces, gauge]))
}

/// The text report.
fn print_text(a: &SimulateArgs, s: &SensorConfig, r: &OneGauge) {
    let (dt, samples, label) = (r.dt, r.samples, &r.label);
    outln!(
        "simulate {}: {} beam, h = {} m, {}-mode plant, {}-mode model, {label}, dt = {dt} s, {samples} samples",
        a.scenario.name(),
        s.preset.name,
        s.h,
        r.plant_modes,
        s.modes,
    );
    if let Some(line) = &r.detail {
        outln!("{line}");
    }
    if let Some(adc) = r.adc {
        outln!(
            "A/D: {} bits over +/-{:.4e}, LSB {:.3e}, {} clipped samples",
            adc.bits,
            adc.range,
            crate::rig::Adc {
                bits: adc.bits,
                range: adc.range
            }
            .lsb(),
            r.clipped
        );
    }
    let (md, mq) = (r.dynamic, r.quasi_static);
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
    if !r.impacts.is_empty() {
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
        for (i, d) in r.impacts.iter().enumerate() {
            // The scenario's own pulse width while the impacts are the train's.
            let width = if r.impacts.len() == crate::rig::HAMMER_IMPACTS {
                crate::rig::hammer_impact(i).width * t1
            } else {
                d.duration
            };
            outln!(
                "{:>9.4} {:>8.1} {:>8.2} | {:>9.3} {:>9.3} | {:>9.3} {:>9.3}",
                d.time,
                width * 1e3,
                d.peak,
                d.dynamic.peak_ratio,
                d.dynamic.impulse_ratio,
                d.quasi_static.peak_ratio,
                d.quasi_static.impulse_ratio
            );
        }
    }
}

/// Several gauges or the moment: the record, the plot and the scores per load.
fn several(a: &SimulateArgs, s: &SensorConfig, r: &Several) -> Result<()> {
    let rec = &r.record;
    if let Some(path) = &a.csv {
        let columns = r.columns();
        let header: Vec<&str> = columns.iter().map(|(n, _)| n.as_str()).collect();
        let data: Vec<&[f64]> = columns.iter().map(|(_, v)| *v).collect();
        super::console::write_table(path, &header, &data)?;
    }
    if let Some(path) = &a.plot {
        let panels: Vec<Panel> = r
            .loads
            .iter()
            .enumerate()
            .map(|(l, load)| {
                let series = |name: &str, y: &[f64]| Series {
                    name: name.into(),
                    x: rec.time.clone(),
                    y: y.to_vec(),
                };
                let unit = if *load == "force" { "N" } else { "N m" };
                Panel {
                    title: format!(
                        "tip {load} from {} gauges ({} scenario)",
                        s.gauges.len(),
                        a.scenario.name()
                    ),
                    xlabel: "time [s]".into(),
                    ylabel: format!("{load} [{unit}]"),
                    series: vec![
                        series("true", &rec.loads[l]),
                        series("dynamic", &rec.dynamic[l]),
                        series("quasi-static", &rec.quasi_static[l]),
                    ],
                    ..Panel::default()
                }
            })
            .collect();
        write_text(path, &plot::render(&panels))?;
    }
    if r.clipped > 0 {
        errln!(
            "warning: {} strain samples clipped at the A/D range; raise --adc-range",
            r.clipped
        );
    }
    if a.json {
        outln!("{}", super::pretty_json(r));
        return Ok(());
    }
    outln!(
        "{} on {} gauges, loads {}, N = {} (plant {}), dt = {} s, {} samples; {}",
        a.scenario.name(),
        s.gauges.len(),
        r.loads.join(", "),
        s.modes,
        r.plant_modes,
        r.dt,
        r.samples,
        r.estimator
    );
    outln!(
        "{:>14} {:>14} {:>10} {:>11}",
        "load",
        "estimate",
        "rel_rms",
        "peak_error"
    );
    for (name, v) in &r.scores {
        for (kind, m) in [("dynamic", v.dynamic), ("quasi_static", v.quasi_static)] {
            outln!(
                "{name:>14} {kind:>14} {:>10.4} {:>11.4}",
                m.rel_rms,
                m.peak_error
            );
        }
    }
    Ok(())
}
