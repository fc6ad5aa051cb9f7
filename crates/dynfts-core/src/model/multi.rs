//! Several gauges and loads (the paper's future work): p strain gauges at h_1..h_p with
//! factors c_i, and m tip loads, the force F \[N\] and the moment T [N m].
//!
//! The moment is work-conjugate to the tip slope, so its modal input is phi_k'(L) (the
//! force's is phi_k(L)); a static T bends the whole beam to the curvature T / EI, so the
//! static strain at gauge i is `c_i (F (L - h_i) + T) / EI`. B is 2N x m, C is p x 2N;
//! with p = m = 1 and the force this is [`ModalModel`] exactly.

use super::{Damping, ExperimentalModes, ModalModel};
use crate::beam::Beam;
use crate::error::{Error, Result};
use crate::precision::Extended;
use crate::validate::{Bound, check_count};
use nalgebra::{DMatrix, DVector};

/// Most gauges.
pub const MAX_GAUGES: usize = 4;

/// Why an experimental modal model without its moment commissioning cannot estimate the
/// moment, and what commissions it.
pub const MOMENT_NOT_COMMISSIONED: &str = "the experimental modal model has no moment \
    commissioning. It was fitted to a hammer record, which gives how the force drives each mode, but not how a moment does (a \
    force does not measure the tip's slope). Commission the moment with a static moment \
    calibration (`identify --model modal --moment-calibration FILE`: known static moments, \
    such as a weight on a lever arm, and each gauge's strain under them), estimate the force \
    alone, or use the beam model (identify without --model modal), whose moment inputs \
    follow from the beam";

/// A tip load.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Load {
    /// The force F \[N\], along the deflection.
    Force,
    /// The moment T [N m], along the slope.
    Moment,
}

impl Load {
    /// The CLI's name.
    pub fn name(&self) -> &'static str {
        match self {
            Load::Force => "force",
            Load::Moment => "moment",
        }
    }
}

/// A strain gauge: position h \[m\] and strain per curvature c \[m\] (negative on the
/// opposite surface).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Gauge {
    /// Position h \[m\], in (0, L).
    pub position: f64,
    /// Strain per curvature c \[m\], non-zero.
    pub strain_per_curvature: f64,
}

/// The p x m modal model.
#[derive(Clone, Debug)]
pub struct MultiModel {
    /// The beam; None for an experimental modal model.
    pub beam: Option<Beam>,
    /// The full static gain p x m [strain/N] when it is measured (an experimental modal
    /// model: the modes' static gains plus each gauge's residual); None for the exact
    /// beam's.
    pub measured_static_gain: Option<DMatrix<f64>>,
    /// The gauges.
    pub gauges: Vec<Gauge>,
    /// The loads, in input order.
    pub loads: Vec<Load>,
    /// Natural frequencies omega_k [rad/s].
    pub omega: Vec<f64>,
    /// Damping ratios zeta_k \[1\].
    pub zeta: Vec<f64>,
    /// Modal input gains, N x m: phi_k(L) for the force, phi_k'(L) for the moment.
    pub input_gain: DMatrix<f64>,
    /// Modal output gains, p x N: c_i phi_k''(h_i).
    pub output_gain: DMatrix<f64>,
}

