//! `compare`: every estimator and the quasi-static baseline on the same simulated record,
//! with sweeps of the sample rate and of the gauge noise (one gauge) or of the gauges' A/D
//! resolution (several gauges or the moment). The last row of each table is eq. (12) at
//! its best fixed alpha, chosen with the true load: an oracle, for reference.

use super::config::SensorConfig;
use super::invert::{estimate_with, inverse_model, model};
use super::simulate::RigSettings;
use crate::error::Result;
use crate::estimate::{Estimator, estimate};
use crate::model::ModalModel;
use crate::model::multi::{Gauge, Load, MultiModel};
use crate::rig::multi::MultiRecord;
use crate::rig::{RigRecord, Scenario, Score, score};
use serde::Serialize;

/// What is compared.
#[derive(Clone, Debug, PartialEq)]
pub struct Request {
    /// The test force.
    pub scenario: Scenario,
    /// The rig.
    pub rig: RigSettings,
    /// Run the sweeps too.
    pub sweep: bool,
}

/// One row of the sample-rate sweep (one gauge).
#[derive(Clone, Debug, Serialize)]
pub struct RateRow {
    /// The sample rate \[kHz\].
    pub khz: f64,
    /// Samples per period of the model's highest mode.
    pub samples_per_period: f64,
    /// Every estimator's score.
    pub estimators: Vec<Score>,
}

/// One row of the noise sweep (one gauge).
#[derive(Clone, Debug, Serialize)]
pub struct NoiseRow {
    /// The gauge noise over the peak strain \[1\].
    pub noise_over_peak_strain: f64,
    /// Every estimator's score.
    pub estimators: Vec<Score>,
}

/// One gauge with the force: every estimator's score, and the sweeps.
#[derive(Clone, Debug, Serialize)]
pub struct OneGauge {
    /// The scenario.
    pub scenario: Scenario,
    /// The beam and its gauge factor.
    pub beam: serde_json::Value,
    /// Gauge position h \[m\].
    pub h: f64,
    /// N of the estimators' model.
    pub modes: usize,
    /// Modes of the plant.
    pub plant_modes: usize,
    /// Sampling period \[s\].
    pub dt: f64,
    /// Samples per period of the model's highest mode.
    pub samples_per_period_of_mode_n: f64,
    /// Every estimator's score.
    pub estimators: Vec<Score>,
    /// The sample rate swept over 1-20 kHz.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_rate_sweep: Option<Vec<RateRow>>,
    /// The gauge noise swept at the base rate.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_sweep: Option<Vec<NoiseRow>>,
    /// The first natural period \[s\] (the hammer's pulse widths scale with it).
    #[serde(skip)]
    pub first_period: f64,
}

/// One row of a several-gauge sweep.
#[derive(Clone, Debug, Serialize)]
pub struct SeveralRateRow {
    /// The sample rate \[kHz\].
    pub khz: f64,
    /// Samples per period of the model's highest mode.
    pub samples_per_period: f64,
    /// Every estimator's scores.
    pub estimators: Vec<LoadScores>,
}

/// One row of the A/D sweep.
#[derive(Clone, Debug, Serialize)]
pub struct AdcRow {
    /// The gauges' A/D resolution \[bits\].
    pub adc_bits: i64,
    /// Every estimator's scores.
    pub estimators: Vec<LoadScores>,
}

/// Several gauges or the moment: every estimator's scores load by load, and the sweeps.
#[derive(Clone, Debug, Serialize)]
pub struct Several {
    /// The scenario on the force.
    pub scenario: Scenario,
    /// The beam and its gauge factor.
    pub beam: serde_json::Value,
    /// The gauges.
    pub gauges: Vec<Gauge>,
    /// The loads, by name.
    pub loads: Vec<&'static str>,
    /// N of the estimators' model.
    pub modes: usize,
    /// Modes of the plant.
    pub plant_modes: usize,
    /// Sampling period \[s\].
    pub dt: f64,
    /// Samples per period of the model's highest mode.
    pub samples_per_period_of_mode_n: f64,
    /// Every estimator's scores.
    pub estimators: Vec<LoadScores>,
    /// The sample rate swept over 1-20 kHz.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sample_rate_sweep: Option<Vec<SeveralRateRow>>,
    /// The gauges' A/D resolution swept.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub adc_bits_sweep: Option<Vec<AdcRow>>,
}

/// What the comparison found.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum Report {
    /// One gauge with the force.
    One(OneGauge),
    /// Several gauges or the moment.
    Several(Several),
}

/// The sample rates swept \[kHz\].
const RATES_KHZ: [f64; 5] = [1.0, 2.0, 5.0, 10.0, 20.0];

/// Runs the comparison for sensor `s`.
pub fn compare(s: &SensorConfig, r: &Request) -> Result<Report> {
    if s.is_single() {
        one(s, r).map(Report::One)
    } else {
        several(s, r).map(Report::Several)
    }
}

