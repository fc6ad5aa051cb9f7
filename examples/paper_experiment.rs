//! The seed's experiment end to end (Section 6, Figs. 8-10): tap, fit, deploy.
//!
//! 1. Simulate the rig: the steel beam with 12 modes as truth, a train of nine half-sine
//!    hammer impacts of 0.6-4 ms, 12-bit A/D on force and strain, gauge noise.
//! 2. Identify EI, xi and c from the record, given L, m and h (as the seed did).
//! 3. Invert the strain with 3 modes from the fitted parameters, at alpha = 1/2 and with
//!    the automatic alpha.
//! 4. Compare with the hammer force impact by impact: peak and impulse ratios by pulse
//!    length, and the improvement over the quasi-static estimate.
//!
//! Writes target/paper/fig8.svg (hammer force), fig9.svg (measured against predicted
//! strain) and fig10.svg (estimated against hammer force).
//!
//! Run: `cargo run --release --example paper_experiment`

use dynfts::beam;
use dynfts::estimate::theta::alpha::choose_alpha;
use dynfts::estimate::theta::{Inverter, quasi_static_force};
use dynfts::identification::{Known, identify};
use dynfts::io::plot::{self, Panel, Series};
use dynfts::model::ModalModel;
use dynfts::rig::{
    HAMMER_IMPACTS, ImpactError, Rig, Scenario, hammer_impact, impact_errors, metrics,
};

/// Mean |ratio - 1| of the impacts whose pulse width falls in [lo, hi) seconds.
fn band_error(
    impacts: &[ImpactError],
    widths: &[f64],
    lo: f64,
    hi: f64,
    peak: bool,
) -> (usize, f64) {
    let sel: Vec<f64> = impacts
        .iter()
        .zip(widths)
        .filter(|(_, w)| **w >= lo && **w < hi)
        .map(|(i, _)| if peak { i.peak_ratio } else { i.impulse_ratio })
        .collect();
    let n = sel.len();
    (
        n,
        sel.iter().map(|r| (r - 1.0).abs()).sum::<f64>() / n.max(1) as f64,
    )
}

