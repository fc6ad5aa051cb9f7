//! Reproduces the seed's Figs. 4-7 on the unit beam: forces F1 and F2, the strain of a
//! 4-mode plant at h = 0.5, the 3-mode inverse with alpha = 1/2, and F2 again with a
//! larger alpha. Prints the paper's claims beside ours; writes target/paper/fig4-7.svg.
//!
//! Run: `cargo run --release --example paper_simulations`

use dynfts::beam;
use dynfts::estimate::theta::{Inverter, quasi_static_force};
use dynfts::io::plot::{self, Panel, Series};
use dynfts::model::ModalModel;
use dynfts::model::sampled::{Hold, Plant};
use dynfts::rig::{Scenario, metrics};

fn main() -> dynfts::Result<()> {
    let out = std::path::Path::new("target/paper");
    std::fs::create_dir_all(out).map_err(|e| dynfts::Error::Io(e.to_string()))?;
    let p = beam::unit();
    let (h, tau) = (0.5, p.sample_period);
    let plant_model = ModalModel::new(&p.beam, h, 1.0, 4)?;
    let inverse = ModalModel::new(&p.beam, h, 1.0, 3)?;
    let t1 = 2.0 * std::f64::consts::PI / p.beam.natural_frequency(1);
    let n = (4.0 * t1 / tau) as usize;
    let time: Vec<f64> = (0..n).map(|j| j as f64 * tau).collect();
    let line = |name: &str, y: &[f64]| Series {
        name: name.into(),
        x: time.clone(),
        y: y.to_vec(),
    };
    let mut fig4 = Vec::new();
    let mut fig5 = Vec::new();
    let mut fig6 = Vec::new();
    for s in [Scenario::F1, Scenario::F2] {
        let force: Vec<f64> = time.iter().map(|t| s.force(*t, t1, 1.0)).collect();
        let strain = Plant::new(&plant_model, tau, Hold::First)?.simulate(&force);
        let est = Inverter::new(&inverse, tau, 0.5)?.invert(&strain);
        let qs: Vec<f64> = strain
            .iter()
            .map(|y| quasi_static_force(&inverse, *y))
            .collect();
        let (md, mq) = (metrics(&force, &est, 0), metrics(&force, &qs, 0));
        println!(
            "{}: 4-mode plant, 3-mode inverse, alpha = 1/2: dynamic rel. RMS {:.3} (peak {:.3}), quasi-static {:.3}",
            s.name(),
            md.rel_rms,
            md.peak_error,
            mq.rel_rms
        );
        match s {
            Scenario::F1 => println!(
                "  paper: F1 well reconstructed despite the mismatch   ours: error {:.1}x below quasi-static",
                mq.rel_rms / md.rel_rms
            ),
            _ => println!(
                "  paper: impulse-like spike at the jump               ours: peak error {:.2} x the jump",
                md.peak_error
            ),
        }
        fig4.push(line(&format!("{} [N]", s.name()), &force));
        fig5.push(line(&format!("strain, {}", s.name()), &strain));
        fig6.push(Panel {
            title: format!(
                "Fig. 6: {} reconstructed, 3-mode inverse, alpha = 1/2",
                s.name()
            ),
            xlabel: "time [s]".into(),
            ylabel: "force [N]".into(),
            series: vec![
                line("true", &force),
                line("eq. (12)", &est),
                line("quasi-static", &qs),
            ],
            ..Panel::default()
        });
        if s == Scenario::F2 {
            let alpha = 5.0;
            let smooth = Inverter::new(&inverse, tau, alpha)?.invert(&strain);
            let ms = metrics(&force, &smooth, 0);
            println!(
                "  paper: a larger alpha low-passes the spike (Fig. 7)   ours: alpha = {alpha}: peak error {:.2} (from {:.2}), rel. RMS {:.3}",
                ms.peak_error, md.peak_error, ms.rel_rms
            );
            let fig7 = Panel {
                title: format!("Fig. 7: F2 with alpha = {alpha}"),
                xlabel: "time [s]".into(),
                ylabel: "force [N]".into(),
                series: vec![
                    line("true", &force),
                    line(&format!("eq. (12), alpha = {alpha}"), &smooth),
                ],
                ..Panel::default()
            };
            std::fs::write(out.join("fig7.svg"), plot::render(&[fig7]))
                .map_err(|e| dynfts::Error::Io(e.to_string()))?;
        }
    }
    let panel = |title: &str, ylabel: &str, series: Vec<Series>| Panel {
        title: title.into(),
        xlabel: "time [s]".into(),
        ylabel: ylabel.into(),
        series,
        ..Panel::default()
    };
    let write = |name: &str, panels: &[Panel]| {
        std::fs::write(out.join(name), plot::render(panels))
            .map_err(|e| dynfts::Error::Io(e.to_string()))
    };
    write(
        "fig4.svg",
        &[panel("Fig. 4: forces F1 and F2", "force [N]", fig4)],
    )?;
    write(
        "fig5.svg",
        &[panel(
            "Fig. 5: strain at h = 0.5, 4-mode plant",
            "strain [1]",
            fig5,
        )],
    )?;
    write("fig6.svg", &fig6)?;
    println!("wrote {}/fig4.svg .. fig7.svg", out.display());
    Ok(())
}
