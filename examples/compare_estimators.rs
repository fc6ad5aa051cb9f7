//! The estimators side by side (issue 8's report): the quasi-static baseline, the seed's
//! eq. (12) at alpha = 1/2 and at the automatic alpha, and the augmented Kalman filter, on
//! F1 and F2 (unit beam, 4-mode plant, 3-mode model, 1 kHz, 12-bit strain) and on the
//! hammer rig (12-mode steel truth, 2 kHz, 12-bit, fitted parameters), then a sweep of
//! the rig's sample rate from 1 to 20 kHz. Writes target/paper/estimators.svg: the error
//! against samples per period of the model's highest mode.
//!
//! Run: `cargo run --release --example compare_estimators`

use dynfts::beam;
use dynfts::estimate::{Estimator, estimate};
use dynfts::identification::{Known, identify};
use dynfts::io::plot::{self, Panel, Series};
use dynfts::model::ModalModel;
use dynfts::rig::score;
use dynfts::rig::{HAMMER_IMPACTS, Rig, RigRecord, Scenario, hammer_impact};

const ESTIMATORS: [Estimator; 4] = [
    Estimator::QuasiStatic,
    Estimator::Seed { alpha: 0.5 },
    Estimator::SeedAuto,
    Estimator::Kalman {
        lag: 1,
        noise_std: None,
        force_rate_std: None,
    },
];

fn table(
    name: &str,
    model: &ModalModel,
    r: &RigRecord,
    widths: Option<&[f64]>,
) -> dynfts::Result<Vec<f64>> {
    println!("\n{name}");
    println!(
        "  {:<30} {:>9} {:>10} {:>22}",
        "estimator", "rel_rms", "peak_error", "2-5 ms: worst peak/impulse"
    );
    let mut errors = Vec::new();
    for e in ESTIMATORS {
        let est = estimate(e, model, r.dt, &r.strain, None)?;
        let sc = score(
            &e.label(),
            &r.force,
            &r.force_measured,
            &est.force,
            r.dt,
            widths.is_some(),
        );
        let band = widths.map(|w| {
            let sel: Vec<_> = sc
                .impacts
                .iter()
                .zip(w)
                .filter(|(_, w)| (0.002..=0.005).contains(*w))
                .map(|(i, _)| ((i.peak_ratio - 1.0).abs(), (i.impulse_ratio - 1.0).abs()))
                .collect();
            let worst = sel
                .iter()
                .fold((0.0f64, 0.0f64), |m, s| (m.0.max(s.0), m.1.max(s.1)));
            format!("{:>10.3} {:>10.3}", worst.0, worst.1)
        });
        let label = match est.alpha {
            Some(a) if e == Estimator::SeedAuto => format!("eq. (12), alpha auto ({a:.2})"),
            _ => e.label(),
        };
        println!(
            "  {label:<30} {:>9.4} {:>10.4} {}",
            sc.rel_rms,
            sc.peak_error,
            band.unwrap_or_default()
        );
        errors.push(sc.rel_rms);
    }
    Ok(errors)
}

fn main() -> dynfts::Result<()> {
    let out = std::path::Path::new("target/paper");
    std::fs::create_dir_all(out).map_err(|e| dynfts::Error::Io(e.to_string()))?;
    let unit = beam::unit();
    let unit_model = ModalModel::new(&unit.beam, 0.5, 1.0, 3)?;
    for sc in [Scenario::F1, Scenario::F2] {
        let r = Rig {
            dt: 0.001,
            adc_bits: Some(12),
            ..Rig::defaults(sc)
        }
        .record(sc, &unit.beam, 0.5, 1.0)?;
        table(
            &format!("{} (unit beam, 1 kHz, 12-bit)", sc.name()),
            &unit_model,
            &r,
            None,
        )?;
    }

    // The hammer rig with the fitted model, then its sample-rate sweep.
    let steel = beam::steel();
    let (h, c) = (steel.gauge_position, steel.strain_per_curvature);
    let known = Known {
        length: steel.beam.length,
        mass_per_length: steel.beam.mass_per_length,
        gauge_position: h,
        modes: 3,
    };
    let t1 = 2.0 * std::f64::consts::PI / steel.beam.natural_frequency(1);
    let widths: Vec<f64> = (0..HAMMER_IMPACTS)
        .map(|i| hammer_impact(i).width * t1)
        .collect();
    let mut sweep = Vec::new();
    for khz in [1.0, 2.0, 5.0, 10.0, 20.0] {
        let r = Rig {
            dt: 1e-3 / khz,
            ..Rig::defaults(Scenario::Hammer)
        }
        .record(Scenario::Hammer, &steel.beam, h, c)?;
        let fit = identify(&known, r.dt, &r.force_measured, &r.strain, None)?;
        let model = fit.model(&known, 3)?;
        let spp = 2.0 * std::f64::consts::PI / (model.omega[2] * r.dt);
        let errors = table(
            &format!(
                "hammer rig at {khz} kHz ({spp:.2} samples per period of mode 3), fitted parameters"
            ),
            &model,
            &r,
            Some(&widths),
        )?;
        sweep.push((spp, errors));
    }
    let series = ESTIMATORS
        .iter()
        .enumerate()
        .map(|(i, e)| Series {
            name: e.label(),
            x: sweep.iter().map(|s| s.0.log10()).collect(),
            y: sweep.iter().map(|s| s.1[i].log10()).collect(),
        })
        .collect();
    let panel = Panel {
        title: "hammer rig, 1-20 kHz: rel. RMS force error against sampling".into(),
        xlabel: "log10 samples per period of mode 3".into(),
        ylabel: "log10 rel. RMS error".into(),
        series,
        ..Panel::default()
    };
    let path = out.join("estimators.svg");
    std::fs::write(&path, plot::render(&[panel]))
        .map_err(|e| dynfts::Error::Io(format!("{}: {e}", path.display())))?;
    println!("\nwrote {}", path.display());
    Ok(())
}
