//! `dynfts design` with several gauges or the moment: `--evaluate` for one configuration,
//! else the placement search (the pair grid for two gauges, coordinate ascent for more).

use super::write_text;
use crate::app::config::SensorConfig;
use crate::design::multi::{
    MultiPoint, MultiSetup, Placement, STARTS, StartResult, coordinate_run, coordinate_search,
    coordinate_select, pair_evaluate, pair_search, pair_select, pair_tasks,
};
use crate::error::{Error, Result};
use crate::io::plot;

/// The design flags the multivariable study reads.
pub struct MultiArgs<'a> {
    pub evaluate: bool,
    pub json: bool,
    pub points: usize,
    pub min_spacing: f64,
    pub plot: Option<&'a std::path::Path>,
    pub pieces: Pieces,
}

/// The pair search in pieces (hidden flags, for the distributed search).
#[derive(Default)]
pub struct Pieces {
    pub tasks: bool,
    pub evaluate_tasks: Option<String>,
    pub from_tasks: Option<std::path::PathBuf>,
}

/// Runs a piece of the pair search; None when no piece was asked for.
fn piece(a: &MultiArgs, setup: &MultiSetup, tolerance: f64) -> Result<Option<Placement>> {
    let pieces = &a.pieces;
    if !(pieces.tasks || pieces.evaluate_tasks.is_some() || pieces.from_tasks.is_some()) {
        return Ok(None);
    }
    let pair = setup.gauges() == 2;
    if pieces.tasks {
        // The pair grid's configurations, or the coordinate ascent's starts.
        let n = if pair {
            pair_tasks(setup, a.points).len()
        } else {
            STARTS
        };
        outln!("{}", serde_json::json!({ "tasks": n }));
        return Ok(None);
    }
    if let Some(range) = &pieces.evaluate_tasks {
        let bad = || Error::InvalidParameter {
            name: "--evaluate-tasks".into(),
            value: range.clone(),
            valid: "FROM:TO, task indices with FROM <= TO".into(),
        };
        let (from, to) = range.split_once(':').ok_or_else(bad)?;
        let (from, to): (usize, usize) = (
            from.trim().parse().map_err(|_| bad())?,
            to.trim().parse().map_err(|_| bad())?,
        );
        if from > to {
            return Err(bad());
        }
        if pair {
            let points = pair_evaluate(setup, a.points, from..to)?;
            outln!("{}", serde_json::to_string(&points).expect("finite"));
        } else {
            if to > STARTS {
                return Err(bad());
            }
            let runs = (from..to)
                .map(|s| coordinate_run(setup, a.points, tolerance, a.min_spacing, s))
                .collect::<Result<Vec<_>>>()?;
            outln!("{}", serde_json::to_string(&runs).expect("finite"));
        }
        return Ok(None);
    }
    let path = pieces.from_tasks.as_ref().expect("one of the three");
    let text =
        std::fs::read_to_string(path).map_err(|e| Error::Io(format!("{}: {e}", path.display())))?;
    let data = |e: serde_json::Error| Error::Data {
        source: path.display().to_string(),
        line: e.line(),
        message: format!("not the evaluated tasks of this search: {e}"),
    };
    if !pair {
        let runs: Vec<StartResult> = serde_json::from_str(&text).map_err(data)?;
        if runs.len() != STARTS {
            return Err(Error::InvalidParameter {
                name: "--from-tasks".into(),
                value: format!("{} starts", runs.len()),
                valid: format!("{STARTS} (every start, in order)"),
            });
        }
        return Ok(Some(coordinate_select(runs)));
    }
    let evaluated: Vec<MultiPoint> = serde_json::from_str(&text).map_err(data)?;
    Ok(Some(pair_select(
        setup,
        a.points,
        tolerance,
        a.min_spacing,
        evaluated,
    )?))
}

fn loads_json(s: &SensorConfig) -> Vec<&'static str> {
    s.loads.iter().map(|l| l.name()).collect()
}

fn point_json(s: &SensorConfig, p: &MultiPoint) -> serde_json::Value {
    serde_json::json!({
        "modes": s.modes,
        "loads": loads_json(s),
        "gauges": p.gauges.iter().map(|g| serde_json::json!({
            "position": g.position,
            "strain_per_curvature": g.strain_per_curvature,
        })).collect::<Vec<_>>(),
        "sigma_min": p.sigma_min,
        "max_zero_real": p.max_zero_real,
        "zeros": p.zeros,
        "admissible": p.admissible,
    })
}

