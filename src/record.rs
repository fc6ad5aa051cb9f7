//! Reading and writing the CSV records of the CLI: `time,strain` in,
//! `time,force,force_quasi_static` out. Every problem is reported with its line.

use crate::error::{Error, Result};
use std::io::{BufRead, Write};

/// A uniformly sampled strain record.
#[derive(Clone, Debug, PartialEq)]
pub struct StrainRecord {
    /// Sample times [s].
    pub time: Vec<f64>,
    /// Strain samples [1].
    pub strain: Vec<f64>,
    /// The uniform sampling period [s].
    pub tau: f64,
}

/// Relative tolerance on the spread of time steps.
pub const UNIFORM_STEP_TOLERANCE: f64 = 1e-6;

fn parse_field(source: &str, line: usize, name: &str, text: &str) -> Result<f64> {
    let v: f64 = text.trim().parse().map_err(|_| Error::Data {
        source: source.to_string(),
        line,
        message: format!("{name} value '{}' is not a number", text.trim()),
    })?;
    if !v.is_finite() {
        return Err(Error::Data {
            source: source.to_string(),
            line,
            message: format!("{name} value {v} is not finite; remove or repair the sample"),
        });
    }
    Ok(v)
}

/// Reads `time,strain` with uniform, increasing time steps and finite values.
pub fn read_strain_csv(source: &str, input: impl BufRead) -> Result<StrainRecord> {
    let mut time = Vec::new();
    let mut strain = Vec::new();
    let mut lines = input.lines().enumerate();
    let io = |e: std::io::Error| Error::Io(format!("{source}: {e}"));
    let header = match lines.next() {
        Some((_, l)) => l.map_err(io)?,
        None => {
            return Err(Error::Data {
                source: source.into(),
                line: 1,
                message: "the file is empty; expected the header 'time,strain'".into(),
            });
        }
    };
    let cols: Vec<String> = header
        .trim_start_matches('\u{feff}')
        .split(',')
        .map(|c| c.trim().to_string())
        .collect();
    if cols != ["time", "strain"] {
        return Err(Error::Data {
            source: source.into(),
            line: 1,
            message: format!("header is '{}', expected 'time,strain'", header.trim()),
        });
    }
    for (i, l) in lines {
        let line = i + 1;
        let l = l.map_err(io)?;
        if l.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = l.split(',').collect();
        if fields.len() != 2 {
            return Err(Error::Data {
                source: source.into(),
                line,
                message: format!("expected 2 fields (time,strain), found {}", fields.len()),
            });
        }
        let t = parse_field(source, line, "time", fields[0])?;
        let s = parse_field(source, line, "strain", fields[1])?;
        if let Some(&prev) = time.last() {
            if t <= prev {
                return Err(Error::Data {
                    source: source.into(),
                    line,
                    message: format!("time {t} s does not increase (previous {prev} s)"),
                });
            }
            if time.len() >= 2 {
                let tau0 = time[1] - time[0];
                let step = t - prev;
                // Compare against the nominal grid, so slow drift is caught too.
                let expected = time[0] + tau0 * time.len() as f64;
                if (step - tau0).abs() > UNIFORM_STEP_TOLERANCE * tau0
                    || (t - expected).abs() > 0.5 * tau0
                {
                    return Err(Error::Data {
                        source: source.into(),
                        line,
                        message: format!(
                            "time step {step} s differs from the first step {tau0} s; the \
                             inverter needs uniform sampling (resample the record)"
                        ),
                    });
                }
            }
        }
        time.push(t);
        strain.push(s);
    }
    if time.len() < 2 {
        return Err(Error::Data {
            source: source.into(),
            line: 0,
            message: format!(
                "{} sample(s); at least 2 are needed to know the sampling period",
                time.len()
            ),
        });
    }
    let tau = (time[time.len() - 1] - time[0]) / (time.len() - 1) as f64;
    Ok(StrainRecord { time, strain, tau })
}

/// Writes a CSV with a header and columns of equal length; values in full precision.
pub fn write_csv(out: &mut impl Write, header: &[&str], columns: &[&[f64]]) -> std::io::Result<()> {
    writeln!(out, "{}", header.join(","))?;
    let n = columns.iter().map(|c| c.len()).min().unwrap_or(0);
    let mut line = String::new();
    for j in 0..n {
        line.clear();
        for (i, c) in columns.iter().enumerate() {
            if i > 0 {
                line.push(',');
            }
            // Shortest representation that round-trips exactly.
            line.push_str(&format!("{:?}", c[j]));
        }
        writeln!(out, "{line}")?;
    }
    Ok(())
}

/// Writes a file atomically: into a sibling temporary file, renamed on success, so a
/// failure never leaves a partial output behind.
pub fn write_atomically(
    path: &std::path::Path,
    fill: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<()> {
    let io = |e: std::io::Error| Error::Io(format!("{}: {e}", path.display()));
    let tmp = path.with_file_name(format!(
        ".{}.tmp{}",
        path.file_name().and_then(|n| n.to_str()).unwrap_or("out"),
        std::process::id()
    ));
    let result = (|| {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        fill(&mut w)?;
        w.flush()?;
        w.get_ref().sync_all()?;
        drop(w);
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}
