//! The packaged FMU driven through its C ABI, as a master would (dlopen + dlsym).

mod fmu_support;
use fmu_support::*;
use std::ffi::{CString, c_char, c_int, c_void};

const TAU: f64 = 0.0005;

/// Runs `strain` through an initialised instance; returns force per sample.
fn run(inst: &mut Instance, strain: &[f64]) -> Vec<f64> {
    assert_eq!(inst.init(0.0, strain[0]), OK, "{}", inst.log());
    let mut out = vec![inst.real(vr::FORCE)];
    for (j, y) in strain.iter().enumerate() {
        let f = inst.sample(j as f64 * TAU, TAU, *y);
        if j > 0 {
            out.push(f);
        }
    }
    out
}

#[test]
fn all_34_functions_resolve_and_identify_fmi_2() {
    let lib = fmu();
    assert_eq!(SYMBOLS.len(), 34);
    assert_eq!(cstr(unsafe { (lib.f.fmi2GetVersion)() }), "2.0");
    assert_eq!(cstr(unsafe { (lib.f.fmi2GetTypesPlatform)() }), "default");
}

#[test]
fn the_fmu_reproduces_the_library_inverter_sample_by_sample() {
    let strain = strain_record(400, TAU);
    let p = dynfts::beam::steel();
    let m = dynfts::model::ModalModel::new(&p.beam, 0.1, p.strain_per_curvature, 3).unwrap();
    // The FMU steps; the library's scalar batch is the step path's arithmetic.
    let mut inv = dynfts::estimate::theta::Inverter::new(&m, TAU, 0.5).unwrap();
    inv.set_vectorised(false);
    let reference = inv.invert(&strain);
    let mut inst = fmu().instantiate("ref", GUID).unwrap().seed();
    let got = run(&mut inst, &strain);
    assert_eq!(got, reference, "bit-identical to the in-process inverter");
}

#[test]
fn a_wrong_guid_returns_null_with_a_reason() {
    let lib = fmu();
    let mut sink = Sink::new();
    let cb = lib.callbacks(&mut sink);
    let c = unsafe {
        (lib.f.fmi2Instantiate)(
            c"x".as_ptr(),
            1,
            c"{wrong}".as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
    assert!(
        sink.text().contains("GUID") && sink.text().contains("{wrong}"),
        "{}",
        sink.text()
    );
    // Model Exchange is refused too.
    let g = CString::new(GUID).unwrap();
    let c = unsafe {
        (lib.f.fmi2Instantiate)(c"x".as_ptr(), 0, g.as_ptr(), std::ptr::null(), &cb, 0, 0)
    };
    assert!(c.is_null());
}

#[test]
fn calls_in_the_wrong_state_return_error_and_free_always_works() {
    let mut inst = fmu().instantiate("states", GUID).unwrap();
    assert_eq!(inst.step(0.0, TAU), ERROR);
    assert!(
        inst.log()
            .contains("fmi2DoStep: not allowed in state Instantiated"),
        "{}",
        inst.log()
    );
    // After an error only the allowed calls remain: Reset brings it back.
    assert_eq!(inst.enter(), ERROR);
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.exit(), ERROR, "Exit before Enter");
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.init(0.0, 0.0), OK);
    assert_eq!(
        inst.setup(0.0),
        ERROR,
        "SetupExperiment after initialisation"
    );
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.init(0.0, 0.0), OK);
    assert_eq!(unsafe { (inst.lib.f.fmi2Terminate)(inst.c) }, OK);
    assert_eq!(inst.step(0.0, TAU), ERROR, "DoStep after Terminate");
    let mut term: c_int = 0;
    assert_eq!(inst.reset(), OK);
    assert_eq!(
        unsafe { (inst.lib.f.fmi2GetBooleanStatus)(inst.c, 3, &mut term) },
        ERROR,
        "status before init"
    );
    drop(inst); // FreeInstance in the Error state
}

