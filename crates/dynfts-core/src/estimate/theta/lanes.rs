//! The batch path of the modal kernel, vectorised across its blocks (AVX2 + FMA, chosen
//! at run time; elsewhere the scalar batch path of [`super::modal`] runs).
//!
//! Against the scalar step:
//! - the input terms are folded into one: with `t(j) = eta(j) - e0 y(j)` the update
//!   `eta(j+1) = L eta(j) + e0 y(j+1) + e1 y(j)` becomes `t(j+1) = L t(j) + f y(j)`,
//!   `f = L e0 + e1`, and the output takes `c.eta(j) = c.t(j) + (c.e0) y(j)`;
//! - every 2x2 rotation block sits in one lane of a pair of vectors (real part, imaginary
//!   part), each real eigenvalue in a lane of its own with no imaginary part, so a sample
//!   costs a few vector fused multiply-adds for up to four blocks;
//! - two samples share one step of the loop-carried chain,
//!   `t(j+2) = L^2 t(j) + L f y(j) + f y(j+1)`, with both estimates computed from t(j)
//!   (`c.t(j+1) = (L^T c).t(j) + (c.f) y(j)`): two fused multiply-adds per two samples,
//!   where the scalar step has a multiply and two adds per sample;
//! - the record is prefetched ahead of the recursion, whose latency leaves the hardware
//!   prefetcher too little lead on a record larger than the caches.
//!
//! The rounding differs from the step path's (fused operations, another order), so the
//! two agree to round-off (a test bounds it at 1e-12 of the record's peak), not bit for
//! bit. Flushes of tiny states fall on the same samples as in the step path.

/// The coefficients of one map, laid out in lanes: `groups` vectors of 4.
#[derive(Clone, Debug)]
pub(crate) struct LaneForm {
    groups: usize,
    pairs: usize,
    reals: usize,
    /// Per lane: the eigenvalue (a + i b; b = 0 for a real one).
    a: Vec<f64>,
    b: Vec<f64>,
    /// Per lane: f = L e0 + e1, real and imaginary part.
    fr: Vec<f64>,
    fi: Vec<f64>,
    /// Per lane: the output row.
    cr: Vec<f64>,
    ci: Vec<f64>,
    /// Per lane: e0, to move between eta and t.
    e0r: Vec<f64>,
    e0i: Vec<f64>,
    /// Per lane, for two steps at once: L^2, L f and the output row of t(j+1), L^T c.
    a2: Vec<f64>,
    b2: Vec<f64>,
    lfr: Vec<f64>,
    lfi: Vec<f64>,
    c2r: Vec<f64>,
    c2i: Vec<f64>,
    d0: f64,
    /// d1 + c.e0.
    d1: f64,
    /// c.f: y(j) in c.t(j+1).
    cf: f64,
    rho: f64,
}

/// Most vectors of 4 lanes the batch kernel takes (24 lanes: N = 12 in any shape).
const MAX_GROUPS: usize = 6;

/// One record for a batch run.
pub struct Batch<'a> {
    /// The strain sample before the record, y(j) \[1\].
    pub y_prev: f64,
    /// The strain samples y(j+1), y(j+2), ... \[1\].
    pub ys: &'a [f64],
    /// The estimates u(j+1), u(j+2), ... \[N\], as many as `ys`.
    pub out: &'a mut [f64],
    /// States below this magnitude are flushed to zero every flush period.
    pub tiny: f64,
}

