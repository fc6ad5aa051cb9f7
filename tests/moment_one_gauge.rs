//! The tip moment alone from one gauge (`--loads moment`), on a rig dynfts's model does
//! not generate: the finite-element beam of `fe_beam` driven by moment pulses on its tip's
//! slope, recorded at one gauge with noise and a 16-bit A/D.

mod common;
mod fe_beam;

use fe_beam::{FeBeam, Recording};

#[test]
fn the_moment_alone_from_one_gauge_follows_the_finite_element_beams_moment() {
    let dir = std::env::temp_dir().join(format!("dynfts-moment-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The steel strip as 40 elements on a clamp 10^6 times stiffer than the beam (an
    // ideal cantilever by another method), damped as measured beams are.
    let beam = FeBeam {
        clamp_translation: 1e6 * 250.0,
        clamp_rotation: 1e6 * 0.667,
        tip_mass: 0.0,
        tip_inertia: 0.0,
        h: 0.1,
        ..FeBeam::steel_on_compliant_clamp()
    };
    let rec = Recording {
        rate: 2000.0,
        duration: 2.0,
        // Moment pulses [N m]: (start [s], width [s], peak [N m]), 10 to 60 ms.
        impacts: vec![
            (0.2, 0.06, 0.5),
            (0.7, 0.02, -0.3),
            (1.1, 0.01, 0.4),
            (1.5, 0.04, 0.2),
        ],
        strain_bits: 16,
        force_bits: 16,
        strain_offset: 0.0,
        strain_drift: 0.0,
        force_offset: 0.0,
        seed: 5,
    };
    let r = beam.record_moment(&rec);
    let input = dir.join("strain.csv");
    // The true moment rides along as a column invert ignores.
    let mut text = String::from("time,strain,moment_true\n");
    for ((t, y), m) in r.time.iter().zip(&r.strain).zip(&r.force) {
        text.push_str(&format!("{t:?},{y:?},{m:?}\n"));
    }
    std::fs::write(&input, text).unwrap();
    let output = dir.join("moment.csv");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_dynfts"))
        .args([
            "invert",
            "--input",
            input.to_str().unwrap(),
            "--output",
            output.to_str().unwrap(),
            // h = 0.1 m: minimum phase for the moment (`dynfts design --loads moment
            // --evaluate`); at 0.05 m a zero at +551 rad/s leaves the moment one sample
            // late to a filter, and the fixed-lag smoother (--lag) is needed there.
            "--gauge-position",
            "0.1",
            "--loads",
            "moment",
            "--damping-ratio",
            "0.006,0.004,0.008",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let first = std::fs::read_to_string(&output).unwrap();
    assert_eq!(
        first.lines().next(),
        Some("time,moment,moment_quasi_static,moment_std")
    );
    let table = common::read_csv_columns(&output);
    let (moment, quasi) = (&table["moment"], &table["moment_quasi_static"]);
    let (dynamic, baseline) = (
        common::rel_rms(moment, &r.force),
        common::rel_rms(quasi, &r.force),
    );
    println!("moment from one gauge: rel. RMS {dynamic:.4} (quasi-static {baseline:.4})");
    assert!(dynamic < 0.1, "{dynamic}");
    assert!(dynamic < 0.5 * baseline, "{dynamic} {baseline}");
    // Each pulse's peak within 10 %.
    for &(t0, w, peak) in &rec.impacts {
        let (j0, j1) = ((t0 * rec.rate) as usize, ((t0 + w) * rec.rate) as usize + 4);
        let got = moment[j0..j1]
            .iter()
            .fold(0.0f64, |m, v| if v.abs() > m.abs() { *v } else { m });
        assert!(
            (got / peak - 1.0).abs() < 0.1,
            "pulse at {t0} s: {got} vs {peak}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
