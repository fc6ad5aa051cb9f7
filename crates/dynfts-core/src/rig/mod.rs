//! The simulated test rig: the paper's test scenarios on a plant with more modes than the
//! estimator's model, gauge noise and the A/D converters, and the scores of an estimate.

pub mod multi;
mod noise;
mod scenario;
mod score;

pub use noise::{Adc, Gaussian};
pub use scenario::{HAMMER_IMPACTS, HAMMER_LEAD, HAMMER_SPACING, Impact, Scenario, hammer_impact};
pub use score::{
    ErrorSums, ImpactError, Metrics, Score, impact_errors, impact_errors_at, metrics, score,
};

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
    /// Sampling period \[s\].
    pub dt: f64,
    /// Duration \[s\]; None for the scenario's default (in units of T1).
    pub duration: Option<f64>,
    /// Peak force \[N\].
    pub amplitude: f64,
    /// Gauge noise standard deviation \[strain\]; None for the scenario's default (half an
    /// LSB of the strain A/D for the hammer, else 0).
    pub noise: Option<f64>,
    /// Strain A/D resolution \[bits\], None for none.
    pub adc_bits: Option<u32>,
    /// Strain A/D full scale \[strain\]; None for 1.25 x the noise-free peak.
    pub adc_range: Option<f64>,
    /// Force A/D resolution \[bits\] over +/- 1.25 x the amplitude, None for none.
    pub force_adc_bits: Option<u32>,
    /// Seed of the gauge noise.
    pub seed: u64,
}

/// What a rig records, with the truth beside it.
#[derive(Clone, Debug, PartialEq)]
pub struct RigRecord {
    /// Sample times \[s\].
    pub time: Vec<f64>,
    /// The true force \[N\].
    pub force: Vec<f64>,
    /// The force as the rig's A/D records it \[N\] (the true force without a force A/D).
    pub force_measured: Vec<f64>,
    /// The gauge's strain as recorded \[strain\].
    pub strain: Vec<f64>,
    /// The strain A/D, if any.
    pub adc: Option<Adc>,
    /// The force A/D, if any.
    pub force_adc: Option<Adc>,
    /// Strain samples clipped by the A/D.
    pub clipped: usize,
    /// Modes of the plant.
    pub plant_modes: usize,
    /// Sampling period \[s\].
    pub dt: f64,
    /// Gauge noise standard deviation used \[strain\].
    pub noise: f64,
    /// Peak force \[N\].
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

    /// Records `scenario` on `beam` with the gauge at h \[m\] and gauge factor c \[m\], in
    /// memory (at most [`MAX_RECORD_SAMPLES`]; [`Rig::stream`] has no limit).
    pub fn record(
        &self,
        scenario: Scenario,
        beam: &crate::beam::Beam,
        h: f64,
        c: f64,
    ) -> Result<RigRecord> {
        self.record_plant(scenario, ModalModel::new(beam, h, c, self.plant_modes)?)
    }

    /// [`Rig::record`] on a given plant (any damping, or an experimental modal model);
    /// `plant_modes` is unused, the plant's N counts.
    pub fn record_plant(&self, scenario: Scenario, plant: ModalModel) -> Result<RigRecord> {
        // Counted before the stream is built: its A/D range takes a pass over every sample.
        let samples = self.samples(scenario, &plant)?;
        if samples > MAX_RECORD_SAMPLES {
            return Err(Error::InvalidParameter {
                name: "samples".into(),
                value: format!("{samples} samples"),
                valid: format!(
                    "2 to {MAX_RECORD_SAMPLES} samples in memory (the logger streams longer runs)"
                ),
            });
        }
        let mut s = self.stream_plant(scenario, plant)?;
        let n = s.samples as usize;
        let (mut time, mut force, mut force_measured, mut strain) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        while let Some(x) = s.next_sample() {
            time.push(x.time);
            force.push(x.force);
            force_measured.push(x.force_measured);
            strain.push(x.strain);
        }
        Ok(RigRecord {
            time,
            force,
            force_measured,
            strain,
            adc: s.adc,
            force_adc: s.force_adc,
            clipped: s.clipped,
            plant_modes: s.plant_modes,
            dt: s.dt,
            noise: s.noise,
            amplitude: self.amplitude,
        })
    }

    /// The record of [`Rig::record`], generated sample by sample in O(1) memory (the
    /// default strain A/D range takes a first pass over the noise-free strain).
    pub fn stream(
        &self,
        scenario: Scenario,
        beam: &crate::beam::Beam,
        h: f64,
        c: f64,
    ) -> Result<RigStream> {
        self.stream_plant(scenario, ModalModel::new(beam, h, c, self.plant_modes)?)
    }

