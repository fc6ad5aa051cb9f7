//! The truncated modal state-space model (5)-(8) with the errata applied: N
//! mass-normalised modes, tip-force input, strain output at the gauge position h.
//!
//! State `x = [q_1..q_N, qdot_1..qdot_N]` (eq. 4) in modal coordinates [kg^1/2 m],
//! input the tip force F \[N\], output the strain `s = c y''(h)` \[1\].

pub mod experimental;
pub mod multi;
pub mod plant;
pub mod sampled;
pub mod zeros;

pub use experimental::{ExperimentalModes, GaugeModes, MomentModes};

use crate::beam::Beam;
use crate::error::{Error, Result};
use crate::precision::Extended;
use crate::validate::{Bound, check_count};
use nalgebra::{Complex, DMatrix, DVector};

/// Largest N the model supports (the inverter and design narrow this further).
pub const MAX_MODES: usize = 50;

/// How the beam's modes are damped.
#[derive(Clone, Debug, PartialEq)]
pub enum Damping {
    /// PDE (1)'s structural damping xi (the beam's `damping`): `zeta_k = xi omega_k / EI`,
    /// growing with frequency.
    Structural,
    /// One damping ratio per mode \[1\], each in [0, 1), the form measured beams are closer
    /// to. Modes beyond the list take its last ratio.
    Ratios(Vec<f64>),
}

/// Valid modal damping ratio: [0, 1).
pub const DAMPING_RATIO: Bound = Bound {
    lo: 0.0,
    hi: 1.0,
    lo_inclusive: true,
    hi_inclusive: false,
};

impl Damping {
    /// Checks the ratios (at least one, each in [0, 1)); `name` prefixes the messages.
    pub fn validate(&self, name: &str) -> Result<()> {
        if let Damping::Ratios(z) = self {
            if z.is_empty() {
                return Err(Error::InvalidParameter {
                    name: name.into(),
                    value: "an empty list".into(),
                    valid: "one damping ratio per mode, at least one".into(),
                });
            }
            for (k, v) in z.iter().enumerate() {
                DAMPING_RATIO.check(&format!("{name}[{}]", k + 1), *v, "")?;
            }
        }
        Ok(())
    }

    /// Damping ratio of mode k (1-based) on `beam`.
    pub fn ratio(&self, beam: &Beam, k: usize) -> f64 {
        match self {
            Damping::Structural => beam.damping_ratio(k),
            Damping::Ratios(z) => z[(k - 1).min(z.len() - 1)],
        }
    }

    /// Damping ratio of mode k (1-based) of natural frequency `omega` \[rad/s\] on `beam`
    /// (`xi omega / EI` for structural damping).
    pub fn ratio_at(&self, beam: &Beam, k: usize, omega: f64) -> f64 {
        match self {
            Damping::Structural => beam.damping * omega / beam.ei,
            Damping::Ratios(z) => z[(k - 1).min(z.len() - 1)],
        }
    }
}

/// The truncated modal model for one gauge position.
#[derive(Clone, Debug)]
pub struct ModalModel {
    /// The beam, or None for an experimental modal model ([`ModalModel::from_modes`]).
    pub beam: Option<Beam>,
    /// Gauge position h \[m\], in (0, L).
    pub h: f64,
    /// Gauge distance from the neutral axis c \[m\] (1 for an experimental modal model,
    /// whose output gains carry the gauge).
    pub c: f64,
    /// The structure's static strain per newton at the tip, every mode included
    /// [strain/N]: `c (L - h) / EI` for the beam, the sum of the modes' static gains and
    /// the residual for an experimental model. The quasi-static baseline divides by it;
    /// what the N modes leave of it is the truncated modes' static strain.
    pub full_static_gain: f64,
    /// Natural frequencies omega_k [rad/s].
    pub omega: Vec<f64>,
    /// Damping ratios zeta_k \[1\].
    pub zeta: Vec<f64>,
    /// Modal input gains phi_k(L) [kg^-1/2 m^-1/2] (rows of B).
    pub input_gain: Vec<f64>,
    /// Modal output gains c phi_k''(h) [kg^-1/2 m^-1/2] (entries of C).
    pub output_gain: Vec<f64>,
}

/// Valid gauge factor c: finite and positive \[m\].
pub const STRAIN_PER_CURVATURE: Bound = Bound::POSITIVE;

