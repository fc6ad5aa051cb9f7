//! Records read right: strain, force and moment units in the header, the tare, and the
//! warning of an offset. Each record is the simulator's hammer test, rewritten as another
//! tool would write it (micro-strain, percent, kN); the inversions must agree with the
//! plain-strain one.

mod common;

use common::{dynfts_ok, read_csv_columns};
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dynfts-records-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The simulator's hammer record: time and strain [1].
fn hammer(d: &Path) -> (Vec<f64>, Vec<f64>) {
    let rec = d.join("rig.csv");
    dynfts_ok(&[
        "simulate",
        "--scenario",
        "hammer",
        "--csv",
        rec.to_str().unwrap(),
    ]);
    let mut c = read_csv_columns(&rec);
    (c.remove("time").unwrap(), c.remove("strain").unwrap())
}

/// Writes `time,<strain header>` with each strain multiplied by `factor` (printed in the
/// shortest form that reads back, as most tools print).
fn write(path: &Path, header: &str, time: &[f64], strain: &[f64], factor: f64, offset: f64) {
    let mut text = format!("time,{header}\n");
    for (t, y) in time.iter().zip(strain) {
        text.push_str(&format!("{t:?},{:?}\n", (y + offset) * factor));
    }
    std::fs::write(path, text).unwrap();
}

