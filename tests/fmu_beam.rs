//! The CantileverBeam plant FMU through its packaged binary's C ABI, as a master drives it:
//! closed forms (the one-mode free vibration, the tip deflection's truncation error), the
//! exact discretisation's step-size independence, the state surviving save, restore and
//! serialisation bit for bit, a non-finite input held with a warning, the first-order hold
//! through fmi2SetRealInputDerivatives (exact for a ramp: the closed-form response of one
//! mode) and its one-step-late form `input.hold = 1`, and bad parameters refused by name.

mod fmu_support;

use dynfts::beam_fmu::{GUID, vr};
use fmu_support::{ERROR, Instance, Library, OK, Status, WARNING, load, packaged};
use std::sync::OnceLock;

fn lib() -> &'static Library {
    static LIB: OnceLock<Library> = OnceLock::new();
    LIB.get_or_init(|| load(&packaged("CantileverBeam")))
}

/// An initialised instance with these Integer and Real values set in initialisation mode.
fn beam(ints: &[(u32, i32)], reals: &[(u32, f64)]) -> (Instance<'static>, Status) {
    let mut inst = lib()
        .instantiate("beam", GUID.to_str().unwrap())
        .expect("instantiates");
    assert_eq!(inst.setup(0.0), OK);
    assert_eq!(inst.enter(), OK);
    for (r, v) in ints {
        assert_eq!(inst.set_integer(&[*r], &[*v]), OK);
    }
    for (r, v) in reals {
        assert_eq!(inst.set_real(&[*r], &[*v]), OK);
    }
    let s = inst.exit();
    (inst, s)
}

fn steel() -> dynfts::beam::Beam {
    dynfts::beam::steel().beam
}

#[test]
fn one_undamped_mode_released_from_its_static_deflection_is_a_cosine() {
    // N = 1, no damping: q(t) = q0 cos(omega_1 t), omega_1 = 1.87510406871196^2 sqrt(EI/(m L^4)).
    let b = steel();
    let omega =
        1.875_104_068_711_961_f64.powi(2) * (b.ei / (b.mass_per_length * b.length.powi(4))).sqrt();
    let (mut inst, s) = beam(
        &[(vr::MODES, 1)],
        &[(vr::BEAM_DAMPING, 0.0), (vr::FORCE, 3.0)],
    );
    assert_eq!(s, OK, "{}", inst.log());
    let d0 = inst.real(vr::TIP_DEFLECTION);
    assert_eq!(inst.set_real(&[vr::FORCE], &[0.0]), OK);
    let h = 5e-4;
    for j in 1..=2000 {
        assert_eq!(inst.step((j - 1) as f64 * h, h), OK);
        let expected = d0 * (omega * j as f64 * h).cos();
        let got = inst.real(vr::TIP_DEFLECTION);
        // Round-off accumulates over the steps: about 1e-11 after 2000.
        assert!(
            (got - expected).abs() < 1e-9 * d0.abs(),
            "step {j}: {got} vs {expected}"
        );
    }
}

#[test]
fn the_static_tip_deflection_converges_as_the_left_out_modes_predict() {
    // Every left-out mode adds phi_k(L)^2 / omega_k^2 > 0; with beta_k L ~ (k - 1/2) pi the
    // relative shortfall of N modes against F L^3 / (3 EI) is 12/pi^4 sum_{k>N} (k - 1/2)^-4.
    let b = steel();
    let exact = 10.0 * b.length.powi(3) / (3.0 * b.ei);
    for n in [3, 12, 50] {
        let (inst, s) = beam(&[(vr::MODES, n)], &[(vr::FORCE, 10.0)]);
        assert_eq!(s, OK);
        let shortfall = 1.0 - inst.real(vr::TIP_DEFLECTION) / exact;
        let tail: f64 = ((n + 1)..100_000)
            .map(|k| (k as f64 - 0.5).powi(-4))
            .sum::<f64>()
            * 12.0
            / std::f64::consts::PI.powi(4);
        assert!(shortfall > 0.0, "N = {n}");
        assert!(
            (shortfall / tail - 1.0).abs() < 0.02,
            "N = {n}: {shortfall:e} vs {tail:e}"
        );
        // The slope under a tip moment alone: T L / EI, also from below.
        let (inst, _) = beam(&[(vr::MODES, n)], &[(vr::MOMENT, 2.0)]);
        let slope = 2.0 * b.length / b.ei;
        let s = inst.real(vr::TIP_SLOPE);
        assert!(
            s < slope && s > slope * (1.0 - 0.05 * 12.0 / n as f64),
            "N = {n}: {s} vs {slope}"
        );
    }
}