    /// Samples of the record of `scenario` on `plant_model`: its duration (default: the
    /// scenario's periods of mode 1) over dt, and the sample at 0.
    pub fn samples(&self, scenario: Scenario, plant_model: &ModalModel) -> Result<u64> {
        let t1 = 2.0 * std::f64::consts::PI / plant_model.omega[0];
        let dt = Bound::POSITIVE.check("dt", self.dt, "s")?;
        let duration = self.duration.unwrap_or(scenario.default_periods() * t1);
        let samples = (duration / dt).round();
        if samples.is_nan() || samples < 1.0 {
            return Err(Error::InvalidParameter {
                name: "duration".into(),
                value: format!("{duration} s"),
                valid: format!("at least one sampling period ({dt} s)"),
            });
        }
        if samples >= MAX_SAMPLES {
            return Err(Error::InvalidParameter {
                name: "duration".into(),
                value: format!("{duration} s"),
                valid: format!(
                    "at most {MAX_SAMPLES:e} samples: at dt = {dt} s that is {:e} s, and \
                     this duration is {samples:e} samples",
                    MAX_SAMPLES * dt
                ),
            });
        }
        Ok(samples as u64 + 1)
    }

    /// [`Rig::stream`] on a given plant (see [`Rig::record_plant`]).
    pub fn stream_plant(&self, scenario: Scenario, plant_model: ModalModel) -> Result<RigStream> {
        let t1 = 2.0 * std::f64::consts::PI / plant_model.omega[0];
        let dt = self.dt;
        let samples = self.samples(scenario, &plant_model)?;
        let force_at = |j: u64| scenario.force(j as f64 * dt, t1, self.amplitude);
        let plant = Plant::new(&plant_model, dt, Hold::First)?;
        let feedthrough = match plant_model.beam {
            None => plant_model.static_residual(),
            Some(_) => 0.0,
        };
        let adc = match (self.adc_bits, self.adc_range) {
            (None, _) => None,
            (Some(bits), Some(range)) => Some(Adc { bits, range }),
            (Some(bits), None) => {
                let mut p = plant.clone();
                let mut peak = (p.start(force_at(0)) + feedthrough * force_at(0)).abs();
                for j in 1..samples {
                    let f = force_at(j);
                    peak = peak.max((p.step(f) + feedthrough * f).abs());
                }
                Some(Adc::over_peak(bits, peak))
            }
        };
        let noise = match (self.noise, adc) {
            (Some(n), _) => n,
            (None, Some(adc)) if scenario == Scenario::Hammer => 0.5 * adc.lsb(),
            (None, _) => 0.0,
        };
        let force_adc = self
            .force_adc_bits
            .map(|bits| Adc::over_peak(bits, self.amplitude));
        Ok(RigStream {
            scenario,
            t1,
            amplitude: self.amplitude,
            dt,
            samples,
            next: 0,
            plant,
            rng: Gaussian::new(self.seed),
            noise,
            adc,
            force_adc,
            clipped: 0,
            plant_modes: plant_model.modes(),
            feedthrough,
        })
    }
}

/// Most samples a streamed run may have (about 30 years at 1 MHz).
pub const MAX_SAMPLES: f64 = 1e15;

/// Largest record [`Rig::record`] keeps in memory \[samples\].
pub const MAX_RECORD_SAMPLES: u64 = 50_000_000;

/// One sample of a rig record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigSample {
    /// Time \[s\].
    pub time: f64,
    /// The true force \[N\].
    pub force: f64,
    /// The force as the rig's A/D records it \[N\].
    pub force_measured: f64,
    /// The gauge's strain as recorded \[strain\].
    pub strain: f64,
}

/// A rig record generated sample by sample ([`Rig::stream`]).
#[derive(Clone, Debug)]
pub struct RigStream {
    scenario: Scenario,
    t1: f64,
    /// Peak force \[N\].
    pub amplitude: f64,
    /// Sampling period \[s\].
    pub dt: f64,
    /// Samples in the record.
    pub samples: u64,
    next: u64,
    plant: Plant,
    rng: Gaussian,
    /// Gauge noise standard deviation \[strain\].
    pub noise: f64,
    /// The strain A/D, if any.
    pub adc: Option<Adc>,
    /// The force A/D, if any.
    pub force_adc: Option<Adc>,
    /// Strain samples clipped by the A/D so far.
    pub clipped: usize,
    /// Modes of the plant.
    pub plant_modes: usize,
    /// Static strain per newton the plant's modes leave out [strain/N]: an experimental
    /// modal model's residual (0 for the beam, whose truth is its modes).
    feedthrough: f64,
}

impl RigStream {
    /// The next sample, None after the last.
    pub fn next_sample(&mut self) -> Option<RigSample> {
        if self.next >= self.samples {
            return None;
        }
        let j = self.next;
        self.next += 1;
        let time = j as f64 * self.dt;
        let force = self.scenario.force(time, self.t1, self.amplitude);
        let clean = if j == 0 {
            self.plant.start(force)
        } else {
            self.plant.step(force)
        } + self.feedthrough * force;
        let mut strain = clean + self.noise * self.rng.standard();
        if let Some(adc) = self.adc {
            let (q, c) = adc.quantise(strain);
            strain = q;
            self.clipped += c as usize;
        }
        let force_measured = match self.force_adc {
            Some(adc) => adc.quantise(force).0,
            None => force,
        };
        Some(RigSample {
            time,
            force,
            force_measured,
            strain,
        })
    }
}
