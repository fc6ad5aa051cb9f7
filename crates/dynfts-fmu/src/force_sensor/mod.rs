//! The DynamicForceSensor FMU model: strain in, estimated loads out. It maps FMI
//! variables ([`variables`], and [`gauges`] for gauges 2..4 and the moment) onto the
//! core's streaming estimator for any gauges and loads ([`dynfts_core::estimate::stream`])
//! and plugs into the generic FMI glue through [`Model`]; `state` is its serialised state
//! format.

pub mod gauges;
mod state;
pub mod variables;
pub mod variables3;

pub use variables::vr;

use dynfts_core::beam::{self, Beam, Boundary};
use dynfts_core::design::{
    MAX_DESIGN_MODES, is_minimum_phase, multi_sigma_min, require_minimum_phase,
};
use dynfts_core::error::{Error, format_intervals};
use dynfts_core::estimate::kalman::MultiSettings;
use dynfts_core::estimate::kalman::{MAX_LAG, default_noise_std};
use dynfts_core::estimate::stream::StepError;
use dynfts_core::estimate::stream::{Stream, StreamMethod};
use dynfts_core::estimate::theta::ALPHA;
use dynfts_core::model::multi::{MAX_GAUGES, MultiModel};
use dynfts_core::model::sampled::Hold;
use dynfts_core::model::{Damping, ExperimentalModes, ModalModel};
use dynfts_core::validate::{Bound, check_count};
use dynfts_fmi::export::{Log, Model, StepOutcome};
use dynfts_fmi::types::Status;
use dynfts_fmi::variable::Variable;
use std::ffi::CStr;

/// The 34 FMI 2.0 entry points hosting [`ForceSensorFmu`], in-process (not exported:
/// the binary, `fmu_build/dynamic_force_sensor`, exports its own). FMI's names.
#[allow(non_snake_case)]
pub mod exports {
    dynfts_fmi::fmi2_functions!(super::ForceSensorFmu, in_process);
}

/// The 75 FMI 3.0 entry points hosting [`ForceSensorFmu`], in-process, as [`exports`] for FMI 2.0.
#[allow(non_snake_case)]
pub mod exports3 {
    dynfts_fmi::fmi3_functions!(super::ForceSensorFmu, in_process);
}

impl dynfts_fmi::export::fmi3::Fmi3Model for ForceSensorFmu {
    fn variables3() -> &'static [dynfts_fmi::fmi3::Variable] {
        &variables3::VARIABLES3
    }

    #[inline]
    fn variable3_index(vr: u32) -> Option<usize> {
        variables3::index(vr)
    }
}

/// The GUID of `modelDescription/DynamicForceSensor/modelDescription.xml` (a test checks they agree).
pub const GUID: &CStr = c"{5f3c8a2e-9b1d-4e67-a0c4-d7f1e2b3c4a5}";

/// Largest `modes` the FMU accepts (design.sigmaMin is computed up to this N).
pub const MAX_FMU_MODES: usize = MAX_DESIGN_MODES;

/// The `estimator` parameter's values.
const ESTIMATOR_SEED: i32 = 0;
const ESTIMATOR_KALMAN: i32 = 1;
/// Entries of each parameter array (damping.ratio, modal.*): the largest `modes`.
pub const ARRAY_LEN: usize = 12;
/// `damping.model`: PDE (1)'s xi, or damping.ratio\[k\].
const DAMPING_STRUCTURAL: i32 = 0;
const DAMPING_RATIOS: i32 = 1;
/// `model.kind`: the beam, or the experimental modal model modal.*.
const MODEL_BEAM: i32 = 0;
const MODEL_MODAL: i32 = 1;
/// Default damping.ratio\[k\]: the steel preset's mode-1 ratio.
pub const DEFAULT_DAMPING_RATIO: f64 = 0.005;

/// The FMU's damping and experimental-model parameters (beside the beam's).
#[derive(Clone, Debug, PartialEq)]
pub struct ModalParameters {
    /// `damping.model`.
    pub damping_model: i32,
    /// `model.kind`.
    pub model_kind: i32,
    /// damping.ratio[1..12] \[1\].
    pub damping_ratio: [f64; ARRAY_LEN],
    /// modal.frequency[1..12] \[Hz\].
    pub frequency: [f64; ARRAY_LEN],
    /// modal.dampingRatio[1..12] \[1\].
    pub modal_damping_ratio: [f64; ARRAY_LEN],
    /// modal.staticGain[1..12] [strain/N].
    pub static_gain: [f64; ARRAY_LEN],
    /// modal.staticResidual [strain/N].
    pub static_residual: f64,
}

