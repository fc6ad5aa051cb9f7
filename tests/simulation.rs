//! The plant's exact discretisation, the A/D converter and the metrics.

use dynfts::beam;
use dynfts::model::ModalModel;
use dynfts::model::sampled::{Hold, Plant};
use dynfts::rig::{Adc, Gaussian, metrics};

fn steel(h: f64, n: usize) -> ModalModel {
    let p = beam::steel();
    ModalModel::new(&p.beam, h, p.strain_per_curvature, n).unwrap()
}

#[test]
fn zero_order_hold_step_matches_the_closed_form_response() {
    let m = steel(0.1, 3);
    let tau = 5e-4;
    let mut plant = Plant::new(&m, tau, Hold::Zero).unwrap();
    plant.start(0.0);
    for j in 1..400 {
        let y = plant.step(1.0);
        // ZOH holds u(j) over [t_j, t_j+1): the unit step acts from t_1 on.
        // Closed-form underdamped step response, mode by mode.
        let t = (j - 1) as f64 * tau;
        let exact: f64 = (0..3)
            .map(|k| {
                let (w, z) = (m.omega[k], m.zeta[k]);
                let wd = w * (1.0 - z * z).sqrt();
                let q = m.input_gain[k] / (w * w)
                    * (1.0 - (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin()));
                m.output_gain[k] * q
            })
            .sum();
        assert!(
            (y - exact).abs() < 1e-10 * m.static_gain(),
            "t = {t}: {y} vs {exact}"
        );
    }
}

