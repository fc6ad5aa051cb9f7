//! A minimal FMI 2.0 master for the tests: builds and unpacks the packaged FMU, dlopens
//! its binary through libc, resolves all 34 functions, and logs through a C shim with a
//! real C-variadic logger (compiled here with the system C compiler).
#![allow(dead_code, non_snake_case, clippy::missing_safety_doc)]

use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub type Component = *mut c_void;
pub type Status = c_int;
pub const OK: Status = 0;
pub const WARNING: Status = 1;
pub const DISCARD: Status = 2;
pub const ERROR: Status = 3;

pub const GUID: &str = "{5f3c8a2e-9b1d-4e67-a0c4-d7f1e2b3c4a5}";
pub mod vr {
    pub const LENGTH: u32 = 1;
    pub const EI: u32 = 2;
    pub const MASS: u32 = 3;
    pub const DAMPING: u32 = 4;
    pub const H: u32 = 5;
    pub const C: u32 = 6;
    pub const MODES: u32 = 7;
    pub const ALPHA: u32 = 8;
    pub const STRAIN: u32 = 9;
    pub const FORCE: u32 = 10;
    pub const FORCE_QS: u32 = 11;
    pub const SIGMA_MIN: u32 = 12;
    pub const MINIMUM_PHASE: u32 = 13;
    pub const F1: u32 = 14;
    pub const Q1: u32 = 100;
}

#[repr(C)]
#[derive(Clone, Copy)]
pub struct Callbacks {
    pub logger: *const c_void,
    pub allocate: *const c_void,
    pub free: *const c_void,
    pub step_finished: *const c_void,
    pub env: *mut c_void,
}

/// Where the shim logger appends `name|status|category|message\n`.
#[repr(C)]
pub struct Sink {
    pub buf: [u8; 1 << 16],
    pub len: usize,
    pub calls: c_int,
}

impl Sink {
    pub fn new() -> Box<Sink> {
        Box::new(Sink {
            buf: [0; 1 << 16],
            len: 0,
            calls: 0,
        })
    }
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.buf[..self.len]).into_owned()
    }
    pub fn clear(&mut self) {
        self.len = 0;
        self.calls = 0;
    }
}

const SHIM: &str = r#"
#include <stdarg.h>
#include <stdio.h>
#include <stddef.h>
typedef struct { char buf[65536]; size_t len; int calls; } sink;
void shim_logger(void *env, const char *name, int status, const char *cat, const char *fmt, ...) {
    sink *s = (sink *)env;
    if (!s) return;
    char msg[16384];
    va_list ap; va_start(ap, fmt); vsnprintf(msg, sizeof msg, fmt, ap); va_end(ap);
    int n = snprintf(s->buf + s->len, sizeof(s->buf) - s->len, "%s|%d|%s|%s\n", name, status, cat, msg);
    if (n > 0 && s->len + (size_t)n < sizeof(s->buf)) s->len += (size_t)n;
    s->calls++;
}
"#;

macro_rules! fmi_functions {
    ($($name:ident : $ty:ty),* $(,)?) => {
        pub struct Fmi { $(pub $name: $ty,)* }
        pub const SYMBOLS: &[&str] = &[$(stringify!($name)),*];
        impl Fmi {
            unsafe fn load(lib: *mut c_void) -> Fmi {
                Fmi { $($name: unsafe { std::mem::transmute::<*mut c_void, $ty>(sym(lib, stringify!($name))) },)* }
            }
        }
    };
}

fn sym(lib: *mut c_void, name: &str) -> *mut c_void {
    let c = CString::new(name).unwrap();
    let p = unsafe { libc::dlsym(lib, c.as_ptr()) };
    assert!(!p.is_null(), "symbol {name} is missing");
    p
}