impl ModalParameters {
    /// The defaults: xi, the beam, and for modal.* the steel preset's modes with its
    /// 3-mode residual (so `model.kind = 1` alone reproduces the default beam; ratios
    /// of the modes PDE (1) overdamps, 9 to 12, are held at 0.99).
    pub fn defaults() -> &'static ModalParameters {
        static DEFAULTS: std::sync::OnceLock<ModalParameters> = std::sync::OnceLock::new();
        DEFAULTS.get_or_init(ModalParameters::compute_defaults)
    }

    fn compute_defaults() -> ModalParameters {
        let p = beam::steel();
        let all = ModalModel::new(&p.beam, p.gauge_position, p.strain_per_curvature, ARRAY_LEN)
            .expect("the steel preset is valid")
            .to_modes();
        let three: f64 = all.static_gain[..3].iter().sum();
        let full = p.strain_per_curvature * p.beam.static_curvature(p.gauge_position, 1.0);
        let arr = |v: &[f64]| -> [f64; ARRAY_LEN] { v.try_into().expect("12 modes") };
        ModalParameters {
            damping_model: DAMPING_STRUCTURAL,
            model_kind: MODEL_BEAM,
            damping_ratio: [DEFAULT_DAMPING_RATIO; ARRAY_LEN],
            frequency: arr(&all.natural_frequency_hz),
            // PDE (1) overdamps the steel beam from mode 9: held at 0.99 there.
            modal_damping_ratio: arr(&all.damping_ratio).map(|z| z.min(0.99)),
            static_gain: arr(&all.static_gain),
            static_residual: full - three,
        }
    }

    /// Which array (0 damping.ratio, 1 frequency, 2 dampingRatio, 3 staticGain) and
    /// entry value reference r is, if it is one of them.
    fn locate(r: u32) -> Option<(usize, usize)> {
        [
            vr::DAMPING_RATIO,
            vr::MODAL_FREQUENCY,
            vr::MODAL_DAMPING_RATIO,
            vr::MODAL_STATIC_GAIN,
        ]
        .iter()
        .position(|b| (*b..*b + ARRAY_LEN as u32).contains(&r))
        .map(|g| (g, (r % 100) as usize))
    }

    pub(super) fn arrays(&self) -> [&[f64; ARRAY_LEN]; 4] {
        [
            &self.damping_ratio,
            &self.frequency,
            &self.modal_damping_ratio,
            &self.static_gain,
        ]
    }

    /// The real parameter behind value reference r, if it is one of these.
    fn get(&self, r: u32) -> Option<f64> {
        if r == vr::MODAL_STATIC_RESIDUAL {
            return Some(self.static_residual);
        }
        Self::locate(r).map(|(g, k)| self.arrays()[g][k])
    }

    /// Sets it; false when r is none of these.
    fn set(&mut self, r: u32, v: f64) -> bool {
        if r == vr::MODAL_STATIC_RESIDUAL {
            self.static_residual = v;
            return true;
        }
        let Some((g, k)) = Self::locate(r) else {
            return false;
        };
        let a = match g {
            0 => &mut self.damping_ratio,
            1 => &mut self.frequency,
            2 => &mut self.modal_damping_ratio,
            _ => &mut self.static_gain,
        };
        a[k] = v;
        true
    }

    /// The N-mode model these parameters choose (beside the beam, h and c), each value
    /// named by its FMI variable in a refusal.
    fn model(&self, beam: &Beam, h: f64, c: f64, n: usize) -> Result<ModalModel, String> {
        let e = |e: Error| e.to_string();
        check_count("damping.model", self.damping_model as i64, 0, 1).map_err(e)?;
        check_count("model.kind", self.model_kind as i64, 0, 1).map_err(e)?;
        if self.model_kind == MODEL_MODAL {
            let modal = ExperimentalModes {
                natural_frequency_hz: self.frequency[..n].to_vec(),
                damping_ratio: self.modal_damping_ratio[..n].to_vec(),
                static_gain: self.static_gain[..n].to_vec(),
                static_residual: self.static_residual,
                further_gauges: Vec::new(),
                moment: None,
            };
            // The names the FMU's variables have.
            modal.validate("modal").map_err(|e| {
                e.to_string()
                    .replace("natural_frequency_hz", "frequency")
                    .replace("damping_ratio", "dampingRatio")
                    .replace("static_gain", "staticGain")
                    .replace("static_residual", "staticResidual")
            })?;
            return ModalModel::from_modes(&modal, h, n).map_err(e);
        }
        let damping = if self.damping_model == DAMPING_RATIOS {
            Damping::Ratios(self.damping_ratio[..n].to_vec())
        } else {
            Damping::Structural
        };
        ModalModel::with_damping(beam, h, c, n, &damping)
            .map_err(|e| e.to_string().replace("damping ratio[", "damping.ratio["))
    }
}