impl MultiModel {
    /// The N-mode model of `beam` with these gauges and loads, damped by `damping`.
    pub fn new(
        beam: &Beam,
        gauges: &[Gauge],
        loads: &[Load],
        modes: usize,
        damping: &Damping,
    ) -> Result<MultiModel> {
        beam.validate()?;
        damping.validate("damping ratio")?;
        check_count("N", modes as i64, 1, super::MAX_MODES)?;
        check_count("gauges", gauges.len() as i64, 1, MAX_GAUGES)?;
        check_count("loads", loads.len() as i64, 1, 2)?;
        if loads.len() == 2 && loads[0] == loads[1] {
            return Err(Error::InvalidParameter {
                name: "loads".into(),
                value: format!("{} twice", loads[0].name()),
                valid: "force, moment, or force,moment".into(),
            });
        }
        for (i, g) in gauges.iter().enumerate() {
            Bound::open(0.0, beam.length).check(&format!("h{}", i + 1), g.position, "m")?;
            let c = g.strain_per_curvature;
            if !(c.is_finite() && c != 0.0) {
                return Err(Error::InvalidParameter {
                    name: format!("c{}", i + 1),
                    value: format!("{c} m"),
                    valid: "finite and non-zero (negative for a gauge on the other surface)".into(),
                });
            }
        }
        let (p, m) = (gauges.len(), loads.len());
        let mut model = MultiModel {
            beam: Some(*beam),
            measured_static_gain: None,
            gauges: gauges.to_vec(),
            loads: loads.to_vec(),
            omega: Vec::with_capacity(modes),
            zeta: Vec::with_capacity(modes),
            input_gain: DMatrix::zeros(modes, m),
            output_gain: DMatrix::zeros(p, modes),
        };
        for (omega, mode) in beam.modes(modes)? {
            let k = mode.k;
            model.omega.push(omega);
            model.zeta.push(damping.ratio_at(beam, k, omega));
            let tip = mode.eval(beam.length);
            for (j, l) in loads.iter().enumerate() {
                model.input_gain[(k - 1, j)] = match l {
                    Load::Force => tip[0],
                    Load::Moment => tip[1],
                };
            }
            for (i, g) in gauges.iter().enumerate() {
                model.output_gain[(i, k - 1)] = g.strain_per_curvature * mode.eval(g.position)[2];
            }
        }
        Ok(model)
    }

    /// The first `modes` modes of an experimental modal model of several gauges, for
    /// `loads`: the force, and the moment where the model holds its commissioning
    /// ([`super::MomentModes`]; a hammer test alone cannot measure how a moment drives the
    /// modes, and the moment is refused without it). `gauges` name the positions (for
    /// messages and logs); the static gains of the listed modes beyond N join each
    /// gauge's residual, so the full static gain is the same for every N.
    ///
    /// Each mode's force input gain is `sqrt|r_1k|` of gauge 1's residue (or of the gauge
    /// that sees the mode most, where gauge 1 sits on its node) and each gauge's output
    /// gain its residue over it: the transfer functions do not depend on the split. The
    /// moment's input gain is the force's times the mode's slope per deflection.
    pub fn from_modes(
        modal: &ExperimentalModes,
        gauges: &[Gauge],
        loads: &[Load],
        modes: usize,
    ) -> Result<MultiModel> {
        modal.validate("modal")?;
        check_count("N", modes as i64, 1, modal.modes())?;
        check_count("loads", loads.len() as i64, 1, 2)?;
        if gauges.len() != modal.gauges() {
            return Err(Error::Refused(format!(
                "the experimental modal model describes {} gauge(s) and {} are given; give \
                 one gauge position per gauge of the model",
                modal.gauges(),
                gauges.len()
            )));
        }
        let moment = match (&modal.moment, loads.contains(&Load::Moment)) {
            (None, true) => return Err(Error::Refused(MOMENT_NOT_COMMISSIONED.into())),
            (m, _) => m.as_ref(),
        };
        let (p, m) = (gauges.len(), loads.len());
        let static_gain = |i: usize, l: Load| match l {
            Load::Force => {
                let (g, d) = modal.gauge(i);
                g.iter().sum::<f64>() + d
            }
            Load::Moment => moment.expect("checked above").static_gain[i],
        };
        let mut model = MultiModel {
            beam: None,
            measured_static_gain: Some(DMatrix::from_fn(p, m, |i, j| static_gain(i, loads[j]))),
            gauges: gauges.to_vec(),
            loads: loads.to_vec(),
            omega: Vec::with_capacity(modes),
            zeta: Vec::with_capacity(modes),
            input_gain: DMatrix::zeros(modes, m),
            output_gain: DMatrix::zeros(p, modes),
        };
        for k in 0..modes {
            let w = 2.0 * std::f64::consts::PI * modal.natural_frequency_hz[k];
            let residues: Vec<f64> = (0..p).map(|i| modal.gauge(i).0[k] * w * w).collect();
            let scale = if residues[0] != 0.0 {
                residues[0].abs().sqrt()
            } else {
                residues.iter().fold(0.0f64, |m, r| m.max(r.abs())).sqrt()
            };
            model.omega.push(w);
            model.zeta.push(modal.damping_ratio[k]);
            for (j, l) in loads.iter().enumerate() {
                model.input_gain[(k, j)] = match l {
                    Load::Force => scale,
                    Load::Moment => scale * moment.expect("checked").slope_per_deflection[k],
                };
            }
            for (i, r) in residues.iter().enumerate() {
                model.output_gain[(i, k)] = if scale > 0.0 { r / scale } else { 0.0 };
            }
        }
        if let Some(i) = (0..p).find(|&i| {
            let g = model.measured_static_gain.as_ref().expect("set")[(i, 0)];
            loads[0] == Load::Force && (g == 0.0 || !g.is_finite())
        }) {
            return Err(Error::InvalidParameter {
                name: format!("modal static gain of gauge {}", i + 1),
                value: "0".into(),
                valid: "non-zero: the sum of the static gains and the residual is the strain \
                        per newton a static force gives"
                    .into(),
            });
        }
        Ok(model)
    }

