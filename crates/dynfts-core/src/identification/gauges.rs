//! `identify` with several gauges (or one with its ends asked for): EI, the damping (xi
//! or per-mode ratios), every gauge's factor c_i and the grey-box ends (a compliant
//! clamp's two springs, a tip body's mass and rotary inertia) from one hammer record (the
//! moment zero), by output-error least squares on all gauges at once.
//!
//! The ends are fitted where asked, or by forward selection on the Bayesian information
//! criterion; the pairs of parameters the record cannot separate are reported. Each
//! candidate starts twice, from the fit without it and from that fit
//! updated to the record's experimental modal model (its frequencies and per-gauge static
//! gains, weighted by their standard errors), and keeps the better: from the ideal beam
//! alone, output error settles with the clamp's give absorbed into EI.
//!
//! Each gauge's residual (less its own line, for offsets and drift) is divided by the
//! size of that gauge's strain, so gauges of different sensitivity weigh alike. The
//! factors are fitted as `ln |c_i|` with the sign of the start's least-squares gain (a
//! gauge on the other surface reads negative).

use super::modal::{ModalFit, identify_modal_gauges};
use super::{
    DampingModel, Known, ParameterCovariance, Parameters, check_record, complete_start, detrended,
    lm, logistic, logit,
};
use crate::beam::{Beam, Boundary, beta_l};
use crate::error::{Error, Result};
use crate::model::sampled::{Hold, Plant};
use crate::model::{Damping, ModalModel};
use crate::validate::Bound;
use nalgebra::DVector;

/// What is measured directly, with every gauge's position.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct KnownGauges {
    /// Length L \[m\].
    pub length: f64,
    /// Mass per unit length m [kg/m].
    pub mass_per_length: f64,
    /// Gauge positions h_i \[m\].
    pub positions: Vec<f64>,
    /// Modes N of the fitted model.
    pub modes: usize,
}

impl KnownGauges {
    /// Gauge 1's measurements: what a one-gauge fit knows.
    pub fn one(&self) -> super::Known {
        super::Known {
            length: self.length,
            mass_per_length: self.mass_per_length,
            gauge_position: self.positions[0],
            modes: self.modes,
        }
    }
}

/// The result of [`identify_gauges`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct GaugesFit {
    /// EI [N m^2].
    pub ei: f64,
    /// xi [N m^2 s] (with ratios: the xi of mode 1's ratio).
    pub damping: f64,
    /// Per-mode ratios \[1\], when fitted.
    pub damping_ratio: Option<Vec<f64>>,
    /// The damping model fitted.
    pub damping_model: DampingModel,
    /// Every gauge's factor c_i \[m\].
    pub strain_per_curvature: Vec<f64>,
    /// Standard errors of EI [N m^2] and the c_i \[m\].
    pub ei_error: f64,
    /// See `ei_error`.
    pub strain_per_curvature_errors: Vec<f64>,
    /// The normalised RMS of each gauge's prediction, and of all together \[1\].
    pub normalised_rms: Vec<f64>,
    /// See `normalised_rms`.
    pub normalised_rms_all: f64,
    /// The grey-box ends: fitted where `boundary_fitted` names them, given otherwise.
    pub boundary: Boundary,
    /// Standard errors of the fitted ends (0 where not fitted), in their units.
    pub boundary_errors: Boundary,
    /// The ends' parameters fitted ([`BOUNDARY_NAMES`]).
    pub boundary_fitted: Vec<String>,
    /// Pairs of fitted parameters the record cannot separate (|correlation| above
    /// [`INSEPARABLE`]), each with its correlation.
    pub inseparable: Vec<String>,
    /// Iterations taken.
    pub iterations: usize,
    /// The parameters' covariance in their own units (EI, xi or the ratios, each c).
    #[serde(skip)]
    pub covariance: ParameterCovariance,
    /// Each gauge's predicted strain, with the line the fit left to its record
    /// \[strain\].
    #[serde(skip)]
    pub predicted: Vec<Vec<f64>>,
}

impl GaugesFit {
    /// The fitted beam with the known L and m.
    pub fn beam(&self, known: &KnownGauges) -> Beam {
        Beam {
            length: known.length,
            ei: self.ei,
            mass_per_length: known.mass_per_length,
            damping: self.damping,
            boundary: self.boundary,
        }
    }
}

