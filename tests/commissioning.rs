//! Commissioning on a rig dynfts's model does not generate (tests/fe_beam): a
//! finite-element beam on a compliant clamp with a tip mass, measured-style modal damping,
//! offsets and drift, 1-5 kHz, 12/16-bit. The experimental modal model identified from one
//! record must explain its strain, and the Kalman filter on that model must recover the
//! impacts of a second record.

mod common;
mod fe_beam;

use dynfts::estimate::{Estimator, estimate};
use dynfts::identification::modal::identify_modal;
use dynfts::model::ModalModel;
use fe_beam::{FeBeam, Recording};

fn first_record(rate: f64, bits: u32, seed: u64) -> Recording {
    Recording {
        rate,
        duration: 2.0,
        impacts: vec![
            (0.10, 0.003, 15.0),
            (0.60, 0.002, 20.0),
            (1.10, 0.005, 12.0),
            (1.60, 0.004, 18.0),
        ],
        strain_bits: bits,
        force_bits: bits,
        strain_offset: 3e-5,
        strain_drift: 2e-6,
        force_offset: 0.5,
        seed,
    }
}

fn second_record(rate: f64, bits: u32, seed: u64) -> Recording {
    Recording {
        impacts: vec![
            (0.15, 0.0025, 18.0),
            (0.55, 0.0045, 10.0),
            (0.95, 0.002, 22.0),
            (1.35, 0.0035, 14.0),
            (1.75, 0.005, 16.0),
        ],
        strain_offset: -2e-5,
        strain_drift: -1e-6,
        ..first_record(rate, bits, seed + 100)
    }
}

#[test]
fn the_finite_element_rig_is_a_cantilever_that_dynfts_does_not_model() {
    let beam = FeBeam::steel_on_compliant_clamp();
    let m = beam.modes();
    // The modal expansion of the flexibility reproduces the exact static strain.
    let flex: f64 = (0..m.omega.len())
        .map(|k| m.tip[k] * m.strain[k] / (m.omega[k] * m.omega[k]))
        .sum();
    let exact = beam.static_strain_per_newton();
    assert!((flex / exact - 1.0).abs() < 1e-6, "{flex} vs {exact}");
    // The clamp and the tip mass lower mode 1 and change the ratios of the ideal beam.
    let ideal = dynfts::beam::steel().beam;
    let w1 = ideal.natural_frequency(1);
    assert!(
        m.omega[0] < 0.93 * w1 && m.omega[0] > 0.6 * w1,
        "{} vs {w1}",
        m.omega[0]
    );
    let ratio = m.omega[1] / m.omega[0];
    let ideal_ratio = ideal.natural_frequency(2) / w1;
    assert!(
        (ratio / ideal_ratio - 1.0).abs() > 0.02,
        "{ratio} vs {ideal_ratio}"
    );
}

/// Impact errors against the local baseline of the estimate (an offset is no part of an
/// impact): (impulse ratio, peak ratio) per impact.
fn impact_ratios(rec: &Recording, rec_force: &[f64], force: &[f64]) -> Vec<(f64, f64)> {
    let dt = 1.0 / rec.rate;
    rec.impacts
        .iter()
        .map(|&(t0, w, p)| {
            let j0 = (t0 / dt).floor() as usize;
            let before = ((0.025 / dt) as usize, (0.005 / dt) as usize);
            let base: f64 = force[j0 - before.0..j0 - before.1].iter().sum::<f64>()
                / (before.0 - before.1) as f64;
            let end = ((t0 + w) / dt).ceil() as usize + 3;
            let window = &force[j0.saturating_sub(2)..end];
            let impulse: f64 = window.iter().map(|f| (f - base) * dt).sum();
            let peak = window
                .iter()
                .fold(f64::NEG_INFINITY, |m, f| m.max(f - base));
            // The reference is the true force as sampled, as the rig's scores take it:
            // what a hammer channel sees, and all a sampled model can be asked for.
            let _ = (w, p);
            let truth = &rec_force[j0.saturating_sub(2)..end];
            let t_impulse: f64 = truth.iter().map(|f| f * dt).sum();
            let t_peak = truth.iter().fold(f64::NEG_INFINITY, |m, f| m.max(*f));
            (impulse / t_impulse, peak / t_peak)
        })
        .collect()
}

