//! The scalar kernel: one gauge with the force (the module docs of `kalman` give the
//! filter).

use super::{
    MAX_LAG, check_finite, likeliest_noise, riccati_doubling, scan_then_golden, stable_closed_loop,
    tuning_windows, widened_std,
};
use crate::error::{Error, Result};
use crate::estimate::theta::Estimate;
use crate::model::ModalModel;
use crate::model::sampled::{Hold, Plant};
use crate::validate::{Bound, check_count};
use nalgebra::{DMatrix, DVector};

/// The estimator's tuning, in physical units.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct KalmanSettings {
    /// Gauge noise standard deviation \[strain\] (white, per sample).
    pub noise_std: f64,
    /// Standard deviation of the force's change per second [N/s]: the random walk steps
    /// by `force_rate_std * tau` per sample.
    pub force_rate_std: f64,
    /// Delay of the reported estimate \[samples\], >= 1; above 1 it is a fixed-lag smoother.
    pub lag: usize,
    /// How the force is held between samples in the model.
    pub hold: Hold,
    /// Add the static strain of the truncated modes as a direct feedthrough
    /// `D = c (L - h) / EI - G_N(0)`, so the model's static gain is the beam's.
    pub static_correction: bool,
}

/// The steady-state augmented Kalman filter (module docs).
#[derive(Clone, Debug)]
pub struct KalmanEstimator {
    /// The steady-state posterior standard deviation of the reported force \[N\].
    force_std: f64,
    /// Spectral radius of the closed loop (checked < 1).
    closed_loop_radius: f64,
    modes: usize,
    lag: usize,
    tau: f64,
    settings: KalmanSettings,
    /// Per mode, scaled: phi (4), gamma0 (2), output (1).
    phi: Vec<[f64; 4]>,
    gamma0: Vec<[f64; 2]>,
    output: Vec<f64>,
    /// Scaled direct feedthrough of u(j) (static correction), 0 without it.
    feedthrough: f64,
    /// Steady-state gain, one per augmented state.
    gain: Vec<f64>,
    /// Scales: x_scaled = D x, u_scaled = u / force_scale, y_scaled = y / noise_std.
    omega: Vec<f64>,
    force_scale: f64,
    /// Model's static gain [strain/N], for the static start.
    static_gain: f64,
    input_gain: Vec<f64>,
    /// A posteriori state, and scratch for the prediction.
    z: Vec<f64>,
    scratch: Vec<f64>,
    /// Innovation variance in scaled units (R = 1).
    innovation_variance: f64,
    sample: Option<u64>,
}

/// The augmented system's matrices (scaled), for the Riccati solvers and the tests.
#[derive(Clone, Debug)]
pub struct Augmented {
    /// Transition A.
    pub a: DMatrix<f64>,
    /// Measurement row C (scaled so that R = 1).
    pub c: DVector<f64>,
    /// Process noise covariance Q (rank one).
    pub q: DMatrix<f64>,
}

/// The per-mode blocks a step uses (scaled): phi, gamma0 and the output gain.
struct ModeBlocks {
    phi: Vec<[f64; 4]>,
    gamma0: Vec<[f64; 2]>,
    output: Vec<f64>,
}

