//! `simulate`: the rig, the sensor and its inverse in process (Figs. 4-7), for any gauges
//! and loads. One gauge with the force records the scenario on the paper's rig (its plant,
//! gauge noise and A/D converters) and runs the configured estimator; several gauges or
//! the moment record on the several-gauge rig (the scenario on the force, a slow moment
//! with pulses) and estimate every load. Both report the scores against the truth.

use super::config::{SensorConfig, Spelling};
use super::invert::{estimate, inverse_model, model, quasi_static};
use crate::error::{Error, Result};
use crate::estimate::theta::{SAMPLE_PERIOD, quasi_static_force};
use crate::model::MAX_MODES;
use crate::model::multi::{Gauge, MultiModel};
use crate::rig::multi::MultiRig;
use crate::rig::{ImpactError, Metrics, Rig, RigRecord, Scenario, impact_errors, metrics};
use crate::validate::{Bound, check_count};
use serde::Serialize;

/// The rig's settings as a front end received them, `None` where not given (the
/// scenario's defaults apply).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RigSettings {
    /// Modes of the plant that generates the strain (the truth).
    pub plant_modes: Option<usize>,
    /// Sampling period \[s\] (default: the preset's).
    pub dt: Option<f64>,
    /// Duration \[s\].
    pub duration: Option<f64>,
    /// Peak force \[N\].
    pub amplitude: Option<f64>,
    /// One gauge: its noise, standard deviation \[strain\].
    pub noise: Option<f64>,
    /// A/D resolution of the strain \[bits\], 0 for none.
    pub adc_bits: Option<i64>,
    /// One gauge: the A/D's full scale, +/- this strain.
    pub adc_range: Option<f64>,
    /// One gauge: A/D resolution of the recorded force \[bits\], 0 for none.
    pub force_adc_bits: Option<i64>,
    /// Seed of the gauge noise.
    pub seed: u64,
    /// The moment drive's amplitude [N m] (default 0.1 x amplitude x L).
    pub moment_amplitude: Option<f64>,
}

/// An A/D resolution: 0 means none.
fn adc_bits(name: &str, bits: Option<i64>) -> Result<Option<u32>> {
    match bits {
        None | Some(0) => Ok(None),
        Some(b) => Ok(Some(check_count(name, b, 1, 32)? as u32)),
    }
}

impl RigSettings {
    /// The rig these settings describe for `scenario`, each checked by its name as `sp`
    /// spells it; `default_dt` \[s\] applies where no period is given.
    pub fn rig(&self, scenario: Scenario, default_dt: f64, sp: Spelling) -> Result<Rig> {
        let defaults = Rig::defaults(scenario);
        let plant_modes = check_count(
            &sp.name("plant-modes"),
            self.plant_modes.unwrap_or(defaults.plant_modes) as i64,
            1,
            MAX_MODES,
        )?;
        let dt = SAMPLE_PERIOD.check(&sp.name("dt"), self.dt.unwrap_or(default_dt), "s")?;
        let duration = self
            .duration
            .map(|d| Bound::POSITIVE.check(&sp.name("duration"), d, "s"))
            .transpose()?;
        let amplitude = Bound::open(-f64::MAX, f64::MAX).check(
            &sp.name("amplitude"),
            self.amplitude.unwrap_or(defaults.amplitude),
            "N",
        )?;
        let noise = self
            .noise
            .map(|n| Bound::NON_NEGATIVE.check(&sp.name("noise"), n, "(strain)"))
            .transpose()?;
        let strain_bits = match self.adc_bits {
            Some(b) => adc_bits(&sp.name("adc-bits"), Some(b))?,
            None => defaults.adc_bits,
        };
        let force_bits = match self.force_adc_bits {
            Some(b) => adc_bits(&sp.name("force-adc-bits"), Some(b))?,
            None => strain_bits,
        };
        let adc_range = self
            .adc_range
            .map(|r| Bound::POSITIVE.check(&sp.name("adc-range"), r, "(strain)"))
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

    /// The rig's length errors in the settings' names.
    pub fn length_names(e: Error, sp: Spelling) -> Error {
        match e {
            Error::InvalidParameter { name, value, valid }
                if name == "samples" || name == "duration" =>
            {
                Error::InvalidParameter {
                    name: format!("{} / {}", sp.name("duration"), sp.name("dt")),
                    value,
                    valid,
                }
            }
            other => other,
        }
    }

    /// One gauge: `scenario` recorded on the sensor's structure (its beam with its
    /// damping, or its experimental modal model with every listed mode).
    pub fn record(&self, scenario: Scenario, s: &SensorConfig) -> Result<RigRecord> {
        let rig = self.rig(scenario, s.preset.sample_period, s.spelling)?;
        rig.record_plant(scenario, s.model_with(rig.plant_modes)?)
            .map_err(|e| Self::length_names(e, s.spelling))
    }

    /// Several gauges or the moment: the rig's plant and how it records (`scenario` on
    /// the force, the moment drive at the moment amplitude).
    pub fn several(&self, scenario: Scenario, s: &SensorConfig) -> Result<(MultiModel, MultiRig)> {
        let base = self.rig(scenario, s.preset.sample_period, s.spelling)?;
        let plant = model(s, base.plant_modes)?;
        let rig = self.multi_rig(scenario, &base, &plant, s.beam.length, s.spelling)?;
        Ok((plant, rig))
    }

    /// The several-gauge rig of `base` (the single gauge's rig these settings describe)
    /// on `plant`, of a beam `length` \[m\] long: every option of the single gauge's rig,
    /// for each gauge, and the moment drive at the moment amplitude (default: 0.1 x the
    /// force amplitude x the length).
    pub fn multi_rig(
        &self,
        scenario: Scenario,
        base: &Rig,
        plant: &MultiModel,
        length: f64,
        sp: Spelling,
    ) -> Result<MultiRig> {
        let t1 = 2.0 * std::f64::consts::PI / plant.omega[0];
        let moment_amplitude = Bound::open(-f64::MAX, f64::MAX).check(
            &sp.name("moment-amplitude"),
            self.moment_amplitude
                .unwrap_or(0.1 * base.amplitude * length),
            "N m",
        )?;
        Ok(MultiRig {
            force_scenario: scenario,
            dt: base.dt,
            duration: base.duration.unwrap_or(scenario.default_periods() * t1),
            force_amplitude: base.amplitude,
            moment_amplitude,
            adc_bits: base.adc_bits,
            adc_range: base.adc_range,
            noise: base.noise,
            force_adc_bits: base.force_adc_bits,
            seed: base.seed,
        })
    }
}

/// What is simulated.
#[derive(Clone, Debug, PartialEq)]
pub struct Request {
    /// The test force.
    pub scenario: Scenario,
    /// The rig.
    pub rig: RigSettings,
    /// Invert even where eq. (12) is unstable (as [`super::invert::Options::allow_unstable`]).
    pub allow_unstable: bool,
}

/// An A/D converter as reported.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct AdcReport {
    /// Resolution \[bits\].
    pub bits: u32,
    /// Full scale, +/- this \[strain, or N\].
    pub range: f64,
    /// Samples clipped at the range (the strain's A/D only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub clipped_samples: Option<usize>,
}