#[test]
fn unknown_value_references_and_wrong_causality_are_errors() {
    let mut inst = fmu().instantiate("vrs", GUID).unwrap();
    assert_eq!(inst.init(0.0, 0.0), OK);
    let mut v = 0.0;
    assert_eq!(
        unsafe { (inst.lib.f.fmi2GetReal)(inst.c, &999, 1, &mut v) },
        ERROR
    );
    assert!(
        inst.log().contains("unknown Real value reference 999"),
        "{}",
        inst.log()
    );
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.init(0.0, 0.0), OK);
    // A fixed parameter cannot change after initialisation.
    assert_eq!(inst.set_real(&[vr::LENGTH], &[0.3]), ERROR);
    assert!(inst.log().contains("beam.length"), "{}", inst.log());
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.init(0.0, 0.0), OK);
    // An output can never be set; the Integer VR of a Real is unknown as an Integer.
    assert_eq!(inst.set_real(&[vr::FORCE], &[1.0]), ERROR);
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.set_integer(&[vr::LENGTH], &[1]), ERROR);
}

#[test]
fn zero_length_calls_with_null_arrays_are_ok() {
    let mut inst = fmu().instantiate("nulls", GUID).unwrap();
    assert_eq!(inst.init(0.0, 0.0), OK);
    let f = &inst.lib.f;
    unsafe {
        assert_eq!(
            (f.fmi2GetReal)(inst.c, std::ptr::null(), 0, std::ptr::null_mut()),
            OK
        );
        assert_eq!(
            (f.fmi2GetInteger)(inst.c, std::ptr::null(), 0, std::ptr::null_mut()),
            OK
        );
        assert_eq!(
            (f.fmi2GetBoolean)(inst.c, std::ptr::null(), 0, std::ptr::null_mut()),
            OK
        );
        assert_eq!(
            (f.fmi2GetString)(inst.c, std::ptr::null(), 0, std::ptr::null_mut()),
            OK
        );
        assert_eq!(
            (f.fmi2SetReal)(inst.c, std::ptr::null(), 0, std::ptr::null()),
            OK
        );
        assert_eq!(
            (f.fmi2SetInteger)(inst.c, std::ptr::null(), 0, std::ptr::null()),
            OK
        );
        assert_eq!(
            (f.fmi2SetBoolean)(inst.c, std::ptr::null(), 0, std::ptr::null()),
            OK
        );
        assert_eq!(
            (f.fmi2SetString)(inst.c, std::ptr::null(), 0, std::ptr::null()),
            OK
        );
        assert_eq!((f.fmi2SetDebugLogging)(inst.c, 1, 0, std::ptr::null()), OK);
        // But a NULL array with nvr > 0 is an error, not a crash.
        assert_eq!(
            (f.fmi2GetReal)(inst.c, std::ptr::null(), 1, std::ptr::null_mut()),
            ERROR
        );
        // And so is a NULL instance.
        assert_eq!((f.fmi2DoStep)(std::ptr::null_mut(), 0.0, TAU, 1), ERROR);
        (f.fmi2FreeInstance)(std::ptr::null_mut());
    }
}

#[test]
fn two_interleaved_instances_each_match_a_lone_run() {
    let a_strain = strain_record(300, TAU);
    let b_strain: Vec<f64> = a_strain.iter().map(|y| -0.5 * y).collect();
    let lone = |s: &[f64], alpha: f64| {
        let mut i = fmu().instantiate("lone", GUID).unwrap();
        assert_eq!(i.set_real(&[vr::ALPHA], &[alpha]), OK);
        run(&mut i, s)
    };
    let (ra, rb) = (lone(&a_strain, 0.5), lone(&b_strain, 2.0));
    let mut a = fmu().instantiate("a", GUID).unwrap();
    let mut b = fmu().instantiate("b", GUID).unwrap();
    assert_eq!(b.set_real(&[vr::ALPHA], &[2.0]), OK);
    assert_eq!(a.init(0.0, a_strain[0]), OK);
    assert_eq!(b.init(0.0, b_strain[0]), OK);
    let (mut fa, mut fb) = (vec![a.real(vr::FORCE)], vec![b.real(vr::FORCE)]);
    for j in 0..a_strain.len() {
        let t = j as f64 * TAU;
        let x = a.sample(t, TAU, a_strain[j]);
        let y = b.sample(t, TAU, b_strain[j]);
        if j > 0 {
            fa.push(x);
            fb.push(y);
        }
    }
    assert_eq!(fa, ra);
    assert_eq!(fb, rb);
}