fn scaled_system(
    model: &ModalModel,
    tau: f64,
    s: &KalmanSettings,
) -> Result<(Augmented, ModeBlocks, f64)> {
    let n = model.modes();
    let dim = 2 * n + 1 + s.lag;
    let plant = Plant::new(model, tau, s.hold)?;
    let force_scale = s.force_rate_std * tau;
    let mut a = DMatrix::zeros(dim, dim);
    let mut g = DVector::zeros(dim);
    let mut c = DVector::zeros(dim);
    let (mut phis, mut gammas, mut outputs) = (Vec::new(), Vec::new(), Vec::new());
    for (k, m) in plant.modes().iter().enumerate() {
        let w = model.omega[k];
        // D = diag(omega, 1): D phi D^-1.
        let phi = [m.phi[0][0], m.phi[0][1] * w, m.phi[1][0] / w, m.phi[1][1]];
        let gamma0 = [m.gamma0[0] * w * force_scale, m.gamma0[1] * force_scale];
        let gamma1 = [m.gamma1[0] * w * force_scale, m.gamma1[1] * force_scale];
        let (i, j) = (2 * k, 2 * k + 1);
        a[(i, i)] = phi[0];
        a[(i, j)] = phi[1];
        a[(j, i)] = phi[2];
        a[(j, j)] = phi[3];
        a[(i, 2 * n)] = gamma0[0];
        a[(j, 2 * n)] = gamma0[1];
        if s.hold == Hold::First {
            g[i] = gamma1[0];
            g[j] = gamma1[1];
        }
        let out = m.output / (w * s.noise_std);
        c[i] = out;
        phis.push(phi);
        gammas.push(gamma0);
        outputs.push(out);
    }
    a[(2 * n, 2 * n)] = 1.0;
    g[2 * n] = 1.0;
    if s.static_correction {
        c[2 * n] = model.static_residual() * force_scale / s.noise_std;
    }
    for l in 0..s.lag {
        a[(2 * n + 1 + l, 2 * n + l)] = 1.0;
    }
    let q = &g * g.transpose();
    check_finite(tau, [a.as_slice(), c.as_slice(), q.as_slice()])?;
    let blocks = ModeBlocks {
        phi: phis,
        gamma0: gammas,
        output: outputs,
    };
    Ok((Augmented { a, c, q }, blocks, force_scale))
}

/// The a priori steady-state covariance of the filter Riccati equation
/// `P = A P A^T - A P C^T (C P C^T + 1)^-1 C P A^T + Q`, by structured doubling
/// (quadratic convergence). Errors if it does not converge.
pub fn steady_covariance(sys: &Augmented) -> Result<DMatrix<f64>> {
    riccati_doubling(&sys.a, &sys.c * sys.c.transpose(), &sys.q)
}

impl KalmanEstimator {
    /// The estimator for `model` sampled at tau \[s\] with the tuning `settings`.
    pub fn new(model: &ModalModel, tau: f64, settings: KalmanSettings) -> Result<KalmanEstimator> {
        Bound::POSITIVE.check("tau", tau, "s")?;
        Bound::POSITIVE.check("noise_std", settings.noise_std, "(strain)")?;
        Bound::POSITIVE.check("force_rate_std", settings.force_rate_std, "N/s")?;
        check_count("lag", settings.lag as i64, 1, MAX_LAG)?;
        let (sys, blocks, force_scale) = scaled_system(model, tau, &settings)?;
        let ModeBlocks {
            phi,
            gamma0,
            output,
        } = blocks;
        let p = steady_covariance(&sys)?;
        let pc = &p * &sys.c;
        let s = sys.c.dot(&pc) + 1.0;
        let gain: Vec<f64> = (&pc / s).iter().copied().collect();
        if gain.iter().any(|v| !v.is_finite()) {
            return Err(Error::Numerical("the Kalman gain is not finite".into()));
        }
        let dim = sys.a.nrows();
        // The steady-state filter is stable on a detectable model whatever the transmission
        // zeros (unlike eq. (12), which inverts them): check it rather than assume it.
        let kv = DVector::from_column_slice(&gain);
        let closed = (DMatrix::identity(dim, dim) - kv * sys.c.transpose()) * &sys.a;
        let radius = stable_closed_loop(closed, "the force rate")?;
        // The posterior variance of the reported force slot u(j - lag): P - P C C^T P / s.
        let slot = 2 * model.modes() + settings.lag;
        let posterior = p[(slot, slot)] - pc[slot] * pc[slot] / s;
        let force_std = posterior.max(0.0).sqrt() * force_scale;
        Ok(KalmanEstimator {
            force_std,
            closed_loop_radius: radius,
            modes: model.modes(),
            lag: settings.lag,
            tau,
            settings,
            phi,
            gamma0,
            output,
            feedthrough: sys.c[2 * model.modes()],
            gain,
            omega: model.omega.clone(),
            force_scale,
            static_gain: model.static_gain(),
            input_gain: model.input_gain.clone(),
            z: vec![0.0; dim],
            scratch: vec![0.0; dim],
            innovation_variance: s,
            sample: None,
        })
    }

