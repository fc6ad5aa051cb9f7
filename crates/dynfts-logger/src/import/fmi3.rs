//! The FMI 3.0 functions a master resolves from a binary: all 75, each with the
//! signature of fmi3FunctionTypes.h. fmi3Boolean is C's `bool`, taken as a byte so that
//! a foreign FMU's value is never an invalid Rust `bool`.

use std::ffi::{CString, c_char, c_int, c_void};
use std::path::Path;

/// fmi3Instance.
pub type Instance3 = *mut c_void;
/// fmi3Boolean, as a byte.
pub type Bool3 = u8;
/// fmi3LogMessageCallback.
pub type LogMessage3 = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);
type Vr = *const u32;
type Ptr = *const c_void;

functions! {
    Functions3,
    "FMI 3.0",
    fmi3GetVersion: unsafe extern "C" fn() -> *const c_char,
    fmi3SetDebugLogging: unsafe extern "C" fn(Instance3, Bool3, usize, *const *const c_char) -> c_int,
    fmi3InstantiateModelExchange: unsafe extern "C" fn(*const c_char, *const c_char, *const c_char, Bool3, Bool3, *mut c_void, Option<LogMessage3>) -> Instance3,
    fmi3InstantiateCoSimulation: unsafe extern "C" fn(*const c_char, *const c_char, *const c_char, Bool3, Bool3, Bool3, Bool3, Vr, usize, *mut c_void, Option<LogMessage3>, Ptr) -> Instance3,
    fmi3InstantiateScheduledExecution: unsafe extern "C" fn(*const c_char, *const c_char, *const c_char, Bool3, Bool3, *mut c_void, Option<LogMessage3>, Ptr, Ptr, Ptr) -> Instance3,
    fmi3FreeInstance: unsafe extern "C" fn(Instance3),
    fmi3EnterInitializationMode: unsafe extern "C" fn(Instance3, Bool3, f64, f64, Bool3, f64) -> c_int,
    fmi3ExitInitializationMode: unsafe extern "C" fn(Instance3) -> c_int,
    fmi3EnterEventMode: unsafe extern "C" fn(Instance3) -> c_int,
    fmi3Terminate: unsafe extern "C" fn(Instance3) -> c_int,
    fmi3Reset: unsafe extern "C" fn(Instance3) -> c_int,
    fmi3GetFloat32: unsafe extern "C" fn(Instance3, Vr, usize, *mut f32, usize) -> c_int,
    fmi3GetFloat64: unsafe extern "C" fn(Instance3, Vr, usize, *mut f64, usize) -> c_int,
    fmi3GetInt8: unsafe extern "C" fn(Instance3, Vr, usize, *mut i8, usize) -> c_int,
    fmi3GetUInt8: unsafe extern "C" fn(Instance3, Vr, usize, *mut u8, usize) -> c_int,
    fmi3GetInt16: unsafe extern "C" fn(Instance3, Vr, usize, *mut i16, usize) -> c_int,
    fmi3GetUInt16: unsafe extern "C" fn(Instance3, Vr, usize, *mut u16, usize) -> c_int,
    fmi3GetInt32: unsafe extern "C" fn(Instance3, Vr, usize, *mut i32, usize) -> c_int,
    fmi3GetUInt32: unsafe extern "C" fn(Instance3, Vr, usize, *mut u32, usize) -> c_int,
    fmi3GetInt64: unsafe extern "C" fn(Instance3, Vr, usize, *mut i64, usize) -> c_int,
    fmi3GetUInt64: unsafe extern "C" fn(Instance3, Vr, usize, *mut u64, usize) -> c_int,
    fmi3GetBoolean: unsafe extern "C" fn(Instance3, Vr, usize, *mut Bool3, usize) -> c_int,
    fmi3GetString: unsafe extern "C" fn(Instance3, Vr, usize, *mut *const c_char, usize) -> c_int,
    fmi3GetBinary: unsafe extern "C" fn(Instance3, Vr, usize, *mut usize, *mut *const u8, usize) -> c_int,
    fmi3GetClock: unsafe extern "C" fn(Instance3, Vr, usize, *mut Bool3) -> c_int,
    fmi3SetFloat32: unsafe extern "C" fn(Instance3, Vr, usize, *const f32, usize) -> c_int,
    fmi3SetFloat64: unsafe extern "C" fn(Instance3, Vr, usize, *const f64, usize) -> c_int,
    fmi3SetInt8: unsafe extern "C" fn(Instance3, Vr, usize, *const i8, usize) -> c_int,
    fmi3SetUInt8: unsafe extern "C" fn(Instance3, Vr, usize, *const u8, usize) -> c_int,
    fmi3SetInt16: unsafe extern "C" fn(Instance3, Vr, usize, *const i16, usize) -> c_int,
    fmi3SetUInt16: unsafe extern "C" fn(Instance3, Vr, usize, *const u16, usize) -> c_int,
    fmi3SetInt32: unsafe extern "C" fn(Instance3, Vr, usize, *const i32, usize) -> c_int,
    fmi3SetUInt32: unsafe extern "C" fn(Instance3, Vr, usize, *const u32, usize) -> c_int,
    fmi3SetInt64: unsafe extern "C" fn(Instance3, Vr, usize, *const i64, usize) -> c_int,
    fmi3SetUInt64: unsafe extern "C" fn(Instance3, Vr, usize, *const u64, usize) -> c_int,
    fmi3SetBoolean: unsafe extern "C" fn(Instance3, Vr, usize, *const Bool3, usize) -> c_int,
    fmi3SetString: unsafe extern "C" fn(Instance3, Vr, usize, *const *const c_char, usize) -> c_int,
    fmi3SetBinary: unsafe extern "C" fn(Instance3, Vr, usize, *const usize, *const *const u8, usize) -> c_int,
    fmi3SetClock: unsafe extern "C" fn(Instance3, Vr, usize, *const Bool3) -> c_int,
    fmi3GetNumberOfVariableDependencies: unsafe extern "C" fn(Instance3, u32, *mut usize) -> c_int,
    fmi3GetVariableDependencies: unsafe extern "C" fn(Instance3, u32, *mut usize, *mut u32, *mut usize, *mut c_int, usize) -> c_int,
    fmi3GetFMUState: unsafe extern "C" fn(Instance3, *mut *mut c_void) -> c_int,
    fmi3SetFMUState: unsafe extern "C" fn(Instance3, *mut c_void) -> c_int,
    fmi3FreeFMUState: unsafe extern "C" fn(Instance3, *mut *mut c_void) -> c_int,
    fmi3SerializedFMUStateSize: unsafe extern "C" fn(Instance3, *mut c_void, *mut usize) -> c_int,
    fmi3SerializeFMUState: unsafe extern "C" fn(Instance3, *mut c_void, *mut u8, usize) -> c_int,
    fmi3DeserializeFMUState: unsafe extern "C" fn(Instance3, *const u8, usize, *mut *mut c_void) -> c_int,
    fmi3GetDirectionalDerivative: unsafe extern "C" fn(Instance3, Vr, usize, Vr, usize, *const f64, usize, *mut f64, usize) -> c_int,
    fmi3GetAdjointDerivative: unsafe extern "C" fn(Instance3, Vr, usize, Vr, usize, *const f64, usize, *mut f64, usize) -> c_int,
    fmi3EnterConfigurationMode: unsafe extern "C" fn(Instance3) -> c_int,
    fmi3ExitConfigurationMode: unsafe extern "C" fn(Instance3) -> c_int,
    fmi3GetIntervalDecimal: unsafe extern "C" fn(Instance3, Vr, usize, *mut f64, *mut c_int) -> c_int,
    fmi3GetIntervalFraction: unsafe extern "C" fn(Instance3, Vr, usize, *mut u64, *mut u64, *mut c_int) -> c_int,
    fmi3GetShiftDecimal: unsafe extern "C" fn(Instance3, Vr, usize, *mut f64) -> c_int,
    fmi3GetShiftFraction: unsafe extern "C" fn(Instance3, Vr, usize, *mut u64, *mut u64) -> c_int,
    fmi3SetIntervalDecimal: unsafe extern "C" fn(Instance3, Vr, usize, *const f64) -> c_int,
    fmi3SetIntervalFraction: unsafe extern "C" fn(Instance3, Vr, usize, *const u64, *const u64) -> c_int,
    fmi3SetShiftDecimal: unsafe extern "C" fn(Instance3, Vr, usize, *const f64) -> c_int,
    fmi3SetShiftFraction: unsafe extern "C" fn(Instance3, Vr, usize, *const u64, *const u64) -> c_int,
    fmi3EvaluateDiscreteStates: unsafe extern "C" fn(Instance3) -> c_int,
    fmi3UpdateDiscreteStates: unsafe extern "C" fn(Instance3, *mut Bool3, *mut Bool3, *mut Bool3, *mut Bool3, *mut Bool3, *mut f64) -> c_int,
    fmi3EnterContinuousTimeMode: unsafe extern "C" fn(Instance3) -> c_int,
    fmi3CompletedIntegratorStep: unsafe extern "C" fn(Instance3, Bool3, *mut Bool3, *mut Bool3) -> c_int,
    fmi3SetTime: unsafe extern "C" fn(Instance3, f64) -> c_int,
    fmi3SetContinuousStates: unsafe extern "C" fn(Instance3, *const f64, usize) -> c_int,
    fmi3GetContinuousStateDerivatives: unsafe extern "C" fn(Instance3, *mut f64, usize) -> c_int,
    fmi3GetEventIndicators: unsafe extern "C" fn(Instance3, *mut f64, usize) -> c_int,
    fmi3GetContinuousStates: unsafe extern "C" fn(Instance3, *mut f64, usize) -> c_int,
    fmi3GetNominalsOfContinuousStates: unsafe extern "C" fn(Instance3, *mut f64, usize) -> c_int,
    fmi3GetNumberOfEventIndicators: unsafe extern "C" fn(Instance3, *mut usize) -> c_int,
    fmi3GetNumberOfContinuousStates: unsafe extern "C" fn(Instance3, *mut usize) -> c_int,
    fmi3EnterStepMode: unsafe extern "C" fn(Instance3) -> c_int,
    fmi3GetOutputDerivatives: unsafe extern "C" fn(Instance3, Vr, usize, *const c_int, *mut f64, usize) -> c_int,
    fmi3DoStep: unsafe extern "C" fn(Instance3, f64, f64, Bool3, *mut Bool3, *mut Bool3, *mut Bool3, *mut f64) -> c_int,
    fmi3ActivateModelPartition: unsafe extern "C" fn(Instance3, u32, f64) -> c_int,
}

