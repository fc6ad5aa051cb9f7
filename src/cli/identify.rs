//! `dynfts identify`: fit the beam (EI, its damping and c) or an experimental modal model
//! to a hammer test (time,force,strain).

use super::write_text;
use crate::beam;
use crate::error::{Error, Result};
use crate::identification::modal::{MAX_FIT_MODES, ModalFit, identify_modal};
use crate::identification::{DampingModel, Fit, Known, identify_damped};
use crate::io::params::{self, ParamsFile};
use crate::io::plot::{self, Panel, Series};
use crate::model::MAX_MODES;
use crate::validate::check_count;
use clap::Args;

#[derive(Args, Debug)]
pub struct IdentifyArgs {
    /// CSV with the columns time, force [N] and strain (others are ignored), uniformly
    /// sampled: what `dynfts simulate --csv` and a rig record.
    #[arg(long)]
    pub input: std::path::PathBuf,
    /// Modes N of the fitted model.
    #[arg(long, default_value_t = 3, allow_hyphen_values = true)]
    pub modes: i64,
    /// The model fitted: `beam` (EI, the damping and c of the uniform beam, with L, m
    /// and h measured) or `modal` (each mode's natural frequency, damping ratio and
    /// static gain at the gauge, and the residual of the modes not fitted: the form for
    /// beams that are not ideal, a compliant clamp or an added mass).
    #[arg(long, value_enum, default_value = "beam")]
    pub model: ModelKind,
    /// The beam's damping model (identify fits its value): `structural` (PDE (1)'s xi),
    /// `ratios` (one ratio per mode) or `auto` (both, the one the data supports by the
    /// Bayesian information criterion).
    #[arg(long, value_enum, default_value = "auto")]
    pub damping_model: DampingChoice,
    /// `--model modal`: starting natural frequencies [Hz], one per mode, comma-separated.
    /// Default: the strain spectrum's resonances.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub start_frequency: Vec<f64>,
    /// Measured length L [m]. Default: the steel preset's 0.2 m.
    #[arg(long, allow_hyphen_values = true)]
    pub length: Option<f64>,
    /// Measured mass per unit length m [kg/m]. Default: the steel preset's.
    #[arg(long, allow_hyphen_values = true)]
    pub mass_per_length: Option<f64>,
    /// Measured gauge position h [m]; several gauges as h1,h2,... (the record then holds
    /// strain_1.. or strain[1].., and every gauge's factor is fitted). Default: the steel
    /// preset's 0.1 m.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub gauge_position: Vec<f64>,
    /// Starting EI [N m^2]. Default: from the strain's strongest resonance as mode 1.
    #[arg(long, allow_hyphen_values = true)]
    pub start_ei: Option<f64>,
    /// Starting xi [N m^2 s]. Default: 1 % damping on mode 1.
    #[arg(long, allow_hyphen_values = true)]
    pub start_damping: Option<f64>,
    /// Starting c [m]. Default: the least-squares gain at the starting EI and xi.
    #[arg(long, allow_hyphen_values = true)]
    pub start_strain_per_curvature: Option<f64>,
    /// Largest normalised RMS of the strain prediction accepted as a fit; above it the fit
    /// has found a wrong minimum (or the model cannot describe the record) and is refused.
    #[arg(long, default_value_t = 0.2, allow_hyphen_values = true)]
    pub max_normalised_rms: f64,
    #[command(flatten)]
    pub record: super::RecordArgs,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Plot the measured against the predicted strain (SVG).
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
    /// Write the fitted parameters for `--params` of invert, simulate, design and run.
    #[arg(long)]
    pub write_params: Option<std::path::PathBuf>,
}

/// The models `identify` fits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelKind {
    /// The uniform clamped-free beam.
    Beam,
    /// The experimental modal model.
    Modal,
}

/// `--damping-model`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum DampingChoice {
    Structural,
    Ratios,
    Auto,
}

/// A fitted model.
pub enum Fitted {
    Beam(Fit),
    Modal(ModalFit),
}

impl Fitted {
    fn normalised_rms(&self) -> f64 {
        match self {
            Fitted::Beam(f) => f.normalised_rms,
            Fitted::Modal(f) => f.normalised_rms,
        }
    }
    fn predicted(&self) -> &[f64] {
        match self {
            Fitted::Beam(f) => &f.predicted,
            Fitted::Modal(f) => &f.predicted,
        }
    }
}

