//! DynamicForceSensor's several gauges and the moment: `gauges` (1..4), `loads` (1: the
//! force; 2: force and moment), gauge k = 2..4 as `gaugeK.position`, `gaugeK.strainPerCurvature`
//! and the input `gaugeK.strain` (gauge 1 keeps `gauge.position`, `gauge.strainPerCurvature`
//! and `strain`), the outputs `moment` and `momentQuasiStatic`, and `kalman.momentRateStd`.

use super::variables::vr;
use super::{ARRAY_LEN, ESTIMATOR_KALMAN, ForceSensorFmu, MODEL_MODAL};
use dynfts_core::beam;
use dynfts_core::error::Error;
use dynfts_core::model::multi::{Gauge, Load, MAX_GAUGES, MultiModel};
use dynfts_core::model::{Damping, ExperimentalModes, GaugeModes, ModalModel, MomentModes};
use dynfts_core::validate::check_count;

/// The extra gauges' defaults on the steel strip: positions \[m\] (factor 1 mm each).
const DEFAULT_POSITIONS: [f64; 3] = [0.15, 0.05, 0.18];

/// The multivariable parameters and the extra gauges' inputs.
#[derive(Clone, Debug, PartialEq)]
pub struct GaugeParameters {
    /// `gauges`.
    pub gauges: i32,
    /// `loads`.
    pub loads: i32,
    /// Gauges 2..4: position \[m\], strain per curvature \[m\], strain input \[1\].
    pub extra: [[f64; 3]; 3],
    /// `kalman.momentRateStd` [N m/s].
    pub moment_rate_std: f64,
}

impl Default for GaugeParameters {
    fn default() -> GaugeParameters {
        GaugeParameters {
            gauges: 1,
            loads: 1,
            extra: DEFAULT_POSITIONS.map(|h| [h, 0.001, 0.0]),
            moment_rate_std: 10.0,
        }
    }
}

/// The experimental modal model's further gauges and the tip moment (`model.kind = 1`
/// with `gauges` >= 2 or `loads` = 2): gauge K's `gaugeK.modal.staticGain[1..12]`
/// [strain/N] and `gaugeK.modal.staticResidual` [strain/N], every gauge's static strain
/// per N m of tip moment (`modal.momentStaticGain` for gauge 1, then
/// `gaugeK.modal.momentStaticGain`) and each mode's tip slope per tip deflection
/// `modal.slopePerDeflection[1..12]` [1/m] (what `dynfts identify --model modal` fits).
#[derive(Clone, Debug, PartialEq)]
pub struct ModalGaugeParameters {
    /// Gauges 2..4: each mode's static gain [strain/N].
    pub static_gain: [[f64; ARRAY_LEN]; 3],
    /// Gauges 2..4: the static residual [strain/N].
    pub static_residual: [f64; 3],
    /// Gauges 1..4: the moment's static gain [strain/(N m)].
    pub moment_static_gain: [f64; MAX_GAUGES],
    /// Each mode's phi_k'(L) / phi_k(L) [1/m].
    pub slope_per_deflection: [f64; ARRAY_LEN],
}

/// Where value reference r sits in [`ModalGaugeParameters`].
enum ModalSlot {
    StaticGain(usize, usize),
    StaticResidual(usize),
    MomentStaticGain(usize),
    SlopePerDeflection(usize),
}

