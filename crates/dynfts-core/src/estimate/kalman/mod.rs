//! A joint input-state estimator on the exactly sampled modal model: the augmented
//! Kalman filter with a random-walk force, in steady state, with optional fixed-lag
//! smoothing.
//!
//! Why this one. Eq. (12) is a theta method on the continuous model, and at realistic
//! sample rates (omega_3 tau ~ 2 on the steel beam at 2 kHz) its own discretisation error
//! dominates. Here the model is sampled exactly (per-mode matrix exponential with a first-
//! or zero-order hold of the force), so no discretisation error is left. Of the joint
//! input-state estimators, the augmented Kalman filter (force as a random-walk state) is
//! chosen over Gillijns and De Moor's unbiased minimum-variance estimator because: its
//! tuning is physical (the gauge noise variance and the force-rate variance, one
//! random-walk step per sample), and the force prior is the regularisation that the
//! relative degree 2 of strain-from-force calls for; it needs no direct feedthrough, which
//! a sampled strain lacks (the MVU estimator then needs its delayed variant); the
//! well-known drift of the augmented filter arises with acceleration-only measurements,
//! not with a strain gauge, which sees the static force; and fixed-lag smoothing is the
//! same filter on a state extended with the last `lag` forces.
//!
//! Augmented state (scaled so that every entry is of order one): `z(j) = [x(j); u(j);
//! u(j-1); ...; u(j-lag)]`, `x = (omega_k q_k, qdot_k)` per mode. Dynamics:
//! `x(j+1) = Phi x(j) + Gamma0 u(j) + Gamma1 w(j)` (the first-order hold puts the force
//! change w in x too), `u(j+1) = u(j) + w(j)`, the lags shift; strain `y(j) = C x(j) + v(j)`.
//! The steady-state covariance solves the filter Riccati equation (structured doubling,
//! checked against the plain recursion in the tests); a step is then a structured
//! prediction, one innovation and one gain vector, and allocates nothing.
//!
//! Timing: y(j) carries the force up to u(j-1) (strictly, through the hold's slope term,
//! a little of u(j)), so the estimate reported after y(j) is that of sample `j - lag`,
//! `lag >= 1`; `lag = 1` is the filter.
//!
//! One filter for any gauges and loads: [`Kalman`] runs the scalar kernel (`scalar`,
//! [`KalmanEstimator`]) for one gauge with the force, bit for bit, and the p x m kernel
//! (`general`, [`MultiKalman`]) for several gauges or the moment. Both are public, as
//! the algorithms of an FFT library are, for code that steps one directly.

mod general;
mod scalar;

pub use general::{MultiKalman, MultiSettings, tune_multi};
pub use scalar::{Augmented, KalmanEstimator, KalmanSettings, Tuning, steady_covariance, tune};

use crate::error::{Error, Result};
use crate::model::multi::MultiModel;
use crate::model::sampled::Hold;
use nalgebra::DMatrix;

/// Largest smoothing lag \[samples\].
pub const MAX_LAG: usize = 64;

/// The force resolution \[N\] behind [`default_noise_std`]: the gauge noise a front end
/// assumes when it is given none is the strain this force makes at the gauge. Noise in
/// force terms keeps the filter's noise-to-rate ratio, and with it the Riccati equation's
/// conditioning, the same on any structure (a fixed 1e-7 strain made the unit beam's
/// filter unstable in floating point, closed-loop radius 1.03). On the steel strip
/// (3.75e-5 strain/N at h = 0.1 m) it is 9.4e-8 strain, about a foil gauge through a
/// 16-bit bridge amplifier; its hammer record's relative RMS error is flat around it
/// (0.133, 0.131, 0.152 at 1e-8, 1e-7, 1e-6 strain).
pub const DEFAULT_FORCE_RESOLUTION: f64 = 2.5e-3;

/// The default gauge noise \[strain\] for a gauge with static strain `strain_per_newton`
/// \[strain/N\] under the tip force: the strain of [`DEFAULT_FORCE_RESOLUTION`].
pub fn default_noise_std(strain_per_newton: f64) -> f64 {
    DEFAULT_FORCE_RESOLUTION * strain_per_newton.abs()
}

/// The filter for any gauges and loads (module docs), for whole records; a stream of
/// samples is [`crate::estimate::stream::Stream`].
#[derive(Clone, Debug)]
pub struct Kalman {
    back_end: BackEnd,
    settings: MultiSettings,
}

