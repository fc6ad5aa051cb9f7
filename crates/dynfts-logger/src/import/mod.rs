//! The FMI 2.0 Co-Simulation master (FMI import), used by `dynfts run`. It reaches an FMU only as any
//! master would: it unpacks the archive, parses `modelDescription.xml`, dlopens the
//! platform binary and calls its C ABI with a complete callbacks struct. It knows nothing
//! of the physics core.

pub mod archive;
pub mod description;

use crate::supervise::Call;

use description::ModelDescription;
use dynfts_fmi::types::{
    CallbackFunctions, Component, ComponentEnvironment, FmiString, Status, ValueReference,
};
use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::path::{Path, PathBuf};

/// Whether a raw status from an FMU is worse than fmi2Warning (the call failed).
pub fn failed(status: c_int) -> bool {
    status > Status::Warning as c_int
}

unsafe extern "C" {
    /// The C shim (logger_shim.c): formats with vsnprintf, then calls the sink.
    fn dynfts_fmi2_logger(
        env: ComponentEnvironment,
        instance: FmiString,
        status: c_int,
        category: FmiString,
        format: FmiString,
        ...
    );
}

type Vr = *const ValueReference;

/// What the shim hands over: see logger_shim.c.
#[repr(C)]
struct LogSink {
    deliver: extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
    context: *mut c_void,
}

/// One message the FMU logged.
#[derive(Clone, Debug, PartialEq)]
pub struct LogMessage {
    /// The instance name the FMU logged under.
    pub instance: String,
    /// The raw fmi2Status it logged with.
    pub status: c_int,
    /// The log category.
    pub category: String,
    /// The formatted message.
    pub message: String,
}

fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: the shim passes NUL-terminated strings that live for the call.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

extern "C" fn deliver(
    context: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: context is the RefCell the Instance owns, alive while it is.
        let store = unsafe { &*(context as *const RefCell<Vec<LogMessage>>) };
        if let Ok(mut v) = store.try_borrow_mut() {
            v.push(LogMessage {
                instance: text(instance),
                status,
                category: text(category),
                message: text(message),
            });
        }
    });
}

macro_rules! functions {
    ($table:ident, $standard:literal, $($name:ident : $ty:ty),* $(,)?) => {
        #[doc = concat!("The functions of a loaded ", $standard, " binary. All are resolved, as fmpy does,")]
        /// so an incomplete binary is refused up front; the logger calls a subset. Raw
        /// statuses are C ints: a foreign FMU may return any value.
        #[allow(non_snake_case, missing_docs)]
        pub struct $table { $(pub $name: $ty,)* }
        impl $table {
            /// The symbol names, in the standard's order.
            pub const SYMBOLS: &[&str] = &[$(stringify!($name)),*];
            /// Resolves every function from a dlopen handle; the error names the missing one.
            ///
            /// # Safety
            #[doc = concat!("`handle` is a live handle from `dlopen` of an ", $standard, " binary.")]
            pub unsafe fn resolve(handle: *mut c_void, so: &Path) -> Result<$table, String> {
                Ok($table { $($name: {
                    let name = CString::new(stringify!($name)).expect("no NUL");
                    // SAFETY: dlsym on a live handle.
                    let p = unsafe { libc::dlsym(handle, name.as_ptr()) };
                    if p.is_null() {
                        return Err(format!(
                            "{} does not export {} (an {} binary exports all {} functions)",
                            so.display(),
                            stringify!($name),
                            $standard,
                            $table::SYMBOLS.len()
                        ));
                    }
                    // SAFETY: the standard fixes this symbol's signature.
                    unsafe { std::mem::transmute::<*mut c_void, $ty>(p) }
                },)* })
            }
        }
    };
}

// After the macro it uses.
pub mod fmi3;