    /// The standard deviation of the reported force \[N\]: the filter's steady-state
    /// posterior for the sample `lag` periods back, under its own model (white gauge
    /// noise of `noise_std`, a random-walk force of `force_rate_std`). It covers neither
    /// model error nor the uncertainty of the model's parameters.
    pub fn force_std(&self) -> f64 {
        self.force_std
    }

    /// Spectral radius of the closed-loop transition `(I - K C) A` \[1\], below 1 (checked at
    /// construction): how fast the filter forgets its start per sample.
    pub fn closed_loop_radius(&self) -> f64 {
        self.closed_loop_radius
    }

    /// The tuning.
    pub fn settings(&self) -> KalmanSettings {
        self.settings
    }

    /// Sampling period \[s\].
    pub fn tau(&self) -> f64 {
        self.tau
    }

    /// Delay of the reported estimate \[samples\].
    pub fn lag(&self) -> usize {
        self.lag
    }

    /// Steady-state gain (scaled state, scaled measurement).
    pub fn gain(&self) -> &[f64] {
        &self.gain
    }

    /// Steady-state innovation variance [strain^2].
    pub fn innovation_variance(&self) -> f64 {
        self.innovation_variance * self.settings.noise_std * self.settings.noise_std
    }

    /// The scaled augmented system behind the filter (for checks and tests).
    pub fn augmented(&self, model: &ModalModel) -> Result<Augmented> {
        Ok(scaled_system(model, self.tau, &self.settings)?.0)
    }

    /// Closed-loop transition `(I - K C) A` of the a posteriori state (scaled): its
    /// spectral radius below 1 is the filter's stability.
    pub fn closed_loop(&self, model: &ModalModel) -> Result<DMatrix<f64>> {
        let (sys, ..) = scaled_system(model, self.tau, &self.settings)?;
        let k = DVector::from_column_slice(&self.gain);
        let dim = sys.a.nrows();
        Ok((DMatrix::identity(dim, dim) - k * sys.c.transpose()) * sys.a)
    }

    /// Starts at the static equilibrium that explains strain y0 \[strain\], every force
    /// slot at that static force; returns it as the estimate of sample 0.
    pub fn start(&mut self, y0: f64) -> Estimate {
        let force = self.static_force(y0);
        let n = self.modes;
        for k in 0..n {
            let w = self.omega[k];
            self.z[2 * k] = w * self.input_gain[k] * force / (w * w);
            self.z[2 * k + 1] = 0.0;
        }
        for v in self.z[2 * n..].iter_mut() {
            *v = force / self.force_scale;
        }
        self.sample = Some(0);
        Estimate { sample: 0, force }
    }

    /// The static force that explains strain y0 \[N\] (the full static gain, with the
    /// static correction).
    fn static_force(&self, y0: f64) -> f64 {
        y0 / (self.static_gain + self.feedthrough * self.settings.noise_std / self.force_scale)
    }

    /// Consumes strain sample y(j) \[strain\]; returns the estimate of sample j - lag
    /// (sample 0 until j reaches the lag, from the static start).
    #[inline]
    pub fn step(&mut self, y: f64) -> Estimate {
        let Some(prev) = self.sample else {
            return self.start(y);
        };
        self.predict_and_update(y);
        std::mem::swap(&mut self.z, &mut self.scratch);
        self.commit(prev + 1)
    }

    /// [`KalmanEstimator::step`], or None, leaving the filter as it was, where the updated
    /// state would not be finite (a non-finite or overflowing strain). No copy of the
    /// state is taken: the update is built beside it and swapped in only when finite.
    #[inline]
    pub fn try_step(&mut self, y: f64) -> Option<Estimate> {
        let Some(prev) = self.sample else {
            return self.static_force(y).is_finite().then(|| self.start(y));
        };
        // The sum of the updated state is finite only if every entry is (it may also
        // overflow for finite entries near f64::MAX: refused too, conservatively).
        if !self.predict_and_update(y).1.is_finite() {
            return None;
        }
        std::mem::swap(&mut self.z, &mut self.scratch);
        Some(self.commit(prev + 1))
    }

