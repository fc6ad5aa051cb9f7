//! The joint input-state estimator (augmented Kalman filter): its Riccati solution, exact
//! recovery without noise or mismatch, stability along the admissible gauge positions,
//! and the acceptance figures on the hammer rig and on F1/F2.

mod common;

use dynfts::beam;
use dynfts::design::DesignSetup;
use dynfts::estimate::kalman::{KalmanEstimator, KalmanSettings, steady_covariance, tune};
use dynfts::estimate::theta::Inverter;
use dynfts::estimate::theta::alpha::alpha_grid;
use dynfts::identification::identify;
use dynfts::model::sampled::{Hold, Plant};
use dynfts::model::{ModalModel, eigenvalues};
use dynfts::rig::{HAMMER_IMPACTS, Scenario, hammer_impact, impact_errors, metrics};
use nalgebra::{DMatrix, DVector};

fn settings(noise_std: f64, force_rate_std: f64, lag: usize, hold: Hold) -> KalmanSettings {
    KalmanSettings {
        noise_std,
        force_rate_std,
        lag,
        hold,
        static_correction: true,
    }
}

/// The lag-1 first-order-hold filter, its noise and force rate tuned by maximum
/// likelihood from the strain alone.
fn tuned_from_strain(model: &ModalModel, dt: f64, strain: &[f64]) -> KalmanEstimator {
    let t = tune(model, dt, strain, None, 1, Hold::First, true).unwrap();
    KalmanEstimator::new(
        model,
        dt,
        settings(t.noise_std, t.force_rate_std, 1, Hold::First),
    )
    .unwrap()
}

#[test]
fn the_steady_gain_is_the_converged_riccati_recursion() {
    let s = beam::steel();
    let model = ModalModel::new(&s.beam, 0.1, s.strain_per_curvature, 3).unwrap();
    for (lag, hold) in [(1, Hold::First), (4, Hold::Zero)] {
        let k = KalmanEstimator::new(&model, 0.0005, settings(2e-7, 1500.0, lag, hold)).unwrap();
        let sys = k.augmented(&model).unwrap();
        // The plain recursion from P = Q, run until it stops moving.
        let mut p = sys.q.clone();
        for _ in 0..200_000 {
            let pc = &p * &sys.c;
            let s_inv = 1.0 / (sys.c.dot(&pc) + 1.0);
            let apc = &sys.a * &pc;
            let next = &sys.a * &p * sys.a.transpose() - &apc * apc.transpose() * s_inv + &sys.q;
            let change = (&next - &p).amax() / next.amax();
            p = (&next + next.transpose()) * 0.5;
            if change < 1e-15 {
                break;
            }
        }
        let pc = &p * &sys.c;
        let gain: DVector<f64> = &pc / (sys.c.dot(&pc) + 1.0);
        let doubled = DVector::from_column_slice(k.gain());
        let err = (&gain - &doubled).amax() / gain.amax();
        assert!(err < 1e-8, "lag {lag}: gain differs by {err:e}");
        // And the doubling solution satisfies the equation itself.
        let pd = steady_covariance(&sys).unwrap();
        let pdc = &pd * &sys.c;
        let apc = &sys.a * &pdc;
        let residual = &sys.a * &pd * sys.a.transpose()
            - &apc * apc.transpose() / (sys.c.dot(&pdc) + 1.0)
            + &sys.q
            - &pd;
        assert!(residual.amax() < 1e-10 * pd.amax());
    }
}

