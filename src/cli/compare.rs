//! `dynfts compare`: every estimator and the quasi-static baseline on the same data, and
//! sweeps of sample rate and gauge noise.

use super::simulate::{RigArgs, parse_scenario};
use super::{ModelArgs, write_text};
use crate::app::config::SensorConfig;
use crate::app::invert::inverse_model;
use crate::error::{Error, Result};
use crate::estimate::theta::MAX_INVERTER_MODES;
use crate::estimate::{Estimator, estimate};
use crate::io::plot::{self, Panel, Series};
use crate::model::ModalModel;
use crate::rig::{HAMMER_IMPACTS, RigRecord, Scenario, hammer_impact};
use crate::rig::{Score, score};
use clap::Args;

#[derive(Args, Debug)]
pub struct CompareArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The test force: f1, f2 or hammer (the seed's rig).
    #[arg(long, value_parser = parse_scenario)]
    pub scenario: Scenario,
    #[command(flatten)]
    pub rig: RigArgs,
    /// Skip the sample-rate and noise sweeps.
    #[arg(long)]
    pub no_sweep: bool,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Plot the error against samples per period of the model's highest mode (SVG).
    #[arg(long)]
    pub plot: Option<std::path::PathBuf>,
}

/// The estimators compared, with the Kalman lag and tuning of the model flags.
fn estimators(s: &SensorConfig) -> Vec<Estimator> {
    let kalman = match s.estimator {
        k @ Estimator::Kalman { .. } => k,
        _ => Estimator::Kalman {
            lag: 1,
            noise_std: s.noise_std,
            force_rate_std: None,
        },
    };
    vec![
        Estimator::QuasiStatic,
        Estimator::Seed { alpha: 0.5 },
        Estimator::SeedAuto,
        kalman,
    ]
}

/// Scores every estimator on a record; the last row is eq. (12) at its best fixed alpha,
/// found with the true force (an oracle no user has, for reference).
fn score_all(
    s: &SensorConfig,
    model: &ModalModel,
    r: &RigRecord,
    hammer: bool,
) -> Result<Vec<Score>> {
    let mut rows = Vec::new();
    for e in estimators(s) {
        match estimate(e, model, r.dt, &r.strain, s.noise_std) {
            Ok(est) => {
                let label = match est.alpha {
                    Some(a) if e == Estimator::SeedAuto => format!("eq. (12), alpha auto ({a:.3})"),
                    _ => e.label(),
                };
                rows.push(score(
                    &label,
                    &r.force,
                    &r.force_measured,
                    &est.force,
                    r.dt,
                    hammer,
                ));
            }
            // A refusal (e.g. too short a record for the automatic alpha) is reported in
            // the row, not hidden and not fatal to the others.
            Err(why) => rows.push(Score {
                label: format!("{} (refused: {why})", e.label()),
                rel_rms: f64::NAN,
                peak_error: f64::NAN,
                impacts: Vec::new(),
            }),
        }
    }
    let mut best: Option<(f64, Score)> = None;
    for alpha in crate::estimate::theta::alpha::alpha_grid()
        .into_iter()
        .step_by(2)
        .filter(|a| *a <= 1024.0)
    {
        let est = estimate(Estimator::Seed { alpha }, model, r.dt, &r.strain, None)?;
        let sc = score("", &r.force, &r.force_measured, &est.force, r.dt, hammer);
        if best.as_ref().is_none_or(|(_, b)| sc.rel_rms < b.rel_rms) {
            best = Some((alpha, sc));
        }
    }
    if let Some((alpha, mut sc)) = best {
        sc.label = format!("eq. (12), best fixed alpha ({alpha:.3}; oracle)");
        rows.push(sc);
    }
    Ok(rows)
}

