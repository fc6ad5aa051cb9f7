//! The FMU with several gauges and the moment, through the exported C ABI: the library
//! stream's numbers, a state round trip, unchanged single-gauge behaviour, and refusals
//! by name.

mod common;
mod fmu_support;

use dynfts::beam;
use dynfts::estimate::kalman::MultiSettings;
use dynfts::estimate::stream::{Stream, StreamMethod};
use dynfts::fmi::types::Status;
use dynfts::fmu::GUID;
use dynfts::fmu::exports::*;
use dynfts::model::Damping;
use dynfts::model::multi::{Gauge, Load, MultiModel};
use dynfts::model::sampled::Hold;
use dynfts::rig::multi::MultiRig;
use std::ffi::c_void;

const GAUGES: u32 = 24;
const LOADS: u32 = 25;
const MOMENT: u32 = 26;
const MOMENT_QS: u32 = 27;
const MOMENT_RATE: u32 = 28;
const G2_POSITION: u32 = 900;
const G2_STRAIN: u32 = 902;
/// `alphaAuto`, the one Boolean the cases set (through their integer list).
const ALPHA_AUTO: u32 = 15;

/// The steel pair on `beam` (its ends included).
fn steel_pair_on(b: beam::Beam, n: usize) -> MultiModel {
    let s = beam::steel();
    let gauges = [
        Gauge {
            position: s.gauge_position,
            strain_per_curvature: s.strain_per_curvature,
        },
        Gauge {
            position: 0.15,
            strain_per_curvature: 0.001,
        },
    ];
    MultiModel::new(
        &b,
        &gauges,
        &[Load::Force, Load::Moment],
        n,
        &Damping::Structural,
    )
    .unwrap()
}

unsafe fn instance(
    ints: &[(u32, i32)],
    reals: &[(u32, f64)],
    y0: [f64; 2],
) -> (*mut c_void, Status) {
    let cb = common::null_callbacks();
    unsafe {
        let c = fmi2Instantiate(c"m".as_ptr(), 1, GUID.as_ptr(), std::ptr::null(), &cb, 0, 0);
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        // The subject is eq. (12): estimator = 0 (the default is the Kalman filter).
        assert_eq!(fmi2SetInteger(c, &17, 1, &0), Status::Ok);
        for (r, v) in ints {
            if *r == ALPHA_AUTO {
                assert_eq!(fmi2SetBoolean(c, r, 1, v), Status::Ok);
            } else {
                assert_eq!(fmi2SetInteger(c, r, 1, v), Status::Ok);
            }
        }
        for (r, v) in reals {
            assert_eq!(fmi2SetReal(c, r, 1, v), Status::Ok);
        }
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2SetReal(c, &9, 1, &y0[0]), Status::Ok);
        assert_eq!(fmi2SetReal(c, &G2_STRAIN, 1, &y0[1]), Status::Ok);
        (c, fmi2ExitInitializationMode(c))
    }
}

unsafe fn step(c: *mut c_void, j: usize, y: [f64; 2], dt: f64) -> [f64; 4] {
    unsafe {
        assert_eq!(fmi2SetReal(c, &9, 1, &y[0]), Status::Ok);
        assert_eq!(fmi2SetReal(c, &G2_STRAIN, 1, &y[1]), Status::Ok);
        assert_eq!(fmi2DoStep(c, j as f64 * dt, dt, 1), Status::Ok);
        let mut out = [0.0; 4];
        let vrs = [10, MOMENT, 11, MOMENT_QS];
        assert_eq!(
            fmi2GetReal(c, vrs.as_ptr(), 4, out.as_mut_ptr()),
            Status::Ok
        );
        out
    }
}

/// Integer settings, real settings and the library method they describe.
type Case = (Vec<(u32, i32)>, Vec<(u32, f64)>, StreamMethod);

#[test]
fn force_and_moment_from_two_gauges_are_the_librarys_and_survive_serialisation() {
    the_librarys_stream_through_the_fmu(beam::steel().beam, &[]);
}

