//! The beam: frequency equation, boundary conditions, orthonormality, stability.

mod common;
use common::{integrate, rel};
use dynfts::beam::{self, Beam, beta_l};

/// beta_k L from mpmath `findroot(cos x cosh x + 1)` at 30 digits.
const REFERENCE_ROOTS: [f64; 5] = [
    1.875_104_068_711_961_2,
    4.694_091_132_974_174,
    7.854_757_438_237_613,
    10.995_540_734_875_467,
    14.137_168_391_046_47,
];

#[test]
fn first_five_roots_match_the_extended_precision_reference() {
    for (k, r) in REFERENCE_ROOTS.iter().enumerate() {
        let x = beta_l(k + 1);
        assert!((x - r).abs() < 1e-9, "k = {}: {x} vs {r}", k + 1);
    }
}

#[test]
fn every_root_to_k_50_solves_the_frequency_equation() {
    for k in 1..=50 {
        let x = beta_l(k);
        // Newton's bound: |x - root| <= |f / f'| for this well-separated simple root.
        let sech = 1.0 / x.cosh();
        let f = x.cos() + sech;
        let df = -x.sin() - sech * x.tanh();
        assert!((f / df).abs() < 1e-13, "k = {k}: residual step {}", f / df);
        // And it is the k-th root: within pi/4 of the asymptote (2k - 1) pi / 2.
        let asym = (2 * k - 1) as f64 * std::f64::consts::FRAC_PI_2;
        assert!(
            (x - asym).abs() < std::f64::consts::FRAC_PI_4,
            "k = {k}: {x} is not the k-th root"
        );
    }
}

#[test]
fn boundary_conditions_hold_relative_to_each_modes_scale() {
    for preset in [beam::unit(), beam::steel()] {
        let b = preset.beam;
        let l = b.length;
        for k in 1..=50 {
            let m = b.mode(k);
            let scale = 1.0 / (b.mass_per_length * l).sqrt();
            let at0 = m.eval(0.0);
            let at_l = m.eval(l);
            assert!(at0[0].abs() < 1e-12 * scale, "k = {k}: Y(0) = {}", at0[0]);
            assert!(
                at0[1].abs() < 1e-12 * scale * m.beta,
                "k = {k}: Y'(0) = {}",
                at0[1]
            );
            let b2 = m.beta * m.beta;
            assert!(
                at_l[2].abs() < 1e-11 * scale * b2,
                "k = {k}: Y''(L) = {}",
                at_l[2]
            );
            assert!(
                at_l[3].abs() < 1e-11 * scale * b2 * m.beta,
                "k = {k}: Y'''(L) = {}",
                at_l[3]
            );
            // The free end moves: |phi(L)| = 2 / sqrt(m L) for every mode.
            assert!(
                rel(at_l[0].abs(), 2.0 * scale) < 1e-12,
                "k = {k}: Y(L) = {}",
                at_l[0]
            );
        }
    }
}

#[test]
fn derivatives_are_consistent_with_finite_differences() {
    let b = beam::unit().beam;
    for k in [1, 3, 8, 20, 40] {
        let m = b.mode(k);
        let eps = 1e-6 / m.beta;
        for x in [0.1, 0.37, 0.5, 0.81, 0.97] {
            let (lo, hi) = (m.eval(x - eps), m.eval(x + eps));
            let mid = m.eval(x);
            for d in 0..3 {
                let fd = (hi[d] - lo[d]) / (2.0 * eps);
                let scale = m.beta.powi(d as i32 + 1) * 2.0;
                assert!(
                    (fd - mid[d + 1]).abs() < 1e-6 * scale,
                    "k = {k}, x = {x}, order {}: {fd} vs {}",
                    d + 1,
                    mid[d + 1]
                );
            }
        }
    }
}

#[test]
fn modes_satisfy_the_beam_equation_in_the_interior() {
    // Y'''' = beta^4 Y: differentiate the analytic third derivative numerically.
    let b = beam::unit().beam;
    for k in [1, 2, 5, 12] {
        let m = b.mode(k);
        let eps = 1e-5 / m.beta;
        for x in [0.2, 0.5, 0.9] {
            let d4 = (m.eval(x + eps)[3] - m.eval(x - eps)[3]) / (2.0 * eps);
            let rhs = m.beta.powi(4) * m.eval(x)[0];
            assert!(
                (d4 - rhs).abs() < 1e-5 * 2.0 * m.beta.powi(4),
                "k = {k}, x = {x}"
            );
        }
    }
}

#[test]
fn modes_are_mass_orthonormal_to_k_20() {
    for preset in [beam::unit(), beam::steel()] {
        let b = preset.beam;
        let modes: Vec<_> = (1..=20).map(|k| b.mode(k)).collect();
        for i in 0..20 {
            for j in i..20 {
                let g = integrate(
                    |x| b.mass_per_length * modes[i].eval(x)[0] * modes[j].eval(x)[0],
                    0.0,
                    b.length,
                    200,
                );
                let expected = if i == j { 1.0 } else { 0.0 };
                assert!(
                    (g - expected).abs() < 1e-9,
                    "{}: <{i},{j}> = {g}",
                    preset.name
                );
            }
        }
    }
}

#[test]
fn stable_form_equals_the_textbook_form_where_that_is_still_accurate() {
    let b = Beam {
        length: 1.0,
        ei: 1.0,
        mass_per_length: 1.0,
        damping: 0.0,
        boundary: Default::default(),
    };
    for k in 1..=4 {
        let m = b.mode(k);
        let big_b = beta_l(k);
        let sigma = (big_b.cosh() + big_b.cos()) / (big_b.sinh() + big_b.sin());
        for x in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let u = m.beta * x;
            let y = u.cosh() - u.cos() - sigma * (u.sinh() - u.sin());
            assert!((m.eval(x)[0] - y).abs() < 1e-10, "k = {k}, x = {x}");
        }
    }
}

#[test]
fn presets_carry_the_seeds_numbers() {
    let s = beam::steel();
    // EI = E w t^3 / 12 and m = rho w t, straight from the strip's dimensions.
    assert!(rel(s.beam.ei, 200e9 * 0.02 * 0.002f64.powi(3) / 12.0) < 1e-12);
    assert!(rel(s.beam.mass_per_length, 7850.0 * 0.02 * 0.002) < 1e-12);
    assert!(rel(s.beam.damping_ratio(1), 0.005) < 1e-12);
    assert_eq!(s.strain_per_curvature, 0.001);
    // omega_1 = (1.8751 / L)^2 sqrt(EI / m).
    let w1 = (REFERENCE_ROOTS[0] / 0.2f64).powi(2) * (s.beam.ei / s.beam.mass_per_length).sqrt();
    assert!(rel(s.beam.natural_frequency(1), w1) < 1e-12);
    let u = beam::unit();
    assert_eq!(
        (
            u.beam.length,
            u.beam.ei,
            u.beam.mass_per_length,
            u.beam.damping
        ),
        (1.0, 1.0, 1.0, 0.001)
    );
    // Structural damping: zeta grows with omega (zeta_k = xi omega_k / EI).
    assert!(rel(u.beam.damping_ratio(3), 0.001 * u.beam.natural_frequency(3)) < 1e-12);
}

#[test]
fn invalid_beams_are_rejected_by_name() {
    let mut b = beam::unit().beam;
    b.ei = -1.0;
    let e = b.validate().unwrap_err().to_string();
    assert!(e.contains("EI") && e.contains("-1"), "{e}");
    b.ei = 1.0;
    b.damping = f64::NAN;
    assert!(b.validate().unwrap_err().to_string().contains("xi = NaN"));
}
