//! Property test of the FMI layer: random call sequences against an independent oracle of
//! the FMI 2.0 Co-Simulation state table (written here from the standard, not from the
//! implementation). Runs on the rlib's exported functions, in process.

mod common;

use dynfts::fmi::types::Status;
use dynfts::fmu::exports::*;
use proptest::prelude::*;
use std::ffi::c_void;

use dynfts::fmu::GUID;
const TAU: f64 = 0.0005;
const LENGTH: u32 = 1;
const ALPHA: u32 = 8;
const STRAIN: u32 = 9;
const FORCE: u32 = 10;

#[derive(Clone, Debug)]
enum Op {
    /// Enter then Exit initialisation: reaches stepping often enough to test it.
    Start,
    Setup(f64),
    Enter,
    Exit,
    SetStrain(f64),
    SetAlpha(f64),
    SetLength(f64),
    GetForce,
    GetUnknown,
    Step(u8),
    Terminate,
    Reset,
    Save,
    Restore,
    SerializeRoundTrip,
    Debug(bool),
    Unsupported(u8),
    TerminatedStatus,
}

fn op() -> impl Strategy<Value = Op> {
    let value = prop::sample::select(vec![
        0.0,
        1e-5,
        -2e-4,
        f64::NAN,
        f64::INFINITY,
        1e12,
        5e-324,
    ]);
    prop_oneof![
        3 => Just(Op::Start),
        4 => (0u8..2).prop_map(Op::Step),
        1 => prop::sample::select(vec![0.0, 1.5, f64::NAN]).prop_map(Op::Setup),
        1 => Just(Op::Enter),
        1 => Just(Op::Exit),
        1 => value.prop_map(Op::SetStrain),
        1 => prop::sample::select(vec![0.5, 2.0, 0.3, f64::NAN]).prop_map(Op::SetAlpha),
        1 => prop::sample::select(vec![0.2, -1.0, f64::NAN]).prop_map(Op::SetLength),
        1 => Just(Op::GetForce),
        1 => Just(Op::GetUnknown),
        1 => (0u8..4).prop_map(Op::Step),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        1 => Just(Op::Save),
        1 => Just(Op::Restore),
        1 => Just(Op::SerializeRoundTrip),
        1 => any::<bool>().prop_map(Op::Debug),
        1 => (0u8..4).prop_map(Op::Unsupported),
        1 => Just(Op::TerminatedStatus),
    ]
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum S {
    Instantiated,
    Init,
    Step,
    Terminated,
    Error,
}

/// What the standard says the instance is and holds.
#[derive(Clone, Debug)]
struct Oracle {
    state: S,
    start: f64,
    time: f64,
    length_ok: bool,
    alpha_ok: bool,
    strain: f64,
}

impl Oracle {
    fn fresh() -> Oracle {
        Oracle {
            state: S::Instantiated,
            start: 0.0,
            time: 0.0,
            length_ok: true,
            alpha_ok: true,
            strain: 0.0,
        }
    }
    fn error(&mut self) -> Status {
        self.state = S::Error;
        Status::Error
    }
    fn getters_allowed(&self) -> bool {
        matches!(self.state, S::Init | S::Step | S::Terminated | S::Error)
    }
    fn setters_allowed(&self) -> bool {
        matches!(self.state, S::Instantiated | S::Init | S::Step)
    }
}

/// Applies `op` to the instance and to the oracle; returns (actual, expected).
unsafe fn apply(
    c: *mut c_void,
    o: &mut Oracle,
    saved: &mut Option<(*mut c_void, Oracle)>,
    op: &Op,
) -> (Status, Status) {
    unsafe {
        match op {
            Op::Start => {
                let (a, b) = apply(c, o, saved, &Op::Enter);
                if a != b {
                    return (a, b);
                }
                apply(c, o, saved, &Op::Exit)
            }
            Op::Setup(t) => {
                let got = fmi2SetupExperiment(c, 0, 0.0, *t, 0, 0.0);
                let want = if o.state == S::Instantiated && t.is_finite() {
                    o.start = *t;
                    o.time = *t;
                    Status::Ok
                } else {
                    o.error()
                };
                (got, want)
            }
            Op::Enter => {
                let got = fmi2EnterInitializationMode(c);
                let want = if o.state == S::Instantiated {
                    o.state = S::Init;
                    Status::Ok
                } else {
                    o.error()
                };
                (got, want)
            }
            Op::Exit => {
                let got = fmi2ExitInitializationMode(c);
                let want =
                    if o.state == S::Init && o.length_ok && o.alpha_ok && o.strain.is_finite() {
                        o.state = S::Step;
                        o.time = o.start;
                        Status::Ok
                    } else {
                        o.error()
                    };
                (got, want)
            }
            Op::SetStrain(v) => {
                let got = fmi2SetReal(c, &STRAIN, 1, v);
                let want = if o.setters_allowed() {
                    o.strain = *v;
                    Status::Ok
                } else {
                    o.error()
                };
                (got, want)
            }
            Op::SetAlpha(v) => {
                let got = fmi2SetReal(c, &ALPHA, 1, v);
                let valid = v.is_finite() && *v >= 0.5;
                let want = match o.state {
                    S::Instantiated | S::Init => {
                        o.alpha_ok = valid;
                        Status::Ok
                    }
                    S::Step if valid => Status::Ok,
                    _ => o.error(),
                };
                (got, want)
            }
            Op::SetLength(v) => {
                let got = fmi2SetReal(c, &LENGTH, 1, v);
                let want = match o.state {
                    S::Instantiated | S::Init => {
                        o.length_ok = v.is_finite() && *v > 0.1; // h = 0.1 m must stay inside
                        Status::Ok
                    }
                    _ => o.error(),
                };
                (got, want)
            }
            Op::GetForce => {
                let mut f = 0.0;
                let got = fmi2GetReal(c, &FORCE, 1, &mut f);
                let want = if o.getters_allowed() {
                    Status::Ok
                } else {
                    o.error()
                };
                if got == Status::Ok {
                    assert!(f.is_finite(), "force is {f}");
                }
                (got, want)
            }
            Op::GetUnknown => {
                let mut f = 0.0;
                (fmi2GetReal(c, &12345, 1, &mut f), o.error())
            }
            Op::Step(kind) => {
                let (t, h) = match kind {
                    0 | 1 => (o.time, TAU),
                    2 => (o.time + 1.0, TAU),
                    _ => (o.time, -TAU),
                };
                let got = fmi2DoStep(c, t, h, 1);
                let want = if o.state == S::Step && *kind <= 1 {
                    o.time += TAU;
                    if o.strain.is_finite() {
                        Status::Ok
                    } else {
                        Status::Warning
                    }
                } else {
                    o.error()
                };
                (got, want)
            }
            Op::Terminate => {
                let got = fmi2Terminate(c);
                let want = if o.state == S::Step {
                    o.state = S::Terminated;
                    Status::Ok
                } else {
                    o.error()
                };
                (got, want)
            }
            Op::Reset => {
                let got = fmi2Reset(c);
                *o = Oracle::fresh();
                (got, Status::Ok)
            }
            Op::Save => {
                let mut s: *mut c_void = std::ptr::null_mut();
                let got = fmi2GetFMUstate(c, &mut s);
                if let Some((old, _)) = saved.take() {
                    let mut old = old;
                    fmi2FreeFMUstate(c, &mut old);
                }
                *saved = Some((s, o.clone()));
                (got, Status::Ok)
            }
            Op::Restore => match saved {
                Some((s, so)) => {
                    let got = fmi2SetFMUstate(c, *s);
                    *o = so.clone();
                    (got, Status::Ok)
                }
                None => (Status::Ok, Status::Ok),
            },
            Op::SerializeRoundTrip => {
                let mut s: *mut c_void = std::ptr::null_mut();
                let mut worst = fmi2GetFMUstate(c, &mut s);
                let mut n = 0usize;
                worst = worst.max(fmi2SerializedFMUstateSize(c, s, &mut n));
                let mut bytes = vec![0i8; n];
                worst = worst.max(fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), n));
                let mut back: *mut c_void = std::ptr::null_mut();
                worst = worst.max(fmi2DeSerializeFMUstate(c, bytes.as_ptr(), n, &mut back));
                worst = worst.max(fmi2SetFMUstate(c, back));
                fmi2FreeFMUstate(c, &mut s);
                fmi2FreeFMUstate(c, &mut back);
                (worst, Status::Ok)
            }
            Op::Debug(valid) => {
                let cat = if *valid {
                    c"logEvents"
                } else {
                    c"noSuchCategory"
                };
                let got = fmi2SetDebugLogging(c, 1, 1, [cat.as_ptr()].as_ptr());
                let want = if *valid { Status::Ok } else { o.error() };
                (got, want)
            }
            Op::Unsupported(k) => {
                let got = match k {
                    0 => fmi2GetDirectionalDerivative(
                        c,
                        std::ptr::null(),
                        0,
                        std::ptr::null(),
                        0,
                        std::ptr::null(),
                        std::ptr::null_mut(),
                    ),
                    1 => fmi2SetRealInputDerivatives(
                        c,
                        std::ptr::null(),
                        0,
                        std::ptr::null(),
                        std::ptr::null(),
                    ),
                    2 => fmi2GetRealOutputDerivatives(
                        c,
                        std::ptr::null(),
                        0,
                        std::ptr::null(),
                        std::ptr::null_mut(),
                    ),
                    _ => fmi2CancelStep(c),
                };
                (got, o.error())
            }
            Op::TerminatedStatus => {
                let mut b = 7;
                let got = fmi2GetBooleanStatus(c, 3, &mut b);
                let want = match o.state {
                    S::Step | S::Terminated => {
                        assert_eq!(b, (o.state == S::Terminated) as i32);
                        Status::Ok
                    }
                    _ => o.error(),
                };
                (got, want)
            }
        }
    }
}