#[test]
fn reset_and_rerun_give_identical_results() {
    let s = strain_record(200, TAU);
    let mut inst = fmu().instantiate("reset", GUID).unwrap();
    let first = run(&mut inst, &s);
    assert_eq!(inst.reset(), OK);
    assert_eq!(run(&mut inst, &s), first);
}

#[test]
fn fmu_state_round_trips_continue_bit_identically() {
    let s = strain_record(400, TAU);
    let mut inst = fmu().instantiate("state", GUID).unwrap();
    let full = run(&mut inst, &s);
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.init(0.0, s[0]), OK);
    for (j, y) in s.iter().enumerate().take(150) {
        inst.sample(j as f64 * TAU, TAU, *y);
    }
    let f = &inst.lib.f;
    let mut saved: *mut c_void = std::ptr::null_mut();
    assert_eq!(unsafe { (f.fmi2GetFMUstate)(inst.c, &mut saved) }, OK);
    let mut size = 0usize;
    assert_eq!(
        unsafe { (f.fmi2SerializedFMUstateSize)(inst.c, saved, &mut size) },
        OK
    );
    let mut bytes = vec![0 as c_char; size];
    assert_eq!(
        unsafe { (f.fmi2SerializeFMUstate)(inst.c, saved, bytes.as_mut_ptr(), size) },
        OK
    );
    let cont = |inst: &mut Instance| -> Vec<f64> {
        (150..s.len())
            .map(|j| inst.sample(j as f64 * TAU, TAU, s[j]))
            .collect()
    };
    let tail = cont(&mut inst);
    assert_eq!(tail, full[150..]);
    // Back to the saved state in the same instance.
    assert_eq!(unsafe { (f.fmi2SetFMUstate)(inst.c, saved) }, OK);
    assert_eq!(cont(&mut inst), tail);
    // Deserialised into a fresh instance.
    let mut other = fmu().instantiate("other", GUID).unwrap();
    let mut restored: *mut c_void = std::ptr::null_mut();
    assert_eq!(
        unsafe { (f.fmi2DeSerializeFMUstate)(other.c, bytes.as_ptr(), size, &mut restored) },
        OK
    );
    assert_eq!(unsafe { (f.fmi2SetFMUstate)(other.c, restored) }, OK);
    assert_eq!(cont(&mut other), tail);
    // Corrupt bytes are refused.
    let mut junk: *mut c_void = std::ptr::null_mut();
    assert_eq!(
        unsafe { (f.fmi2DeSerializeFMUstate)(other.c, bytes.as_ptr(), size / 2, &mut junk) },
        ERROR
    );
    unsafe {
        assert_eq!((f.fmi2FreeFMUstate)(inst.c, &mut saved), OK);
        assert!(saved.is_null());
        assert_eq!((f.fmi2FreeFMUstate)(other.c, &mut restored), OK);
    }
}