#[test]
fn held_loads_give_the_same_state_whatever_the_steps() {
    // The exact discretisation composes: one step of 2h equals two of h; a held load
    // is the same whatever step sizes reach the time.
    let reals = [(vr::FORCE, 0.0)];
    let (mut a, _) = beam(&[], &reals);
    let (mut b, _) = beam(&[], &reals);
    for inst in [&mut a, &mut b] {
        assert_eq!(inst.set_real(&[vr::FORCE, vr::MOMENT], &[4.0, -0.3]), OK);
    }
    let h = 1e-4;
    for j in 0..40 {
        assert_eq!(a.step(j as f64 * h, h), OK);
    }
    let mut t = 0.0;
    for step in [3e-4, 1e-3, 5e-4, 2e-3, 2e-4] {
        assert_eq!(b.step(t, step), OK);
        t += step;
    }
    for r in [vr::STRAIN, vr::TIP_DEFLECTION, vr::TIP_SLOPE] {
        let (x, y) = (a.real(r), b.real(r));
        assert!(
            (x - y).abs() < 1e-10 * x.abs().max(1e-12),
            "{r}: {x} vs {y}"
        );
    }
}

#[test]
fn a_non_finite_input_holds_the_last_finite_value_with_a_warning() {
    let (mut a, _) = beam(&[], &[(vr::FORCE, 1.0)]);
    let (mut b, _) = beam(&[], &[(vr::FORCE, 1.0)]);
    let h = 5e-4;
    assert_eq!(a.set_real(&[vr::FORCE], &[2.0]), OK);
    assert_eq!(b.set_real(&[vr::FORCE], &[2.0]), OK);
    assert_eq!(a.step(0.0, h), OK);
    assert_eq!(b.step(0.0, h), OK);
    assert_eq!(a.set_real(&[vr::FORCE], &[f64::NAN]), OK);
    assert_eq!(a.step(h, h), WARNING);
    assert!(a.log().contains("force = NaN"), "{}", a.log());
    assert!(a.log().contains("2 N is held"), "{}", a.log());
    assert_eq!(b.step(h, h), OK);
    assert_eq!(a.real(vr::STRAIN), b.real(vr::STRAIN));
    assert!(a.real(vr::STRAIN).is_finite());
}

#[test]
fn the_state_survives_get_set_and_serialisation_bit_for_bit() {
    state_round_trip(&[(vr::GAUGES, 2)], &[(vr::FORCE, 1.0)]);
}

/// The grey-box ends (beam.clampRotationCompliance .. beam.tipInertia): the static tip
/// deflection and slope of a cantilever on springs have closed forms, F (L^3 / (3 EI) +
/// 1/k_t + L^2/k_r) and T (L / EI + 1/k_r), whatever the tip body; and the ends travel
/// with a serialised state into an instance that was never told them.
#[test]
fn a_compliant_clamp_gives_the_closed_form_static_response_and_travels_with_the_state() {
    let (kr, kt, mass, inertia) = (800.0, 1.7e6, 0.002, 1e-7);
    let ends: Vec<(u32, f64)> = (vr::BEAM_BOUNDARY..)
        .zip([1.0 / kr, 1.0 / kt, mass, inertia])
        .collect();
    let b = steel();
    let n = 50;
    let with = |extra: (u32, f64)| {
        let mut reals = ends.clone();
        reals.push(extra);
        let (inst, s) = beam(&[(vr::MODES, n)], &reals);
        assert_eq!(s, OK, "{}", inst.log());
        inst
    };
    let deflection = with((vr::FORCE, 10.0)).real(vr::TIP_DEFLECTION);
    let exact = 10.0 * (b.length.powi(3) / (3.0 * b.ei) + 1.0 / kt + b.length.powi(2) / kr);
    // The ideal beam's 50-mode shortfall is 3e-7; the springs add 45 % here.
    assert!(
        (deflection / exact - 1.0).abs() < 1e-5,
        "{deflection} vs {exact}"
    );
    let slope = with((vr::MOMENT, 2.0)).real(vr::TIP_SLOPE);
    let exact = 2.0 * (b.length / b.ei + 1.0 / kr);
    assert!(
        slope < exact && slope > exact * (1.0 - 0.05 * 12.0 / n as f64),
        "{slope} vs {exact}"
    );
    let mut reals = ends.clone();
    reals.push((vr::FORCE, 1.0));
    state_round_trip(&[(vr::GAUGES, 2)], &reals);
    // A negative tip mass is refused by name.
    let (inst, s) = beam(&[], &[(vr::BEAM_BOUNDARY + 2, -1.0)]);
    assert_eq!(s, ERROR);
    assert!(inst.log().contains("beam.tipMass"), "{}", inst.log());
}

