//! `design`: gauge placement for any gauges and loads, on one [`DesignSetup`]. One gauge
//! sweeps h, the paper's study (Figs. 2 and 3): sigma_min(M(h)), the admissible intervals
//! and h*, for the force or the moment. Several gauges search the configurations (the
//! pair grid for two gauges, coordinate ascent for more). Any configuration can be
//! evaluated alone. The search can
//! also run in pieces (its tasks counted, evaluated and selected apart), which
//! `python -m dynfts.distributed design` shares out.

use super::config::{SensorConfig, Settings};
use crate::design::search::{
    Placement, STARTS, StartResult, coordinate_run, coordinate_search, coordinate_select,
    pair_evaluate, pair_search, pair_select, pair_tasks,
};
use crate::design::{
    ConfigurationPoint, DesignPoint, DesignSetup, MAX_DESIGN_MODES, check_tolerance,
};
use crate::error::{Error, Result};
use crate::validate::Bound;
use serde::Serialize;

/// What the study is asked besides the sensor.
#[derive(Clone, Debug, PartialEq)]
pub struct Request {
    /// Placement tolerance, a fraction of L: h* keeps h* +/- tolerance L admissible.
    pub tolerance: f64,
    /// Grid points over the open interval (0, L), per gauge.
    pub points: usize,
    /// One gauge: evaluate only at these positions \[m\] instead of sweeping.
    pub h: Vec<f64>,
    /// Evaluate the configured gauges and loads alone.
    pub evaluate: bool,
    /// Several gauges: their least distance, a fraction of L.
    pub min_spacing: f64,
    /// A piece of the search instead of the whole.
    pub piece: Piece,
}

impl Default for Request {
    fn default() -> Request {
        Request {
            tolerance: 0.05,
            points: 500,
            h: Vec::new(),
            evaluate: false,
            min_spacing: 0.02,
            piece: Piece::Whole,
        }
    }
}

/// The search in pieces (several gauges).
#[derive(Clone, Debug, PartialEq)]
pub enum Piece {
    /// The whole search.
    Whole,
    /// Count its tasks.
    Count,
    /// Evaluate tasks `from..to`.
    Evaluate {
        /// The first task.
        from: usize,
        /// One past the last.
        to: usize,
    },
    /// Select the best from every task's result (`text`: their JSON array, in order, read
    /// from `source`).
    Select {
        /// Where the text came from, for messages.
        source: String,
        /// The JSON array of every task's result.
        text: String,
    },
}

/// One gauge's sweep: the paper's study.
#[derive(Clone, Debug, Serialize)]
pub struct Sweep {
    /// N.
    pub modes: usize,
    /// The load, by name (the report names it for the moment only).
    #[serde(skip_serializing_if = "is_force")]
    pub loads: Vec<&'static str>,
    /// The beam and its gauge factor.
    pub beam: serde_json::Value,
    /// The placement tolerance (fraction of L).
    pub tolerance: f64,
    /// The positions swept (or given).
    pub points: Vec<DesignPoint>,
    /// The admissible intervals of h \[m\], from a full sweep.
    pub admissible_intervals: Vec<[f64; 2]>,
    /// h* \[m\], when a tolerance band fits.
    pub h_opt: Option<f64>,
    /// sigma_min at h*.
    pub sigma_min_at_h_opt: Option<f64>,
    /// The beam's name, for the report's head.
    #[serde(skip)]
    pub beam_name: &'static str,
    /// L \[m\].
    #[serde(skip)]
    pub length: f64,
    /// The gauge factor c \[m\].
    #[serde(skip)]
    pub strain_per_curvature: f64,
    /// Whether the positions were given (no h* is sought then).
    #[serde(skip)]
    pub given: bool,
}

fn is_force(loads: &[&'static str]) -> bool {
    loads == ["force"]
}

/// One configuration of the gauges and loads, evaluated alone.
#[derive(Clone, Debug, Serialize)]
pub struct Configuration {
    /// N.
    pub modes: usize,
    /// The loads, by name.
    pub loads: Vec<&'static str>,
    /// The configuration and its figures.
    #[serde(flatten)]
    pub point: ConfigurationPoint,
    /// The beam's name, for the report's head.
    #[serde(skip)]
    pub beam_name: &'static str,
}

/// The placement search over several gauges' positions.
#[derive(Clone, Debug, Serialize)]
pub struct Search {
    /// N.
    pub modes: usize,
    /// The loads, by name.
    pub loads: Vec<&'static str>,
    /// Each gauge's factor c \[m\].
    pub strain_per_curvature: Vec<f64>,
    /// The placement tolerance (fraction of L).
    pub tolerance: f64,
    /// The least spacing (fraction of L).
    pub min_spacing: f64,
    /// Grid points per gauge.
    pub points: usize,
    /// How the configurations were searched.
    pub search: &'static str,
    /// Configurations evaluated.
    pub evaluated: usize,
    /// The fraction of them that is admissible.
    pub admissible_fraction: f64,
    /// The fraction whose whole tolerance box is admissible.
    pub box_admissible_fraction: f64,
    /// The best configuration whose box is admissible.
    pub best: Option<Configuration>,
    /// The search itself (with the pair grid, for two gauges).
    #[serde(skip)]
    pub placement: Placement,
    /// The beam's name, for the report's head.
    #[serde(skip)]
    pub beam_name: &'static str,
}

/// What the study found.
// Made once per study: the size of the larger variants costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum Report {
    /// One gauge with the force: the sweep.
    Sweep(Sweep),
    /// A configuration evaluated alone.
    Configuration(Configuration),
    /// The placement search.
    Search(Search),
    /// A piece: the number of tasks.
    Tasks {
        /// How many.
        tasks: usize,
    },
    /// A piece: the pair grid's cells evaluated.
    Cells(Vec<ConfigurationPoint>),
    /// A piece: the coordinate ascent's starts run.
    Starts(Vec<StartResult>),
}

