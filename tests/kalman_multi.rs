//! The Kalman filter with several gauges and both loads, on a rig with a 12-mode truth.

use dynfts::beam;
use dynfts::estimate::kalman::{MultiKalman, tune_multi};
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
        force_scenario: dynfts::rig::Scenario::Hammer,
        dt: 0.0005,
        duration: 2.5,
        force_amplitude: 20.0,
        moment_amplitude: 0.5,
        adc_bits: Some(16),
        adc_range: None,
        noise: None,
        force_adc_bits: None,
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
    use dynfts::estimate::kalman::MultiSettings;
    use dynfts::estimate::kalman::{KalmanEstimator, KalmanSettings};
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

#[test]
fn eq_12_for_one_gauge_is_the_dense_reference_and_a_pair_inverts_where_one_gauge_cannot() {
    use dynfts::estimate::theta::MultiTheta;
    use dynfts::estimate::theta::dense::invert_dense;
    use dynfts::model::ModalModel;
    let u = beam::unit();
    let r = {
        let rig = dynfts::rig::Rig::defaults(dynfts::rig::Scenario::F1);
        rig.record(
            dynfts::rig::Scenario::F1,
            &u.beam,
            0.5,
            u.strain_per_curvature,
        )
        .unwrap()
    };
    let gauge = |h: f64| Gauge {
        position: h,
        strain_per_curvature: u.strain_per_curvature,
    };
    for alpha in [0.5, 2.0] {
        let single = ModalModel::new(&u.beam, 0.5, u.strain_per_curvature, 3).unwrap();
        let want = invert_dense(&single, r.dt, alpha, &r.strain).unwrap();
        let multi = MultiModel::new(
            &u.beam,
            &[gauge(0.5)],
            &[Load::Force],
            3,
            &Damping::Structural,
        )
        .unwrap();
        let got = MultiTheta::new(&multi, r.dt, alpha)
            .unwrap()
            .invert(std::slice::from_ref(&r.strain));
        let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let e = want
            .iter()
            .zip(&got[0])
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            / scale;
        assert!(e < 1e-9, "alpha {alpha}: {e}");
    }
    // N = 6: a gauge at 0.3 L alone is refused (not minimum phase). The 0.3/0.6 pair has
    // no finite zeros, but eq. (12) is a one-step scheme: its least-squares extension, and
    // every fixed combination of the two gauges (scanned over 36 directions), is a virtual
    // single gauge with zeros of its own, unstable here, and refused with the reason. The
    // pair's advantage is the Kalman filter's, which weighs the whole history.
    let alone = MultiModel::new(
        &u.beam,
        &[gauge(0.3)],
        &[Load::Force],
        6,
        &Damping::Structural,
    )
    .unwrap();
    assert!(MultiTheta::new(&alone, 0.001, 0.5).is_err());
    let plant = MultiModel::new(
        &u.beam,
        &[gauge(0.3), gauge(0.6)],
        &[Load::Force],
        6,
        &Damping::Structural,
    )
    .unwrap();
    let e = MultiTheta::new(&plant, 0.001, 0.5).unwrap_err().to_string();
    assert!(e.contains("spectral radius") && e.contains("Kalman"), "{e}");
    for i in 0..36 {
        let phi = std::f64::consts::PI * i as f64 / 36.0;
        let v = nalgebra::DMatrix::from_row_slice(1, 2, &[phi.cos(), phi.sin()]);
        assert!(
            MultiTheta::with_combination(&plant, 0.001, 0.5, Some(&v)).is_err(),
            "{phi}"
        );
    }
    let rig = MultiRig {
        force_scenario: dynfts::rig::Scenario::Hammer,
        dt: 0.001,
        duration: 7.0,
        force_amplitude: 1.0,
        moment_amplitude: 0.0,
        adc_bits: Some(16),
        adc_range: None,
        noise: None,
        force_adc_bits: None,
        seed: 1,
    };
    let rec = rig.record(&plant).unwrap();
    let settings = tune_multi(&plant, rig.dt, &rec.strain, None, 1).unwrap();
    let est = MultiKalman::new(&plant, rig.dt, settings)
        .unwrap()
        .invert(&rec.strain);
    let e = rel_rms(&est[0], &rec.loads[0]);
    println!("pair Kalman at N = 6: rel. RMS {e:.4}");
    assert!(e < 0.05, "{e}");
    // Where the least squares is stable (N = 3, gauges at 0.5 L and 0.8 L), eq. (12) on the
    // pair inverts a hammer record of a 4-mode plant as well as the gauge at 0.5 L alone.
    let pair3 = MultiModel::new(
        &u.beam,
        &[gauge(0.5), gauge(0.8)],
        &[Load::Force],
        3,
        &Damping::Structural,
    )
    .unwrap();
    let plant4 = MultiModel::new(
        &u.beam,
        &[gauge(0.5), gauge(0.8)],
        &[Load::Force],
        4,
        &Damping::Structural,
    )
    .unwrap();
    let rec = MultiRig {
        adc_bits: None,
        adc_range: None,
        noise: None,
        force_adc_bits: None,
        ..rig
    }
    .record(&plant4)
    .unwrap();
    let theta = MultiTheta::new(&pair3, rig.dt, 8.0).unwrap();
    let pair_error = rel_rms(&theta.invert(&rec.strain)[0], &rec.loads[0]);
    let one = MultiModel::new(
        &u.beam,
        &[gauge(0.5)],
        &[Load::Force],
        3,
        &Damping::Structural,
    )
    .unwrap();
    let one_error = rel_rms(
        &MultiTheta::new(&one, rig.dt, 8.0)
            .unwrap()
            .invert(&rec.strain[..1])[0],
        &rec.loads[0],
    );
    println!(
        "eq. (12) at N = 3: pair radius {:.6}, rel. RMS {pair_error:.4}; gauge 0.5 alone {one_error:.4}",
        theta.spectral_radius()
    );
    assert!(pair_error <= 1.2 * one_error, "{pair_error} vs {one_error}");
}

