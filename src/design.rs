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
use crate::dd::Dd;
use crate::error::{Error, Result, check_count};
use crate::mf::Mf;
use crate::model::ModalModel;
use nalgebra::DMatrix;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The extended-precision arithmetic the Jacobi SVD runs in.
pub trait Extended:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Zero.
    const ZERO: Self;
    /// The exact value of an f64.
    fn from_f64(x: f64) -> Self;
    /// The exact product of two f64.
    fn exact_product(a: f64, b: f64) -> Self;
    /// Leading f64 component.
    fn hi(self) -> f64;
    /// Rounded to f64.
    fn to_f64(self) -> f64;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Multiplication by 2^k.
    fn scale_pow2(self, k: i32) -> Self;
    /// Absolute value.
    fn abs(self) -> Self {
        if self.hi() < 0.0 { -self } else { self }
    }
    /// Relative precision of the arithmetic.
    const EPSILON: f64;
}

impl Extended for Dd {
    const ZERO: Dd = Dd::ZERO;
    const EPSILON: f64 = 1e-31;
    fn from_f64(x: f64) -> Dd {
        Dd::from_f64(x)
    }
    fn exact_product(a: f64, b: f64) -> Dd {
        Dd::mul_f64(a, b)
    }
    fn hi(self) -> f64 {
        self.hi
    }
    fn to_f64(self) -> f64 {
        Dd::to_f64(self)
    }
    fn sqrt(self) -> Dd {
        Dd::sqrt(self)
    }
    fn scale_pow2(self, k: i32) -> Dd {
        Dd::scale_pow2(self, k)
    }
}

/// `Extended` for K-component expansions; `$eps` is the orthogonality the Jacobi
/// rotations reach in practice (measured: about 2^-165 for K = 4).
macro_rules! extended_mf {
    ($k:literal, $eps:expr) => {
        impl Extended for Mf<$k> {
            const ZERO: Mf<$k> = Mf::ZERO;
            const EPSILON: f64 = $eps;
            fn from_f64(x: f64) -> Mf<$k> {
                Mf::from_f64(x)
            }
            fn exact_product(a: f64, b: f64) -> Mf<$k> {
                Mf::from_dd(Dd::mul_f64(a, b))
            }
            fn hi(self) -> f64 {
                Mf::hi(self)
            }
            fn to_f64(self) -> f64 {
                Mf::to_f64(self)
            }
            fn sqrt(self) -> Mf<$k> {
                Mf::sqrt(self)
            }
            fn scale_pow2(self, k: i32) -> Mf<$k> {
                Mf::scale_pow2(self, k)
            }
        }
    };
}
extended_mf!(4, 1e-49);

impl Extended for f64 {
    const ZERO: f64 = 0.0;
    const EPSILON: f64 = 1e-15;
    fn from_f64(x: f64) -> f64 {
        x
    }
    fn exact_product(a: f64, b: f64) -> f64 {
        a * b
    }
    fn hi(self) -> f64 {
        self
    }
    fn to_f64(self) -> f64 {
        self
    }
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    fn scale_pow2(self, k: i32) -> f64 {
        self * 2f64.powi(k)
    }
}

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

/// A column scaled to unit max-magnitude: `col = 2^exp * scaled`.
struct ScaledColumn<T> {
    exp: i32,
    v: Vec<T>,
}

impl<T: Extended> ScaledColumn<T> {
    fn new(v: Vec<T>) -> ScaledColumn<T> {
        let mut c = ScaledColumn { exp: 0, v };
        c.rescale();
        c
    }

    fn rescale(&mut self) {
        let m = self.v.iter().map(|x| x.hi().abs()).fold(0.0, f64::max);
        if m > 0.0 && m.is_finite() {
            let e = m.log2().floor() as i32;
            for x in &mut self.v {
                *x = x.scale_pow2(-e);
            }
            self.exp += e;
        }
    }

    /// Norm of the scaled vector (the true norm is `2^exp` times it).
    fn scaled_norm(&self) -> T {
        self.v.iter().fold(T::ZERO, |s, x| s + *x * *x).sqrt()
    }

    fn log2_norm(&self) -> f64 {
        self.scaled_norm().to_f64().log2() + self.exp as f64
    }
}

