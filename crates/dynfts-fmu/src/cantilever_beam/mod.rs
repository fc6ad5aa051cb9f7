//! The CantileverBeam FMU model: the plant beside the sensor in a system model. The tip
//! force and moment in; every gauge's strain, the tip deflection and slope out, from the
//! exactly sampled N-mode beam ([`dynfts_core::model::plant::BeamPlant`]). Over each
//! communication step an input is held (zero-order hold) or, when the master has set its
//! first derivative at the step's start (fmi2SetRealInputDerivatives,
//! `canInterpolateInputs="true"`), ramps at that rate, which is the first-order hold of a
//! sampled signal; a derivative applies to the one step that follows it. For masters that
//! send no derivatives, `input.hold = 1` ramps each input over a step from its previous
//! communication point's value to the one set now: the first-order hold one step late. It
//! starts at the static equilibrium of the inputs it has at initialisation (at rest for the
//! default zero loads). It plugs into the same generic FMI glue as the sensor.

pub mod variables;
pub mod variables3;

use crate::force_sensor::ARRAY_LEN;
use crate::force_sensor::gauges::gauge_names;
use crate::force_sensor::variables::{BEAM_NAMES, BOUNDARY_NAMES};
use dynfts_core::beam::{self, Beam, Boundary};
use dynfts_core::error::Error;
use dynfts_core::model::multi::{Gauge, MAX_GAUGES};
use dynfts_core::model::plant::BeamPlant;
use dynfts_core::model::{Damping, MAX_MODES};
use dynfts_core::validate::check_count;
use dynfts_fmi::export::{Log, Model, StepOutcome};
use dynfts_fmi::types::Status;
use dynfts_fmi::variable::Variable;
use std::ffi::CStr;
pub use variables::vr;

/// The 34 FMI 2.0 entry points hosting [`CantileverBeamFmu`], in-process (the binary,
/// `fmu_build/cantilever_beam`, exports its own). FMI's names.
#[allow(non_snake_case)]
pub mod exports {
    dynfts_fmi::fmi2_functions!(super::CantileverBeamFmu, in_process);
}

/// The 75 FMI 3.0 entry points hosting [`CantileverBeamFmu`], in-process, as [`exports`] for FMI 2.0.
#[allow(non_snake_case)]
pub mod exports3 {
    dynfts_fmi::fmi3_functions!(super::CantileverBeamFmu, in_process);
}

impl dynfts_fmi::export::fmi3::Fmi3Model for CantileverBeamFmu {
    fn variables3() -> &'static [dynfts_fmi::fmi3::Variable] {
        &variables3::VARIABLES3
    }

    #[inline]
    fn variable3_index(vr: u32) -> Option<usize> {
        dynfts_fmi::fmi3::position(&variables3::INDEX3, vr)
    }
}

/// The GUID of `modelDescription/CantileverBeam/modelDescription.xml` (a test checks).
pub const GUID: &CStr = c"{0b7d4f6e-3c2a-4e91-8f5d-6a1c9e2b7d30}";

/// The default number of modes: a truth for the sensor's 3-mode model.
pub const DEFAULT_MODES: i32 = 12;

/// The extra gauges' defaults, as the sensor's: positions \[m\], factor 1 mm.
const DEFAULT_EXTRA: [f64; 3] = [0.15, 0.05, 0.18];

/// Relative tolerance for "the same communication point".
const TIME_MATCH: f64 = 1e-9;

/// What initialisation builds.
#[derive(Clone, Debug)]
struct Run {
    plant: BeamPlant,
    /// The communication time \[s\].
    time: f64,
    /// The loads held over the last step (the last finite inputs) [N, N m].
    held: [f64; 2],
}

