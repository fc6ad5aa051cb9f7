//! `identify --model modal`: an experimental modal model fitted to a hammer record, the
//! form test engineers use when the beam is not ideal (a compliant clamp, a tip mass).
//!
//! Each mode k has a natural frequency f_k, a damping ratio zeta_k and a static gain g_k
//! at the gauge; D is the static strain of the modes not fitted (see
//! [`crate::model::experimental`]). The predicted strain is
//! `sum_k g_k u_k + D F + a + b j`, with u_k the exactly (first-order-hold) sampled
//! response of a unit-static-gain mode to the measured force and `a + b j` the record's
//! offset and drift. Given (f, zeta) the rest is linear, so it is solved by least squares
//! inside the residual (variable projection, Golub and Pereyra), and Levenberg-Marquardt
//! runs on `(ln f_k, logit zeta_k)` only. The start: the N most prominent peaks of the
//! strain's spectrum (located between bins), zeta = 1 %, each refined by a grid search of
//! the projected residual in turn.

use super::{check_record, data_error, detrended, lm, logistic, logit, peak_shift};
use crate::error::{Error, Result};
use crate::model::sampled::{Hold, Plant};
use crate::model::{ExperimentalModes, GaugeModes, ModalModel};
use crate::spectrum::{segment_length, welch};
use crate::validate::{Bound, check_count};
use nalgebra::{DMatrix, DVector};

/// Most modes an experimental fit takes.
pub const MAX_FIT_MODES: usize = 12;
/// The prominence above which a spectral peak counts as a resonance [ln power]: 6 dB.
const PROMINENCE: f64 = 1.386_294_361_119_890_6;
/// Starting damping ratio.
const START_RATIO: f64 = 0.01;

/// The result of [`identify_modal`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ModalFit {
    /// The fitted model.
    pub modes: ExperimentalModes,
    /// Standard errors of the natural frequencies \[Hz\].
    pub frequency_errors_hz: Vec<f64>,
    /// Standard errors of the damping ratios \[1\].
    pub damping_ratio_errors: Vec<f64>,
    /// Standard errors of the static gains [strain/N] (given f and zeta).
    pub static_gain_errors: Vec<f64>,
    /// Where the fit started \[Hz\].
    pub start_frequencies_hz: Vec<f64>,
    /// `||y - y_pred|| / ||y||`, both less their line \[1\].
    pub normalised_rms: f64,
    /// RMS of the strain residual \[strain\].
    pub residual_rms: f64,
    /// Levenberg-Marquardt iterations taken.
    pub iterations: usize,
    /// The strain offset at the first sample \[strain\] and drift [strain/s].
    pub strain_offset: f64,
    /// See `strain_offset`.
    pub strain_drift: f64,
    /// The predicted strain, offset and drift included \[strain\].
    #[serde(skip)]
    pub predicted: Vec<f64>,
    /// Gauges 2 to p of a fit of several gauges (the figures above are gauge 1's).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub further_gauges: Vec<ModalGaugeFit>,
}

/// One more gauge's figures in a [`ModalFit`] of several gauges.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ModalGaugeFit {
    /// Standard errors of its static gains [strain/N] (given f and zeta).
    pub static_gain_errors: Vec<f64>,
    /// `||y - y_pred|| / ||y||` at this gauge, both less their line \[1\].
    pub normalised_rms: f64,
    /// RMS of its strain residual \[strain\].
    pub residual_rms: f64,
    /// Its strain offset \[strain\] and drift [strain/s].
    pub strain_offset: f64,
    /// See `strain_offset`.
    pub strain_drift: f64,
    /// Its predicted strain \[strain\].
    #[serde(skip)]
    pub predicted: Vec<f64>,
}

/// The sampled response of one unit-static-gain mode to `force`.
fn mode_response(f_hz: f64, zeta: f64, tau: f64, force: &[f64]) -> Option<Vec<f64>> {
    let one = ExperimentalModes {
        natural_frequency_hz: vec![f_hz],
        damping_ratio: vec![zeta],
        static_gain: vec![1.0],
        static_residual: 0.0,
        further_gauges: Vec::new(),
        moment: None,
    };
    let model = ModalModel::from_modes(&one, 1.0, 1).ok()?;
    let y = Plant::new(&model, tau, Hold::First).ok()?.simulate(force);
    y.iter().all(|v| v.is_finite()).then_some(y)
}