#[derive(Clone, Debug)]
enum BackEnd {
    One(Box<KalmanEstimator>),
    Several(Box<MultiKalman>),
}

impl MultiSettings {
    /// The scalar kernel's settings (one gauge with the force), the truncated modes'
    /// static strain in the filter as in the p x m kernel.
    pub(crate) fn one_gauge(&self) -> KalmanSettings {
        KalmanSettings {
            noise_std: self.noise_std[0],
            force_rate_std: self.rate_std[0],
            lag: self.lag,
            hold: self.hold,
            static_correction: true,
        }
    }

    /// Refuses settings without one noise per gauge (p) and one rate per load (m).
    pub(crate) fn check_sizes(&self, p: usize, m: usize) -> Result<()> {
        for (name, len, want) in [
            ("noise_std", self.noise_std.len(), p),
            ("rate_std", self.rate_std.len(), m),
        ] {
            if len != want {
                return Err(Error::InvalidParameter {
                    name: name.into(),
                    value: format!("{len} values"),
                    valid: format!(
                        "{want} (one per {})",
                        if name == "noise_std" { "gauge" } else { "load" }
                    ),
                });
            }
        }
        Ok(())
    }
}

impl Kalman {
    /// The filter for `model` sampled at tau \[s\]: one gauge with the force on the
    /// scalar kernel, the rest on the p x m kernel.
    pub fn new(model: &MultiModel, tau: f64, settings: MultiSettings) -> Result<Kalman> {
        let Some(channel) = model.single_channel() else {
            return Kalman::multivariable(model, tau, settings);
        };
        settings.check_sizes(1, 1)?;
        let one = KalmanEstimator::new(&channel, tau, settings.one_gauge())?;
        Ok(Kalman {
            back_end: BackEnd::One(Box::new(one)),
            settings,
        })
    }

    /// The p x m kernel at any gauges and loads, one gauge with the force included (the
    /// reference the scalar kernel is tested against).
    pub fn multivariable(model: &MultiModel, tau: f64, settings: MultiSettings) -> Result<Kalman> {
        Ok(Kalman {
            back_end: BackEnd::Several(Box::new(MultiKalman::new(model, tau, settings.clone())?)),
            settings,
        })
    }

    /// The maximum-likelihood tuning of `strain` (one row per gauge) at `lag`, the noise
    /// fixed to `noise_std` \[strain\] when given: the scalar kernel's [`tune`] for one
    /// gauge with the force (first-order hold, the static strain of the truncated modes
    /// included), [`tune_multi`] otherwise.
    pub fn tune(
        model: &MultiModel,
        tau: f64,
        strain: &[Vec<f64>],
        noise_std: Option<f64>,
        lag: usize,
    ) -> Result<MultiSettings> {
        let (Some(channel), [one]) = (model.single_channel(), strain) else {
            return tune_multi(model, tau, strain, noise_std, lag);
        };
        let t = tune(&channel, tau, one, noise_std, lag, Hold::First, true)?;
        Ok(MultiSettings {
            noise_std: vec![t.noise_std],
            rate_std: vec![t.force_rate_std],
            lag,
            hold: Hold::First,
        })
    }

    /// The settings it runs.
    pub fn settings(&self) -> &MultiSettings {
        &self.settings
    }

    /// The closed loop's spectral radius \[1\] (below 1: stable).
    pub fn closed_loop_radius(&self) -> f64 {
        match &self.back_end {
            BackEnd::One(k) => k.closed_loop_radius(),
            BackEnd::Several(k) => k.closed_loop_radius(),
        }
    }

    /// Each load's steady-state posterior standard deviation [N, N m].
    pub fn load_std(&self) -> Vec<f64> {
        match &self.back_end {
            BackEnd::One(k) => vec![k.force_std()],
            BackEnd::Several(k) => k.load_std().to_vec(),
        }
    }

    /// Each load's estimate [N, N m] (rows) from `strain` (one row per gauge; panics
    /// otherwise), sample j for strain sample j.
    pub fn invert(&mut self, strain: &[Vec<f64>]) -> Vec<Vec<f64>> {
        assert_eq!(
            strain.len(),
            self.settings.noise_std.len(),
            "one row per gauge"
        );
        match &mut self.back_end {
            BackEnd::One(k) => vec![k.invert(&strain[0])],
            BackEnd::Several(k) => k.invert(strain),
        }
    }

