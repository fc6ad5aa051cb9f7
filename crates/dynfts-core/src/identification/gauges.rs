//! `identify` with several gauges: EI, the damping (xi or per-mode ratios) and every
//! gauge's factor c_i from one hammer record (the moment zero), by the beam fit's
//! output-error least squares on all gauges at once.
//!
//! Each gauge's residual (less its own line, for offsets and drift) is divided by the
//! size of that gauge's strain, so gauges of different sensitivity weigh alike. The
//! factors are fitted as `ln |c_i|` with the sign of the start's least-squares gain (a
//! gauge on the other surface reads negative).

use super::{
    DampingModel, Known, ParameterCovariance, Parameters, check_record, complete_start, detrended,
    lm, logistic, logit,
};
use crate::beam::{Beam, beta_l};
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
    /// Iterations taken.
    pub iterations: usize,
    /// The parameters' covariance in their own units (EI, xi or the ratios, each c).
    #[serde(skip)]
    pub covariance: ParameterCovariance,
}

impl GaugesFit {
    /// The fitted beam with the known L and m.
    pub fn beam(&self, known: &KnownGauges) -> Beam {
        Beam {
            length: known.length,
            ei: self.ei,
            mass_per_length: known.mass_per_length,
            damping: self.damping,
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

/// Fits EI, the damping and every c_i (module docs) to a record of `strains` (one per
/// gauge) under `force`.
pub fn identify_gauges(
    known: &KnownGauges,
    tau: f64,
    force: &[f64],
    strains: &[Vec<f64>],
    damping: DampingModel,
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
    let b1 = beta_l(1) / known.length;
    let omega1 = |ei: f64| b1 * b1 * (ei / known.mass_per_length).sqrt();
    let fit_one = |ratios: bool| -> Result<GaugesFit> {
        let z1 = s1.damping * omega1(s1.ei) / s1.ei;
        let mut v = vec![s1.ei.ln()];
        if ratios {
            v.extend(std::iter::repeat_n(logit(z1.min(0.5)), known.modes));
        } else {
            v.push(s1.damping.ln());
        }
        v.extend(c.iter().map(|c| c.abs().ln()));
        let k = v.len() - p;
        let unpack = |v: &DVector<f64>| -> (f64, Damping, f64, Vec<f64>) {
            let ei = v[0].exp();
            let (damping, xi) = if ratios {
                let z: Vec<f64> = (1..k).map(|i| logistic(v[i])).collect();
                let xi = z[0] * ei / omega1(ei);
                (Damping::Ratios(z), xi)
            } else {
                (Damping::Structural, v[1].exp())
            };
            let cs = (0..p).map(|i| signs[i] * v[k + i].exp()).collect();
            (ei, damping, xi, cs)
        };
        let residual = |v: &DVector<f64>| -> Option<DVector<f64>> {
            let (ei, damping, xi, cs) = unpack(v);
            let beam = Beam {
                length: known.length,
                ei,
                mass_per_length: known.mass_per_length,
                damping: xi,
            };
            let mut out = Vec::with_capacity(p * force.len());
            for i in 0..p {
                let m =
                    ModalModel::with_damping(&beam, known.positions[i], 1.0, known.modes, &damping)
                        .ok()?;
                let y = Plant::new(&m, tau, Hold::First).ok()?.simulate(force);
                let r = detrended(strains[i].iter().zip(&y).map(|(s, u)| s - cs[i] * u));
                out.extend(r.into_iter().map(|e| e / norms[i]));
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
        let (ei, damping, xi, cs) = unpack(&min.p);
        let cs_fitted = cs.clone();
        let n = force.len();
        let per: Vec<f64> = (0..p).map(|i| min.r.rows(i * n, n).norm()).collect();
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
            strain_per_curvature: cs.clone(),
            normalised_rms: per,
            normalised_rms_all: (min.cost / p as f64).sqrt(),
            iterations: min.iterations,
            covariance: ParameterCovariance::of_fit(
                &cov,
                ei,
                xi,
                match &damping {
                    Damping::Ratios(z) => Some(z.as_slice()),
                    Damping::Structural => None,
                },
                &cs_fitted,
            ),
        })
    };
    match damping {
        DampingModel::Structural => fit_one(false),
        DampingModel::Ratios => fit_one(true),
        DampingModel::Auto => {
            let n = (p * force.len()) as f64;
            let bic = |f: &GaugesFit, k: usize| {
                n * (f.normalised_rms_all * f.normalised_rms_all / n)
                    .max(1e-300)
                    .ln()
                    + k as f64 * n.ln()
            };
            match (fit_one(false), fit_one(true)) {
                (Ok(a), Ok(b)) => Ok(if bic(&b, known.modes + 1 + p) < bic(&a, 2 + p) {
                    b
                } else {
                    a
                }),
                (Ok(a), Err(_)) => Ok(a),
                (Err(_), Ok(b)) => Ok(b),
                (Err(e), Err(_)) => Err(e),
            }
        }
    }
}
