//! Reading and writing the CSV records of the CLI: `time,strain` in,
//! `time,force,force_quasi_static` out. Every problem is reported with its line.

use crate::units::{Scale, column_scale};
use dynfts_core::error::{Error, Result};
use std::io::{BufRead, Write};

/// A uniformly sampled strain record.
#[derive(Clone, Debug, PartialEq)]
pub struct StrainRecord {
    /// Sample times \[s\].
    pub time: Vec<f64>,
    /// Strain samples \[1\].
    pub strain: Vec<f64>,
    /// The uniform sampling period \[s\].
    pub tau: f64,
}

/// Longest line a CSV record may have \[bytes\]: a record is numbers, so a longer line is a
/// file of another kind (or one without newlines).
pub const MAX_LINE_BYTES: usize = 1 << 20;
/// Most columns a CSV record may have.
pub const MAX_COLUMNS: usize = 4096;

pub use crate::excerpt::excerpt;

/// The header's names joined for a message, bounded.
fn names_excerpt(names: &[String]) -> String {
    let shown: Vec<&str> = names.iter().take(12).map(|s| s.as_str()).collect();
    let more = if names.len() > 12 {
        format!(",... ({} columns)", names.len())
    } else {
        String::new()
    };
    format!("{}{more}", excerpt(&shown.join(",")))
}

/// Reads the next line (without its line break) into `buf`, at most [`MAX_LINE_BYTES`];
/// false at the end of the input.
pub(crate) fn next_line(
    input: &mut impl BufRead,
    buf: &mut Vec<u8>,
    source: &str,
    line: usize,
) -> Result<bool> {
    buf.clear();
    let n = std::io::Read::take(&mut *input, MAX_LINE_BYTES as u64 + 1)
        .read_until(b'\n', buf)
        .map_err(|e| Error::Io(format!("{source}: {e}")))?;
    if n == 0 {
        return Ok(false);
    }
    if buf.last() == Some(&b'\n') {
        buf.pop();
        if buf.last() == Some(&b'\r') {
            buf.pop();
        }
    } else if n > MAX_LINE_BYTES {
        return Err(Error::Data {
            source: source.to_string(),
            line,
            message: format!(
                "the line is longer than {} MiB; a record's lines are rows of numbers (is \
                 this a CSV file with line breaks?)",
                MAX_LINE_BYTES >> 20
            ),
        });
    }
    Ok(true)
}

/// Relative tolerance on the spread of time steps.
pub const UNIFORM_STEP_TOLERANCE: f64 = 1e-6;

fn parse_field(source: &str, line: usize, name: &str, text: &str) -> Result<f64> {
    let v: f64 = text.trim().parse().map_err(|_| Error::Data {
        source: source.to_string(),
        line,
        message: format!(
            "{} value '{}' is not a number",
            excerpt(name),
            excerpt(text.trim())
        ),
    })?;
    if !v.is_finite() {
        return Err(Error::Data {
            source: source.to_string(),
            line,
            // Deleting the row would leave a hole in the time steps, which is refused too.
            message: format!(
                "{name} value {v} is not finite; keep the row (the time steps must stay \
                 uniform) and give it a value, such as the mean of its neighbours, or let \
                 --fill-gaps interpolate it"
            ),
        });
    }
    Ok(v)
}

/// A field that is a missing sample: empty, or a non-finite number.
fn is_gap(text: &str) -> bool {
    let t = text.trim();
    t.is_empty() || t.parse::<f64>().is_ok_and(|v| !v.is_finite())
}

/// The separator of a header line: the most frequent of `,` `;` and tab outside quotes
/// (`,` when none or tied).
pub(crate) fn sniff_separator(header: &str) -> char {
    let mut counts = [(',', 0usize), (';', 0), ('\t', 0)];
    let mut quoted = false;
    for ch in header.chars() {
        if ch == '"' {
            quoted = !quoted;
        } else if !quoted && let Some(c) = counts.iter_mut().find(|(s, _)| *s == ch) {
            c.1 += 1;
        }
    }
    counts
        .iter()
        .fold((',', 0), |best, c| if c.1 > best.1 { *c } else { best })
        .0
}