/// What initialisation builds.
#[derive(Clone, Debug)]
struct Run {
    stream: Stream,
    /// Time of the last strain sample the estimator consumed \[s\].
    last_sample_time: f64,
    /// The FMU's communication time \[s\].
    time: f64,
}

/// The FMU's variables and, once initialised, its estimator.
#[derive(Clone, Debug)]
pub struct ForceSensorFmu {
    beam: Beam,
    h: f64,
    c: f64,
    modes: i32,
    alpha: f64,
    strain: f64,
    force: f64,
    force_quasi_static: f64,
    sigma_min: f64,
    minimum_phase: bool,
    first_natural_frequency: f64,
    alpha_auto: bool,
    noise_std: f64,
    /// [`ESTIMATOR_SEED`] or [`ESTIMATOR_KALMAN`] once validated.
    estimator: i32,
    kalman_force_rate_std: f64,
    kalman_lag: i32,
    modal: ModalParameters,
    multi: gauges::GaugeParameters,
    /// The experimental model's further gauges and moment (model.kind = 1).
    modal_gauges: gauges::ModalGaugeParameters,
    moment: f64,
    moment_quasi_static: f64,
    run: Option<Run>,
}

/// Relative tolerance for "the same communication point".
const TIME_MATCH: f64 = 1e-9;

/// alpha set while stepping: out of line, so that every step's SetReal of the strain
/// inlines the test that it is not alpha.
#[cold]
#[inline(never)]
fn check_alpha(v: f64) -> Result<(), String> {
    ALPHA
        .check("alpha", v, "")
        .map(|_| ())
        .map_err(|e| e.to_string())
}

fn same_time(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= TIME_MATCH * scale.max(a.abs()).max(f64::MIN_POSITIVE)
}

impl ForceSensorFmu {
    /// The Kalman filter's gauge noise \[strain\] at a gauge with static strain
    /// `strain_per_newton` \[strain/N\]: `gauge.noiseStd`, or where it is 0 the strain of
    /// [`dynfts_core::estimate::kalman::DEFAULT_FORCE_RESOLUTION`] there.
    fn kalman_noise_std(&self, strain_per_newton: f64) -> f64 {
        if self.noise_std > 0.0 {
            self.noise_std
        } else {
            default_noise_std(strain_per_newton)
        }
    }

    /// Whether the Kalman filter runs (estimator = 1).
    fn is_kalman(&self) -> bool {
        self.estimator == ESTIMATOR_KALMAN
    }

    /// The streaming estimator the parameters choose for `model`: eq. (12) at the given
    /// or the automatic alpha, or the Kalman filter with each gauge's noise (where
    /// `gauge.noiseStd` is 0, the default force resolution's strain there) and the loads'
    /// rates.
    pub(super) fn stream_method(&self, model: &MultiModel) -> StreamMethod {
        if self.is_kalman() {
            let gains = model.full_static_gain();
            let mut rate_std = vec![self.kalman_force_rate_std];
            if model.inputs() == 2 {
                rate_std.push(self.multi.moment_rate_std);
            }
            StreamMethod::Kalman(MultiSettings {
                noise_std: (0..gains.nrows())
                    .map(|i| self.kalman_noise_std(gains[(i, 0)]))
                    .collect(),
                rate_std,
                lag: self.kalman_lag.max(1) as usize,
                hold: Hold::First,
            })
        } else if self.alpha_auto {
            StreamMethod::SeedAuto {
                noise_std: self.noise_std,
            }
        } else {
            StreamMethod::Seed
        }
    }

