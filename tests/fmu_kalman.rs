//! The FMU with estimator = 1 (the augmented Kalman filter), through the exported C ABI:
//! the same numbers as the library filter, its delay, state save and restore, and its
//! parameter checks.

mod common;

use dynfts::beam;
use dynfts::estimate::kalman::{KalmanEstimator, KalmanSettings};
use dynfts::fmi::types::Status;
use dynfts::fmu::exports::*;
use dynfts::model::ModalModel;
use dynfts::model::sampled::Hold;
use std::ffi::c_void;

use dynfts::fmu::GUID;
const NOISE: f64 = 6.5e-7;
const RATE: f64 = 1400.0;

unsafe fn kalman_instance(lag: i32, noise: f64) -> (*mut c_void, Status) {
    let cb = common::null_callbacks();
    unsafe {
        let c = fmi2Instantiate(c"k".as_ptr(), 1, GUID.as_ptr(), std::ptr::null(), &cb, 0, 0);
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2SetInteger(c, &17, 1, &1), Status::Ok);
        assert_eq!(fmi2SetInteger(c, &19, 1, &lag), Status::Ok);
        assert_eq!(fmi2SetReal(c, &16, 1, &noise), Status::Ok);
        assert_eq!(fmi2SetReal(c, &18, 1, &RATE), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        (c, fmi2ExitInitializationMode(c))
    }
}

unsafe fn step(c: *mut c_void, j: usize, y: f64, dt: f64) -> f64 {
    unsafe {
        assert_eq!(fmi2SetReal(c, &9, 1, &y), Status::Ok);
        assert_eq!(fmi2DoStep(c, j as f64 * dt, dt, 1), Status::Ok);
        let mut f = 0.0;
        assert_eq!(fmi2GetReal(c, &10, 1, &mut f), Status::Ok);
        f
    }
}

#[test]
fn the_fmu_equals_the_library_filter_with_its_delay() {
    let s = beam::steel();
    let r = common::steel_hammer_rig();
    let model = ModalModel::new(&s.beam, s.gauge_position, s.strain_per_curvature, 3).unwrap();
    for lag in [1, 3] {
        let mut k = KalmanEstimator::new(
            &model,
            r.dt,
            KalmanSettings {
                noise_std: NOISE,
                force_rate_std: RATE,
                lag,
                hold: Hold::First,
                static_correction: true,
            },
        )
        .unwrap();
        unsafe {
            let (c, st) = kalman_instance(lag as i32, NOISE);
            assert_eq!(st, Status::Ok);
            let mut delay = 0;
            assert_eq!(fmi2GetInteger(c, &20, 1, &mut delay), Status::Ok);
            assert_eq!(delay, lag as i32);
            // The FMU starts from the sample at initialisation (0 here), as the library.
            let mut reference = vec![k.start(r.strain[0]).force];
            let mut got = Vec::new();
            for (j, y) in r.strain.iter().enumerate() {
                got.push(step(c, j, *y, r.dt));
                if j > 0 {
                    reference.push(k.step(*y).force);
                }
            }
            // Both report the estimate of sample j - lag after consuming sample j.
            assert_eq!(got, reference, "lag {lag}");
            fmi2FreeInstance(c);
        }
    }
}

#[test]
fn kalman_state_save_restore_and_serialise_continue_bit_identically() {
    let r = common::steel_hammer_rig();
    unsafe {
        let (c, st) = kalman_instance(2, NOISE);
        assert_eq!(st, Status::Ok);
        for j in 0..1500 {
            step(c, j, r.strain[j], r.dt);
        }
        let mut saved: *mut c_void = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut saved), Status::Ok);
        let mut n = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(c, saved, &mut n), Status::Ok);
        let mut bytes = vec![0i8; n];
        assert_eq!(
            fmi2SerializeFMUstate(c, saved, bytes.as_mut_ptr(), n),
            Status::Ok
        );
        let first: Vec<f64> = (1500..3000)
            .map(|j| step(c, j, r.strain[j], r.dt))
            .collect();
        assert_eq!(fmi2SetFMUstate(c, saved), Status::Ok);
        let again: Vec<f64> = (1500..3000)
            .map(|j| step(c, j, r.strain[j], r.dt))
            .collect();
        assert_eq!(first, again);
        let cb = common::null_callbacks();
        let d = fmi2Instantiate(c"d".as_ptr(), 1, GUID.as_ptr(), std::ptr::null(), &cb, 0, 0);
        let mut back: *mut c_void = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(d, bytes.as_ptr(), n, &mut back),
            Status::Ok
        );
        assert_eq!(fmi2SetFMUstate(d, back), Status::Ok);
        let third: Vec<f64> = (1500..3000)
            .map(|j| step(d, j, r.strain[j], r.dt))
            .collect();
        assert_eq!(first, third);
        fmi2FreeFMUstate(c, &mut saved);
        fmi2FreeFMUstate(d, &mut back);
        fmi2FreeInstance(c);
        fmi2FreeInstance(d);
    }
}

