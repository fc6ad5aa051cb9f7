//! The experimental modal route to the moment (issue 25): a hammer record commissions the
//! force's modes, a static moment calibration each gauge's strain per N m, and invert
//! estimates force and moment together. The rig is tests/fe_beam's finite-element strip
//! (a compliant clamp and a tip cap, two gauges), which shares nothing with the model; the
//! calibration is its exact static response to known moments, with an offset and noise.

mod common;
mod fe_beam;

use fe_beam::{FeBeam, Recording};
use std::path::{Path, PathBuf};

const GAUGES: [(f64, f64); 2] = [(0.03, 1e-3), (0.15, -0.8e-3)];
const RATE: f64 = 2000.0;

fn dir(label: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dynfts-moment-cal-{label}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn recording(impacts: Vec<(f64, f64, f64)>, seed: u64) -> Recording {
    Recording::at_16_bits(RATE, 2.0, impacts, seed)
}

/// The hammer record of `gauges` (time, force, strain columns).
fn hammer(fe: &FeBeam, gauges: &[(f64, f64)], path: &Path) {
    let r = fe.record_loads(
        gauges,
        &recording(
            vec![(0.1, 0.003, 20.0), (0.9, 0.004, 12.0), (1.5, 0.002, 8.0)],
            11,
        ),
        &|_| 0.0,
    );
    let time: Vec<f64> = (0..r.force.len()).map(|j| j as f64 / RATE).collect();
    let mut cols: Vec<&[f64]> = vec![&time, &r.force];
    cols.extend(r.strain.iter().map(|s| s.as_slice()));
    common::write_columns(path, &header("time,force", gauges.len()), &cols);
}

fn header(lead: &str, gauges: usize) -> String {
    if gauges == 1 {
        return format!("{lead},strain");
    }
    let strains: Vec<String> = (1..=gauges).map(|i| format!("strain_{i}")).collect();
    format!("{lead},{}", strains.join(","))
}

/// A weight moved along a lever arm: seven static moments, each gauge's exact static
/// strain plus a zero offset and +-2e-8 of noise. `sign` -1 writes the moments negated
/// (the wrong convention).
fn calibration(fe: &FeBeam, gauges: &[(f64, f64)], path: &Path, sign: f64) {
    let per_newton_metre = fe.static_strains(gauges, 0.0, 1.0);
    let moments = [0.0, 0.1, 0.2, 0.3, -0.1, -0.2, 0.0];
    let strains: Vec<Vec<f64>> = per_newton_metre
        .iter()
        .enumerate()
        .map(|(i, s)| {
            moments
                .iter()
                .enumerate()
                .map(|(j, m)| {
                    let noise = if (i + j) % 2 == 0 { 2e-8 } else { -2e-8 };
                    (1.0 + i as f64) * 1e-6 + s * m + noise
                })
                .collect()
        })
        .collect();
    let signed: Vec<f64> = moments.iter().map(|m| sign * m).collect();
    let mut cols: Vec<&[f64]> = vec![&signed];
    cols.extend(strains.iter().map(|s| s.as_slice()));
    common::write_columns(
        path,
        &header("moment [N m]", gauges.len()).replacen("time,", "", 1),
        &cols,
    );
}

fn identify(hammer: &Path, cal: &Path, positions: &str, params: &Path) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_dynfts"))
        .args(["identify", "--model", "modal", "--input"])
        .arg(hammer)
        .args(["--gauge-position", positions, "--moment-calibration"])
        .arg(cal)
        .arg("--write-params")
        .arg(params)
        .output()
        .unwrap()
}

/// Commissions `fe` by the modal route and inverts a record of `loads`; returns the worst
/// impulse error (0 without impacts) and the moment's relative RMS error.
fn modal_route(fe: &FeBeam, gauges: &[(f64, f64)], loads: &str, label: &str) -> (f64, f64) {
    let d = dir(label);
    let positions: Vec<String> = gauges.iter().map(|g| g.0.to_string()).collect();
    let (hammer_csv, cal, params) = (d.join("hammer.csv"), d.join("cal.csv"), d.join("p.json"));
    hammer(fe, gauges, &hammer_csv);
    calibration(fe, gauges, &cal, 1.0);
    let out = identify(&hammer_csv, &cal, &positions.join(","), &params);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let impacts = if loads.contains("force") {
        fe_beam::IMPACTS.to_vec()
    } else {
        vec![]
    };
    let r = fe.record_loads(gauges, &recording(impacts, 7), &fe_beam::moment);
    let input = d.join("strain.csv");
    let mut cols: Vec<&[f64]> = vec![&r.time];
    cols.extend(r.strain.iter().map(|s| s.as_slice()));
    common::write_columns(&input, &header("time", gauges.len()), &cols);
    let output = d.join("loads.csv");
    common::dynfts_ok(&[
        "invert",
        "--input",
        input.to_str().unwrap(),
        "--output",
        output.to_str().unwrap(),
        "--params",
        params.to_str().unwrap(),
        "--loads",
        loads,
    ]);
    let t = common::read_csv_columns(&output);
    let worst = match t.get("force") {
        Some(f) => fe_beam::impact_ratios(RATE, f)
            .iter()
            .map(|x| (x.0 - 1.0).abs())
            .fold(0.0, f64::max),
        None => 0.0,
    };
    let moment = common::rel_rms(&t["moment"], &r.moment);
    eprintln!("{label}: worst impulse error {worst:.4}, moment relative RMS {moment:.4}");
    std::fs::remove_dir_all(&d).ok();
    (worst, moment)
}