/// The grey-box ends are FMU parameters (beam.clampRotationCompliance, ... at 32..35):
/// a compliant clamp and a tip body give the library's numbers, and come back with a
/// serialised state into an instance that was never told them.
#[test]
fn the_grey_box_ends_are_fmu_parameters_and_travel_with_the_state() {
    let ends = beam::Boundary::from_stiffness(800.0, 1.7e6, 0.002, 1e-7);
    let compliant = beam::Beam {
        boundary: ends,
        ..beam::steel().beam
    };
    let reals: Vec<(u32, f64)> = (32..).zip(ends.to_array()).collect();
    the_librarys_stream_through_the_fmu(compliant, &reals);
    // A negative tip mass is refused at initialisation, by name.
    unsafe {
        let (c, st) = instance(&[(GAUGES, 2), (LOADS, 2)], &[(34, -1e-3)], [0.0, 0.0]);
        assert_eq!(st, Status::Error);
        fmi2FreeInstance(c);
    }
}

/// The FMU with `extra` reals set beside each case's equals the library's stream on
/// `b`, with a state serialised halfway and restored into a fresh instance.
fn the_librarys_stream_through_the_fmu(b: beam::Beam, extra: &[(u32, f64)]) {
    let rig = MultiRig {
        force_scenario: dynfts::rig::Scenario::Hammer,
        dt: 0.0005,
        // Past 1024 samples, where the automatic alpha first chooses.
        duration: 1.2,
        force_amplitude: 20.0,
        moment_amplitude: 0.4,
        adc_bits: Some(16),
        adc_range: None,
        noise: None,
        force_adc_bits: None,
        seed: 4,
    };
    let rec = rig.record(&steel_pair_on(b, 12)).unwrap();
    let y = |j: usize| [rec.strain[0][j], rec.strain[1][j]];
    let model = steel_pair_on(b, 3);
    let settings = MultiSettings {
        noise_std: vec![2e-7; 2],
        rate_std: vec![1500.0, 10.0],
        lag: 2,
        hold: Hold::First,
    };
    let cases: Vec<Case> = vec![
        (
            vec![(GAUGES, 2), (LOADS, 2), (17, 1), (19, 2)],
            vec![(16, 2e-7), (18, 1500.0), (MOMENT_RATE, 10.0)],
            StreamMethod::Kalman(settings),
        ),
        (
            vec![(GAUGES, 2), (LOADS, 2)],
            vec![(8, 2.0)],
            StreamMethod::Seed,
        ),
        (
            vec![(GAUGES, 2), (LOADS, 2), (ALPHA_AUTO, 1)],
            vec![(8, 2.0)],
            StreamMethod::SeedAuto { noise_std: 0.0 },
        ),
    ];
    for (ints, mut reals, method) in cases {
        reals.extend_from_slice(extra);
        let mut lib = Stream::new(model.clone(), method.clone(), 2.0).unwrap();
        let mut want = Vec::new();
        let mut out = [0.0; 2];
        lib.start(&y(0), &mut out);
        want.push(out);
        let mut alphas = std::collections::BTreeSet::new();
        for j in 1..rec.time.len() {
            lib.step(&y(j), rig.dt, 2.0, &mut out).unwrap();
            want.push(out);
            alphas.insert(lib.alpha_active(2.0).to_bits());
        }
        if let StreamMethod::SeedAuto { .. } = method {
            assert!(alphas.len() > 1, "the automatic alpha chose (it left 2)");
        }
        let got = fmu_run(&ints, &reals, &y, rec.time.len(), rig.dt);
        // After DoStep(t_j) the FMU reports the stream's answer to sample j.
        let scale = want.iter().fold(0.0f64, |m, w| m.max(w[0].abs()));
        for (j, g) in got.iter().enumerate() {
            assert!(
                (g[0] - want[j][0]).abs() <= 1e-12 * scale,
                "{method:?} force {j}"
            );
            assert!(
                (g[1] - want[j][1]).abs() <= 1e-12 * scale,
                "{method:?} moment {j}"
            );
        }
        assert!(got.iter().any(|g| g[1] != 0.0 && g[3] != 0.0));
    }
}