#[test]
fn without_a_noise_level_the_filter_takes_the_default_and_reads_a_held_load_at_once() {
    let s = beam::steel();
    let model = ModalModel::new(&s.beam, s.gauge_position, s.strain_per_curvature, 3).unwrap();
    let static_strain = 10.0 * model.static_gain();
    // The closed form of the beam: strain = c (L - h) F / EI.
    let exact =
        static_strain / (s.strain_per_curvature * (s.beam.length - s.gauge_position) / s.beam.ei);
    let cb = common::null_callbacks();
    // Nothing set but the noise, where given: the filter is the default estimator.
    let run = |noise: Option<f64>| -> Vec<f64> {
        unsafe {
            let c = fmi2Instantiate(c"k".as_ptr(), 1, GUID.as_ptr(), std::ptr::null(), &cb, 0, 0);
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
            if let Some(noise) = noise {
                assert_eq!(fmi2SetReal(c, &16, 1, &noise), Status::Ok);
            }
            assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
            assert_eq!(fmi2SetReal(c, &9, 1, &static_strain), Status::Ok);
            assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
            let mut f = 0.0;
            assert_eq!(fmi2GetReal(c, &10, 1, &mut f), Status::Ok);
            let mut out = vec![f];
            for j in 0..50 {
                out.push(step(c, j, static_strain, 0.0005));
            }
            fmi2FreeInstance(c);
            out
        }
    };
    let default = run(None);
    assert_eq!(default, run(Some(0.0)));
    // gauge.noiseStd = 0 is the documented default noise, bit for bit: the strain of a
    // 2.5 mN tip force at the gauge (modelDescription.xml), by the beam's closed form.
    let documented =
        2.5e-3 * s.strain_per_curvature * (s.beam.length - s.gauge_position) / s.beam.ei;
    assert_eq!(default, run(Some(documented)));
    assert_ne!(default, run(Some(documented * 1.01)));
    // The held load from the first output on: no start at the N modes' static gain
    // (9.67 N here) before the filter's first step.
    for (j, f) in default.iter().enumerate() {
        assert!(
            (f - exact).abs() < 1e-9 * exact,
            "output {j}: {f} vs {exact}"
        );
    }
    unsafe {
        let (c, st) = kalman_instance(0, NOISE);
        assert_eq!(st, Status::Error);
        fmi2FreeInstance(c);
    }
}

#[test]
fn a_changed_step_size_carries_the_filter_state_over() {
    let s = beam::steel();
    let model = ModalModel::new(&s.beam, s.gauge_position, s.strain_per_curvature, 3).unwrap();
    let static_strain = 10.0 * model.static_gain();
    unsafe {
        let (c, st) = kalman_instance(1, NOISE);
        assert_eq!(st, Status::Ok);
        // A constant load: the estimate settles on it at one period and stays there at
        // another (the static correction makes the static gain the beam's).
        let mut t = 0.0;
        let mut f = 0.0;
        for dt in [0.0005, 0.00025] {
            for _ in 0..4000 {
                assert_eq!(fmi2SetReal(c, &9, 1, &static_strain), Status::Ok);
                assert_eq!(fmi2DoStep(c, t, dt, 1), Status::Ok);
                t += dt;
                assert_eq!(fmi2GetReal(c, &10, 1, &mut f), Status::Ok);
            }
            let exact = static_strain
                / (s.strain_per_curvature * (s.beam.length - s.gauge_position) / s.beam.ei);
            assert!(
                (f - exact).abs() < 1e-6 * exact.abs(),
                "dt {dt}: {f} vs {exact}"
            );
        }
        fmi2FreeInstance(c);
    }
}

