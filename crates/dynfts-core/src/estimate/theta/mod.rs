//! The regularised backward-Euler inverse, eq. (12), on the implicit system (11)
//! `E w' = F w + G y` with `w = [x; u]`:
//!
//! `(E - tau theta F) w(j+1) = (E + tau (1 - theta) F) w(j) + tau G [theta (y(j+1) - y(j)) + y(j)]`
//!
//! with `theta = 1/2 + alpha` and `alpha >= 1/2` (alpha = 1/2 is backward Euler).
//!
//! Each (tau, alpha) is prepared once and cached, so alpha may change at every step and a
//! step allocates nothing. The kernel is the decoupled modal form of [`modal`]; the dense
//! map of [`dense`] is the reference and the fallback where the modal form is refused.
//!
//! One eq. (12) for any gauges and loads: [`Eq12`] runs this one-gauge kernel
//! ([`Inverter`]) for one gauge with the force, bit for bit, and the p x m recursion
//! ([`MultiTheta`], module `general`) for several gauges or the moment. Both kernels are
//! public for code that steps one directly.

pub mod alpha;
pub mod dense;
mod forward;
mod general;
mod lanes;
pub mod modal;

pub use forward::theta_scheme_strain;
pub use general::MultiTheta;

use crate::error::{Error, Result};
use crate::model::ModalModel;
use crate::model::multi::MultiModel;
use crate::validate::{Bound, check_count};
use dense::DenseMap;
use modal::ModalMap;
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
/// Valid sampling period tau \[s\]: finite and positive.
pub const SAMPLE_PERIOD: Bound = Bound::POSITIVE;
/// How many (tau, alpha) factorisations are kept: room for the automatic choice's grid
/// ([`crate::estimate::theta::alpha::ONLINE_GRID`]) and a few more.
pub const CACHE_SLOTS: usize = 24;
/// Relative difference below which two sampling periods count as the same.
pub const TAU_MATCH: f64 = 1e-9;

/// One force estimate, tagged with the strain sample it belongs to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Index j of the strain sample y(j) this estimate u(j) belongs to (0 = first sample).
    pub sample: u64,
    /// Estimated tip force u(j) \[N\].
    pub force: f64,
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

/// The prepared recursion for one (tau, alpha).
// Unboxed: a few dozen slots at most, and the step reads the modal map without a
// pointer chase.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
enum Kernel {
    Modal(ModalMap),
    Dense(DenseMap),
}

#[derive(Clone, Debug)]
struct Entry {
    tau: f64,
    alpha: f64,
    kernel: Kernel,
}

/// Largest error (relative to the peak) a kernel may show on the probe record.
pub const PROBE_TOLERANCE: f64 = 1e-6;

/// Max |u_est - u| / max |u| of `kernel` on a record that eq. (12)'s own scheme produced
/// from a known force: zero in exact arithmetic, so this measures the rounding the
/// configuration costs in f64.
fn probe_error(kernel: &Kernel, model: &ModalModel, tau: f64, alpha: f64) -> f64 {
    let force: Vec<f64> = (0..96)
        .map(|j| 1.0 + (0.3 * j as f64).sin() + 0.5 * (0.11 * j as f64).cos())
        .collect();
    let y = crate::estimate::theta::theta_scheme_strain(model, tau, alpha, &force);
    let n = model.modes();
    let f0 = y[0] / model.static_gain();
    let mut x: Vec<f64> = (0..n)
        .map(|k| model.input_gain[k] * f0 / (model.omega[k] * model.omega[k]))
        .collect();
    x.extend(std::iter::repeat_n(0.0, n));
    let mut worst = 0.0f64;
    let mut est = Vec::with_capacity(force.len());
    match kernel {
        Kernel::Modal(m) => {
            let mut s = vec![0.0; m.state_len()];
            m.load_physical(&x, f0, &mut s);
            est.push(f0);
            for j in 1..y.len() {
                est.push(m.step_raw(&mut s, y[j], y[j - 1]));
            }
        }
        Kernel::Dense(d) => {
            let mut w = x.clone();
            w.push(f0);
            let mut next = w.clone();
            est.push(f0);
            for j in 1..y.len() {
                d.step(&w, &mut next, y[j], y[j - 1]);
                std::mem::swap(&mut w, &mut next);
                est.push(w[2 * n]);
            }
        }
    }
    let peak = force.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for (e, f) in est.iter().zip(&force) {
        let err = (e - f).abs() / peak;
        worst = if err.is_finite() {
            worst.max(err)
        } else {
            f64::INFINITY
        };
    }
    worst
}

