//! The stream's back end for several gauges or the moment: eq. (12)'s dense map (at a
//! given or the automatic alpha) or the p x m Kalman filter, built at the first step
//! (when the sampling period is known) and rebuilt, with the state carried over, when the
//! period (or eq. (12)'s alpha) changes.

use super::{StepError, StreamMethod, nearest_on_grid};
use crate::error::{Error, Result};
use crate::estimate::kalman::MultiKalman;
use crate::estimate::theta::MultiTheta;
use crate::estimate::theta::TAU_MATCH;
use crate::estimate::theta::alpha::{ONLINE_GRID, OnlineAlpha, online_alpha};
use crate::model::multi::MultiModel;
use nalgebra::{DMatrix, DVector};

/// The automatic alpha at one sampling period: the choice, and eq. (12) at each point of
/// its grid (None where unstable, so no candidate).
#[derive(Clone, Debug)]
struct Auto {
    chooser: OnlineAlpha,
    grid: Vec<Option<MultiTheta>>,
}

/// eq. (12) on `model` at tau \[s\] for each point of the automatic alpha's grid.
fn grid_at(model: &MultiModel, tau: f64) -> Vec<Option<MultiTheta>> {
    (0..ONLINE_GRID)
        .map(|k| MultiTheta::new(model, tau, online_alpha(k)).ok())
        .collect()
}

/// The several-gauge stream (module docs).
#[derive(Clone, Debug)]
pub(super) struct Gauges {
    model: MultiModel,
    method: StreamMethod,
    /// The quasi-static solve (m x p), and the N-mode model's (the start's).
    quasi_static: DMatrix<f64>,
    static_solve: DMatrix<f64>,
    theta: Option<(MultiTheta, f64, f64)>,
    /// With the automatic alpha: the choice and eq. (12) at each of its grid points,
    /// built at the first step (when tau is known) and again when tau changes.
    auto: Option<Box<Auto>>,
    kalman: Option<MultiKalman>,
    /// eq. (12)'s state [x; u] (also the static start of both), its next value, and the
    /// previous strains.
    w: DVector<f64>,
    next: DVector<f64>,
    y_prev: DVector<f64>,
    sample: u64,
}

impl Gauges {
    /// A stream on `model` (refused when the gauges cannot tell the loads apart).
    pub(super) fn new(model: MultiModel, method: StreamMethod) -> Result<Gauges> {
        let quasi_static = model.quasi_static_solver()?;
        let static_solve = model
            .static_gain()
            .svd(true, true)
            .pseudo_inverse(0.0)
            .map_err(|e| Error::Numerical(e.to_string()))?;
        let (p, m) = (model.outputs(), model.inputs());
        let dim_w = 2 * model.modes() + m;
        Ok(Gauges {
            quasi_static,
            static_solve,
            theta: None,
            auto: None,
            kalman: None,
            w: DVector::zeros(dim_w),
            next: DVector::zeros(dim_w),
            y_prev: DVector::zeros(p),
            sample: 0,
            model,
            method,
        })
    }

    /// The model.
    pub(super) fn model(&self) -> &MultiModel {
        &self.model
    }

    /// The estimator.
    pub(super) fn method(&self) -> &StreamMethod {
        &self.method
    }

    /// Takes the first samples (again): the static equilibrium of strains `y0`; writes
    /// the loads into `out` (eq. (12)'s N-mode static solve, or the Kalman filter's full
    /// static one).
    pub(super) fn start(&mut self, y0: &[f64], out: &mut [f64]) {
        self.y_prev.copy_from_slice(y0);
        self.sample = 0;
        let n = self.model.modes();
        let m = self.model.inputs();
        // The N-mode static solve, the start eq. (12) and the filter take alike.
        for (l, o) in out.iter_mut().enumerate().take(m) {
            self.w[2 * n + l] = (0..y0.len())
                .map(|i| self.static_solve[(l, i)] * y0[i])
                .sum();
            *o = self.w[2 * n + l];
        }
        for k in 0..n {
            let q: f64 = (0..m)
                .map(|l| self.model.input_gain[(k, l)] * self.w[2 * n + l])
                .sum();
            self.w[k] = q / (self.model.omega[k] * self.model.omega[k]);
            self.w[n + k] = 0.0;
        }
        self.kalman = None;
        self.auto = None;
        // The Kalman filter's static answer is the full static gain's (its correction D
        // holds the modes left out), which its steps continue from.
        if let StreamMethod::Kalman(_) = self.method {
            self.quasi_static(y0, &mut out[..m]);
        }
    }

