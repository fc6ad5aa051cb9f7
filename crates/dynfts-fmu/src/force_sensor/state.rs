//! The serialised FMU state: little-endian f64 values, the 19 parameters and variables
//! in a fixed order, a 0/1 flag for "initialised", then the two times and the streaming
//! estimator's own values ([`Stream::save`]). The format is the one of every
//! earlier release (a test round-trips it, the fuzz corpus holds old states); when the
//! damping or experimental-model parameters differ from their defaults, the marker 2
//! and their 51 values (damping.model, model.kind, the four arrays, the residual) come
//! before the flag, which old states never hold there; so do the several gauges' block
//! (marker 3), the grey-box ends' four values (marker 4) and the experimental model's
//! further gauges and moment (marker 5, its 55 values), each only when set.

use super::gauges::{GaugeParameters, ModalGaugeParameters};
use super::{ARRAY_LEN, ForceSensorFmu, ModalParameters, Run};
use dynfts_core::estimate::stream::Stream;

/// Marks the damping and experimental-model block.
const EXTENSION: f64 = 2.0;
/// Marks the several-gauges block (gauges, loads, gauges 2..4, the moment's rate and
/// outputs).
const MULTI_EXTENSION: f64 = 3.0;
/// Marks the grey-box ends' block (the four of `beam.boundary`).
const BOUNDARY_EXTENSION: f64 = 4.0;
/// Marks the experimental model's further gauges and moment ([`ModalGaugeParameters`]).
const MODAL_GAUGES_EXTENSION: f64 = 5.0;
use dynfts_fmi::export::Model;

/// Appends the state of `m`.
pub fn save(m: &ForceSensorFmu, out: &mut Vec<u8>) {
    let mut put = |v: f64| out.extend_from_slice(&v.to_le_bytes());
    for v in [
        m.beam.length,
        m.beam.ei,
        m.beam.mass_per_length,
        m.beam.damping,
        m.h,
        m.c,
        m.modes as f64,
        m.alpha,
        m.strain,
        m.force,
        m.force_quasi_static,
        m.sigma_min,
        m.minimum_phase as u8 as f64,
        m.first_natural_frequency,
        m.alpha_auto as u8 as f64,
        m.noise_std,
        m.estimator as f64,
        m.kalman_force_rate_std,
        m.kalman_lag as f64,
    ] {
        put(v);
    }
    if m.modal != *ModalParameters::defaults() {
        put(EXTENSION);
        put(m.modal.damping_model as f64);
        put(m.modal.model_kind as f64);
        for a in m.modal.arrays() {
            for v in a {
                put(*v);
            }
        }
        put(m.modal.static_residual);
    }
    if m.multi != GaugeParameters::default() || m.moment != 0.0 || m.moment_quasi_static != 0.0 {
        put(MULTI_EXTENSION);
        put(m.multi.gauges as f64);
        put(m.multi.loads as f64);
        for g in &m.multi.extra {
            for v in g {
                put(*v);
            }
        }
        put(m.multi.moment_rate_std);
        put(m.moment);
        put(m.moment_quasi_static);
    }
    if !m.beam.boundary.is_ideal() {
        put(BOUNDARY_EXTENSION);
        for v in m.beam.boundary.to_array() {
            put(v);
        }
    }
    if m.modal_gauges != *ModalGaugeParameters::defaults() {
        put(MODAL_GAUGES_EXTENSION);
        for v in m.modal_gauges.values() {
            put(*v);
        }
    }
    match &m.run {
        None => put(0.0),
        Some(run) => {
            put(1.0);
            put(run.last_sample_time);
            put(run.time);
            run.stream.save(&mut put);
        }
    }
}

/// Rebuilds a model from [`save`]'s bytes; errors say what does not fit.
pub fn load(bytes: &[u8]) -> Result<ForceSensorFmu, String> {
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
    let mut flag = get()?;
    if flag == EXTENSION {
        m.modal.damping_model = get()? as i32;
        m.modal.model_kind = get()? as i32;
        for g in 0..4 {
            for k in 0..ARRAY_LEN {
                let v = get()?;
                match g {
                    0 => m.modal.damping_ratio[k] = v,
                    1 => m.modal.frequency[k] = v,
                    2 => m.modal.modal_damping_ratio[k] = v,
                    _ => m.modal.static_gain[k] = v,
                }
            }
        }
        m.modal.static_residual = get()?;
        flag = get()?;
    }
    if flag == MULTI_EXTENSION {
        m.multi.gauges = get()? as i32;
        m.multi.loads = get()? as i32;
        for g in 0..3 {
            for f in 0..3 {
                m.multi.extra[g][f] = get()?;
            }
        }
        m.multi.moment_rate_std = get()?;
        m.moment = get()?;
        m.moment_quasi_static = get()?;
        flag = get()?;
    }
    if flag == BOUNDARY_EXTENSION {
        let mut b = [0.0; 4];
        for v in &mut b {
            *v = get()?;
        }
        m.beam.boundary = dynfts_core::beam::Boundary::from_array(b);
        flag = get()?;
    }
    if flag == MODAL_GAUGES_EXTENSION {
        for v in m.modal_gauges.values_mut() {
            *v = get()?;
        }
        flag = get()?;
    }
    if flag != 0.0 {
        let model = m.sensor_model()?;
        let last_sample_time = get()?;
        let time = get()?;
        let method = m.stream_method(&model);
        let stream = Stream::new(model, method, m.alpha)
            .map_err(|e| e.to_string())?
            .restored(&mut get)?;
        m.run = Some(Run {
            stream,
            last_sample_time,
            time,
        });
    }
    if at != bytes.len() {
        return Err(format!("{} trailing bytes", bytes.len() - at));
    }
    Ok(m)
}
