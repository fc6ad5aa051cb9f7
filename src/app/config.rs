//! One sensor configuration, resolved once from whichever front end filled it: the
//! command line's flags, the Python package's keywords (and the `--params` file either
//! names). Every value is checked here, by the name the user gave it.

use crate::beam::{self, Beam, Preset};
use crate::error::{Error, Result};
use crate::estimate::theta::ALPHA;
use crate::estimate::{Estimated, Estimator};
use crate::identification::ParameterCovariance;
use crate::identification::gauges::BOUNDARY_NAMES;
use crate::io::params;
use crate::model::multi::{Gauge, Load, MAX_GAUGES};
use crate::model::{Damping, ExperimentalModes, ModalModel};
use crate::validate::{Bound, check_count};

/// The Kalman filter's delay \[samples\] for one load: the estimate of sample j after
/// sample j + 1.
pub const DEFAULT_LAG: i64 = 1;

/// The delay \[samples\] for force and moment together. One sample after an impact the
/// filter cannot yet tell which load moved the gauges; a few samples on, the modes each
/// load drives tell them apart. On the finite-element strip of `tests/two_loads.rs`
/// (2 kHz, two gauges, impacts of 2-5 ms under a varying moment, true values), lag 1
/// misses impulses by up to 13.5 % and the moment's relative RMS error is 0.021; lag 5
/// (2.5 ms) keeps every impulse within 1.0 % and the moment's error at 0.003.
pub const DEFAULT_LAG_BOTH_LOADS: i64 = 5;

/// How a front end spells a setting, so that a message names what the user typed:
/// `--gauge-position` on the command line, `gauge_position` in Python.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spelling {
    /// Command-line flags, `--gauge-position`.
    Flags,
    /// Keyword arguments, `gauge_position`.
    Keywords,
}

impl Spelling {
    /// The setting `key` (kebab-case, as the flag) as this front end spells it.
    pub fn name(self, key: &str) -> String {
        match self {
            Spelling::Flags => format!("--{key}"),
            Spelling::Keywords => key.replace('-', "_"),
        }
    }

    /// The setting `key` given `value`: `--estimator seed`, or `estimator='seed'`.
    pub fn given(self, key: &str, value: &str) -> String {
        match self {
            Spelling::Flags => format!("--{key} {value}"),
            Spelling::Keywords => format!("{}='{value}'", key.replace('-', "_")),
        }
    }
}

/// The named beams.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BeamPreset {
    /// 0.2 m steel strip, 20 mm x 2 mm, gauge at 0.1 m, 2 kHz (the seed's experiment).
    #[default]
    Steel,
    /// L = EI = m = 1, xi = 0.001, c = 1, gauge at 0.5 (the seed's simulations).
    Unit,
}

/// The estimators on offer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EstimatorKind {
    /// The seed's regularised backward Euler, eq. (12).
    Seed,
    /// The augmented Kalman filter.
    Kalman,
}

/// alpha as given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlphaSetting {
    /// A fixed alpha.
    Fixed(f64),
    /// Chosen from the data (`estimate::theta::alpha`).
    Auto,
}

