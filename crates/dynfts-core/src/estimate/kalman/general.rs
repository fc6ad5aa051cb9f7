//! The p x m kernel of the augmented Kalman filter: the scalar kernel
//! (`scalar.rs`; the module docs give the reasons for the filter) with m random-walk loads and
//! p measurements.
//!
//! Scaled state `z = [x; u(j); u(j-1); ...; u(j-lag)]`, x = (omega_k q_k, qdot_k) per
//! mode, each load over its random-walk step `rate_j tau`; every gauge's strain over its
//! noise, so R = I. Each mode is sampled exactly once with unit input (first- or
//! zero-order hold) and its input columns are the modal gains of the loads; the static
//! strain of the truncated modes, `D = full_static_gain - G_N(0)` (p x m), is a direct
//! feedthrough of u(j). The steady-state covariance comes from the same structured
//! doubling; the closed loop `(I - K C) A` is checked to be stable. A step is a dense
//! prediction, p innovations and one gain product, into buffers made at construction.

use super::{check_finite, likeliest_noise, riccati_doubling, stable_closed_loop};
use crate::error::{Error, Result};
use crate::model::ModalModel;
use crate::model::multi::MultiModel;
use crate::model::sampled::{Hold, Plant};
use crate::validate::{Bound, check_count};
use nalgebra::{DMatrix, DVector};

/// The tuning, in physical units.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MultiSettings {
    /// Noise standard deviation of each gauge \[strain\].
    pub noise_std: Vec<f64>,
    /// Rate standard deviation of each load [N/s, N m/s].
    pub rate_std: Vec<f64>,
    /// Delay of the reported estimate \[samples\], >= 1.
    pub lag: usize,
    /// The hold of the loads between samples in the model.
    pub hold: Hold,
}

/// The steady-state filter.
#[derive(Clone, Debug)]
pub struct MultiKalman {
    /// Each load's steady-state posterior standard deviation [N, N m].
    load_std: Vec<f64>,
    settings: MultiSettings,
    tau: f64,
    modes: usize,
    loads: usize,
    gauges: usize,
    closed_loop_radius: f64,
    /// Load scales rate_j tau.
    load_scale: Vec<f64>,
    /// The quasi-static solve (m x p) and the modes' data, for the static start.
    quasi_static: DMatrix<f64>,
    omega: Vec<f64>,
    input_gain: DMatrix<f64>,
    /// The structure a step uses: per mode its 2x2 transition (row-major) and its input
    /// columns (2 x m, row-major), the measurement's modal and load parts (p x N,
    /// p x m), and the gain row-major (dim x p).
    phi: Vec<[f64; 4]>,
    gamma: Vec<f64>,
    c_modal: Vec<f64>,
    c_load: Vec<f64>,
    gain_rows: Vec<f64>,
    z: DVector<f64>,
    predicted: DVector<f64>,
    innovation: DVector<f64>,
    /// Steady-state innovation covariance (scaled) and its log-determinant and inverse.
    innovation_inverse: DMatrix<f64>,
    innovation_log_det: f64,
    sample: Option<u64>,
}

/// The scaled augmented system: transition, measurement, process noise, load scales.
struct Scaled {
    a: DMatrix<f64>,
    c: DMatrix<f64>,
    q: DMatrix<f64>,
    load_scale: Vec<f64>,
}

