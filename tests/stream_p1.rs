//! One gauge with the force is the case p = m = 1 of the general estimators: the
//! multivariable ones (the stream's `Stream::multivariable`, and the batch `MultiTheta` and
//! `MultiKalman`: the dense eq. (12) map and the p x m Kalman filter, and `Kalman`, the
//! filter for any gauges and loads) run on a one-gauge,
//! force-only model give the one-gauge back ends' estimates (`Stream::new`'s scalar back
//! end, `Inverter` and `KalmanEstimator`: the modal eq. (12) kernel and the scalar Kalman
//! filter), so the latter
//! are fast paths of the former and not a second sensor. The record is the finite-element
//! strip's (tests/fe_beam), which neither model made.

mod fe_beam;

use dynfts::estimate::kalman::{Kalman, MultiKalman, MultiSettings, tune};
use dynfts::estimate::kalman::{KalmanEstimator, KalmanSettings};
use dynfts::estimate::stream::{Stream, StreamMethod};
use dynfts::estimate::theta::MultiTheta;
use dynfts::estimate::theta::{Eq12, Inverter};
use dynfts::model::multi::{Gauge, Load, MultiModel};
use dynfts::model::sampled::Hold;
use dynfts::model::{Damping, ModalModel};

const TAU: f64 = 0.0005;
const H: f64 = 0.1;

/// The seed's steel strip on a compliant clamp with a tip cap, tapped (tests/fe_beam),
/// at 2 kHz on 16-bit A/Ds.
fn record() -> Vec<f64> {
    let fe = fe_beam::FeBeam::steel_on_compliant_clamp();
    let rec = fe_beam::Recording::at_16_bits(1.0 / TAU, 2.0, fe_beam::IMPACTS.to_vec(), 3);
    fe.record(&rec).strain
}

/// The steel preset's 3-mode model at H: as the one-gauge model and as the general one.
fn models() -> (ModalModel, MultiModel) {
    models_at(H)
}

/// [`models`] at h \[m\].
fn models_at(h: f64) -> (ModalModel, MultiModel) {
    let p = dynfts::beam::steel();
    let one = ModalModel::with_damping(&p.beam, h, p.strain_per_curvature, 3, &Damping::Structural)
        .unwrap();
    let general = MultiModel::new(
        &p.beam,
        &[Gauge {
            position: h,
            strain_per_curvature: p.strain_per_curvature,
        }],
        &[Load::Force],
        3,
        &Damping::Structural,
    )
    .unwrap();
    (one, general)
}

/// Kalman settings, as the scalar filter's and the general filter's.
fn kalman(lag: usize) -> (KalmanSettings, MultiSettings) {
    let one = KalmanSettings {
        noise_std: 2e-8,
        force_rate_std: 1500.0,
        lag,
        hold: Hold::First,
        static_correction: true,
    };
    let general = MultiSettings {
        noise_std: vec![one.noise_std],
        rate_std: vec![one.force_rate_std],
        lag,
        hold: Hold::First,
    };
    (one, general)
}

/// The one-gauge stream and the multivariable one over `y`; returns (one-gauge, general)
/// force estimates.
fn both(method: StreamMethod, alpha: f64, y: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (_, general) = models();
    let a = Stream::new(general.clone(), method.clone(), alpha).unwrap();
    let b = Stream::multivariable(general, method).unwrap();
    let forces = |mut s: Stream| {
        let mut out = [0.0];
        s.start(&y[..1], &mut out);
        let mut f = vec![out[0]];
        for v in &y[1..] {
            s.step(std::slice::from_ref(v), TAU, alpha, &mut out)
                .unwrap();
            f.push(out[0]);
        }
        f
    };
    (forces(a), forces(b))
}

fn worst_relative(a: &[f64], b: &[f64]) -> f64 {
    let peak = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    println!("peak {peak:.4} N, largest difference {worst:.3e} N");
    worst / peak
}

#[test]
fn eq12_of_one_gauge_is_the_general_map_at_p_1() {
    let y = record();
    for alpha in [0.5, 1.0, 2.0] {
        let (one, general) = both(StreamMethod::Seed, alpha, &y);
        let e = worst_relative(&one, &general);
        assert!(e < 1e-11, "alpha {alpha}: relative difference {e:e}");
    }
}

