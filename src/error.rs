//! The library's error type. Every message names what is wrong and how to fix it.

use std::fmt;

/// Errors from the physics core and its I/O helpers.
#[derive(Clone, Debug, PartialEq)]
pub enum Error {
    /// A parameter outside its valid range.
    InvalidParameter {
        /// The parameter's name as the caller knows it (a CLI flag, an FMI variable).
        name: String,
        /// The offending value, as text so that NaN and integers print faithfully.
        value: String,
        /// The valid range, in words.
        valid: String,
    },
    /// The gauge position makes the inverse unstable (a zero with Re >= 0).
    NotMinimumPhase {
        /// Gauge position h [m].
        h: f64,
        /// Number of modes N.
        modes: usize,
        /// Largest real part of the transmission zeros [rad/s].
        max_zero_real: f64,
        /// Admissible gauge intervals [m] for this N.
        admissible: Vec<(f64, f64)>,
    },
    /// A data file with a problem at a given line (1-based).
    Data {
        /// File or stream name.
        source: String,
        /// 1-based line number, 0 when the problem is not on one line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A numerical failure that inputs did not predict (singular system, no convergence).
    Numerical(String),
    /// A request refused with the reason and what to do instead.
    Refused(String),
    /// An I/O failure.
    Io(String),
}

/// Result with the library's error.
pub type Result<T> = std::result::Result<T, Error>;

/// Formats admissible intervals as `[a, b] m, [c, d] m` or `none`.
pub fn format_intervals(iv: &[(f64, f64)]) -> String {
    if iv.is_empty() {
        return "none".to_string();
    }
    iv.iter()
        .map(|(a, b)| format!("[{a:.6}, {b:.6}] m"))
        .collect::<Vec<_>>()
        .join(", ")
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidParameter { name, value, valid } => {
                write!(f, "{name} = {value} is out of range: valid is {valid}")
            }
            Error::NotMinimumPhase {
                h,
                modes,
                max_zero_real,
                admissible,
            } => write!(
                f,
                "gauge position h = {h} m is not minimum phase for N = {modes} modes \
                 (a transmission zero has real part {max_zero_real:.6e} rad/s >= 0), so the \
                 inverse would diverge; admissible gauge positions for N = {modes}: {}",
                format_intervals(admissible)
            ),
            Error::Data {
                source,
                line,
                message,
            } => {
                if *line > 0 {
                    write!(f, "{source}: line {line}: {message}")
                } else {
                    write!(f, "{source}: {message}")
                }
            }
            Error::Numerical(m) => write!(f, "numerical failure: {m}"),
            Error::Refused(m) => write!(f, "{m}"),
            Error::Io(m) => write!(f, "I/O error: {m}"),
        }
    }
}

impl std::error::Error for Error {}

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