/// The scaled augmented system (module docs).
fn scaled_system(model: &MultiModel, tau: f64, s: &MultiSettings) -> Result<Scaled> {
    let (n, m, p) = (model.modes(), model.inputs(), model.outputs());
    let dim = 2 * n + m * (1 + s.lag);
    // Each mode with unit input gain: the columns for load j are these times b_kj.
    let unit = ModalModel {
        beam: model.beam,
        h: model.gauges[0].position,
        c: 1.0,
        full_static_gain: 1.0,
        omega: model.omega.clone(),
        zeta: model.zeta.clone(),
        input_gain: vec![1.0; n],
        output_gain: vec![1.0; n],
    };
    let plant = Plant::new(&unit, tau, s.hold)?;
    let load_scale: Vec<f64> = s.rate_std.iter().map(|r| r * tau).collect();
    let mut a = DMatrix::zeros(dim, dim);
    let mut g = DMatrix::zeros(dim, m);
    let mut c = DMatrix::zeros(p, dim);
    for (k, pm) in plant.modes().iter().enumerate() {
        let w = model.omega[k];
        let (i, j) = (2 * k, 2 * k + 1);
        a[(i, i)] = pm.phi[0][0];
        a[(i, j)] = pm.phi[0][1] * w;
        a[(j, i)] = pm.phi[1][0] / w;
        a[(j, j)] = pm.phi[1][1];
        for l in 0..m {
            let b = model.input_gain[(k, l)] * load_scale[l];
            a[(i, 2 * n + l)] = pm.gamma0[0] * w * b;
            a[(j, 2 * n + l)] = pm.gamma0[1] * b;
            if s.hold == Hold::First {
                g[(i, l)] = pm.gamma1[0] * w * b;
                g[(j, l)] = pm.gamma1[1] * b;
            }
        }
        for r in 0..p {
            c[(r, i)] = model.output_gain[(r, k)] / (w * s.noise_std[r]);
        }
    }
    let residual = model.full_static_gain() - model.static_gain();
    for l in 0..m {
        a[(2 * n + l, 2 * n + l)] = 1.0;
        g[(2 * n + l, l)] = 1.0;
        for r in 0..p {
            c[(r, 2 * n + l)] = residual[(r, l)] * load_scale[l] / s.noise_std[r];
        }
        for lag in 0..s.lag {
            a[(2 * n + m * (lag + 1) + l, 2 * n + m * lag + l)] = 1.0;
        }
    }
    let q = &g * g.transpose();
    check_finite(tau, [a.as_slice(), c.as_slice(), q.as_slice()])?;
    Ok(Scaled {
        a,
        c,
        q,
        load_scale,
    })
}

impl MultiKalman {
    /// The filter for `model` sampled at tau \[s\].
    pub fn new(model: &MultiModel, tau: f64, settings: MultiSettings) -> Result<MultiKalman> {
        Bound::POSITIVE.check("tau", tau, "s")?;
        check_count("lag", settings.lag as i64, 1, super::MAX_LAG)?;
        settings.check_sizes(model.outputs(), model.inputs())?;
        for (i, v) in settings.noise_std.iter().enumerate() {
            Bound::POSITIVE.check(&format!("noise_std[{}]", i + 1), *v, "(strain)")?;
        }
        for (i, v) in settings.rate_std.iter().enumerate() {
            Bound::POSITIVE.check(&format!("rate_std[{}]", i + 1), *v, "(load/s)")?;
        }
        let quasi_static = model.quasi_static_solver()?;
        let Scaled {
            a,
            c,
            q,
            load_scale,
        } = scaled_system(model, tau, &settings)?;
        let p = riccati_doubling(&a, c.transpose() * &c, &q)?;
        let dim = a.nrows();
        let s = &c * &p * c.transpose() + DMatrix::identity(model.outputs(), model.outputs());
        let s_inv = s
            .clone()
            .try_inverse()
            .ok_or_else(|| Error::Numerical("the innovation covariance is singular".into()))?;
        let gain = &p * c.transpose() * &s_inv;
        let closed = (DMatrix::identity(dim, dim) - &gain * &c) * &a;
        let radius = stable_closed_loop(closed, "the load rates")?;
        // The posterior covariance P - K C P, at the reported slots of the loads.
        let posterior = &p - &gain * &c * &p;
        let first = 2 * model.modes() + settings.lag * model.inputs();
        let load_std = (0..model.inputs())
            .map(|l| posterior[(first + l, first + l)].max(0.0).sqrt() * load_scale[l])
            .collect();
        let log_det = s.determinant().ln();
        let (n, m, pp) = (model.modes(), model.inputs(), model.outputs());
        let phi = (0..n)
            .map(|k| {
                let (i, j) = (2 * k, 2 * k + 1);
                [a[(i, i)], a[(i, j)], a[(j, i)], a[(j, j)]]
            })
            .collect();
        let mut gamma = vec![0.0; n * 2 * m];
        for k in 0..n {
            for l in 0..m {
                gamma[k * 2 * m + l] = a[(2 * k, 2 * n + l)];
                gamma[k * 2 * m + m + l] = a[(2 * k + 1, 2 * n + l)];
            }
        }
        let c_modal = (0..pp * n).map(|x| c[(x / n, 2 * (x % n))]).collect();
        let c_load = (0..pp * m).map(|x| c[(x / m, 2 * n + x % m)]).collect();
        let gain_rows = (0..dim * pp).map(|x| gain[(x / pp, x % pp)]).collect();
        Ok(MultiKalman {
            load_std,
            phi,
            gamma,
            c_modal,
            c_load,
            gain_rows,
            tau,
            modes: model.modes(),
            loads: model.inputs(),
            gauges: model.outputs(),
            closed_loop_radius: radius,
            load_scale,
            quasi_static,
            omega: model.omega.clone(),
            input_gain: model.input_gain.clone(),
            z: DVector::zeros(dim),
            predicted: DVector::zeros(dim),
            innovation: DVector::zeros(model.outputs()),
            innovation_inverse: s_inv,
            innovation_log_det: log_det,
            settings,
            sample: None,
        })
    }