#[test]
fn variable_steps_and_jittered_steps_are_handled() {
    let s = strain_record(300, TAU);
    let p = dynfts::beam::steel();
    let m = dynfts::model::ModalModel::new(&p.beam, 0.1, p.strain_per_curvature, 3).unwrap();
    // Variable: tau alternates; the reference configures the same period per sample.
    let taus: Vec<f64> = (0..s.len())
        .map(|j| if j % 3 == 0 { 2.0 * TAU } else { TAU })
        .collect();
    let mut reference = dynfts::estimate::theta::Inverter::new(&m, TAU, 0.5).unwrap();
    let mut expected = vec![reference.start(s[0]).force];
    for j in 1..s.len() {
        reference.configure(taus[j - 1], 0.5).unwrap();
        expected.push(reference.step(s[j]).force);
    }
    let mut inst = fmu().instantiate("variable", GUID).unwrap().seed();
    assert_eq!(inst.init(0.0, s[0]), OK);
    let mut t = 0.0;
    let mut got = Vec::new();
    for j in 0..s.len() {
        got.push(inst.sample(t, taus[j], s[j]));
        t += taus[j];
    }
    assert_eq!(got, expected);
    // Jitter: times accumulated in floating point with +/-1 ulp-scale noise.
    let mut inst = fmu().instantiate("jitter", GUID).unwrap().seed();
    assert_eq!(inst.init(0.0, s[0]), OK);
    let mut t = 0.0f64;
    let mut jittered = Vec::new();
    for (j, y) in s.iter().enumerate() {
        let h = TAU * (1.0 + [0.0, 3e-16, -2e-16][j % 3]);
        jittered.push(inst.sample(t, h, *y));
        t += h;
    }
    let plain = run(&mut fmu().instantiate("plain", GUID).unwrap().seed(), &s);
    for (j, (a, b)) in jittered.iter().zip(&plain).enumerate() {
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1e-3),
            "sample {j}: {a} vs {b}"
        );
    }
    // A step that does not continue from the FMU's time is an error with a reason.
    assert_eq!(inst.step(t + 1.0, TAU), ERROR);
    assert!(
        inst.log().contains("currentCommunicationPoint"),
        "{}",
        inst.log()
    );
}

#[test]
fn non_finite_strain_warns_holds_and_resumes() {
    let s = strain_record(100, TAU);
    let mut inst = fmu().instantiate("nan", GUID).unwrap().seed();
    assert_eq!(inst.init(0.0, s[0]), OK);
    for (j, y) in s.iter().enumerate().take(50) {
        inst.sample(j as f64 * TAU, TAU, *y);
    }
    let held = inst.real(vr::FORCE);
    for (k, bad) in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY]
        .iter()
        .enumerate()
    {
        assert_eq!(inst.set_real(&[vr::STRAIN], &[*bad]), OK);
        assert_eq!(inst.step((50 + k) as f64 * TAU, TAU), WARNING);
        assert_eq!(inst.real(vr::FORCE), held);
    }
    assert!(
        inst.log().contains("strain = NaN") && inst.log().contains("held"),
        "{}",
        inst.log()
    );
    // It resumes: the next finite sample continues the estimator as if the skipped
    // samples were one longer sampling period.
    let f = inst.sample(53.0 * TAU, TAU, s[53]);
    let p = dynfts::beam::steel();
    let m = dynfts::model::ModalModel::new(&p.beam, 0.1, p.strain_per_curvature, 3).unwrap();
    let mut reference = dynfts::estimate::theta::Inverter::new(&m, TAU, 0.5).unwrap();
    reference.start(s[0]);
    for y in &s[1..50] {
        reference.step(*y);
    }
    reference.configure(53.0 * TAU - 49.0 * TAU, 0.5).unwrap();
    assert_eq!(f, reference.step(s[53]).force);
}

