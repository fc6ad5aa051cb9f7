//! The modal model: statics, transfer function, poles and transmission zeros.

mod common;
use common::rel;
use dynfts::beam::{self, Beam};
use dynfts::model::ModalModel;
use nalgebra::{Complex, DMatrix, DVector};

fn unit(h: f64, n: usize) -> ModalModel {
    let p = beam::unit();
    ModalModel::new(&p.beam, h, p.strain_per_curvature, n).unwrap()
}

#[test]
fn static_gain_converges_to_the_static_curvature() {
    for preset in [beam::unit(), beam::steel()] {
        let l = preset.beam.length;
        for frac in [0.1, 0.3, 0.5, 0.8] {
            let h = frac * l;
            let exact = preset.strain_per_curvature * preset.beam.static_curvature(h, 1.0);
            let errs: Vec<f64> = [1, 2, 4, 8, 16, 32]
                .iter()
                .map(|n| {
                    let m =
                        ModalModel::new(&preset.beam, h, preset.strain_per_curvature, *n).unwrap();
                    rel(m.static_gain(), exact)
                })
                .collect();
            // The modal series of the static curvature converges (slowest near the tip,
            // where the curvature itself goes to zero).
            assert!(errs[5] < 5e-3, "{} h = {h}: errors {errs:?}", preset.name);
            assert!(errs[5] < errs[2] && errs[2] < errs[0], "{errs:?}");
        }
    }
}

#[test]
fn modal_transfer_equals_the_dense_state_space_formula() {
    let m = unit(0.37, 5);
    let (a, b, c) = (m.a(), m.b(), m.c_row());
    let n2 = a.nrows();
    for s in [
        Complex::new(0.3, 2.0),
        Complex::new(-1.0, 40.0),
        Complex::new(5.0, -90.0),
    ] {
        let ac: DMatrix<Complex<f64>> =
            a.map(|v| Complex::new(-v, 0.0)) + DMatrix::identity(n2, n2) * s;
        let bc: DVector<Complex<f64>> = b.map(|v| Complex::new(v, 0.0));
        let x = ac.lu().solve(&bc).unwrap();
        let g: Complex<f64> = c.iter().zip(x.iter()).map(|(ci, xi)| xi * *ci).sum();
        assert!((g - m.transfer(s)).norm() < 1e-12 * g.norm(), "s = {s}");
    }
}

#[test]
fn poles_are_the_eigenvalues_of_a() {
    let m = unit(0.5, 4);
    let mut eig: Vec<Complex<f64>> = m.a().complex_eigenvalues().iter().copied().collect();
    let mut poles = m.poles();
    let key = |z: &Complex<f64>| (z.norm(), z.im);
    eig.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
    poles.sort_by(|x, y| key(x).partial_cmp(&key(y)).unwrap());
    for (e, p) in eig.iter().zip(&poles) {
        assert!((e - p).norm() < 1e-9 * p.norm(), "{e} vs {p}");
    }
}

#[test]
fn relative_degree_is_two_and_cb_vanishes() {
    let m = unit(0.42, 3);
    assert_eq!(m.relative_degree(), 2);
    let (a, b, c) = (m.a(), m.b(), m.c_row());
    assert_eq!(c.dot(&b), 0.0);
    assert!(c.dot(&(&a * &b)).abs() > 0.0);
}

/// Every reported zero is a true zero (|G(z)| vanishes against its own modal terms),
/// and there are exactly 2N - r of them: none spurious, none missing.
fn check_zeros(m: &ModalModel) {
    let z = m.zeros().unwrap();
    assert_eq!(z.len(), 2 * m.modes() - m.relative_degree(), "h = {}", m.h);
    for zi in &z {
        let r = m.relative_transfer_magnitude(*zi);
        assert!(
            r < 1e-7,
            "h = {}, N = {}: G({zi}) is not ~0 (relative {r:e})",
            m.h,
            m.modes()
        );
    }
    // Real polynomials have conjugate-symmetric roots.
    for zi in &z {
        assert!(
            z.iter()
                .any(|w| (w - zi.conj()).norm() <= 1e-8 * zi.norm().max(1.0))
        );
    }
}

#[test]
fn zeros_are_all_true_zeros_along_the_beam() {
    for n in 1..=8 {
        for i in 1..40 {
            check_zeros(&unit(i as f64 / 40.0, n));
        }
    }
}

#[test]
fn zeros_stay_true_with_heavy_damping_and_on_the_steel_beam() {
    // The errata: spurious infinite zeros flip the test at random, worse with damping.
    let heavy = Beam {
        damping: 0.05,
        ..beam::unit().beam
    };
    for n in [3, 4, 6] {
        for i in 1..40 {
            check_zeros(&ModalModel::new(&heavy, i as f64 / 40.0, 1.0, n).unwrap());
        }
    }
    let s = beam::steel();
    for i in 1..40 {
        check_zeros(
            &ModalModel::new(&s.beam, 0.2 * i as f64 / 40.0, s.strain_per_curvature, 3).unwrap(),
        );
    }
}

#[test]
fn zeros_do_not_depend_on_units() {
    // Scaling L, EI and m rescales omega; the zeros scale with the same factor.
    let base = unit(0.6, 4);
    // omega scales by f = sqrt(EI/m) / L^2; zeta = xi omega / EI stays if xi = 0.003 / f.
    let f = (3.0f64 / 5.0).sqrt() / 4.0;
    let scaled_beam = Beam {
        length: 2.0,
        ei: 3.0,
        mass_per_length: 5.0,
        damping: 0.001 * 3.0 / f,
        boundary: Default::default(),
    };
    let m2 = ModalModel::new(&scaled_beam, 1.2, 1.0, 4).unwrap();
    let (z1, z2) = (base.zeros().unwrap(), m2.zeros().unwrap());
    for (a, b) in z1.iter().zip(&z2) {
        assert!((a * f - b).norm() < 1e-8 * b.norm(), "{a} * {f} vs {b}");
    }
}

#[test]
fn bad_model_parameters_name_themselves() {
    let p = beam::unit();
    let e = ModalModel::new(&p.beam, 1.5, 1.0, 3)
        .unwrap_err()
        .to_string();
    assert!(e.contains("h = 1.5") && e.contains("(0, 1)"), "{e}");
    let e = ModalModel::new(&p.beam, 0.5, 1.0, 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("N = 0"), "{e}");
}