    /// Each load's standard deviation [N, N m]: the filter's steady-state posterior for
    /// the sample `lag` periods back, under its own model; it covers neither model error
    /// nor the uncertainty of the model's parameters.
    pub fn load_std(&self) -> &[f64] {
        &self.load_std
    }

    /// Spectral radius of the closed loop \[1\], below 1.
    pub fn closed_loop_radius(&self) -> f64 {
        self.closed_loop_radius
    }

    /// Sampling period \[s\].
    pub fn tau(&self) -> f64 {
        self.tau
    }

    /// The tuning.
    pub fn settings(&self) -> &MultiSettings {
        &self.settings
    }

    /// Starts at the static equilibrium of the first strains `y0` (p values): the
    /// least-squares static loads, every lag slot at them; returns them.
    pub fn start(&mut self, y0: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.loads];
        self.start_into(y0, &mut out);
        out
    }

    /// [`MultiKalman::start`] into `out` (m values), allocating nothing.
    pub fn start_into(&mut self, y0: &[f64], out: &mut [f64]) {
        for (l, o) in out.iter_mut().enumerate() {
            *o = (0..self.gauges)
                .map(|i| self.quasi_static[(l, i)] * y0[i])
                .sum();
        }
        let n = self.modes;
        for k in 0..n {
            let w = self.omega[k];
            let q: f64 = (0..self.loads)
                .map(|l| self.input_gain[(k, l)] * out[l])
                .sum::<f64>()
                / (w * w);
            self.z[2 * k] = w * q;
            self.z[2 * k + 1] = 0.0;
        }
        for slot in 0..=self.settings.lag {
            for (l, u) in out.iter().enumerate() {
                self.z[2 * n + slot * self.loads + l] = u / self.load_scale[l];
            }
        }
        self.sample = Some(0);
    }

    /// The state (scaled) and its sample, to save, undo or carry over.
    pub fn state(&self) -> (&[f64], Option<u64>) {
        (self.z.as_slice(), self.sample)
    }

    /// Restores [`MultiKalman::state`]'s values (the length must match).
    pub fn restore(&mut self, z: &[f64], sample: Option<u64>) {
        self.z.copy_from_slice(z);
        self.sample = sample;
    }

    /// The load scales rate_j tau of the scaled state (to carry it to another period).
    pub fn load_scale(&self) -> &[f64] {
        &self.load_scale
    }

    /// Sampling-period-free copy of the state: x as is, loads in physical units.
    pub fn physical_state(&self, out: &mut [f64]) {
        let n = 2 * self.modes;
        out.copy_from_slice(self.z.as_slice());
        for (i, v) in out[n..].iter_mut().enumerate() {
            *v *= self.load_scale[i % self.loads];
        }
    }

    /// Loads [`MultiKalman::physical_state`]'s values into this filter's scaling.
    pub fn load_physical_state(&mut self, x: &[f64], sample: Option<u64>) {
        let n = 2 * self.modes;
        self.z.copy_from_slice(x);
        for i in n..self.z.len() {
            self.z[i] /= self.load_scale[(i - n) % self.loads];
        }
        self.sample = sample;
    }

    /// Consumes the strains y(j) (p values); writes the loads of sample j - lag into
    /// `out` (m values) and returns that sample.
    pub fn step(&mut self, y: &[f64], out: &mut [f64]) -> u64 {
        let Some(prev) = self.sample else {
            self.start_into(y, out);
            return 0;
        };
        self.predict_and_update(y);
        std::mem::swap(&mut self.z, &mut self.predicted);
        self.commit(prev + 1, out)
    }

    /// [`MultiKalman::step`], or None, leaving the filter (and `out`) as they were, where
    /// the updated state would not be finite. The update is built beside the state and
    /// swapped in only when finite, so no copy of the state is taken.
    pub fn try_step(&mut self, y: &[f64], out: &mut [f64]) -> Option<u64> {
        let Some(prev) = self.sample else {
            let mut loads = [0.0; 2];
            let loads = &mut loads[..out.len()];
            self.start_into(y, loads);
            if loads.iter().any(|v| !v.is_finite()) {
                self.sample = None;
                return None;
            }
            out.copy_from_slice(loads);
            return Some(0);
        };
        // The sum is finite only if every entry is (or refuses a finite overflow).
        if !self.predict_and_update(y) {
            return None;
        }
        std::mem::swap(&mut self.z, &mut self.predicted);
        Some(self.commit(prev + 1, out))
    }

    /// The prediction, updated by the innovation of y, in `predicted`; returns whether
    /// every entry is finite.
    fn predict_and_update(&mut self, y: &[f64]) -> bool {
        self.predict_and_innovate(y);
        self.update()
    }

    /// The prediction in `predicted` updated by the innovation in `innovation`; returns
    /// whether every entry is finite. The gauge count is a constant of each back end, so
    /// the gain row's products unroll.
    fn update(&mut self) -> bool {
        match self.gauges {
            1 => self.update_with::<1>(),
            2 => self.update_with::<2>(),
            3 => self.update_with::<3>(),
            4 => self.update_with::<4>(),
            _ => self.update_any(),
        }
    }

    fn update_any(&mut self) -> bool {
        let p = self.gauges;
        let (pred, e) = (self.predicted.as_mut_slice(), self.innovation.as_slice());
        let mut finite = true;
        for (pi, g) in pred.iter_mut().zip(self.gain_rows.chunks_exact(p)) {
            let mut acc = *pi;
            for r in 0..p {
                acc += g[r] * e[r];
            }
            *pi = acc;
            finite &= acc.is_finite();
        }
        finite
    }

    fn update_with<const P: usize>(&mut self) -> bool {
        let (pred, e) = (self.predicted.as_mut_slice(), self.innovation.as_slice());
        let e: &[f64; P] = e.try_into().expect("one innovation per gauge");
        // Finiteness checked entry by entry (no chain of additions through the state).
        let mut finite = true;
        for (pi, g) in pred.iter_mut().zip(self.gain_rows.chunks_exact(P)) {
            let mut acc = *pi;
            for r in 0..P {
                acc += g[r] * e[r];
            }
            *pi = acc;
            finite &= acc.is_finite();
        }
        finite
    }

    /// Records sample j as consumed and writes the loads of sample j - lag; returns j - lag.
    fn commit(&mut self, j: u64, out: &mut [f64]) -> u64 {
        self.sample = Some(j);
        let lag = self.settings.lag as u64;
        let slot = if j >= lag {
            self.settings.lag
        } else {
            j as usize
        };
        for (l, o) in out.iter_mut().enumerate() {
            *o = self.z[2 * self.modes + slot * self.loads + l] * self.load_scale[l];
        }
        j.saturating_sub(lag)
    }

    /// The prediction from the current state and the innovation of y.
    /// By the structure (module docs): each mode's 2x2 block and input columns, the
    /// loads held, the lag slots shifted; the measurement from q and u(j).
    fn predict_and_innovate(&mut self, y: &[f64]) {
        // The load count is a constant of each back end, so the input columns unroll.
        match self.loads {
            1 => self.predict_and_innovate_with::<1>(y),
            _ => self.predict_and_innovate_with::<2>(y),
        }
    }

    fn predict_and_innovate_with<const M: usize>(&mut self, y: &[f64]) {
        let n = self.modes;
        let z = self.z.as_slice();
        let pred = self.predicted.as_mut_slice();
        let u: &[f64; M] = z[2 * n..2 * n + M].try_into().expect("M loads");
        for (k, (ph, g)) in self
            .phi
            .iter()
            .zip(self.gamma.chunks_exact(2 * M))
            .enumerate()
            .take(n)
        {
            let (a, b) = (z[2 * k], z[2 * k + 1]);
            let (mut na, mut nb) = (ph[0] * a + ph[1] * b, ph[2] * a + ph[3] * b);
            for l in 0..M {
                na += g[l] * u[l];
                nb += g[M + l] * u[l];
            }
            pred[2 * k] = na;
            pred[2 * k + 1] = nb;
        }
        // The loads held; the lag slots shifted by one sample (slot s from slot s - 1).
        let slots = self.settings.lag;
        pred[2 * n..2 * n + M].copy_from_slice(u);
        pred[2 * n + M..2 * n + (slots + 1) * M].copy_from_slice(&z[2 * n..2 * n + slots * M]);
        for (r, e) in self.innovation.iter_mut().enumerate() {
            let mut acc = y[r] / self.settings.noise_std[r];
            for k in 0..n {
                acc -= self.c_modal[r * n + k] * pred[2 * k];
            }
            for l in 0..M {
                acc -= self.c_load[r * M + l] * pred[2 * n + l];
            }
            *e = acc;
        }
    }

    /// Loads of sample j - i after consuming y(j), i in 0..=lag.
    pub fn lagged(&self, i: usize, out: &mut [f64]) {
        for (l, o) in out.iter_mut().enumerate() {
            *o = self.z[2 * self.modes + i * self.loads + l] * self.load_scale[l];
        }
    }

    /// Estimates a record (`strain[i]` the samples of gauge i), aligned: `out[l][j]` is
    /// load l at sample j (the last `lag` from the lag slots).
    pub fn invert(&mut self, strain: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let n = strain.first().map_or(0, |s| s.len());
        let mut out = vec![vec![0.0; n]; self.loads];
        if n == 0 {
            return out;
        }
        let mut y = vec![0.0; self.gauges];
        let mut u = vec![0.0; self.loads];
        for j in 0..n {
            for (i, s) in strain.iter().enumerate() {
                y[i] = s[j];
            }
            let at = self.step(&y, &mut u) as usize;
            for l in 0..self.loads {
                out[l][at] = u[l];
            }
        }
        for i in 0..self.settings.lag.min(n) {
            self.lagged(i, &mut u);
            for l in 0..self.loads {
                out[l][n - 1 - i] = u[l];
            }
        }
        out
    }

    /// Sum over samples after `burn_in` of `e^T S^-1 e` (scaled), the innovations'
    /// quadratic form, and the count: with `ln det S` the negative log-likelihood.
    fn innovation_sum(&mut self, strain: &[Vec<f64>], burn_in: usize) -> (f64, usize) {
        let (mut sum, mut count) = (0.0, 0);
        self.each_innovation_form(strain, |j, q| {
            if j > burn_in {
                sum += q;
                count += 1;
            }
        });
        (sum, count)
    }

    /// Each load's standard deviation per sample [N, N m] for the estimates of
    /// [`MultiKalman::invert`] on `strain` (the filter is run again from its start): the
    /// posterior [`MultiKalman::load_std`], widened where the record departs from the
    /// filter's model by the innovations' quadratic form per gauge, `e^T S^-1 e / p` (unit
    /// mean under the model), as one gauge's filter does
    /// ([`super::KalmanEstimator::force_std_widened`]).
    pub fn load_std_widened(&mut self, strain: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let n = strain.first().map_or(0, |s| s.len());
        let mut nu2 = vec![0.0; n];
        let p = self.gauges as f64;
        self.each_innovation_form(strain, |j, q| nu2[j] = q / p);
        let lag = self.settings.lag;
        self.load_std
            .iter()
            .map(|s| super::widened_std(*s, &nu2, lag))
            .collect()
    }

    /// Runs the filter over `strain` from the first sample's static state, calling
    /// `f(j, q)` with the innovations' quadratic form `e^T S^-1 e` of each sample j >= 1
    /// before its update.
    fn each_innovation_form(&mut self, strain: &[Vec<f64>], mut f: impl FnMut(usize, f64)) {
        let n = strain.first().map_or(0, |s| s.len());
        // Each record (or block of one) starts from its own first sample's static state.
        self.sample = None;
        let mut y = vec![0.0; self.gauges];
        let mut u = vec![0.0; self.loads];
        for j in 0..n {
            for (i, s) in strain.iter().enumerate() {
                y[i] = s[j];
            }
            let Some(prev) = self.sample else {
                self.step(&y, &mut u);
                continue;
            };
            // One prediction per sample: its innovation's form, then the update it makes.
            self.predict_and_innovate(&y);
            f(
                j,
                self.innovation
                    .dot(&(&self.innovation_inverse * &self.innovation)),
            );
            self.update();
            std::mem::swap(&mut self.z, &mut self.predicted);
            self.commit(prev + 1, &mut u);
        }
    }
}

