//! Eq. (12) in a decoupled modal form, the fast kernel.
//!
//! With the static start the constraint row of (12) holds exactly, C x(j) = y(j), and the
//! recursion splits into
//! - `x(j+1) = K x(j) + k y(j+1)` with `M = (I - tau theta A)^-1 (I + tau (1-theta) A)`,
//!   `g = tau (I - tau theta A)^-1 B`, `K = M - g C M / (C g)` and `k = g / (C g)`;
//! - `u(j+1) = (y(j+1) - C M x(j)) / (theta C g) + ((theta - 1) / theta) u(j)`.
//!
//! x lives on the affine set C x = y, so it is written `x = V xi + C^+ y` with V an
//! orthonormal basis of ker C; the (2N-1)-square `V^T K V` has the sampled zeros of the
//! scheme as eigenvalues, which are distinct, and it is diagonalised into real 2x2 rotation
//! blocks and real scalars. Each sample then costs one small block update per mode pair,
//! with no coupling between blocks: the recursion's latency is that of one 2x2 block.
//! The construction checks the eigenvector residuals and the basis condition number and
//! refuses (the caller falls back to the dense map) when either is poor.

pub use super::lanes::Batch;
use super::lanes::LaneForm;
use crate::error::{Error, Result};
use crate::model::ModalModel;
use nalgebra::{Complex, DMatrix, DVector};

/// The decoupled one-step map for one (tau, alpha).
#[derive(Clone, Debug)]
pub struct ModalMap {
    pairs: usize,
    /// Per complex pair: Re and Im of the eigenvalue.
    re: Vec<f64>,
    im: Vec<f64>,
    /// Per real eigenvalue.
    lam: Vec<f64>,
    /// Input of y(j+1) and of y(j) into each modal coordinate.
    e0: Vec<f64>,
    e1: Vec<f64>,
    /// Output row of the modal coordinates into u(j+1).
    c: Vec<f64>,
    rho: f64,
    d0: f64,
    d1: f64,
    /// Steps between flushes of tiny states: short enough that the fastest-decaying
    /// coordinate loses at most 100 decades in between, so a state flushed at 1e-200
    /// never reaches the subnormal range (below 2.2e-308) on the way.
    pub(crate) flush_period: u64,
    /// x = to_x eta + c_plus y, row-major 2N x (2N-1).
    to_x: Vec<f64>,
    c_plus: Vec<f64>,
    /// eta = from_x x, row-major (2N-1) x 2N.
    from_x: Vec<f64>,
    /// The vectorised batch layout, where the machine has it.
    lanes: Option<Box<LaneForm>>,
}

fn refuse(m: &str) -> Error {
    Error::Numerical(format!("modal form of eq. (12) not usable: {m}"))
}

/// An orthonormal basis of the orthogonal complement of `c` (Householder).
fn complement_basis(c: &DVector<f64>) -> DMatrix<f64> {
    let n = c.len();
    let norm = c.norm();
    let mut v = c.clone();
    v[0] += if c[0] >= 0.0 { norm } else { -norm };
    let vv = v.dot(&v);
    let h = DMatrix::identity(n, n) - (&v * v.transpose()) * (2.0 / vv);
    h.columns(1, n - 1).into_owned()
}

/// An eigenvector of `k` for the (approximate) eigenvalue `lambda`, by inverse iteration.
fn eigenvector(k: &DMatrix<Complex<f64>>, lambda: Complex<f64>) -> Option<DVector<Complex<f64>>> {
    let n = k.nrows();
    // Eigenvalues of a stable sampled map are of order 1, hence the floor.
    let scale = k.iter().map(|v| v.norm()).fold(0.0, f64::max).max(1.0);
    // A shift a hair off the eigenvalue keeps the factorisation regular.
    let shift = lambda + Complex::new(scale * 1e-13, scale * 1e-13);
    let a = k - DMatrix::identity(n, n) * shift;
    let lu = a.lu();
    let mut x = DVector::from_fn(n, |i, _| {
        Complex::new(1.0 + 0.37 * i as f64, 0.1 * i as f64)
    });
    for _ in 0..3 {
        x = lu.solve(&x)?;
        let nrm = x.norm();
        if !nrm.is_finite() || nrm == 0.0 {
            return None;
        }
        x /= Complex::new(nrm, 0.0);
    }
    Some(x)
}