/// The estimators compared, with the Kalman lag and tuning of the model flags.
fn estimators(s: &SensorConfig) -> Vec<Estimator> {
    let kalman = match s.estimator {
        k @ Estimator::Kalman { .. } => k,
        _ => Estimator::Kalman {
            lag: 1,
            noise_std: s.noise_std,
            force_rate_std: None,
        },
    };
    vec![
        Estimator::QuasiStatic,
        Estimator::Seed { alpha: 0.5 },
        Estimator::SeedAuto,
        kalman,
    ]
}

/// Scores every estimator on a record; the last row is eq. (12) at its best fixed alpha,
/// found with the true force (an oracle no user has, for reference).
fn score_all(
    s: &SensorConfig,
    model: &ModalModel,
    r: &RigRecord,
    hammer: bool,
) -> Result<Vec<Score>> {
    let mut rows = Vec::new();
    for e in estimators(s) {
        match estimate(e, model, r.dt, &r.strain, s.noise_std) {
            Ok(est) => {
                let label = match est.alpha {
                    Some(a) if e == Estimator::SeedAuto => format!("eq. (12), alpha auto ({a:.3})"),
                    _ => e.label(),
                };
                rows.push(score(
                    &label,
                    &r.force,
                    &r.force_measured,
                    &est.force,
                    r.dt,
                    hammer,
                ));
            }
            // A refusal (e.g. too short a record for the automatic alpha) is reported in
            // the row, not hidden and not fatal to the others.
            Err(why) => rows.push(Score {
                label: format!("{} (refused: {why})", e.label()),
                rel_rms: f64::NAN,
                peak_error: f64::NAN,
                impacts: Vec::new(),
            }),
        }
    }
    let mut best: Option<(f64, Score)> = None;
    for alpha in crate::estimate::theta::alpha::alpha_grid()
        .into_iter()
        .step_by(2)
        .filter(|a| *a <= 1024.0)
    {
        let est = estimate(Estimator::Seed { alpha }, model, r.dt, &r.strain, None)?;
        let sc = score("", &r.force, &r.force_measured, &est.force, r.dt, hammer);
        if best.as_ref().is_none_or(|(_, b)| sc.rel_rms < b.rel_rms) {
            best = Some((alpha, sc));
        }
    }
    if let Some((alpha, mut sc)) = best {
        sc.label = format!("eq. (12), best fixed alpha ({alpha:.3}; oracle)");
        rows.push(sc);
    }
    Ok(rows)
}

fn one(s: &SensorConfig, r: &Request) -> Result<OneGauge> {
    let model = inverse_model(s, false)?;
    let hammer = r.scenario == Scenario::Hammer;
    let base = r.rig.record(r.scenario, s)?;
    let rows = score_all(s, &model, &base, hammer)?;
    let w_n = model.omega[model.modes() - 1];
    let mut report = OneGauge {
        scenario: r.scenario,
        beam: s.beam_json(),
        h: s.h,
        modes: s.modes,
        plant_modes: base.plant_modes,
        dt: base.dt,
        samples_per_period_of_mode_n: 2.0 * std::f64::consts::PI / (w_n * base.dt),
        estimators: rows,
        sample_rate_sweep: None,
        noise_sweep: None,
        first_period: 2.0 * std::f64::consts::PI / model.omega[0],
    };
    if !r.sweep {
        return Ok(report);
    }
    // Sample rate 1-20 kHz, then gauge noise at the base rate.
    let mut rate_rows = Vec::new();
    for khz in RATES_KHZ {
        let rig = RigSettings {
            dt: Some(1e-3 / khz),
            ..r.rig.clone()
        };
        let rec = rig.record(r.scenario, s)?;
        rate_rows.push(RateRow {
            khz,
            samples_per_period: 2.0 * std::f64::consts::PI / (w_n * rec.dt),
            estimators: score_all(s, &model, &rec, false)?,
        });
    }
    let peak = base.strain.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut noise_rows = Vec::new();
    for rel in [1e-5, 1e-4, 1e-3, 1e-2] {
        let rig = RigSettings {
            noise: Some(rel * peak),
            ..r.rig.clone()
        };
        let rec = rig.record(r.scenario, s)?;
        noise_rows.push(NoiseRow {
            noise_over_peak_strain: rel,
            estimators: score_all(s, &model, &rec, false)?,
        });
    }
    report.sample_rate_sweep = Some(rate_rows);
    report.noise_sweep = Some(noise_rows);
    Ok(report)
}

/// One estimator's scores on a record of several gauges, load by load.
#[derive(Clone, Debug, serde::Serialize)]
pub struct LoadScores {
    /// The estimator's label.
    pub label: String,
    /// Each load's score, by name (`force`, `moment`).
    pub loads: std::collections::BTreeMap<&'static str, Score>,
}

