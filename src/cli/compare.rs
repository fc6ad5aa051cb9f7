//! `dynfts compare`: every estimator and the quasi-static baseline on the same data, and
//! sweeps of sample rate and gauge noise.

use super::simulate::{RigArgs, parse_scenario};
use super::{ModelArgs, write_text};
use crate::app::config::SensorConfig;
use crate::app::invert::{estimate_with, inverse_model, model};
use crate::error::{Error, Result};
use crate::estimate::theta::MAX_INVERTER_MODES;
use crate::estimate::{Estimator, estimate};
use crate::io::plot::{self, Panel, Series};
use crate::model::ModalModel;
use crate::model::multi::{Load, MultiModel};
use crate::rig::multi::MultiRecord;
use crate::rig::{HAMMER_IMPACTS, RigRecord, Scenario, hammer_impact};
use crate::rig::{Score, score};
use clap::Args;

#[derive(Args, Debug)]
pub struct CompareArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// The test force: f1, f2 or hammer (the seed's rig).
    #[arg(long, value_parser = parse_scenario())]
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
    if !s.is_single() {
        return compare_multi(a, &s);
    }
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
            outln!(
                "\nsample-rate sweep: rel. RMS error\n{:>7} {:>9} {}",
                "kHz",
                "spp(N)",
                labels
                    .iter()
                    .map(|l| format!("{l:>14}"))
                    .collect::<String>()
            );
            for (khz, spp, sc) in &rate_rows {
                outln!(
                    "{khz:>7} {spp:>9.2} {}",
                    sc.iter()
                        .map(|r| format!("{:>14}", cell(r.rel_rms)))
                        .collect::<String>()
                );
            }
            outln!(
                "\nnoise sweep at dt = {} s: rel. RMS error\n{:>16} {}",
                base.dt,
                "noise/peak",
                labels
                    .iter()
                    .map(|l| format!("{l:>14}"))
                    .collect::<String>()
            );
            for (rel, sc) in &noise_rows {
                outln!(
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
        outln!(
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
    outln!(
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
    outln!("{:<48} {:>9} {:>10}", "estimator", "rel_rms", "peak_error");
    for r in rows {
        outln!(
            "{:<48} {:>9} {:>10}",
            r.label,
            cell(r.rel_rms),
            cell(r.peak_error)
        );
    }
    if hammer {
        outln!(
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
            outln!("  {:<46} {}", r.label, cells.join(" | "));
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

/// One estimator's scores on a record of several gauges, load by load.
#[derive(Clone, Debug, serde::Serialize)]
struct LoadScores {
    label: String,
    /// Each load's score, by name (`force`, `moment`).
    loads: std::collections::BTreeMap<&'static str, Score>,
}

impl LoadScores {
    /// The criterion the best fixed alpha is chosen by: the loads' relative errors summed.
    fn total(&self) -> f64 {
        self.loads.values().map(|s| s.rel_rms).sum()
    }
}

/// Scores every estimator on a several-gauge record (as [`score_all`] does for one
/// gauge); the last row is eq. (12) at its best fixed alpha, by the true loads.
fn score_all_multi(
    s: &SensorConfig,
    model: &MultiModel,
    r: &MultiRecord,
    dt: f64,
    hammer: bool,
) -> Vec<LoadScores> {
    let row = |label: String, est: &[Vec<f64>]| LoadScores {
        loads: s
            .loads
            .iter()
            .enumerate()
            .map(|(l, load)| {
                let impacts = hammer && *load == Load::Force;
                let sc = score(&label, &r.loads[l], &r.loads[l], &est[l], dt, impacts);
                (load.name(), sc)
            })
            .collect(),
        label,
    };
    let mut rows = Vec::new();
    for e in estimators(s) {
        match estimate_with(s, e, model, dt, &r.strain) {
            Ok((est, json)) => {
                let label = match json["alpha"].as_f64() {
                    Some(a) if e == Estimator::SeedAuto => format!("eq. (12), alpha auto ({a:.3})"),
                    _ => e.label(),
                };
                rows.push(row(label, &est));
            }
            Err(why) => rows.push(LoadScores {
                label: format!("{} (refused: {why})", e.label()),
                loads: s
                    .loads
                    .iter()
                    .map(|l| {
                        let refused = Score {
                            label: String::new(),
                            rel_rms: f64::NAN,
                            peak_error: f64::NAN,
                            impacts: Vec::new(),
                        };
                        (l.name(), refused)
                    })
                    .collect(),
            }),
        }
    }
    let best = crate::estimate::theta::alpha::alpha_grid()
        .into_iter()
        .step_by(2)
        .filter(|a| *a <= 1024.0)
        .filter_map(|alpha| {
            let (est, _) =
                estimate_with(s, Estimator::Seed { alpha }, model, dt, &r.strain).ok()?;
            Some((alpha, row(String::new(), &est)))
        })
        .min_by(|a, b| a.1.total().total_cmp(&b.1.total()));
    if let Some((alpha, mut sc)) = best {
        sc.label = format!("eq. (12), best fixed alpha ({alpha:.3}; oracle)");
        rows.push(sc);
    }
    rows
}

/// `compare` with several gauges or the moment: the several-gauge rig, every estimator
/// scored load by load, and the sweeps of sample rate and of the gauges' A/D resolution.
fn compare_multi(a: &CompareArgs, s: &SensorConfig) -> Result<()> {
    let record = |rig_args: &RigArgs| -> Result<(MultiRecord, f64, usize)> {
        let (plant, rig) = rig_args.settings().several(a.scenario, s)?;
        Ok((rig.record(&plant)?, rig.dt, plant.modes()))
    };
    let inverse = model(s, s.modes)?;
    let hammer = a.scenario == Scenario::Hammer;
    let (base, dt, plant_modes) = record(&a.rig)?;
    let rows = score_all_multi(s, &inverse, &base, dt, hammer);
    let w_n = inverse.omega[inverse.modes() - 1];
    let loads: Vec<&str> = s.loads.iter().map(|l| l.name()).collect();
    let mut json = serde_json::json!({
        "scenario": a.scenario,
        "beam": s.beam_json(),
        "gauges": s.gauges,
        "loads": loads,
        "modes": s.modes,
        "plant_modes": plant_modes,
        "dt": dt,
        "samples_per_period_of_mode_n": 2.0 * std::f64::consts::PI / (w_n * dt),
        "estimators": rows,
    });
    if !a.json {
        outln!(
            "compare {}: {} beam, {} gauges at {:?} m, loads {}, {plant_modes}-mode truth, \
             {}-mode model, dt = {dt} s",
            a.scenario.name(),
            s.preset.name,
            s.gauges.len(),
            s.gauges.iter().map(|g| g.position).collect::<Vec<_>>(),
            loads.join(", "),
            s.modes,
        );
        print_load_table(&rows, &loads);
    }
    if !a.no_sweep {
        let mut rate_rows = Vec::new();
        for khz in [1.0, 2.0, 5.0, 10.0, 20.0] {
            let rig = RigArgs {
                dt: Some(1e-3 / khz),
                ..a.rig.clone()
            };
            let (r, dt, _) = record(&rig)?;
            rate_rows.push((khz, score_all_multi(s, &inverse, &r, dt, false)));
        }
        let mut bits_rows = Vec::new();
        for bits in [8, 12, 16, 20] {
            let rig = RigArgs {
                adc_bits: Some(bits),
                ..a.rig.clone()
            };
            let (r, dt, _) = record(&rig)?;
            bits_rows.push((bits, score_all_multi(s, &inverse, &r, dt, false)));
        }
        if !a.json {
            for (name, sweep) in [
                (
                    "sample-rate sweep [kHz]",
                    &rate_rows
                        .iter()
                        .map(|(k, r)| (format!("{k}"), r))
                        .collect::<Vec<_>>(),
                ),
                (
                    "A/D sweep [bits]",
                    &bits_rows
                        .iter()
                        .map(|(b, r)| (format!("{b}"), r))
                        .collect::<Vec<_>>(),
                ),
            ] {
                outln!("\n{name}: rel. RMS error, the loads summed");
                outln!(
                    "{:>7} {}",
                    "",
                    rows.iter()
                        .map(|r| format!("{:>14}", short(&r.label)))
                        .collect::<String>()
                );
                for (x, rows) in sweep {
                    outln!(
                        "{x:>7} {}",
                        rows.iter()
                            .map(|r| format!("{:>14}", cell(r.total())))
                            .collect::<String>()
                    );
                }
            }
        }
        json["sample_rate_sweep"] = serde_json::json!(
            rate_rows
                .iter()
                .map(|(khz, sc)| serde_json::json!({"khz": khz, "estimators": sc}))
                .collect::<Vec<_>>()
        );
        json["adc_bits_sweep"] = serde_json::json!(
            bits_rows
                .iter()
                .map(|(bits, sc)| serde_json::json!({"adc_bits": bits, "estimators": sc}))
                .collect::<Vec<_>>()
        );
    }
    if a.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&json).expect("JSON of finite values")
        );
    }
    Ok(())
}

/// The text table: one row per estimator, rel. RMS and peak error of each load.
fn print_load_table(rows: &[LoadScores], loads: &[&str]) {
    out!("{:<48}", "estimator");
    for l in loads {
        out!(" {:>13} {:>13}", format!("{l} rel_rms"), "peak_error");
    }
    outln!();
    for r in rows {
        out!("{:<48}", r.label);
        for l in loads {
            let sc = &r.loads[l];
            out!(" {:>13} {:>13}", cell(sc.rel_rms), cell(sc.peak_error));
        }
        outln!();
    }
}
