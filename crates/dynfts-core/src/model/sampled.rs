//! Exact discretisation of the modal model: each mode's one-step map from the matrix
//! exponential, with the force held between samples (zero- or first-order hold). Used by
//! the rig's plant, the Kalman filter, the automatic alpha and identification.

use super::ModalModel;
use crate::error::{Error, Result};
use crate::validate::Bound;

/// How the sampled force is held between samples by the plant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Hold {
    /// Piecewise constant (zero-order hold).
    Zero,
    /// Piecewise linear between samples (first-order/triangle hold): exact for
    /// piecewise-linear forces whose kinks fall on samples.
    First,
}

/// exp(M) of a small dense matrix by scaling and squaring with a Taylor series (no
/// allocation).
pub(crate) fn expm4(m: [[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let norm = m
        .iter()
        .map(|r| r.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    // A non-finite matrix has no exponential; scaling by its norm would ask for 2^31
    // squarings (a stall), so it gives a non-finite result, which callers refuse.
    if !norm.is_finite() {
        return [[f64::NAN; 4]; 4];
    }
    // log2(norm / 0.5) without the overflow of norm / 0.5: at most 1025 squarings.
    let s = if norm > 0.5 {
        (norm.log2() + 1.0).ceil() as i32
    } else {
        0
    };
    let f = 2f64.powi(-s);
    let a = m.map(|r| r.map(|v| v * f));
    let mul = |x: &[[f64; 4]; 4], y: &[[f64; 4]; 4]| {
        let mut z = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                z[i][j] = (0..4).map(|k| x[i][k] * y[k][j]).sum();
            }
        }
        z
    };
    let a4 = a;
    let mut result = [[0.0; 4]; 4];
    let mut term = [[0.0; 4]; 4];
    for i in 0..4 {
        result[i][i] = 1.0;
        term[i][i] = 1.0;
    }
    // ||a|| <= 1/2: 20 terms reach 0.5^21 / 21! ~ 1e-26.
    for k in 1..=20 {
        term = mul(&term, &a4);
        for row in term.iter_mut() {
            for v in row.iter_mut() {
                *v /= k as f64;
            }
        }
        for i in 0..4 {
            for j in 0..4 {
                result[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..s {
        result = mul(&result, &result);
    }
    result
}

/// One mode's exact one-step map on (q, qdot):
/// `x(j+1) = phi x(j) + gamma0 u(j) + gamma1 (u(j+1) - u(j))`, strain `output * q`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantMode {
    /// Transition matrix [1, s; 1/s, 1].
    pub phi: [[f64; 2]; 2],
    /// Response to a held force.
    pub gamma0: [f64; 2],
    /// Response to the force's change over the step (first-order hold).
    pub gamma1: [f64; 2],
    /// Strain per unit q.
    pub output: f64,
    static_q: f64,
}

/// The modal plant, discretised exactly: per mode
/// `x(j+1) = Phi x(j) + Gamma0 u(j) + Gamma1 (u(j+1) - u(j)) / tau` from the matrix
/// exponential of the mode augmented with the force and its slope.
#[derive(Clone, Debug)]
pub struct Plant {
    modes: Vec<PlantMode>,
    state: Vec<[f64; 2]>,
    tau: f64,
    hold: Hold,
    u_prev: f64,
}

impl Plant {
    /// The plant of `model` sampled at `tau` \[s\].
    pub fn new(model: &ModalModel, tau: f64, hold: Hold) -> Result<Plant> {
        Bound::POSITIVE.check("tau", tau, "s")?;
        let modes = (0..model.modes())
            .map(|k| {
                let (w, z, b) = (model.omega[k], model.zeta[k], model.input_gain[k]);
                let m = [
                    [0.0, tau, 0.0, 0.0],
                    [-w * w * tau, -2.0 * z * w * tau, b * tau, 0.0],
                    [0.0, 0.0, 0.0, tau],
                    [0.0, 0.0, 0.0, 0.0],
                ];
                let e = expm4(m);
                PlantMode {
                    phi: [[e[0][0], e[0][1]], [e[1][0], e[1][1]]],
                    gamma0: [e[0][2], e[1][2]],
                    // The slope state integrates over tau, so e[.][3] already carries
                    // one factor tau: divide it out to take (u(j+1) - u(j)).
                    gamma1: [e[0][3] / tau, e[1][3] / tau],
                    output: model.output_gain[k],
                    static_q: b / (w * w),
                }
            })
            .collect::<Vec<_>>();
        if modes.iter().any(|m| {
            m.phi
                .iter()
                .flatten()
                .chain(&m.gamma0)
                .any(|v| !v.is_finite())
        }) {
            return Err(Error::Numerical(format!(
                "plant discretisation at tau = {tau} s is not finite"
            )));
        }
        let n = modes.len();
        Ok(Plant {
            modes,
            state: vec![[0.0; 2]; n],
            tau,
            hold,
            u_prev: 0.0,
        })
    }

    /// Sampling period \[s\].
    pub fn tau(&self) -> f64 {
        self.tau
    }

    /// The exact one-step maps of the modes.
    pub fn modes(&self) -> &[PlantMode] {
        &self.modes
    }

    fn output(&self) -> f64 {
        self.modes
            .iter()
            .zip(&self.state)
            .map(|(m, x)| m.output * x[0])
            .sum()
    }

    /// Starts at the static equilibrium under force u0 \[N\]; returns the strain y(0).
    pub fn start(&mut self, u0: f64) -> f64 {
        for (m, x) in self.modes.iter().zip(self.state.iter_mut()) {
            *x = [m.static_q * u0, 0.0];
        }
        self.u_prev = u0;
        self.output()
    }

    /// Advances one sample to the force u(j+1) \[N\]; returns the strain y(j+1).
    pub fn step(&mut self, u_next: f64) -> f64 {
        let du = match self.hold {
            Hold::Zero => 0.0,
            Hold::First => u_next - self.u_prev,
        };
        let u = self.u_prev;
        for (m, x) in self.modes.iter().zip(self.state.iter_mut()) {
            let q = m.phi[0][0] * x[0] + m.phi[0][1] * x[1] + m.gamma0[0] * u + m.gamma1[0] * du;
            let v = m.phi[1][0] * x[0] + m.phi[1][1] * x[1] + m.gamma0[1] * u + m.gamma1[1] * du;
            *x = [q, v];
        }
        self.u_prev = u_next;
        self.output()
    }

    /// The frequency response G_d(z) [strain per newton] of the sampled plant at z
    /// (e.g. `exp(i omega tau)`), for the plant's hold.
    pub fn frequency_response(&self, z: nalgebra::Complex<f64>) -> nalgebra::Complex<f64> {
        let mut g = nalgebra::Complex::new(0.0, 0.0);
        for m in &self.modes {
            // Input vector b(z) = Gamma0 + Gamma1 (z - 1) for first-order hold.
            let slope = match self.hold {
                Hold::Zero => nalgebra::Complex::new(0.0, 0.0),
                Hold::First => z - 1.0,
            };
            let b0 = slope * m.gamma1[0] + m.gamma0[0];
            let b1 = slope * m.gamma1[1] + m.gamma0[1];
            // First row of (zI - Phi)^-1 times b, by the 2x2 adjugate.
            let (a, b, c, d) = (z - m.phi[0][0], -m.phi[0][1], -m.phi[1][0], z - m.phi[1][1]);
            let det = a * d - b * c;
            g += (d * b0 - b * b1) / det * m.output;
        }
        g
    }

    /// The strain record for a force record, starting at the static equilibrium.
    pub fn simulate(&mut self, force: &[f64]) -> Vec<f64> {
        let mut out = Vec::with_capacity(force.len());
        if let Some((first, rest)) = force.split_first() {
            out.push(self.start(*first));
            out.extend(rest.iter().map(|u| self.step(*u)));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::expm4;

    #[test]
    fn a_non_finite_matrix_gives_a_non_finite_exponential_at_once() {
        let started = std::time::Instant::now();
        let mut m = [[0.0; 4]; 4];
        m[0][1] = f64::INFINITY;
        let e = expm4(m);
        assert!(e.iter().flatten().any(|v| !v.is_finite()));
        // The largest finite entries: at most 1025 squarings, not 2^31.
        m[0][1] = f64::MAX;
        m[1][0] = -f64::MAX;
        let _ = expm4(m);
        assert!(started.elapsed().as_secs_f64() < 1.0);
        // A rotation by 1 rad is exact to round-off: the fast path is unchanged.
        let mut r = [[0.0; 4]; 4];
        r[0][1] = 1.0;
        r[1][0] = -1.0;
        let e = expm4(r);
        assert!((e[0][0] - 1f64.cos()).abs() < 1e-15 && (e[0][1] - 1f64.sin()).abs() < 1e-15);
    }
}
