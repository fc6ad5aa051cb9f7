//! `identify` of the grey-box ends on finite-element rigs (tests/fe_beam, which shares
//! nothing with the model): the clamp's springs and the tip body recovered from one
//! two-gauge hammer record, and nothing added on a rig that has none.

mod common;
mod fe_beam;

use common::rel;
use dynfts::identification::DampingModel;
use dynfts::identification::gauges::{BoundaryModel, GaugesFit, KnownGauges, identify_gauges};
use fe_beam::{FeBeam, Recording};

const GAUGES: [(f64, f64); 2] = [(0.03, 1e-3), (0.15, -0.8e-3)];
const RATE: f64 = 2000.0;

fn rig() -> FeBeam {
    FeBeam::issue25_strip()
}

/// A 2 s hammer record of both gauges: taps of 2-4 ms, 16-bit strain.
fn hammer(fe: &FeBeam, seed: u64) -> (Vec<f64>, Vec<Vec<f64>>) {
    let impacts = vec![(0.1, 0.003, 20.0), (0.9, 0.004, 12.0), (1.5, 0.002, 8.0)];
    let r = fe.record_loads(
        &GAUGES,
        &Recording::at_16_bits(RATE, 2.0, impacts, seed),
        &|_| 0.0,
    );
    (r.force, r.strain)
}

/// [`hammer`]'s record (seed 11) as the CSV identify reads.
fn write_hammer(fe: &FeBeam, path: &std::path::Path) {
    let (force, strains) = hammer(fe, 11);
    let time: Vec<f64> = (0..force.len()).map(|j| j as f64 / RATE).collect();
    common::write_columns(
        path,
        "time,force,strain_1,strain_2",
        &[&time, &force, &strains[0], &strains[1]],
    );
}

fn fit(fe: &FeBeam, boundary: BoundaryModel) -> GaugesFit {
    let (force, strains) = hammer(fe, 11);
    let known = KnownGauges {
        length: fe.length,
        mass_per_length: fe.mass_per_length,
        positions: GAUGES.iter().map(|g| g.0).collect(),
        modes: 3,
    };
    identify_gauges(
        &known,
        1.0 / RATE,
        &force,
        &strains,
        DampingModel::Auto,
        boundary,
    )
    .unwrap()
}

#[test]
fn the_clamp_springs_and_the_tip_mass_come_back_from_one_hammer_record() {
    let fe = rig();
    let ideal = fit(&fe, BoundaryModel::given(Default::default()));
    let f = fit(&fe, BoundaryModel::AUTO);
    let b = f.boundary;
    eprintln!(
        "ideal fit: EI {:.4e} ({:+.2} %), nRMS {:?}",
        ideal.ei,
        100.0 * (ideal.ei / fe.ei - 1.0),
        ideal.normalised_rms
    );
    eprintln!(
        "grey-box fit: EI {:.4e} +/- {:.1e} ({:+.2} %), k_r {:.4e} ({:+.1} %), k_t {:.4e} ({:+.1} %), \
         M {:.4e} ({:+.1} %), J {:.3e}; fitted {:?}; nRMS {:?}; inseparable {:?}",
        f.ei,
        f.ei_error,
        100.0 * (f.ei / fe.ei - 1.0),
        1.0 / b.clamp_rotation_compliance,
        100.0 * (fe.clamp_rotation * b.clamp_rotation_compliance - 1.0),
        1.0 / b.clamp_translation_compliance,
        100.0 * (fe.clamp_translation * b.clamp_translation_compliance - 1.0),
        b.tip_mass,
        100.0 * (b.tip_mass / fe.tip_mass - 1.0),
        b.tip_inertia,
        f.boundary_fitted,
        f.normalised_rms,
        f.inseparable
    );
    assert!(rel(f.ei, fe.ei) < 0.01, "EI {}", f.ei);
    assert!(rel(1.0 / b.clamp_rotation_compliance, fe.clamp_rotation) < 0.10);
    assert!(rel(1.0 / b.clamp_translation_compliance, fe.clamp_translation) < 0.10);
    assert!(rel(b.tip_mass, fe.tip_mass) < 0.10);
    eprintln!("c {:?}", f.strain_per_curvature);
    for (got, g) in f.strain_per_curvature.iter().zip(&GAUGES) {
        assert!(rel(*got, g.1) < 0.05, "c {got} vs {}", g.1);
    }
    // The tip cap's rotary inertia is too small to tell from the clamp's give.
    assert!(
        f.inseparable.iter().any(|s| s.contains("tipInertia")),
        "{:?}",
        f.inseparable
    );
}