impl Entry {
    /// The modal kernel if it passes the probe, else the dense map if that does, else a
    /// refusal: a configuration is inverted accurately or not at all.
    fn new(model: &ModalModel, tau: f64, alpha: f64) -> Result<Entry> {
        let modal = ModalMap::new(model, tau, alpha).map(Kernel::Modal);
        let modal_error = modal
            .as_ref()
            .map_or(f64::INFINITY, |k| probe_error(k, model, tau, alpha));
        if modal_error <= PROBE_TOLERANCE {
            return Ok(Entry {
                tau,
                alpha,
                kernel: modal.expect("checked"),
            });
        }
        let dense = DenseMap::new(model, tau, alpha).map(Kernel::Dense);
        let dense_error = dense
            .as_ref()
            .map_or(f64::INFINITY, |k| probe_error(k, model, tau, alpha));
        if dense_error <= PROBE_TOLERANCE {
            return Ok(Entry {
                tau,
                alpha,
                kernel: dense.expect("checked"),
            });
        }
        let w_n = model.omega[model.modes() - 1];
        Err(Error::Refused(format!(
            "eq. (12) cannot be evaluated accurately in double precision at tau = {tau} s, \
             alpha = {alpha} (omega_N tau = {:.3e}; probe errors {:.1e} modal, {:.1e} dense, \
             tolerance {PROBE_TOLERANCE:e}); choose a sampling period with omega_N tau \
             nearer 1, or fewer modes",
            w_n * tau,
            modal_error,
            dense_error
        )))
    }

    /// A kernel without the accuracy probe (the modal map if it builds, else the dense
    /// map), for an inverter that is started but never stepped.
    fn unprobed(model: &ModalModel, tau: f64, alpha: f64) -> Result<Entry> {
        let kernel = match ModalMap::new(model, tau, alpha) {
            Ok(m) => Kernel::Modal(m),
            Err(_) => Kernel::Dense(DenseMap::new(model, tau, alpha)?),
        };
        Ok(Entry { tau, alpha, kernel })
    }

    fn state_len(&self) -> usize {
        match &self.kernel {
            Kernel::Modal(m) => m.state_len(),
            Kernel::Dense(d) => d.state_len(),
        }
    }

    /// Physical coordinate i of x from a kernel state, with y the last sample taken.
    fn coordinate(&self, s: &[f64], y: f64, i: usize) -> f64 {
        match &self.kernel {
            Kernel::Modal(m) => m.coordinate(s, y, i),
            Kernel::Dense(_) => s[i],
        }
    }

    fn load_physical(&self, x: &[f64], u: f64, s: &mut [f64]) {
        match &self.kernel {
            Kernel::Modal(m) => m.load_physical(x, u, s),
            Kernel::Dense(_) => {
                s[..x.len()].copy_from_slice(x);
                s[x.len()] = u;
            }
        }
    }
}

/// Magnitude below which a decaying state is set to zero, long before it would become
/// subnormal (subnormal arithmetic is 10-100x slower on x86).
pub const TINY: f64 = 1e-200;

/// The eq. (12) force estimator for one model.
#[derive(Clone, Debug)]
pub struct Inverter {
    model: ModalModel,
    static_gain: f64,
    cache: Vec<Entry>,
    /// Index into `cache` of the active (tau, alpha).
    active: usize,
    /// Next cache slot to overwrite when full.
    evict: usize,
    /// Kernel state (opaque; the physical one comes from [`Inverter::modal_coordinate`]).
    state: Vec<f64>,
    scratch: Vec<f64>,
    x: Vec<f64>,
    y_prev: f64,
    sample: Option<u64>,
    /// Steps left until the next flush of tiny states.
    countdown: u64,
    /// Whether the batch path may use the vectorised kernel.
    vectorised: bool,
}