/// The regressors at (f, zeta): the modes' responses, the force, 1 and j, each column
/// scaled to unit norm (returned scales).
fn regressors(
    f_hz: &[f64],
    zeta: &[f64],
    tau: f64,
    force: &[f64],
) -> Option<(DMatrix<f64>, Vec<f64>)> {
    let n = force.len();
    let m = f_hz.len();
    let mut phi = DMatrix::zeros(n, m + 3);
    for k in 0..m {
        let u = mode_response(f_hz[k], zeta[k], tau, force)?;
        phi.set_column(k, &DVector::from_vec(u));
    }
    phi.set_column(m, &DVector::from_column_slice(force));
    phi.column_mut(m + 1).fill(1.0);
    for j in 0..n {
        phi[(j, m + 2)] = j as f64 / n as f64;
    }
    let mut scales = Vec::with_capacity(m + 3);
    for mut c in phi.column_iter_mut() {
        let s = c.norm();
        let s = if s > 0.0 { s } else { 1.0 };
        c /= s;
        scales.push(s);
    }
    Some((phi, scales))
}

/// Least squares of `strain` on the regressors: the coefficients (unscaled) and the
/// residual, or None when rank-deficient or non-finite.
fn project(
    phi: &DMatrix<f64>,
    scales: &[f64],
    strain: &DVector<f64>,
) -> Option<(Vec<f64>, DVector<f64>)> {
    let svd = phi.clone().svd(true, true);
    let smax = svd.singular_values.max();
    if smax.is_nan() || smax <= 0.0 || svd.singular_values.min() < 1e-10 * smax {
        return None;
    }
    let beta = svd.solve(strain, 0.0).ok()?;
    let r = strain - phi * &beta;
    let coef = beta.iter().zip(scales).map(|(b, s)| b / s).collect();
    r.iter().all(|v| v.is_finite()).then_some((coef, r))
}

/// [`project`] of every gauge's strain on the same regressors (one SVD).
fn project_gauges(
    phi: &DMatrix<f64>,
    scales: &[f64],
    strains: &[DVector<f64>],
) -> Option<Vec<(Vec<f64>, DVector<f64>)>> {
    if strains.len() == 1 {
        return Some(vec![project(phi, scales, &strains[0])?]);
    }
    let svd = phi.clone().svd(true, true);
    let smax = svd.singular_values.max();
    if smax.is_nan() || smax <= 0.0 || svd.singular_values.min() < 1e-10 * smax {
        return None;
    }
    strains
        .iter()
        .map(|y| {
            let beta = svd.solve(y, 0.0).ok()?;
            let r = y - phi * &beta;
            let coef = beta.iter().zip(scales).map(|(b, s)| b / s).collect();
            r.iter().all(|v| v.is_finite()).then_some((coef, r))
        })
        .collect()
}

/// The N resonances of the strain's spectrum to fit \[Hz\], in increasing frequency (see
/// the selection rule inside).
pub fn spectral_peaks(tau: f64, strain: &[f64], modes: usize) -> Result<Vec<f64>> {
    let spec = welch(
        &detrended(strain.iter().copied()),
        segment_length(strain.len()),
    );
    let p: Vec<f64> = spec.power.iter().map(|v| v.max(1e-300).ln()).collect();
    let mut peaks: Vec<(f64, usize)> = Vec::new();
    for k in 2..p.len() - 1 {
        if p[k] > p[k - 1] && p[k] >= p[k + 1] {
            // Prominence: the height above the higher of the two lowest points between
            // this peak and the next higher one on either side.
            let side = |range: &mut dyn Iterator<Item = usize>| {
                let mut low = p[k];
                for j in range {
                    if p[j] > p[k] {
                        return low;
                    }
                    low = low.min(p[j]);
                }
                low
            };
            let left = side(&mut (1..k).rev());
            let right = side(&mut (k + 1..p.len()));
            peaks.push((p[k] - left.max(right), k));
        }
    }
    if peaks.len() < modes {
        return Err(data_error(format!(
            "the strain's spectrum shows {} resonances, {modes} modes asked for; fit fewer \
             modes (--modes) or record longer",
            peaks.len()
        )));
    }
    // The lowest N of the resonances that stand 6 dB above their surroundings (a mode
    // near a curvature node of the gauge is weak but it is the mode to fit, an alias of
    // a higher mode is not), topped up by the most prominent of the rest.
    peaks.sort_by(|a, b| b.0.total_cmp(&a.0));
    let significant = peaks.iter().filter(|p| p.0 >= PROMINENCE).count();
    let mut chosen: Vec<(f64, usize)> = peaks[..significant].to_vec();
    chosen.sort_by_key(|p| p.1);
    chosen.truncate(modes);
    chosen.extend(peaks[significant..].iter().take(modes - chosen.len()));
    let mut f: Vec<f64> = chosen
        .iter()
        .map(|(_, k)| (*k as f64 + peak_shift(&spec.power, *k)) / (spec.seg as f64 * tau))
        .collect();
    f.sort_by(f64::total_cmp);
    Ok(f)
}

