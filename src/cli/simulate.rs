//! `dynfts simulate`: plant, sensor and inverse in process (Figs. 4-7).

use super::{ModelArgs, Setup, write_text};
use clap::Args;
use dynfts::beam::Beam;
use dynfts::design::require_minimum_phase;
use dynfts::error::{Bound, Error, Result, check_count};
use dynfts::inverter::{Inverter, MAX_INVERTER_MODES, SAMPLE_PERIOD, quasi_static_force};
use dynfts::model::{MAX_MODES, ModalModel};
use dynfts::plot::{self, Panel, Series};
use dynfts::record::{write_atomically, write_csv};
use dynfts::simulation::{Adc, Gaussian, Hold, Metrics, Plant, Scenario, metrics};

#[derive(Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The test force: f1 (continuous, kinks), f2 (jumps), hammer (half-sine impact).
    #[arg(long, value_parser = parse_scenario)]
    pub scenario: Scenario,
    #[command(flatten)]
    pub rig: RigArgs,
    /// Invert even when h is not minimum phase for N (the estimate may diverge).
    #[arg(long)]
    pub allow_unstable: bool,
    /// Emit the metrics as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write `time,force,strain,force_dynamic,force_quasi_static`.
    #[arg(long)]
    pub csv: Option<std::path::PathBuf>,
    /// Plot the true, dynamic and quasi-static forces and the strain (SVG).
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
}

