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
use crate::model::{Damping, MAX_MODES, ModalModel};
use crate::spectrum::{segment_length, welch};
use crate::validate::{Bound, check_count};
use nalgebra::{DMatrix, DVector};

pub mod calibration;
pub mod gauges;
pub mod lm;
pub mod modal;

/// Fewest samples `identify` accepts.
pub const MIN_SAMPLES: usize = 256;
pub use lm::MAX_ITERATIONS;
/// Consecutive samples at a record's extreme value that count as clipping.
pub const CLIP_RUN: usize = 3;

/// What is measured directly.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Known {
    /// Length L \[m\].
    pub length: f64,
    /// Mass per unit length m [kg/m].
    pub mass_per_length: f64,
    /// Gauge position h \[m\].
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
    /// Gauge distance from the neutral axis c \[m\].
    pub strain_per_curvature: f64,
}

/// The covariance of fitted parameters in their own units, by name: `EI` \[N m^2\], then
/// `damping` (xi, \[N m^2 s\]) or `dampingRatio[k]` \[1\] of each mode k, then `c[i]` \[m\]
/// of each gauge i (from 1). To first order in the fit's own coordinates (the logarithms,
/// and the logits of the ratios), as the standard errors are.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ParameterCovariance {
    /// The parameters, in the matrix's order.
    pub names: Vec<String>,
    /// Their covariance, row by row.
    pub matrix: Vec<Vec<f64>>,
}

impl ParameterCovariance {
    /// From the covariance `cov` of a fit's vector `[ln EI, ln xi | logit zeta_k.., ln |c_i|..,
    /// ln b_j..]` at EI = `ei`, xi = `xi` or the ratios `ratios`, the gauges' `cs` and the
    /// parameters `logs` fitted by their logarithm: d EI = EI d ln EI, d zeta = zeta
    /// (1 - zeta) d logit zeta, d c = c d ln |c|; each of `logs` stays in its logarithm,
    /// named `ln(name)` (a step of it scales the value, which keeps it positive).
    pub fn of_fit(
        cov: &DMatrix<f64>,
        ei: f64,
        xi: f64,
        ratios: Option<&[f64]>,
        cs: &[f64],
        logs: &[&str],
    ) -> ParameterCovariance {
        let mut names = vec!["EI".to_string()];
        let mut scale = vec![ei];
        match ratios {
            Some(z) => {
                for (k, z) in z.iter().enumerate() {
                    names.push(format!("dampingRatio[{}]", k + 1));
                    scale.push(z * (1.0 - z));
                }
            }
            None => {
                names.push("damping".into());
                scale.push(xi);
            }
        }
        for (i, c) in cs.iter().enumerate() {
            names.push(format!("c[{}]", i + 1));
            scale.push(*c);
        }
        for name in logs {
            names.push(format!("ln({name})"));
            scale.push(1.0);
        }
        let n = scale.len().min(cov.nrows());
        let matrix = (0..n)
            .map(|a| (0..n).map(|b| scale[a] * cov[(a, b)] * scale[b]).collect())
            .collect();
        names.truncate(n);
        ParameterCovariance { names, matrix }
    }

    /// Checks the shape and values (square, one row per name, finite, symmetric to
    /// 1e-9 of the diagonal, non-negative diagonal); what is wrong, if anything.
    pub fn check(&self) -> std::result::Result<(), String> {
        let n = self.names.len();
        if n == 0 || self.matrix.len() != n || self.matrix.iter().any(|r| r.len() != n) {
            return Err(format!(
                "the covariance must be {n} x {n}, one row and column per name in `names`"
            ));
        }
        for a in 0..n {
            let d = self.matrix[a][a];
            if !d.is_finite() || d < 0.0 {
                return Err(format!(
                    "the variance of {} is {d}: it must be finite and >= 0",
                    self.names[a]
                ));
            }
            for b in 0..n {
                let (x, y) = (self.matrix[a][b], self.matrix[b][a]);
                let tol = 1e-9 * (self.matrix[a][a] * self.matrix[b][b]).sqrt();
                if !x.is_finite() || (x - y).abs() > tol.max(f64::MIN_POSITIVE) {
                    return Err(format!(
                        "the covariance of {} and {} is {x} one way and {y} the other: it must be \
                         finite and symmetric",
                        self.names[a], self.names[b]
                    ));
                }
            }
        }
        Ok(())
    }

