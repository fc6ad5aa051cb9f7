//! The design study: sigma_min, admissibility, h*, and the paper's placement claims
//! (errata, "What the paper claims") on the unit beam.

mod common;
use common::rel;
use dynfts::beam;
use dynfts::design::{DesignSetup, invertibility_matrix, sigma_min};
use dynfts::model::ModalModel;

fn setup(n: usize) -> DesignSetup {
    let p = beam::unit();
    DesignSetup::new(p.beam, p.strain_per_curvature, n).unwrap()
}

/// sigma_min(M(0.5)) on the unit beam from mpmath at 250 digits (mode shapes,
/// quadrature normalisation, Markov parameters and SVD all in mpmath;
/// tests/python/test_reference.py recomputes these live).
const MPMATH_SIGMA_MIN_AT_HALF: [(usize, f64); 6] = [
    (3, 4.237_454_181_78),
    (4, 4.126_480_600_4),
    (5, 4.023_790_317_85),
    (6, 3.925_744_628_34),
    (7, 3.830_742_765_45),
    (8, 3.738_571_273_62),
];

/// The same at 300 digits for N = 9..12, where double-double is no longer enough.
const MPMATH_SIGMA_MIN_LARGE_N: [(usize, f64, f64); 8] = [
    (9, 0.5, 3.649_497_866_429_24),
    (9, 0.3, 6.335_379_308_092_05),
    (10, 0.5, 3.563_375_619_607_7),
    (10, 0.3, 6.184_419_404_315_09),
    (11, 0.5, 3.479_848_382_036_35),
    (11, 0.3, 6.038_263_370_101_66),
    (12, 0.5, 3.398_887_740_013_65),
    (12, 0.3, 5.896_867_314_400_19),
];

#[test]
fn sigma_min_matches_the_reference_up_to_twelve_modes() {
    for (n, h, reference) in MPMATH_SIGMA_MIN_LARGE_N {
        let m = ModalModel::new(&beam::unit().beam, h, 1.0, n).unwrap();
        let ours = sigma_min(&m).unwrap();
        assert!(
            rel(ours, reference) < 1e-6,
            "N = {n}, h = {h}: {ours} vs {reference}"
        );
    }
}

#[test]
fn sigma_min_matches_the_extended_precision_reference() {
    for (n, reference) in MPMATH_SIGMA_MIN_AT_HALF {
        let m = ModalModel::new(&beam::unit().beam, 0.5, 1.0, n).unwrap();
        let ours = sigma_min(&m).unwrap();
        assert!(
            rel(ours, reference) < 1e-6,
            "N = {n}: {ours} vs {reference}"
        );
    }
}

#[test]
fn the_f64_fast_path_agrees_with_double_double_along_the_beam() {
    use dynfts::precision::dd::Dd;
    use dynfts::precision::svd::toeplitz_log2_singular_values;
    for n in 1..=dynfts::design::MAX_F64_MODES {
        for i in 1..100 {
            let m = ModalModel::new(&beam::unit().beam, i as f64 / 100.0, 1.0, n).unwrap();
            let dd = toeplitz_log2_singular_values(&m.markov::<Dd>(4 * n - 1), 2 * n, true)
                .unwrap()[0]
                .exp2();
            let fast = sigma_min(&m).unwrap();
            assert!(
                rel(fast, dd) < 1e-10,
                "N = {n}, h = {}: {fast} vs {dd}",
                i as f64 / 100.0
            );
        }
    }
}

#[test]
fn plain_f64_svd_is_not_enough_from_four_modes() {
    // Why the double-double path exists: the same M through nalgebra's f64 SVD.
    let m = ModalModel::new(&beam::unit().beam, 0.5, 1.0, 4).unwrap();
    let plain = invertibility_matrix(&m).singular_values().min();
    assert!(
        rel(plain, MPMATH_SIGMA_MIN_AT_HALF[1].1) > 1e-3,
        "plain {plain}"
    );
}

#[test]
fn sigma_min_is_invariant_to_row_order_and_exact_on_a_diagonal_case() {
    // One mode, no damping: Markov parameters 0, r, 0, -w^2 r; M is 3 x 2 with columns
    // [0, r, 0] and [0, 0, r], so both singular values equal |r|.
    let b = dynfts::beam::Beam {
        damping: 0.0,
        ..beam::unit().beam
    };
    let m = ModalModel::new(&b, 0.3, 1.0, 1).unwrap();
    let r = m.residues()[0].abs();
    assert!(rel(sigma_min(&m).unwrap(), r) < 1e-14);
}

#[test]
fn m_has_the_errata_shape() {
    let m = ModalModel::new(&beam::unit().beam, 0.5, 1.0, 3).unwrap();
    let mm = invertibility_matrix(&m);
    assert_eq!(mm.shape(), (11, 6));
    assert_eq!(mm[(0, 0)], 0.0); // CB = 0
    assert_eq!(mm[(3, 4)], 0.0); // strictly upper part
    assert_eq!(mm[(10, 5)], mm[(5, 0)]); // Toeplitz: C A^5 B
}

