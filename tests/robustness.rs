//! Numerical robustness: sampling from omega_N tau = 1e-6 to 1e3 and beams scaled over six
//! decades in L, EI and m. The FMU, with eq. (12) or with its default Kalman filter,
//! either stays accurate (against the dense eq. (12) reference, or the beam's static
//! closed form) or refuses with fmi2Error; it never reports NaN or Inf.

mod common;

use dynfts::beam::{self, Beam};
use dynfts::estimate::theta::theta_scheme_strain;
use dynfts::fmi::types::Status;
use dynfts::fmu::exports::*;
use dynfts::model::ModalModel;

use dynfts::fmu::GUID;

/// eq. (12) (the `estimator` parameter's 0), or None for the FMU's default.
const SEED: Option<i32> = Some(0);

/// Runs the FMU; Ok(forces) or Err(at which call it refused).
fn fmu_run(
    b: &Beam,
    h: f64,
    c: f64,
    tau: f64,
    strain: &[f64],
    estimator: Option<i32>,
) -> Result<Vec<f64>, &'static str> {
    let cb = common::null_callbacks();
    let vrs = [1u32, 2, 3, 4, 5, 6];
    let vals = [b.length, b.ei, b.mass_per_length, b.damping, h, c];
    let mut out = Vec::new();
    unsafe {
        let inst = fmi2Instantiate(c"r".as_ptr(), 1, GUID.as_ptr(), std::ptr::null(), &cb, 0, 0);
        assert_eq!(
            fmi2SetReal(inst, vrs.as_ptr(), 6, vals.as_ptr()),
            Status::Ok
        );
        if let Some(e) = estimator {
            assert_eq!(fmi2SetInteger(inst, &17, 1, &e), Status::Ok);
        }
        assert_eq!(fmi2EnterInitializationMode(inst), Status::Ok);
        assert_eq!(fmi2SetReal(inst, &9, 1, &strain[0]), Status::Ok);
        let result = (|| {
            if fmi2ExitInitializationMode(inst) != Status::Ok {
                return Err("exit");
            }
            for (j, y) in strain.iter().enumerate() {
                assert_eq!(fmi2SetReal(inst, &9, 1, y), Status::Ok);
                match fmi2DoStep(inst, j as f64 * tau, tau, 1) {
                    Status::Ok => {}
                    Status::Error => return Err("step"),
                    s => panic!("unexpected {s:?}"),
                }
                let mut f = [0.0; 2];
                assert_eq!(
                    fmi2GetReal(inst, [10u32, 11].as_ptr(), 2, f.as_mut_ptr()),
                    Status::Ok
                );
                assert!(
                    f.iter().all(|v| v.is_finite()),
                    "non-finite output {f:?} at sample {j}"
                );
                out.push(f[0]);
            }
            Ok(())
        })();
        fmi2FreeInstance(inst);
        result.map(|()| out)
    }
}

/// The steel strip scaled by 1e-3, 1 and 1e3 in L, EI and m (27 beams), each with the
/// seed's 0.5 % damping on mode 1 and a gauge at 0.6 L: (the three scales, beam, h, c).
fn scaled_beams() -> Vec<(f64, f64, f64, Beam, f64, f64)> {
    let base = beam::steel();
    let mut out = Vec::new();
    for ls in [1e-3, 1.0, 1e3] {
        for es in [1e-3, 1.0, 1e3] {
            for ms in [1e-3, 1.0, 1e3] {
                let mut b = Beam {
                    length: base.beam.length * ls,
                    ei: base.beam.ei * es,
                    mass_per_length: base.beam.mass_per_length * ms,
                    damping: 0.0,
                    boundary: Default::default(),
                };
                b.damping = 0.005 * b.ei / b.natural_frequency(1);
                let (h, c) = (0.6 * b.length, base.strain_per_curvature * ls);
                out.push((ls, es, ms, b, h, c));
            }
        }
    }
    out
}