    /// The model the parameters choose, checked and named by FMI variables: one gauge's
    /// (the beam's, or its experimental modal model) as the general model, or several
    /// gauges' and loads'.
    pub(super) fn sensor_model(&self) -> Result<MultiModel, String> {
        if self.multi.active() {
            self.build_multi_model()
        } else {
            Ok(MultiModel::from_channel(&self.build_model()?))
        }
    }

    /// The validated model, named by FMI variables.
    fn build_model(&self) -> Result<ModalModel, String> {
        let e = |e: Error| e.to_string();
        self.beam
            .boundary
            .validate_named(variables::BOUNDARY_NAMES)
            .map_err(e)?;
        self.beam.validate_named(variables::BEAM_NAMES).map_err(e)?;
        Bound::open(0.0, self.beam.length)
            .check(
                "gauge.position",
                self.h,
                "m (the open interval (0, beam.length))",
            )
            .map_err(e)?;
        Bound::POSITIVE
            .check("gauge.strainPerCurvature", self.c, "m")
            .map_err(e)?;
        let n = check_count("modes", self.modes as i64, 1, MAX_FMU_MODES).map_err(e)?;
        ALPHA.check("alpha", self.alpha, "").map_err(e)?;
        Bound::NON_NEGATIVE
            .check(
                "gauge.noiseStd",
                self.noise_std,
                "(strain; 0: estimated from the data by alphaAuto, 1e-7 for the Kalman filter)",
            )
            .map_err(e)?;
        check_count(
            "estimator",
            self.estimator as i64,
            ESTIMATOR_SEED as usize,
            ESTIMATOR_KALMAN as usize,
        )
        .map_err(e)?;
        // Checked whatever the estimator: it sizes buffers (a deserialised state with a
        // corrupted lag once asked for 16 GB; found by fuzzing).
        check_count("kalman.lag", self.kalman_lag as i64, 1, MAX_LAG).map_err(e)?;
        if self.is_kalman() && self.alpha_auto {
            return Err(
                "alphaAuto = true chooses eq. (12)'s alpha, and estimator = 1 (the \
                 Kalman filter, the default) has none; set estimator = 0 to use alphaAuto, or \
                 alphaAuto = false"
                    .into(),
            );
        }
        if self.is_kalman() {
            Bound::POSITIVE
                .check("kalman.forceRateStd", self.kalman_force_rate_std, "N/s")
                .map_err(e)?;
        }
        self.modal.model(&self.beam, self.h, self.c, n)
    }

    /// A stream error in FMI terms.
    fn step_error(e: StepError, t: f64) -> String {
        match e {
            StepError::Kalman { tau, error } => {
                format!("estimator = 1 (kalman) at sampling period {tau} s: {error}")
            }
            StepError::AutoAlpha(error) => format!("alphaAuto: {error}"),
            StepError::Configure(error) => error.to_string(),
            StepError::NonFinite { strain } => format!(
                "the force estimate at t = {t} s became non-finite from strain = {strain}; the \
                 state is left as before this step"
            ),
            StepError::Build { tau, error } => {
                format!("at t = {t} s the estimator cannot run at sampling period {tau} s: {error}")
            }
            StepError::NonFiniteLoads => format!(
                "the estimate at t = {t} s became non-finite; the state is left as before this step"
            ),
        }
    }

