//! The master's logger as the glue uses it: messages under the FMI log categories,
//! with debug events only when the master enabled them.

use crate::types::{CallbackFunctions, ComponentEnvironment, LogMessage3, Status};
use std::ffi::{CString, c_int, c_void};

/// The log categories the glue logs under; `modelDescription.xml` declares the same.
pub const LOG_CATEGORIES: [&str; 4] = [
    "logEvents",
    "logStatusWarning",
    "logStatusError",
    "logStatusFatal",
];

/// Where messages go: FMI 2.0's variadic logger among the callbacks, or FMI 3.0's
/// logMessage with its instance environment.
#[derive(Clone, Copy)]
pub enum Sink {
    /// fmi2CallbackFunctions.
    Fmi2(CallbackFunctions),
    /// fmi3InstantiateCoSimulation's instanceEnvironment and logMessage.
    Fmi3 {
        /// Passed back to `log_message` unchanged.
        environment: *mut c_void,
        /// May be NULL: then nothing is logged.
        log_message: Option<LogMessage3>,
    },
}

/// The master's logger with this instance's name and the enabled categories.
pub struct Log {
    pub(super) sink: Sink,
    pub(super) instance_name: CString,
    pub(super) debug: bool,
    pub(super) enabled: [bool; LOG_CATEGORIES.len()],
}

impl Log {
    pub(super) fn new(sink: Sink, instance_name: CString, debug: bool) -> Log {
        Log {
            sink,
            instance_name,
            debug,
            enabled: [true; LOG_CATEGORIES.len()],
        }
    }

    /// The instance name given at Instantiate.
    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("?")
    }

    /// The master's componentEnvironment.
    pub fn environment(&self) -> ComponentEnvironment {
        match self.sink {
            Sink::Fmi2(c) => c.component_environment,
            Sink::Fmi3 { environment, .. } => environment,
        }
    }

    /// Logs `message` under the category that goes with `status`. Warnings and errors
    /// always reach the master; events only with debug logging on for "logEvents".
    pub fn log(&self, status: Status, message: &str) {
        let category = match status {
            Status::Ok | Status::Pending => 0,
            Status::Warning | Status::Discard => 1,
            Status::Error => 2,
            Status::Fatal => 3,
        };
        if category == 0 && !(self.debug && self.enabled[0]) {
            return;
        }
        // '#' starts a value-reference escape in FMI messages; a literal one is "##".
        let escaped = message.replace('#', "##").replace('\0', " ");
        let msg = CString::new(escaped).unwrap_or_default();
        let cat = CString::new(LOG_CATEGORIES[category]).unwrap_or_default();
        match self.sink {
            Sink::Fmi2(callbacks) => {
                let Some(logger) = callbacks.logger else {
                    return;
                };
                let fmt = c"%s";
                // SAFETY: the master supplied a C-variadic logger; "%s" takes one C string
                // and every pointer stays valid for the call.
                unsafe {
                    logger(
                        callbacks.component_environment,
                        self.instance_name.as_ptr(),
                        status as c_int,
                        cat.as_ptr(),
                        fmt.as_ptr(),
                        msg.as_ptr(),
                    );
                }
            }
            Sink::Fmi3 {
                environment,
                log_message: Some(log_message),
            } => {
                // SAFETY: the master's callback; the strings live for the call.
                unsafe { log_message(environment, status as c_int, cat.as_ptr(), msg.as_ptr()) };
            }
            Sink::Fmi3 { .. } => {}
        }
    }

    /// A debug event (logged only when enabled).
    pub fn event(&self, message: &str) {
        self.log(Status::Ok, message);
    }
}