#[test]
fn accurate_or_refused_never_non_finite_across_scales_and_sampling() {
    let (mut accurate, mut refused) = (0, 0);
    for (ls, es, ms, b, h, c) in scaled_beams() {
        let m = ModalModel::new(&b, h, c, 3).unwrap();
        for wt in [1e-6, 1e-3, 0.3, 3.0, 1e3] {
            let tau = wt / b.natural_frequency(3);
            // A record eq. (12)'s own scheme made from a known force: an accurate
            // inverse returns that force (the output after the step from t_j
            // estimates sample j).
            let f: Vec<f64> = (0..300)
                .map(|j| 1.0 + (0.05 * j as f64).sin() + 0.3 * (0.31 * j as f64).cos())
                .collect();
            let y = theta_scheme_strain(&m, tau, 0.5, &f);
            match fmu_run(&b, h, c, tau, &y, SEED) {
                Ok(got) => {
                    for (j, (a, r)) in got.iter().zip(&f).enumerate() {
                        assert!(
                            (a - r).abs() <= 1e-6 * 1.8,
                            "L x{ls} EI x{es} m x{ms} wt {wt}: sample {j}: {a} vs {r}"
                        );
                    }
                    accurate += 1;
                }
                Err(_) => refused += 1,
            }
        }
    }
    // Every scale is usable somewhere in the range; only extreme sampling is refused.
    eprintln!("accurate {accurate}, refused {refused}");
    assert!(accurate >= 3 * 27, "accurate {accurate}, refused {refused}");
}

#[test]
fn huge_strain_steps_give_finite_outputs() {
    let b = beam::steel();
    let mut y = vec![0.0; 50];
    y.extend(std::iter::repeat_n(1e12, 50));
    y.extend(std::iter::repeat_n(-1e12, 50));
    for estimator in [SEED, None] {
        let out =
            fmu_run(&b.beam, 0.1, b.strain_per_curvature, 0.0005, &y, estimator).expect("runs");
        assert!(out.iter().all(|v| v.is_finite()));
    }
}

#[test]
fn the_default_filter_reads_a_held_load_or_refuses_across_scales_and_sampling() {
    // Its default noise is the strain of a 2.5 mN force at the gauge, so its Riccati
    // equation is as well scaled on every beam as on the steel strip.
    let (mut accurate, mut refused) = (0, 0);
    for (ls, es, ms, b, h, c) in scaled_beams() {
        // 3 N held: strain = c (L - h) F / EI, the beam's closed form.
        let strain = 3.0 * c * (b.length - h) / b.ei;
        let omega3 = ModalModel::new(&b, h, c, 3).unwrap().omega[2];
        for wt in [1e-6, 1e-3, 0.3, 3.0, 1e3] {
            let tau = wt / omega3;
            match fmu_run(&b, h, c, tau, &[strain; 300], None) {
                Ok(got) => {
                    for (j, a) in got.iter().enumerate() {
                        assert!(
                            (a - 3.0).abs() <= 1e-6 * 3.0,
                            "L x{ls} EI x{es} m x{ms} wt {wt}: sample {j}: {a}"
                        );
                    }
                    accurate += 1;
                }
                Err(_) => refused += 1,
            }
        }
    }
    eprintln!("accurate {accurate}, refused {refused}");
    assert!(accurate >= 3 * 27, "accurate {accurate}, refused {refused}");
}

#[test]
fn a_refused_period_reads_as_one_sentence() {
    let p = dynfts::beam::steel();
    let m = dynfts::model::ModalModel::new(&p.beam, 0.1, p.strain_per_curvature, 5).unwrap();
    let tau = 1.0 / m.omega[4];
    let e = dynfts::estimate::theta::Inverter::new(&m, tau, 0.5)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("cannot be evaluated accurately") && e.contains("omega_N tau"),
        "{e}"
    );
    assert!(!e.contains("  "), "runs of spaces: {e}");
}
