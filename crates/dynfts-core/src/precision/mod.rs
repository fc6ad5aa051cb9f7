//! Extended precision for the design study: double-double ([`dd`]), K-component float
//! expansions ([`mf`]), the [`Extended`] arithmetic the SVD is generic over, and the
//! one-sided Jacobi SVD of graded lower-triangular Toeplitz matrices ([`svd`]).

pub mod dd;
pub mod mf;
pub mod svd;

use dd::Dd;
use mf::Mf;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// The extended-precision arithmetic the Jacobi SVD runs in.
pub trait Extended:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Zero.
    const ZERO: Self;
    /// The exact value of an f64.
    fn from_f64(x: f64) -> Self;
    /// The exact product of two f64.
    fn exact_product(a: f64, b: f64) -> Self;
    /// Leading f64 component.
    fn hi(self) -> f64;
    /// Rounded to f64.
    fn to_f64(self) -> f64;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Multiplication by 2^k.
    fn scale_pow2(self, k: i32) -> Self;
    /// Absolute value.
    fn abs(self) -> Self {
        if self.hi() < 0.0 { -self } else { self }
    }
    /// Relative precision of the arithmetic.
    const EPSILON: f64;
}

impl Extended for Dd {
    const ZERO: Dd = Dd::ZERO;
    const EPSILON: f64 = 1e-31;
    fn from_f64(x: f64) -> Dd {
        Dd::from_f64(x)
    }
    fn exact_product(a: f64, b: f64) -> Dd {
        Dd::mul_f64(a, b)
    }
    fn hi(self) -> f64 {
        self.hi
    }
    fn to_f64(self) -> f64 {
        Dd::to_f64(self)
    }
    fn sqrt(self) -> Dd {
        Dd::sqrt(self)
    }
    fn scale_pow2(self, k: i32) -> Dd {
        Dd::scale_pow2(self, k)
    }
}

/// `Extended` for K-component expansions; `$eps` is the orthogonality the Jacobi
/// rotations reach in practice (measured: about 2^-165 for K = 4).
macro_rules! extended_mf {
    ($k:literal, $eps:expr) => {
        impl Extended for Mf<$k> {
            const ZERO: Mf<$k> = Mf::ZERO;
            const EPSILON: f64 = $eps;
            fn from_f64(x: f64) -> Mf<$k> {
                Mf::from_f64(x)
            }
            fn exact_product(a: f64, b: f64) -> Mf<$k> {
                Mf::from_dd(Dd::mul_f64(a, b))
            }
            fn hi(self) -> f64 {
                Mf::hi(self)
            }
            fn to_f64(self) -> f64 {
                Mf::to_f64(self)
            }
            fn sqrt(self) -> Mf<$k> {
                Mf::sqrt(self)
            }
            fn scale_pow2(self, k: i32) -> Mf<$k> {
                Mf::scale_pow2(self, k)
            }
        }
    };
}
extended_mf!(4, 1e-49);

impl Extended for f64 {
    const ZERO: f64 = 0.0;
    const EPSILON: f64 = 1e-15;
    fn from_f64(x: f64) -> f64 {
        x
    }
    fn exact_product(a: f64, b: f64) -> f64 {
        a * b
    }
    fn hi(self) -> f64 {
        self
    }
    fn to_f64(self) -> f64 {
        self
    }
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    fn scale_pow2(self, k: i32) -> f64 {
        self * 2f64.powi(k)
    }
}
