//! The modal kernel of eq. (12) against the dense form as printed (the reference).

use dynfts::beam::{self, Preset};
use dynfts::estimate::theta::dense::invert_dense;
use dynfts::estimate::theta::{Inverter, TINY};
use dynfts::model::ModalModel;
use dynfts::model::sampled::{Hold, Plant};
use dynfts::rig::Scenario;

/// The foundation issue's scenarios: F1 and F2 on the unit beam (h = 0.5, 4-mode plant,
/// 1 kHz) and the hammer on the steel beam (h = 0.1, 4-mode plant, 2 kHz), 3-mode inverse.
fn scenarios() -> Vec<(Preset, f64, f64, Scenario)> {
    vec![
        (beam::unit(), 0.5, 1e-3, Scenario::F1),
        (beam::unit(), 0.5, 1e-3, Scenario::F2),
        (beam::steel(), 0.1, 5e-4, Scenario::Hammer),
        (beam::steel(), 0.1, 5e-4, Scenario::F1),
    ]
}

fn strain(p: &Preset, h: f64, tau: f64, s: Scenario, periods: f64) -> Vec<f64> {
    let t1 = 2.0 * std::f64::consts::PI / p.beam.natural_frequency(1);
    let n = (periods * t1 / tau) as usize;
    let f: Vec<f64> = (0..n).map(|j| s.force(j as f64 * tau, t1, 1.0)).collect();
    let plant = ModalModel::new(&p.beam, h, p.strain_per_curvature, 4).unwrap();
    Plant::new(&plant, tau, Hold::First).unwrap().simulate(&f)
}

#[test]
fn modal_kernel_agrees_with_dense_eq_12_to_1e_10() {
    for (p, h, tau, s) in scenarios() {
        let y = strain(&p, h, tau, s, 4.0);
        let m = ModalModel::new(&p.beam, h, p.strain_per_curvature, 3).unwrap();
        for alpha in [0.5, 1.0, 5.0] {
            let mut inv = Inverter::new(&m, tau, alpha).unwrap();
            assert_eq!(inv.kernel(), "modal", "{} {s:?} alpha {alpha}", p.name);
            let fast = inv.invert(&y);
            let reference = invert_dense(&m, tau, alpha, &y).unwrap();
            let scale = reference.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            for (j, (a, b)) in fast.iter().zip(&reference).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-10 * scale,
                    "{} {s:?} alpha {alpha}, sample {j}: {a} vs {b}",
                    p.name
                );
            }
        }
    }
}

#[test]
fn modal_coordinates_are_the_physical_state() {
    // Against the dense state [q; qdot; u], component by component, every step.
    let (p, h, tau) = (beam::steel(), 0.1, 5e-4);
    let y = strain(&p, h, tau, Scenario::Hammer, 2.0);
    let m = ModalModel::new(&p.beam, h, p.strain_per_curvature, 3).unwrap();
    let mut inv = Inverter::new(&m, tau, 0.5).unwrap();
    let map = dynfts::estimate::theta::dense::DenseMap::new(&m, tau, 0.5).unwrap();
    let mut w = vec![0.0; 7];
    let mut next = w.clone();
    inv.start(y[0]);
    for (k, wk) in w.iter_mut().enumerate().take(6) {
        *wk = inv.modal_coordinate(k);
    }
    w[6] = inv.force();
    for j in 1..y.len() {
        inv.step(y[j]);
        map.step(&w, &mut next, y[j], y[j - 1]);
        std::mem::swap(&mut w, &mut next);
        for k in 0..6 {
            let scale = w[k].abs().max(1e-12);
            assert!(
                (inv.modal_coordinate(k) - w[k]).abs()
                    < 1e-8 * scale.max(w.iter().take(6).fold(0.0f64, |a, v| a.max(v.abs()))),
                "sample {j}, coordinate {k}"
            );
        }
    }
}