/// The estimator settings, which the study does not use (kebab-case keys).
const ESTIMATOR_SETTINGS: [&str; 5] = ["alpha", "noise-std", "estimator", "lag", "force-rate-std"];

/// Checks `settings` (refusing the estimator's, which would do nothing here) into the
/// sensor the study places.
pub fn sensor(settings: &Settings, spelling: super::config::Spelling) -> Result<SensorConfig> {
    let given = [
        settings.alpha.is_some(),
        settings.noise_std.is_some(),
        settings.estimator.is_some(),
        settings.lag.is_some(),
        settings.force_rate_std.is_some(),
    ];
    if let Some(i) = given.iter().position(|g| *g) {
        return Err(Error::Refused(format!(
            "design places the gauges and does not run an estimator, so {} does nothing \
             here; give it to simulate, invert or compare",
            spelling.name(ESTIMATOR_SETTINGS[i])
        )));
    }
    settings.resolve(MAX_DESIGN_MODES, spelling)
}

/// Runs the study for sensor `s` (from [`sensor`]).
pub fn design(s: &SensorConfig, r: &Request) -> Result<Report> {
    let tolerance = check_tolerance(&s.name("tolerance"), r.tolerance)?;
    if r.points < 2 || r.points > 100_000 {
        return Err(Error::InvalidParameter {
            name: s.name("points"),
            value: r.points.to_string(),
            valid: "an integer in [2, 100000]".into(),
        });
    }
    if s.modal.is_some() {
        return Err(Error::Refused(
            "the design study places a gauge on the physical beam, and the --params file \
             holds an experimental modal model (valid at its gauge only); design with a beam \
             model (`identify --model beam`) or the beam flags"
                .replace("--params", &s.name("params")),
        ));
    }
    let (p, m) = (s.gauges.len(), s.loads.len());
    if p < m {
        return Err(Error::Refused(format!(
            "{m} loads need at least {m} gauges, and {} gives {p}; add gauge positions \
             (h1,h2,...)",
            s.name("gauge-position")
        )));
    }
    if r.evaluate || p > 1 {
        if !r.h.is_empty() {
            return Err(Error::Refused(if p > 1 {
                format!(
                    "{} lists one gauge's positions to sweep; with several gauges give {} \
                     h1,h2,... (and {} for that configuration alone)",
                    s.name("h"),
                    s.name("gauge-position"),
                    s.name("evaluate")
                )
            } else {
                format!(
                    "{} lists positions to sweep and {} evaluates the {} configuration \
                     alone: give one of them",
                    s.name("h"),
                    s.name("evaluate"),
                    s.name("gauge-position")
                )
            }));
        }
        return configurations(s, r, tolerance);
    }
    if r.piece != Piece::Whole {
        return Err(Error::Refused(format!(
            "one gauge sweeps h whole ({} points); the search runs in pieces for several \
             gauges ({} h1,h2,...)",
            r.points,
            s.name("gauge-position")
        )));
    }
    sweep(s, r, tolerance)
}

fn sweep(s: &SensorConfig, r: &Request, tolerance: f64) -> Result<Report> {
    let setup = design_setup(s)?;
    let l = s.beam.length;
    for h in &r.h {
        Bound::open(0.0, l).check(&s.name("h"), *h, "m (the open interval (0, L))")?;
    }
    let given = !r.h.is_empty();
    let points: Vec<DesignPoint> = if given {
        r.h.iter().map(|h| setup.point(*h)).collect::<Result<_>>()?
    } else {
        setup.sweep(r.points)?
    };
    // The admissible intervals always come from a full sweep, not from the given points.
    let grid: Vec<(f64, bool)> = if given {
        setup.admissibility_sweep(r.points)?
    } else {
        points.iter().map(|p| (p.h, p.admissible)).collect()
    };
    let intervals = setup.admissible_intervals(&grid)?;
    let opt = if given {
        None
    } else {
        setup.optimal_placement(&points, &intervals, tolerance)?
    };
    Ok(Report::Sweep(Sweep {
        modes: s.modes,
        loads: load_names(s),
        beam: s.beam_json(),
        tolerance,
        points,
        admissible_intervals: intervals.iter().map(|(a, b)| [*a, *b]).collect(),
        h_opt: opt.map(|p| p.h),
        sigma_min_at_h_opt: opt.map(|p| p.sigma_min),
        beam_name: s.preset.name,
        length: l,
        strain_per_curvature: s.c,
        given,
    }))
}