/// Singular values of the lower-triangular Toeplitz matrix built from `markov` with
/// `cols` columns, as log2 values (they overflow f64 for large N), ascending.
///
/// One-sided (Hestenes) Jacobi in the arithmetic `T`: columns are rotated pairwise
/// until orthogonal to 10 x T's precision; the column norms are then the singular values.
pub fn toeplitz_log2_singular_values<T: Extended>(
    markov: &[T],
    cols: usize,
    precondition: bool,
) -> Result<Vec<f64>> {
    let rows = markov.len();
    let columns: Vec<Vec<T>> = (0..cols)
        .map(|j| {
            (0..rows)
                .map(|i| if i >= j { markov[i - j] } else { T::ZERO })
                .collect()
        })
        .collect();
    // With `precondition`, Jacobi runs on the rows of R from a row-sorted, column-pivoted
    // QR of M: the same singular values, a square matrix of 2N instead of 4N-1 rows, and
    // far fewer sweeps (the preconditioning of LAPACK's xGEJSV). The small f64 case skips
    // it: there the QR's own rounding would cost accuracy and saves little time.
    let columns = if precondition {
        qrcp_rows(columns)
    } else {
        columns
    };
    let mut g: Vec<ScaledColumn<T>> = columns.into_iter().map(ScaledColumn::new).collect();
    let tol = 10.0 * T::EPSILON;
    let one = T::from_f64(1.0);
    let two = T::from_f64(2.0);
    let mut converged = false;
    for _sweep in 0..80 {
        let mut rotated = false;
        for p in 0..cols {
            for q in p + 1..cols {
                let (gp, gq) = {
                    let (l, r) = g.split_at_mut(q);
                    (&mut l[p], &mut r[0])
                };
                let np = gp.scaled_norm();
                let nq = gq.scaled_norm();
                if np.hi() == 0.0 || nq.hi() == 0.0 {
                    continue;
                }
                let dot =
                    gp.v.iter()
                        .zip(&gq.v)
                        .fold(T::ZERO, |s, (x, y)| s + *x * *y);
                let cosine = dot / (np * nq);
                if cosine.hi().abs() <= tol {
                    continue;
                }
                rotated = true;
                // ratio = |q| / |p| in true scale.
                let ratio = (nq / np).scale_pow2(gq.exp - gp.exp);
                let zeta = (ratio - one / ratio) / (cosine * two);
                let t = {
                    let az = zeta.abs();
                    // Beyond 1e100, az^2 would overflow; t = 1/(2 az) is then exact.
                    let t = if az.hi() > 1e100 {
                        one / (two * az)
                    } else {
                        one / (az + (one + az * az).sqrt())
                    };
                    if zeta.hi() < 0.0 { -t } else { t }
                };
                let cs = one / (one + t * t).sqrt();
                let sn = cs * t;
                // Bring both columns to a common exponent before mixing them.
                let e = gp.exp.max(gq.exp);
                let (sp, sq) = (gp.exp - e, gq.exp - e);
                for (x, y) in gp.v.iter_mut().zip(gq.v.iter_mut()) {
                    let a = x.scale_pow2(sp);
                    let b = y.scale_pow2(sq);
                    *x = cs * a - sn * b;
                    *y = sn * a + cs * b;
                }
                gp.exp = e;
                gq.exp = e;
                gp.rescale();
                gq.rescale();
            }
        }
        if !rotated {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(Error::Numerical(
            "one-sided Jacobi SVD of M(h) did not converge in 80 sweeps".into(),
        ));
    }
    let mut s: Vec<f64> = g.iter().map(|c| c.log2_norm()).collect();
    s.sort_by(f64::total_cmp);
    Ok(s)
}

/// `s * sqrt(sum (v_i / s)^2)` with s a power of two near max |v_i|: no overflow or
/// underflow over M's 80-plus decades.
fn scaled_norm<T: Extended>(v: &[T]) -> T {
    let m = v.iter().map(|x| x.hi().abs()).fold(0.0, f64::max);
    if m == 0.0 || !m.is_finite() {
        return T::ZERO;
    }
    let e = m.log2().floor() as i32;
    v.iter()
        .fold(T::ZERO, |acc, x| {
            let y = x.scale_pow2(-e);
            acc + y * y
        })
        .sqrt()
        .scale_pow2(e)
}

/// The rows of R in `A P = Q R` (Householder with column pivoting, after sorting A's rows
/// by decreasing norm), from A's columns. Singular values of R are those of A.
fn qrcp_rows<T: Extended>(mut a: Vec<Vec<T>>) -> Vec<Vec<T>> {
    let cols = a.len();
    let rows = a.first().map_or(0, |c| c.len());
    // Row sorting by norm, for the accuracy of Householder QR on row-graded matrices.
    let row_norm =
        |i: usize, a: &Vec<Vec<T>>| scaled_norm(&a.iter().map(|c| c[i]).collect::<Vec<_>>()).hi();
    let mut order: Vec<usize> = (0..rows).collect();
    let norms: Vec<f64> = (0..rows).map(|i| row_norm(i, &a)).collect();
    order.sort_by(|x, y| norms[*y].total_cmp(&norms[*x]));
    for c in a.iter_mut() {
        let sorted: Vec<T> = order.iter().map(|i| c[*i]).collect();
        *c = sorted;
    }
    let n = cols.min(rows);
    for k in 0..n {
        // Pivot: the remaining column of largest norm below row k.
        let (piv, _) = (k..cols)
            .map(|j| (j, scaled_norm(&a[j][k..]).hi()))
            .fold((k, -1.0), |best, c| if c.1 > best.1 { c } else { best });
        a.swap(k, piv);
        let alpha = scaled_norm(&a[k][k..]);
        if alpha.hi() == 0.0 {
            continue;
        }
        let alpha = if a[k][k].hi() > 0.0 { -alpha } else { alpha };
        // v = x - alpha e_1, normalised; H = I - 2 v v^T.
        let mut v: Vec<T> = a[k][k..].to_vec();
        v[0] = v[0] - alpha;
        let vn = scaled_norm(&v);
        if vn.hi() == 0.0 {
            continue;
        }
        let inv = T::from_f64(1.0) / vn;
        for x in v.iter_mut() {
            *x = *x * inv;
        }
        let two = T::from_f64(2.0);
        for col in a.iter_mut().skip(k + 1) {
            let d = v
                .iter()
                .zip(&col[k..])
                .fold(T::ZERO, |s, (x, y)| s + *x * *y)
                * two;
            for (y, x) in col[k..].iter_mut().zip(&v) {
                *y = *y - d * *x;
            }
        }
        a[k][k] = alpha;
        for y in a[k][k + 1..].iter_mut() {
            *y = T::ZERO;
        }
    }
    (0..n)
        .map(|i| {
            (0..cols)
                .map(|j| if j >= i { a[j][i] } else { T::ZERO })
                .collect()
        })
        .collect()
}

/// sigma_min(M(h)) [in M's units]: f64 Jacobi to N = 5, double-double to N = 9,
/// 4-component expansions to N = 12; all agree with mpmath to better than 1e-6 (see the
/// tests).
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
    /// Gauge position h [m].
    pub h: f64,
    /// Smallest singular value of M(h).
    pub sigma_min: f64,
    /// Largest real part of the transmission zeros [rad/s]; `None` when G has none.
    pub max_zero_real: Option<f64>,
    /// Whether the inverse is stable here (every zero in the open left half-plane).
    pub admissible: bool,
}

/// Everything the design study needs besides h.
#[derive(Clone, Copy, Debug)]
pub struct DesignSetup {
    /// The beam.
    pub beam: Beam,
    /// Gauge factor c [m].
    pub c: f64,
    /// Number of modes N.
    pub modes: usize,
}

impl DesignSetup {
    /// Checks the beam and N against the model's range (sigma_min narrows it further).
    pub fn new(beam: Beam, c: f64, modes: usize) -> Result<DesignSetup> {
        check_count("N", modes as i64, 1, crate::model::MAX_MODES)?;
        beam.validate()?;
        Ok(DesignSetup { beam, c, modes })
    }

    /// The model at h.
    pub fn model(&self, h: f64) -> Result<ModalModel> {
        ModalModel::new(&self.beam, h, self.c, self.modes)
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

    /// Admissible intervals [m] from a sweep of (h, admissible): runs of admissible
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
    crate::error::Bound {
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
            let setup = DesignSetup::new(model.beam, model.c, model.modes())?;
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
