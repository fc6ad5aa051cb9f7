//! A bare C-ABI master for memory checking: 1,000 fmi2Instantiate/fmi2FreeInstance
//! cycles, then a 2,000-step run with state save, serialise and restore, on the packaged
//! binary; with `fmi3`, the same through the FMI 3.0 entry points (with the gauges set in
//! Configuration Mode and an array input). `scripts/valgrind-fmu` runs it under valgrind
//! memcheck.
//!
//! Run: `cargo run --release --example fmu_cycles -- target/fmu-unpacked/binaries/linux64/DynamicForceSensor.so`
//! (DynamicForceSensor: strain in, force out), or with `CantileverBeam.so cantilever-beam`
//! (CantileverBeam: force in, strain out); add `fmi3` for the FMI 3.0 entry points.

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
    let plant = std::env::args().any(|a| a == "cantilever-beam");
    let c = CString::new(path.clone()).unwrap();
    let lib = unsafe { libc::dlopen(c.as_ptr(), libc::RTLD_NOW) };
    assert!(!lib.is_null(), "dlopen failed");
    if std::env::args().any(|a| a == "fmi3") {
        return cycles3(lib, std::path::Path::new(&path), plant);
    }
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

/// The same cycles and run through the FMI 3.0 entry points.
fn cycles3(lib: *mut c_void, path: &std::path::Path, plant: bool) {
    use dynfts::logger::import::fmi3::Functions3;
    let f = unsafe { Functions3::resolve(lib, path) }.unwrap_or_else(|m| panic!("{m}"));
    let token = if plant {
        dynfts::beam_fmu::GUID
    } else {
        dynfts::fmu::GUID
    };
    let instantiate = |name: &std::ffi::CStr, token: &std::ffi::CStr| unsafe {
        (f.fmi3InstantiateCoSimulation)(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            0,
            0,
            0,
            0,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            std::ptr::null(),
        )
    };
    unsafe {
        for i in 0..1000 {
            let name = CString::new(format!("cycle{i}")).unwrap();
            let c = instantiate(&name, token);
            assert!(!c.is_null());
            (f.fmi3FreeInstance)(c);
        }
        assert!(instantiate(c"bad", c"{x}").is_null());
        let c = instantiate(c"run", token);
        // Two gauges: the structural parameter in Configuration Mode, the strains an array.
        let gauges: u64 = 2;
        assert_eq!((f.fmi3EnterConfigurationMode)(c), 0);
        assert_eq!((f.fmi3SetUInt64)(c, &24, 1, &gauges, 1), 0);
        assert_eq!((f.fmi3ExitConfigurationMode)(c), 0);
        assert_eq!((f.fmi3EnterInitializationMode)(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!((f.fmi3ExitInitializationMode)(c), 0);
        let tau = 0.0005;
        // The sensor: strain[2] (9) in, force (10) out; the plant: force in, strain[2] out.
        let (input, output, n_in, n_out) = if plant {
            (10u32, 9u32, 1, 2)
        } else {
            (9, 10, 2, 1)
        };
        let mut saved: *mut c_void = std::ptr::null_mut();
        let mut out = [0.0; 2];
        let (mut a, mut b, mut e, mut last) = (0u8, 0u8, 0u8, 0.0);
        for j in 0..2000 {
            let y = 1e-4 * (j as f64 * 0.05).sin();
            let ys = [y, 0.6 * y];
            assert_eq!((f.fmi3SetFloat64)(c, &input, 1, ys.as_ptr(), n_in), 0);
            let t = j as f64 * tau;
            assert_eq!(
                (f.fmi3DoStep)(c, t, tau, 1, &mut a, &mut b, &mut e, &mut last),
                0
            );
            assert_eq!(
                (f.fmi3GetFloat64)(c, &output, 1, out.as_mut_ptr(), n_out),
                0
            );
            if j == 1000 {
                assert_eq!((f.fmi3GetFMUState)(c, &mut saved), 0);
                let mut n = 0;
                assert_eq!((f.fmi3SerializedFMUStateSize)(c, saved, &mut n), 0);
                let mut bytes = vec![0u8; n];
                assert_eq!(
                    (f.fmi3SerializeFMUState)(c, saved, bytes.as_mut_ptr(), n),
                    0
                );
                let mut other: *mut c_void = std::ptr::null_mut();
                assert_eq!(
                    (f.fmi3DeserializeFMUState)(c, bytes.as_ptr(), n, &mut other),
                    0
                );
                assert_eq!((f.fmi3FreeFMUState)(c, &mut other), 0);
            }
        }
        assert_eq!((f.fmi3SetFMUState)(c, saved), 0);
        assert_eq!((f.fmi3FreeFMUState)(c, &mut saved), 0);
        assert_eq!((f.fmi3Terminate)(c), 0);
        (f.fmi3FreeInstance)(c);
        println!(
            "FMI 3.0: 1000 cycles and a 2000-step run: last output {:.6e}",
            out[0]
        );
    }
}
