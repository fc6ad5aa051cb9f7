//! `dynfts design` with several gauges or the moment: `--evaluate` for one configuration,
//! else the placement search (the pair grid for two gauges, coordinate ascent for more).

use super::{Setup, write_text};
use dynfts::design::multi::{MultiPoint, MultiSetup, Placement, coordinate_search, pair_search};
use dynfts::error::{Error, Result};
use dynfts::io::plot;

/// The design flags the multivariable study reads.
pub struct MultiArgs<'a> {
    pub evaluate: bool,
    pub json: bool,
    pub points: usize,
    pub min_spacing: f64,
    pub plot: Option<&'a std::path::Path>,
}

fn loads_json(s: &Setup) -> Vec<&'static str> {
    s.loads.iter().map(|l| l.name()).collect()
}

fn point_json(s: &Setup, p: &MultiPoint) -> serde_json::Value {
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
        println!(
            "  gauge {}: h = {:.6} m, c = {:e} m",
            i + 1,
            g.position,
            g.strain_per_curvature
        );
    }
    println!("  sigma_min = {:.9e}", p.sigma_min);
    match p.max_zero_real {
        Some(r) => println!(
            "  {} invariant zeros, max Re(z) = {r:.6e} rad/s: {}",
            p.zeros.len(),
            if p.admissible {
                "minimum phase"
            } else {
                "not minimum phase"
            }
        ),
        None if p.admissible => println!("  no finite invariant zeros: minimum phase"),
        None => println!("  the gauges cannot tell the loads apart: not invertible"),
    }
}

/// Runs the multivariable design study for the checked setup `s`.
pub fn run(a: &MultiArgs, s: &Setup, tolerance: f64) -> Result<()> {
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
            println!(
                "{}",
                serde_json::to_string_pretty(&point_json(s, &point)).expect("finite")
            );
        } else {
            println!(
                "design: {} beam, N = {} modes, loads {}:",
                s.preset.name,
                s.modes,
                loads_json(s).join(", ")
            );
            print_point(&point);
        }
        return Ok(());
    }
    let placement = if p == 2 {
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

fn report(a: &MultiArgs, s: &Setup, tolerance: f64, placement: &Placement) -> Result<()> {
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
        println!("{}", serde_json::to_string_pretty(&out).expect("finite"));
        return Ok(());
    }
    println!(
        "design: {} beam, N = {} modes, {p} gauges, loads {}, tolerance {tolerance} L, \
         spacing >= {} L, {search} over {} points per gauge ({} configurations)",
        s.preset.name,
        s.modes,
        loads_json(s).join(", "),
        a.min_spacing,
        a.points,
        placement.evaluated
    );
    println!(
        "admissible: {:.4} of the configurations; with the whole tolerance box: {:.4}",
        placement.admissible_fraction, placement.box_admissible_fraction
    );
    match &placement.best {
        Some(b) => {
            println!("best configuration:");
            print_point(b);
        }
        None => println!("no configuration keeps its whole tolerance box admissible"),
    }
    Ok(())
}
