//! The FMU's damping models and experimental modal model, through the exported C ABI:
//! `model.kind = 1` on its defaults is the default beam, damping ratios and a modal model
//! give the library's numbers, the state survives a round trip, and bad values are
//! refused by name.

mod common;
mod fmu_support;

use dynfts::estimate::stream::{Stream, StreamMethod};
use dynfts::fmi::types::Status;
use dynfts::fmu::GUID;
use dynfts::fmu::exports::*;
use dynfts::model::multi::MultiModel;
use dynfts::model::{Damping, ExperimentalModes, ModalModel};
use std::ffi::c_void;

const DAMPING_MODEL: u32 = 21;
const MODEL_KIND: u32 = 22;
const STATIC_RESIDUAL: u32 = 23;
const RATIO: u32 = 400;
const FREQUENCY: u32 = 500;
const MODAL_RATIO: u32 = 600;
const STATIC_GAIN: u32 = 700;

unsafe fn instance(ints: &[(u32, i32)], reals: &[(u32, f64)]) -> (*mut c_void, Status) {
    let cb = common::null_callbacks();
    unsafe {
        let c = fmi2Instantiate(c"m".as_ptr(), 1, GUID.as_ptr(), std::ptr::null(), &cb, 0, 0);
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        // The subject is eq. (12): estimator = 0 (the default is the Kalman filter).
        assert_eq!(fmi2SetInteger(c, &17, 1, &0), Status::Ok);
        for (r, v) in ints {
            assert_eq!(fmi2SetInteger(c, r, 1, v), Status::Ok);
        }
        for (r, v) in reals {
            assert_eq!(fmi2SetReal(c, r, 1, v), Status::Ok);
        }
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        (c, fmi2ExitInitializationMode(c))
    }
}

unsafe fn run(c: *mut c_void, strain: &[f64], dt: f64) -> Vec<f64> {
    strain
        .iter()
        .enumerate()
        .map(|(j, y)| unsafe {
            assert_eq!(fmi2SetReal(c, &9, 1, y), Status::Ok);
            assert_eq!(fmi2DoStep(c, j as f64 * dt, dt, 1), Status::Ok);
            let mut f = 0.0;
            assert_eq!(fmi2GetReal(c, &10, 1, &mut f), Status::Ok);
            f
        })
        .collect()
}

fn library(model: ModalModel, strain: &[f64], dt: f64) -> Vec<f64> {
    let model = MultiModel::from_channel(&model);
    let mut s = Stream::new(model, StreamMethod::Seed, 0.5).unwrap();
    let mut out = vec![0.0; strain.len()];
    s.start(&strain[..1], &mut out[..1]);
    for (y, f) in strain.iter().zip(out.iter_mut()).skip(1) {
        s.step(&[*y], dt, 0.5, std::slice::from_mut(f)).unwrap();
    }
    out
}

fn max_rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

#[test]
fn the_modal_defaults_are_the_default_beam() {
    let r = common::steel_hammer_rig();
    unsafe {
        let (beam, st) = instance(&[], &[]);
        assert_eq!(st, Status::Ok);
        let (modal, st) = instance(&[(MODEL_KIND, 1)], &[]);
        assert_eq!(st, Status::Ok);
        let (a, b) = (run(beam, &r.strain, r.dt), run(modal, &r.strain, r.dt));
        // The same transfer function split differently between B and C: round-off only.
        let e = max_rel(&b, &a);
        assert!(e < 1e-9, "{e}");
        fmi2FreeInstance(beam);
        fmi2FreeInstance(modal);
    }
}

/// Integer settings, real settings and the model they describe.
type Case = (Vec<(u32, i32)>, Vec<(u32, f64)>, ModalModel);

