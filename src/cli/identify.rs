//! `dynfts identify`: fit the beam (EI, its damping and c) or an experimental modal model
//! to a hammer test (time,force,strain; several gauges as strain_1..). The flags become an
//! [`crate::app::identify::Request`] and the CSV its record; the fit is printed and written
//! here.

use super::write_text;
use crate::app::config::Spelling;
use crate::app::identify::{
    Fitted, Identified, MomentCalibration, Record, Request, modal_gain_errors, modal_nrms,
};
use crate::error::Result;
use crate::identification::gauges::{BoundaryModel, GaugesFit};
use crate::identification::modal::ModalFit;
use crate::identification::{DampingModel, Fit, Known};
use crate::io::params;
use crate::io::plot::{self, Panel, Series};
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
    /// The beam's grey-box ends, fitted with EI: `auto` (each of the clamp's rotational
    /// and translational springs and the tip body's mass and rotary inertia where the
    /// Bayesian information criterion says the record needs it), `fit` (all four not
    /// given), `ideal` (a rigid clamp and a free tip). Default: `auto` for several
    /// gauges, `ideal` for one (whose results stay as they were unless asked).
    #[arg(long, value_enum)]
    pub boundary: Option<BoundaryChoice>,
    /// The clamp's rotational stiffness k_r [N m/rad] (`inf`: rigid), given instead of
    /// fitted.
    #[arg(long, allow_hyphen_values = true)]
    pub clamp_rotation_stiffness: Option<f64>,
    /// The clamp's translational stiffness k_t [N/m] (`inf`: rigid), given instead of
    /// fitted.
    #[arg(long, allow_hyphen_values = true)]
    pub clamp_translation_stiffness: Option<f64>,
    /// The tip body's mass M [kg], given instead of fitted.
    #[arg(long, allow_hyphen_values = true)]
    pub tip_mass: Option<f64>,
    /// The tip body's rotary inertia about the beam's end J [kg m^2], given instead of
    /// fitted.
    #[arg(long, allow_hyphen_values = true)]
    pub tip_inertia: Option<f64>,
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
    /// `--model modal`: a static moment calibration that commissions the tip moment: a
    /// CSV with the columns moment [N m] and each gauge's strain (strain_1.., as the
    /// record), one row per known static moment, such as a weight on a lever arm. Each
    /// gauge's static strain per N m is fitted from it; how the moment drives each mode
    /// comes from the grey-box beam fitted to the same hammer record.
    #[arg(long)]
    pub moment_calibration: Option<std::path::PathBuf>,
    /// Largest normalised RMS of the strain prediction accepted as a fit; above it the fit
    /// has found a wrong minimum (or the model cannot describe the record) and is refused.
    #[arg(long, default_value_t = 0.2, allow_hyphen_values = true)]
    pub max_normalised_rms: f64,
    #[command(flatten)]
    pub record: super::RecordArgs,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Plot the measured against the predicted strain at each gauge (SVG).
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

/// `--boundary`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum BoundaryChoice {
    Auto,
    Fit,
    Ideal,
}

/// `--damping-model`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum DampingChoice {
    Structural,
    Ratios,
    Auto,
}

impl IdentifyArgs {
    /// The flags as the library's request.
    pub fn request(&self) -> Result<Request> {
        Ok(Request {
            modes: self.modes,
            model: match self.model {
                ModelKind::Beam => crate::app::identify::ModelKind::Beam,
                ModelKind::Modal => crate::app::identify::ModelKind::Modal,
            },
            damping_model: match self.damping_model {
                DampingChoice::Structural => DampingModel::Structural,
                DampingChoice::Ratios => DampingModel::Ratios,
                DampingChoice::Auto => DampingModel::Auto,
            },
            boundary: self.boundary_model()?,
            start_frequency: self.start_frequency.clone(),
            length: self.length,
            mass_per_length: self.mass_per_length,
            gauge_position: self.gauge_position.clone(),
            start_ei: self.start_ei,
            start_damping: self.start_damping,
            start_strain_per_curvature: self.start_strain_per_curvature,
            max_normalised_rms: self.max_normalised_rms,
            moment_calibration: None,
        })
    }

