//! Gauge placement (Section 3): the invertibility matrix M(h), its smallest singular
//! value, the minimum-phase test, the admissible intervals of h and the optimum (10).
//!
//! M is (4N-1) x 2N with `M[i][j] = C A^(i-j) B` for i >= j (errata point 5). Row i
//! grows like omega_N^i, so its singular values span 16 decades at N = 3 and over 80 at
//! N = 8. sigma_min is then ill-conditioned with respect to unstructured perturbations
//! of the entries (one f64 ulp moves it by percents at N = 6) but well-conditioned with
//! respect to the physical parameters. So the Markov parameters are summed mode by mode
//! in extended precision and M's singular values come from one-sided Jacobi in the same
//! arithmetic: double-double up to N = 9, 4-component expansions (about 212 bits) up to
//! N = 12.

use crate::beam::Beam;
use crate::error::{Error, Result};
use crate::model::{Damping, ModalModel};
use crate::precision::dd::Dd;
use crate::precision::mf::Mf;
use crate::precision::svd::toeplitz_log2_singular_values;
use crate::validate::check_count;
use nalgebra::DMatrix;

pub mod multi;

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

/// Everything the design study needs besides h.
#[derive(Clone, Debug)]
pub struct DesignSetup {
    /// The beam.
    pub beam: Beam,
    /// How its modes are damped.
    pub damping: Damping,
    /// Gauge factor c \[m\].
    pub c: f64,
    /// Number of modes N.
    pub modes: usize,
}

impl DesignSetup {
    /// Checks the beam and N against the model's range (sigma_min narrows it further).
    pub fn new(beam: Beam, c: f64, modes: usize) -> Result<DesignSetup> {
        check_count("N", modes as i64, 1, crate::model::MAX_MODES)?;
        beam.validate()?;
        Ok(DesignSetup {
            beam,
            damping: Damping::Structural,
            c,
            modes,
        })
    }

    /// The setup with the modes damped by `damping` (checked).
    pub fn with_damping(mut self, damping: Damping) -> Result<DesignSetup> {
        damping.validate("damping ratio")?;
        self.damping = damping;
        Ok(self)
    }

    /// The model at h.
    pub fn model(&self, h: f64) -> Result<ModalModel> {
        ModalModel::with_damping(&self.beam, h, self.c, self.modes, &self.damping)
    }

    /// The design point at h.
    pub fn evaluate(&self, h: f64) -> Result<DesignPoint> {
        let m = self.model(h)?;
        let max_zero_real = m.max_zero_real()?;
        Ok(DesignPoint {
            h,
            sigma_min: sigma_min(&m)?,
            max_zero_real,
            admissible: max_zero_real.is_none_or(|r| r < 0.0),
        })
    }

    fn admissible_at(&self, h: f64) -> Result<bool> {
        self.model(h)?.is_minimum_phase()
    }

    /// `points` gauge positions spread evenly over the open interval (0, L).
    pub fn grid(&self, points: usize) -> Vec<f64> {
        let l = self.beam.length;
        (1..=points)
            .map(|i| l * i as f64 / (points + 1) as f64)
            .collect()
    }

    /// The sweep over the grid, its positions shared out over the machine's cores (each
    /// position is independent; the result is in grid order and identical to a serial run).
    pub fn sweep(&self, points: usize) -> Result<Vec<DesignPoint>> {
        let grid = self.grid(points);
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(8)
            .min(grid.len().max(1));
        if threads <= 1 || grid.len() < 16 {
            return grid.into_iter().map(|h| self.evaluate(h)).collect();
        }
        let chunk = grid.len().div_ceil(threads);
        let parts: Vec<Result<Vec<DesignPoint>>> = std::thread::scope(|scope| {
            let handles: Vec<_> = grid
                .chunks(chunk)
                .map(|hs| scope.spawn(move || hs.iter().map(|h| self.evaluate(*h)).collect()))
                .collect();
            handles
                .into_iter()
                .map(|t| {
                    t.join().unwrap_or_else(|_| {
                        Err(Error::Numerical("a design sweep worker panicked".into()))
                    })
                })
                .collect()
        });
        let mut out = Vec::with_capacity(grid.len());
        for p in parts {
            out.extend(p?);
        }
        Ok(out)
    }

    /// Admissibility alone (no sigma_min) over `points` grid positions.
    pub fn admissibility_sweep(&self, points: usize) -> Result<Vec<(f64, bool)>> {
        self.grid(points)
            .into_iter()
            .map(|h| Ok((h, self.admissible_at(h)?)))
            .collect()
    }

    /// Admissible intervals \[m\] from a sweep of (h, admissible): runs of admissible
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

    /// The optimum (10) with a placement tolerance `tol_fraction * L`: the h maximising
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
                consider(self.evaluate(h)?);
            }
        }
        Ok(best)
    }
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