/// Drives an instance with `ints` and `reals`, saves its state, and checks that the
/// continuation is the same bit for bit after fmi2SetFMUstate and after serialising it
/// into a fresh instance; a truncated state is refused.
fn state_round_trip(ints: &[(u32, i32)], reals: &[(u32, f64)]) {
    let (mut a, _) = beam(ints, reals);
    let h = 5e-4;
    let drive = |inst: &mut Instance, j: usize| {
        let f = if j % 50 < 3 { 20.0 } else { 0.5 };
        assert_eq!(inst.set_real(&[vr::FORCE], &[f]), OK);
        assert_eq!(inst.step(j as f64 * h, h), OK);
        [inst.real(vr::STRAIN), inst.real(vr::GAUGE_BLOCK + 2)]
    };
    for j in 0..100 {
        drive(&mut a, j);
    }
    let f = &lib().f;
    let mut state = std::ptr::null_mut();
    let mut size = 0usize;
    let mut bytes;
    unsafe {
        assert_eq!((f.fmi2GetFMUstate)(a.c, &mut state), OK);
        assert_eq!((f.fmi2SerializedFMUstateSize)(a.c, state, &mut size), OK);
        bytes = vec![0u8; size];
        assert_eq!(
            (f.fmi2SerializeFMUstate)(a.c, state, bytes.as_mut_ptr().cast(), size),
            OK
        );
    }
    let reference: Vec<[f64; 2]> = (100..300).map(|j| drive(&mut a, j)).collect();
    unsafe {
        assert_eq!((f.fmi2SetFMUstate)(a.c, state), OK);
    }
    let again: Vec<[f64; 2]> = (100..300).map(|j| drive(&mut a, j)).collect();
    assert_eq!(again, reference);
    // Into a fresh instance from the bytes.
    let mut c = lib().instantiate("other", GUID.to_str().unwrap()).unwrap();
    let mut restored = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            (f.fmi2DeSerializeFMUstate)(c.c, bytes.as_ptr().cast(), size, &mut restored),
            OK
        );
        assert_eq!((f.fmi2SetFMUstate)(c.c, restored), OK, "{}", c.log());
    }
    let moved: Vec<[f64; 2]> = (100..300).map(|j| drive(&mut c, j)).collect();
    assert_eq!(moved, reference);
    // A corrupted state is refused, not loaded.
    bytes.truncate(size - 8);
    let mut bad = std::ptr::null_mut();
    let s = unsafe { (f.fmi2DeSerializeFMUstate)(c.c, bytes.as_ptr().cast(), size - 8, &mut bad) };
    assert_ne!(s, OK);
    unsafe {
        (f.fmi2FreeFMUstate)(a.c, &mut state);
        (f.fmi2FreeFMUstate)(c.c, &mut restored);
    }
}

