//! `dynfts compare` with two gauges and both loads, checked row by row against what the
//! other doors give on the same record (`simulate --csv`, `invert`) and against the
//! closed-form static strain `c_i (F (L - h_i) + T) / EI`, solved here without dynfts.

mod common;

const GAUGES: [(f64, f64); 2] = [(0.05, 1e-3), (0.15, -0.8e-3)];

#[test]
fn compare_scores_two_gauges_as_the_other_doors_and_the_closed_form_do() {
    let dir = std::env::temp_dir().join(format!("dynfts-compare-multi-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rig = [
        "--scenario",
        "hammer",
        "--duration",
        "0.5",
        // No force A/D: the CSV's force column is then the true force the scores use.
        "--force-adc-bits",
        "0",
        "--gauge-position",
        "0.05,0.15",
        "--strain-per-curvature",
        "1e-3,-0.8e-3",
        "--loads",
        "force,moment",
    ];
    let json: serde_json::Value = serde_json::from_str(&common::dynfts_ok(
        &[&["compare", "--no-sweep", "--json"], &rig[..]].concat(),
    ))
    .unwrap();
    let rows = json["estimators"].as_array().unwrap();
    let row = |prefix: &str| {
        rows.iter()
            .find(|r| r["label"].as_str().unwrap().starts_with(prefix))
            .unwrap_or_else(|| panic!("no row {prefix}: {rows:?}"))
    };
    let score = |r: &serde_json::Value, load: &str| r["loads"][load]["rel_rms"].as_f64().unwrap();
    // The same record through simulate.
    let table = dir.join("rig.csv");
    common::dynfts_ok(&[&["simulate", "--csv", table.to_str().unwrap()], &rig[..]].concat());
    let rec = common::read_csv_columns(&table);
    let (force, moment) = (&rec["force"], &rec["moment"]);
    // The quasi-static row: the exact static strains, inverted here (2 x 2).
    let steel = dynfts::beam::steel().beam;
    let s: Vec<[f64; 2]> = GAUGES
        .iter()
        .map(|(h, c)| [c * (steel.length - h) / steel.ei, c / steel.ei])
        .collect();
    let det = s[0][0] * s[1][1] - s[0][1] * s[1][0];
    let (y1, y2) = (&rec["strain_1"], &rec["strain_2"]);
    let f_qs: Vec<f64> = (0..y1.len())
        .map(|j| (s[1][1] * y1[j] - s[0][1] * y2[j]) / det)
        .collect();
    let t_qs: Vec<f64> = (0..y1.len())
        .map(|j| (-s[1][0] * y1[j] + s[0][0] * y2[j]) / det)
        .collect();
    let q = row("quasi-static");
    assert!((score(q, "force") - common::rel_rms(&f_qs, force)).abs() < 1e-9 * score(q, "force"));
    assert!(
        (score(q, "moment") - common::rel_rms(&t_qs, moment)).abs() < 1e-9 * score(q, "moment")
    );
    // The Kalman row: invert's default on the CSV, scored here.
    let out = dir.join("inv.csv");
    common::dynfts_ok(
        &[
            &[
                "invert",
                "--input",
                table.to_str().unwrap(),
                "--output",
                out.to_str().unwrap(),
            ],
            &rig[6..],
        ]
        .concat(),
    );
    let inv = common::read_csv_columns(&out);
    let k = row("kalman");
    for (load, truth) in [("force", force), ("moment", moment)] {
        let here = common::rel_rms(&inv[load], truth);
        assert!(
            (score(k, load) - here).abs() < 1e-9 * here,
            "{load}: {} {here}",
            score(k, load)
        );
    }
    // The oracle is the best eq. (12) by its own criterion; the automatic choice, which
    // never sees the loads, comes within 20 % of it; the Kalman filter beats both here.
    let total = |r: &serde_json::Value| score(r, "force") + score(r, "moment");
    let (oracle, auto, half) = (
        row("eq. (12), best"),
        row("eq. (12), alpha auto"),
        row("eq. (12), alpha 0.5"),
    );
    assert!(total(oracle) <= total(half) && total(oracle) <= total(auto));
    assert!(
        total(auto) <= 1.2 * total(oracle),
        "{} {}",
        total(auto),
        total(oracle)
    );
    assert!(total(k) < total(oracle));
    // The per-impact scores are the force's.
    assert!(
        !k["loads"]["force"]["impacts"]
            .as_array()
            .unwrap()
            .is_empty()
    );
    assert!(
        k["loads"]["moment"]["impacts"]
            .as_array()
            .unwrap()
            .is_empty()
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn compare_sweeps_two_gauges_over_rate_and_resolution() {
    let json: serde_json::Value = serde_json::from_str(&common::dynfts_ok(&[
        "compare",
        "--scenario",
        "f1",
        "--beam",
        "unit",
        "--duration",
        "5",
        "--gauge-position",
        "0.3,0.7",
        "--json",
    ]))
    .unwrap();
    let rates = json["sample_rate_sweep"].as_array().unwrap();
    let bits = json["adc_bits_sweep"].as_array().unwrap();
    assert_eq!((rates.len(), bits.len()), (5, 4));
    // Finer A/D never hurts the quasi-static solve much, and eq. (12) at alpha 1/2 gains
    // from it (its error is the amplified quantisation).
    let half = |entry: &serde_json::Value| {
        entry["estimators"][1]["loads"]["force"]["rel_rms"]
            .as_f64()
            .unwrap()
    };
    assert!(
        half(&bits[3]) < half(&bits[0]),
        "{} {}",
        half(&bits[3]),
        half(&bits[0])
    );
}

/// `--plot` with two gauges draws the sample-rate sweep (the loads' errors summed, as the
/// table's sweep prints them): one curve per estimator, at the rates the JSON reports.
#[test]
fn the_sweep_of_two_gauges_is_plotted_with_every_estimator() {
    let dir = std::env::temp_dir().join(format!("dynfts-compare-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("sweep.svg");
    let args = [
        "compare",
        "--scenario",
        "hammer",
        "--duration",
        "0.3",
        "--gauge-position",
        "0.05,0.15",
        "--loads",
        "force,moment",
        "--json",
        "--plot",
        svg.to_str().unwrap(),
    ];
    let json: serde_json::Value = serde_json::from_str(&common::dynfts_ok(&args)).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("force + moment errors summed"), "{text}");
    let sweep = json["sample_rate_sweep"].as_array().unwrap();
    assert_eq!(sweep.len(), 5);
    // Samples per period of mode N fall as the period grows: 1 kHz has the fewest.
    let spp: Vec<f64> = sweep
        .iter()
        .map(|r| r["samples_per_period"].as_f64().unwrap())
        .collect();
    assert!(spp.windows(2).all(|w| w[1] > w[0]), "{spp:?}");
    for row in sweep[0]["estimators"].as_array().unwrap() {
        let label = row["label"].as_str().unwrap();
        // The SVG escapes '&' and the like; the labels here have none.
        assert!(text.contains(label), "{label} not drawn");
    }
}