use super::description::ScalarVariable;
use super::scalar3::{Scalar3, Type3};
use super::{LogMessage, text};
use dynfts_fmi::types::Status;
use std::cell::RefCell;

const OK: c_int = Status::Ok as c_int;
const ERROR: c_int = Status::Error as c_int;

/// What an FMI 3.0 instance keeps beside its handle: the experiment that
/// fmi3EnterInitializationMode takes, the end the FMU asked for, the log sink and one
/// variable's raw values (reused, so a step's reads allocate nothing).
pub(super) struct State3 {
    /// The experiment's start \[s\] and stop, if any \[s\].
    pub start: f64,
    pub stop: Option<f64>,
    /// The last fmi3DoStep set terminateSimulation.
    pub terminated: bool,
    /// Its lastSuccessfulTime \[s\].
    pub last_time: Option<f64>,
    scratch: Vec<u64>,
    pub env: Box<Env3>,
}

/// The instanceEnvironment handed to the FMU: FMI 3.0's logger gets no instance name.
pub(super) struct Env3 {
    name: String,
    log: *const RefCell<Vec<LogMessage>>,
}

impl State3 {
    pub fn new(name: &str, log: &RefCell<Vec<LogMessage>>) -> State3 {
        State3 {
            start: 0.0,
            stop: None,
            terminated: false,
            last_time: None,
            scratch: Vec::new(),
            env: Box::new(Env3 {
                name: name.to_string(),
                log,
            }),
        }
    }
}