/// The record, the fit and what was known.
pub struct Identified {
    pub time: Vec<f64>,
    pub force: Vec<f64>,
    pub strain: Vec<f64>,
    pub tau: f64,
    pub known: Known,
    pub fit: Fitted,
}

/// Reads the record and fits it.
pub fn fit(a: &IdentifyArgs) -> Result<Identified> {
    let steel = beam::steel();
    let modes = check_count("--modes", a.modes, 1, MAX_MODES)?;
    let known = Known {
        length: a.length.unwrap_or(steel.beam.length),
        mass_per_length: a.mass_per_length.unwrap_or(steel.beam.mass_per_length),
        gauge_position: a
            .gauge_position
            .first()
            .copied()
            .unwrap_or(steel.gauge_position),
        modes,
    };
    crate::validate::Bound::POSITIVE.check("--length", known.length, "m")?;
    crate::validate::Bound::POSITIVE.check("--mass-per-length", known.mass_per_length, "kg/m")?;
    crate::validate::Bound::open(0.0, known.length).check(
        "--gauge-position",
        known.gauge_position,
        "m (the open interval (0, L))",
    )?;
    let name = a.input.display().to_string();
    let (time, mut cols, tau) = super::read_record(&a.input, &["force", "strain"], &a.record)?;
    let strain = cols.pop().expect("two columns");
    let force = cols.pop().expect("two columns");
    let named = |e: Error| match e {
        Error::Data { message, .. } => Error::Data {
            source: name.clone(),
            line: 0,
            message,
        },
        other => other,
    };
    let limit =
        crate::validate::Bound::POSITIVE.check("--max-normalised-rms", a.max_normalised_rms, "")?;
    let fit = match a.model {
        ModelKind::Beam => {
            if !a.start_frequency.is_empty() {
                return Err(Error::Refused(
                    "--start-frequency starts the modal model; the beam takes --start-ei \
                     (or give --model modal)"
                        .into(),
                ));
            }
            Fitted::Beam(fit_beam(a, &known, tau, &force, &strain, limit).map_err(named)?)
        }
        ModelKind::Modal => {
            refuse_beam_starts(a)?;
            check_count("--modes", a.modes, 1, MAX_FIT_MODES)?;
            let start = (!a.start_frequency.is_empty()).then_some(a.start_frequency.as_slice());
            let fit = identify_modal(tau, &force, &strain, modes, start).map_err(named)?;
            if fit.normalised_rms > limit {
                return Err(Error::Numerical(format!(
                    "the {modes}-mode modal fit explains the strain only to a normalised RMS \
                     of {:.3} (limit {limit}), ending at f = {:?} Hz: give the resonances \
                     with --start-frequency, or fit another number of modes",
                    fit.normalised_rms, fit.modes.natural_frequency_hz
                )));
            }
            Fitted::Modal(fit)
        }
    };
    Ok(Identified {
        time,
        force,
        strain,
        tau,
        known,
        fit,
    })
}

/// The beam fit of `fit`, refused above the normalised RMS `limit`.
fn fit_beam(
    a: &IdentifyArgs,
    known: &Known,
    tau: f64,
    force: &[f64],
    strain: &[f64],
    limit: f64,
) -> Result<Fit> {
    let start = match (a.start_ei, a.start_damping, a.start_strain_per_curvature) {
        (None, None, None) => None,
        (ei, damping, c) => Some(crate::identification::complete_start(
            known, tau, force, strain, ei, damping, c,
        )?),
    };
    let damping = match a.damping_model {
        DampingChoice::Structural => DampingModel::Structural,
        DampingChoice::Ratios => DampingModel::Ratios,
        DampingChoice::Auto => DampingModel::Auto,
    };
    let fit = identify_damped(known, tau, force, strain, start, damping)?;
    if fit.normalised_rms > limit {
        let p = fit.parameters;
        return Err(Error::Numerical(format!(
            "the fit did not converge to the beam: it ended at EI = {:.4e} N m^2, xi = {:.3e} \
             N m^2 s, c = {:.3e} m with a normalised RMS of {:.3} (limit {limit}), so the \
             {}-mode model explains only {:.0} % of the strain. A start off by a mode does \
             this: omit the --start-* flags or start nearer the beam's values; check L, m \
             and h. A beam that is not ideal (a compliant clamp, an added mass) needs \
             --model modal",
            p.ei,
            p.damping,
            p.strain_per_curvature,
            fit.normalised_rms,
            known.modes,
            100.0 * (1.0 - fit.normalised_rms * fit.normalised_rms).max(0.0)
        )));
    }
    Ok(fit)
}

