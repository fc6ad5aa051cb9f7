//! The Kalman filter with several gauges and both loads, on a rig with a 12-mode truth.

use dynfts::beam;
use dynfts::estimate::kalman_multi::{MultiKalman, tune_multi};
use dynfts::model::Damping;
use dynfts::model::multi::{Gauge, Load, MultiModel};
use dynfts::rig::impact_errors;
use dynfts::rig::multi::MultiRig;

fn steel(n: usize) -> MultiModel {
    let s = beam::steel();
    let gauges = [
        Gauge {
            position: 0.03,
            strain_per_curvature: 1e-3,
        },
        Gauge {
            position: 0.12,
            strain_per_curvature: 1e-3,
        },
    ];
    MultiModel::new(
        &s.beam,
        &gauges,
        &[Load::Force, Load::Moment],
        n,
        &Damping::Structural,
    )
    .unwrap()
}

fn rel_rms(est: &[f64], truth: &[f64]) -> f64 {
    let e: f64 = est.iter().zip(truth).map(|(a, b)| (a - b) * (a - b)).sum();
    let t: f64 = truth.iter().map(|b| b * b).sum();
    (e / t).sqrt()
}

#[test]
fn force_and_moment_from_two_gauges_on_the_12_mode_rig() {
    let rig = MultiRig {
        dt: 0.0005,
        duration: 2.5,
        force_amplitude: 20.0,
        moment_amplitude: 0.5,
        adc_bits: Some(16),
        seed: 7,
    };
    let record = rig.record(&steel(12)).unwrap();
    let model = steel(3);
    let settings = tune_multi(&model, rig.dt, &record.strain, None, 1).unwrap();
    let mut k = MultiKalman::new(&model, rig.dt, settings.clone()).unwrap();
    let est = k.invert(&record.strain);
    // The quasi-static solve beside it.
    let qs = model.quasi_static_solver().unwrap();
    let n = record.time.len();
    let quasi: Vec<Vec<f64>> = (0..2)
        .map(|l| {
            (0..n)
                .map(|j| qs[(l, 0)] * record.strain[0][j] + qs[(l, 1)] * record.strain[1][j])
                .collect()
        })
        .collect();
    let moment_rms = rel_rms(&est[1], &record.loads[1]);
    let moment_qs = rel_rms(&quasi[1], &record.loads[1]);
    println!(
        "tuning {settings:?}; radius {:.6}; moment rel. RMS {moment_rms:.4} (quasi-static {moment_qs:.4}), force rel. RMS {:.4} (quasi-static {:.4})",
        k.closed_loop_radius(),
        rel_rms(&est[0], &record.loads[0]),
        rel_rms(&quasi[0], &record.loads[0])
    );
    assert!(moment_rms < 0.1, "{moment_rms}");
    let impacts = impact_errors(&record.loads[0], &est[0], rig.dt);
    let mut checked = 0;
    for (i, imp) in impacts.iter().enumerate() {
        println!(
            "impact {i}: {:.1} ms, impulse {:.4}, peak {:.4}",
            imp.duration * 1e3,
            imp.impulse_ratio,
            imp.peak_ratio
        );
        let width =
            dynfts::rig::hammer_impact(i).width * 2.0 * std::f64::consts::PI / model.omega[0];
        if (0.002..=0.005).contains(&width) {
            assert!(
                (imp.impulse_ratio - 1.0).abs() < 0.05,
                "impact {i}: {}",
                imp.impulse_ratio
            );
            checked += 1;
        }
    }
    assert!(checked >= 3);
}

#[test]
fn one_gauge_and_the_force_is_the_single_gauge_filter() {
    use dynfts::estimate::kalman::{KalmanEstimator, KalmanSettings};
    use dynfts::estimate::kalman_multi::MultiSettings;
    use dynfts::model::ModalModel;
    use dynfts::model::sampled::Hold;
    let s = beam::steel();
    let r = {
        let rig = dynfts::rig::Rig::defaults(dynfts::rig::Scenario::Hammer);
        rig.record(
            dynfts::rig::Scenario::Hammer,
            &s.beam,
            s.gauge_position,
            s.strain_per_curvature,
        )
        .unwrap()
    };
    let gauge = [Gauge {
        position: s.gauge_position,
        strain_per_curvature: s.strain_per_curvature,
    }];
    let multi = MultiModel::new(&s.beam, &gauge, &[Load::Force], 3, &Damping::Structural).unwrap();
    let single = ModalModel::new(&s.beam, s.gauge_position, s.strain_per_curvature, 3).unwrap();
    for lag in [1, 3] {
        let mut a = KalmanEstimator::new(
            &single,
            r.dt,
            KalmanSettings {
                noise_std: 6.5e-7,
                force_rate_std: 1400.0,
                lag,
                hold: Hold::First,
                static_correction: true,
            },
        )
        .unwrap();
        let mut b = MultiKalman::new(
            &multi,
            r.dt,
            MultiSettings {
                noise_std: vec![6.5e-7],
                rate_std: vec![1400.0],
                lag,
                hold: Hold::First,
            },
        )
        .unwrap();
        let fa = a.invert(&r.strain);
        let fb = b.invert(std::slice::from_ref(&r.strain));
        let scale = fa.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let e = fa
            .iter()
            .zip(&fb[0])
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
            / scale;
        assert!(e < 1e-9, "lag {lag}: {e}");
        assert!((a.closed_loop_radius() - b.closed_loop_radius()).abs() < 1e-9);
    }
}