/// Roots of `s^2 + 2 zeta omega s + omega^2`, without cancellation.
pub fn mode_poles(omega: f64, zeta: f64) -> [Complex<f64>; 2] {
    if zeta < 1.0 {
        let re = -zeta * omega;
        let im = omega * (1.0 - zeta * zeta).sqrt();
        [Complex::new(re, im), Complex::new(re, -im)]
    } else {
        // The larger root by the formula, the smaller from the product omega^2.
        let big = -omega * (zeta + (zeta * zeta - 1.0).sqrt());
        [
            Complex::new(big, 0.0),
            Complex::new(omega * omega / big, 0.0),
        ]
    }
}

/// The eigenvalues of a square matrix, or None when it holds a non-finite entry or the
/// Schur iteration does not converge: nalgebra's default iteration is unbounded and never
/// returns on some non-finite or extremely scaled matrices (found by fuzzing).
pub fn eigenvalues(m: DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    if !m.iter().all(|v| v.is_finite()) {
        return None;
    }
    let limit = 1000 * m.nrows().max(1);
    let schur = nalgebra::linalg::Schur::try_new(m, f64::EPSILON, limit)?;
    Some(schur.complex_eigenvalues().iter().copied().collect())
}

impl ModalModel {
    /// The N-mode model of `beam` with the gauge at h \[m\] and gauge factor c \[m\].
    /// Checks the beam, `h in (0, L)`, `c > 0` and `N in [1, MAX_MODES]`.
    ///
    /// Its static gain, summed over the modes, tends to the beam's closed form
    /// `c (L - h) / EI` [1/N] as N grows:
    ///
    /// ```
    /// use dynfts_core::model::ModalModel;
    /// let p = dynfts_core::beam::steel();
    /// let (beam, h, c) = (p.beam, p.gauge_position, p.strain_per_curvature);
    /// let exact = c * (beam.length - h) / beam.ei;
    /// let error = |n| (ModalModel::new(&beam, h, c, n).unwrap().static_gain() / exact - 1.0).abs();
    /// // 3.4 % at N = 3 (the left-out modes' share), 0.07 % at N = 20.
    /// assert!(error(3) > 0.03 && error(6) < 0.01 && error(20) < 1e-3);
    /// assert!(ModalModel::new(&beam, beam.length, c, 3).is_err()); // h must be in (0, L)
    /// ```
    pub fn new(beam: &Beam, h: f64, c: f64, modes: usize) -> Result<ModalModel> {
        ModalModel::with_damping(beam, h, c, modes, &Damping::Structural)
    }

    /// [`ModalModel::new`] with the modes damped by `damping` (PDE (1)'s xi or per-mode
    /// ratios); the beam's `damping` is unused with ratios.
    pub fn with_damping(
        beam: &Beam,
        h: f64,
        c: f64,
        modes: usize,
        damping: &Damping,
    ) -> Result<ModalModel> {
        beam.validate()?;
        damping.validate("damping ratio")?;
        Bound::open(0.0, beam.length).check("h", h, "m")?;
        STRAIN_PER_CURVATURE.check("c", c, "m")?;
        check_count("N", modes as i64, 1, MAX_MODES)?;
        let mut m = ModalModel {
            beam: Some(*beam),
            h,
            c,
            full_static_gain: c * beam.static_curvature(h, 1.0),
            omega: Vec::with_capacity(modes),
            zeta: Vec::with_capacity(modes),
            input_gain: Vec::with_capacity(modes),
            output_gain: Vec::with_capacity(modes),
        };
        for (omega, mode) in beam.modes(modes)? {
            let k = mode.k;
            m.omega.push(omega);
            m.zeta.push(damping.ratio_at(beam, k, omega));
            m.input_gain.push(mode.eval(beam.length)[0]);
            m.output_gain.push(c * mode.eval(h)[2]);
        }
        Ok(m)
    }

    /// The static strain per newton of the modes beyond N [strain/N] (the truncated
    /// modes' share of [`ModalModel::full_static_gain`]).
    pub fn static_residual(&self) -> f64 {
        self.full_static_gain - self.static_gain()
    }

    /// Number of modes N.
    pub fn modes(&self) -> usize {
        self.omega.len()
    }

    /// Modal residues `r_k = c phi_k''(h) phi_k(L)` [1/(N s^2)]: G(s) = sum r_k / d_k(s).
    pub fn residues(&self) -> Vec<f64> {
        self.output_gain
            .iter()
            .zip(&self.input_gain)
            .map(|(c, b)| c * b)
            .collect()
    }