/// The fit as JSON (also the parameter file's provenance).
pub fn fit_json(id: &Identified, source: &str) -> serde_json::Value {
    let mut json = serde_json::json!({
        "input": source,
        "samples": id.strain.len(),
        "tau": id.tau,
        "known": id.known,
    });
    let more = match &id.fit {
        Fitted::Beam(f) => {
            let beam = f.beam(&id.known);
            let damping = f.damping();
            serde_json::json!({
                "model": "beam",
                "damping_model": f.damping_model,
                "estimates": f.parameters,
                "standard_errors": f.standard_errors,
                "damping_ratio": f.damping_ratio,
                "damping_ratio_errors": f.damping_ratio_errors,
                "correlation": f.correlation,
                "start": f.start,
                "damping_ratio_mode1": damping.ratio(&beam, 1),
                "natural_frequencies_hz": (1..=id.known.modes)
                    .map(|k| beam.natural_frequency(k) / (2.0 * std::f64::consts::PI))
                    .collect::<Vec<_>>(),
                "normalised_rms": f.normalised_rms,
                "residual_rms": f.residual_rms,
                "strain_offset": f.strain_offset,
                "strain_drift_per_s": f.strain_drift,
                "iterations": f.iterations,
            })
        }
        Fitted::Modal(f) => serde_json::json!({
            "model": "modal",
            "modal": f.modes,
            "standard_errors": {
                "natural_frequency_hz": f.frequency_errors_hz,
                "damping_ratio": f.damping_ratio_errors,
                "static_gain": f.static_gain_errors,
            },
            "start_frequencies_hz": f.start_frequencies_hz,
            "normalised_rms": f.normalised_rms,
            "residual_rms": f.residual_rms,
            "strain_offset": f.strain_offset,
            "strain_drift_per_s": f.strain_drift,
            "iterations": f.iterations,
        }),
    };
    if let (Some(o), serde_json::Value::Object(m)) = (json.as_object_mut(), more) {
        o.extend(m);
    }
    json
}

/// The parameter file of a fit. A modal fit's beam fields hold its uniform-beam
/// equivalent (EI from mode 1 taken as the beam's, xi from its ratio, c from the full
/// static gain), for the record and for tools that read only the beam.
fn params_file(id: &Identified, json: serde_json::Value) -> ParamsFile {
    let h = id.known.gauge_position;
    match &id.fit {
        Fitted::Beam(f) => {
            let file = ParamsFile::new(
                f.beam(&id.known),
                h,
                f.parameters.strain_per_curvature,
                Some(json),
            );
            match &f.damping_ratio {
                Some(z) => file.with_damping_ratios(z),
                None => file,
            }
        }
        Fitted::Modal(f) => {
            let (l, m) = (id.known.length, id.known.mass_per_length);
            let w1 = 2.0 * std::f64::consts::PI * f.modes.natural_frequency_hz[0];
            let b1 = beam::beta_l(1) / l;
            let ei = m * (w1 / (b1 * b1)).powi(2);
            let full: f64 = f.modes.static_gain.iter().sum::<f64>() + f.modes.static_residual;
            let equivalent = beam::Beam {
                length: l,
                ei,
                mass_per_length: m,
                damping: f.modes.damping_ratio[0] * ei / w1,
            };
            let c = (full * ei / (l - h)).abs();
            ParamsFile::new(equivalent, h, c, Some(json)).with_modal(f.modes.clone())
        }
    }
}

pub fn run(a: &IdentifyArgs) -> Result<()> {
    if a.gauge_position.len() > 1 {
        return run_gauges(a);
    }
    super::check_outputs(
        None,
        &[
            ("--write-params", a.write_params.as_deref()),
            ("--plot", a.plot.as_deref()),
        ],
        &[("--input", &a.input)],
    )?;
    let id = fit(a)?;
    let source = a.input.display().to_string();
    let json = fit_json(&id, &source);
    if let Some(path) = &a.write_params {
        params::write(path, &params_file(&id, json.clone()))?;
    }
    if let Some(path) = &a.plot {
        write_text(path, &strain_plot(&id))?;
    }
    if a.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&json).expect("JSON of finite values")
        );
        return Ok(());
    }
    outln!(
        "identified from {source} ({} samples, tau = {} s), N = {} modes, L = {} m, m = {} kg/m, h = {} m:",
        id.strain.len(),
        id.tau,
        id.known.modes,
        id.known.length,
        id.known.mass_per_length,
        id.known.gauge_position
    );
    match &id.fit {
        Fitted::Beam(f) => print_beam(f, &id.known),
        Fitted::Modal(f) => print_modal(f),
    }
    outln!("  (standard errors assume white residuals: a lower bound under model mismatch)");
    Ok(())
}

