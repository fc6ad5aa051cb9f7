//! Short gaps in a record, filled by linear interpolation when asked: rows missing from
//! the time column (a step of k periods), and empty or non-finite samples. Every fill is
//! reported; a gap longer than allowed is refused with where it is and how to repair it.

/// One stretch of a record filled by interpolation.
#[derive(Clone, Debug, PartialEq)]
pub struct Filled {
    /// The time of the first filled sample \[s\].
    pub time: f64,
    /// The samples filled.
    pub samples: usize,
    /// What was filled: `rows`, or the column's name.
    pub what: String,
}

impl Filled {
    /// The fill in a phrase: `2 missing rows at t = 0.0125 s`.
    pub fn describe(&self) -> String {
        match self.what.as_str() {
            "rows" => format!("{} missing row(s) at t = {} s", self.samples, self.time),
            column => format!(
                "{} missing {column} sample(s) at t = {} s",
                self.samples, self.time
            ),
        }
    }
}

/// The median step of `time` \[s\]: the sampling period, whatever a few gaps do to the mean.
fn median_step(time: &[f64]) -> f64 {
    let mut steps: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    steps.get(steps.len() / 2).copied().unwrap_or(0.0)
}

/// Inserts the rows missing from `time` where a step is k >= 2 periods (within 1 % of a
/// period) and k - 1 <= `max_gap`, interpolating every column linearly. Longer holes are
/// left for the uniform-sampling check to report.
pub fn fill_rows(time: &mut Vec<f64>, columns: &mut [Vec<f64>], max_gap: usize) -> Vec<Filled> {
    let tau = median_step(time);
    let n = time.len();
    let missing = |j: usize| -> usize {
        let step = time[j] - time[j - 1];
        let k = (step / tau).round();
        let fits = k >= 2.0 && (step - k * tau).abs() <= 0.01 * tau;
        match fits && (k as usize) - 1 <= max_gap {
            true => k as usize - 1,
            false => 0,
        }
    };
    if tau.is_nan() || tau <= 0.0 || !(1..n).any(|j| missing(j) > 0) {
        return Vec::new();
    }
    let mut filled = Vec::new();
    let mut new_time = Vec::with_capacity(n);
    let mut new_columns: Vec<Vec<f64>> = columns.iter().map(|_| Vec::with_capacity(n)).collect();
    for j in 0..n {
        let gap = if j > 0 { missing(j) } else { 0 };
        for i in 1..=gap {
            let w = i as f64 / (gap + 1) as f64;
            new_time.push(time[j - 1] + w * (time[j] - time[j - 1]));
            for (out, c) in new_columns.iter_mut().zip(columns.iter()) {
                out.push(c[j - 1] + w * (c[j] - c[j - 1]));
            }
        }
        if gap > 0 {
            filled.push(Filled {
                time: new_time[new_time.len() - gap],
                samples: gap,
                what: "rows".into(),
            });
        }
        new_time.push(time[j]);
        for (out, c) in new_columns.iter_mut().zip(columns.iter()) {
            out.push(c[j]);
        }
    }
    *time = new_time;
    for (c, new) in columns.iter_mut().zip(new_columns) {
        *c = new;
    }
    filled
}

/// Fills each run of non-finite samples in `columns` (named `names`) linearly in `time`
/// when it is at most `max_gap` long and has a finite sample on both sides. Refuses
/// anything else with its place and the repair, naming the option as `option`.
///
/// ```
/// use dynfts_io::gaps::fill_values;
/// let time = [0.0, 1.0, 2.0, 4.0];
/// let mut columns = vec![vec![0.0, f64::NAN, f64::NAN, 8.0]];
/// let filled = fill_values(&time, &mut columns, &["strain"], 2, "fill_gaps").unwrap();
/// assert_eq!(columns[0], [0.0, 2.0, 4.0, 8.0]); // linear in time
/// assert_eq!(filled[0].samples, 2);
/// ```
pub fn fill_values(
    time: &[f64],
    columns: &mut [Vec<f64>],
    names: &[&str],
    max_gap: usize,
    option: &str,
) -> Result<Vec<Filled>, String> {
    let mut filled = Vec::new();
    for (c, name) in columns.iter_mut().zip(names) {
        let mut j = 0;
        while j < c.len() {
            if c[j].is_finite() {
                j += 1;
                continue;
            }
            let start = j;
            while j < c.len() && !c[j].is_finite() {
                j += 1;
            }
            let len = j - start;
            if start == 0 || j == c.len() {
                return Err(format!(
                    "{name} has {len} missing sample(s) at the record's {} (t = {} s), with \
                     nothing on that side to interpolate from; cut those rows",
                    if start == 0 { "start" } else { "end" },
                    time[start]
                ));
            }
            if len > max_gap {
                return Err(format!(
                    "{name} has {len} missing samples in a row from t = {} s, more than \
                     {option} {max_gap} fills; give {option} {len} to interpolate them, or \
                     cut the record there",
                    time[start]
                ));
            }
            let (t0, t1, v0, v1) = (time[start - 1], time[j], c[start - 1], c[j]);
            for k in start..j {
                c[k] = v0 + (v1 - v0) * (time[k] - t0) / (t1 - t0);
            }
            filled.push(Filled {
                time: time[start],
                samples: len,
                what: (*name).to_string(),
            });
        }
    }
    Ok(filled)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_rows_are_put_back_on_the_line() {
        // y = 3 t sampled every 0.5 s, with t = 1.5 and 2.0 missing.
        let mut time = vec![0.0, 0.5, 1.0, 2.5, 3.0, 3.5, 4.0];
        let mut cols = vec![time.iter().map(|t| 3.0 * t).collect::<Vec<f64>>()];
        let filled = fill_rows(&mut time, &mut cols, 2);
        assert_eq!(time, vec![0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0]);
        assert_eq!(cols[0], time.iter().map(|t| 3.0 * t).collect::<Vec<f64>>());
        assert_eq!(filled[0].describe(), "2 missing row(s) at t = 1.5 s");
        // Allowed one row only, the hole stays.
        let mut time = vec![0.0, 0.5, 1.0, 2.5, 3.0, 3.5];
        let mut cols = vec![vec![0.0; 6]];
        assert!(fill_rows(&mut time, &mut cols, 1).is_empty());
        assert_eq!(time.len(), 6);
    }

    #[test]
    fn non_finite_samples_are_interpolated_or_refused_with_the_repair() {
        let time = [0.0, 1.0, 2.0, 3.0, 4.0];
        let mut cols = vec![vec![1.0, f64::NAN, f64::NAN, 7.0, 9.0]];
        let filled = fill_values(&time, &mut cols, &["strain"], 2, "--fill-gaps").unwrap();
        assert_eq!(cols[0], vec![1.0, 3.0, 5.0, 7.0, 9.0]);
        assert_eq!(filled[0].samples, 2);
        let mut cols = vec![vec![1.0, f64::NAN, f64::NAN, 7.0, 9.0]];
        let e = fill_values(&time, &mut cols, &["strain"], 1, "--fill-gaps").unwrap_err();
        assert!(
            e.contains("2 missing samples in a row from t = 1 s") && e.contains("--fill-gaps 2")
        );
        let mut cols = vec![vec![f64::NAN, 1.0, 2.0, 3.0, 4.0]];
        let e = fill_values(&time, &mut cols, &["strain"], 4, "--fill-gaps").unwrap_err();
        assert!(
            e.contains("record's start") && e.contains("cut those rows"),
            "{e}"
        );
    }
}