fn print_point(p: &MultiPoint) {
    for (i, g) in p.gauges.iter().enumerate() {
        outln!(
            "  gauge {}: h = {:.6} m, c = {:e} m",
            i + 1,
            g.position,
            g.strain_per_curvature
        );
    }
    outln!("  sigma_min = {:.9e}", p.sigma_min);
    match p.max_zero_real {
        Some(r) => outln!(
            "  {} invariant zeros, max Re(z) = {r:.6e} rad/s: {}",
            p.zeros.len(),
            if p.admissible {
                "minimum phase"
            } else {
                "not minimum phase"
            }
        ),
        None if p.admissible => outln!("  no finite invariant zeros: minimum phase"),
        None => outln!("  the gauges cannot tell the loads apart: not invertible"),
    }
}

/// Runs the multivariable design study for the checked setup `s`.
pub fn run(a: &MultiArgs, s: &SensorConfig, tolerance: f64) -> Result<()> {
    let (p, m) = (s.gauges.len(), s.loads.len());
    if p < m {
        return Err(Error::Refused(format!(
            "{m} loads need at least {m} gauges, and --gauge-position gives {p}; add gauge \
             positions (h1,h2,...)"
        )));
    }
    let setup = MultiSetup {
        beam: s.beam,
        damping: s.damping.clone(),
        strain_per_curvature: s.gauges.iter().map(|g| g.strain_per_curvature).collect(),
        loads: s.loads.clone(),
        modes: s.modes,
    };
    if a.evaluate {
        let positions: Vec<f64> = s.gauges.iter().map(|g| g.position).collect();
        let point = setup.evaluate(&positions)?;
        if a.json {
            outln!(
                "{}",
                serde_json::to_string_pretty(&point_json(s, &point)).expect("finite")
            );
        } else {
            outln!(
                "design: {} beam, N = {} modes, loads {}:",
                s.preset.name,
                s.modes,
                loads_json(s).join(", ")
            );
            print_point(&point);
        }
        return Ok(());
    }
    let asked = a.pieces.tasks || a.pieces.evaluate_tasks.is_some();
    let pieced = piece(a, &setup, tolerance)?;
    if asked {
        return Ok(());
    }
    let placement = if let Some(placement) = pieced {
        placement
    } else if p == 2 {
        pair_search(&setup, a.points, tolerance, a.min_spacing)?
    } else {
        coordinate_search(&setup, a.points, tolerance, a.min_spacing)?
    };
    report(a, s, tolerance, &placement)?;
    if let Some(path) = a.plot {
        let Some(grid) = &placement.grid else {
            return Err(Error::Refused(
                "--plot draws the (h1, h2) heat map of two gauges; with more there is no \
                 plane to draw"
                    .into(),
            ));
        };
        let svg = plot::heat_map(
            &format!(
                "sigma_min over (h1, h2), N = {}, loads {} (hatched: not minimum phase)",
                s.modes,
                loads_json(s).join(", ")
            ),
            ("h2 [m]", "h1 [m]"),
            &grid.positions,
            &grid.positions,
            &grid.sigma_min,
            &grid.admissible,
            placement
                .best
                .as_ref()
                .map(|b| (b.gauges[1].position, b.gauges[0].position)),
        );
        write_text(path, &svg)?;
    }
    Ok(())
}

fn report(a: &MultiArgs, s: &SensorConfig, tolerance: f64, placement: &Placement) -> Result<()> {
    let p = s.gauges.len();
    let search = if p == 2 {
        "exhaustive grid"
    } else {
        "coordinate ascent, 6 starts"
    };
    if a.json {
        let out = serde_json::json!({
            "modes": s.modes,
            "loads": loads_json(s),
            "strain_per_curvature": s.gauges.iter().map(|g| g.strain_per_curvature).collect::<Vec<_>>(),
            "tolerance": tolerance,
            "min_spacing": a.min_spacing,
            "points": a.points,
            "search": search,
            "evaluated": placement.evaluated,
            "admissible_fraction": placement.admissible_fraction,
            "box_admissible_fraction": placement.box_admissible_fraction,
            "best": placement.best.as_ref().map(|b| point_json(s, b)),
        });
        outln!("{}", serde_json::to_string_pretty(&out).expect("finite"));
        return Ok(());
    }
    outln!(
        "design: {} beam, N = {} modes, {p} gauges, loads {}, tolerance {tolerance} L, \
         spacing >= {} L, {search} over {} points per gauge ({} configurations)",
        s.preset.name,
        s.modes,
        loads_json(s).join(", "),
        a.min_spacing,
        a.points,
        placement.evaluated
    );
    outln!(
        "admissible: {:.4} of the configurations; with the whole tolerance box: {:.4}",
        placement.admissible_fraction,
        placement.box_admissible_fraction
    );
    match &placement.best {
        Some(b) => {
            outln!("best configuration:");
            print_point(b);
        }
        None => outln!("no configuration keeps its whole tolerance box admissible"),
    }
    Ok(())
}