#[test]
fn without_noise_or_mismatch_a_held_force_is_recovered_after_the_delay() {
    // The steel beam at 2 kHz, a 3-mode plant sampled with a zero-order hold, and the same
    // model in the estimator: the sampled zeros are inside the unit circle (the sampling
    // zero of relative degree 2 sits at -0.96), so the cheap-noise limit is the exact
    // inverse and the force comes back to round-off.
    let s = beam::steel();
    let model = ModalModel::new(&s.beam, 0.1, s.strain_per_curvature, 3).unwrap();
    let (dt, n) = (0.0005, 4000);
    let t1 = 2.0 * std::f64::consts::PI / s.beam.natural_frequency(1);
    let force: Vec<f64> = (0..n)
        .map(|j| {
            let t = j as f64 * dt / t1;
            (1.3 * t).sin()
                + 0.5 * (0.37 * t).cos()
                + if (20.0..30.0).contains(&t) { 0.7 } else { 0.0 }
        })
        .collect();
    let y = Plant::new(&model, dt, Hold::Zero).unwrap().simulate(&force);
    let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for lag in [1, 3] {
        let mut k = KalmanEstimator::new(
            &model,
            dt,
            KalmanSettings {
                noise_std: 1e-10 * peak,
                force_rate_std: 1e4,
                lag,
                hold: Hold::Zero,
                static_correction: false,
            },
        )
        .unwrap();
        let u = k.invert(&y);
        // The last `lag` rows are extrapolated (y(j) carries u only up to j - 1).
        let m = metrics(&force[..n - lag], &u[..n - lag], 0);
        assert!(m.rel_rms < 1e-6, "lag {lag}: rel. RMS {:e}", m.rel_rms);
        // Row j is the estimate of sample j: misaligning by one sample is far worse.
        assert!(metrics(&force[..n - lag - 1], &u[1..n - lag], 0).rel_rms > 1e-3);
    }
}

#[test]
fn the_filter_is_stable_at_every_admissible_gauge_position() {
    for (p, dt) in [(beam::unit(), 0.001), (beam::steel(), 0.0005)] {
        let setup = DesignSetup::new(p.beam, p.strain_per_curvature, 3).unwrap();
        let points = setup.admissibility_sweep(60).unwrap();
        let mut checked = 0;
        for (h, admissible) in points {
            if !admissible {
                continue;
            }
            let model = ModalModel::new(&p.beam, h, p.strain_per_curvature, 3).unwrap();
            let sigma = 1e-4 * model.static_gain().abs();
            let k = KalmanEstimator::new(&model, dt, settings(sigma, 10.0 / dt, 2, Hold::First))
                .unwrap();
            let rho = eigenvalues(k.closed_loop(&model).unwrap())
                .unwrap()
                .iter()
                .map(|e| e.norm())
                .fold(0.0, f64::max);
            assert!(rho < 1.0, "{} h = {h}: closed-loop radius {rho}", p.name);
            checked += 1;
        }
        assert!(checked > 10, "{}: {checked} admissible positions", p.name);
    }
}

#[test]
fn on_the_hammer_rig_pulses_of_2_to_5_ms_come_back_within_the_targets() {
    // The seed's rig (12 true modes, 12-bit force and strain), the fitted 3-mode model,
    // maximum-likelihood tuning from the strain alone.
    let s = beam::steel();
    let r = common::steel_hammer_rig();
    let known = common::steel_known(3);
    let fit = identify(&known, r.dt, &r.force_measured, &r.strain, None).unwrap();
    let model = fit.model(&known, 3).unwrap();
    let mut k = tuned_from_strain(&model, r.dt, &r.strain);
    let u = k.invert(&r.strain);
    let seed = Inverter::new(&model, r.dt, 0.5).unwrap().invert(&r.strain);
    let ours = impact_errors(&r.force_measured, &u, r.dt);
    let theirs = impact_errors(&r.force_measured, &seed, r.dt);
    assert_eq!(ours.len(), HAMMER_IMPACTS);
    let t1 = 2.0 * std::f64::consts::PI / s.beam.natural_frequency(1);
    for (i, (o, e)) in ours.iter().zip(&theirs).enumerate() {
        let width = hammer_impact(i).width * t1;
        eprintln!(
            "impact {i}: {:.1} ms: kalman peak {:.3} impulse {:.3} | eq. (12) peak {:.3} impulse {:.3}",
            width * 1e3,
            o.peak_ratio,
            o.impulse_ratio,
            e.peak_ratio,
            e.impulse_ratio
        );
        if (0.002..=0.005).contains(&width) {
            assert!(
                (o.impulse_ratio - 1.0).abs() <= 0.05,
                "impact {i}: impulse {}",
                o.impulse_ratio
            );
            assert!(
                (o.peak_ratio - 1.0).abs() <= 0.15,
                "impact {i}: peak {}",
                o.peak_ratio
            );
        }
    }
    let (mk, ms) = (metrics(&r.force, &u, 0), metrics(&r.force, &seed, 0));
    eprintln!(
        "whole record: kalman rel. RMS {:.3}, eq. (12) {:.3}",
        mk.rel_rms, ms.rel_rms
    );
    assert!(mk.rel_rms < 0.25 * ms.rel_rms);
}

