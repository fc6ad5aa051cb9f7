//! The master's logger as the glue uses it: messages under the FMI log categories,
//! with debug events only when the master enabled them.

use crate::types::{CallbackFunctions, ComponentEnvironment, Status};
use std::ffi::{CString, c_int};

/// The log categories the glue logs under; `modelDescription.xml` declares the same.
pub const LOG_CATEGORIES: [&str; 4] = [
    "logEvents",
    "logStatusWarning",
    "logStatusError",
    "logStatusFatal",
];

/// The master's logger with this instance's name and the enabled categories.
pub struct Log {
    pub(super) callbacks: CallbackFunctions,
    pub(super) instance_name: CString,
    pub(super) debug: bool,
    pub(super) enabled: [bool; LOG_CATEGORIES.len()],
}

impl Log {
    pub(super) fn new(callbacks: CallbackFunctions, instance_name: CString, debug: bool) -> Log {
        Log {
            callbacks,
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
        self.callbacks.component_environment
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
        let Some(logger) = self.callbacks.logger else {
            return;
        };
        // '#' starts a value-reference escape in FMI messages; a literal one is "##".
        let escaped = message.replace('#', "##").replace('\0', " ");
        let msg = CString::new(escaped).unwrap_or_default();
        let cat = CString::new(LOG_CATEGORIES[category]).unwrap_or_default();
        let fmt = c"%s";
        // SAFETY: the master supplied a C-variadic logger; "%s" takes one C string and
        // every pointer stays valid for the call.
        unsafe {
            logger(
                self.callbacks.component_environment,
                self.instance_name.as_ptr(),
                status as c_int,
                cat.as_ptr(),
                fmt.as_ptr(),
                msg.as_ptr(),
            );
        }
    }

    /// A debug event (logged only when enabled).
    pub fn event(&self, message: &str) {
        self.log(Status::Ok, message);
    }
}