/// The start: gauge 1's (EI from its strongest resonance), then each gauge's
/// least-squares factor at that EI and damping, with its sign.
fn start(
    known: &KnownGauges,
    tau: f64,
    force: &[f64],
    strains: &[Vec<f64>],
) -> Result<(Parameters, Vec<f64>)> {
    let one = |i: usize| Known {
        length: known.length,
        mass_per_length: known.mass_per_length,
        gauge_position: known.positions[i],
        modes: known.modes,
    };
    let s1 = complete_start(&one(0), tau, force, &strains[0], None, None, None)?;
    let mut c = vec![s1.strain_per_curvature];
    for (i, y) in strains.iter().enumerate().skip(1) {
        let unit = Parameters {
            strain_per_curvature: 1.0,
            ..s1
        };
        let y1 = detrended(super::predict(&one(i), &unit, tau, force)?.into_iter());
        let yy = detrended(y.iter().copied());
        let g = y1.iter().zip(&yy).map(|(a, b)| a * b).sum::<f64>()
            / y1.iter().map(|a| a * a).sum::<f64>();
        if !(g.is_finite() && g != 0.0) {
            return Err(Error::Refused(format!(
                "gauge {} does not follow the force (least-squares factor {g:e} at the start)",
                i + 1
            )));
        }
        c.push(g);
    }
    Ok((s1, c))
}

/// The grey-box ends' four parameters, in [`Boundary`]'s order: clamp rotational and
/// translational compliance, tip mass and rotary inertia.
pub const BOUNDARY_NAMES: [&str; 4] = [
    "clampRotationCompliance",
    "clampTranslationCompliance",
    "tipMass",
    "tipInertia",
];

/// How [`identify_gauges`] treats the grey-box ends.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct BoundaryModel {
    /// The ends where a parameter is not fitted (ideal unless given).
    pub given: Boundary,
    /// Which of the four parameters ([`BOUNDARY_NAMES`]) may be fitted.
    pub free: [bool; 4],
    /// Fit only those of `free` that an information criterion says the record needs
    /// (forward selection on the BIC), instead of all of them.
    pub auto: bool,
}

impl BoundaryModel {
    /// The given ends, nothing fitted.
    pub fn given(given: Boundary) -> BoundaryModel {
        BoundaryModel {
            given,
            free: [false; 4],
            auto: false,
        }
    }

    /// Each of the four fitted where the record needs it: the default.
    pub const AUTO: BoundaryModel = BoundaryModel {
        given: Boundary::IDEAL,
        free: [true; 4],
        auto: true,
    };
}

/// Correlation beyond which two fitted parameters are reported as not separated.
pub const INSEPARABLE: f64 = 0.98;

/// Where one fit starts: EI, the damping (xi, or the ratios), each c_i and the ends.
#[derive(Clone, Debug)]
struct Start {
    ei: f64,
    damping: Damping,
    xi: f64,
    cs: Vec<f64>,
    boundary: Boundary,
}

/// What one fit needs of the record.
struct Record<'a> {
    known: &'a KnownGauges,
    tau: f64,
    force: &'a [f64],
    strains: &'a [Vec<f64>],
    norms: Vec<f64>,
    signs: Vec<f64>,
    /// Each boundary parameter's scale (L/EI, L^3/EI, m L, m L^3 at the start's EI): the
    /// fit's coordinate is the logarithm of the parameter over it.
    scales: [f64; 4],
}

impl Record<'_> {
    fn beam(&self, ei: f64, xi: f64, boundary: Boundary) -> Beam {
        Beam {
            length: self.known.length,
            ei,
            mass_per_length: self.known.mass_per_length,
            damping: xi,
            boundary,
        }
    }

    /// xi for mode 1's ratio z1 on `beam`'s first mode.
    fn xi_of(&self, z1: f64, ei: f64, boundary: Boundary) -> f64 {
        let omega1 = self.beam(ei, 0.0, boundary).natural_frequency(1);
        z1 * ei / omega1
    }
}

