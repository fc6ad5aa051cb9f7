//! The packaged FMI 3.0 FMU (`DynamicForceSensor-fmi3.fmu`) driven through its C ABI, as
//! an FMI 3.0 master would: dlopen, all 75 functions resolved with fmi3FunctionTypes.h's
//! signatures, logMessage as a plain C callback. The state machine, the errors, the
//! arrays sized by the structural parameter, and the state serialised and restored.

mod fmu_support;
use dynfts::fmi::export::Model;
use dynfts::fmu::ForceSensorFmu;
use dynfts::logger::import::fmi3::Functions3;
use fmu_support::*;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::sync::OnceLock;

const TAU: f64 = 0.0005;
const TIME: u32 = 0;
const GAUGES: u32 = 24;
const LOADS: u32 = 25;
const GAUGE_POSITION: u32 = 5;

/// What the FMU logged: `status|category|message` lines.
#[derive(Default)]
struct Log3(Vec<String>);

unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: env is the test's Log3; the strings live for the call.
    let log = unsafe { &mut *(env as *mut Log3) };
    let text = |p: *const c_char| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
    log.0
        .push(format!("{status}|{}|{}", text(category), text(message)));
}

fn lib() -> &'static Functions3 {
    static LIB: OnceLock<usize> = OnceLock::new();
    static F: OnceLock<Functions3> = OnceLock::new();
    F.get_or_init(|| {
        let so = packaged3("DynamicForceSensor");
        let handle = *LIB.get_or_init(|| open(&so) as usize);
        unsafe { Functions3::resolve(handle as *mut c_void, &so) }.unwrap_or_else(|m| panic!("{m}"))
    })
}

struct Instance3 {
    c: *mut c_void,
    log: Box<Log3>,
}

impl Instance3 {
    fn new(token: &str, event_mode: bool) -> Result<Instance3, String> {
        let mut log = Box::<Log3>::default();
        let name = CString::new("fmi3").unwrap();
        let token = CString::new(token).unwrap();
        let c = unsafe {
            (lib().fmi3InstantiateCoSimulation)(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                0,
                0,
                event_mode as u8,
                0,
                std::ptr::null(),
                0,
                &mut *log as *mut Log3 as *mut c_void,
                Some(log_message),
                std::ptr::null(),
            )
        };
        if c.is_null() {
            Err(log.0.join("\n"))
        } else {
            Ok(Instance3 { c, log })
        }
    }
    fn text(&self) -> String {
        self.log.0.join("\n")
    }
    fn set_f64(&mut self, vrs: &[u32], v: &[f64]) -> Status {
        unsafe { (lib().fmi3SetFloat64)(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr(), v.len()) }
    }
    fn get_f64(&mut self, vrs: &[u32], n: usize) -> (Status, Vec<f64>) {
        let mut out = vec![f64::NAN; n];
        let s =
            unsafe { (lib().fmi3GetFloat64)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), n) };
        (s, out)
    }
    fn set_i32(&mut self, vr: u32, v: i32) -> Status {
        unsafe { (lib().fmi3SetInt32)(self.c, &vr, 1, &v, 1) }
    }
    fn set_u64(&mut self, vr: u32, v: u64) -> Status {
        unsafe { (lib().fmi3SetUInt64)(self.c, &vr, 1, &v, 1) }
    }
    fn enter(&mut self, t0: f64) -> Status {
        unsafe { (lib().fmi3EnterInitializationMode)(self.c, 0, 0.0, t0, 0, 0.0) }
    }
    fn exit(&mut self) -> Status {
        unsafe { (lib().fmi3ExitInitializationMode)(self.c) }
    }
    fn step(&mut self, t: f64, h: f64) -> (Status, f64) {
        let (mut a, mut b, mut e) = (9u8, 9u8, 9u8);
        let mut last = f64::NAN;
        let s = unsafe { (lib().fmi3DoStep)(self.c, t, h, 1, &mut a, &mut b, &mut e, &mut last) };
        if s == OK {
            assert_eq!(
                (a, b, e),
                (0, 0, 0),
                "no event, no termination, no early return"
            );
        }
        (s, last)
    }
    /// Sets the strain, steps, returns force.
    fn sample(&mut self, t: f64, y: f64) -> f64 {
        assert_eq!(self.set_f64(&[vr::STRAIN], &[y]), OK);
        let (s, last) = self.step(t, TAU);
        assert_eq!(s, OK, "{}", self.text());
        assert!((last - (t + TAU)).abs() < 1e-15);
        self.get_f64(&[vr::FORCE], 1).1[0]
    }
}

impl Drop for Instance3 {
    fn drop(&mut self) {
        unsafe { (lib().fmi3FreeInstance)(self.c) };
    }
}