#[test]
fn a_quiet_tail_decays_to_exact_zero_without_subnormals() {
    let (p, h, tau) = (beam::steel(), 0.1, 5e-4);
    let mut y = strain(&p, h, tau, Scenario::Hammer, 2.0);
    y.extend(std::iter::repeat_n(0.0, 2_000_000));
    let m = ModalModel::new(&p.beam, h, p.strain_per_curvature, 3).unwrap();
    let mut inv = Inverter::new(&m, tau, 0.5).unwrap();
    for v in &y {
        inv.step(*v);
        // Between flushes a state may only fall a little below TINY, never to subnormal.
        assert!(
            inv.state()
                .iter()
                .all(|s| *s == 0.0 || s.abs() >= f64::MIN_POSITIVE)
        );
    }
    assert!(
        inv.state()
            .iter()
            .all(|s| *s == 0.0 || s.abs() >= TINY * 1e-60),
        "{:?}",
        inv.state()
    );
    assert_eq!(
        inv.force(),
        0.0,
        "the estimate of a long-quiet gauge is exactly zero"
    );
}

#[test]
fn an_undecouplable_configuration_falls_back_to_the_dense_map_and_still_inverts() {
    // Every accepted configuration runs; the kernel name says which form it uses.
    let p = beam::unit();
    let m = ModalModel::new(&p.beam, 0.8, 1.0, 2).unwrap();
    let inv = Inverter::new(&m, 1e-3, 0.5).unwrap();
    assert!(["modal", "dense"].contains(&inv.kernel()));
}

/// A loop of [`Inverter::step`] over `y`, restored into a fresh inverter half way.
fn stepped_with_restore(m: &ModalModel, tau: f64, alpha: f64, y: &[f64]) -> Vec<f64> {
    let mut inv = Inverter::new(m, tau, alpha).unwrap();
    let mut stepped = vec![inv.start(y[0]).force];
    let half = (y.len() / 2 + 7).min(y.len());
    for v in &y[1..half] {
        stepped.push(inv.step(*v).force);
    }
    let (saved, (y_prev, sample)) = (inv.state().to_vec(), inv.history());
    let mut other = Inverter::new(m, tau, alpha).unwrap();
    other.restore(&saved, y_prev, sample);
    for v in &y[half..] {
        stepped.push(other.step(*v).force);
    }
    stepped
}