/// Maximum-likelihood tuning (module `kalman`'s method, per load): the gauges share one
/// noise level (the same A/D), whose best value for given rate ratios is the mean of
/// `e^T S^-1 e / p`, so the search runs over the m log-ratios, in turn (a coarse scan
/// then golden section), twice. `noise_std` fixes the noise.
pub fn tune_multi(
    model: &MultiModel,
    tau: f64,
    strain: &[Vec<f64>],
    noise_std: Option<f64>,
    lag: usize,
) -> Result<MultiSettings> {
    let n = strain.first().map_or(0, |s| s.len());
    if n < 64 {
        return Err(Error::Refused(format!(
            "tuning the estimator needs at least 64 samples, the record has {n}"
        )));
    }
    if strain.iter().flatten().any(|v| !v.is_finite()) {
        return Err(Error::Refused(
            "the strain record holds a non-finite value".into(),
        ));
    }
    let (p, m) = (model.outputs(), model.inputs());
    // A long record's likelihood is summed over blocks of it, each with its own burn-in.
    let refs: Vec<&[f64]> = strain.iter().map(|s| s.as_slice()).collect();
    let ranges = super::tuning_ranges(&refs);
    let windows: Vec<Vec<Vec<f64>>> = if ranges.len() == 1 {
        Vec::new()
    } else {
        ranges
            .iter()
            .map(|r| strain.iter().map(|s| s[r.clone()].to_vec()).collect())
            .collect()
    };
    let burn_in = |len: usize| (len / 20).max(8);
    let scale = strain
        .iter()
        .flatten()
        .fold(0.0f64, |a, v| a.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    let sigma0 = noise_std.unwrap_or(1e-3 * scale);
    let floor = strain
        .iter()
        .filter_map(|s| crate::estimate::theta::alpha::adc_step(s))
        .fold(1e-9 * scale, |a, q| a.max(q / 12f64.sqrt()));
    // Reference rates: a load step of the record's static size per sample.
    let gain = model.full_static_gain();
    let reference: Vec<f64> = (0..m)
        .map(|l| {
            let g = (0..p).map(|i| gain[(i, l)].abs()).fold(0.0, f64::max);
            sigma0 / g.max(f64::MIN_POSITIVE) / tau
        })
        .collect();
    let settings = |logs: &[f64], sigma: f64| MultiSettings {
        noise_std: vec![sigma; p],
        rate_std: (0..m)
            .map(|l| reference[l] * 10f64.powf(logs[l]) * sigma / sigma0)
            .collect(),
        lag,
        hold: Hold::First,
    };
    // The negative log-likelihood with the noise concentrated out (or fixed).
    let evaluate = |logs: &[f64]| -> (f64, f64) {
        let Ok(mut k) = MultiKalman::new(model, tau, settings(logs, sigma0)) else {
            return (f64::INFINITY, 1.0);
        };
        let (sum, count) = if windows.is_empty() {
            k.innovation_sum(strain, burn_in(n))
        } else {
            windows.iter().fold((0.0, 0), |(s, c), w| {
                let (ws, wc) = k.innovation_sum(w, burn_in(w[0].len()));
                (s + ws, c + wc)
            })
        };
        let (count, ld) = (count as f64, k.innovation_log_det);
        let kappa = sum / (count * p as f64);
        let nll = match noise_std {
            Some(_) => sum + count * ld,
            None if sigma0 * sigma0 * kappa >= floor * floor => {
                count * (p as f64 * kappa.ln() + ld)
            }
            None => {
                let r = (floor / sigma0).powi(2);
                count * (p as f64 * r.ln() + ld) + sum / r
            }
        };
        (if nll.is_finite() { nll } else { f64::INFINITY }, kappa)
    };
    let mut logs = vec![0.0; m];
    for _round in 0..2 {
        for l in 0..m {
            let at = |x: f64, logs: &[f64]| {
                let mut t = logs.to_vec();
                t[l] = x;
                evaluate(&t).0
            };
            logs[l] = super::scan_then_golden(&|x| at(x, &logs), 30).ok_or_else(|| {
                Error::Numerical("the innovation likelihood is not finite for any load rate".into())
            })?;
        }
    }
    let (_, kappa) = evaluate(&logs);
    let sigma = likeliest_noise(noise_std, sigma0, kappa, floor)?;
    Ok(settings(&logs, sigma))
}