functions! {
    Functions,
    "FMI 2.0",
    fmi2GetTypesPlatform: unsafe extern "C" fn() -> *const c_char,
    fmi2GetVersion: unsafe extern "C" fn() -> *const c_char,
    fmi2SetDebugLogging: unsafe extern "C" fn(Component, c_int, usize, *const *const c_char) -> c_int,
    fmi2Instantiate: unsafe extern "C" fn(*const c_char, c_int, *const c_char, *const c_char, *const CallbackFunctions, c_int, c_int) -> Component,
    fmi2FreeInstance: unsafe extern "C" fn(Component),
    fmi2SetupExperiment: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> c_int,
    fmi2EnterInitializationMode: unsafe extern "C" fn(Component) -> c_int,
    fmi2ExitInitializationMode: unsafe extern "C" fn(Component) -> c_int,
    fmi2Terminate: unsafe extern "C" fn(Component) -> c_int,
    fmi2Reset: unsafe extern "C" fn(Component) -> c_int,
    fmi2GetReal: unsafe extern "C" fn(Component, Vr, usize, *mut f64) -> c_int,
    fmi2GetInteger: unsafe extern "C" fn(Component, Vr, usize, *mut c_int) -> c_int,
    fmi2GetBoolean: unsafe extern "C" fn(Component, Vr, usize, *mut c_int) -> c_int,
    fmi2GetString: unsafe extern "C" fn(Component, Vr, usize, *mut *const c_char) -> c_int,
    fmi2SetReal: unsafe extern "C" fn(Component, Vr, usize, *const f64) -> c_int,
    fmi2SetInteger: unsafe extern "C" fn(Component, Vr, usize, *const c_int) -> c_int,
    fmi2SetBoolean: unsafe extern "C" fn(Component, Vr, usize, *const c_int) -> c_int,
    fmi2SetString: unsafe extern "C" fn(Component, Vr, usize, *const *const c_char) -> c_int,
    fmi2GetFMUstate: unsafe extern "C" fn(Component, *mut *mut c_void) -> c_int,
    fmi2SetFMUstate: unsafe extern "C" fn(Component, *mut c_void) -> c_int,
    fmi2FreeFMUstate: unsafe extern "C" fn(Component, *mut *mut c_void) -> c_int,
    fmi2SerializedFMUstateSize: unsafe extern "C" fn(Component, *mut c_void, *mut usize) -> c_int,
    fmi2SerializeFMUstate: unsafe extern "C" fn(Component, *mut c_void, *mut c_char, usize) -> c_int,
    fmi2DeSerializeFMUstate: unsafe extern "C" fn(Component, *const c_char, usize, *mut *mut c_void) -> c_int,
    fmi2GetDirectionalDerivative: unsafe extern "C" fn(Component, Vr, usize, Vr, usize, *const f64, *mut f64) -> c_int,
    fmi2SetRealInputDerivatives: unsafe extern "C" fn(Component, Vr, usize, *const c_int, *const f64) -> c_int,
    fmi2GetRealOutputDerivatives: unsafe extern "C" fn(Component, Vr, usize, *const c_int, *mut f64) -> c_int,
    fmi2DoStep: unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int,
    fmi2CancelStep: unsafe extern "C" fn(Component) -> c_int,
    fmi2GetStatus: unsafe extern "C" fn(Component, c_int, *mut c_int) -> c_int,
    fmi2GetRealStatus: unsafe extern "C" fn(Component, c_int, *mut f64) -> c_int,
    fmi2GetIntegerStatus: unsafe extern "C" fn(Component, c_int, *mut c_int) -> c_int,
    fmi2GetBooleanStatus: unsafe extern "C" fn(Component, c_int, *mut c_int) -> c_int,
    fmi2GetStringStatus: unsafe extern "C" fn(Component, c_int, *mut *const c_char) -> c_int,
}

/// An unpacked FMU with its binary loaded.
pub struct Fmu {
    /// The parsed model description.
    pub description: ModelDescription,
    /// The model description's text, as in the archive.
    pub description_xml: String,
    f: Functions,
    handle: *mut c_void,
    dir: PathBuf,
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: every instance borrowed this Fmu and is gone by now.
        unsafe { libc::dlclose(self.handle) };
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

impl Fmu {
    /// Unpacks and loads the FMU at `path`; errors name the problem (the caller names the
    /// file).
    pub fn load(path: &Path) -> Result<Fmu, String> {
        Fmu::load_within(path, &mut archive::Budget::default())
    }

