//! The stream's back end for one gauge with the force (p = m = 1): the paper's kernels,
//! eq. (12) at a given or the automatic alpha on the modal inverter, or the scalar
//! augmented Kalman filter. Its saved state is the layout of every earlier release, so
//! the FMU's one-gauge states restore.

use super::{StepError, nearest_on_grid};
use crate::error::{Error, Result};
use crate::estimate::kalman::{KalmanEstimator, KalmanSettings};
use crate::estimate::theta::alpha::{ONLINE_GRID, OnlineAlpha, online_alpha};
use crate::estimate::theta::{CACHE_SLOTS, Estimate, Inverter, TAU_MATCH, quasi_static_force};
use crate::model::ModalModel;

/// Which estimator the stream runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Method {
    /// Eq. (12) at the alpha given with each sample.
    Seed,
    /// Eq. (12) at the automatic alpha (`theta::alpha::OnlineAlpha`), starting from the
    /// grid point nearest the alpha given with the sample that builds it.
    SeedAuto {
        /// Gauge noise \[strain\]; 0 to estimate it from the data.
        noise_std: f64,
    },
    /// The augmented Kalman filter with these settings.
    Kalman(KalmanSettings),
}

impl Method {
    /// Samples between a strain sample and the estimate that answers it.
    pub(super) fn delay_samples(&self) -> usize {
        match self {
            Method::Kalman(k) => k.lag,
            _ => 0,
        }
    }
}

/// The one-gauge stream (module docs).
#[derive(Clone, Debug)]
pub(super) struct OneGauge {
    model: ModalModel,
    method: Method,
    inverter: Inverter,
    /// The active (tau, alpha) of the inverter.
    configured: (f64, f64),
    /// EI / (c (L - h)) \[N\]: the quasi-static estimate per unit strain.
    quasi_static_gain: f64,
    /// With SeedAuto: the online choice, built at the first step (when tau is known).
    auto: Option<Box<OnlineAlpha>>,
    /// With Kalman: the filter, built at the first step (when tau is known); a failed
    /// step leaves it untouched, as it does eq. (12)'s inverter.
    kalman: Option<Box<KalmanEstimator>>,
}

impl OneGauge {
    /// A stream on `model` at alpha (of eq. (12); the inverter's start for the others).
    /// The sampling period is only known from the second sample on; until then the
    /// inverter holds the well-conditioned omega_N tau = 1 (the static start does not
    /// depend on it).
    pub(super) fn new(model: ModalModel, method: Method, alpha: f64) -> Result<OneGauge> {
        let tau0 = 1.0 / model.omega[model.modes() - 1];
        let inverter = match (Inverter::new(&model, tau0, alpha), method) {
            // The Kalman filter only starts from the inverter's static start, which also
            // exists where eq. (12) cannot run (a gauge that is not minimum phase).
            (Err(Error::Refused(_)), Method::Kalman(_)) => {
                Inverter::static_start(&model, tau0, alpha)?
            }
            (built, _) => built?,
        };
        Ok(OneGauge::assemble(model, method, inverter, None, None))
    }

    fn assemble(
        model: ModalModel,
        method: Method,
        inverter: Inverter,
        auto: Option<Box<OnlineAlpha>>,
        kalman: Option<Box<KalmanEstimator>>,
    ) -> OneGauge {
        OneGauge {
            quasi_static_gain: quasi_static_force(&model, 1.0),
            configured: (inverter.tau(), inverter.alpha()),
            model,
            method,
            inverter,
            auto,
            kalman,
        }
    }

    /// The model.
    pub(super) fn model(&self) -> &ModalModel {
        &self.model
    }

    /// The estimator.
    pub(super) fn method(&self) -> Method {
        self.method
    }

    /// Takes the first sample (again): the static equilibrium of strain y0. Its force is
    /// the estimator's own static answer: eq. (12)'s N-mode static gain, or for the Kalman
    /// filter with its static correction the full static gain, which its steps continue.
    pub(super) fn start(&mut self, y0: f64) -> Estimate {
        let start = self.inverter.start(y0);
        match self.method {
            Method::Kalman(k) if k.static_correction => Estimate {
                force: self.quasi_static(y0),
                ..start
            },
            _ => start,
        }
    }

    /// The quasi-static estimate \[N\] of strain y.
    pub(super) fn quasi_static(&self, y: f64) -> f64 {
        y * self.quasi_static_gain
    }

    /// The alpha eq. (12) runs at with `alpha` given for the next sample: `alpha` itself
    /// (it takes effect at once), the automatic choice once it runs (before, the grid
    /// point nearest `alpha`, where it starts), 0 for the Kalman filter.
    pub(super) fn alpha_active(&self, alpha: f64) -> f64 {
        match self.method {
            Method::Kalman(_) => 0.0,
            Method::Seed => alpha,
            Method::SeedAuto { .. } if self.auto.is_some() => self.inverter.alpha(),
            Method::SeedAuto { .. } => online_alpha(nearest_on_grid(alpha)),
        }
    }

