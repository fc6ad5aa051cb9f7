//! The FMU's automatic alpha (alphaAuto) on the cases of the experiment issue, through
//! the exported C ABI in process: within reach of the best fixed alpha, never NaN.

mod common;

use dynfts::beam;
use dynfts::estimate::theta::Inverter;
use dynfts::estimate::theta::alpha::online_alpha;
use dynfts::fmi::types::Status;
use dynfts::fmu::exports::*;
use dynfts::model::ModalModel;
use dynfts::rig::{Rig, RigRecord, Scenario, metrics};

use dynfts::fmu::GUID;

/// Runs the FMU over the record; returns the force estimate per sample (the output after
/// the step from t_j belongs to sample j) and the alphas used.
fn run_fmu(params: &[(u32, f64)], modes: i32, auto: bool, r: &RigRecord) -> (Vec<f64>, Vec<f64>) {
    let cb = common::null_callbacks();
    unsafe {
        let c = fmi2Instantiate(
            c"auto".as_ptr(),
            1,
            GUID.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        // The subject is eq. (12): estimator = 0 (the default is the Kalman filter).
        assert_eq!(fmi2SetInteger(c, &17, 1, &0), Status::Ok);
        for (vr, v) in params {
            assert_eq!(fmi2SetReal(c, vr, 1, v), Status::Ok);
        }
        assert_eq!(fmi2SetInteger(c, &7, 1, &modes), Status::Ok);
        let on = auto as i32;
        assert_eq!(fmi2SetBoolean(c, &15, 1, &on), Status::Ok);
        assert_eq!(fmi2SetReal(c, &9, 1, &r.strain[0]), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        let (mut force, mut alphas) = (Vec::new(), Vec::new());
        for (j, y) in r.strain.iter().enumerate() {
            assert_eq!(fmi2SetReal(c, &9, 1, y), Status::Ok);
            assert_eq!(fmi2DoStep(c, j as f64 * r.dt, r.dt, 1), Status::Ok);
            let (mut f, mut a) = (0.0, 0.0);
            assert_eq!(fmi2GetReal(c, &10, 1, &mut f), Status::Ok);
            assert_eq!(fmi2GetReal(c, &300, 1, &mut a), Status::Ok);
            assert!(f.is_finite());
            force.push(f);
            alphas.push(a);
        }
        fmi2FreeInstance(c);
        (force, alphas)
    }
}

/// The least rel. RMS error of eq. (12) at a fixed alpha of the FMU's grid.
fn best_on_grid(model: &ModalModel, r: &RigRecord) -> f64 {
    (0..16)
        .map(|k| {
            let u = Inverter::new(model, r.dt, online_alpha(k))
                .unwrap()
                .invert(&r.strain);
            metrics(&r.force, &u, 0).rel_rms
        })
        .fold(f64::INFINITY, f64::min)
}

fn unit_f1() -> (ModalModel, RigRecord, Vec<(u32, f64)>) {
    let u = beam::unit();
    let r = Rig {
        dt: 0.001,
        adc_bits: Some(12),
        duration: Some(12.0),
        ..Rig::defaults(Scenario::F1)
    }
    .record(Scenario::F1, &u.beam, 0.5, 1.0)
    .unwrap();
    let model = ModalModel::new(&u.beam, 0.5, 1.0, 3).unwrap();
    let b = u.beam;
    let params = vec![
        (1, b.length),
        (2, b.ei),
        (3, b.mass_per_length),
        (4, b.damping),
        (5, 0.5),
        (6, 1.0),
        (8, 4.0),
    ];
    (model, r, params)
}

#[test]
fn automatic_alpha_in_the_fmu_reaches_the_best_fixed_alpha_on_the_unit_beam() {
    let (model, r, params) = unit_f1();
    let (force, alphas) = run_fmu(&params, 3, true, &r);
    // Until the first choice (1024 samples) the start value 4 holds; then the grid.
    assert!(
        alphas[..1000].iter().all(|a| *a == 4.0),
        "{:?}",
        &alphas[..4]
    );
    let grid: Vec<f64> = (0..16).map(online_alpha).collect();
    assert!(alphas[1100..].iter().all(|a| grid.contains(a)));
    let auto = metrics(&r.force, &force, 0).rel_rms;
    let best = best_on_grid(&model, &r);
    eprintln!(
        "FMU alphaAuto rel. RMS {auto:.4}, best fixed on the grid {best:.4}, final alpha {}",
        alphas.last().unwrap()
    );
    assert!(auto <= 1.2 * best, "auto {auto} vs best {best}");
    // alpha = 1/2 throughout is many times worse.
    let (be, _) = run_fmu(&[params.as_slice(), &[(8, 0.5)]].concat(), 3, false, &r);
    assert!(metrics(&r.force, &be, 0).rel_rms > 5.0 * auto);
}

#[test]
fn automatic_alpha_in_the_fmu_on_the_hammer_rig() {
    let s = beam::steel();
    let r = common::steel_hammer_rig();
    let model = ModalModel::new(&s.beam, s.gauge_position, s.strain_per_curvature, 3).unwrap();
    let (force, alphas) = run_fmu(&[(8, 0.5)], 3, true, &r);
    let auto = metrics(&r.force, &force, 0).rel_rms;
    let best = best_on_grid(&model, &r);
    eprintln!(
        "FMU alphaAuto on the rig: rel. RMS {auto:.4}, best fixed {best:.4}, alphas used {:?}",
        {
            let mut a = alphas.clone();
            a.dedup();
            a
        }
    );
    assert!(auto <= 1.2 * best, "auto {auto} vs best {best}");
}

#[test]
fn a_serialised_state_with_automatic_alpha_continues_bit_identically() {
    let (_, r, params) = unit_f1();
    let cb = common::null_callbacks();
    unsafe {
        let c = fmi2Instantiate(c"s".as_ptr(), 1, GUID.as_ptr(), std::ptr::null(), &cb, 0, 0);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        // The subject is eq. (12): estimator = 0 (the default is the Kalman filter).
        assert_eq!(fmi2SetInteger(c, &17, 1, &0), Status::Ok);
        for (vr, v) in &params {
            assert_eq!(fmi2SetReal(c, vr, 1, v), Status::Ok);
        }
        assert_eq!(fmi2SetBoolean(c, &15, 1, &1), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        let step = |c, j: usize| {
            assert_eq!(fmi2SetReal(c, &9, 1, &r.strain[j]), Status::Ok);
            assert_eq!(fmi2DoStep(c, j as f64 * r.dt, r.dt, 1), Status::Ok);
            let (mut f, mut a) = (0.0, 0.0);
            assert_eq!(fmi2GetReal(c, &10, 1, &mut f), Status::Ok);
            assert_eq!(fmi2GetReal(c, &300, 1, &mut a), Status::Ok);
            (f, a)
        };
        for j in 0..2500 {
            step(c, j);
        }
        let mut s: *mut std::ffi::c_void = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s), Status::Ok);
        let mut n = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut n), Status::Ok);
        let mut bytes = vec![0i8; n];
        assert_eq!(
            fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), n),
            Status::Ok
        );
        let first: Vec<(f64, f64)> = (2500..5000).map(|j| step(c, j)).collect();
        let d = fmi2Instantiate(c"d".as_ptr(), 1, GUID.as_ptr(), std::ptr::null(), &cb, 0, 0);
        let mut back: *mut std::ffi::c_void = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(d, bytes.as_ptr(), n, &mut back),
            Status::Ok
        );
        assert_eq!(fmi2SetFMUstate(d, back), Status::Ok);
        let again: Vec<(f64, f64)> = (2500..5000).map(|j| step(d, j)).collect();
        assert_eq!(first, again);
        // The choice changed alpha within the continued stretch or before it.
        assert!(first.iter().any(|(_, a)| *a != 4.0));
        fmi2FreeFMUstate(c, &mut s);
        fmi2FreeFMUstate(d, &mut back);
        fmi2FreeInstance(c);
        fmi2FreeInstance(d);
    }
}

