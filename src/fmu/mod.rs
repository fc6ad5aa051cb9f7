//! The DynamicForceSensor FMU model: strain in, estimated tip force out, with the eq. (12)
//! inverter of the physics core behind it. It plugs into the generic FMI layer through
//! [`Model`]; the variable table here must match `modelDescription/modelDescription.xml`
//! (a test checks every entry).

use crate::beam::{self, Beam};
use crate::design::{MAX_DESIGN_MODES, require_minimum_phase, sigma_min};
use crate::error::{Error, format_intervals};
use crate::estimate::kalman::{KalmanEstimator, KalmanSettings, MAX_LAG};
use crate::estimate::theta::alpha::{ONLINE_GRID, OnlineAlpha, online_alpha};
use crate::estimate::theta::{ALPHA, Inverter, quasi_static_force};
use crate::fmi::export::{Log, Model, StepOutcome};
use crate::fmi::types::Status;
use crate::fmi::variable::{Causality, Kind, Variability, Variable};
use crate::model::ModalModel;
use crate::model::sampled::Hold;
use crate::validate::{Bound, check_count};
use std::ffi::CStr;

/// Value references.
pub mod vr {
    pub const BEAM_LENGTH: u32 = 1;
    pub const BEAM_EI: u32 = 2;
    pub const BEAM_MASS_PER_LENGTH: u32 = 3;
    pub const BEAM_DAMPING: u32 = 4;
    pub const GAUGE_POSITION: u32 = 5;
    pub const GAUGE_STRAIN_PER_CURVATURE: u32 = 6;
    pub const MODES: u32 = 7;
    pub const ALPHA: u32 = 8;
    pub const STRAIN: u32 = 9;
    pub const FORCE: u32 = 10;
    pub const FORCE_QUASI_STATIC: u32 = 11;
    pub const SIGMA_MIN: u32 = 12;
    pub const MINIMUM_PHASE: u32 = 13;
    pub const FIRST_NATURAL_FREQUENCY: u32 = 14;
    pub const ALPHA_AUTO: u32 = 15;
    pub const GAUGE_NOISE_STD: u32 = 16;
    pub const ESTIMATOR: u32 = 17;
    pub const KALMAN_FORCE_RATE_STD: u32 = 18;
    pub const KALMAN_LAG: u32 = 19;
    pub const DELAY_SAMPLES: u32 = 20;
    /// After the modal coordinates, so their positions in a logged group stay put.
    pub const ALPHA_ACTIVE: u32 = 300;
    /// estimator.q[k] is Q + k - 1.
    pub const Q: u32 = 100;
    /// estimator.qdot[k] is QDOT + k - 1.
    pub const QDOT: u32 = 200;
}

/// The GUID of `modelDescription/modelDescription.xml` (a test checks they agree).
pub const GUID: &CStr = c"{5f3c8a2e-9b1d-4e67-a0c4-d7f1e2b3c4a5}";

/// Largest `modes` the FMU accepts (design.sigmaMin is computed up to this N).
pub const MAX_FMU_MODES: usize = MAX_DESIGN_MODES;

const fn var(
    name: &'static str,
    vr: u32,
    kind: Kind,
    causality: Causality,
    variability: Variability,
) -> Variable {
    Variable {
        vr,
        name,
        kind,
        causality,
        variability,
    }
}
const fn fixed(name: &'static str, vr: u32) -> Variable {
    var(
        name,
        vr,
        Kind::Real,
        Causality::Parameter,
        Variability::Fixed,
    )
}
const fn local(name: &'static str, vr: u32) -> Variable {
    var(
        name,
        vr,
        Kind::Real,
        Causality::Local,
        Variability::Continuous,
    )
}