    /// The prediction from `z` and its update by y, written to `scratch`; returns the
    /// innovation (scaled units) and the sum of the updated state.
    #[inline]
    fn predict_and_update(&mut self, y: f64) -> (f64, f64) {
        // The common mode counts as constants, so the loops below unroll (the same
        // operations in the same order for every count).
        match self.modes {
            1 => self.predict_and_update_with(y, 1),
            2 => self.predict_and_update_with(y, 2),
            3 => self.predict_and_update_with(y, 3),
            4 => self.predict_and_update_with(y, 4),
            n => self.predict_and_update_with(y, n),
        }
    }

    /// [`KalmanEstimator::predict_and_update`] with `n` the filter's mode count.
    #[inline(always)]
    fn predict_and_update_with(&mut self, y: f64, n: usize) -> (f64, f64) {
        // Every slice cut to its length once, so the loops below carry no bounds checks.
        let dim = 2 * n + 1 + self.lag;
        let (z, scratch, gain) = (&self.z[..dim], &mut self.scratch[..dim], &self.gain[..dim]);
        let u = z[2 * n];
        let mut predicted = 0.0;
        let modes = scratch[..2 * n]
            .chunks_exact_mut(2)
            .zip(z[..2 * n].chunks_exact(2))
            .zip(self.phi[..n].iter().zip(&self.gamma0[..n]))
            .zip(&self.output[..n]);
        for (((s, q), (p, g)), c) in modes {
            let (a, b) = (q[0], q[1]);
            let na = p[0] * a + p[1] * b + g[0] * u;
            let nb = p[2] * a + p[3] * b + g[1] * u;
            s[0] = na;
            s[1] = nb;
            predicted += c * na;
        }
        scratch[2 * n] = u;
        predicted += self.feedthrough * u;
        for (s, q) in scratch[2 * n + 1..].iter_mut().zip(&z[2 * n..dim - 1]) {
            *s = *q;
        }
        let innovation = y / self.settings.noise_std - predicted;
        let mut sum = 0.0;
        for (s, k) in scratch.iter_mut().zip(gain) {
            *s += k * innovation;
            sum += *s;
        }
        (innovation, sum)
    }

    /// Records sample j as consumed and reports the estimate of sample j - lag.
    #[inline]
    fn commit(&mut self, j: u64) -> Estimate {
        let n = self.modes;
        self.sample = Some(j);
        let reported = j.saturating_sub(self.lag as u64);
        let slot = if j >= self.lag as u64 {
            self.lag
        } else {
            j as usize
        };
        Estimate {
            sample: reported,
            force: self.z[2 * n + slot] * self.force_scale,
        }
    }

    /// The estimate of sample `j - i` after consuming y(j), i in 0..=lag \[N\].
    pub fn lagged_force(&self, i: usize) -> f64 {
        self.z[2 * self.modes + i.min(self.lag)] * self.force_scale
    }

    /// The estimator's modal coordinate i (q_(i+1) for i < N, qdot_(i+1-N) after), in
    /// physical units.
    pub fn modal_coordinate(&self, i: usize) -> f64 {
        let n = self.modes;
        if i < n {
            self.z[2 * i] / self.omega[i]
        } else {
            self.z[2 * (i - n) + 1]
        }
    }

    /// The state in physical units: `[q_1..q_N, qdot_1..qdot_N]` and the force slots
    /// `[u(j), u(j-1), ..., u(j-lag)]` \[N\], to carry it over to another sampling period.
    pub fn physical_state(&self, x: &mut [f64], forces: &mut [f64]) {
        let n = self.modes;
        for k in 0..n {
            x[k] = self.z[2 * k] / self.omega[k];
            x[n + k] = self.z[2 * k + 1];
        }
        for (f, z) in forces.iter_mut().zip(&self.z[2 * n..]) {
            *f = z * self.force_scale;
        }
    }