type Vr = *const u32;
fmi_functions! {
    fmi2GetTypesPlatform: unsafe extern "C" fn() -> *const c_char,
    fmi2GetVersion: unsafe extern "C" fn() -> *const c_char,
    fmi2SetDebugLogging: unsafe extern "C" fn(Component, c_int, usize, *const *const c_char) -> Status,
    fmi2Instantiate: unsafe extern "C" fn(*const c_char, c_int, *const c_char, *const c_char, *const Callbacks, c_int, c_int) -> Component,
    fmi2FreeInstance: unsafe extern "C" fn(Component),
    fmi2SetupExperiment: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> Status,
    fmi2EnterInitializationMode: unsafe extern "C" fn(Component) -> Status,
    fmi2ExitInitializationMode: unsafe extern "C" fn(Component) -> Status,
    fmi2Terminate: unsafe extern "C" fn(Component) -> Status,
    fmi2Reset: unsafe extern "C" fn(Component) -> Status,
    fmi2GetReal: unsafe extern "C" fn(Component, Vr, usize, *mut f64) -> Status,
    fmi2GetInteger: unsafe extern "C" fn(Component, Vr, usize, *mut c_int) -> Status,
    fmi2GetBoolean: unsafe extern "C" fn(Component, Vr, usize, *mut c_int) -> Status,
    fmi2GetString: unsafe extern "C" fn(Component, Vr, usize, *mut *const c_char) -> Status,
    fmi2SetReal: unsafe extern "C" fn(Component, Vr, usize, *const f64) -> Status,
    fmi2SetInteger: unsafe extern "C" fn(Component, Vr, usize, *const c_int) -> Status,
    fmi2SetBoolean: unsafe extern "C" fn(Component, Vr, usize, *const c_int) -> Status,
    fmi2SetString: unsafe extern "C" fn(Component, Vr, usize, *const *const c_char) -> Status,
    fmi2GetFMUstate: unsafe extern "C" fn(Component, *mut *mut c_void) -> Status,
    fmi2SetFMUstate: unsafe extern "C" fn(Component, *mut c_void) -> Status,
    fmi2FreeFMUstate: unsafe extern "C" fn(Component, *mut *mut c_void) -> Status,
    fmi2SerializedFMUstateSize: unsafe extern "C" fn(Component, *mut c_void, *mut usize) -> Status,
    fmi2SerializeFMUstate: unsafe extern "C" fn(Component, *mut c_void, *mut c_char, usize) -> Status,
    fmi2DeSerializeFMUstate: unsafe extern "C" fn(Component, *const c_char, usize, *mut *mut c_void) -> Status,
    fmi2GetDirectionalDerivative: unsafe extern "C" fn(Component, Vr, usize, Vr, usize, *const f64, *mut f64) -> Status,
    fmi2SetRealInputDerivatives: unsafe extern "C" fn(Component, Vr, usize, *const c_int, *const f64) -> Status,
    fmi2GetRealOutputDerivatives: unsafe extern "C" fn(Component, Vr, usize, *const c_int, *mut f64) -> Status,
    fmi2DoStep: unsafe extern "C" fn(Component, f64, f64, c_int) -> Status,
    fmi2CancelStep: unsafe extern "C" fn(Component) -> Status,
    fmi2GetStatus: unsafe extern "C" fn(Component, c_int, *mut c_int) -> Status,
    fmi2GetRealStatus: unsafe extern "C" fn(Component, c_int, *mut f64) -> Status,
    fmi2GetIntegerStatus: unsafe extern "C" fn(Component, c_int, *mut c_int) -> Status,
    fmi2GetBooleanStatus: unsafe extern "C" fn(Component, c_int, *mut c_int) -> Status,
    fmi2GetStringStatus: unsafe extern "C" fn(Component, c_int, *mut *const c_char) -> Status,
}

pub struct Library {
    pub f: Fmi,
    pub logger: *const c_void,
}
unsafe impl Sync for Library {}
unsafe impl Send for Library {}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn run(cmd: &mut std::process::Command) {
    let out = cmd.output().expect("command runs");
    assert!(
        out.status.success(),
        "{cmd:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn scratch() -> PathBuf {
    let d = root()
        .join("target")
        .join("fmu-test")
        .join(std::process::id().to_string());
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Builds the FMU with fmu_build (incremental), unpacks it, and returns the .so path.
pub fn packaged_so() -> PathBuf {
    static SO: OnceLock<PathBuf> = OnceLock::new();
    SO.get_or_init(|| {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        run(std::process::Command::new(cargo).current_dir(root()).args([
            "run",
            "--quiet",
            "--release",
            "-p",
            "fmu_build",
        ]));
        let fmu = root().join("target/fmu/DynamicForceSensor.fmu");
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
        let dir = scratch().join("unpacked");
        zip.extract(&dir).unwrap();
        dir.join("binaries/linux64/DynamicForceSensor.so")
    })
    .clone()
}

fn shim() -> *const c_void {
    static SHIM_LIB: OnceLock<usize> = OnceLock::new();
    let lib = *SHIM_LIB.get_or_init(|| {
        let dir = scratch();
        let src = dir.join("shim.c");
        std::fs::write(&src, SHIM).unwrap();
        let so = dir.join("libshim.so");
        run(std::process::Command::new("cc")
            .args(["-shared", "-fPIC", "-O1", "-o"])
            .arg(&so)
            .arg(&src));
        open(&so) as usize
    });
    sym(lib as *mut c_void, "shim_logger")
}

pub fn open(path: &Path) -> *mut c_void {
    let c = CString::new(path.to_str().unwrap()).unwrap();
    let lib = unsafe { libc::dlopen(c.as_ptr(), libc::RTLD_NOW | libc::RTLD_LOCAL) };
    assert!(!lib.is_null(), "dlopen {} failed", path.display());
    lib
}

/// The library at `path`, with all 34 functions resolved.
pub fn load(path: &Path) -> Library {
    let lib = open(path);
    Library {
        f: unsafe { Fmi::load(lib) },
        logger: shim(),
    }
}

/// The packaged FMU's library.
pub fn fmu() -> &'static Library {
    static LIB: OnceLock<Library> = OnceLock::new();
    LIB.get_or_init(|| load(&packaged_so()))
}

/// One instance with its log sink.
pub struct Instance<'a> {
    pub lib: &'a Library,
    pub c: Component,
    pub sink: Box<Sink>,
}