#[test]
fn all_75_functions_resolve_and_identify_fmi_3() {
    assert_eq!(Functions3::SYMBOLS.len(), 75);
    assert_eq!(cstr(unsafe { (lib().fmi3GetVersion)() }), "3.0");
}

#[test]
fn the_fmi3_step_reproduces_the_library_inverter_sample_by_sample() {
    let strain = strain_record(400, TAU);
    let p = dynfts::beam::steel();
    let m = dynfts::model::ModalModel::new(&p.beam, 0.1, p.strain_per_curvature, 3).unwrap();
    let mut inv = dynfts::estimate::theta::Inverter::new(&m, TAU, 0.5).unwrap();
    inv.set_vectorised(false);
    let reference = inv.invert(&strain);
    let mut inst = Instance3::new(ForceSensorFmu::GUID, false).unwrap();
    assert_eq!(inst.set_i32(vr::ESTIMATOR, 0), OK);
    assert_eq!(inst.enter(0.0), OK);
    assert_eq!(inst.set_f64(&[vr::STRAIN], &[strain[0]]), OK);
    assert_eq!(inst.exit(), OK, "{}", inst.text());
    let mut got = vec![inst.get_f64(&[vr::FORCE], 1).1[0]];
    for (j, y) in strain.iter().enumerate() {
        let f = inst.sample(j as f64 * TAU, *y);
        if j > 0 {
            got.push(f);
        }
    }
    assert_eq!(got, reference, "bit-identical to the in-process inverter");
}

#[test]
fn a_wrong_token_event_mode_or_another_interface_returns_null_with_a_reason() {
    let e = Instance3::new("{wrong}", false).err().unwrap();
    assert!(
        e.contains("instantiationToken") && e.contains("{wrong}"),
        "{e}"
    );
    let e = Instance3::new(ForceSensorFmu::GUID, true).err().unwrap();
    assert!(
        e.contains("eventModeUsed") && e.contains("hasEventMode"),
        "{e}"
    );
    let mut log = Box::<Log3>::default();
    let env = &mut *log as *mut Log3 as *mut c_void;
    let token = CString::new(ForceSensorFmu::GUID).unwrap();
    let c = unsafe {
        (lib().fmi3InstantiateModelExchange)(
            c"me".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            0,
            0,
            env,
            Some(log_message),
        )
    };
    assert!(c.is_null());
    assert!(
        log.0.join("\n").contains("Co-Simulation only"),
        "{:?}",
        log.0
    );
}

#[test]
fn calls_in_the_wrong_state_return_error_and_name_the_fmi3_state() {
    let mut inst = Instance3::new(ForceSensorFmu::GUID, false).unwrap();
    assert_eq!(inst.step(0.0, TAU).0, ERROR);
    assert!(
        inst.text()
            .contains("fmi3DoStep: not allowed in state Instantiated"),
        "{}",
        inst.text()
    );
    // After an error: getters, reset and free remain; a step is refused naming the state.
    assert_eq!(inst.get_f64(&[TIME], 1).0, OK);
    assert_eq!(inst.step(0.0, TAU).0, ERROR);
    assert!(
        inst.text().contains("Terminated (after an error)"),
        "{}",
        inst.text()
    );
    assert_eq!(unsafe { (lib().fmi3Reset)(inst.c) }, OK);
    assert_eq!(inst.enter(0.25), OK);
    assert_eq!(inst.get_f64(&[TIME], 1).1, [0.25]);
    assert_eq!(inst.exit(), OK, "{}", inst.text());
    // Event Mode and Model Exchange functions are refused with the reason.
    assert_eq!(unsafe { (lib().fmi3EnterEventMode)(inst.c) }, ERROR);
    assert!(inst.text().contains("hasEventMode"), "{}", inst.text());
    let mut n = 0usize;
    assert_eq!(
        unsafe { (lib().fmi3GetNumberOfContinuousStates)(inst.c, &mut n) },
        ERROR
    );
    assert!(
        inst.text().contains("Co-Simulation only"),
        "{}",
        inst.text()
    );
}