    /// `--boundary` and the given ends, or None for the default.
    fn boundary_model(&self) -> Result<Option<BoundaryModel>> {
        crate::app::identify::boundary_model(
            self.boundary.map(|b| match b {
                BoundaryChoice::Auto => crate::app::identify::BoundaryChoice::Auto,
                BoundaryChoice::Fit => crate::app::identify::BoundaryChoice::Fit,
                BoundaryChoice::Ideal => crate::app::identify::BoundaryChoice::Ideal,
            }),
            [
                self.clamp_rotation_stiffness,
                self.clamp_translation_stiffness,
                self.tip_mass,
                self.tip_inertia,
            ],
            Spelling::Flags,
        )
    }
}

/// Reads the record --input names and fits it.
pub fn fit(a: &IdentifyArgs) -> Result<Identified> {
    let mut request = a.request()?;
    // N first, as the fit checks it: a wrong --modes is named before the record is read.
    crate::validate::check_count("--modes", a.modes, 1, crate::model::MAX_MODES)?;
    let p = a.gauge_position.len().max(1);
    let (time, mut cols, tau) = if p > 1 {
        super::read_strain_columns(&a.input, &["force"], p, &a.record)?
    } else {
        super::read_record(&a.input, &["force", "strain"], &a.record)?
    };
    let force = cols.remove(0);
    if let Some(path) = &a.moment_calibration {
        let source = path.display().to_string();
        let read =
            crate::io::calibration::read_static_moments(&source, super::console::open(path)?, p)?;
        request.moment_calibration = Some(MomentCalibration {
            source,
            moment: read.moment,
            strain: read.strain,
        });
    }
    let record = Record {
        source: a.input.display().to_string(),
        time,
        force,
        strain: cols,
        tau,
    };
    crate::app::identify::identify(&request, record, Spelling::Flags)
}

pub fn run(a: &IdentifyArgs) -> Result<()> {
    super::check_outputs(
        None,
        &[
            ("--write-params", a.write_params.as_deref()),
            ("--plot", a.plot.as_deref()),
        ],
        &std::iter::once(("--input", a.input.as_path()))
            .chain(
                a.moment_calibration
                    .as_deref()
                    .map(|p| ("--moment-calibration", p)),
            )
            .collect::<Vec<_>>(),
    )?;
    let id = fit(a)?;
    if let Some(path) = &a.write_params {
        params::write(path, &id.params_file())?;
    }
    if let Some(path) = &a.plot {
        write_text(path, &strain_plot(&id))?;
    }
    if a.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&id.report()).expect("JSON of finite values")
        );
        return Ok(());
    }
    let (source, tau, samples) = (&id.record.source, id.record.tau, id.record.force.len());
    let known = &id.known;
    match &id.fit {
        Fitted::Beam(_) | Fitted::Modal(_) => outln!(
            "identified from {source} ({samples} samples, tau = {tau} s), N = {} modes, L = {} m, m = {} kg/m, h = {} m:",
            known.modes,
            known.length,
            known.mass_per_length,
            known.positions[0]
        ),
        Fitted::Gauges(_) => outln!(
            "identified from {source} ({samples} samples, tau = {tau} s), N = {}, {} gauges:",
            known.modes,
            known.positions.len()
        ),
        Fitted::ModalGauges(_) => outln!(
            "identified from {source} ({samples} samples, tau = {tau} s): {}-mode modal model of {} gauges",
            known.modes,
            known.positions.len()
        ),
    }
    match &id.fit {
        Fitted::Beam(f) => print_beam(f, &known.one()),
        Fitted::Modal(f) => print_modal(f),
        Fitted::Gauges(fit) => {
            outln!("  EI = {:.6e} +/- {:.1e} N m^2", fit.ei, fit.ei_error);
            match &fit.damping_ratio {
                Some(z) => outln!("  damping ratios {z:?}"),
                None => outln!("  xi = {:.6e} N m^2 s", fit.damping),
            }
            for i in 0..known.positions.len() {
                outln!(
                    "  gauge {}: h = {} m, c = {:.6e} +/- {:.1e} m, normalised RMS {:.4}",
                    i + 1,
                    known.positions[i],
                    fit.strain_per_curvature[i],
                    fit.strain_per_curvature_errors[i],
                    fit.normalised_rms[i]
                );
            }
            print_boundary(fit);
            return Ok(());
        }
        Fitted::ModalGauges(fit) => {
            print_modal_gauges(fit, &known.positions);
            print_moment(&id);
            return Ok(());
        }
    }
    print_moment(&id);
    outln!("  (standard errors assume white residuals: a lower bound under model mismatch)");
    Ok(())
}

