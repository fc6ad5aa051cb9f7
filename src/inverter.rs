//! The regularised backward-Euler inverse, eq. (12), on the implicit system (11)
//! `E w' = F w + G y` with `w = [x; u]`:
//!
//! `(E - tau theta F) w(j+1) = (E + tau (1 - theta) F) w(j) + tau G [theta (y(j+1) - y(j)) + y(j)]`
//!
//! with `theta = 1/2 + alpha` and `alpha >= 1/2` (alpha = 1/2 is backward Euler).
//! Each (tau, alpha) pair is factorised once into the one-step map
//! `w(j+1) = P w(j) + q [theta (y(j+1) - y(j)) + y(j)]` and cached, so alpha may change
//! at every step and a step allocates nothing.

use crate::error::{Bound, Error, Result, check_count};
use crate::model::ModalModel;
use nalgebra::{DMatrix, DVector};

/// Largest N the inverter supports.
pub const MAX_INVERTER_MODES: usize = 20;
/// Valid alpha: `[1/2, inf)`.
pub const ALPHA: Bound = Bound {
    lo: 0.5,
    hi: f64::INFINITY,
    lo_inclusive: true,
    hi_inclusive: false,
};
/// Valid sampling period tau [s]: finite and positive.
pub const SAMPLE_PERIOD: Bound = Bound::POSITIVE;
/// How many (tau, alpha) factorisations are kept.
pub const CACHE_SLOTS: usize = 8;
/// Relative difference below which two sampling periods count as the same.
pub const TAU_MATCH: f64 = 1e-9;

/// One force estimate, tagged with the strain sample it belongs to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Index j of the strain sample y(j) this estimate u(j) belongs to (0 = first sample).
    pub sample: u64,
    /// Estimated tip force u(j) [N].
    pub force: f64,
}

/// The one-step map of eq. (12) for one (tau, alpha).
#[derive(Clone, Debug)]
struct Discretisation {
    tau: f64,
    alpha: f64,
    theta: f64,
    /// Row-major (2N+1) x (2N+1).
    p: Vec<f64>,
    q: Vec<f64>,
}

/// Row and column scalings (powers of two) that bring every row and column max to ~1.
fn equilibration(m: &DMatrix<f64>) -> (Vec<f64>, Vec<f64>) {
    let pow2 = |x: f64| {
        if x > 0.0 {
            2f64.powi(-(x.log2().round() as i32))
        } else {
            1.0
        }
    };
    let r: Vec<f64> = m
        .row_iter()
        .map(|row| pow2(row.iter().fold(0.0, |a: f64, v| a.max(v.abs()))))
        .collect();
    let c: Vec<f64> = (0..m.ncols())
        .map(|j| pow2((0..m.nrows()).fold(0.0, |a: f64, i| a.max((m[(i, j)] * r[i]).abs()))))
        .collect();
    (r, c)
}

