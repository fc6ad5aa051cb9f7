//! Several instances stepped in parallel threads give exactly the results of sequential
//! runs: no shared mutable state in the FMU. `scripts/valgrind-concurrency` runs this
//! test under valgrind memcheck.

mod common;

use dynfts::fmi::types::Status;
use dynfts::fmu::exports::*;

use dynfts::fmu::GUID;

fn run(seed: usize, steps: usize) -> Vec<f64> {
    let cb = common::null_callbacks();
    let (alpha, strain, force) = (8u32, 9u32, 10u32);
    let mut out = Vec::with_capacity(steps);
    unsafe {
        let c = fmi2Instantiate(
            c"thread".as_ptr(),
            1,
            GUID.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        assert!(!c.is_null());
        let a = 0.5 + seed as f64 * 0.25;
        assert_eq!(fmi2SetReal(c, &alpha, 1, &a), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        for j in 0..steps {
            let y = 1e-4 * ((j * (seed + 3)) as f64 * 0.013).sin();
            assert_eq!(fmi2SetReal(c, &strain, 1, &y), Status::Ok);
            assert_eq!(fmi2DoStep(c, j as f64 * 0.0005, 0.0005, 1), Status::Ok);
            let mut f = 0.0;
            assert_eq!(fmi2GetReal(c, &force, 1, &mut f), Status::Ok);
            out.push(f);
        }
        fmi2FreeInstance(c);
    }
    out
}

#[test]
fn eight_threads_match_sequential_runs_exactly() {
    let steps = std::env::var("DYNFTS_CONCURRENCY_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000);
    let sequential: Vec<Vec<f64>> = (0..8).map(|k| run(k, steps)).collect();
    let parallel: Vec<Vec<f64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..8).map(|k| s.spawn(move || run(k, steps))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(parallel, sequential);
}