#[test]
fn the_scalar_kalman_filter_is_the_general_filter_at_p_1() {
    let y = record();
    for lag in [1, 4] {
        let (_, general) = kalman(lag);
        let (a, b) = both(StreamMethod::Kalman(general), 0.5, &y);
        let e = worst_relative(&a, &b);
        assert!(e < 1e-11, "lag {lag}: relative difference {e:e}");
    }
}

#[test]
fn the_automatic_alpha_of_one_gauge_is_the_general_choice_at_p_1() {
    // The online choice for any gauges and loads (its tables from the p x m responses,
    // its reference the dense map) makes the scalar choice's decisions at p = m = 1.
    let y = record();
    for noise_std in [0.0, 4e-8] {
        let (one, general) = both(StreamMethod::SeedAuto { noise_std }, 1.0, &y);
        let e = worst_relative(&one, &general);
        assert!(e < 1e-11, "noise {noise_std}: relative difference {e:e}");
        // The choice left its start, so both made (the same) decisions.
        let (_, model) = models();
        let method = StreamMethod::SeedAuto { noise_std };
        let mut s = Stream::multivariable(model, method).unwrap();
        let mut out = [0.0];
        s.start(&y[..1], &mut out);
        let mut alphas = Vec::new();
        for v in &y[1..] {
            s.step(&[*v], TAU, 1.0, &mut out).unwrap();
            alphas.push(s.alpha_active(1.0));
        }
        assert!(
            alphas.iter().any(|a| *a != alphas[0]),
            "{:?}",
            alphas.last()
        );
    }
}

#[test]
fn the_batch_estimators_of_one_gauge_are_the_general_ones_at_p_1() {
    let y = record();
    let (one, general) = models();
    let rows = [y.clone()];
    for alpha in [0.5, 2.0] {
        let a = Inverter::new(&one, TAU, alpha).unwrap().invert(&y);
        let b = MultiTheta::new(&general, TAU, alpha).unwrap().invert(&rows);
        let e = worst_relative(&a, &b[0]);
        assert!(
            e < 1e-11,
            "eq. (12) at alpha {alpha}: relative difference {e:e}"
        );
    }
    let (s1, sm) = kalman(2);
    let a = KalmanEstimator::new(&one, TAU, s1).unwrap().invert(&y);
    let b = MultiKalman::new(&general, TAU, sm).unwrap().invert(&rows);
    let e = worst_relative(&a, &b[0]);
    assert!(e < 1e-11, "Kalman: relative difference {e:e}");
}

/// `Kalman`, the filter for any gauges and loads, runs the scalar kernel at p = m = 1: its
/// tuning is the scalar `tune`'s, its estimates and their widened standard deviations
/// are the kernel's to the bit, and they are the p x m kernel's (`Kalman::multivariable`)
/// to round-off.
#[test]
fn the_kalman_filter_of_any_gauges_runs_the_scalar_kernel_for_one_gauge() {
    let y = record();
    let (one, general) = models();
    let rows = [y.clone()];
    for lag in [1, 3] {
        let settings = Kalman::tune(&general, TAU, &rows, None, lag).unwrap();
        let t = tune(&one, TAU, &y, None, lag, Hold::First, true).unwrap();
        assert_eq!(
            (settings.noise_std.clone(), settings.rate_std.clone()),
            (vec![t.noise_std], vec![t.force_rate_std])
        );
        let mut front = Kalman::new(&general, TAU, settings.clone()).unwrap();
        let mut kernel = KalmanEstimator::new(
            &one,
            TAU,
            KalmanSettings {
                noise_std: t.noise_std,
                force_rate_std: t.force_rate_std,
                lag,
                hold: Hold::First,
                static_correction: true,
            },
        )
        .unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let estimate = front.invert(&rows);
        assert_eq!(bits(&estimate[0]), bits(&kernel.invert(&y)), "lag {lag}");
        assert_eq!(
            bits(&front.load_std_widened(&rows)[0]),
            bits(&kernel.force_std_widened(&y)),
            "lag {lag}"
        );
        assert_eq!(front.load_std(), vec![kernel.force_std()]);
        assert_eq!(front.closed_loop_radius(), kernel.closed_loop_radius());
        let mut general_kernel = Kalman::multivariable(&general, TAU, settings).unwrap();
        let e = worst_relative(&estimate[0], &general_kernel.invert(&rows)[0]);
        assert!(e < 1e-11, "lag {lag}: relative difference {e:e}");
        // The smoothed posterior is a small difference of the Riccati solution's entries:
        // the two doublings agree to a few parts in 1e9 there.
        assert!(
            (general_kernel.load_std()[0] / front.load_std()[0] - 1.0).abs() < 1e-7,
            "lag {lag}: {:?} {:?}",
            general_kernel.load_std(),
            front.load_std()
        );
    }
    // The settings must give one noise per gauge and one rate per load.
    let (_, mut wrong) = kalman(1);
    wrong.noise_std.push(1e-8);
    let e = Kalman::new(&general, TAU, wrong).unwrap_err().to_string();
    assert!(
        e.contains("noise_std") && e.contains("one per gauge"),
        "{e}"
    );
}