/// Maximum absolute column sum.
fn norm1(m: &DMatrix<f64>) -> f64 {
    m.column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Builds E, F and G of the implicit system (11).
pub fn implicit_system(model: &ModalModel) -> (DMatrix<f64>, DMatrix<f64>, DVector<f64>) {
    let n2 = 2 * model.modes();
    let dim = n2 + 1;
    let mut e = DMatrix::zeros(dim, dim);
    for i in 0..n2 {
        e[(i, i)] = 1.0;
    }
    let mut f = DMatrix::zeros(dim, dim);
    f.view_mut((0, 0), (n2, n2)).copy_from(&model.a());
    f.view_mut((0, n2), (n2, 1)).copy_from(&model.b());
    f.view_mut((n2, 0), (1, n2))
        .copy_from(&model.c_row().transpose());
    let mut g = DVector::zeros(dim);
    g[n2] = -1.0;
    (e, f, g)
}

impl Discretisation {
    fn new(model: &ModalModel, tau: f64, alpha: f64) -> Result<Discretisation> {
        let (e, f, g) = implicit_system(model);
        let theta = 0.5 + alpha;
        let lhs = &e - &f * (tau * theta);
        let rhs = &e + &f * (tau * (1.0 - theta));
        let dim = lhs.nrows();
        let singular = || {
            Error::Numerical(format!(
                "eq. (12) is singular at tau = {tau} s, alpha = {alpha}: E - tau theta F has no \
                 usable inverse (try a different sampling period or gauge position)"
            ))
        };
        let lu = lhs.clone().lu();
        let inv = lu.try_inverse().ok_or_else(singular)?;
        // Condition of the row- and column-equilibrated matrix, so the check measures
        // the problem and not the units of q, qdot and F.
        let (r, c) = equilibration(&lhs);
        let scaled = DMatrix::from_fn(dim, dim, |i, j| lhs[(i, j)] * r[i] * c[j]);
        let scaled_inv = DMatrix::from_fn(dim, dim, |i, j| inv[(i, j)] / (c[i] * r[j]));
        if norm1(&scaled) * norm1(&scaled_inv) > 1e13 {
            return Err(singular());
        }
        // Solves rather than products with the inverse: smaller backward error.
        let p = lu.solve(&rhs).ok_or_else(singular)?;
        let q = lu.solve(&(g * tau)).ok_or_else(singular)?;
        if p.iter().chain(q.iter()).any(|v| !v.is_finite()) {
            return Err(Error::Numerical(format!(
                "eq. (12) at tau = {tau} s, alpha = {alpha} gives a non-finite one-step map"
            )));
        }
        let mut pr = vec![0.0; dim * dim];
        for i in 0..dim {
            for j in 0..dim {
                pr[i * dim + j] = p[(i, j)];
            }
        }
        Ok(Discretisation {
            tau,
            alpha,
            theta,
            p: pr,
            q: q.iter().copied().collect(),
        })
    }
}

/// The eq. (12) force estimator for one model.
#[derive(Clone, Debug)]
pub struct Inverter {
    model: ModalModel,
    static_gain: f64,
    cache: Vec<Discretisation>,
    /// Index into `cache` of the active (tau, alpha).
    active: usize,
    /// Next cache slot to overwrite when full.
    evict: usize,
    w: Vec<f64>,
    w_next: Vec<f64>,
    y_prev: f64,
    sample: Option<u64>,
}

impl Inverter {
    /// An inverter for `model` at sampling period `tau` [s] and regularisation `alpha`.
    pub fn new(model: &ModalModel, tau: f64, alpha: f64) -> Result<Inverter> {
        check_count("N", model.modes() as i64, 1, MAX_INVERTER_MODES)?;
        SAMPLE_PERIOD.check("tau", tau, "s")?;
        ALPHA.check("alpha", alpha, "")?;
        let d = Discretisation::new(model, tau, alpha)?;
        let dim = 2 * model.modes() + 1;
        Ok(Inverter {
            model: model.clone(),
            static_gain: model.static_gain(),
            cache: vec![d],
            active: 0,
            evict: 1 % CACHE_SLOTS,
            w: vec![0.0; dim],
            w_next: vec![0.0; dim],
            y_prev: 0.0,
            sample: None,
        })
    }

    /// The model being inverted.
    pub fn model(&self) -> &ModalModel {
        &self.model
    }

    /// Current sampling period tau [s].
    pub fn tau(&self) -> f64 {
        self.cache[self.active].tau
    }

    /// Current regularisation alpha.
    pub fn alpha(&self) -> f64 {
        self.cache[self.active].alpha
    }

    /// Selects (tau, alpha) for the following steps, factorising only on a cache miss.
    /// A tau within [`TAU_MATCH`] (relative) of a cached one reuses it, so step sizes
    /// with round-off jitter (0.1 vs 0.10000000000000003) do not refactor.
    pub fn configure(&mut self, tau: f64, alpha: f64) -> Result<()> {
        SAMPLE_PERIOD.check("tau", tau, "s")?;
        ALPHA.check("alpha", alpha, "")?;
        if let Some(i) = self
            .cache
            .iter()
            .position(|d| (d.tau - tau).abs() <= TAU_MATCH * d.tau && d.alpha == alpha)
        {
            self.active = i;
            return Ok(());
        }
        let d = Discretisation::new(&self.model, tau, alpha)?;
        if self.cache.len() < CACHE_SLOTS {
            self.cache.push(d);
            self.active = self.cache.len() - 1;
        } else {
            self.cache[self.evict] = d;
            self.active = self.evict;
            self.evict = (self.evict + 1) % CACHE_SLOTS;
        }
        Ok(())
    }

    /// The cached (tau, alpha) pairs in slot order, the active slot and the next slot
    /// to evict: enough to rebuild an identical inverter with [`Inverter::with_cache`].
    pub fn cache_layout(&self) -> (Vec<(f64, f64)>, usize, usize) {
        let keys = self.cache.iter().map(|d| (d.tau, d.alpha)).collect();
        (keys, self.active, self.evict)
    }

    /// An inverter whose cache holds exactly `keys` (as from [`Inverter::cache_layout`]).
    pub fn with_cache(
        model: &ModalModel,
        keys: &[(f64, f64)],
        active: usize,
        evict: usize,
    ) -> Result<Inverter> {
        let (first, rest) = keys
            .split_first()
            .ok_or_else(|| Error::Numerical("an inverter needs one (tau, alpha)".into()))?;
        let mut inv = Inverter::new(model, first.0, first.1)?;
        if rest.len() >= CACHE_SLOTS || active >= keys.len() || evict >= CACHE_SLOTS {
            return Err(Error::Numerical(
                "inconsistent inverter cache layout".into(),
            ));
        }
        for (tau, alpha) in rest {
            SAMPLE_PERIOD.check("tau", *tau, "s")?;
            ALPHA.check("alpha", *alpha, "")?;
            inv.cache.push(Discretisation::new(model, *tau, *alpha)?);
        }
        inv.active = active;
        inv.evict = evict;
        Ok(inv)
    }

    /// Sets alpha for the following steps (keeps tau).
    pub fn set_alpha(&mut self, alpha: f64) -> Result<()> {
        self.configure(self.tau(), alpha)
    }

    /// Starts from the static equilibrium that explains the first strain sample y(0),
    /// so a pre-loaded gauge gives no start-up transient. Returns u(0).
    pub fn start(&mut self, y0: f64) -> Estimate {
        let n = self.model.modes();
        let force = y0 / self.static_gain;
        for k in 0..n {
            let w = self.model.omega[k];
            self.w[k] = self.model.input_gain[k] * force / (w * w);
            self.w[n + k] = 0.0;
        }
        self.w[2 * n] = force;
        self.y_prev = y0;
        self.sample = Some(0);
        Estimate { sample: 0, force }
    }

    /// Consumes strain sample y(j+1) and returns the estimate u(j+1): the one-step
    /// delay of eq. (12). Starts (as [`Inverter::start`]) if not started yet.
    #[inline]
    pub fn step(&mut self, y: f64) -> Estimate {
        let Some(j) = self.sample else {
            return self.start(y);
        };
        let d = &self.cache[self.active];
        let drive = d.theta * (y - self.y_prev) + self.y_prev;
        let dim = self.w.len();
        for i in 0..dim {
            let row = &d.p[i * dim..(i + 1) * dim];
            let mut acc = d.q[i] * drive;
            for (pij, wj) in row.iter().zip(&self.w) {
                acc += pij * wj;
            }
            self.w_next[i] = acc;
        }
        std::mem::swap(&mut self.w, &mut self.w_next);
        self.y_prev = y;
        self.sample = Some(j + 1);
        Estimate {
            sample: j + 1,
            force: self.w[dim - 1],
        }
    }

    /// The implicit state w = [q_1..q_N, qdot_1..qdot_N, u] after the last step.
    pub fn state(&self) -> &[f64] {
        &self.w
    }

    /// Overwrites the state (for FMU state restore). `w` has length 2N + 1.
    pub fn restore(&mut self, w: &[f64], y_prev: f64, sample: Option<u64>) {
        self.w.copy_from_slice(w);
        self.y_prev = y_prev;
        self.sample = sample;
    }

    /// The last strain sample consumed and the index of the last estimate.
    pub fn history(&self) -> (f64, Option<u64>) {
        (self.y_prev, self.sample)
    }

    /// Inverts a whole record sampled at the current tau; row j is u(j).
    pub fn invert(&mut self, strain: &[f64]) -> Vec<f64> {
        self.sample = None;
        strain.iter().map(|y| self.step(*y).force).collect()
    }
}

/// The quasi-static baseline `F = s EI / (c (L - h))` [N] from strain s [1].
pub fn quasi_static_force(model: &ModalModel, strain: f64) -> f64 {
    strain * model.beam.ei / (model.c * (model.beam.length - model.h))
}