#[test]
fn the_gauges_arrays_follow_the_structural_parameter() {
    let mut inst = Instance3::new(ForceSensorFmu::GUID, false).unwrap();
    assert_eq!(inst.get_f64(&[GAUGE_POSITION], 1), (OK, vec![0.1]));
    // Configuration Mode: only there (or in Instantiated) is gauges set.
    assert_eq!(unsafe { (lib().fmi3EnterConfigurationMode)(inst.c) }, OK);
    assert_eq!(inst.set_u64(GAUGES, 2), OK, "{}", inst.text());
    assert_eq!(unsafe { (lib().fmi3ExitConfigurationMode)(inst.c) }, OK);
    assert_eq!(inst.get_f64(&[GAUGE_POSITION], 2), (OK, vec![0.1, 0.15]));
    // A count that is not the arrays' is refused, naming nValues.
    assert_eq!(inst.get_f64(&[GAUGE_POSITION], 1).0, ERROR);
    assert!(inst.text().contains("nValues = 1"), "{}", inst.text());
    assert_eq!(unsafe { (lib().fmi3Reset)(inst.c) }, OK);
    // Out of Int32's range: refused at once; out of 1..4: at initialisation, as in FMI 2.0.
    assert_eq!(inst.set_u64(GAUGES, 1 << 40), ERROR);
    assert!(
        inst.text()
            .contains("gauges = 1099511627776 is out of range"),
        "{}",
        inst.text()
    );
    assert_eq!(unsafe { (lib().fmi3Reset)(inst.c) }, OK);
    assert_eq!(inst.set_u64(GAUGES, 9), OK);
    assert_eq!(inst.enter(0.0), OK);
    assert_eq!(inst.exit(), ERROR);
    assert!(inst.text().contains("gauges = 9"), "{}", inst.text());
    assert_eq!(unsafe { (lib().fmi3Reset)(inst.c) }, OK);
    assert_eq!(inst.set_u64(GAUGES, 2), OK);
    assert_eq!(inst.set_i32(LOADS, 2), OK);
    assert_eq!(inst.set_f64(&[GAUGE_POSITION], &[0.03, 0.15]), OK);
    assert_eq!(inst.enter(0.0), OK);
    assert_eq!(inst.set_f64(&[vr::STRAIN], &[0.0, 0.0]), OK);
    assert_eq!(inst.exit(), OK, "{}", inst.text());
    // A structural parameter is fixed once the instance is initialised.
    assert_eq!(inst.set_u64(GAUGES, 1), ERROR);
    assert!(
        inst.text().contains("structural parameters are set"),
        "{}",
        inst.text()
    );
    // An Int8 nobody declared.
    let (vr8, mut v8) = (11u32, 0i8);
    assert_eq!(
        unsafe { (lib().fmi3GetInt8)(inst.c, &vr8, 1, &mut v8, 1) },
        ERROR
    );
    assert!(
        inst.text().contains("unknown Int8 value reference 11"),
        "{}",
        inst.text()
    );
}

#[test]
fn a_serialized_state_restores_the_run_and_garbage_is_refused() {
    let strain = strain_record(300, TAU);
    let mut inst = Instance3::new(ForceSensorFmu::GUID, false).unwrap();
    assert_eq!(inst.enter(0.0), OK);
    assert_eq!(inst.exit(), OK);
    for (j, e) in strain[..100].iter().enumerate() {
        inst.sample(j as f64 * TAU, *e);
    }
    let mut state: *mut c_void = std::ptr::null_mut();
    assert_eq!(unsafe { (lib().fmi3GetFMUState)(inst.c, &mut state) }, OK);
    let mut size = 0usize;
    assert_eq!(
        unsafe { (lib().fmi3SerializedFMUStateSize)(inst.c, state, &mut size) },
        OK
    );
    let mut bytes = vec![0u8; size];
    assert_eq!(
        unsafe { (lib().fmi3SerializeFMUState)(inst.c, state, bytes.as_mut_ptr(), size) },
        OK
    );
    assert_eq!(unsafe { (lib().fmi3FreeFMUState)(inst.c, &mut state) }, OK);
    assert!(state.is_null());
    let first: Vec<f64> = (100..300)
        .map(|j| inst.sample(j as f64 * TAU, strain[j]))
        .collect();
    let mut restored: *mut c_void = std::ptr::null_mut();
    assert_eq!(
        unsafe { (lib().fmi3DeserializeFMUState)(inst.c, bytes.as_ptr(), size, &mut restored) },
        OK
    );
    assert_eq!(unsafe { (lib().fmi3SetFMUState)(inst.c, restored) }, OK);
    assert_eq!(inst.get_f64(&[TIME], 1).1, [100.0 * TAU]);
    let again: Vec<f64> = (100..300)
        .map(|j| inst.sample(j as f64 * TAU, strain[j]))
        .collect();
    assert_eq!(first, again);
    assert_eq!(
        unsafe { (lib().fmi3FreeFMUState)(inst.c, &mut restored) },
        OK
    );
    bytes[0] ^= 0xff;
    let mut bad: *mut c_void = std::ptr::null_mut();
    assert_eq!(
        unsafe { (lib().fmi3DeserializeFMUState)(inst.c, bytes.as_ptr(), size, &mut bad) },
        ERROR
    );
    assert!(bad.is_null());
    assert!(
        inst.text().contains("fmi3DeserializeFMUState"),
        "{}",
        inst.text()
    );
}