#[test]
fn on_f1_and_f2_it_beats_eq_12_at_its_best_fixed_alpha() {
    let u = beam::unit();
    let model = ModalModel::new(&u.beam, 0.5, 1.0, 3).unwrap();
    for sc in [Scenario::F1, Scenario::F2] {
        let r = common::unit_12_bit(sc, 0.001);
        let best = alpha_grid()
            .into_iter()
            .filter(|a| *a <= 2048.0)
            .map(|a| {
                metrics(
                    &r.force,
                    &Inverter::new(&model, r.dt, a).unwrap().invert(&r.strain),
                    0,
                )
                .rel_rms
            })
            .fold(f64::INFINITY, f64::min);
        let mut k = tuned_from_strain(&model, r.dt, &r.strain);
        let ours = metrics(&r.force, &k.invert(&r.strain), 0).rel_rms;
        eprintln!(
            "{}: kalman {ours:.4}, eq. (12) at its best alpha {best:.4}",
            sc.name()
        );
        assert!(ours < best, "{}: {ours} vs {best}", sc.name());
    }
}

#[test]
fn bad_settings_are_refused_by_name() {
    let s = beam::steel();
    let model = ModalModel::new(&s.beam, 0.1, s.strain_per_curvature, 3).unwrap();
    for (set, name) in [
        (settings(0.0, 1.0, 1, Hold::First), "noise_std"),
        (settings(1e-7, f64::NAN, 1, Hold::First), "force_rate_std"),
        (settings(1e-7, 1.0, 0, Hold::First), "lag"),
    ] {
        let e = KalmanEstimator::new(&model, 0.0005, set)
            .unwrap_err()
            .to_string();
        assert!(e.contains(name), "{e}");
    }
    assert!(tune(&model, 0.0005, &[0.0; 10], None, 1, Hold::First, true).is_err());
    let _ = DMatrix::<f64>::zeros(1, 1);
}

/// A long record is tuned on blocks of it (bounded cost): a record up to the limit whole,
/// a longer one on whole blocks that include its active stretches, distinct and in order.
#[test]
fn a_long_mostly_quiet_record_is_tuned_on_its_active_and_spread_blocks() {
    use dynfts::estimate::kalman::{
        MAX_TUNED_SAMPLES, TUNING_BLOCK, TUNING_BLOCKS, tuning_windows,
    };
    let short = vec![0.0; MAX_TUNED_SAMPLES];
    assert_eq!(
        tuning_windows(&short).len(),
        1,
        "a record up to the limit is tuned whole"
    );
    let mut long = vec![0.0; 1_000_000];
    // Activity in blocks 3 and 100: both are among the chosen, and every block is whole.
    long[3 * TUNING_BLOCK + 17] = 1.0;
    long[100 * TUNING_BLOCK + 5] = -2.0;
    let w = tuning_windows(&long);
    assert_eq!(w.len(), TUNING_BLOCKS);
    assert!(w.iter().all(|b| b.len() == TUNING_BLOCK));
    let offsets: Vec<usize> = w
        .iter()
        .map(|b| (b.as_ptr() as usize - long.as_ptr() as usize) / 8 / TUNING_BLOCK)
        .collect();
    assert!(
        offsets.contains(&3) && offsets.contains(&100),
        "{offsets:?}"
    );
    assert!(
        offsets.windows(2).all(|p| p[0] < p[1]),
        "distinct, in order: {offsets:?}"
    );
}