#[test]
fn bad_parameters_are_refused_by_name_with_the_valid_range() {
    for (ints, reals, name) in [
        (vec![(vr::MODES, 51)], vec![], "modes"),
        (vec![(vr::GAUGES, 5)], vec![], "gauges"),
        (vec![], vec![(vr::BEAM_EI, -1.0)], "beam.EI"),
        (vec![], vec![(vr::GAUGE_POSITION, 0.25)], "gauge.position"),
        (
            vec![(vr::GAUGES, 2)],
            vec![(vr::GAUGE_BLOCK, 0.0)],
            "gauge2.position",
        ),
        (
            vec![],
            vec![(vr::GAUGE_STRAIN_PER_CURVATURE, 0.0)],
            "gauge.strainPerCurvature",
        ),
        (
            vec![(vr::DAMPING_MODEL, 1)],
            vec![(vr::DAMPING_RATIO + 3, 1.5)],
            "damping.ratio[4]",
        ),
        (vec![], vec![(vr::FORCE, f64::INFINITY)], "force = inf"),
        (vec![(vr::INPUT_HOLD, 2)], vec![], "input.hold"),
    ] {
        let (inst, s) = beam(&ints, &reals);
        assert_eq!(s, ERROR, "{name}");
        assert!(inst.log().contains(name), "{name}: {}", inst.log());
    }
}

#[test]
fn a_ramp_set_through_input_derivatives_is_the_closed_form_response() {
    // One undamped mode at rest under F(t) = r t: q'' + w^2 q = phi(L) r t, so
    // q = phi(L) r (t - sin(w t) / w) / w^2 and w(L) = phi(L) q.  Normalised by the static
    // deflection of F = r t itself, the tip reads 1 - sin(w t) / (w t).
    let b = steel();
    let omega =
        1.875_104_068_711_961_f64.powi(2) * (b.ei / (b.mass_per_length * b.length.powi(4))).sqrt();
    let (mut inst, _) = beam(&[(vr::MODES, 1)], &[(vr::BEAM_DAMPING, 0.0)]);
    let (stat, _) = beam(&[(vr::MODES, 1)], &[(vr::FORCE, 1.0)]);
    let per_newton = stat.real(vr::TIP_DEFLECTION);
    let (rate, h) = (2000.0, 3e-4);
    for j in 0..400 {
        let t = j as f64 * h;
        // The master's first-order hold: the value and the slope to the next sample.
        assert_eq!(inst.set_real(&[vr::FORCE], &[rate * t]), OK);
        assert_eq!(inst.set_derivatives(&[vr::FORCE], &[1], &[rate]), OK);
        assert_eq!(inst.step(t, h), OK, "{}", inst.log());
        let t1 = t + h;
        let expected = per_newton * rate * t1 * (1.0 - (omega * t1).sin() / (omega * t1));
        let got = inst.real(vr::TIP_DEFLECTION);
        assert!(
            (got - expected).abs() < 1e-9 * per_newton * rate * t1,
            "step {j}: {got} vs {expected}"
        );
    }
    // Without the derivative the same samples are a staircase: a different answer.
    let (mut held, _) = beam(&[(vr::MODES, 1)], &[(vr::BEAM_DAMPING, 0.0)]);
    for j in 0..400 {
        let t = j as f64 * h;
        assert_eq!(held.set_real(&[vr::FORCE], &[rate * t]), OK);
        assert_eq!(held.step(t, h), OK);
    }
    let (a, z) = (inst.real(vr::TIP_DEFLECTION), held.real(vr::TIP_DEFLECTION));
    assert!((a - z).abs() > 1e-4 * a.abs(), "{a} vs {z}");
    // A derivative applies to the one step after it: the next step holds, as if the
    // master had set it to zero.
    let (mut once, _) = beam(&[], &[]);
    let (mut zeroed, _) = beam(&[], &[]);
    for inst in [&mut once, &mut zeroed] {
        assert_eq!(inst.set_real(&[vr::FORCE], &[5.0]), OK);
        assert_eq!(inst.set_derivatives(&[vr::MOMENT], &[1], &[40.0]), OK);
        assert_eq!(inst.step(0.0, h), OK);
    }
    assert_eq!(zeroed.set_derivatives(&[vr::MOMENT], &[1], &[0.0]), OK);
    assert_eq!(once.step(h, h), OK);
    assert_eq!(zeroed.step(h, h), OK);
    for r in [vr::STRAIN, vr::TIP_DEFLECTION, vr::TIP_SLOPE] {
        assert_eq!(once.real(r), zeroed.real(r), "{r}");
    }
    assert!(once.real(vr::TIP_SLOPE) != 0.0);
}

