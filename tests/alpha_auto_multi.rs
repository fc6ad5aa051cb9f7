//! The automatic alpha of eq. (12) for several gauges, on a rig it shares nothing with:
//! the finite-element beam of `fe_beam` (40 elements, a stiff clamp, 10- to 16-bit
//! gauges), recorded at two gauges on opposite faces. The choice never sees the force;
//! it must land near the alpha that the true force says is best.

mod common;
mod fe_beam;

use dynfts::estimate::theta::MultiTheta;
use dynfts::estimate::theta::alpha::{alpha_grid, choose_alpha_multi};
use dynfts::model::Damping;
use dynfts::model::multi::{Gauge, Load, MultiModel};
use fe_beam::{FeBeam, Recording};

const GAUGES: [(f64, f64); 2] = [(0.3, 1.0), (0.7, -0.8)];

/// The unit beam (L = EI = m = 1) as 40 finite elements on a clamp 10^6 times stiffer
/// than the beam, damped mode by mode as the model is.
fn fe_beam(h: f64, c: f64) -> FeBeam {
    let unit = dynfts::beam::unit().beam;
    FeBeam {
        length: 1.0,
        ei: 1.0,
        mass_per_length: 1.0,
        clamp_translation: 1e6,
        clamp_rotation: 1e6,
        tip_mass: 0.0,
        tip_inertia: 0.0,
        elements: 40,
        h,
        c,
        ratios: (1..=8).map(|k| unit.damping_ratio(k)).collect(),
    }
}

/// The FE beam's record at each gauge (the same motion, each gauge its own noise) and
/// the true force: smooth half-sine loads of 0.6 to 1.5 first periods.
fn record(bits: u32) -> (f64, Vec<Vec<f64>>, Vec<f64>) {
    let rate = 1000.0;
    let impacts = vec![(1.0, 0.8, 1.0), (3.5, 0.3, -0.7), (6.0, 0.5, 0.8)];
    let mut strain = Vec::new();
    let mut force = Vec::new();
    for (i, (h, c)) in GAUGES.iter().enumerate() {
        let r = fe_beam(*h, *c).record(&Recording {
            rate,
            duration: 10.0,
            impacts: impacts.clone(),
            strain_bits: bits,
            force_bits: 16,
            strain_offset: 0.0,
            strain_drift: 0.0,
            force_offset: 0.0,
            seed: i as u64 + 1,
        });
        strain.push(r.strain);
        force = r.force;
    }
    (1.0 / rate, strain, force)
}

fn model() -> MultiModel {
    let gauges: Vec<Gauge> = GAUGES
        .iter()
        .map(|(h, c)| Gauge {
            position: *h,
            strain_per_curvature: *c,
        })
        .collect();
    let unit = dynfts::beam::unit().beam;
    MultiModel::new(&unit, &gauges, &[Load::Force], 3, &Damping::Structural).unwrap()
}