static VARIABLES: [Variable; 45] = [
    fixed("beam.length", vr::BEAM_LENGTH),
    fixed("beam.EI", vr::BEAM_EI),
    fixed("beam.massPerLength", vr::BEAM_MASS_PER_LENGTH),
    fixed("beam.damping", vr::BEAM_DAMPING),
    fixed("gauge.position", vr::GAUGE_POSITION),
    fixed("gauge.strainPerCurvature", vr::GAUGE_STRAIN_PER_CURVATURE),
    var(
        "modes",
        vr::MODES,
        Kind::Integer,
        Causality::Parameter,
        Variability::Fixed,
    ),
    var(
        "alpha",
        vr::ALPHA,
        Kind::Real,
        Causality::Parameter,
        Variability::Tunable,
    ),
    var(
        "strain",
        vr::STRAIN,
        Kind::Real,
        Causality::Input,
        Variability::Continuous,
    ),
    var(
        "force",
        vr::FORCE,
        Kind::Real,
        Causality::Output,
        Variability::Continuous,
    ),
    var(
        "forceQuasiStatic",
        vr::FORCE_QUASI_STATIC,
        Kind::Real,
        Causality::Output,
        Variability::Continuous,
    ),
    var(
        "design.sigmaMin",
        vr::SIGMA_MIN,
        Kind::Real,
        Causality::CalculatedParameter,
        Variability::Fixed,
    ),
    var(
        "design.minimumPhase",
        vr::MINIMUM_PHASE,
        Kind::Boolean,
        Causality::CalculatedParameter,
        Variability::Fixed,
    ),
    var(
        "design.firstNaturalFrequency",
        vr::FIRST_NATURAL_FREQUENCY,
        Kind::Real,
        Causality::CalculatedParameter,
        Variability::Fixed,
    ),
    var(
        "alphaAuto",
        vr::ALPHA_AUTO,
        Kind::Boolean,
        Causality::Parameter,
        Variability::Fixed,
    ),
    fixed("gauge.noiseStd", vr::GAUGE_NOISE_STD),
    var(
        "estimator",
        vr::ESTIMATOR,
        Kind::Integer,
        Causality::Parameter,
        Variability::Fixed,
    ),
    fixed("kalman.forceRateStd", vr::KALMAN_FORCE_RATE_STD),
    var(
        "kalman.lag",
        vr::KALMAN_LAG,
        Kind::Integer,
        Causality::Parameter,
        Variability::Fixed,
    ),
    var(
        "estimator.delaySamples",
        vr::DELAY_SAMPLES,
        Kind::Integer,
        Causality::CalculatedParameter,
        Variability::Fixed,
    ),
    local("estimator.q[1]", 100),
    local("estimator.q[2]", 101),
    local("estimator.q[3]", 102),
    local("estimator.q[4]", 103),
    local("estimator.q[5]", 104),
    local("estimator.q[6]", 105),
    local("estimator.q[7]", 106),
    local("estimator.q[8]", 107),
    local("estimator.q[9]", 108),
    local("estimator.q[10]", 109),
    local("estimator.q[11]", 110),
    local("estimator.q[12]", 111),
    local("estimator.qdot[1]", 200),
    local("estimator.qdot[2]", 201),
    local("estimator.qdot[3]", 202),
    local("estimator.qdot[4]", 203),
    local("estimator.qdot[5]", 204),
    local("estimator.qdot[6]", 205),
    local("estimator.qdot[7]", 206),
    local("estimator.qdot[8]", 207),
    local("estimator.qdot[9]", 208),
    local("estimator.qdot[10]", 209),
    local("estimator.qdot[11]", 210),
    local("estimator.qdot[12]", 211),
    local("alphaActive", vr::ALPHA_ACTIVE),
];

/// What initialisation builds.
#[derive(Clone, Debug)]
struct Run {
    model: ModalModel,
    inverter: Inverter,
    /// Time of the last strain sample the inverter consumed [s].
    last_sample_time: f64,
    /// The FMU's communication time [s].
    time: f64,
    /// Preallocated copy of the Kalman filter's state, to undo a failed step (eq. (12)'s
    /// inverter leaves itself untouched on a non-finite estimate).
    backup: Vec<f64>,
    /// The active (tau, alpha) of the inverter.
    configured: (f64, f64),
    /// EI / (c (L - h)) [N]: the quasi-static estimate per unit strain.
    quasi_static_gain: f64,
    /// With alphaAuto: the online choice, built at the first step (when tau is known).
    auto: Option<Box<OnlineAlpha>>,
    /// With estimator = 1: the Kalman filter, built at the first step (when tau is known).
    kalman: Option<Box<KalmanEstimator>>,
    /// Its settings (fixed parameters, so taken once at initialisation).
    kalman_settings: KalmanSettings,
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
    /// 0: eq. (12); 1: the augmented Kalman filter.
    estimator: i32,
    kalman_force_rate_std: f64,
    kalman_lag: i32,
    run: Option<Run>,
}

