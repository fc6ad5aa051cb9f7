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
use crate::estimate::theta::multi::MultiTheta;
use crate::estimate::theta::{ALPHA, Inverter};
use crate::model::ModalModel;
use crate::model::multi::MultiModel;
use crate::model::sampled::{Hold, Plant};
use crate::spectrum::{Spectrum, segment_length, welch};
use nalgebra::{Complex, DMatrix};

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
    /// Standard deviation \[strain\].
    pub sigma: f64,
    /// The A/D step found in the record \[strain\], if its values lie on a grid.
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
    /// Predicted RMS force error at that alpha \[N\].
    pub predicted_rms_error: f64,
    /// The noise level used.
    pub noise: NoiseLevel,
    /// (alpha, predicted RMS force error \[N\]) over the grid.
    pub curve: Vec<(f64, f64)>,
}

/// Consecutive noise-level bins that end the force's band.
pub const BAND_GAP: usize = 16;

/// Keeps the force power only up to the first [`BAND_GAP`] consecutive bins without any:
/// a force's spectrum is a band from zero frequency, while isolated bins beyond it are
/// tones of the record (the quantisation of a slowly varying, oversampled signal is
/// tonal, not white) that would otherwise pass for force that no alpha can follow.
fn signal_band<T: Copy>(mut bins: Vec<(f64, f64, T, T)>) -> Vec<(f64, f64, T, T)> {
    let mut quiet = 0;
    let mut end = bins.len();
    for (i, b) in bins.iter().enumerate() {
        quiet = if b.1 > 0.0 { 0 } else { quiet + 1 };
        if quiet >= BAND_GAP {
            end = i;
            break;
        }
    }
    for b in bins[end..].iter_mut() {
        b.1 = 0.0;
    }
    bins
}

/// The grid: `1/2 * 2^(i / AUTO_ALPHA_PER_OCTAVE)` up to [`AUTO_ALPHA_MAX`].
pub fn alpha_grid() -> Vec<f64> {
    let octaves = (AUTO_ALPHA_MAX / 0.5).log2().round() as usize;
    (0..=octaves * AUTO_ALPHA_PER_OCTAVE)
        .map(|i| 0.5 * 2f64.powf(i as f64 / AUTO_ALPHA_PER_OCTAVE as f64))
        .collect()
}

/// Chooses alpha for inverting `strain` (sampled at tau \[s\]) with `model`, minimising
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
    // Segments long enough to resolve the first mode (four of its periods), so the
    // smoothing's bias below the first bins is seen; the averaging then thins out on a
    // heavily oversampled record, which the 3x threshold absorbs.
    let first_period = 2.0 * std::f64::consts::PI / (model.omega[0] * tau);
    let longest = 1usize << (usize::BITS - 1 - strain.len().leading_zeros());
    let wanted = ((4.0 * first_period).min(longest as f64) as usize)
        .max(1)
        .next_power_of_two()
        .min(longest);
    let spec: Spectrum = welch(&reference, segment_length(strain.len()).max(wanted));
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
    let bins = signal_band(bins);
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

/// The automatic choice for several gauges or loads, and the risk curve behind it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MultiAlphaChoice {
    /// The chosen alpha.
    pub alpha: f64,
    /// Predicted RMS error of each load at that alpha [N, N m].
    pub predicted_rms_error: Vec<f64>,
    /// Each gauge's noise level.
    pub noise: Vec<NoiseLevel>,
    /// (alpha, the criterion: the sum over the loads of the predicted error power
    /// relative to the load's estimated power \[1\]) over the grid.
    pub curve: Vec<(f64, f64)>,
}