/// fmi3LogMessageCallback: the message arrives formatted.
pub(super) unsafe extern "C" fn log_message(
    env: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        if env.is_null() {
            return;
        }
        // SAFETY: env is the instance's Env3, alive while the instance is.
        let env = unsafe { &*(env as *const Env3) };
        // SAFETY: the log outlives the instance (dropped after fmi3FreeInstance).
        if let Ok(mut v) = unsafe { &*env.log }.try_borrow_mut() {
            v.push(LogMessage {
                instance: env.name.clone(),
                status,
                category: text(category),
                message: text(message),
            });
        }
    });
}

fn scalar(vars: &[ScalarVariable], handle: u32) -> Option<Scalar3> {
    vars.get(handle as usize).and_then(|v| v.fmi3)
}

/// The handles `i..j` that name elements of the same variable as `handles[i]`.
fn run_of(vars: &[ScalarVariable], handles: &[u32], i: usize, s: Scalar3) -> usize {
    let mut j = i + 1;
    while j < handles.len() && scalar(vars, handles[j]).is_some_and(|t| t.vr == s.vr) {
        j += 1;
    }
    j
}

macro_rules! by_type {
    ($ty:expr, $num:ident => $body:expr, bool => $bool:expr, other => $other:expr) => {
        match $ty {
            Type3::Float32 => {
                type $num = f32;
                $body
            }
            Type3::Float64 => {
                type $num = f64;
                $body
            }
            Type3::Int8 => {
                type $num = i8;
                $body
            }
            Type3::UInt8 => {
                type $num = u8;
                $body
            }
            Type3::Int16 => {
                type $num = i16;
                $body
            }
            Type3::UInt16 => {
                type $num = u16;
                $body
            }
            Type3::Int32 => {
                type $num = i32;
                $body
            }
            Type3::UInt32 => {
                type $num = u32;
                $body
            }
            Type3::Int64 | Type3::Enumeration => {
                type $num = i64;
                $body
            }
            Type3::UInt64 => {
                type $num = u64;
                $body
            }
            Type3::Boolean => $bool,
            Type3::String | Type3::Binary => $other,
        }
    };
}

