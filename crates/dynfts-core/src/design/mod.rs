//! Gauge placement (Section 3) for any gauges and loads: the invertibility matrix M, its
//! smallest singular value, the minimum-phase test, and the placement: for one gauge the
//! paper's sweep over h with the admissible intervals and the optimum (10), for several
//! the search of [`search`].
//!
//! M is p(4N-1) x 2Nm, block row i and block column j holding `C A^(i-j) B` (p x m) for
//! i >= j (errata point 5); one gauge with the force is the seed's (4N-1) x 2N M, and
//! runs the single-channel kernels ([`sigma_min`], the scalar zeros), which give its
//! figures to the last bit as they always have. Row i
//! grows like omega_N^i, so its singular values span 16 decades at N = 3 and over 80 at
//! N = 8. sigma_min is then ill-conditioned with respect to unstructured perturbations
//! of the entries (one f64 ulp moves it by percents at N = 6) but well-conditioned with
//! respect to the physical parameters. So the Markov parameters are summed mode by mode
//! in extended precision and M's singular values come from one-sided Jacobi in the same
//! arithmetic: double-double up to N = 9, 4-component expansions (about 212 bits) up to
//! N = 12.

use crate::beam::Beam;
use crate::error::{Error, Result};
use crate::model::multi::{Gauge, Load, MultiModel};
use crate::model::{Damping, ModalModel};
use crate::precision::dd::Dd;
use crate::precision::mf::Mf;
use crate::precision::svd::{block_toeplitz_log2_singular_values, toeplitz_log2_singular_values};
use crate::validate::check_count;
use nalgebra::DMatrix;

pub mod search;

/// Largest N for which sigma_min is computed (zeros and admissibility work for any N).
pub const MAX_DESIGN_MODES: usize = 12;
/// Up to this N, double-double suffices (about 1e-10 against mpmath at N = 9); from
/// N = 10 it errs by percents, so the Jacobi SVD switches to 4-component expansions.
pub const MAX_DOUBLE_DOUBLE_MODES: usize = 9;
/// Up to this N, one-sided Jacobi in plain f64 on the double-double Markov parameters
/// stays within 1e-10 of the double-double result along the whole beam (a test sweeps
/// it). At N = 4 it errs by up to 1e-7 and at N = 5 by 7e-6, too close to the 1e-6
/// requirement, so larger N use double-double.
pub const MAX_F64_MODES: usize = 3;

/// The invertibility matrix M(h) in f64, for display and plain-SVD comparisons.
pub fn invertibility_matrix(model: &ModalModel) -> DMatrix<f64> {
    let n = model.modes();
    let hk: Vec<f64> = model
        .markov::<Dd>(4 * n - 1)
        .iter()
        .map(|d| d.to_f64())
        .collect();
    DMatrix::from_fn(
        4 * n - 1,
        2 * n,
        |i, j| if i >= j { hk[i - j] } else { 0.0 },
    )
}

/// sigma_min(M(h)) [in M's units]: f64 Jacobi to N = 5, double-double to N = 9,
/// 4-component expansions to N = 12; all agree with mpmath to better than 1e-6 (see the
/// tests).
///
/// It falls from the clamp to the free end, where the system is not invertible:
///
/// ```
/// use dynfts_core::{design::sigma_min, model::ModalModel};
/// let beam = dynfts_core::beam::unit().beam;
/// let at = |h| sigma_min(&ModalModel::new(&beam, h, 1.0, 3).unwrap()).unwrap();
/// assert!(at(0.1) > at(0.5) && at(0.5) > at(0.9) && at(0.9) > 0.0);
/// ```
pub fn sigma_min(model: &ModalModel) -> Result<f64> {
    let n = model.modes();
    check_count("N (for sigma_min)", n as i64, 1, MAX_DESIGN_MODES)?;
    let s = if n <= MAX_F64_MODES {
        let markov: Vec<f64> = model
            .markov::<Dd>(4 * n - 1)
            .iter()
            .map(|d| d.to_f64())
            .collect();
        toeplitz_log2_singular_values(&markov, 2 * n, false)?
    } else if n <= MAX_DOUBLE_DOUBLE_MODES {
        toeplitz_log2_singular_values(&model.markov::<Dd>(4 * n - 1), 2 * n, true)?
    } else {
        toeplitz_log2_singular_values(&model.markov::<Mf<4>>(4 * n - 1), 2 * n, true)?
    };
    Ok(s[0].exp2())
}