impl LoadScores {
    /// The criterion the best fixed alpha is chosen by: the loads' relative errors summed.
    pub fn total(&self) -> f64 {
        self.loads.values().map(|s| s.rel_rms).sum()
    }
}

/// Scores every estimator on a several-gauge record (as [`score_all`] does for one
/// gauge); the last row is eq. (12) at its best fixed alpha, by the true loads.
fn score_all_multi(
    s: &SensorConfig,
    model: &MultiModel,
    r: &MultiRecord,
    dt: f64,
    hammer: bool,
) -> Vec<LoadScores> {
    let row = |label: String, est: &[Vec<f64>]| LoadScores {
        loads: s
            .loads
            .iter()
            .enumerate()
            .map(|(l, load)| {
                let impacts = hammer && *load == Load::Force;
                let sc = score(&label, &r.loads[l], &r.loads[l], &est[l], dt, impacts);
                (load.name(), sc)
            })
            .collect(),
        label,
    };
    let mut rows = Vec::new();
    for e in estimators(s) {
        match estimate_with(s, e, model, dt, &r.strain, None) {
            Ok(super::invert::MultiEstimate {
                loads: est,
                report: json,
                ..
            }) => {
                let label = match json["alpha"].as_f64() {
                    Some(a) if e == Estimator::SeedAuto => format!("eq. (12), alpha auto ({a:.3})"),
                    _ => e.label(),
                };
                rows.push(row(label, &est));
            }
            Err(why) => rows.push(LoadScores {
                label: format!("{} (refused: {why})", e.label()),
                loads: s
                    .loads
                    .iter()
                    .map(|l| {
                        let refused = Score {
                            label: String::new(),
                            rel_rms: f64::NAN,
                            peak_error: f64::NAN,
                            impacts: Vec::new(),
                        };
                        (l.name(), refused)
                    })
                    .collect(),
            }),
        }
    }
    let best = crate::estimate::theta::alpha::alpha_grid()
        .into_iter()
        .step_by(2)
        .filter(|a| *a <= 1024.0)
        .filter_map(|alpha| {
            let est = estimate_with(s, Estimator::Seed { alpha }, model, dt, &r.strain, None)
                .ok()?
                .loads;
            Some((alpha, row(String::new(), &est)))
        })
        .min_by(|a, b| a.1.total().total_cmp(&b.1.total()));
    if let Some((alpha, mut sc)) = best {
        sc.label = format!("eq. (12), best fixed alpha ({alpha:.3}; oracle)");
        rows.push(sc);
    }
    rows
}

fn several(s: &SensorConfig, r: &Request) -> Result<Several> {
    let record = |rig: &RigSettings| -> Result<(MultiRecord, f64, usize)> {
        let (plant, rig) = rig.several(r.scenario, s)?;
        Ok((rig.record(&plant)?, rig.dt, plant.modes()))
    };
    let inverse = model(s, s.modes)?;
    let hammer = r.scenario == Scenario::Hammer;
    let (base, dt, plant_modes) = record(&r.rig)?;
    let rows = score_all_multi(s, &inverse, &base, dt, hammer);
    let w_n = inverse.omega[inverse.modes() - 1];
    let mut report = Several {
        scenario: r.scenario,
        beam: s.beam_json(),
        gauges: s.gauges.clone(),
        loads: s.loads.iter().map(|l| l.name()).collect(),
        modes: s.modes,
        plant_modes,
        dt,
        samples_per_period_of_mode_n: 2.0 * std::f64::consts::PI / (w_n * dt),
        estimators: rows,
        sample_rate_sweep: None,
        adc_bits_sweep: None,
    };
    if !r.sweep {
        return Ok(report);
    }
    let mut rate_rows = Vec::new();
    for khz in RATES_KHZ {
        let rig = RigSettings {
            dt: Some(1e-3 / khz),
            ..r.rig.clone()
        };
        let (rec, dt, _) = record(&rig)?;
        rate_rows.push(SeveralRateRow {
            khz,
            samples_per_period: 2.0 * std::f64::consts::PI / (w_n * dt),
            estimators: score_all_multi(s, &inverse, &rec, dt, false),
        });
    }
    let mut bits_rows = Vec::new();
    for adc_bits in [8, 12, 16, 20] {
        let rig = RigSettings {
            adc_bits: Some(adc_bits),
            ..r.rig.clone()
        };
        let (rec, dt, _) = record(&rig)?;
        bits_rows.push(AdcRow {
            adc_bits,
            estimators: score_all_multi(s, &inverse, &rec, dt, false),
        });
    }
    report.sample_rate_sweep = Some(rate_rows);
    report.adc_bits_sweep = Some(bits_rows);
    Ok(report)
}
