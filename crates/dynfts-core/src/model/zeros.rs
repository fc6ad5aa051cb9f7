//! Invariant zeros of the p x m model (p >= m), structurally correct.
//!
//! The finite invariant zeros of (A, B, C) are the eigenvalues of the zero dynamics: the
//! map A + B F restricted to V*, the largest subspace on which some input keeps the
//! output at zero (Wonham and Morse's geometric form of the structure that Emami-Naeini
//! and Van Dooren's pencil reduction computes). V* is the limit of
//! `V_0 = R^2N, V_(k+1) = V_k ∩ ker C ∩ A^-1 (V_k + im B)`, every step a null space by
//! SVD; F is any map with (A + B F) V* in V*. No pencil with a singular leading matrix is
//! ever formed, so no infinite zero can be mistaken for a finite one. The construction
//! needs the system left-invertible (V* ∩ im B = 0: the gauges tell the loads apart),
//! which is checked. A tall system generically has V* = 0: no finite zeros. Time is
//! scaled by omega_N and the inputs and outputs to unit norm first (zeros do not depend
//! on either), so the rank decisions see unit-size entries.

use super::multi::MultiModel;
use crate::error::{Error, Result};
use nalgebra::{Complex, DMatrix};

/// Relative threshold of the rank decisions.
const RANK_TOL: f64 = 1e-9;

/// An orthonormal basis of the column space of `m`.
fn range(m: &DMatrix<f64>) -> DMatrix<f64> {
    if m.ncols() == 0 {
        return DMatrix::zeros(m.nrows(), 0);
    }
    let svd = m.clone().svd(true, false);
    let u = svd.u.expect("computed");
    let smax = svd.singular_values.max();
    let keep: Vec<usize> = (0..svd.singular_values.len())
        .filter(|&i| svd.singular_values[i] > RANK_TOL * smax.max(1.0))
        .collect();
    DMatrix::from_fn(m.nrows(), keep.len(), |r, c| u[(r, keep[c])])
}

/// An orthonormal basis of the null space of `m` (padded to a square so the SVD is full).
fn null_space(m: &DMatrix<f64>) -> DMatrix<f64> {
    let n = m.ncols();
    let rows = m.nrows().max(n);
    let mut padded = DMatrix::zeros(rows, n);
    padded.view_mut((0, 0), (m.nrows(), n)).copy_from(m);
    let svd = padded.svd(false, true);
    let vt = svd.v_t.expect("computed");
    let smax = svd.singular_values.max();
    let keep: Vec<usize> = (0..svd.singular_values.len())
        .filter(|&i| svd.singular_values[i] <= RANK_TOL * smax.max(1.0))
        .collect();
    DMatrix::from_fn(n, keep.len(), |r, c| vt[(keep[c], r)])
}

/// The scaled (A, B, C): time by omega_N, B's columns and C's rows to unit norm.
fn scaled(model: &MultiModel) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, f64) {
    let (a, mut b, mut c) = model.matrices();
    let s = model.omega[model.modes() - 1];
    let a = a / s;
    for mut col in b.column_iter_mut() {
        let nrm = col.norm();
        if nrm > 0.0 {
            col /= nrm;
        }
    }
    for mut row in c.row_iter_mut() {
        let nrm = row.norm();
        if nrm > 0.0 {
            row /= nrm;
        }
    }
    (a, b, c, s)
}

impl MultiModel {
    /// The finite invariant zeros [rad/s] (module docs).
    pub fn zeros(&self) -> Result<Vec<nalgebra::Complex<f64>>> {
        invariant_zeros(self)
    }

    /// Largest real part of the invariant zeros [rad/s], None without finite zeros.
    pub fn max_zero_real(&self) -> Result<Option<f64>> {
        Ok(self.zeros()?.iter().map(|z| z.re).reduce(f64::max))
    }

    /// Every finite zero in the open left half-plane (a tall system without finite
    /// zeros is minimum phase).
    pub fn is_minimum_phase(&self) -> Result<bool> {
        Ok(self.max_zero_real()?.is_none_or(|r| r < 0.0))
    }
}