#[test]
fn one_gauge_and_the_force_keep_their_state_bytes() {
    // The default configuration serialises exactly as before the multivariable
    // parameters existed: the 19 values, the run flag, nothing else before the run.
    unsafe {
        let (c, st) = instance(&[], &[], [1e-5, 0.0]);
        assert_eq!(st, Status::Ok);
        let mut state = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), Status::Ok);
        let mut size = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), Status::Ok);
        let mut bytes = vec![0u8; size];
        assert_eq!(
            fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr().cast(), size),
            Status::Ok
        );
        // The glue's header (8-byte tag, u32 state, f64 start time), then the model's.
        let at = 8 + 4 + 8 + 19 * 8;
        let flag = f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap());
        assert_eq!(flag, 1.0);
        let mut m = 0.0;
        assert_eq!(fmi2GetReal(c, &MOMENT, 1, &mut m), Status::Ok);
        assert_eq!(m, 0.0);
        assert_eq!(fmi2FreeFMUstate(c, &mut state), Status::Ok);
        fmi2FreeInstance(c);
    }
}

#[test]
fn impossible_configurations_are_refused_by_name() {
    let lib = fmu_support::fmu();
    for (ints, reals, fragments) in [
        (vec![(LOADS, 2)], vec![], vec!["loads = 2", "gauges >= 2"]),
        (vec![(GAUGES, 5)], vec![], vec!["gauges", "5"]),
        (
            vec![(GAUGES, 2)],
            vec![(G2_POSITION, 0.3)],
            vec!["gauge2.position", "0.3"],
        ),
        (
            vec![(GAUGES, 2), (LOADS, 2)],
            vec![(G2_POSITION, 0.1)],
            vec!["rank-deficient"],
        ),
        // The experimental model's further gauges and moment, by their FMI names.
        (
            vec![(GAUGES, 2), (LOADS, 2), (22, 1)],
            vec![(943, 0.0)],
            vec!["gauge2.modal.momentStaticGain", "non-zero"],
        ),
        (
            vec![(GAUGES, 3), (22, 1)],
            vec![(970 - 20 + 2, f64::INFINITY)],
            vec!["gauge3.modal.staticGain[3]"],
        ),
        (
            vec![(GAUGES, 2), (LOADS, 2), (22, 1)],
            vec![(1001, f64::NAN)],
            vec!["modal.slopePerDeflection[2]"],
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
        assert_eq!(i.exit(), Status::Error as i32, "{fragments:?}");
        let log = i.log();
        for f in &fragments {
            assert!(log.contains(f), "{f}: {log}");
        }
    }
}

/// Runs `ints`/`reals` as an instance over strains `y(j)` at `dt`, serialising its state
/// halfway into a fresh instance that was never told them; returns [force, moment,
/// forceQuasiStatic, momentQuasiStatic] per sample.
fn fmu_run(
    ints: &[(u32, i32)],
    reals: &[(u32, f64)],
    y: &dyn Fn(usize) -> [f64; 2],
    samples: usize,
    dt: f64,
) -> Vec<[f64; 4]> {
    unsafe {
        let (c, st) = instance(ints, reals, y(0));
        assert_eq!(st, Status::Ok, "{ints:?} {reals:?}");
        let half = samples / 2;
        let mut got: Vec<[f64; 4]> = (0..half).map(|j| step(c, j, y(j), dt)).collect();
        let mut state = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut state), Status::Ok);
        let mut size = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(c, state, &mut size), Status::Ok);
        let mut bytes = vec![0u8; size];
        assert_eq!(
            fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr().cast(), size),
            Status::Ok
        );
        let (d, _) = instance(&[], &[], [0.0, 0.0]);
        let mut restored = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(d, bytes.as_ptr().cast(), size, &mut restored),
            Status::Ok
        );
        assert_eq!(fmi2SetFMUstate(d, restored), Status::Ok);
        got.extend((half..samples).map(|j| step(d, j, y(j), dt)));
        assert_eq!(fmi2FreeFMUstate(c, &mut state), Status::Ok);
        assert_eq!(fmi2FreeFMUstate(d, &mut restored), Status::Ok);
        fmi2FreeInstance(c);
        fmi2FreeInstance(d);
        got
    }
}