fn separator_name(sep: char) -> &'static str {
    match sep {
        ';' => "';'",
        '\t' => "tabs",
        _ => "','",
    }
}

/// The fields of a line, trimmed, with surrounding double or single quotes removed.
pub(crate) fn split_fields(line: &str, sep: char) -> Vec<String> {
    let mut out = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    for ch in line.chars() {
        match ch {
            '"' => quoted = !quoted,
            c if c == sep && !quoted => out.push(std::mem::take(&mut field)),
            c => field.push(c),
        }
    }
    out.push(field);
    out.into_iter()
        .map(|f| {
            let f = f.trim();
            let f = f
                .strip_prefix('\'')
                .and_then(|g| g.strip_suffix('\''))
                .unwrap_or(f);
            f.trim().to_string()
        })
        .collect()
}

/// A header field as a column name and its unit: `time [s]`, `Strain (-)` or `force`.
pub(crate) fn name_and_unit(field: String) -> (String, Option<String>) {
    for (open, close) in [('[', ']'), ('(', ')')] {
        if let Some(body) = field.strip_suffix(close)
            && let Some(i) = body.rfind(open)
        {
            // `strain[2]`, digits right after the name, is an FMI-style index, not a unit.
            let index = open == '['
                && !body[..i].ends_with(char::is_whitespace)
                && !body[i + 1..].is_empty()
                && body[i + 1..].chars().all(|c| c.is_ascii_digit());
            let name = body[..i].trim();
            if !name.is_empty() && !index {
                return (name.to_string(), Some(body[i + 1..].trim().to_string()));
            }
        }
    }
    (field, None)
}

/// The digits after the point of a number as printed, which set its resolution
/// 10^-digits; None for exponent forms, and for values without a fractional part (a zero,
/// an integer), which say nothing of the resolution.
fn printed_decimals(text: &str) -> Option<i32> {
    if text.contains(['e', 'E']) {
        return None;
    }
    let decimals = text.split_once('.').map_or(0, |(_, d)| d.len());
    (decimals > 0).then_some(decimals as i32)
}

/// The header line: column names (quotes and units removed), the separator, the factor
/// that turns the time column's unit into seconds, and each column's [`Scale`] to SI.
fn parse_header(
    line: &str,
    expected: Option<&[&str]>,
) -> std::result::Result<(Vec<String>, char, f64, Vec<Scale>), String> {
    let header = line.trim_start_matches('\u{feff}');
    let sep = sniff_separator(header);
    let fields = header.matches(sep).count() + 1;
    if fields > MAX_COLUMNS {
        return Err(format!(
            "the header has {fields} columns, more than the {MAX_COLUMNS} a record may have"
        ));
    }
    let (header, units): (Vec<String>, Vec<Option<String>>) = split_fields(header, sep)
        .into_iter()
        .map(name_and_unit)
        .unzip();
    if let Some(expected) = expected
        && header != expected
    {
        {
            return Err(format!(
                "header is '{}', expected '{}'",
                names_excerpt(&header),
                expected.join(",")
            ));
        }
    }
    if !header
        .first()
        .is_some_and(|h| h.eq_ignore_ascii_case("time"))
    {
        return Err(format!(
            "header is '{}' (columns separated by {}), but the first column must be \
             'time' (any case, with an optional unit: time [s], Time (ms))",
            names_excerpt(&header),
            separator_name(sep)
        ));
    }
    let mut seen = std::collections::HashSet::with_capacity(header.len());
    if let Some(dup) = header.iter().find(|h| !seen.insert(h.as_str())) {
        return Err(format!("column '{}' appears twice", excerpt(dup)));
    }
    if let Some(i) = header.iter().position(|h| h.is_empty()) {
        return Err(format!(
            "column {} of the header has no name (a trailing or doubled {}?)",
            i + 1,
            separator_name(sep)
        ));
    }
    let time_scale = match units[0].as_deref().map(str::to_ascii_lowercase).as_deref() {
        None | Some("s") | Some("sec") => 1.0,
        Some("ms") => 1e-3,
        Some("us") | Some("µs") => 1e-6,
        Some(other) => {
            return Err(format!(
                "time unit '{}' is not understood; give the time in s, ms or us",
                excerpt(other)
            ));
        }
    };
    let scales = header
        .iter()
        .zip(&units)
        .enumerate()
        .map(|(c, (name, unit))| match c {
            0 => Ok(Scale::One),
            _ => column_scale(name, unit.as_deref()),
        })
        .collect::<std::result::Result<Vec<Scale>, String>>()?;
    Ok((header, sep, time_scale, scales))
}