    /// [`Fmu::load`] within what is left of `budget` (an SSP's FMUs share the SSP's).
    pub fn load_within(path: &Path, budget: &mut archive::Budget) -> Result<Fmu, String> {
        static COUNTER: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("dynfts-fmu-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        let fail = |m: String| {
            let _ = std::fs::remove_dir_all(&dir);
            m
        };
        let mut zip = archive::Archive::open(path, "FMU").map_err(fail)?;
        // The description first: an FMU that is not what this master runs is refused
        // before anything is unpacked.
        let xml = zip
            .text("modelDescription.xml", budget)
            .map_err(fail)?
            .ok_or_else(|| fail("has no readable modelDescription.xml (no such entry)".into()))?;
        let description = ModelDescription::parse(&xml)
            .map_err(|m| fail(format!("modelDescription.xml: {m}")))?;
        let id = description
            .model_identifier
            .clone()
            .ok_or_else(|| fail("modelDescription.xml declares no <CoSimulation> interface; this master runs Co-Simulation FMUs".into()))?;
        archive::check_model_identifier(&id)
            .map_err(|m| fail(format!("modelDescription.xml: {m}")))?;
        zip.extract(&dir, budget).map_err(fail)?;
        let platform = if cfg!(target_os = "linux") && cfg!(target_pointer_width = "64") {
            "linux64"
        } else {
            "unsupported"
        };
        let so = dir.join("binaries").join(platform).join(format!("{id}.so"));
        match std::fs::symlink_metadata(&so) {
            Ok(m) if m.is_file() => {}
            _ => {
                return Err(fail(format!(
                    "has no binary for this platform (expected binaries/{platform}/{id}.so)"
                )));
            }
        }
        archive::check_elf(&so).map_err(|m| fail(format!("binaries/{platform}/{id}.so {m}")))?;
        let c =
            CString::new(so.to_string_lossy().as_bytes()).map_err(|_| fail("bad path".into()))?;
        // SAFETY: loading a library runs its initialisers; an FMU is trusted code here.
        let handle = watched(Call::Load, || unsafe {
            libc::dlopen(c.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL)
        });
        if handle.is_null() {
            // SAFETY: dlerror returns a static C string or NULL.
            let why = text(unsafe { libc::dlerror() });
            return Err(fail(format!(
                "cannot load binaries/{platform}/{id}.so: {why}"
            )));
        }
        // SAFETY: handle was just returned by dlopen.
        let f = match unsafe { Functions::resolve(handle, &so) } {
            Ok(f) => f,
            Err(m) => {
                unsafe { libc::dlclose(handle) };
                return Err(fail(m));
            }
        };
        // SAFETY: a resolved FMI 2.0 function without arguments.
        let platform_types = text(watched(Call::Get, || unsafe { (f.fmi2GetTypesPlatform)() }));
        if platform_types != "default" {
            unsafe { libc::dlclose(handle) };
            return Err(fail(format!(
                "fmi2GetTypesPlatform returned '{}', not \"default\": its binary uses other \
                 FMI types than this master's standard ones",
                archive::escaped(&platform_types)
            )));
        }
        Ok(Fmu {
            description,
            description_xml: xml,
            f,
            handle,
            dir,
        })
    }

    /// Instantiates for Co-Simulation; the FMU's log messages gather in the instance.
    pub fn instantiate(&self, name: &str, logging_on: bool) -> Result<Instance<'_>, String> {
        let log = Box::new(RefCell::new(Vec::new()));
        let sink = Box::new(LogSink {
            deliver,
            context: &*log as *const RefCell<Vec<LogMessage>> as *mut c_void,
        });
        // FMI 2.0 lets an FMU keep the callbacks pointer (the classic FMU SDK does): the
        // struct lives, boxed, as long as the instance.
        let callbacks = Box::new(CallbackFunctions {
            logger: Some(dynfts_fmi2_logger),
            // The classic FMU SDK allocates its instance through these.
            allocate_memory: Some(libc::calloc),
            free_memory: Some(libc::free),
            step_finished: None,
            component_environment: &*sink as *const LogSink as ComponentEnvironment,
        });
        let n = CString::new(name).map_err(|_| "instance name contains NUL")?;
        let guid = CString::new(self.description.guid.as_str()).map_err(|_| "GUID contains NUL")?;
        let resources = CString::new(format!("file://{}/resources", self.dir.display()))
            .map_err(|_| "bad path")?;
        // SAFETY: all pointers are valid for the call; the callbacks and the sink live as
        // long as the instance.
        let c = watched(Call::Instantiate, || unsafe {
            (self.f.fmi2Instantiate)(
                n.as_ptr(),
                1,
                guid.as_ptr(),
                resources.as_ptr(),
                &*callbacks,
                0,
                logging_on as c_int,
            )
        });
        let inst = Instance {
            fmu: self,
            c,
            log,
            _sink: sink,
            _callbacks: callbacks,
        };
        if c.is_null() {
            let why: Vec<String> = inst.take_log().into_iter().map(|m| m.message).collect();
            return Err(format!(
                "fmi2Instantiate returned NULL: {}",
                if why.is_empty() {
                    "no reason logged".into()
                } else {
                    why.join("; ")
                }
            ));
        }
        Ok(inst)
    }
}