    /// Each load's standard deviation per sample [N, N m]: the posterior widened where
    /// the record departs from the filter's model (one rule for every kernel). One row
    /// of `strain` per gauge; panics otherwise.
    pub fn load_std_widened(&mut self, strain: &[Vec<f64>]) -> Vec<Vec<f64>> {
        assert_eq!(
            strain.len(),
            self.settings.noise_std.len(),
            "one row per gauge"
        );
        match &mut self.back_end {
            BackEnd::One(k) => vec![k.force_std_widened(&strain[0])],
            BackEnd::Several(k) => k.load_std_widened(strain),
        }
    }
}

/// The gauge noise \[strain\] of the tunings: `noise_std` when given, else the
/// likelihood's best, `sigma0` times the root of `kappa` (the innovations' mean square at
/// `sigma0`), never below `floor` (the A/D's quantisation); refused when not positive
/// and finite.
pub(crate) fn likeliest_noise(
    noise_std: Option<f64>,
    sigma0: f64,
    kappa: f64,
    floor: f64,
) -> Result<f64> {
    let sigma = match noise_std {
        Some(s) => s,
        None => (sigma0 * kappa.sqrt()).max(floor),
    };
    if !(sigma.is_finite() && sigma > 0.0) {
        return Err(Error::Numerical(format!(
            "the maximum-likelihood gauge noise is not positive and finite ({sigma}); give \
             the noise level"
        )));
    }
    Ok(sigma)
}

/// Refuses a sampled model with a non-finite entry in any of `parts`.
pub(crate) fn check_finite<const K: usize>(tau: f64, parts: [&[f64]; K]) -> Result<()> {
    if parts.iter().flat_map(|p| p.iter()).any(|v| !v.is_finite()) {
        return Err(Error::Numerical(format!(
            "the sampled model at tau = {tau} s is not finite"
        )));
    }
    Ok(())
}

/// The spectral radius of a steady-state filter's closed loop `(I - K C) A`, refused
/// unless below 1 (the filter is stable on a detectable model whatever the zeros: checked
/// rather than assumed); `rates` names what to lower in the refusal.
pub(crate) fn stable_closed_loop(closed: DMatrix<f64>, rates: &str) -> Result<f64> {
    let radius = crate::model::eigenvalues(closed)
        .ok_or_else(|| {
            Error::Numerical("the Kalman filter's closed-loop eigenvalues did not converge".into())
        })?
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max);
    if radius.is_nan() || radius >= 1.0 {
        return Err(Error::Refused(format!(
            "the steady-state Kalman filter is not stable here (closed-loop spectral radius \
             {radius:.6}); raise the gauge noise or lower {rates}, or use fewer modes"
        )));
    }
    Ok(radius)
}

/// The a priori steady-state covariance for transition `a`, `ctc = C^T R^-1 C` (any
/// number of measurements) and process noise `q`, by structured doubling.
pub fn riccati_doubling(
    a: &DMatrix<f64>,
    ctc: DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>> {
    let dim = a.nrows();
    let eye = DMatrix::<f64>::identity(dim, dim);
    // The filter equation is the control one for (A^T, C^T): A0 = A^T, G0 = C^T C, H0 = Q.
    let mut ak = a.transpose();
    let mut gk = ctc;
    let mut hk = q.clone();
    for _ in 0..200 {
        let w = (&eye + &gk * &hk).lu();
        let inv = w
            .try_inverse()
            .ok_or_else(|| Error::Numerical("Riccati doubling: I + G H is singular".into()))?;
        let a_next = &ak * &inv * &ak;
        let g_next = &gk + &ak * &inv * &gk * ak.transpose();
        let h_next = &hk + ak.transpose() * &hk * &inv * &ak;
        let change = (&h_next - &hk).amax() / h_next.amax().max(1e-300);
        ak = a_next;
        gk = g_next;
        hk = (&h_next + h_next.transpose()) * 0.5;
        if !hk.iter().all(|v| v.is_finite()) {
            return Err(Error::Numerical("Riccati doubling diverged".into()));
        }
        if change < 1e-14 {
            return Ok(hk);
        }
    }
    Err(Error::Numerical(
        "the steady-state Riccati equation did not converge in 200 doublings".into(),
    ))
}

/// Each sample's standard deviation: `posterior` widened by the RMS of the normalised
/// innovations (their squares `nu2`, one per sample, unit mean under the filter's model)
/// over a centred window of `lag + 3` samples either side, where that RMS is above 1.
/// One rule for every filter (one gauge, several gauges and loads).
pub(crate) fn widened_std(posterior: f64, nu2: &[f64], lag: usize) -> Vec<f64> {
    let n = nu2.len();
    let half = lag + 3;
    // Prefix sums, for each window's mean in O(1).
    let mut sums = vec![0.0; n + 1];
    for (j, v) in nu2.iter().enumerate() {
        sums[j + 1] = sums[j] + v;
    }
    (0..n)
        .map(|j| {
            let (a, b) = (j.saturating_sub(half), (j + 1 + half).min(n - 1));
            let mean = (sums[b + 1] - sums[a]) / (b + 1 - a) as f64;
            posterior * mean.max(1.0).sqrt()
        })
        .collect()
}

/// The minimiser of `f` over log-ratios in [-4, 8]: a scan in half decades, then golden
/// section with `iterations` steps between the best point's neighbours; None when `f` is
/// infinite everywhere on the scan.
pub(crate) fn scan_then_golden(f: &dyn Fn(f64) -> f64, iterations: usize) -> Option<f64> {
    let grid: Vec<f64> = (0..=24).map(|i| -4.0 + 0.5 * i as f64).collect();
    let values: Vec<f64> = grid.iter().map(|g| f(*g)).collect();
    let (best, _) = values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    if !values[best].is_finite() {
        return None;
    }
    let (mut lo, mut hi) = (
        grid[best.saturating_sub(1)],
        grid[(best + 1).min(grid.len() - 1)],
    );
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..iterations {
        if f1 < f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - phi * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + phi * (hi - lo);
            f2 = f(x2);
        }
    }
    Some(0.5 * (lo + hi))
}