/// A numeric CSV: a header of column names, then columns of finite values.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// Column names from the header line.
    pub header: Vec<String>,
    /// One vector per column.
    pub columns: Vec<Vec<f64>>,
    /// The resolution the times are printed to \[s\] (10^-decimals; 0 when not plain
    /// decimals), so that rounding is not mistaken for non-uniform sampling.
    pub time_quantum: f64,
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
    read_table_inner(source, input, expected, booleans, false, None)
}

/// Reads a table; with `wanted`, only the time and the columns so named (exactly or in
/// any case) are parsed, and the others stay empty: a record's other channels are ignored,
/// whatever they hold, and cost no parsing.
fn read_table_inner(
    source: &str,
    input: impl BufRead,
    expected: Option<&[&str]>,
    booleans: &[&str],
    gaps: bool,
    wanted: Option<&[&str]>,
) -> Result<Table> {
    let data = |line: usize, message: String| Error::Data {
        source: source.to_string(),
        line,
        message,
    };
    let mut input = input;
    let mut buf = Vec::new();
    let text = |buf: &[u8], line: usize| {
        std::str::from_utf8(buf)
            .map(|s| s.to_string())
            .map_err(|_| data(line, "the line is not UTF-8 text".into()))
    };
    if !next_line(&mut input, &mut buf, source, 1)? {
        return Err(data(1, "the file is empty; expected a header line".into()));
    }
    let header = text(&buf, 1)?;
    let (header, sep, time_scale, scales) =
        parse_header(&header, expected).map_err(|m| data(1, m))?;
    let mut columns = vec![Vec::new(); header.len()];
    let is_boolean: Vec<bool> = header
        .iter()
        .map(|h| booleans.contains(&h.as_str()))
        .collect();
    let keep: Vec<bool> = header
        .iter()
        .enumerate()
        .map(|(c, h)| {
            c == 0 || wanted.is_none_or(|w| w.iter().any(|n| h == n || h.eq_ignore_ascii_case(n)))
        })
        .collect();
    // The finest resolution any time is printed to, as its most decimals (a fixed-format
    // writer prints all alike; a shortest-form one prints exact values, many decimals).
    let mut time_decimals: Option<i32> = None;
    let mut line = 1;
    loop {
        line += 1;
        if !next_line(&mut input, &mut buf, source, line)? {
            break;
        }
        let l = std::str::from_utf8(&buf)
            .map_err(|_| data(line, "the line is not UTF-8 text".into()))?;
        if l.trim().is_empty() {
            continue;
        }
        // Plain numbers (no quotes) split in place; quoted fields take the full reader.
        let quoted = l.contains(['"', '\'']).then(|| split_fields(l, sep));
        let found = match &quoted {
            Some(q) => q.len(),
            None => l.bytes().filter(|b| *b == sep as u8).count() + 1,
        };
        if found != header.len() {
            return Err(data(
                line,
                format!(
                    "expected {} fields ({}), found {}",
                    header.len(),
                    names_excerpt(&header),
                    found
                ),
            ));
        }
        let mut store = |c: usize, text: &str| -> Result<()> {
            let name = &header[c];
            let v = if is_boolean[c] && text.eq_ignore_ascii_case("true") {
                1.0
            } else if is_boolean[c] && text.eq_ignore_ascii_case("false") {
                0.0
            } else if gaps && c > 0 && is_gap(text) {
                f64::NAN
            } else {
                let v = parse_field(source, line, name, text)?;
                if c == 0 {
                    v * time_scale
                } else {
                    scales[c].apply(v)
                }
            };
            if c == 0 {
                if let Some(d) = printed_decimals(text) {
                    time_decimals = Some(time_decimals.map_or(d, |m| m.max(d)));
                }
                if let Some(&prev) = columns[0].last()
                    && v <= prev
                {
                    return Err(data(
                        line,
                        format!("time {v} s does not increase (previous {prev} s)"),
                    ));
                }
            }
            columns[c].push(v);
            Ok(())
        };
        match &quoted {
            Some(fields) => {
                for (c, text) in fields.iter().enumerate().filter(|(c, _)| keep[*c]) {
                    store(c, text)?;
                }
            }
            None => {
                for (c, text) in l.split(sep).enumerate().filter(|(c, _)| keep[*c]) {
                    store(c, text.trim())?;
                }
            }
        }
    }
    Ok(Table {
        header,
        columns,
        time_quantum: time_decimals.map_or(0.0, |d| 10f64.powi(-d) * time_scale),
    })
}