/// The grey-box ends: each as a stiffness or a body, with its standard error where
/// fitted, and what the record cannot separate.
fn print_boundary(fit: &GaugesFit) {
    let (b, e) = (&fit.boundary, &fit.boundary_errors);
    let fitted = |name: &str| fit.boundary_fitted.iter().any(|f| f == name);
    if b.is_ideal() && fit.boundary_fitted.is_empty() {
        outln!("  ends: a rigid clamp and a free tip (the record needs no more)");
        return;
    }
    // A stiffness k = 1/C has the standard error se(C) / C^2.
    let stiffness = |c: f64, se: f64, name: &str, unit: &str| {
        if c == 0.0 {
            "rigid".to_string()
        } else if fitted(name) {
            format!("{:.4e} +/- {:.1e} {unit}", 1.0 / c, se / (c * c))
        } else {
            format!("{:.4e} {unit} (given)", 1.0 / c)
        }
    };
    let body = |v: f64, se: f64, name: &str, unit: &str| {
        if fitted(name) {
            format!("{v:.4e} +/- {se:.1e} {unit}")
        } else {
            format!("{v:.4e} {unit} (given)")
        }
    };
    outln!(
        "  clamp: k_r = {}, k_t = {}",
        stiffness(
            b.clamp_rotation_compliance,
            e.clamp_rotation_compliance,
            "clampRotationCompliance",
            "N m/rad"
        ),
        stiffness(
            b.clamp_translation_compliance,
            e.clamp_translation_compliance,
            "clampTranslationCompliance",
            "N/m"
        )
    );
    outln!(
        "  tip body: M = {}, J = {}",
        body(b.tip_mass, e.tip_mass, "tipMass", "kg"),
        body(b.tip_inertia, e.tip_inertia, "tipInertia", "kg m^2")
    );
    for pair in &fit.inseparable {
        outln!("  the record cannot separate {pair}");
    }
}

/// The moment's commissioning: each gauge's static gain with its lever arm against the
/// geometry's, and each mode's slope per deflection with the beam that gave it.
fn print_moment(id: &Identified) {
    let Some(m) = &id.moment else { return };
    outln!("  moment, from the static calibration {}:", m.calibration);
    for (i, h) in id.known.positions.iter().enumerate() {
        outln!(
            "    gauge {}: {:.6e} +/- {:.1e} strain/(N m), lever arm S_force/S_moment = {:.4} m (L - h = {:.4} m)",
            i + 1,
            m.fit.static_gain[i],
            m.fit.static_gain_errors[i],
            m.lever_arm[i],
            id.known.length - h
        );
    }
    outln!(
        "    slope per deflection of each mode {:.4?} 1/m, from the grey-box beam fitted to the hammer record (its modes at {:.2?} Hz)",
        m.slope_per_deflection,
        m.beam_frequency_hz
    );
}

fn print_modal_gauges(fit: &ModalFit, positions: &[f64]) {
    let m = &fit.modes;
    let (nrms, gain_errors) = (modal_nrms(fit), modal_gain_errors(fit));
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
    for (i, h) in positions.iter().enumerate() {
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

/// Measured against predicted strain at each gauge (the seed's Fig. 9), and the force
/// (Fig. 8).
pub fn strain_plot(id: &Identified) -> String {
    let series = |name: &str, y: &[f64]| Series {
        name: name.into(),
        x: id.record.time.clone(),
        y: y.to_vec(),
    };
    let force = Panel {
        title: "hammer force (Fig. 8)".into(),
        xlabel: "time [s]".into(),
        ylabel: "force [N]".into(),
        series: vec![series("hammer", &id.record.force)],
        ..Panel::default()
    };
    let predicted = id.fit.predicted();
    let mut panels = vec![force];
    for (i, (y, rms)) in predicted.iter().enumerate() {
        // One gauge keeps the seed's title; several name theirs.
        let title = if predicted.len() == 1 {
            format!(
                "strain: measured and predicted by the fitted {}-mode model (Fig. 9), normalised RMS {:.3}",
                id.known.modes, rms
            )
        } else {
            format!(
                "gauge {} (h = {} m): measured and predicted strain by the fitted {}-mode model, normalised RMS {:.3}",
                i + 1,
                id.known.positions[i],
                id.known.modes,
                rms
            )
        };
        panels.push(Panel {
            title,
            xlabel: "time [s]".into(),
            ylabel: "strain [1]".into(),
            series: vec![
                series("measured", &id.record.strain[i]),
                series("predicted", y),
            ],
            ..Panel::default()
        });
    }
    plot::render(&panels)
}
