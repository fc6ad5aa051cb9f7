//! The 75 FMI 3.0 entry points, written once: [`fmi3_functions!`](crate::fmi3_functions)
//! defines them for one [`super::fmi3::Fmi3Model`] in the module that invokes it (the
//! shape of modelica/Reference-FMUs' `fmi3Functions.c`). Co-Simulation is served; Model
//! Exchange, Scheduled Execution, Event Mode, clocks and intermediate update are not,
//! and their functions answer fmi3Error with the reason.

#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_values {
    ($export:meta, $get:ident, $set:ident, $getname:literal, $setname:literal, $ty:ty) => {
        /// # Safety
        /// `vr` holds `nvr` elements and `value` `n_values` (or NULL when the count is 0).
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn $get(
            c: Instance3,
            vr: *const u32,
            nvr: usize,
            value: *mut $ty,
            n_values: usize,
        ) -> Status {
            with_instance(c, $getname, |inst| {
                let (Some(vrs), Some(out)) = (unsafe { slice(vr, nvr) }, unsafe {
                    slice_mut(value, n_values)
                }) else {
                    return null_arg(inst, $getname, "valueReferences[] or values[]");
                };
                inst.get3($getname, vrs, out)
            })
        }

        /// # Safety
        /// `vr` holds `nvr` elements and `value` `n_values` (or NULL when the count is 0).
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn $set(
            c: Instance3,
            vr: *const u32,
            nvr: usize,
            value: *const $ty,
            n_values: usize,
        ) -> Status {
            with_instance(c, $setname, |inst| {
                let (Some(vrs), Some(vals)) =
                    (unsafe { slice(vr, nvr) }, unsafe { slice(value, n_values) })
                else {
                    return null_arg(inst, $setname, "valueReferences[] or values[]");
                };
                inst.set3($setname, vrs, vals)
            })
        }
    };
}

/// Getters and setters of a type the model has none of.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_absent {
    ($export:meta, $type:literal, $get:ident, $set:ident, $getname:literal, $setname:literal, $ty:ty) => {
        /// # Safety
        /// `vr` holds `nvr` elements (or is NULL with nvr = 0).
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn $get(
            c: Instance3,
            vr: *const u32,
            nvr: usize,
            _value: *mut $ty,
            _n_values: usize,
        ) -> Status {
            with_instance(c, $getname, |inst| match unsafe { slice(vr, nvr) } {
                Some(vrs) => inst.absent3($getname, $type, vrs, true),
                None => null_arg(inst, $getname, "valueReferences[]"),
            })
        }

        /// # Safety
        /// `vr` holds `nvr` elements (or is NULL with nvr = 0).
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn $set(
            c: Instance3,
            vr: *const u32,
            nvr: usize,
            _value: *const $ty,
            _n_values: usize,
        ) -> Status {
            with_instance(c, $setname, |inst| match unsafe { slice(vr, nvr) } {
                Some(vrs) => inst.absent3($setname, $type, vrs, false),
                None => null_arg(inst, $setname, "valueReferences[]"),
            })
        }
    };
}

/// A function of a part of FMI 3.0 this glue does not serve: fmi3Error, logged with why.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_refused {
    ($export:meta, $fname:ident, $why:expr, ($($arg:ident: $ty:ty),*)) => {
        /// Not served: fmi3Error, with the reason logged.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn $fname(c: Instance3 $(, $arg: $ty)*) -> Status {
            $(let _ = $arg;)*
            with_instance(c, stringify!($fname), |inst| inst.fail(stringify!($fname), $why))
        }
    };
}