/// The FMU's variables and, once initialised, the plant.
#[derive(Clone, Debug)]
pub struct CantileverBeamFmu {
    beam: Beam,
    modes: i32,
    damping_model: i32,
    damping_ratio: [f64; ARRAY_LEN],
    gauges: i32,
    /// Gauge k = 1..4: position \[m\], strain per curvature \[m\], strain output \[1\].
    gauge: [[f64; 3]; MAX_GAUGES],
    force: f64,
    moment: f64,
    /// d force / dt and d moment / dt over the next step [N/s, N m/s], if the master set
    /// them.
    rate: [Option<f64>; 2],
    /// 0: an input without a derivative is held over a step; 1: it ramps from its previous
    /// value (the delayed first-order hold).
    input_hold: i32,
    tip_deflection: f64,
    tip_slope: f64,
    run: Option<Run>,
}

/// Gauge index (0-based) and field (0 position, 1 factor, 2 strain) of value reference r.
fn locate_gauge(r: u32) -> Option<(usize, usize)> {
    match r {
        vr::GAUGE_POSITION => Some((0, 0)),
        vr::GAUGE_STRAIN_PER_CURVATURE => Some((0, 1)),
        vr::STRAIN => Some((0, 2)),
        _ => {
            let off = r.checked_sub(vr::GAUGE_BLOCK)?;
            let (k, f) = ((off / 10) as usize, (off % 10) as usize);
            (k < MAX_GAUGES - 1 && f < 3).then_some((k + 1, f))
        }
    }
}

impl CantileverBeamFmu {
    /// The checked plant, each value named by its FMI variable.
    fn build_plant(&self) -> Result<BeamPlant, String> {
        let e = |e: Error| e.to_string();
        self.beam
            .boundary
            .validate_named(BOUNDARY_NAMES)
            .map_err(e)?;
        self.beam.validate_named(BEAM_NAMES).map_err(e)?;
        let n = check_count("modes", self.modes as i64, 1, MAX_MODES).map_err(e)?;
        check_count("damping.model", self.damping_model as i64, 0, 1).map_err(e)?;
        check_count("input.hold", self.input_hold as i64, 0, 1).map_err(e)?;
        let p = check_count("gauges", self.gauges as i64, 1, MAX_GAUGES).map_err(e)?;
        let gauges: Vec<Gauge> = self.gauge[..p]
            .iter()
            .map(|g| Gauge {
                position: g[0],
                strain_per_curvature: g[1],
            })
            .collect();
        let damping = if self.damping_model == 1 {
            // Modes beyond the twelfth take damping.ratio[12].
            Damping::Ratios(self.damping_ratio.to_vec())
        } else {
            Damping::Structural
        };
        BeamPlant::new(&self.beam, &gauges, n, &damping).map_err(|err| {
            gauge_names(&err.to_string().replace("damping ratio[", "damping.ratio["))
        })
    }

    /// Copies the plant's outputs into the output variables.
    fn publish(&mut self) {
        let Some(run) = &self.run else { return };
        let p = run.plant.model().outputs();
        for (i, g) in self.gauge.iter_mut().enumerate() {
            g[2] = if i < p { run.plant.strain(i) } else { 0.0 };
        }
        self.tip_deflection = run.plant.tip_deflection();
        self.tip_slope = run.plant.tip_slope();
    }
}

