//! `dynfts design`: the gauge-placement study (Figs. 2 and 3), for any gauges and loads.

//! The flags become an [`app::design::Request`], whose report is printed here.

use super::{ModelArgs, write_text};
use crate::app::config::Spelling;
use crate::app::design::{Configuration, Piece, Report, Request, Search, Sweep};
use crate::error::{Error, Result, format_intervals};
use crate::io::plot;
use clap::Args;

// The estimator flags of [`ModelArgs`], which the design study does not use, are hidden
// from its help (and refused by the study when given).

#[derive(Args, Debug)]
#[command(
    mut_arg("alpha", |a| a.hide(true)),
    mut_arg("noise_std", |a| a.hide(true)),
    mut_arg("estimator", |a| a.hide(true)),
    mut_arg("lag", |a| a.hide(true)),
    mut_arg("force_rate_std", |a| a.hide(true))
)]
pub struct DesignArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Placement tolerance as a fraction of L: h* keeps h* +/- tolerance*L admissible.
    #[arg(long, default_value_t = 0.05, allow_hyphen_values = true)]
    pub tolerance: f64,
    /// Number of sweep points over the open interval (0, L).
    #[arg(long, default_value_t = 500)]
    pub points: usize,
    /// Evaluate only at these gauge positions [m] instead of sweeping.
    #[arg(long = "h", num_args = 1.., allow_negative_numbers = true)]
    pub h: Vec<f64>,
    /// Emit JSON on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Write the sigma_min curve with the admissible region shaded and h* marked (SVG);
    /// for two gauges, the heat map of sigma_min over (h1, h2).
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
    /// Evaluate the given configuration (--gauge-position, --strain-per-curvature,
    /// --loads) alone: sigma_min, the invariant zeros, admissibility.
    #[arg(long)]
    pub evaluate: bool,
    /// Several gauges: the least distance between two gauges, as a fraction of L.
    #[arg(long, default_value_t = 0.02, allow_hyphen_values = true)]
    pub min_spacing: f64,
    /// The pair search in pieces (for `python -m dynfts.distributed design`): print the
    /// number of its tasks as JSON.
    #[arg(long, hide = true)]
    pub tasks: bool,
    /// The pair search in pieces: evaluate tasks FROM:TO and print them as JSON.
    #[arg(long, hide = true, value_name = "FROM:TO")]
    pub evaluate_tasks: Option<String>,
    /// The pair search in pieces: the result from every task evaluated (a JSON array, in
    /// order), reported as the search reports it.
    #[arg(long, hide = true, value_name = "FILE")]
    pub from_tasks: Option<std::path::PathBuf>,
}

pub fn run(a: &DesignArgs) -> Result<()> {
    let s = crate::app::design::sensor(&a.model.settings(), Spelling::Flags)?;
    super::check_outputs(Some(&a.model), &[("--plot", a.plot.as_deref())], &[])?;
    let request = Request {
        tolerance: a.tolerance,
        points: a.points,
        h: a.h.clone(),
        evaluate: a.evaluate,
        min_spacing: a.min_spacing,
        piece: piece(a)?,
    };
    match crate::app::design::design(&s, &request)? {
        Report::Sweep(sweep) => print_sweep(a, &sweep),
        Report::Configuration(c) => {
            if a.json {
                outln!("{}", super::pretty_json(&c));
            } else {
                outln!(
                    "design: {} beam, N = {} modes, loads {}:",
                    c.beam_name,
                    c.modes,
                    c.loads.join(", ")
                );
                print_configuration(&c);
            }
            Ok(())
        }
        Report::Search(search) => print_search(a, &search),
        // The pieces print compact JSON for the distributed search to read back.
        piece => {
            outln!("{}", serde_json::to_string(&piece).expect("finite"));
            Ok(())
        }
    }
}

/// The hidden piece flags as the request's piece (the selection's file read here).
fn piece(a: &DesignArgs) -> Result<Piece> {
    if a.tasks {
        return Ok(Piece::Count);
    }
    if let Some(range) = &a.evaluate_tasks {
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
        return Ok(Piece::Evaluate { from, to });
    }
    if let Some(path) = &a.from_tasks {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::Io(format!("{}: {e}", path.display())))?;
        return Ok(Piece::Select {
            source: path.display().to_string(),
            text,
        });
    }
    Ok(Piece::Whole)
}

