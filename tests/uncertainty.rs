//! The Kalman filter's reported standard deviation on a rig dynfts's model does not
//! generate (tests/fe_beam: a finite-element strip on a compliant clamp with a tip cap,
//! measured-style damping, offsets and drift, 2 kHz, 16-bit), commissioned as the CLI
//! does it: the experimental modal model fitted on one hammer record, the filter tuned
//! by maximum likelihood on a second, whose true force is the reference.
//!
//! What the figure is: the filter's steady-state posterior under its own model (white
//! gauge noise, a random-walk force), widened where the normalised innovations say the
//! record departs from that model (inside impacts). With a beam fit's params file, the
//! fitted parameters' covariance is propagated into it too (checked here against a Monte
//! Carlo over the parameters); an experimental modal model's file carries none.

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

/// A hammer record of the FE strip on a stiff clamp without a tip body (the beam model's
/// structure), written as `time,force,strain`.
fn write_rigid_record(path: &std::path::Path, impacts: Vec<(f64, f64, f64)>, bits: u32, seed: u64) {
    let rigid = {
        let b = FeBeam::steel_on_compliant_clamp();
        FeBeam {
            clamp_translation: 1e9 * b.ei / b.length.powi(3),
            clamp_rotation: 1e9 * b.ei / b.length,
            tip_mass: 0.0,
            tip_inertia: 0.0,
            ..b
        }
    };
    let mut rec = record(impacts, 0.0, seed);
    rec.duration = 0.5;
    rec.strain_bits = bits;
    let r = rigid.record(&rec);
    let mut text = String::from("time,force,strain\n");
    for j in 0..r.time.len() {
        text.push_str(&format!(
            "{:?},{:?},{:?}\n",
            r.time[j], r.force_measured[j], r.strain[j]
        ));
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn the_identified_parameters_uncertainty_is_propagated_to_force_std() {
    use dynfts::app::config::{Settings, Spelling};
    use dynfts::app::invert::inverse_model;
    let dir = std::env::temp_dir().join(format!("dynfts-param-std-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (tap, run, params, bare) = (
        dir.join("tap.csv"),
        dir.join("run.csv"),
        dir.join("params.json"),
        dir.join("bare.json"),
    );
    // A short tap at 10 bits: parameters known to a few tenths of a percent, enough to show.
    write_rigid_record(&tap, vec![(0.05, 0.003, 15.0), (0.30, 0.004, 12.0)], 10, 5);
    write_rigid_record(
        &run,
        vec![(0.10, 0.0025, 18.0), (0.35, 0.0035, 10.0)],
        16,
        105,
    );
    let s = |p: &std::path::Path| p.to_str().unwrap().to_string();
    let report: serde_json::Value = serde_json::from_str(&common::dynfts_ok(&[
        "identify",
        "--input",
        &s(&tap),
        "--modes",
        "3",
        "--json",
        "--write-params",
        &s(&params),
    ]))
    .unwrap();
    // The file's covariance is the report's: its diagonal gives the standard errors.
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&params).unwrap()).unwrap();
    let cov = &file["covariance"];
    let names: Vec<&str> = cov["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert_eq!(
        (names[0], *names.last().unwrap()),
        ("EI", "c[1]"),
        "{names:?}"
    );
    let var = |i: usize| cov["matrix"][i][i].as_f64().unwrap();
    let se = &report["standard_errors"];
    let n = names.len();
    assert!(common::rel(var(0).sqrt(), se["ei"].as_f64().unwrap()) < 1e-12);
    assert!(
        common::rel(
            var(n - 1).sqrt(),
            se["strain_per_curvature"].as_f64().unwrap()
        ) < 1e-12
    );
    // The same file without it: the filter's own std.
    let mut stripped = file.clone();
    stripped.as_object_mut().unwrap().remove("covariance");
    std::fs::write(&bare, stripped.to_string()).unwrap();
    let invert = |p: &std::path::Path, out: &str| {
        let out = dir.join(out);
        common::dynfts_ok(&[
            "invert",
            "--params",
            &s(p),
            "--input",
            &s(&run),
            "--modes",
            "3",
            "--output",
            &s(&out),
        ]);
        common::read_csv_columns(&out)
    };
    let (with, without) = (invert(&params, "with.csv"), invert(&bare, "without.csv"));
    assert_eq!(
        with["force"], without["force"],
        "the estimate itself is the same"
    );
    let (sw, s0) = (&with["force_std"], &without["force_std"]);
    // What the parameters add, per sample (variances add).
    let added: Vec<f64> = sw
        .iter()
        .zip(s0)
        .map(|(a, b)| (a * a - b * b).max(0.0).sqrt())
        .collect();
    assert!(sw.iter().zip(s0).all(|(a, b)| *a >= *b * (1.0 - 1e-12)));

    // A Monte Carlo over the parameters: draws from N(theta, Sigma) by the Cholesky factor
    // (not the eigen-directions invert uses), the filter as tuned on the record.
    let settings = Settings {
        params: Some(params.clone()),
        ..Settings::default()
    };
    let sensor = settings.resolve(3, Spelling::Flags).unwrap();
    let sigma = sensor
        .covariance
        .clone()
        .expect("the file's covariance applies");
    let strain = &common::read_csv_columns(&run)["strain"];
    let tau = 1.0 / 2000.0;
    let nominal = estimate(
        Estimator::Kalman {
            lag: 1,
            noise_std: None,
            force_rate_std: None,
        },
        &inverse_model(&sensor, true).unwrap(),
        tau,
        strain,
        None,
    )
    .unwrap();
    let t = nominal.kalman.unwrap();
    let held = Estimator::Kalman {
        lag: 1,
        noise_std: Some(t.noise_std),
        force_rate_std: Some(t.force_rate_std),
    };
    let m = nalgebra::DMatrix::from_fn(n, n, |a, b| sigma.matrix[a][b]);
    let l = m.cholesky().expect("a positive definite covariance").l();
    let draws = 200;
    let mut rng = common::Normal(0x9e37_79b9_7f4a_7c15);
    let samples = strain.len();
    let (mut sum, mut sum2) = (vec![0.0; samples], vec![0.0; samples]);
    for _ in 0..draws {
        let z = nalgebra::DVector::from_fn(n, |_, _| rng.draw());
        let delta: Vec<f64> = (&l * z).iter().copied().collect();
        let moved = sensor.with_parameters_moved(&sigma.names, &delta).unwrap();
        let f = estimate(
            held,
            &inverse_model(&moved, true).unwrap(),
            tau,
            strain,
            None,
        )
        .unwrap()
        .force;
        for j in 0..samples {
            sum[j] += f[j];
            sum2[j] += f[j] * f[j];
        }
    }
    let mc: Vec<f64> = (0..samples)
        .map(|j| {
            let mean = sum[j] / draws as f64;
            ((sum2[j] / draws as f64 - mean * mean) * draws as f64 / (draws - 1) as f64)
                .max(0.0)
                .sqrt()
        })
        .collect();
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let ratio = rms(&added) / rms(&mc);
    eprintln!(
        "parameters' share of force_std: RMS {:.3e} N propagated, {:.3e} N by {draws} draws \
         (ratio {ratio:.3}); the filter's own: RMS {:.3e} N",
        rms(&added),
        rms(&mc),
        rms(s0)
    );
    // 200 draws give the variance to about 10 % (sd sqrt(2/199)); first order holds.
    assert!((0.85..=1.18).contains(&ratio), "{ratio}");
    // Not a negligible share on this short, coarse tap.
    assert!(
        rms(&added) > 0.05 * rms(s0),
        "{} vs {}",
        rms(&added),
        rms(s0)
    );
    std::fs::remove_dir_all(&dir).ok();
}
