//! Eq. (12) for several gauges and loads, u in R^m and y in R^p.
//!
//! The theta method on the implicit system (11), `E w' = F w + G y` with `w = [x; u]`,
//! splits into the dynamic rows, which give
//! `x(j+1) = X x(j) + Y u(j) + Z u(j+1)` (X = M^-1 (I + tau (1 - theta) A),
//! Y = tau (1 - theta) M^-1 B, Z = tau theta M^-1 B, M = I - tau theta A), and the
//! algebraic rows `theta (C x(j+1) - y(j+1)) + (1 - theta) (C x(j) - y(j)) = 0`, p
//! equations for the m unknowns u(j+1) through `theta C Z u(j+1) = r`.
//!
//! For p = m this is eq. (12) unchanged (`theta C Z` square). For p > m the equations
//! are over-determined, and the extension chosen is their least-squares solution each
//! step, `u(j+1) = (theta C Z)^+ r`, with every gauge's equation weighted by the inverse
//! of its static strain scale (so gauges of different sensitivity count alike): it is
//! eq. (12) where the gauges agree, and the load that best explains all of them where
//! noise makes them disagree. The recursion is a fixed linear map of w; its spectral
//! radius is computed when it is prepared and an unstable one is refused with the
//! reason (for p = m it is unstable exactly when a zero is, as for one gauge).

use crate::error::{Error, Result};
use crate::model::multi::MultiModel;
use nalgebra::{Complex, DMatrix, DVector};

/// The prepared recursion `w(j+1) = P w(j) + Q1 y(j+1) + Q0 y(j)`.
#[derive(Clone, Debug)]
pub struct MultiTheta {
    p: DMatrix<f64>,
    q1: DMatrix<f64>,
    q0: DMatrix<f64>,
    /// `[P Q1 Q0]` column-major, for the per-step product in one pass.
    g: Vec<f64>,
    radius: f64,
    /// The sampling period \[s\] and alpha it was prepared for.
    tau: f64,
    alpha: f64,
    modes: usize,
    loads: usize,
    /// The N-mode static solve (m x p) and the modes, for the static start.
    static_solve: DMatrix<f64>,
    omega: Vec<f64>,
    input_gain: DMatrix<f64>,
}

impl MultiTheta {
    /// Prepares eq. (12) for `model` at tau \[s\] and alpha (theta = 1/2 + alpha).
    pub fn new(model: &MultiModel, tau: f64, alpha: f64) -> Result<MultiTheta> {
        MultiTheta::build(model, tau, alpha, None, true)
    }

    /// [`MultiTheta::new`] without the refusal of an unstable recursion, for a caller that
    /// was asked to invert anyway (`--allow-unstable`): the estimate then grows with
    /// [`MultiTheta::spectral_radius`] per sample.
    pub fn allowing_unstable(model: &MultiModel, tau: f64, alpha: f64) -> Result<MultiTheta> {
        MultiTheta::build(model, tau, alpha, None, false)
    }

    /// [`MultiTheta::new`] with the gauges' equations combined by `combination` (m x p)
    /// instead of the weighted least squares.
    pub fn with_combination(
        model: &MultiModel,
        tau: f64,
        alpha: f64,
        combination: Option<&DMatrix<f64>>,
    ) -> Result<MultiTheta> {
        MultiTheta::build(model, tau, alpha, combination, true)
    }