/// Why a time column is not uniformly sampled: the sample at fault (none when the record
/// is too short) and what is wrong with it.
#[derive(Clone, Debug, PartialEq)]
pub struct Irregular {
    /// The index of the sample whose step is off.
    pub index: Option<usize>,
    /// What is wrong, in a sentence.
    pub message: String,
    /// The samples missing there, when the step is a whole number of periods.
    pub missing: Option<usize>,
}

/// The sampling period \[s\] of `time`, when it is uniform. Steps may differ by the times'
/// resolution: `quantum` as printed \[s\], or float32's spacing when every time is a float32
/// (as loggers that record in single precision write them).
pub fn sampling_period(time: &[f64], quantum: f64) -> std::result::Result<f64, Irregular> {
    let largest = time.iter().fold(0.0f64, |m, t| m.max(t.abs()));
    let single = time.iter().all(|t| (*t as f32) as f64 == *t);
    let quantum = if single {
        // The spacing of float32 numbers near the largest time.
        quantum.max(largest * f32::EPSILON as f64)
    } else {
        quantum
    };
    if time.len() < 2 {
        return Err(Irregular {
            index: None,
            message: format!(
                "{} sample(s); at least 2 are needed to know the sampling period",
                time.len()
            ),
            missing: None,
        });
    }
    let tau0 = time[1] - time[0];
    let mean = (time[time.len() - 1] - time[0]) / (time.len() - 1) as f64;
    for j in 2..time.len() {
        let step = time[j] - time[j - 1];
        // Against the first step and against the mean grid, so drift is caught too.
        let expected = time[0] + mean * j as f64;
        if (step - tau0).abs() > UNIFORM_STEP_TOLERANCE * tau0 + 2.0 * quantum
            || (time[j] - expected).abs() > 0.5 * tau0 + quantum
        {
            let periods = (step / tau0).round();
            let whole = periods >= 2.0 && (step - periods * tau0).abs() <= 0.01 * tau0;
            let message = if whole {
                format!(
                    "time step {step} s is {periods} sampling periods ({tau0} s): {} \
                     sample(s) are missing before t = {} s; put them back (interpolated) \
                     or cut the record there",
                    periods - 1.0,
                    time[j]
                )
            } else {
                format!(
                    "time step {step} s differs from the first step {tau0} s; the inverter \
                     needs uniform sampling (resample the record)"
                )
            };
            return Err(Irregular {
                index: Some(j),
                message,
                missing: whole.then_some(periods as usize - 1),
            });
        }
    }
    Ok((time[time.len() - 1] - time[0]) / (time.len() - 1) as f64)
}

/// [`sampling_period`] of a CSV's time column, its problem reported with its line.
fn uniform_period(source: &str, time: &[f64], quantum: f64) -> Result<f64> {
    sampling_period(time, quantum).map_err(|e| Error::Data {
        source: source.into(),
        line: e.index.map_or(0, |j| j + 2),
        message: match e.missing {
            Some(k) => e.message.replace(
                "put them back (interpolated)",
                &format!("put them back (--fill-gaps {k} interpolates them)"),
            ),
            None => e.message,
        },
    })
}

/// Sampling periods from this one up \[s\] (20 Hz and slower) are implausible for a record
/// of a vibrating beam: the time column is most likely in milliseconds.
pub const SLOW_SAMPLING: f64 = 0.05;