    /// The stream the parameters choose, checked and named by FMI variables, for gauges
    /// whose first strains are `y0`: eq. (12) only where the configuration is minimum
    /// phase. Sets the design outputs.
    fn build_stream(&mut self, y0: &[f64]) -> Result<Stream, String> {
        // The model's checks first: the beam, the gauges, N, alpha, noise, estimator.
        let model = self.sensor_model()?;
        if let Some(i) = y0.iter().position(|v| !v.is_finite()) {
            let name = if i == 0 {
                "strain".to_string()
            } else {
                format!("gauge{}.strain", i + 1)
            };
            return Err(format!(
                "{name} = {} at initialisation is not finite; the estimator starts from the \
                 static equilibrium of the first strain sample, which must be a number",
                y0[i]
            ));
        }
        let kalman = self.estimator == ESTIMATOR_KALMAN;
        // Only eq. (12) inverts the zeros; the Kalman filter is stable whatever they are
        // (its closed loop is checked when it is built, at the first step).
        let minimum_phase = is_minimum_phase(&model).map_err(|e| e.to_string())?;
        if !minimum_phase && !kalman {
            return Err(match model.single_channel() {
                Some(channel) => Self::not_minimum_phase(&channel),
                None => format!(
                    "the configuration (gauges = {}, loads = {}, modes = {}) is not minimum \
                     phase: an invariant zero has real part {:.6e} rad/s >= 0, so eq. (12)'s \
                     inverse would diverge; find admissible positions with `dynfts design \
                     --gauge-position ... --loads ...`, lower modes, or use estimator = 1 \
                     (kalman)",
                    y0.len(),
                    self.multi.loads,
                    self.modes,
                    model.max_zero_real().ok().flatten().unwrap_or(f64::NAN)
                ),
            });
        }
        self.minimum_phase = minimum_phase;
        self.first_natural_frequency = model.omega[0] / (2.0 * std::f64::consts::PI);
        let e = |e: Error| e.to_string();
        self.sigma_min = multi_sigma_min(&model).map_err(e)?;
        let method = self.stream_method(&model);
        Stream::new(model, method, self.alpha).map_err(e)
    }

    /// The refusal of eq. (12) at a gauge that is not minimum phase, with where it may go.
    fn not_minimum_phase(model: &ModalModel) -> String {
        match require_minimum_phase(model).err() {
            Some(Error::NotMinimumPhase {
                h,
                modes,
                max_zero_real,
                admissible,
            }) => format!(
                "gauge.position = {h} m is not minimum phase for modes = {modes}: a \
                 transmission zero has real part {max_zero_real:.6e} rad/s >= 0, so the \
                 inverse would diverge. Admissible gauge.position for modes = {modes}: \
                 {}; or lower modes, or estimator = 1 (kalman)",
                format_intervals(&admissible)
            ),
            Some(other) => format!("{other}; or estimator = 1 (kalman)"),
            None => "the model is not minimum phase; use estimator = 1 (kalman)".into(),
        }
    }
}