/// The eigenvalues of `kr` (conjugate pairs with positive imaginary part, by modulus;
/// then the real ones, ascending) and the real basis W of its eigenvectors (a pair's
/// real and imaginary parts, then the real eigenvectors) with W^-1; Err when they are
/// not distinct, not converged, or ill-conditioned.
#[allow(clippy::type_complexity)]
fn real_eigenbasis(
    kr: &DMatrix<f64>,
) -> Result<(Vec<Complex<f64>>, Vec<f64>, DMatrix<f64>, DMatrix<f64>)> {
    let dim = kr.nrows();
    let Some(mut eig) = crate::model::eigenvalues(kr.clone()) else {
        return Err(refuse("the eigenvalue iteration did not converge"));
    };
    if eig.iter().any(|e| !e.re.is_finite() || !e.im.is_finite()) {
        return Err(refuse("non-finite eigenvalues"));
    }
    let big = eig.iter().map(|e| e.norm()).fold(0.0, f64::max).max(1e-300);
    for e in eig.iter_mut() {
        if e.im.abs() <= 1e-12 * big {
            e.im = 0.0;
        }
    }
    for i in 0..eig.len() {
        for j in 0..i {
            if (eig[i] - eig[j]).norm() <= 1e-9 * big {
                return Err(refuse("repeated eigenvalues"));
            }
        }
    }
    let mut pairs: Vec<Complex<f64>> = eig.iter().filter(|e| e.im > 0.0).copied().collect();
    let mut reals: Vec<f64> = eig.iter().filter(|e| e.im == 0.0).map(|e| e.re).collect();
    pairs.sort_by(|x, y| x.norm().total_cmp(&y.norm()));
    reals.sort_by(f64::total_cmp);
    if 2 * pairs.len() + reals.len() != dim {
        return Err(refuse("eigenvalues do not come in conjugate pairs"));
    }
    let kc = kr.map(|x| Complex::new(x, 0.0));
    let mut w = DMatrix::<f64>::zeros(dim, dim);
    let kr_scale = super::dense::norm1(kr).max(1e-300);
    let check = |vc: &DVector<Complex<f64>>, l: Complex<f64>| -> Result<()> {
        let r = (&kc * vc - vc * l).norm();
        if r <= 1e-10 * kr_scale * vc.norm() {
            Ok(())
        } else {
            Err(refuse("an eigenvector did not converge"))
        }
    };
    for (p, l) in pairs.iter().enumerate() {
        let vc = eigenvector(&kc, *l).ok_or_else(|| refuse("inverse iteration failed"))?;
        check(&vc, *l)?;
        for i in 0..dim {
            w[(i, 2 * p)] = vc[i].re;
            w[(i, 2 * p + 1)] = vc[i].im;
        }
    }
    for (r, l) in reals.iter().enumerate() {
        let vc = eigenvector(&kc, Complex::new(*l, 0.0))
            .ok_or_else(|| refuse("inverse iteration failed"))?;
        check(&vc, Complex::new(*l, 0.0))?;
        // A real eigenvector up to a complex phase: rotate it real.
        let (imax, _) = vc.iter().enumerate().fold((0, 0.0), |acc, (i, x)| {
            if x.norm() > acc.1 { (i, x.norm()) } else { acc }
        });
        let phase = vc[imax].conj() / vc[imax].norm();
        for i in 0..dim {
            w[(i, 2 * pairs.len() + r)] = (vc[i] * phase).re;
        }
    }
    let w_inv = w
        .clone()
        .try_inverse()
        .ok_or_else(|| refuse("singular eigenvector basis"))?;
    let cond = super::dense::norm1(&w) * super::dense::norm1(&w_inv);
    if cond.is_nan() || cond >= 1e8 {
        return Err(refuse("ill-conditioned eigenvector basis"));
    }
    Ok((pairs, reals, w, w_inv))
}