/// A warning when the record's sampling period `tau` \[s\] suggests the time column is not
/// in seconds (a unit-less column of milliseconds is read as seconds).
pub fn time_unit_warning(tau: f64) -> Option<String> {
    (tau >= SLOW_SAMPLING).then(|| {
        format!(
            "the time column steps by {tau} s ({:.3} Hz sampling): if it is in milliseconds, \
             write `time [ms]` in the header",
            1.0 / tau
        )
    })
}

/// Reads `time,strain` (other columns, such as a rig's `force`, are ignored) with
/// uniform, increasing time steps and finite values.
pub fn read_strain_csv(source: &str, input: impl BufRead) -> Result<StrainRecord> {
    read_strain_csv_at(source, input, None)
}

/// [`read_strain_csv`]; with `sample_rate` \[Hz\] the timestamps are replaced by the first one
/// plus j / sample_rate (see [`read_named_columns_at`]).
pub fn read_strain_csv_at(
    source: &str,
    input: impl BufRead,
    sample_rate: Option<f64>,
) -> Result<StrainRecord> {
    let (time, mut columns, tau) = read_named_columns_at(source, input, &["strain"], sample_rate)?;
    let strain = columns.pop().unwrap_or_default();
    Ok(StrainRecord { time, strain, tau })
}

/// Reads a uniformly sampled CSV whose first column is `time` and which holds (at least)
/// the columns `names`, in any order; other columns are ignored. Returns the time, the
/// named columns in the order asked, and the sampling period \[s\].
pub fn read_named_columns(
    source: &str,
    input: impl BufRead,
    names: &[&str],
) -> Result<(Vec<f64>, Vec<Vec<f64>>, f64)> {
    read_named_columns_at(source, input, names, None)
}

/// [`read_named_columns`]; with `sample_rate` \[Hz\] the record is taken as sampled at that
/// rate whatever its timestamps say (jittered or coarse ones): the times become the first
/// one plus j / sample_rate, and only their order is checked.
pub fn read_named_columns_at(
    source: &str,
    input: impl BufRead,
    names: &[&str],
    sample_rate: Option<f64>,
) -> Result<(Vec<f64>, Vec<Vec<f64>>, f64)> {
    let reading = Reading {
        sample_rate,
        fill_gaps: 0,
    };
    let c = read_named_columns_with(source, input, names, &reading)?;
    Ok((c.time, c.columns, c.tau))
}

/// How a record is read: its sampling rate, and the gaps that may be filled.
#[derive(Clone, Copy, Debug, Default)]
pub struct Reading {
    /// The sampling rate \[Hz\] that replaces the timestamps, if given.
    pub sample_rate: Option<f64>,
    /// The longest gap filled by linear interpolation \[samples\]: missing rows, empty or
    /// non-finite samples. 0 refuses every gap.
    pub fill_gaps: usize,
}

/// A record's columns as read.
#[derive(Clone, Debug, PartialEq)]
pub struct Columns {
    /// Sample times \[s\].
    pub time: Vec<f64>,
    /// The named columns, in the order asked, in SI units.
    pub columns: Vec<Vec<f64>>,
    /// The uniform sampling period \[s\].
    pub tau: f64,
    /// The gaps filled.
    pub filled: Vec<crate::gaps::Filled>,
}