/// kalman.forceRateStd declares min="0" (FMI's bound is inclusive): 0 is accepted with
/// eq. (12), which does not use it, and refused at initialisation with the Kalman filter.
#[test]
fn a_zero_force_rate_is_refused_only_by_the_kalman_filter() {
    for (estimator, expected) in [(0, Status::Ok), (1, Status::Error)] {
        let cb = common::null_callbacks();
        unsafe {
            let c = fmi2Instantiate(
                c"rate".as_ptr(),
                1,
                GUID.as_ptr(),
                std::ptr::null(),
                &cb,
                0,
                0,
            );
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
            assert_eq!(fmi2SetInteger(c, &17, 1, &estimator), Status::Ok);
            assert_eq!(fmi2SetReal(c, &16, 1, &1e-7), Status::Ok);
            assert_eq!(fmi2SetReal(c, &18, 1, &0.0), Status::Ok, "0 is within min");
            assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
            assert_eq!(
                fmi2ExitInitializationMode(c),
                expected,
                "estimator {estimator}"
            );
            fmi2FreeInstance(c);
        }
    }
}

/// The FMU applies the minimum-phase rule to eq. (12) only: with the Kalman filter a
/// gauge that is not minimum phase (h = 0.1 m, N = 4) initialises, reports
/// design.minimumPhase = false, estimates a 2 N step through an 8-mode plant, and its
/// serialised state restores and continues bit for bit; eq. (12) there is refused.
#[test]
fn the_kalman_filter_needs_no_minimum_phase() {
    let p = beam::steel();
    let plant = ModalModel::new(&p.beam, 0.1, p.strain_per_curvature, 8).unwrap();
    let f: Vec<f64> = (0..2000)
        .map(|j| if j >= 100 { 2.0 } else { 0.0 })
        .collect();
    let strain = dynfts::model::sampled::Plant::new(&plant, 0.0005, Hold::First)
        .unwrap()
        .simulate(&f);
    for (estimator, ok) in [(1, true), (0, false)] {
        let cb = common::null_callbacks();
        unsafe {
            let c = fmi2Instantiate(
                c"nmp".as_ptr(),
                1,
                GUID.as_ptr(),
                std::ptr::null(),
                &cb,
                0,
                0,
            );
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
            assert_eq!(fmi2SetInteger(c, &7, 1, &4), Status::Ok);
            assert_eq!(fmi2SetInteger(c, &17, 1, &estimator), Status::Ok);
            assert_eq!(fmi2SetReal(c, &16, 1, &1e-8), Status::Ok);
            assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
            let s = fmi2ExitInitializationMode(c);
            if !ok {
                assert_eq!(
                    s,
                    Status::Error,
                    "eq. (12) at a gauge that is not minimum phase"
                );
                fmi2FreeInstance(c);
                continue;
            }
            assert_eq!(s, Status::Ok);
            let mut mp = 1;
            assert_eq!(fmi2GetBoolean(c, &13, 1, &mut mp), Status::Ok);
            assert_eq!(mp, 0, "design.minimumPhase reports the zeros");
            let mut forces = Vec::new();
            let mut saved: Vec<u8> = Vec::new();
            for (j, y) in strain.iter().enumerate() {
                if j == 1000 {
                    let mut st: dynfts::fmi::types::FmuState = std::ptr::null_mut();
                    assert_eq!(fmi2GetFMUstate(c, &mut st), Status::Ok);
                    let mut size = 0usize;
                    assert_eq!(fmi2SerializedFMUstateSize(c, st, &mut size), Status::Ok);
                    saved = vec![0u8; size];
                    assert_eq!(
                        fmi2SerializeFMUstate(c, st, saved.as_mut_ptr() as *mut _, size),
                        Status::Ok
                    );
                    assert_eq!(fmi2FreeFMUstate(c, &mut st), Status::Ok);
                }
                assert_eq!(fmi2SetReal(c, &9, 1, y), Status::Ok);
                assert_eq!(fmi2DoStep(c, j as f64 * 0.0005, 0.0005, 1), Status::Ok);
                let mut force = 0.0;
                assert_eq!(fmi2GetReal(c, &10, 1, &mut force), Status::Ok);
                assert!(force.is_finite());
                forces.push(force);
            }
            assert!(
                (forces[1999] - 2.0).abs() < 0.1,
                "the 2 N step: {}",
                forces[1999]
            );
            // Restore the state of step 1000 and replay: the same estimates.
            let mut st: dynfts::fmi::types::FmuState = std::ptr::null_mut();
            assert_eq!(
                fmi2DeSerializeFMUstate(c, saved.as_ptr() as *const _, saved.len(), &mut st),
                Status::Ok
            );
            assert_eq!(fmi2SetFMUstate(c, st), Status::Ok);
            assert_eq!(fmi2FreeFMUstate(c, &mut st), Status::Ok);
            for (j, y) in strain.iter().enumerate().skip(1000) {
                assert_eq!(fmi2SetReal(c, &9, 1, y), Status::Ok);
                assert_eq!(fmi2DoStep(c, j as f64 * 0.0005, 0.0005, 1), Status::Ok);
                let mut force = 0.0;
                assert_eq!(fmi2GetReal(c, &10, 1, &mut force), Status::Ok);
                assert_eq!(force.to_bits(), forces[j].to_bits(), "step {j}");
            }
            fmi2FreeInstance(c);
        }
    }
}