/// The simulated test rig: plant, gauge noise and A/D converter.
#[derive(Args, Debug, Clone)]
pub struct RigArgs {
    /// Modes of the plant that generates the strain ("truth").
    #[arg(long, default_value_t = 4)]
    pub plant_modes: usize,
    /// Sampling period [s]. Default: the preset's (steel 0.5 ms, unit 1 ms).
    #[arg(long, allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Duration [s]. Default: 4 first natural periods.
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Peak force [N].
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub amplitude: f64,
    /// Gauge noise, standard deviation [strain].
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub noise: f64,
    /// A/D resolution of the strain [bits]; none means no quantisation.
    #[arg(long)]
    pub adc_bits: Option<i64>,
    /// A/D full scale, +/- this strain. Default: 1.25 x the noise-free peak strain.
    #[arg(long, allow_negative_numbers = true)]
    pub adc_range: Option<f64>,
    /// Seed of the gauge noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// What the rig records: the true force and the gauge's strain at each sample.
pub struct RigRecord {
    pub time: Vec<f64>,
    pub force: Vec<f64>,
    pub strain: Vec<f64>,
    pub adc: Option<Adc>,
    pub clipped: usize,
    pub plant_modes: usize,
    pub dt: f64,
    pub noise: f64,
}

impl RigArgs {
    /// Checks the flags and records `scenario` on the beam with the gauge at h, c;
    /// `default_dt` [s] applies when --dt is absent.
    pub fn record(
        &self,
        scenario: Scenario,
        beam: &Beam,
        h: f64,
        c: f64,
        default_dt: f64,
    ) -> Result<RigRecord> {
        let plant_modes = check_count("--plant-modes", self.plant_modes as i64, 1, MAX_MODES)?;
        let dt = SAMPLE_PERIOD.check("--dt", self.dt.unwrap_or(default_dt), "s")?;
        let t1 = 2.0 * std::f64::consts::PI / beam.natural_frequency(1);
        let duration = Bound::POSITIVE.check(
            "--duration",
            self.duration.unwrap_or(scenario.default_periods() * t1),
            "s",
        )?;
        let samples = (duration / dt).round() as usize + 1;
        if !(2..=50_000_000).contains(&samples) {
            return Err(Error::InvalidParameter {
                name: "--duration / --dt".into(),
                value: format!("{samples} samples"),
                valid: "2 to 50000000 samples".into(),
            });
        }
        let amplitude =
            Bound::open(-f64::MAX, f64::MAX).check("--amplitude", self.amplitude, "N")?;
        let noise = Bound::NON_NEGATIVE.check("--noise", self.noise, "(strain)")?;
        let plant_model = ModalModel::new(beam, h, c, plant_modes)?;
        let time: Vec<f64> = (0..samples).map(|j| j as f64 * dt).collect();
        let force: Vec<f64> = time
            .iter()
            .map(|t| scenario.force(*t, t1, amplitude))
            .collect();
        let clean = Plant::new(&plant_model, dt, Hold::First)?.simulate(&force);
        let mut rng = Gaussian::new(self.seed);
        let mut strain: Vec<f64> = clean.iter().map(|y| y + noise * rng.standard()).collect();
        let mut clipped = 0usize;
        let adc = match self.adc_bits {
            None => None,
            Some(b) => {
                let bits = check_count("--adc-bits", b, 1, 32)? as u32;
                let peak = clean.iter().fold(0.0f64, |m, y| m.max(y.abs()));
                let range = match self.adc_range {
                    Some(r) => Bound::POSITIVE.check("--adc-range", r, "(strain)")?,
                    None if peak > 0.0 => 1.25 * peak,
                    None => 1.0,
                };
                let adc = Adc { bits, range };
                for y in strain.iter_mut() {
                    let (q, c) = adc.quantise(*y);
                    *y = q;
                    clipped += c as usize;
                }
                Some(adc)
            }
        };
        Ok(RigRecord {
            time,
            force,
            strain,
            adc,
            clipped,
            plant_modes,
            dt,
            noise,
        })
    }
}

pub fn parse_scenario(name: &str) -> std::result::Result<Scenario, String> {
    Scenario::from_name(name)
        .ok_or_else(|| format!("unknown scenario '{name}'; use f1, f2 or hammer"))
}

/// The inverse model for a setup, refusing an unstable inverse unless allowed.
pub fn inverse_model(s: &Setup, allow_unstable: bool) -> Result<ModalModel> {
    let model = ModalModel::new(&s.beam, s.h, s.c, s.modes)?;
    if !allow_unstable {
        require_minimum_phase(&model).map_err(|e| match e {
            Error::NotMinimumPhase { .. } => Error::Refused(format!(
                "{e}. Choose --gauge-position in an admissible interval, lower --modes, \
                 or pass --allow-unstable to invert anyway"
            )),
            other => other,
        })?;
    }
    Ok(model)
}

pub fn run(a: &SimulateArgs) -> Result<()> {
    let s = a.model.resolve(MAX_INVERTER_MODES)?;
    let inverse = inverse_model(&s, a.allow_unstable)?;
    let RigRecord {
        time,
        force,
        strain,
        adc,
        clipped,
        plant_modes,
        dt,
        noise,
    } = a
        .rig
        .record(a.scenario, &s.beam, s.h, s.c, s.preset.sample_period)?;
    let samples = time.len();
    let mut inv = Inverter::new(&inverse, dt, s.alpha)?;
    let dynamic = inv.invert(&strain);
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

    if let Some(path) = &a.csv {
        write_atomically(path, |w| {
            write_csv(
                w,
                &[
                    "time",
                    "force",
                    "strain",
                    "force_dynamic",
                    "force_quasi_static",
                ],
                &[&time, &force, &strain, &dynamic, &quasi],
            )
        })?;
    }
    if let Some(path) = &a.plot {
        let series = |name: &str, y: &[f64]| Series {
            name: name.into(),
            x: time.clone(),
            y: y.to_vec(),
        };
        let forces = Panel {
            title: format!(
                "{}: {}-mode plant, {}-mode inverse, h = {} m, alpha = {}",
                a.scenario.name(),
                plant_modes,
                s.modes,
                s.h,
                s.alpha
            ),
            xlabel: "time [s]".into(),
            ylabel: "force [N]".into(),
            series: vec![
                series("true", &force),
                series("dynamic (12)", &dynamic),
                series("quasi-static", &quasi),
            ],
            ..Panel::default()
        };
        let gauge = Panel {
            title: "gauge strain".into(),
            xlabel: "time [s]".into(),
            ylabel: "strain [1]".into(),
            series: vec![series("strain", &strain)],
            ..Panel::default()
        };
        write_text(path, &plot::render(&[forces, gauge]))?;
    }
    let m = |m: Metrics| serde_json::json!({"rel_rms": m.rel_rms, "peak_error": m.peak_error});
    if a.json {
        let out = serde_json::json!({
            "scenario": a.scenario,
            "beam": s.beam_json(),
            "h": s.h,
            "modes": s.modes,
            "plant_modes": plant_modes,
            "alpha": s.alpha,
            "dt": dt,
            "samples": samples,
            "noise": noise,
            "adc": adc.map(|a| serde_json::json!({"bits": a.bits, "range": a.range, "clipped_samples": clipped})),
            "dynamic": m(md),
            "quasi_static": m(mq),
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&out).expect("JSON of finite values")
        );
    } else {
        println!(
            "simulate {}: {} beam, h = {} m, {}-mode plant, {}-mode inverse, alpha = {}, dt = {dt} s, {samples} samples",
            a.scenario.name(),
            s.preset.name,
            s.h,
            plant_modes,
            s.modes,
            s.alpha
        );
        if let Some(adc) = adc {
            println!(
                "A/D: {} bits over +/-{:.4e}, LSB {:.3e}, {clipped} clipped samples",
                adc.bits,
                adc.range,
                adc.lsb()
            );
        }
        println!("{:>14} {:>10} {:>11}", "estimate", "rel_rms", "peak_error");
        println!(
            "{:>14} {:>10.4} {:>11.4}",
            "dynamic", md.rel_rms, md.peak_error
        );
        println!(
            "{:>14} {:>10.4} {:>11.4}",
            "quasi-static", mq.rel_rms, mq.peak_error
        );
    }
    if clipped > 0 {
        eprintln!("warning: {clipped} strain samples clipped at the A/D range; raise --adc-range");
    }
    Ok(())
}
