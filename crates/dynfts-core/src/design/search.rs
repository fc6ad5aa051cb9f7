//! The placement search over several gauges' positions (one gauge sweeps h instead:
//! [`super::DesignSetup::sweep`]). It maximises sigma_min over configurations whose whole
//! tolerance box (+/- tolerance L around every gauge) is admissible (minimum phase) and
//! whose gauges are at least `min_spacing` apart. Two gauges: the exhaustive grid, every
//! ordered pair (the gauges may differ in c), boxes checked on the grid. Three or more:
//! coordinate ascent on the grid (each gauge in turn moved to its best grid position
//! with the others held; every accepted move strictly raises sigma_min, so it ends)
//! from several starts (the best pair's grid extended by evenly spread gauges, and
//! deterministic pseudo-random admissible configurations), the box checked at its 3^p
//! corner-and-centre lattice.

use super::{ConfigurationPoint, DesignSetup, parallel};
use crate::error::{Error, Result};

/// The pair grid of a two-gauge search.
#[derive(Clone, Debug)]
pub struct PairGrid {
    /// Grid positions \[m\] (both axes).
    pub positions: Vec<f64>,
    /// sigma_min at (h1 = positions\[i\], h2 = positions\[j\]), row-major i * n + j.
    pub sigma_min: Vec<f64>,
    /// Admissibility there.
    pub admissible: Vec<bool>,
}

/// The result of a placement search.
#[derive(Clone, Debug)]
pub struct Placement {
    /// The best configuration, None when no box fits.
    pub best: Option<ConfigurationPoint>,
    /// The fraction of evaluated configurations (spacing respected) that are admissible.
    pub admissible_fraction: f64,
    /// The fraction whose whole tolerance box is admissible.
    pub box_admissible_fraction: f64,
    /// Configurations evaluated.
    pub evaluated: usize,
    /// The pair grid (two gauges only).
    pub grid: Option<PairGrid>,
}

/// `k / of`, 0 when nothing was counted.
fn fraction(k: usize, of: usize) -> f64 {
    if of > 0 { k as f64 / of as f64 } else { 0.0 }
}

/// Checks the search's fractions of L: tolerance in [0, 0.5), spacing in [0, 1).
fn check_fractions(tolerance: f64, min_spacing: f64) -> Result<()> {
    super::check_tolerance("--tolerance", tolerance)?;
    crate::validate::Bound {
        lo: 0.0,
        hi: 1.0,
        lo_inclusive: true,
        hi_inclusive: false,
    }
    .check("--min-spacing", min_spacing, "(fraction of L)")?;
    Ok(())
}

/// The cells a two-gauge search evaluates, in order, as (i, j) grid indices: with equal
/// factors the upper triangle i <= j (the rest is mirrored: (h2, h1) is (h1, h2) with its
/// outputs swapped, a row permutation of M with the same singular values and zeros), else
/// every cell. Chunks of this list can be evaluated anywhere ([`pair_evaluate`]) and
/// reduced by [`pair_select`] to exactly [`pair_search`]'s result.
pub fn pair_tasks(setup: &DesignSetup, points: usize) -> Vec<(usize, usize)> {
    let n = points;
    let c = &setup.strain_per_curvature;
    if c[0] == c[1] {
        (0..n).flat_map(|i| (i..n).map(move |j| (i, j))).collect()
    } else {
        (0..n * n).map(|c| (c / n, c % n)).collect()
    }
}

fn check_pair(setup: &DesignSetup) -> Result<()> {
    if setup.gauges() != 2 {
        return Err(Error::InvalidParameter {
            name: "gauges".into(),
            value: setup.gauges().to_string(),
            valid: "2 for the pair grid".into(),
        });
    }
    Ok(())
}

/// Evaluates the tasks `range` of [`pair_tasks`] (on the machine's cores), in order.
pub fn pair_evaluate(
    setup: &DesignSetup,
    points: usize,
    range: std::ops::Range<usize>,
) -> Result<Vec<ConfigurationPoint>> {
    check_pair(setup)?;
    let tasks = pair_tasks(setup, points);
    let grid = setup.grid(points);
    let chunk = tasks
        .get(range.clone())
        .ok_or_else(|| Error::InvalidParameter {
            name: "tasks".into(),
            value: format!("{}..{}", range.start, range.end),
            valid: format!("a range within 0..{}", tasks.len()),
        })?;
    parallel(chunk.len(), &|k| {
        let (i, j) = chunk[k];
        setup.evaluate(&[grid[i], grid[j]])
    })
}