#[test]
fn the_modal_model_identified_on_one_record_recovers_the_impacts_of_another() {
    let beam = FeBeam::steel_on_compliant_clamp();
    // (rate, bits, impulse and peak tolerances): at 1 kHz a 2-5 ms impact is 2-5 samples,
    // and the sampled hammer channel misstates the impulse the beam received by up to
    // 30 % (a 2 ms half-sine on the sample grid is one sample of its peak), so the
    // identified gain and the reference both carry that: the tolerance there is the
    // sampling limit, not the estimator's.
    for (rate, bits, impulse_tol, peak_tol) in [
        (1000.0, 16, 0.15, 0.15),
        (2000.0, 12, 0.05, 0.15),
        (2000.0, 16, 0.05, 0.15),
        (5000.0, 16, 0.05, 0.15),
        (5000.0, 12, 0.05, 0.15),
    ] {
        let tau = 1.0 / rate;
        // The modes below 0.8 x Nyquist, at most 3 (at 1 kHz mode 3 would alias).
        let modes = beam.modes();
        let n = (0..3)
            .take_while(|k| modes.omega[*k] / (2.0 * std::f64::consts::PI) < 0.4 * rate)
            .count();
        let one = first_record(rate, bits, 1);
        let r1 = beam.record(&one);
        let fit = identify_modal(tau, &r1.force_measured, &r1.strain, n, None)
            .unwrap_or_else(|e| panic!("{rate} Hz, {bits} bit: {e}"));
        println!(
            "{rate} Hz {bits} bit: nrms {:.4}, f {:?} Hz, zeta {:?}, g {:?}, D {:.3e}",
            fit.normalised_rms,
            fit.modes.natural_frequency_hz,
            fit.modes.damping_ratio,
            fit.modes.static_gain,
            fit.modes.static_residual
        );
        assert!(
            fit.normalised_rms <= 0.05,
            "{rate} Hz {bits} bit: {}",
            fit.normalised_rms
        );
        // Every fitted mode is one of the beam's within 1 % (a mode the gauge hardly
        // sees, like mode 3 near its curvature node at h = L/2, may give way to the next).
        for got in &fit.modes.natural_frequency_hz {
            let nearest = modes
                .omega
                .iter()
                .map(|w| w / (2.0 * std::f64::consts::PI))
                .min_by(|a, b| (a / got - 1.0).abs().total_cmp(&(b / got - 1.0).abs()))
                .unwrap();
            assert!(
                (got / nearest - 1.0).abs() < 0.01,
                "{got} Hz vs the beam's {nearest} Hz"
            );
        }
        // And its damping ratio is the beam's within 10 % (30 % for a mode the gauge
        // hardly sees: under 1 % of the static strain).
        let full: f64 = fit.modes.static_gain.iter().sum::<f64>() + fit.modes.static_residual;
        for k in 0..n {
            let got = fit.modes.natural_frequency_hz[k];
            let z = fit.modes.damping_ratio[k];
            let i = (0..modes.omega.len())
                .min_by(|&a, &b| {
                    let d = |i: usize| {
                        (modes.omega[i] / (2.0 * std::f64::consts::PI) / got - 1.0).abs()
                    };
                    d(a).total_cmp(&d(b))
                })
                .unwrap();
            let tol = if fit.modes.static_gain[k].abs() >= 0.01 * full.abs() {
                0.1
            } else {
                0.3
            };
            assert!(
                (z / modes.zeta[i] - 1.0).abs() < tol,
                "mode {}: zeta {z} vs {}",
                i + 1,
                modes.zeta[i]
            );
        }
        let model = ModalModel::from_modes(&fit.modes, beam.h, n).unwrap();
        let two = second_record(rate, bits, 1);
        let r2 = beam.record(&two);
        let kalman = Estimator::Kalman {
            lag: 1,
            noise_std: None,
            force_rate_std: None,
        };
        let est = estimate(kalman, &model, tau, &r2.strain, None).unwrap();
        for (i, (impulse, peak)) in impact_ratios(&two, &r2.force, &est.force)
            .iter()
            .enumerate()
        {
            println!("  impact {i}: impulse {impulse:.4}, peak {peak:.4}");
            assert!(
                (impulse - 1.0).abs() <= impulse_tol,
                "{rate} Hz {bits} bit impact {i}: impulse {impulse}"
            );
            assert!(
                (peak - 1.0).abs() <= peak_tol,
                "{rate} Hz {bits} bit impact {i}: peak {peak}"
            );
        }
    }
}