impl ModalGaugeParameters {
    /// The defaults: the steel preset's, at the further gauges' default positions (with
    /// gauge 1's 3-mode residual rule), so `model.kind = 1` alone reproduces the default
    /// beam for any gauges and loads.
    pub fn defaults() -> &'static ModalGaugeParameters {
        static DEFAULTS: std::sync::OnceLock<ModalGaugeParameters> = std::sync::OnceLock::new();
        DEFAULTS.get_or_init(|| {
            let p = beam::steel();
            let c = GaugeParameters::default().extra[0][1];
            let [h2, h3, h4] = DEFAULT_POSITIONS;
            let positions = [p.gauge_position, h2, h3, h4];
            let mut d = ModalGaugeParameters {
                static_gain: [[0.0; ARRAY_LEN]; 3],
                static_residual: [0.0; 3],
                moment_static_gain: [0.0; MAX_GAUGES],
                slope_per_deflection: [0.0; ARRAY_LEN],
            };
            for (k, h) in DEFAULT_POSITIONS.iter().enumerate() {
                let modes = ModalModel::new(&p.beam, *h, c, ARRAY_LEN)
                    .expect("the steel preset is valid")
                    .to_modes();
                d.static_gain[k].copy_from_slice(&modes.static_gain);
                let three: f64 = modes.static_gain[..3].iter().sum();
                d.static_residual[k] = c * p.beam.static_curvature(*h, 1.0) - three;
            }
            let gauges: Vec<Gauge> = positions
                .iter()
                .enumerate()
                .map(|(i, h)| Gauge {
                    position: *h,
                    strain_per_curvature: if i == 0 { p.strain_per_curvature } else { c },
                })
                .collect();
            let both = MultiModel::new(
                &p.beam,
                &gauges,
                &[Load::Force, Load::Moment],
                3,
                &Damping::Structural,
            )
            .expect("the steel preset is valid");
            let gain = both.full_static_gain();
            for (i, g) in d.moment_static_gain.iter_mut().enumerate() {
                *g = gain[(i, 1)];
            }
            let shapes = p.beam.modes(ARRAY_LEN).expect("the steel preset is valid");
            for (r, (_, mode)) in d.slope_per_deflection.iter_mut().zip(&shapes) {
                let tip = mode.eval(p.beam.length);
                *r = tip[1] / tip[0];
            }
            d
        })
    }

    fn locate(r: u32) -> Option<ModalSlot> {
        let block = vr::MODAL_GAUGE_BLOCK;
        let slopes = vr::MODAL_SLOPE_PER_DEFLECTION;
        match r {
            vr::MODAL_MOMENT_STATIC_GAIN => Some(ModalSlot::MomentStaticGain(0)),
            r if (slopes..slopes + ARRAY_LEN as u32).contains(&r) => {
                Some(ModalSlot::SlopePerDeflection((r - slopes) as usize))
            }
            r if (block..block + 60).contains(&r) => {
                let (k, f) = (((r - block) / 20) as usize, ((r - block) % 20) as usize);
                match f {
                    f if f < ARRAY_LEN => Some(ModalSlot::StaticGain(k, f)),
                    12 => Some(ModalSlot::StaticResidual(k)),
                    13 => Some(ModalSlot::MomentStaticGain(k + 1)),
                    _ => None,
                }
            }
            _ => None,
        }
    }

    fn slot(&mut self, s: ModalSlot) -> &mut f64 {
        match s {
            ModalSlot::StaticGain(k, i) => &mut self.static_gain[k][i],
            ModalSlot::StaticResidual(k) => &mut self.static_residual[k],
            ModalSlot::MomentStaticGain(g) => &mut self.moment_static_gain[g],
            ModalSlot::SlopePerDeflection(i) => &mut self.slope_per_deflection[i],
        }
    }

    /// The real behind value reference r, if it is one of these.
    pub fn get(&self, r: u32) -> Option<f64> {
        Some(match Self::locate(r)? {
            ModalSlot::StaticGain(k, i) => self.static_gain[k][i],
            ModalSlot::StaticResidual(k) => self.static_residual[k],
            ModalSlot::MomentStaticGain(g) => self.moment_static_gain[g],
            ModalSlot::SlopePerDeflection(i) => self.slope_per_deflection[i],
        })
    }

    /// Sets it; false when r is none of these.
    pub fn set(&mut self, r: u32, v: f64) -> bool {
        match Self::locate(r) {
            Some(s) => {
                *self.slot(s) = v;
                true
            }
            None => false,
        }
    }

    /// Every value, in the saved state's order.
    pub fn values(&self) -> impl Iterator<Item = &f64> {
        self.static_gain
            .iter()
            .flatten()
            .chain(&self.static_residual)
            .chain(&self.moment_static_gain)
            .chain(&self.slope_per_deflection)
    }

    /// [`ModalGaugeParameters::values`]'s places, to read a saved state into.
    pub fn values_mut(&mut self) -> impl Iterator<Item = &mut f64> {
        self.static_gain
            .iter_mut()
            .flatten()
            .chain(&mut self.static_residual)
            .chain(&mut self.moment_static_gain)
            .chain(&mut self.slope_per_deflection)
    }
}

/// A model's message with its gauge names (h2, c2, ...) in the FMUs' (gauge2.position,
/// gauge2.strainPerCurvature, ...; gauge 1 is gauge.position, gauge.strainPerCurvature).
pub fn gauge_names(text: &str) -> String {
    let mut text = text.to_string();
    for k in 2..=MAX_GAUGES {
        text = text
            .replace(&format!("h{k} "), &format!("gauge{k}.position "))
            .replace(&format!("c{k} "), &format!("gauge{k}.strainPerCurvature "));
    }
    text.replace("h1 ", "gauge.position ")
        .replace("c1 ", "gauge.strainPerCurvature ")
}

/// Gauge k (2..4) and field (0 position, 1 factor, 2 strain) of value reference r.
fn locate(r: u32) -> Option<(usize, usize)> {
    let off = r.checked_sub(vr::GAUGE_BLOCK)?;
    let (k, f) = ((off / 10) as usize, (off % 10) as usize);
    (k < 3 && f < 3).then_some((k, f))
}

impl GaugeParameters {
    /// Whether the FMU runs the multivariable path.
    pub fn active(&self) -> bool {
        self.gauges != 1 || self.loads != 1
    }

    /// The real behind value reference r, if it is one of these.
    pub fn get(&self, r: u32) -> Option<f64> {
        if r == vr::KALMAN_MOMENT_RATE_STD {
            return Some(self.moment_rate_std);
        }
        locate(r).map(|(k, f)| self.extra[k][f])
    }

