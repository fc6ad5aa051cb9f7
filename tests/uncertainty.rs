//! The Kalman filter's reported standard deviation on a rig dynfts's model does not
//! generate (tests/fe_beam: a finite-element strip on a compliant clamp with a tip cap,
//! measured-style damping, offsets and drift, 2 kHz, 16-bit), commissioned as the CLI
//! does it: the experimental modal model fitted on one hammer record, the filter tuned
//! by maximum likelihood on a second, whose true force is the reference.
//!
//! What the figure covers: the filter's steady-state posterior under its own model
//! (white gauge noise, a random-walk force). It does not cover model error or the
//! identified parameters' uncertainty (issue 25: not yet propagated).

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
fn the_posterior_std_covers_the_errors_overall_but_not_yet_inside_impacts() {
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
    let sigma = est.force_std.expect("the Kalman filter reports its std");
    let n = r2.force.len();
    let within = |range: &mut dyn Iterator<Item = usize>| {
        let (mut inside, mut all) = (0usize, 0usize);
        for j in range {
            all += 1;
            if (est.force[j] - r2.force[j]).abs() <= 2.0 * sigma {
                inside += 1;
            }
        }
        inside as f64 / all as f64
    };
    let overall = within(&mut (0..n));
    let impacts = within(&mut (0..n).filter(|j| r2.force[*j] > 0.0));
    let rms_force = (r2.force.iter().map(|f| f * f).sum::<f64>() / n as f64).sqrt();
    eprintln!(
        "sigma {sigma:.4} N ({:.1} % of the RMS force {rms_force:.3} N); |error| <= 2 sigma \
         on {:.1} % of the samples, {:.1} % inside impacts",
        100.0 * sigma / rms_force,
        100.0 * overall,
        100.0 * impacts
    );
    // Overall: 85-99 % within 2 sigma, and informative (under 20 % of the RMS force).
    // Measured: 96.6 %, sigma 17.4 % of the RMS force.
    assert!((0.85..=0.99).contains(&overall), "{overall}");
    assert!(sigma < 0.2 * rms_force, "{sigma} vs {rms_force}");
    // Inside impacts the errors are model error growing with the load, which a constant
    // posterior does not cover (measured 36 %, against issue 25's 70 %): the widening by
    // the identified parameters' uncertainty is what is missing.
    assert!(impacts < overall);
}