    /// Each load's standard deviation [N, N m]: the Kalman filter's steady-state
    /// posterior ([`MultiKalman::load_std`]) once it is built (at the first step), else
    /// None (eq. (12) gives none).
    pub(super) fn load_std(&self) -> Option<&[f64]> {
        self.kalman.as_ref().map(|k| k.load_std())
    }

    /// Modal coordinate q_k (`velocity`: its rate) of the running estimator, k 0-based;
    /// 0 beyond N.
    pub(super) fn modal_coordinate(&self, k: usize, velocity: bool) -> f64 {
        let n = self.model.modes();
        if k >= n {
            return 0.0;
        }
        match &self.kalman {
            Some(kf) => {
                let z = kf.state().0;
                if velocity {
                    z[2 * k + 1]
                } else {
                    z[2 * k] / self.model.omega[k]
                }
            }
            None => self.w[k + if velocity { n } else { 0 }],
        }
    }

    /// The quasi-static loads of strains `y` into `out`.
    pub(super) fn quasi_static(&self, y: &[f64], out: &mut [f64]) {
        let (m, a) = (self.quasi_static.nrows(), self.quasi_static.as_slice());
        for (l, o) in out.iter_mut().enumerate() {
            // Column-major: row l is every m-th element from l.
            let mut acc = 0.0;
            for (i, yi) in y.iter().enumerate() {
                acc += a[l + i * m] * yi;
            }
            *o = acc;
        }
    }

    /// Samples between a strain and the loads that answer it.
    pub(super) fn delay(&self) -> usize {
        match &self.method {
            StreamMethod::Kalman(s) => s.lag,
            _ => 0,
        }
    }

    /// Takes strains `y` sampled tau \[s\] after the previous ones (eq. (12) at alpha);
    /// writes the loads into `out`. On error nothing changed.
    pub(super) fn step(
        &mut self,
        y: &[f64],
        tau: f64,
        alpha: f64,
        out: &mut [f64],
    ) -> std::result::Result<(), StepError> {
        match self.method {
            StreamMethod::Kalman(_) => self.kalman_step(y, tau, out),
            _ => self.seed_step(y, tau, alpha, out),
        }
    }

    fn seed_step(
        &mut self,
        y: &[f64],
        tau: f64,
        alpha: f64,
        out: &mut [f64],
    ) -> std::result::Result<(), StepError> {
        let theta = match self.method {
            StreamMethod::SeedAuto { noise_std } => {
                let stale = self.auto.as_ref().is_none_or(|a| {
                    let t = a.chooser.tau();
                    (tau - t).abs() > TAU_MATCH * t
                });
                if stale {
                    self.build_auto(tau, alpha, noise_std)?;
                }
                let auto = self.auto.as_mut().expect("built above");
                let k = auto.chooser.push(y);
                auto.grid[k]
                    .as_ref()
                    .expect("the choice takes stable points only")
            }
            _ => {
                let stale = self
                    .theta
                    .as_ref()
                    .is_none_or(|(_, t, a)| *a != alpha || (tau - t).abs() > TAU_MATCH * t);
                if stale {
                    let theta = MultiTheta::new(&self.model, tau, alpha)
                        .map_err(|error| StepError::Build { tau, error })?;
                    self.theta = Some((theta, tau, alpha));
                }
                &self.theta.as_ref().expect("built above").0
            }
        };
        theta.step_into(
            self.w.as_slice(),
            y,
            self.y_prev.as_slice(),
            self.next.as_mut_slice(),
        );
        if !self.next.as_slice().iter().all(|v| v.is_finite()) {
            // The sample is not taken: the choice forgets it too.
            if let Some(auto) = self.auto.as_mut() {
                auto.chooser.undo();
            }
            return Err(StepError::NonFiniteLoads);
        }
        std::mem::swap(&mut self.w, &mut self.next);
        self.y_prev.copy_from_slice(y);
        self.sample += 1;
        let n = self.model.modes();
        for (l, o) in out.iter_mut().enumerate() {
            *o = self.w[2 * n + l];
        }
        Ok(())
    }

    /// The automatic alpha at tau \[s\] (out of line: it is rare), starting from the
    /// grid point nearest `alpha` and from the strains of the last sample taken.
    #[cold]
    #[inline(never)]
    fn build_auto(
        &mut self,
        tau: f64,
        alpha: f64,
        noise_std: f64,
    ) -> std::result::Result<(), StepError> {
        let grid = grid_at(&self.model, tau);
        let sigma = (noise_std > 0.0).then_some(noise_std);
        let chooser = OnlineAlpha::general(
            &self.model,
            tau,
            self.y_prev.as_slice(),
            sigma,
            nearest_on_grid(alpha),
            &grid,
        )
        .map_err(StepError::AutoAlpha)?;
        self.auto = Some(Box::new(Auto { chooser, grid }));
        Ok(())
    }