#[test]
fn eq_12_for_force_and_moment_follows_the_zeros_of_the_square_system() {
    use dynfts::estimate::theta::MultiTheta;
    let u = beam::unit();
    let gauge = |h: f64| Gauge {
        position: h,
        strain_per_curvature: u.strain_per_curvature,
    };
    // Square systems: the recursion is stable exactly where the invariant zeros are in the
    // left half-plane (alpha = 1/2, tau = 1 ms), over a sweep of second-gauge positions.
    let mut seen = (0, 0);
    for i in 1..20 {
        let h2 = 0.05 * i as f64;
        if (h2 - 0.2f64).abs() < 0.04 {
            continue;
        }
        let m = MultiModel::new(
            &u.beam,
            &[gauge(0.2), gauge(h2)],
            &[Load::Force, Load::Moment],
            3,
            &Damping::Structural,
        )
        .unwrap();
        let Ok(minimum_phase) = m.is_minimum_phase() else {
            continue;
        };
        let stable = MultiTheta::new(&m, 0.001, 0.5).is_ok();
        assert_eq!(stable, minimum_phase, "h2 = {h2}");
        if minimum_phase {
            seen.0 += 1
        } else {
            seen.1 += 1
        }
    }
    assert!(seen.0 > 0 && seen.1 > 0, "{seen:?}");
}