/// The finite invariant zeros [rad/s] (module docs), sorted by magnitude.
pub fn invariant_zeros(model: &MultiModel) -> Result<Vec<Complex<f64>>> {
    let (a, b, c, s) = scaled(model);
    let n = a.nrows();
    let mut v = DMatrix::<f64>::identity(n, n);
    loop {
        let d = v.ncols();
        if d == 0 {
            return Ok(Vec::new());
        }
        // x = v y with C x = 0 and A x in span(V + im B).
        let mut vb = DMatrix::zeros(n, d + b.ncols());
        vb.view_mut((0, 0), (n, d)).copy_from(&v);
        vb.view_mut((0, d), (n, b.ncols())).copy_from(&b);
        let w = range(&vb);
        let off = DMatrix::<f64>::identity(n, n) - &w * w.transpose();
        let cv = &c * &v;
        let pav = &off * &a * &v;
        let mut stacked = DMatrix::zeros(cv.nrows() + pav.nrows(), d);
        stacked.view_mut((0, 0), (cv.nrows(), d)).copy_from(&cv);
        stacked
            .view_mut((cv.nrows(), 0), (pav.nrows(), d))
            .copy_from(&pav);
        let y = null_space(&stacked);
        if y.ncols() == d {
            break;
        }
        v = range(&(&v * y));
    }
    // V* ∩ im B = 0, else the zero dynamics are not unique (the loads are not told apart).
    let proj = DMatrix::<f64>::identity(n, n) - &v * v.transpose();
    let bp = &proj * &b;
    if range(&bp).ncols() < b.ncols() {
        return Err(Error::Refused(format!(
            "the gauges at {:?} m cannot tell {} apart dynamically (the system is not \
             left-invertible, so its inverse is not unique); move a gauge or drop a load",
            model.gauges.iter().map(|g| g.position).collect::<Vec<_>>(),
            model
                .loads
                .iter()
                .map(|l| l.name())
                .collect::<Vec<_>>()
                .join(" and ")
        )));
    }
    let rhs = -(&proj * &a * &v);
    let f = bp
        .svd(true, true)
        .solve(&rhs, 0.0)
        .map_err(|e| Error::Numerical(format!("zero dynamics: {e}")))?;
    let z = v.transpose() * (&a * &v + &b * f);
    let eig = super::eigenvalues(z).ok_or_else(|| {
        Error::Numerical(
            "the zero dynamics' eigenvalues did not converge; check that the model's \
             parameters are physically scaled"
                .into(),
        )
    })?;
    let mut zeros: Vec<Complex<f64>> = eig.iter().map(|e| e * s).collect();
    if zeros.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
        return Err(Error::Numerical(
            "the invariant zeros are not finite".into(),
        ));
    }
    zeros.sort_by(|x, y| x.norm().total_cmp(&y.norm()).then(x.im.total_cmp(&y.im)));
    Ok(zeros)
}

/// The smallest singular value of the Rosenbrock matrix `[z I - A, -B; C, 0]` over its
/// largest, in the scaled coordinates: ~1e-16 at an invariant zero.
pub fn rosenbrock_deficiency(model: &MultiModel, z: Complex<f64>) -> f64 {
    let (a, b, c, s) = scaled(model);
    let (n, m, p) = (a.nrows(), b.ncols(), c.nrows());
    let zs = z / s;
    let mut r = DMatrix::<Complex<f64>>::zeros(n + p, n + m);
    for i in 0..n {
        for j in 0..n {
            r[(i, j)] =
                Complex::new(-a[(i, j)], 0.0) + if i == j { zs } else { Complex::new(0.0, 0.0) };
        }
        for j in 0..m {
            r[(i, n + j)] = Complex::new(-b[(i, j)], 0.0);
        }
    }
    for i in 0..p {
        for j in 0..n {
            r[(n + i, j)] = Complex::new(c[(i, j)], 0.0);
        }
    }
    let sv = r.singular_values();
    sv.min() / sv.max()
}