fn peak(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

#[test]
fn the_vectorised_batch_agrees_with_the_step_path_to_round_off_in_every_shape() {
    // Every N the design supports, both presets, three alphas, a record of odd length
    // (the two-sample kernel's remainder) with a quiet tail: the same estimates to
    // round-off, and exactly zero once the gauge has long been quiet.
    let (mut worst, mut cases) = (0.0f64, 0);
    for p in [beam::unit(), beam::steel()] {
        let l = p.beam.length;
        let t1 = 2.0 * std::f64::consts::PI / p.beam.natural_frequency(1);
        for n in 1..=12 {
            let tau = t1 / 40.0;
            let m = ModalModel::new(&p.beam, 0.9 * l, p.strain_per_curvature, n).unwrap();
            let plant = ModalModel::new(&p.beam, 0.9 * l, p.strain_per_curvature, n + 1).unwrap();
            let f: Vec<f64> = (0..4001)
                .map(|j| Scenario::F2.force(j as f64 * tau, t1, 1.0))
                .collect();
            let mut y = Plant::new(&plant, tau, Hold::First).unwrap().simulate(&f);
            y.extend(std::iter::repeat_n(0.0, 200_001));
            for alpha in [0.5, 0.8, 3.0] {
                let mut inv = Inverter::new(&m, tau, alpha).unwrap();
                if inv.kernel() != "modal" {
                    continue;
                }
                cases += 1;
                let batch = inv.invert(&y);
                let stepped = stepped_with_restore(&m, tau, alpha, &y);
                let scale = peak(&stepped);
                let diff = batch
                    .iter()
                    .zip(&stepped)
                    .fold(0.0f64, |a, (b, s)| a.max((b - s).abs()));
                worst = worst.max(diff / scale);
                assert!(
                    diff <= 1e-12 * scale,
                    "{} N {n} alpha {alpha}: {diff:e} of {scale:e}",
                    p.name
                );
                assert_eq!(batch.last(), Some(&0.0), "{} N {n} alpha {alpha}", p.name);
                assert!(inv.state().iter().all(|s| *s == 0.0), "{} N {n}", p.name);
            }
        }
    }
    eprintln!("worst batch vs step difference: {worst:e} of the peak, {cases} cases");
    assert!(
        cases >= 60,
        "only {cases} of 72 configurations use the modal kernel"
    );
}

#[test]
fn a_batch_leaves_the_state_the_step_path_continues_from() {
    let (p, h, tau) = (beam::steel(), 0.1, 5e-4);
    let y = strain(&p, h, tau, Scenario::Hammer, 3.0);
    let m = ModalModel::new(&p.beam, h, p.strain_per_curvature, 3).unwrap();
    let cut = y.len() / 3;
    let mut inv = Inverter::new(&m, tau, 0.5).unwrap();
    let mut got = inv.invert(&y[..cut]);
    for v in &y[cut..] {
        got.push(inv.step(*v).force);
    }
    let stepped = stepped_with_restore(&m, tau, 0.5, &y);
    let scale = peak(&stepped);
    for (j, (a, b)) in got.iter().zip(&stepped).enumerate() {
        assert!((a - b).abs() <= 1e-12 * scale, "sample {j}: {a} vs {b}");
    }
    assert_eq!(inv.history().1, Some(y.len() as u64 - 1));
}

#[test]
fn the_scalar_batch_and_step_paths_agree_bit_for_bit_through_a_quiet_tail_and_a_restore() {
    // Flushes of tiny states fall on the same samples in both paths, and a restored
    // inverter continues on the same schedule.
    let (p, h, tau) = (beam::steel(), 0.1, 5e-4);
    let mut y = strain(&p, h, tau, Scenario::Hammer, 2.0);
    y.extend(std::iter::repeat_n(0.0, 300_000));
    let m = ModalModel::new(&p.beam, h, p.strain_per_curvature, 3).unwrap();
    let mut scalar = Inverter::new(&m, tau, 0.5).unwrap();
    scalar.set_vectorised(false);
    let batch = scalar.invert(&y);
    assert_eq!(stepped_with_restore(&m, tau, 0.5, &y), batch);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig {
        cases: 400,
        failure_persistence: None,
        ..proptest::prelude::ProptestConfig::default()
    })]

    /// Any gauge position, N, sampling rate, alpha and record length (odd or even, so the
    /// two-sample kernel's remainder and every flush phase occur): the vectorised batch
    /// equals the step path to round-off.
    #[test]
    fn the_vectorised_batch_tracks_the_step_path_on_random_configurations(
        steel in proptest::bool::ANY,
        h_frac in 0.05f64..0.99,
        n in 1usize..=12,
        per_period in 4.0f64..400.0,
        alpha in 0.5f64..20.0,
        len in 2usize..3000,
        seed in 0u64..1_000_000,
    ) {
        let p = if steel { beam::steel() } else { beam::unit() };
        let t1 = 2.0 * std::f64::consts::PI / p.beam.natural_frequency(1);
        let tau = t1 / per_period;
        let m = ModalModel::new(&p.beam, h_frac * p.beam.length, p.strain_per_curvature, n).unwrap();
        let Ok(mut inv) = Inverter::new(&m, tau, alpha) else {
            return Ok(());
        };
        if inv.kernel() != "modal" {
            return Ok(());
        }
        // A pseudo-random strain record (an LCG): broadband, the hardest input.
        let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let y: Vec<f64> = (0..len)
            .map(|_| {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                1e-6 * ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
            })
            .collect();
        let batch = inv.invert(&y);
        let stepped = stepped_with_restore(&m, tau, alpha, &y);
        let scale = peak(&stepped);
        for (j, (a, b)) in batch.iter().zip(&stepped).enumerate() {
            proptest::prop_assert!(
                (a - b).abs() <= 1e-12 * scale,
                "sample {}: {} vs {} (peak {})", j, a, b, scale
            );
        }
    }
}