#[test]
fn invalid_parameters_and_an_unstable_gauge_are_refused_with_the_range() {
    let cases: [(u32, f64, &str); 6] = [
        (
            vr::LENGTH,
            -0.2,
            "beam.length = -0.2 is out of range: valid is (0, inf) m",
        ),
        (vr::EI, 0.0, "beam.EI = 0"),
        (vr::MASS, f64::NAN, "beam.massPerLength = NaN"),
        (
            vr::DAMPING,
            -1.0,
            "beam.damping = -1 is out of range: valid is [0, inf)",
        ),
        (
            vr::H,
            0.25,
            "gauge.position = 0.25 is out of range: valid is (0, 0.2)",
        ),
        (
            vr::ALPHA,
            0.1,
            "alpha = 0.1 is out of range: valid is [0.5, inf)",
        ),
    ];
    for (r, v, msg) in cases {
        let mut inst = fmu().instantiate("bad", GUID).unwrap();
        assert_eq!(
            inst.set_real(&[r], &[v]),
            OK,
            "values are checked at ExitInitializationMode"
        );
        assert_eq!(inst.init(0.0, 0.0), ERROR);
        assert!(
            inst.log().contains(msg),
            "expected '{msg}' in:\n{}",
            inst.log()
        );
    }
    let mut inst = fmu().instantiate("modes", GUID).unwrap();
    assert_eq!(inst.set_integer(&[vr::MODES], &[13]), OK);
    assert_eq!(inst.init(0.0, 0.0), ERROR);
    assert!(
        inst.log()
            .contains("modes = 13 is out of range: valid is an integer in [1, 12]"),
        "{}",
        inst.log()
    );
    // h = 0.05 m is not minimum phase for 3 modes on the steel beam: the default Kalman
    // filter runs there, eq. (12) is refused with where the gauge may go.
    let mut inst = fmu().instantiate("unstable", GUID).unwrap();
    assert_eq!(inst.set_real(&[vr::H], &[0.05]), OK);
    assert_eq!(inst.init(0.0, 0.0), OK, "{}", inst.log());
    let mut inst = fmu().instantiate("unstable", GUID).unwrap().seed();
    assert_eq!(inst.set_real(&[vr::H], &[0.05]), OK);
    assert_eq!(inst.init(0.0, 0.0), ERROR);
    let log = inst.log();
    assert!(
        log.contains("gauge.position = 0.05 m is not minimum phase for modes = 3"),
        "{log}"
    );
    assert!(
        log.contains("Admissible gauge.position for modes = 3: [0.0895"),
        "{log}"
    );
    // Alpha while stepping is checked at once, and a rejected value changes nothing.
    let mut inst = fmu().instantiate("alpha", GUID).unwrap();
    assert_eq!(inst.init(0.0, 0.0), OK);
    assert_eq!(inst.set_real(&[vr::ALPHA, vr::STRAIN], &[2.0, 1e-4]), OK);
    assert_eq!(inst.set_real(&[vr::STRAIN, vr::ALPHA], &[5e-4, 0.2]), ERROR);
    assert_eq!(inst.real(vr::ALPHA), 2.0);
    assert_eq!(
        inst.real(vr::STRAIN),
        1e-4,
        "the valid value of the rejected call is not applied"
    );
}

#[test]
fn calculated_parameters_come_from_the_design_study() {
    let mut inst = fmu().instantiate("design", GUID).unwrap();
    assert_eq!(inst.init(0.0, 0.0), OK);
    let p = dynfts::beam::steel();
    let m = dynfts::model::ModalModel::new(&p.beam, 0.1, p.strain_per_curvature, 3).unwrap();
    assert_eq!(
        inst.real(vr::SIGMA_MIN),
        dynfts::design::sigma_min(&m).unwrap()
    );
    assert_eq!(
        inst.real(vr::F1),
        p.beam.natural_frequency(1) / (2.0 * std::f64::consts::PI)
    );
    let mut b: c_int = 0;
    assert_eq!(
        unsafe { (inst.lib.f.fmi2GetBoolean)(inst.c, &vr::MINIMUM_PHASE, 1, &mut b) },
        OK
    );
    assert_eq!(b, 1);
    // A pre-loaded gauge: the modal coordinates start at the static deflection, of
    // eq. (12)'s N modes, or with the default Kalman filter of the whole beam (its
    // static correction): strain = c (L - h) F / EI.
    let mut inst = fmu().instantiate("preload", GUID).unwrap();
    assert_eq!(inst.init(0.0, 2e-4), OK);
    let exact = 2e-4 * p.beam.ei / (p.strain_per_curvature * (p.beam.length - 0.1));
    assert!((inst.real(vr::FORCE) - exact).abs() < 1e-12 * exact);
    let mut inst = fmu().instantiate("preload", GUID).unwrap().seed();
    assert_eq!(inst.init(0.0, 2e-4), OK);
    let force = inst.real(vr::FORCE);
    assert!((force - 2e-4 / m.static_gain()).abs() < 1e-15 * force.abs());
    let q1 = inst.real(vr::Q1);
    assert!((q1 - m.input_gain[0] * force / m.omega[0].powi(2)).abs() < 1e-15 * q1.abs());
    assert_eq!(inst.real(vr::Q1 + 5), 0.0, "q[6] beyond N = 3 is 0");
}