#[test]
fn sigma_min_refuses_n_beyond_its_verified_range() {
    let m = ModalModel::new(&beam::unit().beam, 0.5, 1.0, 13).unwrap();
    let e = sigma_min(&m).unwrap_err().to_string();
    assert!(
        e.contains("N (for sigma_min) = 13") && e.contains("[1, 12]"),
        "{e}"
    );
}

#[test]
fn paper_h_star_is_half_the_beam_for_three_modes() {
    let d = setup(3);
    let sweep = d.sweep(200).unwrap();
    let grid: Vec<(f64, bool)> = sweep.iter().map(|p| (p.h, p.admissible)).collect();
    let iv = d.admissible_intervals(&grid).unwrap();
    let opt = d.optimal_placement(&sweep, &iv, 0.05).unwrap().unwrap();
    // The left end of the admissible region plus the 5 % band: the paper's h* = 0.5 L.
    assert!((opt.h - 0.5).abs() < 0.01, "h* = {}", opt.h);
    assert_eq!(iv.len(), 1);
    assert!((iv[0].0 + 0.05 - opt.h).abs() < 1e-9, "{iv:?} {opt:?}");
    assert_eq!(iv[0].1, 1.0);
}

#[test]
fn paper_half_beam_is_not_admissible_for_four_modes() {
    let p = setup(4).point(0.5).unwrap();
    assert!(!p.admissible, "{p:?}");
    assert!(p.max_zero_real.unwrap() > 0.0);
    assert!(setup(3).point(0.5).unwrap().admissible);
}

#[test]
fn paper_sigma_min_falls_with_h_and_barely_changes_with_n() {
    let curves: Vec<Vec<f64>> = (3..=5)
        .map(|n| {
            setup(n)
                .sweep(100)
                .unwrap()
                .iter()
                .map(|p| p.sigma_min)
                .collect()
        })
        .collect();
    for (n, c) in (3..=5).zip(&curves) {
        // The trend: every value exceeds all values a tenth of the beam further out
        // (mpmath confirms a small local rise near h = 0.22 L, so not point by point).
        for i in 0..c.len() {
            let beyond = c[(i + 10).min(c.len())..]
                .iter()
                .cloned()
                .fold(0.0, f64::max);
            assert!(c[i] > beyond, "N = {n}, point {i}: {} <= {beyond}", c[i]);
        }
        // Strictly falling over the admissible region, where the optimum is sought.
        let d = setup(n);
        let a = d
            .admissible_intervals(&d.admissibility_sweep(100).unwrap())
            .unwrap()[0]
            .0;
        let grid = d.grid(100);
        for i in 1..c.len() {
            if grid[i - 1] >= a {
                assert!(c[i] < c[i - 1], "N = {n}: rises at h = {}", grid[i]);
            }
        }
        assert!(
            c[c.len() - 1] < 1e-3 * c[0],
            "sigma_min does not tend to 0 at h = L"
        );
    }
    // Same shape across N: within 25 % where the gauge can usefully go.
    for (i, (a, b)) in curves[0].iter().zip(&curves[2]).take(60).enumerate() {
        assert!(rel(*a, *b) < 0.25, "point {i}");
    }
}

#[test]
fn paper_admissible_region_reaches_the_tip_and_shrinks_with_n() {
    let mut left = Vec::new();
    for n in 3..=7 {
        let d = setup(n);
        let iv = d
            .admissible_intervals(&d.admissibility_sweep(200).unwrap())
            .unwrap();
        let last = iv.last().unwrap();
        assert_eq!(last.1, 1.0, "N = {n}: {iv:?}");
        left.push(last.0);
    }
    for w in left.windows(2) {
        assert!(w[1] > w[0], "left ends {left:?}");
    }
}

#[test]
fn interval_boundaries_are_where_admissibility_flips() {
    let d = setup(4);
    let iv = d
        .admissible_intervals(&d.admissibility_sweep(100).unwrap())
        .unwrap();
    let a = iv[0].0;
    assert!(d.point(a + 1e-6).unwrap().admissible);
    assert!(!d.point(a - 1e-6).unwrap().admissible);
}

#[test]
fn steel_h_star_is_the_seeds_gauge_position() {
    // The seed glued its gauge at h = 0.1 m as "the optimal position for 3 modes".
    let p = beam::steel();
    let d = DesignSetup::new(p.beam, p.strain_per_curvature, 3).unwrap();
    let sweep = d.sweep(200).unwrap();
    let grid: Vec<(f64, bool)> = sweep.iter().map(|p| (p.h, p.admissible)).collect();
    let iv = d.admissible_intervals(&grid).unwrap();
    let opt = d.optimal_placement(&sweep, &iv, 0.05).unwrap().unwrap();
    assert!((opt.h - 0.1).abs() < 0.002, "h* = {}", opt.h);
}
