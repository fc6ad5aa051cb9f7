//! Once initialised, a step (SetReal + DoStep + GetReal) allocates nothing: counted with
//! a global allocator around the FMI entry points of the rlib.

mod common;

use dynfts::fmi::types::Status;
use dynfts::fmu::exports::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    // Per thread: the test harness and the other test allocate on their own threads.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn do_step_does_not_allocate_once_initialised() {
    steps_allocate_nothing(false, false);
}

/// With estimator = 1 the Kalman filter is built at the first real step, then a step is
/// a structured prediction and one gain update.
#[test]
fn do_step_with_the_kalman_filter_does_not_allocate_once_initialised() {
    steps_allocate_nothing(false, true);
}

/// With alphaAuto the online choice runs its spectra and switches kernels (about 19
/// choices in 10,000 steps), still without allocating.
#[test]
fn do_step_with_automatic_alpha_does_not_allocate_once_initialised() {
    steps_allocate_nothing(true, false);
}

fn steps_allocate_nothing(auto: bool, kalman: bool) {
    // The counter sees this thread's allocations (else the test could not fail).
    let probe = allocations();
    let v = std::hint::black_box(vec![1u8; 16]);
    assert!(allocations() > probe && v.len() == 16);
    let cb = common::null_callbacks();
    let guid = dynfts::fmu::GUID;
    unsafe {
        let c = fmi2Instantiate(
            c"alloc".as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        let on = auto as i32;
        assert_eq!(fmi2SetBoolean(c, &15, 1, &on), Status::Ok);
        let estimator = kalman as i32;
        assert_eq!(fmi2SetInteger(c, &17, 1, &estimator), Status::Ok);
        if kalman {
            assert_eq!(fmi2SetReal(c, &16, 1, &1e-7), Status::Ok);
        }
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        let tau = 0.0005;
        let (strain, force) = (9u32, 10u32);
        let mut out = 0.0;
        // Two warm-up steps: the first re-takes the initial sample, the second fixes tau.
        for j in 0..2 {
            let y = 1e-5 * j as f64;
            assert_eq!(fmi2SetReal(c, &strain, 1, &y), Status::Ok);
            assert_eq!(fmi2DoStep(c, j as f64 * tau, tau, 1), Status::Ok);
        }
        let before = allocations();
        for j in 2..10_000 {
            let y = 1e-4 * (j as f64 * 0.01).sin() + 1e-7 * (j as f64 * 1.7).sin();
            assert_eq!(fmi2SetReal(c, &strain, 1, &y), Status::Ok);
            assert_eq!(fmi2DoStep(c, j as f64 * tau, tau, 1), Status::Ok);
            assert_eq!(fmi2GetReal(c, &force, 1, &mut out), Status::Ok);
        }
        let after = allocations();
        assert!(out.is_finite());
        let (alpha_active, mut active) = (300u32, 0.0);
        assert_eq!(fmi2GetReal(c, &alpha_active, 1, &mut active), Status::Ok);
        if auto {
            // The noise-free sine is best inverted with little smoothing; a choice was made.
            assert!(active >= 0.5 && active.is_finite());
        } else if kalman {
            assert_eq!(active, 0.0);
        } else {
            assert_eq!(active, 0.5);
        }
        assert_eq!(after - before, 0, "allocations in 9998 steps");
        fmi2FreeInstance(c);
    }
}

/// Two gauges, force and moment: eq. (12) at a fixed and at the automatic alpha (its
/// choice, about 19 in these steps, and its 16 prepared maps) and the Kalman filter step
/// without allocating.
#[test]
fn do_step_with_two_gauges_and_the_moment_does_not_allocate_once_initialised() {
    for (kalman, auto) in [(false, false), (false, true), (true, false)] {
        let cb = common::null_callbacks();
        let guid = dynfts::fmu::GUID;
        unsafe {
            let c = fmi2Instantiate(
                c"alloc2".as_ptr(),
                1,
                guid.as_ptr(),
                std::ptr::null(),
                &cb,
                0,
                0,
            );
            assert!(!c.is_null());
            assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
            assert_eq!(fmi2SetInteger(c, &24, 1, &2), Status::Ok);
            assert_eq!(fmi2SetInteger(c, &25, 1, &2), Status::Ok);
            let estimator = kalman as i32;
            assert_eq!(fmi2SetInteger(c, &17, 1, &estimator), Status::Ok);
            if kalman {
                assert_eq!(fmi2SetReal(c, &16, 1, &1e-7), Status::Ok);
            } else {
                assert_eq!(fmi2SetReal(c, &8, 1, &2.0), Status::Ok);
            }
            let on = auto as i32;
            assert_eq!(fmi2SetBoolean(c, &15, 1, &on), Status::Ok);
            assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
            assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
            let tau = 0.0005;
            let (s1, s2, moment) = (9u32, 902u32, 26u32);
            let mut out = 0.0;
            for j in 0..2 {
                let y = 1e-5 * j as f64;
                assert_eq!(fmi2SetReal(c, &s1, 1, &y), Status::Ok);
                assert_eq!(fmi2SetReal(c, &s2, 1, &(0.5 * y)), Status::Ok);
                assert_eq!(fmi2DoStep(c, j as f64 * tau, tau, 1), Status::Ok);
            }
            let before = allocations();
            for j in 2..10_000 {
                let y = 1e-4 * (j as f64 * 0.01).sin();
                assert_eq!(fmi2SetReal(c, &s1, 1, &y), Status::Ok);
                assert_eq!(
                    fmi2SetReal(c, &s2, 1, &(0.4 * y + 1e-6 * (j as f64 * 0.003).cos())),
                    Status::Ok
                );
                assert_eq!(fmi2DoStep(c, j as f64 * tau, tau, 1), Status::Ok);
                assert_eq!(fmi2GetReal(c, &moment, 1, &mut out), Status::Ok);
            }
            let after = allocations();
            assert!(out.is_finite());
            assert_eq!(
                after - before,
                0,
                "kalman {kalman}, auto {auto}: allocations in 9998 steps"
            );
            let (alpha_active, mut active) = (300u32, 0.0);
            assert_eq!(fmi2GetReal(c, &alpha_active, 1, &mut active), Status::Ok);
            if auto {
                // The choice ran and left the alpha of 2 it started near.
                assert!(active.is_finite() && active != 2.0, "{active}");
            }
            fmi2FreeInstance(c);
        }
    }
}

/// The CantileverBeam plant: 50 modes, four gauges, the step size changing every step
/// (the maps rebuilt in place), through its own in-process entry points.
#[test]
fn the_plant_steps_without_allocating_even_when_the_step_size_changes() {
    use dynfts::beam_fmu::exports as plant;
    use dynfts::beam_fmu::vr;
    let cb = common::null_callbacks();
    let guid = dynfts::beam_fmu::GUID;
    unsafe {
        let c =
            plant::fmi2Instantiate(c"p".as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &cb, 0, 0);
        assert!(!c.is_null());
        assert_eq!(
            plant::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            Status::Ok
        );
        assert_eq!(plant::fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(plant::fmi2SetInteger(c, &vr::MODES, 1, &50), Status::Ok);
        assert_eq!(plant::fmi2SetInteger(c, &vr::GAUGES, 1, &4), Status::Ok);
        assert_eq!(plant::fmi2ExitInitializationMode(c), Status::Ok);
        let inputs = [vr::FORCE, vr::MOMENT];
        let outputs = [
            vr::STRAIN,
            vr::TIP_DEFLECTION,
            vr::TIP_SLOPE,
            vr::GAUGE_BLOCK + 22,
        ];
        let mut out = [0.0; 4];
        let mut t = 0.0;
        let before = allocations();
        for j in 0..2000 {
            let h = if j % 2 == 0 { 5e-4 } else { 2.5e-4 };
            let u = [(j % 7) as f64, 0.1];
            assert_eq!(
                plant::fmi2SetReal(c, inputs.as_ptr(), 2, u.as_ptr()),
                Status::Ok
            );
            assert_eq!(plant::fmi2DoStep(c, t, h, 1), Status::Ok);
            assert_eq!(
                plant::fmi2GetReal(c, outputs.as_ptr(), 4, out.as_mut_ptr()),
                Status::Ok
            );
            t += h;
        }
        assert_eq!(allocations(), before, "the plant allocated while stepping");
        assert!(out.iter().all(|v| v.is_finite()) && out[3] != 0.0);
        plant::fmi2FreeInstance(c);
    }
}

/// The FMI 3.0 entry points: the sensor with two gauges and the moment (the strains one
/// array value, the arrays sized by the structural parameter), the Kalman filter and
/// eq. (12), and the plant with four gauges: no step allocates.
#[test]
fn fmi3_steps_allocate_nothing_once_initialised() {
    use dynfts::fmu::exports3 as sensor;
    let token = dynfts::fmu::GUID;
    for kalman in [false, true] {
        unsafe {
            let c = sensor::fmi3InstantiateCoSimulation(
                c"alloc3".as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                Default::default(),
                Default::default(),
                Default::default(),
                Default::default(),
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                None,
                std::ptr::null(),
            );
            assert!(!c.is_null());
            assert_eq!(sensor::fmi3EnterConfigurationMode(c), Status::Ok);
            assert_eq!(sensor::fmi3SetUInt64(c, &24, 1, &2, 1), Status::Ok);
            assert_eq!(sensor::fmi3ExitConfigurationMode(c), Status::Ok);
            assert_eq!(sensor::fmi3SetInt32(c, &25, 1, &2, 1), Status::Ok);
            assert_eq!(
                sensor::fmi3SetInt32(c, &17, 1, &(kalman as i32), 1),
                Status::Ok
            );
            assert_eq!(sensor::fmi3SetFloat64(c, &16, 1, &1e-7, 1), Status::Ok);
            assert_eq!(
                sensor::fmi3EnterInitializationMode(
                    c,
                    Default::default(),
                    0.0,
                    0.0,
                    Default::default(),
                    0.0
                ),
                Status::Ok
            );
            assert_eq!(sensor::fmi3ExitInitializationMode(c), Status::Ok);
            let tau = 0.0005;
            let (strain, outputs) = (9u32, [10u32, 26, 0]);
            let mut out = [0.0; 3];
            let mut flags = [Default::default(); 3];
            let mut last = 0.0;
            let mut before = allocations();
            for j in 0..10_002 {
                // Two warm-up steps, as in FMI 2.0: the first re-takes the initial sample,
                // the second fixes the period and builds the estimator.
                if j == 2 {
                    before = allocations();
                }
                let y = 1e-4 * (j as f64 * 0.01).sin();
                let ys = [y, 0.4 * y + 1e-6 * (j as f64 * 0.003).cos()];
                assert_eq!(
                    sensor::fmi3SetFloat64(c, &strain, 1, ys.as_ptr(), 2),
                    Status::Ok
                );
                let [a, b, e] = &mut flags;
                assert_eq!(
                    sensor::fmi3DoStep(
                        c,
                        j as f64 * tau,
                        tau,
                        Default::default(),
                        a,
                        b,
                        e,
                        &mut last
                    ),
                    Status::Ok
                );
                assert_eq!(
                    sensor::fmi3GetFloat64(c, outputs.as_ptr(), 3, out.as_mut_ptr(), 3),
                    Status::Ok
                );
            }
            let after = allocations();
            assert!(out.iter().all(|v| v.is_finite()) && (out[2] - 10_002.0 * tau).abs() < 1e-9);
            assert_eq!(
                after - before,
                0,
                "kalman {kalman}: allocations in 10,000 steps"
            );
            sensor::fmi3FreeInstance(c);
        }
    }
    use dynfts::beam_fmu::exports3 as plant;
    unsafe {
        let c = plant::fmi3InstantiateCoSimulation(
            c"p3".as_ptr(),
            dynfts::beam_fmu::GUID.as_ptr(),
            std::ptr::null(),
            Default::default(),
            Default::default(),
            Default::default(),
            Default::default(),
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            std::ptr::null(),
        );
        assert!(!c.is_null());
        assert_eq!(plant::fmi3SetUInt64(c, &24, 1, &4, 1), Status::Ok);
        assert_eq!(
            plant::fmi3EnterInitializationMode(
                c,
                Default::default(),
                0.0,
                0.0,
                Default::default(),
                0.0
            ),
            Status::Ok
        );
        assert_eq!(plant::fmi3ExitInitializationMode(c), Status::Ok);
        let (force, strain) = (10u32, 9u32);
        let mut strains = [0.0; 4];
        let mut flags = [Default::default(); 3];
        let mut last = 0.0;
        let before = allocations();
        for j in 0..2000 {
            assert_eq!(
                plant::fmi3SetFloat64(c, &force, 1, &((j % 7) as f64), 1),
                Status::Ok
            );
            let [a, b, e] = &mut flags;
            assert_eq!(
                plant::fmi3DoStep(
                    c,
                    j as f64 * 5e-4,
                    5e-4,
                    Default::default(),
                    a,
                    b,
                    e,
                    &mut last
                ),
                Status::Ok
            );
            assert_eq!(
                plant::fmi3GetFloat64(c, &strain, 1, strains.as_mut_ptr(), 4),
                Status::Ok
            );
        }
        assert_eq!(
            allocations(),
            before,
            "the FMI 3.0 plant allocated while stepping"
        );
        assert!(strains.iter().all(|v| v.is_finite()) && strains[3] != 0.0);
        plant::fmi3FreeInstance(c);
    }
}