/// Peak and impulse ratios of an estimate over one impact.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Ratios {
    /// Estimated peak over the hammer's \[1\].
    pub peak_ratio: f64,
    /// Estimated impulse over the hammer's \[1\].
    pub impulse_ratio: f64,
}

/// One impact, as both estimates reproduce it.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Impact {
    /// Its start \[s\].
    pub time: f64,
    /// Its width \[s\].
    pub duration: f64,
    /// The hammer's peak \[N\].
    pub peak: f64,
    /// The hammer's impulse [N s].
    pub impulse: f64,
    /// The dynamic estimate.
    pub dynamic: Ratios,
    /// The quasi-static estimate.
    pub quasi_static: Ratios,
}

/// One gauge with the force: the record and its scores.
#[derive(Clone, Debug, Serialize)]
pub struct OneGauge {
    /// The scenario.
    pub scenario: Scenario,
    /// The beam and its gauge factor.
    pub beam: serde_json::Value,
    /// Gauge position h \[m\].
    pub h: f64,
    /// N of the estimator's model.
    pub modes: usize,
    /// Modes of the plant.
    pub plant_modes: usize,
    /// The estimator and its settings.
    pub estimator: serde_json::Value,
    /// Eq. (12)'s alpha.
    pub alpha: Option<f64>,
    /// The automatic alpha's choice.
    pub alpha_auto: Option<serde_json::Value>,
    /// Sampling period \[s\].
    pub dt: f64,
    /// Samples.
    pub samples: usize,
    /// Gauge noise \[strain\].
    pub noise: f64,
    /// Peak force \[N\].
    pub amplitude: f64,
    /// The strain's A/D.
    pub adc: Option<AdcReport>,
    /// The recorded force's A/D.
    pub force_adc: Option<AdcReport>,
    /// The dynamic estimate's scores.
    pub dynamic: Metrics,
    /// The quasi-static estimate's scores.
    pub quasi_static: Metrics,
    /// Each hammer impact (the hammer scenario).
    pub impacts: Vec<Impact>,
    /// The estimator's name, for labels.
    #[serde(skip)]
    pub label: String,
    /// One more line on the estimator's tuning, when it chose anything.
    #[serde(skip)]
    pub detail: Option<String>,
    /// Strain samples clipped at the A/D range.
    #[serde(skip)]
    pub clipped: usize,
    /// The record: time \[s\], the true force and the force as recorded \[N\], the strain
    /// \[1\], the dynamic and quasi-static estimates \[N\].
    #[serde(skip)]
    pub record: OneRecord,
}