#[test]
fn first_order_hold_matches_a_fine_runge_kutta_integration() {
    let m = steel(0.1, 3);
    let tau = 5e-4;
    let force: Vec<f64> = (0..200).map(|j| ((j * 7919) % 13) as f64 - 6.0).collect();
    let y = Plant::new(&m, tau, Hold::First).unwrap().simulate(&force);
    // RK4 on each mode with the force linear between samples, 200 substeps per sample.
    let sub = 200;
    let hsub = tau / sub as f64;
    let mut x: Vec<[f64; 2]> = (0..3)
        .map(|k| [m.input_gain[k] * force[0] / (m.omega[k] * m.omega[k]), 0.0])
        .collect();
    for j in 0..force.len() - 1 {
        for s in 0..sub {
            let u = |frac: f64| force[j] + (force[j + 1] - force[j]) * frac;
            for (k, xk) in x.iter_mut().enumerate() {
                let (w, z, b) = (m.omega[k], m.zeta[k], m.input_gain[k]);
                let f = |x: [f64; 2], uu: f64| [x[1], -w * w * x[0] - 2.0 * z * w * x[1] + b * uu];
                let t0 = s as f64 / sub as f64;
                let t1 = (s as f64 + 0.5) / sub as f64;
                let t2 = (s as f64 + 1.0) / sub as f64;
                let k1 = f(*xk, u(t0));
                let k2 = f(
                    [xk[0] + 0.5 * hsub * k1[0], xk[1] + 0.5 * hsub * k1[1]],
                    u(t1),
                );
                let k3 = f(
                    [xk[0] + 0.5 * hsub * k2[0], xk[1] + 0.5 * hsub * k2[1]],
                    u(t1),
                );
                let k4 = f([xk[0] + hsub * k3[0], xk[1] + hsub * k3[1]], u(t2));
                for i in 0..2 {
                    xk[i] += hsub / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
        }
        let rk: f64 = (0..3).map(|k| m.output_gain[k] * x[k][0]).sum();
        assert!(
            (y[j + 1] - rk).abs() < 1e-8 * 6.0 * m.static_gain(),
            "sample {}",
            j + 1
        );
    }
}

#[test]
fn a_constant_force_keeps_the_static_equilibrium() {
    let m = steel(0.05, 6);
    let mut p = Plant::new(&m, 5e-4, Hold::First).unwrap();
    let y0 = p.start(3.0);
    assert!((y0 - 3.0 * m.static_gain()).abs() < 1e-15 * y0.abs());
    for _ in 0..1000 {
        assert!((p.step(3.0) - y0).abs() < 1e-12 * y0.abs());
    }
}

#[test]
fn adc_quantises_to_the_lsb_grid_and_reports_clipping() {
    let adc = Adc {
        bits: 12,
        range: 1e-3,
    };
    assert_eq!(adc.lsb(), 2e-3 / 4096.0);
    let (q, c) = adc.quantise(3.3e-4);
    assert!(!c && (q - 3.3e-4).abs() <= adc.lsb() / 2.0);
    assert_eq!((q / adc.lsb()).fract(), 0.0);
    assert_eq!(adc.quantise(2e-3), (2047.0 * adc.lsb(), true));
    assert_eq!(adc.quantise(-2e-3), (-2048.0 * adc.lsb(), true));
}

#[test]
fn gaussian_noise_has_unit_variance_and_is_reproducible() {
    let mut g = Gaussian::new(42);
    let v: Vec<f64> = (0..200_000).map(|_| g.standard()).collect();
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64;
    assert!(
        mean.abs() < 0.01 && (var - 1.0).abs() < 0.01,
        "{mean} {var}"
    );
    assert_eq!(Gaussian::new(42).standard(), v[0]);
}

#[test]
fn metrics_align_the_declared_delay() {
    let truth: Vec<f64> = (0..100).map(|j| (j as f64 * 0.1).sin()).collect();
    let mut delayed = vec![0.0; 2];
    delayed.extend(&truth);
    let m = metrics(&truth, &delayed, 2);
    assert_eq!((m.rel_rms, m.peak_error), (0.0, 0.0));
    let off: Vec<f64> = truth.iter().map(|v| v * 1.1).collect();
    assert!((metrics(&truth, &off, 0).rel_rms - 0.1).abs() < 1e-12);
}

#[test]
fn the_streamed_rig_is_the_recorded_rig_sample_for_sample() {
    let p = dynfts::beam::steel();
    for scenario in dynfts::rig::Scenario::ALL {
        for rig in [
            dynfts::rig::Rig::defaults(scenario),
            dynfts::rig::Rig {
                adc_bits: Some(10),
                noise: Some(2e-7),
                duration: Some(0.3),
                seed: 7,
                ..dynfts::rig::Rig::defaults(scenario)
            },
        ] {
            let r = rig
                .record(scenario, &p.beam, 0.1, p.strain_per_curvature)
                .unwrap();
            let mut s = rig
                .stream(scenario, &p.beam, 0.1, p.strain_per_curvature)
                .unwrap();
            assert_eq!(s.samples as usize, r.time.len());
            for j in 0..r.time.len() {
                let x = s.next_sample().unwrap();
                let want = (r.time[j], r.force[j], r.force_measured[j], r.strain[j]);
                assert_eq!(
                    (x.time, x.force, x.force_measured, x.strain),
                    want,
                    "{scenario:?} {j}"
                );
            }
            assert_eq!(s.next_sample(), None);
            assert_eq!((s.clipped, s.adc, s.noise), (r.clipped, r.adc, r.noise));
        }
    }
}

#[test]
fn a_stream_has_no_length_limit_a_record_has_one() {
    let p = dynfts::beam::steel();
    let rig = dynfts::rig::Rig {
        duration: Some(1e6),
        ..dynfts::rig::Rig::defaults(dynfts::rig::Scenario::F1)
    };
    let s = rig
        .stream(
            dynfts::rig::Scenario::F1,
            &p.beam,
            0.1,
            p.strain_per_curvature,
        )
        .unwrap();
    assert_eq!(s.samples, 2_000_000_001);
    let e = rig
        .record(
            dynfts::rig::Scenario::F1,
            &p.beam,
            0.1,
            p.strain_per_curvature,
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("in memory") && e.contains("streams"), "{e}");
}
