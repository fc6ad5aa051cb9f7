//! The rig for several gauges and both loads: a scenario (the hammer train) on the force, a slowly
//! varying moment with a few smooth pulses, every gauge's strain from the exactly sampled
//! plant by superposition (one single-input single-output plant per gauge and load,
//! plus the static strain of the modes beyond it),
//! gauge noise and an A/D per gauge, and the force through its own A/D (the options of
//! the single gauge's rig, [`super::Rig`]).

use super::noise::{Adc, Gaussian};
use super::scenario::Scenario;
use crate::error::Result;
use crate::model::multi::{Load, MultiModel};
use crate::model::sampled::{Hold, Plant};
use crate::validate::Bound;

/// The moment drive [N m] at t \[s\]: a sine of period 8 T1 at 0.4 x `amplitude`, plus
/// raised-cosine pulses of 0.6 x `amplitude` and 0.8 T1 width at 2.3, 5.1 and 7.7 T1.
pub fn moment_drive(t: f64, t1: f64, amplitude: f64) -> f64 {
    let x = t / t1;
    let slow = 0.4 * (2.0 * std::f64::consts::PI * x / 8.0).sin();
    let pulses: f64 = [2.3, 5.1, 7.7]
        .iter()
        .map(|c| {
            let d = (x - c) / 0.8;
            if d.abs() < 0.5 {
                0.6 * 0.5 * (1.0 + (2.0 * std::f64::consts::PI * d).cos())
            } else {
                0.0
            }
        })
        .sum();
    amplitude * (slow + pulses)
}

/// A record of several gauges under its loads, with the truth.
#[derive(Clone, Debug)]
pub struct MultiRecord {
    /// Sample times \[s\].
    pub time: Vec<f64>,
    /// The true loads, one row per load of the plant [N, N m].
    pub loads: Vec<Vec<f64>>,
    /// Each gauge's recorded strain \[strain\].
    pub strain: Vec<Vec<f64>>,
    /// Gauge noise standard deviation \[strain\] of each gauge.
    pub noise: Vec<f64>,
    /// Each gauge's strain A/D, if any.
    pub adc: Vec<Option<Adc>>,
    /// Each gauge's strain samples clipped at its A/D range.
    pub clipped: Vec<usize>,
    /// The force as the rig's A/D records it \[N\] (the true force without a force A/D;
    /// empty when the plant has no force).
    pub force_measured: Vec<f64>,
    /// The force A/D, if any.
    pub force_adc: Option<Adc>,
}

/// How the rig records.
#[derive(Clone, Copy, Debug)]
pub struct MultiRig {
    /// Sampling period \[s\].
    pub dt: f64,
    /// Duration \[s\].
    pub duration: f64,
    /// The force's scenario (the hammer train by default).
    pub force_scenario: Scenario,
    /// Peak force \[N\].
    pub force_amplitude: f64,
    /// Moment amplitude [N m] of [`moment_drive`].
    pub moment_amplitude: f64,
    /// Strain A/D bits over +/- 1.25 x each gauge's noise-free peak (or `adc_range`);
    /// None for none.
    pub adc_bits: Option<u32>,
    /// Every gauge's strain A/D full scale \[strain\]; None for 1.25 x its noise-free peak.
    pub adc_range: Option<f64>,
    /// Every gauge's noise standard deviation \[strain\]; None for half an LSB of its A/D
    /// (none without an A/D).
    pub noise: Option<f64>,
    /// Force A/D resolution \[bits\] over +/- 1.25 x the force amplitude, None for none.
    pub force_adc_bits: Option<u32>,
    /// Seed of the gauge noise.
    pub seed: u64,
}

impl MultiRig {
    /// Records on `plant` (its loads driven as the module docs say).
    pub fn record(&self, plant: &MultiModel) -> Result<MultiRecord> {
        let dt = Bound::POSITIVE.check("dt", self.dt, "s")?;
        if let Some(r) = self.adc_range {
            Bound::POSITIVE.check("adc_range", r, "(strain)")?;
        }
        if let Some(sigma) = self.noise {
            Bound::NON_NEGATIVE.check("noise", sigma, "(strain)")?;
        }
        let n = (Bound::POSITIVE.check("duration", self.duration, "s")? / dt).round() as usize + 1;
        let t1 = 2.0 * std::f64::consts::PI / plant.omega[0];
        let time: Vec<f64> = (0..n).map(|j| j as f64 * dt).collect();
        let loads: Vec<Vec<f64>> = plant
            .loads
            .iter()
            .map(|l| {
                time.iter()
                    .map(|t| match l {
                        Load::Force => self.force_scenario.force(*t, t1, self.force_amplitude),
                        Load::Moment => moment_drive(*t, t1, self.moment_amplitude),
                    })
                    .collect()
            })
            .collect();
        let mut rng = Gaussian::new(self.seed);
        let p = plant.outputs();
        let (mut strain, mut noise) = (Vec::with_capacity(p), Vec::with_capacity(p));
        let (mut adcs, mut clipped) = (Vec::with_capacity(p), Vec::with_capacity(p));
        // The modes beyond the plant's still bend the beam statically (for the moment, by
        // percents at 12 modes): their static strain is added, so the rig is the beam.
        let residual = plant.full_static_gain() - plant.static_gain();
        for i in 0..p {
            let mut clean = vec![0.0; n];
            for (j, u) in loads.iter().enumerate() {
                let y = Plant::new(&plant.channel(i, j), dt, Hold::First)?.simulate(u);
                for ((c, v), uj) in clean.iter_mut().zip(y).zip(u) {
                    *c += v + residual[(i, j)] * uj;
                }
            }
            let peak = clean.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let adc = self.adc_bits.map(|bits| match self.adc_range {
                Some(range) => Adc { bits, range },
                None => Adc::over_peak(bits, peak),
            });
            let sigma = match (self.noise, adc) {
                (Some(sigma), _) => sigma,
                (None, Some(a)) => 0.5 * a.lsb(),
                (None, None) => 0.0,
            };
            let mut clips = 0;
            let recorded: Vec<f64> = clean
                .iter()
                .map(|v| {
                    let y = v + sigma * rng.standard();
                    adc.map_or(y, |a| {
                        let (q, c) = a.quantise(y);
                        clips += c as usize;
                        q
                    })
                })
                .collect();
            strain.push(recorded);
            noise.push(sigma);
            adcs.push(adc);
            clipped.push(clips);
        }
        let force_adc = self
            .force_adc_bits
            .map(|bits| Adc::over_peak(bits, self.force_amplitude));
        let force_measured = match plant.loads.iter().position(|l| *l == Load::Force) {
            Some(f) => loads[f]
                .iter()
                .map(|v| force_adc.map_or(*v, |a| a.quantise(*v).0))
                .collect(),
            None => Vec::new(),
        };
        Ok(MultiRecord {
            time,
            loads,
            strain,
            noise,
            adc: adcs,
            clipped,
            force_measured,
            force_adc,
        })
    }
}