    /// Loads a physical state (as [`KalmanEstimator::physical_state`] gives) and the
    /// index of the last sample consumed; force slots beyond those given repeat the last.
    pub fn load_physical_state(&mut self, x: &[f64], forces: &[f64], sample: Option<u64>) {
        let n = self.modes;
        for k in 0..n {
            self.z[2 * k] = x[k] * self.omega[k];
            self.z[2 * k + 1] = x[n + k];
        }
        let last = forces.last().copied().unwrap_or(0.0);
        for (i, z) in self.z[2 * n..].iter_mut().enumerate() {
            *z = forces.get(i).copied().unwrap_or(last) / self.force_scale;
        }
        self.sample = sample;
    }

    /// The a posteriori state (scaled; for saving).
    pub fn state(&self) -> &[f64] {
        &self.z
    }

    /// Index of the last sample consumed.
    pub fn sample(&self) -> Option<u64> {
        self.sample
    }

    /// Overwrites the state with one from [`KalmanEstimator::state`] of the same setup.
    pub fn restore(&mut self, state: &[f64], sample: Option<u64>) {
        self.z.copy_from_slice(state);
        self.sample = sample;
    }

    /// Estimates a whole record, aligned: row j is the estimate of sample j. The last
    /// `lag` rows come from the lag slots after the last sample, so they are smoothed
    /// over fewer samples.
    pub fn invert(&mut self, strain: &[f64]) -> Vec<f64> {
        let n = strain.len();
        let mut out = vec![0.0; n];
        let Some((first, rest)) = strain.split_first() else {
            return out;
        };
        out[0] = self.start(*first).force;
        for y in rest {
            let e = self.step(*y);
            out[e.sample as usize] = e.force;
        }
        let last = n - 1;
        for i in 0..self.lag.min(n) {
            out[last - i] = self.lagged_force(i);
        }
        out
    }

    /// Sum over samples after a burn-in of `ln S + e^2 / S` (e the innovation, S its
    /// steady-state variance) for strain record `strain`, in scaled units: the negative
    /// log-likelihood (up to a constant) that tunes the force-rate variance.
    pub fn innovation_nll(&mut self, strain: &[f64], burn_in: usize) -> f64 {
        let mut nll = 0.0;
        let s = self.innovation_variance;
        self.each_innovation(strain, |j, e| {
            if j >= burn_in {
                nll += s.ln() + e * e / s;
            }
        });
        nll
    }

    /// Each sample's innovation divided by its standard deviation \[1\] (0 for sample 0,
    /// where the filter starts): white with unit variance where the record follows the
    /// filter's model, larger where it does not (an impact a random-walk force cannot
    /// follow, unmodelled dynamics).
    pub fn normalised_innovations(&mut self, strain: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; strain.len()];
        let scale = 1.0 / self.innovation_variance.sqrt();
        self.each_innovation(strain, |j, e| out[j + 1] = e * scale);
        out
    }

    /// Each sample's standard deviation \[N\] for the estimates of [`KalmanEstimator::invert`]
    /// on `strain` (the filter is run again from its start): the posterior
    /// [`KalmanEstimator::force_std`], widened where the record departs from the filter's
    /// model by the RMS of the normalised innovations over the samples that carry that
    /// sample's force (a centred window of `lag + 3` samples on either side), when above 1.
    /// Between impacts the record follows the model and this is the posterior; inside an
    /// impact, which a random-walk force cannot follow, it grows with the innovations.
    /// On the finite-element rig of `tests/uncertainty.rs`, 98 % of all samples and 91 % of
    /// those inside impacts lie within 2 sigma (the posterior alone: 97 % and 36 %).
    pub fn force_std_widened(&mut self, strain: &[f64]) -> Vec<f64> {
        let nu = self.normalised_innovations(strain);
        let nu2: Vec<f64> = nu.iter().map(|v| v * v).collect();
        widened_std(self.force_std, &nu2, self.lag)
    }

    /// Runs the filter over `strain` from its static start, calling `f(j, e)` with each
    /// innovation e (scaled units) of sample j + 1 before its update.
    fn each_innovation(&mut self, strain: &[f64], mut f: impl FnMut(usize, f64)) {
        let Some((first, rest)) = strain.split_first() else {
            return;
        };
        let mut prev = self.start(*first).sample;
        // One prediction per sample: its innovation, then the update it makes.
        for (j, y) in rest.iter().enumerate() {
            let (innovation, _) = self.predict_and_update(*y);
            f(j, innovation);
            std::mem::swap(&mut self.z, &mut self.scratch);
            prev += 1;
            self.commit(prev);
        }
    }
}

