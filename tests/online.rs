//! The streaming estimator of the core (`estimate::online`): sample by sample it is the
//! batch estimators' result, a save/restore anywhere continues exactly as an
//! uninterrupted run, and a sample it cannot take leaves it as it was.

use dynfts::estimate::kalman::{KalmanEstimator, KalmanSettings};
use dynfts::estimate::online::{Method, OnlineEstimator, StepError};
use dynfts::estimate::theta::Inverter;
use dynfts::model::ModalModel;
use dynfts::model::sampled::{Hold, Plant};
use dynfts::rig::Scenario;

const TAU: f64 = 0.0005;

fn steel(n: usize) -> ModalModel {
    let p = dynfts::beam::steel();
    ModalModel::new(&p.beam, 0.1, p.strain_per_curvature, n).unwrap()
}

/// The hammer and F1 on a 6-mode steel plant, with a small deterministic dither.
fn record(len: usize) -> Vec<f64> {
    let p = dynfts::beam::steel();
    let t1 = 2.0 * std::f64::consts::PI / p.beam.natural_frequency(1);
    let f: Vec<f64> = (0..len)
        .map(|j| {
            let t = j as f64 * TAU;
            Scenario::Hammer.force(t, t1, 5.0) + Scenario::F1.force(t, t1, 2.0)
        })
        .collect();
    let y = Plant::new(&steel(6), TAU, Hold::First)
        .unwrap()
        .simulate(&f);
    y.iter()
        .enumerate()
        .map(|(j, v)| v + 1e-8 * ((j * 7919 % 113) as f64 / 113.0 - 0.5))
        .collect()
}

fn kalman_settings(lag: usize) -> KalmanSettings {
    KalmanSettings {
        noise_std: 3e-8,
        force_rate_std: 2000.0,
        lag,
        hold: Hold::First,
        static_correction: true,
    }
}

/// Runs the stream over `strain` (the first sample is the start), collecting each
/// estimate at its sample index.
fn run(stream: &mut OnlineEstimator, strain: &[f64], alpha: f64) -> Vec<f64> {
    let mut out = vec![f64::NAN; strain.len()];
    out[0] = stream.start(strain[0]).force;
    for y in &strain[1..] {
        let e = stream.step(*y, TAU, alpha).unwrap();
        out[e.sample as usize] = e.force;
    }
    out
}

/// The first sample where `got` and `expected` differ (bitwise; NaN equals NaN), with both.
fn first_difference(got: &[f64], expected: &[f64]) -> Option<(usize, f64, f64)> {
    assert_eq!(got.len(), expected.len());
    (0..got.len())
        .find(|&i| got[i].to_bits() != expected[i].to_bits())
        .map(|i| (i, got[i], expected[i]))
}

fn saved(stream: &OnlineEstimator) -> Vec<f64> {
    let mut v = Vec::new();
    stream.save(&mut |x| v.push(x));
    v
}

fn restored(model: &ModalModel, method: Method, values: &[f64]) -> OnlineEstimator {
    let mut it = values.iter();
    let s = OnlineEstimator::restore(model.clone(), method, &mut || {
        it.next().copied().ok_or_else(|| "truncated".to_string())
    })
    .unwrap();
    assert!(it.next().is_none(), "restore reads every saved value");
    s
}

#[test]
fn the_seed_stream_is_eq_12_within_round_off() {
    // The stream's inverter starts at omega_N tau = 1 (tau is unknown before the second
    // sample) and moves to tau then; the kernel change costs round-off only.
    let strain = record(3000);
    for n in [1, 2, 3] {
        let m = steel(n);
        for alpha in [0.5, 2.0] {
            let mut reference = Inverter::new(&m, TAU, alpha).unwrap();
            reference.set_vectorised(false);
            let expected = reference.invert(&strain);
            let mut s = OnlineEstimator::new(m.clone(), Method::Seed, alpha).unwrap();
            let got = run(&mut s, &strain, alpha);
            let peak = expected.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let worst = got
                .iter()
                .zip(&expected)
                .fold(0.0f64, |a, (g, e)| a.max((g - e).abs()));
            assert!(
                worst <= 1e-12 * peak,
                "N = {n}, alpha {alpha}: {worst:e} of {peak}"
            );
            assert_eq!(s.alpha_active(alpha), alpha);
        }
    }
}