/// alphaActive is the alpha of the next step from the moment alpha is set (it takes
/// effect at once), also before the first step and with alphaAuto before its chooser runs.
#[test]
fn alpha_active_follows_alpha_at_once() {
    for auto in [false, true] {
        let cb = common::null_callbacks();
        unsafe {
            let c = fmi2Instantiate(
                c"active".as_ptr(),
                1,
                GUID.as_ptr(),
                std::ptr::null(),
                &cb,
                0,
                0,
            );
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
            // The subject is eq. (12): estimator = 0 (the default is the Kalman filter).
            assert_eq!(fmi2SetInteger(c, &17, 1, &0), Status::Ok);
            // The subject is eq. (12): estimator = 0 (the default is the Kalman filter).
            assert_eq!(fmi2SetInteger(c, &17, 1, &0), Status::Ok);
            let on = auto as i32;
            assert_eq!(fmi2SetBoolean(c, &15, 1, &on), Status::Ok);
            assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
            assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
            let active = || {
                let mut a = 0.0;
                assert_eq!(fmi2GetReal(c, &300, 1, &mut a), Status::Ok);
                a
            };
            assert_eq!(active(), 0.5);
            // alpha = 2 between initialisation and the first step (2 is on the grid).
            assert_eq!(fmi2SetReal(c, &8, 1, &2.0), Status::Ok);
            assert_eq!(active(), 2.0, "auto {auto}");
            for j in 0..3 {
                let y = 1e-6 * j as f64;
                assert_eq!(fmi2SetReal(c, &9, 1, &y), Status::Ok);
                assert_eq!(fmi2DoStep(c, j as f64 * 5e-4, 5e-4, 1), Status::Ok);
                assert_eq!(active(), 2.0, "auto {auto}, after step {j}");
            }
            if !auto {
                assert_eq!(fmi2SetReal(c, &8, 1, &3.0), Status::Ok);
                assert_eq!(active(), 3.0);
            }
            fmi2FreeInstance(c);
        }
    }
}
