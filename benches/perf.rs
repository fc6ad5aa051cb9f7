//! `cargo bench --bench perf`: the headline figures, as medians of repeated runs.
//!
//! (a) in-process inverter step (modal kernel, and the dense eq. (12) beside it),
//! (b) one FMU step through the C ABI (SetReal + DoStep + GetReal) from a Rust master,
//! (c) batch inversion of a 10^7-sample record, compute only,
//! (d) the design sweep, 1,000 gauge positions,
//! (e) the logger (`dynfts run`, f1, N = 3, 10^6 steps),
//! (f) a long quiet tail against a busy signal,
//! (h) `dynfts invert` on a 10^6-row CSV, reading, inverting and writing (eq. (12), and the
//!     Kalman filter with its tuning), as a user runs it.
//!
//! `-- --json` prints the figures as one JSON object (used by benches/peers.py).

use dynfts::beam::{self, Preset};
use dynfts::design::DesignSetup;
use dynfts::estimate::kalman::{KalmanEstimator, KalmanSettings};
use dynfts::estimate::theta::Inverter;
use dynfts::estimate::theta::dense::DenseMap;
use dynfts::model::ModalModel;
use dynfts::model::sampled::{Hold, Plant};
use dynfts::rig::Scenario;
use std::ffi::{CString, c_char, c_int, c_void};
use std::hint::black_box;
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median seconds of `runs` calls of `f`, after one untimed warm-up call.
fn time(runs: usize, mut f: impl FnMut()) -> f64 {
    f();
    median(
        (0..runs)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

/// An admissible gauge position for N modes: the middle of the last admissible interval.
fn admissible_h(p: &Preset, n: usize) -> f64 {
    let d = DesignSetup::new(p.beam, p.strain_per_curvature, n).unwrap();
    let iv = d
        .admissible_intervals(&d.admissibility_sweep(200).unwrap())
        .unwrap();
    let (a, b) = *iv.last().unwrap();
    0.5 * (a + b)
}

fn record(p: &Preset, h: f64, tau: f64, n: usize) -> Vec<f64> {
    let t1 = 2.0 * std::f64::consts::PI / p.beam.natural_frequency(1);
    let plant = ModalModel::new(&p.beam, h, p.strain_per_curvature, 6).unwrap();
    let f: Vec<f64> = (0..n)
        .map(|j| {
            let t = (j % 8000) as f64 * tau;
            Scenario::F1.force(t, t1, 1.0) + Scenario::Hammer.force(t, t1, 5.0)
        })
        .collect();
    Plant::new(&plant, tau, Hold::First).unwrap().simulate(&f)
}

struct Fmu {
    c: *mut c_void,
    set_real: unsafe extern "C" fn(*mut c_void, *const u32, usize, *const f64) -> c_int,
    get_real: unsafe extern "C" fn(*mut c_void, *const u32, usize, *mut f64) -> c_int,
    do_step: unsafe extern "C" fn(*mut c_void, f64, f64, c_int) -> c_int,
}

fn sym<T>(lib: *mut c_void, name: &str) -> T {
    let c = CString::new(name).unwrap();
    let p = unsafe { libc::dlsym(lib, c.as_ptr()) };
    assert!(!p.is_null(), "{name}");
    unsafe { std::mem::transmute_copy(&p) }
}

/// Builds and unpacks the FMU, dlopens it and initialises one instance.
fn open_fmu() -> Fmu {
    open_fmu_with(&[], &[])
}

/// [`open_fmu`] with these Integer and Real parameters set before initialisation.
fn open_fmu_with(ints: &[(u32, i32)], reals: &[(u32, f64)]) -> Fmu {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let ok = std::process::Command::new(cargo)
        .current_dir(root)
        .args(["run", "--quiet", "--release", "-p", "fmu_build"])
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap()
        .success();
    assert!(ok, "fmu_build failed");
    let dir = root.join("target/fmu-bench");
    let _ = std::fs::remove_dir_all(&dir);
    let file = std::fs::File::open(root.join("target/fmu/DynamicForceSensor.fmu")).unwrap();
    zip::ZipArchive::new(file).unwrap().extract(&dir).unwrap();
    let so = CString::new(
        dir.join("binaries/linux64/DynamicForceSensor.so")
            .to_str()
            .unwrap(),
    )
    .unwrap();
    let lib = unsafe { libc::dlopen(so.as_ptr(), libc::RTLD_NOW) };
    assert!(!lib.is_null());
    #[repr(C)]
    struct Callbacks([*const c_void; 5]);
    type Inst = unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const Callbacks,
        c_int,
        c_int,
    ) -> *mut c_void;
    let instantiate: Inst = sym(lib, "fmi2Instantiate");
    let simple: unsafe extern "C" fn(*mut c_void) -> c_int =
        sym(lib, "fmi2EnterInitializationMode");
    let exit: unsafe extern "C" fn(*mut c_void) -> c_int = sym(lib, "fmi2ExitInitializationMode");
    let cb = Callbacks([std::ptr::null(); 5]);
    let guid = dynfts::fmu::GUID;
    let c = unsafe {
        instantiate(
            c"bench".as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(!c.is_null());
    let set_integer: unsafe extern "C" fn(*mut c_void, *const u32, usize, *const c_int) -> c_int =
        sym(lib, "fmi2SetInteger");
    let set_real: unsafe extern "C" fn(*mut c_void, *const u32, usize, *const f64) -> c_int =
        sym(lib, "fmi2SetReal");
    unsafe {
        for (r, v) in ints {
            assert_eq!(set_integer(c, r, 1, v), 0);
        }
        for (r, v) in reals {
            assert_eq!(set_real(c, r, 1, v), 0);
        }
        assert_eq!(simple(c), 0);
        assert_eq!(exit(c), 0);
    }
    Fmu {
        c,
        set_real: sym(lib, "fmi2SetReal"),
        get_real: sym(lib, "fmi2GetReal"),
        do_step: sym(lib, "fmi2DoStep"),
    }
}

/// Writes the dense eq. (12) map of the steel beam (N = 3, h = 0.1 m, 2 kHz, alpha = 1/2),
/// a strain record, its static start and our estimates, for benches/peers.py.
fn export(path: &str) {
    let steel = beam::steel();
    let tau = steel.sample_period;
    let m = ModalModel::new(&steel.beam, 0.1, steel.strain_per_curvature, 3).unwrap();
    let map = DenseMap::new(&m, tau, 0.5).unwrap();
    let (p, q, theta) = map.parts();
    let y = record(&steel, 0.1, tau, 100_000);
    let mut inv = Inverter::new(&m, tau, 0.5).unwrap();
    let u = inv.invert(&y);
    let force0 = y[0] / m.static_gain();
    let mut w0: Vec<f64> = (0..3)
        .map(|k| m.input_gain[k] * force0 / m.omega[k].powi(2))
        .collect();
    w0.extend([0.0, 0.0, 0.0, force0]);
    let out = serde_json::json!({"p": p, "q": q, "theta": theta, "tau": tau, "w0": w0, "strain": y, "force": u});
    std::fs::write(path, out.to_string()).unwrap();
}

fn main() {
    if let Some(i) = std::env::args().position(|a| a == "--export") {
        let path = std::env::args().nth(i + 1).expect("--export PATH");
        export(&path);
        return;
    }
    let json = std::env::args().any(|a| a == "--json");
    let mut figures = serde_json::Map::new();
    let mut report = |key: &str, label: &str, seconds: f64, count: f64, unit: &str| {
        let per = seconds / count;
        if unit == "sample" {
            println!(
                "{label:<58} {:>10.2} ns/{unit} {:>14.0} {unit}s/s",
                per * 1e9,
                1.0 / per
            );
        } else {
            println!(
                "{label:<58} {:>10.3} ms total ({:.1} us/{unit})",
                seconds * 1e3,
                per * 1e6
            );
        }
        figures.insert(key.into(), serde_json::json!(per * 1e9));
    };
    let steel = beam::steel();
    let tau = steel.sample_period;

    // (a) in-process step.
    for n in [3, 6, 12] {
        let h = if n == 3 { 0.1 } else { admissible_h(&steel, n) };
        let m = ModalModel::new(&steel.beam, h, steel.strain_per_curvature, n).unwrap();
        let y = record(&steel, h, tau, 1_000_000);
        let mut inv = Inverter::new(&m, tau, 0.5).unwrap();
        let s = time(7, || {
            inv.start(y[0]);
            for v in &y[1..] {
                black_box(inv.step(*v));
            }
        });
        report(
            &format!("step_modal_n{n}"),
            &format!(
                "(a) inverter step, {} kernel, N = {n}, h = {h:.4} m",
                inv.kernel()
            ),
            s,
            y.len() as f64,
            "sample",
        );
        let map = DenseMap::new(&m, tau, 0.5).unwrap();
        let mut w = vec![0.0; 2 * n + 1];
        let mut next = w.clone();
        let s = time(7, || {
            for j in 1..y.len() {
                map.step(&w, &mut next, y[j], y[j - 1]);
                std::mem::swap(&mut w, &mut next);
            }
            black_box(&w);
        });
        report(
            &format!("step_dense_n{n}"),
            &format!("    dense eq. (12) (2N+1)^2 map, N = {n}"),
            s,
            y.len() as f64,
            "sample",
        );
    }

    // (a') the Kalman filter's step beside eq. (12)'s, same records.
    for (n, lag) in [(3, 1), (3, 8), (6, 1), (12, 1)] {
        let h = if n == 3 { 0.1 } else { admissible_h(&steel, n) };
        let m = ModalModel::new(&steel.beam, h, steel.strain_per_curvature, n).unwrap();
        let y = record(&steel, h, tau, 1_000_000);
        let mut k = KalmanEstimator::new(
            &m,
            tau,
            KalmanSettings {
                noise_std: 6.5e-7,
                force_rate_std: 1400.0,
                lag,
                hold: Hold::First,
                static_correction: true,
            },
        )
        .unwrap();
        let s = time(7, || {
            k.start(y[0]);
            for v in &y[1..] {
                black_box(k.step(*v));
            }
        });
        report(
            &format!("step_kalman_n{n}_lag{lag}"),
            &format!("(a') Kalman filter step, N = {n}, lag {lag}"),
            s,
            y.len() as f64,
            "sample",
        );
    }

    // (b) FMU step through the C ABI.
    let fmu = open_fmu();
    let y = record(&steel, 0.1, tau, 1_000_000);
    let (strain, force) = (9u32, 10u32);
    let mut t = 0.0;
    let mut out = 0.0;
    let s = time(7, || {
        for v in &y {
            unsafe {
                (fmu.set_real)(fmu.c, &strain, 1, v);
                (fmu.do_step)(fmu.c, t, tau, 1);
                (fmu.get_real)(fmu.c, &force, 1, &mut out);
            }
            t += tau;
        }
        black_box(out);
    });
    report(
        "fmu_step",
        "(b) FMU step via C ABI (SetReal + DoStep + GetReal), N = 3",
        s,
        y.len() as f64,
        "sample",
    );

    // (b') the same with t = j h, as a master that computes its times: the period then
    // jitters by round-off from step to step.
    let fmu2 = open_fmu();
    let mut j = 0u64;
    let s = time(7, || {
        for v in &y {
            unsafe {
                (fmu2.set_real)(fmu2.c, &strain, 1, v);
                (fmu2.do_step)(fmu2.c, j as f64 * tau, tau, 1);
                (fmu2.get_real)(fmu2.c, &force, 1, &mut out);
            }
            j += 1;
        }
        black_box(out);
    });
    report(
        "fmu_step_computed_times",
        "(b') the same, times t = j h (round-off jitter in the period)",
        s,
        y.len() as f64,
        "sample",
    );

    // (b'') two gauges, force and moment (gauges = 2, loads = 2, N = 3): set both strains,
    // step, get force and moment.
    for (label, ints, reals) in [
        (
            "eq. (12), alpha 2",
            vec![(24u32, 2), (25, 2)],
            vec![(8u32, 2.0)],
        ),
        (
            "Kalman",
            vec![(24, 2), (25, 2), (17, 1)],
            vec![(16, 2e-7), (18, 1500.0), (28, 10.0)],
        ),
    ] {
        let fmu3 = open_fmu_with(&ints, &reals);
        let (s2, moment) = (902u32, 26u32);
        let vrs = [strain, s2];
        let outs = [force, moment];
        let mut t = 0.0;
        let mut pair = [0.0; 2];
        let s = time(7, || {
            for v in &y {
                let ys = [*v, 0.6 * v];
                unsafe {
                    (fmu3.set_real)(fmu3.c, vrs.as_ptr(), 2, ys.as_ptr());
                    (fmu3.do_step)(fmu3.c, t, tau, 1);
                    (fmu3.get_real)(fmu3.c, outs.as_ptr(), 2, pair.as_mut_ptr());
                }
                t += tau;
            }
            black_box(pair);
        });
        report(
            &format!(
                "fmu_step_two_gauges_{}",
                if label == "Kalman" { "kalman" } else { "seed" }
            ),
            &format!("(b'') FMU step, 2 gauges, force and moment, N = 3, {label}"),
            s,
            y.len() as f64,
            "sample",
        );
    }

    // (c) batch inversion of 10^7 samples.
    let m = ModalModel::new(&steel.beam, 0.1, steel.strain_per_curvature, 3).unwrap();
    let big = record(&steel, 0.1, tau, 10_000_000);
    let mut inv = Inverter::new(&m, tau, 0.5).unwrap();
    let mut out = vec![0.0; big.len()];
    let s = time(5, || {
        inv.invert_into(&big, &mut out);
        black_box(&out);
    });
    report(
        "batch_invert",
        "(c) batch invert, 10^7 samples, N = 3 (compute only)",
        s,
        big.len() as f64,
        "sample",
    );

    // (d) design sweep.
    for n in [3, 8] {
        let d = DesignSetup::new(steel.beam, steel.strain_per_curvature, n).unwrap();
        let s = time(3, || {
            black_box(d.sweep(1000).unwrap());
        });
        report(
            &format!("design_sweep_n{n}"),
            &format!("(d) design sweep, 1,000 positions, N = {n}"),
            s,
            1000.0,
            "position",
        );
    }

    // (f) quiet tail against a busy signal.
    let busy = record(&steel, 0.1, tau, 2_000_000);
    let mut quiet = record(&steel, 0.1, tau, 20_000);
    quiet.resize(2_000_000, 0.0);
    let mut inv = Inverter::new(&m, tau, 0.5).unwrap();
    let mut out = vec![0.0; busy.len()];
    let sb = time(7, || {
        inv.invert_into(&busy, &mut out);
        black_box(&out);
    });
    let sq = time(7, || {
        inv.invert_into(&quiet, &mut out);
        black_box(&out);
    });
    report(
        "busy",
        "(f) busy signal, N = 3",
        sb,
        busy.len() as f64,
        "sample",
    );
    report(
        "quiet",
        "    quiet tail (1 % signal, then 0), N = 3",
        sq,
        quiet.len() as f64,
        "sample",
    );
    println!("    quiet / busy time ratio: {:.3}", sq / sb);

    // (e) the logger.
    let bin = env!("CARGO_BIN_EXE_dynfts");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!("dynfts-bench-{}.mcap", std::process::id()));
    let rates: Vec<f64> = (0..3)
        .map(|_| {
            let o = std::process::Command::new(bin)
                .current_dir(root)
                .args([
                    "run",
                    "--fmu",
                    "target/fmu/DynamicForceSensor.fmu",
                    "--scenario",
                    "f1",
                    "--duration",
                    "500",
                    "--out",
                ])
                .arg(&out)
                .output()
                .unwrap();
            let text = String::from_utf8_lossy(&o.stderr);
            let rate = text
                .split('(')
                .nth(1)
                .and_then(|s| s.split_whitespace().next())
                .and_then(|s| s.parse().ok());
            rate.unwrap_or(f64::NAN)
        })
        .collect();
    let _ = std::fs::remove_file(&out);
    let rate = median(rates);
    println!(
        "{:<58} {:>10.0} steps/s",
        "(e) logger, f1, N = 3, 10^6 steps, default channels", rate
    );
    figures.insert("logger_steps_per_s".into(), serde_json::json!(rate));

    // (g) the two-gauge placement search: the 200 x 200 grid at N = 6 (force), and the
    // same grid with force and moment at N = 3 (the budget: 10 s).
    for (loads, n, key) in [
        (
            vec![dynfts::model::multi::Load::Force],
            6,
            "pair_grid_200_force_n6_s",
        ),
        (
            vec![
                dynfts::model::multi::Load::Force,
                dynfts::model::multi::Load::Moment,
            ],
            3,
            "pair_grid_200_force_moment_n3_s",
        ),
    ] {
        let u = beam::unit();
        let setup = dynfts::design::DesignSetup {
            beam: u.beam,
            damping: dynfts::model::Damping::Structural,
            strain_per_curvature: vec![u.strain_per_curvature; 2],
            loads: loads.clone(),
            modes: n,
        };
        let start = std::time::Instant::now();
        let found = dynfts::design::search::pair_search(&setup, 200, 0.05, 0.02).unwrap();
        let seconds = start.elapsed().as_secs_f64();
        println!(
            "{:<58} {:>10.3} s ({} configurations, {} cores)",
            format!("(g) pair grid 200 x 200, {} loads, N = {n}", loads.len()),
            seconds,
            found.evaluated,
            std::thread::available_parallelism().map_or(1, |c| c.get())
        );
        figures.insert(key.into(), serde_json::json!(seconds));
    }
    // (h) the command line on a 10^6-row record, end to end (process start included).
    let dir = std::env::temp_dir().join(format!("dynfts-bench-rows-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join("strain.csv");
    let strain = record(&steel, 0.1, tau, 1_000_000);
    let time_col: Vec<f64> = (0..strain.len()).map(|j| j as f64 * tau).collect();
    let file = std::fs::File::create(&input).unwrap();
    let mut w = std::io::BufWriter::new(file);
    dynfts::io::record::write_csv(&mut w, &["time", "strain"], &[&time_col, &strain]).unwrap();
    drop(w);
    for (label, key, flags) in [
        (
            "eq. (12)",
            "cli_invert_1e6_rows_seed_s",
            vec!["--alpha", "0.5"],
        ),
        (
            "Kalman, tuning included",
            "cli_invert_1e6_rows_kalman_s",
            vec![],
        ),
    ] {
        let seconds = time(5, || {
            let o = std::process::Command::new(bin)
                .args(["invert", "--input"])
                .arg(&input)
                .arg("--output")
                .arg(dir.join("force.csv"))
                .args(&flags)
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        });
        println!(
            "{:<58} {:>10.3} s",
            format!("(h) dynfts invert, 10^6-row CSV, {label}"),
            seconds
        );
        figures.insert(key.into(), serde_json::json!(seconds));
    }
    let _ = std::fs::remove_dir_all(&dir);
    if json {
        println!("{}", serde_json::Value::Object(figures));
    }
}
