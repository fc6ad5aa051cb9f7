//! The experimental modal model: what a modal test gives when the beam is not ideal (a
//! compliant clamp, a tip cap, a gauge's mass). Each mode k has a natural frequency, a
//! damping ratio and a static gain g_k at the gauge, and the modes not modelled leave a
//! static residual D, so that
//! `G(s) = sum_k g_k omega_k^2 / (s^2 + 2 zeta_k omega_k s + omega_k^2)` plus D at zero
//! frequency (the residual is static strain, seen by the quasi-static baseline and the
//! Kalman filter as the truncated modes' feedthrough, as for the beam).

use super::{DAMPING_RATIO, ModalModel};
use crate::error::{Error, Result};
use crate::validate::{Bound, check_count};

/// An experimental modal model, in SI units (natural frequencies in Hz, as modal tests
/// report them).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExperimentalModes {
    /// Natural frequencies f_k \[Hz\], increasing.
    pub natural_frequency_hz: Vec<f64>,
    /// Damping ratios zeta_k \[1\], each in [0, 1).
    pub damping_ratio: Vec<f64>,
    /// Each mode's static strain per newton at the tip g_k = r_k / omega_k^2 [strain/N]
    /// (r_k the residue; negative for a mode whose curvature at the gauge opposes the
    /// static one).
    pub static_gain: Vec<f64>,
    /// Static strain per newton of the modes not listed D [strain/N].
    pub static_residual: f64,
    /// Gauges 2 to p of a model of several gauges, each with its own static gains and
    /// residual (gauge 1's are `static_gain` and `static_residual`); the modes are shared.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub further_gauges: Vec<GaugeModes>,
    /// The tip moment, when it was commissioned (a hammer record drives the force only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moment: Option<MomentModes>,
}

/// How a tip moment T [N m] drives an experimental modal model. Its static strain per
/// N m at each gauge is measured (a static moment calibration); how it drives each mode
/// relative to the force, the tip's slope per deflection `phi_k'(L) / phi_k(L)`, is
/// not revealed by a force hammer or a static load, and comes from the structure fitted
/// to the hammer record. Mode k's moment residue at a gauge is its force residue times
/// that ratio; what the modes leave of each measured static gain is the moment's
/// residual there.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MomentModes {
    /// Each gauge's static strain per newton metre of tip moment [strain/(N m)].
    pub static_gain: Vec<f64>,
    /// Their standard errors [strain/(N m)].
    pub static_gain_errors: Vec<f64>,
    /// Each mode's tip slope per tip deflection `phi_k'(L) / phi_k(L)` [1/m].
    pub slope_per_deflection: Vec<f64>,
}

/// One more gauge of an experimental modal model: its static gain of each mode
/// [strain/N] and its static residual [strain/N].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GaugeModes {
    /// Each mode's static strain per newton at this gauge [strain/N].
    pub static_gain: Vec<f64>,
    /// Static strain per newton of the modes not listed, at this gauge [strain/N].
    pub static_residual: f64,
}

impl ExperimentalModes {
    /// Number of modes listed.
    pub fn modes(&self) -> usize {
        self.natural_frequency_hz.len()
    }

    /// Number of gauges, p.
    pub fn gauges(&self) -> usize {
        1 + self.further_gauges.len()
    }

    /// Gauge i's (0-based) static gains and static residual [strain/N].
    pub fn gauge(&self, i: usize) -> (&[f64], f64) {
        match i {
            0 => (&self.static_gain, self.static_residual),
            _ => {
                let g = &self.further_gauges[i - 1];
                (&g.static_gain, g.static_residual)
            }
        }
    }

    /// Checks the lists (equal lengths, at least one mode, frequencies positive and
    /// increasing, ratios in [0, 1), gains finite and not all zero); `name` prefixes the
    /// messages.
    pub fn validate(&self, name: &str) -> Result<()> {
        let n = self.modes();
        if n == 0 || self.damping_ratio.len() != n || self.static_gain.len() != n {
            return Err(Error::InvalidParameter {
                name: name.to_string(),
                value: format!(
                    "{} frequencies, {} damping ratios, {} static gains",
                    n,
                    self.damping_ratio.len(),
                    self.static_gain.len()
                ),
                valid: "one of each per mode, at least one mode".into(),
            });
        }
        for k in 0..n {
            let f = Bound::POSITIVE.check(
                &format!("{name}.natural_frequency_hz[{}]", k + 1),
                self.natural_frequency_hz[k],
                "Hz",
            )?;
            if k > 0 && f <= self.natural_frequency_hz[k - 1] {
                return Err(Error::InvalidParameter {
                    name: format!("{name}.natural_frequency_hz[{}]", k + 1),
                    value: format!("{f} Hz"),
                    valid: format!(
                        "above mode {}'s {} Hz (modes listed in increasing frequency)",
                        k,
                        self.natural_frequency_hz[k - 1]
                    ),
                });
            }
            DAMPING_RATIO.check(
                &format!("{name}.damping_ratio[{}]", k + 1),
                self.damping_ratio[k],
                "",
            )?;
            Bound::open(f64::NEG_INFINITY, f64::INFINITY).check(
                &format!("{name}.static_gain[{}]", k + 1),
                self.static_gain[k],
                "strain/N",
            )?;
        }
        Bound::open(f64::NEG_INFINITY, f64::INFINITY).check(
            &format!("{name}.static_residual"),
            self.static_residual,
            "strain/N",
        )?;
        for (i, g) in self.further_gauges.iter().enumerate() {
            let gauge = format!("{name}.further_gauges[{}]", i + 1);
            if g.static_gain.len() != n {
                return Err(Error::InvalidParameter {
                    name: format!("{gauge}.static_gain"),
                    value: format!("{} values", g.static_gain.len()),
                    valid: format!("one per mode ({n})"),
                });
            }
            for (k, v) in g.static_gain.iter().enumerate() {
                Bound::open(f64::NEG_INFINITY, f64::INFINITY).check(
                    &format!("{gauge}.static_gain[{}]", k + 1),
                    *v,
                    "strain/N",
                )?;
            }
            Bound::open(f64::NEG_INFINITY, f64::INFINITY).check(
                &format!("{gauge}.static_residual"),
                g.static_residual,
                "strain/N",
            )?;
        }
        if self.static_gain.iter().all(|g| *g == 0.0) {
            return Err(Error::InvalidParameter {
                name: format!("{name}.static_gain"),
                value: "all zero".into(),
                valid: "at least one mode seen at the gauge".into(),
            });
        }
        if let Some(m) = &self.moment {
            m.validate(&format!("{name}.moment"), self.gauges(), n)?;
        }
        Ok(())
    }
}

