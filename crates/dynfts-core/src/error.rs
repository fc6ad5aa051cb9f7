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
        /// Gauge position h \[m\].
        h: f64,
        /// Number of modes N.
        modes: usize,
        /// Largest real part of the transmission zeros [rad/s].
        max_zero_real: f64,
        /// Admissible gauge intervals \[m\] for this N.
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