/// Fits an N-mode experimental modal model (module docs) to a record sampled at tau \[s\];
/// `start_hz` replaces the spectral start's frequencies.
pub fn identify_modal(
    tau: f64,
    force: &[f64],
    strain: &[f64],
    modes: usize,
    start_hz: Option<&[f64]>,
) -> Result<ModalFit> {
    identify_modal_gauges(tau, force, &[strain], modes, start_hz)
}

/// [`identify_modal`] of several gauges' strains under one force: the modes (f, zeta)
/// are shared, each gauge has its own static gains, residual, offset and drift. Each
/// gauge's residual counts relative to its own strain's size (one gauge: as is); the
/// spectral start is gauge 1's.
pub fn identify_modal_gauges(
    tau: f64,
    force: &[f64],
    strains: &[&[f64]],
    modes: usize,
    start_hz: Option<&[f64]>,
) -> Result<ModalFit> {
    check_count("modes", modes as i64, 1, MAX_FIT_MODES)?;
    check_count(
        "gauges",
        strains.len() as i64,
        1,
        crate::model::multi::MAX_GAUGES,
    )?;
    for strain in strains {
        check_record(tau, force, strain)?;
    }
    let strain = strains[0];
    let nyquist = 0.5 / tau;
    let start: Vec<f64> = match start_hz {
        Some(f) => {
            if f.len() != modes {
                return Err(Error::InvalidParameter {
                    name: "start frequencies".into(),
                    value: format!("{} values", f.len()),
                    valid: format!("one per mode ({modes})"),
                });
            }
            for (k, v) in f.iter().enumerate() {
                Bound::open(0.0, nyquist).check(&format!("start frequency {}", k + 1), *v, "Hz")?;
            }
            let mut f = f.to_vec();
            f.sort_by(f64::total_cmp);
            f
        }
        None => spectral_peaks(tau, strain, modes)?,
    };
    let ys: Vec<DVector<f64>> = strains
        .iter()
        .map(|y| DVector::from_column_slice(y))
        .collect();
    let weights = gauge_weights(strains);
    let stacked = |f: &[f64], z: &[f64]| -> Option<DVector<f64>> {
        let (phi, scales) = regressors(f, z, tau, force)?;
        let fits = project_gauges(&phi, &scales, &ys)?;
        if fits.len() == 1 {
            return fits.into_iter().next().map(|(_, r)| r);
        }
        let n = force.len();
        Some(DVector::from_fn(n * fits.len(), |i, _| {
            weights[i / n] * fits[i / n].1[i % n]
        }))
    };
    let cost = |f: &[f64], z: &[f64]| -> Option<f64> { Some(stacked(f, z)?.norm_squared()) };
    // Refine each mode in turn: frequency on a grid of +/- 3 % in 0.1 % steps, then the
    // ratio on a log grid from 0.05 % to 10 %.
    let (mut f, mut z) = (start.clone(), vec![START_RATIO; modes]);
    for _pass in 0..2 {
        for k in 0..modes {
            let mut best = (cost(&f, &z).unwrap_or(f64::INFINITY), f[k]);
            let centre = f[k];
            for i in -30..=30 {
                let mut trial = f.clone();
                trial[k] = centre * (1.0 + 0.001 * i as f64);
                if trial[k] >= nyquist {
                    continue;
                }
                if let Some(c) = cost(&trial, &z).filter(|c| *c < best.0) {
                    best = (c, trial[k]);
                }
            }
            f[k] = best.1;
            let mut best = (cost(&f, &z).unwrap_or(f64::INFINITY), z[k]);
            for i in 0..=23 {
                let mut trial = z.clone();
                trial[k] = 5e-4 * 10f64.powf(i as f64 / 10.0);
                if let Some(c) = cost(&f, &trial).filter(|c| *c < best.0) {
                    best = (c, trial[k]);
                }
            }
            z[k] = best.1;
        }
    }
    let unpack = |v: &DVector<f64>| -> (Vec<f64>, Vec<f64>) {
        (
            (0..modes).map(|k| v[k].exp()).collect(),
            (0..modes).map(|k| logistic(v[modes + k])).collect(),
        )
    };
    let residual = |v: &DVector<f64>| -> Option<DVector<f64>> {
        let (f, z) = unpack(v);
        if f.iter().any(|f| *f >= nyquist) || z.iter().any(|z| *z >= 1.0) {
            return None;
        }
        stacked(&f, &z)
    };
    let p0 = DVector::from_iterator(
        2 * modes,
        f.iter().map(|f| f.ln()).chain(z.iter().map(|z| logit(*z))),
    );
    let describe = |v: &DVector<f64>| {
        let (f, z) = unpack(v);
        format!("f = {f:?} Hz, zeta = {z:?}")
    };
    let min = lm::minimise(&residual, p0, &describe)?;
    finish(tau, force, strains, start, &min, unpack(&min.p))
}