/// Calls, of the functions named (Float32, Float64, Int8 ... UInt64, Boolean, all Get or
/// all Set), the one of `$s`'s type on its whole variable at `$p`; the raw status.
macro_rules! typed_call {
    ($f:ident, $c:expr, $s:expr, $p:expr, $float32:ident, $float64:ident, $int8:ident,
     $uint8:ident, $int16:ident, $uint16:ident, $int32:ident, $uint32:ident, $int64:ident,
     $uint64:ident, $boolean:ident) => {
        match $s.ty {
            Type3::Float32 => ($f.$float32)($c, &$s.vr, 1, $p.cast(), $s.len),
            Type3::Float64 => ($f.$float64)($c, &$s.vr, 1, $p.cast(), $s.len),
            Type3::Int8 => ($f.$int8)($c, &$s.vr, 1, $p.cast(), $s.len),
            Type3::UInt8 => ($f.$uint8)($c, &$s.vr, 1, $p.cast(), $s.len),
            Type3::Int16 => ($f.$int16)($c, &$s.vr, 1, $p.cast(), $s.len),
            Type3::UInt16 => ($f.$uint16)($c, &$s.vr, 1, $p.cast(), $s.len),
            Type3::Int32 => ($f.$int32)($c, &$s.vr, 1, $p.cast(), $s.len),
            Type3::UInt32 => ($f.$uint32)($c, &$s.vr, 1, $p.cast(), $s.len),
            Type3::Int64 | Type3::Enumeration => ($f.$int64)($c, &$s.vr, 1, $p.cast(), $s.len),
            Type3::UInt64 => ($f.$uint64)($c, &$s.vr, 1, $p.cast(), $s.len),
            Type3::Boolean => ($f.$boolean)($c, &$s.vr, 1, $p.cast(), $s.len),
            Type3::String | Type3::Binary => ERROR,
        }
    };
}