/// [`choose_alpha`] for several gauges and loads: eq. (12)'s recursion is the LTI filter
/// `H_alpha(z)` (m x p, [`MultiTheta::frequency_response`]) and the sampled plant
/// `G_d(z)` (p x m, one exactly sampled channel per gauge and load). Each load's power
/// spectrum is estimated from the alpha = 1/2 estimate as for one gauge, and load l's
/// expected squared error is `sum_f |(H G_d - I)_l|^2 S_u + sum_i |H_li|^2 sigma_i^2`
/// (the loads taken as uncorrelated). Force and moment differ in units, so alpha
/// minimises the sum of the loads' errors relative to their powers; for one load this
/// is the one-gauge criterion. `noise` None estimates each gauge's noise from its record.
pub fn choose_alpha_multi(
    model: &MultiModel,
    tau: f64,
    strain: &[Vec<f64>],
    noise: Option<f64>,
) -> Result<MultiAlphaChoice> {
    let n = strain.first().map_or(0, |s| s.len());
    if n < AUTO_ALPHA_MIN_SAMPLES {
        return Err(record_error(format!(
            "automatic alpha needs at least {AUTO_ALPHA_MIN_SAMPLES} samples, the record has {n}"
        )));
    }
    if strain.iter().flatten().any(|v| !v.is_finite()) {
        return Err(record_error("it holds a non-finite value".into()));
    }
    let noise: Vec<NoiseLevel> = match noise {
        Some(sigma) => vec![
            NoiseLevel {
                sigma,
                lsb: None,
                source: NoiseSource::Given,
            };
            strain.len()
        ],
        None => strain
            .iter()
            .map(|y| noise_level(y))
            .collect::<Result<_>>()?,
    };
    let var: Vec<f64> = noise.iter().map(|l| l.sigma * l.sigma).collect();
    let (p, m) = (model.outputs(), model.inputs());
    let reference = MultiTheta::new(model, tau, 0.5)?;
    let estimate = reference.invert(strain);
    let first_period = 2.0 * std::f64::consts::PI / (model.omega[0] * tau);
    let longest = 1usize << (usize::BITS - 1 - n.leading_zeros());
    let wanted = ((4.0 * first_period).min(longest as f64) as usize)
        .max(1)
        .next_power_of_two()
        .min(longest);
    let seg = segment_length(n).max(wanted);
    let spectra: Vec<Spectrum> = estimate.iter().map(|u| welch(u, seg)).collect();
    let plants = (0..p)
        .map(|i| {
            (0..m)
                .map(|j| Plant::new(&model.channel(i, j), tau, Hold::First))
                .collect::<Result<Vec<_>>>()
        })
        .collect::<Result<Vec<_>>>()?;
    // Per bin: weight, z and G_d(z); then each load's estimated power.
    let bins: Vec<(f64, Complex<f64>, DMatrix<Complex<f64>>)> = (1..=seg / 2)
        .map(|k| {
            let z = Complex::from_polar(1.0, spectra[0].omega(k));
            let g = DMatrix::from_fn(p, m, |i, j| plants[i][j].frequency_response(z));
            (spectra[0].weight(k) / seg as f64, z, g)
        })
        .collect();
    let noise_power = |h: &DMatrix<Complex<f64>>, l: usize| -> f64 {
        (0..p).map(|i| h[(l, i)].norm_sqr() * var[i]).sum()
    };
    let mut power = vec![vec![0.0; bins.len()]; m];
    for (k, (_, z, g)) in bins.iter().enumerate() {
        let h = reference.frequency_response(*z);
        let hg = &h * g;
        for l in 0..m {
            let floor = noise_power(&h, l);
            let measured = spectra[l].power[k + 1];
            if measured > SIGNAL_THRESHOLD * floor {
                power[l][k] = (measured - floor) / hg[(l, l)].norm_sqr();
            }
        }
    }
    for row in power.iter_mut() {
        let banded = signal_band(row.iter().map(|v| (0.0, *v, (), ())).collect());
        row.iter_mut().zip(banded).for_each(|(v, b)| *v = b.1);
    }
    let total: Vec<f64> = (0..m)
        .map(|l| {
            bins.iter()
                .zip(&power[l])
                .map(|(b, s)| b.0 * s)
                .sum::<f64>()
        })
        .collect();
    let mut curve = Vec::new();
    let mut best: Option<(f64, f64, Vec<f64>)> = None;
    for alpha in alpha_grid() {
        // An alpha whose recursion is unstable for these gauges is no candidate.
        let Ok(theta) = MultiTheta::new(model, tau, alpha) else {
            continue;
        };
        let mut risk = vec![0.0; m];
        for (k, (w, z, g)) in bins.iter().enumerate() {
            let h = theta.frequency_response(*z);
            let e = &h * g - DMatrix::<Complex<f64>>::identity(m, m);
            for (l, r) in risk.iter_mut().enumerate() {
                let bias: f64 = (0..m).map(|j| e[(l, j)].norm_sqr() * power[j][k]).sum();
                *r += w * (bias + noise_power(&h, l));
            }
        }
        let criterion: f64 = risk
            .iter()
            .zip(&total)
            .map(|(r, t)| if *t > 0.0 { r / t } else { *r })
            .sum();
        if criterion.is_finite() {
            curve.push((alpha, criterion));
            if best.as_ref().is_none_or(|b| criterion < b.1) {
                best = Some((alpha, criterion, risk));
            }
        }
    }
    let (alpha, _, risk) = best.ok_or_else(|| {
        Error::Numerical("the predicted error is not finite for any stable alpha".into())
    })?;
    Ok(MultiAlphaChoice {
        alpha,
        predicted_rms_error: risk.iter().map(|r| r.sqrt()).collect(),
        noise,
        curve,
    })
}

