//! The cantilever as a plant for system models (the CantileverBeam FMU): N modes, the tip
//! force F \[N\] and moment T [N m] in; every gauge's strain, the tip deflection \[m\] and
//! the tip slope \[1\] out. Each step is the exact solution of the N-mode model over the
//! step with each load ramping from its value at the step's start at a given rate (zero
//! rates: the zero-order hold; the rates of the samples' straight line: the first-order
//! hold): per mode `x(j+1) = Phi x(j) + Gamma0 f_k + Gamma1 fdot_k`, x = (q_k, qdot_k),
//! f_k = phi_k(L) F + phi_k'(L) T, from one 4 x 4 matrix exponential. The maps are rebuilt
//! only when the step size changes, in place: nothing is allocated per step.

use super::Damping;
use super::multi::{Gauge, Load, MultiModel};
use super::sampled::expm4;
use crate::beam::Beam;
use crate::error::{Error, Result};
use crate::validate::Bound;

/// Relative change of the step size that rebuilds the maps.
const TAU_MATCH: f64 = 1e-12;

/// One mode's exact step with its modal force ramping.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct ModeMap {
    phi: [[f64; 2]; 2],
    /// Response to a unit modal force held over the step.
    gamma: [f64; 2],
    /// Response to a modal force rising at unit rate from zero over the step \[s\].
    gamma_rate: [f64; 2],
}

/// The sampled N-mode cantilever with its gauges, both tip loads ramping (or held) over
/// each step.
#[derive(Clone, Debug)]
pub struct BeamPlant {
    model: MultiModel,
    maps: Vec<ModeMap>,
    /// Step size of `maps` \[s\]; NaN before the first step.
    tau: f64,
    /// (q_k, qdot_k) per mode.
    state: Vec<[f64; 2]>,
}

impl BeamPlant {
    /// The N-mode plant of `beam` with these gauges, damped by `damping`, at rest.
    pub fn new(beam: &Beam, gauges: &[Gauge], modes: usize, damping: &Damping) -> Result<Self> {
        let model = MultiModel::new(beam, gauges, &[Load::Force, Load::Moment], modes, damping)?;
        Ok(BeamPlant {
            maps: vec![ModeMap::default(); modes],
            state: vec![[0.0; 2]; modes],
            tau: f64::NAN,
            model,
        })
    }

    /// The modal model (loads: force, then moment).
    pub fn model(&self) -> &MultiModel {
        &self.model
    }

    fn modal_force(&self, k: usize, force: f64, moment: f64) -> f64 {
        self.model.input_gain[(k, 0)] * force + self.model.input_gain[(k, 1)] * moment
    }

    /// Puts the beam at its static equilibrium under these loads [N, N m] (at rest for
    /// zero loads).
    pub fn start(&mut self, force: f64, moment: f64) {
        for k in 0..self.state.len() {
            let w = self.model.omega[k];
            self.state[k] = [self.modal_force(k, force, moment) / (w * w), 0.0];
        }
    }

    fn rebuild(&mut self, tau: f64) -> Result<()> {
        for (k, map) in self.maps.iter_mut().enumerate() {
            let (w, z) = (self.model.omega[k], self.model.zeta[k]);
            // (q, qdot, f, fdot): f drives qdot, fdot drives f.
            let e = expm4([
                [0.0, tau, 0.0, 0.0],
                [-w * w * tau, -2.0 * z * w * tau, tau, 0.0],
                [0.0, 0.0, 0.0, tau],
                [0.0; 4],
            ]);
            *map = ModeMap {
                phi: [[e[0][0], e[0][1]], [e[1][0], e[1][1]]],
                gamma: [e[0][2], e[1][2]],
                gamma_rate: [e[0][3], e[1][3]],
            };
            if map
                .phi
                .iter()
                .flatten()
                .chain(&map.gamma)
                .chain(&map.gamma_rate)
                .any(|v| !v.is_finite())
            {
                self.tau = f64::NAN;
                return Err(Error::Numerical(format!(
                    "the plant's step map of mode {} at step size {tau} s is not finite",
                    k + 1
                )));
            }
        }
        self.tau = tau;
        Ok(())
    }

    /// Advances tau \[s\] with the force \[N\] and moment [N m] held. On error nothing changed.
    pub fn step(&mut self, force: f64, moment: f64, tau: f64) -> Result<()> {
        self.step_ramp([force, moment], [0.0, 0.0], tau)
    }

    /// Advances tau \[s\] with the loads `[F, T]` [N, N m] at the step's start changing at
    /// `rates` [N/s, N m/s] over it (exact for loads that are straight lines over the
    /// step). On error nothing changed.
    pub fn step_ramp(&mut self, loads: [f64; 2], rates: [f64; 2], tau: f64) -> Result<()> {
        Bound::POSITIVE.check("step size", tau, "s")?;
        let [force, moment] = loads;
        if !(force.is_finite() && moment.is_finite()) {
            return Err(Error::Numerical(format!(
                "the loads must be finite (force = {force} N, moment = {moment} N m)"
            )));
        }
        let [force_rate, moment_rate] = rates;
        if !(force_rate.is_finite() && moment_rate.is_finite()) {
            return Err(Error::Numerical(format!(
                "the load rates must be finite (force rate = {force_rate} N/s, moment rate = \
                 {moment_rate} N m/s)"
            )));
        }
        // NaN (no maps yet) compares false: rebuilt.
        let cached = (tau - self.tau).abs() <= TAU_MATCH * tau;
        if !cached {
            self.rebuild(tau)?;
        }
        for k in 0..self.state.len() {
            let f = self.modal_force(k, force, moment);
            let fdot = self.modal_force(k, force_rate, moment_rate);
            let (m, x) = (&self.maps[k], self.state[k]);
            self.state[k] = [
                m.phi[0][0] * x[0] + m.phi[0][1] * x[1] + m.gamma[0] * f + m.gamma_rate[0] * fdot,
                m.phi[1][0] * x[0] + m.phi[1][1] * x[1] + m.gamma[1] * f + m.gamma_rate[1] * fdot,
            ];
        }
        Ok(())
    }

    /// Strain of gauge i (0-based) \[1\].
    pub fn strain(&self, i: usize) -> f64 {
        (0..self.state.len())
            .map(|k| self.model.output_gain[(i, k)] * self.state[k][0])
            .sum()
    }

    /// Tip deflection w(L) \[m\].
    pub fn tip_deflection(&self) -> f64 {
        self.tip(0)
    }

    /// Tip slope w'(L) \[1\].
    pub fn tip_slope(&self) -> f64 {
        self.tip(1)
    }

    fn tip(&self, load: usize) -> f64 {
        (0..self.state.len())
            .map(|k| self.model.input_gain[(k, load)] * self.state[k][0])
            .sum()
    }

    /// The modal state, (q_k [m kg^1/2], qdot_k) per mode.
    pub fn state(&self) -> &[[f64; 2]] {
        &self.state
    }

    /// Sets the modal state (its length must be N).
    pub fn set_state(&mut self, state: &[[f64; 2]]) {
        self.state.copy_from_slice(state);
    }
}