#[test]
fn ratios_and_a_modal_model_give_the_librarys_numbers_and_survive_a_state_round_trip() {
    let s = dynfts::beam::steel();
    let r = common::steel_hammer_rig();
    let ratios = [0.004, 0.007, 0.01];
    let with_ratios = ModalModel::with_damping(
        &s.beam,
        s.gauge_position,
        s.strain_per_curvature,
        3,
        &Damping::Ratios(ratios.to_vec()),
    )
    .unwrap();
    let modal = ExperimentalModes {
        natural_frequency_hz: vec![38.0, 240.0, 690.0],
        damping_ratio: vec![0.006, 0.004, 0.011],
        static_gain: vec![2.9e-5, 9.7e-6, 1e-7],
        static_residual: -1.3e-6,
        further_gauges: Vec::new(),
        moment: None,
    };
    // eq. (12), the FMU's default, needs a minimum-phase model.
    assert!(
        ModalModel::from_modes(&modal, 0.1, 3)
            .unwrap()
            .is_minimum_phase()
            .unwrap()
    );
    let cases: Vec<Case> = vec![
        (
            vec![(DAMPING_MODEL, 1)],
            (0..3).map(|k| (RATIO + k as u32, ratios[k])).collect(),
            with_ratios,
        ),
        (
            vec![(MODEL_KIND, 1)],
            (0..3)
                .flat_map(|k| {
                    [
                        (FREQUENCY + k as u32, modal.natural_frequency_hz[k]),
                        (MODAL_RATIO + k as u32, modal.damping_ratio[k]),
                        (STATIC_GAIN + k as u32, modal.static_gain[k]),
                    ]
                })
                .chain([(STATIC_RESIDUAL, modal.static_residual)])
                .collect(),
            ModalModel::from_modes(&modal, s.gauge_position, 3).unwrap(),
        ),
    ];
    for (ints, reals, model) in cases {
        let want = library(model, &r.strain, r.dt);
        unsafe {
            let (c, st) = instance(&ints, &reals);
            assert_eq!(st, Status::Ok);
            let half = r.strain.len() / 2;
            let mut got = run(c, &r.strain[..half], r.dt);
            // Serialise mid-run, restore into a fresh default instance, continue there.
            let mut state = std::ptr::null_mut();
            assert_eq!(fmi2GetFMUstate(c, &mut state), Status::Ok);
            let mut size = 0usize;
            assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), Status::Ok);
            let mut bytes = vec![0u8; size];
            assert_eq!(
                fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr().cast(), size),
                Status::Ok
            );
            let (d, st) = instance(&[], &[]);
            assert_eq!(st, Status::Ok);
            let mut restored = std::ptr::null_mut();
            assert_eq!(
                fmi2DeSerializeFMUstate(d, bytes.as_ptr().cast(), size, &mut restored),
                Status::Ok
            );
            assert_eq!(fmi2SetFMUstate(d, restored), Status::Ok);
            for (j, y) in r.strain.iter().enumerate().skip(half) {
                assert_eq!(fmi2SetReal(d, &9, 1, y), Status::Ok);
                assert_eq!(fmi2DoStep(d, j as f64 * r.dt, r.dt, 1), Status::Ok);
                let mut f = 0.0;
                assert_eq!(fmi2GetReal(d, &10, 1, &mut f), Status::Ok);
                got.push(f);
            }
            let e = max_rel(&got, &want);
            assert!(e < 1e-12, "{ints:?}: {e}");
            let mut kind = -1;
            assert_eq!(fmi2GetInteger(d, &ints[0].0, 1, &mut kind), Status::Ok);
            assert_eq!(kind, 1);
            assert_eq!(fmi2FreeFMUstate(c, &mut state), Status::Ok);
            assert_eq!(fmi2FreeFMUstate(d, &mut restored), Status::Ok);
            fmi2FreeInstance(c);
            fmi2FreeInstance(d);
        }
    }
}

#[test]
fn bad_damping_and_modal_values_are_refused_by_name() {
    let lib = fmu_support::fmu();
    for (ints, reals, name, value) in [
        (
            vec![(DAMPING_MODEL, 1)],
            vec![(RATIO + 1, 1.5)],
            "damping.ratio[2]",
            "1.5",
        ),
        (vec![(DAMPING_MODEL, 2)], vec![], "damping.model", "2"),
        (vec![(MODEL_KIND, 3)], vec![], "model.kind", "3"),
        (
            vec![(MODEL_KIND, 1)],
            vec![(FREQUENCY + 1, 20.0)],
            "modal.frequency[2]",
            "20",
        ),
        (
            vec![(MODEL_KIND, 1)],
            vec![(MODAL_RATIO, -0.1)],
            "modal.dampingRatio[1]",
            "-0.1",
        ),
        (
            vec![(MODEL_KIND, 1)],
            vec![(STATIC_GAIN + 2, f64::INFINITY)],
            "modal.staticGain[3]",
            "inf",
        ),
    ] {
        let mut i = lib.instantiate("bad", GUID.to_str().unwrap()).unwrap();
        assert_eq!(i.setup(0.0), Status::Ok as i32);
        for (r, v) in &ints {
            assert_eq!(i.set_integer(&[*r], &[*v]), Status::Ok as i32);
        }
        for (r, v) in &reals {
            assert_eq!(i.set_real(&[*r], &[*v]), Status::Ok as i32);
        }
        assert_eq!(i.enter(), Status::Ok as i32);
        assert_eq!(i.exit(), Status::Error as i32, "{name}");
        let log = i.log();
        assert!(
            log.contains(name) && log.contains(value),
            "{name} = {value}: {log}"
        );
    }
}