/// One output-error fit with the damping of `start` (structural or ratios) and the ends'
/// parameters in `free` fitted from `start`'s values.
fn fit_once(rec: &Record, free: [bool; 4], start: &Start) -> Result<GaugesFit> {
    let p = rec.known.positions.len();
    let ratios = matches!(start.damping, Damping::Ratios(_));
    let mut v = vec![start.ei.ln()];
    match &start.damping {
        Damping::Ratios(z) => v.extend(z.iter().map(|z| logit(*z))),
        Damping::Structural => v.push(start.xi.ln()),
    }
    let k = v.len();
    v.extend(start.cs.iter().map(|c| c.abs().ln()));
    let given = Boundary::to_array(&start.boundary);
    let fitted: Vec<usize> = (0..4).filter(|&i| free[i]).collect();
    v.extend(fitted.iter().map(|&i| (given[i] / rec.scales[i]).ln()));
    let unpack = |v: &DVector<f64>| -> (f64, Damping, f64, Vec<f64>, Boundary) {
        let ei = v[0].exp();
        let mut b = given;
        for (j, &i) in fitted.iter().enumerate() {
            b[i] = rec.scales[i] * v[k + p + j].exp();
        }
        let boundary = Boundary::from_array(b);
        let (damping, xi) = if ratios {
            let z: Vec<f64> = (1..k).map(|i| logistic(v[i])).collect();
            let xi = rec.xi_of(z[0], ei, boundary);
            (Damping::Ratios(z), xi)
        } else {
            (Damping::Structural, v[1].exp())
        };
        let cs = (0..p).map(|i| rec.signs[i] * v[k + i].exp()).collect();
        (ei, damping, xi, cs, boundary)
    };
    let residual = |v: &DVector<f64>| -> Option<DVector<f64>> {
        let (ei, damping, xi, cs, boundary) = unpack(v);
        let beam = rec.beam(ei, xi, boundary);
        let mut out = Vec::with_capacity(p * rec.force.len());
        for (i, (&h, c)) in rec.known.positions.iter().zip(&cs).enumerate() {
            let m = ModalModel::with_damping(&beam, h, 1.0, rec.known.modes, &damping).ok()?;
            let y = Plant::new(&m, rec.tau, Hold::First)
                .ok()?
                .simulate(rec.force);
            // The modes beyond N follow the force quasi-statically.
            let d = m.static_residual();
            let r = detrended(
                rec.strains[i]
                    .iter()
                    .zip(&y)
                    .zip(rec.force)
                    .map(|((s, u), f)| s - c * (u + d * f)),
            );
            out.extend(r.into_iter().map(|e| e / rec.norms[i]));
        }
        let r = DVector::from_vec(out);
        r.iter().all(|x| x.is_finite()).then_some(r)
    };
    let describe = |v: &DVector<f64>| format!("{:?}", unpack(v));
    let min = lm::minimise(&residual, DVector::from_vec(v), &describe)?;
    let dof = (min.r.len() - min.p.len()).max(1) as f64;
    let cov = min.jtj.clone().try_inverse().ok_or_else(|| {
        Error::Numerical(
            "the parameters are not identifiable from this record (singular normal \
             equations)"
                .into(),
        )
    })? * (min.cost / dof);
    let se = |i: usize| cov[(i, i)].max(0.0).sqrt();
    let (ei, damping, xi, cs, boundary) = unpack(&min.p);
    let n = rec.force.len();
    let per: Vec<f64> = (0..p).map(|i| min.r.rows(i * n, n).norm()).collect();
    // The residual is each gauge's detrended misfit over its norm.
    let predicted: Vec<Vec<f64>> = (0..p)
        .map(|i| {
            rec.strains[i]
                .iter()
                .zip(min.r.rows(i * n, n).iter())
                .map(|(y, r)| y - r * rec.norms[i])
                .collect()
        })
        .collect();
    let b = Boundary::to_array(&boundary);
    let mut b_err = [0.0; 4];
    for (j, &i) in fitted.iter().enumerate() {
        b_err[i] = b[i] * se(k + p + j);
    }
    // Names of the fit's coordinates, for the pairs it cannot separate.
    let mut names = vec!["EI".to_string()];
    match &damping {
        Damping::Ratios(z) => names.extend((1..=z.len()).map(|k| format!("dampingRatio[{k}]"))),
        Damping::Structural => names.push("damping".into()),
    }
    names.extend((1..=p).map(|i| format!("c[{i}]")));
    names.extend(fitted.iter().map(|&i| BOUNDARY_NAMES[i].to_string()));
    let mut inseparable = Vec::new();
    for a in 0..names.len() {
        for c in a + 1..names.len() {
            let r = cov[(a, c)] / (se(a) * se(c));
            if r.abs() > INSEPARABLE {
                inseparable.push(format!(
                    "{} and {} (correlation {r:.3})",
                    names[a], names[c]
                ));
            }
        }
    }
    let logs: Vec<&str> = fitted.iter().map(|&i| BOUNDARY_NAMES[i]).collect();
    let covariance = ParameterCovariance::of_fit(
        &cov,
        ei,
        xi,
        match &damping {
            Damping::Ratios(z) => Some(z.as_slice()),
            Damping::Structural => None,
        },
        &cs,
        &logs,
    );
    Ok(GaugesFit {
        ei,
        damping: xi,
        damping_ratio: match &damping {
            Damping::Ratios(z) => Some(z.clone()),
            Damping::Structural => None,
        },
        damping_model: if ratios {
            DampingModel::Ratios
        } else {
            DampingModel::Structural
        },
        ei_error: ei * se(0),
        strain_per_curvature_errors: (0..p).map(|i| cs[i].abs() * se(k + i)).collect(),
        strain_per_curvature: cs,
        boundary,
        boundary_errors: Boundary::from_array(b_err),
        boundary_fitted: fitted
            .iter()
            .map(|&i| BOUNDARY_NAMES[i].to_string())
            .collect(),
        inseparable,
        normalised_rms: per,
        normalised_rms_all: (min.cost / p as f64).sqrt(),
        iterations: min.iterations,
        covariance,
        predicted,
    })
}