/// `Eq12`, eq. (12) for any gauges and loads, runs the modal kernel at p = m = 1: its
/// estimates are `Inverter`'s to the bit and the p x m recursion's (`Eq12::multivariable`)
/// to round-off, with the recursion's spectral radius; and one stability rule refuses a
/// gauge that is not minimum phase (the unit beam at h = 0.5 with N = 4, errata), which
/// `allowing_unstable` inverts anyway.
#[test]
fn eq12_of_any_gauges_runs_the_modal_kernel_for_one_gauge() {
    let y = record();
    let (one, general) = models();
    let rows = [y.clone()];
    for alpha in [0.5, 2.0] {
        let mut front = Eq12::new(&general, TAU, alpha).unwrap();
        let a = front.invert(&rows);
        let kernel = Inverter::new(&one, TAU, alpha).unwrap().invert(&y);
        assert!(
            a[0].iter()
                .zip(&kernel)
                .all(|(x, k)| x.to_bits() == k.to_bits()),
            "alpha {alpha}"
        );
        let mut reference = Eq12::multivariable(&general, TAU, alpha).unwrap();
        let e = worst_relative(&a[0], &reference.invert(&rows)[0]);
        assert!(e < 1e-11, "alpha {alpha}: relative difference {e:e}");
        assert_eq!(front.spectral_radius(), reference.spectral_radius());
        assert!(front.spectral_radius() < 1.0);
    }
    let unit = dynfts::beam::unit();
    let gauge = [Gauge {
        position: 0.5,
        strain_per_curvature: unit.strain_per_curvature,
    }];
    let four =
        MultiModel::new(&unit.beam, &gauge, &[Load::Force], 4, &Damping::Structural).unwrap();
    let e = Eq12::new(&four, 1e-3, 0.5).unwrap_err().to_string();
    assert!(
        e.contains("unstable") && e.contains("spectral radius"),
        "{e}"
    );
    let mut forced = Eq12::allowing_unstable(&four, 1e-3, 0.5).unwrap();
    assert!(forced.spectral_radius() > 1.0);
    let short: Vec<f64> = (0..50).map(|j| 1e-3 * (j as f64 * 0.1).sin()).collect();
    assert_eq!(forced.invert(&[short])[0].len(), 50);
}

/// A stream's loads over `y` (one per sample; the first load) and its saved state.
fn run(mut s: Stream, y: &[f64], alpha: f64) -> (Vec<u64>, Vec<u64>) {
    let mut out = [0.0; 2];
    s.start(&y[..1], &mut out);
    let mut f = vec![out[0].to_bits()];
    for v in &y[1..] {
        s.step(std::slice::from_ref(v), TAU, alpha, &mut out)
            .unwrap();
        f.push(out[0].to_bits());
    }
    let mut state = Vec::new();
    s.save(&mut |v| state.push(v.to_bits()));
    (f, state)
}

/// The scalar Kalman filter's own estimates of samples 1.. (from its static start at
/// y\[0\]), as bits.
fn kalman_kernel(one: &ModalModel, settings: KalmanSettings, y: &[f64]) -> Vec<u64> {
    let mut k = KalmanEstimator::new(one, TAU, settings).unwrap();
    k.start(y[0]);
    y[1..]
        .iter()
        .map(|v| k.try_step(*v).unwrap().force.to_bits())
        .collect()
}