/// One FMU instance. Every call returns the raw fmi2Status; `check` turns a status
/// worse than Warning into an error that names the call.
pub struct Instance<'a> {
    fmu: &'a Fmu,
    c: Component,
    log: Box<RefCell<Vec<LogMessage>>>,
    _sink: Box<LogSink>,
    /// Freed after fmi2FreeInstance (fields drop after `Drop::drop`).
    _callbacks: Box<CallbackFunctions>,
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        if !self.c.is_null() {
            // SAFETY: c came from fmi2Instantiate and is freed once.
            watched(Call::FreeInstance, || unsafe {
                (self.fmu.f.fmi2FreeInstance)(self.c)
            });
        }
    }
}

/// Runs one FMU call under the supervisor's watch (a hang in it can be timed out).
#[inline]
fn watched<R>(call: Call, f: impl FnOnce() -> R) -> R {
    crate::supervise::enter(call);
    let r = f();
    crate::supervise::leave();
    r
}

/// Ok for OK and Warning, else an error naming the call and the status.
pub fn check(call: &str, status: c_int) -> Result<c_int, String> {
    if failed(status) {
        Err(format!("{call} returned {}", Status::raw_name(status)))
    } else {
        Ok(status)
    }
}

impl Instance<'_> {
    /// Messages logged since the last call.
    pub fn take_log(&self) -> Vec<LogMessage> {
        std::mem::take(&mut *self.log.borrow_mut())
    }

    /// fmi2SetupExperiment from `start` \[s\], with a stop time if given; the raw status.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> c_int {
        watched(Call::SetupExperiment, || unsafe {
            (self.fmu.f.fmi2SetupExperiment)(
                self.c,
                0,
                0.0,
                start,
                stop.is_some() as c_int,
                stop.unwrap_or(0.0),
            )
        })
    }
    /// fmi2EnterInitializationMode; the raw status.
    pub fn enter_initialization_mode(&mut self) -> c_int {
        watched(Call::EnterInitializationMode, || unsafe {
            (self.fmu.f.fmi2EnterInitializationMode)(self.c)
        })
    }
    /// fmi2ExitInitializationMode; the raw status.
    pub fn exit_initialization_mode(&mut self) -> c_int {
        watched(Call::ExitInitializationMode, || unsafe {
            (self.fmu.f.fmi2ExitInitializationMode)(self.c)
        })
    }
    /// fmi2Terminate; the raw status.
    pub fn terminate(&mut self) -> c_int {
        watched(Call::Terminate, || unsafe {
            (self.fmu.f.fmi2Terminate)(self.c)
        })
    }
    /// fmi2DoStep from `t` over `h` \[s\]; the raw status.
    pub fn do_step(&mut self, t: f64, h: f64) -> c_int {
        watched(Call::DoStep, || unsafe {
            (self.fmu.f.fmi2DoStep)(self.c, t, h, 1)
        })
    }
    /// fmi2SetReal of `v` on `vr`; the raw status.
    pub fn set_real(&mut self, vr: &[u32], v: &[f64]) -> c_int {
        watched(Call::Set, || unsafe {
            (self.fmu.f.fmi2SetReal)(self.c, vr.as_ptr(), vr.len().min(v.len()), v.as_ptr())
        })
    }
    /// fmi2SetRealInputDerivatives of the `order`-th derivatives `v` on `vr`; the raw status.
    pub fn set_real_input_derivatives(&mut self, vr: &[u32], order: &[c_int], v: &[f64]) -> c_int {
        let n = vr.len().min(order.len()).min(v.len());
        watched(Call::SetRealInputDerivatives, || unsafe {
            (self.fmu.f.fmi2SetRealInputDerivatives)(
                self.c,
                vr.as_ptr(),
                n,
                order.as_ptr(),
                v.as_ptr(),
            )
        })
    }
    /// fmi2SetInteger of `v` on `vr`; the raw status.
    pub fn set_integer(&mut self, vr: &[u32], v: &[c_int]) -> c_int {
        watched(Call::Set, || unsafe {
            (self.fmu.f.fmi2SetInteger)(self.c, vr.as_ptr(), vr.len().min(v.len()), v.as_ptr())
        })
    }
    /// fmi2SetBoolean of `v` (0 or 1) on `vr`; the raw status.
    pub fn set_boolean(&mut self, vr: &[u32], v: &[c_int]) -> c_int {
        watched(Call::Set, || unsafe {
            (self.fmu.f.fmi2SetBoolean)(self.c, vr.as_ptr(), vr.len().min(v.len()), v.as_ptr())
        })
    }
    /// fmi2SetString of `v` on `vr`; the raw status.
    pub fn set_string(&mut self, vr: &[u32], v: &[CString]) -> c_int {
        let ptrs: Vec<*const c_char> = v.iter().map(|s| s.as_ptr()).collect();
        watched(Call::Set, || unsafe {
            (self.fmu.f.fmi2SetString)(self.c, vr.as_ptr(), vr.len().min(ptrs.len()), ptrs.as_ptr())
        })
    }
    /// fmi2GetReal of `vr` into `out`; the raw status.
    pub fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> c_int {
        watched(Call::Get, || unsafe {
            (self.fmu.f.fmi2GetReal)(
                self.c,
                vr.as_ptr(),
                vr.len().min(out.len()),
                out.as_mut_ptr(),
            )
        })
    }
    /// fmi2GetInteger of `vr` into `out`; the raw status.
    pub fn get_integer(&mut self, vr: &[u32], out: &mut [c_int]) -> c_int {
        watched(Call::Get, || unsafe {
            (self.fmu.f.fmi2GetInteger)(
                self.c,
                vr.as_ptr(),
                vr.len().min(out.len()),
                out.as_mut_ptr(),
            )
        })
    }
    /// fmi2GetString of one variable, copied (the FMU's pointer lives until its next call).
    pub fn get_string(&mut self, vr: u32) -> Result<String, String> {
        let mut p: *const c_char = std::ptr::null();
        // SAFETY: one value reference, one writable pointer.
        let s = watched(Call::Get, || unsafe {
            (self.fmu.f.fmi2GetString)(self.c, &vr, 1, &mut p)
        });
        check("fmi2GetString", s)?;
        Ok(text(p))
    }

    /// fmi2GetBoolean of `vr` into `out`; the raw status.
    /// fmi2GetBooleanStatus(fmi2Terminated): whether the FMU has ended the simulation
    /// (after an fmi2DoStep that returned fmi2Discard); false when it cannot say.
    pub fn terminated(&mut self) -> bool {
        const FMI2_TERMINATED: c_int = 3;
        let mut value: c_int = 0;
        let s = watched(Call::Get, || unsafe {
            (self.fmu.f.fmi2GetBooleanStatus)(self.c, FMI2_TERMINATED, &mut value)
        });
        s == Status::Ok as c_int && value != 0
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime) \[s\], where the FMU says it got to.
    pub fn last_successful_time(&mut self) -> Option<f64> {
        const FMI2_LAST_SUCCESSFUL_TIME: c_int = 2;
        let mut value = f64::NAN;
        let s = watched(Call::Get, || unsafe {
            (self.fmu.f.fmi2GetRealStatus)(self.c, FMI2_LAST_SUCCESSFUL_TIME, &mut value)
        });
        (s == Status::Ok as c_int && value.is_finite()).then_some(value)
    }

    /// fmi2GetBoolean of `vr` into `out` (FMI's Booleans are C ints); the raw fmi2Status.
    pub fn get_boolean(&mut self, vr: &[u32], out: &mut [c_int]) -> c_int {
        watched(Call::Get, || unsafe {
            (self.fmu.f.fmi2GetBoolean)(
                self.c,
                vr.as_ptr(),
                vr.len().min(out.len()),
                out.as_mut_ptr(),
            )
        })
    }
}