impl Inverter {
    /// An inverter for `model` at sampling period `tau` \[s\] and regularisation `alpha`.
    pub fn new(model: &ModalModel, tau: f64, alpha: f64) -> Result<Inverter> {
        Inverter::build(model, tau, alpha, true)
    }

    /// An inverter that holds a static start ([`Inverter::start`], the history, the modal
    /// coordinates) but is not stepped, so its kernel is not probed: it also exists where
    /// eq. (12) cannot run (a gauge that is not minimum phase). The Kalman filter's stream
    /// starts from it. Stepping it is not checked for accuracy.
    pub fn static_start(model: &ModalModel, tau: f64, alpha: f64) -> Result<Inverter> {
        Inverter::build(model, tau, alpha, false)
    }

    fn build(model: &ModalModel, tau: f64, alpha: f64, probe: bool) -> Result<Inverter> {
        check_count("N", model.modes() as i64, 1, MAX_INVERTER_MODES)?;
        SAMPLE_PERIOD.check("tau", tau, "s")?;
        ALPHA.check("alpha", alpha, "")?;
        let entry = if probe {
            Entry::new(model, tau, alpha)?
        } else {
            Entry::unprobed(model, tau, alpha)?
        };
        let n2 = 2 * model.modes();
        let len = entry.state_len();
        let mut state = vec![0.0; n2 + 1];
        state.truncate(len);
        Ok(Inverter {
            model: model.clone(),
            static_gain: model.static_gain(),
            cache: vec![entry],
            active: 0,
            evict: 1 % CACHE_SLOTS,
            state,
            scratch: vec![0.0; n2 + 1],
            x: vec![0.0; n2],
            y_prev: 0.0,
            sample: None,
            countdown: 0,
            vectorised: true,
        })
    }

    /// The model being inverted.
    pub fn model(&self) -> &ModalModel {
        &self.model
    }

    /// Current sampling period tau \[s\].
    pub fn tau(&self) -> f64 {
        self.cache[self.active].tau
    }

    /// Current regularisation alpha.
    pub fn alpha(&self) -> f64 {
        self.cache[self.active].alpha
    }

