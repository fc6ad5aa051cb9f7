//! Automatic choice of eq. (12)'s regularisation alpha from the data's noise level.
//!
//! The theta scheme maps `s -> (z - 1) / (tau (theta z + 1 - theta))` exactly for a
//! linear model with `y = C x`, so eq. (12) at alpha is the LTI filter
//! `H_alpha(z) = 1 / G(s_theta(z))` from strain to force. With white gauge noise of
//! variance sigma^2 and the force the exactly (first-order-hold) sampled model would need,
//! `u = y / G_d(z)`, the expected squared error per sample at alpha is
//!
//! `R(alpha) = sum_f |H_alpha - 1/G_d|^2 S_y(f) + sigma^2 |H_alpha|^2`
//!
//! (bias from the smoothing and the scheme's own discretisation, plus propagated noise),
//! where `S_y` is the power spectrum of the noise-free strain. `S_y` is estimated from the
//! record by Welch's method less the noise floor, with bins under [`SIGNAL_THRESHOLD`]
//! times the floor set to zero (they hold no signal that can be told from noise). alpha is the minimiser of
//! R on a geometric grid. This is the Wiener-optimal choice within the eq. (12) family;
//! it uses the model and the noise level, never the true force.

use crate::error::{Error, Result};
use crate::inverter::{ALPHA, Inverter};
use crate::model::ModalModel;
use crate::simulation::{Hold, Plant};
use crate::spectrum::{Spectrum, segment_length, welch};
use nalgebra::Complex;

fn record_error(message: String) -> Error {
    Error::Data {
        source: "strain record".into(),
        line: 0,
        message,
    }
}

/// A bin holds signal when its power exceeds this multiple of the propagated noise: Welch's
/// estimate of pure noise (at least 8 averaged segments) stays below 3x its mean but with
/// a probability of about 1e-5, while a lower threshold lets noise bins through, which the
/// small |H G| near the Nyquist frequency then inflates into spurious force.
pub const SIGNAL_THRESHOLD: f64 = 3.0;

/// Largest alpha the automatic choice considers.
pub const AUTO_ALPHA_MAX: f64 = 4096.0;
/// Grid points per doubling of alpha.
pub const AUTO_ALPHA_PER_OCTAVE: usize = 8;
/// Fewest samples the automatic choice accepts.
pub const AUTO_ALPHA_MIN_SAMPLES: usize = 256;

/// Where a noise level came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NoiseSource {
    /// Given by the user.
    Given,
    /// The record's values lie on an A/D grid: quantisation noise `LSB^2 / 12`.
    AdcStep,
    /// The high-frequency floor of the record's power spectrum.
    SpectralFloor,
}

/// The gauge noise of a strain record.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct NoiseLevel {
    /// Standard deviation [strain].
    pub sigma: f64,
    /// The A/D step found in the record [strain], if its values lie on a grid.
    pub lsb: Option<f64>,
    /// How sigma was obtained.
    pub source: NoiseSource,
}

/// The A/D step of a record whose successive differences are all integer multiples of
/// one step (to 1e-6 of it), or None.
pub fn adc_step(y: &[f64]) -> Option<f64> {
    let step = y
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .filter(|d| *d > 0.0)
        .fold(f64::INFINITY, f64::min);
    if !step.is_finite() {
        return None;
    }
    let on_grid = y.windows(2).all(|w| {
        let k = (w[1] - w[0]) / step;
        (k - k.round()).abs() <= 1e-6 * k.abs().max(1.0)
    });
    // Thousands of differences all on one grid are no coincidence; a handful may be.
    (on_grid && y.len() >= 64).then_some(step)
}

/// The noise level of a strain record: the larger of the A/D quantisation noise (if its
/// values lie on a grid) and the median of its power spectrum over the upper half of the
/// band, where a sensor's signal is usually weakest. Where the signal fills the whole
/// band the spectral floor overstates the noise; give the level then.
pub fn noise_level(y: &[f64]) -> Result<NoiseLevel> {
    if y.len() < AUTO_ALPHA_MIN_SAMPLES {
        return Err(record_error(format!(
            "the noise level needs at least {AUTO_ALPHA_MIN_SAMPLES} samples, the record has {}",
            y.len()
        )));
    }
    let lsb = adc_step(y);
    let spec = welch(y, segment_length(y.len()));
    let half = spec.seg / 4;
    let mut upper: Vec<f64> = spec.power[half..].to_vec();
    upper.sort_by(f64::total_cmp);
    let floor = upper[upper.len() / 2];
    let quantisation = lsb.map_or(0.0, |q| q * q / 12.0);
    let (var, source) = if quantisation >= floor {
        (quantisation, NoiseSource::AdcStep)
    } else {
        (floor, NoiseSource::SpectralFloor)
    };
    if var.is_nan() || var <= 0.0 || var.is_infinite() {
        return Err(record_error(
            "the strain record has no noise floor (a constant or non-finite record); \
             give the noise level"
                .into(),
        ));
    }
    Ok(NoiseLevel {
        sigma: var.sqrt(),
        lsb,
        source,
    })
}