/// With several gauges and the force, double-double suffices to this N (mpmath: within
/// 1e-6 at N = 3..6 for two and three gauges, 1.4e-5 at N = 7, wrong at N = 8).
pub const MAX_DOUBLE_DOUBLE_GAUGES: usize = 6;
/// With force and moment, double-double suffices to this N (mpmath: 1e-12 at N = 4,
/// 4e-5 at N = 5, 0.4 % at N = 6), so from N = 5 the 4-component expansions take over.
pub const MAX_DOUBLE_DOUBLE_TWO_LOADS: usize = 4;

/// sigma_min of the block Toeplitz M (module docs). One gauge and the force is the
/// single gauge's computation; otherwise Jacobi runs in double-double up to N = 6 for
/// the force alone (to N = 4 with the moment too, whose M is far worse conditioned) and
/// in 4-component expansions beyond, on Markov parameters with exact residues (the f64
/// tier of the single gauge loses the residues' rank-one structure).
pub fn multi_sigma_min(model: &MultiModel) -> Result<f64> {
    let n = model.modes();
    check_count("N (for sigma_min)", n as i64, 1, MAX_DESIGN_MODES)?;
    if let Some(channel) = model.single_channel() {
        return sigma_min(&channel);
    }
    let count = 4 * n - 1;
    let dd_limit = if model.inputs() == 1 {
        MAX_DOUBLE_DOUBLE_GAUGES
    } else {
        MAX_DOUBLE_DOUBLE_TWO_LOADS
    };
    let s = if n <= dd_limit {
        block_toeplitz_log2_singular_values(&model.markov::<Dd>(count), 2 * n, true)?
    } else {
        block_toeplitz_log2_singular_values(&model.markov::<Mf<4>>(count), 2 * n, true)?
    };
    Ok(s[0].exp2())
}

/// Whether eq. (12)'s inverse of `model` is stable: one gauge with the force by the
/// scalar zeros (the paper's test, as [`ModalModel::is_minimum_phase`]), otherwise by the
/// invariant zeros.
pub fn is_minimum_phase(model: &MultiModel) -> Result<bool> {
    match model.single_channel() {
        Some(channel) => channel.is_minimum_phase(),
        None => model.is_minimum_phase(),
    }
}

/// One gauge position of the design sweep.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct DesignPoint {
    /// Gauge position h \[m\].
    pub h: f64,
    /// Smallest singular value of M(h).
    pub sigma_min: f64,
    /// Largest real part of the transmission zeros [rad/s]; `None` when G has none.
    pub max_zero_real: Option<f64>,
    /// Whether the inverse is stable here (every zero in the open left half-plane).
    pub admissible: bool,
}

/// One configuration of the gauges, evaluated.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ConfigurationPoint {
    /// The gauges.
    pub gauges: Vec<Gauge>,
    /// sigma_min of M (0 when the loads cannot be told apart).
    pub sigma_min: f64,
    /// Largest real part of the invariant zeros [rad/s], None without finite zeros.
    pub max_zero_real: Option<f64>,
    /// The invariant zeros [rad/s] as (re, im).
    pub zeros: Vec<[f64; 2]>,
    /// Minimum phase (and left-invertible).
    pub admissible: bool,
}