/// The two-gauge search on a `points` x `points` grid (module docs).
pub fn pair_search(
    setup: &DesignSetup,
    points: usize,
    tolerance: f64,
    min_spacing: f64,
) -> Result<Placement> {
    check_fractions(tolerance, min_spacing)?;
    check_pair(setup)?;
    let count = pair_tasks(setup, points).len();
    let evaluated = pair_evaluate(setup, points, 0..count)?;
    pair_select(setup, points, tolerance, min_spacing, evaluated)
}

/// The search's result from every task of [`pair_tasks`] evaluated, in order.
pub fn pair_select(
    setup: &DesignSetup,
    points: usize,
    tolerance: f64,
    min_spacing: f64,
    evaluated: Vec<ConfigurationPoint>,
) -> Result<Placement> {
    check_fractions(tolerance, min_spacing)?;
    check_pair(setup)?;
    let tasks = pair_tasks(setup, points);
    if evaluated.len() != tasks.len() {
        return Err(Error::InvalidParameter {
            name: "evaluated configurations".into(),
            value: evaluated.len().to_string(),
            valid: format!("{} (every task of the grid, in order)", tasks.len()),
        });
    }
    let grid = setup.grid(points);
    let n = grid.len();
    let mut filled: Vec<Option<ConfigurationPoint>> = vec![None; n * n];
    for ((i, j), point) in tasks.into_iter().zip(evaluated) {
        if i != j {
            let mut swapped = point.clone();
            swapped.gauges.swap(0, 1);
            filled[j * n + i].get_or_insert(swapped);
        }
        filled[i * n + j] = Some(point);
    }
    let cells: Vec<ConfigurationPoint> = filled
        .into_iter()
        .map(|c| c.expect("every cell filled"))
        .collect();
    let l = setup.beam.length;
    let spaced = |i: usize, j: usize| (grid[i] - grid[j]).abs() >= min_spacing * l - 1e-12 * l;
    let band = tolerance * l;
    // The box's grid cells: every index within the band on both axes, and inside (0, L).
    let reach = |i: usize| -> Option<(usize, usize)> {
        let (lo, hi) = (grid[i] - band, grid[i] + band);
        if lo <= 0.0 || hi >= l {
            return None;
        }
        let a = grid.iter().position(|h| *h >= lo - 1e-12 * l)?;
        let b = grid.iter().rposition(|h| *h <= hi + 1e-12 * l)?;
        Some((a, b))
    };
    let (mut spaced_count, mut admissible_count, mut box_count) = (0usize, 0usize, 0usize);
    let mut best: Option<&ConfigurationPoint> = None;
    for i in 0..n {
        for j in 0..n {
            if i == j || !spaced(i, j) {
                continue;
            }
            spaced_count += 1;
            let cell = &cells[i * n + j];
            if !cell.admissible {
                continue;
            }
            admissible_count += 1;
            let (Some((a1, b1)), Some((a2, b2))) = (reach(i), reach(j)) else {
                continue;
            };
            let fits = (a1..=b1).all(|x| (a2..=b2).all(|y| cells[x * n + y].admissible));
            if fits {
                box_count += 1;
                if best.is_none_or(|b| cell.sigma_min > b.sigma_min) {
                    best = Some(cell);
                }
            }
        }
    }
    Ok(Placement {
        best: best.cloned(),
        admissible_fraction: fraction(admissible_count, spaced_count),
        box_admissible_fraction: fraction(box_count, spaced_count),
        evaluated: n * n,
        grid: Some(PairGrid {
            positions: grid,
            sigma_min: cells.iter().map(|c| c.sigma_min).collect(),
            admissible: cells.iter().map(|c| c.admissible).collect(),
        }),
    })
}

/// Starts of the coordinate search.
pub const STARTS: usize = 6;

/// The starts of the coordinate search (grid indices per gauge): the spread start, then
/// pseudo-random ones from a fixed seed.
pub fn coordinate_starts(setup: &DesignSetup, points: usize) -> Vec<Vec<usize>> {
    let (p, n) = (setup.gauges(), points);
    let mut starts: Vec<Vec<usize>> = vec![(0..p).map(|g| (g + 1) * n / (p + 1)).collect()];
    let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
    while starts.len() < STARTS {
        starts.push(
            (0..p)
                .map(|_| {
                    seed = seed
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    ((seed >> 33) as usize) % n
                })
                .collect(),
        );
    }
    starts
}