fn main() -> dynfts::Result<()> {
    let out = std::path::Path::new("target/paper");
    std::fs::create_dir_all(out).map_err(|e| dynfts::Error::Io(e.to_string()))?;
    let steel = beam::steel();
    let (h, c) = (steel.gauge_position, steel.strain_per_curvature);

    // 1. The rig.
    let rig = Rig::defaults(Scenario::Hammer);
    let r = rig.record(Scenario::Hammer, &steel.beam, h, c)?;
    let (adc, fadc) = (r.adc.expect("12-bit"), r.force_adc.expect("12-bit"));
    println!(
        "rig: steel beam L = {} m, {} true modes, h = {h} m, {} samples at {} Hz, strain A/D {} bits (LSB {:.2e}), force A/D {} bits (LSB {:.3} N), gauge noise {:.2e}",
        steel.beam.length,
        r.plant_modes,
        r.strain.len(),
        1.0 / r.dt,
        adc.bits,
        adc.lsb(),
        fadc.bits,
        fadc.lsb(),
        r.noise
    );

    // 2. Identification from what a user has: the recorded force and strain.
    let known = Known {
        length: steel.beam.length,
        mass_per_length: steel.beam.mass_per_length,
        gauge_position: h,
        modes: 3,
    };
    let fit = identify(&known, r.dt, &r.force_measured, &r.strain, None)?;
    let (p, se) = (fit.parameters, fit.standard_errors);
    let pct = |a: f64, b: f64| 100.0 * (a / b - 1.0);
    println!(
        "\nidentification (3 modes, from the default start), estimate +/- standard error (error vs truth):"
    );
    println!(
        "  EI = {:.5e} +/- {:.1e} N m^2 ({:+.3} %)",
        p.ei,
        se.ei,
        pct(p.ei, steel.beam.ei)
    );
    println!(
        "  xi = {:.5e} +/- {:.1e} N m^2 s ({:+.2} %)",
        p.damping,
        se.damping,
        pct(p.damping, steel.beam.damping)
    );
    println!(
        "  c  = {:.5e} +/- {:.1e} m ({:+.3} %)",
        p.strain_per_curvature,
        se.strain_per_curvature,
        pct(p.strain_per_curvature, c)
    );
    println!(
        "  strain prediction: normalised RMS {:.4} ({} iterations)",
        fit.normalised_rms, fit.iterations
    );
    let truth3 = ModalModel::new(&steel.beam, h, c, 3)?;
    let exact_static = c * (steel.beam.length - h) / steel.beam.ei;
    println!(
        "  the 3-mode static gain is {:+.2} % off the beam's; the fit weighs the resonances, so c does not absorb it",
        pct(truth3.static_gain(), exact_static)
    );

    // 3. Inversion with the fitted model.
    let model = ModalModel::new(&fit.beam(&known), h, p.strain_per_curvature, 3)?;
    let choice = choose_alpha(&model, r.dt, &r.strain, None)?;
    let quasi: Vec<f64> = r
        .strain
        .iter()
        .map(|y| quasi_static_force(&model, *y))
        .collect();
    let q_imp = impact_errors(&r.force_measured, &quasi, r.dt);
    let mut estimates = Vec::new();
    for (label, alpha) in [("alpha = 1/2", 0.5), ("alpha auto", choice.alpha)] {
        let u = Inverter::new(&model, r.dt, alpha)?.invert(&r.strain);
        estimates.push((label, alpha, u));
    }
    println!(
        "\nautomatic alpha: {:.3} (noise {:.2e} from {:?})",
        choice.alpha, choice.noise.sigma, choice.noise.source
    );

    // 4. Per impact and per band; the widths are the scenario's own.
    let t1 = 2.0 * std::f64::consts::PI / steel.beam.natural_frequency(1);
    let widths: Vec<f64> = (0..HAMMER_IMPACTS)
        .map(|i| hammer_impact(i).width * t1)
        .collect();
    let bands = [
        (0.0005, 0.001, "0.5-1 ms"),
        (0.001, 0.002, "1-2 ms"),
        (0.002, 0.0051, "2-5 ms"),
    ];
    for (label, alpha, u) in &estimates {
        let m = metrics(&r.force, u, 0);
        let mq = metrics(&r.force, &quasi, 0);
        let imp = impact_errors(&r.force_measured, u, r.dt);
        println!(
            "\n{label} ({alpha:.3}): whole-record rel. RMS {:.3} (quasi-static {:.3}, {:.1}x better)",
            m.rel_rms,
            mq.rel_rms,
            mq.rel_rms / m.rel_rms
        );
        println!(
            "  {:>8} {:>8} {:>8} | {:>10} {:>10} | {:>10} {:>10}",
            "t [s]", "width[ms]", "peak [N]", "peak ratio", "impl ratio", "qs peak", "qs impl"
        );
        for ((d, q), w) in imp.iter().zip(&q_imp).zip(&widths) {
            println!(
                "  {:>8.4} {:>8.1} {:>8.2} | {:>10.3} {:>10.3} | {:>10.3} {:>10.3}",
                d.time,
                w * 1e3,
                d.peak,
                d.peak_ratio,
                d.impulse_ratio,
                q.peak_ratio,
                q.impulse_ratio
            );
        }
        for (lo, hi, name) in bands {
            let (n, pe) = band_error(&imp, &widths, lo, hi, true);
            let (_, ie) = band_error(&imp, &widths, lo, hi, false);
            let (_, qpe) = band_error(&q_imp, &widths, lo, hi, true);
            let (_, qie) = band_error(&q_imp, &widths, lo, hi, false);
            println!(
                "  {name:>8} ({n} impacts): mean |peak ratio - 1| {pe:.3} (quasi-static {qpe:.3}, {:.1}x), mean |impulse ratio - 1| {ie:.3} (quasi-static {qie:.3}, {:.1}x)",
                qpe / pe,
                qie / ie
            );
        }
    }
    println!(
        "\nnote: a pulse shorter than about 4 samples (2 ms here) cannot have its peak resolved by any\n\
         estimator at 2 kHz; and eq. (12) is backward Euler at omega_3 tau = {:.2}, which rings at\n\
         the modes it warps. The Kalman estimator (--estimator kalman; dynfts compare) addresses both.",
        model.omega[2] * r.dt
    );

    // Figures 8-10.
    let line = |name: &str, y: &[f64]| Series {
        name: name.into(),
        x: r.time.clone(),
        y: y.to_vec(),
    };
    let fig8 = Panel {
        title: "Fig. 8: hammer force (12-bit record)".into(),
        xlabel: "time [s]".into(),
        ylabel: "force [N]".into(),
        series: vec![line("hammer", &r.force_measured)],
        ..Panel::default()
    };
    let peak = r.strain.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let norm = |y: &[f64]| y.iter().map(|v| v / peak).collect::<Vec<_>>();
    let fig9 = Panel {
        title: format!(
            "Fig. 9: normalised strain, measured and predicted by the fitted 3-mode model (normalised RMS {:.3})",
            fit.normalised_rms
        ),
        xlabel: "time [s]".into(),
        ylabel: "strain / peak [1]".into(),
        series: vec![
            line("measured", &norm(&r.strain)),
            line("predicted", &norm(&fit.predicted)),
        ],
        ..Panel::default()
    };
    let mut series = vec![line("hammer", &r.force_measured)];
    for (label, _, u) in &estimates {
        series.push(line(&format!("estimate, {label}"), u));
    }
    series.push(line("quasi-static", &quasi));
    // The whole record, and a zoom on the 4 ms and the 1 ms impacts.
    let zoom = |panel: &Panel, lo: f64, hi: f64, what: &str| Panel {
        title: what.to_string(),
        series: panel
            .series
            .iter()
            .map(|s| {
                let (x, y): (Vec<f64>, Vec<f64>) =
                    s.x.iter()
                        .zip(&s.y)
                        .filter(|(t, _)| (lo..=hi).contains(*t))
                        .map(|(t, v)| (*t, *v))
                        .unzip();
                Series {
                    name: s.name.clone(),
                    x,
                    y,
                }
            })
            .collect(),
        ..panel.clone()
    };
    let fig10 = Panel {
        title: "Fig. 10: estimated against hammer force (3 modes, fitted parameters)".into(),
        xlabel: "time [s]".into(),
        ylabel: "force [N]".into(),
        series,
        ..Panel::default()
    };
    let fig9_zoom = zoom(&fig9, 0.98, 1.08, "Fig. 9, zoom on the 4 ms impact");
    let fig10_zooms = [
        zoom(
            &fig10,
            0.985,
            1.02,
            "Fig. 10: estimated against hammer force, 4 ms impact (3 fitted modes)",
        ),
        zoom(&fig10, 1.475, 1.51, "Fig. 10, the 1 ms impact"),
    ];
    for (name, panels) in [
        ("fig8", vec![fig8]),
        ("fig9", vec![fig9, fig9_zoom]),
        (
            "fig10",
            vec![fig10_zooms[0].clone(), fig10_zooms[1].clone()],
        ),
    ] {
        let path = out.join(format!("{name}.svg"));
        std::fs::write(&path, plot::render(&panels))
            .map_err(|e| dynfts::Error::Io(format!("{}: {e}", path.display())))?;
    }
    println!("\nwrote {}/fig8.svg, fig9.svg, fig10.svg", out.display());
    Ok(())
}