/// [`read_named_columns_at`] with the gaps of [`Reading::fill_gaps`] filled and reported.
///
/// ```
/// use dynfts_io::record::{Reading, read_named_columns_with};
/// // Tab-separated, time in ms, strain in micro-strain, one row missing at 1.5 ms.
/// let csv = "Time (ms)\tstrain [µε]\n0\t10\n0.5\t20\n1.0\t30\n2.0\t50\n";
/// let reading = Reading { sample_rate: None, fill_gaps: 1 };
/// let r = read_named_columns_with("rig.csv", csv.as_bytes(), &["strain"], &reading)?;
/// assert_eq!(r.tau, 0.5e-3);
/// assert_eq!(r.time.len(), 5);
/// assert!((r.columns[0][3] - 40e-6).abs() < 1e-18); // the filled sample
/// assert_eq!(r.filled[0].describe(), "1 missing row(s) at t = 0.0015 s");
/// // Without fill_gaps, the hole is refused with its repair.
/// let e = read_named_columns_with("rig.csv", csv.as_bytes(), &["strain"], &Reading::default())
///     .unwrap_err()
///     .to_string();
/// assert!(e.contains("1 sample(s) are missing") && e.contains("--fill-gaps 1"), "{e}");
/// # Ok::<(), dynfts_core::error::Error>(())
/// ```
pub fn read_named_columns_with(
    source: &str,
    input: impl BufRead,
    names: &[&str],
    reading: &Reading,
) -> Result<Columns> {
    let sample_rate = reading.sample_rate;
    let table = read_table_inner(source, input, None, &[], reading.fill_gaps > 0, Some(names))?;
    let mut picked = Vec::with_capacity(names.len());
    for name in names {
        let i = table
            .header
            .iter()
            .position(|h| h == name)
            .or_else(|| {
                table
                    .header
                    .iter()
                    .position(|h| h.eq_ignore_ascii_case(name))
            })
            .ok_or_else(|| Error::Data {
                source: source.into(),
                line: 1,
                message: format!(
                    "no column '{name}' in the header '{}'; the record needs time,{}",
                    names_excerpt(&table.header),
                    names.join(",")
                ),
            })?;
        picked.push(table.columns[i].clone());
    }
    let mut time = table.columns.into_iter().next().unwrap_or_default();
    let mut filled = Vec::new();
    if reading.fill_gaps > 0 {
        if sample_rate.is_none() {
            filled = crate::gaps::fill_rows(&mut time, &mut picked, reading.fill_gaps);
        }
        let more =
            crate::gaps::fill_values(&time, &mut picked, names, reading.fill_gaps, "--fill-gaps")
                .map_err(|message| Error::Data {
                source: source.into(),
                line: 0,
                message,
            })?;
        filled.extend(more);
    }
    let tau = match sample_rate {
        None => uniform_period(source, &time, table.time_quantum)?,
        Some(rate) => {
            let rate = dynfts_core::validate::Bound::POSITIVE.check("--sample-rate", rate, "Hz")?;
            if time.len() < 2 {
                uniform_period(source, &time, 0.0)?;
            }
            let t0 = time[0];
            for (j, t) in time.iter_mut().enumerate() {
                *t = t0 + j as f64 / rate;
            }
            1.0 / rate
        }
    };
    Ok(Columns {
        time,
        columns: picked,
        tau,
        filled,
    })
}

/// Appends `v` exactly as `format!("{v:?}")` writes it (the shortest digits that read
/// back to `v`, decimal from 1e-4 to 1e16, else exponential), several times faster: the
/// digits from Ryu (shortest and closest, as the standard library's), laid out here.
///
/// ```
/// let mut line = Vec::new();
/// for v in [0.1, -2.5e-7, 1e16, 123456.789, f64::MIN_POSITIVE, 0.0] {
///     line.clear();
///     dynfts_io::record::push_f64(&mut line, v);
///     assert_eq!(String::from_utf8(line.clone()).unwrap(), format!("{v:?}"));
/// }
/// ```
pub fn push_f64(line: &mut Vec<u8>, v: f64) {
    // Where two shortest forms are equally near (an exact tie, only for values of few
    // significant binary digits), Ryu rounds to even and the standard library up: those
    // take the standard library's path.
    if !v.is_finite() || tie_possible(v) {
        use std::io::Write as _;
        let _ = write!(line, "{v:?}");
        return;
    }
    if v == 0.0 {
        line.extend_from_slice(if v.is_sign_negative() {
            b"-0.0"
        } else {
            b"0.0"
        });
        return;
    }
    let mut buffer = ryu::Buffer::new();
    let shortest = buffer.format_finite(v).as_bytes();
    // Ryu lays out as the standard library does but in [1e-5, 1e-4), which it writes in
    // decimal and the standard library in exponential form.
    let abs = v.abs();
    if !(1e-5..1e-4).contains(&abs) {
        line.extend_from_slice(shortest);
        return;
    }
    // Ryu's text as digits d1..dn and the point's position: v = 0.d1..dn x 10^point.
    let mut digits = [0u8; 24];
    let (mut n, mut int_len, mut exponent, mut negative_exponent) = (0, None, 0i32, false);
    let mut in_exponent = false;
    for &c in shortest {
        match c {
            b'0'..=b'9' if in_exponent => exponent = 10 * exponent + (c - b'0') as i32,
            b'0'..=b'9' => {
                digits[n] = c;
                n += 1;
            }
            b'.' => int_len = Some(n),
            b'e' => {
                in_exponent = true;
                int_len = int_len.or(Some(n));
            }
            b'-' if in_exponent => negative_exponent = true,
            _ => {}
        }
    }
    if negative_exponent {
        exponent = -exponent;
    }
    let int_len = int_len.unwrap_or(n) as i32;
    let lead = digits[..n].iter().take_while(|b| **b == b'0').count();
    let point = int_len - lead as i32 + exponent;
    let mut d = &digits[lead..n];
    while let [rest @ .., b'0'] = d {
        d = rest;
    }
    if v < 0.0 {
        line.push(b'-');
    }
    if !(1e-4..1e16).contains(&abs) {
        line.push(d[0]);
        if d.len() > 1 {
            line.push(b'.');
            line.extend_from_slice(&d[1..]);
        }
        line.push(b'e');
        line.extend_from_slice(itoa_small(point - 1, &mut [0u8; 12]));
    } else if point <= 0 {
        line.extend_from_slice(b"0.");
        line.extend(std::iter::repeat_n(b'0', (-point) as usize));
        line.extend_from_slice(d);
    } else if (point as usize) < d.len() {
        line.extend_from_slice(&d[..point as usize]);
        line.push(b'.');
        line.extend_from_slice(&d[point as usize..]);
    } else {
        line.extend_from_slice(d);
        line.extend(std::iter::repeat_n(b'0', point as usize - d.len()));
        line.extend_from_slice(b".0");
    }
}