    /// The system matrix A (2N x 2N) [1/s and 1/s^2 blocks].
    pub fn a(&self) -> DMatrix<f64> {
        let n = self.modes();
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        for k in 0..n {
            a[(k, n + k)] = 1.0;
            a[(n + k, k)] = -self.omega[k] * self.omega[k];
            a[(n + k, n + k)] = -2.0 * self.zeta[k] * self.omega[k];
        }
        a
    }

    /// The input column B (2N): zeros, then phi_k(L).
    pub fn b(&self) -> DVector<f64> {
        let n = self.modes();
        let mut b = DVector::zeros(2 * n);
        for k in 0..n {
            b[n + k] = self.input_gain[k];
        }
        b
    }

    /// The output row C (2N): c phi_k''(h), then zeros.
    pub fn c_row(&self) -> DVector<f64> {
        let n = self.modes();
        let mut c = DVector::zeros(2 * n);
        for k in 0..n {
            c[k] = self.output_gain[k];
        }
        c
    }

    /// G(s) = C (sI - A)^-1 B [1/N], evaluated mode by mode.
    pub fn transfer(&self, s: Complex<f64>) -> Complex<f64> {
        self.transfer_terms(s).0
    }

    /// G(s) and the sum of the magnitudes of its modal terms (a cancellation scale).
    fn transfer_terms(&self, s: Complex<f64>) -> (Complex<f64>, f64) {
        let mut g = Complex::new(0.0, 0.0);
        let mut mag = 0.0;
        for ((w, z), r) in self.omega.iter().zip(&self.zeta).zip(self.residues()) {
            let d = s * s + s * (2.0 * z * w) + w * w;
            let t = Complex::new(r, 0.0) / d;
            g += t;
            mag += t.norm();
        }
        (g, mag)
    }

    /// |G(z)| relative to the sum of its modal terms' magnitudes: ~1e-16 at a true zero.
    pub fn relative_transfer_magnitude(&self, s: Complex<f64>) -> f64 {
        let (g, mag) = self.transfer_terms(s);
        g.norm() / mag
    }

    /// Static gain G(0) = sum r_k / omega_k^2 [strain per newton].
    pub fn static_gain(&self) -> f64 {
        self.residues()
            .iter()
            .zip(&self.omega)
            .map(|(r, w)| r / (w * w))
            .sum()
    }

    /// The 2N poles [rad/s], two per mode.
    pub fn poles(&self) -> Vec<Complex<f64>> {
        self.omega
            .iter()
            .zip(&self.zeta)
            .flat_map(|(w, z)| mode_poles(*w, *z))
            .collect()
    }

    /// The first `count` Markov parameters C A^k B [1/(N s^(k+1))] in the extended
    /// arithmetic `T`, summed mode by mode from each mode's exact recursion
    /// `g_(k+2) = -2 zeta omega g_(k+1) - omega^2 g_k` (g_0 = 0, g_1 = 1).
    pub fn markov<T: Extended>(&self, count: usize) -> Vec<T> {
        let mut h = vec![T::ZERO; count];
        for ((w, z), r) in self.omega.iter().zip(&self.zeta).zip(self.residues()) {
            let a1 = T::exact_product(2.0 * z, *w);
            let a0 = T::exact_product(*w, *w);
            let rr = T::from_f64(r);
            let (mut g0, mut g1) = (T::ZERO, T::from_f64(1.0));
            for hk in h.iter_mut() {
                *hk = *hk + rr * g0;
                let g2 = -(a1 * g1) - a0 * g0;
                g0 = g1;
                g1 = g2;
            }
        }
        h
    }

    /// Markov parameters of the time-scaled system A/s_ref, with the sum of the
    /// magnitudes of their modal contributions (to tell a true zero from cancellation).
    fn scaled_markov(&self, count: usize, s_ref: f64) -> Vec<(f64, f64)> {
        let mut out = vec![(0.0, 0.0); count];
        for ((w, z), r) in self.omega.iter().zip(&self.zeta).zip(self.residues()) {
            let (w, r) = (w / s_ref, r / s_ref);
            let (mut g0, mut g1) = (0.0f64, 1.0f64);
            for o in out.iter_mut() {
                o.0 += r * g0;
                o.1 += (r * g0).abs();
                let g2 = -2.0 * z * w * g1 - w * w * g0;
                g0 = g1;
                g1 = g2;
            }
        }
        out
    }