#[test]
fn log_text_arrives_unchanged_through_the_variadic_logger() {
    let lib = fmu();
    let inst = lib.instantiate("log %s %d #1#", GUID).unwrap();
    let cat = CString::new("weird 100% #r5# %s %n").unwrap();
    let cats = [cat.as_ptr()];
    assert_eq!(
        unsafe { (lib.f.fmi2SetDebugLogging)(inst.c, 1, 1, cats.as_ptr()) },
        ERROR
    );
    let log = inst.log();
    // The instance name and a message with % and # pass through: '%' is never
    // interpreted (the format is "%s"), and '#' arrives as FMI's "##" escape.
    let line = log
        .lines()
        .find(|l| l.contains("unknown log category"))
        .expect(&log);
    assert!(
        line.starts_with("log %s %d #1#|3|logStatusError|"),
        "{line}"
    );
    let decoded = line.replace("##", "#");
    assert!(decoded.contains("\"weird 100% #r5# %s %n\""), "{line}");
}

#[test]
fn callbacks_and_name_may_be_freed_right_after_instantiate() {
    let lib = fmu();
    let mut sink = Sink::new();
    let cb = Box::new(lib.callbacks(&mut sink));
    let name = CString::new("ephemeral").unwrap();
    let g = CString::new(GUID).unwrap();
    let c = unsafe {
        (lib.f.fmi2Instantiate)(name.as_ptr(), 1, g.as_ptr(), std::ptr::null(), &*cb, 0, 1)
    };
    assert!(!c.is_null());
    // Free both, and scribble over where they were.
    drop(cb);
    drop(name);
    let _scribble: Vec<Box<[u8; 64]>> = (0..64).map(|_| Box::new([0xAB; 64])).collect();
    assert_eq!(unsafe { (lib.f.fmi2DoStep)(c, 0.0, TAU, 1) }, ERROR);
    unsafe { (lib.f.fmi2FreeInstance)(c) };
    // componentEnvironment reached the logger unchanged: the message is in our sink.
    assert!(
        sink.text()
            .starts_with("ephemeral|3|logStatusError|fmi2DoStep"),
        "{}",
        sink.text()
    );
}

#[test]
fn debug_logging_controls_event_messages() {
    let lib = fmu();
    let mut quiet = lib.instantiate("quiet", GUID).unwrap();
    assert_eq!(quiet.init(0.0, 0.0), OK);
    assert!(!quiet.log().contains("initialised"));
    let mut loud = lib.instantiate("loud", GUID).unwrap();
    let cat = CString::new("logEvents").unwrap();
    assert_eq!(
        unsafe { (lib.f.fmi2SetDebugLogging)(loud.c, 1, 1, [cat.as_ptr()].as_ptr()) },
        OK
    );
    assert_eq!(loud.init(0.0, 0.0), OK);
    assert!(
        loud.log().contains("loud|0|logEvents|initialised: N = 3"),
        "{}",
        loud.log()
    );
}

#[test]
fn status_inquiries_answer_what_they_know() {
    let mut inst = fmu().instantiate("status", GUID).unwrap();
    assert_eq!(inst.init(0.0, 0.0), OK);
    inst.sample(0.0, TAU, 0.0);
    let f = &inst.lib.f;
    let (mut b, mut r) = (7 as c_int, 0.0);
    assert_eq!(unsafe { (f.fmi2GetBooleanStatus)(inst.c, 3, &mut b) }, OK);
    assert_eq!(b, 0);
    assert_eq!(unsafe { (f.fmi2GetRealStatus)(inst.c, 2, &mut r) }, OK);
    assert_eq!(r, TAU);
    let mut s = 0 as c_int;
    assert_eq!(unsafe { (f.fmi2GetStatus)(inst.c, 0, &mut s) }, DISCARD);
    assert_eq!(unsafe { (f.fmi2CancelStep)(inst.c) }, ERROR);
}