/// The start of a fit of the ends in `free`, with EI, the factors and those ends fitted
/// to the experimental modal model `modal` of the same record: each mode's natural
/// frequency and each gauge's static gain per mode, weighted by their standard errors,
/// and each gauge's full static gain c_i (L - h_i) / EI. The damping is the modal
/// model's ratios where `start` has ratios. None where the modal fit does not serve.
fn updated_start(rec: &Record, modal: &ModalFit, free: [bool; 4], start: &Start) -> Option<Start> {
    let p = rec.known.positions.len();
    let n = rec.known.modes;
    let m = &modal.modes;
    if m.natural_frequency_hz.len() != n || m.further_gauges.len() + 1 != p {
        return None;
    }
    let two_pi = 2.0 * std::f64::consts::PI;
    let gains = |i: usize| -> (&[f64], f64, &[f64]) {
        if i == 0 {
            (&m.static_gain, m.static_residual, &modal.static_gain_errors)
        } else {
            let g = &m.further_gauges[i - 1];
            (
                &g.static_gain,
                g.static_residual,
                &modal.further_gauges[i - 1].static_gain_errors,
            )
        }
    };
    let given = Boundary::to_array(&start.boundary);
    let fitted: Vec<usize> = (0..4).filter(|&i| free[i]).collect();
    let mut v = vec![start.ei.ln()];
    v.extend(start.cs.iter().map(|c| c.abs().ln()));
    v.extend(fitted.iter().map(|&i| (given[i] / rec.scales[i]).ln()));
    let unpack = |v: &DVector<f64>| {
        let mut b = given;
        for (j, &i) in fitted.iter().enumerate() {
            b[i] = rec.scales[i] * v[1 + p + j].exp();
        }
        let cs: Vec<f64> = (0..p).map(|i| rec.signs[i] * v[1 + i].exp()).collect();
        (v[0].exp(), cs, Boundary::from_array(b))
    };
    let residual = |v: &DVector<f64>| -> Option<DVector<f64>> {
        let (ei, cs, boundary) = unpack(v);
        let beam = rec.beam(ei, 0.0, boundary);
        let modes = beam.modes(n).ok()?;
        let mut r = Vec::with_capacity(n * (p + 1) + p);
        for (k, (omega, _)) in modes.iter().enumerate() {
            let f = m.natural_frequency_hz[k];
            let sigma = modal.frequency_errors_hz[k].max(1e-6 * f);
            r.push((omega / two_pi - f) / sigma);
        }
        let l = rec.known.length;
        for (i, (&h, c)) in rec.known.positions.iter().zip(&cs).enumerate() {
            let (g, d, se) = gains(i);
            let floor = 1e-3 * g.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            for (k, (omega, mode)) in modes.iter().enumerate() {
                let model = c * mode.eval(h)[2] * mode.eval(l)[0] / (omega * omega);
                r.push((model - g[k]) / se[k].max(floor));
            }
            // The full static gain, to 1 % (its residual D has no error of its own).
            let total = g.iter().sum::<f64>() + d;
            r.push((c * (l - h) / ei - total) / (1e-2 * total.abs()).max(floor));
        }
        let r = DVector::from_vec(r);
        r.iter().all(|x| x.is_finite()).then_some(r)
    };
    let describe = |v: &DVector<f64>| format!("{:?}", unpack(v));
    let min = lm::minimise(&residual, DVector::from_vec(v), &describe).ok()?;
    let (ei, cs, boundary) = unpack(&min.p);
    let damping = match &start.damping {
        Damping::Ratios(_) => Damping::Ratios(m.damping_ratio.clone()),
        Damping::Structural => Damping::Structural,
    };
    let xi = match &damping {
        Damping::Ratios(z) => rec.xi_of(z[0], ei, boundary),
        Damping::Structural => start.xi * ei / start.ei,
    };
    Some(Start {
        ei,
        damping,
        xi,
        cs,
        boundary,
    })
}

