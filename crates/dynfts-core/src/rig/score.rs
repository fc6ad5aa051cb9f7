//! Scores of an estimate against the truth: error metrics and per-impact ratios.

/// Error metrics of an estimate against the truth.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// `||estimate - truth||_2 / ||truth||_2` \[1\].
    pub rel_rms: f64,
    /// `max |estimate - truth| / max |truth|` \[1\].
    pub peak_error: f64,
}

/// Running error sums of one estimate against the truth: what [`metrics`] computes, one
/// sample at a time (the logger scores a run as it goes).
#[derive(Clone, Copy, Debug, Default)]
pub struct ErrorSums {
    e2: f64,
    t2: f64,
    emax: f64,
    tmax: f64,
}

impl ErrorSums {
    /// Adds error `e` of an estimate of truth `t` (in the load's unit, N or N m).
    pub fn add(&mut self, e: f64, t: f64) {
        self.e2 += e * e;
        self.t2 += t * t;
        self.emax = self.emax.max(e.abs());
        self.tmax = self.tmax.max(t.abs());
    }

    /// `||e|| / ||truth||` \[1\].
    pub fn rel_rms(&self) -> f64 {
        (self.e2 / self.t2).sqrt()
    }

    /// `max |e| / max |truth|` \[1\].
    pub fn peak(&self) -> f64 {
        self.emax / self.tmax
    }
}

/// Metrics of `estimate` against `truth`, with the estimate delayed by `delay` samples
/// (estimate[j + delay] is compared with truth\[j\]).
pub fn metrics(truth: &[f64], estimate: &[f64], delay: usize) -> Metrics {
    let n = truth.len().min(estimate.len().saturating_sub(delay));
    let mut sums = ErrorSums::default();
    for j in 0..n {
        sums.add(estimate[j + delay] - truth[j], truth[j]);
    }
    Metrics {
        rel_rms: sums.rel_rms(),
        peak_error: sums.peak(),
    }
}

/// One impact found in a force record, and how an estimate reproduces it.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ImpactError {
    /// Time of the impact's first sample above the threshold \[s\].
    pub time: f64,
    /// Samples above the threshold, times tau \[s\] (about the pulse width).
    pub duration: f64,
    /// Peak of the reference force \[N\].
    pub peak: f64,
    /// Integral of the reference force over the window [N s].
    pub impulse: f64,
    /// Estimated peak over reference peak \[1\].
    pub peak_ratio: f64,
    /// Estimated impulse over reference impulse \[1\].
    pub impulse_ratio: f64,
}

/// The impacts of `reference` (runs above 5 % of its largest magnitude) and the peak and
/// impulse ratios of `estimate` over each, in a window of 2 samples either side of the run
/// (the estimate may lead or lag by a sample).
pub fn impact_errors(reference: &[f64], estimate: &[f64], tau: f64) -> Vec<ImpactError> {
    impact_errors_at(reference, estimate, tau, 0, 2)
}

/// [`impact_errors`] of an `estimate` that is `delay` samples late (sample j + delay
/// estimates reference sample j), each impact compared over `window` samples either side
/// of its run: wide enough that a filter's spread and lag do not read as a lost impulse.
pub fn impact_errors_at(
    reference: &[f64],
    estimate: &[f64],
    tau: f64,
    delay: usize,
    window: usize,
) -> Vec<ImpactError> {
    let n = reference.len().min(estimate.len().saturating_sub(delay));
    let top = reference[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let threshold = 0.05 * top;
    let estimate = &estimate[delay.min(estimate.len())..];
    let mut out = Vec::new();
    let mut j = 0;
    while j < n {
        if reference[j].abs() <= threshold {
            j += 1;
            continue;
        }
        let start = j;
        while j < n && reference[j].abs() > threshold {
            j += 1;
        }
        let end = j; // exclusive
        let lo = start.saturating_sub(window);
        let hi = (end + window).min(n);
        let sum = |x: &[f64]| x[lo..hi].iter().sum::<f64>() * tau;
        let peak_of = |x: &[f64]| {
            x[lo..hi]
                .iter()
                .fold(0.0f64, |m, v| if v.abs() > m.abs() { *v } else { m })
        };
        let (peak, est_peak) = (peak_of(reference), peak_of(estimate));
        let (impulse, est_impulse) = (sum(reference), sum(estimate));
        out.push(ImpactError {
            time: start as f64 * tau,
            duration: (end - start) as f64 * tau,
            peak,
            impulse,
            peak_ratio: est_peak / peak,
            impulse_ratio: est_impulse / impulse,
        });
    }
    out
}

/// Scores of one estimate against the truth.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Score {
    /// The estimator's label.
    pub label: String,
    /// `||F_est - F|| / ||F||` \[1\].
    pub rel_rms: f64,
    /// `max |F_est - F| / max |F|` \[1\].
    pub peak_error: f64,
    /// Per impact of a hammer record (against the recorded hammer force).
    pub impacts: Vec<ImpactError>,
}

/// Scores `estimate` against `truth` (and, for impacts, against `reference`, the
/// recorded force).
pub fn score(
    label: &str,
    truth: &[f64],
    reference: &[f64],
    estimate: &[f64],
    tau: f64,
    impacts: bool,
) -> Score {
    let m = metrics(truth, estimate, 0);
    Score {
        label: label.to_string(),
        rel_rms: m.rel_rms,
        peak_error: m.peak_error,
        impacts: if impacts {
            impact_errors(reference, estimate, tau)
        } else {
            Vec::new()
        },
    }
}