fn invert(input: &Path, extra: &[&str]) -> std::process::Output {
    let out = input.with_extension("out.csv");
    let mut args = vec![
        "invert",
        "--alpha",
        "0.5",
        "--input",
        input.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    std::process::Command::new(env!("CARGO_BIN_EXE_dynfts"))
        .args(&args)
        .output()
        .unwrap()
}

fn force(input: &Path, extra: &[&str]) -> Vec<f64> {
    let out = invert(input, extra);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    read_csv_columns(&input.with_extension("out.csv"))
        .remove("force")
        .unwrap()
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

#[test]
fn every_strain_unit_gives_the_plain_strain_force() {
    let d = dir("units");
    let (time, strain) = hammer(&d);
    let plain = d.join("plain.csv");
    write(&plain, "strain", &time, &strain, 1.0, 0.0);
    let reference = force(&plain, &[]);
    let peak = reference.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    assert!(peak > 1.0, "the hammer record's peak is {peak} N");
    for (header, factor) in [
        ("strain [1]", 1.0),
        ("strain (-)", 1.0),
        ("strain [m/m]", 1.0),
        ("strain [µε]", 1e6),
        ("strain [με]", 1e6),
        ("strain [ue]", 1e6),
        ("strain [um/m]", 1e6),
        ("Strain (µm/m)", 1e6),
        ("strain [ppm]", 1e6),
        ("strain [mm/m]", 1e3),
        ("strain (%)", 1e2),
    ] {
        let p = d.join("scaled.csv");
        write(&p, header, &time, &strain, factor, 0.0);
        let f = force(&p, &[]);
        let diff = max_diff(&f, &reference);
        assert!(
            diff <= 1e-9 * peak,
            "{header}: the force differs by {diff} N from plain strain's"
        );
    }
    for unit in ["mV/V", "V", "µm", "N"] {
        let p = d.join("refused.csv");
        write(&p, &format!("strain [{unit}]"), &time, &strain, 1.0, 0.0);
        let out = invert(&p, &[]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{unit} was accepted");
        assert!(
            err.contains(&format!("strain unit '{unit}' is not understood")) && err.contains("µε"),
            "{unit}: {err}"
        );
    }
}

#[test]
fn force_and_moment_truth_columns_are_read_in_their_units() {
    let text = "time [ms],force [kN],moment [N mm],Strain [µε],u [V]\n\
                0,1.5,250,12,3\n\
                0.5,-0.002,-1,-3.5,4\n";
    let (_, cols, tau) = dynfts::io::record::read_named_columns(
        "rig.csv",
        text.as_bytes(),
        &["force", "moment", "strain", "u"],
    )
    .unwrap();
    assert_eq!(tau, 0.5e-3);
    assert_eq!(cols[0], vec![1500.0, -2.0]);
    assert_eq!(cols[1], vec![0.25, -0.001]);
    assert_eq!(cols[2], vec![12.0 / 1e6, -3.5 / 1e6]);
    // A column of no known quantity keeps its values.
    assert_eq!(cols[3], vec![3.0, 4.0]);
    let e = dynfts::io::record::read_named_columns(
        "rig.csv",
        "time,force [lbf],strain\n0,1,0\n1,2,0\n".as_bytes(),
        &["force", "strain"],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("rig.csv: line 1") && e.contains("force unit 'lbf'") && e.contains("kN"),
        "{e}"
    );
}

#[test]
fn a_tared_offset_record_gives_the_tared_clean_force() {
    let d = dir("tare");
    let (time, strain) = hammer(&d);
    let clean = d.join("clean.csv");
    let offset = d.join("offset.csv");
    write(&clean, "strain", &time, &strain, 1.0, 0.0);
    write(&offset, "strain", &time, &strain, 1.0, 2e-6);
    let clean_tared = force(&clean, &["--tare", "0.01"]);
    let offset_tared = force(&offset, &["--tare", "0.01"]);
    let peak = clean_tared.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    let diff = max_diff(&offset_tared, &clean_tared);
    assert!(diff <= 1e-6 * peak, "tared forces differ by {diff} N");
    // Untared, the offset is a load: the mean force moves (the issue measured 0.053 N).
    let untared = force(&offset, &[]);
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let shift = mean(&untared) - mean(&force(&clean, &[]));
    assert!(shift.abs() > 0.01, "the offset moved the mean by {shift} N");

    // The offset is warned of, with the option that removes it; the clean record is not.
    let warned = String::from_utf8_lossy(&invert(&offset, &[]).stderr).to_string();
    assert!(
        warned.contains("starts at rest at strain 1.9") && warned.contains("--tare 0.008"),
        "{warned}"
    );
    let quiet = String::from_utf8_lossy(&invert(&clean, &[]).stderr).to_string();
    assert!(!quiet.contains("warning"), "{quiet}");
    // The tare is reported.
    let tared = String::from_utf8_lossy(&invert(&offset, &["--tare", "0.01"]).stderr).to_string();
    assert!(
        tared.contains("tare: the mean of the first 20 samples (0.01 s)"),
        "{tared}"
    );
    for bad in ["0", "-1", "1e9", "0.0001"] {
        let out = invert(&offset, &["--tare", bad]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains("--tare"),
            "--tare {bad}: {err}"
        );
    }
}

/// The record's rows as text lines, header first.
fn lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(String::from)
        .collect()
}

#[test]
fn gaps_get_advice_that_works_and_short_ones_are_filled() {
    let d = dir("gaps");
    let (time, strain) = hammer(&d);
    let plain = d.join("plain.csv");
    write(&plain, "strain", &time, &strain, 1.0, 0.0);
    let rows = lines(&plain);

    // Two rows cut out: refused with the count and the flag that fills them.
    let hole = d.join("hole.csv");
    let cut: Vec<&str> = rows
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != 100 && *i != 101)
        .map(|(_, l)| l.as_str())
        .collect();
    std::fs::write(&hole, cut.join("\n") + "\n").unwrap();
    let out = invert(&hole, &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success()
            && err.contains("2 sample(s) are missing")
            && err.contains("--fill-gaps 2"),
        "{err}"
    );
    // Following it: the rows come back at their times, and the fill is reported.
    let out = invert(&hole, &["--fill-gaps", "2"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("filled 2 missing row(s) at t = 0.0495 s"),
        "{err}"
    );
    let filled = read_csv_columns(&hole.with_extension("out.csv"));
    let t = &filled["time"];
    assert_eq!(t.len(), time.len());
    assert!(max_diff(t, &time) < 1e-15);

    // A NaN and an empty sample: the advice (keep the row, give it the neighbours' mean)
    // is accepted, and --fill-gaps gives the same force.
    let nan = d.join("nan.csv");
    let mut broken = rows.clone();
    broken[50] = format!("{:?},NaN", time[49]);
    broken[51] = format!("{:?},", time[50]);
    std::fs::write(&nan, broken.join("\n") + "\n").unwrap();
    let out = invert(&nan, &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && err.contains("line 51") && err.contains("keep the row"),
        "{err}"
    );
    let err = String::from_utf8_lossy(&invert(&nan, &["--fill-gaps", "1"]).stderr).to_string();
    assert!(err.contains("2 missing samples in a row") && err.contains("--fill-gaps 2"));
    let repaired = d.join("repaired.csv");
    let mut by_hand = rows.clone();
    let (a, b) = (strain[48], strain[51]);
    by_hand[50] = format!("{:?},{:?}", time[49], a + (b - a) / 3.0);
    by_hand[51] = format!("{:?},{:?}", time[50], a + 2.0 * (b - a) / 3.0);
    std::fs::write(&repaired, by_hand.join("\n") + "\n").unwrap();
    let by_hand = force(&repaired, &[]);
    let by_flag = force(&nan, &["--fill-gaps", "2"]);
    let peak = by_hand.iter().fold(0.0f64, |m, f| m.max(f.abs()));
    assert!(max_diff(&by_hand, &by_flag) <= 1e-9 * peak);
}