fn run_valid(c: *mut c_void, strain: &[f64]) -> Vec<f64> {
    unsafe {
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), Status::Ok);
        assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
        let mut out = Vec::new();
        for (j, y) in strain.iter().enumerate() {
            assert_eq!(fmi2SetReal(c, &STRAIN, 1, y), Status::Ok);
            assert_eq!(fmi2DoStep(c, j as f64 * TAU, TAU, 1), Status::Ok);
            let mut f = 0.0;
            assert_eq!(fmi2GetReal(c, &FORCE, 1, &mut f), Status::Ok);
            out.push(f);
        }
        out
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10_000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn every_status_follows_the_fmi_2_cs_state_table(
        started in prop::bool::weighted(0.8),
        tail in prop::collection::vec(op(), 1..24),
    ) {
        // Most cases start initialised, so stepping, tunables and Terminate get exercised.
        let ops: Vec<Op> = started.then_some(Op::Start).into_iter().chain(tail).collect();
        let cb = common::null_callbacks();
        unsafe {
            let c = fmi2Instantiate(c"pt".as_ptr(), 1, GUID.as_ptr(), std::ptr::null(), &cb, 0, 0);
            prop_assert!(!c.is_null());
            let mut oracle = Oracle::fresh();
            let mut saved = None;
            for (i, op) in ops.iter().enumerate() {
                let before = oracle.clone();
                let (got, want) = apply(c, &mut oracle, &mut saved, op);
                prop_assert_eq!(got, want, "op {} {:?} in {:?}", i, op, before);
            }
            if let Some((mut s, _)) = saved.take() {
                fmi2FreeFMUstate(c, &mut s);
            }
            fmi2FreeInstance(c);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_valid_run_after_reset_equals_a_fresh_instance(
        prefix in prop::collection::vec(op(), 0..16),
        strain in prop::collection::vec(-1e-4f64..1e-4, 1..200),
    ) {
        let cb = common::null_callbacks();
        unsafe {
            let fresh = fmi2Instantiate(c"a".as_ptr(), 1, GUID.as_ptr(), std::ptr::null(), &cb, 0, 0);
            let reference = run_valid(fresh, &strain);
            fmi2FreeInstance(fresh);
            let c = fmi2Instantiate(c"b".as_ptr(), 1, GUID.as_ptr(), std::ptr::null(), &cb, 0, 0);
            let mut oracle = Oracle::fresh();
            let mut saved = None;
            for op in &prefix {
                apply(c, &mut oracle, &mut saved, op);
            }
            prop_assert_eq!(fmi2Reset(c), Status::Ok);
            prop_assert_eq!(run_valid(c, &strain), reference);
            if let Some((mut s, _)) = saved.take() {
                fmi2FreeFMUstate(c, &mut s);
            }
            fmi2FreeInstance(c);
        }
    }
}

/// Found by the property test: fmi2SetupExperiment's start time is part of the saved
/// state, so save, set up at 1.5 s, restore, initialise and step from 0 s works.
#[test]
fn restoring_a_state_restores_its_start_time() {
    let cb = common::null_callbacks();
    unsafe {
        let c = fmi2Instantiate(c"r".as_ptr(), 1, GUID.as_ptr(), std::ptr::null(), &cb, 0, 0);
        let mut s: *mut c_void = std::ptr::null_mut();
        assert_eq!(fmi2GetFMUstate(c, &mut s), Status::Ok);
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 1.5, 0, 0.0), Status::Ok);
        // Through the serialised form as well as directly.
        let mut n = 0usize;
        assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut n), Status::Ok);
        let mut bytes = vec![0i8; n];
        assert_eq!(
            fmi2SerializeFMUstate(c, s, bytes.as_mut_ptr(), n),
            Status::Ok
        );
        let mut back: *mut c_void = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(c, bytes.as_ptr(), n, &mut back),
            Status::Ok
        );
        for state in [s, back] {
            assert_eq!(fmi2SetFMUstate(c, state), Status::Ok);
            assert_eq!(fmi2EnterInitializationMode(c), Status::Ok);
            assert_eq!(fmi2ExitInitializationMode(c), Status::Ok);
            assert_eq!(fmi2DoStep(c, 0.0, TAU, 1), Status::Ok);
            assert_eq!(fmi2Reset(c), Status::Ok);
        }
        fmi2FreeFMUstate(c, &mut s);
        fmi2FreeFMUstate(c, &mut back);
        fmi2FreeInstance(c);
    }
}