/// Everything the study needs besides the gauges' positions.
#[derive(Clone, Debug)]
pub struct DesignSetup {
    /// The beam.
    pub beam: Beam,
    /// How its modes are damped.
    pub damping: Damping,
    /// Strain per curvature c of each gauge \[m\] (one entry per gauge).
    pub strain_per_curvature: Vec<f64>,
    /// The loads.
    pub loads: Vec<Load>,
    /// Number of modes N.
    pub modes: usize,
}

impl DesignSetup {
    /// One gauge of factor c \[m\] under the force, structurally damped: the paper's study.
    /// Checks the beam and N against the model's range (sigma_min narrows it further).
    pub fn new(beam: Beam, c: f64, modes: usize) -> Result<DesignSetup> {
        DesignSetup::gauges_and_loads(beam, vec![c], vec![Load::Force], modes)
    }

    /// Gauges of factors `strain_per_curvature` \[m\] under `loads`, structurally damped
    /// (the beam, N and the counts checked).
    pub fn gauges_and_loads(
        beam: Beam,
        strain_per_curvature: Vec<f64>,
        loads: Vec<Load>,
        modes: usize,
    ) -> Result<DesignSetup> {
        check_count("N", modes as i64, 1, crate::model::MAX_MODES)?;
        check_count(
            "gauges",
            strain_per_curvature.len() as i64,
            1,
            crate::model::multi::MAX_GAUGES,
        )?;
        check_count("loads", loads.len() as i64, 1, 2)?;
        beam.validate()?;
        Ok(DesignSetup {
            beam,
            damping: Damping::Structural,
            strain_per_curvature,
            loads,
            modes,
        })
    }

    /// The setup with the modes damped by `damping` (checked).
    pub fn with_damping(mut self, damping: Damping) -> Result<DesignSetup> {
        damping.validate("damping ratio")?;
        self.damping = damping;
        Ok(self)
    }

    /// Gauges p.
    pub fn gauges(&self) -> usize {
        self.strain_per_curvature.len()
    }

    /// The model with the gauges at `positions` \[m\].
    pub fn model(&self, positions: &[f64]) -> Result<MultiModel> {
        let gauges: Vec<Gauge> = positions
            .iter()
            .zip(&self.strain_per_curvature)
            .map(|(h, c)| Gauge {
                position: *h,
                strain_per_curvature: *c,
            })
            .collect();
        MultiModel::new(&self.beam, &gauges, &self.loads, self.modes, &self.damping)
    }

    /// The configuration at `positions` \[m\]: a system whose loads cannot be told apart is
    /// inadmissible with sigma_min 0, not an error.
    pub fn evaluate(&self, positions: &[f64]) -> Result<ConfigurationPoint> {
        let m = self.model(positions)?;
        match m.zeros() {
            Ok(zeros) => {
                let max_zero_real = zeros.iter().map(|z| z.re).reduce(f64::max);
                Ok(ConfigurationPoint {
                    sigma_min: multi_sigma_min(&m)?,
                    admissible: max_zero_real.is_none_or(|r| r < 0.0),
                    max_zero_real,
                    zeros: zeros.iter().map(|z| [z.re, z.im]).collect(),
                    gauges: m.gauges,
                })
            }
            Err(Error::Refused(_)) => Ok(ConfigurationPoint {
                sigma_min: 0.0,
                admissible: false,
                max_zero_real: None,
                zeros: Vec::new(),
                gauges: m.gauges,
            }),
            Err(e) => Err(e),
        }
    }

    /// Admissibility alone.
    pub(crate) fn admissible(&self, positions: &[f64]) -> Result<bool> {
        let m = self.model(positions)?;
        match m.zeros() {
            Ok(z) => Ok(z.iter().all(|z| z.re < 0.0)),
            Err(Error::Refused(_)) => Ok(false),
            Err(e) => Err(e),
        }
    }

    /// `points` positions spread evenly over the open interval (0, L), per gauge.
    pub fn grid(&self, points: usize) -> Vec<f64> {
        let l = self.beam.length;
        (1..=points)
            .map(|i| l * i as f64 / (points + 1) as f64)
            .collect()
    }