    /// The directions that span the uncertainty: `sqrt(lambda_k) v_k` for each eigenpair
    /// of the matrix with lambda_k > 0, so that the covariance is the sum of their outer
    /// products (a linear function's variance is the sum of its squared changes along them).
    pub fn directions(&self) -> Vec<Vec<f64>> {
        let n = self.names.len();
        let m = DMatrix::from_fn(n, n, |a, b| 0.5 * (self.matrix[a][b] + self.matrix[b][a]));
        let e = nalgebra::SymmetricEigen::new(m);
        (0..n)
            .filter(|k| e.eigenvalues[*k] > 0.0)
            .map(|k| {
                let s = e.eigenvalues[k].sqrt();
                e.eigenvectors.column(k).iter().map(|v| s * v).collect()
            })
            .collect()
    }
}

/// The result of [`identify`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Fit {
    /// The estimates.
    pub parameters: Parameters,
    /// Their standard errors (same units).
    pub standard_errors: Parameters,
    /// The damping model fitted (structural xi, or per-mode ratios).
    pub damping_model: DampingModel,
    /// The per-mode damping ratios \[1\], when fitted (then `parameters.damping` is the xi
    /// that gives mode 1 its ratio).
    pub damping_ratio: Option<Vec<f64>>,
    /// Their standard errors \[1\].
    pub damping_ratio_errors: Option<Vec<f64>>,
    /// Correlation of the estimates (EI, xi or zeta_1..N, c).
    pub correlation: Vec<Vec<f64>>,
    /// Their covariance in their own units (what the params file carries for invert's
    /// `force_std`; the report gives the standard errors and the correlation).
    #[serde(skip)]
    pub covariance: ParameterCovariance,
    /// Where the fit started.
    pub start: Parameters,
    /// `||y - y_pred|| / ||y||` \[1\] (the seed's Fig. 9).
    pub normalised_rms: f64,
    /// RMS of the strain residual \[strain\].
    pub residual_rms: f64,
    /// Levenberg-Marquardt iterations taken.
    pub iterations: usize,
    /// The predicted strain at the estimates, one per sample, offset included \[strain\].
    #[serde(skip)]
    pub predicted: Vec<f64>,
    /// The strain offset \[strain\] and drift [strain/s] the fit leaves to the record (at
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
            boundary: Default::default(),
        }
    }
    /// The fitted `modes`-mode model at the known gauge position, with the fitted c.
    pub fn model(&self, known: &Known, modes: usize) -> Result<ModalModel> {
        ModalModel::with_damping(
            &self.beam(known),
            known.gauge_position,
            self.parameters.strain_per_curvature,
            modes,
            &self.damping(),
        )
    }

    /// The damping fitted.
    pub fn damping(&self) -> Damping {
        match &self.damping_ratio {
            Some(z) => Damping::Ratios(z.clone()),
            None => Damping::Structural,
        }
    }
}

