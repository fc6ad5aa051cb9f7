//! `dynfts compare`: every estimator and the quasi-static baseline on the same data, and
//! sweeps of sample rate and gauge noise (or A/D resolution). The flags become an
//! [`crate::app::compare::Request`]; its report is printed here.

use super::simulate::{RigArgs, parse_scenario};
use super::{ModelArgs, write_text};
use crate::app::compare::{LoadScores, OneGauge, Report, Request, Several};
use crate::error::{Error, Result};
use crate::estimate::theta::MAX_INVERTER_MODES;
use crate::io::plot::{self, Panel, Series};
use crate::rig::{HAMMER_IMPACTS, Scenario, Score, hammer_impact};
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
    let request = Request {
        scenario: a.scenario,
        rig: a.rig.settings(),
        sweep: !a.no_sweep,
    };
    let report = crate::app::compare::compare(&s, &request)?;
    if a.json {
        outln!("{}", super::pretty_json(&report));
    }
    match &report {
        Report::One(r) => {
            if !a.json {
                print_scores(a, &s, r);
            }
            if let Some(path) = &a.plot {
                let rows = r.sample_rate_sweep.as_deref().unwrap_or_default();
                let curves = curves(
                    &r.estimators,
                    rows,
                    |e| &e.label,
                    |row| (row.samples_per_period, &row.estimators),
                    |e| e.rel_rms,
                );
                plot_rates(a, &s, "", &curves, path)?;
            }
        }
        Report::Several(r) => {
            if !a.json {
                print_several(a, &s, r);
            }
            if let Some(path) = &a.plot {
                // The loads' relative errors summed, as the table's sweep shows them.
                let rows = r.sample_rate_sweep.as_deref().unwrap_or_default();
                let curves = curves(
                    &r.estimators,
                    rows,
                    |e| &e.label,
                    |row| (row.samples_per_period, &row.estimators),
                    |e| e.total(),
                );
                let what = format!(", {} errors summed", r.loads.join(" + "));
                plot_rates(a, &s, &what, &curves, path)?;
            }
        }
    }
    Ok(())
}

/// One curve per estimator over the sample-rate sweep's `rows`: (label, samples per
/// period, error). Labelled as the sweep's first row names them (the base record's
/// `estimators` when there is none), as the one-gauge plot always was.
fn curves<E, R>(
    estimators: &[E],
    rows: &[R],
    label: impl Fn(&E) -> &String,
    row: impl Fn(&R) -> (f64, &Vec<E>),
    error: impl Fn(&E) -> f64,
) -> Vec<(String, Vec<f64>, Vec<f64>)> {
    (0..estimators.len())
        .map(|i| {
            let name = rows
                .first()
                .map_or(label(&estimators[i]), |r| label(&row(r).1[i]));
            (
                name.clone(),
                rows.iter().map(|r| row(r).0).collect(),
                rows.iter().map(|r| error(&row(r).1[i])).collect(),
            )
        })
        .collect()
}

/// The error against samples per period of the highest mode, one curve per estimator
/// (label, samples per period, rel. RMS error); `what` names the error.
fn plot_rates(
    a: &CompareArgs,
    s: &crate::app::config::SensorConfig,
    what: &str,
    curves: &[(String, Vec<f64>, Vec<f64>)],
    path: &std::path::Path,
) -> Result<()> {
    let series = curves
        .iter()
        .map(|(name, spp, err)| Series {
            name: name.clone(),
            x: spp.iter().map(|v| v.log10()).collect(),
            y: err.iter().map(|e| e.max(1e-6).log10()).collect(),
        })
        .collect();
    let panel = Panel {
        title: format!(
            "{}: error against sampling (1-20 kHz), {}-mode model{what}",
            a.scenario.name(),
            s.modes
        ),
        xlabel: format!("log10 samples per period of mode {}", s.modes),
        ylabel: "log10 rel. RMS error".into(),
        series,
        ..Panel::default()
    };
    write_text(path, &plot::render(&[panel]))
}

/// The text tables of one gauge: the estimators' scores (and, for the hammer, per band
/// of width), then the sweeps.
fn print_scores(a: &CompareArgs, s: &crate::app::config::SensorConfig, r: &OneGauge) {
    let rows = &r.estimators;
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
        r.plant_modes,
        s.modes,
        r.dt,
        r.samples_per_period_of_mode_n,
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
    if a.scenario == Scenario::Hammer {
        outln!(
            "\nper band of pulse width: mean (worst) |peak ratio - 1|, mean (worst) |impulse ratio - 1|"
        );
        for row in rows {
            let cells: Vec<String> = bands
                .iter()
                .filter_map(|(lo, hi, name)| {
                    band(row, r.first_period, *lo, *hi).map(|b| {
                        format!(
                            "{name}: {:.3} ({:.3}), {:.3} ({:.3})",
                            b[0], b[2], b[1], b[3]
                        )
                    })
                })
                .collect();
            outln!("  {:<46} {}", row.label, cells.join(" | "));
        }
    }
    let (Some(rate_rows), Some(noise_rows)) = (&r.sample_rate_sweep, &r.noise_sweep) else {
        return;
    };
    let labels: Vec<String> = rows.iter().map(|r| short(&r.label)).collect();
    let heads = labels
        .iter()
        .map(|l| format!("{l:>14}"))
        .collect::<String>();
    let cells = |sc: &[Score]| {
        sc.iter()
            .map(|r| format!("{:>14}", cell(r.rel_rms)))
            .collect::<String>()
    };
    outln!(
        "\nsample-rate sweep: rel. RMS error\n{:>7} {:>9} {heads}",
        "kHz",
        "spp(N)"
    );
    for row in rate_rows {
        outln!(
            "{:>7} {:>9.2} {}",
            row.khz,
            row.samples_per_period,
            cells(&row.estimators)
        );
    }
    outln!(
        "\nnoise sweep at dt = {} s: rel. RMS error\n{:>16} {heads}",
        r.dt,
        "noise/peak"
    );
    for row in noise_rows {
        outln!(
            "{:>16e} {}",
            row.noise_over_peak_strain,
            cells(&row.estimators)
        );
    }
}

/// The text tables of several gauges: the estimators' scores load by load, the sweeps.
fn print_several(a: &CompareArgs, s: &crate::app::config::SensorConfig, r: &Several) {
    let plant_modes = r.plant_modes;
    let dt = r.dt;
    outln!(
        "compare {}: {} beam, {} gauges at {:?} m, loads {}, {plant_modes}-mode truth, \
         {}-mode model, dt = {dt} s",
        a.scenario.name(),
        s.preset.name,
        s.gauges.len(),
        s.gauges.iter().map(|g| g.position).collect::<Vec<_>>(),
        r.loads.join(", "),
        s.modes,
    );
    print_load_table(&r.estimators, &r.loads);
    let (Some(rate_rows), Some(bits_rows)) = (&r.sample_rate_sweep, &r.adc_bits_sweep) else {
        return;
    };
    let rates: Vec<(String, &Vec<LoadScores>)> = rate_rows
        .iter()
        .map(|row| (format!("{}", row.khz), &row.estimators))
        .collect();
    let bits: Vec<(String, &Vec<LoadScores>)> = bits_rows
        .iter()
        .map(|row| (format!("{}", row.adc_bits), &row.estimators))
        .collect();
    for (name, sweep) in [
        ("sample-rate sweep [kHz]", &rates),
        ("A/D sweep [bits]", &bits),
    ] {
        outln!("\n{name}: rel. RMS error, the loads summed");
        outln!(
            "{:>7} {}",
            "",
            r.estimators
                .iter()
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