    /// One gauge with the force: its single-channel model at h \[m\], which the sweep's
    /// kernels take; None for other gauges and loads.
    pub fn channel(&self, h: f64) -> Result<Option<ModalModel>> {
        if self.gauges() != 1 || self.loads != [Load::Force] {
            return Ok(None);
        }
        let c = self.strain_per_curvature[0];
        ModalModel::with_damping(&self.beam, h, c, self.modes, &self.damping).map(Some)
    }

    fn one_gauge(&self) -> Result<()> {
        if self.gauges() != 1 {
            return Err(Error::InvalidParameter {
                name: "gauges".into(),
                value: self.gauges().to_string(),
                valid: "1 for the sweep over h (several gauges are searched: design::search)"
                    .into(),
            });
        }
        Ok(())
    }

    /// One gauge: the sweep's point at h \[m\].
    pub fn point(&self, h: f64) -> Result<DesignPoint> {
        self.one_gauge()?;
        if let Some(m) = self.channel(h)? {
            let max_zero_real = m.max_zero_real()?;
            return Ok(DesignPoint {
                h,
                sigma_min: sigma_min(&m)?,
                max_zero_real,
                admissible: max_zero_real.is_none_or(|r| r < 0.0),
            });
        }
        let p = self.evaluate(&[h])?;
        Ok(DesignPoint {
            h,
            sigma_min: p.sigma_min,
            max_zero_real: p.max_zero_real,
            admissible: p.admissible,
        })
    }

    fn admissible_at(&self, h: f64) -> Result<bool> {
        match self.channel(h)? {
            Some(m) => m.is_minimum_phase(),
            None => self.admissible(&[h]),
        }
    }

    /// One gauge: the sweep over the grid, its positions shared out over the machine's
    /// cores (each position is independent; the result is in grid order and identical to a
    /// serial run).
    pub fn sweep(&self, points: usize) -> Result<Vec<DesignPoint>> {
        self.one_gauge()?;
        let grid = self.grid(points);
        parallel(grid.len(), &|i| self.point(grid[i]))
    }

    /// One gauge: admissibility alone (no sigma_min) over `points` grid positions.
    pub fn admissibility_sweep(&self, points: usize) -> Result<Vec<(f64, bool)>> {
        self.one_gauge()?;
        self.grid(points)
            .into_iter()
            .map(|h| Ok((h, self.admissible_at(h)?)))
            .collect()
    }

    /// One gauge: the admissible intervals \[m\] from a sweep of (h, admissible): runs of admissible
    /// points, with each interior boundary refined by bisection to 1e-9 L. A run that
    /// reaches the grid's end is extended to the beam's end (0 or L), which itself is
    /// excluded (open interval).
    pub fn admissible_intervals(&self, sweep: &[(f64, bool)]) -> Result<Vec<(f64, f64)>> {
        let l = self.beam.length;
        let mut out = Vec::new();
        let mut i = 0;
        while i < sweep.len() {
            if !sweep[i].1 {
                i += 1;
                continue;
            }
            let start = i;
            while i < sweep.len() && sweep[i].1 {
                i += 1;
            }
            let a = if start == 0 {
                0.0
            } else {
                self.boundary(sweep[start - 1].0, sweep[start].0)?
            };
            let b = if i == sweep.len() {
                l
            } else {
                self.boundary(sweep[i].0, sweep[i - 1].0)?
            };
            out.push((a, b));
        }
        Ok(out)
    }

    /// Bisects between an inadmissible and an admissible h; returns the admissible side.
    fn boundary(&self, mut bad: f64, mut good: f64) -> Result<f64> {
        let tol = 1e-9 * self.beam.length;
        while (good - bad).abs() > tol {
            let mid = 0.5 * (good + bad);
            if self.admissible_at(mid)? {
                good = mid;
            } else {
                bad = mid;
            }
        }
        Ok(good)
    }

