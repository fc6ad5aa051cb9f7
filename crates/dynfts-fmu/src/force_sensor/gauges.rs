//! DynamicForceSensor's several gauges and the moment: `gauges` (1..4), `loads` (1: the
//! force; 2: force and moment), gauge k = 2..4 as `gaugeK.position`, `gaugeK.strainPerCurvature`
//! and the input `gaugeK.strain` (gauge 1 keeps `gauge.position`, `gauge.strainPerCurvature`
//! and `strain`), the outputs `moment` and `momentQuasiStatic`, and `kalman.momentRateStd`.

use super::variables::vr;
use super::{ESTIMATOR_KALMAN, ForceSensorFmu};
use dynfts_core::beam::Beam;
use dynfts_core::error::Error;
use dynfts_core::model::Damping;
use dynfts_core::model::multi::{Gauge, Load, MAX_GAUGES, MultiModel};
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

    /// The checked model, named by FMI variables.
    pub fn model(
        &self,
        beam: &Beam,
        gauge1: Gauge,
        modes: usize,
        damping: &Damping,
    ) -> Result<MultiModel, String> {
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
        let model = MultiModel::new(beam, &gauges, loads, modes, damping)
            .map_err(|err| gauge_names(&err.to_string()))?;
        model.quasi_static_solver().map_err(e)?;
        Ok(model)
    }
}

impl ForceSensorFmu {
    /// The multivariable model, checked and named by FMI variables.
    pub(super) fn build_multi_model(&self) -> Result<MultiModel, String> {
        // The single gauge's checks (beam, gauge 1, N, alpha, noise, estimator, lag).
        self.build_model()?;
        if self.modal.model_kind != 0 {
            return Err(format!(
                "model.kind = {} (the experimental modal model) describes one gauge; with \
                 gauges = {} or loads = {} set model.kind = 0",
                self.modal.model_kind, self.multi.gauges, self.multi.loads
            ));
        }
        if self.estimator == ESTIMATOR_KALMAN
            && !(self.multi.moment_rate_std > 0.0 && self.multi.moment_rate_std.is_finite())
        {
            return Err(format!(
                "kalman.momentRateStd = {} N m/s must be positive and finite with estimator = 1",
                self.multi.moment_rate_std
            ));
        }
        let damping = if self.modal.damping_model == 1 {
            Damping::Ratios(self.modal.damping_ratio[..self.modes.max(1) as usize].to_vec())
        } else {
            Damping::Structural
        };
        let gauge1 = Gauge {
            position: self.h,
            strain_per_curvature: self.c,
        };
        self.multi
            .model(&self.beam, gauge1, self.modes.max(1) as usize, &damping)
    }
}