impl Run {
    /// One Kalman step on strain y at time t, undone if the estimate is not finite.
    fn kalman_estimate(
        &mut self,
        y: f64,
        t: f64,
    ) -> Result<crate::estimate::theta::Estimate, String> {
        let k = self
            .kalman
            .as_mut()
            .ok_or("the Kalman filter is not built")?;
        let len = k.state().len();
        self.backup[..len].copy_from_slice(k.state());
        let sample = k.sample();
        let e = k.step(y);
        if !e.force.is_finite() {
            k.restore(&self.backup[..len], sample);
            return Err(format!(
                "the force estimate at t = {t} s became non-finite from strain = {y}; the \
                 state is left as before this step"
            ));
        }
        Ok(e)
    }
}

/// With estimator = 1: builds the Kalman filter at the first step (starting from the
/// sample taken at initialisation) and again when the sampling period changes (carrying
/// the state over).
fn kalman_step(run: &mut Run, tau: f64) -> Result<(), String> {
    let settings = run.kalman_settings;
    let stale = run
        .kalman
        .as_ref()
        .is_none_or(|k| (k.tau() - tau).abs() > crate::estimate::theta::TAU_MATCH * k.tau());
    if !stale {
        return Ok(());
    }
    let mut fresh = KalmanEstimator::new(&run.model, tau, settings)
        .map_err(|e| format!("estimator = 1 (kalman) at sampling period {tau} s: {e}"))?;
    match &run.kalman {
        None => {
            fresh.start(run.inverter.history().0);
        }
        Some(old) => {
            let n = run.model.modes();
            let mut x = vec![0.0; 2 * n];
            let mut forces = vec![0.0; settings.lag + 1];
            old.physical_state(&mut x, &mut forces);
            fresh.load_physical_state(&x, &forces, old.sample());
        }
    }
    run.kalman = Some(Box::new(fresh));
    Ok(())
}

/// With alphaAuto: feeds strain y to the online choice (built, with the kernels of its
/// whole grid, on the first step and again when the sampling period changes) and returns
/// the alpha to use.
fn auto_alpha(run: &mut Run, tau: f64, start: f64, noise_std: f64, y: f64) -> Result<f64, String> {
    let stale = run
        .auto
        .as_ref()
        .is_none_or(|a| (a.tau() - tau).abs() > crate::estimate::theta::TAU_MATCH * a.tau());
    if stale {
        let first = (0..ONLINE_GRID)
            .min_by(|a, b| {
                (online_alpha(*a) / start)
                    .ln()
                    .abs()
                    .total_cmp(&(online_alpha(*b) / start).ln().abs())
            })
            .unwrap_or(0);
        let sigma = (noise_std > 0.0).then_some(noise_std);
        let y_prev = run.inverter.history().0;
        let auto = OnlineAlpha::new(&run.model, tau, y_prev, sigma, first)
            .map_err(|e| format!("alphaAuto: {e}"))?;
        for k in 0..ONLINE_GRID {
            run.inverter
                .prepare(tau, online_alpha(k))
                .map_err(|e| format!("alphaAuto: {e}"))?;
        }
        run.auto = Some(Box::new(auto));
    }
    let auto = run.auto.as_mut().expect("built above");
    Ok(online_alpha(auto.push(y)))
}

/// Relative tolerance for "the same communication point".
const TIME_MATCH: f64 = 1e-9;

fn same_time(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= TIME_MATCH * scale.max(a.abs()).max(f64::MIN_POSITIVE)
}

impl ForceSensorFmu {
    /// Samples between the strain sample and the force estimate that answers it.
    fn delay_samples(&self) -> i32 {
        if self.estimator == 1 {
            self.kalman_lag
        } else {
            0
        }
    }

    /// The Kalman filter's settings from the parameters.
    fn kalman_settings(&self) -> KalmanSettings {
        KalmanSettings {
            noise_std: self.noise_std,
            force_rate_std: self.kalman_force_rate_std,
            lag: self.kalman_lag.max(1) as usize,
            hold: Hold::First,
            static_correction: true,
        }
    }