    /// The alpha eq. (12) runs at with `alpha` given for the next sample: `alpha`, or the
    /// automatic choice (before it runs, the grid point nearest `alpha`); 0 for the
    /// Kalman filter.
    pub(super) fn alpha_active(&self, alpha: f64) -> f64 {
        match (&self.method, &self.auto) {
            (StreamMethod::Kalman(_), _) => 0.0,
            (StreamMethod::Seed, _) => alpha,
            (StreamMethod::SeedAuto { .. }, Some(a)) => online_alpha(a.chooser.chosen()),
            (StreamMethod::SeedAuto { .. }, None) => online_alpha(nearest_on_grid(alpha)),
        }
    }

    fn kalman_step(
        &mut self,
        y: &[f64],
        tau: f64,
        out: &mut [f64],
    ) -> std::result::Result<(), StepError> {
        let stale = self
            .kalman
            .as_ref()
            .is_none_or(|k| (k.tau() - tau).abs() > TAU_MATCH * k.tau());
        if stale {
            let StreamMethod::Kalman(settings) = &self.method else {
                return Err(StepError::Build {
                    tau,
                    error: Error::Refused("the stream does not run the Kalman filter".into()),
                });
            };
            let mut fresh = MultiKalman::new(&self.model, tau, settings.clone())
                .map_err(|error| StepError::Build { tau, error })?;
            match &self.kalman {
                None => {
                    let y0: Vec<f64> = self.y_prev.iter().copied().collect();
                    let mut u = vec![0.0; self.model.inputs()];
                    fresh.start_into(&y0, &mut u);
                }
                Some(old) => {
                    let mut x = vec![0.0; old.state().0.len()];
                    old.physical_state(&mut x);
                    fresh.load_physical_state(&x, old.state().1);
                }
            }
            self.kalman = Some(fresh);
        }
        let k = self.kalman.as_mut().expect("built above");
        if k.try_step(y, out).is_none() {
            return Err(StepError::NonFiniteLoads);
        }
        self.y_prev.copy_from_slice(y);
        self.sample += 1;
        Ok(())
    }

    /// Writes the state: the sample count, the previous strains, eq. (12)'s state, the
    /// Kalman filter's (period, sample, state) behind a 0/1 flag, and with the automatic
    /// alpha its choice's state behind another. Eq. (12)'s map is
    /// rebuilt from the model at the next step.
    pub(super) fn save(&self, put: &mut impl FnMut(f64)) {
        put(self.sample as f64);
        for v in self.y_prev.iter().chain(self.w.iter()) {
            put(*v);
        }
        match &self.kalman {
            None => put(0.0),
            Some(k) => {
                put(1.0);
                put(k.tau());
                let (z, sample) = k.state();
                put(sample.map_or(-1.0, |s| s as f64));
                for v in z {
                    put(*v);
                }
            }
        }
        // The automatic alpha's block only where it runs, so the other layouts stay.
        if let StreamMethod::SeedAuto { .. } = self.method {
            match &self.auto {
                None => put(0.0),
                Some(a) => {
                    put(1.0);
                    for v in a.chooser.to_values() {
                        put(v);
                    }
                }
            }
        }
    }

    /// Rebuilds a stream from [`Gauges::save`]'s values.
    pub(super) fn restore(
        model: MultiModel,
        method: StreamMethod,
        get: &mut impl FnMut() -> std::result::Result<f64, String>,
    ) -> std::result::Result<Gauges, String> {
        let mut s = Gauges::new(model, method.clone()).map_err(|e| e.to_string())?;
        s.sample = get()? as u64;
        for i in 0..s.y_prev.len() {
            s.y_prev[i] = get()?;
        }
        for i in 0..s.w.len() {
            s.w[i] = get()?;
        }
        if get()? != 0.0 {
            let StreamMethod::Kalman(settings) = method else {
                return Err("a Kalman state for another estimator".into());
            };
            let tau = get()?;
            let sample = get()?;
            let mut k = MultiKalman::new(&s.model, tau, settings).map_err(|e| e.to_string())?;
            let mut z = vec![0.0; k.state().0.len()];
            for v in z.iter_mut() {
                *v = get()?;
            }
            k.restore(&z, (sample >= 0.0).then_some(sample as u64));
            s.kalman = Some(k);
        }
        if let StreamMethod::SeedAuto { .. } = s.method
            && get()? != 0.0
        {
            let tau = get()?;
            let grid = grid_at(&s.model, tau);
            let chooser = OnlineAlpha::from_values_general(&s.model, tau, &grid, &mut *get)?;
            s.auto = Some(Box::new(Auto { chooser, grid }));
        }
        Ok(s)
    }
}