/// The experimental modal model of two gauges under force and moment (`model.kind = 1`
/// with `gaugeK.modal.*`, `modal.momentStaticGain` and `modal.slopePerDeflection`): with
/// its defaults it is the default beam's; with every value moved it is the library's
/// stream on `MultiModel::from_modes` of the same numbers, through a serialised state
/// (which then holds the values: the fresh instance was never told them).
#[test]
fn the_experimental_model_of_two_gauges_and_the_moment_is_the_librarys() {
    use dynfts::fmu::ModalParameters;
    use dynfts::fmu::gauges::ModalGaugeParameters;
    use dynfts::model::{ExperimentalModes, GaugeModes, MomentModes};
    let rig = MultiRig {
        force_scenario: dynfts::rig::Scenario::Hammer,
        dt: 0.0005,
        duration: 0.4,
        force_amplitude: 20.0,
        moment_amplitude: 0.4,
        adc_bits: Some(16),
        adc_range: None,
        noise: None,
        force_adc_bits: None,
        seed: 9,
    };
    let rec = rig.record(&steel_pair_on(beam::steel().beam, 12)).unwrap();
    let y = |j: usize| [rec.strain[0][j], rec.strain[1][j]];
    let n = rec.time.len();
    let shape = [(GAUGES, 2), (LOADS, 2)];
    let max_rel = |a: &[[f64; 4]], b: &[[f64; 4]], l: usize| {
        let scale = b.iter().fold(0.0f64, |m, w| m.max(w[l].abs()));
        a.iter()
            .zip(b)
            .fold(0.0f64, |m, (x, w)| m.max((x[l] - w[l]).abs()))
            / scale
    };
    // The defaults: the steel strip's modes at the default gauges, as the beam's model.
    let alpha = [(8, 2.0)];
    let beam_run = fmu_run(&shape, &alpha, &y, n, rig.dt);
    let modal_default = fmu_run(&[(GAUGES, 2), (LOADS, 2), (22, 1)], &alpha, &y, n, rig.dt);
    for l in 0..2 {
        let e = max_rel(&modal_default, &beam_run, l);
        assert!(
            e < 1e-9,
            "load {l}: the defaults differ from the beam by {e:e}"
        );
    }
    // Every value moved: another structure's modes.
    let (m1, mg) = (
        ModalParameters::defaults(),
        ModalGaugeParameters::defaults(),
    );
    let modes = 3;
    let modal = ExperimentalModes {
        natural_frequency_hz: m1.frequency[..modes].iter().map(|f| 0.93 * f).collect(),
        damping_ratio: vec![0.007, 0.005, 0.009],
        static_gain: m1.static_gain[..modes].iter().map(|g| 1.08 * g).collect(),
        static_residual: 0.7 * m1.static_residual,
        further_gauges: vec![GaugeModes {
            static_gain: mg.static_gain[0][..modes]
                .iter()
                .map(|g| 0.95 * g)
                .collect(),
            static_residual: 1.3 * mg.static_residual[0],
        }],
        moment: Some(MomentModes {
            static_gain: vec![
                1.1 * mg.moment_static_gain[0],
                0.9 * mg.moment_static_gain[1],
            ],
            static_gain_errors: vec![0.0; 2],
            slope_per_deflection: mg.slope_per_deflection[..modes]
                .iter()
                .map(|r| 1.04 * r)
                .collect(),
        }),
    };
    let mut reals: Vec<(u32, f64)> = alpha.to_vec();
    for k in 0..modes as u32 {
        let i = k as usize;
        reals.push((500 + k, modal.natural_frequency_hz[i]));
        reals.push((600 + k, modal.damping_ratio[i]));
        reals.push((700 + k, modal.static_gain[i]));
        reals.push((930 + k, modal.further_gauges[0].static_gain[i]));
        reals.push((
            1000 + k,
            modal.moment.as_ref().unwrap().slope_per_deflection[i],
        ));
    }
    let moment = modal.moment.as_ref().unwrap();
    reals.extend([
        (23, modal.static_residual),
        (942, modal.further_gauges[0].static_residual),
        (990, moment.static_gain[0]),
        (943, moment.static_gain[1]),
    ]);
    let ints = [(GAUGES, 2), (LOADS, 2), (22, 1), (7, modes as i32)];
    let got = fmu_run(&ints, &reals, &y, n, rig.dt);
    let gauges = [0.1, 0.15].map(|h| Gauge {
        position: h,
        strain_per_curvature: 0.001,
    });
    let model =
        MultiModel::from_modes(&modal, &gauges, &[Load::Force, Load::Moment], modes).unwrap();
    let mut lib = Stream::new(model, StreamMethod::Seed, 2.0).unwrap();
    let mut want = vec![[0.0; 4]];
    lib.start(&y(0), &mut want[0][..2]);
    for j in 1..n {
        let mut out = [0.0; 4];
        lib.step(&y(j), rig.dt, 2.0, &mut out[..2]).unwrap();
        want.push(out);
    }
    for l in 0..2 {
        let e = max_rel(&got, &want, l);
        assert!(
            e < 1e-12,
            "load {l}: the FMU differs from the library by {e:e}"
        );
        // And it is not the beam's: the moved values took effect.
        assert!(max_rel(&got, &beam_run, l) > 1e-3, "load {l}");
    }
}