/// The sensor's settings as a front end received them: unchecked, `None` where not given.
/// [`Settings::resolve`] checks them into a [`SensorConfig`].
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// The beam preset whose fields the values below override.
    pub beam: BeamPreset,
    /// Beam length L \[m\].
    pub length: Option<f64>,
    /// Bending stiffness EI [N m^2].
    pub ei: Option<f64>,
    /// Mass per unit length m [kg/m].
    pub mass_per_length: Option<f64>,
    /// Structural damping xi of PDE (1) [N m^2 s].
    pub damping: Option<f64>,
    /// Modal damping ratios \[1\], one per mode (the last repeats), replacing xi.
    pub damping_ratio: Vec<f64>,
    /// Gauge positions h \[m\]; empty for the preset's (or the params file's).
    pub gauge_position: Vec<f64>,
    /// Strain per curvature c \[m\]: one for all gauges, or one per gauge.
    pub strain_per_curvature: Vec<f64>,
    /// The tip loads to estimate.
    pub loads: Vec<Load>,
    /// Number of modes N.
    pub modes: i64,
    /// eq. (12)'s alpha; `None` is 0.5.
    pub alpha: Option<AlphaSetting>,
    /// Gauge noise standard deviation \[strain\].
    pub noise_std: Option<f64>,
    /// A `dynfts identify --write-params` file; the values above override it.
    pub params: Option<std::path::PathBuf>,
    /// The estimator; `None` is the Kalman filter, or eq. (12) when alpha is given.
    pub estimator: Option<EstimatorKind>,
    /// Kalman: delay of the estimate \[samples\], >= 1; `None` is [`DEFAULT_LAG`] for one
    /// load and [`DEFAULT_LAG_BOTH_LOADS`] for force and moment together.
    pub lag: Option<i64>,
    /// Kalman: force-rate standard deviation [N/s]; `None` is maximum likelihood.
    pub force_rate_std: Option<f64>,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            beam: BeamPreset::Steel,
            length: None,
            ei: None,
            mass_per_length: None,
            damping: None,
            damping_ratio: Vec::new(),
            gauge_position: Vec::new(),
            strain_per_curvature: Vec::new(),
            loads: vec![Load::Force],
            modes: 3,
            alpha: None,
            noise_std: None,
            params: None,
            estimator: None,
            lag: None,
            force_rate_std: None,
        }
    }
}

/// The sensor, checked: the structure (a beam, or an experimental modal model), its
/// damping, 1 to 4 gauges, the loads, N and the estimator.
#[derive(Clone, Debug)]
pub struct SensorConfig {
    /// The preset the beam started from.
    pub preset: Preset,
    /// The beam (ignored when `modal` is given).
    pub beam: Beam,
    /// The first gauge's position h \[m\].
    pub h: f64,
    /// The first gauge's strain per curvature c \[m\].
    pub c: f64,
    /// Every gauge (the first is h, c).
    pub gauges: Vec<Gauge>,
    /// The loads.
    pub loads: Vec<Load>,
    /// N.
    pub modes: usize,
    /// How the beam's modes are damped.
    pub damping: Damping,
    /// An experimental modal model from the params file, replacing the beam.
    pub modal: Option<ExperimentalModes>,
    /// alpha, checked.
    pub alpha: AlphaSetting,
    /// The gauge noise \[strain\], checked.
    pub noise_std: Option<f64>,
    /// The estimator with its settings.
    pub estimator: Estimator,
    /// The covariance of the params file's fitted values, when those are the values in
    /// use (no beam or gauge value given beside the file, no modal model).
    pub covariance: Option<ParameterCovariance>,
    /// How the settings were spelt (for the messages of later refusals).
    pub spelling: Spelling,
}

impl Settings {
    /// The gauges of gauge-position and strain-per-curvature, checked by name: one c
    /// for all, or one per gauge; the first gauge's c must be positive (it is the
    /// single-gauge product's), the others non-zero.
    fn gauges(
        &self,
        sp: Spelling,
        length: f64,
        default_h: f64,
        default_c: f64,
    ) -> Result<Vec<Gauge>> {
        let hs = if self.gauge_position.is_empty() {
            vec![default_h]
        } else {
            self.gauge_position.clone()
        };
        check_count(
            &format!("gauges ({})", sp.name("gauge-position")),
            hs.len() as i64,
            1,
            MAX_GAUGES,
        )?;
        let cs = match self.strain_per_curvature.len() {
            0 => vec![default_c; hs.len()],
            1 => vec![self.strain_per_curvature[0]; hs.len()],
            k if k == hs.len() => self.strain_per_curvature.clone(),
            k => {
                return Err(Error::InvalidParameter {
                    name: sp.name("strain-per-curvature"),
                    value: format!("{k} values"),
                    valid: format!("one for all gauges or one per gauge ({})", hs.len()),
                });
            }
        };
        let mut out = Vec::with_capacity(hs.len());
        for (i, (h, c)) in hs.iter().zip(&cs).enumerate() {
            let suffix = if hs.len() > 1 {
                format!(" (gauge {})", i + 1)
            } else {
                String::new()
            };
            let h = Bound::open(0.0, length).check(
                &format!("{}{suffix}", sp.name("gauge-position")),
                *h,
                "m (the open interval (0, L))",
            )?;
            let c_name = format!("{}{suffix}", sp.name("strain-per-curvature"));
            let c = if i == 0 {
                Bound::POSITIVE.check(&c_name, *c, "m")?
            } else if c.is_finite() && *c != 0.0 {
                *c
            } else {
                return Err(Error::InvalidParameter {
                    name: c_name,
                    value: format!("{c} m"),
                    valid: "finite and non-zero (negative on the other surface)".into(),
                });
            };
            out.push(Gauge {
                position: h,
                strain_per_curvature: c,
            });
        }
        Ok(out)
    }

