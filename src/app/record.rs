//! Records handed over as arrays (the Python package's numpy arrays): checked as the CSV
//! reader checks its files, with each problem named by its array and index.

use super::config::Spelling;
use crate::error::{Error, Result};
use crate::io::record::sampling_period;

/// How a record's samples are timed: sample times \[s\], or a sampling period \[s\] from 0.
#[derive(Clone, Copy, Debug)]
pub enum Timing<'a> {
    /// One time per sample \[s\], increasing and uniformly spaced.
    Times(&'a [f64]),
    /// The sampling period tau \[s\]; sample j is at j tau.
    Period(f64),
}

/// Checks `strain` (one column per gauge, named `strain` for one gauge, else `strain[i]`)
/// and its timing; returns the sample times \[s\] and the sampling period \[s\].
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
                "{} = {} is not finite; every sample must be a number (interpolate over it, let \
                 fill_gaps=N do it, or \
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

/// Offsets taken off a record's strain: each gauge's mean over the record's first
/// stretch, which the user vouches was unloaded.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Tare {
    /// The unloaded stretch at the record's start \[s\].
    pub seconds: f64,
    /// The samples it spans.
    pub samples: usize,
    /// Each gauge's mean strain over those samples \[1\], subtracted from every sample.
    pub offsets: Vec<f64>,
}

impl Tare {
    /// The tare in a sentence: `tare: the mean of the first 20 samples (0.01 s)
    /// subtracted: strain offset 2e-6`.
    pub fn describe(&self) -> String {
        let offsets: Vec<String> = self.offsets.iter().map(|o| format!("{o:.6e}")).collect();
        format!(
            "tare: the mean of the first {} samples ({} s) subtracted: strain offset {}",
            self.samples,
            self.seconds,
            offsets.join(", ")
        )
    }
}

/// The [`Tare`] of `strain` (one column per gauge, sampled every `tau` \[s\]) over its first
/// `seconds` \[s\]; `name` spells the option in messages (`--tare`, `tare`).
///
/// ```
/// let gauge_1 = [1.0, 3.0, 10.0, 12.0];
/// let gauge_2 = [-2.0, -2.0, 5.0, 5.0];
/// let t = dynfts::app::record::tare(&[&gauge_1, &gauge_2], 0.5, 1.0, "tare")?;
/// assert_eq!((t.samples, t.offsets), (2, vec![2.0, -2.0]));
/// let e = dynfts::app::record::tare(&[&gauge_1], 0.5, 0.2, "--tare").unwrap_err();
/// assert!(e.to_string().starts_with("--tare = 0.2 s is out of range"), "{e}");
/// # Ok::<(), dynfts::Error>(())
/// ```
pub fn tare(strain: &[&[f64]], tau: f64, seconds: f64, name: &str) -> Result<Tare> {
    let n = strain.first().map_or(0, |c| c.len());
    if !(seconds.is_finite() && seconds > 0.0) {
        return Err(Error::InvalidParameter {
            name: name.into(),
            value: format!("{seconds} s"),
            valid: "a positive duration: the unloaded stretch at the record's start".into(),
        });
    }
    // The samples at t0 + j tau < t0 + seconds; a ratio within rounding of an integer is it.
    let ratio = seconds / tau;
    let samples = if (ratio - ratio.round()).abs() < 1e-9 * ratio.max(1.0) {
        ratio.round()
    } else {
        ratio.ceil()
    } as usize;
    if samples < 2 || samples >= n {
        return Err(Error::InvalidParameter {
            name: name.into(),
            value: format!("{seconds} s"),
            valid: format!(
                "between 2 sampling periods ({} s) and the record's length ({} samples of \
                 {tau} s)",
                2.0 * tau,
                n
            ),
        });
    }
    let offsets = strain
        .iter()
        .map(|c| c[..samples].iter().sum::<f64>() / samples as f64)
        .collect();
    Ok(Tare {
        seconds,
        samples,
        offsets,
    })
}

/// Samples at a record's start that [`offset_warning`] looks at: 16 (8 ms at 2 kHz),
/// short enough to end before a first impact, long enough to average noise.
const START_WINDOW: usize = 16;

/// A warning when a record starts at rest but off zero: its first samples barely move (less
/// than a tenth of the record's spread), yet sits away from zero by more than three times
/// that movement and 0.1 % of the peak strain. An offset becomes a load, so it says how
/// the tare option (spelt for the front end) removes it.
pub fn offset_warning(strain: &[&[f64]], tau: f64, spelling: Spelling) -> Option<String> {
    let stats = |v: &[f64]| {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let var = v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / v.len() as f64;
        (mean, var.sqrt())
    };
    strain.iter().enumerate().find_map(|(i, c)| {
        let w = START_WINDOW;
        if c.len() < 4 * w {
            return None;
        }
        let (mean, still) = stats(&c[..w]);
        let (_, spread) = stats(c);
        let peak = c.iter().fold(0.0f64, |m, y| m.max(y.abs()));
        let at_rest = still < 0.1 * spread;
        (at_rest && mean.abs() > 3.0 * still && mean.abs() > 1e-3 * peak).then(|| {
            let gauge = match strain.len() {
                1 => String::new(),
                _ => format!(" on gauge {}", i + 1),
            };
            let seconds = format!("{:.3}", w as f64 * tau);
            let tare = match spelling {
                Spelling::Flags => format!("--tare {seconds}"),
                Spelling::Keywords => format!("tare={seconds}"),
            };
            format!(
                "the record starts at rest at strain {mean:.3e}{gauge}, not at 0: if the \
                 structure was unloaded then, that offset is read as a load; {tare} \
                 subtracts the mean of the first {seconds} s"
            )
        })
    })
}

/// `strain` (one column per gauge, at `time` \[s\]) with each run of up to `max_gap`
/// non-finite samples filled linearly in time, and the fills; a longer run, or one at
/// either end, is refused with where it is. `option` spells the setting in messages.
pub fn fill_gaps(
    time: &[f64],
    strain: &[&[f64]],
    max_gap: usize,
    option: &str,
) -> Result<(Vec<Vec<f64>>, Vec<crate::io::gaps::Filled>)> {
    let mut columns: Vec<Vec<f64>> = strain.iter().map(|c| c.to_vec()).collect();
    let names: Vec<String> = match strain.len() {
        1 => vec!["strain".into()],
        p => (0..p).map(|i| format!("strain[{i}]")).collect(),
    };
    let names: Vec<&str> = names.iter().map(|n| n.as_str()).collect();
    if let Some(c) = columns.iter().find(|c| c.len() != time.len()) {
        return Err(Error::Refused(format!(
            "time has {} samples and strain {}; give one time per strain sample",
            time.len(),
            c.len()
        )));
    }
    let filled = crate::io::gaps::fill_values(time, &mut columns, &names, max_gap, option)
        .map_err(Error::Refused)?;
    Ok((columns, filled))
}
