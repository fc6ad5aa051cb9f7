//! A minimal FMI 2.0 master for the tests: builds and unpacks the packaged FMU, dlopens
//! its binary through libc, resolves all 34 functions, and logs through a C shim with a
//! real C-variadic logger (compiled here with the system C compiler).
#![allow(dead_code, non_snake_case, clippy::missing_safety_doc)]

use dynfts::fmi::export::Model;
use dynfts::fmi::types::{CallbackFunctions, Logger};
use dynfts::fmu::ForceSensorFmu;
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub use dynfts::fmi::types::Component;
/// The master's own table of the 34 functions (raw C-int statuses).
pub use dynfts::logger::import::Functions as Fmi;

/// A raw fmi2Status, as the C ABI returns it.
pub type Status = c_int;
pub const OK: Status = dynfts::fmi::types::Status::Ok as c_int;
pub const WARNING: Status = dynfts::fmi::types::Status::Warning as c_int;
pub const DISCARD: Status = dynfts::fmi::types::Status::Discard as c_int;
pub const ERROR: Status = dynfts::fmi::types::Status::Error as c_int;

pub const GUID: &str = ForceSensorFmu::GUID;
pub const SYMBOLS: &[&str] = Fmi::SYMBOLS;
pub mod vr {
    use dynfts::fmu::vr;
    pub const LENGTH: u32 = vr::BEAM_LENGTH;
    pub const EI: u32 = vr::BEAM_EI;
    pub const MASS: u32 = vr::BEAM_MASS_PER_LENGTH;
    pub const DAMPING: u32 = vr::BEAM_DAMPING;
    pub const H: u32 = vr::GAUGE_POSITION;
    pub const C: u32 = vr::GAUGE_STRAIN_PER_CURVATURE;
    pub const MODES: u32 = vr::MODES;
    pub const ALPHA: u32 = vr::ALPHA;
    pub const STRAIN: u32 = vr::STRAIN;
    pub const FORCE: u32 = vr::FORCE;
    pub const FORCE_QS: u32 = vr::FORCE_QUASI_STATIC;
    pub const SIGMA_MIN: u32 = vr::SIGMA_MIN;
    pub const MINIMUM_PHASE: u32 = vr::MINIMUM_PHASE;
    pub const F1: u32 = vr::FIRST_NATURAL_FREQUENCY;
    pub const Q1: u32 = vr::Q;
    pub const ESTIMATOR: u32 = vr::ESTIMATOR;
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

pub struct Library {
    pub f: Fmi,
    pub logger: Logger,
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

/// Builds the FMUs with fmu_build (incremental), unpacks DynamicForceSensor, and returns
/// its .so path.
pub fn packaged_so() -> PathBuf {
    packaged("DynamicForceSensor")
}

/// [`packaged_so`] for `model` (DynamicForceSensor or CantileverBeam).
pub fn packaged(model: &str) -> PathBuf {
    unpacked(model, &format!("binaries/linux64/{model}.so"))
}

/// The binary of `model`'s FMI 3.0 archive, `<model>-fmi3.fmu`, unpacked.
pub fn packaged3(model: &str) -> PathBuf {
    unpacked(
        &format!("{model}-fmi3"),
        &format!("binaries/x86_64-linux/{model}.so"),
    )
}

/// Builds the FMUs with fmu_build (incremental), unpacks `target/fmu/<archive>.fmu`, and
/// returns the path of its entry `binary`.
fn unpacked(archive: &str, binary: &str) -> PathBuf {
    static BUILT: OnceLock<()> = OnceLock::new();
    BUILT.get_or_init(|| {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        run(std::process::Command::new(cargo).current_dir(root()).args([
            "run",
            "--quiet",
            "--release",
            "-p",
            "fmu_build",
        ]));
    });
    static UNPACK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _one_at_a_time = UNPACK.lock().unwrap_or_else(|e| e.into_inner());
    let dir = scratch().join(archive);
    let so = dir.join(binary);
    if !so.exists() {
        let fmu = root().join(format!("target/fmu/{archive}.fmu"));
        let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
        zip.extract(&dir).unwrap();
    }
    so
}

fn shim() -> Logger {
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
    let c = CString::new("shim_logger").unwrap();
    let p = unsafe { libc::dlsym(lib as *mut c_void, c.as_ptr()) };
    assert!(!p.is_null(), "the shim exports shim_logger");
    // SAFETY: shim_logger has the FMI logger's C-variadic signature.
    unsafe { std::mem::transmute::<*mut c_void, Logger>(p) }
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
        f: unsafe { Fmi::resolve(lib, path) }.unwrap_or_else(|m| panic!("{m}")),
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
    pub fn callbacks(&self, sink: &mut Sink) -> CallbackFunctions {
        CallbackFunctions {
            logger: Some(self.logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: sink as *mut Sink as *mut c_void,
        }
    }

    pub fn instantiate(&self, name: &str, guid: &str) -> Option<Instance<'_>> {
        self.instantiate_at(name, guid, "file:///nonexistent/resources")
            .map_err(|log| eprintln!("{log}"))
            .ok()
    }

    /// fmi2Instantiate with this fmuResourceLocation; Err holds what the FMU logged.
    pub fn instantiate_at(
        &self,
        name: &str,
        guid: &str,
        resource_location: &str,
    ) -> Result<Instance<'_>, String> {
        let mut sink = Sink::new();
        let cb = self.callbacks(&mut sink);
        let n = CString::new(name).unwrap();
        let g = CString::new(guid).unwrap();
        let r = CString::new(resource_location).unwrap();
        let c =
            unsafe { (self.f.fmi2Instantiate)(n.as_ptr(), 1, g.as_ptr(), r.as_ptr(), &cb, 0, 0) };
        if c.is_null() {
            Err(sink.text())
        } else {
            Ok(Instance { lib: self, c, sink })
        }
    }
}

impl Instance<'_> {
    pub fn set_real(&mut self, vrs: &[u32], vals: &[f64]) -> Status {
        unsafe { (self.lib.f.fmi2SetReal)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    pub fn set_derivatives(&mut self, vrs: &[u32], orders: &[i32], vals: &[f64]) -> Status {
        unsafe {
            (self.lib.f.fmi2SetRealInputDerivatives)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                vals.as_ptr(),
            )
        }
    }
    pub fn set_integer(&mut self, vrs: &[u32], vals: &[i32]) -> Status {
        unsafe { (self.lib.f.fmi2SetInteger)(self.c, vrs.as_ptr(), vrs.len(), vals.as_ptr()) }
    }
    /// Chooses eq. (12) (estimator = 0; the default is the Kalman filter).
    #[allow(dead_code)]
    pub fn seed(mut self) -> Self {
        assert_eq!(self.set_integer(&[vr::ESTIMATOR], &[0]), OK);
        self
    }
    pub fn real(&self, vr: u32) -> f64 {
        let mut v = f64::NAN;
        let s = unsafe { (self.lib.f.fmi2GetReal)(self.c, &vr, 1, &mut v) };
        assert_eq!(s, OK, "GetReal({vr})");
        v
    }
    pub fn integer(&self, vr: u32) -> i32 {
        let mut v = 0;
        let s = unsafe { (self.lib.f.fmi2GetInteger)(self.c, &vr, 1, &mut v) };
        assert_eq!(s, OK, "GetInteger({vr})");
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