#[test]
fn a_rigid_clamp_without_a_tip_body_gets_no_ends_and_keeps_its_figures() {
    let mut fe = rig();
    fe.clamp_rotation *= 1e9;
    fe.clamp_translation *= 1e9;
    fe.tip_mass = 0.0;
    fe.tip_inertia = 0.0;
    let f = fit(&fe, BoundaryModel::AUTO);
    let b = f.boundary;
    eprintln!(
        "rigid rig: EI {:+.3} %, fitted {:?} ({b:?}), c {:?}, nRMS {:?}",
        100.0 * (f.ei / fe.ei - 1.0),
        f.boundary_fitted,
        f.strain_per_curvature,
        f.normalised_rms
    );
    assert!(rel(f.ei, fe.ei) < 0.01, "EI {}", f.ei);
    // Whatever the criterion admits moves the first mode by under 0.1 %.
    let beam = |boundary| dynfts::beam::Beam {
        boundary,
        ..f.beam(&KnownGauges {
            length: fe.length,
            mass_per_length: fe.mass_per_length,
            positions: vec![],
            modes: 3,
        })
    };
    let (with, without) = (
        beam(b).natural_frequency(1),
        beam(Default::default()).natural_frequency(1),
    );
    assert!(rel(with, without) < 1e-3, "{with} vs {without}");
    for (got, g) in f.strain_per_curvature.iter().zip(&GAUGES) {
        assert!(rel(*got, g.1) < 0.05, "c {got} vs {}", g.1);
    }
    assert!(
        f.normalised_rms.iter().all(|r| *r < 0.02),
        "{:?}",
        f.normalised_rms
    );
}

#[test]
fn given_ends_are_checked_by_name_and_the_modal_model_takes_none() {
    let run = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_dynfts"))
            .arg("identify")
            .args(["--input", "no-such-record.csv"])
            .args(args)
            .output()
            .unwrap();
        assert!(!out.status.success(), "{args:?} was accepted");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let e = run(&["--tip-mass", "-0.001"]);
    assert!(e.contains("--tip-mass") && e.contains("-0.001"), "{e}");
    let e = run(&["--clamp-rotation-stiffness", "0"]);
    assert!(
        e.contains("--clamp-rotation-stiffness") && e.contains("inf for a rigid clamp"),
        "{e}"
    );
    // The record is read after the settings are checked; the modal model's refusal
    // comes with the record, so give it one.
    let dir = std::env::temp_dir().join(format!("dynfts-ends-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fe = rig();
    let (force, strains) = hammer(&fe, 3);
    let mut text = String::from("time,force,strain\n");
    for j in 0..force.len() {
        text.push_str(&format!(
            "{:?},{:?},{:?}\n",
            j as f64 / RATE,
            force[j],
            strains[0][j]
        ));
    }
    let input = dir.join("hammer.csv");
    std::fs::write(&input, text).unwrap();
    let identify = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_dynfts"))
            .args(["identify", "--input", input.to_str().unwrap()])
            .args(["--gauge-position", "0.03"])
            .args(extra)
            .output()
            .unwrap()
    };
    let out = identify(&["--model", "modal", "--boundary", "fit"]);
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && e.contains("--boundary") && e.contains("--model beam"),
        "{e}"
    );
    // All four ends forced onto a record of the ideal beam: refused, with the remedy.
    let ideal = dir.join("ideal.csv");
    common::dynfts_ok(&[
        "simulate",
        "--scenario",
        "hammer",
        "--csv",
        ideal.to_str().unwrap(),
    ]);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_dynfts"))
        .args([
            "identify",
            "--input",
            ideal.to_str().unwrap(),
            "--boundary",
            "fit",
        ])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success()
            && e.contains("do not fit this record")
            && e.contains("boundary auto"),
        "{e}"
    );
    // One gauge with its ends asked for: the same fit (p = 1), reported and written.
    let params = dir.join("params.json");
    let out = identify(&[
        "--boundary",
        "auto",
        "--json",
        "--write-params",
        params.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let fitted = report["fit"]["boundary_fitted"].as_array().unwrap();
    eprintln!("one gauge: {}", report["fit"]);
    assert!(!fitted.is_empty(), "{report}");
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&params).unwrap()).unwrap();
    assert!(file["beam"]["boundary"].is_object(), "{file}");
    std::fs::remove_dir_all(&dir).ok();
}

