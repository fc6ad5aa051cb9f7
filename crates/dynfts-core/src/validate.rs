//! Bounds and checks for parameters: every refusal names the parameter, its value and
//! the valid range.

use crate::error::{Error, Result};

/// A closed, open or half-open real interval that a parameter must lie in.
#[derive(Clone, Copy, Debug)]
pub struct Bound {
    /// Lower limit.
    pub lo: f64,
    /// Upper limit.
    pub hi: f64,
    /// Whether `lo` itself is allowed.
    pub lo_inclusive: bool,
    /// Whether `hi` itself is allowed.
    pub hi_inclusive: bool,
}

impl Bound {
    /// `(0, inf)`.
    pub const POSITIVE: Bound = Bound::open(0.0, f64::INFINITY);
    /// `[0, inf)`.
    pub const NON_NEGATIVE: Bound = Bound {
        lo: 0.0,
        hi: f64::INFINITY,
        lo_inclusive: true,
        hi_inclusive: false,
    };

    /// The open interval `(lo, hi)`.
    pub const fn open(lo: f64, hi: f64) -> Bound {
        Bound {
            lo,
            hi,
            lo_inclusive: false,
            hi_inclusive: false,
        }
    }

    /// The closed interval `[lo, hi]`.
    pub const fn closed(lo: f64, hi: f64) -> Bound {
        Bound {
            lo,
            hi,
            lo_inclusive: true,
            hi_inclusive: true,
        }
    }

    /// Whether `v` is finite and inside.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && (v > self.lo || (self.lo_inclusive && v == self.lo))
            && (v < self.hi || (self.hi_inclusive && v == self.hi))
    }

    /// The interval in words, with a unit.
    pub fn describe(&self, unit: &str) -> String {
        let l = if self.lo_inclusive { '[' } else { '(' };
        let r = if self.hi_inclusive { ']' } else { ')' };
        let hi = if self.hi.is_infinite() {
            "inf".to_string()
        } else {
            format!("{}", self.hi)
        };
        let u = if unit.is_empty() {
            String::new()
        } else {
            format!(" {unit}")
        };
        format!("{l}{}, {hi}{r}{u}", self.lo)
    }

    /// `Ok(v)` when inside, else an `InvalidParameter` naming `name`.
    ///
    /// ```
    /// use dynfts_core::validate::Bound;
    /// assert_eq!(Bound::POSITIVE.check("--length", 0.2, "m")?, 0.2);
    /// let e = Bound::POSITIVE.check("--length", -1.0, "m").unwrap_err();
    /// assert_eq!(e.to_string(), "--length = -1 is out of range: valid is (0, inf) m");
    /// # Ok::<(), dynfts_core::error::Error>(())
    /// ```
    pub fn check(&self, name: &str, v: f64, unit: &str) -> Result<f64> {
        if self.contains(v) {
            Ok(v)
        } else {
            Err(Error::InvalidParameter {
                name: name.to_string(),
                value: format!("{v}"),
                valid: self.describe(unit),
            })
        }
    }
}

/// Checks an integer count against `[lo, hi]`.
pub fn check_count(name: &str, v: i64, lo: usize, hi: usize) -> Result<usize> {
    if v >= lo as i64 && v <= hi as i64 {
        Ok(v as usize)
    } else {
        Err(Error::InvalidParameter {
            name: name.to_string(),
            value: v.to_string(),
            valid: format!("an integer in [{lo}, {hi}]"),
        })
    }
}

/// The edit distance between two names (insertions, deletions and substitutions).
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// The candidate a mistyped `name` most likely meant (for "did you mean"): the nearest
/// within two edits, or a quarter of its length for long names.
///
/// ```
/// use dynfts_core::validate::nearest;
/// let names = ["alpha", "modes", "gauge.position"];
/// assert_eq!(nearest("alhpa", &names), Some("alpha"));
/// assert_eq!(nearest("gauge.postion", &names), Some("gauge.position"));
/// assert_eq!(nearest("temperature", &names), None);
/// ```
pub fn nearest<'a>(name: &str, candidates: &[&'a str]) -> Option<&'a str> {
    candidates
        .iter()
        .map(|n| (edit_distance(name, n), *n))
        .filter(|(d, n)| *d <= 2.max(n.len() / 4))
        .min()
        .map(|(_, n)| n)
}
