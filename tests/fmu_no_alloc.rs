//! Once initialised, a step (SetReal + DoStep + GetReal) allocates nothing: counted with
//! a global allocator around the FMI entry points of the rlib.

mod common;

use dynfts::fmi::exports::*;
use dynfts::fmi::types::Status;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn do_step_does_not_allocate_once_initialised() {
    let cb = common::null_callbacks();
    let guid = c"{5f3c8a2e-9b1d-4e67-a0c4-d7f1e2b3c4a5}";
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
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        for j in 2..10_000 {
            let y = 1e-4 * (j as f64 * 0.01).sin();
            assert_eq!(fmi2SetReal(c, &strain, 1, &y), Status::Ok);
            assert_eq!(fmi2DoStep(c, j as f64 * tau, tau, 1), Status::Ok);
            assert_eq!(fmi2GetReal(c, &force, 1, &mut out), Status::Ok);
        }
        let after = ALLOCATIONS.load(Ordering::SeqCst);
        assert!(out.is_finite());
        assert_eq!(after - before, 0, "allocations in 9998 steps");
        fmi2FreeInstance(c);
    }
}