    /// One gauge with the force as the general model: `channel`'s gauge, modes and static
    /// gain, so that [`MultiModel::channel`]`(0, 0)` gives it back to the last bit.
    pub fn from_channel(channel: &ModalModel) -> MultiModel {
        let n = channel.modes();
        MultiModel {
            beam: channel.beam,
            // A beam's full static gain is formed from it as the channel's was.
            measured_static_gain: channel
                .beam
                .is_none()
                .then(|| DMatrix::from_element(1, 1, channel.full_static_gain)),
            gauges: vec![Gauge {
                position: channel.h,
                strain_per_curvature: channel.c,
            }],
            loads: vec![Load::Force],
            omega: channel.omega.clone(),
            zeta: channel.zeta.clone(),
            input_gain: DMatrix::from_column_slice(n, 1, &channel.input_gain),
            output_gain: DMatrix::from_row_slice(1, n, &channel.output_gain),
        }
    }

    /// The single channel when this is one gauge with the force (the paper's sensor, whose
    /// kernels are the scalar ones), else None.
    pub fn single_channel(&self) -> Option<ModalModel> {
        (self.outputs() == 1 && self.loads == [Load::Force]).then(|| self.channel(0, 0))
    }

    /// Number of modes N.
    pub fn modes(&self) -> usize {
        self.omega.len()
    }

    /// Gauges p.
    pub fn outputs(&self) -> usize {
        self.gauges.len()
    }

    /// Loads m.
    pub fn inputs(&self) -> usize {
        self.loads.len()
    }

    /// The SISO model from load j to gauge i (its Markov parameters are the (i, j)
    /// entries of this model's).
    pub fn channel(&self, i: usize, j: usize) -> ModalModel {
        let g = &self.gauges[i];
        ModalModel {
            beam: self.beam,
            h: g.position,
            c: g.strain_per_curvature,
            full_static_gain: self.full_static_gain()[(i, j)],
            omega: self.omega.clone(),
            zeta: self.zeta.clone(),
            input_gain: self.input_gain.column(j).iter().copied().collect(),
            output_gain: self.output_gain.row(i).iter().copied().collect(),
        }
    }

    /// The exact beam's static strain per unit load, p x m [strain/N, strain/(N m)]:
    /// `c_i (L - h_i) / EI` for the force, `c_i / EI` for the moment (or the measured one
    /// of an experimental modal model).
    pub fn full_static_gain(&self) -> DMatrix<f64> {
        let Some(beam) = self.beam else {
            return self
                .measured_static_gain
                .clone()
                .expect("a model without a beam has a measured static gain");
        };
        DMatrix::from_fn(self.outputs(), self.inputs(), |i, j| {
            let g = &self.gauges[i];
            // The force's as the single channel's (ModalModel::new), to the last bit.
            match self.loads[j] {
                Load::Force => g.strain_per_curvature * beam.static_curvature(g.position, 1.0),
                Load::Moment => g.strain_per_curvature * 1.0 / beam.ei,
            }
        })
    }