/// Reads the whole variable of `s` into `scratch`; the raw status.
fn read(f: &Functions3, c: Instance3, s: Scalar3, scratch: &mut Vec<u64>) -> c_int {
    if scratch.len() < s.len {
        scratch.resize(s.len, 0);
    }
    let p = scratch.as_mut_ptr();
    // SAFETY: scratch holds s.len 8-byte words, room for s.len values of any type.
    unsafe {
        typed_call!(
            f,
            c,
            s,
            p,
            fmi3GetFloat32,
            fmi3GetFloat64,
            fmi3GetInt8,
            fmi3GetUInt8,
            fmi3GetInt16,
            fmi3GetUInt16,
            fmi3GetInt32,
            fmi3GetUInt32,
            fmi3GetInt64,
            fmi3GetUInt64,
            fmi3GetBoolean
        )
    }
}

/// Writes the whole variable of `s` from `scratch`; the raw status.
fn write(f: &Functions3, c: Instance3, s: Scalar3, scratch: &[u64]) -> c_int {
    let p = scratch.as_ptr();
    // SAFETY: scratch holds s.len values of the variable's type.
    unsafe {
        typed_call!(
            f,
            c,
            s,
            p,
            fmi3SetFloat32,
            fmi3SetFloat64,
            fmi3SetInt8,
            fmi3SetUInt8,
            fmi3SetInt16,
            fmi3SetUInt16,
            fmi3SetInt32,
            fmi3SetUInt32,
            fmi3SetInt64,
            fmi3SetUInt64,
            fmi3SetBoolean
        )
    }
}

#[allow(clippy::unnecessary_cast)] // f64 to f64 among the types
/// Element `i` of `scratch`, of type `ty`, as f64 (Booleans 0 or 1). Integers beyond 2^53
/// round to the nearest double.
fn value_at(ty: Type3, scratch: &[u64], i: usize) -> f64 {
    let p = scratch.as_ptr();
    // SAFETY: i is within the values read.
    by_type!(ty, T => unsafe { *p.cast::<T>().add(i) } as f64,
        bool => (unsafe { *p.cast::<u8>().add(i) } != 0) as u8 as f64,
        other => f64::NAN)
}

/// Stores `x` as element `i` of type `ty`, rounding to the type and saturating at its
/// range (as Rust's `as` does), so a type's extremes written as doubles arrive exactly.
fn store_at(ty: Type3, scratch: &mut [u64], i: usize, x: f64) {
    let p = scratch.as_mut_ptr();
    let x = if matches!(ty, Type3::Float32 | Type3::Float64) {
        x
    } else {
        x.round_ties_even()
    };
    // SAFETY: i is within the variable's values.
    by_type!(ty, T => unsafe { *p.cast::<T>().add(i) = x as T },
        bool => unsafe { *p.cast::<u8>().add(i) = (x != 0.0) as u8 },
        other => {})
}

/// The handles' values as f64, any numeric type; one read per variable.
pub(super) fn get(
    f: &Functions3,
    c: Instance3,
    vars: &[ScalarVariable],
    st: &mut State3,
    handles: &[u32],
    out: &mut [f64],
) -> c_int {
    let n = handles.len().min(out.len());
    let (mut i, mut worst) = (0, OK);
    while i < n {
        let Some(s) = scalar(vars, handles[i]) else {
            return ERROR;
        };
        let status = read(f, c, s, &mut st.scratch);
        if super::failed(status) {
            return status;
        }
        worst = worst.max(status);
        let j = run_of(vars, &handles[..n], i, s);
        for k in i..j {
            let e = scalar(vars, handles[k]).expect("in the run");
            out[k] = value_at(s.ty, &st.scratch, e.index);
        }
        i = j;
    }
    worst
}

