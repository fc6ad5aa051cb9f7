//! A bare C-ABI master for memory checking: 1,000 fmi2Instantiate/fmi2FreeInstance
//! cycles, then a 2,000-step run with state save, serialise and restore, on the packaged
//! binary. `scripts/valgrind-fmu` runs it under valgrind memcheck.
//!
//! Run: `cargo run --release --example fmu_cycles -- target/fmu-unpacked/binaries/linux64/DynamicForceSensor.so`
//! (DynamicForceSensor: strain in, force out), or with `CantileverBeam.so cantilever-beam`
//! (CantileverBeam: force in, strain out).

use std::ffi::{CString, c_char, c_int, c_void};

type Component = *mut c_void;

#[repr(C)]
struct Callbacks {
    logger: *const c_void,
    allocate: *const c_void,
    free: *const c_void,
    step_finished: *const c_void,
    env: *mut c_void,
}

fn sym<T>(lib: *mut c_void, name: &str) -> T {
    let c = CString::new(name).unwrap();
    let p = unsafe { libc::dlsym(lib, c.as_ptr()) };
    assert!(!p.is_null(), "missing {name}");
    unsafe { std::mem::transmute_copy(&p) }
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("usage: fmu_cycles PATH.so [cantilever-beam]");
    let plant = std::env::args().nth(2).as_deref() == Some("cantilever-beam");
    let c = CString::new(path).unwrap();
    let lib = unsafe { libc::dlopen(c.as_ptr(), libc::RTLD_NOW) };
    assert!(!lib.is_null(), "dlopen failed");
    type Inst = unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const Callbacks,
        c_int,
        c_int,
    ) -> Component;
    let instantiate: Inst = sym(lib, "fmi2Instantiate");
    let free: unsafe extern "C" fn(Component) = sym(lib, "fmi2FreeInstance");
    let setup: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> c_int =
        sym(lib, "fmi2SetupExperiment");
    let enter: unsafe extern "C" fn(Component) -> c_int = sym(lib, "fmi2EnterInitializationMode");
    let exit: unsafe extern "C" fn(Component) -> c_int = sym(lib, "fmi2ExitInitializationMode");
    let set_real: unsafe extern "C" fn(Component, *const u32, usize, *const f64) -> c_int =
        sym(lib, "fmi2SetReal");
    let get_real: unsafe extern "C" fn(Component, *const u32, usize, *mut f64) -> c_int =
        sym(lib, "fmi2GetReal");
    let do_step: unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int = sym(lib, "fmi2DoStep");
    let set_derivatives: unsafe extern "C" fn(
        Component,
        *const u32,
        usize,
        *const c_int,
        *const f64,
    ) -> c_int = sym(lib, "fmi2SetRealInputDerivatives");
    let get_state: unsafe extern "C" fn(Component, *mut *mut c_void) -> c_int =
        sym(lib, "fmi2GetFMUstate");
    let set_state: unsafe extern "C" fn(Component, *mut c_void) -> c_int =
        sym(lib, "fmi2SetFMUstate");
    let free_state: unsafe extern "C" fn(Component, *mut *mut c_void) -> c_int =
        sym(lib, "fmi2FreeFMUstate");
    let size: unsafe extern "C" fn(Component, *mut c_void, *mut usize) -> c_int =
        sym(lib, "fmi2SerializedFMUstateSize");
    let ser: unsafe extern "C" fn(Component, *mut c_void, *mut c_char, usize) -> c_int =
        sym(lib, "fmi2SerializeFMUstate");
    let de: unsafe extern "C" fn(Component, *const c_char, usize, *mut *mut c_void) -> c_int =
        sym(lib, "fmi2DeSerializeFMUstate");
    let terminate: unsafe extern "C" fn(Component) -> c_int = sym(lib, "fmi2Terminate");
    let cb = Callbacks {
        logger: std::ptr::null(),
        allocate: std::ptr::null(),
        free: std::ptr::null(),
        step_finished: std::ptr::null(),
        env: std::ptr::null_mut(),
    };
    let guid = if plant {
        dynfts::beam_fmu::GUID
    } else {
        dynfts::fmu::GUID
    };
    unsafe {
        for i in 0..1000 {
            let name = CString::new(format!("cycle{i}")).unwrap();
            let c = instantiate(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &cb, 0, 0);
            assert!(!c.is_null());
            free(c);
        }
        // A wrong GUID returns NULL and leaks nothing.
        assert!(
            instantiate(
                c"bad".as_ptr(),
                1,
                c"{x}".as_ptr(),
                std::ptr::null(),
                &cb,
                0,
                0
            )
            .is_null()
        );
        let c = instantiate(
            c"run".as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        assert_eq!(setup(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(enter(c), 0);
        assert_eq!(exit(c), 0);
        // The sensor: strain (9) in, force (10) out; the plant the other way round.
        let (tau, strain, force) = if plant {
            (0.0005, 10u32, 9u32)
        } else {
            (0.0005, 9u32, 10u32)
        };
        let mut saved: *mut c_void = std::ptr::null_mut();
        let mut f = 0.0;
        for j in 0..2000 {
            let y = 1e-4 * (j as f64 * 0.05).sin();
            assert_eq!(set_real(c, &strain, 1, &y), 0);
            if plant && j % 2 == 1 {
                // The first-order hold on every other step (the plant interpolates).
                let slope = 1e-4 * 0.05 * (j as f64 * 0.05).cos() / tau;
                assert_eq!(set_derivatives(c, &strain, 1, &1, &slope), 0);
            }
            assert_eq!(do_step(c, j as f64 * tau, tau, 1), 0);
            assert_eq!(get_real(c, &force, 1, &mut f), 0);
            if j == 1000 {
                assert_eq!(get_state(c, &mut saved), 0);
                let mut n = 0;
                assert_eq!(size(c, saved, &mut n), 0);
                let mut bytes = vec![0 as c_char; n];
                assert_eq!(ser(c, saved, bytes.as_mut_ptr(), n), 0);
                let mut other: *mut c_void = std::ptr::null_mut();
                assert_eq!(de(c, bytes.as_ptr(), n, &mut other), 0);
                assert_eq!(free_state(c, &mut other), 0);
            }
        }
        assert_eq!(set_state(c, saved), 0);
        assert_eq!(free_state(c, &mut saved), 0);
        assert_eq!(terminate(c), 0);
        free(c);
        println!("1000 cycles and a 2000-step run: last output {f:.6e}");
    }
}