#[test]
fn the_stream_equals_the_batch_estimators_and_survives_save_and_restore() {
    use dynfts::estimate::kalman::MultiSettings;
    use dynfts::estimate::stream::{Stream, StreamMethod};
    use dynfts::estimate::theta::MultiTheta;
    use dynfts::model::sampled::Hold;
    let u = beam::unit();
    let gauge = |h: f64| Gauge {
        position: h,
        strain_per_curvature: u.strain_per_curvature,
    };
    let model = MultiModel::new(
        &u.beam,
        &[gauge(0.2), gauge(0.7)],
        &[Load::Force, Load::Moment],
        3,
        &Damping::Structural,
    )
    .unwrap();
    let rig = MultiRig {
        force_scenario: dynfts::rig::Scenario::F1,
        dt: 0.001,
        duration: 6.0,
        force_amplitude: 1.0,
        moment_amplitude: 0.3,
        adc_bits: Some(16),
        adc_range: None,
        noise: None,
        force_adc_bits: None,
        seed: 2,
    };
    let rec = rig
        .record(
            &MultiModel::new(
                &u.beam,
                &[gauge(0.2), gauge(0.7)],
                &[Load::Force, Load::Moment],
                4,
                &Damping::Structural,
            )
            .unwrap(),
        )
        .unwrap();
    let settings = MultiSettings {
        noise_std: vec![1e-6; 2],
        rate_std: vec![5.0, 2.0],
        lag: 2,
        hold: Hold::First,
    };
    let batch_k = MultiKalman::new(&model, rig.dt, settings.clone())
        .unwrap()
        .invert(&rec.strain);
    let batch_t = MultiTheta::new(&model, rig.dt, 2.0)
        .unwrap()
        .invert(&rec.strain);
    let n = rec.time.len();
    for (method, batch, delay) in [
        (StreamMethod::Kalman(settings), batch_k, 2usize),
        (StreamMethod::Seed, batch_t, 0usize),
    ] {
        let mut s = Stream::new(model.clone(), method.clone(), 2.0).unwrap();
        let mut out = [0.0; 2];
        let y = |j: usize| [rec.strain[0][j], rec.strain[1][j]];
        s.start(&y(0), &mut out);
        let mut got = vec![out.to_vec()];
        let cut = n / 2;
        for j in 1..cut {
            s.step(&y(j), rig.dt, 2.0, &mut out).unwrap();
            got.push(out.to_vec());
        }
        let mut saved = Vec::new();
        s.save(&mut |v| saved.push(v));
        let mut it = saved.into_iter();
        let mut r = Stream::new(model.clone(), method.clone(), 2.0)
            .unwrap()
            .restored(&mut || it.next().ok_or("short".to_string()))
            .unwrap();
        for j in cut..n {
            r.step(&y(j), rig.dt, 2.0, &mut out).unwrap();
            got.push(out.to_vec());
        }
        // The stream reports the loads of sample j - delay after sample j.
        for l in 0..2 {
            let scale = batch[l].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let e = (delay + 1..n).fold(0.0f64, |m, j| {
                m.max((got[j][l] - batch[l][j - delay]).abs())
            }) / scale;
            assert!(e < 1e-9, "{method:?} load {l}: {e}");
        }
    }
}

#[test]
fn a_step_whose_update_would_not_be_finite_leaves_the_filter_as_it_was() {
    use dynfts::estimate::kalman::MultiSettings;
    use dynfts::model::sampled::Hold;
    let model = steel(3);
    let settings = MultiSettings {
        noise_std: vec![1e-7, 1e-7],
        rate_std: vec![1500.0, 10.0],
        lag: 2,
        hold: Hold::First,
    };
    let mut a = MultiKalman::new(&model, 5e-4, settings).unwrap();
    let mut b = a.clone();
    let y: Vec<[f64; 2]> = (0..200)
        .map(|j| {
            let s = 3e-4 * (0.05 * j as f64).sin();
            [s, 0.4 * s + 1e-5]
        })
        .collect();
    let (mut out_a, mut out_b) = ([0.0; 2], [0.0; 2]);
    for v in &y[..100] {
        assert_eq!(a.try_step(v, &mut out_a), Some(b.step(v, &mut out_b)));
        assert_eq!(out_a, out_b);
    }
    let before = (a.state().0.to_vec(), a.state().1, out_a);
    for bad in [f64::NAN, f64::INFINITY, f64::MAX] {
        for g in 0..2 {
            let mut v = y[100];
            v[g] = bad;
            assert_eq!(a.try_step(&v, &mut out_a), None, "{bad} at gauge {g}");
            assert_eq!((a.state().0.to_vec(), a.state().1, out_a), before);
        }
    }
    for v in &y[100..] {
        assert_eq!(a.try_step(v, &mut out_a), Some(b.step(v, &mut out_b)));
        assert_eq!(out_a, out_b);
    }
}
