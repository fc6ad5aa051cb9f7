//! The FMI 2.0 and 3.0 Co-Simulation master (FMI import), used by `dynfts run`. It reaches an FMU only as any
//! master would: it unpacks the archive, parses `modelDescription.xml`, dlopens the
//! platform binary and calls its C ABI with a complete callbacks struct. It knows nothing
//! of the physics core.

pub mod archive;
pub mod description;
pub mod description3;
pub mod scalar3;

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

impl ModelDescription {
    /// Parses an FMI 2.0 or 3.0 description (by its fmiVersion); errors say what is missing or malformed and where.
    ///
    /// ```
    /// use dynfts_logger::import::description::ModelDescription;
    /// let xml = r#"<fmiModelDescription fmiVersion="2.0" modelName="Gain" guid="{1}">
    ///   <CoSimulation modelIdentifier="Gain" canHandleVariableCommunicationStepSize="true"/>
    ///   <DefaultExperiment startTime="0" stopTime="2" stepSize="0.01"/>
    ///   <ModelVariables>
    ///     <ScalarVariable name="u" valueReference="1" causality="input">
    ///       <Real start="0" unit="N"/></ScalarVariable>
    ///     <ScalarVariable name="y" valueReference="2" causality="output"><Real/></ScalarVariable>
    ///   </ModelVariables>
    /// </fmiModelDescription>"#;
    /// let md = ModelDescription::parse(xml).unwrap();
    /// assert_eq!(md.model_identifier.as_deref(), Some("Gain"));
    /// assert_eq!((md.default_stop, md.default_step), (Some(2.0), Some(0.01)));
    /// assert_eq!(md.variable("u").unwrap().unit.as_deref(), Some("N"));
    /// // FMI 1.0 is named, not mistaken for a broken 2.0 file.
    /// let v1 = xml.replace("fmiVersion=\"2.0\"", "fmiVersion=\"1.0\"");
    /// let e = ModelDescription::parse(&v1).unwrap_err();
    /// assert!(e.contains("fmiVersion is '1.0'") && e.contains("FMI 2.0 and 3.0"), "{e}");
    /// ```
    pub fn parse(xml: &str) -> Result<ModelDescription, String> {
        if description::fmi_version(xml).is_some_and(|v| v.starts_with("3.")) {
            description3::parse(xml)
        } else {
            ModelDescription::parse_fmi2(xml)
        }
    }
}

/// The functions of the standard an FMU's binary follows (held inline: one per FMU).
#[allow(clippy::large_enum_variant)]
enum Api {
    Fmi2(Functions),
    Fmi3(fmi3::Functions3),
}

/// An unpacked FMU with its binary loaded.
pub struct Fmu {
    /// The parsed model description.
    pub description: ModelDescription,
    /// The model description's text, as in the archive.
    pub description_xml: String,
    api: Api,
    handle: *mut c_void,
    dir: PathBuf,
}

