//! The design study for several gauges and loads: the block Toeplitz sigma_min, the
//! placement search, and the admissible fractions that two gauges open up.

use dynfts::beam;
use dynfts::design::search::{coordinate_search, pair_search};
use dynfts::design::{DesignSetup, multi_sigma_min, sigma_min};
use dynfts::model::Damping;
use dynfts::model::multi::Load;

fn unit_setup(p: usize, loads: &[Load], n: usize) -> DesignSetup {
    let u = beam::unit();
    DesignSetup {
        beam: u.beam,
        damping: Damping::Structural,
        strain_per_curvature: vec![u.strain_per_curvature; p],
        loads: loads.to_vec(),
        modes: n,
    }
}

#[test]
fn one_gauge_and_the_force_give_the_seeds_sigma_min_exactly() {
    let u = beam::unit();
    for n in 1..=10 {
        let single = DesignSetup::new(u.beam, u.strain_per_curvature, n).unwrap();
        let multi = unit_setup(1, &[Load::Force], n);
        for h in [0.2, 0.5, 0.8] {
            let a = sigma_min(&single.channel(h).unwrap().unwrap()).unwrap();
            let b = multi_sigma_min(&multi.model(&[h]).unwrap()).unwrap();
            assert_eq!(a, b, "N = {n}, h = {h}");
        }
    }
}

#[test]
fn the_pair_search_returns_the_best_configuration_whose_box_is_admissible() {
    let setup = unit_setup(2, &[Load::Force, Load::Moment], 3);
    let (points, tol, spacing) = (40, 0.05, 0.02);
    let found = pair_search(&setup, points, tol, spacing).unwrap();
    let grid = found.grid.as_ref().unwrap();
    let n = grid.positions.len();
    let l = setup.beam.length;
    // Brute force over the same grid: box cells within tol L on both axes, inside (0, L).
    let mut best: Option<(f64, usize, usize)> = None;
    let mut admissible = 0;
    let mut spaced = 0;
    for i in 0..n {
        for j in 0..n {
            let (hi, hj) = (grid.positions[i], grid.positions[j]);
            if i == j || (hi - hj).abs() < spacing * l - 1e-12 {
                continue;
            }
            spaced += 1;
            admissible += grid.admissible[i * n + j] as usize;
            let inside = |h: f64| h - tol * l > 0.0 && h + tol * l < l;
            if !inside(hi) || !inside(hj) {
                continue;
            }
            let near = |a: f64, b: f64| (a - b).abs() <= tol * l + 1e-12;
            let fits = (0..n).all(|x| {
                (0..n).all(|y| {
                    !(near(grid.positions[x], hi) && near(grid.positions[y], hj))
                        || grid.admissible[x * n + y]
                })
            });
            let s = grid.sigma_min[i * n + j];
            if fits && best.is_none_or(|b| s > b.0) {
                best = Some((s, i, j));
            }
        }
    }
    let (s, i, j) = best.unwrap();
    let b = found.best.unwrap();
    assert_eq!(b.sigma_min, s);
    assert_eq!(
        (b.gauges[0].position, b.gauges[1].position),
        (grid.positions[i], grid.positions[j])
    );
    assert!((found.admissible_fraction - admissible as f64 / spaced as f64).abs() < 1e-12);
    // The mirrored half equals a direct evaluation with the gauges swapped, to the
    // method's accuracy (a row permutation changes the Jacobi rotations' rounding).
    let direct = setup
        .evaluate(&[grid.positions[j], grid.positions[i]])
        .unwrap();
    assert!((direct.sigma_min / grid.sigma_min[j * n + i] - 1.0).abs() < 1e-7);
    assert_eq!(direct.admissible, grid.admissible[j * n + i]);
}

#[test]
fn two_gauges_for_one_force_are_admissible_where_one_gauge_is_not() {
    // The admissible fraction of single positions falls with N; of pairs it stays 1
    // (a tall system generically has no finite zeros), for N = 3..8.
    for n in 3..=8 {
        let u = beam::unit();
        let single = DesignSetup::new(u.beam, u.strain_per_curvature, n).unwrap();
        let sweep = single.admissibility_sweep(200).unwrap();
        let single_fraction = sweep.iter().filter(|(_, a)| *a).count() as f64 / sweep.len() as f64;
        let pairs = pair_search(&unit_setup(2, &[Load::Force], n), 30, 0.0, 0.02).unwrap();
        println!(
            "N = {n}: single {single_fraction:.3}, pairs {:.3}",
            pairs.admissible_fraction
        );
        assert!(single_fraction < 0.6, "N = {n}: {single_fraction}");
        assert_eq!(pairs.admissible_fraction, 1.0, "N = {n}");
    }
}