/// The CLI from commissioning to both loads: identify on the compliant strip's hammer
/// record writes the grey-box params file; invert reads a second record of both loads
/// with it.
#[test]
fn the_commissioned_grey_box_beam_estimates_force_and_moment_together() {
    let compliant = commission_and_invert(&rig(), "compliant");
    let mut rigid = rig();
    rigid.clamp_rotation *= 1e9;
    rigid.clamp_translation *= 1e9;
    rigid.tip_mass = 0.0;
    rigid.tip_inertia = 0.0;
    let rigid = commission_and_invert(&rigid, "rigid");
    // Issue 25: every 2-5 ms impact within 5 % in impulse, the moment within 0.10, and
    // the rigid, bare strip at least as good (to the A/D's noise).
    for (worst, moment) in [compliant, rigid] {
        assert!(worst <= 0.05, "{worst}");
        assert!(moment <= 0.10, "{moment}");
    }
    assert!(rigid.0 <= compliant.0 + 0.005 && rigid.1 <= compliant.1 + 0.005);
}

/// The worst impulse error and the moment's relative RMS error of `fe` commissioned by
/// identify and inverted by invert.
fn commission_and_invert(fe: &FeBeam, label: &str) -> (f64, f64) {
    let dir = std::env::temp_dir().join(format!("dynfts-grey-{label}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let hammer_csv = dir.join("hammer.csv");
    write_hammer(fe, &hammer_csv);
    let params = dir.join("params.json");
    let positions = format!("{},{}", GAUGES[0].0, GAUGES[1].0);
    common::dynfts_ok(&[
        "identify",
        "--input",
        hammer_csv.to_str().unwrap(),
        "--gauge-position",
        &positions,
        "--write-params",
        params.to_str().unwrap(),
    ]);
    let rec = Recording::at_16_bits(RATE, 2.0, fe_beam::IMPACTS.to_vec(), 7);
    let r = fe.record_loads(&GAUGES, &rec, &fe_beam::moment);
    let input = dir.join("strain.csv");
    common::write_columns(
        &input,
        "time,strain_1,strain_2",
        &[&r.time, &r.strain[0], &r.strain[1]],
    );
    let output = dir.join("loads.csv");
    common::dynfts_ok(&[
        "invert",
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
        "--params",
        params.to_str().unwrap(),
        "--loads",
        "force,moment",
    ]);
    let t = common::read_csv_columns(&output);
    let ratios = fe_beam::impact_ratios(RATE, &t["force"]);
    let worst = ratios.iter().map(|x| (x.0 - 1.0).abs()).fold(0.0, f64::max);
    let moment_rms = common::rel_rms(&t["moment"], &r.moment);
    eprintln!(
        "{label} strip commissioned: impacts {ratios:?}, worst impulse error {worst:.4}, \
         moment rel. RMS {moment_rms:.4}"
    );
    std::fs::remove_dir_all(&dir).ok();
    (worst, moment_rms)
}

/// The grey-box ends' uncertainty reaches force_std and moment_std: the params file
/// carries each fitted end by its logarithm (`ln(name)`, its variance the report's
/// relative standard error squared), invert propagates it with EI, the damping and the
/// factors, and the propagated share agrees with a Monte Carlo over the same covariance
/// (Cholesky draws, not invert's eigen-directions; the filter as tuned on the record).
#[test]
fn the_ends_uncertainty_is_propagated_to_the_loads_std() {
    use dynfts::app::config::{Settings, Spelling};
    use dynfts::estimate::kalman::{MultiKalman, tune_multi};
    use dynfts::model::multi::Load;
    let fe = rig();
    let dir = std::env::temp_dir().join(format!("dynfts-grey-std-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let s = |p: &std::path::Path| p.to_str().unwrap().to_string();
    let (tap, run, params, bare) = (
        dir.join("tap.csv"),
        dir.join("run.csv"),
        dir.join("params.json"),
        dir.join("bare.json"),
    );
    write_hammer(&fe, &tap);
    let report: serde_json::Value = serde_json::from_str(&common::dynfts_ok(&[
        "identify",
        "--input",
        &s(&tap),
        "--gauge-position",
        "0.03,0.15",
        "--json",
        "--write-params",
        &s(&params),
    ]))
    .unwrap();
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&params).unwrap()).unwrap();
    let cov = &file["covariance"];
    let names: Vec<String> = cov["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap().to_string())
        .collect();
    let fit = &report["fit"];
    for end in fit["boundary_fitted"].as_array().unwrap() {
        let end = end.as_str().unwrap();
        let i = names
            .iter()
            .position(|n| *n == format!("ln({end})"))
            .unwrap_or_else(|| panic!("ln({end}) in {names:?}"));
        // The report's fields are snake_case, in BOUNDARY_NAMES's order.
        let field = [
            "clamp_rotation_compliance",
            "clamp_translation_compliance",
            "tip_mass",
            "tip_inertia",
        ][dynfts::identification::gauges::BOUNDARY_NAMES
            .iter()
            .position(|b| *b == end)
            .unwrap()];
        let relative = fit["boundary_errors"][field].as_f64().unwrap()
            / fit["boundary"][field].as_f64().unwrap();
        let sd = cov["matrix"][i][i].as_f64().unwrap().sqrt();
        assert!(rel(sd, relative) < 1e-12, "{end}: {sd} vs {relative}");
    }
    assert!(names.len() > 4 + 2 + 1, "{names:?}");
    // A record of both loads, inverted with the covariance and without it.
    let rec = Recording::at_16_bits(RATE, 1.0, fe_beam::IMPACTS[..3].to_vec(), 7);
    let r = fe.record_loads(&GAUGES, &rec, &fe_beam::moment);
    common::write_columns(
        &run,
        "time,strain_1,strain_2",
        &[&r.time, &r.strain[0], &r.strain[1]],
    );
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
            "--loads",
            "force,moment",
            "--output",
            &s(&out),
        ]);
        common::read_csv_columns(&out)
    };
    let (with, without) = (invert(&params, "with.csv"), invert(&bare, "without.csv"));
    let sensor = Settings {
        params: Some(params.clone()),
        loads: vec![Load::Force, Load::Moment],
        ..Settings::default()
    }
    .resolve(12, Spelling::Flags)
    .unwrap();
    let sigma = sensor
        .covariance
        .clone()
        .expect("the file's covariance applies");
    let n = sigma.names.len();
    let tau = 1.0 / RATE;
    let model = dynfts::app::invert::model(&sensor, sensor.modes).unwrap();
    let held = tune_multi(&model, tau, &r.strain, None, 5).unwrap();
    let l = nalgebra::DMatrix::from_fn(n, n, |a, b| sigma.matrix[a][b])
        .cholesky()
        .expect("a positive definite covariance")
        .l();
    let (draws, samples) = (150, r.time.len());
    let mut rng = common::Normal(0x9e37_79b9_7f4a_7c15);
    let mut moments = vec![[vec![0.0; samples], vec![0.0; samples]]; 2];
    for _ in 0..draws {
        let z = nalgebra::DVector::from_fn(n, |_, _| rng.draw());
        let delta: Vec<f64> = (&l * z).iter().copied().collect();
        let moved = sensor.with_parameters_moved(&sigma.names, &delta).unwrap();
        let m = dynfts::app::invert::model(&moved, moved.modes).unwrap();
        let est = MultiKalman::new(&m, tau, held.clone())
            .unwrap()
            .invert(&r.strain);
        for (load, e) in moments.iter_mut().zip(&est) {
            for j in 0..samples {
                load[0][j] += e[j];
                load[1][j] += e[j] * e[j];
            }
        }
    }
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    for (load, [sum, sum2]) in ["force", "moment"].iter().zip(&moments) {
        let mc: Vec<f64> = (0..samples)
            .map(|j| {
                let mean = sum[j] / draws as f64;
                ((sum2[j] / draws as f64 - mean * mean) * draws as f64 / (draws - 1) as f64)
                    .max(0.0)
                    .sqrt()
            })
            .collect();
        let key = format!("{load}_std");
        let added: Vec<f64> = with[&key]
            .iter()
            .zip(&without[&key])
            .map(|(a, b)| (a * a - b * b).max(0.0).sqrt())
            .collect();
        let ratio = rms(&added) / rms(&mc);
        eprintln!(
            "{load}: parameters' share of the std RMS {:.3e} propagated, {:.3e} by {draws} \
             draws (ratio {ratio:.3}); the filter's own {:.3e}",
            rms(&added),
            rms(&mc),
            rms(&without[&key])
        );
        // 150 draws give the variance to about 12 % (sd sqrt(2/149)).
        assert!((0.8..=1.25).contains(&ratio), "{load}: {ratio}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The two-gauge fits keep each gauge's predicted strain: it tracks the strip's own
/// noise-free strain at both gauges (the record is 16-bit), and `identify --plot` draws
/// one measured-against-predicted panel per gauge, for the beam and the modal model.
#[test]
fn each_gauge_of_a_two_gauge_fit_is_predicted_and_plotted() {
    let fe = rig();
    let f = fit(&fe, BoundaryModel::AUTO);
    let impacts = vec![(0.1, 0.003, 20.0), (0.9, 0.004, 12.0), (1.5, 0.002, 8.0)];
    let exact = Recording {
        strain_bits: 48,
        ..Recording::at_16_bits(RATE, 2.0, impacts, 11)
    };
    let truth = fe.record_loads(&GAUGES, &exact, &|_| 0.0).strain;
    let (_, measured) = hammer(&fe, 11);
    assert_eq!(f.predicted.len(), 2);
    for i in 0..2 {
        let (prediction, noise) = (
            common::rel_rms(&f.predicted[i], &truth[i]),
            common::rel_rms(&measured[i], &truth[i]),
        );
        eprintln!(
            "gauge {}: prediction against the strip's strain {prediction:.4}, the record's \
             own {noise:.2e}, nRMS {:.4}",
            i + 1,
            f.normalised_rms[i]
        );
        assert!(prediction < 0.05, "gauge {}: {prediction}", i + 1);
        // The fit's figure is the prediction's misfit to the record.
        assert!(
            (common::rel_rms(&f.predicted[i], &measured[i]) - f.normalised_rms[i]).abs()
                < 0.2 * f.normalised_rms[i],
            "gauge {}",
            i + 1
        );
    }
    let dir = std::env::temp_dir().join(format!("dynfts-fit-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let tap = dir.join("tap.csv");
    write_hammer(&fe, &tap);
    for model in ["beam", "modal"] {
        let svg = dir.join(format!("{model}.svg"));
        common::dynfts_ok(&[
            "identify",
            "--input",
            tap.to_str().unwrap(),
            "--gauge-position",
            "0.03,0.15",
            "--model",
            model,
            "--plot",
            svg.to_str().unwrap(),
        ]);
        let picture = std::fs::read_to_string(&svg).unwrap();
        assert!(picture.starts_with("<svg"), "{model}");
        for title in ["gauge 1 (h = 0.03 m)", "gauge 2 (h = 0.15 m)"] {
            assert!(picture.contains(title), "{model}: {title}");
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}