/// `alphaAuto` with two gauges where eq. (12) at alpha = 1/2 is unstable: a tall pair for
/// the force alone (the steel strip's gauges at 0.02 and 0.05 m, N = 3; minimum phase, but
/// the pair's least squares make the recursion unstable at 1/2). The FMU was refused at
/// its first step; it now runs the automatic choice from the least stable grid alpha, as
/// the library's stream does, every output finite, through a serialised state.
#[test]
fn alpha_auto_runs_where_alpha_one_half_is_unstable() {
    let s = beam::steel();
    let gauges = [
        Gauge {
            position: 0.02,
            strain_per_curvature: s.strain_per_curvature,
        },
        Gauge {
            position: 0.05,
            strain_per_curvature: 0.001,
        },
    ];
    let pair =
        |n| MultiModel::new(&s.beam, &gauges, &[Load::Force], n, &Damping::Structural).unwrap();
    let model = pair(3);
    assert!(dynfts::estimate::theta::MultiTheta::new(&model, 0.0005, 0.5).is_err());
    let rig = MultiRig {
        force_scenario: dynfts::rig::Scenario::Hammer,
        dt: 0.0005,
        duration: 1.2,
        force_amplitude: 20.0,
        moment_amplitude: 0.0,
        adc_bits: Some(16),
        adc_range: None,
        noise: None,
        force_adc_bits: None,
        seed: 5,
    };
    let rec = rig.record(&pair(12)).unwrap();
    let y = |j: usize| [rec.strain[0][j], rec.strain[1][j]];
    let mut lib = Stream::new(model, StreamMethod::SeedAuto { noise_std: 0.0 }, 0.5).unwrap();
    let mut want = vec![[0.0; 1]];
    lib.start(&y(0), &mut want[0]);
    for j in 1..rec.time.len() {
        let mut out = [0.0; 1];
        lib.step(&y(j), rig.dt, 0.5, &mut out).unwrap();
        want.push(out);
    }
    let got = fmu_run(
        &[(GAUGES, 2), (ALPHA_AUTO, 1)],
        &[(5, 0.02), (G2_POSITION, 0.05)],
        &y,
        rec.time.len(),
        rig.dt,
    );
    let scale = want.iter().fold(0.0f64, |m, w| m.max(w[0].abs()));
    for (j, (g, w)) in got.iter().zip(&want).enumerate() {
        assert!(g.iter().all(|v| v.is_finite()), "sample {j}");
        assert!((g[0] - w[0]).abs() <= 1e-12 * scale, "force {j}");
    }
}
