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
use crate::estimate::theta::MultiTheta;
use crate::estimate::theta::{ALPHA, Inverter};
use crate::model::ModalModel;
use crate::model::multi::MultiModel;
use crate::model::sampled::{Hold, Plant};
use crate::spectrum::{Spectrum, segment_length, welch};
use nalgebra::{Complex, DMatrix, DVector};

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

/// Every channel of `model` (gauge i, load j) exactly sampled at tau \[s\], first-order hold.
fn sampled_channels(model: &MultiModel, tau: f64) -> Result<Vec<Vec<Plant>>> {
    (0..model.outputs())
        .map(|i| {
            (0..model.inputs())
                .map(|j| Plant::new(&model.channel(i, j), tau, Hold::First))
                .collect()
        })
        .collect()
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
/// spectrum is estimated from the alpha = 1/2 estimate as for one gauge (from the least
/// stable alpha of the grid where 1/2 is unstable for these gauges), and load l's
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
    // The loads' spectra through eq. (12) at alpha = 1/2, or at the least alpha of the
    // grid where 1/2 is unstable for these gauges.
    let reference = match MultiTheta::allowing_unstable(model, tau, 0.5)? {
        t if t.check_stable().is_ok() => t,
        _ => alpha_grid()
            .into_iter()
            .find_map(|a| MultiTheta::new(model, tau, a).ok())
            .ok_or_else(|| no_stable_alpha(tau))?,
    };
    let estimate = reference.invert(strain);
    let first_period = 2.0 * std::f64::consts::PI / (model.omega[0] * tau);
    let longest = 1usize << (usize::BITS - 1 - n.leading_zeros());
    let wanted = ((4.0 * first_period).min(longest as f64) as usize)
        .max(1)
        .next_power_of_two()
        .min(longest);
    let seg = segment_length(n).max(wanted);
    let spectra: Vec<Spectrum> = estimate.iter().map(|u| welch(u, seg)).collect();
    let plants = sampled_channels(model, tau)?;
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

/// The alpha = 1/2 estimate whose spectrum estimates the loads'.
#[derive(Clone, Debug)]
enum Reference {
    /// One gauge with the force: the modal inverter.
    Scalar(Inverter),
    /// Any gauges and loads: eq. (12)'s dense map.
    General(GeneralReference),
}

/// eq. (12) at alpha = 1/2 (or the least stable alpha of the grid) for any gauges and
/// loads, with its state `[x; u]` and the
/// previous strains.
#[derive(Clone, Debug)]
struct GeneralReference {
    theta: MultiTheta,
    w: DVector<f64>,
    next: DVector<f64>,
    y_prev: DVector<f64>,
    modes: usize,
}

impl Reference {
    /// Takes strains `y` and writes the loads into `loads`; where the step would not be
    /// finite (an overflowing sample) it restarts from the static equilibrium of `y`
    /// rather than carry a NaN through the window.
    fn push(&mut self, y: &[f64], loads: &mut [f64]) {
        match self {
            Reference::Scalar(inv) => {
                let mut v = inv.step(y[0]).force;
                if !v.is_finite() {
                    v = inv.start(y[0]).force;
                }
                loads[0] = v;
            }
            Reference::General(g) => {
                g.theta.step_into(
                    g.w.as_slice(),
                    y,
                    g.y_prev.as_slice(),
                    g.next.as_mut_slice(),
                );
                g.y_prev.as_mut_slice().copy_from_slice(y);
                if g.next.iter().all(|v| v.is_finite()) {
                    std::mem::swap(&mut g.w, &mut g.next);
                } else {
                    g.theta.start_into(&g.y_prev, &mut g.w);
                }
                let at = 2 * g.modes;
                loads.copy_from_slice(&g.w.as_slice()[at..at + loads.len()]);
            }
        }
    }

    /// Its state into `undo` (for [`OnlineAlpha::undo`]).
    fn keep(&self, undo: &mut Undo) {
        undo.state.clear();
        undo.y_prev.clear();
        match self {
            Reference::Scalar(inv) => {
                undo.state.extend_from_slice(inv.state());
                let (y_prev, sample) = inv.history();
                undo.y_prev.push(y_prev);
                undo.sample = sample;
            }
            Reference::General(g) => {
                undo.state.extend_from_slice(g.w.as_slice());
                undo.y_prev.extend_from_slice(g.y_prev.as_slice());
            }
        }
    }

    /// Back to the state [`Reference::keep`] wrote.
    fn restore(&mut self, undo: &Undo) {
        match self {
            Reference::Scalar(inv) => inv.restore(&undo.state, undo.y_prev[0], undo.sample),
            Reference::General(g) => {
                g.w.as_mut_slice().copy_from_slice(&undo.state);
                g.y_prev.as_mut_slice().copy_from_slice(&undo.y_prev);
            }
        }
    }
}

/// What the last [`OnlineAlpha::push`] changed, so that [`OnlineAlpha::undo`] can take it
/// back (buffers sized at construction).
#[derive(Clone, Debug, Default)]
struct Undo {
    counters: [usize; 4],
    /// The ring entries the push overwrote: each gauge's strain, then each load's estimate.
    overwritten: Vec<f64>,
    state: Vec<f64>,
    y_prev: Vec<f64>,
    sample: Option<u64>,
}

/// The automatic choice of alpha while streaming (the FMU's `alphaAuto`): the rule of
/// [`choose_alpha`] (one gauge with the force) or [`choose_alpha_multi`] (any gauges and
/// loads: the sum over the loads of each one's predicted error relative to its power) on
/// the last [`ONLINE_WINDOW`] samples, re-evaluated every [`ONLINE_EVERY`] samples over
/// the fixed grid [`online_alpha`], without the batch rule's signal band. Everything is
/// precomputed for one sampling period, so [`OnlineAlpha::push`] allocates nothing.
/// With several gauges a grid point whose eq. (12) is unstable is no candidate.
#[derive(Clone, Debug)]
pub struct OnlineAlpha {
    tau: f64,
    /// The alpha = 1/2 estimate, whose spectrum estimates the loads'.
    reference: Reference,
    gauges: usize,
    loads: usize,
    /// Gauge noise variance [strain^2]; None to estimate it from the window.
    given_variance: Option<f64>,
    /// Rings of [`ONLINE_WINDOW`] samples, one after another: each gauge's strain, and
    /// each load's reference estimate.
    strain: Vec<f64>,
    force: Vec<f64>,
    head: usize,
    filled: usize,
    since: usize,
    chosen: usize,
    /// The grid points that are candidates (eq. (12) stable there).
    available: [bool; ONLINE_GRID],
    // Per bin k = 1..=ONLINE_SEG/2: the weight; per bin, load l and gauge i |H_1/2|_li^2;
    // per bin and load |H_1/2 G_d|_ll^2; per grid point, bin and load pair (l, j)
    // |H_alpha G_d - I|_lj^2; per grid point, bin, load l and gauge i |H_alpha|_li^2.
    weight: Vec<f64>,
    reference_gain: Vec<f64>,
    reference_fidelity: Vec<f64>,
    bias: Vec<f64>,
    amplification: Vec<f64>,
    window: Vec<f64>,
    buf: Vec<Complex<f64>>,
    power: Vec<f64>,
    scratch: Vec<f64>,
    /// Per gauge its noise variance, per load and bin its estimated power, per load its
    /// total and its risk: the choice's working space.
    variance: Vec<f64>,
    load_power: Vec<f64>,
    total: Vec<f64>,
    risk: Vec<f64>,
    estimate: Vec<f64>,
    undo: Undo,
}

/// The tables of one bin: the sampled plant G_d (p x m), eq. (12)'s response at alpha =
/// 1/2 and at each candidate grid point (m x p).
type BinResponses = (
    DMatrix<Complex<f64>>,
    DMatrix<Complex<f64>>,
    Vec<Option<DMatrix<Complex<f64>>>>,
);

impl OnlineAlpha {
    /// The online choice for the one-gauge `model` at sampling period tau \[s\], starting
    /// from the static equilibrium of strain y0 (as the inverter does) and from grid point
    /// `start`. `sigma` \[strain\] is the gauge noise, None to estimate it.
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
        let mut o = OnlineAlpha::empty(tau, Reference::Scalar(reference), 1, 1, &[y0], sigma);
        o.chosen = start.min(ONLINE_GRID - 1);
        let bins = ONLINE_SEG / 2;
        for k in 1..=bins {
            let w = 2.0 * std::f64::consts::PI * k as f64 / ONLINE_SEG as f64;
            let z = Complex::from_polar(1.0, w);
            let g = plant.frequency_response(z);
            let h = inverse_response(model, tau, 0.5, z);
            o.reference_gain.push(h.norm_sqr());
            o.reference_fidelity.push((h * g).norm_sqr());
            for i in 0..ONLINE_GRID {
                let ha = inverse_response(model, tau, online_alpha(i), z);
                o.bias[i * bins + k - 1] = (ha * g - 1.0).norm_sqr();
                o.amplification[i * bins + k - 1] = ha.norm_sqr();
            }
        }
        o.check_tables()?;
        Ok(o)
    }

    /// The online choice for any gauges and loads: `grid[k]` is eq. (12) on `model` at
    /// tau \[s\] and [`online_alpha`]`(k)`, None where it is unstable (no candidate). It
    /// starts from the static equilibrium of strains `y0`, at the available grid point
    /// nearest `start`. `sigma` \[strain\] is every gauge's noise, None to estimate each.
    /// Refused where no grid point is stable.
    pub fn general(
        model: &MultiModel,
        tau: f64,
        y0: &[f64],
        sigma: Option<f64>,
        start: usize,
        grid: &[Option<MultiTheta>],
    ) -> Result<OnlineAlpha> {
        let (p, m) = (model.outputs(), model.inputs());
        // The loads' spectra through the least stable alpha of the grid (1/2 where it is
        // stable), as in the batch choice.
        let Some(theta) = grid.iter().flatten().next().cloned() else {
            return Err(no_stable_alpha(tau));
        };
        let y_prev = DVector::from_column_slice(y0);
        let mut w = DVector::zeros(2 * model.modes() + m);
        theta.start_into(&y_prev, &mut w);
        let reference = Reference::General(GeneralReference {
            next: w.clone(),
            w,
            y_prev,
            modes: model.modes(),
            theta: theta.clone(),
        });
        let mut o = OnlineAlpha::empty(tau, reference, p, m, y0, sigma);
        let plants = sampled_channels(model, tau)?;
        let responses = |z: Complex<f64>| -> BinResponses {
            let g = DMatrix::from_fn(p, m, |i, j| plants[i][j].frequency_response(z));
            let h = theta.frequency_response(z);
            let ha = grid
                .iter()
                .map(|t| t.as_ref().map(|t| t.frequency_response(z)))
                .collect();
            (g, h, ha)
        };
        o.fill_general(&responses, grid.iter().map(|t| t.is_some()));
        o.chosen = o.nearest_available(start.min(ONLINE_GRID - 1));
        o.check_tables()?;
        Ok(o)
    }

    /// The chooser with its rings at y0 and its tables empty (one gauge) or zero.
    fn empty(
        tau: f64,
        reference: Reference,
        gauges: usize,
        loads: usize,
        y0: &[f64],
        sigma: Option<f64>,
    ) -> OnlineAlpha {
        let bins = ONLINE_SEG / 2;
        let mut undo = Undo {
            overwritten: vec![0.0; gauges + loads],
            ..Undo::default()
        };
        reference.keep(&mut undo);
        OnlineAlpha {
            tau,
            reference,
            gauges,
            loads,
            given_variance: sigma.map(|s| s * s),
            strain: y0
                .iter()
                .flat_map(|y| std::iter::repeat_n(*y, ONLINE_WINDOW))
                .collect(),
            force: vec![0.0; loads * ONLINE_WINDOW],
            head: 0,
            filled: 0,
            since: 0,
            chosen: 0,
            available: [true; ONLINE_GRID],
            weight: (1..=bins)
                .map(|k| if k == bins { 1.0 } else { 2.0 } / ONLINE_SEG as f64)
                .collect(),
            reference_gain: Vec::with_capacity(bins * loads * gauges),
            reference_fidelity: Vec::with_capacity(bins * loads),
            bias: vec![0.0; ONLINE_GRID * bins * loads * loads],
            amplification: vec![0.0; ONLINE_GRID * bins * loads * gauges],
            window: (0..ONLINE_SEG)
                .map(|t| {
                    0.5 - 0.5 * (2.0 * std::f64::consts::PI * t as f64 / ONLINE_SEG as f64).cos()
                })
                .collect(),
            buf: vec![Complex::new(0.0, 0.0); ONLINE_SEG],
            power: vec![0.0; bins + 1],
            scratch: vec![0.0; bins + 1],
            variance: vec![0.0; gauges],
            load_power: vec![0.0; loads * bins],
            total: vec![0.0; loads],
            risk: vec![0.0; loads],
            estimate: vec![0.0; loads],
            undo,
        }
    }

    /// The tables from each bin's responses (any gauges and loads).
    fn fill_general(
        &mut self,
        responses: &dyn Fn(Complex<f64>) -> BinResponses,
        available: impl Iterator<Item = bool>,
    ) {
        let (p, m, bins) = (self.gauges, self.loads, ONLINE_SEG / 2);
        for (a, on) in self.available.iter_mut().zip(available) {
            *a = on;
        }
        for k in 1..=bins {
            let w = 2.0 * std::f64::consts::PI * k as f64 / ONLINE_SEG as f64;
            let (g, h, ha) = responses(Complex::from_polar(1.0, w));
            let hg = &h * &g;
            for l in 0..m {
                self.reference_fidelity.push(hg[(l, l)].norm_sqr());
                for i in 0..p {
                    self.reference_gain.push(h[(l, i)].norm_sqr());
                }
            }
            for (i, ha) in ha.iter().enumerate() {
                let Some(ha) = ha else { continue };
                let e = ha * &g - DMatrix::<Complex<f64>>::identity(m, m);
                let at = i * bins + k - 1;
                for l in 0..m {
                    for j in 0..m {
                        self.bias[(at * m + l) * m + j] = e[(l, j)].norm_sqr();
                    }
                    for g in 0..p {
                        self.amplification[(at * m + l) * p + g] = ha[(l, g)].norm_sqr();
                    }
                }
            }
        }
    }

    /// Refuses tables that are not finite.
    fn check_tables(&self) -> Result<()> {
        let finite = self
            .bias
            .iter()
            .chain(&self.amplification)
            .chain(&self.reference_gain)
            .chain(&self.reference_fidelity)
            .all(|v| v.is_finite());
        if finite {
            Ok(())
        } else {
            Err(Error::Numerical(format!(
                "automatic alpha: the frequency responses at tau = {} s are not finite",
                self.tau
            )))
        }
    }

    /// The available grid point nearest `k`.
    fn nearest_available(&self, k: usize) -> usize {
        (0..ONLINE_GRID)
            .filter(|i| self.available[*i])
            .min_by_key(|i| i.abs_diff(k))
            .unwrap_or(k)
    }

    /// The sampling period the tables were built for \[s\].
    pub fn tau(&self) -> f64 {
        self.tau
    }

    /// The grid point in use.
    pub fn chosen(&self) -> usize {
        self.chosen
    }

    /// Consumes strain sample y (one per gauge); returns the grid point to use from this
    /// sample on. [`OnlineAlpha::undo`] takes it back.
    pub fn push(&mut self, y: &[f64]) -> usize {
        self.undo.counters = [self.head, self.filled, self.since, self.chosen];
        self.reference.keep(&mut self.undo);
        self.reference.push(y, &mut self.estimate);
        let (p, head) = (self.gauges, self.head);
        for (i, v) in y.iter().enumerate() {
            self.undo.overwritten[i] = self.strain[i * ONLINE_WINDOW + head];
            self.strain[i * ONLINE_WINDOW + head] = *v;
        }
        for (l, v) in self.estimate.iter().enumerate() {
            self.undo.overwritten[p + l] = self.force[l * ONLINE_WINDOW + head];
            self.force[l * ONLINE_WINDOW + head] = *v;
        }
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

    /// Takes back the last [`OnlineAlpha::push`] (once): the sample the stream could not
    /// take leaves the choice as it was.
    pub fn undo(&mut self) {
        [self.head, self.filled, self.since, self.chosen] = self.undo.counters;
        let (p, head) = (self.gauges, self.head);
        for i in 0..p {
            self.strain[i * ONLINE_WINDOW + head] = self.undo.overwritten[i];
        }
        for l in 0..self.loads {
            self.force[l * ONLINE_WINDOW + head] = self.undo.overwritten[p + l];
        }
        self.reference.restore(&self.undo);
    }

    /// Welch power of the last `filled` samples of ring `r` of `rings` (in time order)
    /// into `power`.
    fn welch_ring(&mut self, strain: bool, r: usize) -> usize {
        let n = self.filled;
        let first = (self.head + ONLINE_WINDOW - n) % ONLINE_WINDOW;
        let w2: f64 = self.window.iter().map(|w| w * w).sum();
        self.power.iter_mut().for_each(|p| *p = 0.0);
        let mut segments = 0;
        let mut start = 0;
        while start + ONLINE_SEG <= n {
            let rings = if strain { &self.strain } else { &self.force };
            let ring = &rings[r * ONLINE_WINDOW..(r + 1) * ONLINE_WINDOW];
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

    /// Gauge i's noise variance over the window: given, or as [`noise_level`] estimates it.
    fn variance_of(&mut self, gauge: usize) -> f64 {
        if let Some(v) = self.given_variance {
            return v;
        }
        let n = self.filled;
        let first = (self.head + ONLINE_WINDOW - n) % ONLINE_WINDOW;
        let ring = &self.strain[gauge * ONLINE_WINDOW..(gauge + 1) * ONLINE_WINDOW];
        let at = |t: usize| ring[(first + t) % ONLINE_WINDOW];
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
        self.welch_ring(true, gauge);
        let bins = ONLINE_SEG / 2;
        let upper = &mut self.scratch[..bins + 1 - bins / 2];
        upper.copy_from_slice(&self.power[bins / 2..]);
        let mid = upper.len() / 2;
        let (_, median, _) = upper.select_nth_unstable_by(mid, f64::total_cmp);
        quantisation.max(*median)
    }

    /// The grid point of least predicted error over the window, if the window allows one.
    fn choose(&mut self) -> Option<usize> {
        let (p, m, bins) = (self.gauges, self.loads, ONLINE_SEG / 2);
        for i in 0..p {
            let var = self.variance_of(i);
            if !(var.is_finite() && var > 0.0) {
                return None;
            }
            self.variance[i] = var;
        }
        // Each load's power per bin, less the propagated noise, through the reference.
        for l in 0..m {
            self.welch_ring(false, l);
            let mut total = 0.0;
            for k in 1..=bins {
                let gains = &self.reference_gain[((k - 1) * m + l) * p..][..p];
                let noise: f64 = gains.iter().zip(&self.variance).map(|(h, v)| v * h).sum();
                let power = self.power[k];
                let force = if power > SIGNAL_THRESHOLD * noise {
                    (power - noise) / self.reference_fidelity[(k - 1) * m + l]
                } else {
                    0.0
                };
                self.load_power[l * bins + k - 1] = force;
                total += self.weight[k - 1] * force;
            }
            self.total[l] = total;
        }
        let mut best = (f64::INFINITY, self.chosen);
        for i in (0..ONLINE_GRID).filter(|i| self.available[*i]) {
            self.risk.iter_mut().for_each(|r| *r = 0.0);
            for k in 1..=bins {
                let at = i * bins + k - 1;
                for l in 0..m {
                    let bias: f64 = (0..m)
                        .map(|j| {
                            self.bias[(at * m + l) * m + j] * self.load_power[j * bins + k - 1]
                        })
                        .sum();
                    let amplification = &self.amplification[(at * m + l) * p..][..p];
                    let noise: f64 = amplification
                        .iter()
                        .zip(&self.variance)
                        .map(|(a, v)| v * a)
                        .sum();
                    self.risk[l] += self.weight[k - 1] * (bias + noise);
                }
            }
            // One load: its error; several: each relative to the load's power.
            let risk = if m == 1 {
                self.risk[0]
            } else {
                self.risk
                    .iter()
                    .zip(&self.total)
                    .map(|(r, t)| if *t > 0.0 { r / t } else { *r })
                    .sum()
            };
            if risk < best.0 {
                best = (risk, i);
            }
        }
        best.0.is_finite().then_some(best.1)
    }
}

impl OnlineAlpha {
    /// The state as numbers (for the FMU's serialised state); tables are not included,
    /// [`OnlineAlpha::from_values`] (one gauge) or [`OnlineAlpha::from_values_general`]
    /// rebuilds them. Both begin with tau.
    pub fn to_values(&self) -> Vec<f64> {
        let mut v = vec![
            self.tau,
            self.given_variance.map_or(-1.0, f64::sqrt),
            self.head as f64,
            self.filled as f64,
            self.since as f64,
            self.chosen as f64,
        ];
        match &self.reference {
            Reference::Scalar(inv) => {
                let (keys, active, evict) = inv.cache_layout();
                v.push(keys.len() as f64);
                for (tau, alpha) in keys {
                    v.push(tau);
                    v.push(alpha);
                }
                v.push(active as f64);
                v.push(evict as f64);
                let (y_prev, sample) = inv.history();
                v.push(y_prev);
                v.push(sample.map_or(-1.0, |s| s as f64));
                v.push(inv.state().len() as f64);
                v.extend_from_slice(inv.state());
            }
            Reference::General(g) => {
                v.extend_from_slice(g.y_prev.as_slice());
                v.extend_from_slice(g.w.as_slice());
            }
        }
        v.extend_from_slice(&self.strain);
        v.extend_from_slice(&self.force);
        v
    }

    /// The counters of [`OnlineAlpha::to_values`] after tau: sigma, head, filled, since,
    /// chosen.
    fn counters_from(
        get: &mut impl FnMut() -> std::result::Result<f64, String>,
    ) -> std::result::Result<(Option<f64>, [usize; 4]), String> {
        let sigma = get()?;
        let head = count(get()?, ONLINE_WINDOW - 1)?;
        let filled = count(get()?, ONLINE_WINDOW)?;
        let since = count(get()?, ONLINE_WINDOW)?;
        let chosen = count(get()?, ONLINE_GRID - 1)?;
        Ok((
            (sigma >= 0.0).then_some(sigma),
            [head, filled, since, chosen],
        ))
    }

    /// The rings and counters from `get`, into a chooser rebuilt with its tables.
    fn rings_from(
        &mut self,
        counters: [usize; 4],
        get: &mut impl FnMut() -> std::result::Result<f64, String>,
    ) -> std::result::Result<(), String> {
        for v in self.strain.iter_mut().chain(self.force.iter_mut()) {
            *v = get()?;
        }
        [self.head, self.filled, self.since, self.chosen] = counters;
        self.reference.keep(&mut self.undo);
        Ok(())
    }

    /// Rebuilds a one-gauge chooser from [`OnlineAlpha::to_values`], taking its numbers
    /// from `get`.
    pub fn from_values(
        model: &ModalModel,
        mut get: impl FnMut() -> std::result::Result<f64, String>,
    ) -> std::result::Result<OnlineAlpha, String> {
        let tau = get()?;
        let (sigma, counters) = OnlineAlpha::counters_from(&mut get)?;
        let mut o =
            OnlineAlpha::new(model, tau, 0.0, sigma, counters[3]).map_err(|e| e.to_string())?;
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
        o.reference = Reference::Scalar(reference);
        o.rings_from(counters, &mut get)?;
        Ok(o)
    }

    /// Rebuilds a chooser for any gauges and loads from [`OnlineAlpha::to_values`] after
    /// its tau (read by the caller, who built `grid` at it: see [`OnlineAlpha::general`]).
    pub fn from_values_general(
        model: &MultiModel,
        tau: f64,
        grid: &[Option<MultiTheta>],
        mut get: impl FnMut() -> std::result::Result<f64, String>,
    ) -> std::result::Result<OnlineAlpha, String> {
        let (sigma, counters) = OnlineAlpha::counters_from(&mut get)?;
        let p = model.outputs();
        let y0 = vec![0.0; p];
        let mut o = OnlineAlpha::general(model, tau, &y0, sigma, counters[3], grid)
            .map_err(|e| e.to_string())?;
        if !o.available[counters[3]] {
            return Err("the chosen alpha is not stable at this sampling period".into());
        }
        if let Reference::General(g) = &mut o.reference {
            for v in g.y_prev.iter_mut().chain(g.w.iter_mut()) {
                *v = get()?;
            }
        }
        o.rings_from(counters, &mut get)?;
        Ok(o)
    }
}

/// The refusal of the automatic alpha where no alpha of its grid gives a stable eq. (12).
fn no_stable_alpha(tau: f64) -> Error {
    Error::Refused(format!(
        "no alpha of the automatic choice's grid gives a stable eq. (12) for these gauges at \
         tau = {tau} s; move the gauges (dynfts design), or run the Kalman filter"
    ))
}

/// A count read from a saved state, at most `max`.
fn count(v: f64, max: usize) -> std::result::Result<usize, String> {
    if v.is_finite() && v >= 0.0 && v <= max as f64 && v.fract() == 0.0 {
        Ok(v as usize)
    } else {
        Err(format!("count {v} out of range"))
    }
}