#[test]
fn the_coordinate_search_for_three_gauges_beats_every_start_it_had() {
    let setup = unit_setup(3, &[Load::Force, Load::Moment], 3);
    let found = coordinate_search(&setup, 24, 0.03, 0.05).unwrap();
    let best = found.best.unwrap();
    assert!(best.admissible);
    // No single-gauge move on the grid improves it (a coordinate-wise optimum).
    let grid = setup.grid(24);
    let h: Vec<f64> = best.gauges.iter().map(|g| g.position).collect();
    for g in 0..3 {
        for x in &grid {
            let mut t = h.clone();
            t[g] = *x;
            let spaced =
                (0..3).all(|a| (0..3).all(|b| a == b || (t[a] - t[b]).abs() >= 0.05 - 1e-12));
            if !spaced {
                continue;
            }
            let p = setup.evaluate(&t).unwrap();
            if p.admissible && p.sigma_min > best.sigma_min * (1.0 + 1e-12) {
                // Only a configuration whose box is not admissible may beat it.
                let band = 0.03;
                let boxed = t.iter().all(|x| x - band > 0.0 && x + band < 1.0)
                    && (0..27).all(|code: usize| {
                        let mut c = code;
                        let s: Vec<f64> = t
                            .iter()
                            .map(|x| {
                                let v = x + band * ((c % 3) as f64 - 1.0);
                                c /= 3;
                                v
                            })
                            .collect();
                        setup.evaluate(&s).unwrap().admissible
                    });
                assert!(!boxed, "{t:?} beats {h:?}");
            }
        }
    }
}

#[test]
fn one_gauge_with_the_moment_sweeps_h_with_the_scalar_zeros_and_the_pair_search_optimum() {
    // The sweep of one gauge under the moment runs the invariant zeros of the general
    // model; the moment's single channel, a SISO modal model, has its zeros from the
    // scalar algorithm (model::ModalModel::zeros). They agree, the admissible interval's
    // end is where the scalar zeros cross, and h* is the one-gauge coordinate ascent's
    // best to a grid step.
    let steel = beam::steel();
    let c = steel.strain_per_curvature;
    for n in [2, 3, 4] {
        let setup =
            DesignSetup::gauges_and_loads(steel.beam, vec![c], vec![Load::Moment], n).unwrap();
        assert!(setup.channel(0.1).unwrap().is_none());
        let sweep = setup.sweep(120).unwrap();
        let scalar = |h: f64| setup.model(&[h]).unwrap().channel(0, 0);
        for p in &sweep {
            let z = scalar(p.h).max_zero_real().unwrap();
            match (p.max_zero_real, z) {
                (Some(a), Some(b)) => {
                    assert!(
                        (a - b).abs() <= 1e-6 * b.abs().max(1.0),
                        "N = {n}, h = {}: {a} vs {b}",
                        p.h
                    )
                }
                (a, b) => assert_eq!(a.is_some(), b.is_some(), "N = {n}, h = {}", p.h),
            }
        }
        let grid: Vec<(f64, bool)> = sweep.iter().map(|p| (p.h, p.admissible)).collect();
        let intervals = setup.admissible_intervals(&grid).unwrap();
        assert!(!intervals.is_empty(), "N = {n}");
        // The end is where a zero passes through infinity (the first Markov parameter
        // changes sign). Within 1e-5 L of it the pencil of the invariant zeros takes the
        // zero, beyond 3e5 rad/s, for an infinite one while the scalar algorithm still
        // finds it: the two ends agree to 1e-4 L.
        let l = steel.beam.length;
        for (a, b) in &intervals {
            for (end, inside) in [(*a, 1.0), (*b, -1.0)] {
                if end > 0.0 && end < l {
                    assert!(
                        scalar(end + inside * 1e-4 * l).is_minimum_phase().unwrap(),
                        "N = {n}"
                    );
                    assert!(
                        !scalar(end - inside * 1e-4 * l).is_minimum_phase().unwrap(),
                        "N = {n}"
                    );
                }
            }
        }
        let best = setup
            .optimal_placement(&sweep, &intervals, 0.05)
            .unwrap()
            .unwrap();
        let ascent = coordinate_search(&setup, 120, 0.05, 0.02)
            .unwrap()
            .best
            .unwrap();
        let step = l / 121.0;
        assert!(
            (best.h - ascent.gauges[0].position).abs() <= step + 1e-12,
            "N = {n}: sweep h* {} vs coordinate ascent {}",
            best.h,
            ascent.gauges[0].position
        );
    }
}
