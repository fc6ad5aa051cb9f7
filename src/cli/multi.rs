//! `simulate` and `invert` with several gauges or the moment: the Kalman filter for
//! p gauges and m loads (the default) or eq. (12) (`--estimator seed`, fixed alpha),
//! beside the least-squares quasi-static solve.

use crate::app::config::SensorConfig;
use crate::app::invert::{estimate, model, quasi_static};
use crate::error::{Error, Result};
use crate::rig::multi::MultiRig;
use crate::rig::{Metrics, impact_errors, metrics};
use crate::validate::Bound;

fn names(s: &SensorConfig, suffix: &str) -> Vec<String> {
    s.loads
        .iter()
        .map(|l| format!("{}{suffix}", l.name()))
        .collect()
}

/// What `simulate` hands over: the checked rig, the moment amplitude flag, the scenario
/// and the outputs.
pub struct SimulateMulti<'a> {
    pub scenario: crate::rig::Scenario,
    pub base: crate::rig::Rig,
    pub moment_amplitude: Option<f64>,
    /// Whether --noise, --adc-range or --force-adc-bits were given.
    pub single_gauge_flags: bool,
    pub json: bool,
    pub csv: Option<&'a std::path::Path>,
    pub plot: Option<&'a std::path::Path>,
}

/// The several-gauge rig of the setup: its plant (`base.plant_modes` modes) and how it
/// records (`scenario` on the force, the moment drive at `moment_amplitude` [N m], default
/// 0.1 x amplitude x L).
pub fn multi_rig(
    s: &SensorConfig,
    base: crate::rig::Rig,
    scenario: crate::rig::Scenario,
    moment_amplitude: Option<f64>,
    single_gauge_flags: bool,
) -> Result<(crate::model::multi::MultiModel, MultiRig)> {
    let plant = model(s, base.plant_modes)?;
    let t1 = 2.0 * std::f64::consts::PI / plant.omega[0];
    let moment_amplitude = Bound::open(-f64::MAX, f64::MAX).check(
        "--moment-amplitude",
        moment_amplitude.unwrap_or(0.1 * base.amplitude * s.beam.length),
        "N m",
    )?;
    if single_gauge_flags {
        return Err(Error::Refused(
            "with several gauges the rig's noise is half an LSB of each gauge's A/D \
             (--adc-bits), scaled to its own peak; --noise, --adc-range and --force-adc-bits \
             are the single gauge's"
                .into(),
        ));
    }
    let rig = MultiRig {
        force_scenario: scenario,
        dt: base.dt,
        duration: base.duration.unwrap_or(scenario.default_periods() * t1),
        force_amplitude: base.amplitude,
        moment_amplitude,
        adc_bits: base.adc_bits,
        seed: base.seed,
    };
    Ok((plant, rig))
}

/// `simulate` with several gauges or the moment.
pub fn simulate(a: &SimulateMulti, s: &SensorConfig) -> Result<()> {
    let (plant, rig) = multi_rig(
        s,
        a.base,
        a.scenario,
        a.moment_amplitude,
        a.single_gauge_flags,
    )?;
    let inverse = model(s, s.modes)?;
    let rec = rig.record(&plant)?;
    let (est, estimator) = estimate(s, &inverse, rig.dt, &rec.strain)?;
    let quasi = quasi_static(&inverse, &rec.strain)?;
    let score = |e: &[f64], t: &[f64]| -> Metrics { metrics(t, e, 0) };
    let mut per_load = serde_json::Map::new();
    for (l, load) in s.loads.iter().enumerate() {
        per_load.insert(
            load.name().into(),
            serde_json::json!({
                "dynamic": score(&est[l], &rec.loads[l]),
                "quasi_static": score(&quasi[l], &rec.loads[l]),
            }),
        );
    }
    let impacts = match s.loads.iter().position(|l| l.name() == "force") {
        Some(f) if a.scenario == crate::rig::Scenario::Hammer => {
            impact_errors(&rec.loads[f], &est[f], rig.dt)
        }
        _ => Vec::new(),
    };
    if let Some(path) = a.csv {
        let mut header: Vec<String> = vec!["time".into()];
        header.extend(names(s, ""));
        header.extend((1..=rec.strain.len()).map(|i| format!("strain_{i}")));
        header.extend(names(s, "_dynamic"));
        header.extend(names(s, "_quasi_static"));
        let mut columns: Vec<&[f64]> = vec![&rec.time];
        columns.extend(rec.loads.iter().map(|v| v.as_slice()));
        columns.extend(rec.strain.iter().map(|v| v.as_slice()));
        columns.extend(est.iter().map(|v| v.as_slice()));
        columns.extend(quasi.iter().map(|v| v.as_slice()));
        let header: Vec<&str> = header.iter().map(|h| h.as_str()).collect();
        super::console::write_table(path, &header, &columns)?;
    }
    if let Some(path) = a.plot {
        let panels: Vec<crate::io::plot::Panel> = s
            .loads
            .iter()
            .enumerate()
            .map(|(l, load)| {
                let series = |name: &str, y: &[f64]| crate::io::plot::Series {
                    name: name.into(),
                    x: rec.time.clone(),
                    y: y.to_vec(),
                };
                let unit = if load.name() == "force" { "N" } else { "N m" };
                crate::io::plot::Panel {
                    title: format!(
                        "tip {} from {} gauges ({} scenario)",
                        load.name(),
                        s.gauges.len(),
                        a.scenario.name()
                    ),
                    xlabel: "time [s]".into(),
                    ylabel: format!("{} [{unit}]", load.name()),
                    series: vec![
                        series("true", &rec.loads[l]),
                        series("dynamic", &est[l]),
                        series("quasi-static", &quasi[l]),
                    ],
                    ..crate::io::plot::Panel::default()
                }
            })
            .collect();
        super::write_text(path, &crate::io::plot::render(&panels))?;
    }
    let json = serde_json::json!({
        "scenario": a.scenario,
        "loads": names(s, ""),
        "gauges": s.gauges,
        "modes": s.modes,
        "plant_modes": plant.modes(),
        "dt": rig.dt,
        "samples": rec.time.len(),
        "moment_amplitude": rig.moment_amplitude,
        "noise": rec.noise,
        "estimator": estimator,
        "scores": per_load,
        "impacts": impacts,
    });
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&json).expect("finite"));
    } else {
        outln!(
            "{} on {} gauges, loads {}, N = {} (plant {}), dt = {} s, {} samples; {}",
            a.scenario.name(),
            s.gauges.len(),
            names(s, "").join(", "),
            s.modes,
            plant.modes(),
            rig.dt,
            rec.time.len(),
            json["estimator"]
        );
        outln!(
            "{:>14} {:>14} {:>10} {:>11}",
            "load",
            "estimate",
            "rel_rms",
            "peak_error"
        );
        for (name, v) in &per_load {
            for kind in ["dynamic", "quasi_static"] {
                outln!(
                    "{name:>14} {kind:>14} {:>10.4} {:>11.4}",
                    v[kind]["rel_rms"].as_f64().unwrap_or(f64::NAN),
                    v[kind]["peak_error"].as_f64().unwrap_or(f64::NAN)
                );
            }
        }
    }
    Ok(())
}