#[test]
fn a_step_whose_update_would_not_be_finite_leaves_the_filter_as_it_was() {
    let s = beam::steel();
    let model = ModalModel::new(&s.beam, s.gauge_position, s.strain_per_curvature, 3).unwrap();
    let mut a = KalmanEstimator::new(&model, 5e-4, settings(1e-7, 1500.0, 2, Hold::First)).unwrap();
    let mut b = a.clone();
    let y: Vec<f64> = (0..200).map(|j| 3e-4 * (0.05 * j as f64).sin()).collect();
    for v in &y[..100] {
        assert_eq!(a.try_step(*v), Some(b.step(*v)));
    }
    let before = (a.state().to_vec(), a.sample());
    // NaN, infinities, and a finite strain whose update overflows.
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MAX] {
        assert_eq!(a.try_step(bad), None, "{bad}");
        assert_eq!((a.state().to_vec(), a.sample()), before, "{bad}");
    }
    // It continues as the filter that never saw them, bit for bit.
    for v in &y[100..] {
        assert_eq!(a.try_step(*v), Some(b.step(*v)));
    }
    // Before the first sample too: a non-finite start is refused and changes nothing.
    let mut fresh =
        KalmanEstimator::new(&model, 5e-4, settings(1e-7, 1500.0, 1, Hold::First)).unwrap();
    assert_eq!(fresh.try_step(f64::NAN), None);
    assert_eq!(fresh.sample(), None);
    assert!(fresh.try_step(y[0]).is_some());
}

/// Monte Carlo on the filter's own model: a random-walk force (steps of force_rate_std
/// tau), held first-order over each period, through the exactly sampled N modes, plus
/// white gauge noise. The error of the estimate of sample j - lag then has the
/// steady-state posterior variance the filter reports (here to 3 % over 200,000 samples;
/// the sampling error of a standard deviation from n samples is about 1/sqrt(2n), 0.16 %).
#[test]
fn the_reported_force_std_is_the_errors_standard_deviation_on_the_filters_own_model() {
    // SplitMix64 and Box-Muller, the test's own.
    struct Gaussian(u64);
    impl Gaussian {
        fn new(seed: u64) -> Gaussian {
            Gaussian(seed)
        }
        fn uniform(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
        fn standard(&mut self) -> f64 {
            let (u, v) = (1.0 - self.uniform(), self.uniform());
            (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
        }
    }
    let s = beam::steel();
    let model = ModalModel::new(&s.beam, s.gauge_position, s.strain_per_curvature, 3).unwrap();
    let (tau, noise_std, rate) = (5e-4, 2e-7, 800.0);
    for lag in [1, 4] {
        let mut k = KalmanEstimator::new(
            &model,
            tau,
            KalmanSettings {
                noise_std,
                force_rate_std: rate,
                lag,
                hold: Hold::First,
                static_correction: false,
            },
        )
        .unwrap();
        let n = 200_000;
        let mut g = Gaussian::new(11 + lag as u64);
        let mut force = vec![0.0; n];
        for j in 1..n {
            force[j] = force[j - 1] + rate * tau * g.standard();
        }
        let strain: Vec<f64> = Plant::new(&model, tau, Hold::First)
            .unwrap()
            .simulate(&force)
            .into_iter()
            .map(|y| y + noise_std * g.standard())
            .collect();
        let est = k.invert(&strain);
        // Past the start-up (the filter forgets its start within a few hundred samples).
        let errors: Vec<f64> = (1000..n - lag).map(|j| est[j] - force[j]).collect();
        let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
        let sigma = k.force_std();
        eprintln!("lag {lag}: error RMS {rms:.5} N, reported std {sigma:.5} N");
        assert!(
            (rms / sigma - 1.0).abs() < 0.03,
            "lag {lag}: empirical {rms:.5} N against the reported {sigma:.5} N"
        );
        // The smoother's posterior is narrower than the filter's.
        if lag > 1 {
            let filter = KalmanEstimator::new(
                &model,
                tau,
                KalmanSettings {
                    noise_std,
                    force_rate_std: rate,
                    lag: 1,
                    hold: Hold::First,
                    static_correction: false,
                },
            )
            .unwrap();
            assert!(
                sigma < filter.force_std(),
                "{sigma} vs {}",
                filter.force_std()
            );
        }
    }
}