/// One gauge's simulated record.
#[derive(Clone, Debug, Default)]
pub struct OneRecord {
    /// Sample times \[s\].
    pub time: Vec<f64>,
    /// The true force \[N\].
    pub force: Vec<f64>,
    /// The force through its A/D \[N\].
    pub force_measured: Vec<f64>,
    /// The gauge's strain \[1\].
    pub strain: Vec<f64>,
    /// The dynamic estimate \[N\].
    pub dynamic: Vec<f64>,
    /// The quasi-static estimate \[N\].
    pub quasi_static: Vec<f64>,
}

/// One load's scores.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct LoadScores {
    /// The dynamic estimate's.
    pub dynamic: Metrics,
    /// The quasi-static solve's.
    pub quasi_static: Metrics,
}

/// Several gauges or the moment: the record and its scores per load.
#[derive(Clone, Debug, Serialize)]
pub struct Several {
    /// The scenario on the force.
    pub scenario: Scenario,
    /// The loads, by name.
    pub loads: Vec<&'static str>,
    /// The gauges.
    pub gauges: Vec<Gauge>,
    /// N of the estimator's model.
    pub modes: usize,
    /// Modes of the plant.
    pub plant_modes: usize,
    /// Sampling period \[s\].
    pub dt: f64,
    /// Samples.
    pub samples: usize,
    /// The moment drive's amplitude [N m].
    pub moment_amplitude: f64,
    /// Each gauge's noise \[strain\].
    pub noise: Vec<f64>,
    /// Each gauge's strain A/D (none without one).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub adc: Vec<AdcReport>,
    /// The recorded force's A/D.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_adc: Option<AdcReport>,
    /// Strain samples clipped at the A/D ranges, over every gauge.
    #[serde(skip)]
    pub clipped: usize,
    /// The estimator and its settings.
    pub estimator: serde_json::Value,
    /// Each load's scores, by name.
    pub scores: std::collections::BTreeMap<&'static str, LoadScores>,
    /// The force's impacts (the hammer scenario).
    pub impacts: Vec<ImpactError>,
    /// The record: time \[s\], each load's truth, each gauge's strain, each load's
    /// estimate and quasi-static solve.
    #[serde(skip)]
    pub record: SeveralRecord,
}

/// Several gauges' simulated record.
#[derive(Clone, Debug, Default)]
pub struct SeveralRecord {
    /// Sample times \[s\].
    pub time: Vec<f64>,
    /// Each load's truth [N, N m].
    pub loads: Vec<Vec<f64>>,
    /// The force as the rig's A/D records it \[N\] (empty without the force).
    pub force_measured: Vec<f64>,
    /// Each gauge's strain \[1\].
    pub strain: Vec<Vec<f64>>,
    /// Each load's dynamic estimate.
    pub dynamic: Vec<Vec<f64>>,
    /// Each load's quasi-static solve.
    pub quasi_static: Vec<Vec<f64>>,
}

impl Several {
    /// The record's columns, named as the CSV names them: `time`, each load (the force as
    /// the rig's A/D records it, as for one gauge; the moment's truth), `strain_i`, then
    /// each load's `_dynamic` estimate and `_quasi_static` solve.
    pub fn columns(&self) -> Vec<(String, &[f64])> {
        let rec = &self.record;
        let mut out: Vec<(String, &[f64])> = vec![("time".into(), &rec.time)];
        for (l, truth) in self.loads.iter().zip(&rec.loads) {
            let v = if *l == "force" {
                &rec.force_measured
            } else {
                truth
            };
            out.push((l.to_string(), v));
        }
        for (i, v) in rec.strain.iter().enumerate() {
            out.push((format!("strain_{}", i + 1), v));
        }
        for (suffix, set) in [
            ("_dynamic", &rec.dynamic),
            ("_quasi_static", &rec.quasi_static),
        ] {
            for (l, v) in self.loads.iter().zip(set) {
                out.push((format!("{l}{suffix}"), v));
            }
        }
        out
    }
}

/// What a simulation found.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum Report {
    /// One gauge with the force.
    One(OneGauge),
    /// Several gauges or the moment.
    Several(Several),
}

/// Runs the simulation of sensor `s`.
pub fn simulate(s: &SensorConfig, r: &Request) -> Result<Report> {
    if s.is_single() {
        one(s, r).map(Report::One)
    } else {
        several(s, r).map(Report::Several)
    }
}