    /// Relative degree: the index of the first non-vanishing Markov parameter, plus one.
    /// CB = 0 always (force enters the accelerations), so it is 2 unless CAB cancels.
    pub fn relative_degree(&self) -> usize {
        let s_ref = self.omega[self.modes() - 1];
        let mk = self.scaled_markov(2 * self.modes() + 1, s_ref);
        mk.iter()
            .position(|(v, mag)| *mag > 0.0 && v.abs() > 1e-12 * mag)
            .map(|k| k + 1)
            .unwrap_or(usize::MAX)
    }

    /// The finite transmission zeros of G(s) [rad/s], from the zero dynamics.
    ///
    /// With relative degree r, the zeros are the eigenvalues of
    /// `A - B (C A^(r-1) B)^-1 C A^r` restricted to `ker [C; CA; ...; C A^(r-1)]`, an
    /// invariant subspace of dimension 2N - r. This yields exactly the finite zeros, so
    /// no spurious "infinite" zero can reach the minimum-phase test. Time is scaled by
    /// omega_N first so that A has unit-size entries.
    pub fn zeros(&self) -> Result<Vec<Complex<f64>>> {
        let n2 = 2 * self.modes();
        let r = self.relative_degree();
        if r > n2 {
            return Err(Error::Numerical(format!(
                "G(s) vanishes identically at h = {} m (every Markov parameter cancels)",
                self.h
            )));
        }
        if r == n2 {
            return Ok(Vec::new());
        }
        let s_ref = self.omega[self.modes() - 1];
        let a = self.a() / s_ref;
        let b = self.b() / s_ref.sqrt();
        let c = self.c_row() / s_ref.sqrt();
        // Rows C A^i, i = 0..=r.
        let mut rows: Vec<DVector<f64>> = vec![c.clone()];
        for i in 0..r {
            let next = a.transpose() * &rows[i];
            rows.push(next);
        }
        let lead = rows[r - 1].dot(&b);
        let a_cl = &a - (&b * rows[r].transpose()) / lead;
        // Orthonormal basis of the kernel: QR of [O_r^T | I]; Q's last 2N - r columns.
        let mut stacked = DMatrix::zeros(n2, r + n2);
        for (i, row) in rows.iter().take(r).enumerate() {
            stacked.set_column(i, row);
        }
        for i in 0..n2 {
            stacked[(i, r + i)] = 1.0;
        }
        let q = stacked.qr().q();
        let v = q.columns(r, n2 - r).into_owned();
        let z = v.transpose() * a_cl * &v;
        let eigenvalues = eigenvalues(z).ok_or_else(|| {
            Error::Numerical(format!(
                "the transmission zeros at h = {} m could not be computed (the zero \
                 dynamics are not finite or their eigenvalue iteration did not converge); \
                 check that the model's parameters are physically scaled",
                self.h
            ))
        })?;
        let mut zeros: Vec<Complex<f64>> = eigenvalues.iter().map(|e| e * s_ref).collect();
        if zeros.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
            return Err(Error::Numerical(format!(
                "transmission zeros at h = {} m are not finite",
                self.h
            )));
        }
        zeros.sort_by(|x, y| x.norm().total_cmp(&y.norm()).then(x.im.total_cmp(&y.im)));
        Ok(zeros)
    }

    /// Largest real part of the transmission zeros [rad/s], `None` when there are none.
    pub fn max_zero_real(&self) -> Result<Option<f64>> {
        Ok(self.zeros()?.iter().map(|z| z.re).reduce(f64::max))
    }

    /// Whether every transmission zero has a negative real part (stable inverse).
    ///
    /// The paper's design claim on the unit beam: h = 0.5 L is admissible for N = 3 and
    /// not for N = 4.
    ///
    /// ```
    /// use dynfts_core::model::ModalModel;
    /// let beam = dynfts_core::beam::unit().beam;
    /// assert!(ModalModel::new(&beam, 0.5, 1.0, 3)?.is_minimum_phase()?);
    /// assert!(!ModalModel::new(&beam, 0.5, 1.0, 4)?.is_minimum_phase()?);
    /// # Ok::<(), dynfts_core::error::Error>(())
    /// ```
    pub fn is_minimum_phase(&self) -> Result<bool> {
        Ok(self.max_zero_real()?.is_none_or(|m| m < 0.0))
    }
}