#[test]
fn the_choice_lands_near_the_best_alpha_the_true_force_knows() {
    let model = model();
    for bits in [10, 12, 16] {
        let (dt, strain, force) = record(bits);
        let error = |alpha: f64| {
            MultiTheta::new(&model, dt, alpha)
                .ok()
                .map(|t| common::rel_rms(&t.invert(&strain)[0], &force))
        };
        let (best_alpha, best) = alpha_grid()
            .into_iter()
            .filter_map(|a| error(a).map(|e| (a, e)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        let choice = choose_alpha_multi(&model, dt, &strain, None).unwrap();
        let auto = error(choice.alpha).unwrap();
        eprintln!(
            "{bits} bits: best alpha {best_alpha:.3} error {best:.4}; auto {:.3} error {auto:.4}; alpha 1/2 {:.4}",
            choice.alpha,
            error(0.5).unwrap()
        );
        assert!(auto <= 1.25 * best, "{bits} bits: auto {auto} best {best}");
        assert_eq!(choice.noise.len(), 2);
        assert!(choice.predicted_rms_error[0].is_finite());
    }
}

#[test]
fn more_noise_calls_for_more_alpha() {
    let model = model();
    let (dt, strain, _) = record(12);
    let at = |sigma: Option<f64>| choose_alpha_multi(&model, dt, &strain, sigma).unwrap();
    // From the record's own noise (its quantisation, found by the choice) to ten times it.
    let own = at(None);
    let sigma = own.noise[0].sigma.max(own.noise[1].sigma);
    let (quiet, loud) = (at(Some(sigma)), at(Some(10.0 * sigma)));
    assert!(loud.alpha > quiet.alpha, "{} {}", loud.alpha, quiet.alpha);
    assert!(loud.predicted_rms_error[0] > quiet.predicted_rms_error[0]);
    // Too short a record is refused, not guessed at.
    let short: Vec<Vec<f64>> = strain.iter().map(|s| s[..100].to_vec()).collect();
    assert!(choose_alpha_multi(&model, dt, &short, None).is_err());
}

#[test]
fn the_cli_takes_alpha_auto_with_two_gauges_and_both_loads() {
    let run = |alpha: &str| -> serde_json::Value {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_dynfts"))
            .args([
                "simulate",
                "--beam",
                "unit",
                "--scenario",
                "f1",
                "--duration",
                "20",
                "--gauge-position",
                "0.3,0.7",
                "--loads",
                "force,moment",
                "--adc-bits",
                "12",
                "--json",
                "--alpha",
                alpha,
            ])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    // The sum of both loads' relative errors, the criterion's own measure.
    let score = |v: &serde_json::Value| -> f64 {
        ["force", "moment"]
            .iter()
            .map(|l| v["scores"][l]["dynamic"]["rel_rms"].as_f64().unwrap())
            .sum()
    };
    let auto = run("auto");
    let e = &auto["estimator"];
    assert_eq!(
        e["alpha_auto"]["predicted_rms_error"]
            .as_array()
            .unwrap()
            .len(),
        2
    );
    assert!(e["alpha"].as_f64().unwrap() > 1.0, "{e}");
    let best = ["1", "2", "4", "8", "16", "32", "64"]
        .iter()
        .map(|a| score(&run(a)))
        .fold(f64::INFINITY, f64::min);
    assert!(
        score(&auto) <= 1.2 * best,
        "auto {} best {best}",
        score(&auto)
    );
}

/// The stream at the automatic alpha over a record (one column per gauge): each load's
/// estimate of every sample, and the alphas it ran at.
fn stream_auto(
    model: &MultiModel,
    dt: f64,
    strain: &[Vec<f64>],
    cut: Option<usize>,
) -> (Vec<Vec<f64>>, Vec<f64>) {
    use dynfts::estimate::stream::{Stream, StreamMethod};
    let method = StreamMethod::SeedAuto { noise_std: 0.0 };
    let mut s = Stream::new(model.clone(), method.clone(), 0.5).unwrap();
    let (p, m) = (strain.len(), model.inputs());
    let y = |j: usize| -> Vec<f64> { (0..p).map(|i| strain[i][j]).collect() };
    let mut out = vec![0.0; m];
    let mut loads = vec![Vec::new(); m];
    let mut alphas = Vec::new();
    s.start(&y(0), &mut out);
    for (l, o) in out.iter().enumerate() {
        loads[l].push(*o);
    }
    for j in 1..strain[0].len() {
        if Some(j) == cut {
            // Saved and restored into a fresh stream: it goes on as if never stopped.
            let mut saved = Vec::new();
            s.save(&mut |v| saved.push(v));
            let mut it = saved.iter();
            s = Stream::new(model.clone(), method.clone(), 0.5)
                .unwrap()
                .restored(&mut || it.next().copied().ok_or("short".to_string()))
                .unwrap();
            assert!(it.next().is_none(), "the restore reads every value");
            // A sample it cannot take changes nothing.
            let before = saved.clone();
            let huge = vec![f64::MAX; p];
            assert!(s.step(&huge, dt, 0.5, &mut out).is_err());
            let mut after = Vec::new();
            s.save(&mut |v| after.push(v));
            assert!(
                before
                    .iter()
                    .zip(&after)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "a refused sample left the stream as it was"
            );
        }
        s.step(&y(j), dt, 0.5, &mut out).unwrap();
        alphas.push(s.alpha_active(0.5));
        for (l, o) in out.iter().enumerate() {
            loads[l].push(*o);
        }
    }
    (loads, alphas)
}

#[test]
fn the_streaming_choice_for_two_gauges_lands_near_the_best_fixed_alpha() {
    // What the FMU's alphaAuto runs with several gauges: the choice on the last 4096
    // samples, every 512, over the grid 0.5 sqrt(2)^k. It starts at 0.5 and first
    // chooses after 1024 samples, so it is scored from 2 s on (the impacts at 3.5 and
    // 6 s), against every fixed grid alpha scored there too.
    use dynfts::estimate::theta::alpha::{ONLINE_GRID, online_alpha};
    let model = model();
    for bits in [10, 12, 16] {
        let (dt, strain, force) = record(bits);
        let from = (2.0 / dt) as usize;
        let (auto, alphas) = stream_auto(&model, dt, &strain, None);
        let auto_error = common::rel_rms(&auto[0][from..], &force[from..]);
        let (best_alpha, best) = (0..ONLINE_GRID)
            .filter_map(|k| {
                let t = MultiTheta::new(&model, dt, online_alpha(k)).ok()?;
                let e = common::rel_rms(&t.invert(&strain)[0][from..], &force[from..]);
                Some((online_alpha(k), e))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        let used: std::collections::BTreeSet<u64> =
            alphas[from..].iter().map(|a| a.to_bits()).collect();
        eprintln!(
            "{bits} bits: best fixed alpha {best_alpha:.3} error {best:.4}; streaming choice \
             error {auto_error:.4} at alphas {:?}",
            used.iter().map(|b| f64::from_bits(*b)).collect::<Vec<_>>()
        );
        assert!(alphas[..1000].iter().all(|a| *a == 0.5), "the start");
        assert!(
            auto_error <= 1.25 * best,
            "{bits} bits: streaming choice {auto_error} best {best}"
        );
    }
}

/// The seed's steel strip as 40 finite elements on a stiff clamp, struck by
/// `fe_beam::IMPACTS` (and with the moment among `loads`, under `fe_beam::moment`) for
/// `duration` \[s\] at 2 kHz and 16 bits at `gauges` (h, c), and the steel preset's model
/// of them for `loads` with `modes` modes and `damping`.
fn steel_strip(
    gauges: &[(f64, f64)],
    loads: &[Load],
    duration: f64,
    seed: u64,
    modes: usize,
    damping: &Damping,
) -> (fe_beam::LoadsRecord, MultiModel, f64) {
    let fe = FeBeam {
        clamp_translation: 1e6 * FeBeam::steel_on_compliant_clamp().clamp_translation,
        clamp_rotation: 1e6 * FeBeam::steel_on_compliant_clamp().clamp_rotation,
        tip_mass: 0.0,
        ..FeBeam::steel_on_compliant_clamp()
    };
    let rec = Recording::at_16_bits(2000.0, duration, fe_beam::IMPACTS.to_vec(), seed);
    let none = |_: f64| 0.0;
    let moment: &dyn Fn(f64) -> f64 = if loads.contains(&Load::Moment) {
        &fe_beam::moment
    } else {
        &none
    };
    let r = fe.record_loads(gauges, &rec, moment);
    let steel = dynfts::beam::steel();
    let model = MultiModel::new(
        &steel.beam,
        &gauges
            .iter()
            .map(|(h, c)| Gauge {
                position: *h,
                strain_per_curvature: *c,
            })
            .collect::<Vec<_>>(),
        loads,
        modes,
        damping,
    )
    .unwrap();
    (r, model, 1.0 / rec.rate)
}

#[test]
fn the_streaming_choice_for_force_and_moment_survives_save_restore_and_bad_samples() {
    // Force and moment from two gauges on the seed's steel strip as 40 finite elements
    // on a stiff clamp, 16-bit.
    let gauges = [(0.04, 1e-3), (0.135, 1e-3)];
    let both = [Load::Force, Load::Moment];
    let (r, model, dt) = steel_strip(&gauges, &both, 4.0, 5, 3, &Damping::Structural);
    let (whole, alphas) = stream_auto(&model, dt, &r.strain, None);
    assert!(whole.iter().flatten().all(|v| v.is_finite()));
    // The choice has run (after 1024 samples) before the later cut; both cuts go on
    // exactly as the uninterrupted run.
    for cut in [300, 6000] {
        let (again, again_alphas) = stream_auto(&model, dt, &r.strain, Some(cut));
        for l in 0..2 {
            let same = whole[l]
                .iter()
                .zip(&again[l])
                .all(|(a, b)| a.to_bits() == b.to_bits());
            assert!(same, "load {l}, cut at {cut}");
        }
        assert_eq!(alphas, again_alphas);
    }
    assert!(
        alphas.iter().any(|a| *a != 0.5),
        "the choice ran: it left its start"
    );
}

/// Where eq. (12) at alpha = 1/2 is unstable for the gauges, the automatic alpha takes the
/// loads' spectra through the least stable alpha of its grid: the batch choice lands near
/// the best stable fixed alpha that the true force knows, and the stream runs at stable
/// grid points. Both were refused before. The gauges are a tall pair for the force alone
/// (0.02 and 0.05 m on the steel strip, N = 3, 2 kHz): no finite zeros, so minimum phase,
/// but the least squares of the pair make the recursion unstable at 1/2. The record is the
/// FE strip's.
#[test]
fn the_choice_runs_where_alpha_one_half_is_unstable() {
    use dynfts::estimate::stream::{Stream, StreamMethod};
    let gauges = [(0.02, 1e-3), (0.05, 1e-3)];
    let damping = Damping::Ratios(vec![0.006, 0.004, 0.008]);
    let (r, model, dt) = steel_strip(&gauges, &[Load::Force], 2.0, 9, 3, &damping);
    assert!(dynfts::design::is_minimum_phase(&model).unwrap());
    let e = MultiTheta::new(&model, dt, 0.5).unwrap_err().to_string();
    assert!(e.contains("unstable"), "the premise: {e}");
    let score = |est: &[Vec<f64>]| common::rel_rms(&est[0], &r.force);
    let choice = choose_alpha_multi(&model, dt, &r.strain, None).unwrap();
    let chosen = score(
        &MultiTheta::new(&model, dt, choice.alpha)
            .unwrap()
            .invert(&r.strain),
    );
    let (best_alpha, best) = alpha_grid()
        .into_iter()
        .filter_map(|a| {
            Some((
                a,
                score(&MultiTheta::new(&model, dt, a).ok()?.invert(&r.strain)),
            ))
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    eprintln!(
        "alpha 1/2 unstable: the choice {:.3} scores {chosen:.4}, the best stable alpha \
         {best_alpha:.3} {best:.4}",
        choice.alpha
    );
    assert!(
        choice.alpha > 0.5 && chosen <= 1.25 * best,
        "{chosen} vs {best}"
    );
    // The stream: built, stepped through the record, every estimate finite.
    let method = StreamMethod::SeedAuto { noise_std: 0.0 };
    let mut s = Stream::new(model.clone(), method, 0.5).unwrap();
    let y = |j: usize| [r.strain[0][j], r.strain[1][j]];
    let mut out = [0.0; 1];
    s.start(&y(0), &mut out);
    for j in 1..r.strain[0].len() {
        s.step(&y(j), dt, 0.5, &mut out).unwrap();
        assert!(out[0].is_finite(), "sample {j}");
        assert!(s.alpha_active(0.5) > 0.5, "sample {j}: a stable grid point");
    }
}