/// eq. (12)'s frequency response from strain to force at alpha, on the unit circle.
pub fn inverse_response(model: &ModalModel, tau: f64, alpha: f64, z: Complex<f64>) -> Complex<f64> {
    let theta = 0.5 + alpha;
    let s = (z - 1.0) / ((z * theta + (1.0 - theta)) * tau);
    Complex::new(1.0, 0.0) / model.transfer(s)
}

/// The automatic choice and the risk curve behind it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct AlphaChoice {
    /// The chosen alpha.
    pub alpha: f64,
    /// Predicted RMS force error at that alpha [N].
    pub predicted_rms_error: f64,
    /// The noise level used.
    pub noise: NoiseLevel,
    /// (alpha, predicted RMS force error [N]) over the grid.
    pub curve: Vec<(f64, f64)>,
}

/// The grid: `1/2 * 2^(i / AUTO_ALPHA_PER_OCTAVE)` up to [`AUTO_ALPHA_MAX`].
pub fn alpha_grid() -> Vec<f64> {
    let octaves = (AUTO_ALPHA_MAX / 0.5).log2().round() as usize;
    (0..=octaves * AUTO_ALPHA_PER_OCTAVE)
        .map(|i| 0.5 * 2f64.powf(i as f64 / AUTO_ALPHA_PER_OCTAVE as f64))
        .collect()
}

/// Chooses alpha for inverting `strain` (sampled at tau [s]) with `model`, minimising
/// the predicted force error (module docs). `noise` None estimates it with
/// [`noise_level`].
pub fn choose_alpha(
    model: &ModalModel,
    tau: f64,
    strain: &[f64],
    noise: Option<NoiseLevel>,
) -> Result<AlphaChoice> {
    if strain.len() < AUTO_ALPHA_MIN_SAMPLES {
        return Err(record_error(format!(
            "automatic alpha needs at least {AUTO_ALPHA_MIN_SAMPLES} samples, the record has {}",
            strain.len()
        )));
    }
    if strain.iter().any(|v| !v.is_finite()) {
        return Err(record_error("it holds a non-finite value".into()));
    }
    let noise = match noise {
        Some(n) => n,
        None => noise_level(strain)?,
    };
    let var = noise.sigma * noise.sigma;
    // The force spectrum is estimated from the backward-Euler estimate rather than from
    // the strain: it carries no resonance peaks, so Welch's bins resolve it.
    let reference = Inverter::new(model, tau, 0.5)?.invert(strain);
    let spec: Spectrum = welch(&reference, segment_length(strain.len()));
    let plant = Plant::new(model, tau, Hold::First)?;
    // Per bin: weight, the estimated force power, the sampled model G_d, and z.
    let bins: Vec<(f64, f64, Complex<f64>, Complex<f64>)> = (1..=spec.seg / 2)
        .map(|k| {
            let z = Complex::from_polar(1.0, spec.omega(k));
            let g = plant.frequency_response(z);
            let h = inverse_response(model, tau, 0.5, z);
            let noise_power = var * h.norm_sqr();
            let p = spec.power[k];
            let force = if p > SIGNAL_THRESHOLD * noise_power {
                (p - noise_power) / (h * g).norm_sqr()
            } else {
                0.0
            };
            (spec.weight(k) / spec.seg as f64, force, g, z)
        })
        .collect();
    let mut curve = Vec::new();
    for alpha in alpha_grid() {
        ALPHA.check("alpha", alpha, "")?;
        let risk: f64 = bins
            .iter()
            .map(|(w, force, g, z)| {
                let h = inverse_response(model, tau, alpha, *z);
                w * ((h * g - 1.0).norm_sqr() * force + var * h.norm_sqr())
            })
            .sum();
        if risk.is_finite() {
            curve.push((alpha, risk.sqrt()));
        }
    }
    let &(alpha, predicted_rms_error) = curve
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or_else(|| {
            Error::Numerical("the predicted error is not finite for any alpha".into())
        })?;
    Ok(AlphaChoice {
        alpha,
        predicted_rms_error,
        noise,
        curve,
    })
}