    /// `"modal"` or `"dense"`: which kernel runs the current (tau, alpha).
    pub fn kernel(&self) -> &'static str {
        match self.cache[self.active].kernel {
            Kernel::Modal(_) => "modal",
            Kernel::Dense(_) => "dense",
        }
    }

    /// Selects (tau, alpha) for the following steps, preparing it only on a cache miss.
    /// A tau within [`TAU_MATCH`] (relative) of a cached one reuses it, so step sizes
    /// with round-off jitter (0.1 vs 0.10000000000000003) do not refactor.
    pub fn configure(&mut self, tau: f64, alpha: f64) -> Result<()> {
        SAMPLE_PERIOD.check("tau", tau, "s")?;
        ALPHA.check("alpha", alpha, "")?;
        let matches = |d: &Entry| (d.tau - tau).abs() <= TAU_MATCH * d.tau && d.alpha == alpha;
        if matches(&self.cache[self.active]) {
            return Ok(());
        }
        let hit = self.cache.iter().position(matches);
        let next = match hit {
            Some(i) => i,
            None => {
                let e = Entry::new(&self.model, tau, alpha)?;
                if self.cache.len() < CACHE_SLOTS {
                    self.cache.push(e);
                    self.cache.len() - 1
                } else {
                    // The active entry converts the state below, so never evict it.
                    if self.evict == self.active {
                        self.evict = (self.evict + 1) % CACHE_SLOTS;
                    }
                    let slot = self.evict;
                    self.evict = (self.evict + 1) % CACHE_SLOTS;
                    let old = std::mem::replace(&mut self.cache[slot], e);
                    drop(old);
                    slot
                }
            }
        };
        self.switch_to(next);
        Ok(())
    }

    /// Prepares (tau, alpha) in the cache without selecting it, so a later
    /// [`Inverter::configure`] to it is a hit (no allocation). Does nothing when cached or
    /// when the cache is full.
    pub fn prepare(&mut self, tau: f64, alpha: f64) -> Result<()> {
        SAMPLE_PERIOD.check("tau", tau, "s")?;
        ALPHA.check("alpha", alpha, "")?;
        let cached = self
            .cache
            .iter()
            .any(|d| (d.tau - tau).abs() <= TAU_MATCH * d.tau && d.alpha == alpha);
        if !cached && self.cache.len() < CACHE_SLOTS {
            self.cache.push(Entry::new(&self.model, tau, alpha)?);
        }
        Ok(())
    }

    /// Flushes fall on the samples k with k mod period = 0, as in the batch path's chunks,
    /// whatever happened before (a restore, a new tau or alpha): the countdown is derived
    /// from the sample index.
    fn sync_countdown(&mut self) {
        let k = self.sample.unwrap_or(0);
        self.countdown = match &self.cache[self.active].kernel {
            Kernel::Modal(m) => m.flush_period - 1 - k % m.flush_period,
            Kernel::Dense(_) => 0,
        };
    }

    /// Makes cache entry `next` active, carrying the state over through physical x.
    fn switch_to(&mut self, next: usize) {
        if next == self.active {
            return;
        }
        let n2 = self.x.len();
        let old = &self.cache[self.active];
        for i in 0..n2 {
            self.x[i] = old.coordinate(&self.state, self.y_prev, i);
        }
        let u = self.state[self.state.len() - 1];
        let new = &self.cache[next];
        let len = new.state_len();
        self.state.resize(len, 0.0);
        new.load_physical(&self.x, u, &mut self.state);
        self.active = next;
        self.sync_countdown();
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
        Inverter::with_cache_built(model, keys, active, evict, true)
    }

    /// [`Inverter::with_cache`] for a [`Inverter::static_start`] inverter.
    pub fn with_cache_static(
        model: &ModalModel,
        keys: &[(f64, f64)],
        active: usize,
        evict: usize,
    ) -> Result<Inverter> {
        Inverter::with_cache_built(model, keys, active, evict, false)
    }

    fn with_cache_built(
        model: &ModalModel,
        keys: &[(f64, f64)],
        active: usize,
        evict: usize,
        probe: bool,
    ) -> Result<Inverter> {
        let (first, rest) = keys
            .split_first()
            .ok_or_else(|| Error::Numerical("an inverter needs one (tau, alpha)".into()))?;
        let mut inv = Inverter::build(model, first.0, first.1, probe)?;
        if rest.len() >= CACHE_SLOTS || active >= keys.len() || evict >= CACHE_SLOTS {
            return Err(Error::Numerical(
                "inconsistent inverter cache layout".into(),
            ));
        }
        for (tau, alpha) in rest {
            SAMPLE_PERIOD.check("tau", *tau, "s")?;
            ALPHA.check("alpha", *alpha, "")?;
            inv.cache.push(if probe {
                Entry::new(model, *tau, *alpha)?
            } else {
                Entry::unprobed(model, *tau, *alpha)?
            });
        }
        inv.active = active;
        inv.state.resize(inv.cache[active].state_len(), 0.0);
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
            self.x[k] = self.model.input_gain[k] * force / (w * w);
            self.x[n + k] = 0.0;
        }
        self.cache[self.active].load_physical(&self.x, force, &mut self.state);
        self.y_prev = y0;
        self.sample = Some(0);
        self.sync_countdown();
        Estimate { sample: 0, force }
    }

    /// Consumes strain sample y(j+1) and returns the estimate u(j+1): the one-step
    /// delay of eq. (12). Starts (as [`Inverter::start`]) if not started yet. A
    /// non-finite estimate (an overflowing sample) leaves the inverter as it was: state,
    /// last sample and index.
    #[inline(always)]
    pub fn step(&mut self, y: f64) -> Estimate {
        let Some(j) = self.sample else {
            return self.start(y);
        };
        // Decaying states are flushed to zero before they turn subnormal: a select per
        // element costs less than one subnormal operation.
        let force = match &self.cache[self.active].kernel {
            Kernel::Modal(m) => {
                // A countdown rather than a modulo: a division per sample costs more
                // than the step.
                if self.countdown == 0 {
                    let u = m.step(&mut self.state, y, self.y_prev, TINY);
                    if u.is_finite() {
                        self.countdown = m.flush_period - 1;
                    }
                    u
                } else {
                    let u = m.step_raw(&mut self.state, y, self.y_prev);
                    if u.is_finite() {
                        self.countdown -= 1;
                    }
                    u
                }
            }
            Kernel::Dense(d) => {
                let len = self.state.len();
                d.step(&self.state, &mut self.scratch[..len], y, self.y_prev);
                let u = self.scratch[len - 1];
                if u.is_finite() {
                    for (v, n) in self.state.iter_mut().zip(&self.scratch[..len]) {
                        *v = if n.abs() < TINY { 0.0 } else { *n };
                    }
                }
                u
            }
        };
        if force.is_finite() {
            self.y_prev = y;
            self.sample = Some(j + 1);
        }
        Estimate {
            sample: j + 1,
            force,
        }
    }

    /// The kernel state after the last step (for saving; its layout is the kernel's).
    pub fn state(&self) -> &[f64] {
        &self.state
    }

    /// Physical coordinate i of the estimator: q_(i+1) for i < N, qdot_(i+1-N) after.
    pub fn modal_coordinate(&self, i: usize) -> f64 {
        self.cache[self.active].coordinate(&self.state, self.y_prev, i)
    }

    /// The estimated force of the last step \[N\].
    pub fn force(&self) -> f64 {
        self.state[self.state.len() - 1]
    }

    /// Overwrites the state with one from [`Inverter::state`] of an inverter with the
    /// same cache layout.
    pub fn restore(&mut self, state: &[f64], y_prev: f64, sample: Option<u64>) {
        self.state.copy_from_slice(state);
        self.y_prev = y_prev;
        self.sample = sample;
        self.sync_countdown();
    }

    /// The last strain sample consumed and the index of the last estimate.
    pub fn history(&self) -> (f64, Option<u64>) {
        (self.y_prev, self.sample)
    }

    /// Chooses the batch path's kernel: vectorised (the default, where the processor has
    /// AVX2 and FMA; within round-off of the step path, about 1e-15 of the peak) or
    /// scalar (the step path's arithmetic: [`Inverter::invert`] then equals a loop of
    /// [`Inverter::step`] bit for bit).
    pub fn set_vectorised(&mut self, on: bool) {
        self.vectorised = on;
    }

    /// Inverts a whole record sampled at the current tau; row j is u(j).
    pub fn invert(&mut self, strain: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; strain.len()];
        self.invert_into(strain, &mut out);
        out
    }

    /// [`Inverter::invert`] into a caller's buffer of the same length (no allocation).
    pub fn invert_into(&mut self, strain: &[f64], out: &mut [f64]) {
        assert_eq!(strain.len(), out.len(), "one estimate per strain sample");
        let Some((first, rest)) = strain.split_first() else {
            return;
        };
        out[0] = self.start(*first).force;
        match &self.cache[self.active].kernel {
            Kernel::Modal(m) => {
                let batch = modal::Batch {
                    y_prev: *first,
                    ys: rest,
                    out: &mut out[1..],
                    tiny: TINY,
                };
                m.run(&mut self.state, batch, self.vectorised);
                self.y_prev = *strain.last().expect("non-empty");
                self.sample = Some(rest.len() as u64);
                self.sync_countdown();
            }
            Kernel::Dense(_) => {
                for (o, y) in out[1..].iter_mut().zip(rest) {
                    *o = self.step(*y).force;
                }
            }
        }
    }
}