    /// One gauge: the optimum (10) with a placement tolerance `tol_fraction * L`: the h maximising
    /// sigma_min among positions whose whole tolerance band lies in one admissible
    /// interval. Candidates are the sweep points and each interval's left end plus the
    /// band (where a sigma_min falling with h peaks). `None` if no band fits.
    pub fn optimal_placement(
        &self,
        sweep: &[DesignPoint],
        intervals: &[(f64, f64)],
        tol_fraction: f64,
    ) -> Result<Option<DesignPoint>> {
        let band = tol_fraction * self.beam.length;
        let fits = |h: f64| {
            intervals
                .iter()
                .any(|(a, b)| h - band >= *a && h + band <= *b)
        };
        let mut best: Option<DesignPoint> = None;
        let mut consider = |p: DesignPoint| {
            if fits(p.h) && best.is_none_or(|b| p.sigma_min > b.sigma_min) {
                best = Some(p);
            }
        };
        for p in sweep {
            consider(*p);
        }
        for (a, _) in intervals {
            let h = a + band;
            if h > 0.0 && h < self.beam.length && fits(h) {
                consider(self.point(h)?);
            }
        }
        Ok(best)
    }
}

/// Runs `f` over `0..count` on the machine's cores, results in order.
pub(crate) fn parallel<T: Send>(
    count: usize,
    f: &(dyn Fn(usize) -> Result<T> + Sync),
) -> Result<Vec<T>> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(8)
        .min(count.max(1));
    if threads <= 1 || count < 16 {
        return (0..count).map(f).collect();
    }
    let chunk = count.div_ceil(threads);
    let parts: Vec<Result<Vec<T>>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                scope.spawn(move || {
                    (t * chunk..((t + 1) * chunk).min(count))
                        .map(f)
                        .collect::<Result<Vec<T>>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join().unwrap_or_else(|_| {
                    Err(Error::Numerical(
                        "a placement search worker panicked".into(),
                    ))
                })
            })
            .collect()
    });
    let mut out = Vec::with_capacity(count);
    for p in parts {
        out.extend(p?);
    }
    Ok(out)
}

/// Checks a placement tolerance fraction in [0, 0.5).
pub fn check_tolerance(name: &str, tol: f64) -> Result<f64> {
    crate::validate::Bound {
        lo: 0.0,
        hi: 0.5,
        lo_inclusive: true,
        hi_inclusive: false,
    }
    .check(name, tol, "(fraction of L)")
}

/// Points of the admissibility sweep behind [`require_minimum_phase`].
pub const ADMISSIBILITY_POINTS: usize = 400;

/// `Ok` when the model's inverse is stable; else `NotMinimumPhase` with the admissible
/// intervals for its N, so the user learns where the gauge may go.
pub fn require_minimum_phase(model: &ModalModel) -> Result<()> {
    let max_zero_real = model.max_zero_real()?;
    match max_zero_real {
        Some(r) if r >= 0.0 => {
            let Some(beam) = model.beam else {
                return Err(Error::Refused(format!(
                    "the experimental modal model with N = {} is not minimum phase at its \
                     gauge (a transmission zero at real part {r:.4e} rad/s), so eq. (12)'s \
                     inverse is unstable; use the Kalman estimator, or fewer modes",
                    model.modes()
                )));
            };
            let structural = (0..model.modes()).all(|k| model.zeta[k] == beam.damping_ratio(k + 1));
            let damping = if structural {
                Damping::Structural
            } else {
                Damping::Ratios(model.zeta.clone())
            };
            let setup = DesignSetup::new(beam, model.c, model.modes())?.with_damping(damping)?;
            let sweep = setup.admissibility_sweep(ADMISSIBILITY_POINTS)?;
            Err(Error::NotMinimumPhase {
                h: model.h,
                modes: model.modes(),
                max_zero_real: r,
                admissible: setup.admissible_intervals(&sweep)?,
            })
        }
        _ => Ok(()),
    }
}
