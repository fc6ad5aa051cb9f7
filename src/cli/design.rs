//! `dynfts design`: the gauge-placement study (Figs. 2 and 3).

use super::{ModelArgs, write_text};
use crate::design::{DesignPoint, DesignSetup, MAX_DESIGN_MODES, check_tolerance};
use crate::error::{Result, format_intervals};
use crate::io::plot;
use crate::model::multi::Load;
use crate::validate::Bound;
use clap::Args;

/// The estimator flags of [`ModelArgs`], which the design study does not use: hidden
/// from its help, and refused when given.
const ESTIMATOR_FLAGS: [&str; 5] = ["alpha", "noise_std", "estimator", "lag", "force_rate_std"];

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
    let m = &a.model;
    let given = [
        m.alpha.is_some(),
        m.noise_std.is_some(),
        m.estimator.is_some(),
        m.lag != 1,
        m.force_rate_std.is_some(),
    ];
    if let Some(i) = given.iter().position(|g| *g) {
        return Err(crate::Error::Refused(format!(
            "design places the gauges and does not run an estimator, so --{} does nothing \
             here; give it to simulate, invert or compare",
            ESTIMATOR_FLAGS[i].replace('_', "-")
        )));
    }
    super::check_outputs(Some(&a.model), &[("--plot", a.plot.as_deref())], &[])?;
    let s = a.model.resolve(MAX_DESIGN_MODES)?;
    let tol = check_tolerance("--tolerance", a.tolerance)?;
    if a.points < 2 || a.points > 100_000 {
        return Err(crate::Error::InvalidParameter {
            name: "--points".into(),
            value: a.points.to_string(),
            valid: "an integer in [2, 100000]".into(),
        });
    }
    if s.modal.is_some() {
        return Err(crate::Error::Refused(
            "the design study places a gauge on the physical beam, and the --params file \
             holds an experimental modal model (valid at its gauge only); design with a beam \
             model (`identify --model beam`) or the beam flags"
                .into(),
        ));
    }
    if a.evaluate || s.gauges.len() > 1 || s.loads != [Load::Force] {
        if !a.h.is_empty() {
            return Err(crate::Error::Refused(
                "--h sweeps one gauge; with several gauges or the moment give \
                 --gauge-position h1,h2,... (and --evaluate for that configuration alone)"
                    .into(),
            ));
        }
        let multi = super::design_multi::MultiArgs {
            evaluate: a.evaluate,
            json: a.json,
            points: a.points,
            min_spacing: a.min_spacing,
            plot: a.plot.as_deref(),
            pieces: super::design_multi::Pieces {
                tasks: a.tasks,
                evaluate_tasks: a.evaluate_tasks.clone(),
                from_tasks: a.from_tasks.clone(),
            },
        };
        return super::design_multi::run(&multi, &s, tol);
    }
    let setup = DesignSetup::new(s.beam, s.c, s.modes)?.with_damping(s.damping.clone())?;
    let l = s.beam.length;
    for h in &a.h {
        Bound::open(0.0, l).check("--h", *h, "m (the open interval (0, L))")?;
    }
    let sweep: Vec<DesignPoint> = if a.h.is_empty() {
        setup.sweep(a.points)?
    } else {
        a.h.iter()
            .map(|h| setup.evaluate(*h))
            .collect::<Result<_>>()?
    };
    // The admissible intervals always come from a full sweep, not from the --h points.
    let grid: Vec<(f64, bool)> = if a.h.is_empty() {
        sweep.iter().map(|p| (p.h, p.admissible)).collect()
    } else {
        setup.admissibility_sweep(a.points)?
    };
    let intervals = setup.admissible_intervals(&grid)?;
    let opt = if a.h.is_empty() {
        setup.optimal_placement(&sweep, &intervals, tol)?
    } else {
        None
    };
    if a.json {
        let out = serde_json::json!({
            "modes": s.modes,
            "beam": s.beam_json(),
            "tolerance": tol,
            "points": sweep,
            "admissible_intervals": intervals.iter().map(|(a, b)| [a, b]).collect::<Vec<_>>(),
            "h_opt": opt.map(|p| p.h),
            "sigma_min_at_h_opt": opt.map(|p| p.sigma_min),
        });
        outln!(
            "{}",
            serde_json::to_string_pretty(&out).expect("JSON of finite values")
        );
    } else {
        outln!(
            "design: {} beam, L = {l} m, N = {} modes, c = {} m, tolerance {} L",
            s.preset.name,
            s.modes,
            s.c,
            tol
        );
        outln!(
            "{:>12} {:>16} {:>18} {:>11}",
            "h [m]",
            "sigma_min",
            "max Re(z) [rad/s]",
            "admissible"
        );
        let stride = (sweep.len() / 25).max(1);
        for (i, p) in sweep.iter().enumerate() {
            if i % stride == 0 || i + 1 == sweep.len() {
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
        match opt {
            Some(p) => outln!(
                "h* = {:.6} m ({:.4} L), sigma_min = {:.9e}",
                p.h,
                p.h / l,
                p.sigma_min
            ),
            None if a.h.is_empty() => {
                outln!("h*: no admissible interval is wider than the tolerance band 2 x {tol} L")
            }
            None => {}
        }
    }
    if let Some(path) = &a.plot {
        let title = format!(
            "sigma_min(M(h)), N = {} ({} beam); shaded: minimum phase",
            s.modes, s.preset.name
        );
        let figure = plot::design_figure(&title, &sweep, &intervals, opt.map(|p| p.h));
        write_text(path, &plot::render(&figure))?;
    }
    Ok(())
}