/// Eq. (12) for any gauges and loads (module docs), for whole records; a stream of
/// samples is [`crate::estimate::stream::Stream`]. Its refusal is one numerical rule for
/// every configuration: the spectral radius of the recursion, at most 1. The paper's
/// condition, minimum phase ([`crate::design::is_minimum_phase`]), is the front ends' to
/// check: a large alpha can damp the recursion of gauges that are not minimum phase into
/// stability, and distorts the estimate instead.
#[derive(Clone, Debug)]
pub struct Eq12 {
    back_end: BackEnd,
    radius: f64,
}

#[derive(Clone, Debug)]
enum BackEnd {
    One(Box<Inverter>),
    Several(Box<MultiTheta>),
}

impl Eq12 {
    /// Eq. (12) for `model` at tau \[s\] and alpha, refused where its recursion is
    /// unstable: one gauge with the force on the modal kernel, the rest on the p x m
    /// recursion.
    pub fn new(model: &MultiModel, tau: f64, alpha: f64) -> Result<Eq12> {
        let e = Eq12::allowing_unstable(model, tau, alpha)?;
        e.check_stable()?;
        Ok(e)
    }

    /// [`Eq12::new`] without the refusal of an unstable recursion, for a caller that was
    /// asked to invert anyway: the estimate then grows with the spectral radius per
    /// sample.
    pub fn allowing_unstable(model: &MultiModel, tau: f64, alpha: f64) -> Result<Eq12> {
        let general = MultiTheta::allowing_unstable(model, tau, alpha)?;
        let radius = general.spectral_radius();
        let back_end = match model.single_channel() {
            Some(channel) => BackEnd::One(Box::new(Inverter::new(&channel, tau, alpha)?)),
            None => BackEnd::Several(Box::new(general)),
        };
        Ok(Eq12 { back_end, radius })
    }