/// The study's setup for the sensor's gauges (their factors) and loads.
fn design_setup(s: &SensorConfig) -> Result<DesignSetup> {
    DesignSetup::gauges_and_loads(
        s.beam,
        s.gauges.iter().map(|g| g.strain_per_curvature).collect(),
        s.loads.clone(),
        s.modes,
    )?
    .with_damping(s.damping.clone())
}

fn load_names(s: &SensorConfig) -> Vec<&'static str> {
    s.loads.iter().map(|l| l.name()).collect()
}

fn configuration(s: &SensorConfig, point: ConfigurationPoint) -> Configuration {
    Configuration {
        modes: s.modes,
        loads: load_names(s),
        point,
        beam_name: s.preset.name,
    }
}

fn configurations(s: &SensorConfig, r: &Request, tolerance: f64) -> Result<Report> {
    let p = s.gauges.len();
    let setup = design_setup(s)?;
    if r.evaluate {
        let positions: Vec<f64> = s.gauges.iter().map(|g| g.position).collect();
        return Ok(Report::Configuration(configuration(
            s,
            setup.evaluate(&positions)?,
        )));
    }
    Bound {
        lo: 0.0,
        hi: 1.0,
        lo_inclusive: true,
        hi_inclusive: false,
    }
    .check(&s.name("min-spacing"), r.min_spacing, "(fraction of L)")?;
    let placement = match &r.piece {
        Piece::Whole if p == 2 => pair_search(&setup, r.points, tolerance, r.min_spacing)?,
        Piece::Whole => coordinate_search(&setup, r.points, tolerance, r.min_spacing)?,
        piece => match self::piece(s, r, &setup, tolerance, piece)? {
            Ok(placement) => placement,
            Err(report) => return Ok(report),
        },
    };
    let search = if p == 2 {
        "exhaustive grid"
    } else {
        "coordinate ascent, 6 starts"
    };
    Ok(Report::Search(Search {
        modes: s.modes,
        loads: load_names(s),
        strain_per_curvature: setup.strain_per_curvature.clone(),
        tolerance,
        min_spacing: r.min_spacing,
        points: r.points,
        search,
        evaluated: placement.evaluated,
        admissible_fraction: placement.admissible_fraction,
        box_admissible_fraction: placement.box_admissible_fraction,
        best: placement.best.clone().map(|b| configuration(s, b)),
        placement,
        beam_name: s.preset.name,
    }))
}

/// A piece of the search: the selected placement, or the piece's own report.
fn piece(
    s: &SensorConfig,
    r: &Request,
    setup: &DesignSetup,
    tolerance: f64,
    piece: &Piece,
) -> Result<std::result::Result<Placement, Report>> {
    let pair = setup.gauges() == 2;
    match piece {
        Piece::Whole => unreachable!("the whole search is not a piece"),
        Piece::Count => Ok(Err(Report::Tasks {
            // The pair grid's configurations, or the coordinate ascent's starts.
            tasks: if pair {
                pair_tasks(setup, r.points).len()
            } else {
                STARTS
            },
        })),
        Piece::Evaluate { from, to } => {
            let bad = || Error::InvalidParameter {
                name: s.name("evaluate-tasks"),
                value: format!("{from}:{to}"),
                valid: "FROM:TO, task indices with FROM <= TO".into(),
            };
            if from > to || (!pair && *to > STARTS) {
                return Err(bad());
            }
            if pair {
                return Ok(Err(Report::Cells(pair_evaluate(
                    setup,
                    r.points,
                    *from..*to,
                )?)));
            }
            let runs = (*from..*to)
                .map(|start| coordinate_run(setup, r.points, tolerance, r.min_spacing, start))
                .collect::<Result<Vec<_>>>()?;
            Ok(Err(Report::Starts(runs)))
        }
        Piece::Select { source, text } => {
            let data = |e: serde_json::Error| Error::Data {
                source: source.clone(),
                line: e.line(),
                message: format!("not the evaluated tasks of this search: {e}"),
            };
            if !pair {
                let runs: Vec<StartResult> = serde_json::from_str(text).map_err(data)?;
                if runs.len() != STARTS {
                    return Err(Error::InvalidParameter {
                        name: s.name("from-tasks"),
                        value: format!("{} starts", runs.len()),
                        valid: format!("{STARTS} (every start, in order)"),
                    });
                }
                return Ok(Ok(coordinate_select(runs)));
            }
            let evaluated: Vec<ConfigurationPoint> = serde_json::from_str(text).map_err(data)?;
            Ok(Ok(pair_select(
                setup,
                r.points,
                tolerance,
                r.min_spacing,
                evaluated,
            )?))
        }
    }
}