#[test]
fn the_default_noise_scales_with_the_structure_so_the_unit_beam_reads_a_held_load() {
    // The seed's unit beam (L = EI = m = 1, c = 1, h = 0.5): 0.5 strain per newton, so a
    // fixed noise of 1e-7 strain would be 2e-7 N, and its filter went unstable in
    // floating point. With the noise of the default force resolution it is as well
    // conditioned as the steel strip's, and a held 10 N reads 10 N (closed form
    // c (L - h) F / EI) at every output over 4000 steps at 10 ms.
    let u = beam::unit();
    let strain = 10.0 * u.strain_per_curvature * (u.beam.length - u.gauge_position) / u.beam.ei;
    let cb = common::null_callbacks();
    unsafe {
        let c = fmi2Instantiate(c"u".as_ptr(), 1, GUID.as_ptr(), std::ptr::null(), &cb, 0, 0);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        let refs = [1, 2, 3, 4, 5, 6];
        let values = [
            u.beam.length,
            u.beam.ei,
            u.beam.mass_per_length,
            u.beam.damping,
            u.gauge_position,
            u.strain_per_curvature,
        ];
        assert_eq!(
            fmi2SetReal(c, refs.as_ptr(), 6, values.as_ptr()),
            Status::Ok
        );
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2SetReal(c, &9, 1, &strain), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        let mut estimator = -1;
        assert_eq!(fmi2GetInteger(c, &17, 1, &mut estimator), Status::Ok);
        assert_eq!(estimator, 1, "the Kalman filter is the default");
        for j in 0..4000 {
            let f = step(c, j, strain, 0.01);
            assert!((f - 10.0).abs() < 1e-9 * 10.0, "step {j}: {f}");
        }
        fmi2FreeInstance(c);
    }
}

#[test]
fn force_std_is_the_library_filters_posterior_and_zero_where_none_is_known() {
    let s = beam::steel();
    let model = ModalModel::new(&s.beam, s.gauge_position, s.strain_per_curvature, 3).unwrap();
    let dt = 0.0005;
    let k = KalmanEstimator::new(
        &model,
        dt,
        KalmanSettings {
            noise_std: NOISE,
            force_rate_std: RATE,
            lag: 2,
            hold: Hold::First,
            static_correction: true,
        },
    )
    .unwrap();
    let read = |c: *mut c_void| unsafe {
        let mut v = [f64::NAN; 2];
        assert_eq!(
            fmi2GetReal(c, [29, 30].as_ptr(), 2, v.as_mut_ptr()),
            Status::Ok
        );
        v
    };
    unsafe {
        let (c, st) = kalman_instance(2, NOISE);
        assert_eq!(st, Status::Ok);
        // The first step re-takes the sample of initialisation; the sampling period, and
        // with it the filter, is known from the second.
        assert_eq!(read(c), [0.0, 0.0]);
        step(c, 0, 1e-4, dt);
        assert_eq!(read(c), [0.0, 0.0]);
        step(c, 1, 1e-4, dt);
        assert_eq!(read(c), [k.force_std(), 0.0], "the library's, bit for bit");
        assert!(k.force_std() > 0.0);
        fmi2FreeInstance(c);
        // eq. (12) gives none.
        let cb = common::null_callbacks();
        let c = fmi2Instantiate(c"s".as_ptr(), 1, GUID.as_ptr(), std::ptr::null(), &cb, 0, 0);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2SetInteger(c, &17, 1, &0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        step(c, 0, 1e-4, dt);
        step(c, 1, 1e-4, dt);
        assert_eq!(read(c), [0.0, 0.0]);
        fmi2FreeInstance(c);
    }
}