/// The Bayesian information criterion of a fit on `n` residuals.
fn bic(fit: &GaugesFit, n: usize) -> f64 {
    let params = parameter_count(fit);
    let n = n as f64;
    let ms = fit.normalised_rms_all * fit.normalised_rms_all / n;
    n * ms.max(1e-300).ln() + params as f64 * n.ln()
}

fn parameter_count(fit: &GaugesFit) -> usize {
    1 + fit.damping_ratio.as_ref().map_or(1, |z| z.len())
        + fit.strain_per_curvature.len()
        + fit.boundary_fitted.len()
}

/// The fitted starting values of a boundary parameter that joins a fit: small against
/// its scale, so that the fit starts next to the ends it had.
const BOUNDARY_START: [f64; 4] = [1e-2, 1e-4, 1e-2, 1e-4];

/// The better of two fits by the Bayesian information criterion (the first on a tie),
/// or the one that succeeded.
fn better_of(a: Result<GaugesFit>, b: Result<GaugesFit>, n: usize) -> Result<GaugesFit> {
    match (a, b) {
        (Ok(a), Ok(b)) => Ok(if bic(&b, n) < bic(&a, n) { b } else { a }),
        (Ok(a), Err(_)) => Ok(a),
        (Err(_), Ok(b)) => Ok(b),
        (Err(e), Err(_)) => Err(e),
    }
}

/// The fit with the ideal (or given) ends: each damping model `damping` allows, from
/// gauge 1's start `s1` and the factors `c`.
fn fit_without_ends(
    rec: &Record,
    s1: &Parameters,
    c: &[f64],
    given: Boundary,
    damping: DampingModel,
) -> Result<GaugesFit> {
    let known = rec.known;
    let b1 = beta_l(1) / known.length;
    let omega1 = |ei: f64| b1 * b1 * (ei / known.mass_per_length).sqrt();
    let z1 = s1.damping * omega1(s1.ei) / s1.ei;
    let first = |ratios: bool| {
        let start = Start {
            ei: s1.ei,
            damping: if ratios {
                Damping::Ratios(vec![z1.min(0.5); known.modes])
            } else {
                Damping::Structural
            },
            xi: s1.damping,
            cs: c.to_vec(),
            boundary: given,
        };
        fit_once(rec, [false; 4], &start)
    };
    match damping {
        DampingModel::Structural => first(false),
        DampingModel::Ratios => first(true),
        DampingModel::Auto => better_of(first(false), first(true), rec.residuals()),
    }
}

impl Record<'_> {
    /// Residuals of a fit: every gauge's samples.
    fn residuals(&self) -> usize {
        self.known.positions.len() * self.force.len()
    }
}