    /// The estimator of `estimator` and `alpha` (which implies eq. (12)), with its settings.
    fn estimator_choice(
        &self,
        sp: Spelling,
        alpha: AlphaSetting,
        noise_std: Option<f64>,
    ) -> Result<Estimator> {
        let kind = match (self.estimator, self.alpha) {
            (Some(e), None) => e,
            (Some(EstimatorKind::Seed), Some(_)) | (None, Some(_)) => EstimatorKind::Seed,
            (None, None) => EstimatorKind::Kalman,
            (Some(EstimatorKind::Kalman), Some(_)) => {
                return Err(Error::Refused(format!(
                    "{alpha} is eq. (12)'s regularisation, and {kalman} was asked for; drop \
                     {alpha}, or give {seed}",
                    alpha = sp.name("alpha"),
                    kalman = sp.given("estimator", "kalman"),
                    seed = sp.given("estimator", "seed"),
                )));
            }
        };
        let estimator = match kind {
            EstimatorKind::Seed => match alpha {
                AlphaSetting::Fixed(a) => Estimator::Seed { alpha: a },
                AlphaSetting::Auto => Estimator::SeedAuto,
            },
            EstimatorKind::Kalman => Estimator::Kalman {
                lag: check_count(
                    &sp.name("lag"),
                    self.lag.unwrap_or(if self.loads.len() > 1 {
                        DEFAULT_LAG_BOTH_LOADS
                    } else {
                        DEFAULT_LAG
                    }),
                    1,
                    crate::estimate::kalman::MAX_LAG,
                )?,
                noise_std,
                force_rate_std: self
                    .force_rate_std
                    .map(|r| Bound::POSITIVE.check(&sp.name("force-rate-std"), r, "N/s"))
                    .transpose()?,
            },
        };
        Ok(estimator)
    }