impl ModalMap {
    /// Builds the decoupled map; Err when the configuration is not well decoupled.
    pub fn new(model: &ModalModel, tau: f64, alpha: f64) -> Result<ModalMap> {
        let theta = 0.5 + alpha;
        let n2 = 2 * model.modes();
        // Balanced coordinates xb = D x with D = diag(omega_k, 1): omega q and qdot have
        // the same scale, so the map below is computed well whatever the units. The
        // similarity leaves the recursion unchanged; physical x comes back through D^-1.
        let nm = model.modes();
        let d: Vec<f64> = (0..n2)
            .map(|i| if i < nm { model.omega[i] } else { 1.0 })
            .collect();
        let (a0, b, c0) = (model.a(), model.b(), model.c_row());
        let a = DMatrix::from_fn(n2, n2, |i, j| a0[(i, j)] * d[i] / d[j]);
        let c = DVector::from_fn(n2, |i, _| c0[i] / d[i]);
        let eye = DMatrix::<f64>::identity(n2, n2);
        let lu = (&eye - &a * (tau * theta)).lu();
        let m = lu
            .solve(&(&eye + &a * (tau * (1.0 - theta))))
            .ok_or_else(|| refuse("I - tau theta A is singular"))?;
        let g = lu
            .solve(&b)
            .ok_or_else(|| refuse("I - tau theta A is singular"))?
            * tau;
        let cg = c.dot(&g);
        if cg.is_nan() || cg.abs() <= 1e-12 * c.norm() * g.norm() {
            return Err(refuse(
                "C g vanishes: the sampled system has no direct effect of u on y",
            ));
        }
        let cm = m.transpose() * &c; // (C M)^T
        let k_full = &m - (&g * cm.transpose()) / cg;
        let k_in = &g / cg;
        let c_plus = &c / c.dot(&c);
        let v = complement_basis(&c);
        let kr = v.transpose() * &k_full * &v;
        let b0 = v.transpose() * &k_in;
        let b1 = v.transpose() * (&k_full * &c_plus);
        let cmv = v.transpose() * &cm;
        let cmc = cm.dot(&c_plus);

        let dim = n2 - 1;
        let (pairs, reals, w, w_inv) = real_eigenbasis(&kr)?;
        let e0 = &w_inv * b0;
        let e1 = &w_inv * b1;
        let cvec = (w.transpose() * cmv) * (-1.0 / (theta * cg));
        let vw = &v * &w;
        let to_x = DMatrix::from_fn(n2, dim, |i, j| vw[(i, j)] / d[i]);
        let from_x_b = &w_inv * v.transpose();
        let from_x = DMatrix::from_fn(dim, n2, |i, j| from_x_b[(i, j)] * d[j]);
        let c_plus = DVector::from_fn(n2, |i, _| c_plus[i] / d[i]);
        let all = e0
            .iter()
            .chain(e1.iter())
            .chain(cvec.iter())
            .chain(to_x.iter())
            .chain(from_x.iter());
        if all.clone().any(|x| !x.is_finite()) {
            return Err(refuse("non-finite coefficients"));
        }
        let row_major = |m: &DMatrix<f64>| {
            let mut out = Vec::with_capacity(m.len());
            for i in 0..m.nrows() {
                for j in 0..m.ncols() {
                    out.push(m[(i, j)]);
                }
            }
            out
        };
        let rho = (theta - 1.0) / theta;
        let slowest_decay = pairs
            .iter()
            .map(|l| l.norm())
            .chain(reals.iter().map(|l| l.abs()))
            .chain(std::iter::once(rho))
            .filter(|m| *m > 0.0)
            .fold(1.0f64, f64::min);
        let flush_period = if slowest_decay >= 1.0 {
            64
        } else {
            (100.0 / -slowest_decay.log10()).floor().clamp(1.0, 64.0) as u64
        };
        let re: Vec<f64> = pairs.iter().map(|l| l.re).collect();
        let im: Vec<f64> = pairs.iter().map(|l| l.im).collect();
        let (e0, e1, cvec): (Vec<f64>, Vec<f64>, Vec<f64>) = (
            e0.iter().copied().collect(),
            e1.iter().copied().collect(),
            cvec.iter().copied().collect(),
        );
        let (d0, d1) = (1.0 / (theta * cg), -cmc / (theta * cg));
        let lanes = LaneForm::new(&re, &im, &reals, &e0, &e1, &cvec, (d0, d1, rho));
        Ok(ModalMap {
            lanes,
            flush_period,
            pairs: pairs.len(),
            re,
            im,
            lam: reals,
            e0,
            e1,
            c: cvec,
            rho,
            d0,
            d1,
            to_x: row_major(&to_x),
            c_plus: c_plus.iter().copied().collect(),
            from_x: row_major(&from_x),
        })
    }

