//! Eq. (12): exact reproduction, exact recovery of its own scheme, order of accuracy,
//! static start, cached alpha, and the paper's simulation claims.

mod common;
use dynfts::beam;
use dynfts::estimate::theta::theta_scheme_strain;
use dynfts::estimate::theta::{Inverter, implicit_system, quasi_static_force};
use dynfts::model::ModalModel;
use dynfts::model::sampled::{Hold, Plant};
use dynfts::rig::{Scenario, metrics};
use nalgebra::DVector;

fn unit(h: f64, n: usize) -> ModalModel {
    ModalModel::new(&beam::unit().beam, h, 1.0, n).unwrap()
}

fn scenario(s: Scenario, dt: f64, periods: f64) -> Vec<f64> {
    let t1 = 2.0 * std::f64::consts::PI / beam::unit().beam.natural_frequency(1);
    let n = (periods * t1 / dt) as usize;
    (0..n).map(|j| s.force(j as f64 * dt, t1, 1.0)).collect()
}

/// Eq. (12) solved as printed, one dense linear solve per step.
fn dense_reference(m: &ModalModel, tau: f64, alphas: &[f64], y: &[f64]) -> Vec<f64> {
    let (e, f, g) = implicit_system(m);
    let n = m.modes();
    let mut w = DVector::zeros(2 * n + 1);
    let f0 = y[0] / m.static_gain();
    for k in 0..n {
        w[k] = m.input_gain[k] * f0 / (m.omega[k] * m.omega[k]);
    }
    w[2 * n] = f0;
    let mut out = vec![f0];
    for j in 0..y.len() - 1 {
        let theta = 0.5 + alphas[j];
        let lhs = &e - &f * (tau * theta);
        let rhs = (&e + &f * (tau * (1.0 - theta))) * &w
            + &g * (tau * (theta * (y[j + 1] - y[j]) + y[j]));
        w = lhs.lu().solve(&rhs).unwrap();
        out.push(w[2 * n]);
    }
    out
}

#[test]
fn one_step_map_reproduces_the_dense_solve_of_eq_12() {
    let m = unit(0.5, 3);
    let tau = 1e-3;
    let y = Plant::new(&unit(0.5, 4), tau, Hold::First)
        .unwrap()
        .simulate(&scenario(Scenario::F1, tau, 2.0));
    // alpha changes every step among four values: exercises the factorisation cache.
    let alphas: Vec<f64> = (0..y.len()).map(|j| [0.5, 0.7, 2.0, 1.0][j % 4]).collect();
    let reference = dense_reference(&m, tau, &alphas, &y);
    let mut inv = Inverter::new(&m, tau, 0.5).unwrap();
    let mut ours = vec![inv.start(y[0]).force];
    for j in 1..y.len() {
        inv.set_alpha(alphas[j - 1]).unwrap();
        ours.push(inv.step(y[j]).force);
    }
    let scale = reference.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    for (j, (a, b)) in ours.iter().zip(&reference).enumerate() {
        assert!((a - b).abs() < 1e-10 * scale, "sample {j}: {a} vs {b}");
    }
}

#[test]
fn its_own_scheme_is_inverted_exactly() {
    for alpha in [0.5, 1.0, 3.0] {
        for (h, n) in [(0.5, 3), (0.8, 5)] {
            let m = unit(h, n);
            let tau = 2e-3;
            let force = scenario(Scenario::F1, tau, 2.0);
            let y = theta_scheme_strain(&m, tau, alpha, &force);
            let est = Inverter::new(&m, tau, alpha).unwrap().invert(&y);
            let err = metrics(&force, &est, 0);
            assert!(
                err.rel_rms < 1e-9 && err.peak_error < 1e-9,
                "alpha {alpha}: {err:?}"
            );
        }
    }
}

#[test]
fn error_falls_at_first_order_against_the_exact_plant() {
    // Same model in plant and inverse, a smooth force: only the scheme's error remains.
    let m = unit(0.6, 3);
    let t_end = 3.0;
    let smooth = |t: f64| (std::f64::consts::PI * t / t_end).sin().powi(2);
    for alpha in [0.5, 1.0] {
        let errs: Vec<f64> = [4e-3, 2e-3, 1e-3, 5e-4]
            .iter()
            .map(|tau| {
                let n = (t_end / tau) as usize + 1;
                let f: Vec<f64> = (0..n).map(|j| smooth(j as f64 * tau)).collect();
                let y = Plant::new(&m, *tau, Hold::First).unwrap().simulate(&f);
                metrics(&f, &Inverter::new(&m, *tau, alpha).unwrap().invert(&y), 0).rel_rms
            })
            .collect();
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(
                (0.85..1.15).contains(&order),
                "alpha {alpha}: errors {errs:?}"
            );
        }
    }
}

