//! The force estimators side by side: the quasi-static baseline, the seed's eq. (12)
//! (fixed or automatic alpha) and the augmented Kalman filter, run on the same record and
//! scored against the true force. Used by `dynfts simulate|invert|compare` and the
//! `compare_estimators` example.

pub mod kalman;
pub mod stream;
pub mod theta;

use crate::error::Result;
use crate::estimate::kalman::{KalmanEstimator, KalmanSettings, Tuning, tune};
use crate::estimate::theta::alpha::{AlphaChoice, NoiseLevel, NoiseSource, adc_step, choose_alpha};
use crate::estimate::theta::{Inverter, quasi_static_force};
use crate::model::ModalModel;
use crate::model::sampled::Hold;

/// Which estimator, with its settings.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Estimator {
    /// Strain times EI / (c (L - h)).
    QuasiStatic,
    /// Eq. (12) at a fixed alpha.
    Seed {
        /// Regularisation alpha.
        alpha: f64,
    },
    /// Eq. (12) at the automatic alpha (`regularisation`).
    SeedAuto,
    /// The augmented Kalman filter (`kalman`), tuned by maximum likelihood where a value
    /// is not given.
    Kalman {
        /// Delay \[samples\], >= 1.
        lag: usize,
        /// Gauge noise \[strain\]; None to estimate it.
        noise_std: Option<f64>,
        /// Force rate [N/s]; None to estimate it.
        force_rate_std: Option<f64>,
    },
}

impl Estimator {
    /// A short label.
    pub fn label(&self) -> String {
        match self {
            Estimator::QuasiStatic => "quasi-static".into(),
            Estimator::Seed { alpha } => format!("eq. (12), alpha {alpha}"),
            Estimator::SeedAuto => "eq. (12), alpha auto".into(),
            Estimator::Kalman { lag, .. } => format!("kalman, lag {lag}"),
        }
    }
}

/// What an estimator produced on a record, and how it was configured.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Estimated {
    /// The estimator.
    pub estimator: Estimator,
    /// One estimate per sample; row j is the estimate of sample j.
    #[serde(skip)]
    pub force: Vec<f64>,
    /// The alpha chosen, for eq. (12).
    pub alpha: Option<f64>,
    /// The automatic choice's details.
    pub alpha_choice: Option<AlphaChoice>,
    /// The Kalman filter's tuning.
    pub kalman: Option<Tuning>,
    /// The Kalman filter's closed-loop spectral radius \[1\] (below 1: stable).
    pub kalman_closed_loop_radius: Option<f64>,
    /// The Kalman filter's standard deviation of each estimate \[N\]
    /// ([`kalman::KalmanEstimator::force_std_widened`]).
    #[serde(skip)]
    pub force_std: Option<Vec<f64>>,
}

/// Runs `estimator` with `model` on `strain` sampled at tau \[s\]; `noise_std` \[strain\],
/// if given, fixes the gauge noise for the automatic alpha.
pub fn estimate(
    estimator: Estimator,
    model: &ModalModel,
    tau: f64,
    strain: &[f64],
    noise_std: Option<f64>,
) -> Result<Estimated> {
    let mut out = Estimated {
        estimator,
        force: Vec::new(),
        alpha: None,
        alpha_choice: None,
        kalman: None,
        kalman_closed_loop_radius: None,
        force_std: None,
    };
    match estimator {
        Estimator::QuasiStatic => {
            out.force = strain
                .iter()
                .map(|y| quasi_static_force(model, *y))
                .collect();
        }
        Estimator::Seed { alpha } => {
            out.force = Inverter::new(model, tau, alpha)?.invert(strain);
            out.alpha = Some(alpha);
        }
        Estimator::SeedAuto => {
            let noise = noise_std.map(|sigma| NoiseLevel {
                sigma,
                lsb: adc_step(strain),
                source: NoiseSource::Given,
            });
            let choice = choose_alpha(model, tau, strain, noise)?;
            out.force = Inverter::new(model, tau, choice.alpha)?.invert(strain);
            out.alpha = Some(choice.alpha);
            out.alpha_choice = Some(choice);
        }
        Estimator::Kalman {
            lag,
            noise_std: sigma,
            force_rate_std,
        } => {
            let sigma = sigma.or(noise_std);
            let tuning = match (sigma, force_rate_std) {
                (Some(noise_std), Some(force_rate_std)) => Tuning {
                    noise_std,
                    force_rate_std,
                },
                _ => {
                    let t = tune(model, tau, strain, sigma, lag, Hold::First, true)?;
                    Tuning {
                        noise_std: t.noise_std,
                        force_rate_std: force_rate_std.unwrap_or(t.force_rate_std),
                    }
                }
            };
            let mut k = KalmanEstimator::new(
                model,
                tau,
                KalmanSettings {
                    noise_std: tuning.noise_std,
                    force_rate_std: tuning.force_rate_std,
                    lag,
                    hold: Hold::First,
                    static_correction: true,
                },
            )?;
            out.force = k.invert(strain);
            out.kalman = Some(tuning);
            out.kalman_closed_loop_radius = Some(k.closed_loop_radius());
            out.force_std = Some(k.force_std_widened(strain));
        }
    }
    Ok(out)
}
