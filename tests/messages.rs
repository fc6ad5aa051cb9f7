//! The error and help texts a newcomer met on a fresh clone (issue 28's list), each
//! asserted in its new wording.

mod common;

use std::path::PathBuf;
use std::process::Output;

fn dynfts(args: &[&str], dir: Option<&std::path::Path>) -> Output {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_dynfts"));
    cmd.args(args);
    if let Some(d) = dir {
        cmd.current_dir(d);
    }
    cmd.output().unwrap()
}

fn stderr(args: &[&str]) -> String {
    let out = dynfts(args, None);
    assert!(!out.status.success(), "{args:?} succeeded");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn help(sub: &str) -> String {
    let out = dynfts(&[sub, "--help"], None);
    assert!(out.status.success());
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dynfts-messages-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_duration_too_long_is_called_too_long() {
    let e = stderr(&["simulate", "--scenario", "hammer", "--duration", "1e12"]);
    assert!(
        e.contains("at most 1e15 samples") && e.contains("2e15 samples"),
        "{e}"
    );
    let e = stderr(&["simulate", "--scenario", "hammer", "--duration", "1e-9"]);
    assert!(e.contains("at least one sampling period"), "{e}");
    // Streamable but too long to hold: refused before the A/D range's pass over its
    // 2e12 samples (which once ran for hours).
    let e = stderr(&["simulate", "--scenario", "hammer", "--duration", "1e9"]);
    assert!(
        e.contains("2000000000001 samples") && e.contains("in memory (the logger streams"),
        "{e}"
    );
}

#[test]
fn a_trailing_comma_in_the_header_is_named_on_line_1() {
    let d = temp("comma");
    let input = d.join("r.csv");
    std::fs::write(&input, "time,strain,\n0,0,\n0.001,0,\n").unwrap();
    let e = stderr(&[
        "invert",
        "--input",
        input.to_str().unwrap(),
        "--output",
        d.join("o.csv").to_str().unwrap(),
    ]);
    assert!(
        e.contains("line 1: column 3 of the header has no name (a trailing or doubled ','?)"),
        "{e}"
    );
}

#[test]
fn a_missing_fmu_is_named_once() {
    let d = temp("nope");
    let e = stderr(&[
        "run",
        "--fmu",
        "nope.fmu",
        "--out",
        d.join("x.mcap").to_str().unwrap(),
    ]);
    assert_eq!(e.matches("nope.fmu").count(), 1, "{e}");
    assert!(e.contains("nope.fmu: cannot open the FMU"), "{e}");
}

#[test]
fn negative_numbers_in_exponent_form_reach_the_range_check() {
    let e = stderr(&["simulate", "--scenario", "f1", "--damping", "-1e-3"]);
    assert!(
        e.contains("--damping = -0.001 is out of range: valid is [0, inf) N m^2 s"),
        "{e}"
    );
    let e = stderr(&["simulate", "--scenario", "f1", "--length", "-2e-1"]);
    assert!(e.contains("--length = -0.2 is out of range"), "{e}");
}

#[test]
fn the_damping_ratio_range_in_the_help_is_the_one_checked() {
    assert!(help("simulate").contains("each in [0, 1) (0: undamped)"));
    common::dynfts_ok(&["simulate", "--scenario", "f1", "--damping-ratio", "0"]);
    let e = stderr(&["simulate", "--scenario", "f1", "--damping-ratio", "1"]);
    assert!(e.contains("--damping-ratio[1] = 1 is out of range"), "{e}");
}

#[test]
fn run_help_names_only_what_run_takes_and_lists_the_scenarios() {
    let h = help("run");
    assert!(!h.contains("--loads"), "run --help mentions --loads");
    for value in ["- f1:", "- f2:", "- hammer:"] {
        assert!(h.contains(value), "run --help does not list {value}");
    }
    let e = stderr(&["simulate", "--scenario", "f3"]);
    assert!(e.contains("[possible values: f1, f2, hammer]"), "{e}");
}

#[test]
fn design_neither_lists_nor_takes_the_estimator_flags() {
    let h = help("design");
    for flag in [
        "--alpha",
        "--noise-std",
        "--estimator",
        "--lag",
        "--force-rate-std",
    ] {
        assert!(!h.contains(flag), "design --help lists {flag}");
    }
    let e = stderr(&["design", "--estimator", "kalman"]);
    assert!(
        e.contains("design places the gauges and does not run an estimator, so --estimator"),
        "{e}"
    );
}

#[test]
fn identify_names_its_damping_model_apart_from_the_damping_value() {
    assert!(help("identify").contains("--damping-model <DAMPING_MODEL>"));
    let e = stderr(&["identify", "--input", "x.csv", "--damping", "ratios"]);
    assert!(
        e.contains("unexpected argument '--damping'") && e.contains("'--damping-model'"),
        "{e}"
    );
}

#[test]
fn the_demo_outside_the_source_tree_lists_only_what_it_wrote() {
    let d = temp("demo");
    let out = dynfts(&["demo"], Some(&d));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let last = text.lines().last().unwrap();
    assert_eq!(
        last,
        "wrote target/dynfts-demo/{design.svg, hammer.csv, hammer.svg}"
    );
    for f in ["design.svg", "hammer.csv", "hammer.svg"] {
        assert!(d.join("target/dynfts-demo").join(f).exists(), "{f}");
    }
    assert!(!d.join("target/dynfts-demo/hammer.mcap").exists());
}
