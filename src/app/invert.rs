//! `invert`: a strain record to the loads, for any gauges and loads. The single gauge
//! with the force runs the paper's estimators (eq. (12), its automatic alpha, the Kalman
//! filter) on its fast kernels; several gauges or the moment run their multivariable
//! forms. Both sit behind [`invert`], which front ends call with borrowed columns.

use super::config::{SensorConfig, Spelling};
use super::record::Tare;
use crate::design::require_minimum_phase;
use crate::error::{Error, Result};
use crate::estimate::Estimator;
use crate::estimate::kalman::Kalman;
use crate::estimate::theta::Eq12;
use crate::estimate::theta::alpha::choose_alpha_multi;
use crate::estimate::theta::quasi_static_force;
use crate::model::ModalModel;
use crate::model::multi::{Load, MultiModel};

/// What [`invert`] returns: one estimate and one quasi-static solve per load.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Inverted {
    /// The loads, in order: `force`, `moment`.
    pub loads: Vec<&'static str>,
    /// Each load's estimate [N or N m], sample j for strain sample j.
    pub estimate: Vec<Vec<f64>>,
    /// Each load's quasi-static solve [N or N m] (the static gain alone).
    pub quasi_static: Vec<Vec<f64>>,
    /// Each load's standard deviation [N or N m] per sample where the estimator reports
    /// one (the Kalman filter), empty for the others: the steady-state posterior widened
    /// where the record departs from the filter's model
    /// ([`crate::estimate::kalman::KalmanEstimator::force_std_widened`],
    /// [`Kalman::load_std_widened`]), and with the params file's covariance of the
    /// fitted values, their uncertainty propagated ([`SensorConfig::covariance`]).
    pub std: Vec<Vec<f64>>,
    /// The directions of the parameters' covariance propagated into `std` (0: none, the
    /// filter's own uncertainty only).
    #[serde(skip)]
    pub parameter_directions: usize,
    /// The sampling period tau \[s\].
    pub tau: f64,
    /// What ran, in a sentence: `4000 samples at tau = 0.0005 s with N = 3, ...`.
    pub summary: String,
    /// One more line on the estimator's tuning, when it chose anything.
    pub detail: Option<String>,
    /// The offsets subtracted, when [`Options::tare`] asked for it.
    pub tare: Option<Tare>,
    /// What the record suggests is wrong with it, for the front end to warn of.
    pub warnings: Vec<String>,
}

/// How [`invert`] treats its record.
#[derive(Clone, Copy, Debug, Default)]
pub struct Options {
    /// Invert even when eq. (12)'s inverse is unstable: the gauges not minimum phase for N
    /// (or, with several, its recursion's spectral radius above 1).
    pub allow_unstable: bool,
    /// The record's first seconds \[s\] are unloaded: subtract each gauge's mean over them.
    pub tare: Option<f64>,
}

/// Inverts `strain` (one column per gauge, sampled every `tau` \[s\] at `time` \[s\]) into
/// the configured loads, tared first when asked. Refuses an unstable eq. (12) unless
/// [`Options::allow_unstable`].
///
/// ```
/// use dynfts::app::config::{AlphaSetting, Settings, Spelling};
/// use dynfts::app::invert::{Options, invert};
/// use dynfts::estimate::theta::MAX_INVERTER_MODES;
/// let settings = Settings { alpha: Some(AlphaSetting::Fixed(0.5)), ..Settings::default() };
/// let sensor = settings.resolve(MAX_INVERTER_MODES, Spelling::Keywords)?;
/// // Unloaded for 10 ms, then the static strain of a held 4 N, all on a 2e-6 offset.
/// let (h, c, beam) = (sensor.h, sensor.c, sensor.beam);
/// let loaded = c * beam.static_curvature(h, 4.0);
/// let tau = 0.0005;
/// let strain: Vec<f64> = (0..4000).map(|j| 2e-6 + if j < 20 { 0.0 } else { loaded }).collect();
/// let time: Vec<f64> = (0..4000).map(|j| j as f64 * tau).collect();
/// let options = Options { tare: Some(0.01), ..Options::default() };
/// let out = invert(&sensor, &time, tau, &[&strain], options)?;
/// assert_eq!(out.loads, ["force"]);
/// assert!((out.tare.unwrap().offsets[0] - 2e-6).abs() < 1e-18);
/// // The quasi-static solve of the tared strain is the 4 N exactly.
/// assert!((out.quasi_static[0][3999] - 4.0).abs() < 1e-9);
/// # Ok::<(), dynfts::Error>(())
/// ```
pub fn invert(
    s: &SensorConfig,
    time: &[f64],
    tau: f64,
    strain: &[&[f64]],
    options: Options,
) -> Result<Inverted> {
    if strain.len() != s.gauges.len() {
        return Err(Error::Refused(format!(
            "the record has {} strain column(s) and the sensor {} gauge(s); give one strain \
             column per {}",
            strain.len(),
            s.gauges.len(),
            s.name("gauge-position")
        )));
    }
    let name = s.name("tare");
    let (tare, tared) = match options.tare {
        None => (None, Vec::new()),
        Some(seconds) => {
            let tare = super::record::tare(strain, tau, seconds, &name)?;
            let tared: Vec<Vec<f64>> = strain
                .iter()
                .zip(&tare.offsets)
                .map(|(c, o)| c.iter().map(|y| y - o).collect())
                .collect();
            (Some(tare), tared)
        }
    };
    let strain: Vec<&[f64]> = match tare {
        None => strain.to_vec(),
        Some(_) => tared.iter().map(|c| c.as_slice()).collect(),
    };
    let mut inverted = if s.is_single() {
        invert_single(s, time, tau, strain[0], options.allow_unstable)
    } else {
        invert_multi(s, time, tau, &strain, options.allow_unstable)
    }?;
    if tare.is_none() {
        inverted
            .warnings
            .extend(super::record::offset_warning(&strain, tau, s.spelling));
    }
    inverted.tare = tare;
    if inverted.parameter_directions > 0 {
        inverted.summary += &format!(
            "; the std with the {} file's parameter covariance ({} directions)",
            s.name("params"),
            inverted.parameter_directions
        );
    }
    Ok(inverted)
}

