//! The simulated test rig: the paper's test scenarios on a plant with more modes than the
//! estimator's model, gauge noise and the A/D converters, and the scores of an estimate.

mod noise;
mod scenario;
mod score;

pub use noise::{Adc, Gaussian};
pub use scenario::{HAMMER_IMPACTS, HAMMER_LEAD, HAMMER_SPACING, Impact, Scenario, hammer_impact};
pub use score::{ImpactError, Metrics, Score, impact_errors, metrics, score};

use crate::error::{Error, Result};
use crate::model::ModalModel;
use crate::model::sampled::{Hold, Plant};
use crate::validate::Bound;

/// A simulated test rig: the beam with `plant_modes` modes as "truth", gauge noise and
/// A/D converters on the strain and the force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rig {
    /// Modes of the plant that generates the strain.
    pub plant_modes: usize,
    /// Sampling period [s].
    pub dt: f64,
    /// Duration [s]; None for the scenario's default (in units of T1).
    pub duration: Option<f64>,
    /// Peak force [N].
    pub amplitude: f64,
    /// Gauge noise standard deviation [strain]; None for the scenario's default (half an
    /// LSB of the strain A/D for the hammer, else 0).
    pub noise: Option<f64>,
    /// Strain A/D resolution [bits], None for none.
    pub adc_bits: Option<u32>,
    /// Strain A/D full scale [strain]; None for 1.25 x the noise-free peak.
    pub adc_range: Option<f64>,
    /// Force A/D resolution [bits] over +/- 1.25 x the amplitude, None for none.
    pub force_adc_bits: Option<u32>,
    /// Seed of the gauge noise.
    pub seed: u64,
}

/// What a rig records, with the truth beside it.
#[derive(Clone, Debug, PartialEq)]
pub struct RigRecord {
    /// Sample times [s].
    pub time: Vec<f64>,
    /// The true force [N].
    pub force: Vec<f64>,
    /// The force as the rig's A/D records it [N] (the true force without a force A/D).
    pub force_measured: Vec<f64>,
    /// The gauge's strain as recorded [strain].
    pub strain: Vec<f64>,
    /// The strain A/D, if any.
    pub adc: Option<Adc>,
    /// The force A/D, if any.
    pub force_adc: Option<Adc>,
    /// Strain samples clipped by the A/D.
    pub clipped: usize,
    /// Modes of the plant.
    pub plant_modes: usize,
    /// Sampling period [s].
    pub dt: f64,
    /// Gauge noise standard deviation used [strain].
    pub noise: f64,
    /// Peak force [N].
    pub amplitude: f64,
}

impl Rig {
    /// The scenario's rig: for `hammer` the seed's experiment (12-mode truth, 20 N,
    /// 12-bit A/D on force and strain, gauge noise of half an LSB); for F1 and F2 the
    /// seed's simulations (4-mode plant, 1 N, no noise, no A/D). `dt` is 0.5 ms.
    pub fn defaults(scenario: Scenario) -> Rig {
        let hammer = scenario == Scenario::Hammer;
        Rig {
            plant_modes: if hammer { 12 } else { 4 },
            dt: 0.0005,
            duration: None,
            amplitude: if hammer { 20.0 } else { 1.0 },
            noise: None,
            adc_bits: hammer.then_some(12),
            adc_range: None,
            force_adc_bits: hammer.then_some(12),
            seed: 1,
        }
    }

    /// Records `scenario` on `beam` with the gauge at h [m] and gauge factor c [m].
    pub fn record(
        &self,
        scenario: Scenario,
        beam: &crate::beam::Beam,
        h: f64,
        c: f64,
    ) -> Result<RigRecord> {
        let t1 = 2.0 * std::f64::consts::PI / beam.natural_frequency(1);
        let dt = Bound::POSITIVE.check("dt", self.dt, "s")?;
        let duration = self.duration.unwrap_or(scenario.default_periods() * t1);
        let samples = (duration / dt).round() as usize + 1;
        if !(2..=50_000_000).contains(&samples) {
            return Err(Error::InvalidParameter {
                name: "samples".into(),
                value: format!("{samples} samples"),
                valid: "2 to 50000000 samples".into(),
            });
        }
        let plant_model = ModalModel::new(beam, h, c, self.plant_modes)?;
        let time: Vec<f64> = (0..samples).map(|j| j as f64 * dt).collect();
        let force: Vec<f64> = time
            .iter()
            .map(|t| scenario.force(*t, t1, self.amplitude))
            .collect();
        let clean = Plant::new(&plant_model, dt, Hold::First)?.simulate(&force);
        let adc = self.adc_bits.map(|bits| {
            let peak = clean.iter().fold(0.0f64, |m, y| m.max(y.abs()));
            let range = self
                .adc_range
                .unwrap_or(if peak > 0.0 { 1.25 * peak } else { 1.0 });
            Adc { bits, range }
        });
        let noise = match (self.noise, adc) {
            (Some(n), _) => n,
            (None, Some(adc)) if scenario == Scenario::Hammer => 0.5 * adc.lsb(),
            (None, _) => 0.0,
        };
        let mut rng = Gaussian::new(self.seed);
        let mut strain: Vec<f64> = clean.iter().map(|y| y + noise * rng.standard()).collect();
        let mut clipped = 0usize;
        if let Some(adc) = adc {
            for y in strain.iter_mut() {
                let (q, c) = adc.quantise(*y);
                *y = q;
                clipped += c as usize;
            }
        }
        let force_adc = self.force_adc_bits.map(|bits| Adc {
            bits,
            range: if self.amplitude != 0.0 {
                1.25 * self.amplitude.abs()
            } else {
                1.0
            },
        });
        let force_measured = match force_adc {
            Some(adc) => force.iter().map(|f| adc.quantise(*f).0).collect(),
            None => force.clone(),
        };
        Ok(RigRecord {
            time,
            force,
            force_measured,
            strain,
            adc,
            force_adc,
            clipped,
            plant_modes: self.plant_modes,
            dt,
            noise,
            amplitude: self.amplitude,
        })
    }
}