    /// Checks every setting by its own name; `max_modes` is the task's N range.
    ///
    /// ```
    /// use dynfts::app::config::{Settings, Spelling};
    /// let two = Settings { gauge_position: vec![0.03, 0.15], ..Settings::default() };
    /// let sensor = two.resolve(12, Spelling::Flags)?;
    /// assert_eq!(sensor.gauges.len(), 2);
    /// assert!(!sensor.is_single());
    /// // A refusal names the setting as the front end spells it.
    /// let bad = Settings { gauge_position: vec![0.3], ..Settings::default() };
    /// let e = bad.resolve(12, Spelling::Keywords).unwrap_err().to_string();
    /// assert!(e.starts_with("gauge_position = 0.3 is out of range"), "{e}");
    /// # Ok::<(), dynfts::Error>(())
    /// ```
    pub fn resolve(&self, max_modes: usize, sp: Spelling) -> Result<SensorConfig> {
        let preset = match self.beam {
            BeamPreset::Steel => beam::steel(),
            BeamPreset::Unit => beam::unit(),
        };
        let params = match &self.params {
            Some(path) => Some(params::read(path)?),
            None => None,
        };
        let p = match &params {
            Some(f) => f.beam,
            None => preset.beam,
        };
        let beam = Beam {
            length: Bound::POSITIVE.check(
                &sp.name("length"),
                self.length.unwrap_or(p.length),
                "m",
            )?,
            ei: Bound::POSITIVE.check(&sp.name("ei"), self.ei.unwrap_or(p.ei), "N m^2")?,
            mass_per_length: Bound::POSITIVE.check(
                &sp.name("mass-per-length"),
                self.mass_per_length.unwrap_or(p.mass_per_length),
                "kg/m",
            )?,
            damping: Bound::NON_NEGATIVE.check(
                &sp.name("damping"),
                self.damping.unwrap_or(p.damping),
                "N m^2 s",
            )?,
            // A params file's grey-box ends (ideal for a preset).
            boundary: p.boundary,
        };
        let default_h = match &params {
            Some(f) => f.gauge_position,
            None => preset.gauge_position / p.length * beam.length,
        };
        let default_c = params
            .as_ref()
            .map_or(preset.strain_per_curvature, |f| f.strain_per_curvature);
        let from_file = params.as_ref().and_then(|f| f.gauges.clone());
        let gauges = match from_file {
            Some(g) if self.gauge_position.is_empty() && self.strain_per_curvature.is_empty() => {
                check_count(
                    &format!("gauges ({})", sp.name("params")),
                    g.len() as i64,
                    1,
                    MAX_GAUGES,
                )?;
                g
            }
            _ => self.gauges(sp, beam.length, default_h, default_c)?,
        };
        let (h, c) = (gauges[0].position, gauges[0].strain_per_curvature);
        let loads = self.loads.clone();
        if loads.is_empty() || loads.len() > 2 || (loads.len() == 2 && loads[0] == loads[1]) {
            return Err(Error::InvalidParameter {
                name: sp.name("loads"),
                value: loads.iter().map(|l| l.name()).collect::<Vec<_>>().join(","),
                valid: "force, moment, or force,moment".into(),
            });
        }
        let modal = params.as_ref().and_then(|f| f.modal.clone());
        if let Some(m) = &modal {
            self.refuse_beam_values(sp, m)?;
            if m.gauges() != gauges.len() {
                return Err(Error::Refused(format!(
                    "the {} file's experimental modal model describes {} gauge(s), and {} \
                     gives {}; give one position per gauge of the model (or none, for the \
                     file's)",
                    sp.name("params"),
                    m.gauges(),
                    sp.name("gauge-position"),
                    gauges.len()
                )));
            }
        }
        let damping = if !self.damping_ratio.is_empty() {
            Damping::Ratios(self.damping_ratio.clone())
        } else if self.damping.is_some() {
            Damping::Structural
        } else {
            match params.as_ref().and_then(|f| f.damping_ratio.clone()) {
                Some(z) => Damping::Ratios(z),
                None => Damping::Structural,
            }
        };
        damping.validate(&sp.name("damping-ratio"))?;
        let max_modes = modal
            .as_ref()
            .map_or(max_modes, |m| max_modes.min(m.modes()));
        let modes = check_count(&sp.name("modes"), self.modes, 1, max_modes).map_err(
            |e| match (&modal, e) {
                (Some(m), Error::InvalidParameter { name, value, .. }) => Error::InvalidParameter {
                    name,
                    value,
                    valid: format!(
                        "1 to {max_modes}: the {} file's experimental modal model lists {} modes",
                        sp.name("params"),
                        m.modes()
                    ),
                },
                (_, e) => e,
            },
        )?;
        let alpha = match self.alpha.unwrap_or(AlphaSetting::Fixed(0.5)) {
            AlphaSetting::Fixed(a) => AlphaSetting::Fixed(ALPHA.check(&sp.name("alpha"), a, "")?),
            AlphaSetting::Auto => AlphaSetting::Auto,
        };
        let noise_std = self
            .noise_std
            .map(|n| Bound::POSITIVE.check(&sp.name("noise-std"), n, "(strain)"))
            .transpose()?;
        let estimator = self.estimator_choice(sp, alpha, noise_std)?;
        // The file's covariance describes the file's values: one given beside it replaces
        // a fitted value, and the covariance no longer applies.
        let overridden = self.length.is_some()
            || self.ei.is_some()
            || self.mass_per_length.is_some()
            || self.damping.is_some()
            || !self.damping_ratio.is_empty()
            || !self.gauge_position.is_empty()
            || !self.strain_per_curvature.is_empty();
        let covariance = params
            .as_ref()
            .and_then(|f| f.covariance.clone())
            .filter(|_| !overridden && modal.is_none());
        Ok(SensorConfig {
            preset,
            beam,
            h,
            c,
            gauges,
            loads,
            modes,
            damping,
            modal,
            alpha,
            noise_std,
            estimator,
            covariance,
            spelling: sp,
        })
    }