fn print_beam(f: &Fit, known: &Known) {
    let p = &f.parameters;
    let se = &f.standard_errors;
    outln!("  EI = {:.6e} +/- {:.1e} N m^2", p.ei, se.ei);
    match (&f.damping_ratio, &f.damping_ratio_errors) {
        (Some(z), Some(e)) => {
            for (k, (z, e)) in z.iter().zip(e).enumerate() {
                outln!("  zeta_{} = {z:.5} +/- {e:.1e} (per-mode damping)", k + 1);
            }
        }
        _ => outln!(
            "  xi = {:.6e} +/- {:.1e} N m^2 s (zeta_1 = {:.4})",
            p.damping,
            se.damping,
            f.beam(known).damping_ratio(1)
        ),
    }
    outln!(
        "  c  = {:.6e} +/- {:.1e} m",
        p.strain_per_curvature,
        se.strain_per_curvature
    );
    outln!(
        "  strain prediction: normalised RMS {:.4}, residual RMS {:.3e}, {} iterations",
        f.normalised_rms,
        f.residual_rms,
        f.iterations
    );
}

fn print_modal(f: &ModalFit) {
    let m = &f.modes;
    for k in 0..m.modes() {
        outln!(
            "  mode {}: f = {:.4} +/- {:.1e} Hz, zeta = {:.5} +/- {:.1e}, static gain {:.4e} +/- {:.1e} strain/N",
            k + 1,
            m.natural_frequency_hz[k],
            f.frequency_errors_hz[k],
            m.damping_ratio[k],
            f.damping_ratio_errors[k],
            m.static_gain[k],
            f.static_gain_errors[k]
        );
    }
    outln!(
        "  static residual of the modes not fitted: {:.4e} strain/N",
        m.static_residual
    );
    outln!(
        "  strain prediction: normalised RMS {:.4}, residual RMS {:.3e}, {} iterations",
        f.normalised_rms,
        f.residual_rms,
        f.iterations
    );
}

/// Measured against predicted strain (the seed's Fig. 9), and the force (Fig. 8).
pub fn strain_plot(id: &Identified) -> String {
    let series = |name: &str, y: &[f64]| Series {
        name: name.into(),
        x: id.time.clone(),
        y: y.to_vec(),
    };
    let force = Panel {
        title: "hammer force (Fig. 8)".into(),
        xlabel: "time [s]".into(),
        ylabel: "force [N]".into(),
        series: vec![series("hammer", &id.force)],
        ..Panel::default()
    };
    let strain = Panel {
        title: format!(
            "strain: measured and predicted by the fitted {}-mode model (Fig. 9), normalised RMS {:.3}",
            id.known.modes,
            id.fit.normalised_rms()
        ),
        xlabel: "time [s]".into(),
        ylabel: "strain [1]".into(),
        series: vec![
            series("measured", &id.strain),
            series("predicted", id.fit.predicted()),
        ],
        ..Panel::default()
    };
    plot::render(&[force, strain])
}

