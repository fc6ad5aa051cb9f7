//! The automatic alpha of eq. (12) for several gauges, on a rig it shares nothing with:
//! the finite-element beam of `fe_beam` (40 elements, a stiff clamp, 10- to 16-bit
//! gauges), recorded at two gauges on opposite faces. The choice never sees the force;
//! it must land near the alpha that the true force says is best.

mod common;
mod fe_beam;

use dynfts::estimate::theta::alpha::{alpha_grid, choose_alpha_multi};
use dynfts::estimate::theta::multi::MultiTheta;
use dynfts::model::Damping;
use dynfts::model::multi::{Gauge, Load, MultiModel};
use fe_beam::{FeBeam, Recording};

const GAUGES: [(f64, f64); 2] = [(0.3, 1.0), (0.7, -0.8)];

/// The unit beam (L = EI = m = 1) as 40 finite elements on a clamp 10^6 times stiffer
/// than the beam, damped mode by mode as the model is.
fn fe_beam(h: f64, c: f64) -> FeBeam {
    let unit = dynfts::beam::unit().beam;
    FeBeam {
        length: 1.0,
        ei: 1.0,
        mass_per_length: 1.0,
        clamp_translation: 1e6,
        clamp_rotation: 1e6,
        tip_mass: 0.0,
        tip_inertia: 0.0,
        elements: 40,
        h,
        c,
        ratios: (1..=8).map(|k| unit.damping_ratio(k)).collect(),
    }
}

/// The FE beam's record at each gauge (the same motion, each gauge its own noise) and
/// the true force: smooth half-sine loads of 0.6 to 1.5 first periods.
fn record(bits: u32) -> (f64, Vec<Vec<f64>>, Vec<f64>) {
    let rate = 1000.0;
    let impacts = vec![(1.0, 0.8, 1.0), (3.5, 0.3, -0.7), (6.0, 0.5, 0.8)];
    let mut strain = Vec::new();
    let mut force = Vec::new();
    for (i, (h, c)) in GAUGES.iter().enumerate() {
        let r = fe_beam(*h, *c).record(&Recording {
            rate,
            duration: 10.0,
            impacts: impacts.clone(),
            strain_bits: bits,
            force_bits: 16,
            strain_offset: 0.0,
            strain_drift: 0.0,
            force_offset: 0.0,
            seed: i as u64 + 1,
        });
        strain.push(r.strain);
        force = r.force;
    }
    (1.0 / rate, strain, force)
}

fn model() -> MultiModel {
    let gauges: Vec<Gauge> = GAUGES
        .iter()
        .map(|(h, c)| Gauge {
            position: *h,
            strain_per_curvature: *c,
        })
        .collect();
    let unit = dynfts::beam::unit().beam;
    MultiModel::new(&unit, &gauges, &[Load::Force], 3, &Damping::Structural).unwrap()
}

#[test]
fn the_choice_lands_near_the_best_alpha_the_true_force_knows() {
    let model = model();
    for bits in [10, 12, 16] {
        let (dt, strain, force) = record(bits);
        let error = |alpha: f64| {
            MultiTheta::new(&model, dt, alpha)
                .ok()
                .map(|t| common::rel_rms(&t.invert(&strain)[0], &force))
        };
        let (best_alpha, best) = alpha_grid()
            .into_iter()
            .filter_map(|a| error(a).map(|e| (a, e)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        let choice = choose_alpha_multi(&model, dt, &strain, None).unwrap();
        let auto = error(choice.alpha).unwrap();
        eprintln!(
            "{bits} bits: best alpha {best_alpha:.3} error {best:.4}; auto {:.3} error {auto:.4}; alpha 1/2 {:.4}",
            choice.alpha,
            error(0.5).unwrap()
        );
        assert!(auto <= 1.25 * best, "{bits} bits: auto {auto} best {best}");
        assert_eq!(choice.noise.len(), 2);
        assert!(choice.predicted_rms_error[0].is_finite());
    }
}

#[test]
fn more_noise_calls_for_more_alpha() {
    let model = model();
    let (dt, strain, _) = record(12);
    let at = |sigma: Option<f64>| choose_alpha_multi(&model, dt, &strain, sigma).unwrap();
    // From the record's own noise (its quantisation, found by the choice) to ten times it.
    let own = at(None);
    let sigma = own.noise[0].sigma.max(own.noise[1].sigma);
    let (quiet, loud) = (at(Some(sigma)), at(Some(10.0 * sigma)));
    assert!(loud.alpha > quiet.alpha, "{} {}", loud.alpha, quiet.alpha);
    assert!(loud.predicted_rms_error[0] > quiet.predicted_rms_error[0]);
    // Too short a record is refused, not guessed at.
    let short: Vec<Vec<f64>> = strain.iter().map(|s| s[..100].to_vec()).collect();
    assert!(choose_alpha_multi(&model, dt, &short, None).is_err());
}

#[test]
fn the_cli_takes_alpha_auto_with_two_gauges_and_both_loads() {
    let run = |alpha: &str| -> serde_json::Value {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_dynfts"))
            .args([
                "simulate",
                "--beam",
                "unit",
                "--scenario",
                "f1",
                "--duration",
                "20",
                "--gauge-position",
                "0.3,0.7",
                "--loads",
                "force,moment",
                "--adc-bits",
                "12",
                "--json",
                "--alpha",
                alpha,
            ])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    // The sum of both loads' relative errors, the criterion's own measure.
    let score = |v: &serde_json::Value| -> f64 {
        ["force", "moment"]
            .iter()
            .map(|l| v["scores"][l]["dynamic"]["rel_rms"].as_f64().unwrap())
            .sum()
    };
    let auto = run("auto");
    let e = &auto["estimator"];
    assert_eq!(
        e["alpha_auto"]["predicted_rms_error"]
            .as_array()
            .unwrap()
            .len(),
        2
    );
    assert!(e["alpha"].as_f64().unwrap() > 1.0, "{e}");
    let best = ["1", "2", "4", "8", "16", "32", "64"]
        .iter()
        .map(|a| score(&run(a)))
        .fold(f64::INFINITY, f64::min);
    assert!(
        score(&auto) <= 1.2 * best,
        "auto {} best {best}",
        score(&auto)
    );
}
