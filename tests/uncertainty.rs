//! The Kalman filter's reported standard deviation on a rig dynfts's model does not
//! generate (tests/fe_beam: a finite-element strip on a compliant clamp with a tip cap,
//! measured-style damping, offsets and drift, 2 kHz, 16-bit), commissioned as the CLI
//! does it: the experimental modal model fitted on one hammer record, the filter tuned
//! by maximum likelihood on a second, whose true force is the reference.
//!
//! What the figure is: the filter's steady-state posterior under its own model (white
//! gauge noise, a random-walk force), widened where the normalised innovations say the
//! record departs from that model (inside impacts). Not in it: the identified
//! parameters' uncertainty (not propagated; issue 25).

mod common;
mod fe_beam;

use dynfts::estimate::{Estimator, estimate};
use dynfts::identification::modal::identify_modal;
use dynfts::model::ModalModel;
use fe_beam::{FeBeam, Recording};

fn record(impacts: Vec<(f64, f64, f64)>, offset: f64, seed: u64) -> Recording {
    Recording {
        rate: 2000.0,
        duration: 2.0,
        impacts,
        strain_bits: 16,
        force_bits: 16,
        strain_offset: offset,
        strain_drift: 0.0,
        force_offset: 0.0,
        seed,
    }
}

#[test]
fn the_reported_std_covers_the_errors_overall_and_inside_impacts() {
    let beam = FeBeam::steel_on_compliant_clamp();
    let tau = 1.0 / 2000.0;
    let one = record(
        vec![
            (0.10, 0.003, 15.0),
            (0.60, 0.002, 20.0),
            (1.10, 0.005, 12.0),
            (1.60, 0.004, 18.0),
        ],
        0.0,
        1,
    );
    let r1 = beam.record(&one);
    let fit = identify_modal(tau, &r1.force_measured, &r1.strain, 3, None).unwrap();
    let model = ModalModel::from_modes(&fit.modes, beam.h, 3).unwrap();
    let two = record(
        vec![
            (0.15, 0.0025, 18.0),
            (0.55, 0.0045, 10.0),
            (0.95, 0.002, 22.0),
            (1.35, 0.0035, 14.0),
            (1.75, 0.005, 16.0),
        ],
        0.0,
        101,
    );
    let r2 = beam.record(&two);
    let kalman = Estimator::Kalman {
        lag: 1,
        noise_std: None,
        force_rate_std: None,
    };
    let est = estimate(kalman, &model, tau, &r2.strain, None).unwrap();
    let sigma = est
        .force_std
        .clone()
        .expect("the Kalman filter reports its std");
    let n = r2.force.len();
    assert_eq!(sigma.len(), n);
    let coverage = |sigma: &dyn Fn(usize) -> f64, inside: bool| {
        let (mut within, mut all) = (0usize, 0usize);
        for j in (0..n).filter(|j| !inside || r2.force[*j] > 0.0) {
            all += 1;
            if (est.force[j] - r2.force[j]).abs() <= 2.0 * sigma(j) {
                within += 1;
            }
        }
        within as f64 / all as f64
    };
    let rms_force = (r2.force.iter().map(|f| f * f).sum::<f64>() / n as f64).sqrt();
    let mut sorted = sigma.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[n / 2];
    let (overall, impacts) = (
        coverage(&|j| sigma[j], false),
        coverage(&|j| sigma[j], true),
    );
    // The posterior alone, the floor of the widened sigma.
    let floor = sorted[0];
    let (plain, plain_impacts) = (coverage(&|_| floor, false), coverage(&|_| floor, true));
    let peak_sigma = sigma.iter().fold(0.0f64, |m, s| m.max(*s));
    eprintln!(
        "within 2 sigma: {:.1} % of the samples, {:.1} % inside impacts (the posterior \
         {floor:.4} N alone: {:.1} %, {:.1} %); median sigma {median:.4} N = {:.1} % of the \
         RMS force {rms_force:.3} N; largest sigma {peak_sigma:.3} N",
        100.0 * overall,
        100.0 * impacts,
        100.0 * plain,
        100.0 * plain_impacts,
        100.0 * median / rms_force
    );
    // Issue 25's acceptance: 85-99 % overall, at least 70 % inside impacts, and a median
    // sigma under 20 % of the RMS force (informative, not a blanket).
    assert!((0.85..=0.99).contains(&overall), "{overall}");
    assert!(impacts >= 0.70, "{impacts}");
    assert!(median < 0.2 * rms_force, "{median} vs {rms_force}");
    // The widening is what covers the impacts: the posterior alone does not.
    assert!(plain_impacts < 0.5, "{plain_impacts}");
    // Between impacts the record follows the model: there sigma is the posterior.
    assert!((median / floor - 1.0).abs() < 1e-12, "{median} vs {floor}");
}
