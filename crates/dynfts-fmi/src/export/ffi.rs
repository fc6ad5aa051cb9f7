//! What both standards' entry points do at the C boundary, written once: find the
//! instance behind the pointer with panics turned into an error status, read C arrays
//! and strings, and keep saved FMU states. The macros `fmi2_functions!` and
//! `fmi3_functions!` call these with their own names.

use super::Model;
use super::instance::{Instance, Snapshot, state};
use crate::types::Status;
use std::ffi::{CStr, c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `f` on the instance behind `c`, with panics turned into an error status.
///
/// # Safety
/// `c` is NULL or an instance this library's instantiate function returned.
#[inline]
pub unsafe fn with_instance<M: Model>(
    c: *mut c_void,
    function: &str,
    f: impl FnOnce(&mut Instance<M>) -> Status,
) -> Status {
    if c.is_null() {
        return Status::Error;
    }
    let inst = c as *mut Instance<M>;
    // SAFETY: see the function's contract.
    match catch_unwind(AssertUnwindSafe(|| f(unsafe { &mut *inst }))) {
        Ok(s) => s,
        Err(p) => {
            let msg = format!(
                "internal error (panic: {}); the instance needs a reset",
                panic_text(&*p)
            );
            // SAFETY: as above; the closure's borrow ended with the unwind.
            let _ = catch_unwind(AssertUnwindSafe(|| unsafe { (*inst).fail(function, &msg) }));
            Status::Error
        }
    }
}

/// A slice from a C array; NULL is allowed only when `n == 0`.
///
/// # Safety
/// A non-NULL `p` points to `n` valid elements.
#[inline]
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: see the function's contract.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// A mutable slice from a C array; NULL is allowed only when `n == 0`.
///
/// # Safety
/// A non-NULL `p` points to `n` writable elements.
#[inline]
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: see the function's contract.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// An owned copy of a C string; None for NULL.
///
/// # Safety
/// A non-NULL `p` is NUL-terminated.
pub unsafe fn c_str(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        // SAFETY: see the function's contract.
        Some(unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    }
}

/// The error for a NULL array while its count is positive.
#[cold]
pub fn null_arg<M: Model>(inst: &mut Instance<M>, function: &str, what: &str) -> Status {
    inst.fail(
        function,
        &format!("{what} is NULL while its count is positive"),
    )
}

/// Get FMU state: a new saved state in `*out`, or the one there overwritten.
///
/// # Safety
/// `out` is NULL or valid; a non-NULL `*out` came from this library.
pub unsafe fn get_state<M: Model>(
    inst: &mut Instance<M>,
    function: &str,
    out: *mut *mut c_void,
) -> Status {
    if out.is_null() {
        return inst.fail(function, "FMUState pointer is NULL");
    }
    match inst.snapshot() {
        Ok(s) => {
            // SAFETY: checked non-NULL; a state already there came from this library
            // (FMI lets it be reused).
            let old = unsafe { *out };
            if old.is_null() {
                unsafe { *out = Box::into_raw(Box::new(s)) as *mut c_void };
            } else {
                unsafe { *(old as *mut Snapshot<M>) = s };
            }
            Status::Ok
        }
        Err(st) => st,
    }
}

/// Set FMU state.
///
/// # Safety
/// A non-NULL `s` came from this library.
pub unsafe fn set_state<M: Model>(
    inst: &mut Instance<M>,
    function: &str,
    s: *mut c_void,
) -> Status {
    if s.is_null() {
        return inst.fail(function, "FMUState is NULL");
    }
    // SAFETY: see the function's contract.
    inst.restore(unsafe { &*(s as *const Snapshot<M>) })
}

/// Free FMU state; `*s` becomes NULL.
///
/// # Safety
/// `s` is NULL or valid; a non-NULL `*s` came from this library.
pub unsafe fn free_state<M: Model>(
    inst: &mut Instance<M>,
    function: &str,
    s: *mut *mut c_void,
) -> Status {
    if let Err(st) = inst.check_state(function, state::ANY_BUT_FATAL) {
        return st;
    }
    if s.is_null() {
        return Status::Ok;
    }
    // SAFETY: see the function's contract.
    let p = unsafe { *s };
    if !p.is_null() {
        drop(unsafe { Box::from_raw(p as *mut Snapshot<M>) });
        unsafe { *s = std::ptr::null_mut() };
    }
    Status::Ok
}

/// Serialized FMU state size.
///
/// # Safety
/// A non-NULL `s` came from this library; `size` is NULL or valid.
pub unsafe fn state_size<M: Model>(
    inst: &mut Instance<M>,
    function: &str,
    s: *mut c_void,
    size: *mut usize,
) -> Status {
    if let Err(st) = inst.check_state(function, state::ANY_BUT_FATAL) {
        return st;
    }
    if s.is_null() || size.is_null() {
        return inst.fail(function, "FMUState or size is NULL");
    }
    // SAFETY: see the function's contract.
    unsafe { *size = Instance::serialize(&*(s as *const Snapshot<M>)).len() };
    Status::Ok
}

/// Serialize FMU state into `out` (`size` bytes).
///
/// # Safety
/// A non-NULL `s` came from this library; a non-NULL `out` holds `size` bytes.
pub unsafe fn serialize_state<M: Model>(
    inst: &mut Instance<M>,
    function: &str,
    s: *mut c_void,
    out: *mut u8,
    size: usize,
) -> Status {
    if let Err(st) = inst.check_state(function, state::ANY_BUT_FATAL) {
        return st;
    }
    if s.is_null() || out.is_null() {
        return inst.fail(function, "FMUState or serializedState is NULL");
    }
    // SAFETY: see the function's contract.
    let bytes = Instance::serialize(unsafe { &*(s as *const Snapshot<M>) });
    if size < bytes.len() {
        let msg = format!(
            "size = {size} is too small: the serialized state takes {} bytes",
            bytes.len()
        );
        return inst.fail(function, &msg);
    }
    unsafe { std::ptr::copy_nonoverlapping(bytes.as_ptr(), out, bytes.len()) };
    Status::Ok
}

/// Deserialize FMU state from `size` bytes into `*s` (new, or the one there).
///
/// # Safety
/// A non-NULL `bytes` holds `size` bytes; `s` is NULL or valid, and a non-NULL `*s`
/// came from this library.
pub unsafe fn deserialize_state<M: Model>(
    inst: &mut Instance<M>,
    function: &str,
    bytes: *const u8,
    size: usize,
    s: *mut *mut c_void,
) -> Status {
    if s.is_null() {
        return inst.fail(function, "FMUState pointer is NULL");
    }
    // SAFETY: see the function's contract.
    let Some(data) = (unsafe { slice(bytes, size) }) else {
        return inst.fail(function, "serializedState is NULL");
    };
    match inst.deserialize(data) {
        Ok(snap) => {
            // SAFETY: checked non-NULL; a state already there came from this library.
            let old = unsafe { *s };
            if old.is_null() {
                unsafe { *s = Box::into_raw(Box::new(snap)) as *mut c_void };
            } else {
                unsafe { *(old as *mut Snapshot<M>) = snap };
            }
            Status::Ok
        }
        Err(st) => st,
    }
}
