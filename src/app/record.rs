//! Records handed over as arrays (the Python package's numpy arrays): checked as the CSV
//! reader checks its files, with each problem named by its array and index.

use crate::error::{Error, Result};
use crate::io::record::sampling_period;

/// How a record's samples are timed: sample times [s], or a sampling period [s] from 0.
#[derive(Clone, Copy, Debug)]
pub enum Timing<'a> {
    /// One time per sample [s], increasing and uniformly spaced.
    Times(&'a [f64]),
    /// The sampling period tau [s]; sample j is at j tau.
    Period(f64),
}

/// Checks `strain` (one column per gauge, named `strain` for one gauge, else `strain[i]`)
/// and its timing; returns the sample times [s] and the sampling period [s].
pub fn checked(timing: Timing, strain: &[&[f64]]) -> Result<(Vec<f64>, f64)> {
    let n = strain.first().map_or(0, |c| c.len());
    for (i, column) in strain.iter().enumerate() {
        let name = |j: usize| match strain.len() {
            1 => format!("strain[{j}]"),
            _ => format!("strain[{i}, {j}]"),
        };
        if column.len() != n {
            return Err(Error::Refused(format!(
                "strain row {i} has {} samples and row 0 has {n}; every gauge's row must be \
                 as long",
                column.len()
            )));
        }
        if let Some(j) = column.iter().position(|v| !v.is_finite()) {
            return Err(Error::Refused(format!(
                "{} = {} is not finite; every sample must be a number (interpolate over it, or \
                 cut the record there)",
                name(j),
                column[j]
            )));
        }
    }
    match timing {
        Timing::Period(dt) => {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(Error::InvalidParameter {
                    name: "dt".into(),
                    value: format!("{dt} s"),
                    valid: "a positive, finite sampling period".into(),
                });
            }
            if n < 2 {
                return Err(Error::Refused(format!(
                    "strain has {n} sample(s); at least 2 are needed"
                )));
            }
            Ok(((0..n).map(|j| j as f64 * dt).collect(), dt))
        }
        Timing::Times(time) => {
            if time.len() != n {
                return Err(Error::Refused(format!(
                    "time has {} samples and strain {n}; give one time per strain sample",
                    time.len()
                )));
            }
            if let Some(j) = time.iter().position(|v| !v.is_finite()) {
                return Err(Error::Refused(format!(
                    "time[{j}] = {} is not finite",
                    time[j]
                )));
            }
            if let Some(j) = (1..n).find(|&j| time[j] <= time[j - 1]) {
                return Err(Error::Refused(format!(
                    "time[{j}] = {} s does not increase (time[{}] = {} s)",
                    time[j],
                    j - 1,
                    time[j - 1]
                )));
            }
            let tau = sampling_period(time, 0.0).map_err(|e| {
                Error::Refused(match e.index {
                    Some(j) => format!("time[{j}]: {}", e.message),
                    None => format!("time: {}", e.message),
                })
            })?;
            Ok((time.to_vec(), tau))
        }
    }
}