fn invert_single(
    s: &SensorConfig,
    time: &[f64],
    tau: f64,
    strain: &[f64],
    allow_unstable: bool,
) -> Result<Inverted> {
    let model = inverse_model(s, allow_unstable)?;
    let estimated = s.run_estimator(&model, tau, strain)?;
    if let Some(j) = estimated.force.iter().position(|v| !v.is_finite()) {
        return Err(Error::Numerical(format!(
            "the estimate became non-finite at sample {j} (t = {} s): the inverse diverged",
            time[j]
        )));
    }
    let quasi: Vec<f64> = strain
        .iter()
        .map(|y| quasi_static_force(&model, *y))
        .collect();
    let summary = format!(
        "{} samples at tau = {tau} s with N = {}, {}",
        strain.len(),
        s.modes,
        estimated.estimator.label()
    );
    let detail = describe_estimated(&estimated, s.spelling);
    let mut std: Vec<Vec<f64>> = estimated.force_std.into_iter().collect();
    let mut parameter_directions = 0;
    if let (Some(cov), Some(t), Estimator::Kalman { lag, .. }, false) = (
        &s.covariance,
        estimated.kalman,
        estimated.estimator,
        std.is_empty(),
    ) {
        // The filter as tuned on the record, on the moved parameters.
        let held = Estimator::Kalman {
            lag,
            noise_std: Some(t.noise_std),
            force_rate_std: Some(t.force_rate_std),
        };
        let run = |moved: &SensorConfig| -> Result<Vec<Vec<f64>>> {
            let m = inverse_model(moved, true)?;
            let e = crate::estimate::estimate(held, &m, tau, strain, None)?;
            Ok(vec![e.force])
        };
        parameter_directions = with_parameter_std(s, cov, &mut std, run)?;
    }
    Ok(Inverted {
        loads: vec!["force"],
        std,
        parameter_directions,
        estimate: vec![estimated.force],
        quasi_static: vec![quasi],
        tau,
        summary,
        detail,
        tare: None,
        warnings: Vec::new(),
    })
}

fn invert_multi(
    s: &SensorConfig,
    time: &[f64],
    tau: f64,
    strain: &[&[f64]],
    allow_unstable: bool,
) -> Result<Inverted> {
    let inverse = model(s, s.modes)?;
    let strain: Vec<Vec<f64>> = strain.iter().map(|c| c.to_vec()).collect();
    let MultiEstimate {
        loads: est,
        std,
        report: estimator,
        kalman,
    } = estimate(s, &inverse, tau, &strain, Some(allow_unstable))?;
    let mut std = std.unwrap_or_default();
    let mut parameter_directions = 0;
    if let (Some(cov), Some(settings), false) = (&s.covariance, kalman, std.is_empty()) {
        let run = |moved: &SensorConfig| -> Result<Vec<Vec<f64>>> {
            let m = model(moved, moved.modes)?;
            Ok(Kalman::new(&m, tau, settings.clone())?.invert(&strain))
        };
        parameter_directions = with_parameter_std(s, cov, &mut std, run)?;
    }
    finite_loads(s, &est, time)?;
    let quasi = quasi_static(&inverse, &strain)?;
    let loads: Vec<&'static str> = s.loads.iter().map(|l| l.name()).collect();
    let summary = format!(
        "{} samples of {} gauges at tau = {tau} s with N = {} for {}: {estimator}",
        time.len(),
        s.gauges.len(),
        s.modes,
        loads.join(", ")
    );
    Ok(Inverted {
        loads,
        estimate: est,
        quasi_static: quasi,
        std,
        parameter_directions,
        tau,
        summary,
        detail: None,
        tare: None,
        warnings: Vec::new(),
    })
}