    /// An experimental modal model has no beam: a beam value beside it is refused.
    fn refuse_beam_values(&self, sp: Spelling, m: &ExperimentalModes) -> Result<()> {
        let given = [
            ("length", self.length.is_some()),
            ("ei", self.ei.is_some()),
            ("mass-per-length", self.mass_per_length.is_some()),
            ("damping", self.damping.is_some()),
            ("damping-ratio", !self.damping_ratio.is_empty()),
            (
                "strain-per-curvature",
                !self.strain_per_curvature.is_empty(),
            ),
        ];
        match given.iter().find(|(_, g)| *g) {
            Some((key, _)) => Err(Error::Refused(format!(
                "{} is a beam parameter, and the {} file holds an experimental modal model \
                 ({} modes) without a beam; edit the file's `modal` section or drop the {}",
                sp.name(key),
                sp.name("params"),
                m.modes(),
                if sp == Spelling::Flags {
                    "flag"
                } else {
                    "keyword"
                },
            ))),
            None => Ok(()),
        }
    }
}

impl SensorConfig {
    /// This sensor with the fitted values named in `names` moved by `delta` (their units:
    /// `EI`, `damping`, `dampingRatio[k]`, `c[i]`, and the grey-box ends' `ln(name)` by
    /// their logarithm, as [`ParameterCovariance`] names them).
    pub fn with_parameters_moved(&self, names: &[String], delta: &[f64]) -> Result<SensorConfig> {
        let mut s = self.clone();
        let index = |name: &str, prefix: &str| -> Option<usize> {
            name.strip_prefix(prefix)?
                .strip_suffix(']')?
                .parse::<usize>()
                .ok()?
                .checked_sub(1)
        };
        for (name, d) in names.iter().zip(delta) {
            // The grey-box ends, carried by their logarithm: a step scales them.
            let end = name
                .strip_prefix("ln(")
                .and_then(|n| n.strip_suffix(')'))
                .and_then(|n| BOUNDARY_NAMES.iter().position(|b| *b == n));
            if let Some(i) = end {
                let mut b = s.beam.boundary.to_array();
                b[i] *= d.exp();
                s.beam.boundary = crate::beam::Boundary::from_array(b);
                continue;
            }
            let slot = match name.as_str() {
                "EI" => Some(&mut s.beam.ei),
                "damping" => {
                    matches!(s.damping, Damping::Structural).then_some(&mut s.beam.damping)
                }
                n => match (index(n, "dampingRatio["), index(n, "c[")) {
                    (Some(k), _) => match &mut s.damping {
                        Damping::Ratios(z) => z.get_mut(k),
                        Damping::Structural => None,
                    },
                    (_, Some(i)) => s.gauges.get_mut(i).map(|g| &mut g.strain_per_curvature),
                    _ => None,
                },
            };
            let Some(v) = slot else {
                return Err(Error::Refused(format!(
                    "the {} file's covariance names {name}, which this sensor has no fitted \
                     value for; write the file again with identify",
                    self.name("params")
                )));
            };
            *v += d;
        }
        s.h = s.gauges[0].position;
        s.c = s.gauges[0].strain_per_curvature;
        s.beam
            .validate_named(["length", "EI", "mass per length", "damping"])?;
        s.beam.boundary.validate()?;
        s.damping.validate("damping ratio")?;
        Ok(s)
    }