/// `identify` with several gauges: EI, the damping and every c_i (beam model only).
fn run_gauges(a: &IdentifyArgs) -> Result<()> {
    super::check_outputs(
        None,
        &[("--write-params", a.write_params.as_deref())],
        &[("--input", &a.input)],
    )?;
    if a.plot.is_some() {
        return Err(Error::Refused(
            "several gauges are fitted without --plot (the plot shows one gauge); drop --plot, \
             or fit one gauge's column"
                .into(),
        ));
    }
    let steel = beam::steel();
    let modes = check_count("--modes", a.modes, 1, MAX_MODES)?;
    let known = crate::identification::gauges::KnownGauges {
        length: crate::validate::Bound::POSITIVE.check(
            "--length",
            a.length.unwrap_or(steel.beam.length),
            "m",
        )?,
        mass_per_length: crate::validate::Bound::POSITIVE.check(
            "--mass-per-length",
            a.mass_per_length.unwrap_or(steel.beam.mass_per_length),
            "kg/m",
        )?,
        positions: a.gauge_position.clone(),
        modes,
    };
    let name = a.input.display().to_string();
    let p = known.positions.len();
    let (_, mut cols, tau) = super::read_strain_columns(&a.input, &["force"], p, &a.record)?;
    let force = cols.remove(0);
    if a.model == ModelKind::Modal {
        return run_gauges_modal(a, &known, &name, tau, &force, &cols);
    }
    let damping = match a.damping_model {
        DampingChoice::Structural => DampingModel::Structural,
        DampingChoice::Ratios => DampingModel::Ratios,
        DampingChoice::Auto => DampingModel::Auto,
    };
    let fit = crate::identification::gauges::identify_gauges(&known, tau, &force, &cols, damping)?;
    let limit =
        crate::validate::Bound::POSITIVE.check("--max-normalised-rms", a.max_normalised_rms, "")?;
    if fit.normalised_rms_all > limit {
        return Err(Error::Numerical(format!(
            "the fit explains the gauges only to a normalised RMS of {:?} (limit {limit}); \
             check L, m and the gauge positions",
            fit.normalised_rms
        )));
    }
    let json = serde_json::json!({
        "input": name,
        "samples": force.len(),
        "tau": tau,
        "known": known,
        "model": "beam",
        "fit": fit,
    });
    if let Some(path) = &a.write_params {
        let beam = fit.beam(&known);
        let mut file = ParamsFile::new(
            beam,
            known.positions[0],
            fit.strain_per_curvature[0].abs(),
            Some(json.clone()),
        );
        if let Some(z) = &fit.damping_ratio {
            file = file.with_damping_ratios(z);
        }
        file.gauges = Some(
            known
                .positions
                .iter()
                .zip(&fit.strain_per_curvature)
                .map(|(h, c)| crate::model::multi::Gauge {
                    position: *h,
                    strain_per_curvature: *c,
                })
                .collect(),
        );
        params::write(path, &file)?;
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&json).expect("finite"));
    } else {
        outln!(
            "identified from {name} ({} samples, tau = {tau} s), N = {modes}, {p} gauges:",
            force.len()
        );
        outln!("  EI = {:.6e} +/- {:.1e} N m^2", fit.ei, fit.ei_error);
        match &fit.damping_ratio {
            Some(z) => outln!("  damping ratios {z:?}"),
            None => outln!("  xi = {:.6e} N m^2 s", fit.damping),
        }
        for i in 0..p {
            outln!(
                "  gauge {}: h = {} m, c = {:.6e} +/- {:.1e} m, normalised RMS {:.4}",
                i + 1,
                known.positions[i],
                fit.strain_per_curvature[i],
                fit.strain_per_curvature_errors[i],
                fit.normalised_rms[i]
            );
        }
    }
    Ok(())
}