/// Whether `v`'s exact decimal expansion is short enough (at most about 19 significant
/// digits) for two shortest forms to be equally near it.
fn tie_possible(v: f64) -> bool {
    let bits = v.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1u64 << 52) - 1);
    let (m, e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1u64 << 52), biased - 1075)
    };
    if m == 0 {
        return false;
    }
    let zeros = m.trailing_zeros() as i32;
    let (m, e) = (m >> zeros, e + zeros);
    // Decimal digits of m, less one (an integer logarithm, no libm).
    let digits = m.ilog10() as i32;
    if e >= 0 {
        // An integer: ties need more digits than the shortest form's 15-17.
        3 * e + 10 * digits >= 140
    } else {
        // m 2^e = m 5^-e / 10^-e: as many significant digits as m 5^-e (log10 5 > 0.69).
        10 * digits + 7 * (-e) <= 200
    }
}

/// `v` in decimal, in `buf`.
fn itoa_small(v: i32, buf: &mut [u8; 12]) -> &[u8] {
    let mut i = buf.len();
    let mut x = v.unsigned_abs();
    loop {
        i -= 1;
        buf[i] = b'0' + (x % 10) as u8;
        x /= 10;
        if x == 0 {
            break;
        }
    }
    if v < 0 {
        i -= 1;
        buf[i] = b'-';
    }
    &buf[i..]
}

/// Writes a CSV with a header and columns of equal length; values in full precision.
pub fn write_csv(out: &mut impl Write, header: &[&str], columns: &[&[f64]]) -> std::io::Result<()> {
    writeln!(out, "{}", header.join(","))?;
    let n = columns.iter().map(|c| c.len()).min().unwrap_or(0);
    // Formatting is most of the cost: long records are formatted in blocks of rows on
    // every core, each block into its own buffer, and written in order (the same bytes).
    // One round of blocks at a time, so the buffers stay small however long the record.
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get().min(8));
    if n < PARALLEL_ROWS || threads == 1 {
        return out.write_all(&format_rows(columns, 0..n));
    }
    for round in (0..n).step_by(threads * BLOCK_ROWS) {
        let texts: Vec<Vec<u8>> = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..threads)
                .map(|k| {
                    let start = (round + k * BLOCK_ROWS).min(n);
                    let rows = start..(start + BLOCK_ROWS).min(n);
                    scope.spawn(move || format_rows(columns, rows))
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("formatting numbers does not panic"))
                .collect()
        });
        for text in texts {
            out.write_all(&text)?;
        }
    }
    Ok(())
}