#[test]
fn a_hammer_record_and_a_static_calibration_estimate_force_and_moment_together() {
    let compliant = modal_route(
        &FeBeam::issue25_strip(),
        &GAUGES,
        "force,moment",
        "compliant",
    );
    let mut rigid = FeBeam::issue25_strip();
    rigid.clamp_rotation *= 1e9;
    rigid.clamp_translation *= 1e9;
    rigid.tip_mass = 0.0;
    rigid.tip_inertia = 0.0;
    let rigid = modal_route(&rigid, &GAUGES, "force,moment", "rigid");
    // Issue 25's figures, as the grey-box beam route meets them on the same rig
    // (tests/grey_box_identify.rs: 4.1 % and 0.022 there).
    for (worst, moment) in [compliant, rigid] {
        assert!(worst <= 0.05, "{worst}");
        assert!(moment <= 0.10, "{moment}");
    }
}

#[test]
fn one_gauge_and_a_calibration_estimate_the_moment_alone() {
    let (_, moment) = modal_route(
        &FeBeam::issue25_strip(),
        &GAUGES[..1],
        "moment",
        "one-gauge",
    );
    assert!(moment <= 0.10, "{moment}");
}

#[test]
fn the_moment_without_its_commissioning_or_against_the_force_is_refused_by_name() {
    let fe = FeBeam::issue25_strip();
    let d = dir("refusals");
    let (hammer_csv, cal, params) = (d.join("hammer.csv"), d.join("cal.csv"), d.join("p.json"));
    hammer(&fe, &GAUGES, &hammer_csv);
    // A modal model fitted without a calibration estimates the force only.
    common::dynfts_ok(&[
        "identify",
        "--model",
        "modal",
        "--input",
        hammer_csv.to_str().unwrap(),
        "--gauge-position",
        "0.03,0.15",
        "--write-params",
        params.to_str().unwrap(),
    ]);
    let r = fe.record_loads(&GAUGES, &recording(vec![], 7), &fe_beam::moment);
    let input = d.join("strain.csv");
    common::write_columns(
        &input,
        "time,strain_1,strain_2",
        &[&r.time, &r.strain[0], &r.strain[1]],
    );
    let e = invert_refused(&input, &params, &d);
    assert!(e.contains("--moment-calibration FILE"), "{e}");
    // Moments of the wrong sign, and gauge columns swapped.
    calibration(&fe, &GAUGES, &cal, -1.0);
    let out = identify(&hammer_csv, &cal, "0.03,0.15", &params);
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && e.contains("negate the moment column"),
        "{e}"
    );
    let swapped = [GAUGES[1], GAUGES[0]];
    calibration(&fe, &swapped, &cal, 1.0);
    let out = identify(&hammer_csv, &cal, "0.03,0.15", &params);
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && e.contains("not in the hammer record's gauge order"),
        "{e}"
    );
    // The beam model's moment follows from the beam.
    calibration(&fe, &GAUGES, &cal, 1.0);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_dynfts"))
        .args(["identify", "--input"])
        .arg(&hammer_csv)
        .args(["--gauge-position", "0.03,0.15", "--moment-calibration"])
        .arg(&cal)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && e.contains("--model modal"), "{e}");
    // A params file whose moment lists one gain for two gauges.
    let out = identify(&hammer_csv, &cal, "0.03,0.15", &params);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut p: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&params).unwrap()).unwrap();
    p["modal"]["moment"]["static_gain"] = serde_json::json!([3.7e-4]);
    std::fs::write(&params, p.to_string()).unwrap();
    let e = invert_refused(&input, &params, &d);
    assert!(
        e.contains("modal.moment.static_gain") && e.contains("one per gauge (2)"),
        "{e}"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// invert of both loads, which must be refused: its message.
fn invert_refused(input: &Path, params: &Path, d: &Path) -> String {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_dynfts"))
        .args(["invert", "--loads", "force,moment", "--input"])
        .arg(input)
        .arg("--params")
        .arg(params)
        .arg("--output")
        .arg(d.join("loads.csv"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(!d.join("loads.csv").exists());
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The FMU takes what the modal route commissions: `identify --model modal` with two
/// gauges and a moment calibration writes every gauge's modes and the moment's under the
/// FMU's names, and the DynamicForceSensor FMU (model.kind = 1, loads = 2) set from that
/// file alone inverts a record as `invert --params` does.
#[test]
fn the_fmu_runs_the_modal_route_of_two_gauges_and_the_moment_as_invert_does() {
    use dynfts::fmi::types::Status;
    use dynfts::fmi::variable::Kind;
    use dynfts::fmu::exports::*;
    let fe = FeBeam::issue25_strip();
    let d = dir("fmu");
    let (hammer_csv, cal, params) = (d.join("hammer.csv"), d.join("cal.csv"), d.join("p.json"));
    hammer(&fe, &GAUGES, &hammer_csv);
    calibration(&fe, &GAUGES, &cal, 1.0);
    let out = identify(&hammer_csv, &cal, "0.03,0.15", &params);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let file = dynfts::io::params::read(&params).unwrap();
    for name in [
        "gauges",
        "gauge2.position",
        "gauge2.modal.staticGain[1]",
        "gauge2.modal.staticResidual",
        "modal.momentStaticGain",
        "gauge2.modal.momentStaticGain",
        "modal.slopePerDeflection[1]",
    ] {
        assert!(
            file.fmu.contains_key(name),
            "the params file's fmu section lacks {name}"
        );
    }
    let r = fe.record_loads(
        &GAUGES,
        &recording(fe_beam::IMPACTS.to_vec(), 7),
        &fe_beam::moment,
    );
    let input = d.join("strain.csv");
    common::write_columns(
        &input,
        "time,strain_1,strain_2",
        &[&r.time, &r.strain[0], &r.strain[1]],
    );
    let output = d.join("loads.csv");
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
        "--estimator",
        "seed",
        "--alpha",
        "2",
    ]);
    let want = common::read_csv_columns(&output);
    // The FMU, set by name from the file's fmu section, as `dynfts run --params` sets it.
    let cb = common::null_callbacks();
    let vr = |name: &str| {
        dynfts::fmu::variables::VARIABLES
            .iter()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("the FMU declares no {name}"))
    };
    let mut force = Vec::new();
    let mut moment = Vec::new();
    unsafe {
        let c = fmi2Instantiate(
            c"modal".as_ptr(),
            1,
            dynfts::fmu::GUID.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        let mut settings: Vec<(String, f64)> = file.fmu.clone().into_iter().collect();
        settings.extend([
            ("loads".to_string(), 2.0),
            ("estimator".to_string(), 0.0),
            ("alpha".to_string(), 2.0),
        ]);
        for (name, value) in &settings {
            let v = vr(name);
            let st = match v.kind {
                Kind::Integer => fmi2SetInteger(c, &v.vr, 1, &(*value as i32)),
                _ => fmi2SetReal(c, &v.vr, 1, value),
            };
            assert_eq!(st, Status::Ok, "{name} = {value}");
        }
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        let (s1, s2) = (vr("strain").vr, vr("gauge2.strain").vr);
        assert_eq!(fmi2SetReal(c, &s1, 1, &r.strain[0][0]), Status::Ok);
        assert_eq!(fmi2SetReal(c, &s2, 1, &r.strain[1][0]), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        let dt = 1.0 / RATE;
        let outs = [vr("force").vr, vr("moment").vr];
        for j in 0..r.time.len() {
            assert_eq!(fmi2SetReal(c, &s1, 1, &r.strain[0][j]), Status::Ok);
            assert_eq!(fmi2SetReal(c, &s2, 1, &r.strain[1][j]), Status::Ok);
            assert_eq!(fmi2DoStep(c, j as f64 * dt, dt, 1), Status::Ok);
            let mut v = [0.0; 2];
            assert_eq!(fmi2GetReal(c, outs.as_ptr(), 2, v.as_mut_ptr()), Status::Ok);
            force.push(v[0]);
            moment.push(v[1]);
        }
        fmi2FreeInstance(c);
    }
    for (name, got) in [("force", &force), ("moment", &moment)] {
        let w = &want[name];
        let peak = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = got
            .iter()
            .zip(w)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        eprintln!("{name}: peak {peak:.4}, FMU vs invert {worst:.3e}");
        assert!(worst <= 1e-9 * peak, "{name}: {worst:e} of {peak}");
    }
    std::fs::remove_dir_all(&d).ok();
}
