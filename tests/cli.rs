//! The `dynfts` binary: interfaces (JSON keys, CSV columns), bad input, no partial files.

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
        &["f3", "f1, f2 or hammer"],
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
        &["line 1", "expected 'time,strain'"],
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
}