impl Model for CantileverBeamFmu {
    const MODEL_IDENTIFIER: &'static str = "CantileverBeam";
    const GUID: &'static str = match GUID.to_str() {
        Ok(s) => s,
        Err(_) => panic!("the GUID is ASCII"),
    };

    fn variables() -> &'static [Variable] {
        &variables::VARIABLES
    }

    fn new() -> CantileverBeamFmu {
        let p = beam::steel();
        let mut gauge = [[0.0, 0.001, 0.0]; MAX_GAUGES];
        gauge[0] = [p.gauge_position, p.strain_per_curvature, 0.0];
        for (g, h) in gauge[1..].iter_mut().zip(DEFAULT_EXTRA) {
            g[0] = h;
        }
        CantileverBeamFmu {
            beam: p.beam,
            modes: DEFAULT_MODES,
            damping_model: 0,
            damping_ratio: [crate::force_sensor::DEFAULT_DAMPING_RATIO; ARRAY_LEN],
            gauges: 1,
            gauge,
            force: 0.0,
            moment: 0.0,
            rate: [None; 2],
            input_hold: 0,
            tip_deflection: 0.0,
            tip_slope: 0.0,
            run: None,
        }
    }

    fn get_real(&self, r: u32) -> f64 {
        match r {
            vr::BEAM_LENGTH => self.beam.length,
            vr::BEAM_EI => self.beam.ei,
            vr::BEAM_MASS_PER_LENGTH => self.beam.mass_per_length,
            vr::BEAM_DAMPING => self.beam.damping,
            vr::FORCE => self.force,
            vr::MOMENT => self.moment,
            vr::TIP_DEFLECTION => self.tip_deflection,
            vr::TIP_SLOPE => self.tip_slope,
            r if (vr::BEAM_BOUNDARY..vr::BEAM_BOUNDARY + 4).contains(&r) => {
                self.beam.boundary.to_array()[(r - vr::BEAM_BOUNDARY) as usize]
            }
            r if (vr::DAMPING_RATIO..vr::DAMPING_RATIO + ARRAY_LEN as u32).contains(&r) => {
                self.damping_ratio[(r - vr::DAMPING_RATIO) as usize]
            }
            r => locate_gauge(r).map_or(0.0, |(k, f)| self.gauge[k][f]),
        }
    }

    fn get_integer(&self, r: u32) -> i32 {
        match r {
            vr::DAMPING_MODEL => self.damping_model,
            vr::GAUGES => self.gauges,
            vr::INPUT_HOLD => self.input_hold,
            _ => self.modes,
        }
    }

    fn get_boolean(&self, _r: u32) -> bool {
        false
    }

    fn set_real(&mut self, r: u32, v: f64) {
        match r {
            vr::BEAM_LENGTH => self.beam.length = v,
            vr::BEAM_EI => self.beam.ei = v,
            vr::BEAM_MASS_PER_LENGTH => self.beam.mass_per_length = v,
            vr::BEAM_DAMPING => self.beam.damping = v,
            vr::FORCE => self.force = v,
            vr::MOMENT => self.moment = v,
            r if (vr::BEAM_BOUNDARY..vr::BEAM_BOUNDARY + 4).contains(&r) => {
                let mut b = self.beam.boundary.to_array();
                b[(r - vr::BEAM_BOUNDARY) as usize] = v;
                self.beam.boundary = Boundary::from_array(b);
            }
            r if (vr::DAMPING_RATIO..vr::DAMPING_RATIO + ARRAY_LEN as u32).contains(&r) => {
                self.damping_ratio[(r - vr::DAMPING_RATIO) as usize] = v
            }
            r => {
                if let Some((k, f)) = locate_gauge(r) {
                    self.gauge[k][f] = v;
                }
            }
        }
    }

    fn set_integer(&mut self, r: u32, v: i32) {
        match r {
            vr::DAMPING_MODEL => self.damping_model = v,
            vr::GAUGES => self.gauges = v,
            vr::INPUT_HOLD => self.input_hold = v,
            _ => self.modes = v,
        }
    }

    fn set_boolean(&mut self, _r: u32, _v: bool) {}

    const INPUT_DERIVATIVE_ORDER: i32 = 1;

    fn set_input_derivative(&mut self, r: u32, _order: i32, v: f64) {
        self.rate[if r == vr::FORCE { 0 } else { 1 }] = Some(v);
    }

    fn exit_initialization(&mut self, start_time: f64, log: &Log) -> Result<(), String> {
        let mut plant = self.build_plant()?;
        for (name, v) in [("force", self.force), ("moment", self.moment)] {
            if !v.is_finite() {
                return Err(format!(
                    "{name} = {v} at initialisation is not finite; the beam starts at the \
                     static equilibrium of its initial loads, which must be numbers"
                ));
            }
        }
        plant.start(self.force, self.moment);
        let model = plant.model();
        log.event(&format!(
            "initialised: N = {}, {} gauges, f1 = {:.3} Hz, f{} = {:.1} Hz, force(t0) = {} N, \
             moment(t0) = {} N m",
            model.modes(),
            model.outputs(),
            model.omega[0] / std::f64::consts::TAU,
            model.modes(),
            model.omega[model.modes() - 1] / std::f64::consts::TAU,
            self.force + 0.0,
            self.moment + 0.0
        ));
        self.run = Some(Run {
            plant,
            time: start_time,
            held: [self.force, self.moment],
        });
        self.publish();
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Log) -> StepOutcome {
        let run = self.run.as_mut().ok_or("the FMU is not initialised")?;
        if !(h.is_finite() && h > 0.0) {
            return Err(format!(
                "communicationStepSize = {h} s must be positive and finite"
            ));
        }
        let scale = h.max(t.abs()).max(run.time.abs());
        if !t.is_finite() || (t - run.time).abs() > TIME_MATCH * scale {
            return Err(format!(
                "currentCommunicationPoint = {t} s, but the FMU is at {} s: steps must follow \
                 each other without gaps (or restore a saved FMU state first)",
                run.time
            ));
        }
        let mut status = Status::Ok;
        let (mut held, mut loads, mut rates) = (run.held, [0.0; 2], [0.0; 2]);
        for (i, (name, v, unit)) in [("force", self.force, "N"), ("moment", self.moment, "N m")]
            .into_iter()
            .enumerate()
        {
            let previous = run.held[i];
            if v.is_finite() {
                held[i] = v;
            } else {
                log.log(
                    Status::Warning,
                    &format!(
                        "fmi2DoStep: {name} = {v} at t = {t} s is not finite; the last finite \
                         value {previous} {unit} is held over this step"
                    ),
                );
                status = Status::Warning;
            }
            (loads[i], rates[i]) = if let Some(rate) = self.rate[i]
                && v.is_finite()
            {
                (held[i], rate)
            } else if self.input_hold == 1 {
                (previous, (held[i] - previous) / h)
            } else {
                (held[i], 0.0)
            };
        }
        run.plant
            .step_ramp(loads, rates, h)
            .map_err(|e| format!("at t = {t} s: {e}"))?;
        run.held = held;
        run.time = t + h;
        // A derivative is the master's slope over the step it preceded.
        self.rate = [None; 2];
        self.publish();
        Ok(status)
    }

    fn last_successful_time(&self) -> f64 {
        self.run.as_ref().map_or(0.0, |r| r.time)
    }

    fn serialize(&self, out: &mut Vec<u8>) {
        let mut put = |v: f64| out.extend_from_slice(&v.to_le_bytes());
        for v in self.parameters() {
            put(v);
        }
        // The grey-box ends only where set, before the run's flag (0 or 1): older states
        // are read as they were.
        if !self.beam.boundary.is_ideal() {
            put(BOUNDARY_MARKER);
            for v in self.beam.boundary.to_array() {
                put(v);
            }
        }
        match &self.run {
            None => put(0.0),
            Some(run) => {
                put(1.0);
                put(run.time);
                put(run.held[0]);
                put(run.held[1]);
                for x in run.plant.state() {
                    put(x[0]);
                    put(x[1]);
                }
            }
        }
    }

    fn deserialize(bytes: &[u8]) -> Result<CantileverBeamFmu, String> {
        let mut values = bytes
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")));
        if !bytes.len().is_multiple_of(8) {
            return Err("the state's length is not a whole number of values".into());
        }
        let mut get = || values.next().ok_or("the state is truncated");
        let mut m = CantileverBeamFmu::new();
        let mut params = [0.0; PARAMETER_COUNT];
        for p in params.iter_mut() {
            *p = get()?;
        }
        m.set_parameters(&params)?;
        let mut flag = get()?;
        if flag == BOUNDARY_MARKER {
            let mut b = [0.0; 4];
            for v in &mut b {
                *v = get()?;
            }
            m.beam.boundary = Boundary::from_array(b);
            flag = get()?;
        }
        if flag != 0.0 {
            let mut plant = m.build_plant()?;
            let (time, held) = (get()?, [get()?, get()?]);
            let mut state = vec![[0.0; 2]; plant.model().modes()];
            for x in state.iter_mut() {
                *x = [get()?, get()?];
            }
            if !(time.is_finite() && state.iter().flatten().chain(&held).all(|v| v.is_finite())) {
                return Err("the state holds a non-finite value".into());
            }
            plant.set_state(&state);
            m.run = Some(Run { plant, time, held });
            m.publish();
        }
        if get().is_ok() {
            return Err("the state has trailing values".into());
        }
        Ok(m)
    }
}

