//! The design study for several gauges and loads: the block Toeplitz sigma_min, the
//! placement search, and the admissible fractions that two gauges open up.

use dynfts::beam;
use dynfts::design::multi::{MultiSetup, coordinate_search, multi_sigma_min, pair_search};
use dynfts::design::{DesignSetup, sigma_min};
use dynfts::model::Damping;
use dynfts::model::multi::Load;

fn unit_setup(p: usize, loads: &[Load], n: usize) -> MultiSetup {
    let u = beam::unit();
    MultiSetup {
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
            let a = sigma_min(&single.model(h).unwrap()).unwrap();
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
