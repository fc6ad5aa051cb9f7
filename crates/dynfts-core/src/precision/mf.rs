//! Multi-component floating-point expansions: a value is the unevaluated sum of `K`
//! f64 components of decreasing magnitude, about 53 K significant bits. `K = 4` (about
//! 212 bits) carries the design study past N = 9, where double-double runs out.
//!
//! Every operation gathers its exact partial results (from two-sum and FMA
//! two-product), then renormalises: a bottom-up pass of two-sums, which is error-free,
//! then a top-down pass that drops zero components. Only the truncation to `K`
//! components rounds.

use crate::precision::dd::{Dd, two_prod, two_sum};
use std::ops::{Add, Div, Mul, Neg, Sub};

/// A K-component expansion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mf<const K: usize>(pub [f64; K]);

/// Renormalises `terms` into K components.
fn renormalise<const K: usize>(terms: &mut [f64]) -> Mf<K> {
    let n = terms.len();
    if n == 0 {
        return Mf([0.0; K]);
    }
    // Decreasing magnitude, so that each two-sum below meets terms of its own scale
    // (insertion sort: the input is nearly sorted already).
    for i in 1..n {
        let mut j = i;
        while j > 0 && terms[j - 1].abs() < terms[j].abs() {
            terms.swap(j - 1, j);
            j -= 1;
        }
    }
    // Bottom-up: terms[0] becomes the rounded sum, the rest the exact errors.
    let mut s = terms[n - 1];
    for i in (0..n - 1).rev() {
        let (t, e) = two_sum(terms[i], s);
        terms[i + 1] = e;
        s = t;
    }
    terms[0] = s;
    // Top-down: fold each term into the running component; keep non-zero residues.
    let mut out = [0.0; K];
    let mut k = 0;
    let mut s = terms[0];
    for &t in &terms[1..] {
        let (hi, lo) = two_sum(s, t);
        if lo != 0.0 && k < K - 1 {
            out[k] = hi;
            k += 1;
            s = lo;
        } else {
            s = hi + lo;
        }
    }
    out[k] = s;
    Mf(out)
}

impl<const K: usize> Mf<K> {
    /// Zero.
    pub const ZERO: Mf<K> = Mf([0.0; K]);

    /// The exact value of an f64.
    pub fn from_f64(x: f64) -> Mf<K> {
        let mut c = [0.0; K];
        c[0] = x;
        Mf(c)
    }

    /// The exact value of a double-double.
    pub fn from_dd(x: Dd) -> Mf<K> {
        let mut c = [0.0; K];
        c[0] = x.hi;
        if K > 1 {
            c[1] = x.lo;
        }
        Mf(c)
    }

    /// Leading component.
    pub fn hi(self) -> f64 {
        self.0[0]
    }

    /// Rounded to the nearest f64.
    pub fn to_f64(self) -> f64 {
        self.0.iter().rev().sum()
    }

    /// Multiplication by 2^k, exact barring overflow and underflow.
    pub fn scale_pow2(self, k: i32) -> Mf<K> {
        let f = 2f64.powi(k);
        Mf(self.0.map(|x| x * f))
    }

    /// Absolute value.
    pub fn abs(self) -> Mf<K> {
        if self.0[0] < 0.0 { -self } else { self }
    }

    /// Square root by Newton steps from the f64 root (each doubles the bits).
    pub fn sqrt(self) -> Mf<K> {
        if self.0[0] <= 0.0 {
            return Mf::ZERO;
        }
        let mut x = Mf::from_f64(self.0[0].sqrt());
        let half = Mf::from_f64(0.5);
        let mut bits = 53;
        while bits < 53 * K + 10 {
            x = (x + self / x) * half;
            bits *= 2;
        }
        x
    }
}

impl<const K: usize> Add for Mf<K> {
    type Output = Mf<K>;
    fn add(self, b: Mf<K>) -> Mf<K> {
        // Pairs of like magnitude, interleaved: a0, b0, a1, b1, ...
        let mut t = [0.0; 16];
        for i in 0..K {
            t[2 * i] = self.0[i];
            t[2 * i + 1] = b.0[i];
        }
        renormalise(&mut t[..2 * K])
    }
}

impl<const K: usize> Neg for Mf<K> {
    type Output = Mf<K>;
    fn neg(self) -> Mf<K> {
        Mf(self.0.map(|x| -x))
    }
}

impl<const K: usize> Sub for Mf<K> {
    type Output = Mf<K>;
    fn sub(self, b: Mf<K>) -> Mf<K> {
        self + (-b)
    }
}

impl<const K: usize> Mul for Mf<K> {
    type Output = Mf<K>;
    fn mul(self, b: Mf<K>) -> Mf<K> {
        // Partial products by order i + j; each exact product's error joins the next order.
        let mut t = [0.0; 96];
        let mut n = 0;
        let mut carry = [0.0; 16];
        let mut nc = 0;
        for order in 0..K {
            t[n..n + nc].copy_from_slice(&carry[..nc]);
            n += nc;
            nc = 0;
            for i in 0..=order {
                let j = order - i;
                if i < K && j < K {
                    let (p, e) = two_prod(self.0[i], b.0[j]);
                    t[n] = p;
                    n += 1;
                    carry[nc] = e;
                    nc += 1;
                }
            }
        }
        t[n..n + nc].copy_from_slice(&carry[..nc]);
        n += nc;
        renormalise(&mut t[..n])
    }
}

impl<const K: usize> Div for Mf<K> {
    type Output = Mf<K>;
    fn div(self, b: Mf<K>) -> Mf<K> {
        // Long division: one f64 quotient digit per component, plus one guard digit.
        let mut q = [0.0; 16];
        let mut r = self;
        for qi in q.iter_mut().take(K + 1) {
            *qi = r.0[0] / b.0[0];
            r = r - b * Mf::from_f64(*qi);
        }
        renormalise(&mut q[..K + 1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    type Q = Mf<4>;

    #[test]
    fn division_and_multiplication_are_inverse_to_200_bits() {
        let three = Q::from_f64(3.0);
        let third = Q::from_f64(1.0) / three;
        let err = third * three - Q::from_f64(1.0);
        assert!(err.abs().hi() < 1e-60, "{err:?}");
        // 1/3 needs every component.
        assert!(third.0.iter().all(|c| *c != 0.0));
    }

    #[test]
    fn sqrt_two_squared_is_two() {
        let r = Q::from_f64(2.0).sqrt();
        assert!((r * r - Q::from_f64(2.0)).abs().hi() < 1e-60);
    }

    #[test]
    fn tiny_differences_survive() {
        let a = Q::from_f64(1.0) + Q::from_f64(2f64.powi(-150));
        assert_eq!((a - Q::from_f64(1.0)).to_f64(), 2f64.powi(-150));
    }

    #[test]
    fn agrees_with_double_double_where_both_are_exact() {
        let x = Dd::ONE / Dd::from_f64(7.0);
        let y = Q::from_f64(1.0) / Q::from_f64(7.0);
        assert!((Q::from_dd(x) - y).abs().hi() < 1e-32);
    }
}