    /// The standard deviation of the estimate \[N\]: the Kalman filter's steady-state
    /// posterior ([`KalmanEstimator::force_std`]) once it is built (at the first step),
    /// else None (eq. (12) gives none).
    pub(super) fn force_std(&self) -> Option<f64> {
        self.kalman.as_ref().map(|k| k.force_std())
    }

    /// Modal coordinate q_k (`velocity`: its rate) of the running estimator, k 0-based;
    /// 0 beyond N.
    pub(super) fn modal_coordinate(&self, k: usize, velocity: bool) -> f64 {
        let n = self.model.modes();
        if k >= n {
            return 0.0;
        }
        let i = k + if velocity { n } else { 0 };
        match &self.kalman {
            Some(kf) => kf.modal_coordinate(i),
            // eq. (12), or the static start before the Kalman filter exists.
            None => self.inverter.modal_coordinate(i),
        }
    }

    /// Takes strain y sampled tau \[s\] after the previous sample, at `alpha` for eq. (12)
    /// (the automatic alpha's start). On error nothing changed.
    #[inline]
    pub(super) fn step(
        &mut self,
        y: f64,
        tau: f64,
        alpha: f64,
    ) -> std::result::Result<Estimate, StepError> {
        match self.method {
            Method::Kalman(settings) => {
                self.kalman_step(tau, settings)?;
                self.kalman_estimate(y)
            }
            Method::Seed => self.seed_step(y, tau, alpha),
            Method::SeedAuto { noise_std } => {
                let alpha = self.auto_alpha(tau, alpha, noise_std, y)?;
                let e = self.seed_step(y, tau, alpha);
                if e.is_err() {
                    // The sample is not taken: the choice forgets it too.
                    self.auto.as_mut().expect("built by auto_alpha").undo();
                }
                e
            }
        }
    }

    #[inline(always)]
    fn seed_step(
        &mut self,
        y: f64,
        tau: f64,
        alpha: f64,
    ) -> std::result::Result<Estimate, StepError> {
        // Most steps repeat the last (tau, alpha): skip the cache lookup then. tau comes
        // from differences of communication points and jitters by round-off, so it is
        // compared as the cache does (within TAU_MATCH of the active entry's tau);
        // an exact comparison sent two steps in three through configure().
        let (tau0, alpha0) = self.configured;
        if alpha != alpha0 || (tau - tau0).abs() > TAU_MATCH * tau0 {
            self.configure(tau, alpha)?;
        }
        // A non-finite estimate leaves the inverter as it was (Inverter::step).
        let e = self.inverter.step(y);
        if !e.force.is_finite() {
            return Err(StepError::NonFinite { strain: y });
        }
        Ok(e)
    }

    /// eq. (12)'s kernel for a new (tau, alpha): out of line, since most steps repeat the
    /// last pair.
    #[cold]
    #[inline(never)]
    fn configure(&mut self, tau: f64, alpha: f64) -> std::result::Result<(), StepError> {
        self.inverter
            .configure(tau, alpha)
            .map_err(StepError::Configure)?;
        self.configured = (self.inverter.tau(), self.inverter.alpha());
        Ok(())
    }

    /// One Kalman step on strain y, undone if the estimate is not finite.
    #[inline]
    fn kalman_estimate(&mut self, y: f64) -> std::result::Result<Estimate, StepError> {
        let k = self.kalman.as_mut().expect("built by kalman_step");
        k.try_step(y).ok_or(StepError::NonFinite { strain: y })
    }

    /// Builds the Kalman filter at the first step (starting from the sample taken at the
    /// start) and again when the sampling period changes (carrying the state over).
    #[inline]
    fn kalman_step(
        &mut self,
        tau: f64,
        settings: KalmanSettings,
    ) -> std::result::Result<(), StepError> {
        let stale = self
            .kalman
            .as_ref()
            .is_none_or(|k| (k.tau() - tau).abs() > TAU_MATCH * k.tau());
        if stale {
            self.build_kalman(tau, settings)?;
        }
        Ok(())
    }

    /// [`OneGauge::kalman_step`]'s (re)build: out of line, as it is rare.
    #[cold]
    #[inline(never)]
    fn build_kalman(
        &mut self,
        tau: f64,
        settings: KalmanSettings,
    ) -> std::result::Result<(), StepError> {
        let mut fresh = KalmanEstimator::new(&self.model, tau, settings)
            .map_err(|error| StepError::Kalman { tau, error })?;
        match &self.kalman {
            None => {
                fresh.start(self.inverter.history().0);
            }
            Some(old) => {
                let n = self.model.modes();
                let mut x = vec![0.0; 2 * n];
                let mut forces = vec![0.0; settings.lag + 1];
                old.physical_state(&mut x, &mut forces);
                fresh.load_physical_state(&x, &forces, old.sample());
            }
        }
        self.kalman = Some(Box::new(fresh));
        Ok(())
    }