/// The maximum-likelihood tuning of a record: the gauge noise and the force rate.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Tuning {
    /// Gauge noise standard deviation \[strain\].
    pub noise_std: f64,
    /// Force-rate standard deviation [N/s].
    pub force_rate_std: f64,
}

/// The maximum-likelihood gauge noise and force rate for `strain`, from its innovations.
/// The gain depends only on their ratio, and for a given ratio the likelihood's best
/// noise variance is the mean of `e^2 / S` (e the innovations, S their variance): so a
/// one-dimensional search over the ratio (a coarse scan over twelve decades, then golden
/// section) gives both. `noise_std` fixes the noise instead of estimating it.
pub fn tune(
    model: &ModalModel,
    tau: f64,
    strain: &[f64],
    noise_std: Option<f64>,
    lag: usize,
    hold: Hold,
    static_correction: bool,
) -> Result<Tuning> {
    if strain.len() < 64 {
        return Err(Error::Refused(format!(
            "tuning the estimator needs at least 64 samples, the record has {}",
            strain.len()
        )));
    }
    if strain.iter().any(|v| !v.is_finite()) {
        return Err(Error::Refused(
            "the strain record holds a non-finite value".into(),
        ));
    }
    // A long record's likelihood is summed over blocks of it, each with its own burn-in.
    let windows = tuning_windows(strain);
    let burn_in = |w: &[f64]| (w.len() / 20).max(8);
    let scale = strain
        .iter()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    // Any noise level for the search; only the ratio matters to the gain. The estimated
    // noise is bounded below by the record's quantisation (or 1e-9 of its peak): else a
    // model that follows every wiggle drives it to zero.
    let sigma0 = noise_std.unwrap_or(1e-3 * scale);
    let floor =
        crate::estimate::theta::alpha::adc_step(strain).map_or(1e-9 * scale, |q| q / 12f64.sqrt());
    let reference = sigma0 / model.static_gain().abs() / tau;
    let counted: f64 = windows
        .iter()
        .map(|w| (w.len() - 1).saturating_sub(burn_in(w)) as f64)
        .sum();
    let evaluate = |log_ratio: f64| -> (f64, f64) {
        let settings = KalmanSettings {
            noise_std: sigma0,
            force_rate_std: reference * 10f64.powf(log_ratio),
            lag,
            hold,
            static_correction,
        };
        let Ok(mut k) = KalmanEstimator::new(model, tau, settings) else {
            return (f64::INFINITY, 1.0);
        };
        let s = k.innovation_variance;
        let nll: f64 = windows
            .iter()
            .map(|w| k.innovation_nll(w, burn_in(w)))
            .sum();
        let sum_sq = nll - counted * s.ln();
        // sum_sq = sum e^2 / S in scaled units.
        let kappa = sum_sq / counted;
        let nll = match noise_std {
            Some(_) => sum_sq + counted * s.ln(),
            None if sigma0 * sigma0 * kappa >= floor * floor => counted * (kappa.ln() + s.ln()),
            None => {
                // At the floor: sigma is fixed there, kappa = (floor / sigma0)^2.
                let r = (floor / sigma0).powi(2);
                counted * (r.ln() + s.ln()) + sum_sq / r
            }
        };
        // NaN (possibly negative, which total_cmp would rank first) counts as infinite.
        (if nll.is_finite() { nll } else { f64::INFINITY }, kappa)
    };
    let log_ratio = scan_then_golden(&|x| evaluate(x).0, 40).ok_or_else(|| {
        Error::Numerical("the innovation likelihood is not finite for any force rate".into())
    })?;
    let (_, kappa) = evaluate(log_ratio);
    let sigma = likeliest_noise(noise_std, sigma0, kappa, floor)?;
    Ok(Tuning {
        noise_std: sigma,
        force_rate_std: reference * 10f64.powf(log_ratio) * sigma / sigma0,
    })
}
