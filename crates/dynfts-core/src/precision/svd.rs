//! Singular values of graded lower-triangular Toeplitz matrices (M(h) of the design
//! study): one-sided Jacobi in extended precision, preconditioned by a row-sorted,
//! column-pivoted QR.

use super::Extended;
use crate::error::{Error, Result};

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
    log2_singular_values(columns, precondition)
}

/// Singular values of the block lower-triangular Toeplitz matrix of p x m blocks
/// `markov[i][j][k]` (gauge i, load j, lag k) with `block_cols` block columns, as log2
/// values, ascending: block row r, block column c holds `C A^(r-c) B` for r >= c. Row
/// `r p + i`, column `c m + j`.
pub fn block_toeplitz_log2_singular_values<T: Extended>(
    markov: &[Vec<Vec<T>>],
    block_cols: usize,
    precondition: bool,
) -> Result<Vec<f64>> {
    let p = markov.len();
    let m = markov.first().map_or(0, |r| r.len());
    let block_rows = markov
        .first()
        .and_then(|r| r.first())
        .map_or(0, |k| k.len());
    let columns: Vec<Vec<T>> = (0..block_cols * m)
        .map(|col| {
            let (c, j) = (col / m, col % m);
            (0..block_rows * p)
                .map(|row| {
                    let (r, i) = (row / p, row % p);
                    if r >= c { markov[i][j][r - c] } else { T::ZERO }
                })
                .collect()
        })
        .collect();
    log2_singular_values(columns, precondition)
}

/// Singular values of the matrix with these columns, as log2 values, ascending (see
/// [`toeplitz_log2_singular_values`] for the method).
pub fn log2_singular_values<T: Extended>(
    columns: Vec<Vec<T>>,
    precondition: bool,
) -> Result<Vec<f64>> {
    let cols = columns.len();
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
