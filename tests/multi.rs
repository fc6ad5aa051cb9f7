//! Several gauges and loads: the p x m model, its invariant zeros and the quasi-static
//! solve, against identities and the single-gauge model.

use dynfts::beam;
use dynfts::model::multi::{Gauge, Load, MultiModel};
use dynfts::model::zeros::rosenbrock_deficiency;
use dynfts::model::{Damping, ModalModel};
use nalgebra::DMatrix;

fn unit(hs: &[f64], loads: &[Load], n: usize) -> MultiModel {
    let u = beam::unit();
    let gauges: Vec<Gauge> = hs
        .iter()
        .map(|h| Gauge {
            position: *h,
            strain_per_curvature: u.strain_per_curvature,
        })
        .collect();
    MultiModel::new(&u.beam, &gauges, loads, n, &Damping::Structural).unwrap()
}

#[test]
fn one_gauge_and_the_force_is_the_single_gauge_model() {
    let u = beam::unit();
    for n in 1..=8 {
        for h in [0.1, 0.3, 0.5, 0.75, 0.9] {
            let multi = unit(&[h], &[Load::Force], n);
            let siso = ModalModel::new(&u.beam, h, u.strain_per_curvature, n).unwrap();
            let (zm, zs) = (multi.zeros().unwrap(), siso.zeros().unwrap());
            assert_eq!(zm.len(), zs.len(), "N = {n}, h = {h}");
            for (a, b) in zm.iter().zip(&zs) {
                assert!(
                    (a - b).norm() <= 1e-6 * b.norm().max(1.0),
                    "N = {n}, h = {h}: {a} vs {b}"
                );
            }
            assert_eq!(
                multi.is_minimum_phase().unwrap(),
                siso.is_minimum_phase().unwrap()
            );
        }
    }
}

#[test]
fn every_reported_zero_makes_the_rosenbrock_matrix_rank_deficient() {
    for (hs, loads) in [
        (vec![0.3], vec![Load::Force]),
        (vec![0.3, 0.6], vec![Load::Force, Load::Moment]),
        (vec![0.2, 0.7], vec![Load::Force, Load::Moment]),
        (vec![0.4], vec![Load::Moment]),
    ] {
        for n in 2..=6 {
            let m = unit(&hs, &loads, n);
            let zeros = m.zeros().unwrap();
            for z in &zeros {
                let d = rosenbrock_deficiency(&m, *z);
                assert!(d < 1e-8, "{hs:?} {loads:?} N = {n}: zero {z} gives {d}");
            }
            // And a point that is not a zero gives a full-rank matrix.
            let probe = nalgebra::Complex::new(-0.37, 1.3) * m.omega[0];
            assert!(rosenbrock_deficiency(&m, probe) > 1e-6);
        }
    }
}

#[test]
fn two_gauges_for_one_force_have_no_finite_zeros() {
    // The example: N = 6 on the unit beam, a gauge at 0.3 L or 0.6 L alone is
    // not minimum phase, the pair is (it has no finite zeros at all).
    for h in [0.3, 0.6] {
        assert!(
            !unit(&[h], &[Load::Force], 6).is_minimum_phase().unwrap(),
            "h = {h}"
        );
    }
    let pair = unit(&[0.3, 0.6], &[Load::Force], 6);
    assert!(pair.zeros().unwrap().is_empty());
    assert!(pair.is_minimum_phase().unwrap());
}

#[test]
fn the_static_gain_is_the_beams_and_the_quasi_static_solve_inverts_it() {
    let s = beam::steel();
    let gauges = [
        Gauge {
            position: 0.04,
            strain_per_curvature: 1e-3,
        },
        Gauge {
            position: 0.15,
            strain_per_curvature: -1e-3,
        },
    ];
    let m = MultiModel::new(
        &s.beam,
        &gauges,
        &[Load::Force, Load::Moment],
        50,
        &Damping::Structural,
    )
    .unwrap();
    // The modal sum converges to the exact static strain c (F (L - h) + T) / EI: fast
    // for the force, slowly for the moment (its uniform curvature meets phi_k''(L) = 0 at
    // the tip, so the series converges like N^-0.7 here), which is why the estimators add the
    // truncated modes' static strain.
    let err = |n: usize| {
        let m = MultiModel::new(
            &s.beam,
            &gauges,
            &[Load::Force, Load::Moment],
            n,
            &Damping::Structural,
        )
        .unwrap();
        let (modal, exact) = (m.static_gain(), m.full_static_gain());
        DMatrix::from_fn(2, 2, |i, j| (modal[(i, j)] / exact[(i, j)] - 1.0).abs())
    };
    let (e12, e50) = (err(12), err(50));
    for i in 0..2 {
        assert!(e50[(i, 0)] < 1e-3, "force at gauge {i}: {}", e50[(i, 0)]);
        assert!(
            e50[(i, 1)] < 0.02 && e50[(i, 1)] < 0.45 * e12[(i, 1)],
            "moment at gauge {i}: {e12} -> {e50}"
        );
    }
    let exact = m.full_static_gain();
    assert!((exact[(0, 0)] - 1e-3 * 0.16 / s.beam.ei).abs() < 1e-18);
    assert!((exact[(1, 1)] + 1e-3 / s.beam.ei).abs() < 1e-18);
    let solve = m.quasi_static_solver().unwrap();
    let u = nalgebra::DVector::from_vec(vec![3.0, -0.2]);
    let back = &solve * m.static_strain(&u);
    assert!((back - u).norm() < 1e-12);
    // Force and moment from two gauges at one position cannot be told apart.
    let same = [
        gauges[0],
        Gauge {
            position: 0.04,
            strain_per_curvature: 2e-3,
        },
    ];
    let bad = MultiModel::new(
        &s.beam,
        &same,
        &[Load::Force, Load::Moment],
        3,
        &Damping::Structural,
    )
    .unwrap();
    let e = bad.quasi_static_solver().unwrap_err().to_string();
    assert!(
        e.contains("rank-deficient") && e.contains("different positions"),
        "{e}"
    );
}