#[test]
fn an_induced_panic_is_an_error_and_the_host_lives() {
    // A separate build with the test-only feature.
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let target = root.join("target/induce-panic");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(cargo)
        .current_dir(&root)
        .args([
            "build",
            "--quiet",
            "--release",
            "-p",
            "dynamic_force_sensor",
            "--features",
            "induce-panic",
            "--target-dir",
        ])
        .arg(&target)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lib = load(&target.join("release/libdynamic_force_sensor.so"));
    let mut inst = lib.instantiate("panicky", GUID).unwrap();
    let v = [c"x".as_ptr()];
    let s = unsafe { (lib.f.fmi2SetString)(inst.c, &0xDEAD, 1, v.as_ptr()) };
    assert_eq!(s, ERROR);
    assert!(
        inst.log().contains("internal error (panic: induced"),
        "{}",
        inst.log()
    );
    // Still usable after Reset.
    assert_eq!(inst.reset(), OK);
    assert_eq!(inst.init(0.0, 1e-4), OK);
}

#[test]
fn the_binary_exports_the_34_fmi2_and_75_fmi3_functions_and_nothing_else() {
    let so = packaged_so();
    let out = std::process::Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&so)
        .output()
        .unwrap();
    assert!(out.status.success());
    let mut exported: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| l.split_whitespace().nth(2).map(str::to_string))
        .collect();
    exported.sort();
    // One binary serves both standards (fmu_build's one cdylib per model).
    let fmi3 = dynfts::logger::import::fmi3::Functions3::SYMBOLS;
    assert_eq!(fmi3.len(), 75);
    let mut expected: Vec<String> = SYMBOLS.iter().chain(fmi3).map(|s| s.to_string()).collect();
    expected.sort();
    assert_eq!(exported, expected);
}

#[test]
fn every_resource_uri_form_is_accepted() {
    let lib = fmu();
    let g = CString::new(GUID).unwrap();
    for uri in [
        Some("file:///tmp/some%20dir/resources"),
        Some("file:/tmp/resources/"),
        Some("file://localhost/tmp/resources"),
        Some("/not/even/a/uri"),
        None,
    ] {
        let mut sink = Sink::new();
        let cb = lib.callbacks(&mut sink);
        let u = uri.map(|u| CString::new(u).unwrap());
        let p = u.as_ref().map_or(std::ptr::null(), |u| u.as_ptr());
        let c = unsafe { (lib.f.fmi2Instantiate)(c"uri".as_ptr(), 1, g.as_ptr(), p, &cb, 0, 0) };
        assert!(!c.is_null(), "{uri:?}: {}", sink.text());
        unsafe { (lib.f.fmi2FreeInstance)(c) };
    }
}

#[test]
fn the_archive_is_reproducible_with_sorted_entries_and_fixed_times() {
    packaged_so();
    let fmu =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fmu/DynamicForceSensor.fmu");
    let first = std::fs::read(&fmu).unwrap();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(cargo)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["run", "--quiet", "--release", "-p", "fmu_build"])
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_eq!(
        std::fs::read(&fmu).unwrap(),
        first,
        "a rebuild changed the archive"
    );
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(first)).unwrap();
    let names: Vec<String> = (0..zip.len())
        .map(|i| zip.by_index(i).unwrap().name().to_string())
        .collect();
    assert_eq!(
        names,
        [
            "binaries/linux64/DynamicForceSensor.so",
            "documentation/index.html",
            "modelDescription.xml"
        ]
    );
    for i in 0..zip.len() {
        let t = zip.by_index(i).unwrap().last_modified().unwrap();
        assert_eq!((t.year(), t.month(), t.day()), (1980, 1, 1));
    }
}