impl LaneForm {
    /// Lays out a map given as pairs (`re`, `im`), reals `lam`, input rows `e0`, `e1`,
    /// output row `c` (pairs first, interleaved re/im, then reals) and the scalars.
    /// None when the machine lacks AVX2 and FMA or the map is too large.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        re: &[f64],
        im: &[f64],
        lam: &[f64],
        e0: &[f64],
        e1: &[f64],
        c: &[f64],
        (d0, d1, rho): (f64, f64, f64),
    ) -> Option<Box<LaneForm>> {
        if !available() {
            return None;
        }
        let (pairs, reals) = (re.len(), lam.len());
        let groups = (pairs + reals).div_ceil(4);
        if groups == 0 || groups > MAX_GROUPS {
            return None;
        }
        let n = 4 * groups;
        let mut l = LaneForm {
            groups,
            pairs,
            reals,
            a: vec![0.0; n],
            b: vec![0.0; n],
            fr: vec![0.0; n],
            fi: vec![0.0; n],
            cr: vec![0.0; n],
            ci: vec![0.0; n],
            e0r: vec![0.0; n],
            e0i: vec![0.0; n],
            a2: vec![0.0; n],
            b2: vec![0.0; n],
            lfr: vec![0.0; n],
            lfi: vec![0.0; n],
            c2r: vec![0.0; n],
            c2i: vec![0.0; n],
            d0,
            d1: d1 + c.iter().zip(e0).map(|(c, e)| c * e).sum::<f64>(),
            cf: 0.0,
            rho,
        };
        for p in 0..pairs {
            let (a, b) = (re[p], im[p]);
            let (er, ei) = (e0[2 * p], e0[2 * p + 1]);
            l.a[p] = a;
            l.b[p] = b;
            // L = [[a, b], [-b, a]] on (re, im).
            l.fr[p] = a * er + b * ei + e1[2 * p];
            l.fi[p] = a * ei - b * er + e1[2 * p + 1];
            l.cr[p] = c[2 * p];
            l.ci[p] = c[2 * p + 1];
            l.e0r[p] = er;
            l.e0i[p] = ei;
        }
        for (r, lam) in lam.iter().enumerate() {
            let (k, lane) = (2 * pairs + r, pairs + r);
            l.a[lane] = *lam;
            l.fr[lane] = lam * e0[k] + e1[k];
            l.cr[lane] = c[k];
            l.e0r[lane] = e0[k];
        }
        for k in 0..n {
            // L acts on (re, im) as multiplication by a - i b; a real lane has b = 0.
            let (a, b, fr, fi, cr, ci) = (l.a[k], l.b[k], l.fr[k], l.fi[k], l.cr[k], l.ci[k]);
            l.a2[k] = a * a - b * b;
            l.b2[k] = 2.0 * a * b;
            l.lfr[k] = a * fr + b * fi;
            l.lfi[k] = a * fi - b * fr;
            l.c2r[k] = a * cr - b * ci;
            l.c2i[k] = b * cr + a * ci;
            l.cf += cr * fr + ci * fi;
        }
        Some(Box::new(l))
    }

    /// Runs a record from the kernel state `s = [eta; u]` (the step path's layout, which
    /// it leaves in `s` at the end).
    /// Flushes fall every `period` samples.
    pub(crate) fn run(&self, s: &mut [f64], batch: Batch, period: usize) {
        // SAFETY: a LaneForm exists only where `available()` holds.
        #[cfg(target_arch = "x86_64")]
        unsafe {
            match self.groups {
                1 => avx::run::<1>(self, s, batch, period),
                2 => avx::run::<2>(self, s, batch, period),
                3 => avx::run::<3>(self, s, batch, period),
                4 => avx::run::<4>(self, s, batch, period),
                5 => avx::run::<5>(self, s, batch, period),
                _ => avx::run::<6>(self, s, batch, period),
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = (s, batch, period);
    }

    /// t = eta - e0 y into lanes (re, im).
    fn load(&self, s: &[f64], y: f64, re: &mut [f64], im: &mut [f64]) {
        for p in 0..self.pairs {
            re[p] = s[2 * p] - self.e0r[p] * y;
            im[p] = s[2 * p + 1] - self.e0i[p] * y;
        }
        for r in 0..self.reals {
            let lane = self.pairs + r;
            re[lane] = s[2 * self.pairs + r] - self.e0r[lane] * y;
        }
    }

    /// eta = t + e0 y back from the lanes.
    fn store(&self, re: &[f64], im: &[f64], y: f64, s: &mut [f64]) {
        for p in 0..self.pairs {
            s[2 * p] = re[p] + self.e0r[p] * y;
            s[2 * p + 1] = im[p] + self.e0i[p] * y;
        }
        for r in 0..self.reals {
            let lane = self.pairs + r;
            s[2 * self.pairs + r] = re[lane] + self.e0r[lane] * y;
        }
    }
}

#[cfg(target_arch = "x86_64")]
fn available() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

#[cfg(not(target_arch = "x86_64"))]
fn available() -> bool {
    false
}

#[cfg(target_arch = "x86_64")]
mod avx {
    use super::{Batch, LaneForm, MAX_GROUPS};
    use std::arch::x86_64::*;

    /// Samples ahead of the step that the input and output are fetched.
    const PREFETCH: usize = 512;

    #[inline(always)]
    fn load<const G: usize>(v: &[f64]) -> [__m256d; G] {
        // SAFETY: v holds 4 G values (every lane vector of a LaneForm, and the buffers
        // below); loadu has no alignment requirement.
        std::array::from_fn(|g| unsafe { _mm256_loadu_pd(v[4 * g..4 * g + 4].as_ptr()) })
    }

    /// The lane sums of two vectors.
    #[target_feature(enable = "avx2,fma")]
    fn hsum2(v: __m256d, w: __m256d) -> (f64, f64) {
        let h = _mm256_hadd_pd(v, w);
        let s = _mm_add_pd(_mm256_castpd256_pd128(h), _mm256_extractf128_pd::<1>(h));
        (_mm_cvtsd_f64(s), _mm_cvtsd_f64(_mm_unpackhi_pd(s, s)))
    }

    /// Lane-wise `c . t` over the groups, `c` and `t` split into real and imaginary parts.
    #[inline(always)]
    fn dot<const G: usize>(
        cr: &[__m256d; G],
        ci: &[__m256d; G],
        re: &[__m256d; G],
        im: &[__m256d; G],
    ) -> __m256d {
        // SAFETY: the caller (`run`) has checked AVX2 and FMA.
        unsafe {
            let mut acc = _mm256_mul_pd(cr[0], re[0]);
            acc = _mm256_fmadd_pd(ci[0], im[0], acc);
            for g in 1..G {
                acc = _mm256_fmadd_pd(cr[g], re[g], acc);
                acc = _mm256_fmadd_pd(ci[g], im[g], acc);
            }
            acc
        }
    }

    /// `(a - i b) (r + i i) + (gr + i gi)`, lane-wise: the chain is two fused
    /// multiply-adds.
    #[inline(always)]
    fn rotate(
        a: __m256d,
        b: __m256d,
        r: __m256d,
        i: __m256d,
        gr: __m256d,
        gi: __m256d,
    ) -> (__m256d, __m256d) {
        // SAFETY: the caller (`run`) has checked AVX2 and FMA.
        unsafe {
            (
                _mm256_fmadd_pd(a, r, _mm256_fmadd_pd(b, i, gr)),
                _mm256_fmadd_pd(a, i, _mm256_fnmadd_pd(b, r, gi)),
            )
        }
    }

    #[target_feature(enable = "avx2,fma")]
    fn flush(v: __m256d, tiny: __m256d) -> __m256d {
        let magnitude = _mm256_andnot_pd(_mm256_set1_pd(-0.0), v);
        _mm256_andnot_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(magnitude, tiny), v)
    }

    /// # Safety
    /// The machine has AVX2 and FMA, and `G` is `l.groups`.
    #[target_feature(enable = "avx2,fma")]
    pub(super) unsafe fn run<const G: usize>(l: &LaneForm, s: &mut [f64], b: Batch, period: usize) {
        let mut buf_re = [0.0; 4 * MAX_GROUPS];
        let mut buf_im = [0.0; 4 * MAX_GROUPS];
        l.load(s, b.y_prev, &mut buf_re, &mut buf_im);
        let (mut re, mut im) = (load::<G>(&buf_re), load::<G>(&buf_im));
        let (a, bb) = (load::<G>(&l.a), load::<G>(&l.b));
        let (fr, fi) = (load::<G>(&l.fr), load::<G>(&l.fi));
        let (cr, ci) = (load::<G>(&l.cr), load::<G>(&l.ci));
        let (a2, b2) = (load::<G>(&l.a2), load::<G>(&l.b2));
        let (lfr, lfi) = (load::<G>(&l.lfr), load::<G>(&l.lfi));
        let (c2r, c2i) = (load::<G>(&l.c2r), load::<G>(&l.c2i));
        let (d0, d1, cf, rho) = (l.d0, l.d1, l.cf, l.rho);
        let rho2 = rho * rho;
        let tiny = _mm256_set1_pd(b.tiny);
        let m = s.len() - 1;
        let mut u = s[m];
        let mut yp = b.y_prev;
        let ahead = b.ys.as_ptr().wrapping_add(PREFETCH);
        let ahead_out = b.out.as_ptr().wrapping_add(PREFETCH);
        let mut j = 0usize;
        for (yc, oc) in b.ys.chunks(period).zip(b.out.chunks_mut(period)) {
            let even = yc.len() & !1;
            let (oc, odd) = oc.split_at_mut(even);
            for (y, o) in yc[..even].chunks_exact(2).zip(oc.chunks_exact_mut(2)) {
                if j.is_multiple_of(8) {
                    // The recursion's latency leaves the hardware prefetcher too little
                    // lead on a record larger than the caches; a hint per line keeps
                    // input and output PREFETCH samples ahead (a hint past the end is
                    // ignored).
                    _mm_prefetch::<_MM_HINT_T0>(ahead.wrapping_add(j).cast());
                    _mm_prefetch::<_MM_HINT_T0>(ahead_out.wrapping_add(j).cast());
                }
                j += 2;
                let (y1, y2) = (y[0], y[1]);
                // u(j+1) and u(j+2) both from t(j): c.t(j) and (L^T c).t(j).
                let acc1 = dot(&cr, &ci, &re, &im);
                let acc2 = dot(&c2r, &c2i, &re, &im);
                let (dot1, dot2) = hsum2(acc1, acc2);
                let w1 = d1.mul_add(yp, d0 * y1) + dot1;
                let w2 = cf.mul_add(yp, d1.mul_add(y1, d0 * y2)) + dot2;
                let u1 = rho.mul_add(u, w1);
                u = rho2.mul_add(u, rho.mul_add(w1, w2));
                o[0] = u1;
                o[1] = u;
                // t(j+2) = L^2 t(j) + L f y(j) + f y(j+1): one chain for two samples.
                let (ypv, y1v) = (_mm256_set1_pd(yp), _mm256_set1_pd(y1));
                for g in 0..G {
                    let gr = _mm256_fmadd_pd(fr[g], y1v, _mm256_mul_pd(lfr[g], ypv));
                    let gi = _mm256_fmadd_pd(fi[g], y1v, _mm256_mul_pd(lfi[g], ypv));
                    (re[g], im[g]) = rotate(a2[g], b2[g], re[g], im[g], gr, gi);
                }
                yp = y2;
            }
            // An odd chunk's last sample, one step.
            if let (&[y], [o]) = (&yc[even..], odd) {
                j += 1;
                let dot1 = hsum2(dot(&cr, &ci, &re, &im), _mm256_setzero_pd()).0;
                u = rho.mul_add(u, d1.mul_add(yp, d0 * y) + dot1);
                *o = u;
                let ypv = _mm256_set1_pd(yp);
                for g in 0..G {
                    let (gr, gi) = (_mm256_mul_pd(fr[g], ypv), _mm256_mul_pd(fi[g], ypv));
                    (re[g], im[g]) = rotate(a[g], bb[g], re[g], im[g], gr, gi);
                }
                yp = y;
            }
            // Flushing t rather than eta: they are equal on a quiet gauge (y = 0), where
            // flushing matters.
            for g in 0..G {
                re[g] = flush(re[g], tiny);
                im[g] = flush(im[g], tiny);
            }
            u = if u.abs() < b.tiny { 0.0 } else { u };
        }
        for g in 0..G {
            // SAFETY: the buffers hold 4 MAX_GROUPS >= 4 G values.
            unsafe {
                _mm256_storeu_pd(buf_re[4 * g..].as_mut_ptr(), re[g]);
                _mm256_storeu_pd(buf_im[4 * g..].as_mut_ptr(), im[g]);
            }
        }
        l.store(&buf_re, &buf_im, yp, s);
        s[m] = u;
    }
}
