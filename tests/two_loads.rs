//! Force and moment together from two gauges, on a rig dynfts's model does not generate:
//! the finite-element strip of `fe_beam` on a stiff clamp, struck by 2-5 ms impacts while
//! a moment varies beneath them (a slow swing and smooth pulses), recorded at two gauges
//! on opposite faces through 16-bit A/Ds. The model is given the strip's true values, so
//! what is measured is the estimator: how its lag trades latency for the impacts.

mod common;
mod fe_beam;

use fe_beam::{FeBeam, Recording};

use fe_beam::{IMPACTS, impact_ratios, moment};

/// The seed's steel strip on a clamp 10^9 times stiffer than the compliant one, bare.
fn stiff_strip() -> FeBeam {
    FeBeam {
        clamp_translation: 1e9 * 250.0,
        clamp_rotation: 1e9 * 0.667,
        tip_mass: 0.0,
        tip_inertia: 0.0,
        ..FeBeam::steel_on_compliant_clamp()
    }
}

#[test]
fn both_loads_with_the_impacts_kept_while_the_moment_varies() {
    let dir = std::env::temp_dir().join(format!("dynfts-two-loads-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let beam = stiff_strip();
    let gauges = [(0.03, 1e-3), (0.15, -0.8e-3)];
    let rate = 2000.0;
    let rec = Recording {
        rate,
        duration: 2.0,
        impacts: IMPACTS.to_vec(),
        strain_bits: 16,
        force_bits: 16,
        strain_offset: 0.0,
        strain_drift: 0.0,
        force_offset: 0.0,
        seed: 7,
    };
    let r = beam.record_loads(&gauges, &rec, &moment);
    let input = dir.join("strain.csv");
    let mut text = String::from("time,strain_1,strain_2\n");
    for j in 0..r.time.len() {
        text.push_str(&format!(
            "{:?},{:?},{:?}\n",
            r.time[j], r.strain[0][j], r.strain[1][j]
        ));
    }
    std::fs::write(&input, text).unwrap();
    // The strip's true values, its first three modes.
    let invert = |lag: Option<&str>| {
        let output = dir.join(format!("loads-{}.csv", lag.unwrap_or("default")));
        let mut args = vec![
            "invert",
            "--input",
            input.to_str().unwrap(),
            "--output",
            output.to_str().unwrap(),
            "--gauge-position",
            "0.03,0.15",
            "--strain-per-curvature",
            "1e-3,-0.8e-3",
            "--loads",
            "force,moment",
            "--damping-ratio",
            "0.006,0.004,0.008",
        ];
        args.extend(lag.map(|l| ["--lag", l]).into_iter().flatten());
        common::dynfts_ok(&args);
        common::read_csv_columns(&output)
    };
    let score = |t: &std::collections::BTreeMap<String, Vec<f64>>| {
        let ratios = impact_ratios(rate, &t["force"]);
        let worst = |f: fn(&(f64, f64)) -> f64| {
            ratios
                .iter()
                .map(|x| (f(x) - 1.0).abs())
                .fold(0.0, f64::max)
        };
        (
            worst(|x| x.0),
            worst(|x| x.1),
            common::rel_rms(&t["moment"], &r.moment),
        )
    };
    let (one, default) = (score(&invert(Some("1"))), score(&invert(None)));
    for (label, (impulse, peak, moment)) in [("lag 1", one), ("default lag", default)] {
        eprintln!(
            "{label}: worst impulse error {impulse:.4}, worst peak error {peak:.4}, moment rel. RMS {moment:.4}"
        );
    }
    // Issue 25's figures: every impact within 5 % in impulse, the moment within 0.10.
    assert!(default.0 <= 0.05, "{default:?}");
    assert!(default.2 <= 0.10, "{default:?}");
    // The default lag is what keeps them: at lag 1 the loads are not yet told apart.
    assert!(
        one.0 > 2.0 * default.0 && one.2 > 2.0 * default.2,
        "{one:?} vs {default:?}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `--allow-unstable` with several gauges, as with one: the steel strip's gauges at 0.05
/// and 0.12 m with N = 4, force and moment, are not minimum phase (an invariant zero at
/// +2.5e3 rad/s). `invert` refuses eq. (12) there naming the zero and the option, fixed
/// alpha or automatic, and inverts with the option (a 200-sample stretch of the FE strip's
/// record, whose estimate grows but stays finite); `simulate` with it reports the
/// divergence instead of printing NaN.
#[test]
fn allow_unstable_takes_several_gauges_and_a_divergence_is_an_error() {
    let dir = std::env::temp_dir().join(format!("dynfts-unstable-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let beam = stiff_strip();
    let gauges = [(0.05, 1e-3), (0.12, 1e-3)];
    let rec = Recording::at_16_bits(2000.0, 0.1, IMPACTS[..1].to_vec(), 3);
    let r = beam.record_loads(&gauges, &rec, &moment);
    let input = dir.join("strain.csv");
    common::write_columns(
        &input,
        "time,strain_1,strain_2",
        &[&r.time, &r.strain[0], &r.strain[1]],
    );
    let output = dir.join("loads.csv");
    let run = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_dynfts"))
            .args([
                "invert",
                "--input",
                input.to_str().unwrap(),
                "--output",
                output.to_str().unwrap(),
                "--gauge-position",
                "0.05,0.12",
                "--loads",
                "force,moment",
                "--modes",
                "4",
                "--estimator",
                "seed",
            ])
            .args(extra)
            .output()
            .unwrap()
    };
    for alpha in ["0.5", "auto"] {
        let refused = run(&["--alpha", alpha]);
        let e = String::from_utf8_lossy(&refused.stderr);
        assert!(
            !refused.status.success()
                && e.contains("not minimum phase")
                && e.contains("rad/s >= 0")
                && e.contains("--allow-unstable"),
            "{alpha}: {e}"
        );
        assert!(!output.exists());
    }
    let forced = run(&["--allow-unstable"]);
    assert!(
        forced.status.success(),
        "{}",
        String::from_utf8_lossy(&forced.stderr)
    );
    let t = common::read_csv_columns(&output);
    assert_eq!(t["force"].len(), r.time.len());
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_dynfts"))
        .args([
            "simulate",
            "--scenario",
            "hammer",
            "--gauge-position",
            "0.05,0.12",
            "--loads",
            "force,moment",
            "--modes",
            "4",
            "--estimator",
            "seed",
            "--allow-unstable",
        ])
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(
        !out.status.success() && stderr.contains("non-finite") && !stdout.contains("NaN"),
        "{stdout}{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