    /// The estimator's N-mode model: the beam with its damping, or the experimental
    /// modal model's first N modes.
    pub fn model(&self) -> Result<ModalModel> {
        self.model_with(self.modes)
    }

    /// The period of mode 1, T1 \[s\] (the scenarios' time unit).
    pub fn first_period(&self) -> f64 {
        match &self.modal {
            Some(m) => 1.0 / m.natural_frequency_hz[0],
            None => 2.0 * std::f64::consts::PI / self.beam.natural_frequency(1),
        }
    }

    /// The model with `modes` modes (a rig's plant: an experimental modal model gives
    /// every mode it lists).
    pub fn model_with(&self, modes: usize) -> Result<ModalModel> {
        match &self.modal {
            Some(m) => ModalModel::from_modes(m, self.h, modes.min(m.modes())),
            None => ModalModel::with_damping(&self.beam, self.h, self.c, modes, &self.damping),
        }
    }

    /// Whether this is the paper's sensor: one gauge and the force.
    pub fn is_single(&self) -> bool {
        self.gauges.len() == 1 && self.loads == [Load::Force]
    }

    /// The estimator's settings as JSON (alpha, or the Kalman tuning).
    pub fn estimator_json(&self, e: &crate::estimate::Estimated) -> serde_json::Value {
        serde_json::json!({
            "estimator": e.estimator,
            "alpha": e.alpha,
            "alpha_auto": e.alpha_choice.as_ref().map(|c| serde_json::json!({
                "predicted_rms_error": c.predicted_rms_error,
                "noise": c.noise,
            })),
            "kalman": e.kalman,
            "kalman_closed_loop_spectral_radius": e.kalman_closed_loop_radius,
        })
    }

    /// The beam as JSON, with the gauge factor (and the damping ratios, or the
    /// experimental modal model, when given).
    pub fn beam_json(&self) -> serde_json::Value {
        if let Some(m) = &self.modal {
            return serde_json::json!({ "modal": m });
        }
        let ratios = match &self.damping {
            Damping::Ratios(z) => Some(z.clone()),
            Damping::Structural => None,
        };
        let mut json = serde_json::json!({
            "name": self.preset.name,
            "length": self.beam.length,
            "ei": self.beam.ei,
            "mass_per_length": self.beam.mass_per_length,
            "damping": self.beam.damping,
            "strain_per_curvature": self.c,
        });
        if let Some(z) = ratios {
            json["damping_ratio"] = serde_json::json!(z);
        }
        json
    }

    /// The setting `key` as the front end spells it.
    pub fn name(&self, key: &str) -> String {
        self.spelling.name(key)
    }

    /// Runs the chosen estimator on `strain` sampled at tau \[s\].
    pub fn run_estimator(&self, model: &ModalModel, tau: f64, strain: &[f64]) -> Result<Estimated> {
        crate::estimate::estimate(self.estimator, model, tau, strain, self.noise_std).map_err(|e| {
            match self.estimator {
                Estimator::SeedAuto => Error::Refused(format!(
                    "{}: {e}; give a fixed {} (or {})",
                    self.spelling.given("alpha", "auto"),
                    self.name("alpha"),
                    self.name("noise-std")
                )),
                Estimator::Kalman { .. } => Error::Refused(format!(
                    "{}: {e}; give {} and {}",
                    self.spelling.given("estimator", "kalman"),
                    self.name("noise-std"),
                    self.name("force-rate-std")
                )),
                _ => e,
            }
        })
    }
}