/// Marks the grey-box ends' four values in a state.
const BOUNDARY_MARKER: f64 = 4.0;

/// Values [`CantileverBeamFmu::parameters`] writes.
const PARAMETER_COUNT: usize = 9 + ARRAY_LEN + 3 * MAX_GAUGES + 5;

impl CantileverBeamFmu {
    /// Parameters and inputs in the state's order.
    fn parameters(&self) -> [f64; PARAMETER_COUNT] {
        let mut out = [0.0; PARAMETER_COUNT];
        let head = [
            self.beam.length,
            self.beam.ei,
            self.beam.mass_per_length,
            self.beam.damping,
            self.modes as f64,
            self.damping_model as f64,
            self.gauges as f64,
            self.force,
            self.moment,
        ];
        out[..9].copy_from_slice(&head);
        out[9..9 + ARRAY_LEN].copy_from_slice(&self.damping_ratio);
        for (o, v) in out[9 + ARRAY_LEN..]
            .iter_mut()
            .zip(self.gauge.iter().flatten())
        {
            *o = *v;
        }
        let [f, m] = self.rate;
        let tail = [
            self.input_hold as f64,
            f.unwrap_or(0.0),
            m.unwrap_or(0.0),
            f.is_some() as u8 as f64,
            m.is_some() as u8 as f64,
        ];
        out[PARAMETER_COUNT - 5..].copy_from_slice(&tail);
        out
    }