#[test]
fn the_general_stream_picks_the_one_gauge_kernels_bit_for_bit() {
    // Stream::new takes the general model and settings for any gauges and loads; at
    // p = m = 1 it runs the scalar back end on the model's channel, which must be the
    // one-gauge model to the last bit (the Python package and the FMU rely on it): the
    // stream on the general model equals the stream on the one-gauge model handed over
    // by MultiModel::from_channel (the FMU's path), and the Kalman filter's steps are the
    // scalar kernel's own. At h = 0.05 m c (L - h) / EI rounds differently from
    // c * ((L - h) / EI), and the Kalman filter's feedthrough shows it (eq. (12) is not
    // minimum phase there).
    let y = record();
    let (k1, km) = kalman(2);
    let auto = StreamMethod::SeedAuto { noise_std: 0.0 };
    let cases = [
        (H, None, StreamMethod::Seed, 0.7),
        (H, Some(k1), StreamMethod::Kalman(km.clone()), 0.5),
        (0.05, Some(k1), StreamMethod::Kalman(km), 0.5),
        (H, None, auto, 1.0),
    ];
    for (h, kernel, method, alpha) in cases {
        let label = format!("h = {h} m, {method:?}");
        let (one, general) = models_at(h);
        let handed = Stream::new(MultiModel::from_channel(&one), method.clone(), alpha);
        let lone = run(handed.unwrap(), &y, alpha);
        let new = run(Stream::new(general, method, alpha).unwrap(), &y, alpha);
        assert!(lone == new, "{label}: the streams differ");
        if let Some(settings) = kernel {
            // The stream answers sample j - lag after sample j, as the kernel does.
            assert_eq!(new.0[1..], kalman_kernel(&one, settings, &y)[..], "{label}");
        }
    }
    // Two gauges run the multivariable stream.
    let p = dynfts::beam::steel();
    let gauges: Vec<Gauge> = [0.03, 0.15]
        .iter()
        .map(|h| Gauge {
            position: *h,
            strain_per_curvature: p.strain_per_curvature,
        })
        .collect();
    let two = MultiModel::new(&p.beam, &gauges, &[Load::Force], 3, &Damping::Structural).unwrap();
    let s = Stream::new(two.clone(), StreamMethod::Seed, 0.5).unwrap();
    assert_eq!((s.gauges(), s.loads()), (2, 1));
    let short = MultiSettings {
        noise_std: vec![1e-8],
        rate_std: vec![1e3],
        lag: 1,
        hold: Hold::First,
    };
    let e = Stream::new(two, StreamMethod::Kalman(short), 0.5)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("noise_std") && e.contains("one per gauge"),
        "{e}"
    );
}

/// Every number of a one-gauge model, as bits.
fn bits(m: &ModalModel) -> Vec<u64> {
    let mut v = vec![m.h.to_bits(), m.c.to_bits(), m.full_static_gain.to_bits()];
    for x in [&m.omega, &m.zeta, &m.input_gain, &m.output_gain] {
        v.extend(x.iter().map(|x| x.to_bits()));
    }
    v
}

#[test]
fn one_gauge_models_round_trip_through_the_general_model_to_the_bit() {
    // The FMU builds its one-gauge model (the beam with any ends and damping, or an
    // experimental modal model) and hands it to the general stream as MultiModel::
    // from_channel; channel(0, 0) must give it back exactly, or the stream's kernels
    // would run on a different model.
    let p = dynfts::beam::steel();
    let mut ends = p.beam;
    ends.boundary = dynfts::beam::Boundary::from_array([1e-3, 1e-7, 2e-3, 1e-8]);
    let mut models = Vec::new();
    for beam in [p.beam, ends] {
        for h in [0.013, 0.05, 0.1, 0.17] {
            for d in [
                Damping::Structural,
                Damping::Ratios(vec![0.004, 0.01, 0.02]),
            ] {
                models.push(ModalModel::with_damping(&beam, h, 3e-4, 3, &d).unwrap());
            }
        }
    }
    let modal = dynfts::model::ExperimentalModes {
        natural_frequency_hz: vec![41.3, 258.9, 725.0],
        damping_ratio: vec![0.006, 0.004, 0.008],
        static_gain: vec![6.1e-6, -7.3e-7, 2.2e-7],
        static_residual: 3.3e-8,
        further_gauges: Vec::new(),
        moment: None,
    };
    models.push(ModalModel::from_modes(&modal, 0.1, 3).unwrap());
    for m in &models {
        let general = MultiModel::from_channel(m);
        let back = general.single_channel().expect("one gauge with the force");
        assert_eq!(
            bits(&back),
            bits(m),
            "h = {}, beam {}",
            m.h,
            m.beam.is_some()
        );
        assert_eq!(back.beam.is_some(), m.beam.is_some());
    }
}