    fn build(
        model: &MultiModel,
        tau: f64,
        alpha: f64,
        combination: Option<&DMatrix<f64>>,
        refuse_unstable: bool,
    ) -> Result<MultiTheta> {
        let theta = 0.5 + alpha;
        let (a, b, c) = model.matrices();
        let (n2, m, p) = (a.nrows(), b.ncols(), c.nrows());
        if p < m {
            return Err(Error::Refused(format!(
                "eq. (12) needs at least as many gauges as loads ({p} gauges, {m} loads)"
            )));
        }
        let eye = DMatrix::<f64>::identity(n2, n2);
        let lu = (&eye - &a * (tau * theta)).lu();
        let singular = || {
            Error::Numerical(format!(
                "eq. (12) is singular at tau = {tau} s, alpha = {alpha}: I - tau theta A has no \
                 inverse"
            ))
        };
        let x = lu
            .solve(&(&eye + &a * (tau * (1.0 - theta))))
            .ok_or_else(singular)?;
        let y = lu
            .solve(&(&b * (tau * (1.0 - theta))))
            .ok_or_else(singular)?;
        let z = lu.solve(&(&b * (tau * theta))).ok_or_else(singular)?;
        // Each gauge's equation over its static strain scale.
        let gain = model.static_gain();
        let weight = DMatrix::from_diagonal(&DVector::from_fn(p, |i, _| {
            let s = (0..m).map(|l| gain[(i, l)].abs()).fold(0.0, f64::max);
            if s > 0.0 { 1.0 / s } else { 1.0 }
        }));
        let czw = &weight * &c * &z * theta;
        let svd = czw.clone().svd(true, true);
        let (smax, smin) = (svd.singular_values.max(), svd.singular_values.min());
        if smin.is_nan() || smin <= 1e-12 * smax {
            return Err(Error::Refused(format!(
                "eq. (12) cannot solve for the loads at tau = {tau} s: theta C Z is \
                 rank-deficient (singular values {:?}); the gauges cannot tell the loads apart",
                svd.singular_values.as_slice()
            )));
        }
        let h = match combination {
            Some(v) => {
                let vcz = v * &c * &z * theta;
                vcz.try_inverse().ok_or_else(|| {
                    Error::Refused("the combination does not see the loads".into())
                })? * v
            }
            None => {
                svd.pseudo_inverse(0.0)
                    .map_err(|e| Error::Numerical(e.to_string()))?
                    * &weight
            }
        };
        let ux = -(&h * (&c * (1.0 - theta) + &c * &x * theta));
        let uu = -(&h * &c * &y * theta);
        let dim = n2 + m;
        let mut pm = DMatrix::zeros(dim, dim);
        pm.view_mut((0, 0), (n2, n2)).copy_from(&(&x + &z * &ux));
        pm.view_mut((0, n2), (n2, m)).copy_from(&(&y + &z * &uu));
        pm.view_mut((n2, 0), (m, n2)).copy_from(&ux);
        pm.view_mut((n2, n2), (m, m)).copy_from(&uu);
        let stack = |hq: DMatrix<f64>| {
            let mut q = DMatrix::zeros(dim, p);
            q.view_mut((0, 0), (n2, p)).copy_from(&(&z * &hq));
            q.view_mut((n2, 0), (m, p)).copy_from(&hq);
            q
        };
        let q1 = stack(&h * theta);
        let q0 = stack(&h * (1.0 - theta));
        let radius = crate::model::eigenvalues(pm.clone())
            .ok_or_else(|| Error::Numerical("eq. (12)'s recursion has no eigenvalues".into()))?
            .iter()
            .map(|l| l.norm())
            .fold(0.0, f64::max);
        if radius.is_nan() {
            return Err(Error::Numerical(
                "eq. (12)'s recursion has no finite spectral radius".into(),
            ));
        }
        let static_solve = gain
            .svd(true, true)
            .pseudo_inverse(0.0)
            .map_err(|e| Error::Numerical(e.to_string()))?;
        let mut g = pm.as_slice().to_vec();
        g.extend_from_slice(q1.as_slice());
        g.extend_from_slice(q0.as_slice());
        let theta = MultiTheta {
            g,
            p: pm,
            q1,
            q0,
            radius,
            tau,
            alpha,
            modes: model.modes(),
            loads: m,
            static_solve,
            omega: model.omega.clone(),
            input_gain: model.input_gain.clone(),
        };
        if refuse_unstable {
            theta.check_stable()?;
        }
        Ok(theta)
    }

    /// Gauges p (the strains a step takes).
    pub fn gauges(&self) -> usize {
        self.q1.ncols()
    }

    /// Refuses an unstable recursion (spectral radius above 1), with the reason.
    pub fn check_stable(&self) -> Result<()> {
        let (tau, alpha, radius) = (self.tau, self.alpha, self.radius);
        if radius > 1.0 + 1e-9 {
            return Err(Error::Refused(format!(
                "eq. (12) with these gauges is unstable at tau = {tau} s, alpha = {alpha}: its \
                 recursion has spectral radius {radius:.6} > 1 (a zero outside the left \
                 half-plane, or the least squares of a tall system); raise alpha, move the \
                 gauges (dynfts design), or use the Kalman filter"
            )));
        }
        Ok(())
    }