fn print_sweep(a: &DesignArgs, r: &Sweep) -> Result<()> {
    let intervals: Vec<(f64, f64)> = r
        .admissible_intervals
        .iter()
        .map(|i| (i[0], i[1]))
        .collect();
    let l = r.length;
    if a.json {
        outln!("{}", super::pretty_json(r));
    } else {
        // The force is the paper's study; another load is named.
        let load = match r.loads.as_slice() {
            ["force"] => String::new(),
            loads => format!(", load {}", loads.join(",")),
        };
        outln!(
            "design: {} beam, L = {l} m, N = {} modes, c = {} m{load}, tolerance {} L",
            r.beam_name,
            r.modes,
            r.strain_per_curvature,
            r.tolerance
        );
        outln!(
            "{:>12} {:>16} {:>18} {:>11}",
            "h [m]",
            "sigma_min",
            "max Re(z) [rad/s]",
            "admissible"
        );
        let stride = (r.points.len() / 25).max(1);
        for (i, p) in r.points.iter().enumerate() {
            if i % stride == 0 || i + 1 == r.points.len() {
                let z = p
                    .max_zero_real
                    .map_or("none".into(), |v| format!("{v:.6e}"));
                outln!(
                    "{:>12.6} {:>16.9e} {:>18} {:>11}",
                    p.h,
                    p.sigma_min,
                    z,
                    p.admissible
                );
            }
        }
        outln!("admissible intervals: {}", format_intervals(&intervals));
        match (r.h_opt, r.sigma_min_at_h_opt) {
            (Some(h), Some(sigma_min)) => outln!(
                "h* = {:.6} m ({:.4} L), sigma_min = {:.9e}",
                h,
                h / l,
                sigma_min
            ),
            _ if !r.given => outln!(
                "h*: no admissible interval is wider than the tolerance band 2 x {} L",
                r.tolerance
            ),
            _ => {}
        }
    }
    if let Some(path) = &a.plot {
        let title = format!(
            "sigma_min(M(h)), N = {} ({} beam); shaded: minimum phase",
            r.modes, r.beam_name
        );
        let figure = plot::design_figure(&title, &r.points, &intervals, r.h_opt);
        write_text(path, &plot::render(&figure))?;
    }
    Ok(())
}

fn print_configuration(c: &Configuration) {
    let p = &c.point;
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

fn print_search(a: &DesignArgs, r: &Search) -> Result<()> {
    if a.json {
        outln!("{}", super::pretty_json(r));
    } else {
        outln!(
            "design: {} beam, N = {} modes, {} gauges, loads {}, tolerance {} L, \
             spacing >= {} L, {} over {} points per gauge ({} configurations)",
            r.beam_name,
            r.modes,
            r.strain_per_curvature.len(),
            r.loads.join(", "),
            r.tolerance,
            r.min_spacing,
            r.search,
            r.points,
            r.evaluated
        );
        outln!(
            "admissible: {:.4} of the configurations; with the whole tolerance box: {:.4}",
            r.admissible_fraction,
            r.box_admissible_fraction
        );
        match &r.best {
            Some(b) => {
                outln!("best configuration:");
                print_configuration(b);
            }
            None => outln!("no configuration keeps its whole tolerance box admissible"),
        }
    }
    if let Some(path) = &a.plot {
        let Some(grid) = &r.placement.grid else {
            return Err(Error::Refused(
                "--plot draws the (h1, h2) heat map of two gauges; with more there is no \
                 plane to draw"
                    .into(),
            ));
        };
        let svg = plot::heat_map(
            &format!(
                "sigma_min over (h1, h2), N = {}, loads {} (hatched: not minimum phase)",
                r.modes,
                r.loads.join(", ")
            ),
            ("h2 [m]", "h1 [m]"),
            &grid.positions,
            &grid.positions,
            &grid.sigma_min,
            &grid.admissible,
            r.best
                .as_ref()
                .map(|b| (b.point.gauges[1].position, b.point.gauges[0].position)),
        );
        write_text(path, &svg)?;
    }
    Ok(())
}
