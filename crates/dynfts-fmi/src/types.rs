//! The C types of the FMI 2.0 API (fmi2TypesPlatform.h, fmi2FunctionTypes.h).

use std::ffi::{c_char, c_int, c_uint, c_void};

/// fmi2Component: an opaque instance pointer.
pub type Component = *mut c_void;
/// fmi2ComponentEnvironment: the master's pointer, handed back to the logger.
pub type ComponentEnvironment = *mut c_void;
/// fmi2FMUstate: an opaque saved state.
pub type FmuState = *mut c_void;
/// fmi2ValueReference.
pub type ValueReference = c_uint;
/// fmi2Real.
pub type Real = f64;
/// fmi2Integer.
pub type Integer = c_int;
/// fmi2Boolean (C int; 0 is false).
pub type Boolean = c_int;
/// fmi2String.
pub type FmiString = *const c_char;
/// fmi2Byte.
pub type Byte = c_char;

/// fmi2Status, numbered as the standard's `fmi2FunctionTypes.h` numbers it. The order
/// is the severity, so the worse of two statuses is their `max`.
///
/// ```
/// use dynfts_fmi::types::Status;
/// assert_eq!([Status::Ok as i32, Status::Warning as i32, Status::Error as i32], [0, 1, 3]);
/// assert_eq!(Status::Warning.max(Status::Discard), Status::Discard);
/// ```
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// fmi2OK.
    Ok = 0,
    /// fmi2Warning.
    Warning = 1,
    /// fmi2Discard.
    Discard = 2,
    /// fmi2Error.
    Error = 3,
    /// fmi2Fatal.
    Fatal = 4,
    /// fmi2Pending.
    Pending = 5,
}

impl Status {
    /// The status name as the standard spells it.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "fmi2OK",
            Status::Warning => "fmi2Warning",
            Status::Discard => "fmi2Discard",
            Status::Error => "fmi2Error",
            Status::Fatal => "fmi2Fatal",
            Status::Pending => "fmi2Pending",
        }
    }

    /// The status a foreign FMU returned as a C int; None when it is not an fmi2Status.
    pub fn from_raw(raw: c_int) -> Option<Status> {
        [
            Status::Ok,
            Status::Warning,
            Status::Discard,
            Status::Error,
            Status::Fatal,
            Status::Pending,
        ]
        .into_iter()
        .find(|s| *s as c_int == raw)
    }

    /// The name of a raw status, "an unknown status" when it is none.
    pub fn raw_name(raw: c_int) -> &'static str {
        Status::from_raw(raw).map_or("an unknown status", Status::name)
    }
}

/// fmi2Type: 0 = ModelExchange, 1 = CoSimulation.
pub const CO_SIMULATION: c_int = 1;

/// fmi2StatusKind.
pub type StatusKind = c_int;
/// fmi2Terminated, the status kind fmpy asks after a Discard.
pub const TERMINATED_KIND: StatusKind = 3;

/// The logger: `void logger(env, instanceName, status, category, message, ...)`.
pub type Logger =
    unsafe extern "C" fn(ComponentEnvironment, FmiString, c_int, FmiString, FmiString, ...);

/// fmi2CallbackFunctions, field by field in the standard's order.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct CallbackFunctions {
    /// Message sink (may be NULL, then nothing is logged).
    pub logger: Option<Logger>,
    /// calloc-like allocator (unused: canNotUseMemoryManagementFunctions).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// free-like deallocator (unused).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// Asynchronous step callback (unused; may be NULL).
    pub step_finished: Option<unsafe extern "C" fn(ComponentEnvironment, c_int)>,
    /// Passed back to the logger unchanged; may be NULL.
    pub component_environment: ComponentEnvironment,
}

/// FMI 3.0's logMessage callback: `void logMessage(instanceEnvironment, status, category,
/// message)` (fmi3FunctionTypes.h; not variadic, no instance name).
pub type LogMessage3 = unsafe extern "C" fn(*mut c_void, c_int, FmiString, FmiString);

/// FMI 3.0's C types (fmi3PlatformTypes.h) where they differ from FMI 2.0's. Its status
/// codes are FMI 2.0's without fmi2Pending, so [`Status`] serves both.
pub mod fmi3 {
    use std::ffi::c_void;

    /// fmi3Instance.
    pub type Instance = *mut c_void;
    /// fmi3InstanceEnvironment.
    pub type InstanceEnvironment = *mut c_void;
    /// fmi3FMUState.
    pub type FmuState = *mut c_void;
    /// fmi3ValueReference.
    pub type ValueReference = u32;
    /// fmi3Boolean: C's `bool`.
    pub type Boolean = bool;
    /// fmi3Byte.
    pub type Byte = u8;
    /// fmi3Binary: a pointer to bytes.
    pub type Binary = *const u8;
}