fn one(s: &SensorConfig, r: &Request) -> Result<OneGauge> {
    let inverse = inverse_model(s, r.allow_unstable)?;
    let rec = r.rig.record(r.scenario, s)?;
    let estimated = s.run_estimator(&inverse, rec.dt, &rec.strain)?;
    let quasi: Vec<f64> = rec
        .strain
        .iter()
        .map(|y| quasi_static_force(&inverse, *y))
        .collect();
    if estimated.force.iter().any(|v| !v.is_finite()) {
        return Err(Error::Numerical(
            "the dynamic estimate became non-finite (the inverse diverged)".into(),
        ));
    }
    let dynamic = metrics(&rec.force, &estimated.force, 0);
    let quasi_static = metrics(&rec.force, &quasi, 0);
    let impacts = if r.scenario == Scenario::Hammer {
        let d = impact_errors(&rec.force_measured, &estimated.force, rec.dt);
        let q = impact_errors(&rec.force_measured, &quasi, rec.dt);
        let ratios = |e: &ImpactError| Ratios {
            peak_ratio: e.peak_ratio,
            impulse_ratio: e.impulse_ratio,
        };
        d.iter()
            .zip(&q)
            .map(|(d, q)| Impact {
                time: d.time,
                duration: d.duration,
                peak: d.peak,
                impulse: d.impulse,
                dynamic: ratios(d),
                quasi_static: ratios(q),
            })
            .collect()
    } else {
        Vec::new()
    };
    Ok(OneGauge {
        scenario: r.scenario,
        beam: s.beam_json(),
        h: s.h,
        modes: s.modes,
        plant_modes: rec.plant_modes,
        estimator: s.estimator_json(&estimated),
        alpha: estimated.alpha,
        alpha_auto: estimated.alpha_choice.as_ref().map(|c| {
            serde_json::json!({
                "predicted_rms_error": c.predicted_rms_error,
                "noise": c.noise,
            })
        }),
        dt: rec.dt,
        samples: rec.time.len(),
        noise: rec.noise,
        amplitude: rec.amplitude,
        adc: rec.adc.map(|a| AdcReport {
            bits: a.bits,
            range: a.range,
            clipped_samples: Some(rec.clipped),
        }),
        force_adc: rec.force_adc.map(|a| AdcReport {
            bits: a.bits,
            range: a.range,
            clipped_samples: None,
        }),
        dynamic,
        quasi_static,
        impacts,
        label: estimated.estimator.label(),
        detail: super::invert::describe_estimated(&estimated, s.spelling),
        clipped: rec.clipped,
        record: OneRecord {
            time: rec.time,
            force: rec.force,
            force_measured: rec.force_measured,
            strain: rec.strain,
            dynamic: estimated.force,
            quasi_static: quasi,
        },
    })
}

fn several(s: &SensorConfig, r: &Request) -> Result<Several> {
    let (plant, rig) = r.rig.several(r.scenario, s)?;
    let inverse = model(s, s.modes)?;
    let rec = rig.record(&plant)?;
    let super::invert::MultiEstimate {
        loads: dynamic,
        report: estimator,
        ..
    } = estimate(s, &inverse, rig.dt, &rec.strain, Some(r.allow_unstable))?;
    super::invert::finite_loads(s, &dynamic, &rec.time)?;
    let quasi = quasi_static(&inverse, &rec.strain)?;
    let scores = s
        .loads
        .iter()
        .enumerate()
        .map(|(l, load)| {
            let score = LoadScores {
                dynamic: metrics(&rec.loads[l], &dynamic[l], 0),
                quasi_static: metrics(&rec.loads[l], &quasi[l], 0),
            };
            (load.name(), score)
        })
        .collect();
    let impacts = match s.loads.iter().position(|l| l.name() == "force") {
        Some(f) if r.scenario == Scenario::Hammer => {
            impact_errors(&rec.loads[f], &dynamic[f], rig.dt)
        }
        _ => Vec::new(),
    };
    Ok(Several {
        scenario: r.scenario,
        loads: s.loads.iter().map(|l| l.name()).collect(),
        gauges: s.gauges.clone(),
        modes: s.modes,
        plant_modes: plant.modes(),
        dt: rig.dt,
        samples: rec.time.len(),
        moment_amplitude: rig.moment_amplitude,
        noise: rec.noise.clone(),
        adc: rec
            .adc
            .iter()
            .zip(&rec.clipped)
            .filter_map(|(a, c)| {
                a.map(|a| AdcReport {
                    bits: a.bits,
                    range: a.range,
                    clipped_samples: Some(*c),
                })
            })
            .collect(),
        force_adc: rec.force_adc.map(|a| AdcReport {
            bits: a.bits,
            range: a.range,
            clipped_samples: None,
        }),
        clipped: rec.clipped.iter().sum(),
        estimator,
        scores,
        impacts,
        record: SeveralRecord {
            time: rec.time,
            loads: rec.loads,
            force_measured: rec.force_measured,
            strain: rec.strain,
            dynamic,
            quasi_static: quasi,
        },
    })
}