    /// Length of the kernel state `[eta; u]`.
    pub fn state_len(&self) -> usize {
        self.c.len() + 1
    }

    /// One step of `[eta; u]` driven by y(j) = `y_prev` and y(j+1) = `y`; returns u(j+1).
    /// States that fall below `tiny` are set to zero (no subnormals on a quiet gauge).
    ///
    /// The order keeps the loop-carried chains short: the output sum and the input terms
    /// do not depend on the previous step's result, so u costs a multiply and an add on
    /// the chain and each 2x2 block a multiply and two adds. (No `mul_add`: without the
    /// FMA target feature it is a library call.)
    #[inline]
    pub fn step(&self, s: &mut [f64], y: f64, y_prev: f64, tiny: f64) -> f64 {
        let u = self.step_raw(s, y, y_prev);
        if u.is_finite() {
            flush_all(s, tiny);
        }
        u
    }

    /// [`ModalMap::step`] without the flush (the caller flushes every `flush_period`).
    /// u is computed from the old state first: a non-finite u returns with the state
    /// untouched, so a caller need not keep a copy to undo the step.
    #[inline]
    pub fn step_raw(&self, s: &mut [f64], y: f64, y_prev: f64) -> f64 {
        if self.lam.len() == 1 {
            match self.pairs {
                1 => return self.step_fixed::<1>(s, y, y_prev),
                2 => return self.step_fixed::<2>(s, y, y_prev),
                3 => return self.step_fixed::<3>(s, y, y_prev),
                4 => return self.step_fixed::<4>(s, y, y_prev),
                5 => return self.step_fixed::<5>(s, y, y_prev),
                6 => return self.step_fixed::<6>(s, y, y_prev),
                _ => {}
            }
        }
        self.step_generic(s, y, y_prev)
    }

    /// One step of the common shapes, unrolled; the expressions of `run_fixed`'s loop.
    #[inline(always)]
    fn step_fixed<const P: usize>(&self, s: &mut [f64], y: f64, y_prev: f64) -> f64 {
        let k = 2 * P;
        // Cut to their lengths once: the unrolled loops then carry no bounds checks.
        let s = &mut s[..k + 2];
        let (c, e0, e1) = (&self.c[..k + 1], &self.e0[..k + 1], &self.e1[..k + 1]);
        let (re, im, lam) = (&self.re[..P], &self.im[..P], self.lam[0]);
        let (x, cx) = (s[k], c[k]);
        let mut acc = self.d0 * y + self.d1 * y_prev + cx * x;
        for p in 0..P {
            acc += c[2 * p] * s[2 * p] + c[2 * p + 1] * s[2 * p + 1];
        }
        let u = self.rho * s[k + 1] + acc;
        if !u.is_finite() {
            return u;
        }
        for p in 0..P {
            let (r, i) = (s[2 * p], s[2 * p + 1]);
            let (a, b) = (re[p], im[p]);
            s[2 * p] = a * r + (b * i + (e0[2 * p] * y + e1[2 * p] * y_prev));
            s[2 * p + 1] = a * i + ((e0[2 * p + 1] * y + e1[2 * p + 1] * y_prev) - b * r);
        }
        s[k] = lam * x + (e0[k] * y + e1[k] * y_prev);
        s[k + 1] = u;
        u
    }