/// Grid points of the online choice: `1/2 * sqrt(2)^k`, k = 0..16 (1/2 to about 90).
pub const ONLINE_GRID: usize = 16;
/// Samples of strain the online choice looks back on.
pub const ONLINE_WINDOW: usize = 4096;
/// Samples between two online choices.
pub const ONLINE_EVERY: usize = 512;
/// Fewest samples before the first online choice.
pub const ONLINE_FIRST: usize = 1024;
/// Welch segment of the online choice.
const ONLINE_SEG: usize = 256;

/// The alpha of grid point k of the online choice.
pub fn online_alpha(k: usize) -> f64 {
    0.5 * 2f64.powf(k as f64 / 2.0)
}

/// The automatic choice of alpha while streaming (the FMU's `alphaAuto`): the rule of
/// [`choose_alpha`] on the last [`ONLINE_WINDOW`] samples, re-evaluated every
/// [`ONLINE_EVERY`] samples over the fixed grid [`online_alpha`]. Everything is
/// precomputed for one sampling period, so [`OnlineAlpha::push`] allocates nothing.
#[derive(Clone, Debug)]
pub struct OnlineAlpha {
    tau: f64,
    /// The backward-Euler estimate, whose spectrum estimates the force's.
    reference: Inverter,
    /// Gauge noise variance [strain^2]; None to estimate it from the window.
    given_variance: Option<f64>,
    strain: Vec<f64>,
    force: Vec<f64>,
    head: usize,
    filled: usize,
    since: usize,
    chosen: usize,
    // Per bin k = 1..=ONLINE_SEG/2: weight, |H_1/2|^2 and |H_1/2 G_d|^2; per grid point and
    // bin, |H_alpha G_d - 1|^2 and |H_alpha|^2.
    weight: Vec<f64>,
    reference_gain: Vec<f64>,
    reference_fidelity: Vec<f64>,
    bias: Vec<f64>,
    amplification: Vec<f64>,
    window: Vec<f64>,
    buf: Vec<Complex<f64>>,
    power: Vec<f64>,
    scratch: Vec<f64>,
}

impl OnlineAlpha {
    /// The online choice for `model` at sampling period tau \[s\], starting from the
    /// static equilibrium of strain y0 (as the inverter does) and from grid point `start`.
    /// `sigma` \[strain\] is the gauge noise, None to estimate it.
    pub fn new(
        model: &ModalModel,
        tau: f64,
        y0: f64,
        sigma: Option<f64>,
        start: usize,
    ) -> Result<OnlineAlpha> {
        let mut reference = Inverter::new(model, tau, 0.5)?;
        reference.start(y0);
        let plant = Plant::new(model, tau, Hold::First)?;
        let bins = ONLINE_SEG / 2;
        let mut o = OnlineAlpha {
            tau,
            reference,
            given_variance: sigma.map(|s| s * s),
            strain: vec![y0; ONLINE_WINDOW],
            force: vec![0.0; ONLINE_WINDOW],
            head: 0,
            filled: 0,
            since: 0,
            chosen: start.min(ONLINE_GRID - 1),
            weight: Vec::with_capacity(bins),
            reference_gain: Vec::with_capacity(bins),
            reference_fidelity: Vec::with_capacity(bins),
            bias: vec![0.0; ONLINE_GRID * bins],
            amplification: vec![0.0; ONLINE_GRID * bins],
            window: (0..ONLINE_SEG)
                .map(|t| {
                    0.5 - 0.5 * (2.0 * std::f64::consts::PI * t as f64 / ONLINE_SEG as f64).cos()
                })
                .collect(),
            buf: vec![Complex::new(0.0, 0.0); ONLINE_SEG],
            power: vec![0.0; bins + 1],
            scratch: vec![0.0; bins + 1],
        };
        for k in 1..=bins {
            let w = 2.0 * std::f64::consts::PI * k as f64 / ONLINE_SEG as f64;
            let z = Complex::from_polar(1.0, w);
            let g = plant.frequency_response(z);
            let h = inverse_response(model, tau, 0.5, z);
            o.weight
                .push(if k == bins { 1.0 } else { 2.0 } / ONLINE_SEG as f64);
            o.reference_gain.push(h.norm_sqr());
            o.reference_fidelity.push((h * g).norm_sqr());
            for i in 0..ONLINE_GRID {
                let ha = inverse_response(model, tau, online_alpha(i), z);
                o.bias[i * bins + k - 1] = (ha * g - 1.0).norm_sqr();
                o.amplification[i * bins + k - 1] = ha.norm_sqr();
            }
        }
        if o.bias
            .iter()
            .chain(&o.amplification)
            .any(|v| !v.is_finite())
        {
            return Err(Error::Numerical(format!(
                "automatic alpha: the frequency responses at tau = {tau} s are not finite"
            )));
        }
        Ok(o)
    }

