//! Identification of the beam from a hammer test: given what is measured directly (L, m
//! and h, as in the seed's experiment), fit the bending stiffness EI, the damping xi and
//! the gauge factor c by output-error least squares.
//!
//! The predicted strain is the exactly (first-order-hold) sampled N-mode model driven by
//! the measured force, from the static equilibrium at the first sample. Levenberg-Marquardt
//! runs on `p = (ln EI, ln xi, ln c)`, which keeps every parameter positive and makes the
//! steps relative; the Jacobian is by central differences. Standard errors come from
//! `s^2 (J^T J)^-1` with `s^2 = RSS / (n - 3)`: they assume white residuals, so with
//! model mismatch (truncated modes) they are a lower bound on the true uncertainty.

use crate::beam::{Beam, beta_l};
use crate::error::{Error, Result};
use crate::model::sampled::{Hold, Plant};
use crate::model::{MAX_MODES, ModalModel};
use crate::spectrum::{segment_length, welch};
use crate::validate::{Bound, check_count};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Fewest samples `identify` accepts.
pub const MIN_SAMPLES: usize = 256;
/// Most Levenberg-Marquardt iterations.
pub const MAX_ITERATIONS: usize = 200;
/// Consecutive samples at a record's extreme value that count as clipping.
pub const CLIP_RUN: usize = 3;

/// What is measured directly.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Known {
    /// Length L [m].
    pub length: f64,
    /// Mass per unit length m [kg/m].
    pub mass_per_length: f64,
    /// Gauge position h [m].
    pub gauge_position: f64,
    /// Modes N of the fitted model.
    pub modes: usize,
}

/// The fitted parameters (or a starting guess).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Parameters {
    /// Bending stiffness EI [N m^2].
    pub ei: f64,
    /// Structural damping xi [N m^2 s].
    pub damping: f64,
    /// Gauge distance from the neutral axis c [m].
    pub strain_per_curvature: f64,
}

/// The result of [`identify`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Fit {
    /// The estimates.
    pub parameters: Parameters,
    /// Their standard errors (same units).
    pub standard_errors: Parameters,
    /// Correlation of the estimates (EI, xi, c).
    pub correlation: [[f64; 3]; 3],
    /// Where the fit started.
    pub start: Parameters,
    /// `||y - y_pred|| / ||y||` [1] (the seed's Fig. 9).
    pub normalised_rms: f64,
    /// RMS of the strain residual [strain].
    pub residual_rms: f64,
    /// Levenberg-Marquardt iterations taken.
    pub iterations: usize,
    /// The predicted strain at the estimates, one per sample, offset included [strain].
    #[serde(skip)]
    pub predicted: Vec<f64>,
    /// The strain offset [strain] and drift [strain/s] the fit leaves to the record (at
    /// the first sample; force offsets appear here through the static gain).
    pub strain_offset: f64,
    /// See `strain_offset`.
    pub strain_drift: f64,
}

impl Fit {
    /// The fitted beam with the known L and m.
    pub fn beam(&self, known: &Known) -> Beam {
        Beam {
            length: known.length,
            ei: self.parameters.ei,
            mass_per_length: known.mass_per_length,
            damping: self.parameters.damping,
        }
    }
    /// The fitted `modes`-mode model at the known gauge position, with the fitted c.
    pub fn model(&self, known: &Known, modes: usize) -> Result<ModalModel> {
        ModalModel::new(
            &self.beam(known),
            known.gauge_position,
            self.parameters.strain_per_curvature,
            modes,
        )
    }
}

fn data_error(message: String) -> Error {
    Error::Data {
        source: "hammer record".into(),
        line: 0,
        message,
    }
}