/// Refuses estimates (one row per load) that became non-finite (a diverging inverse),
/// naming the load and the sample's time \[s\].
pub(super) fn finite_loads(s: &SensorConfig, est: &[Vec<f64>], time: &[f64]) -> Result<()> {
    match est
        .iter()
        .enumerate()
        .find_map(|(l, e)| e.iter().position(|v| !v.is_finite()).map(|j| (l, j)))
    {
        Some((l, j)) => Err(Error::Numerical(format!(
            "the {} estimate became non-finite at sample {j} (t = {} s)",
            s.loads[l].name(),
            time[j]
        ))),
        None => Ok(()),
    }
}

/// The inverse model for a setup, refusing an unstable inverse unless allowed. Only eq.
/// (12) inverts the zeros: the Kalman filter (stable whatever the zeros, checked on its
/// closed loop) and the quasi-static estimate need no minimum phase.
pub fn inverse_model(s: &SensorConfig, allow_unstable: bool) -> Result<ModalModel> {
    if !s.is_single() {
        return Err(Error::Refused(
            "the single-gauge force model was asked for several gauges or the moment; \
             these take the multivariable model (app::invert::model)"
                .into(),
        ));
    }
    let model = s.model()?;
    let inverts_zeros = matches!(
        s.estimator,
        crate::estimate::Estimator::Seed { .. } | crate::estimate::Estimator::SeedAuto
    );
    if inverts_zeros && !allow_unstable {
        require_minimum_phase(&model).map_err(|e| match e {
            Error::NotMinimumPhase { .. } => Error::Refused(format!(
                "{e}. Choose {} in an admissible interval, lower {}, or pass {} to invert \
                 anyway",
                s.name("gauge-position"),
                s.name("modes"),
                s.name("allow-unstable")
            )),
            other => other,
        })?;
    }
    Ok(model)
}

/// The setup's model with `modes` modes.
pub fn model(s: &SensorConfig, modes: usize) -> Result<MultiModel> {
    if let Some(modal) = &s.modal {
        if modal.moment.is_none() && s.loads.contains(&Load::Moment) {
            return Err(Error::Refused(format!(
                "{} file: {}; or estimate the force alone ({} force)",
                s.name("params"),
                crate::model::multi::MOMENT_NOT_COMMISSIONED,
                s.name("loads")
            )));
        }
        let model = MultiModel::from_modes(modal, &s.gauges, &s.loads, modes.min(modal.modes()))?;
        model.quasi_static_solver()?;
        return Ok(model);
    }
    let (p, m) = (s.gauges.len(), s.loads.len());
    if p < m {
        return Err(Error::Refused(format!(
            "{m} loads need at least {m} gauges, and {} gives {p}; add gauge \
             positions (h1,h2,...)",
            s.name("gauge-position")
        )));
    }
    let model = MultiModel::new(&s.beam, &s.gauges, &s.loads, modes, &s.damping)?;
    // Refused here, before a record is made, when the gauges cannot tell the loads apart.
    model.quasi_static_solver()?;
    Ok(model)
}

/// The estimates of every load (rows) from every gauge's strain, with a description. An
/// unstable eq. (12) is inverted with `allow_unstable` = Some(true), and refused
/// otherwise: with Some(false) the refusal names the option (`allow-unstable`), with None
/// (a front end without it) it does not.
pub fn estimate(
    s: &SensorConfig,
    model: &MultiModel,
    tau: f64,
    strain: &[Vec<f64>],
    allow_unstable: Option<bool>,
) -> Result<MultiEstimate> {
    estimate_with(s, s.estimator, model, tau, strain, allow_unstable)
}

