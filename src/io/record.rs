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

/// A numeric CSV: a header of column names, then columns of finite values.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// Column names from the header line.
    pub header: Vec<String>,
    /// One vector per column.
    pub columns: Vec<Vec<f64>>,
}

/// Reads a numeric CSV whose first column is `time`, strictly increasing; every value
/// must be a finite number. With `expected`, the header must be exactly that. Problems
/// are reported with their line.
pub fn read_table(source: &str, input: impl BufRead, expected: Option<&[&str]>) -> Result<Table> {
    read_table_with_booleans(source, input, expected, &[])
}

/// [`read_table`], with the columns named in `booleans` also taking `true` and `false`
/// (any case; read as 1 and 0).
pub fn read_table_with_booleans(
    source: &str,
    input: impl BufRead,
    expected: Option<&[&str]>,
    booleans: &[&str],
) -> Result<Table> {
    let data = |line: usize, message: String| Error::Data {
        source: source.to_string(),
        line,
        message,
    };
    let mut lines = input.lines().enumerate();
    let io = |e: std::io::Error| Error::Io(format!("{source}: {e}"));
    let header = match lines.next() {
        Some((_, l)) => l.map_err(io)?,
        None => return Err(data(1, "the file is empty; expected a header line".into())),
    };
    let header: Vec<String> = header
        .trim_start_matches('\u{feff}')
        .split(',')
        .map(|c| c.trim().to_string())
        .collect();
    if let Some(expected) = expected
        && header != expected
    {
        {
            return Err(data(
                1,
                format!(
                    "header is '{}', expected '{}'",
                    header.join(","),
                    expected.join(",")
                ),
            ));
        }
    }
    if header.first().map(String::as_str) != Some("time") {
        return Err(data(
            1,
            format!(
                "header is '{}', but the first column must be 'time'",
                header.join(",")
            ),
        ));
    }
    if let Some(dup) = header
        .iter()
        .enumerate()
        .find(|(i, h)| header[..*i].contains(h))
    {
        return Err(data(1, format!("column '{}' appears twice", dup.1)));
    }
    let mut columns = vec![Vec::new(); header.len()];
    for (i, l) in lines {
        let line = i + 1;
        let l = l.map_err(io)?;
        if l.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = l.split(',').collect();
        if fields.len() != header.len() {
            return Err(data(
                line,
                format!(
                    "expected {} fields ({}), found {}",
                    header.len(),
                    header.join(","),
                    fields.len()
                ),
            ));
        }
        for (c, (name, text)) in header.iter().zip(&fields).enumerate() {
            let word = text.trim();
            let v = if booleans.contains(&name.as_str()) && word.eq_ignore_ascii_case("true") {
                1.0
            } else if booleans.contains(&name.as_str()) && word.eq_ignore_ascii_case("false") {
                0.0
            } else {
                parse_field(source, line, name, text)?
            };
            if c == 0
                && let Some(&prev) = columns[0].last()
                && v <= prev
            {
                return Err(data(
                    line,
                    format!("time {v} s does not increase (previous {prev} s)"),
                ));
            }
            columns[c].push(v);
        }
    }
    Ok(Table { header, columns })
}

/// Checks that `time` is uniformly sampled; returns the sampling period [s].
fn uniform_period(source: &str, time: &[f64]) -> Result<f64> {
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
    let tau0 = time[1] - time[0];
    for j in 2..time.len() {
        let step = time[j] - time[j - 1];
        // Against the first step and against the nominal grid, so drift is caught too.
        let expected = time[0] + tau0 * j as f64;
        if (step - tau0).abs() > UNIFORM_STEP_TOLERANCE * tau0
            || (time[j] - expected).abs() > 0.5 * tau0
        {
            return Err(Error::Data {
                source: source.into(),
                line: j + 2,
                message: format!(
                    "time step {step} s differs from the first step {tau0} s; the inverter \
                     needs uniform sampling (resample the record)"
                ),
            });
        }
    }
    Ok((time[time.len() - 1] - time[0]) / (time.len() - 1) as f64)
}

/// Reads `time,strain` (other columns, such as a rig's `force`, are ignored) with
/// uniform, increasing time steps and finite values.
pub fn read_strain_csv(source: &str, input: impl BufRead) -> Result<StrainRecord> {
    let (time, mut columns, tau) = read_named_columns(source, input, &["strain"])?;
    let strain = columns.pop().unwrap_or_default();
    Ok(StrainRecord { time, strain, tau })
}

/// Reads a uniformly sampled CSV whose first column is `time` and which holds (at least)
/// the columns `names`, in any order; other columns are ignored. Returns the time, the
/// named columns in the order asked, and the sampling period [s].
pub fn read_named_columns(
    source: &str,
    input: impl BufRead,
    names: &[&str],
) -> Result<(Vec<f64>, Vec<Vec<f64>>, f64)> {
    let table = read_table(source, input, None)?;
    let mut picked = Vec::with_capacity(names.len());
    for name in names {
        let i = table
            .header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| Error::Data {
                source: source.into(),
                line: 1,
                message: format!(
                    "no column '{name}' in the header '{}'; the record needs time,{}",
                    table.header.join(","),
                    names.join(",")
                ),
            })?;
        picked.push(table.columns[i].clone());
    }
    let time = table.columns.into_iter().next().unwrap_or_default();
    let tau = uniform_period(source, &time)?;
    Ok((time, picked, tau))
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