fn write_record(path: &std::path::Path, r: &fe_beam::Record) {
    // Another tool's dialect: semicolons, units in brackets, capitalised names.
    let mut text = String::from("\"Time [s]\";\"Force [N]\";\"Strain [-]\"\n");
    for j in 0..r.time.len() {
        text.push_str(&format!(
            "{:.6};{:e};{:e}\n",
            r.time[j], r.force_measured[j], r.strain[j]
        ));
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn tap_fit_deploy_through_the_cli_on_the_finite_element_rig() {
    let dir = std::env::temp_dir().join(format!("dynfts-fe-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let beam = FeBeam::steel_on_compliant_clamp();
    let (rate, bits) = (5000.0, 16);
    let one = first_record(rate, bits, 3);
    let two = second_record(rate, bits, 3);
    let (r1, r2) = (beam.record(&one), beam.record(&two));
    let (tap, run, params, out) = (
        dir.join("tap.csv"),
        dir.join("run.csv"),
        dir.join("modal.json"),
        dir.join("force.csv"),
    );
    write_record(&tap, &r1);
    write_record(&run, &r2);
    let bin = env!("CARGO_BIN_EXE_dynfts");
    let status = |args: &[&str]| {
        let o = std::process::Command::new(bin).args(args).output().unwrap();
        assert!(
            o.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        String::from_utf8(o.stdout).unwrap()
    };
    // The beam model cannot describe this beam well; the modal model can.
    let json = status(&[
        "identify",
        "--input",
        tap.to_str().unwrap(),
        "--model",
        "modal",
        "--modes",
        "3",
        "--json",
        "--write-params",
        params.to_str().unwrap(),
    ]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["model"], "modal");
    assert!(v["normalised_rms"].as_f64().unwrap() <= 0.05);
    // The default estimator is the Kalman filter; the experimental model comes from the
    // file, and its N modes are the file's.
    status(&[
        "invert",
        "--params",
        params.to_str().unwrap(),
        "--input",
        run.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&out).unwrap();
    let force: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    for (i, (impulse, peak)) in impact_ratios(&two, &r2.force, &force).iter().enumerate() {
        assert!(
            (impulse - 1.0).abs() <= 0.05,
            "impact {i}: impulse {impulse}"
        );
        assert!((peak - 1.0).abs() <= 0.15, "impact {i}: peak {peak}");
    }
    // The design study is the physical beam's business.
    let o = std::process::Command::new(bin)
        .args(["design", "--params", params.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("experimental modal model"));
    std::fs::remove_dir_all(&dir).ok();
}

/// Two gauges on the FE rig (the same motion seen at each, each with its own noise and
/// A/D), as the CSV `dynfts identify` and `invert` read: time, force, strain_1, strain_2.
/// With `tare`, each gauge's mean over the first 0.1 s (before any impact) is taken off,
/// as a test engineer zeroes the bridges before a run: two gauges cannot read one common
/// offset as a load, where one gauge reads it as a constant force.
fn two_gauge_csv(
    path: &std::path::Path,
    rec: &Recording,
    gauges: &[(f64, f64)],
    tare: bool,
) -> Vec<f64> {
    let mut strains = Vec::new();
    let mut force = (Vec::new(), Vec::new(), Vec::new());
    for (i, (h, c)) in gauges.iter().enumerate() {
        let beam = FeBeam {
            h: *h,
            c: *c,
            ..FeBeam::steel_on_compliant_clamp()
        };
        let r = beam.record(&Recording {
            seed: rec.seed + 17 * i as u64,
            impacts: rec.impacts.clone(),
            ..*rec
        });
        let quiet = (0.1 * rec.rate) as usize;
        let zero = if tare {
            r.strain[..quiet].iter().sum::<f64>() / quiet as f64
        } else {
            0.0
        };
        strains.push(r.strain.iter().map(|v| v - zero).collect::<Vec<_>>());
        force = (r.time, r.force_measured, r.force);
    }
    let mut text = String::from("time,force,strain_1,strain_2\n");
    for (j, (t, f)) in force.0.iter().zip(&force.1).enumerate() {
        text.push_str(&format!(
            "{t:?},{f:?},{:?},{:?}\n",
            strains[0][j], strains[1][j]
        ));
    }
    std::fs::write(path, text).unwrap();
    force.2
}

#[test]
fn two_gauges_commission_as_one_modal_model_that_round_trips_through_params() {
    let dir = std::env::temp_dir().join(format!("dynfts-commission-2g-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let gauges = [(0.05, 1e-3), (0.15, -0.8e-3)];
    let (rate, bits) = (2000.0, 16);
    let one = first_record(rate, bits, 1);
    let two = second_record(rate, bits, 1);
    let (r1, r2) = (dir.join("hammer.csv"), dir.join("second.csv"));
    // The hammer record as recorded (the fit takes each gauge's offset and drift); the
    // run tared.
    two_gauge_csv(&r1, &one, &gauges, false);
    let truth = two_gauge_csv(&r2, &two, &gauges, true);
    let params = dir.join("modal.json");
    let json: serde_json::Value = serde_json::from_str(&common::dynfts_ok(&[
        "identify",
        "--input",
        r1.to_str().unwrap(),
        "--gauge-position",
        "0.05,0.15",
        "--model",
        "modal",
        "--modes",
        "3",
        "--json",
        "--write-params",
        params.to_str().unwrap(),
    ]))
    .unwrap();
    let modal: dynfts::model::ExperimentalModes =
        serde_json::from_value(json["modal"].clone()).unwrap();
    assert_eq!(modal.gauges(), 2);
    // The FE beam's own modal quantities, per gauge: g_ik = tip_k strain_ik / omega_k^2.
    let fe: Vec<_> = gauges
        .iter()
        .map(|(h, c)| {
            FeBeam {
                h: *h,
                c: *c,
                ..FeBeam::steel_on_compliant_clamp()
            }
            .modes()
        })
        .collect();
    for k in 0..3 {
        let f = fe[0].omega[k] / (2.0 * std::f64::consts::PI);
        let got = modal.natural_frequency_hz[k];
        assert!(
            (got / f - 1.0).abs() < 0.005,
            "mode {k}: {got} Hz vs {f} Hz"
        );
        for (i, m) in fe.iter().enumerate() {
            let g = m.tip[k] * m.strain[k] / (m.omega[k] * m.omega[k]);
            let fitted = modal.gauge(i).0[k];
            assert!(
                (fitted / g - 1.0).abs() < 0.05,
                "gauge {i} mode {k}: static gain {fitted} vs the beam's {g}"
            );
        }
    }
    // Each gauge's full static gain is its exact static strain per newton, to what the
    // 3 modes and a residual fitted on 2 kHz data tell (mode 4 sits beyond Nyquist, and
    // the residual takes its dynamics too: 2.6 % at the gauge near the root, measured).
    for (i, (h, c)) in gauges.iter().enumerate() {
        let (g, d) = modal.gauge(i);
        let full = g.iter().sum::<f64>() + d;
        let beam = FeBeam::steel_on_compliant_clamp();
        let exact = c * (beam.length - h) / beam.ei;
        println!("gauge {i}: full static gain {full:.6e} vs exact {exact:.6e}");
        assert!(
            (full / exact - 1.0).abs() < 0.04,
            "gauge {i}: {full} vs {exact}"
        );
    }
    // The round trip: the params file inverts the second record's impacts, both gauges.
    let invert = |params: &std::path::Path| {
        let out = dir.join("force.csv");
        common::dynfts_ok(&[
            "invert",
            "--input",
            r2.to_str().unwrap(),
            "--params",
            params.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
        ]);
        impact_ratios(&two, &truth, &common::read_csv_columns(&out)["force"])
    };
    let worst = |r: &[(f64, f64)]| {
        r.iter().fold((0.0f64, 0.0f64), |(i, p), (a, b)| {
            (i.max((a - 1.0).abs()), p.max((b - 1.0).abs()))
        })
    };
    let modal_ratios = invert(&params);
    // The force's standard deviation from both gauges (the filter's posterior, widened
    // where the record departs from its model) covers the errors: at least 85 % of all
    // samples within 2 sigma and 70 % of those inside impacts. It is conservative here
    // (measured: 100 % and 100 %, a median of 27 % of the RMS force, where one gauge's
    // is 17 %; the 99 % and 20 % are for one gauge, tests/uncertainty.rs), and
    // not a blanket: under half the RMS force.
    let table = common::read_csv_columns(&dir.join("force.csv"));
    let (force, sigma) = (&table["force"], &table["force_std"]);
    let n = truth.len();
    let within = |inside: bool| {
        let rows: Vec<usize> = (0..n).filter(|j| !inside || truth[*j] > 0.0).collect();
        let hits = rows
            .iter()
            .filter(|j| (force[**j] - truth[**j]).abs() <= 2.0 * sigma[**j])
            .count();
        hits as f64 / rows.len() as f64
    };
    let mut sorted = sigma.clone();
    sorted.sort_by(f64::total_cmp);
    let rms = (truth.iter().map(|f| f * f).sum::<f64>() / n as f64).sqrt();
    let (overall, impacts, median) = (within(false), within(true), sorted[n / 2]);
    println!(
        "two gauges: within 2 sigma {:.1} % of the samples, {:.1} % inside impacts; median \
         sigma {median:.4} N = {:.1} % of the RMS force",
        100.0 * overall,
        100.0 * impacts,
        100.0 * median / rms
    );
    assert!(overall >= 0.85, "{overall}");
    assert!(impacts >= 0.70, "{impacts}");
    assert!(median < 0.5 * rms, "{median} vs {rms}");
    // The beam model fitted to the same two gauges, for comparison: with an ideal clamp
    // it cannot follow the compliant one; with its grey-box ends (the default) it can.
    let beam_params = dir.join("beam.json");
    let beam_fit = |extra: &[&str]| {
        let mut args = vec![
            "identify",
            "--input",
            r1.to_str().unwrap(),
            "--gauge-position",
            "0.05,0.15",
            "--write-params",
            beam_params.to_str().unwrap(),
        ];
        args.extend(extra);
        std::process::Command::new(env!("CARGO_BIN_EXE_dynfts"))
            .args(&args)
            .output()
            .unwrap()
    };
    // With an ideal clamp the beam fit is refused: it explains gauge 2 poorly.
    let refused = beam_fit(&["--boundary", "ideal"]);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("normalised RMS"));
    assert!(
        beam_fit(&["--boundary", "ideal", "--max-normalised-rms", "1"])
            .status
            .success()
    );
    let beam_ratios = invert(&beam_params);
    let grey = beam_fit(&[]);
    assert!(
        grey.status.success(),
        "{}",
        String::from_utf8_lossy(&grey.stderr)
    );
    let grey_ratios = invert(&beam_params);
    let (m, b, g) = (
        worst(&modal_ratios),
        worst(&beam_ratios),
        worst(&grey_ratios),
    );
    println!("two gauges: modal model worst |impulse - 1|, |peak - 1| {m:?} ({modal_ratios:?})");
    println!("            ideal beam {b:?} ({beam_ratios:?})");
    println!("            grey-box beam {g:?} ({grey_ratios:?})");
    // 2-5 ms impacts are 4-10 samples at 2 kHz: the 2 ms one is the sampling limit.
    assert!(m.0 < 0.08 && m.1 < 0.12, "{modal_ratios:?}");
    assert!(g.0 < 0.08 && g.1 < 0.12, "{grey_ratios:?}");
    assert!(
        m.0 < b.0 && g.0 < b.0,
        "modal {m:?} grey-box {g:?} ideal {b:?}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// identify's stderr when it refuses (the CLI, as a user runs it).
fn identify_refusal(args: &[&str]) -> String {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_dynfts"))
        .arg("identify")
        .args(args)
        .output()
        .unwrap();
    assert!(!out.status.success(), "{args:?} was accepted");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_gauge_the_beam_fit_leaves_unexplained_is_named_with_its_likely_cause() {
    let dir = std::env::temp_dir().join(format!("dynfts-unexplained-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Two gauges on the finite-element strip, whose compliant clamp and tip cap change
    // the mode shapes: the beam fit explains the gauge near the root, not the other.
    let gauges = [(0.05, 1e-3), (0.15, -0.8e-3)];
    let record = dir.join("hammer.csv");
    two_gauge_csv(&record, &first_record(2000.0, 16, 3), &gauges, false);
    let input = record.to_str().unwrap();
    let why = identify_refusal(&[
        "--input",
        input,
        "--gauge-position",
        "0.05,0.15",
        "--boundary",
        "ideal",
    ]);
    for fragment in [
        "the beam fit leaves gauge 2 unexplained",
        "The experimental modal model explains it",
        "a clamp that is not rigid, a tip body",
        "--model modal fits the modes as measured",
        "Gauge 2's c came out negative: a gauge on the other face reads so",
    ] {
        assert!(why.contains(fragment), "{fragment:?} in: {why}");
    }
    assert!(!why.contains("Not even"), "{why}");
    // The grey-box ends (the default) explain it.
    common::dynfts_ok(&[
        "identify",
        "--input",
        input,
        "--gauge-position",
        "0.05,0.15",
    ]);
    // As the message says, the modal model takes the same record.
    common::dynfts_ok(&[
        "identify",
        "--input",
        input,
        "--gauge-position",
        "0.05,0.15",
        "--model",
        "modal",
    ]);
    // Gauge 2's column replaced by a signal that is not strain (a 50 Hz hum with noise
    // on a debonded gauge): the modal model does not explain it either, and the gauge
    // itself is named.
    let text = std::fs::read_to_string(&record).unwrap();
    let mut lines = text.lines();
    let mut hum = String::from(lines.next().unwrap());
    hum.push('\n');
    for (j, line) in lines.enumerate() {
        let v: Vec<&str> = line.split(',').collect();
        let t: f64 = v[0].parse().unwrap();
        let noise = ((j * 7919) % 1000) as f64 / 1000.0 - 0.5;
        let y = 2e-5 * (2.0 * std::f64::consts::PI * 50.0 * t).sin() + 2e-6 * noise;
        hum.push_str(&format!("{},{},{},{y:?}\n", v[0], v[1], v[2]));
    }
    let debonded = dir.join("debonded.csv");
    std::fs::write(&debonded, hum).unwrap();
    let why = identify_refusal(&[
        "--input",
        debonded.to_str().unwrap(),
        "--gauge-position",
        "0.05,0.15",
    ]);
    for fragment in [
        "the beam fit leaves gauge 2 unexplained",
        "Not even the experimental modal model explains it",
        "the gauge itself",
    ] {
        assert!(why.contains(fragment), "{fragment:?} in: {why}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