/// Mean |peak ratio - 1| and |impulse ratio - 1| over the impacts of width [lo, hi) s,
/// and the worst of each.
fn band(sc: &Score, t1: f64, lo: f64, hi: f64) -> Option<[f64; 4]> {
    let sel: Vec<_> = sc
        .impacts
        .iter()
        .enumerate()
        .filter(|(i, _)| {
            let w = hammer_impact(*i % HAMMER_IMPACTS).width * t1;
            (lo..hi).contains(&w)
        })
        .map(|(_, x)| ((x.peak_ratio - 1.0).abs(), (x.impulse_ratio - 1.0).abs()))
        .collect();
    if sel.is_empty() {
        return None;
    }
    let n = sel.len() as f64;
    Some([
        sel.iter().map(|s| s.0).sum::<f64>() / n,
        sel.iter().map(|s| s.1).sum::<f64>() / n,
        sel.iter().map(|s| s.0).fold(0.0, f64::max),
        sel.iter().map(|s| s.1).fold(0.0, f64::max),
    ])
}

pub fn run(a: &CompareArgs) -> Result<()> {
    super::check_outputs(Some(&a.model), &[("--plot", a.plot.as_deref())], &[])?;
    if a.no_sweep && a.plot.is_some() {
        return Err(Error::InvalidParameter {
            name: "--plot".into(),
            value: "with --no-sweep".into(),
            valid: "the plot shows the sample-rate sweep; drop --no-sweep".into(),
        });
    }
    let s = a.model.resolve(MAX_INVERTER_MODES)?;
    let model = inverse_model(&s, false)?;
    let hammer = a.scenario == Scenario::Hammer;
    let base = a.rig.record(a.scenario, &s)?;
    let rows = score_all(&s, &model, &base, hammer)?;
    let t1 = 2.0 * std::f64::consts::PI / model.omega[0];
    let w_n = model.omega[model.modes() - 1];
    let mut json = serde_json::json!({
        "scenario": a.scenario,
        "beam": s.beam_json(),
        "h": s.h,
        "modes": s.modes,
        "plant_modes": base.plant_modes,
        "dt": base.dt,
        "samples_per_period_of_mode_n": 2.0 * std::f64::consts::PI / (w_n * base.dt),
        "estimators": rows,
    });
    if !a.json {
        print_scores(a, &s, &base, &rows, w_n, t1, hammer);
    }
    if !a.no_sweep {
        // Sample rate 1-20 kHz, then gauge noise at the base rate.
        let mut rate_rows = Vec::new();
        for khz in [1.0, 2.0, 5.0, 10.0, 20.0] {
            let rig = RigArgs {
                dt: Some(1e-3 / khz),
                ..a.rig.clone()
            };
            let r = rig.record(a.scenario, &s)?;
            let sc = score_all(&s, &model, &r, false)?;
            rate_rows.push((khz, 2.0 * std::f64::consts::PI / (w_n * r.dt), sc));
        }
        let peak = base.strain.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut noise_rows = Vec::new();
        for rel in [1e-5, 1e-4, 1e-3, 1e-2] {
            let rig = RigArgs {
                noise: Some(rel * peak),
                ..a.rig.clone()
            };
            let r = rig.record(a.scenario, &s)?;
            noise_rows.push((rel, score_all(&s, &model, &r, false)?));
        }
        if !a.json {
            let labels: Vec<String> = rows.iter().map(|r| short(&r.label)).collect();
            println!(
                "\nsample-rate sweep: rel. RMS error\n{:>7} {:>9} {}",
                "kHz",
                "spp(N)",
                labels
                    .iter()
                    .map(|l| format!("{l:>14}"))
                    .collect::<String>()
            );
            for (khz, spp, sc) in &rate_rows {
                println!(
                    "{khz:>7} {spp:>9.2} {}",
                    sc.iter()
                        .map(|r| format!("{:>14}", cell(r.rel_rms)))
                        .collect::<String>()
                );
            }
            println!(
                "\nnoise sweep at dt = {} s: rel. RMS error\n{:>16} {}",
                base.dt,
                "noise/peak",
                labels
                    .iter()
                    .map(|l| format!("{l:>14}"))
                    .collect::<String>()
            );
            for (rel, sc) in &noise_rows {
                println!(
                    "{rel:>16e} {}",
                    sc.iter()
                        .map(|r| format!("{:>14}", cell(r.rel_rms)))
                        .collect::<String>()
                );
            }
        }
        json["sample_rate_sweep"] = serde_json::json!(rate_rows
            .iter()
            .map(|(khz, spp, sc)| serde_json::json!({"khz": khz, "samples_per_period": spp, "estimators": sc}))
            .collect::<Vec<_>>());
        json["noise_sweep"] =
            serde_json::json!(noise_rows
            .iter()
            .map(|(rel, sc)| serde_json::json!({"noise_over_peak_strain": rel, "estimators": sc}))
            .collect::<Vec<_>>());
        if let Some(path) = &a.plot {
            let n = rate_rows.first().map_or(0, |r| r.2.len());
            let series = (0..n)
                .map(|i| Series {
                    name: rate_rows[0].2[i].label.clone(),
                    x: rate_rows.iter().map(|r| r.1.log10()).collect(),
                    y: rate_rows
                        .iter()
                        .map(|r| r.2[i].rel_rms.max(1e-6).log10())
                        .collect(),
                })
                .collect();
            let panel = Panel {
                title: format!(
                    "{}: error against sampling (1-20 kHz), {}-mode model",
                    a.scenario.name(),
                    s.modes
                ),
                xlabel: format!("log10 samples per period of mode {}", s.modes),
                ylabel: "log10 rel. RMS error".into(),
                series,
                ..Panel::default()
            };
            write_text(path, &plot::render(&[panel]))?;
        }
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json).expect("JSON of finite values")
        );
    }
    Ok(())
}

