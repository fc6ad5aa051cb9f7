//! A static moment calibration: each gauge's strain under known static tip moments (a
//! weight on a lever arm at the tip), fitted per gauge as `strain = offset + S T` by least
//! squares. S [strain/(N m)] is the gauge's static strain per newton metre; the offset
//! takes the gauge's zero, so the moments need not start from an unloaded beam.

use crate::error::{Error, Result};

/// Fewest rows: two unknowns per gauge and one degree of freedom for the error.
pub const MIN_ROWS: usize = 3;

/// What the calibration gives per gauge.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CalibrationFit {
    /// Each gauge's static strain per N m S [strain/(N m)].
    pub static_gain: Vec<f64>,
    /// Their standard errors [strain/(N m)], from the residuals.
    pub static_gain_errors: Vec<f64>,
    /// Each gauge's strain at zero moment \[1\].
    pub offset: Vec<f64>,
    /// Each gauge's RMS residual \[1\].
    pub residual_rms: Vec<f64>,
}

/// Fits each gauge's `strain[i]` (one value per row) against the rows' `moment` [N m].
/// Refused with the reason: fewer than [`MIN_ROWS`] rows, a single moment, or a gauge
/// whose strain does not follow the moment (S within three standard errors of zero).
pub fn fit_static_moments(moment: &[f64], strain: &[Vec<f64>]) -> Result<CalibrationFit> {
    let n = moment.len();
    if n < MIN_ROWS {
        return Err(Error::Refused(format!(
            "the moment calibration has {n} rows; it needs at least {MIN_ROWS} (each gauge's \
             gain and zero, and one more to tell their error): record the strain under three \
             or more known moments"
        )));
    }
    if let Some(j) = moment.iter().position(|t| !t.is_finite()) {
        return Err(Error::Refused(format!(
            "moment[{j}] = {} N m is not finite; give the load case its value or drop it",
            moment[j]
        )));
    }
    for (i, y) in strain.iter().enumerate() {
        if let Some(j) = y.iter().position(|s| !s.is_finite()) {
            return Err(Error::Refused(format!(
                "gauge {}'s strain[{j}] = {} is not finite; give the load case its value or \
                 drop it",
                i + 1,
                y[j]
            )));
        }
    }
    let mean = moment.iter().sum::<f64>() / n as f64;
    let sxx: f64 = moment.iter().map(|t| (t - mean).powi(2)).sum();
    let spread = moment.iter().fold(0.0f64, |m, t| m.max(t.abs()));
    if sxx <= (1e-9 * spread).powi(2) * n as f64 {
        return Err(Error::Refused(format!(
            "every row of the moment calibration holds the moment {mean} N m; its gain needs \
             at least two different moments (add rows with the weight moved or removed)"
        )));
    }
    let mut fit = CalibrationFit {
        static_gain: Vec::with_capacity(strain.len()),
        static_gain_errors: Vec::with_capacity(strain.len()),
        offset: Vec::with_capacity(strain.len()),
        residual_rms: Vec::with_capacity(strain.len()),
    };
    for (i, y) in strain.iter().enumerate() {
        if y.len() != n {
            return Err(Error::Refused(format!(
                "gauge {} has {} calibration values for {n} moments",
                i + 1,
                y.len()
            )));
        }
        let ybar = y.iter().sum::<f64>() / n as f64;
        let sxy: f64 = moment
            .iter()
            .zip(y)
            .map(|(t, s)| (t - mean) * (s - ybar))
            .sum();
        let gain = sxy / sxx;
        let offset = ybar - gain * mean;
        let ss: f64 = moment
            .iter()
            .zip(y)
            .map(|(t, s)| (s - offset - gain * t).powi(2))
            .sum();
        let error = (ss / (n - 2) as f64 / sxx).sqrt();
        if gain.abs() <= 3.0 * error {
            return Err(Error::Refused(format!(
                "gauge {}'s strain does not follow the calibration's moments: {gain:.3e} +/- \
                 {error:.1e} strain/(N m), within three standard errors of zero. Check that \
                 the moments reach the tip and that the column is this gauge's",
                i + 1
            )));
        }
        fit.static_gain.push(gain);
        fit.static_gain_errors.push(error);
        fit.offset.push(offset);
        fit.residual_rms.push((ss / n as f64).sqrt());
    }
    Ok(fit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_through_known_points_comes_back_with_its_error() {
        // Two gauges, S = 2e-4 and -1.5e-4 strain/(N m), zeros 3e-6 and -1e-6, and
        // residuals +-e of alternating sign: the least-squares error has the closed form
        // se = sqrt(sum r^2 / (n - 2) / Sxx).
        let t = [0.0, 0.1, 0.2, 0.3, -0.1, -0.2];
        let e = 1e-7;
        let r: Vec<f64> = (0..6).map(|j| if j % 2 == 0 { e } else { -e }).collect();
        let strain: Vec<Vec<f64>> = [(2e-4, 3e-6), (-1.5e-4, -1e-6)]
            .iter()
            .map(|(s, z)| t.iter().zip(&r).map(|(t, r)| z + s * t + r).collect())
            .collect();
        let fit = fit_static_moments(&t, &strain).unwrap();
        // The residuals are not orthogonal to 1 and T, so the fit moves a little: check
        // against the normal equations solved here independently.
        let n = t.len() as f64;
        let (st, stt) = (t.iter().sum::<f64>(), t.iter().map(|x| x * x).sum::<f64>());
        for (i, y) in strain.iter().enumerate() {
            let (sy, sty) = (
                y.iter().sum::<f64>(),
                t.iter().zip(y).map(|(a, b)| a * b).sum::<f64>(),
            );
            let det = n * stt - st * st;
            let gain = (n * sty - st * sy) / det;
            let zero = (stt * sy - st * sty) / det;
            assert!((fit.static_gain[i] - gain).abs() < 1e-15, "{i}");
            assert!((fit.offset[i] - zero).abs() < 1e-15, "{i}");
            let ss: f64 = t
                .iter()
                .zip(y)
                .map(|(a, b)| (b - zero - gain * a).powi(2))
                .sum();
            let se = (ss / (n - 2.0) / (stt - st * st / n)).sqrt();
            assert!((fit.static_gain_errors[i] / se - 1.0).abs() < 1e-9, "{i}");
        }
        assert!((fit.static_gain[0] / 2e-4 - 1.0).abs() < 1e-3);
    }

    #[test]
    fn too_few_rows_one_moment_and_a_dead_gauge_are_refused_with_the_reason() {
        let e = fit_static_moments(&[0.0, 0.1], &[vec![0.0, 1e-5]]).unwrap_err();
        assert!(e.to_string().contains("at least 3"), "{e}");
        let e = fit_static_moments(&[0.2; 4], &[vec![1e-5; 4]]).unwrap_err();
        assert!(e.to_string().contains("two different moments"), "{e}");
        let t = [0.0, 0.1, 0.2, 0.3];
        let dead = vec![1e-7, -1e-7, 1e-7, -1e-7];
        let live: Vec<f64> = t.iter().map(|t| 1e-4 * t).collect();
        let e = fit_static_moments(&t, &[live, dead]).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("gauge 2's strain does not follow"),
            "{e}"
        );
    }
}