impl Library {
    pub fn callbacks(&self, sink: &mut Sink) -> Callbacks {
        Callbacks {
            logger: self.logger,
            allocate: std::ptr::null(),
            free: std::ptr::null(),
            step_finished: std::ptr::null(),
            env: sink as *mut Sink as *mut c_void,
        }
    }

    pub fn instantiate(&self, name: &str, guid: &str) -> Option<Instance<'_>> {
        let mut sink = Sink::new();
        let cb = self.callbacks(&mut sink);
        let n = CString::new(name).unwrap();
        let g = CString::new(guid).unwrap();
        let c = unsafe {
            (self.f.fmi2Instantiate)(
                n.as_ptr(),
                1,
                g.as_ptr(),
                c"file:///nonexistent/resources".as_ptr(),
                &cb,
                0,
                0,
            )
        };
        if c.is_null() {
            eprintln!("{}", sink.text());
            None
        } else {
            Some(Instance { lib: self, c, sink })
        }
    }
}

impl Instance<'_> {
    pub fn set_real(&mut self, vrs: &[u32], vals: &[f64]) -> Status {
        unsafe { (self.lib.f.fmi2SetReal)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    pub fn set_integer(&mut self, vrs: &[u32], vals: &[i32]) -> Status {
        unsafe { (self.lib.f.fmi2SetInteger)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    pub fn real(&self, vr: u32) -> f64 {
        let mut v = f64::NAN;
        let s = unsafe { (self.lib.f.fmi2GetReal)(self.c, &vr, 1, &mut v) };
        assert_eq!(s, OK, "GetReal({vr})");
        v
    }
    pub fn setup(&mut self, t0: f64) -> Status {
        unsafe { (self.lib.f.fmi2SetupExperiment)(self.c, 0, 0.0, t0, 0, 0.0) }
    }
    pub fn enter(&mut self) -> Status {
        unsafe { (self.lib.f.fmi2EnterInitializationMode)(self.c) }
    }
    pub fn exit(&mut self) -> Status {
        unsafe { (self.lib.f.fmi2ExitInitializationMode)(self.c) }
    }
    /// Setup, init with the first strain sample, exit.
    pub fn init(&mut self, t0: f64, y0: f64) -> Status {
        assert_eq!(self.setup(t0), OK);
        assert_eq!(self.enter(), OK);
        assert_eq!(self.set_real(&[vr::STRAIN], &[y0]), OK);
        self.exit()
    }
    pub fn step(&mut self, t: f64, h: f64) -> Status {
        unsafe { (self.lib.f.fmi2DoStep)(self.c, t, h, 1) }
    }
    /// Sets strain, steps, returns force.
    pub fn sample(&mut self, t: f64, h: f64, y: f64) -> f64 {
        assert_eq!(self.set_real(&[vr::STRAIN], &[y]), OK);
        assert_eq!(self.step(t, h), OK, "{}", self.sink.text());
        self.real(vr::FORCE)
    }
    pub fn reset(&mut self) -> Status {
        unsafe { (self.lib.f.fmi2Reset)(self.c) }
    }
    pub fn log(&self) -> String {
        self.sink.text()
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        unsafe { (self.lib.f.fmi2FreeInstance)(self.c) };
    }
}

/// A strain record from the physics core: the hammer on a 6-mode steel plant.
pub fn strain_record(n: usize, tau: f64) -> Vec<f64> {
    use dynfts::model::sampled::{Hold, Plant};
    use dynfts::rig::Scenario;
    let p = dynfts::beam::steel();
    let m = dynfts::model::ModalModel::new(&p.beam, 0.1, p.strain_per_curvature, 6).unwrap();
    let t1 = 2.0 * std::f64::consts::PI / p.beam.natural_frequency(1);
    let f: Vec<f64> = (0..n)
        .map(|j| {
            Scenario::Hammer.force(j as f64 * tau, t1, 5.0)
                + Scenario::F1.force(j as f64 * tau, t1, 2.0)
        })
        .collect();
    Plant::new(&m, tau, Hold::First).unwrap().simulate(&f)
}

pub fn cstr(p: *const c_char) -> String {
    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
}