    /// The sampling period the tables were built for \[s\].
    pub fn tau(&self) -> f64 {
        self.tau
    }

    /// Consumes strain sample y; returns the grid point to use from this sample on.
    pub fn push(&mut self, y: f64) -> usize {
        let mut v = self.reference.step(y).force;
        if !v.is_finite() {
            // An overflowing sample: restart the reference there rather than carry a NaN
            // through the window.
            v = self.reference.start(y).force;
        }
        self.strain[self.head] = y;
        self.force[self.head] = v;
        self.head = (self.head + 1) % ONLINE_WINDOW;
        self.filled = (self.filled + 1).min(ONLINE_WINDOW);
        self.since += 1;
        if self.filled >= ONLINE_FIRST && self.since >= ONLINE_EVERY {
            self.since = 0;
            if let Some(k) = self.choose() {
                self.chosen = k;
            }
        }
        self.chosen
    }

    /// Welch power of the last `filled` samples of `ring` (in time order) into `power`.
    fn welch_ring(&mut self, use_strain: bool) -> usize {
        let n = self.filled;
        let first = (self.head + ONLINE_WINDOW - n) % ONLINE_WINDOW;
        let w2: f64 = self.window.iter().map(|w| w * w).sum();
        self.power.iter_mut().for_each(|p| *p = 0.0);
        let mut segments = 0;
        let mut start = 0;
        while start + ONLINE_SEG <= n {
            let ring = if use_strain {
                &self.strain
            } else {
                &self.force
            };
            let at = |t: usize| ring[(first + start + t) % ONLINE_WINDOW];
            let mean = (0..ONLINE_SEG).map(at).sum::<f64>() / ONLINE_SEG as f64;
            for t in 0..ONLINE_SEG {
                self.buf[t] = Complex::new((at(t) - mean) * self.window[t], 0.0);
            }
            crate::spectrum::fft(&mut self.buf);
            for (p, b) in self.power.iter_mut().zip(&self.buf) {
                *p += b.norm_sqr() / w2;
            }
            segments += 1;
            start += ONLINE_SEG / 2;
        }
        for p in self.power.iter_mut() {
            *p /= segments.max(1) as f64;
        }
        segments
    }

    /// The noise variance of the window: given, or as [`noise_level`] estimates it.
    fn variance(&mut self) -> f64 {
        if let Some(v) = self.given_variance {
            return v;
        }
        let n = self.filled;
        let first = (self.head + ONLINE_WINDOW - n) % ONLINE_WINDOW;
        let at = |t: usize| self.strain[(first + t) % ONLINE_WINDOW];
        let mut step = f64::INFINITY;
        for t in 1..n {
            let d = (at(t) - at(t - 1)).abs();
            if d > 0.0 {
                step = step.min(d);
            }
        }
        let on_grid = step.is_finite()
            && (1..n).all(|t| {
                let k = (at(t) - at(t - 1)) / step;
                (k - k.round()).abs() <= 1e-6 * k.abs().max(1.0)
            });
        let quantisation = if on_grid { step * step / 12.0 } else { 0.0 };
        self.welch_ring(true);
        let bins = ONLINE_SEG / 2;
        let upper = &mut self.scratch[..bins + 1 - bins / 2];
        upper.copy_from_slice(&self.power[bins / 2..]);
        let mid = upper.len() / 2;
        let (_, median, _) = upper.select_nth_unstable_by(mid, f64::total_cmp);
        quantisation.max(*median)
    }

