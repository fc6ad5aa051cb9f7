//! The static moment calibration file: one row per static load case, the known tip
//! moment and every gauge's strain under it (each a mean over the hold).
//!
//! ```text
//! moment [N m],strain_1,strain_2
//! 0,1.2e-6,-0.4e-6
//! 0.0981,3.51e-5,-1.97e-5
//! 0.1962,6.90e-5,-3.95e-5
//! ```
//!
//! The moment column is `moment` (N m unless its unit says N mm or kN m); the strains are
//! `strain` for one gauge, else `strain_1..strain_p` or `strain[1]..strain[p]`, in the
//! hammer record's gauge order, with the record's strain units. Other columns are ignored.
//! A positive moment turns the tip as a positive tip force does.

use crate::excerpt::excerpt;
use crate::record::{name_and_unit, next_line, sniff_separator, split_fields};
use crate::units::{Scale, column_scale};
use dynfts_core::error::{Error, Result};
use std::io::BufRead;

/// Most rows of a calibration file.
pub const MAX_ROWS: usize = 100_000;

/// The calibration as read: the moments [N m] and each gauge's strain \[1\], one value
/// per row.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticMoments {
    /// The moments [N m].
    pub moment: Vec<f64>,
    /// Each gauge's strain \[1\].
    pub strain: Vec<Vec<f64>>,
}

/// Reads a calibration of `gauges` gauges from `input` (named `source` in messages).
pub fn read_static_moments(
    source: &str,
    mut input: impl BufRead,
    gauges: usize,
) -> Result<StaticMoments> {
    let data = |line: usize, message: String| Error::Data {
        source: source.to_string(),
        line,
        message,
    };
    let mut buf = Vec::new();
    if !next_line(&mut input, &mut buf, source, 1)? {
        return Err(data(
            1,
            "the file is empty; it needs a header (moment,strain_1,..) and rows".into(),
        ));
    }
    let header = String::from_utf8_lossy(&buf)
        .trim_start_matches('\u{feff}')
        .to_string();
    let sep = sniff_separator(&header);
    let (names, units): (Vec<String>, Vec<Option<String>>) = split_fields(&header, sep)
        .into_iter()
        .map(name_and_unit)
        .unzip();
    let find = |want: &str| names.iter().position(|n| n.eq_ignore_ascii_case(want));
    let mut spellings: Vec<Vec<String>> = Vec::new();
    if gauges == 1 {
        spellings.push(vec!["strain".into()]);
    }
    spellings.push((1..=gauges).map(|i| format!("strain_{i}")).collect());
    spellings.push((1..=gauges).map(|i| format!("strain[{i}]")).collect());
    let strain_columns: Option<Vec<usize>> = spellings
        .iter()
        .find_map(|cols| cols.iter().map(|c| find(c)).collect::<Option<Vec<usize>>>());
    let (Some(moment_column), Some(strain_columns)) = (find("moment"), strain_columns) else {
        return Err(data(
            1,
            format!(
                "header is '{}'; a moment calibration of {gauges} gauge(s) has the columns \
                 moment and {}",
                excerpt(&names.join(",")),
                spellings[0].join(",")
            ),
        ));
    };
    let columns: Vec<usize> = std::iter::once(moment_column)
        .chain(strain_columns)
        .collect();
    let scales: Vec<Scale> = columns
        .iter()
        .map(|&c| column_scale(&names[c], units[c].as_deref()))
        .collect::<std::result::Result<_, String>>()
        .map_err(|m| data(1, m))?;
    let mut read: Vec<Vec<f64>> = vec![Vec::new(); columns.len()];
    let mut line = 1;
    while next_line(&mut input, &mut buf, source, line + 1)? {
        line += 1;
        let text = String::from_utf8_lossy(&buf);
        if text.trim().is_empty() {
            continue;
        }
        if read[0].len() == MAX_ROWS {
            return Err(data(
                line,
                format!("more than {MAX_ROWS} rows; a calibration holds one row per load case"),
            ));
        }
        let fields = split_fields(&text, sep);
        for (out, (&c, scale)) in read.iter_mut().zip(columns.iter().zip(&scales)) {
            let field = fields.get(c).map_or("", |f| f.as_str());
            let v: f64 = field.parse().map_err(|_| {
                data(
                    line,
                    format!("{} value '{}' is not a number", names[c], excerpt(field)),
                )
            })?;
            if !v.is_finite() {
                return Err(data(
                    line,
                    format!(
                        "{} value {v} is not finite; give the load case its value or drop the row",
                        names[c]
                    ),
                ));
            }
            out.push(scale.apply(v));
        }
    }
    let moment = read.remove(0);
    Ok(StaticMoments {
        moment,
        strain: read,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_are_found_by_name_in_any_order_and_units_apply() {
        let text = "note,strain_2 [ue],moment [N mm],strain_1\n1,-20,100,35e-6\n2,-40,200,70e-6\n";
        let s = read_static_moments("cal.csv", text.as_bytes(), 2).unwrap();
        assert_eq!(s.moment, vec![0.1, 0.2]);
        assert_eq!(s.strain, vec![vec![35e-6, 70e-6], vec![-20e-6, -40e-6]]);
    }

    #[test]
    fn a_missing_column_or_a_bad_value_is_named_with_its_line() {
        let e = read_static_moments("cal.csv", "moment,strain_1\n0,1e-6\n".as_bytes(), 2)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("cal.csv: line 1") && e.contains("moment and strain_1,strain_2"),
            "{e}"
        );
        let e = read_static_moments("cal.csv", "moment,strain\n0,1e-6\n0.1,x\n".as_bytes(), 1)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 3") && e.contains("strain value 'x'"),
            "{e}"
        );
        let e = read_static_moments("cal.csv", "moment,strain\nNaN,1e-6\n".as_bytes(), 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2") && e.contains("not finite"), "{e}");
    }
}