/// The fit of the ends `boundary` frees, from `base` (the fit without them): each
/// candidate set from two starts, the base's values and the base's updated to the
/// record's experimental modal model, the better kept; under `boundary.auto`, by forward
/// selection on the BIC (the pairs the record cannot separate are reported, not dropped:
/// the predictions are the better for them, their split is not known).
fn fit_ends(rec: &Record, base: GaugesFit, boundary: BoundaryModel) -> Result<GaugesFit> {
    let n = rec.residuals();
    let start_from = |fit: &GaugesFit, free: [bool; 4]| {
        let mut b = Boundary::to_array(&fit.boundary);
        for i in 0..4 {
            if free[i] && b[i] == 0.0 {
                b[i] = BOUNDARY_START[i] * rec.scales[i];
            }
        }
        Start {
            ei: fit.ei,
            damping: fit
                .damping_ratio
                .clone()
                .map_or(Damping::Structural, Damping::Ratios),
            xi: fit.damping,
            cs: fit.strain_per_curvature.clone(),
            boundary: Boundary::from_array(b),
        }
    };
    // Model updating first: output error alone, from the ideal beam, finds a near
    // minimum with the clamp's give in EI.
    let columns: Vec<&[f64]> = rec.strains.iter().map(|c| c.as_slice()).collect();
    let modal = identify_modal_gauges(rec.tau, rec.force, &columns, rec.known.modes, None).ok();
    let fit_set = |from: &GaugesFit, free: [bool; 4]| -> Result<GaugesFit> {
        let plain = start_from(from, free);
        let updated = modal
            .as_ref()
            .and_then(|m| updated_start(rec, m, free, &plain));
        let plain_fit = fit_once(rec, free, &plain);
        match updated {
            Some(u) => better_of(fit_once(rec, free, &u), plain_fit, n),
            None => plain_fit,
        }
    };
    if !boundary.auto {
        return fit_set(&base, boundary.free).map_err(|e| {
            let names: Vec<&str> = (0..4)
                .filter(|&i| boundary.free[i])
                .map(|i| BOUNDARY_NAMES[i])
                .collect();
            let why = match &e {
                Error::Numerical(m) => m.clone(),
                other => other.to_string(),
            };
            Error::Numerical(format!(
                "the ends asked for ({}) do not fit this record: {why}. An end the record \
                 does not show runs to zero; let the criterion choose (boundary auto) or give \
                 its value",
                names.join(", ")
            ))
        });
    }
    // Forward selection: add the parameter that lowers the BIC most, while one does.
    let mut best = base;
    let mut chosen = [false; 4];
    loop {
        let mut round: Option<(GaugesFit, usize)> = None;
        for i in (0..4).filter(|&i| boundary.free[i] && !chosen[i]) {
            let mut free = chosen;
            free[i] = true;
            let Ok(fit) = fit_set(&best, free) else {
                continue;
            };
            let better = |f: &GaugesFit, than: &GaugesFit| bic(f, n) < bic(than, n);
            if better(&fit, &best) && round.as_ref().is_none_or(|(r, _)| better(&fit, r)) {
                round = Some((fit, i));
            }
        }
        let Some((fit, i)) = round else { break };
        best = fit;
        chosen[i] = true;
    }
    Ok(best)
}

/// Fits EI, the damping, every c_i and the grey-box ends that `boundary` frees (module
/// docs) to a record of `strains` (one per gauge) under `force`. The modes beyond N
/// join the prediction as their static strain (the model's static residual times the
/// force): a structure's strain holds every mode.
pub fn identify_gauges(
    known: &KnownGauges,
    tau: f64,
    force: &[f64],
    strains: &[Vec<f64>],
    damping: DampingModel,
    boundary: BoundaryModel,
) -> Result<GaugesFit> {
    let p = known.positions.len();
    if p == 0 || strains.len() != p {
        return Err(Error::InvalidParameter {
            name: "gauges".into(),
            value: format!("{} positions, {} strain columns", p, strains.len()),
            valid: "one strain column per gauge position".into(),
        });
    }
    for (i, (h, y)) in known.positions.iter().zip(strains).enumerate() {
        Bound::open(0.0, known.length).check(&format!("gauge position {}", i + 1), *h, "m")?;
        check_record(tau, force, y)?;
    }
    boundary.given.validate()?;
    let (s1, c) = start(known, tau, force, strains)?;
    let signs: Vec<f64> = c.iter().map(|v| v.signum()).collect();
    let norms: Vec<f64> = strains
        .iter()
        .map(|y| {
            detrended(y.iter().copied())
                .iter()
                .map(|v| v * v)
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    let (l, m) = (known.length, known.mass_per_length);
    let rec = Record {
        known,
        tau,
        force,
        strains,
        norms,
        signs,
        scales: [l / s1.ei, l.powi(3) / s1.ei, m * l, m * l.powi(3)],
    };
    let base = fit_without_ends(&rec, &s1, &c, boundary.given, damping)?;
    if !boundary.free.iter().any(|f| *f) {
        return Ok(base);
    }
    fit_ends(&rec, base, boundary)
}