    /// Sets it; false when r is none of these.
    pub fn set(&mut self, r: u32, v: f64) -> bool {
        if r == vr::KALMAN_MOMENT_RATE_STD {
            self.moment_rate_std = v;
            return true;
        }
        match locate(r) {
            Some((k, f)) => {
                self.extra[k][f] = v;
                true
            }
            None => false,
        }
    }

    /// The strains of the active gauges: gauge 1's `strain` then the extra inputs.
    pub fn strains(&self, strain1: f64, out: &mut [f64; MAX_GAUGES]) -> usize {
        out[0] = strain1;
        let p = self.gauges.clamp(1, MAX_GAUGES as i32) as usize;
        for (o, g) in out[1..p].iter_mut().zip(&self.extra) {
            *o = g[2];
        }
        p
    }

    /// The gauges (gauge 1 given, the others from these parameters) and the loads,
    /// checked and named by FMI variables.
    pub fn gauges_and_loads(&self, gauge1: Gauge) -> Result<(Vec<Gauge>, &'static [Load]), String> {
        let e = |e: Error| e.to_string();
        let p = check_count("gauges", self.gauges as i64, 1, MAX_GAUGES).map_err(e)?;
        let m = check_count("loads", self.loads as i64, 1, 2).map_err(e)?;
        if p < m {
            return Err(format!(
                "loads = {m} (force and moment) needs gauges >= {m}, and gauges = {p}"
            ));
        }
        let mut gauges = vec![gauge1];
        for k in 1..p {
            let [h, c, _] = self.extra[k - 1];
            gauges.push(Gauge {
                position: h,
                strain_per_curvature: c,
            });
        }
        let loads: &[Load] = if m == 2 {
            &[Load::Force, Load::Moment]
        } else {
            &[Load::Force]
        };
        Ok((gauges, loads))
    }
}

/// A model's message with the experimental model's names in the FMUs' (gaugeK.modal.*,
/// modal.momentStaticGain, modal.slopePerDeflection).
fn modal_names(text: &str) -> String {
    let mut text = text.to_string();
    for k in 2..=MAX_GAUGES {
        text = text
            .replace(
                &format!("modal.further_gauges[{}].static_gain", k - 1),
                &format!("gauge{k}.modal.staticGain"),
            )
            .replace(
                &format!("modal.further_gauges[{}].static_residual", k - 1),
                &format!("gauge{k}.modal.staticResidual"),
            )
            .replace(
                &format!("modal.moment.static_gain[{k}]"),
                &format!("gauge{k}.modal.momentStaticGain"),
            );
    }
    text.replace("modal.moment.static_gain[1]", "modal.momentStaticGain")
        .replace(
            "modal.moment.slope_per_deflection",
            "modal.slopePerDeflection",
        )
}

impl ForceSensorFmu {
    /// The multivariable model, checked and named by FMI variables.
    pub(super) fn build_multi_model(&self) -> Result<MultiModel, String> {
        // The single gauge's checks (beam, gauge 1, N, alpha, noise, estimator, lag).
        self.build_model()?;
        if self.estimator == ESTIMATOR_KALMAN
            && !(self.multi.moment_rate_std > 0.0 && self.multi.moment_rate_std.is_finite())
        {
            return Err(format!(
                "kalman.momentRateStd = {} N m/s must be positive and finite with estimator = 1",
                self.multi.moment_rate_std
            ));
        }
        let n = self.modes.max(1) as usize;
        let gauge1 = Gauge {
            position: self.h,
            strain_per_curvature: self.c,
        };
        let (gauges, loads) = self.multi.gauges_and_loads(gauge1)?;
        let model = if self.modal.model_kind == MODEL_MODAL {
            // Gauge 1's modes and values were checked by build_model.
            let (p, mg) = (gauges.len(), &self.modal_gauges);
            let modal = ExperimentalModes {
                natural_frequency_hz: self.modal.frequency[..n].to_vec(),
                damping_ratio: self.modal.modal_damping_ratio[..n].to_vec(),
                static_gain: self.modal.static_gain[..n].to_vec(),
                static_residual: self.modal.static_residual,
                further_gauges: (0..p - 1)
                    .map(|k| GaugeModes {
                        static_gain: mg.static_gain[k][..n].to_vec(),
                        static_residual: mg.static_residual[k],
                    })
                    .collect(),
                moment: (loads.len() == 2).then(|| MomentModes {
                    static_gain: mg.moment_static_gain[..p].to_vec(),
                    static_gain_errors: vec![0.0; p],
                    slope_per_deflection: mg.slope_per_deflection[..n].to_vec(),
                }),
            };
            MultiModel::from_modes(&modal, &gauges, loads, n)
                .map_err(|err| modal_names(&err.to_string()))?
        } else {
            let damping = if self.modal.damping_model == 1 {
                Damping::Ratios(self.modal.damping_ratio[..n].to_vec())
            } else {
                Damping::Structural
            };
            MultiModel::new(&self.beam, &gauges, loads, n, &damping)
                .map_err(|err| gauge_names(&err.to_string()))?
        };
        model
            .quasi_static_solver()
            .map_err(|err| gauge_names(&err.to_string()))?;
        Ok(model)
    }
}