/// One start's coordinate ascent: its best configuration whose tolerance box is admissible,
/// and its counts of (evaluated, admissible, box-admissible) configurations.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StartResult {
    /// The best configuration the start reached, if any.
    pub best: Option<ConfigurationPoint>,
    /// Configurations evaluated, admissible, and with an admissible box.
    pub counts: [usize; 3],
}

/// Runs start `start` of [`coordinate_starts`] (module docs).
pub fn coordinate_run(
    setup: &DesignSetup,
    points: usize,
    tolerance: f64,
    min_spacing: f64,
    start: usize,
) -> Result<StartResult> {
    check_fractions(tolerance, min_spacing)?;
    let p = setup.gauges();
    let grid = setup.grid(points);
    let n = grid.len();
    let l = setup.beam.length;
    let band = tolerance * l;
    let starts = coordinate_starts(setup, points);
    let first = starts.get(start).ok_or_else(|| Error::InvalidParameter {
        name: "start".into(),
        value: start.to_string(),
        valid: format!("an index below {}", starts.len()),
    })?;
    let spaced = |idx: &[usize]| {
        idx.iter().enumerate().all(|(a, &i)| {
            idx[a + 1..]
                .iter()
                .all(|&j| (grid[i] - grid[j]).abs() >= min_spacing * l - 1e-12 * l)
        })
    };
    let mut counts = [0usize; 3];
    // The box: every corner-and-centre combination of -band, 0, +band.
    let box_fits = |h: &[f64]| -> Result<bool> {
        if h.iter().any(|x| x - band <= 0.0 || x + band >= l) {
            return Ok(false);
        }
        let mut shifted = h.to_vec();
        for code in 0..3usize.pow(p as u32) {
            let mut c = code;
            for (g, x) in shifted.iter_mut().enumerate() {
                *x = h[g] + band * ((c % 3) as f64 - 1.0);
                c /= 3;
            }
            if code != 3usize.pow(p as u32) / 2 && !setup.admissible(&shifted)? {
                return Ok(false);
            }
        }
        Ok(true)
    };
    let mut value = |idx: &[usize]| -> Result<Option<ConfigurationPoint>> {
        if !spaced(idx) {
            return Ok(None);
        }
        let h: Vec<f64> = idx.iter().map(|&i| grid[i]).collect();
        let point = setup.evaluate(&h)?;
        counts[0] += 1;
        if !point.admissible {
            return Ok(None);
        }
        counts[1] += 1;
        if !box_fits(&h)? {
            return Ok(None);
        }
        counts[2] += 1;
        Ok(Some(point))
    };
    let mut idx = first.clone();
    let mut current = value(&idx)?;
    loop {
        let mut moved = false;
        for g in 0..p {
            for cand in 0..n {
                if cand == idx[g] {
                    continue;
                }
                let mut trial = idx.clone();
                trial[g] = cand;
                if let Some(v) = value(&trial)?
                    && current.as_ref().is_none_or(|c| v.sigma_min > c.sigma_min)
                {
                    idx = trial;
                    current = Some(v);
                    moved = true;
                }
            }
        }
        if !moved {
            return Ok(StartResult {
                best: current,
                counts,
            });
        }
    }
}

/// The search for three or more gauges (module docs); `points` grid positions per gauge.
pub fn coordinate_search(
    setup: &DesignSetup,
    points: usize,
    tolerance: f64,
    min_spacing: f64,
) -> Result<Placement> {
    check_fractions(tolerance, min_spacing)?;
    let results = parallel(STARTS, &|s| {
        coordinate_run(setup, points, tolerance, min_spacing, s)
    })?;
    Ok(coordinate_select(results))
}

/// The search's result from every start's run, in start order.
pub fn coordinate_select(results: Vec<StartResult>) -> Placement {
    let mut counts = [0usize; 3];
    for r in &results {
        for (c, k) in counts.iter_mut().zip(r.counts) {
            *c += k;
        }
    }
    let best = results
        .into_iter()
        .filter_map(|r| r.best)
        .max_by(|a, b| a.sigma_min.total_cmp(&b.sigma_min));
    let [evaluated, admissible, boxed] = counts;
    Placement {
        best,
        admissible_fraction: fraction(admissible, evaluated),
        box_admissible_fraction: fraction(boxed, evaluated),
        evaluated,
        grid: None,
    }
}