pub(crate) fn data_error(message: String) -> Error {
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
pub(crate) fn trend(x: &[f64]) -> (f64, f64) {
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
pub(crate) fn detrended(x: impl Iterator<Item = f64>) -> Vec<f64> {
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
    predict_damped(known, p, None, tau, force)
}

/// [`predict`] with per-mode damping ratios when given.
pub fn predict_damped(
    known: &Known,
    p: &Parameters,
    ratios: Option<&[f64]>,
    tau: f64,
    force: &[f64],
) -> Result<Vec<f64>> {
    let damping = match ratios {
        Some(z) => Damping::Ratios(z.to_vec()),
        None => Damping::Structural,
    };
    let model = ModalModel::with_damping(
        &start_beam(known, p),
        known.gauge_position,
        p.strain_per_curvature,
        known.modes,
        &damping,
    )?;
    Ok(Plant::new(&model, tau, Hold::First)?.simulate(force))
}

/// Where a spectral peak at bin k lies between bins [bins, in [-1/2, 1/2]]: the vertex
/// of the parabola through the log power at k - 1, k, k + 1 (a lightly damped
/// resonance's peak is near-Gaussian under the Hann window).
pub fn peak_shift(power: &[f64], k: usize) -> f64 {
    match (
        k.checked_sub(1).and_then(|j| power.get(j)),
        power.get(k + 1),
    ) {
        (Some(&lo), Some(&hi)) if lo > 0.0 && hi > 0.0 && power[k] > 0.0 && k > 1 => {
            let (a, b, c) = (lo.ln(), power[k].ln(), hi.ln());
            let curvature = a - 2.0 * b + c;
            if curvature < 0.0 {
                (0.5 * (a - c) / curvature).clamp(-0.5, 0.5)
            } else {
                0.0
            }
        }
        _ => 0.0,
    }
}

/// A start when none is given: EI from the strain's strongest resonance taken as mode 1
/// (`omega_1 = (beta_1 L)^2 / L^2 sqrt(EI / m)`, the peak located between bins),
/// zeta_1 = 1 %, and c by linear least squares at those two.
pub fn default_start(known: &Known, tau: f64, force: &[f64], strain: &[f64]) -> Result<Parameters> {
    complete_start(known, tau, force, strain, None, None, None)
}

/// A start from what is given, the rest as [`default_start`] makes it but at the given
/// values: EI [N m^2] (else from the strongest resonance), xi [N m^2 s] (else 1 % on mode 1
/// at that EI) and c \[m\] (else the least-squares gain at that EI and xi). Nothing is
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
            let shift = peak_shift(&spec.power, k);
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

/// The damping the beam fit estimates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DampingModel {
    /// PDE (1)'s xi (one parameter, ratios growing with frequency).
    Structural,
    /// One ratio per mode (N parameters).
    Ratios,
    /// Both fitted, the one with the lower Bayesian information criterion kept (the
    /// ratios must lower the residual by more than their N - 1 extra parameters cost).
    Auto,
}

/// `ln(z / (1 - z))`: a ratio in (0, 1) as an unbounded parameter.
pub(crate) fn logit(z: f64) -> f64 {
    (z / (1.0 - z)).ln()
}

/// The inverse of [`logit`].
pub(crate) fn logistic(v: f64) -> f64 {
    1.0 / (1.0 + (-v).exp())
}

/// The parameter vector of a fit: `[ln EI, ln xi, ln c]` or
/// `[ln EI, logit zeta_1..N, ln c]` (each ratio kept in (0, 1)).
fn vector(p: &Parameters, ratios: Option<&[f64]>) -> DVector<f64> {
    let mut v = vec![p.ei.ln()];
    match ratios {
        Some(z) => v.extend(z.iter().map(|z| logit(*z))),
        None => v.push(p.damping.ln()),
    }
    v.push(p.strain_per_curvature.ln());
    DVector::from_vec(v)
}

/// The parameters of a vector (module docs), with the ratios when it holds them; xi is
/// then the one that gives mode 1 its ratio.
fn unpack(known: &Known, v: &DVector<f64>) -> (Parameters, Option<Vec<f64>>) {
    let last = v.len() - 1;
    let ei = v[0].exp();
    let c = v[last].exp();
    if v.len() == 3 {
        let p = Parameters {
            ei,
            damping: v[1].exp(),
            strain_per_curvature: c,
        };
        return (p, None);
    }
    let z: Vec<f64> = v.rows(1, last - 1).iter().map(|x| logistic(*x)).collect();
    let b1 = beta_l(1) / known.length;
    let omega1 = b1 * b1 * (ei / known.mass_per_length).sqrt();
    let p = Parameters {
        ei,
        damping: z[0] * ei / omega1,
        strain_per_curvature: c,
    };
    (p, Some(z))
}

/// A fitted mode the record does not hold: its ratio ran towards 1 (typically a mode above
/// the Nyquist frequency), as a refusal naming it and the remedy.
fn lost_mode(known: &Known, p: &Parameters, ratios: Option<&[f64]>, tau: f64) -> Option<Error> {
    let k = ratios?.iter().position(|z| *z > 0.5)?;
    let f = start_beam(known, p).natural_frequency(k + 1) / (2.0 * std::f64::consts::PI);
    let nyquist = 0.5 / tau;
    Some(Error::Numerical(format!(
        "mode {} ({f:.1} Hz{}) is not in the record: its damping ratio ran to {:.3} and the \
         fit is singular; fit {} modes (--modes {})",
        k + 1,
        if f > nyquist {
            format!(", above the Nyquist frequency {nyquist} Hz")
        } else {
            String::new()
        },
        ratios?[k],
        k.max(1),
        k.max(1)
    )))
}

/// Fits EI, xi and c (module docs) to the record, from `start` or [`default_start`].
pub fn identify(
    known: &Known,
    tau: f64,
    force: &[f64],
    strain: &[f64],
    start: Option<Parameters>,
) -> Result<Fit> {
    identify_damped(known, tau, force, strain, start, DampingModel::Structural)
}

/// [`identify`] with the damping estimated as `damping` says: the ratios start at the
/// start's mode-1 ratio on every mode.
pub fn identify_damped(
    known: &Known,
    tau: f64,
    force: &[f64],
    strain: &[f64],
    start: Option<Parameters>,
    damping: DampingModel,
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
    let ratios = || {
        let z1 = start_beam(known, &start).damping_ratio(1).min(0.5);
        fit_from(
            known,
            tau,
            force,
            strain,
            &start,
            Some(&vec![z1; known.modes]),
        )
    };
    match damping {
        DampingModel::Structural => fit_from(known, tau, force, strain, &start, None),
        DampingModel::Ratios => ratios(),
        DampingModel::Auto => {
            let n = strain.len() as f64;
            let bic = |f: &Fit, k: usize| {
                n * (f.residual_rms * f.residual_rms).max(1e-300).ln() + k as f64 * n.ln()
            };
            match (fit_from(known, tau, force, strain, &start, None), ratios()) {
                (Ok(a), Ok(b)) => {
                    let k = known.modes + 4;
                    Ok(if bic(&b, k) < bic(&a, 5) { b } else { a })
                }
                (Ok(a), Err(_)) => Ok(a),
                (Err(_), Ok(b)) => Ok(b),
                (Err(e), Err(_)) => Err(e),
            }
        }
    }
}

fn start_beam(known: &Known, p: &Parameters) -> Beam {
    Beam {
        length: known.length,
        ei: p.ei,
        mass_per_length: known.mass_per_length,
        damping: p.damping,
        boundary: Default::default(),
    }
}

/// One output-error fit from `start`, with per-mode ratios when `ratios` is given.
fn fit_from(
    known: &Known,
    tau: f64,
    force: &[f64],
    strain: &[f64],
    start: &Parameters,
    ratios: Option<&[f64]>,
) -> Result<Fit> {
    let n = strain.len();
    // Offsets and a linear drift are no part of the beam: residuals are taken less their
    // least-squares line, and the strain's size without its own.
    let norm_y = detrended(strain.iter().copied())
        .iter()
        .map(|v| v * v)
        .sum::<f64>()
        .sqrt();
    let residual = |v: &DVector<f64>| -> Option<DVector<f64>> {
        let (p, z) = unpack(known, v);
        let y = predict_damped(known, &p, z.as_deref(), tau, force).ok()?;
        let r = DVector::from_vec(detrended(strain.iter().zip(&y).map(|(m, p)| m - p)));
        r.iter().all(|x| x.is_finite()).then_some(r)
    };
    let describe = |v: &DVector<f64>| format!("{:?}", unpack(known, v));
    let min = lm::minimise(&residual, vector(start, ratios), &describe)?;
    let dim = min.p.len();
    let s2 = min.cost / (n - dim) as f64;
    let (est, z) = unpack(known, &min.p);
    let cov = min.jtj.clone().try_inverse().ok_or_else(|| {
        match lost_mode(known, &est, z.as_deref(), tau) {
            Some(e) => e,
            None => singular_fit(min.cost.sqrt() / norm_y, &est),
        }
    })? * s2;
    let mut fit = fit_at(known, tau, force, strain, (est, z), &cov, min.r.as_slice())?;
    fit.start = *start;
    fit.normalised_rms = min.cost.sqrt() / norm_y;
    fit.residual_rms = (min.cost / n as f64).sqrt();
    fit.iterations = min.iterations;
    Ok(fit)
}

/// The fit at the estimates `est` (with the ratios, if fitted) with covariance `cov` of
/// their logarithms (the order of [`vector`]) and residual `r`: standard errors,
/// correlation, the predicted strain with the line the fit left to the record (the
/// caller fills in the start, the scores and the iterations).
fn fit_at(
    known: &Known,
    tau: f64,
    force: &[f64],
    strain: &[f64],
    (est, ratios): (Parameters, Option<Vec<f64>>),
    cov: &DMatrix<f64>,
    r: &[f64],
) -> Result<Fit> {
    // Log-parameters: se(x) = x se(ln x).
    let dim = cov.nrows();
    let se = |i: usize| cov[(i, i)].max(0.0).sqrt();
    let correlation: Vec<Vec<f64>> = (0..dim)
        .map(|a| (0..dim).map(|b| cov[(a, b)] / (se(a) * se(b))).collect())
        .collect();
    // The model's strain plus the line the fit left to the record.
    let predicted: Vec<f64> = strain.iter().zip(r).map(|(m, e)| m - e).collect();
    let raw = predict_damped(known, &est, ratios.as_deref(), tau, force)?;
    let (strain_offset, per_sample) = trend(
        &predicted
            .iter()
            .zip(&raw)
            .map(|(a, b)| a - b)
            .collect::<Vec<_>>(),
    );
    // With ratios, xi follows zeta_1 (its error relative to the ratio's, EI's neglected).
    let damping_error = match &ratios {
        Some(z) => est.damping * (1.0 - z[0]) * se(1),
        None => est.damping * se(1),
    };
    let covariance = ParameterCovariance::of_fit(
        cov,
        est.ei,
        est.damping,
        ratios.as_deref(),
        &[est.strain_per_curvature],
        &[],
    );
    let ratio_errors = ratios.as_ref().map(|z| {
        z.iter()
            .enumerate()
            .map(|(k, z)| z * (1.0 - z) * se(1 + k))
            .collect()
    });
    Ok(Fit {
        parameters: est,
        standard_errors: Parameters {
            ei: est.ei * se(0),
            damping: damping_error,
            strain_per_curvature: est.strain_per_curvature * se(dim - 1),
        },
        damping_model: if ratios.is_some() {
            DampingModel::Ratios
        } else {
            DampingModel::Structural
        },
        damping_ratio: ratios,
        damping_ratio_errors: ratio_errors,
        correlation,
        covariance,
        start: est,
        normalised_rms: 0.0,
        residual_rms: 0.0,
        iterations: 0,
        predicted,
        strain_offset,
        strain_drift: per_sample / tau,
    })
}
