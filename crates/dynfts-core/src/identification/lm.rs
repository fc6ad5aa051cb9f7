//! Levenberg-Marquardt on a residual function, the engine of every output-error fit
//! here: Marquardt's diagonal scaling (so the steps do not depend on the parameters'
//! units or order), a Jacobian by central differences, and a covariance from the
//! normal equations at the minimum.

use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// Most iterations.
pub const MAX_ITERATIONS: usize = 200;
/// Central-difference step in the (logarithmic) parameters.
const STEP: f64 = 1e-6;

/// Where a fit ended.
#[derive(Clone, Debug)]
pub struct Minimum {
    /// The parameters.
    pub p: DVector<f64>,
    /// The residual there.
    pub r: DVector<f64>,
    /// Its squared norm.
    pub cost: f64,
    /// Iterations taken.
    pub iterations: usize,
    /// `J^T J` there (for the covariance).
    pub jtj: DMatrix<f64>,
}

/// The Jacobian of `residual` at `p` by central differences, or None where the
/// residual is not finite.
pub fn jacobian(
    residual: &dyn Fn(&DVector<f64>) -> Option<DVector<f64>>,
    p: &DVector<f64>,
    rows: usize,
) -> Option<DMatrix<f64>> {
    let mut j = DMatrix::zeros(rows, p.len());
    for i in 0..p.len() {
        let (mut up, mut down) = (p.clone(), p.clone());
        up[i] += STEP;
        down[i] -= STEP;
        let col = (residual(&up)? - residual(&down)?) / (2.0 * STEP);
        j.set_column(i, &col);
    }
    Some(j)
}

/// Minimises `|residual(p)|^2` from `start`; `describe` names parameters in messages.
pub fn minimise(
    residual: &dyn Fn(&DVector<f64>) -> Option<DVector<f64>>,
    start: DVector<f64>,
    describe: &dyn Fn(&DVector<f64>) -> String,
) -> Result<Minimum> {
    let dim = start.len();
    let mut p = start;
    let mut r = residual(&p).ok_or_else(|| {
        Error::Numerical("the model at the starting parameters gives a non-finite strain".into())
    })?;
    let n = r.len();
    let mut cost = r.norm_squared();
    let mut lambda = 1e-3;
    let mut iterations = 0;
    let mut converged = false;
    while iterations < MAX_ITERATIONS {
        iterations += 1;
        let j = jacobian(residual, &p, n).ok_or_else(|| {
            Error::Numerical(format!(
                "the fit did not converge: the model became non-finite near {} (iteration \
                 {iterations})",
                describe(&p)
            ))
        })?;
        let jtj = j.transpose() * &j;
        let jtr = j.transpose() * &r;
        let mut improved = false;
        for _ in 0..30 {
            let mut a = jtj.clone();
            for i in 0..dim {
                a[(i, i)] += lambda * jtj[(i, i)].max(1e-300);
            }
            // r(p + dp) ~ r + J dp: minimise |r + J dp|^2.
            let Some(dp) = a.lu().solve(&(-&jtr)) else {
                lambda *= 10.0;
                continue;
            };
            let trial = &p + &dp;
            if let Some(rt) = residual(&trial) {
                let ct = rt.norm_squared();
                if ct < cost {
                    let rel = (cost - ct) / cost;
                    p = trial;
                    r = rt;
                    cost = ct;
                    lambda = (lambda / 3.0).max(1e-12);
                    improved = true;
                    if rel < 1e-12 || dp.amax() < 1e-9 {
                        converged = true;
                    }
                    break;
                }
            }
            lambda *= 4.0;
        }
        if !improved {
            // No downhill step at any damping: a minimum, if the gradient is small.
            let grad = jtr.amax() / (cost.sqrt() * jtj.diagonal().amax().sqrt()).max(1e-300);
            if grad < 1e-6 {
                converged = true;
            } else {
                return Err(Error::Numerical(format!(
                    "the fit did not converge: no step lowers the residual at iteration \
                     {iterations} (relative gradient {grad:.1e}); try a start nearer the \
                     beam's values (--start-ei, --start-damping)"
                )));
            }
        }
        if converged {
            break;
        }
    }
    if !converged {
        return Err(Error::Numerical(format!(
            "the fit did not converge in {MAX_ITERATIONS} iterations (last parameters {}); \
             try a start nearer the beam's values",
            describe(&p)
        )));
    }
    let j = jacobian(residual, &p, n)
        .ok_or_else(|| Error::Numerical("non-finite Jacobian at the fit".into()))?;
    Ok(Minimum {
        jtj: j.transpose() * &j,
        p,
        r,
        cost,
        iterations,
    })
}
