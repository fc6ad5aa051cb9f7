//! The streaming estimator of the core (`estimate::stream`) on one gauge with the force:
//! sample by sample it is the batch estimators' result, a save/restore anywhere continues
//! exactly as an uninterrupted run, and a sample it cannot take leaves it as it was.

use dynfts::estimate::kalman::MultiSettings;
use dynfts::estimate::kalman::{KalmanEstimator, KalmanSettings};
use dynfts::estimate::stream::{StepError, Stream, StreamMethod as Method};
use dynfts::estimate::theta::Inverter;
use dynfts::model::ModalModel;
use dynfts::model::multi::MultiModel;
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

/// [`kalman_settings`] as the stream takes them.
fn kalman(lag: usize) -> Method {
    let k = kalman_settings(lag);
    Method::Kalman(MultiSettings {
        noise_std: vec![k.noise_std],
        rate_std: vec![k.force_rate_std],
        lag,
        hold: k.hold,
    })
}

/// The stream on the one-gauge model `m`.
fn stream(m: &ModalModel, method: &Method, alpha: f64) -> Stream {
    Stream::new(MultiModel::from_channel(m), method.clone(), alpha).unwrap()
}

/// One step on strain y; returns (the sample it answers, its force).
fn step(stream: &mut Stream, j: usize, y: f64, alpha: f64) -> (usize, f64) {
    let mut force = [0.0];
    stream.step(&[y], TAU, alpha, &mut force).unwrap();
    (j.saturating_sub(stream.delay()), force[0])
}

/// Runs the stream over `strain` (the first sample is the start), collecting each
/// estimate at its sample index.
fn run(stream: &mut Stream, strain: &[f64], alpha: f64) -> Vec<f64> {
    let mut out = vec![f64::NAN; strain.len()];
    stream.start(&strain[..1], &mut out[..1]);
    for (j, y) in strain.iter().enumerate().skip(1) {
        let (i, f) = step(stream, j, *y, alpha);
        out[i] = f;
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

fn saved(stream: &Stream) -> Vec<f64> {
    let mut v = Vec::new();
    stream.save(&mut |x| v.push(x));
    v
}

fn restored(model: &ModalModel, method: &Method, values: &[f64]) -> Stream {
    let mut it = values.iter();
    let s = stream(model, method, 0.5)
        .restored(&mut || it.next().copied().ok_or_else(|| "truncated".to_string()))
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
            let mut s = stream(&m, &Method::Seed, alpha);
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
    let mut s = stream(&m, &kalman(1), 0.5);
    let got = run(&mut s, &strain, 0.5);
    // The batch fills the last sample from the lagged state; the stream has not seen it.
    let last = strain.len() - 1;
    assert_eq!(first_difference(&got[..last], &expected[..last]), None);
    assert_eq!(s.alpha_active(0.5), 0.0);
    assert_eq!(s.delay(), 1);
}

#[test]
fn a_save_and_restore_anywhere_continues_exactly() {
    let strain = record(2500);
    let m = steel(3);
    for method in [
        Method::Seed,
        Method::SeedAuto { noise_std: 0.0 },
        Method::SeedAuto { noise_std: 5e-8 },
        kalman(1),
        kalman(4),
    ] {
        let mut whole = stream(&m, &method, 0.5);
        let expected = run(&mut whole, &strain, 0.5);
        for cut in [1, 2, 700, 1800] {
            let mut first = stream(&m, &method, 0.5);
            let mut got = run(&mut first, &strain[..cut], 0.5);
            let values = saved(&first);
            let mut second = restored(&m, &method, &values);
            assert_eq!(saved(&second), values, "{method:?}: save of a restore");
            got.resize(strain.len(), f64::NAN);
            for (j, y) in strain.iter().enumerate().skip(cut) {
                let (i, f) = step(&mut second, j, *y, 0.5);
                got[i] = f;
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
    for method in [Method::Seed, kalman(2)] {
        let mut clean = stream(&m, &method, 0.5);
        let expected = run(&mut clean, &strain, 0.5);
        let mut s = stream(&m, &method, 0.5);
        let mut got = vec![f64::NAN; strain.len()];
        s.start(&strain[..1], &mut got[..1]);
        for (j, y) in strain.iter().enumerate().skip(1) {
            if j == 600 {
                let before = saved(&s);
                let huge = f64::MAX;
                assert_eq!(
                    s.step(&[huge], TAU, 0.5, &mut [0.0]).unwrap_err(),
                    StepError::NonFinite { strain: huge },
                    "{method:?}"
                );
                assert_eq!(saved(&s), before, "{method:?}: untouched");
            }
            let (i, f) = step(&mut s, j, *y, 0.5);
            got[i] = f;
        }
        assert_eq!(first_difference(&got, &expected), None, "{method:?}");
    }
}

#[test]
fn restore_refuses_what_does_not_fit() {
    let m = steel(3);
    let mut s = stream(&m, &kalman(1), 0.5);
    run(&mut s, &record(50), 0.5);
    let values = saved(&s);
    let restore = |method: Method, v: &[f64]| {
        let mut it = v.iter();
        stream(&m, &method, 0.5)
            .restored(&mut || it.next().copied().ok_or_else(|| "truncated".to_string()))
            .map(|_| ())
    };
    assert_eq!(
        restore(kalman(1), &values[..values.len() - 1]),
        Err("truncated".into())
    );
    assert_eq!(
        restore(Method::Seed, &values),
        Err("a Kalman state for another estimator".into())
    );
    assert!(
        restore(kalman(3), &values)
            .unwrap_err()
            .contains("does not match")
    );
    let mut bad = values.clone();
    bad[0] = 0.0;
    assert_eq!(restore(kalman(1), &bad), Err("bad cache size".into()));
}