/// Longest record tuned whole \[samples\]; a longer one is tuned on [`TUNING_BLOCKS`]
/// blocks of [`TUNING_BLOCK`] samples (half the most active, half spread over the
/// record), so the tuning costs a bounded amount however long the record is.
pub const MAX_TUNED_SAMPLES: usize = 1 << 16;
/// Samples per tuning block of a long record.
pub const TUNING_BLOCK: usize = 8192;
/// Tuning blocks of a long record.
pub const TUNING_BLOCKS: usize = 8;

/// The sample ranges of a record (one or more gauges' strains, of equal length) that the
/// tuning's likelihood is summed over: the whole record up to [`MAX_TUNED_SAMPLES`];
/// beyond, the [`TUNING_BLOCKS`] / 2 blocks whose strains change most (the impacts, where
/// the load rate shows) and as many spread evenly over the rest (the quiet stretches,
/// where the noise shows), in record order.
pub fn tuning_ranges(signals: &[&[f64]]) -> Vec<std::ops::Range<usize>> {
    let n = signals.iter().map(|s| s.len()).min().unwrap_or(0);
    if n <= MAX_TUNED_SAMPLES {
        return std::iter::once(0..n).collect();
    }
    let blocks = n / TUNING_BLOCK;
    let activity: Vec<f64> = (0..blocks)
        .map(|b| {
            signals
                .iter()
                .map(|s| {
                    s[b * TUNING_BLOCK..(b + 1) * TUNING_BLOCK]
                        .windows(2)
                        .map(|w| (w[1] - w[0]) * (w[1] - w[0]))
                        .sum::<f64>()
                })
                .sum()
        })
        .collect();
    let mut ranked: Vec<usize> = (0..blocks).collect();
    ranked.sort_by(|a, b| activity[*b].total_cmp(&activity[*a]).then(a.cmp(b)));
    let mut chosen: Vec<usize> = ranked[..TUNING_BLOCKS / 2].to_vec();
    let spread = TUNING_BLOCKS - chosen.len();
    for i in 0..spread {
        // Evenly spaced, moved on to the next block not chosen yet.
        let mut b = (2 * i + 1) * blocks / (2 * spread);
        while chosen.contains(&b) {
            b = (b + 1) % blocks;
        }
        chosen.push(b);
    }
    chosen.sort_unstable();
    chosen
        .iter()
        .map(|b| b * TUNING_BLOCK..(b + 1) * TUNING_BLOCK)
        .collect()
}

/// [`tuning_ranges`] of one gauge's record, as slices of it.
pub fn tuning_windows(strain: &[f64]) -> Vec<&[f64]> {
    tuning_ranges(&[strain])
        .into_iter()
        .map(|r| &strain[r])
        .collect()
}