/// [`estimate`] with `estimator` instead of the configured one (the other settings, such
/// as the noise level, from `s`).
pub fn estimate_with(
    s: &SensorConfig,
    estimator: Estimator,
    model: &MultiModel,
    tau: f64,
    strain: &[Vec<f64>],
    allow_unstable: Option<bool>,
) -> Result<MultiEstimate> {
    let plain = |loads, report| MultiEstimate {
        loads,
        std: None,
        report,
        kalman: None,
    };
    match estimator {
        Estimator::Kalman {
            lag,
            noise_std,
            force_rate_std,
        } => {
            if force_rate_std.is_some() {
                return Err(Error::Refused(format!(
                    "{} sets one load's rate; with several gauges or the moment both rates \
                     are tuned by maximum likelihood (give {} at most)",
                    s.name("force-rate-std"),
                    s.name("noise-std")
                )));
            }
            let settings = Kalman::tune(model, tau, strain, noise_std, lag).map_err(|e| {
                Error::Refused(format!(
                    "{}: {e}; give {}",
                    s.spelling.given("estimator", "kalman"),
                    s.name("noise-std")
                ))
            })?;
            let mut k = Kalman::new(model, tau, settings.clone())?;
            let out = k.invert(strain);
            let std = k.load_std_widened(strain);
            let json = serde_json::json!({
                "estimator": "kalman",
                "lag": lag,
                "noise_std": settings.noise_std,
                "rate_std": settings.rate_std,
                "closed_loop_spectral_radius": k.closed_loop_radius(),
            });
            Ok(MultiEstimate {
                loads: out,
                std: Some(std),
                report: json,
                kalman: Some(settings),
            })
        }
        Estimator::Seed { alpha } => {
            require_minimum_phase_multi(s, model, allow_unstable)?;
            let mut theta = Eq12::allowing_unstable(model, tau, alpha)?;
            match allow_unstable {
                Some(true) => {}
                None => theta.check_stable()?,
                Some(false) => theta.check_stable().map_err(|e| match e {
                    Error::Refused(m) => Error::Refused(format!(
                        "{m}; or pass {} to invert anyway",
                        s.name("allow-unstable")
                    )),
                    other => other,
                })?,
            }
            let json = serde_json::json!({
                "estimator": "seed",
                "alpha": alpha,
                "spectral_radius": theta.spectral_radius(),
            });
            Ok(plain(theta.invert(strain), json))
        }
        Estimator::QuasiStatic => Ok(plain(
            quasi_static(model, strain)?,
            serde_json::json!({"estimator": "quasi-static"}),
        )),
        Estimator::SeedAuto => {
            require_minimum_phase_multi(s, model, allow_unstable)?;
            let choice = choose_alpha_multi(model, tau, strain, s.noise_std).map_err(|e| {
                Error::Refused(format!(
                    "{}: {e}; give a fixed {} (or {})",
                    s.spelling.given("alpha", "auto"),
                    s.name("alpha"),
                    s.name("noise-std")
                ))
            })?;
            let mut theta = Eq12::new(model, tau, choice.alpha)?;
            let json = serde_json::json!({
                "estimator": "seed",
                "alpha": choice.alpha,
                "alpha_auto": {
                    "predicted_rms_error": choice.predicted_rms_error,
                    "noise": choice.noise,
                },
                "spectral_radius": theta.spectral_radius(),
            });
            Ok(plain(theta.invert(strain), json))
        }
    }
}

/// Refuses eq. (12) for gauges that are not minimum phase (an invariant zero in the right
/// half-plane: its inverse diverges, and the larger alphas that damp the recursion into
/// stability distort the estimate instead), as for one gauge ([`inverse_model`]), unless
/// `allow_unstable` is Some(true); with Some(false) the refusal names that option.
fn require_minimum_phase_multi(
    s: &SensorConfig,
    model: &MultiModel,
    allow_unstable: Option<bool>,
) -> Result<()> {
    if allow_unstable == Some(true) || crate::design::is_minimum_phase(model)? {
        return Ok(());
    }
    let zero = model.max_zero_real()?.unwrap_or(f64::NAN);
    let mut m = format!(
        "these gauges ({}) are not minimum phase with N = {} and the loads {}: an invariant zero has \
         real part {zero:.6e} rad/s >= 0, so eq. (12)'s inverse would diverge; find \
         admissible positions with `dynfts design`, lower {}, or use the Kalman filter",
        s.gauges
            .iter()
            .map(|g| format!("{} m", g.position))
            .collect::<Vec<_>>()
            .join(", "),
        model.modes(),
        s.loads
            .iter()
            .map(|l| l.name())
            .collect::<Vec<_>>()
            .join(", "),
        s.name("modes")
    );
    if allow_unstable == Some(false) {
        m += &format!("; or pass {} to invert anyway", s.name("allow-unstable"));
    }
    Err(Error::Refused(m))
}