#[test]
fn a_preloaded_gauge_gives_no_startup_transient() {
    let m = unit(0.5, 3);
    let y0 = 0.37;
    let mut inv = Inverter::new(&m, 1e-3, 0.5).unwrap();
    let first = inv.start(y0);
    assert_eq!(first.sample, 0);
    let mut worst = 0.0f64;
    for j in 1..100_000 {
        let e = inv.step(y0);
        assert_eq!(e.sample, j);
        worst = worst.max((e.force - first.force).abs() / first.force.abs());
    }
    // Round-off of the one-step map only: no transient, no drift.
    assert!(worst < 1e-10, "worst relative deviation {worst:e}");
    assert!((first.force - y0 / m.static_gain()).abs() < 1e-15);
}

#[test]
fn quasi_static_inverts_the_exact_static_strain() {
    let p = beam::steel();
    let m = ModalModel::new(&p.beam, 0.07, p.strain_per_curvature, 3).unwrap();
    let strain = p.strain_per_curvature * p.beam.static_curvature(0.07, 2.5);
    assert!((quasi_static_force(&m, strain) - 2.5).abs() < 1e-12);
}

#[test]
fn invalid_inverter_settings_name_the_parameter() {
    let m = unit(0.5, 3);
    let e = Inverter::new(&m, 1e-3, 0.4).unwrap_err().to_string();
    assert!(e.contains("alpha = 0.4") && e.contains("[0.5, inf)"), "{e}");
    let e = Inverter::new(&m, -1.0, 0.5).unwrap_err().to_string();
    assert!(e.contains("tau = -1"), "{e}");
    let e = Inverter::new(&unit(0.5, 21), 1e-3, 0.5)
        .unwrap_err()
        .to_string();
    assert!(e.contains("N = 21") && e.contains("[1, 20]"), "{e}");
    let mut inv = Inverter::new(&m, 1e-3, 0.5).unwrap();
    assert!(inv.set_alpha(f64::NAN).is_err());
    assert_eq!(
        inv.alpha(),
        0.5,
        "a rejected alpha leaves the old one in force"
    );
}

#[test]
fn paper_f1_dynamic_estimate_beats_quasi_static_threefold() {
    // Section 5: 4-mode plant, 3-mode inverse, h = 0.5, alpha = 1/2.
    let tau = 1e-3;
    let f = scenario(Scenario::F1, tau, 4.0);
    let y = Plant::new(&unit(0.5, 4), tau, Hold::First)
        .unwrap()
        .simulate(&f);
    let inverse = unit(0.5, 3);
    let dynamic = metrics(
        &f,
        &Inverter::new(&inverse, tau, 0.5).unwrap().invert(&y),
        0,
    );
    let qs: Vec<f64> = y.iter().map(|s| quasi_static_force(&inverse, *s)).collect();
    let quasi = metrics(&f, &qs, 0);
    assert!(
        dynamic.rel_rms < quasi.rel_rms / 3.0,
        "{dynamic:?} vs {quasi:?}"
    );
}

#[test]
fn paper_f2_larger_alpha_reduces_the_spike_at_the_jump() {
    let tau = 1e-3;
    let f = scenario(Scenario::F2, tau, 4.0);
    let y = Plant::new(&unit(0.5, 4), tau, Hold::First)
        .unwrap()
        .simulate(&f);
    let inverse = unit(0.5, 3);
    let peaks: Vec<f64> = [0.5, 2.0, 5.0]
        .iter()
        .map(|a| metrics(&f, &Inverter::new(&inverse, tau, *a).unwrap().invert(&y), 0).peak_error)
        .collect();
    assert!(
        peaks[0] > 1.0,
        "alpha = 1/2 shows a spike larger than the jump: {peaks:?}"
    );
    assert!(peaks[1] < peaks[0] && peaks[2] < peaks[1], "{peaks:?}");
}

#[test]
fn a_non_finite_estimate_leaves_the_inverter_as_it_was() {
    // Modal and dense kernels alike: an overflowing sample gives a non-finite estimate
    // and changes nothing, so the next finite sample continues as if it never came.
    let p = dynfts::beam::steel();
    let model = dynfts::model::ModalModel::new(&p.beam, 0.1, p.strain_per_curvature, 3).unwrap();
    for alpha in [0.5, 2.0] {
        let mut a = dynfts::estimate::theta::Inverter::new(&model, 0.0005, alpha).unwrap();
        let mut b = a.clone();
        let ys: Vec<f64> = (0..300).map(|j| 1e-5 * (0.07 * j as f64).sin()).collect();
        for y in &ys[..150] {
            a.step(*y);
            b.step(*y);
        }
        let (state, history) = (a.state().to_vec(), a.history());
        for bad in [1e308, -1e308, f64::MAX] {
            let e = a.step(bad);
            assert!(!e.force.is_finite(), "{bad} gave {}", e.force);
            assert_eq!(a.state(), &state[..]);
            assert_eq!(a.history(), history);
        }
        for y in &ys[150..] {
            assert_eq!(a.step(*y), b.step(*y));
        }
    }
}
