//! Eq. (12) as printed: the dense (2N+1) x (2N+1) one-step map of the implicit system.
//! It is the reference the modal kernel is tested against, and the fallback when a
//! configuration cannot be decoupled well.

use super::implicit_system;
use crate::error::{Error, Result};
use crate::model::ModalModel;
use nalgebra::DMatrix;

/// `w(j+1) = P w(j) + q [theta (y(j+1) - y(j)) + y(j)]` with `w = [x; u]`.
#[derive(Clone, Debug)]
pub struct DenseMap {
    pub(crate) theta: f64,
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
pub(crate) fn norm1(m: &DMatrix<f64>) -> f64 {
    m.column_iter()
        .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

impl DenseMap {
    /// Factorises `E - tau theta F` once and forms the one-step map.
    pub fn new(model: &ModalModel, tau: f64, alpha: f64) -> Result<DenseMap> {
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
        Ok(DenseMap {
            theta,
            p: pr,
            q: q.iter().copied().collect(),
        })
    }

    /// The one-step map: row-major P, q and theta (for peers and exports).
    pub fn parts(&self) -> (&[f64], &[f64], f64) {
        (&self.p, &self.q, self.theta)
    }

    /// Length of the state `[x; u]`.
    pub fn state_len(&self) -> usize {
        self.q.len()
    }

    /// One step from `w` (into `next`), driven by y(j) = `y_prev`, y(j+1) = `y`.
    #[inline]
    pub fn step(&self, w: &[f64], next: &mut [f64], y: f64, y_prev: f64) {
        let drive = self.theta * (y - y_prev) + y_prev;
        let dim = self.q.len();
        for ((row, qi), ni) in self.p.chunks_exact(dim).zip(&self.q).zip(next.iter_mut()) {
            let mut acc = qi * drive;
            for (pij, wj) in row.iter().zip(w) {
                acc += pij * wj;
            }
            *ni = acc;
        }
    }
}

/// Eq. (12) run densely from the static start: the reference implementation.
pub fn invert_dense(model: &ModalModel, tau: f64, alpha: f64, strain: &[f64]) -> Result<Vec<f64>> {
    let map = DenseMap::new(model, tau, alpha)?;
    let n = model.modes();
    let mut w = vec![0.0; 2 * n + 1];
    let mut next = w.clone();
    let Some(&y0) = strain.first() else {
        return Ok(Vec::new());
    };
    let force = y0 / model.static_gain();
    for ((wk, b), om) in w.iter_mut().zip(&model.input_gain).zip(&model.omega) {
        *wk = b * force / (om * om);
    }
    w[2 * n] = force;
    let mut out = vec![force];
    for j in 1..strain.len() {
        map.step(&w, &mut next, strain[j], strain[j - 1]);
        std::mem::swap(&mut w, &mut next);
        out.push(w[2 * n]);
    }
    Ok(out)
}