#[test]
fn bad_input_derivatives_are_refused_by_name() {
    for (vrs, orders, vals, says) in [
        (vec![vr::FORCE], vec![2], vec![1.0], "order 2 for force"),
        (
            vec![vr::FORCE, vr::MOMENT],
            vec![1, 1],
            vec![3.0, f64::NAN],
            "moment = NaN",
        ),
        (
            vec![vr::MODES],
            vec![1],
            vec![1.0],
            "unknown Real value reference",
        ),
        (
            vec![vr::BEAM_EI],
            vec![1],
            vec![1.0],
            "beam.EI (value reference",
        ),
    ] {
        let (mut inst, _) = beam(&[], &[]);
        assert_eq!(inst.set_derivatives(&vrs, &orders, &vals), ERROR);
        assert!(inst.log().contains(says), "{says}: {}", inst.log());
    }
}

#[test]
fn input_hold_1_is_the_first_order_hold_one_step_late() {
    // Samples of a hammer-like pulse and a moment: with the slopes sent, the loads ramp
    // through the samples; with input.hold = 1 and no slopes, the same ramps come one step
    // later, so every output after step j + 1 is the other's after step j.
    let h = 5e-4;
    let force = |j: usize| {
        let s = (j as f64 - 20.0) / 5.0;
        if (0.0..=1.0).contains(&s) {
            15.0 * (std::f64::consts::PI * s).sin()
        } else {
            0.0
        }
    };
    let moment = |j: usize| 0.2 * (0.05 * j as f64).sin();
    let (mut sent, _) = beam(&[(vr::GAUGES, 2)], &[]);
    let (mut late, s) = beam(&[(vr::GAUGES, 2), (vr::INPUT_HOLD, 1)], &[]);
    assert_eq!(s, OK, "{}", late.log());
    let outputs = [
        vr::STRAIN,
        vr::GAUGE_BLOCK + 2,
        vr::TIP_DEFLECTION,
        vr::TIP_SLOPE,
    ];
    let mut previous: Vec<f64> = outputs.iter().map(|r| sent.real(*r)).collect();
    let mut peak = 0.0f64;
    for j in 0..200 {
        let t = j as f64 * h;
        let (f, m) = ([force(j), moment(j)], [force(j + 1), moment(j + 1)]);
        assert_eq!(sent.set_real(&[vr::FORCE, vr::MOMENT], &f), OK);
        let slopes = [(m[0] - f[0]) / h, (m[1] - f[1]) / h];
        assert_eq!(
            sent.set_derivatives(&[vr::FORCE, vr::MOMENT], &[1, 1], &slopes),
            OK
        );
        assert_eq!(late.set_real(&[vr::FORCE, vr::MOMENT], &f), OK);
        assert_eq!(sent.step(t, h), OK);
        assert_eq!(late.step(t, h), OK);
        for (k, r) in outputs.iter().enumerate() {
            let (a, b) = (late.real(*r), previous[k]);
            peak = peak.max(b.abs());
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(1e-9),
                "step {j}, {r}: {a} vs {b}"
            );
        }
        previous = outputs.iter().map(|r| sent.real(*r)).collect();
    }
    assert!(peak > 1e-5, "the pulse rang the beam: {peak}");
    // A slope the master does send wins over input.hold = 1.
    let (mut both, _) = beam(&[(vr::INPUT_HOLD, 1)], &[]);
    let (mut only, _) = beam(&[], &[]);
    for inst in [&mut both, &mut only] {
        assert_eq!(inst.set_real(&[vr::FORCE], &[3.0]), OK);
        assert_eq!(inst.set_derivatives(&[vr::FORCE], &[1], &[100.0]), OK);
        assert_eq!(inst.step(0.0, h), OK);
    }
    assert_eq!(both.real(vr::STRAIN), only.real(vr::STRAIN));
}