    fn set_parameters(&mut self, p: &[f64; PARAMETER_COUNT]) -> Result<(), String> {
        let int = |name: &str, v: f64| -> Result<i32, String> {
            if v.fract() == 0.0 && v.abs() <= i32::MAX as f64 {
                Ok(v as i32)
            } else {
                Err(format!("the state's {name} = {v} is not an integer"))
            }
        };
        self.beam = Beam {
            length: p[0],
            ei: p[1],
            mass_per_length: p[2],
            damping: p[3],
            boundary: Default::default(),
        };
        self.modes = int("modes", p[4])?;
        self.damping_model = int("damping.model", p[5])?;
        self.gauges = int("gauges", p[6])?;
        (self.force, self.moment) = (p[7], p[8]);
        self.damping_ratio.copy_from_slice(&p[9..9 + ARRAY_LEN]);
        for (v, o) in p[9 + ARRAY_LEN..]
            .iter()
            .zip(self.gauge.iter_mut().flatten())
        {
            *o = *v;
        }
        let tail = &p[PARAMETER_COUNT - 5..];
        self.input_hold = int("input.hold", tail[0])?;
        if !(tail[1].is_finite() && tail[2].is_finite()) {
            return Err("the state's input derivatives are not finite".into());
        }
        self.rate = [
            (tail[3] != 0.0).then_some(tail[1]),
            (tail[4] != 0.0).then_some(tail[2]),
        ];
        Ok(())
    }
}