/// Rows a thread of [`write_csv`] formats at a time (about 2 MB of text for 3 columns).
const BLOCK_ROWS: usize = 1 << 15;

/// Rows from which [`write_csv`] formats on several threads.
const PARALLEL_ROWS: usize = 1 << 16;

/// The CSV text of `rows` of `columns`, one line each.
fn format_rows(columns: &[&[f64]], rows: std::ops::Range<usize>) -> Vec<u8> {
    // About 24 bytes a number.
    let mut text = Vec::with_capacity(rows.len() * columns.len() * 24);
    for j in rows {
        for (i, c) in columns.iter().enumerate() {
            if i > 0 {
                text.push(b',');
            }
            push_f64(&mut text, c[j]);
        }
        text.push(b'\n');
    }
    text
}

/// Writes a whole file under the output policy ([`super::output`]): into a sibling
/// temporary file renamed on success, through symbolic links, directly into devices, so a
/// failure never leaves a partial output behind.
pub fn write_atomically(
    path: &std::path::Path,
    fill: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<()> {
    super::output::write_with(path, fill)
}

#[cfg(test)]
mod push_f64_tests {
    use super::push_f64;

    fn check(v: f64) {
        let mut line = Vec::new();
        push_f64(&mut line, v);
        assert_eq!(
            String::from_utf8(line).unwrap(),
            format!("{v:?}"),
            "bits {:#x}",
            v.to_bits()
        );
    }

    #[test]
    fn writes_exactly_what_debug_writes() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.5,
            1e-4,
            9.999999999999999e-5,
            1e-5,
            1e16,
            9999999999999998.0,
            1e15,
            123456.789,
            1e-300,
            5e-324,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0005,
            2.0e-7,
            1e21,
            1e22,
            100.0,
        ] {
            check(v);
        }
        for k in -320..=308 {
            for m in [1.0, 1.5, 9.99, 2.5, 7.0] {
                check(m * 10f64.powi(k));
                check(-m * 10f64.powi(k));
            }
        }
        // Dyadic values (short exact decimals, where ties live), sample times, big integers.
        for k in 0..20_000u64 {
            for n in [1, 2, 3, 7, 20] {
                check(k as f64 / (1u64 << n) as f64 + 1e15);
                check(k as f64 / (1u64 << n) as f64);
            }
            check(k as f64 * 0.0005);
            check((k << 40) as f64 * 3.0);
        }
        // Random bit patterns (every exponent) and random decimals of a few digits.
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..1_000_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            check(f64::from_bits(x));
            check((x % 100_000) as f64 * 10f64.powi((x >> 40) as i32 % 30 - 15));
        }
    }
}

#[cfg(test)]
mod named_columns_tests {
    use super::*;

    #[test]
    fn the_other_channels_are_ignored_whatever_they_hold_and_the_named_ones_are_checked() {
        // A DAQ file with a text channel and a NaN in a channel nobody asked for.
        let csv = "time,strain,comment,spare\n0,1e-6,start,NaN\n0.5,2e-6,x,1\n1.0,3e-6,,2\n";
        let r =
            read_named_columns_with("daq.csv", csv.as_bytes(), &["strain"], &Reading::default())
                .unwrap();
        assert_eq!(r.columns, vec![vec![1e-6, 2e-6, 3e-6]]);
        assert_eq!(r.tau, 0.5);
        // The column asked for is still checked, by line and name.
        let bad = csv.replace("2e-6", "two");
        let e =
            read_named_columns_with("daq.csv", bad.as_bytes(), &["strain"], &Reading::default())
                .unwrap_err()
                .to_string();
        assert!(
            e.contains("line 3") && e.contains("strain") && e.contains("'two'"),
            "{e}"
        );
        // So are the field count of every row and the time.
        let short = csv.replace("0.5,2e-6,x,1", "0.5,2e-6,x");
        let e = read_named_columns_with(
            "daq.csv",
            short.as_bytes(),
            &["strain"],
            &Reading::default(),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("expected 4 fields"), "{e}");
    }
}