impl Model for ForceSensorFmu {
    const MODEL_IDENTIFIER: &'static str = "DynamicForceSensor";
    const GUID: &'static str = match GUID.to_str() {
        Ok(s) => s,
        Err(_) => panic!("the GUID is ASCII"),
    };

    fn variables() -> &'static [Variable] {
        &variables::VARIABLES
    }

    #[inline]
    fn variable_index(r: u32) -> Option<usize> {
        variables::index(r)
    }

    fn new() -> ForceSensorFmu {
        let p = beam::steel();
        ForceSensorFmu {
            beam: p.beam,
            h: p.gauge_position,
            c: p.strain_per_curvature,
            modes: 3,
            alpha: 0.5,
            strain: 0.0,
            force: 0.0,
            force_quasi_static: 0.0,
            sigma_min: 0.0,
            minimum_phase: false,
            first_natural_frequency: 0.0,
            alpha_auto: false,
            noise_std: 0.0,
            estimator: ESTIMATOR_KALMAN,
            kalman_force_rate_std: 1500.0,
            kalman_lag: 1,
            modal: ModalParameters::defaults().clone(),
            multi: gauges::GaugeParameters::default(),
            modal_gauges: gauges::ModalGaugeParameters::defaults().clone(),
            moment: 0.0,
            moment_quasi_static: 0.0,
            run: None,
        }
    }

    fn get_real(&self, r: u32) -> f64 {
        let modal = |k: u32, velocity: bool| match self.run.as_ref() {
            Some(run) => run.stream.modal_coordinate(k as usize, velocity),
            None => 0.0,
        };
        match r {
            vr::BEAM_LENGTH => self.beam.length,
            vr::BEAM_EI => self.beam.ei,
            vr::BEAM_MASS_PER_LENGTH => self.beam.mass_per_length,
            vr::BEAM_DAMPING => self.beam.damping,
            vr::GAUGE_POSITION => self.h,
            vr::GAUGE_STRAIN_PER_CURVATURE => self.c,
            vr::ALPHA => self.alpha,
            vr::STRAIN => self.strain,
            vr::FORCE => self.force,
            vr::FORCE_QUASI_STATIC => self.force_quasi_static,
            vr::SIGMA_MIN => self.sigma_min,
            vr::FIRST_NATURAL_FREQUENCY => self.first_natural_frequency,
            vr::GAUGE_NOISE_STD => self.noise_std,
            vr::KALMAN_FORCE_RATE_STD => self.kalman_force_rate_std,
            vr::MOMENT => self.moment,
            // 0 where no standard deviation is known (eq. (12); before the first step).
            vr::FORCE_STD | vr::MOMENT_STD => self
                .run
                .as_ref()
                .and_then(|run| run.stream.load_std((r - vr::FORCE_STD) as usize))
                .unwrap_or(0.0),
            vr::MOMENT_QUASI_STATIC => self.moment_quasi_static,
            r if (vr::BEAM_BOUNDARY..vr::BEAM_BOUNDARY + 4).contains(&r) => {
                self.beam.boundary.to_array()[(r - vr::BEAM_BOUNDARY) as usize]
            }
            vr::ALPHA_ACTIVE => match self.run.as_ref().map(|r| &r.stream) {
                Some(stream) => stream.alpha_active(self.alpha),
                None if self.is_kalman() => 0.0,
                None => self.alpha,
            },
            r if (vr::Q..vr::Q + 12).contains(&r) => modal(r - vr::Q, false),
            r if (vr::QDOT..vr::QDOT + 12).contains(&r) => modal(r - vr::QDOT, true),
            r => self
                .modal
                .get(r)
                .or_else(|| self.multi.get(r))
                .or_else(|| self.modal_gauges.get(r))
                .unwrap_or(0.0),
        }
    }

    fn get_integer(&self, r: u32) -> i32 {
        match r {
            vr::ESTIMATOR => self.estimator,
            vr::KALMAN_LAG => self.kalman_lag,
            vr::DAMPING_MODEL => self.modal.damping_model,
            vr::MODEL_KIND => self.modal.model_kind,
            vr::GAUGES => self.multi.gauges,
            vr::LOADS => self.multi.loads,
            // Samples between the strain sample and the force estimate that answers it.
            vr::DELAY_SAMPLES if self.is_kalman() => self.kalman_lag,
            vr::DELAY_SAMPLES => 0,
            _ => self.modes,
        }
    }

    fn get_boolean(&self, r: u32) -> bool {
        match r {
            vr::ALPHA_AUTO => self.alpha_auto,
            _ => self.minimum_phase,
        }
    }

    #[inline]
    fn check_real(&self, r: u32, v: f64, during_steps: bool) -> Result<(), String> {
        // While stepping alpha takes effect at once, so it is checked at once; the fixed
        // parameters are checked together at ExitInitializationMode; a non-finite strain
        // is accepted here and handled by fmi2DoStep.
        if r == vr::ALPHA && during_steps {
            return check_alpha(v);
        }
        Ok(())
    }

    #[inline]
    fn set_real(&mut self, r: u32, v: f64) {
        match r {
            vr::BEAM_LENGTH => self.beam.length = v,
            vr::BEAM_EI => self.beam.ei = v,
            vr::BEAM_MASS_PER_LENGTH => self.beam.mass_per_length = v,
            vr::BEAM_DAMPING => self.beam.damping = v,
            vr::GAUGE_POSITION => self.h = v,
            vr::GAUGE_STRAIN_PER_CURVATURE => self.c = v,
            vr::ALPHA => self.alpha = v,
            vr::STRAIN => self.strain = v,
            vr::GAUGE_NOISE_STD => self.noise_std = v,
            vr::KALMAN_FORCE_RATE_STD => self.kalman_force_rate_std = v,
            r if (vr::BEAM_BOUNDARY..vr::BEAM_BOUNDARY + 4).contains(&r) => {
                let mut b = self.beam.boundary.to_array();
                b[(r - vr::BEAM_BOUNDARY) as usize] = v;
                self.beam.boundary = Boundary::from_array(b);
            }
            // The further gauges first: a several-gauge run sets their strains every step.
            r => {
                if !self.multi.set(r, v) && !self.modal.set(r, v) {
                    self.modal_gauges.set(r, v);
                }
            }
        }
    }

    fn set_integer(&mut self, r: u32, v: i32) {
        match r {
            vr::ESTIMATOR => self.estimator = v,
            vr::KALMAN_LAG => self.kalman_lag = v,
            vr::DAMPING_MODEL => self.modal.damping_model = v,
            vr::MODEL_KIND => self.modal.model_kind = v,
            vr::GAUGES => self.multi.gauges = v,
            vr::LOADS => self.multi.loads = v,
            _ => self.modes = v,
        }
    }

    fn set_boolean(&mut self, r: u32, v: bool) {
        if r == vr::ALPHA_AUTO {
            self.alpha_auto = v;
        }
    }

    fn exit_initialization(&mut self, start_time: f64, log: &Log) -> Result<(), String> {
        let mut strains = [0.0; MAX_GAUGES];
        let p = self.multi.strains(self.strain, &mut strains);
        let mut stream = self.build_stream(&strains[..p])?;
        let m = stream.loads();
        let mut out = [0.0; 2];
        stream.start(&strains[..p], &mut out[..m]);
        (self.force, self.moment) = (out[0], out[1]);
        stream.quasi_static(&strains[..p], &mut out[..m]);
        (self.force_quasi_static, self.moment_quasi_static) = (out[0], out[1]);
        if self.multi.active() {
            log.event(&format!(
                "initialised: {p} gauges, {m} loads, N = {}, sigma_min = {:.6e}, f1 = {:.3} Hz, \
                 force(t0) = {} N, moment(t0) = {} N m",
                stream.modes(),
                self.sigma_min,
                self.first_natural_frequency,
                self.force + 0.0,
                self.moment + 0.0
            ));
        } else {
            log.event(&format!(
                "initialised: N = {}, h = {} m, sigma_min = {:.6e}, f1 = {:.3} Hz, force(t0) = {} N",
                stream.modes(),
                self.h,
                self.sigma_min,
                self.first_natural_frequency,
                self.force + 0.0 // -0 prints as 0
            ));
        }
        self.run = Some(Run {
            stream,
            last_sample_time: start_time,
            time: start_time,
        });
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> StepOutcome {
        let run = self.run.as_mut().ok_or("the FMU is not initialised")?;
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "communicationStepSize = {h} s must be positive and finite"
            ));
        }
        if !t.is_finite() || !same_time(t, run.time, h) {
            return Err(format!(
                "currentCommunicationPoint = {t} s, but the FMU is at {} s: steps must follow \
                 each other without gaps (or restore a saved FMU state first)",
                run.time
            ));
        }
        let mut strains = [0.0; MAX_GAUGES];
        let p = self.multi.strains(self.strain, &mut strains);
        if let Some(i) = strains[..p].iter().position(|v| !v.is_finite()) {
            let name = if i == 0 {
                "strain".to_string()
            } else {
                format!("gauge{}.strain", i + 1)
            };
            log.log(
                Status::Warning,
                &format!(
                    "fmi2DoStep: {name} = {} at t = {t} s is not finite; the estimate is \
                     held and the estimator resumes with the next finite sample",
                    strains[i]
                ),
            );
            run.time = t + h;
            return Ok(Status::Warning);
        }
        // Only before the first step are the two times equal (both the start time): the
        // sample at t0 was taken at initialisation; take it again in case the master set
        // a new value since.
        let first = run.time == run.last_sample_time;
        let tau = t - run.last_sample_time;
        let (mut loads, mut quasi_static) = ([0.0; 2], [0.0; 2]);
        run.stream
            .step_with_quasi_static(
                first,
                &strains[..p],
                tau,
                self.alpha,
                &mut loads,
                &mut quasi_static,
            )
            .map_err(|e| Self::step_error(e, t))?;
        (self.force, self.moment) = (loads[0], loads[1]);
        (self.force_quasi_static, self.moment_quasi_static) = (quasi_static[0], quasi_static[1]);
        run.last_sample_time = t;
        run.time = t + h;
        Ok(Status::Ok)
    }

    fn last_successful_time(&self) -> f64 {
        self.run.as_ref().map_or(0.0, |r| r.time)
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        state::save(self, out);
    }

    fn deserialize(bytes: &[u8]) -> Result<ForceSensorFmu, String> {
        state::load(bytes)
    }
}
