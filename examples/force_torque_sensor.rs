//! A force/torque sensor from two strain gauges, end to end: design the pair on the steel
//! strip (the (h1, h2) grid for force and moment at N = 3), simulate a rig with both loads
//! (12-mode truth, hammer on the force, a slow moment with pulses, 2 kHz, 16-bit), invert
//! with the Kalman filter beside the quasi-static solve, and plot.
//! Writes target/force_torque/{pair.svg, loads.svg}.
//!
//! Run: `cargo run --release --example force_torque_sensor`

use dynfts::beam;
use dynfts::design::DesignSetup;
use dynfts::design::search::pair_search;
use dynfts::estimate::kalman::Kalman;
use dynfts::io::plot::{self, Panel, Series};
use dynfts::model::Damping;
use dynfts::model::multi::{Load, MultiModel};
use dynfts::rig::Scenario;
use dynfts::rig::multi::MultiRig;

fn rel_rms(est: &[f64], truth: &[f64]) -> f64 {
    let e: f64 = est.iter().zip(truth).map(|(a, b)| (a - b) * (a - b)).sum();
    (e / truth.iter().map(|b| b * b).sum::<f64>()).sqrt()
}

fn main() -> dynfts::Result<()> {
    let out = std::path::Path::new("target/force_torque");
    std::fs::create_dir_all(out).map_err(|e| dynfts::Error::Io(e.to_string()))?;
    let s = beam::steel();
    let loads = [Load::Force, Load::Moment];
    // 1. Design: both gauges on the top surface, every (h1, h2) with 2 % spacing and a
    // 3 % placement tolerance.
    let setup = DesignSetup {
        beam: s.beam,
        damping: Damping::Structural,
        strain_per_curvature: vec![s.strain_per_curvature; 2],
        loads: loads.to_vec(),
        modes: 3,
    };
    let found = pair_search(&setup, 80, 0.03, 0.02)?;
    let best = found.best.clone().ok_or_else(|| {
        dynfts::Error::Refused("no pair keeps its tolerance box admissible".into())
    })?;
    println!(
        "design: {:.1} % of the pairs are minimum phase, {:.1} % with their tolerance box; best h = {:.4}, {:.4} m, sigma_min {:.4e}",
        100.0 * found.admissible_fraction,
        100.0 * found.box_admissible_fraction,
        best.gauges[0].position,
        best.gauges[1].position,
        best.sigma_min
    );
    let grid = found.grid.as_ref().expect("a pair search has its grid");
    let heat = plot::heat_map(
        "sigma_min over (h1, h2): force and moment, N = 3, steel strip",
        ("h2 [m]", "h1 [m]"),
        &grid.positions,
        &grid.positions,
        &grid.sigma_min,
        &grid.admissible,
        Some((best.gauges[1].position, best.gauges[0].position)),
    );
    std::fs::write(out.join("pair.svg"), heat).map_err(|e| dynfts::Error::Io(e.to_string()))?;
    // 2. The rig: the 12-mode truth with the designed gauges.
    let plant = MultiModel::new(&s.beam, &best.gauges, &loads, 12, &Damping::Structural)?;
    let rig = MultiRig {
        force_scenario: Scenario::Hammer,
        dt: 0.0005,
        duration: 0.6,
        force_amplitude: 20.0,
        moment_amplitude: 0.4,
        adc_bits: Some(16),
        adc_range: None,
        noise: None,
        force_adc_bits: None,
        seed: 1,
    };
    let rec = rig.record(&plant)?;
    // 3. Invert: the Kalman filter on the 3-mode model, tuned from the record.
    let model = MultiModel::new(&s.beam, &best.gauges, &loads, 3, &Damping::Structural)?;
    let settings = Kalman::tune(&model, rig.dt, &rec.strain, None, 1)?;
    let est = Kalman::new(&model, rig.dt, settings)?.invert(&rec.strain);
    let qs = model.quasi_static_solver()?;
    let quasi: Vec<Vec<f64>> = (0..2)
        .map(|l| {
            (0..rec.time.len())
                .map(|j| qs[(l, 0)] * rec.strain[0][j] + qs[(l, 1)] * rec.strain[1][j])
                .collect()
        })
        .collect();
    let mut panels = Vec::new();
    for (l, (name, unit)) in [("force", "N"), ("moment", "N m")].iter().enumerate() {
        println!(
            "{name}: rel. RMS {:.4} (Kalman), {:.4} (quasi-static)",
            rel_rms(&est[l], &rec.loads[l]),
            rel_rms(&quasi[l], &rec.loads[l])
        );
        let series = |label: &str, y: &[f64]| Series {
            name: label.into(),
            x: rec.time.clone(),
            y: y.to_vec(),
        };
        panels.push(Panel {
            title: format!("tip {name} from two gauges (12-mode truth, 2 kHz, 16-bit)"),
            xlabel: "time [s]".into(),
            ylabel: format!("{name} [{unit}]"),
            series: vec![
                series("true", &rec.loads[l]),
                series("Kalman", &est[l]),
                series("quasi-static", &quasi[l]),
            ],
            ..Panel::default()
        });
    }
    std::fs::write(out.join("loads.svg"), plot::render(&panels))
        .map_err(|e| dynfts::Error::Io(e.to_string()))?;
    println!("wrote {}/{{pair.svg, loads.svg}}", out.display());
    Ok(())
}