/// `identify --model modal` with several gauges: the modes shared, each gauge's static
/// gains and residual (identification::modal::identify_modal_gauges).
fn run_gauges_modal(
    a: &IdentifyArgs,
    known: &crate::identification::gauges::KnownGauges,
    name: &str,
    tau: f64,
    force: &[f64],
    strains: &[Vec<f64>],
) -> Result<()> {
    refuse_beam_starts(a)?;
    let modes = check_count("--modes", a.modes, 1, MAX_FIT_MODES)?;
    let start = (!a.start_frequency.is_empty()).then_some(a.start_frequency.as_slice());
    let columns: Vec<&[f64]> = strains.iter().map(|c| c.as_slice()).collect();
    let fit =
        crate::identification::modal::identify_modal_gauges(tau, force, &columns, modes, start)?;
    let nrms: Vec<f64> = std::iter::once(fit.normalised_rms)
        .chain(fit.further_gauges.iter().map(|g| g.normalised_rms))
        .collect();
    let limit =
        crate::validate::Bound::POSITIVE.check("--max-normalised-rms", a.max_normalised_rms, "")?;
    if nrms.iter().any(|r| *r > limit) {
        return Err(Error::Numerical(format!(
            "the {modes}-mode modal fit explains the gauges only to normalised RMS {nrms:.3?} \
             (limit {limit}), ending at f = {:?} Hz: give the resonances with \
             --start-frequency, or fit another number of modes",
            fit.modes.natural_frequency_hz
        )));
    }
    let gain_errors: Vec<&[f64]> = std::iter::once(fit.static_gain_errors.as_slice())
        .chain(
            fit.further_gauges
                .iter()
                .map(|g| g.static_gain_errors.as_slice()),
        )
        .collect();
    let json = serde_json::json!({
        "input": name,
        "samples": force.len(),
        "tau": tau,
        "known": known,
        "model": "modal",
        "modal": fit.modes,
        "standard_errors": {
            "natural_frequency_hz": fit.frequency_errors_hz,
            "damping_ratio": fit.damping_ratio_errors,
            "static_gain": gain_errors,
        },
        "start_frequencies_hz": fit.start_frequencies_hz,
        "normalised_rms": nrms,
        "iterations": fit.iterations,
        "gauges": std::iter::once(serde_json::json!({
            "residual_rms": fit.residual_rms,
            "strain_offset": fit.strain_offset,
            "strain_drift_per_s": fit.strain_drift,
        }))
        .chain(fit.further_gauges.iter().map(|g| serde_json::json!({
            "residual_rms": g.residual_rms,
            "strain_offset": g.strain_offset,
            "strain_drift_per_s": g.strain_drift,
        })))
        .collect::<Vec<_>>(),
    });
    if let Some(path) = &a.write_params {
        params::write(path, &modal_params_file(known, &fit.modes, json.clone()))?;
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&json).expect("finite"));
        return Ok(());
    }
    outln!(
        "identified from {name} ({} samples, tau = {tau} s): {modes}-mode modal model of {} gauges",
        force.len(),
        columns.len()
    );
    let m = &fit.modes;
    for k in 0..m.modes() {
        outln!(
            "  mode {}: f = {:.4} +/- {:.1e} Hz, zeta = {:.5} +/- {:.1e}",
            k + 1,
            m.natural_frequency_hz[k],
            fit.frequency_errors_hz[k],
            m.damping_ratio[k],
            fit.damping_ratio_errors[k],
        );
    }
    for (i, h) in known.positions.iter().enumerate() {
        let (g, d) = m.gauge(i);
        let gains: Vec<String> = g
            .iter()
            .zip(gain_errors[i])
            .map(|(v, e)| format!("{v:.4e} +/- {e:.1e}"))
            .collect();
        outln!(
            "  gauge {} (h = {h} m): static gains [{}] strain/N, residual {d:.4e} strain/N, \
             normalised RMS {:.4}",
            i + 1,
            gains.join(", "),
            nrms[i]
        );
    }
    Ok(())
}

/// The parameter file of a modal fit of several gauges: the modes, every gauge at its
/// position with the uniform-beam equivalent of its full static gain (as for one gauge),
/// and gauge 1's modes under the FMU's names (the FMU's modal model is one gauge's).
fn modal_params_file(
    known: &crate::identification::gauges::KnownGauges,
    modal: &crate::model::ExperimentalModes,
    json: serde_json::Value,
) -> ParamsFile {
    let (l, m) = (known.length, known.mass_per_length);
    let w1 = 2.0 * std::f64::consts::PI * modal.natural_frequency_hz[0];
    let b1 = beam::beta_l(1) / l;
    let ei = m * (w1 / (b1 * b1)).powi(2);
    let equivalent = beam::Beam {
        length: l,
        ei,
        mass_per_length: m,
        damping: modal.damping_ratio[0] * ei / w1,
    };
    let c = |i: usize| {
        let (g, d) = modal.gauge(i);
        (g.iter().sum::<f64>() + d) * ei / (l - known.positions[i])
    };
    let mut file = ParamsFile::new(equivalent, known.positions[0], c(0).abs(), Some(json))
        .with_modal(modal.clone());
    file.gauges = Some(
        known
            .positions
            .iter()
            .enumerate()
            .map(|(i, h)| crate::model::multi::Gauge {
                position: *h,
                strain_per_curvature: c(i),
            })
            .collect(),
    );
    file
}

/// The beam model's start flags, refused for the modal model.
fn refuse_beam_starts(a: &IdentifyArgs) -> Result<()> {
    let beam_flags = [
        ("--start-ei", a.start_ei.is_some()),
        ("--start-damping", a.start_damping.is_some()),
        (
            "--start-strain-per-curvature",
            a.start_strain_per_curvature.is_some(),
        ),
    ];
    match beam_flags.iter().find(|(_, given)| *given) {
        Some((flag, _)) => Err(Error::Refused(format!(
            "{flag} starts the beam model; the modal model takes --start-frequency \
             (or give --model beam)"
        ))),
        None => Ok(()),
    }
}