/// What [`estimate`] gives for several gauges or the moment.
#[derive(Clone, Debug)]
pub struct MultiEstimate {
    /// Each load's estimate [N or N m], sample j for strain sample j.
    pub loads: Vec<Vec<f64>>,
    /// Each load's standard deviation per sample [N or N m] where the estimator reports
    /// one (the Kalman filter: [`Kalman::load_std_widened`]).
    pub std: Option<Vec<Vec<f64>>>,
    /// The estimator and its tuning, for the JSON reports.
    pub report: serde_json::Value,
    /// The Kalman filter's tuning, when it ran.
    pub kalman: Option<crate::estimate::kalman::MultiSettings>,
}

/// Adds the fitted parameters' uncertainty to `std` (one row per load): each direction
/// d_k of their covariance ([`ParameterCovariance::directions`]) moves the parameters to
/// +d_k and -d_k, `run` estimates the loads on each (the estimator as tuned on the record),
/// and half the difference is that direction's change of the estimate; the changes add
/// in quadrature to the filter's own variance (first order, as the covariance is). The
/// number of directions.
fn with_parameter_std(
    s: &SensorConfig,
    cov: &crate::identification::ParameterCovariance,
    std: &mut [Vec<f64>],
    run: impl Fn(&SensorConfig) -> Result<Vec<Vec<f64>>>,
) -> Result<usize> {
    let directions = cov.directions();
    let mut var: Vec<Vec<f64>> = std
        .iter()
        .map(|r| r.iter().map(|v| v * v).collect())
        .collect();
    for d in &directions {
        let minus: Vec<f64> = d.iter().map(|v| -v).collect();
        let up = run(&s.with_parameters_moved(&cov.names, d)?)?;
        let down = run(&s.with_parameters_moved(&cov.names, &minus)?)?;
        for ((v, a), b) in var.iter_mut().zip(&up).zip(&down) {
            for ((v, a), b) in v.iter_mut().zip(a).zip(b) {
                let change = 0.5 * (a - b);
                *v += change * change;
            }
        }
    }
    for (row, v) in std.iter_mut().zip(var) {
        for (x, v) in row.iter_mut().zip(v) {
            *x = v.sqrt();
        }
    }
    Ok(directions.len())
}

/// The least-squares quasi-static loads (rows) of every sample.
pub fn quasi_static(model: &MultiModel, strain: &[Vec<f64>]) -> Result<Vec<Vec<f64>>> {
    let solve = model.quasi_static_solver()?;
    let n = strain.first().map_or(0, |s| s.len());
    Ok((0..model.inputs())
        .map(|l| {
            (0..n)
                .map(|j| {
                    (0..strain.len())
                        .map(|i| solve[(l, i)] * strain[i][j])
                        .sum()
                })
                .collect()
        })
        .collect())
}

/// One line on the estimator's configuration.
pub fn describe_estimated(e: &crate::estimate::Estimated, sp: Spelling) -> Option<String> {
    if let Some(c) = &e.alpha_choice {
        return Some(describe_choice(c, sp));
    }
    e.kalman.map(|t| {
        format!(
            "kalman: gauge noise {:.3e}, force rate {:.3e} N/s{}{}",
            t.noise_std,
            t.force_rate_std,
            match e.estimator {
                crate::estimate::Estimator::Kalman { lag, .. } => format!(", delay {lag} samples"),
                _ => String::new(),
            },
            e.kalman_closed_loop_radius
                .map_or(String::new(), |r| format!(
                    ", closed-loop spectral radius {r:.6}"
                ))
        )
    })
}

/// One line on an automatic alpha choice.
pub fn describe_choice(c: &crate::estimate::theta::alpha::AlphaChoice, sp: Spelling) -> String {
    format!(
        "alpha auto: {:.4} (predicted RMS force error {:.3e} N) for gauge noise {:.3e} ({})",
        c.alpha,
        c.predicted_rms_error,
        c.noise.sigma,
        match c.noise.source {
            crate::estimate::theta::alpha::NoiseSource::Given =>
                format!("given by {}", sp.name("noise-std")),
            crate::estimate::theta::alpha::NoiseSource::AdcStep => format!(
                "quantisation of the A/D step {:.3e} found in the record",
                c.noise.lsb.unwrap_or(0.0)
            ),
            crate::estimate::theta::alpha::NoiseSource::SpectralFloor =>
                "the record's spectral floor".to_string(),
        }
    )
}