    /// Feeds strain y to the online choice (built, with the kernels of its whole grid, on
    /// the first step and again when the sampling period changes) and returns the alpha
    /// to use.
    fn auto_alpha(
        &mut self,
        tau: f64,
        start: f64,
        noise_std: f64,
        y: f64,
    ) -> std::result::Result<f64, StepError> {
        let stale = self
            .auto
            .as_ref()
            .is_none_or(|a| (a.tau() - tau).abs() > TAU_MATCH * a.tau());
        if stale {
            let first = nearest_on_grid(start);
            let sigma = (noise_std > 0.0).then_some(noise_std);
            let y_prev = self.inverter.history().0;
            let auto = OnlineAlpha::new(&self.model, tau, y_prev, sigma, first)
                .map_err(StepError::AutoAlpha)?;
            for k in 0..ONLINE_GRID {
                self.inverter
                    .prepare(tau, online_alpha(k))
                    .map_err(StepError::AutoAlpha)?;
            }
            self.auto = Some(Box::new(auto));
        }
        let auto = self.auto.as_mut().expect("built above");
        Ok(online_alpha(auto.push(std::slice::from_ref(&y))))
    }

    /// Writes the state: the inverter's kernel cache and history, then the automatic
    /// alpha's and the Kalman filter's state, each behind a 0/1 flag.
    pub(super) fn save(&self, put: &mut impl FnMut(f64)) {
        let (keys, active, evict) = self.inverter.cache_layout();
        put(keys.len() as f64);
        for (tau, alpha) in keys {
            put(tau);
            put(alpha);
        }
        put(active as f64);
        put(evict as f64);
        let (y_prev, sample) = self.inverter.history();
        put(y_prev);
        put(sample.map_or(-1.0, |s| s as f64));
        for w in self.inverter.state() {
            put(*w);
        }
        match &self.auto {
            None => put(0.0),
            Some(a) => {
                put(1.0);
                for v in a.to_values() {
                    put(v);
                }
            }
        }
        match &self.kalman {
            None => put(0.0),
            Some(k) => {
                put(1.0);
                put(k.tau());
                put(k.sample().map_or(-1.0, |s| s as f64));
                put(k.state().len() as f64);
                for v in k.state() {
                    put(*v);
                }
            }
        }
    }

    /// Rebuilds a stream on `model` running `method` from [`OneGauge::save`]'s
    /// values, taken from `get`; errors say what does not fit.
    pub(super) fn restore(
        model: ModalModel,
        method: Method,
        get: &mut impl FnMut() -> std::result::Result<f64, String>,
    ) -> std::result::Result<OneGauge, String> {
        let nkeys = get()? as usize;
        if nkeys == 0 || nkeys > CACHE_SLOTS {
            return Err("bad cache size".into());
        }
        let mut keys = Vec::with_capacity(nkeys);
        for _ in 0..nkeys {
            keys.push((get()?, get()?));
        }
        let active = get()? as usize;
        let evict = get()? as usize;
        let y_prev = get()?;
        let sample = get()?;
        let mut inverter = match (Inverter::with_cache(&model, &keys, active, evict), method) {
            (Err(Error::Refused(_)), Method::Kalman(_)) => {
                Inverter::with_cache_static(&model, &keys, active, evict)
            }
            (built, _) => built,
        }
        .map_err(|e| e.to_string())?;
        let mut w = vec![0.0; inverter.state().len()];
        for x in w.iter_mut() {
            *x = get()?;
        }
        inverter.restore(&w, y_prev, (sample >= 0.0).then_some(sample as u64));
        let auto = if get()? != 0.0 {
            Some(Box::new(OnlineAlpha::from_values(&model, &mut *get)?))
        } else {
            None
        };
        let kalman = if get()? != 0.0 {
            let Method::Kalman(settings) = method else {
                return Err("a Kalman state for another estimator".into());
            };
            let tau = get()?;
            let sample = get()?;
            let mut k = KalmanEstimator::new(&model, tau, settings).map_err(|e| e.to_string())?;
            let len = get()?;
            if len != k.state().len() as f64 {
                return Err("Kalman state length does not match its settings".into());
            }
            let mut z = vec![0.0; k.state().len()];
            for v in z.iter_mut() {
                *v = get()?;
            }
            k.restore(&z, (sample >= 0.0).then_some(sample as u64));
            Some(Box::new(k))
        } else {
            None
        };
        Ok(OneGauge::assemble(model, method, inverter, auto, kalman))
    }
}
