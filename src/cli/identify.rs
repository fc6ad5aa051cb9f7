//! `dynfts identify`: fit EI, xi and c to a hammer test (time,force,strain).

use super::write_text;
use clap::Args;
use dynfts::beam;
use dynfts::error::{Error, Result};
use dynfts::identification::{Fit, Known, identify};
use dynfts::io::params::{self, ParamsFile};
use dynfts::io::plot::{self, Panel, Series};
use dynfts::io::record::read_named_columns_at;
use dynfts::model::MAX_MODES;
use dynfts::validate::check_count;

#[derive(Args, Debug)]
pub struct IdentifyArgs {
    /// CSV with the columns time, force [N] and strain (others are ignored), uniformly
    /// sampled: what `dynfts simulate --csv` and a rig record.
    #[arg(long)]
    pub input: std::path::PathBuf,
    /// Modes N of the fitted model.
    #[arg(long, default_value_t = 3, allow_negative_numbers = true)]
    pub modes: i64,
    /// Measured length L [m]. Default: the steel preset's 0.2 m.
    #[arg(long, allow_negative_numbers = true)]
    pub length: Option<f64>,
    /// Measured mass per unit length m [kg/m]. Default: the steel preset's.
    #[arg(long, allow_negative_numbers = true)]
    pub mass_per_length: Option<f64>,
    /// Measured gauge position h [m]. Default: the steel preset's 0.1 m.
    #[arg(long, allow_negative_numbers = true)]
    pub gauge_position: Option<f64>,
    /// Starting EI [N m^2]. Default: from the strain's strongest resonance as mode 1.
    #[arg(long, allow_negative_numbers = true)]
    pub start_ei: Option<f64>,
    /// Starting xi [N m^2 s]. Default: 1 % damping on mode 1.
    #[arg(long, allow_negative_numbers = true)]
    pub start_damping: Option<f64>,
    /// Starting c [m]. Default: the least-squares gain at the starting EI and xi.
    #[arg(long, allow_negative_numbers = true)]
    pub start_strain_per_curvature: Option<f64>,
    /// Largest normalised RMS of the strain prediction accepted as a fit; above it the fit
    /// has found a wrong minimum (or the model cannot describe the record) and is refused.
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true)]
    pub max_normalised_rms: f64,
    /// The sampling rate [Hz], overriding the timestamps (jittered, coarse or in another
    /// unit): sample j is at the first time plus j / rate.
    #[arg(long)]
    pub sample_rate: Option<f64>,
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

/// The record, the fit and what was known.
pub struct Identified {
    pub time: Vec<f64>,
    pub force: Vec<f64>,
    pub strain: Vec<f64>,
    pub tau: f64,
    pub known: Known,
    pub fit: Fit,
}

