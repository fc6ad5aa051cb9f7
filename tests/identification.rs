//! Identification of EI, xi and c from a hammer test, and the automatic alpha.

mod common;

use dynfts::beam;
use dynfts::estimate::theta::Inverter;
use dynfts::estimate::theta::alpha::{NoiseLevel, NoiseSource, adc_step, alpha_grid, choose_alpha};
use dynfts::identification::{Parameters, check_record, clipping, identify, predict};
use dynfts::model::ModalModel;
use dynfts::rig::{Rig, RigRecord, Scenario, metrics};

fn truth() -> Parameters {
    let s = beam::steel();
    Parameters {
        ei: s.beam.ei,
        damping: s.beam.damping,
        strain_per_curvature: s.strain_per_curvature,
    }
}

fn rig_record() -> RigRecord {
    common::steel_hammer_rig()
}

/// The 3-mode fit of a steel record (known length, mass and gauge position).
fn fit_3_modes(r: &RigRecord, start: Option<Parameters>) -> dynfts::identification::Fit {
    identify(
        &common::steel_known(3),
        r.dt,
        &r.force_measured,
        &r.strain,
        start,
    )
    .unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn the_rig_is_the_seeds_experiment() {
    let r = rig_record();
    assert_eq!(r.plant_modes, 12);
    assert_eq!(r.dt, 0.0005);
    let (adc, fadc) = (r.adc.unwrap(), r.force_adc.unwrap());
    assert_eq!((adc.bits, fadc.bits), (12, 12));
    assert_eq!(r.clipped, 0);
    // Both recorded signals sit on their A/D grids, and the step found is the LSB.
    assert!(rel(adc_step(&r.strain).unwrap(), adc.lsb()) < 1e-9);
    assert!(rel(adc_step(&r.force_measured).unwrap(), fadc.lsb()) < 1e-9);
    // Nine half-sine impacts of 0.5-5 ms.
    let impacts = dynfts::rig::impact_errors(&r.force, &r.force, r.dt);
    assert_eq!(impacts.len(), 9);
    for i in 0..9 {
        let imp = dynfts::rig::hammer_impact(i);
        let t1 = 2.0 * std::f64::consts::PI / beam::steel().beam.natural_frequency(1);
        let width = imp.width * t1;
        assert!((0.0005..=0.005).contains(&width), "impact {i}: {width} s");
    }
}

#[test]
fn an_exact_model_is_recovered_exactly() {
    // No mismatch, no noise, no A/D: the least-squares minimum is the truth itself.
    let s = beam::steel();
    let rig = Rig {
        plant_modes: 3,
        adc_bits: None,
        force_adc_bits: None,
        noise: Some(0.0),
        ..Rig::defaults(Scenario::Hammer)
    };
    let r = rig
        .record(
            Scenario::Hammer,
            &s.beam,
            s.gauge_position,
            s.strain_per_curvature,
        )
        .unwrap();
    let fit = fit_3_modes(&r, None);
    let t = truth();
    assert!(rel(fit.parameters.ei, t.ei) < 1e-7, "{:?}", fit.parameters);
    assert!(rel(fit.parameters.damping, t.damping) < 1e-6);
    assert!(rel(fit.parameters.strain_per_curvature, t.strain_per_curvature) < 1e-7);
    assert!(fit.normalised_rms < 1e-7);
    // The predicted strain is the model's.
    let again = predict(
        &common::steel_known(3),
        &fit.parameters,
        r.dt,
        &r.force_measured,
    )
    .unwrap();
    // The predicted strain is the model's plus the offset and drift left to the record,
    // which on an exact record are round-off.
    assert!(fit.strain_offset.abs() < 1e-15 && fit.strain_drift.abs() < 1e-15);
    for (j, (a, p)) in again.iter().zip(&fit.predicted).enumerate() {
        let line = fit.strain_offset + fit.strain_drift * j as f64 * r.dt;
        assert!(
            (a + line - p).abs() <= 1e-12 * a.abs().max(1e-9),
            "{j}: {a} {p}"
        );
    }
}

#[test]
fn the_12_bit_rig_with_12_true_modes_gives_the_beam_within_the_tolerances() {
    let r = rig_record();
    let fit = fit_3_modes(&r, None);
    let (p, t) = (fit.parameters, truth());
    assert!(rel(p.ei, t.ei) < 0.01, "EI {} vs {}", p.ei, t.ei);
    assert!(rel(p.strain_per_curvature, t.strain_per_curvature) < 0.05);
    assert!(rel(p.damping, t.damping) < 0.20);
    let se = fit.standard_errors;
    for v in [se.ei, se.damping, se.strain_per_curvature] {
        assert!(v.is_finite() && v > 0.0);
    }
    assert!(fit.normalised_rms < 0.05, "{}", fit.normalised_rms);
    for i in 0..3 {
        assert!((fit.correlation[i][i] - 1.0).abs() < 1e-9);
    }
}

#[test]
fn the_fit_converges_from_starts_30_percent_off() {
    let r = rig_record();
    let reference = fit_3_modes(&r, None).parameters;
    let t = truth();
    for (fe, fx, fc) in [
        (1.3, 1.3, 1.3),
        (0.7, 0.7, 0.7),
        (1.3, 0.7, 1.3),
        (0.7, 1.3, 0.7),
    ] {
        let start = Parameters {
            ei: t.ei * fe,
            damping: t.damping * fx,
            strain_per_curvature: t.strain_per_curvature * fc,
        };
        let fit = fit_3_modes(&r, Some(start));
        assert_eq!(fit.start, start);
        let p = fit.parameters;
        assert!(rel(p.ei, reference.ei) < 1e-6, "{start:?}: {p:?}");
        assert!(rel(p.damping, reference.damping) < 1e-4, "{start:?}: {p:?}");
        assert!(rel(p.strain_per_curvature, reference.strain_per_curvature) < 1e-6);
    }
}

#[test]
fn bad_records_are_refused_with_the_reason() {
    let r = rig_record();
    let msg = |e: dynfts::Error| e.to_string();
    let short = check_record(r.dt, &r.force_measured[..100], &r.strain[..100]).unwrap_err();
    assert!(msg(short).contains("too short"));
    let flat = vec![0.0; r.strain.len()];
    let none = check_record(r.dt, &flat, &r.strain).unwrap_err();
    assert!(msg(none).contains("no excitation"));
    let dead = check_record(r.dt, &r.force_measured, &flat).unwrap_err();
    assert!(msg(dead).contains("no response"));
    // A strain A/D range at half the peak clips every large swing.
    let s = beam::steel();
    let peak = r.strain.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let clipped = Rig {
        adc_range: Some(0.5 * peak),
        ..Rig::defaults(Scenario::Hammer)
    }
    .record(
        Scenario::Hammer,
        &s.beam,
        s.gauge_position,
        s.strain_per_curvature,
    )
    .unwrap();
    assert!(clipped.clipped > 0);
    let (run, _) = clipping(&clipped.strain).expect("clipping is detected");
    assert!(run >= 3);
    let e = identify(
        &common::steel_known(3),
        r.dt,
        &clipped.force_measured,
        &clipped.strain,
        None,
    );
    assert!(msg(e.unwrap_err()).contains("clipped"));
    // The unclipped rig has no run of 3 samples at its extremes.
    assert!(clipping(&r.strain).is_none() && clipping(&r.force_measured).is_none());
    let mut nan = r.strain.clone();
    nan[7] = f64::NAN;
    assert!(msg(check_record(r.dt, &r.force_measured, &nan).unwrap_err()).contains("sample 7"));
}

/// Relative RMS error of eq. (12) at alpha on a record, against the true force.
fn error_at(model: &ModalModel, r: &RigRecord, alpha: f64) -> f64 {
    let u = Inverter::new(model, r.dt, alpha).unwrap().invert(&r.strain);
    metrics(&r.force, &u, 0).rel_rms
}

/// The best fixed alpha on the grid (8 per octave, 1/2 to 2048) and its error.
fn best_fixed(model: &ModalModel, r: &RigRecord) -> (f64, f64) {
    alpha_grid()
        .into_iter()
        .filter(|a| *a <= 2048.0)
        .map(|a| (a, error_at(model, r, a)))
        .min_by(|x, y| x.1.total_cmp(&y.1))
        .unwrap()
}

#[test]
fn automatic_alpha_on_the_unit_beam_at_1_khz_12_bit() {
    let u = beam::unit();
    let r = common::unit_12_bit(Scenario::F1, 0.001);
    let model = ModalModel::new(&u.beam, 0.5, 1.0, 3).unwrap();
    // The case of the issue: alpha = 1/2 amplifies the quantisation noise past 1, while
    // alpha near 5 is below 0.1.
    assert!(error_at(&model, &r, 0.5) > 1.0);
    let (best_alpha, best) = best_fixed(&model, &r);
    assert!(best < 0.1 && best_alpha > 2.0, "{best_alpha} {best}");
    let choice = choose_alpha(&model, r.dt, &r.strain, None).unwrap();
    // The noise level is the record's own A/D quantisation.
    assert_eq!(choice.noise.source, NoiseSource::AdcStep);
    let lsb = r.adc.unwrap().lsb();
    assert!(rel(choice.noise.sigma, lsb / 12f64.sqrt()) < 1e-9);
    let auto = error_at(&model, &r, choice.alpha);
    assert!(
        auto <= 1.2 * best,
        "auto alpha {} gives {auto}, best {best_alpha} gives {best}",
        choice.alpha
    );
}

#[test]
fn automatic_alpha_on_the_rig_with_fitted_parameters() {
    let r = rig_record();
    let known = common::steel_known(3);
    let fit = identify(&known, r.dt, &r.force_measured, &r.strain, None).unwrap();
    let model = fit.model(&known, 3).unwrap();
    let (_, best) = best_fixed(&model, &r);
    let choice = choose_alpha(&model, r.dt, &r.strain, None).unwrap();
    let auto = error_at(&model, &r, choice.alpha);
    assert!(
        auto <= 1.2 * best,
        "auto {} gives {auto}, best {best}",
        choice.alpha
    );
}

#[test]
fn the_predicted_error_grows_with_the_noise_and_alpha_with_it() {
    let u = beam::unit();
    let r = common::unit_12_bit(Scenario::F1, 0.001);
    let model = ModalModel::new(&u.beam, 0.5, 1.0, 3).unwrap();
    let at = |sigma: f64| {
        choose_alpha(
            &model,
            r.dt,
            &r.strain,
            Some(NoiseLevel {
                sigma,
                lsb: None,
                source: NoiseSource::Given,
            }),
        )
        .unwrap()
    };
    // From the record's true noise level (its quantisation) to ten times more. (Far
    // below the true level the noise passes for force content that eq. (12) cannot
    // follow, which also calls for a large alpha, so the rule is not monotone there.)
    let lsb = r.adc.unwrap().lsb();
    let (quiet, loud) = (at(lsb / 12f64.sqrt()), at(10.0 * lsb / 12f64.sqrt()));
    assert!(loud.alpha > quiet.alpha, "{} {}", loud.alpha, quiet.alpha);
    assert!(loud.predicted_rms_error > quiet.predicted_rms_error);
    // Too short a record is refused, not guessed at.
    assert!(choose_alpha(&model, r.dt, &r.strain[..100], None).is_err());
}

#[test]
fn the_truncated_static_gain_is_a_few_percent_off_but_the_fitted_c_is_not() {
    // The bias the issue asks to quantify: the 3-mode static gain against the 12-mode
    // truth's at the gauge, both against the exact static strain c F (L - h) / EI. The
    // fit weighs the resonant response, where three modes are accurate, so c does not
    // absorb the static bias.
    let s = beam::steel();
    let exact = s.strain_per_curvature * (s.beam.length - s.gauge_position) / s.beam.ei;
    let g = |n| {
        ModalModel::new(&s.beam, s.gauge_position, s.strain_per_curvature, n)
            .unwrap()
            .static_gain()
    };
    let (g3, g12) = (g(3), g(12));
    assert!(rel(g12, exact) < 0.01);
    assert!(
        rel(g3, exact) < 0.05,
        "3-mode static gain off by {}",
        rel(g3, exact)
    );
    eprintln!(
        "static gain: 3 modes {:+.3} %, 12 modes {:+.3} % of the exact beam",
        100.0 * (g3 / exact - 1.0),
        100.0 * (g12 / exact - 1.0)
    );
    let r = rig_record();
    let fit = fit_3_modes(&r, None);
    let c_err = rel(fit.parameters.strain_per_curvature, s.strain_per_curvature);
    assert!(c_err < 0.5 * rel(g3, exact), "c off by {c_err}");
    eprintln!("fitted c off by {:+.3} %", 100.0 * c_err);
}

#[test]
fn automatic_alpha_holds_from_1_to_20_khz() {
    // Heavily oversampled records: the spectrum must still resolve the first mode (its
    // segments span four periods of it) and tones of the quantisation beyond the force's
    // band must not pass for force.
    let u = beam::unit();
    let model = ModalModel::new(&u.beam, 0.5, 1.0, 3).unwrap();
    for dt in [0.0005, 0.0001, 0.00005] {
        let r = common::unit_12_bit(Scenario::F1, dt);
        let choice = choose_alpha(&model, r.dt, &r.strain, None).unwrap();
        let auto = error_at(&model, &r, choice.alpha);
        let best = alpha_grid()
            .into_iter()
            .step_by(2)
            .filter(|a| *a <= 2048.0)
            .map(|a| error_at(&model, &r, a))
            .fold(f64::INFINITY, f64::min);
        assert!(
            auto <= 1.2 * best,
            "dt {dt}: auto {} gives {auto}, best {best}",
            choice.alpha
        );
    }
}

/// A start completes what is given and estimates nothing that is: the damping is 1 % on
/// mode 1 at the given EI (the closed form of the beam's first frequency), and c is the
/// least-squares gain at the given EI and damping, offsets and drift aside (its residual is
/// orthogonal to the prediction once both lose their least-squares lines).
#[test]
fn a_partial_start_is_completed_at_the_given_values() {
    let r = rig_record();
    let known = common::steel_known(3);
    let ei = 2.0; // 25 % below the beam's
    let s = dynfts::identification::complete_start(
        &known,
        r.dt,
        &r.force_measured,
        &r.strain,
        Some(ei),
        None,
        None,
    )
    .unwrap();
    assert_eq!(s.ei, ei);
    let beam = beam::Beam {
        length: known.length,
        ei,
        mass_per_length: known.mass_per_length,
        damping: 0.0,
        boundary: Default::default(),
    };
    let omega1 = beam.natural_frequency(1);
    assert!(rel(s.damping, 0.01 * ei / omega1) < 1e-12, "{}", s.damping);
    let unit = Parameters {
        strain_per_curvature: 1.0,
        ..s
    };
    // Both less their least-squares lines (offsets and drift are the record's, not the
    // beam's), by the normal equations of a line.
    let less_line = |x: &[f64]| -> Vec<f64> {
        let n = x.len() as f64;
        let (sj, sjj) = (n * (n - 1.0) / 2.0, (n - 1.0) * n * (2.0 * n - 1.0) / 6.0);
        let sx: f64 = x.iter().sum();
        let sjx: f64 = x.iter().enumerate().map(|(j, v)| j as f64 * v).sum();
        let b = (n * sjx - sj * sx) / (n * sjj - sj * sj);
        let a = (sx - b * sj) / n;
        x.iter()
            .enumerate()
            .map(|(j, v)| v - a - b * j as f64)
            .collect()
    };
    let y1 = less_line(&predict(&known, &unit, r.dt, &r.force_measured).unwrap());
    let y = less_line(&r.strain);
    let orthogonal: f64 = y1
        .iter()
        .zip(&y)
        .map(|(p, y)| (y - s.strain_per_curvature * p) * p)
        .sum();
    let scale: f64 = y1.iter().zip(&y).map(|(p, y)| (y * p).abs()).sum();
    assert!(orthogonal.abs() < 1e-9 * scale, "{orthogonal} of {scale}");
    // All three given: exactly those, whatever the record.
    let given = dynfts::identification::complete_start(
        &known,
        r.dt,
        &r.force_measured,
        &r.strain,
        Some(3.0),
        Some(1e-4),
        Some(2e-3),
    )
    .unwrap();
    assert_eq!(
        (given.ei, given.damping, given.strain_per_curvature),
        (3.0, 1e-4, 2e-3)
    );
    // The default start is the same completion with nothing given.
    let auto =
        dynfts::identification::default_start(&known, r.dt, &r.force_measured, &r.strain).unwrap();
    let none = dynfts::identification::complete_start(
        &known,
        r.dt,
        &r.force_measured,
        &r.strain,
        None,
        None,
        None,
    )
    .unwrap();
    assert_eq!(auto, none);
}

/// With all three --start-* flags the automatic start is not computed, so a record it
/// refuses (the strain negated: a negative least-squares gain) still reaches the fit.
#[test]
fn a_full_start_skips_the_automatic_one() {
    let r = rig_record();
    let known = common::steel_known(3);
    let negated: Vec<f64> = r.strain.iter().map(|y| -y).collect();
    let e = dynfts::identification::default_start(&known, r.dt, &r.force_measured, &negated)
        .unwrap_err()
        .to_string();
    assert!(e.contains("positive gain"), "{e}");
    let s = dynfts::identification::complete_start(
        &known,
        r.dt,
        &r.force_measured,
        &negated,
        Some(2.6),
        Some(1e-4),
        Some(1e-3),
    );
    assert!(s.is_ok(), "{s:?}");
}

/// Offsets and drift are the record's, not the beam's: an un-zeroed gauge (2e-5), a force
/// channel reading 0.5 N high and a thermal drift of 2e-6 strain/s give the beam within
/// the same tolerances as the clean record, and the fit reports the strain's offset and
/// drift (the force offset arrives as its static strain, c (L - h) / EI per newton). The
/// flat offset baseline is not taken for clipping.
#[test]
fn offsets_and_drift_are_fitted_not_refused() {
    let r = rig_record();
    let (offset, drift, force_offset) = (2e-5, 2e-6, 0.5);
    let strain: Vec<f64> = r
        .strain
        .iter()
        .zip(&r.time)
        .map(|(y, t)| y + offset + drift * t)
        .collect();
    let force: Vec<f64> = r.force_measured.iter().map(|f| f + force_offset).collect();
    assert_eq!(clipping(&force), None, "the offset baseline is no limit");
    let known = common::steel_known(3);
    let fit = identify(&known, r.dt, &force, &strain, None).unwrap();
    let (p, t) = (fit.parameters, truth());
    assert!(rel(p.ei, t.ei) < 0.01, "EI {} vs {}", p.ei, t.ei);
    assert!(rel(p.strain_per_curvature, t.strain_per_curvature) < 0.05);
    assert!(fit.normalised_rms < 0.05, "{}", fit.normalised_rms);
    // The strain offset the fit leaves: the gauge's, less the static strain of the force
    // offset (the model carries that one), as the clean fit sees it.
    let clean = fit_3_modes(&r, None);
    let static_strain = t.strain_per_curvature * (known.length - known.gauge_position) / t.ei;
    let expected = clean.strain_offset + offset - force_offset * static_strain;
    assert!(
        (fit.strain_offset - expected).abs() < 0.05 * offset,
        "{} vs {expected}",
        fit.strain_offset
    );
    assert!(
        (fit.strain_drift - clean.strain_drift - drift).abs() < 0.05 * drift,
        "{}",
        fit.strain_drift
    );
}

/// The automatic start finds mode 1 between spectral bins (a parabola through the log
/// power, on the strain less its line), so short records start near the beam: within 3 %
/// in EI from 0.5 s on (it was 32 % off at 0.5 s and 8 % at 1-2 s with the bin alone),
/// and the stiffness-damped rig gives EI within 1 % and c within 5 % from 0.5 s to 10 s
/// at 1 and 5 kHz, two seeds each.
#[test]
fn short_records_start_near_the_beam_and_fit_it() {
    let p = beam::steel();
    let known = common::steel_known(3);
    let t = truth();
    for dt in [1e-3, 2e-4] {
        for duration in [0.5, 2.0, 10.0] {
            for seed in [1, 3] {
                let rig = Rig {
                    duration: Some(duration),
                    dt,
                    seed,
                    ..Rig::defaults(Scenario::Hammer)
                };
                let r = rig
                    .record(Scenario::Hammer, &p.beam, 0.1, p.strain_per_curvature)
                    .unwrap();
                let case = format!("dt {dt} s, {duration} s, seed {seed}");
                let start = dynfts::identification::default_start(
                    &known,
                    r.dt,
                    &r.force_measured,
                    &r.strain,
                )
                .unwrap();
                assert!(rel(start.ei, t.ei) < 0.03, "{case}: start EI {}", start.ei);
                let fit = fit_3_modes(&r, None);
                assert!(
                    rel(fit.parameters.ei, t.ei) < 0.01,
                    "{case}: {:?}",
                    fit.parameters
                );
                assert!(
                    rel(fit.parameters.strain_per_curvature, t.strain_per_curvature) < 0.05,
                    "{case}: {:?}",
                    fit.parameters
                );
            }
        }
    }
}

/// A hammer record of the steel beam with every mode damped by the same ratio (12-mode
/// truth), at `rate` [Hz] through `bits`-bit A/Ds.
fn uniformly_damped_record(zeta: f64, rate: f64, bits: u32, duration: f64) -> RigRecord {
    let s = beam::steel();
    let rig = Rig {
        dt: 1.0 / rate,
        duration: Some(duration),
        adc_bits: Some(bits),
        force_adc_bits: Some(bits),
        ..Rig::defaults(Scenario::Hammer)
    };
    let plant = ModalModel::with_damping(
        &s.beam,
        s.gauge_position,
        s.strain_per_curvature,
        12,
        &dynfts::model::Damping::Ratios(vec![zeta]),
    )
    .unwrap();
    rig.record_plant(Scenario::Hammer, plant).unwrap()
}

#[test]
fn uniform_modal_damping_is_fitted_as_ratios_and_gives_the_beam() {
    use dynfts::identification::{DampingModel, identify_damped};
    // What was seen: 0.3-1 % on every mode, 1-5 kHz, 12/16-bit, 2-10 s gave a normalised
    // RMS of 0.23-0.40 with xi alone, and c 29 % low when forced through.
    let truth = truth();
    for (zeta, rate, bits, duration) in [
        (0.003, 1000.0, 12, 2.0),
        (0.005, 2000.0, 16, 4.0),
        (0.01, 5000.0, 12, 2.0),
        (0.006, 2000.0, 12, 10.0),
    ] {
        let r = uniformly_damped_record(zeta, rate, bits, duration);
        // Mode 3 (715 Hz) is above the Nyquist frequency at 1 kHz.
        let known = common::steel_known(if rate < 1500.0 { 2 } else { 3 });
        let xi = identify(&known, r.dt, &r.force_measured, &r.strain, None);
        let fit = identify_damped(
            &known,
            r.dt,
            &r.force_measured,
            &r.strain,
            None,
            DampingModel::Auto,
        )
        .unwrap();
        println!(
            "zeta {zeta} {rate} Hz {bits} bit {duration} s: xi-only nrms {:?}, auto {:?} nrms {:.4}, EI {:+.4}, c {:+.4}, ratios {:?}",
            xi.as_ref().map(|f| f.normalised_rms).ok(),
            fit.damping_model,
            fit.normalised_rms,
            fit.parameters.ei / truth.ei - 1.0,
            fit.parameters.strain_per_curvature / truth.strain_per_curvature - 1.0,
            fit.damping_ratio
        );
        assert_eq!(fit.damping_model, DampingModel::Ratios);
        assert!(fit.normalised_rms < 0.05, "{}", fit.normalised_rms);
        assert!(rel(fit.parameters.ei, truth.ei) < 0.01);
        assert!(
            rel(
                fit.parameters.strain_per_curvature,
                truth.strain_per_curvature
            ) < 0.05
        );
        for z in fit.damping_ratio.as_ref().unwrap().iter().take(2) {
            assert!(rel(*z, zeta) < 0.1, "{z} vs {zeta}");
        }
        // And xi alone explains it worse: the ratios are the data's choice, not a default.
        if let Ok(x) = xi {
            assert!(x.normalised_rms > 1.5 * fit.normalised_rms);
        }
    }
}

#[test]
fn a_mode_above_nyquist_is_named_in_the_refusal() {
    use dynfts::identification::{DampingModel, identify_damped};
    let r = uniformly_damped_record(0.003, 1000.0, 12, 2.0);
    let known = common::steel_known(3);
    let e = identify_damped(
        &known,
        r.dt,
        &r.force_measured,
        &r.strain,
        None,
        DampingModel::Ratios,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("mode 3") && e.contains("Nyquist") && e.contains("--modes 2"),
        "{e}"
    );
}

#[test]
fn structural_damping_is_kept_when_the_ratios_add_nothing() {
    use dynfts::identification::{DampingModel, identify_damped};
    let r = rig_record();
    let known = common::steel_known(3);
    let fit = identify_damped(
        &known,
        r.dt,
        &r.force_measured,
        &r.strain,
        None,
        DampingModel::Auto,
    )
    .unwrap();
    assert_eq!(fit.damping_model, DampingModel::Structural);
    let plain = identify(&known, r.dt, &r.force_measured, &r.strain, None).unwrap();
    assert_eq!(fit.parameters, plain.parameters);
}

#[test]
fn two_gauges_give_ei_the_damping_and_both_factors_with_their_signs() {
    use dynfts::identification::DampingModel;
    use dynfts::identification::gauges::{BoundaryModel, KnownGauges, identify_gauges};
    use dynfts::model::multi::{Gauge, Load, MultiModel};
    use dynfts::rig::multi::MultiRig;
    let s = beam::steel();
    let gauges = [
        Gauge {
            position: 0.05,
            strain_per_curvature: 1e-3,
        },
        Gauge {
            position: 0.12,
            strain_per_curvature: -0.8e-3,
        },
    ];
    let plant = MultiModel::new(
        &s.beam,
        &gauges,
        &[Load::Force],
        12,
        &dynfts::model::Damping::Structural,
    )
    .unwrap();
    let rig = MultiRig {
        force_scenario: Scenario::Hammer,
        dt: 0.0005,
        duration: 2.0,
        force_amplitude: 20.0,
        moment_amplitude: 0.0,
        adc_bits: Some(12),
        adc_range: None,
        noise: None,
        force_adc_bits: None,
        seed: 3,
    };
    let r = rig.record(&plant).unwrap();
    let known = KnownGauges {
        length: s.beam.length,
        mass_per_length: s.beam.mass_per_length,
        positions: vec![0.05, 0.12],
        modes: 3,
    };
    let fit = identify_gauges(
        &known,
        rig.dt,
        &r.loads[0],
        &r.strain,
        DampingModel::Auto,
        BoundaryModel::given(Default::default()),
    )
    .unwrap();
    println!("{fit:?}");
    assert!(rel(fit.ei, s.beam.ei) < 0.01, "{}", fit.ei);
    // Structural damping, or ratios that are its own: the criterion may take the ratios
    // where the quasi-static modes beyond N leave them a little to explain.
    match &fit.damping_ratio {
        None => assert!(rel(fit.damping, s.beam.damping) < 0.05, "{}", fit.damping),
        Some(z) => {
            for (k, z) in z.iter().enumerate() {
                let want = s.beam.damping_ratio(k + 1);
                assert!(rel(*z, want) < 0.05, "mode {}: {z} vs {want}", k + 1);
            }
        }
    }
    for (got, g) in fit.strain_per_curvature.iter().zip(&gauges) {
        assert!(
            rel(*got, g.strain_per_curvature) < 0.05,
            "{got} vs {}",
            g.strain_per_curvature
        );
    }
    assert!(
        fit.normalised_rms.iter().all(|v| *v < 0.05),
        "{:?}",
        fit.normalised_rms
    );
}
