//! The `dynfts` binary: interfaces (JSON keys, CSV columns), bad input, no partial files.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dynfts(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dynfts"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dynfts-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A failed run: non-zero exit, and stderr names every fragment.
fn assert_fails(args: &[&str], fragments: &[&str]) {
    let o = dynfts(args);
    assert!(!o.status.success(), "{args:?} succeeded");
    let e = stderr(&o);
    for f in fragments {
        assert!(e.contains(f), "{args:?}: stderr lacks '{f}':\n{e}");
    }
}

fn json(args: &[&str]) -> serde_json::Value {
    let o = dynfts(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("valid JSON")
}

fn write(path: &Path, text: &str) -> String {
    std::fs::write(path, text).unwrap();
    path.to_str().unwrap().to_string()
}

#[test]
fn design_json_has_the_documented_keys_and_the_papers_results() {
    let three = json(&[
        "design", "--beam", "unit", "--modes", "3", "--points", "200", "--json",
    ]);
    for k in [
        "modes",
        "beam",
        "tolerance",
        "points",
        "admissible_intervals",
        "h_opt",
    ] {
        assert!(three.get(k).is_some(), "missing key {k}");
    }
    let p0 = &three["points"][0];
    for k in ["h", "sigma_min", "max_zero_real", "admissible"] {
        assert!(p0.get(k).is_some(), "point lacks {k}");
    }
    assert_eq!(three["points"].as_array().unwrap().len(), 200);
    let h_opt = three["h_opt"].as_f64().unwrap();
    assert!((h_opt - 0.5).abs() < 0.01, "h_opt {h_opt}");
    let four = json(&[
        "design", "--beam", "unit", "--modes", "4", "--h", "0.5", "--json",
    ]);
    assert_eq!(four["points"][0]["admissible"], false);
    let a4 = four["admissible_intervals"][0][0].as_f64().unwrap();
    let a3 = three["admissible_intervals"][0][0].as_f64().unwrap();
    assert!(a4 > 0.5 && a3 < 0.5, "{a3} {a4}");
}

#[test]
fn design_plot_is_an_svg() {
    let d = tmpdir("plot");
    let f = d.join("design.svg");
    let o = dynfts(&[
        "design",
        "--beam",
        "unit",
        "--points",
        "50",
        "--plot",
        f.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let svg = std::fs::read_to_string(&f).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("h* ="));
}

#[test]
fn simulate_json_reports_both_estimates() {
    let v = json(&["simulate", "--beam", "unit", "--scenario", "f1", "--json"]);
    let d = v["dynamic"]["rel_rms"].as_f64().unwrap();
    let q = v["quasi_static"]["rel_rms"].as_f64().unwrap();
    assert!(d < q / 3.0, "{d} vs {q}");
    assert!(v["dynamic"]["peak_error"].is_f64() && v["quasi_static"]["peak_error"].is_f64());
}

#[test]
fn invert_reproduces_simulate_from_a_recorded_strain() {
    let d = tmpdir("roundtrip");
    let sim = d.join("sim.csv");
    let o = dynfts(&[
        "simulate",
        "--beam",
        "unit",
        "--scenario",
        "f2",
        "--alpha",
        "2",
        "--noise",
        "1e-4",
        "--adc-bits",
        "12",
        "--csv",
        sim.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&sim).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time,force,strain,force_dynamic,force_quasi_static"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let mut strain_csv = String::from("time,strain\n");
    for r in &rows {
        strain_csv.push_str(&format!("{:?},{:?}\n", r[0], r[2]));
    }
    let input = write(&d.join("strain.csv"), &strain_csv);
    let out = d.join("force.csv");
    let o = dynfts(&[
        "invert",
        "--beam",
        "unit",
        "--alpha",
        "2",
        "--input",
        &input,
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "time,force,force_quasi_static");
    let mut n = 0;
    for (j, l) in lines.enumerate() {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        // Row j is the estimate for sample j; the sampling period comes from the file.
        assert_eq!(v[0], rows[j][0]);
        let scale = 1.0;
        assert!(
            (v[1] - rows[j][3]).abs() < 1e-9 * scale,
            "row {j}: {} vs {}",
            v[1],
            rows[j][3]
        );
        assert!((v[2] - rows[j][4]).abs() < 1e-12, "row {j}");
        n += 1;
    }
    assert_eq!(n, rows.len());
}

#[test]
fn bad_model_flags_name_the_flag_value_and_range() {
    assert_fails(
        &["design", "--gauge-position", "0.3"],
        &["--gauge-position", "0.3", "(0, 0.2)"],
    );
    assert_fails(
        &["design", "--beam", "unit", "--gauge-position", "0"],
        &["--gauge-position", "= 0"],
    );
    assert_fails(&["design", "--modes", "13"], &["--modes", "13", "[1, 12]"]);
    assert_fails(
        &["simulate", "--scenario", "f1", "--modes", "21"],
        &["--modes", "21", "[1, 20]"],
    );
    assert_fails(
        &["simulate", "--scenario", "f1", "--modes", "-1"],
        &["--modes", "-1"],
    );
    assert_fails(
        &["simulate", "--scenario", "f1", "--alpha", "0.25"],
        &["--alpha", "0.25", "[0.5, inf)"],
    );
    assert_fails(
        &["design", "--length", "0"],
        &["--length", "0", "(0, inf) m"],
    );
    assert_fails(&["design", "--ei", "-2"], &["--ei", "-2"]);
    assert_fails(
        &["design", "--mass-per-length", "nan"],
        &["--mass-per-length", "NaN"],
    );
    assert_fails(
        &["design", "--damping=-1e-3"],
        &["--damping", "-0.001", "[0, inf)"],
    );
    assert_fails(
        &["design", "--strain-per-curvature", "0"],
        &["--strain-per-curvature"],
    );
    assert_fails(
        &["simulate", "--scenario", "f3"],
        &["f3", "[possible values: f1, f2, hammer]"],
    );
}

fn invert_fails(csv: &str, fragments: &[&str]) {
    let d = tmpdir(&format!("bad{}", fragments[0].len() * 31 + csv.len()));
    let input = write(&d.join("in.csv"), csv);
    let out = d.join("out.csv");
    assert_fails(
        &[
            "invert",
            "--beam",
            "unit",
            "--input",
            &input,
            "--output",
            out.to_str().unwrap(),
        ],
        fragments,
    );
    assert!(!out.exists(), "a failed invert left {}", out.display());
    let leftovers: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(leftovers.len(), 1, "stray files: {leftovers:?}");
}

#[test]
fn bad_csv_input_names_the_line_and_leaves_no_output() {
    invert_fails(
        "t,strain\n0,0\n0.001,0\n",
        &["line 1", "the first column must be 'time'"],
    );
    invert_fails(
        "time,force\n0,0\n0.001,0\n",
        &["line 1", "no column 'strain'"],
    );
    invert_fails(
        "time,strain\n0,0\n0.001,0\n0.0025,0\n",
        &["line 4", "time step"],
    );
    invert_fails("time,strain\n0,0\n0.001,nan\n", &["line 3", "not finite"]);
    invert_fails("time,strain\n0,0\n0.001,inf\n", &["line 3", "not finite"]);
    invert_fails("time,strain\n0,0\n0.001,abc\n", &["line 3", "not a number"]);
    invert_fails(
        "time,strain\n0,0\n0.001\n",
        &["line 3", "expected 2 fields"],
    );
    invert_fails("time,strain\n0,0\n", &["at least 2"]);
    invert_fails(
        "time,strain\n0,0\n0.001,0\n0.001,0\n",
        &["line 4", "does not increase"],
    );
}

#[test]
fn an_inadmissible_gauge_is_refused_with_the_admissible_region() {
    let d = tmpdir("unstable");
    let mut csv = String::from("time,strain\n");
    for j in 0..50 {
        csv.push_str(&format!(
            "{},{}\n",
            j as f64 * 1e-3,
            1e-3 * (j as f64 * 0.1).sin()
        ));
    }
    let input = write(&d.join("in.csv"), &csv);
    let out = d.join("out.csv");
    let args = [
        "invert",
        "--estimator",
        "seed",
        "--beam",
        "unit",
        "--modes",
        "4",
        "--gauge-position",
        "0.5",
        "--input",
        &input,
        "--output",
        out.to_str().unwrap(),
    ];
    assert_fails(
        &args,
        &[
            "not minimum phase",
            "N = 4",
            "admissible gauge positions",
            "[0.5903",
            "--allow-unstable",
        ],
    );
    assert!(!out.exists());
    let mut forced = args.to_vec();
    forced.push("--allow-unstable");
    assert!(dynfts(&forced).status.success());
    assert!(out.exists());
}

#[test]
fn the_demo_runs_on_the_defaults() {
    let o = dynfts(&["demo", "--beam", "unit"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("h* =") && text.contains("quasi-static"),
        "{text}"
    );
    // With the FMUs packaged, the main job ends with the system on the hammer.
    if text.contains("logging the FMU") {
        assert!(
            text.contains("system \"SensorOnBeam\"") && text.contains("forceEstimate.impacts: 9"),
            "{text}"
        );
    }
}

/// A hammer record from `simulate` (time,force,strain,... as a rig records it).
fn hammer_csv(dir: &Path, extra: &[&str]) -> String {
    let csv = dir.join("hammer.csv");
    let csv = csv.to_str().unwrap().to_string();
    let mut args = vec!["simulate", "--scenario", "hammer", "--json", "--csv", &csv];
    args.extend_from_slice(extra);
    let _ = json(&args);
    csv
}

#[test]
fn identify_fits_the_rig_and_its_parameters_drive_the_other_commands() {
    let d = tmpdir("identify");
    let csv = hammer_csv(&d, &[]);
    let params = d.join("params.json");
    let plot = d.join("fit.svg");
    let fit = json(&[
        "identify",
        "--input",
        &csv,
        "--json",
        "--write-params",
        params.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    for k in [
        "estimates",
        "standard_errors",
        "correlation",
        "normalised_rms",
        "known",
        "start",
    ] {
        assert!(fit.get(k).is_some(), "missing key {k}");
    }
    let steel_ei = 200e9 * 0.020 * 0.002f64.powi(3) / 12.0;
    let ei = fit["estimates"]["ei"].as_f64().unwrap();
    assert!((ei / steel_ei - 1.0).abs() < 0.01, "EI {ei}");
    assert!(fit["normalised_rms"].as_f64().unwrap() < 0.05);
    assert!(std::fs::read_to_string(&plot).unwrap().starts_with("<svg"));
    // The parameter file carries the fit under both vocabularies.
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&params).unwrap()).unwrap();
    assert_eq!(file["format"], "dynfts-params/1");
    assert_eq!(file["beam"]["ei"].as_f64().unwrap(), ei);
    assert_eq!(file["fmu"]["beam.EI"].as_f64().unwrap(), ei);
    let p = params.to_str().unwrap();
    // simulate and invert take it; invert reads the rig's CSV, ignoring its other columns.
    let sim = json(&["simulate", "--scenario", "hammer", "--params", p, "--json"]);
    assert_eq!(sim["beam"]["ei"].as_f64().unwrap(), ei);
    let out = d.join("force.csv");
    let o = dynfts(&[
        "invert",
        "--params",
        p,
        "--input",
        &csv,
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // A flag overrides the file.
    let sim = json(&[
        "simulate",
        "--scenario",
        "f1",
        "--params",
        p,
        "--ei",
        "3.0",
        "--json",
    ]);
    assert_eq!(sim["beam"]["ei"].as_f64().unwrap(), 3.0);
    // A damaged file is refused with its name and the field.
    let bad = d.join("bad.json");
    let text = std::fs::read_to_string(&params).unwrap().replacen(
        &format!("\"ei\": {ei}"),
        "\"ei\": -1.0",
        1,
    );
    std::fs::write(&bad, text).unwrap();
    assert_fails(
        &[
            "simulate",
            "--scenario",
            "f1",
            "--params",
            bad.to_str().unwrap(),
        ],
        &["bad.json: beam.ei", "out of range"],
    );
}

#[test]
fn identify_refuses_bad_records_with_the_reason() {
    let d = tmpdir("identify-bad");
    let csv = hammer_csv(&d, &[]);
    let text = std::fs::read_to_string(&csv).unwrap();
    // Too short.
    let short: String = text.lines().take(100).map(|l| format!("{l}\n")).collect();
    let short = write(&d.join("short.csv"), &short);
    assert_fails(
        &["identify", "--input", &short],
        &["short.csv", "too short", "at least 256"],
    );
    // No excitation: the force column all zero.
    let flat: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 0 {
                format!("{l}\n")
            } else {
                let mut f: Vec<&str> = l.split(',').collect();
                f[1] = "0";
                format!("{}\n", f.join(","))
            }
        })
        .collect();
    let flat = write(&d.join("flat.csv"), &flat);
    assert_fails(&["identify", "--input", &flat], &["no excitation"]);
    // A clipped strain: the A/D range at a fifth of the peak.
    let clipped = d.join("clipped");
    std::fs::create_dir_all(&clipped).unwrap();
    let c = hammer_csv(&clipped, &["--adc-range", "1.4e-4"]);
    assert_fails(
        &["identify", "--input", &c],
        &["strain is clipped", "consecutive samples"],
    );
    // A start a mode away ends in a wrong minimum, which is refused with the reason.
    assert_fails(
        &["identify", "--input", &csv, "--start-ei", "1e-4"],
        &["did not converge to the beam", "normalised RMS"],
    );
    // A record without a force column.
    let strain_only = write(&d.join("strain.csv"), "time,strain\n0,0\n0.001,1\n");
    assert_fails(
        &["identify", "--input", &strain_only],
        &["no column 'force'"],
    );
    assert_fails(&["identify", "--input", &csv, "--modes", "0"], &["--modes"]);
}

#[test]
fn alpha_auto_is_reported_and_a_bad_alpha_is_named() {
    let auto = json(&[
        "simulate",
        "--beam",
        "unit",
        "--scenario",
        "f1",
        "--adc-bits",
        "12",
        "--alpha",
        "auto",
        "--json",
    ]);
    let alpha = auto["alpha"].as_f64().unwrap();
    assert!(alpha > 2.0, "alpha {alpha}");
    assert_eq!(auto["alpha_auto"]["noise"]["source"], "adc_step");
    let fixed = json(&[
        "simulate",
        "--beam",
        "unit",
        "--scenario",
        "f1",
        "--adc-bits",
        "12",
        "--alpha",
        "0.5",
        "--json",
    ]);
    assert!(
        auto["dynamic"]["rel_rms"].as_f64().unwrap()
            < 0.1 * fixed["dynamic"]["rel_rms"].as_f64().unwrap()
    );
    assert!(fixed["alpha_auto"].is_null());
    assert_fails(
        &["simulate", "--scenario", "f1", "--alpha", "often"],
        &["--alpha", "neither a number nor 'auto'"],
    );
    assert_fails(
        &["simulate", "--scenario", "f1", "--alpha", "0.3"],
        &["--alpha = 0.3"],
    );
    assert_fails(
        &[
            "simulate",
            "--scenario",
            "f1",
            "--alpha",
            "auto",
            "--noise-std",
            "-1",
        ],
        &["--noise-std"],
    );
}

#[test]
fn the_kalman_estimator_is_selectable_and_compare_reports_every_estimator() {
    let k = json(&[
        "simulate",
        "--scenario",
        "hammer",
        "--estimator",
        "kalman",
        "--json",
    ]);
    assert_eq!(k["estimator"]["estimator"]["kalman"]["lag"], 1);
    let tuning = &k["estimator"]["kalman"];
    assert!(
        tuning["noise_std"].as_f64().unwrap() > 0.0
            && tuning["force_rate_std"].as_f64().unwrap() > 0.0
    );
    let seed = json(&[
        "simulate",
        "--scenario",
        "hammer",
        "--estimator",
        "seed",
        "--json",
    ]);
    // The default is the Kalman filter; --alpha alone implies eq. (12).
    let default = json(&["simulate", "--scenario", "hammer", "--json"]);
    assert_eq!(default["dynamic"], k["dynamic"]);
    let alpha = json(&[
        "simulate",
        "--scenario",
        "hammer",
        "--alpha",
        "0.5",
        "--json",
    ]);
    assert_eq!(alpha["dynamic"], seed["dynamic"]);
    assert_fails(
        &[
            "simulate",
            "--scenario",
            "f1",
            "--estimator",
            "kalman",
            "--alpha",
            "1",
        ],
        &["--alpha is eq. (12)'s", "--estimator seed"],
    );
    let (rk, rs) = (
        k["dynamic"]["rel_rms"].as_f64().unwrap(),
        seed["dynamic"]["rel_rms"].as_f64().unwrap(),
    );
    assert!(rk < 0.25 * rs, "kalman {rk} vs eq. (12) {rs}");
    // Given both tunings, no search runs and the values are used as given.
    let fixed = json(&[
        "simulate",
        "--scenario",
        "hammer",
        "--estimator",
        "kalman",
        "--noise-std",
        "6.5e-7",
        "--force-rate-std",
        "1400",
        "--lag",
        "3",
        "--json",
    ]);
    assert_eq!(
        fixed["estimator"]["kalman"]["noise_std"].as_f64().unwrap(),
        6.5e-7
    );
    assert_eq!(fixed["estimator"]["estimator"]["kalman"]["lag"], 3);
    assert_fails(
        &[
            "simulate",
            "--scenario",
            "f1",
            "--estimator",
            "kalman",
            "--lag",
            "0",
        ],
        &["--lag"],
    );
    assert_fails(
        &[
            "simulate",
            "--scenario",
            "f1",
            "--estimator",
            "kalman",
            "--force-rate-std",
            "-5",
        ],
        &["--force-rate-std"],
    );
    assert_fails(
        &["simulate", "--scenario", "f1", "--estimator", "wiener"],
        &["--estimator"],
    );
    let d = tmpdir("compare");
    let plot = d.join("sweep.svg");
    let c = json(&[
        "compare",
        "--scenario",
        "hammer",
        "--json",
        "--plot",
        plot.to_str().unwrap(),
    ]);
    let labels: Vec<String> = c["estimators"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["label"].as_str().unwrap().to_string())
        .collect();
    for want in [
        "quasi-static",
        "eq. (12), alpha 0.5",
        "alpha auto",
        "kalman, lag 1",
        "oracle",
    ] {
        assert!(
            labels.iter().any(|l| l.contains(want)),
            "{want} missing from {labels:?}"
        );
    }
    assert_eq!(c["sample_rate_sweep"].as_array().unwrap().len(), 5);
    assert_eq!(c["noise_sweep"].as_array().unwrap().len(), 4);
    assert!(std::fs::read_to_string(&plot).unwrap().starts_with("<svg"));
    assert_fails(
        &[
            "compare",
            "--scenario",
            "f1",
            "--no-sweep",
            "--plot",
            "x.svg",
        ],
        &["--plot"],
    );
}

#[test]
fn no_output_overwrites_an_input() {
    let d = tmpdir("clobber");
    let csv = d.join("strain.csv");
    let o = dynfts(&[
        "simulate",
        "--scenario",
        "f1",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = std::fs::read(&csv).unwrap();
    let link = d.join("link.csv");
    std::os::unix::fs::symlink(&csv, &link).unwrap();
    let hard = d.join("hard.csv");
    std::fs::hard_link(&csv, &hard).unwrap();
    let via_dots = format!(
        "{}/../{}/strain.csv",
        d.display(),
        d.file_name().unwrap().to_str().unwrap()
    );
    let input = csv.to_str().unwrap();
    for out in [
        input,
        link.to_str().unwrap(),
        hard.to_str().unwrap(),
        &via_dots,
    ] {
        assert_fails(
            &["invert", "--input", input, "--output", out],
            &["--output", "is the file of --input", "choose another path"],
        );
    }
    let fake_fmu = d.join("a.fmu");
    std::fs::write(&fake_fmu, b"not touched").unwrap();
    let fmu = fake_fmu.to_str().unwrap();
    let mcap = d.join("run.mcap");
    let mcap = mcap.to_str().unwrap();
    for (args, fragments) in [
        (
            vec![
                "run", "--fmu", fmu, "--input", input, "--csv", input, "--out", mcap,
            ],
            vec!["--csv", "--input"],
        ),
        (
            vec!["run", "--fmu", fmu, "--scenario", "f1", "--out", fmu],
            vec!["--out", "--fmu"],
        ),
        (
            vec![
                "run",
                "--fmu",
                fmu,
                "--scenario",
                "f1",
                "--out",
                mcap,
                "--csv",
                mcap,
            ],
            vec!["--csv", "--out", "both outputs"],
        ),
        (vec!["recover", input, input], vec!["OUTPUT", "INPUT"]),
        (
            vec![
                "simulate",
                "--scenario",
                "f1",
                "--params",
                input,
                "--csv",
                input,
            ],
            vec!["--csv", "--params"],
        ),
    ] {
        assert_fails(&args, &fragments);
    }
    assert_eq!(std::fs::read(&csv).unwrap(), before, "the input is intact");
    assert_eq!(std::fs::read(&fake_fmu).unwrap(), b"not touched");
    assert!(!Path::new(mcap).exists(), "a refused run writes nothing");
}

#[test]
fn recover_refuses_what_is_not_mcap_and_writes_nothing() {
    let d = tmpdir("recover-refuses");
    let random: Vec<u8> = (0u32..5000)
        .map(|i| (i.wrapping_mul(2654435761) >> 13) as u8)
        .collect();
    for (name, bytes, why) in [
        ("empty.mcap", b"".to_vec(), "nothing to recover"),
        (
            "text.mcap",
            b"time,strain\n0,1\n".to_vec(),
            "not an MCAP file",
        ),
        ("random.mcap", random, "not an MCAP file"),
    ] {
        let input = d.join(name);
        std::fs::write(&input, &bytes).unwrap();
        let out = d.join(format!("out-{name}"));
        assert_fails(
            &["recover", input.to_str().unwrap(), out.to_str().unwrap()],
            &[name, why],
        );
        assert!(!out.exists(), "{name}: no output");
    }
    let left: Vec<_> = std::fs::read_dir(&d).unwrap().collect();
    assert_eq!(left.len(), 3, "no temporary files are left");
}

#[test]
fn a_closed_pipe_ends_the_output_quietly() {
    use std::io::BufRead;
    let mut child = Command::new(env!("CARGO_BIN_EXE_dynfts"))
        // Far more than a pipe holds (64 KiB), so the writer meets the closed pipe.
        .args(["design", "--points", "4000", "--json"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    std::io::BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(first.starts_with('{'), "{first}");
    // The reader is gone (as with `| head -1`): the rest of the table meets a closed pipe.
    let out = child.wait_with_output().unwrap();
    use std::os::unix::process::ExitStatusExt;
    assert_eq!(out.status.signal(), Some(libc::SIGPIPE), "{:?}", out.status);
    assert!(stderr(&out).is_empty(), "{}", stderr(&out));
}

/// Only eq. (12) inverts the transmission zeros: at h = 0.1 m with N = 4 (not minimum
/// phase) the seed's estimator is refused and the Kalman filter runs, stable, and tracks.
#[test]
fn the_kalman_filter_runs_where_eq_12_is_not_minimum_phase() {
    let common = [
        "simulate",
        "--scenario",
        "hammer",
        "--modes",
        "4",
        "--duration",
        "2",
    ];
    let mut seed = common.to_vec();
    seed.extend(["--estimator", "seed"]);
    assert_fails(&seed, &["not minimum phase", "--gauge-position"]);
    let mut args = common.to_vec();
    args.extend(["--json"]);
    let j = json(&args);
    let radius = j["estimator"]["kalman_closed_loop_spectral_radius"]
        .as_f64()
        .unwrap();
    assert!(radius > 0.9 && radius < 1.0, "{radius}");
    let dynamic = j["dynamic"]["rel_rms"].as_f64().unwrap();
    let quasi = j["quasi_static"]["rel_rms"].as_f64().unwrap();
    assert!(
        dynamic < 0.2 && dynamic < quasi / 10.0,
        "{dynamic} vs {quasi}"
    );
}

/// Rig records in the dialects other tools write are read as the plain one: quoted names
/// with units, `;` or tab separators, the time in ms, times printed to 6 decimals at
/// 2048 Hz, and float32 times from t0 = 1000 s; the fit is the same to round-off.
#[test]
fn csv_dialects_give_the_same_fit() {
    let d = tmpdir("dialects");
    let plain = d.join("plain.csv");
    let o = dynfts(&[
        "simulate",
        "--scenario",
        "hammer",
        "--duration",
        "1",
        "--dt",
        "0.00048828125",
        "--csv",
        plain.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&plain).unwrap();
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let rewrite = |name: &str, header: &str, sep: &str, time: &dyn Fn(f64) -> String| {
        let mut out = format!("{header}\n");
        for r in &rows {
            let t: f64 = r[0].parse().unwrap();
            out += &format!("{}{sep}{}{sep}{}\n", time(t), r[1], r[2]);
        }
        let p = d.join(name);
        std::fs::write(&p, out).unwrap();
        p
    };
    let files = [
        rewrite("exact.csv", "time,force,strain", ",", &|t| format!("{t:?}")),
        rewrite(
            "semicolon.csv",
            "\"Time [s]\";\"Force [N]\";\"Strain [-]\"",
            ";",
            &|t| format!("{t:?}"),
        ),
        rewrite("tab.csv", "time (s)\tforce\tstrain", "\t", &|t| {
            format!("{t:?}")
        }),
        rewrite("ms.csv", "Time [ms],force,strain", ",", &|t| {
            format!("{:?}", t * 1e3)
        }),
        rewrite("six.csv", "time,force,strain", ",", &|t| format!("{t:.6}")),
        rewrite("f32.csv", "time,force,strain", ",", &|t| {
            format!("{:?}", (1000.0 + t) as f32 as f64)
        }),
    ];
    let ei: Vec<f64> = files
        .iter()
        .map(|f| {
            json(&["identify", "--input", f.to_str().unwrap(), "--json"])["estimates"]["ei"]
                .as_f64()
                .unwrap()
        })
        .collect();
    for (f, e) in files.iter().zip(&ei) {
        assert!(
            (e / ei[0] - 1.0).abs() < 1e-3,
            "{}: EI {e} vs {}",
            f.display(),
            ei[0]
        );
    }
    assert!((ei[0] / 2.6667 - 1.0).abs() < 0.01, "{}", ei[0]);
    // Milliseconds without a unit are read as seconds, with a warning that says how to fix it.
    let ms = rewrite("ms-no-unit.csv", "time,force,strain", ",", &|t| {
        format!("{:?}", t * 1e3)
    });
    let o = dynfts(&[
        "identify",
        "--input",
        ms.to_str().unwrap(),
        "--max-normalised-rms",
        "1",
    ]);
    let e = stderr(&o);
    assert!(e.contains("warning") && e.contains("time [ms]"), "{e}");
    for f in &files {
        let o = dynfts(&["identify", "--input", f.to_str().unwrap()]);
        assert!(!stderr(&o).contains("warning"), "{}", stderr(&o));
    }
    // Jittered timestamps are refused, and read at the rate given by --sample-rate.
    let jitter = rewrite("jitter.csv", "time,force,strain", ",", &|t| {
        let j = (t * 2048.0).round() as u64;
        format!(
            "{:?}",
            t + 0.3 / 2048.0 * (((j * 7919) % 13) as f64 / 13.0 - 0.5)
        )
    });
    let path = jitter.to_str().unwrap();
    assert_fails(&["identify", "--input", path], &["time step"]);
    let at_rate = json(&[
        "identify",
        "--input",
        path,
        "--sample-rate",
        "2048",
        "--json",
    ]);
    let e = at_rate["estimates"]["ei"].as_f64().unwrap();
    assert!((e / ei[0] - 1.0).abs() < 1e-9, "{e} vs {}", ei[0]);
    assert_fails(
        &["identify", "--input", path, "--sample-rate", "0"],
        &["--sample-rate"],
    );
    // A unit the reader does not know is refused by name.
    let bad = rewrite("min.csv", "time [min],force,strain", ",", &|t| {
        format!("{t:?}")
    });
    assert_fails(
        &["identify", "--input", bad.to_str().unwrap()],
        &["time unit 'min'"],
    );
}

/// A parameter file gives back every value bit for bit (JSON numbers are parsed exactly:
/// the default fast parser was off by an ulp on some fitted values, so the FMU ran with
/// other parameters than the file's).
#[test]
fn params_files_round_trip_every_value_exactly() {
    use dynfts::io::params::{ParamsFile, read, write};
    let d = tmpdir("params-roundtrip");
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    for i in 0..200 {
        // A spread of magnitudes and mantissas, with the value that once came back changed.
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let mantissa = 1.0 + (x >> 11) as f64 / (1u64 << 53) as f64;
        let c = if i == 0 {
            0.0009978975269596903
        } else {
            mantissa * 1e-3
        };
        let beam = dynfts::beam::Beam {
            length: 0.2 * mantissa,
            ei: 2.6666 * mantissa,
            mass_per_length: 0.314,
            damping: 5.2e-5 * mantissa,
            boundary: Default::default(),
        };
        let f = ParamsFile::new(beam, 0.1 * mantissa, c, None);
        let path = d.join("p.json");
        write(&path, &f).unwrap();
        let back = read(&path).unwrap();
        assert_eq!(back, f, "case {i}");
        for (k, v) in &back.fmu {
            assert_eq!(v.to_bits(), f.fmu[k].to_bits(), "{k}");
        }
    }
}

/// Damping ratios given to simulate's rig come back from identify, and a modal model's
/// parameter file drives simulate, compare and the FMU under `run`.
#[test]
fn damping_ratios_and_modal_models_round_trip_through_the_commands() {
    let d = tmpdir("ratios");
    let rec = d.join("rec.csv");
    let o = dynfts(&[
        "simulate",
        "--scenario",
        "hammer",
        "--duration",
        "2",
        "--damping-ratio",
        "0.004,0.006,0.009",
        "--csv",
        rec.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let beam = d.join("beam.json");
    let fit = json(&[
        "identify",
        "--input",
        rec.to_str().unwrap(),
        "--json",
        "--write-params",
        beam.to_str().unwrap(),
    ]);
    assert_eq!(fit["damping_model"], "ratios");
    let z: Vec<f64> = fit["damping_ratio"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    // Modes 1 and 2 within 5 %; mode 3, the last fitted, absorbs the 9 modes beyond.
    for ((got, want), tol) in z.iter().zip([0.004, 0.006, 0.009]).zip([0.05, 0.05, 0.15]) {
        assert!((got / want - 1.0).abs() < tol, "{z:?}");
    }
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&beam).unwrap()).unwrap();
    assert_eq!(file["fmu"]["damping.model"], 1.0);
    assert_eq!(
        file["fmu"]["damping.ratio[12]"],
        file["fmu"]["damping.ratio[3]"]
    );
    // The modal model of the same record, through simulate and compare.
    let modal = d.join("modal.json");
    let m = json(&[
        "identify",
        "--input",
        rec.to_str().unwrap(),
        "--model",
        "modal",
        "--json",
        "--write-params",
        modal.to_str().unwrap(),
    ]);
    assert!(m["normalised_rms"].as_f64().unwrap() < 0.05);
    let sim = json(&[
        "simulate",
        "--scenario",
        "hammer",
        "--params",
        modal.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(sim["plant_modes"], 3);
    assert!(sim["beam"]["modal"]["natural_frequency_hz"].is_array());
    assert!(sim["dynamic"]["rel_rms"].as_f64().unwrap() < 0.5);
    assert_fails(
        &[
            "simulate",
            "--scenario",
            "f1",
            "--params",
            modal.to_str().unwrap(),
            "--ei",
            "3",
        ],
        &["--ei is a beam parameter", "experimental modal model"],
    );
    assert_fails(
        &[
            "simulate",
            "--scenario",
            "f1",
            "--params",
            modal.to_str().unwrap(),
            "--modes",
            "4",
        ],
        &["--modes", "lists 3 modes"],
    );
    assert_fails(
        &[
            "simulate",
            "--scenario",
            "f1",
            "--damping-ratio",
            "0.01,1.2",
        ],
        &["--damping-ratio[2]", "1.2"],
    );
}

/// Several gauges and both loads through simulate and invert: the invert of simulate's
/// strain columns is simulate's estimate, eq. (12) and the Kalman filter both run, and
/// what cannot be done is refused with the reason.
#[test]
fn force_and_moment_from_two_gauges_through_simulate_and_invert() {
    let d = tmpdir("multi");
    let sim = d.join("sim.csv");
    let svg = d.join("loads.svg");
    let flags = ["--gauge-position", "0.03,0.12", "--loads", "force,moment"];
    let mut args = vec![
        "simulate",
        "--scenario",
        "hammer",
        "--adc-bits",
        "16",
        "--json",
        "--csv",
        sim.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ];
    args.extend(flags);
    let j = json(&args);
    let picture = std::fs::read_to_string(&svg).unwrap();
    assert!(picture.starts_with("<svg") && picture.contains("tip moment"));
    assert_eq!(j["estimator"]["estimator"], "kalman");
    assert!(
        j["scores"]["moment"]["dynamic"]["rel_rms"]
            .as_f64()
            .unwrap()
            < 0.1
    );
    assert!(j["scores"]["force"]["dynamic"]["rel_rms"].as_f64().unwrap() < 0.3);
    for imp in j["impacts"].as_array().unwrap() {
        let width = imp["duration"].as_f64().unwrap();
        if width >= 0.002 {
            assert!(
                (imp["impulse_ratio"].as_f64().unwrap() - 1.0).abs() < 0.05,
                "{imp}"
            );
        }
    }
    // The strain columns, as another tool would hand them over.
    let text = std::fs::read_to_string(&sim).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (t, s1, s2, fd, md) = (
        col("time"),
        col("strain_1"),
        col("strain_2"),
        col("force_dynamic"),
        col("moment_dynamic"),
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let input = d.join("strain.csv");
    let mut csv = String::from("time,strain[1],strain[2]\n");
    for r in &rows {
        csv.push_str(&format!("{},{},{}\n", r[t], r[s1], r[s2]));
    }
    std::fs::write(&input, csv).unwrap();
    let out = d.join("loads.csv");
    let mut inv = vec![
        "invert",
        "--input",
        input.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ];
    inv.extend(flags);
    let o = dynfts(&inv);
    assert!(o.status.success(), "{}", stderr(&o));
    let got = std::fs::read_to_string(&out).unwrap();
    let mut got_lines = got.lines();
    // The Kalman filter's standard deviations follow, one column per load: its
    // posterior, widened where the record departs from the model (never below it).
    assert_eq!(
        got_lines.next().unwrap(),
        "time,force,moment,force_quasi_static,moment_quasi_static,force_std,moment_std"
    );
    let mut std = Vec::new();
    for (g, r) in got_lines.zip(&rows) {
        let v: Vec<f64> = g.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(v[1], r[fd].parse::<f64>().unwrap());
        assert_eq!(v[2], r[md].parse::<f64>().unwrap());
        assert!(v[5].is_finite() && v[5] > 0.0 && v[6].is_finite() && v[6] > 0.0);
        std.push((v[5], v[6]));
    }
    // Widened somewhere (the hammer's impacts), the posterior elsewhere.
    let floor = std
        .iter()
        .fold((f64::MAX, f64::MAX), |m, s| (m.0.min(s.0), m.1.min(s.1)));
    assert!(
        std.iter().any(|s| s.0 > floor.0) && std.iter().filter(|s| s.0 == floor.0).count() > 10
    );
    // eq. (12) on the square system.
    let mut seed = vec![
        "simulate",
        "--scenario",
        "f1",
        "--beam",
        "unit",
        "--estimator",
        "seed",
        "--alpha",
        "2",
        "--json",
        "--gauge-position",
        "0.2,0.7",
        "--loads",
        "force,moment",
    ];
    let s = json(&seed);
    assert_eq!(s["estimator"]["estimator"], "seed");
    assert!(s["estimator"]["spectral_radius"].as_f64().unwrap() <= 1.0);
    seed.truncate(10);
    for (extra, fragments) in [
        (
            // Several gauges take the automatic alpha (tests/alpha_auto_multi.rs), but not
            // on a record too short to estimate its spectrum.
            vec![
                "--gauge-position",
                "0.2,0.7",
                "--alpha",
                "auto",
                "--duration",
                "0.1",
            ],
            vec!["--alpha auto", "at least 256 samples", "fixed --alpha"],
        ),
        (
            vec!["--gauge-position", "0.2", "--loads", "force,moment"],
            vec!["2 loads need at least 2 gauges"],
        ),
        (
            vec!["--gauge-position", "0.2,0.2", "--loads", "force,moment"],
            vec!["quasi-static relation is rank-deficient"],
        ),
        (
            vec![
                "--gauge-position",
                "0.2,0.7",
                "--strain-per-curvature",
                "1,1,1",
            ],
            vec!["--strain-per-curvature", "one per gauge (2)"],
        ),
        (
            vec!["--gauge-position", "0.2,0.7", "--loads", "force,force"],
            vec!["--loads", "force,moment"],
        ),
    ] {
        let mut a = vec!["simulate", "--scenario", "f1", "--beam", "unit"];
        a.extend(extra);
        assert_fails(&a, &fragments);
    }
    let _ = seed;
}

/// Tap, fit, deploy with two gauges: identify fits EI and both factors (signs included),
/// its parameter file carries the gauges, and invert takes them from it.
/// A simulated 2 s hammer record of two gauges (0.05 m, c = 1e-3; 0.12 m on the opposite
/// face, c = -0.8e-3) in `d`: time, force, strain_1, strain_2.
fn two_gauge_hammer(d: &std::path::Path) -> PathBuf {
    let sim = d.join("sim.csv");
    let o = dynfts(&[
        "simulate",
        "--scenario",
        "hammer",
        "--duration",
        "2",
        "--gauge-position",
        "0.05,0.12",
        "--strain-per-curvature",
        "1e-3,-0.8e-3",
        "--csv",
        sim.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    sim
}

#[test]
fn two_gauges_are_identified_and_deployed_from_the_parameter_file() {
    let d = tmpdir("gauges");
    let sim = two_gauge_hammer(&d);
    let params = d.join("p.json");
    let fit = json(&[
        "identify",
        "--input",
        sim.to_str().unwrap(),
        "--gauge-position",
        "0.05,0.12",
        "--json",
        "--write-params",
        params.to_str().unwrap(),
    ]);
    let c: Vec<f64> = fit["fit"]["strain_per_curvature"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(
        (c[0] / 1e-3 - 1.0).abs() < 0.05 && (c[1] / -0.8e-3 - 1.0).abs() < 0.05,
        "{c:?}"
    );
    assert!((fit["fit"]["ei"].as_f64().unwrap() / 2.6666666666666665 - 1.0).abs() < 0.01);
    let out = d.join("f.csv");
    let o = dynfts(&[
        "invert",
        "--params",
        params.to_str().unwrap(),
        "--input",
        sim.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("2 gauges"), "{}", stderr(&o));
    assert!(
        std::fs::read_to_string(&out)
            .unwrap()
            .starts_with("time,force,force_quasi_static,force_std\n")
    );
    // The file carries the fit's covariance (each gauge's c by its index), and invert
    // propagates it into force_std, which only grows by it.
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&params).unwrap()).unwrap();
    let names = file["covariance"]["names"].as_array().unwrap();
    assert_eq!(names[0], "EI");
    // Then each gauge's c, then any grey-box end the record asked for, by its logarithm.
    let c1 = names.iter().position(|n| n == "c[1]").unwrap();
    assert_eq!(names[c1 + 1], "c[2]");
    let ends = fit["fit"]["boundary_fitted"].as_array().unwrap();
    assert_eq!(names.len(), c1 + 2 + ends.len(), "{names:?}");
    for (n, end) in names[c1 + 2..].iter().zip(ends) {
        assert_eq!(
            n.as_str().unwrap(),
            format!("ln({})", end.as_str().unwrap())
        );
    }
    assert!(
        stderr(&o).contains("parameter covariance"),
        "{}",
        stderr(&o)
    );
    let mut bare = file.clone();
    bare.as_object_mut().unwrap().remove("covariance");
    let bare_path = d.join("bare.json");
    std::fs::write(&bare_path, bare.to_string()).unwrap();
    let out0 = d.join("f0.csv");
    let o = dynfts(&[
        "invert",
        "--params",
        bare_path.to_str().unwrap(),
        "--input",
        sim.to_str().unwrap(),
        "--output",
        out0.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let std_of = |p: &std::path::Path| -> Vec<f64> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
            .collect()
    };
    let (with, without) = (std_of(&out), std_of(&out0));
    assert!(
        with.iter()
            .zip(&without)
            .all(|(a, b)| *a >= *b * (1.0 - 1e-12))
    );
    assert!(
        with.iter()
            .zip(&without)
            .any(|(a, b)| *a > *b * (1.0 + 1e-6))
    );
}

#[test]
fn the_moment_on_an_experimental_modal_model_is_refused_with_what_commissioning_it_takes() {
    let d = tmpdir("modal-moment");
    let sim = two_gauge_hammer(&d);
    let params = d.join("modal.json");
    let o = dynfts(&[
        "identify",
        "--input",
        sim.to_str().unwrap(),
        "--gauge-position",
        "0.05,0.12",
        "--model",
        "modal",
        "--modes",
        "3",
        "--write-params",
        params.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = d.join("loads.csv");
    let o = dynfts(&[
        "invert",
        "--params",
        params.to_str().unwrap(),
        "--input",
        sim.to_str().unwrap(),
        "--loads",
        "force,moment",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let e = stderr(&o);
    for says in [
        "static moment calibration",
        "--moment-calibration FILE",
        "--loads force",
        "beam model",
    ] {
        assert!(e.contains(says), "{says}: {e}");
    }
    assert!(!out.exists());
}

/// The single gauge's rig options hold for several gauges: `--noise` sets every gauge's
/// noise, `--adc-range` every gauge's A/D full scale (clipping reported per gauge and
/// warned of), and `--force-adc-bits` the recorded force's A/D (the CSV's force column,
/// as for one gauge); the scores stay against the true loads.
#[test]
fn the_rig_options_hold_for_several_gauges() {
    let d = tmpdir("multi-rig");
    let csv = d.join("sim.csv");
    let args = |extra: &[&str]| -> Vec<String> {
        let mut a: Vec<String> = [
            "simulate",
            "--scenario",
            "hammer",
            "--gauge-position",
            "0.03,0.12",
            "--loads",
            "force,moment",
            "--duration",
            "0.5",
            "--json",
            "--csv",
            csv.to_str().unwrap(),
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        a.extend(extra.iter().map(|s| s.to_string()));
        a
    };
    let run = |extra: &[&str]| {
        let a = args(extra);
        let a: Vec<&str> = a.iter().map(|s| s.as_str()).collect();
        dynfts(&a)
    };
    let o = run(&[
        "--noise",
        "3e-8",
        "--adc-bits",
        "16",
        "--force-adc-bits",
        "8",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["noise"], serde_json::json!([3e-8, 3e-8]));
    assert_eq!(v["adc"].as_array().unwrap().len(), 2);
    assert_eq!(v["adc"][0]["bits"], 16);
    assert_eq!(v["adc"][0]["clipped_samples"], 0);
    let amplitude = 20.0; // the hammer's default peak [N]
    assert_eq!(v["force_adc"]["bits"], 8);
    assert_eq!(v["force_adc"]["range"], 1.25 * amplitude);
    // The CSV's force column is on the 8-bit A/D's grid, and not the truth.
    let t = common::read_csv_columns(&csv);
    let lsb = 2.0 * 1.25 * amplitude / 256.0;
    assert!(
        t["force"]
            .iter()
            .all(|f| ((f / lsb) - (f / lsb).round()).abs() < 1e-9)
    );
    let truth = run(&[]);
    assert!(truth.status.success(), "{}", stderr(&truth));
    let exact = common::read_csv_columns(&csv);
    assert!(
        t["force"]
            .iter()
            .zip(&exact["force"])
            .any(|(q, f)| (q - f).abs() > 0.1 * lsb)
    );
    // The same true force drives both records.
    assert_eq!(t["strain_2"].len(), exact["strain_2"].len());
    // An A/D range below the strain's peak clips, and says so.
    let o = run(&["--adc-range", "1e-6"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["adc"][0]["range"], 1e-6);
    assert!(
        v["adc"][0]["clipped_samples"].as_u64().unwrap() > 0,
        "{}",
        v["adc"]
    );
    assert!(
        stderr(&o).contains("clipped at the A/D range"),
        "{}",
        stderr(&o)
    );
    std::fs::remove_dir_all(&d).ok();
}