/// Why this master cannot run an FMI 3.0 description (clocks, Scheduled Execution), or
/// None.
fn needs_what_is_missing(md: &ModelDescription) -> Option<String> {
    let only_scheduled = md.scheduled_execution && md.model_identifier.is_none();
    if !only_scheduled && md.clocks.is_empty() && md.clocked.is_empty() {
        return None;
    }
    let mut what = Vec::new();
    if only_scheduled {
        what.push("only a <ScheduledExecution> interface (no <CoSimulation>)".to_string());
    }
    if !md.clocks.is_empty() {
        what.push(format!("the Clock variables {}", md.clocks.join(", ")));
    }
    if !md.clocked.is_empty() {
        what.push(format!(
            "variables ticking with clocks: {}",
            md.clocked.join(", ")
        ));
    }
    Some(format!(
        "modelDescription.xml declares {}; this master steps FMI 3.0 Co-Simulation without \
         event mode and has neither clocks nor Scheduled Execution: run this FMU in a master \
         that ticks clocks",
        what.join("; ")
    ))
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
        if let Some(why) = needs_what_is_missing(&description) {
            return Err(fail(why));
        }
        let fmi3 = description.fmi_version.starts_with("3.");
        let id = description
            .model_identifier
            .clone()
            .ok_or_else(|| fail("modelDescription.xml declares no <CoSimulation> interface; this master runs Co-Simulation FMUs".into()))?;
        archive::check_model_identifier(&id)
            .map_err(|m| fail(format!("modelDescription.xml: {m}")))?;
        zip.extract(&dir, budget).map_err(fail)?;
        // FMI 3.0 names platforms by architecture and OS.
        let platform = match (
            cfg!(target_os = "linux") && cfg!(target_pointer_width = "64"),
            fmi3,
        ) {
            (true, false) => "linux64",
            (true, true) if cfg!(target_arch = "x86_64") => "x86_64-linux",
            (true, true) if cfg!(target_arch = "aarch64") => "aarch64-linux",
            _ => "unsupported",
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
        let refuse = |m: String| {
            // SAFETY: handle came from dlopen and nothing of it is in use.
            unsafe { libc::dlclose(handle) };
            fail(m)
        };
        let api = if fmi3 {
            // SAFETY: handle was just returned by dlopen.
            let f = unsafe { fmi3::Functions3::resolve(handle, &so) }.map_err(refuse)?;
            // SAFETY: a resolved FMI 3.0 function without arguments.
            let version = text(watched(Call::Get, || unsafe { (f.fmi3GetVersion)() }));
            if !version.starts_with("3.") {
                return Err(refuse(format!(
                    "fmi3GetVersion returned '{}': its binary is not the FMI 3.0 one its \
                     modelDescription.xml declares",
                    archive::escaped(&version)
                )));
            }
            Api::Fmi3(f)
        } else {
            // SAFETY: handle was just returned by dlopen.
            let f = unsafe { Functions::resolve(handle, &so) }.map_err(refuse)?;
            // SAFETY: a resolved FMI 2.0 function without arguments.
            let platform_types = text(watched(Call::Get, || unsafe { (f.fmi2GetTypesPlatform)() }));
            if platform_types != "default" {
                return Err(refuse(format!(
                    "fmi2GetTypesPlatform returned '{}', not \"default\": its binary uses other \
                     FMI types than this master's standard ones",
                    archive::escaped(&platform_types)
                )));
            }
            Api::Fmi2(f)
        };
        Ok(Fmu {
            description,
            description_xml: xml,
            api,
            handle,
            dir,
        })
    }

    /// Whether the FMU follows FMI 3.0.
    pub fn is_fmi3(&self) -> bool {
        matches!(self.api, Api::Fmi3(_))
    }

    /// Instantiates for Co-Simulation; the FMU's log messages gather in the instance.
    pub fn instantiate(&self, name: &str, logging_on: bool) -> Result<Instance<'_>, String> {
        let log = Box::new(RefCell::new(Vec::new()));
        let f = match &self.api {
            Api::Fmi3(f) => f,
            Api::Fmi2(f) => return self.instantiate2(f, name, logging_on, log),
        };
        let n = CString::new(name).map_err(|_| "instance name contains NUL")?;
        let token = CString::new(self.description.guid.as_str())
            .map_err(|_| "instantiationToken contains NUL")?;
        // FMI 3.0 takes the resources directory as a path with a trailing separator.
        let resources =
            CString::new(format!("{}/resources/", self.dir.display())).map_err(|_| "bad path")?;
        let mut state = Box::new(fmi3::State3::new(name, &log));
        let env = &mut *state.env as *mut fmi3::Env3 as *mut c_void;
        // SAFETY: all pointers are valid for the call; the environment and the log live as
        // long as the instance. No event mode, no early return, no intermediate update.
        let c = watched(Call::Instantiate, || unsafe {
            (f.fmi3InstantiateCoSimulation)(
                n.as_ptr(),
                token.as_ptr(),
                resources.as_ptr(),
                0,
                logging_on as u8,
                0,
                0,
                std::ptr::null(),
                0,
                env,
                Some(fmi3::log_message),
                std::ptr::null(),
            )
        });
        let inst = Instance {
            fmu: self,
            c,
            log,
            glue: Glue::Fmi3(state),
        };
        if c.is_null() {
            return Err(inst.null_instance("fmi3InstantiateCoSimulation"));
        }
        Ok(inst)
    }

    fn instantiate2(
        &self,
        f: &Functions,
        name: &str,
        logging_on: bool,
        log: Box<RefCell<Vec<LogMessage>>>,
    ) -> Result<Instance<'_>, String> {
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
            (f.fmi2Instantiate)(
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
            glue: Glue::Fmi2 {
                _sink: sink,
                _callbacks: callbacks,
            },
        };
        if c.is_null() {
            return Err(inst.null_instance("fmi2Instantiate"));
        }
        Ok(inst)
    }
}