    /// The p x m recursion at any gauges and loads, one gauge with the force included
    /// (the reference the modal kernel is tested against), refused where unstable.
    pub fn multivariable(model: &MultiModel, tau: f64, alpha: f64) -> Result<Eq12> {
        let general = MultiTheta::new(model, tau, alpha)?;
        Ok(Eq12 {
            radius: general.spectral_radius(),
            back_end: BackEnd::Several(Box::new(general)),
        })
    }

    /// The spectral radius of the recursion \[1\] (the estimate's growth per sample
    /// where it is above 1).
    pub fn spectral_radius(&self) -> f64 {
        self.radius
    }

    /// Refuses an unstable recursion (spectral radius above 1), with the reason.
    pub fn check_stable(&self) -> Result<()> {
        match &self.back_end {
            BackEnd::Several(t) => t.check_stable(),
            BackEnd::One(i) if self.radius > 1.0 + 1e-9 => Err(Error::Refused(format!(
                "eq. (12) is unstable at tau = {} s, alpha = {}: its recursion has spectral \
                 radius {:.6} > 1 (a zero of the gauge outside the left half-plane); raise \
                 alpha, move the gauge (dynfts design), or use the Kalman filter",
                i.tau(),
                i.alpha(),
                self.radius
            ))),
            BackEnd::One(_) => Ok(()),
        }
    }

    /// Each load's estimate [N, N m] (rows) from `strain` (one row per gauge; panics
    /// otherwise), sample j for strain sample j, each record from its static start.
    pub fn invert(&mut self, strain: &[Vec<f64>]) -> Vec<Vec<f64>> {
        match &mut self.back_end {
            BackEnd::One(i) => {
                assert_eq!(strain.len(), 1, "one row per gauge");
                vec![i.invert(&strain[0])]
            }
            BackEnd::Several(t) => {
                assert_eq!(strain.len(), t.gauges(), "one row per gauge");
                t.invert(strain)
            }
        }
    }
}

/// The quasi-static baseline `F = s EI / (c (L - h))` \[N\] from strain s \[1\] (the
/// strain over the model's full static gain).
///
/// ```
/// use dynfts_core::{estimate::theta::quasi_static_force, model::ModalModel};
/// let p = dynfts_core::beam::steel();
/// let (beam, h, c) = (p.beam, p.gauge_position, p.strain_per_curvature);
/// let model = ModalModel::new(&beam, h, c, 3)?;
/// // The static strain of a 10 N tip force reads back 10 N, whatever N.
/// let strain = c * beam.static_curvature(h, 10.0);
/// assert!((quasi_static_force(&model, strain) - 10.0).abs() < 1e-12);
/// # Ok::<(), dynfts_core::error::Error>(())
/// ```
pub fn quasi_static_force(model: &ModalModel, strain: f64) -> f64 {
    strain / model.full_static_gain
}
