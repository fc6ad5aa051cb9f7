//! The 34 FMI 2.0 Co-Simulation entry points, written once: [`fmi2_functions!`](crate::fmi2_functions) defines
//! them for one [`super::Model`] in the module that invokes it (the shape of
//! modelica/Reference-FMUs' `fmi2Functions.c`, compiled with a model's `config.h`). Each
//! checks its pointers, catches any panic, and forwards to [`super::instance::Instance`].

#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_getter {
    ($export:meta, $fname:ident, $name:literal, $ty:ty, $kind:expr, $read:expr) => {
        /// # Safety
        /// `vr` and `value` hold `nvr` elements (or are NULL with nvr = 0).
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn $fname(
            c: Component,
            vr: *const ValueReference,
            nvr: usize,
            value: *mut $ty,
        ) -> Status {
            with_instance(c, $name, |inst| {
                let (Some(vrs), Some(out)) =
                    (unsafe { slice(vr, nvr) }, unsafe { slice_mut(value, nvr) })
                else {
                    return null_arg(inst, $name, "vr[] or value[]");
                };
                inst.get($name, $kind, vrs, out, $read)
            })
        }
    };
}

#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_setter {
    ($export:meta, $fname:ident, $name:literal, $ty:ty, $kind:expr, $check:expr, $write:expr) => {
        /// # Safety
        /// `vr` and `value` hold `nvr` elements (or are NULL with nvr = 0).
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn $fname(
            c: Component,
            vr: *const ValueReference,
            nvr: usize,
            value: *const $ty,
        ) -> Status {
            with_instance(c, $name, |inst| {
                let (Some(vrs), Some(vals)) =
                    (unsafe { slice(vr, nvr) }, unsafe { slice(value, nvr) })
                else {
                    return null_arg(inst, $name, "vr[] or value[]");
                };
                inst.set($name, $kind, vrs, vals, $check, $write)
            })
        }
    };
}