/// What an instance keeps for its standard's glue.
enum Glue {
    Fmi2 {
        _sink: Box<LogSink>,
        /// Freed after fmi2FreeInstance (fields drop after `Drop::drop`).
        _callbacks: Box<CallbackFunctions>,
    },
    Fmi3(Box<fmi3::State3>),
}

/// One FMU instance, of either standard. Every call returns the raw status (FMI 2.0's
/// and 3.0's share their values); `check` turns a status worse than Warning into an
/// error that names the call. Under FMI 3.0 a value reference is a scalar's handle (see
/// [`description3`]) and the numeric getters and setters take any numeric type as f64.
pub struct Instance<'a> {
    fmu: &'a Fmu,
    c: Component,
    log: Box<RefCell<Vec<LogMessage>>>,
    glue: Glue,
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        if !self.c.is_null() {
            // SAFETY: c came from the instantiate call and is freed once.
            watched(Call::FreeInstance, || unsafe {
                match &self.fmu.api {
                    Api::Fmi2(f) => (f.fmi2FreeInstance)(self.c),
                    Api::Fmi3(f) => (f.fmi3FreeInstance)(self.c),
                }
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

/// The instance's standard's functions: FMI 2.0's, or FMI 3.0's with its state.
enum Side<'s> {
    V2(&'s Functions),
    V3(&'s fmi3::Functions3, &'s mut fmi3::State3),
}

impl Instance<'_> {
    fn side(&mut self) -> Side<'_> {
        match (&self.fmu.api, &mut self.glue) {
            (Api::Fmi3(f), Glue::Fmi3(st)) => Side::V3(f, st),
            (Api::Fmi2(f), _) => Side::V2(f),
            (Api::Fmi3(_), Glue::Fmi2 { .. }) => unreachable!("instantiated by its standard"),
        }
    }

    fn null_instance(&self, call: &str) -> String {
        let why: Vec<String> = self.take_log().into_iter().map(|m| m.message).collect();
        format!(
            "{call} returned NULL: {}",
            if why.is_empty() {
                "no reason logged".into()
            } else {
                why.join("; ")
            }
        )
    }

    /// Whether the instance follows FMI 3.0.
    pub fn is_fmi3(&self) -> bool {
        self.fmu.is_fmi3()
    }

    /// The standard's name of a call: `fmi2DoStep` or `fmi3DoStep` for "DoStep".
    pub fn call_name(&self, call: &str) -> String {
        format!("fmi{}{call}", if self.is_fmi3() { 3 } else { 2 })
    }

    /// Messages logged since the last call.
    pub fn take_log(&self) -> Vec<LogMessage> {
        std::mem::take(&mut *self.log.borrow_mut())
    }

    /// fmi2SetupExperiment from `start` \[s\], with a stop time if given; the raw status.
    /// FMI 3.0 has no such call: the experiment is kept for fmi3EnterInitializationMode.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> c_int {
        let c = self.c;
        match self.side() {
            Side::V2(f) => watched(Call::SetupExperiment, || unsafe {
                (f.fmi2SetupExperiment)(
                    c,
                    0,
                    0.0,
                    start,
                    stop.is_some() as c_int,
                    stop.unwrap_or(0.0),
                )
            }),
            Side::V3(_, st) => {
                (st.start, st.stop) = (start, stop);
                Status::Ok as c_int
            }
        }
    }
    /// fmi2EnterInitializationMode (fmi3EnterInitializationMode with the experiment);
    /// the raw status.
    pub fn enter_initialization_mode(&mut self) -> c_int {
        let c = self.c;
        watched(Call::EnterInitializationMode, || match self.side() {
            Side::V2(f) => unsafe { (f.fmi2EnterInitializationMode)(c) },
            Side::V3(f, st) => unsafe {
                (f.fmi3EnterInitializationMode)(
                    c,
                    0,
                    0.0,
                    st.start,
                    st.stop.is_some() as u8,
                    st.stop.unwrap_or(0.0),
                )
            },
        })
    }
    /// fmi2ExitInitializationMode; the raw status.
    pub fn exit_initialization_mode(&mut self) -> c_int {
        let c = self.c;
        watched(Call::ExitInitializationMode, || match self.side() {
            Side::V2(f) => unsafe { (f.fmi2ExitInitializationMode)(c) },
            Side::V3(f, _) => unsafe { (f.fmi3ExitInitializationMode)(c) },
        })
    }
    /// fmi2Terminate; the raw status.
    pub fn terminate(&mut self) -> c_int {
        let c = self.c;
        watched(Call::Terminate, || match self.side() {
            Side::V2(f) => unsafe { (f.fmi2Terminate)(c) },
            Side::V3(f, _) => unsafe { (f.fmi3Terminate)(c) },
        })
    }
    /// fmi2DoStep from `t` over `h` \[s\]; the raw status. An FMI 3.0 step that sets
    /// terminateSimulation returns fmi3Discard here, so that both standards' ends by the
    /// FMU read alike ([`Instance::terminated`]).
    pub fn do_step(&mut self, t: f64, h: f64) -> c_int {
        let c = self.c;
        watched(Call::DoStep, || match self.side() {
            Side::V2(f) => unsafe { (f.fmi2DoStep)(c, t, h, 1) },
            Side::V3(f, st) => {
                let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, f64::NAN);
                // SAFETY: four writable out-parameters.
                let s = unsafe {
                    (f.fmi3DoStep)(
                        c,
                        t,
                        h,
                        1,
                        &mut event,
                        &mut terminate,
                        &mut early,
                        &mut last,
                    )
                };
                st.terminated = terminate != 0;
                st.last_time = last.is_finite().then_some(last);
                if st.terminated && !failed(s) {
                    Status::Discard as c_int
                } else {
                    s
                }
            }
        })
    }
    /// fmi2SetReal of `v` on `vr`; the raw status. Under FMI 3.0, any numeric type.
    pub fn set_real(&mut self, vr: &[u32], v: &[f64]) -> c_int {
        let c = self.c;
        let vars = &self.fmu.description.variables;
        watched(Call::Set, || match self.side() {
            Side::V2(f) => unsafe {
                (f.fmi2SetReal)(c, vr.as_ptr(), vr.len().min(v.len()), v.as_ptr())
            },
            Side::V3(f, st) => fmi3::set(f, c, vars, st, vr, v),
        })
    }
    /// fmi2SetRealInputDerivatives of the `order`-th derivatives `v` on `vr`; the raw
    /// status. FMI 3.0 Co-Simulation has no input derivatives: fmi3Error.
    pub fn set_real_input_derivatives(&mut self, vr: &[u32], order: &[c_int], v: &[f64]) -> c_int {
        let n = vr.len().min(order.len()).min(v.len());
        let c = self.c;
        watched(Call::SetRealInputDerivatives, || match self.side() {
            Side::V2(f) => unsafe {
                (f.fmi2SetRealInputDerivatives)(c, vr.as_ptr(), n, order.as_ptr(), v.as_ptr())
            },
            Side::V3(..) => Status::Error as c_int,
        })
    }
    /// fmi2SetInteger of `v` on `vr`; the raw status.
    pub fn set_integer(&mut self, vr: &[u32], v: &[c_int]) -> c_int {
        let c = self.c;
        let vars = &self.fmu.description.variables;
        watched(Call::Set, || match self.side() {
            Side::V2(f) => unsafe {
                (f.fmi2SetInteger)(c, vr.as_ptr(), vr.len().min(v.len()), v.as_ptr())
            },
            Side::V3(f, st) => {
                let x: Vec<f64> = v.iter().map(|&i| i as f64).collect();
                fmi3::set(f, c, vars, st, vr, &x)
            }
        })
    }
    /// fmi2SetBoolean of `v` (0 or 1) on `vr`; the raw status.
    pub fn set_boolean(&mut self, vr: &[u32], v: &[c_int]) -> c_int {
        let c = self.c;
        let vars = &self.fmu.description.variables;
        watched(Call::Set, || match self.side() {
            Side::V2(f) => unsafe {
                (f.fmi2SetBoolean)(c, vr.as_ptr(), vr.len().min(v.len()), v.as_ptr())
            },
            Side::V3(f, st) => {
                let x: Vec<f64> = v.iter().map(|&i| (i != 0) as u8 as f64).collect();
                fmi3::set(f, c, vars, st, vr, &x)
            }
        })
    }
    /// fmi2SetString of `v` on `vr`; the raw status. Under FMI 3.0 a Binary takes its
    /// bytes in hex.
    pub fn set_string(&mut self, vr: &[u32], v: &[CString]) -> c_int {
        let c = self.c;
        let vars = &self.fmu.description.variables;
        watched(Call::Set, || match self.side() {
            Side::V2(f) => {
                let ptrs: Vec<*const c_char> = v.iter().map(|s| s.as_ptr()).collect();
                unsafe {
                    (f.fmi2SetString)(c, vr.as_ptr(), vr.len().min(ptrs.len()), ptrs.as_ptr())
                }
            }
            Side::V3(f, _) => {
                let mut worst = Status::Ok as c_int;
                for (h, value) in vr.iter().zip(v) {
                    let Some(s) = vars.get(*h as usize).and_then(|v| v.fmi3) else {
                        return Status::Error as c_int;
                    };
                    worst = worst.max(fmi3::set_text(f, c, s, value));
                }
                worst
            }
        })
    }
    /// fmi2GetReal of `vr` into `out`; the raw status. Under FMI 3.0, any numeric type
    /// (integers beyond 2^53 round to the nearest double).
    pub fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> c_int {
        let c = self.c;
        let vars = &self.fmu.description.variables;
        watched(Call::Get, || match self.side() {
            Side::V2(f) => unsafe {
                (f.fmi2GetReal)(c, vr.as_ptr(), vr.len().min(out.len()), out.as_mut_ptr())
            },
            Side::V3(f, st) => fmi3::get(f, c, vars, st, vr, out),
        })
    }
    /// fmi2GetInteger of `vr` into `out`; the raw status.
    pub fn get_integer(&mut self, vr: &[u32], out: &mut [c_int]) -> c_int {
        let c = self.c;
        let vars = &self.fmu.description.variables;
        watched(Call::Get, || match self.side() {
            Side::V2(f) => unsafe {
                (f.fmi2GetInteger)(c, vr.as_ptr(), vr.len().min(out.len()), out.as_mut_ptr())
            },
            Side::V3(f, st) => {
                let mut x = vec![0.0; vr.len().min(out.len())];
                let s = fmi3::get(f, c, vars, st, vr, &mut x);
                for (o, x) in out.iter_mut().zip(&x) {
                    *o = *x as c_int;
                }
                s
            }
        })
    }
    /// fmi2GetString of one variable, copied (the FMU's pointer lives until its next call).
    /// Under FMI 3.0 a Binary reads as its length and bytes in hex.
    pub fn get_string(&mut self, vr: u32) -> Result<String, String> {
        let c = self.c;
        let vars = &self.fmu.description.variables;
        match self.side() {
            Side::V2(f) => {
                let mut p: *const c_char = std::ptr::null();
                // SAFETY: one value reference, one writable pointer.
                let s = watched(Call::Get, || unsafe {
                    (f.fmi2GetString)(c, &vr, 1, &mut p)
                });
                check("fmi2GetString", s)?;
                Ok(text(p))
            }
            Side::V3(f, _) => {
                let s = vars
                    .get(vr as usize)
                    .and_then(|v| v.fmi3)
                    .ok_or_else(|| format!("no FMI 3.0 variable has handle {vr}"))?;
                watched(Call::Get, || fmi3::get_text(f, c, s))
            }
        }
    }

    /// fmi2GetBooleanStatus(fmi2Terminated): whether the FMU has ended the simulation
    /// (after an fmi2DoStep that returned fmi2Discard); false when it cannot say. Under
    /// FMI 3.0, the last fmi3DoStep's terminateSimulation.
    pub fn terminated(&mut self) -> bool {
        const FMI2_TERMINATED: c_int = 3;
        let c = self.c;
        match self.side() {
            Side::V2(f) => {
                let mut value: c_int = 0;
                let s = watched(Call::Get, || unsafe {
                    (f.fmi2GetBooleanStatus)(c, FMI2_TERMINATED, &mut value)
                });
                s == Status::Ok as c_int && value != 0
            }
            Side::V3(_, st) => st.terminated,
        }
    }

    /// How the FMU said it ended: the standard's words for [`Instance::terminated`].
    pub fn end_words(&self) -> &'static str {
        if self.is_fmi3() {
            "set terminateSimulation"
        } else {
            "returned fmi2Discard with fmi2Terminated"
        }
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime) \[s\], where the FMU says it got to
    /// (FMI 3.0: the last fmi3DoStep's lastSuccessfulTime).
    pub fn last_successful_time(&mut self) -> Option<f64> {
        const FMI2_LAST_SUCCESSFUL_TIME: c_int = 2;
        let c = self.c;
        match self.side() {
            Side::V2(f) => {
                let mut value = f64::NAN;
                let s = watched(Call::Get, || unsafe {
                    (f.fmi2GetRealStatus)(c, FMI2_LAST_SUCCESSFUL_TIME, &mut value)
                });
                (s == Status::Ok as c_int && value.is_finite()).then_some(value)
            }
            Side::V3(_, st) => st.last_time,
        }
    }

    /// fmi2GetBoolean of `vr` into `out` (FMI's Booleans are C ints); the raw fmi2Status.
    pub fn get_boolean(&mut self, vr: &[u32], out: &mut [c_int]) -> c_int {
        let c = self.c;
        let vars = &self.fmu.description.variables;
        watched(Call::Get, || match self.side() {
            Side::V2(f) => unsafe {
                (f.fmi2GetBoolean)(c, vr.as_ptr(), vr.len().min(out.len()), out.as_mut_ptr())
            },
            Side::V3(f, st) => {
                let mut x = vec![0.0; vr.len().min(out.len())];
                let s = fmi3::get(f, c, vars, st, vr, &mut x);
                for (o, x) in out.iter_mut().zip(&x) {
                    *o = (*x != 0.0) as c_int;
                }
                s
            }
        })
    }
}