/// Reads the record and fits it.
pub fn fit(a: &IdentifyArgs) -> Result<Identified> {
    let steel = beam::steel();
    let modes = check_count("--modes", a.modes, 1, MAX_MODES)?;
    let known = Known {
        length: a.length.unwrap_or(steel.beam.length),
        mass_per_length: a.mass_per_length.unwrap_or(steel.beam.mass_per_length),
        gauge_position: a.gauge_position.unwrap_or(steel.gauge_position),
        modes,
    };
    dynfts::validate::Bound::POSITIVE.check("--length", known.length, "m")?;
    dynfts::validate::Bound::POSITIVE.check("--mass-per-length", known.mass_per_length, "kg/m")?;
    dynfts::validate::Bound::open(0.0, known.length).check(
        "--gauge-position",
        known.gauge_position,
        "m (the open interval (0, L))",
    )?;
    let name = a.input.display().to_string();
    let file = std::fs::File::open(&a.input).map_err(|e| Error::Io(format!("{name}: {e}")))?;
    let (time, mut cols, tau) = read_named_columns_at(
        &name,
        std::io::BufReader::new(file),
        &["force", "strain"],
        a.sample_rate,
    )?;
    if let Some(w) = dynfts::io::record::time_unit_warning(tau) {
        eprintln!("warning: {name}: {w}");
    }
    let strain = cols.pop().expect("two columns");
    let force = cols.pop().expect("two columns");
    let start = match (a.start_ei, a.start_damping, a.start_strain_per_curvature) {
        (None, None, None) => None,
        (ei, damping, c) => Some(dynfts::identification::complete_start(
            &known, tau, &force, &strain, ei, damping, c,
        )?),
    };
    let fit = identify(&known, tau, &force, &strain, start).map_err(|e| match e {
        Error::Data { message, .. } => Error::Data {
            source: name.clone(),
            line: 0,
            message,
        },
        other => other,
    })?;
    let limit = dynfts::validate::Bound::POSITIVE.check(
        "--max-normalised-rms",
        a.max_normalised_rms,
        "",
    )?;
    if fit.normalised_rms > limit {
        let p = fit.parameters;
        return Err(Error::Numerical(format!(
            "the fit did not converge to the beam: it ended at EI = {:.4e} N m^2, xi = {:.3e} \
             N m^2 s, c = {:.3e} m with a normalised RMS of {:.3} (limit {limit}), so the \
             {}-mode model explains only {:.0} % of the strain. A start off by a mode does \
             this: omit the --start-* flags or start nearer the beam's values; check L, m \
             and h",
            p.ei,
            p.damping,
            p.strain_per_curvature,
            fit.normalised_rms,
            known.modes,
            100.0 * (1.0 - fit.normalised_rms * fit.normalised_rms).max(0.0)
        )));
    }
    Ok(Identified {
        time,
        force,
        strain,
        tau,
        known,
        fit,
    })
}

/// The fit as JSON (also the parameter file's provenance).
pub fn fit_json(id: &Identified, source: &str) -> serde_json::Value {
    let f = &id.fit;
    let beam = f.beam(&id.known);
    serde_json::json!({
        "input": source,
        "samples": id.strain.len(),
        "tau": id.tau,
        "known": id.known,
        "estimates": f.parameters,
        "standard_errors": f.standard_errors,
        "correlation": f.correlation,
        "start": f.start,
        "damping_ratio_mode1": beam.damping_ratio(1),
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

pub fn run(a: &IdentifyArgs) -> Result<()> {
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
    let f = &id.fit;
    if let Some(path) = &a.write_params {
        let file = ParamsFile::new(
            f.beam(&id.known),
            id.known.gauge_position,
            f.parameters.strain_per_curvature,
            Some(json.clone()),
        );
        params::write(path, &file)?;
    }
    if let Some(path) = &a.plot {
        write_text(path, &strain_plot(&id))?;
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json).expect("JSON of finite values")
        );
    } else {
        let p = &f.parameters;
        let se = &f.standard_errors;
        println!(
            "identified from {source} ({} samples, tau = {} s), N = {} modes, L = {} m, m = {} kg/m, h = {} m:",
            id.strain.len(),
            id.tau,
            id.known.modes,
            id.known.length,
            id.known.mass_per_length,
            id.known.gauge_position
        );
        println!("  EI = {:.6e} +/- {:.1e} N m^2", p.ei, se.ei);
        println!(
            "  xi = {:.6e} +/- {:.1e} N m^2 s (zeta_1 = {:.4})",
            p.damping,
            se.damping,
            f.beam(&id.known).damping_ratio(1)
        );
        println!(
            "  c  = {:.6e} +/- {:.1e} m",
            p.strain_per_curvature, se.strain_per_curvature
        );
        println!(
            "  strain prediction: normalised RMS {:.4}, residual RMS {:.3e}, {} iterations",
            f.normalised_rms, f.residual_rms, f.iterations
        );
        println!("  (standard errors assume white residuals: a lower bound under model mismatch)");
    }
    Ok(())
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
            id.known.modes, id.fit.normalised_rms
        ),
        xlabel: "time [s]".into(),
        ylabel: "strain [1]".into(),
        series: vec![
            series("measured", &id.strain),
            series("predicted", &id.fit.predicted),
        ],
        ..Panel::default()
    };
    plot::render(&[force, strain])
}