/// The longest run of samples exactly at the record's maximum or minimum, with that value:
/// a saturated A/D or amplifier holds its limit for several samples.
pub fn clipping(x: &[f64]) -> Option<(usize, f64)> {
    let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
    // A flat baseline (zero or an offset) is where the record rests, not a limit it hit.
    let baseline = median(x);
    let mut worst: Option<(usize, f64)> = None;
    for limit in [hi, lo] {
        if limit == 0.0 || limit == baseline {
            continue;
        }
        let mut run = 0;
        for v in x {
            run = if *v == limit { run + 1 } else { 0 };
            if run >= CLIP_RUN && worst.is_none_or(|(r, _)| run > r) {
                worst = Some((run, limit));
            }
        }
    }
    worst
}

fn median(x: &[f64]) -> f64 {
    let mut v: Vec<f64> = x.iter().copied().filter(|v| v.is_finite()).collect();
    if v.is_empty() {
        return 0.0;
    }
    let mid = v.len() / 2;
    *v.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// The least-squares line `a + b j` through `x` (j the sample index): the offset and the
/// drift per sample that the fit leaves to the record (an un-zeroed gauge, a force
/// channel's offset, which the linear model turns into a strain offset, a slow drift).
fn trend(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    if x.len() < 2 {
        return (x.first().copied().unwrap_or(0.0), 0.0);
    }
    let jm = (n - 1.0) / 2.0;
    let xm = x.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (j, v) in x.iter().enumerate() {
        let dj = j as f64 - jm;
        sxy += dj * (v - xm);
        sxx += dj * dj;
    }
    let b = sxy / sxx;
    (xm - b * jm, b)
}

/// `x` less its least-squares line.
fn detrended(x: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = x.collect();
    let (a, b) = trend(&v);
    for (j, x) in v.iter_mut().enumerate() {
        *x -= a + b * j as f64;
    }
    v
}

/// Checks a record before fitting: length, finiteness, excitation and clipping.
pub fn check_record(tau: f64, force: &[f64], strain: &[f64]) -> Result<()> {
    Bound::POSITIVE.check("tau", tau, "s")?;
    if force.len() != strain.len() {
        return Err(data_error(format!(
            "{} force samples but {} strain samples",
            force.len(),
            strain.len()
        )));
    }
    if force.len() < MIN_SAMPLES {
        return Err(data_error(format!(
            "the record is too short to identify the beam: {} samples, at least {MIN_SAMPLES} \
             needed (record several impacts and the ringing after each)",
            force.len()
        )));
    }
    for (name, x) in [("force", force), ("strain", strain)] {
        if let Some(j) = x.iter().position(|v| !v.is_finite()) {
            return Err(data_error(format!("{name} sample {j} is {}", x[j])));
        }
    }
    let spread = |x: &[f64]| {
        let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
        hi - lo
    };
    if spread(force) == 0.0 {
        return Err(data_error(
            "no excitation: the force is constant over the whole record; strike the beam \
             during the recording"
                .into(),
        ));
    }
    if spread(strain) == 0.0 {
        return Err(data_error(
            "no response: the strain is constant over the whole record; check the gauge \
             and its amplifier"
                .into(),
        ));
    }
    for (name, x, fix) in [
        (
            "force",
            force,
            "strike more softly or raise the hammer channel's range",
        ),
        (
            "strain",
            strain,
            "lower the gauge amplifier's gain or raise the A/D range",
        ),
    ] {
        if let Some((run, limit)) = clipping(x) {
            return Err(data_error(format!(
                "the {name} is clipped: {run} consecutive samples sit at its limit {limit:e}; \
                 a clipped record cannot be fitted ({fix})"
            )));
        }
    }
    Ok(())
}

/// The predicted strain of the N-mode model with parameters `p` driven by `force`.
pub fn predict(known: &Known, p: &Parameters, tau: f64, force: &[f64]) -> Result<Vec<f64>> {
    let beam = Beam {
        length: known.length,
        ei: p.ei,
        mass_per_length: known.mass_per_length,
        damping: p.damping,
    };
    let model = ModalModel::new(
        &beam,
        known.gauge_position,
        p.strain_per_curvature,
        known.modes,
    )?;
    Ok(Plant::new(&model, tau, Hold::First)?.simulate(force))
}

/// A start when none is given: EI from the strain's strongest resonance taken as mode 1
/// (`omega_1 = (beta_1 L)^2 / L^2 sqrt(EI / m)`, the peak located between bins),
/// zeta_1 = 1 %, and c by linear least squares at those two.
pub fn default_start(known: &Known, tau: f64, force: &[f64], strain: &[f64]) -> Result<Parameters> {
    complete_start(known, tau, force, strain, None, None, None)
}

/// A start from what is given, the rest as [`default_start`] makes it but at the given
/// values: EI [N m^2] (else from the strongest resonance), xi [N m^2 s] (else 1 % on mode 1
/// at that EI) and c [m] (else the least-squares gain at that EI and xi). Nothing is
/// estimated that is given.
pub fn complete_start(
    known: &Known,
    tau: f64,
    force: &[f64],
    strain: &[f64],
    ei: Option<f64>,
    damping: Option<f64>,
    strain_per_curvature: Option<f64>,
) -> Result<Parameters> {
    let b1 = beta_l(1) / known.length;
    let ei = match ei {
        Some(ei) => ei,
        None => {
            // The strongest resonance of the strain less its line (a drift or offset
            // would put power at zero frequency), its frequency refined between bins by
            // a parabola through the log power (a resonance's peak is near-Gaussian
            // under the Hann window).
            let spec = welch(
                &detrended(strain.iter().copied()),
                segment_length(strain.len()),
            );
            let (k, _) = spec.power.iter().enumerate().skip(1).fold(
                (1, f64::NEG_INFINITY),
                |best, (k, p)| {
                    if *p > best.1 { (k, *p) } else { best }
                },
            );
            let shift = match (spec.power.get(k - 1), spec.power.get(k + 1)) {
                (Some(&lo), Some(&hi)) if lo > 0.0 && hi > 0.0 && k > 1 => {
                    let (a, b, c) = (lo.ln(), spec.power[k].ln(), hi.ln());
                    let curvature = a - 2.0 * b + c;
                    if curvature < 0.0 {
                        (0.5 * (a - c) / curvature).clamp(-0.5, 0.5)
                    } else {
                        0.0
                    }
                }
                _ => 0.0,
            };
            let omega1 = spec.omega(1) * (k as f64 + shift) / tau;
            known.mass_per_length * (omega1 / (b1 * b1)).powi(2)
        }
    };
    let omega1 = b1 * b1 * (ei / known.mass_per_length).sqrt();
    let damping = damping.unwrap_or(0.01 * ei / omega1);
    if let Some(c) = strain_per_curvature {
        return Ok(Parameters {
            ei,
            damping,
            strain_per_curvature: c,
        });
    }
    let unit = Parameters {
        ei,
        damping,
        strain_per_curvature: 1.0,
    };
    // Least squares less offsets and drift, as the fit does.
    let y1 = detrended(predict(known, &unit, tau, force)?.into_iter());
    let y = detrended(strain.iter().copied());
    let num: f64 = y1.iter().zip(&y).map(|(a, b)| a * b).sum();
    let den: f64 = y1.iter().map(|a| a * a).sum();
    let c = num / den;
    if !(c > 0.0 && c.is_finite()) {
        return Err(Error::Refused(format!(
            "the strain does not follow the force with a positive gain (least-squares gain \
             {c:e} at the starting EI = {ei:e} N m^2); if the gauge is on the compressed \
             side, negate the strain column, else give a start (--start-ei, \
             --start-strain-per-curvature)"
        )));
    }
    Ok(Parameters {
        strain_per_curvature: c,
        ..unit
    })
}

fn to_log(p: &Parameters) -> Vector3<f64> {
    Vector3::new(p.ei.ln(), p.damping.ln(), p.strain_per_curvature.ln())
}

fn from_log(v: &Vector3<f64>) -> Parameters {
    Parameters {
        ei: v[0].exp(),
        damping: v[1].exp(),
        strain_per_curvature: v[2].exp(),
    }
}

/// Why the normal equations at the end of a fit are singular: a wrong minimum when the
/// fit does not explain the strain (normalised RMS above 0.2), else a record without
/// the information.
fn singular_fit(normalised_rms: f64, q: &Parameters) -> Error {
    if normalised_rms > 0.2 {
        Error::Numerical(format!(
            "the fit did not converge to the beam: it ended at EI = {:.4e} N m^2, xi = \
             {:.3e} N m^2 s, c = {:.3e} m with a normalised RMS of {normalised_rms:.3}, \
             where the parameters cannot be told apart. A start off by a mode does this: \
             start nearer the beam's values or omit the --start-* flags",
            q.ei, q.damping, q.strain_per_curvature
        ))
    } else {
        Error::Numerical(
            "the parameters are not identifiable from this record (singular normal \
             equations): the record does not excite the beam's modes"
                .into(),
        )
    }
}

/// Fits EI, xi and c (module docs) to the record, from `start` or [`default_start`].
pub fn identify(
    known: &Known,
    tau: f64,
    force: &[f64],
    strain: &[f64],
    start: Option<Parameters>,
) -> Result<Fit> {
    check_count("modes", known.modes as i64, 1, MAX_MODES)?;
    Bound::POSITIVE.check("length", known.length, "m")?;
    Bound::POSITIVE.check("mass per length", known.mass_per_length, "kg/m")?;
    Bound::open(0.0, known.length).check("gauge position", known.gauge_position, "m")?;
    check_record(tau, force, strain)?;
    let start = match start {
        Some(s) => {
            Bound::POSITIVE.check("start EI", s.ei, "N m^2")?;
            Bound::POSITIVE.check("start damping", s.damping, "N m^2 s")?;
            Bound::POSITIVE.check("start c", s.strain_per_curvature, "m")?;
            s
        }
        None => default_start(known, tau, force, strain)?,
    };
    let n = strain.len();
    // Offsets and a linear drift are no part of the beam: residuals are taken less their
    // least-squares line, and the strain's size without its own.
    let norm_y = detrended(strain.iter().copied())
        .iter()
        .map(|v| v * v)
        .sum::<f64>()
        .sqrt();
    let residual = |v: &Vector3<f64>| -> Option<DVector<f64>> {
        let y = predict(known, &from_log(v), tau, force).ok()?;
        let r = DVector::from_vec(detrended(strain.iter().zip(&y).map(|(m, p)| m - p)));
        r.iter().all(|x| x.is_finite()).then_some(r)
    };
    let jacobian = |v: &Vector3<f64>| -> Option<DMatrix<f64>> {
        let mut j = DMatrix::zeros(n, 3);
        for i in 0..3 {
            let d = 1e-6;
            let (mut up, mut down) = (*v, *v);
            up[i] += d;
            down[i] -= d;
            // r = y - y_pred, so dr/dp = -(dy_pred/dp).
            let col = (residual(&up)? - residual(&down)?) / (2.0 * d);
            j.set_column(i, &col);
        }
        Some(j)
    };
    let mut p = to_log(&start);
    let mut r = residual(&p).ok_or_else(|| {
        Error::Numerical("the model at the starting parameters gives a non-finite strain".into())
    })?;
    let mut cost = r.norm_squared();
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut converged = false;
    while iterations < MAX_ITERATIONS {
        iterations += 1;
        let j = jacobian(&p).ok_or_else(|| {
            Error::Numerical(format!(
                "the fit did not converge: the model became non-finite near {:?} (iteration \
                 {iterations})",
                from_log(&p)
            ))
        })?;
        let jtj: Matrix3<f64> = (j.transpose() * &j).fixed_view::<3, 3>(0, 0).into_owned();
        let jtr: Vector3<f64> = (j.transpose() * &r).fixed_rows::<3>(0).into_owned();
        let mut improved = false;
        for _ in 0..30 {
            let mut a = jtj;
            for i in 0..3 {
                a[(i, i)] += lambda * jtj[(i, i)].max(1e-300);
            }
            // r(p + dp) ~ r + J dp: minimise |r + J dp|^2.
            let Some(dp) = a.lu().solve(&(-jtr)) else {
                lambda *= 10.0;
                continue;
            };
            let trial = p + dp;
            if let Some(rt) = residual(&trial) {
                let ct = rt.norm_squared();
                if ct < cost {
                    let rel = (cost - ct) / cost;
                    p = trial;
                    r = rt;
                    cost = ct;
                    lambda = (lambda / 3.0).max(1e-12);
                    improved = true;
                    if rel < 1e-12 || dp.amax() < 1e-9 {
                        converged = true;
                    }
                    break;
                }
            }
            lambda *= 4.0;
        }
        if !improved {
            // No downhill step at any damping: a minimum, if the gradient is small.
            let grad = jtr.amax() / (cost.sqrt() * jtj.diagonal().amax().sqrt()).max(1e-300);
            if grad < 1e-6 {
                converged = true;
            } else {
                return Err(Error::Numerical(format!(
                    "the fit did not converge: no step lowers the residual at iteration \
                     {iterations} (relative gradient {grad:.1e}); try a start nearer the \
                     beam's values (--start-ei, --start-damping)"
                )));
            }
        }
        if converged {
            break;
        }
    }
    if !converged {
        return Err(Error::Numerical(format!(
            "the fit did not converge in {MAX_ITERATIONS} iterations (last parameters {:?}); \
             try a start nearer the beam's values",
            from_log(&p)
        )));
    }
    let j =
        jacobian(&p).ok_or_else(|| Error::Numerical("non-finite Jacobian at the fit".into()))?;
    let jtj: Matrix3<f64> = (j.transpose() * &j).fixed_view::<3, 3>(0, 0).into_owned();
    let s2 = cost / (n - 3) as f64;
    let cov = jtj
        .try_inverse()
        .ok_or_else(|| singular_fit(cost.sqrt() / norm_y, &from_log(&p)))?
        * s2;
    let est = from_log(&p);
    let mut fit = fit_at(known, tau, force, strain, est, &cov, r.as_slice())?;
    fit.start = start;
    fit.normalised_rms = cost.sqrt() / norm_y;
    fit.residual_rms = (cost / n as f64).sqrt();
    fit.iterations = iterations;
    Ok(fit)
}

/// The fit at the estimates `est` with covariance `cov` of their logarithms and residual
/// `r`: standard errors, correlation, the predicted strain with the line the fit left to
/// the record (the caller fills in the start, the scores and the iterations).
fn fit_at(
    known: &Known,
    tau: f64,
    force: &[f64],
    strain: &[f64],
    est: Parameters,
    cov: &Matrix3<f64>,
    r: &[f64],
) -> Result<Fit> {
    // Log-parameters: se(x) = x se(ln x).
    let se = |i: usize| cov[(i, i)].max(0.0).sqrt();
    let mut correlation = [[0.0; 3]; 3];
    for (a, row) in correlation.iter_mut().enumerate() {
        for (b, v) in row.iter_mut().enumerate() {
            *v = cov[(a, b)] / (se(a) * se(b));
        }
    }
    // The model's strain plus the line the fit left to the record.
    let predicted: Vec<f64> = strain.iter().zip(r).map(|(m, e)| m - e).collect();
    let raw = predict(known, &est, tau, force)?;
    let (strain_offset, per_sample) = trend(
        &predicted
            .iter()
            .zip(&raw)
            .map(|(a, b)| a - b)
            .collect::<Vec<_>>(),
    );
    Ok(Fit {
        parameters: est,
        standard_errors: Parameters {
            ei: est.ei * se(0),
            damping: est.damping * se(1),
            strain_per_curvature: est.strain_per_curvature * se(2),
        },
        correlation,
        start: est,
        normalised_rms: 0.0,
        residual_rms: 0.0,
        iterations: 0,
        predicted,
        strain_offset,
        strain_drift: per_sample / tau,
    })
}