/// Sets the handles from f64 values, any numeric type; an array's other elements keep
/// their values (read first unless every element is set).
pub(super) fn set(
    f: &Functions3,
    c: Instance3,
    vars: &[ScalarVariable],
    st: &mut State3,
    handles: &[u32],
    values: &[f64],
) -> c_int {
    let n = handles.len().min(values.len());
    let (mut i, mut worst) = (0, OK);
    while i < n {
        let Some(s) = scalar(vars, handles[i]) else {
            return ERROR;
        };
        let j = run_of(vars, &handles[..n], i, s);
        if s.len > 1 && j - i < s.len {
            let status = read(f, c, s, &mut st.scratch);
            if super::failed(status) {
                return status;
            }
        } else if st.scratch.len() < s.len {
            st.scratch.resize(s.len, 0);
        }
        for k in i..j {
            let e = scalar(vars, handles[k]).expect("in the run");
            store_at(s.ty, &mut st.scratch, e.index, values[k]);
        }
        let status = write(f, c, s, &st.scratch);
        if super::failed(status) {
            return status;
        }
        worst = worst.max(status);
        i = j;
    }
    worst
}

/// The bytes shown in full in a logged Binary value.
const BINARY_SHOWN: usize = 32;

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// A String's text, or a Binary's length and (the start of) its bytes in hex.
pub(super) fn get_text(f: &Functions3, c: Instance3, s: Scalar3) -> Result<String, String> {
    match s.ty {
        Type3::String => {
            let mut p: Vec<*const c_char> = vec![std::ptr::null(); s.len];
            // SAFETY: room for s.len pointers.
            let status = unsafe { (f.fmi3GetString)(c, &s.vr, 1, p.as_mut_ptr(), s.len) };
            super::check("fmi3GetString", status)?;
            Ok(text(p[s.index]))
        }
        Type3::Binary => {
            let mut sizes = vec![0usize; s.len];
            let mut p: Vec<*const u8> = vec![std::ptr::null(); s.len];
            // SAFETY: room for s.len sizes and pointers.
            let status = unsafe {
                (f.fmi3GetBinary)(c, &s.vr, 1, sizes.as_mut_ptr(), p.as_mut_ptr(), s.len)
            };
            super::check("fmi3GetBinary", status)?;
            let (n, p) = (sizes[s.index], p[s.index]);
            let bytes = if p.is_null() || n == 0 {
                &[][..]
            } else {
                // SAFETY: the FMU hands n bytes at p, valid until its next call.
                unsafe { std::slice::from_raw_parts(p, n.min(BINARY_SHOWN)) }
            };
            Ok(if n > BINARY_SHOWN {
                format!("{n} bytes: {}...", hex(bytes))
            } else {
                format!("{n} bytes: {}", hex(bytes))
            })
        }
        _ => Err(format!("a {} is not text", s.ty.as_str())),
    }
}

/// Sets a String, or a Binary from its bytes in hex; the raw status.
pub(super) fn set_text(f: &Functions3, c: Instance3, s: Scalar3, value: &CString) -> c_int {
    if s.len != 1 {
        return ERROR;
    }
    match s.ty {
        Type3::String => {
            let p = value.as_ptr();
            // SAFETY: one pointer to a NUL-terminated string.
            unsafe { (f.fmi3SetString)(c, &s.vr, 1, &p, 1) }
        }
        Type3::Binary => match binary(value.to_str().unwrap_or("")) {
            Some(bytes) => {
                let (n, p) = (bytes.len(), bytes.as_ptr());
                // SAFETY: one value of n bytes.
                unsafe { (f.fmi3SetBinary)(c, &s.vr, 1, &n, &p, 1) }
            }
            None => ERROR,
        },
        _ => ERROR,
    }
}

/// Bytes written in hex (an even number of hex digits), as a Binary's start value is.
pub fn binary(text: &str) -> Option<Vec<u8>> {
    let t = text.trim();
    if !t.len().is_multiple_of(2) || !t.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    (0..t.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&t[i..i + 2], 16).ok())
        .collect()
}