#[test]
fn the_kalman_stream_is_the_batch_kalman_filter() {
    let strain = record(3000);
    let m = steel(3);
    let settings = kalman_settings(1);
    let expected = KalmanEstimator::new(&m, TAU, settings)
        .unwrap()
        .invert(&strain);
    let mut s = OnlineEstimator::new(m.clone(), Method::Kalman(settings), 0.5).unwrap();
    let got = run(&mut s, &strain, 0.5);
    // The batch fills the last sample from the lagged state; the stream has not seen it.
    let last = strain.len() - 1;
    assert_eq!(first_difference(&got[..last], &expected[..last]), None);
    assert_eq!(s.alpha_active(0.5), 0.0);
    assert_eq!(Method::Kalman(settings).delay_samples(), 1);
}

#[test]
fn a_save_and_restore_anywhere_continues_exactly() {
    let strain = record(2500);
    let m = steel(3);
    for method in [
        Method::Seed,
        Method::SeedAuto { noise_std: 0.0 },
        Method::SeedAuto { noise_std: 5e-8 },
        Method::Kalman(kalman_settings(1)),
        Method::Kalman(kalman_settings(4)),
    ] {
        let mut whole = OnlineEstimator::new(m.clone(), method, 0.5).unwrap();
        let expected = run(&mut whole, &strain, 0.5);
        for cut in [1, 2, 700, 1800] {
            let mut first = OnlineEstimator::new(m.clone(), method, 0.5).unwrap();
            let mut got = run(&mut first, &strain[..cut], 0.5);
            let values = saved(&first);
            let mut second = restored(&m, method, &values);
            assert_eq!(saved(&second), values, "{method:?}: save of a restore");
            got.resize(strain.len(), f64::NAN);
            for y in &strain[cut..] {
                let e = second.step(*y, TAU, 0.5).unwrap();
                got[e.sample as usize] = e.force;
            }
            assert_eq!(
                first_difference(&got, &expected),
                None,
                "{method:?}, cut at {cut}"
            );
            for k in 0..3 {
                assert_eq!(
                    second.modal_coordinate(k, true),
                    whole.modal_coordinate(k, true)
                );
            }
        }
    }
}

#[test]
fn a_sample_it_cannot_take_changes_nothing() {
    let strain = record(1500);
    let m = steel(3);
    for method in [Method::Seed, Method::Kalman(kalman_settings(2))] {
        let mut clean = OnlineEstimator::new(m.clone(), method, 0.5).unwrap();
        let expected = run(&mut clean, &strain, 0.5);
        let mut s = OnlineEstimator::new(m.clone(), method, 0.5).unwrap();
        let mut got = vec![f64::NAN; strain.len()];
        got[0] = s.start(strain[0]).force;
        for (j, y) in strain.iter().enumerate().skip(1) {
            if j == 600 {
                let before = saved(&s);
                let huge = f64::MAX;
                assert_eq!(
                    s.step(huge, TAU, 0.5).unwrap_err(),
                    StepError::NonFinite { strain: huge },
                    "{method:?}"
                );
                assert_eq!(saved(&s), before, "{method:?}: untouched");
            }
            let e = s.step(*y, TAU, 0.5).unwrap();
            got[e.sample as usize] = e.force;
        }
        assert_eq!(first_difference(&got, &expected), None, "{method:?}");
    }
}

#[test]
fn restore_refuses_what_does_not_fit() {
    let m = steel(3);
    let mut s = OnlineEstimator::new(m.clone(), Method::Kalman(kalman_settings(1)), 0.5).unwrap();
    run(&mut s, &record(50), 0.5);
    let values = saved(&s);
    let restore = |method: Method, v: &[f64]| {
        let mut it = v.iter();
        OnlineEstimator::restore(m.clone(), method, &mut || {
            it.next().copied().ok_or_else(|| "truncated".to_string())
        })
        .map(|_| ())
    };
    assert_eq!(
        restore(
            Method::Kalman(kalman_settings(1)),
            &values[..values.len() - 1]
        ),
        Err("truncated".into())
    );
    assert_eq!(
        restore(Method::Seed, &values),
        Err("a Kalman state for another estimator".into())
    );
    assert!(
        restore(Method::Kalman(kalman_settings(3)), &values)
            .unwrap_err()
            .contains("does not match")
    );
    let mut bad = values.clone();
    bad[0] = 0.0;
    assert_eq!(
        restore(Method::Kalman(kalman_settings(1)), &bad),
        Err("bad cache size".into())
    );
}