    /// The grid point of least predicted error over the window, if the window allows one.
    fn choose(&mut self) -> Option<usize> {
        let var = self.variance();
        if !(var.is_finite() && var > 0.0) {
            return None;
        }
        self.welch_ring(false);
        let bins = ONLINE_SEG / 2;
        let mut best = (f64::INFINITY, self.chosen);
        for i in 0..ONLINE_GRID {
            let mut risk = 0.0;
            for k in 1..=bins {
                let noise = var * self.reference_gain[k - 1];
                let p = self.power[k];
                let force = if p > SIGNAL_THRESHOLD * noise {
                    (p - noise) / self.reference_fidelity[k - 1]
                } else {
                    0.0
                };
                risk += self.weight[k - 1]
                    * (self.bias[i * bins + k - 1] * force
                        + var * self.amplification[i * bins + k - 1]);
            }
            if risk < best.0 {
                best = (risk, i);
            }
        }
        best.0.is_finite().then_some(best.1)
    }
}

impl OnlineAlpha {
    /// The state as numbers (for the FMU's serialised state); tables are not included,
    /// [`OnlineAlpha::from_values`] rebuilds them.
    pub fn to_values(&self) -> Vec<f64> {
        let mut v = vec![
            self.tau,
            self.given_variance.map_or(-1.0, f64::sqrt),
            self.head as f64,
            self.filled as f64,
            self.since as f64,
            self.chosen as f64,
        ];
        let (keys, active, evict) = self.reference.cache_layout();
        v.push(keys.len() as f64);
        for (tau, alpha) in keys {
            v.push(tau);
            v.push(alpha);
        }
        v.push(active as f64);
        v.push(evict as f64);
        let (y_prev, sample) = self.reference.history();
        v.push(y_prev);
        v.push(sample.map_or(-1.0, |s| s as f64));
        v.push(self.reference.state().len() as f64);
        v.extend_from_slice(self.reference.state());
        v.extend_from_slice(&self.strain);
        v.extend_from_slice(&self.force);
        v
    }

    /// Rebuilds a chooser from [`OnlineAlpha::to_values`], taking its numbers from `get`.
    pub fn from_values(
        model: &ModalModel,
        mut get: impl FnMut() -> std::result::Result<f64, String>,
    ) -> std::result::Result<OnlineAlpha, String> {
        let count = |v: f64, max: usize| -> std::result::Result<usize, String> {
            if v.is_finite() && v >= 0.0 && v <= max as f64 && v.fract() == 0.0 {
                Ok(v as usize)
            } else {
                Err(format!("count {v} out of range"))
            }
        };
        let tau = get()?;
        let sigma = get()?;
        let sigma = (sigma >= 0.0).then_some(sigma);
        let head = count(get()?, ONLINE_WINDOW - 1)?;
        let filled = count(get()?, ONLINE_WINDOW)?;
        let since = count(get()?, ONLINE_WINDOW)?;
        let chosen = count(get()?, ONLINE_GRID - 1)?;
        let mut o = OnlineAlpha::new(model, tau, 0.0, sigma, chosen).map_err(|e| e.to_string())?;
        let nkeys = count(get()?, crate::estimate::theta::CACHE_SLOTS)?;
        let mut keys = Vec::with_capacity(nkeys);
        for _ in 0..nkeys {
            keys.push((get()?, get()?));
        }
        let active = count(get()?, crate::estimate::theta::CACHE_SLOTS)?;
        let evict = count(get()?, crate::estimate::theta::CACHE_SLOTS)?;
        let y_prev = get()?;
        let sample = get()?;
        let mut reference =
            Inverter::with_cache(model, &keys, active, evict).map_err(|e| e.to_string())?;
        let len = count(get()?, 2 * model.modes() + 1)?;
        if len != reference.state().len() {
            return Err("reference state length does not match its kernel".into());
        }
        let mut state = vec![0.0; len];
        for s in state.iter_mut() {
            *s = get()?;
        }
        reference.restore(&state, y_prev, (sample >= 0.0).then_some(sample as u64));
        for i in 0..ONLINE_WINDOW {
            o.strain[i] = get()?;
        }
        for i in 0..ONLINE_WINDOW {
            o.force[i] = get()?;
        }
        o.reference = reference;
        o.head = head;
        o.filled = filled;
        o.since = since;
        Ok(o)
    }
}