    /// One step into `next`: `P w + Q1 y + Q0 y_prev` (allocation-free). Rows go in
    /// blocks of four held in registers, each summed over the columns of `[P Q1 Q0]` in
    /// order; the compiler vectorises the block.
    pub fn step_into(&self, w: &[f64], y: &[f64], y_prev: &[f64], next: &mut [f64]) {
        let dim = next.len();
        let (p, rest) = self.g.split_at(dim * dim);
        let (q1, q0) = rest.split_at(dim * y.len());
        let parts = [(p, w), (q1, y), (q0, y_prev)];
        let mut blocks = next.chunks_exact_mut(4);
        let mut r0 = 0;
        for block in blocks.by_ref() {
            let mut acc = [0.0; 4];
            for (m, x) in parts {
                for (column, s) in m.chunks_exact(dim).zip(x) {
                    let part: &[f64; 4] = column[r0..r0 + 4].try_into().expect("four rows");
                    for k in 0..4 {
                        acc[k] += part[k] * s;
                    }
                }
            }
            block.copy_from_slice(&acc);
            r0 += 4;
        }
        for (k, o) in blocks.into_remainder().iter_mut().enumerate() {
            let mut acc = 0.0;
            for (m, x) in parts {
                for (column, s) in m.chunks_exact(dim).zip(x) {
                    acc += column[r0 + k] * s;
                }
            }
            *o = acc;
        }
    }

    /// The static start's state `[x; u]` for the first strains `y0`, into `w`.
    pub fn start_into(&self, y0: &DVector<f64>, w: &mut DVector<f64>) {
        let n = self.modes;
        for l in 0..self.loads {
            w[2 * n + l] = (0..y0.len())
                .map(|i| self.static_solve[(l, i)] * y0[i])
                .sum();
        }
        for k in 0..n {
            let q: f64 = (0..self.loads)
                .map(|l| self.input_gain[(k, l)] * w[2 * n + l])
                .sum();
            w[k] = q / (self.omega[k] * self.omega[k]);
            w[n + k] = 0.0;
        }
    }

    /// The recursion's frequency response from the strains to the loads at `z` (m x p):
    /// `S (z I - P)^-1 (z Q1 + Q0)`, S picking the loads out of w.
    pub fn frequency_response(&self, z: Complex<f64>) -> DMatrix<Complex<f64>> {
        let dim = self.p.nrows();
        let a = DMatrix::from_fn(dim, dim, |i, j| {
            Complex::new(if i == j { 1.0 } else { 0.0 }, 0.0) * z - self.p[(i, j)]
        });
        let b = DMatrix::from_fn(dim, self.q1.ncols(), |i, j| {
            z * self.q1[(i, j)] + self.q0[(i, j)]
        });
        let w = a
            .lu()
            .solve(&b)
            .unwrap_or_else(|| DMatrix::from_element(dim, b.ncols(), Complex::new(f64::NAN, 0.0)));
        w.rows(dim - self.loads, self.loads).into_owned()
    }

    /// Spectral radius of the recursion \[1\] (at most 1, checked).
    pub fn spectral_radius(&self) -> f64 {
        self.radius
    }

    /// Estimates a record (`strain[i]` the samples of gauge i) from the static start:
    /// `out[l][j]` is load l at sample j.
    pub fn invert(&self, strain: &[Vec<f64>]) -> Vec<Vec<f64>> {
        let samples = strain.first().map_or(0, |s| s.len());
        let mut out = vec![Vec::with_capacity(samples); self.loads];
        if samples == 0 {
            return out;
        }
        let yv = |j: usize| DVector::from_iterator(strain.len(), strain.iter().map(|s| s[j]));
        let u0 = &self.static_solve * yv(0);
        let n = self.modes;
        let mut w = DVector::zeros(2 * n + self.loads);
        for k in 0..n {
            let q: f64 = (0..self.loads)
                .map(|l| self.input_gain[(k, l)] * u0[l])
                .sum();
            w[k] = q / (self.omega[k] * self.omega[k]);
        }
        for l in 0..self.loads {
            w[2 * n + l] = u0[l];
            out[l].push(u0[l]);
        }
        for j in 1..samples {
            w = &self.p * &w + &self.q1 * yv(j) + &self.q0 * yv(j - 1);
            for (l, o) in out.iter_mut().enumerate() {
                o.push(w[2 * n + l]);
            }
        }
        out
    }
}