    /// The N modes' static gain, p x m: `sum_k c_i phi_k''(h_i) b_kj / omega_k^2`.
    pub fn static_gain(&self) -> DMatrix<f64> {
        let mut g = DMatrix::zeros(self.outputs(), self.inputs());
        for k in 0..self.modes() {
            let w2 = self.omega[k] * self.omega[k];
            for i in 0..self.outputs() {
                for j in 0..self.inputs() {
                    g[(i, j)] += self.output_gain[(i, k)] * self.input_gain[(k, j)] / w2;
                }
            }
        }
        g
    }

    /// A (2N x 2N), B (2N x m) and C (p x 2N) of the state `[q; qdot]`.
    pub fn matrices(&self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let n = self.modes();
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        let mut b = DMatrix::zeros(2 * n, self.inputs());
        let mut c = DMatrix::zeros(self.outputs(), 2 * n);
        for k in 0..n {
            a[(k, n + k)] = 1.0;
            a[(n + k, k)] = -self.omega[k] * self.omega[k];
            a[(n + k, n + k)] = -2.0 * self.zeta[k] * self.omega[k];
            for j in 0..self.inputs() {
                b[(n + k, j)] = self.input_gain[(k, j)];
            }
            for i in 0..self.outputs() {
                c[(i, k)] = self.output_gain[(i, k)];
            }
        }
        (a, b, c)
    }

    /// The first `count` Markov parameters C A^k B in the arithmetic `T`, as
    /// `markov[i][j][k]` for gauge i and load j (each the exact modal recursion).
    ///
    /// Each mode's residue `c_ik b_kj` is formed exactly in `T` (not rounded to f64): the
    /// p x m residue of a mode has rank one, and M's smallest singular value depends on
    /// that structure, which independent roundings of its entries break (at N = 4 with
    /// force and moment, by 1.5 %).
    pub fn markov<T: Extended>(&self, count: usize) -> Vec<Vec<Vec<T>>> {
        let mut out = vec![vec![vec![T::ZERO; count]; self.inputs()]; self.outputs()];
        for k in 0..self.modes() {
            let (w, z) = (self.omega[k], self.zeta[k]);
            let a1 = T::exact_product(2.0 * z, w);
            let a0 = T::exact_product(w, w);
            // The mode's own sequence g_(n+2) = -a1 g_(n+1) - a0 g_n, g_0 = 0, g_1 = 1.
            let mut g = Vec::with_capacity(count);
            let (mut g0, mut g1) = (T::ZERO, T::from_f64(1.0));
            for _ in 0..count {
                g.push(g0);
                let g2 = -(a1 * g1) - a0 * g0;
                g0 = g1;
                g1 = g2;
            }
            for (i, row) in out.iter_mut().enumerate() {
                for (j, seq) in row.iter_mut().enumerate() {
                    let r = T::exact_product(self.output_gain[(i, k)], self.input_gain[(k, j)]);
                    for (h, gk) in seq.iter_mut().zip(&g) {
                        *h = *h + r * *gk;
                    }
                }
            }
        }
        out
    }

    /// The quasi-static baseline: the least-squares loads of the static relation
    /// `strain = full_static_gain loads` [N, N m], refused when the gauges cannot tell
    /// the loads apart (the gain's columns are dependent: say, force and moment from
    /// gauges at one position).
    pub fn quasi_static_solver(&self) -> Result<DMatrix<f64>> {
        let g = self.full_static_gain();
        let svd = g.clone().svd(true, true);
        let s = &svd.singular_values;
        let (smax, smin) = (s.max(), s.min());
        if self.outputs() < self.inputs() || smin <= 1e-9 * smax {
            return Err(Error::Refused(format!(
                "the quasi-static relation is rank-deficient: {} gauges at {:?} m cannot tell \
                 {} apart (static gain singular values {:?}); place the gauges at different \
                 positions, one gauge per load at least",
                self.outputs(),
                self.gauges.iter().map(|g| g.position).collect::<Vec<_>>(),
                self.loads
                    .iter()
                    .map(|l| l.name())
                    .collect::<Vec<_>>()
                    .join(" and "),
                s.as_slice()
            )));
        }
        svd.pseudo_inverse(0.0)
            .map_err(|e| Error::Numerical(e.to_string()))
    }

    /// The static strains of loads `u` [N, N m]: `full_static_gain u`.
    pub fn static_strain(&self, u: &DVector<f64>) -> DVector<f64> {
        self.full_static_gain() * u
    }
}