impl MomentModes {
    /// Checks one static gain (finite, non-zero) and error (finite, >= 0) per gauge of
    /// `gauges` and one finite ratio per mode of `modes`.
    pub fn validate(&self, name: &str, gauges: usize, modes: usize) -> Result<()> {
        let count = |what: &str, got: usize, want: usize, per: &str| {
            if got == want {
                Ok(())
            } else {
                Err(Error::InvalidParameter {
                    name: format!("{name}.{what}"),
                    value: format!("{got} values"),
                    valid: format!("one per {per} ({want})"),
                })
            }
        };
        count("static_gain", self.static_gain.len(), gauges, "gauge")?;
        count(
            "static_gain_errors",
            self.static_gain_errors.len(),
            gauges,
            "gauge",
        )?;
        count(
            "slope_per_deflection",
            self.slope_per_deflection.len(),
            modes,
            "mode",
        )?;
        for (i, (g, e)) in self
            .static_gain
            .iter()
            .zip(&self.static_gain_errors)
            .enumerate()
        {
            if !(g.is_finite() && *g != 0.0) {
                return Err(Error::InvalidParameter {
                    name: format!("{name}.static_gain[{}]", i + 1),
                    value: format!("{g} strain/(N m)"),
                    valid: "finite and non-zero: a static moment bends the whole beam".into(),
                });
            }
            Bound::NON_NEGATIVE.check(
                &format!("{name}.static_gain_errors[{}]", i + 1),
                *e,
                "strain/(N m)",
            )?;
        }
        for (k, r) in self.slope_per_deflection.iter().enumerate() {
            Bound::open(f64::NEG_INFINITY, f64::INFINITY).check(
                &format!("{name}.slope_per_deflection[{}]", k + 1),
                *r,
                "1/m",
            )?;
        }
        Ok(())
    }
}

impl ModalModel {
    /// The first `modes` modes of an experimental modal model, the gauge at h \[m\] (kept
    /// for messages and logs). The static gains of the listed modes beyond N join the
    /// residual, so the full static gain is the same for every N.
    ///
    /// Each residue `r_k = g_k omega_k^2` is split as `sqrt|r_k|` into the input and
    /// `sign(r_k) sqrt|r_k|` into the output gain: the transfer function does not depend
    /// on the split, and the state stays balanced in scale.
    pub fn from_modes(modal: &ExperimentalModes, h: f64, modes: usize) -> Result<ModalModel> {
        modal.validate("modal")?;
        check_count("N", modes as i64, 1, modal.modes())?;
        Bound::POSITIVE.check("h", h, "m")?;
        let mut m = ModalModel {
            beam: None,
            h,
            c: 1.0,
            full_static_gain: modal.static_gain.iter().sum::<f64>() + modal.static_residual,
            omega: Vec::with_capacity(modes),
            zeta: Vec::with_capacity(modes),
            input_gain: Vec::with_capacity(modes),
            output_gain: Vec::with_capacity(modes),
        };
        for k in 0..modes {
            let w = 2.0 * std::f64::consts::PI * modal.natural_frequency_hz[k];
            let r = modal.static_gain[k] * w * w;
            m.omega.push(w);
            m.zeta.push(modal.damping_ratio[k]);
            m.input_gain.push(r.abs().sqrt());
            m.output_gain.push(r.signum() * r.abs().sqrt());
        }
        if m.full_static_gain == 0.0 || !m.full_static_gain.is_finite() {
            return Err(Error::InvalidParameter {
                name: "modal static gain".into(),
                value: format!("{}", m.full_static_gain),
                valid: "non-zero: the sum of the static gains and the residual is the \
                        strain per newton a static force gives"
                    .into(),
            });
        }
        Ok(m)
    }

    /// The experimental modal model of this model's N modes (and its residual).
    pub fn to_modes(&self) -> ExperimentalModes {
        let tau = 2.0 * std::f64::consts::PI;
        ExperimentalModes {
            natural_frequency_hz: self.omega.iter().map(|w| w / tau).collect(),
            damping_ratio: self.zeta.clone(),
            static_gain: self
                .residues()
                .iter()
                .zip(&self.omega)
                .map(|(r, w)| r / (w * w))
                .collect(),
            static_residual: self.static_residual(),
            further_gauges: Vec::new(),
            moment: None,
        }
    }
}