    /// The validated model, named by FMI variables.
    fn build_model(&self) -> Result<ModalModel, String> {
        let e = |e: Error| e.to_string();
        self.beam
            .validate_named([
                "beam.length",
                "beam.EI",
                "beam.massPerLength",
                "beam.damping",
            ])
            .map_err(e)?;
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
                "(strain; 0 estimates it from the data)",
            )
            .map_err(e)?;
        check_count("estimator", self.estimator as i64, 0, 1).map_err(e)?;
        // Checked whatever the estimator: it sizes buffers (a deserialised state with a
        // corrupted lag once asked for 16 GB; found by fuzzing).
        check_count("kalman.lag", self.kalman_lag as i64, 1, MAX_LAG).map_err(e)?;
        if self.estimator == 1 {
            Bound::POSITIVE
                .check(
                    "gauge.noiseStd",
                    self.noise_std,
                    "(strain) with estimator = 1 (kalman)",
                )
                .map_err(e)?;
            Bound::POSITIVE
                .check("kalman.forceRateStd", self.kalman_force_rate_std, "N/s")
                .map_err(e)?;
        }
        ModalModel::new(&self.beam, self.h, self.c, n).map_err(e)
    }
}

impl Model for ForceSensorFmu {
    const MODEL_IDENTIFIER: &'static str = "DynamicForceSensor";
    const GUID: &'static str = match GUID.to_str() {
        Ok(s) => s,
        Err(_) => panic!("the GUID is ASCII"),
    };

    fn variables() -> &'static [Variable] {
        &VARIABLES
    }

    #[inline]
    fn variable_index(r: u32) -> Option<usize> {
        // The table's layout: 1..=20, then q[1..12] from 100, qdot[1..12] from 200, and
        // alphaActive at 300.
        match r {
            1..=20 => Some(r as usize - 1),
            100..=111 => Some(20 + (r - 100) as usize),
            200..=211 => Some(32 + (r - 200) as usize),
            300 => Some(44),
            _ => None,
        }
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
            estimator: 0,
            kalman_force_rate_std: 1500.0,
            kalman_lag: 1,
            run: None,
        }
    }

    fn get_real(&self, r: u32) -> f64 {
        let modal = |k: u32, velocity: bool| {
            self.run.as_ref().map_or(0.0, |run| {
                let n = run.model.modes() as u32;
                let i = (k + if velocity { n } else { 0 }) as usize;
                match &run.kalman {
                    _ if k >= n => 0.0,
                    Some(kf) => kf.modal_coordinate(i),
                    // eq. (12), or the static start before the Kalman filter exists.
                    None => run.inverter.modal_coordinate(i),
                }
            })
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
            vr::ALPHA_ACTIVE if self.estimator == 1 => 0.0,
            vr::ALPHA_ACTIVE => self.run.as_ref().map_or(self.alpha, |r| r.inverter.alpha()),
            r if (vr::Q..vr::Q + 12).contains(&r) => modal(r - vr::Q, false),
            r if (vr::QDOT..vr::QDOT + 12).contains(&r) => modal(r - vr::QDOT, true),
            _ => 0.0,
        }
    }

    fn get_integer(&self, r: u32) -> i32 {
        match r {
            vr::ESTIMATOR => self.estimator,
            vr::KALMAN_LAG => self.kalman_lag,
            vr::DELAY_SAMPLES => self.delay_samples(),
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
            ALPHA.check("alpha", v, "").map_err(|e| e.to_string())?;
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
            _ => {}
        }
    }

    fn set_integer(&mut self, r: u32, v: i32) {
        match r {
            vr::ESTIMATOR => self.estimator = v,
            vr::KALMAN_LAG => self.kalman_lag = v,
            _ => self.modes = v,
        }
    }

    fn set_boolean(&mut self, r: u32, v: bool) {
        if r == vr::ALPHA_AUTO {
            self.alpha_auto = v;
        }
    }

    fn exit_initialization(&mut self, start_time: f64, log: &Log) -> Result<(), String> {
        let model = self.build_model()?;
        if !self.strain.is_finite() {
            return Err(format!(
                "strain = {} at initialisation is not finite; the estimator starts from the \
                 static equilibrium of the first strain sample, which must be a number",
                self.strain
            ));
        }
        require_minimum_phase(&model).map_err(|e| match e {
            Error::NotMinimumPhase {
                h,
                modes,
                max_zero_real,
                admissible,
            } => format!(
                "gauge.position = {h} m is not minimum phase for modes = {modes}: a transmission \
                 zero has real part {max_zero_real:.6e} rad/s >= 0, so the inverse would diverge. \
                 Admissible gauge.position for modes = {modes}: {}; or lower modes",
                format_intervals(&admissible)
            ),
            other => other.to_string(),
        })?;
        self.sigma_min = sigma_min(&model).map_err(|e| e.to_string())?;
        self.minimum_phase = true;
        self.first_natural_frequency =
            self.beam.natural_frequency(1) / (2.0 * std::f64::consts::PI);
        // The sampling period is only known from the second sample on; until then the
        // inverter holds the well-conditioned omega_N tau = 1 (the static start does not
        // depend on it).
        let tau0 = 1.0 / model.omega[model.modes() - 1];
        let mut inverter = Inverter::new(&model, tau0, self.alpha).map_err(|e| e.to_string())?;
        self.force = inverter.start(self.strain).force;
        self.force_quasi_static = self.strain * quasi_static_force(&model, 1.0);
        // The Kalman filter's state: 2N modal states, u(j) and `lag` earlier forces.
        let backup = vec![0.0; 2 * model.modes() + 1 + self.kalman_lag.max(1) as usize];
        log.event(&format!(
            "initialised: N = {}, h = {} m, sigma_min = {:.6e}, f1 = {:.3} Hz, force(t0) = {} N",
            model.modes(),
            self.h,
            self.sigma_min,
            self.first_natural_frequency,
            self.force
        ));
        self.run = Some(Run {
            quasi_static_gain: quasi_static_force(&model, 1.0),
            configured: (inverter.tau(), inverter.alpha()),
            model,
            inverter,
            last_sample_time: start_time,
            time: start_time,
            backup,
            auto: None,
            kalman: None,
            kalman_settings: self.kalman_settings(),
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
        let y = self.strain;
        if !y.is_finite() {
            log.log(
                Status::Warning,
                &format!(
                    "fmi2DoStep: strain = {y} at t = {t} s is not finite; the force estimate is \
                     held and the estimator resumes with the next finite sample"
                ),
            );
            run.time = t + h;
            return Ok(Status::Warning);
        }
        // Only before the first step are the two times equal (both the start time): the
        // sample at t0 was taken at initialisation; take it again in case the master set
        // a new value since.
        let estimate = if run.time == run.last_sample_time {
            run.inverter.start(y)
        } else if self.estimator == 1 {
            let tau = t - run.last_sample_time;
            kalman_step(run, tau)?;
            run.kalman_estimate(y, t)?
        } else {
            let tau = t - run.last_sample_time;
            let alpha = if self.alpha_auto {
                auto_alpha(run, tau, self.alpha, self.noise_std, y)?
            } else {
                self.alpha
            };
            // Most steps repeat the last (tau, alpha): skip the cache lookup then. tau comes
            // from differences of communication points and jitters by round-off, so it is
            // compared as the cache does (within TAU_MATCH of the active entry's tau);
            // an exact comparison sent two steps in three through configure().
            let (tau0, alpha0) = run.configured;
            if alpha != alpha0 || (tau - tau0).abs() > crate::estimate::theta::TAU_MATCH * tau0 {
                run.inverter
                    .configure(tau, alpha)
                    .map_err(|e| e.to_string())?;
                run.configured = (run.inverter.tau(), run.inverter.alpha());
            }
            // A non-finite estimate leaves the inverter as it was (Inverter::step).
            let e = run.inverter.step(y);
            if !e.force.is_finite() {
                return Err(format!(
                    "the force estimate at t = {t} s became non-finite from strain = {y}; the \
                     state is left as before this step"
                ));
            }
            e
        };
        self.force = estimate.force;
        self.force_quasi_static = y * run.quasi_static_gain;
        run.last_sample_time = t;
        run.time = t + h;
        Ok(Status::Ok)
    }

    fn last_successful_time(&self) -> f64 {
        self.run.as_ref().map_or(0.0, |r| r.time)
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        let mut put = |v: f64| out.extend_from_slice(&v.to_le_bytes());
        for v in [
            self.beam.length,
            self.beam.ei,
            self.beam.mass_per_length,
            self.beam.damping,
            self.h,
            self.c,
            self.modes as f64,
            self.alpha,
            self.strain,
            self.force,
            self.force_quasi_static,
            self.sigma_min,
            self.minimum_phase as u8 as f64,
            self.first_natural_frequency,
            self.alpha_auto as u8 as f64,
            self.noise_std,
            self.estimator as f64,
            self.kalman_force_rate_std,
            self.kalman_lag as f64,
        ] {
            put(v);
        }
        match &self.run {
            None => put(0.0),
            Some(run) => {
                put(1.0);
                put(run.last_sample_time);
                put(run.time);
                let (keys, active, evict) = run.inverter.cache_layout();
                put(keys.len() as f64);
                for (tau, alpha) in keys {
                    put(tau);
                    put(alpha);
                }
                put(active as f64);
                put(evict as f64);
                let (y_prev, sample) = run.inverter.history();
                put(y_prev);
                put(sample.map_or(-1.0, |s| s as f64));
                for w in run.inverter.state() {
                    put(*w);
                }
                match &run.auto {
                    None => put(0.0),
                    Some(a) => {
                        put(1.0);
                        for v in a.to_values() {
                            put(v);
                        }
                    }
                }
                match &run.kalman {
                    None => put(0.0),
                    Some(k) => {
                        put(1.0);
                        put(k.tau());
                        put(k.sample().map_or(-1.0, |s| s as f64));
                        put(k.state().len() as f64);
                        for v in k.state() {
                            put(*v);
                        }
                    }
                }
            }
        }
    }

    fn deserialize(bytes: &[u8]) -> Result<ForceSensorFmu, String> {
        let mut at = 0usize;
        let mut get = || -> Result<f64, String> {
            let b = bytes.get(at..at + 8).ok_or("truncated")?;
            at += 8;
            Ok(f64::from_le_bytes(b.try_into().expect("8 bytes")))
        };
        let mut m = ForceSensorFmu::new();
        m.beam.length = get()?;
        m.beam.ei = get()?;
        m.beam.mass_per_length = get()?;
        m.beam.damping = get()?;
        m.h = get()?;
        m.c = get()?;
        m.modes = get()? as i32;
        m.alpha = get()?;
        m.strain = get()?;
        m.force = get()?;
        m.force_quasi_static = get()?;
        m.sigma_min = get()?;
        m.minimum_phase = get()? != 0.0;
        m.first_natural_frequency = get()?;
        m.alpha_auto = get()? != 0.0;
        m.noise_std = get()?;
        m.estimator = get()? as i32;
        m.kalman_force_rate_std = get()?;
        m.kalman_lag = get()? as i32;
        if get()? != 0.0 {
            let model = m.build_model()?;
            let last_sample_time = get()?;
            let time = get()?;
            let nkeys = get()? as usize;
            if nkeys == 0 || nkeys > crate::estimate::theta::CACHE_SLOTS {
                return Err("bad cache size".into());
            }
            let mut keys = Vec::with_capacity(nkeys);
            for _ in 0..nkeys {
                keys.push((get()?, get()?));
            }
            let active = get()? as usize;
            let evict = get()? as usize;
            let y_prev = get()?;
            let sample = get()?;
            let mut inverter =
                Inverter::with_cache(&model, &keys, active, evict).map_err(|e| e.to_string())?;
            let mut w = vec![0.0; inverter.state().len()];
            for x in w.iter_mut() {
                *x = get()?;
            }
            inverter.restore(&w, y_prev, (sample >= 0.0).then_some(sample as u64));
            let backup = vec![0.0; 2 * model.modes() + 1 + m.kalman_lag.max(1) as usize];
            let auto = if get()? != 0.0 {
                Some(Box::new(OnlineAlpha::from_values(&model, &mut get)?))
            } else {
                None
            };
            let kalman = if get()? != 0.0 {
                let tau = get()?;
                let sample = get()?;
                let mut k = KalmanEstimator::new(&model, tau, m.kalman_settings())
                    .map_err(|e| e.to_string())?;
                let len = get()?;
                if len != k.state().len() as f64 {
                    return Err("Kalman state length does not match its settings".into());
                }
                let mut z = vec![0.0; k.state().len()];
                for v in z.iter_mut() {
                    *v = get()?;
                }
                k.restore(&z, (sample >= 0.0).then_some(sample as u64));
                Some(Box::new(k))
            } else {
                None
            };
            m.run = Some(Run {
                quasi_static_gain: quasi_static_force(&model, 1.0),
                configured: (inverter.tau(), inverter.alpha()),
                model,
                inverter,
                last_sample_time,
                time,
                backup,
                auto,
                kalman,
                kalman_settings: m.kalman_settings(),
            });
        }
        if at != bytes.len() {
            return Err(format!("{} trailing bytes", bytes.len() - at));
        }
        Ok(m)
    }
}