/// A table cell: the figure, or "refused" where the estimator refused the record.
/// The text table of the estimators' scores (and, for the hammer, per band of width).
#[allow(clippy::too_many_arguments)]
fn print_scores(
    a: &CompareArgs,
    s: &SensorConfig,
    base: &RigRecord,
    rows: &[Score],
    w_n: f64,
    t1: f64,
    hammer: bool,
) {
    let bands = [
        (0.0005, 0.001, "0.5-1 ms"),
        (0.001, 0.002, "1-2 ms"),
        (0.002, 0.0051, "2-5 ms"),
    ];
    println!(
        "compare {}: {} beam, h = {} m, {}-mode truth, {}-mode model, dt = {} s ({:.2} samples per period of mode {})",
        a.scenario.name(),
        s.preset.name,
        s.h,
        base.plant_modes,
        s.modes,
        base.dt,
        2.0 * std::f64::consts::PI / (w_n * base.dt),
        s.modes
    );
    println!("{:<48} {:>9} {:>10}", "estimator", "rel_rms", "peak_error");
    for r in rows {
        println!(
            "{:<48} {:>9} {:>10}",
            r.label,
            cell(r.rel_rms),
            cell(r.peak_error)
        );
    }
    if hammer {
        println!(
            "\nper band of pulse width: mean (worst) |peak ratio - 1|, mean (worst) |impulse ratio - 1|"
        );
        for r in rows {
            let cells: Vec<String> = bands
                .iter()
                .filter_map(|(lo, hi, name)| {
                    band(r, t1, *lo, *hi).map(|b| {
                        format!(
                            "{name}: {:.3} ({:.3}), {:.3} ({:.3})",
                            b[0], b[2], b[1], b[3]
                        )
                    })
                })
                .collect();
            println!("  {:<46} {}", r.label, cells.join(" | "));
        }
    }
}

fn cell(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4}")
    } else {
        "refused".into()
    }
}

/// A column heading for an estimator label.
fn short(label: &str) -> String {
    if label.starts_with("quasi") {
        "quasi-static".into()
    } else if label.contains("oracle") {
        "(12) best".into()
    } else if label.contains("auto") {
        "(12) auto".into()
    } else if label.starts_with("kalman") {
        "kalman".into()
    } else {
        "(12) 1/2".into()
    }
}