/// Defines the 34 `fmi2...` entry points (`#[no_mangle] extern "C"`) for `$model`, a
/// [`super::Model`], in the invoking module. A binary hosts one model, so invoke it once,
/// in the binary's own crate (`fmu_build/<model>/`). `fmi2_functions!(M, in_process)`
/// defines the same functions without exporting their symbols, for Rust code that drives
/// a model in-process (the library's tests) without clashing with any binary's exports.
#[macro_export]
macro_rules! fmi2_functions {
    ($model:ty) => {
        $crate::fmi2_functions!(@ $model, all());
    };
    ($model:ty, in_process) => {
        $crate::fmi2_functions!(@ $model, any());
    };
    (@ $model:ty, $export:meta) => {
        use std::ffi::{CString, c_char, c_int};
        use std::panic::{AssertUnwindSafe, catch_unwind};
        use $crate::export::Model;
        use $crate::export::ffi::{c_str, slice, slice_mut};
        use $crate::export::instance::{Instance, state};
        use $crate::types::*;
        use $crate::variable::Kind;

        /// The model this binary hosts.
        type Hosted = $model;
        type Inst = Instance<Hosted>;

        /// Runs `f` on the instance behind `c`, with panics turned into fmi2Error.
        #[inline]
        fn with_instance(
            c: Component,
            function: &str,
            f: impl FnOnce(&mut Inst) -> Status,
        ) -> Status {
            // SAFETY: a non-NULL component is one this library returned from fmi2Instantiate.
            unsafe { $crate::export::ffi::with_instance::<Hosted>(c, function, f) }
        }

        fn null_arg(inst: &mut Inst, function: &str, what: &str) -> Status {
            $crate::export::ffi::null_arg(inst, function, what)
        }

        /// The platform types: "default".
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
            c"default".as_ptr()
        }

        /// The FMI version: "2.0".
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi2GetVersion() -> *const c_char {
            c"2.0".as_ptr()
        }

        /// # Safety
        /// `categories` holds `n` C strings (or is NULL with n = 0).
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2SetDebugLogging(
            c: Component,
            on: Boolean,
            n: usize,
            categories: *const FmiString,
        ) -> Status {
            with_instance(c, "fmi2SetDebugLogging", |inst| {
                let Some(cats) = (unsafe { slice(categories, n) }) else {
                    return null_arg(inst, "fmi2SetDebugLogging", "categories[]");
                };
                let cats: Vec<Option<String>> = cats.iter().map(|p| unsafe { c_str(*p) }).collect();
                inst.set_debug_logging(on != 0, &cats)
            })
        }

        /// # Safety
        /// Pointers as in the FMI 2.0 standard; `functions` must be valid for the call.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2Instantiate(
            instance_name: FmiString,
            fmu_type: c_int,
            guid: FmiString,
            resource_location: FmiString,
            functions: *const CallbackFunctions,
            _visible: Boolean,
            logging_on: Boolean,
        ) -> Component {
            if functions.is_null() {
                return std::ptr::null_mut();
            }
            let made = catch_unwind(AssertUnwindSafe(|| {
                // Copies: the name and the callbacks are only valid during this call.
                // SAFETY: checked non-NULL above.
                let callbacks = unsafe { *functions };
                let name = unsafe { c_str(instance_name) }.unwrap_or_else(|| "(unnamed)".into());
                let name = CString::new(name).unwrap_or_default();
                // Any resource URI form is accepted: the resources are optional (start
                // values of a system's copy, super::starts).
                Inst::new(
                    callbacks,
                    name,
                    fmu_type,
                    unsafe { c_str(guid) }.as_deref(),
                    unsafe { c_str(resource_location) }.as_deref(),
                    logging_on != 0,
                )
            }));
            match made {
                Ok(Some(inst)) => Box::into_raw(Box::new(inst)) as Component,
                _ => std::ptr::null_mut(),
            }
        }

        /// # Safety
        /// `c` is NULL or an instance from fmi2Instantiate, not used afterwards.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
            if !c.is_null() {
                // SAFETY: ownership returns from the master.
                let _ = catch_unwind(AssertUnwindSafe(|| {
                    drop(unsafe { Box::from_raw(c as *mut Inst) })
                }));
            }
        }

        /// Sets the start and stop time \[s\] and the tolerance, before initialisation.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi2SetupExperiment(
            c: Component,
            _tol_defined: Boolean,
            _tol: Real,
            start: Real,
            _stop_defined: Boolean,
            _stop: Real,
        ) -> Status {
            with_instance(c, "fmi2SetupExperiment", |inst| {
                inst.setup_experiment(start)
            })
        }

        /// Enters initialisation mode: parameters may be set until its exit.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi2EnterInitializationMode(c: Component) -> Status {
            with_instance(c, "fmi2EnterInitializationMode", |inst| {
                inst.enter_initialization_mode()
            })
        }

        /// Checks and applies the parameters; the model is ready to step.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi2ExitInitializationMode(c: Component) -> Status {
            with_instance(c, "fmi2ExitInitializationMode", |inst| {
                inst.exit_initialization_mode()
            })
        }

        /// Ends the simulation; the instance can only be reset or freed.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi2Terminate(c: Component) -> Status {
            with_instance(c, "fmi2Terminate", |inst| inst.terminate())
        }

        /// Returns the instance to its instantiated state, with the start values.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi2Reset(c: Component) -> Status {
            with_instance(c, "fmi2Reset", |inst| inst.reset())
        }

        $crate::__fmi2_getter!(
            $export,
            fmi2GetReal,
            "fmi2GetReal",
            Real,
            Kind::Real,
            |m: &Hosted, vr| m.get_real(vr)
        );
        $crate::__fmi2_getter!(
            $export,
            fmi2GetInteger,
            "fmi2GetInteger",
            Integer,
            Kind::Integer,
            |m: &Hosted, vr| m.get_integer(vr)
        );
        $crate::__fmi2_getter!(
            $export,
            fmi2GetBoolean,
            "fmi2GetBoolean",
            Boolean,
            Kind::Boolean,
            |m: &Hosted, vr| m.get_boolean(vr) as Boolean
        );

        $crate::__fmi2_setter!(
            $export,
            fmi2SetReal,
            "fmi2SetReal",
            Real,
            Kind::Real,
            |m: &Hosted, vr, v, s| m.check_real(vr, v, s),
            |m: &mut Hosted, vr, v| m.set_real(vr, v)
        );
        $crate::__fmi2_setter!(
            $export,
            fmi2SetInteger,
            "fmi2SetInteger",
            Integer,
            Kind::Integer,
            |m: &Hosted, vr, v, s| m.check_integer(vr, v, s),
            |m: &mut Hosted, vr, v| m.set_integer(vr, v)
        );
        $crate::__fmi2_setter!(
            $export,
            fmi2SetBoolean,
            "fmi2SetBoolean",
            Boolean,
            Kind::Boolean,
            |m: &Hosted, vr, v: Boolean, s| m.check_boolean(vr, v != 0, s),
            |m: &mut Hosted, vr, v: Boolean| m.set_boolean(vr, v != 0)
        );

        /// # Safety
        /// As fmi2GetReal. This model has no String variables.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2GetString(
            c: Component,
            vr: *const ValueReference,
            nvr: usize,
            value: *mut FmiString,
        ) -> Status {
            with_instance(c, "fmi2GetString", |inst| {
                if let Err(s) = inst.check_state("fmi2GetString", state::GETTERS) {
                    return s;
                }
                match (unsafe { slice(vr, nvr) }, unsafe { slice_mut(value, nvr) }) {
                    (Some([]), Some(_)) => Status::Ok,
                    (Some(vrs), Some(_)) => inst.fail(
                        "fmi2GetString",
                        &format!("unknown String value reference {}", vrs[0]),
                    ),
                    _ => null_arg(inst, "fmi2GetString", "vr[] or value[]"),
                }
            })
        }

        /// # Safety
        /// As fmi2SetReal. This model has no String variables.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2SetString(
            c: Component,
            vr: *const ValueReference,
            nvr: usize,
            value: *const FmiString,
        ) -> Status {
            with_instance(c, "fmi2SetString", |inst| {
                if let Err(s) = inst.check_state("fmi2SetString", state::SETTERS) {
                    return s;
                }
                match (unsafe { slice(vr, nvr) }, unsafe { slice(value, nvr) }) {
                    (Some([]), Some(_)) => Status::Ok,
                    (Some(vrs), Some(_)) => {
                        #[cfg(feature = "induce-panic")]
                        if vrs[0] == 0xDEAD {
                            panic!("induced by the test-only feature induce-panic");
                        }
                        inst.fail(
                            "fmi2SetString",
                            &format!("unknown String value reference {}", vrs[0]),
                        )
                    }
                    _ => null_arg(inst, "fmi2SetString", "vr[] or value[]"),
                }
            })
        }

        /// # Safety
        /// `state_out` is a valid pointer.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, state_out: *mut FmuState) -> Status {
            const F: &str = "fmi2GetFMUstate";
            with_instance(c, F, |inst| unsafe { $crate::export::ffi::get_state(inst, F, state_out) })
        }

        /// # Safety
        /// `s` came from fmi2GetFMUstate or fmi2DeSerializeFMUstate of this library.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, s: FmuState) -> Status {
            const F: &str = "fmi2SetFMUstate";
            with_instance(c, F, |inst| unsafe { $crate::export::ffi::set_state(inst, F, s) })
        }

        /// # Safety
        /// `s` points to a state from this library (or to NULL).
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, s: *mut FmuState) -> Status {
            const F: &str = "fmi2FreeFMUstate";
            with_instance(c, F, |inst| unsafe { $crate::export::ffi::free_state(inst, F, s) })
        }

        /// # Safety
        /// `s` is a state from this library; `size` is a valid pointer.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
            c: Component,
            s: FmuState,
            size: *mut usize,
        ) -> Status {
            const F: &str = "fmi2SerializedFMUstateSize";
            with_instance(c, F, |inst| unsafe { $crate::export::ffi::state_size(inst, F, s, size) })
        }

        /// # Safety
        /// `s` is a state from this library; `out` holds `size` bytes.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2SerializeFMUstate(
            c: Component,
            s: FmuState,
            out: *mut Byte,
            size: usize,
        ) -> Status {
            const F: &str = "fmi2SerializeFMUstate";
            with_instance(c, F, |inst| unsafe {
                $crate::export::ffi::serialize_state(inst, F, s, out as *mut u8, size)
            })
        }

        /// # Safety
        /// `bytes` holds `size` bytes; `s` is a valid pointer.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
            c: Component,
            bytes: *const Byte,
            size: usize,
            s: *mut FmuState,
        ) -> Status {
            const F: &str = "fmi2DeSerializeFMUstate";
            with_instance(c, F, |inst| unsafe {
                $crate::export::ffi::deserialize_state(inst, F, bytes as *const u8, size, s)
            })
        }

        /// Not provided (providesDirectionalDerivative is false): fmi2Error.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi2GetDirectionalDerivative(
            c: Component,
            _u: *const ValueReference,
            _nu: usize,
            _k: *const ValueReference,
            _nk: usize,
            _dk: *const Real,
            _du: *mut Real,
        ) -> Status {
            with_instance(c, "fmi2GetDirectionalDerivative", |inst| {
                inst.fail(
                    "fmi2GetDirectionalDerivative",
                    "not provided (providesDirectionalDerivative=\"false\")",
                )
            })
        }

        /// # Safety
        /// `vr`, `order` and `value` hold `nvr` elements (or are NULL with nvr = 0).
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
            c: Component,
            vr: *const ValueReference,
            nvr: usize,
            order: *const Integer,
            value: *const Real,
        ) -> Status {
            const F: &str = "fmi2SetRealInputDerivatives";
            with_instance(c, F, |inst| {
                let (Some(vrs), Some(orders), Some(vals)) = (
                    unsafe { slice(vr, nvr) },
                    unsafe { slice(order, nvr) },
                    unsafe { slice(value, nvr) },
                ) else {
                    return null_arg(inst, F, "vr[], order[] or value[]");
                };
                inst.set_input_derivatives(vrs, orders, vals)
            })
        }

        /// Not supported (maxOutputDerivativeOrder is 0): fmi2Error.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi2GetRealOutputDerivatives(
            c: Component,
            _vr: *const ValueReference,
            _n: usize,
            _o: *const Integer,
            _v: *mut Real,
        ) -> Status {
            with_instance(c, "fmi2GetRealOutputDerivatives", |inst| {
                inst.fail(
                    "fmi2GetRealOutputDerivatives",
                    "not supported (maxOutputDerivativeOrder=\"0\")",
                )
            })
        }

        /// One communication step from `t` over `h` \[s\].
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi2DoStep(
            c: Component,
            t: Real,
            h: Real,
            _no_set_prior: Boolean,
        ) -> Status {
            with_instance(c, "fmi2DoStep", |inst| inst.do_step(t, h))
        }

        /// Not needed (steps never run asynchronously): fmi2Error.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi2CancelStep(c: Component) -> Status {
            with_instance(c, "fmi2CancelStep", |inst| {
                inst.fail(
                    "fmi2CancelStep",
                    "no step is in progress: fmi2DoStep is synchronous",
                )
            })
        }

        /// Status inquiries: only fmi2Terminated (Boolean) and fmi2LastSuccessfulTime (Real)
        /// are known; other kinds answer fmi2Discard as the standard asks.
        fn status_inquiry<T>(
            c: Component,
            function: &str,
            kind: StatusKind,
            value: *mut T,
            read: impl FnOnce(&Inst, StatusKind) -> Option<T>,
        ) -> Status {
            with_instance(c, function, |inst| {
                if let Err(s) = inst.check_state(function, state::STATUS) {
                    return s;
                }
                if value.is_null() {
                    return inst.fail(function, "value is NULL");
                }
                match read(inst, kind) {
                    Some(v) => {
                        // SAFETY: checked non-NULL.
                        unsafe { *value = v };
                        Status::Ok
                    }
                    None => Status::Discard,
                }
            })
        }

        /// # Safety
        /// `value` is a valid pointer.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2GetStatus(
            c: Component,
            kind: StatusKind,
            value: *mut Status,
        ) -> Status {
            status_inquiry(c, "fmi2GetStatus", kind, value, |_, _| None)
        }

        /// # Safety
        /// `value` is a valid pointer.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2GetRealStatus(
            c: Component,
            kind: StatusKind,
            value: *mut Real,
        ) -> Status {
            status_inquiry(c, "fmi2GetRealStatus", kind, value, |inst, k| {
                (k == 2).then(|| inst.model().last_successful_time())
            })
        }

        /// # Safety
        /// `value` is a valid pointer.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2GetIntegerStatus(
            c: Component,
            kind: StatusKind,
            value: *mut Integer,
        ) -> Status {
            status_inquiry(c, "fmi2GetIntegerStatus", kind, value, |_, _| None)
        }

        /// # Safety
        /// `value` is a valid pointer.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2GetBooleanStatus(
            c: Component,
            kind: StatusKind,
            value: *mut Boolean,
        ) -> Status {
            status_inquiry(c, "fmi2GetBooleanStatus", kind, value, |inst, k| {
                (k == TERMINATED_KIND).then(|| (inst.state() == state::TERMINATED) as Boolean)
            })
        }

        /// # Safety
        /// `value` is a valid pointer.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi2GetStringStatus(
            c: Component,
            kind: StatusKind,
            value: *mut FmiString,
        ) -> Status {
            status_inquiry(c, "fmi2GetStringStatus", kind, value, |_, _| None)
        }
    };
}