/// Defines the 75 `fmi3...` entry points (`#[no_mangle] extern "C"`) for `$model`, an
/// [`super::fmi3::Fmi3Model`], in the invoking module; `fmi3_functions!(M, in_process)`
/// defines them without exporting their symbols. Invoke it in a module of its own: it
/// defines private helpers, as `fmi2_functions!` does.
#[macro_export]
macro_rules! fmi3_functions {
    ($model:ty) => {
        $crate::fmi3_functions!(@ $model, all());
    };
    ($model:ty, in_process) => {
        $crate::fmi3_functions!(@ $model, any());
    };
    (@ $model:ty, $export:meta) => {
        use std::ffi::{CString, c_char, c_void};
        use std::panic::{AssertUnwindSafe, catch_unwind};
        use $crate::export::ffi::{c_str, slice, slice_mut};
        use $crate::export::fmi3::CBool;
        use $crate::export::instance::Instance;
        use $crate::types::Status;

        /// The model this binary hosts.
        type Hosted = $model;
        type Inst = Instance<Hosted>;
        /// fmi3Instance.
        type Instance3 = *mut c_void;
        const NO_EVENTS: &str = "this FMU has no Event Mode, clocks or discrete states \
            (hasEventMode=\"false\"); step it with fmi3DoStep";
        const NO_ME: &str = "this FMU is Co-Simulation only (its modelDescription.xml has no \
            <ModelExchange>)";
        const NO_DERIVATIVES: &str = "not provided (providesDirectionalDerivatives and \
            providesAdjointDerivatives are false; maxOutputDerivativeOrder is 0)";

        #[inline]
        fn with_instance(c: Instance3, function: &str, f: impl FnOnce(&mut Inst) -> Status) -> Status {
            // SAFETY: a non-NULL instance is one this library returned from
            // fmi3InstantiateCoSimulation.
            unsafe { $crate::export::ffi::with_instance::<Hosted>(c, function, f) }
        }

        fn null_arg(inst: &mut Inst, function: &str, what: &str) -> Status {
            $crate::export::ffi::null_arg(inst, function, what)
        }

        /// Logs through a master's logMessage before any instance exists.
        fn log_refusal(
            env: *mut c_void,
            log_message: Option<$crate::types::LogMessage3>,
            message: &str,
        ) {
            if let Some(log) = log_message {
                let msg = CString::new(message.replace('#', "##")).unwrap_or_default();
                // SAFETY: the master's callback; the strings live for the call.
                unsafe { log(env, Status::Error as i32, c"logStatusError".as_ptr(), msg.as_ptr()) };
            }
        }

        /// The FMI version: "3.0".
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi3GetVersion() -> *const c_char {
            c"3.0".as_ptr()
        }

        /// # Safety
        /// `categories` holds `n` C strings (or is NULL with n = 0).
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi3SetDebugLogging(
            c: Instance3,
            on: CBool,
            n: usize,
            categories: *const *const c_char,
        ) -> Status {
            with_instance(c, "fmi3SetDebugLogging", |inst| {
                let Some(cats) = (unsafe { slice(categories, n) }) else {
                    return null_arg(inst, "fmi3SetDebugLogging", "categories[]");
                };
                let cats: Vec<Option<String>> = cats.iter().map(|p| unsafe { c_str(*p) }).collect();
                inst.set_debug_logging(on.0 != 0, &cats)
            })
        }

        /// Not served: this FMU is Co-Simulation only. Returns NULL.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi3InstantiateModelExchange(
            _name: *const c_char,
            _token: *const c_char,
            _resources: *const c_char,
            _visible: CBool,
            _logging_on: CBool,
            env: *mut c_void,
            log_message: Option<$crate::types::LogMessage3>,
        ) -> Instance3 {
            log_refusal(env, log_message, &format!("fmi3InstantiateModelExchange: {NO_ME}"));
            std::ptr::null_mut()
        }

        /// # Safety
        /// Pointers as in the FMI 3.0 standard.
        #[allow(clippy::too_many_arguments)]
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
            instance_name: *const c_char,
            token: *const c_char,
            resource_path: *const c_char,
            _visible: CBool,
            logging_on: CBool,
            event_mode_used: CBool,
            _early_return_allowed: CBool,
            _required_intermediate: *const u32,
            n_required_intermediate: usize,
            env: *mut c_void,
            log_message: Option<$crate::types::LogMessage3>,
            _intermediate_update: *const c_void,
        ) -> Instance3 {
            let made = catch_unwind(AssertUnwindSafe(|| {
                // Copies: the strings are only valid during this call.
                let name = unsafe { c_str(instance_name) }.unwrap_or_else(|| "(unnamed)".into());
                let name = CString::new(name).unwrap_or_default();
                Inst::new3(
                    name,
                    unsafe { c_str(token) }.as_deref(),
                    unsafe { c_str(resource_path) }.as_deref(),
                    logging_on.0 != 0,
                    event_mode_used.0 != 0,
                    n_required_intermediate,
                    env,
                    log_message,
                )
            }));
            match made {
                Ok(Some(inst)) => Box::into_raw(Box::new(inst)) as Instance3,
                _ => std::ptr::null_mut(),
            }
        }

        /// Not served: this FMU has no Scheduled Execution interface. Returns NULL.
        #[allow(clippy::too_many_arguments)]
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi3InstantiateScheduledExecution(
            _name: *const c_char,
            _token: *const c_char,
            _resources: *const c_char,
            _visible: CBool,
            _logging_on: CBool,
            env: *mut c_void,
            log_message: Option<$crate::types::LogMessage3>,
            _clock_update: *const c_void,
            _lock: *const c_void,
            _unlock: *const c_void,
        ) -> Instance3 {
            log_refusal(
                env,
                log_message,
                "fmi3InstantiateScheduledExecution: this FMU is Co-Simulation only (its \
                 modelDescription.xml has no <ScheduledExecution>)",
            );
            std::ptr::null_mut()
        }

        /// # Safety
        /// `c` is NULL or an instance from fmi3InstantiateCoSimulation, not used afterwards.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi3FreeInstance(c: Instance3) {
            if !c.is_null() {
                // SAFETY: ownership returns from the master.
                let _ = catch_unwind(AssertUnwindSafe(|| drop(unsafe { Box::from_raw(c as *mut Inst) })));
            }
        }

        /// The start time \[s\] (the tolerance and stop time are not used), then
        /// Initialization Mode.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi3EnterInitializationMode(
            c: Instance3,
            _tolerance_defined: CBool,
            _tolerance: f64,
            start_time: f64,
            _stop_time_defined: CBool,
            _stop_time: f64,
        ) -> Status {
            with_instance(c, "fmi3EnterInitializationMode", |inst| {
                inst.enter_initialization_mode3(start_time)
            })
        }

        /// Checks and applies the parameters: Step Mode.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi3ExitInitializationMode(c: Instance3) -> Status {
            with_instance(c, "fmi3ExitInitializationMode", |inst| inst.exit_initialization_mode())
        }

        /// Ends the simulation.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi3Terminate(c: Instance3) -> Status {
            with_instance(c, "fmi3Terminate", |inst| inst.terminate())
        }

        /// Back to the Instantiated state with the start values.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi3Reset(c: Instance3) -> Status {
            with_instance(c, "fmi3Reset", |inst| inst.reset())
        }

        /// Structural parameters may be set until fmi3ExitConfigurationMode.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi3EnterConfigurationMode(c: Instance3) -> Status {
            with_instance(c, "fmi3EnterConfigurationMode", |inst| inst.enter_configuration_mode())
        }

        /// Back to the Instantiated state.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub extern "C" fn fmi3ExitConfigurationMode(c: Instance3) -> Status {
            with_instance(c, "fmi3ExitConfigurationMode", |inst| inst.exit_configuration_mode())
        }

        $crate::__fmi3_values!($export, fmi3GetFloat64, fmi3SetFloat64, "fmi3GetFloat64", "fmi3SetFloat64", f64);
        $crate::__fmi3_values!($export, fmi3GetInt32, fmi3SetInt32, "fmi3GetInt32", "fmi3SetInt32", i32);
        $crate::__fmi3_values!($export, fmi3GetUInt64, fmi3SetUInt64, "fmi3GetUInt64", "fmi3SetUInt64", u64);
        $crate::__fmi3_values!($export, fmi3GetBoolean, fmi3SetBoolean, "fmi3GetBoolean", "fmi3SetBoolean", CBool);
        $crate::__fmi3_absent!($export, "Float32", fmi3GetFloat32, fmi3SetFloat32, "fmi3GetFloat32", "fmi3SetFloat32", f32);
        $crate::__fmi3_absent!($export, "Int8", fmi3GetInt8, fmi3SetInt8, "fmi3GetInt8", "fmi3SetInt8", i8);
        $crate::__fmi3_absent!($export, "UInt8", fmi3GetUInt8, fmi3SetUInt8, "fmi3GetUInt8", "fmi3SetUInt8", u8);
        $crate::__fmi3_absent!($export, "Int16", fmi3GetInt16, fmi3SetInt16, "fmi3GetInt16", "fmi3SetInt16", i16);
        $crate::__fmi3_absent!($export, "UInt16", fmi3GetUInt16, fmi3SetUInt16, "fmi3GetUInt16", "fmi3SetUInt16", u16);
        $crate::__fmi3_absent!($export, "UInt32", fmi3GetUInt32, fmi3SetUInt32, "fmi3GetUInt32", "fmi3SetUInt32", u32);
        $crate::__fmi3_absent!($export, "Int64", fmi3GetInt64, fmi3SetInt64, "fmi3GetInt64", "fmi3SetInt64", i64);
        $crate::__fmi3_absent!($export, "String", fmi3GetString, fmi3SetString, "fmi3GetString", "fmi3SetString", *const c_char);

        /// # Safety
        /// `vr` holds `nvr` elements (or is NULL with nvr = 0).
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi3GetBinary(
            c: Instance3,
            vr: *const u32,
            nvr: usize,
            _sizes: *mut usize,
            _values: *mut *const u8,
            _n_values: usize,
        ) -> Status {
            with_instance(c, "fmi3GetBinary", |inst| match unsafe { slice(vr, nvr) } {
                Some(vrs) => inst.absent3("fmi3GetBinary", "Binary", vrs, true),
                None => null_arg(inst, "fmi3GetBinary", "valueReferences[]"),
            })
        }

        /// # Safety
        /// `vr` holds `nvr` elements (or is NULL with nvr = 0).
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi3SetBinary(
            c: Instance3,
            vr: *const u32,
            nvr: usize,
            _sizes: *const usize,
            _values: *const *const u8,
            _n_values: usize,
        ) -> Status {
            with_instance(c, "fmi3SetBinary", |inst| match unsafe { slice(vr, nvr) } {
                Some(vrs) => inst.absent3("fmi3SetBinary", "Binary", vrs, false),
                None => null_arg(inst, "fmi3SetBinary", "valueReferences[]"),
            })
        }

        /// # Safety
        /// `s` is a valid pointer.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi3GetFMUState(c: Instance3, s: *mut *mut c_void) -> Status {
            const F: &str = "fmi3GetFMUState";
            with_instance(c, F, |inst| unsafe { $crate::export::ffi::get_state(inst, F, s) })
        }

        /// # Safety
        /// `s` came from fmi3GetFMUState or fmi3DeserializeFMUState of this library.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi3SetFMUState(c: Instance3, s: *mut c_void) -> Status {
            const F: &str = "fmi3SetFMUState";
            with_instance(c, F, |inst| unsafe { $crate::export::ffi::set_state(inst, F, s) })
        }

        /// # Safety
        /// `s` points to a state from this library (or to NULL).
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi3FreeFMUState(c: Instance3, s: *mut *mut c_void) -> Status {
            const F: &str = "fmi3FreeFMUState";
            with_instance(c, F, |inst| unsafe { $crate::export::ffi::free_state(inst, F, s) })
        }

        /// # Safety
        /// `s` is a state from this library; `size` is a valid pointer.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
            c: Instance3,
            s: *mut c_void,
            size: *mut usize,
        ) -> Status {
            const F: &str = "fmi3SerializedFMUStateSize";
            with_instance(c, F, |inst| unsafe { $crate::export::ffi::state_size(inst, F, s, size) })
        }

        /// # Safety
        /// `s` is a state from this library; `out` holds `size` bytes.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi3SerializeFMUState(
            c: Instance3,
            s: *mut c_void,
            out: *mut u8,
            size: usize,
        ) -> Status {
            const F: &str = "fmi3SerializeFMUState";
            with_instance(c, F, |inst| unsafe {
                $crate::export::ffi::serialize_state(inst, F, s, out, size)
            })
        }

        /// # Safety
        /// `bytes` holds `size` bytes; `s` is a valid pointer.
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi3DeserializeFMUState(
            c: Instance3,
            bytes: *const u8,
            size: usize,
            s: *mut *mut c_void,
        ) -> Status {
            const F: &str = "fmi3DeserializeFMUState";
            with_instance(c, F, |inst| unsafe {
                $crate::export::ffi::deserialize_state(inst, F, bytes, size, s)
            })
        }

        /// One communication step from `t` over `h` \[s\]; never an event, a request to
        /// terminate or an early return. `*last_successful_time` is the step's end.
        ///
        /// # Safety
        /// The output pointers are NULL or valid.
        #[allow(clippy::too_many_arguments)]
        #[cfg_attr($export, unsafe(no_mangle))]
        pub unsafe extern "C" fn fmi3DoStep(
            c: Instance3,
            t: f64,
            h: f64,
            _no_set_prior: CBool,
            event_handling_needed: *mut CBool,
            terminate_simulation: *mut CBool,
            early_return: *mut CBool,
            last_successful_time: *mut f64,
        ) -> Status {
            with_instance(c, "fmi3DoStep", |inst| {
                let status = inst.do_step(t, h);
                // SAFETY: the master's pointers, NULL or valid.
                unsafe {
                    for flag in [event_handling_needed, terminate_simulation, early_return] {
                        if !flag.is_null() {
                            *flag = CBool(0);
                        }
                    }
                    if !last_successful_time.is_null() {
                        *last_successful_time = inst.time();
                    }
                }
                status
            })
        }

        $crate::__fmi3_refused!($export, fmi3EnterEventMode, NO_EVENTS, ());
        $crate::__fmi3_refused!($export, fmi3EnterStepMode, NO_EVENTS, ());
        $crate::__fmi3_refused!($export, fmi3EvaluateDiscreteStates, NO_EVENTS, ());
        $crate::__fmi3_refused!($export, fmi3UpdateDiscreteStates, NO_EVENTS, (a: *mut CBool, b: *mut CBool, d: *mut CBool, e: *mut CBool, f: *mut CBool, g: *mut f64));
        $crate::__fmi3_refused!($export, fmi3GetClock, NO_EVENTS, (vr: *const u32, n: usize, v: *mut CBool));
        $crate::__fmi3_refused!($export, fmi3SetClock, NO_EVENTS, (vr: *const u32, n: usize, v: *const CBool));
        $crate::__fmi3_refused!($export, fmi3GetIntervalDecimal, NO_EVENTS, (vr: *const u32, n: usize, v: *mut f64, q: *mut i32));
        $crate::__fmi3_refused!($export, fmi3GetIntervalFraction, NO_EVENTS, (vr: *const u32, n: usize, v: *mut u64, r: *mut u64, q: *mut i32));
        $crate::__fmi3_refused!($export, fmi3GetShiftDecimal, NO_EVENTS, (vr: *const u32, n: usize, v: *mut f64));
        $crate::__fmi3_refused!($export, fmi3GetShiftFraction, NO_EVENTS, (vr: *const u32, n: usize, v: *mut u64, r: *mut u64));
        $crate::__fmi3_refused!($export, fmi3SetIntervalDecimal, NO_EVENTS, (vr: *const u32, n: usize, v: *const f64));
        $crate::__fmi3_refused!($export, fmi3SetIntervalFraction, NO_EVENTS, (vr: *const u32, n: usize, v: *const u64, r: *const u64));
        $crate::__fmi3_refused!($export, fmi3SetShiftDecimal, NO_EVENTS, (vr: *const u32, n: usize, v: *const f64));
        $crate::__fmi3_refused!($export, fmi3SetShiftFraction, NO_EVENTS, (vr: *const u32, n: usize, v: *const u64, r: *const u64));
        $crate::__fmi3_refused!($export, fmi3ActivateModelPartition, NO_EVENTS, (clock: u32, t: f64));
        $crate::__fmi3_refused!($export, fmi3GetNumberOfVariableDependencies,
            "not provided (no per-element dependencies in modelDescription.xml)", (vr: u32, n: *mut usize));
        $crate::__fmi3_refused!($export, fmi3GetVariableDependencies,
            "not provided (no per-element dependencies in modelDescription.xml)",
            (vr: u32, a: *mut usize, b: *mut u32, d: *mut usize, e: *mut i32, n: usize));
        $crate::__fmi3_refused!($export, fmi3GetDirectionalDerivative, NO_DERIVATIVES,
            (u: *const u32, nu: usize, k: *const u32, nk: usize, s: *const f64, ns: usize, v: *mut f64, nv: usize));
        $crate::__fmi3_refused!($export, fmi3GetAdjointDerivative, NO_DERIVATIVES,
            (u: *const u32, nu: usize, k: *const u32, nk: usize, s: *const f64, ns: usize, v: *mut f64, nv: usize));
        $crate::__fmi3_refused!($export, fmi3GetOutputDerivatives, NO_DERIVATIVES,
            (vr: *const u32, n: usize, o: *const i32, v: *mut f64, nv: usize));
        $crate::__fmi3_refused!($export, fmi3EnterContinuousTimeMode, NO_ME, ());
        $crate::__fmi3_refused!($export, fmi3CompletedIntegratorStep, NO_ME, (a: CBool, b: *mut CBool, d: *mut CBool));
        $crate::__fmi3_refused!($export, fmi3SetTime, NO_ME, (t: f64));
        $crate::__fmi3_refused!($export, fmi3SetContinuousStates, NO_ME, (x: *const f64, n: usize));
        $crate::__fmi3_refused!($export, fmi3GetContinuousStateDerivatives, NO_ME, (x: *mut f64, n: usize));
        $crate::__fmi3_refused!($export, fmi3GetEventIndicators, NO_ME, (x: *mut f64, n: usize));
        $crate::__fmi3_refused!($export, fmi3GetContinuousStates, NO_ME, (x: *mut f64, n: usize));
        $crate::__fmi3_refused!($export, fmi3GetNominalsOfContinuousStates, NO_ME, (x: *mut f64, n: usize));
        $crate::__fmi3_refused!($export, fmi3GetNumberOfEventIndicators, NO_ME, (n: *mut usize));
        $crate::__fmi3_refused!($export, fmi3GetNumberOfContinuousStates, NO_ME, (n: *mut usize));
    };
}