    /// One step of any shape (several real eigenvalues, or more than six blocks).
    fn step_generic(&self, s: &mut [f64], y: f64, y_prev: f64) -> f64 {
        let m = self.c.len();
        let (eta, u) = s.split_at_mut(m);
        let np = self.pairs;
        // The same operations in the same order as `run_fixed`, so the step-by-step and
        // the batch paths agree bit for bit.
        let mut out = self.d0 * y + self.d1 * y_prev;
        for (ci, ei) in self.c[2 * np..].iter().zip(&eta[2 * np..]) {
            out += ci * ei;
        }
        for (cp, ep) in self.c[..2 * np]
            .chunks_exact(2)
            .zip(eta[..2 * np].chunks_exact(2))
        {
            out += cp[0] * ep[0] + cp[1] * ep[1];
        }
        let next = self.rho * u[0] + out;
        if !next.is_finite() {
            return next;
        }
        u[0] = next;
        let (pairs, reals) = eta.split_at_mut(2 * np);
        for (((blk, (a, b)), e0), e1) in pairs
            .chunks_exact_mut(2)
            .zip(self.re.iter().zip(&self.im))
            .zip(self.e0.chunks_exact(2))
            .zip(self.e1.chunks_exact(2))
        {
            let (r, i) = (blk[0], blk[1]);
            let in_r = e0[0] * y + e1[0] * y_prev;
            let in_i = e0[1] * y + e1[1] * y_prev;
            blk[0] = a * r + (b * i + in_r);
            blk[1] = a * i + (in_i - b * r);
        }
        for (((x, l), e0), e1) in reals
            .iter_mut()
            .zip(&self.lam)
            .zip(&self.e0[2 * np..])
            .zip(&self.e1[2 * np..])
        {
            *x = l * *x + (e0 * y + e1 * y_prev);
        }
        u[0]
    }

    /// Steps through a whole record: `out[j]` = u after consuming `ys[j]`, starting from
    /// state `s` with previous sample `y_prev`. `vectorised` (and a processor with AVX2
    /// and FMA) runs the lane kernel of `super::lanes`, within round-off of
    /// [`ModalMap::step`]; otherwise the same arithmetic as [`ModalMap::step`], with the
    /// state held in registers for the common shapes (one real eigenvalue and up to six
    /// rotation blocks, N = 2..7).
    pub fn run(&self, s: &mut [f64], batch: Batch, vectorised: bool) {
        let period = self.flush_period as usize;
        if vectorised && let Some(l) = &self.lanes {
            return l.run(s, batch, period);
        }
        let Batch {
            y_prev,
            ys,
            out,
            tiny,
        } = batch;
        macro_rules! fixed {
            ($($p:literal),*) => {
                match (self.pairs, self.lam.len()) {
                    $(($p, 1) => return self.run_fixed::<$p>(s, y_prev, ys, out, tiny),)*
                    _ => {}
                }
            };
        }
        fixed!(1, 2, 3, 4, 5, 6);
        let mut y_prev = y_prev;
        for (yc, oc) in ys.chunks(period).zip(out.chunks_mut(period)) {
            for (y, o) in yc.iter().zip(oc.iter_mut()) {
                *o = self.step_raw(s, *y, y_prev);
                y_prev = *y;
            }
            flush_all(s, tiny);
        }
    }