/// Each gauge's weight in the stacked residual: one for a single gauge, else the inverse
/// of its detrended strain's norm (gauges of different sensitivity count alike).
fn gauge_weights(strains: &[&[f64]]) -> Vec<f64> {
    if strains.len() == 1 {
        return vec![1.0];
    }
    strains
        .iter()
        .map(|y| {
            let norm = detrended(y.iter().copied())
                .iter()
                .map(|v| v * v)
                .sum::<f64>()
                .sqrt();
            if norm > 0.0 { 1.0 / norm } else { 1.0 }
        })
        .collect()
}

/// The fit at the minimum: the linear coefficients, the errors and the scores.
fn finish(
    tau: f64,
    force: &[f64],
    strains: &[&[f64]],
    start: Vec<f64>,
    min: &lm::Minimum,
    (f, z): (Vec<f64>, Vec<f64>),
) -> Result<ModalFit> {
    let modes = f.len();
    let (n, p) = (force.len(), strains.len());
    let ys: Vec<DVector<f64>> = strains
        .iter()
        .map(|y| DVector::from_column_slice(y))
        .collect();
    let (phi, scales) = regressors(&f, &z, tau, force)
        .ok_or_else(|| Error::Numerical("non-finite model at the fit".into()))?;
    let fits = project_gauges(&phi, &scales, &ys).ok_or_else(|| {
        Error::Numerical(
            "the modes cannot be told apart at the fit (the regressors are rank-deficient): \
             two fitted modes coincide or one is not excited; fit fewer modes"
                .into(),
        )
    })?;
    let dof = (p * n).saturating_sub(2 * modes + p * (modes + 3)).max(1) as f64;
    let s2 = min.cost / dof;
    let cov = min.jtj.clone().try_inverse().ok_or_else(|| {
        Error::Numerical(
            "the modal parameters are not identifiable from this record (singular normal \
             equations): a fitted mode is not excited or two coincide; fit fewer modes"
                .into(),
        )
    })? * s2;
    let normal = (phi.transpose() * &phi)
        .try_inverse()
        .unwrap_or_else(|| DMatrix::zeros(modes + 3, modes + 3));
    let se = |i: usize| cov[(i, i)].max(0.0).sqrt();
    let gauge_fits: Vec<ModalGaugeFit> = fits
        .iter()
        .zip(strains)
        .map(|((coef, r), strain)| {
            // One gauge: the residual variance of the whole fit; several: each gauge's own.
            let s2_gauge = if p == 1 {
                s2
            } else {
                r.norm_squared() / n.saturating_sub(3 * modes + 3).max(1) as f64
            };
            let gtg = normal.clone() * s2_gauge;
            let norm_y = detrended(strain.iter().copied())
                .iter()
                .map(|v| v * v)
                .sum::<f64>()
                .sqrt();
            ModalGaugeFit {
                static_gain_errors: (0..modes)
                    .map(|k| gtg[(k, k)].max(0.0).sqrt() / scales[k])
                    .collect(),
                normalised_rms: r.norm() / norm_y,
                residual_rms: (r.norm_squared() / n as f64).sqrt(),
                strain_offset: coef[modes + 1],
                strain_drift: coef[modes + 2] / (n as f64 * tau),
                predicted: strain.iter().zip(r.iter()).map(|(m, e)| m - e).collect(),
            }
        })
        .collect();
    let model = ExperimentalModes {
        natural_frequency_hz: f.clone(),
        damping_ratio: z.clone(),
        static_gain: fits[0].0[..modes].to_vec(),
        static_residual: fits[0].0[modes],
        further_gauges: fits[1..]
            .iter()
            .map(|(coef, _)| GaugeModes {
                static_gain: coef[..modes].to_vec(),
                static_residual: coef[modes],
            })
            .collect(),
        moment: None,
    };
    model.validate("fitted modal model")?;
    let mut gauge_fits = gauge_fits.into_iter();
    let first = gauge_fits.next().expect("at least one gauge");
    Ok(ModalFit {
        frequency_errors_hz: (0..modes).map(|k| f[k] * se(k)).collect(),
        damping_ratio_errors: (0..modes)
            .map(|k| z[k] * (1.0 - z[k]) * se(modes + k))
            .collect(),
        static_gain_errors: first.static_gain_errors,
        modes: model,
        start_frequencies_hz: start,
        normalised_rms: first.normalised_rms,
        residual_rms: first.residual_rms,
        iterations: min.iterations,
        strain_offset: first.strain_offset,
        strain_drift: first.strain_drift,
        predicted: first.predicted,
        further_gauges: gauge_fits.collect(),
    })
}