    fn run_fixed<const P: usize>(
        &self,
        s: &mut [f64],
        mut y_prev: f64,
        ys: &[f64],
        out: &mut [f64],
        tiny: f64,
    ) {
        let flush = |v: f64| if v.abs() < tiny { 0.0 } else { v };
        let period = self.flush_period as usize;
        let mut re = [0.0; P];
        let mut im = [0.0; P];
        let (mut a, mut b, mut e0r, mut e0i, mut e1r, mut e1i, mut cr, mut ci) = (
            [0.0; P], [0.0; P], [0.0; P], [0.0; P], [0.0; P], [0.0; P], [0.0; P], [0.0; P],
        );
        for p in 0..P {
            (re[p], im[p]) = (s[2 * p], s[2 * p + 1]);
            (a[p], b[p]) = (self.re[p], self.im[p]);
            (e0r[p], e0i[p]) = (self.e0[2 * p], self.e0[2 * p + 1]);
            (e1r[p], e1i[p]) = (self.e1[2 * p], self.e1[2 * p + 1]);
            (cr[p], ci[p]) = (self.c[2 * p], self.c[2 * p + 1]);
        }
        let k = 2 * P;
        let (mut x, l, e0x, e1x, cx) = (s[k], self.lam[0], self.e0[k], self.e1[k], self.c[k]);
        let mut u = s[k + 1];
        let (d0, d1, rho) = (self.d0, self.d1, self.rho);
        for (yc, oc) in ys.chunks(period).zip(out.chunks_mut(period)) {
            for (y, o) in yc.iter().zip(oc.iter_mut()) {
                let y = *y;
                let mut acc = d0 * y + d1 * y_prev + cx * x;
                for p in 0..P {
                    acc += cr[p] * re[p] + ci[p] * im[p];
                }
                u = rho * u + acc;
                for p in 0..P {
                    let (r, i) = (re[p], im[p]);
                    re[p] = a[p] * r + (b[p] * i + (e0r[p] * y + e1r[p] * y_prev));
                    im[p] = a[p] * i + ((e0i[p] * y + e1i[p] * y_prev) - b[p] * r);
                }
                x = l * x + (e0x * y + e1x * y_prev);
                *o = u;
                y_prev = y;
            }
            for p in 0..P {
                re[p] = flush(re[p]);
                im[p] = flush(im[p]);
            }
            x = flush(x);
            u = flush(u);
        }
        for p in 0..P {
            (s[2 * p], s[2 * p + 1]) = (re[p], im[p]);
        }
        (s[k], s[k + 1]) = (x, u);
    }

    /// Physical coordinate i of x (q_1..q_N, qdot_1..qdot_N) from the kernel state.
    pub fn coordinate(&self, s: &[f64], y: f64, i: usize) -> f64 {
        let m = self.c.len();
        let row = &self.to_x[i * m..(i + 1) * m];
        row.iter().zip(&s[..m]).map(|(a, b)| a * b).sum::<f64>() + self.c_plus[i] * y
    }

    /// Writes the kernel state for physical `x` and force `u`.
    pub fn load_physical(&self, x: &[f64], u: f64, s: &mut [f64]) {
        let m = self.c.len();
        let n2 = x.len();
        for (i, si) in s.iter_mut().take(m).enumerate() {
            *si = self.from_x[i * n2..(i + 1) * n2]
                .iter()
                .zip(x)
                .map(|(a, b)| a * b)
                .sum();
        }
        s[m] = u;
    }
}

/// Sets every state below `tiny` in magnitude to zero.
#[inline]
fn flush_all(s: &mut [f64], tiny: f64) {
    for v in s.iter_mut() {
        *v = if v.abs() < tiny { 0.0 } else { *v };
    }
}
