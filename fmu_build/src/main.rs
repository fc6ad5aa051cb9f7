//! Builds the FMU binaries and packages each model as `target/fmu/<Model>.fmu` (FMI 2.0)
//! and `target/fmu/<Model>-fmi3.fmu` (FMI 3.0), and the system of both FMI 2.0 FMUs as
//! `target/fmu/SensorOnBeam.ssp` (SSP 1.0). An FMI 2.0 FMU holds `modelDescription.xml`,
//! `binaries/linux64/<Model>.so` and `documentation/index.html` (from
//! `modelDescription/<Model>/`); an FMI 3.0 one its `modelDescription/<Model>/fmi3/`
//! description and the same binary under `binaries/x86_64-linux/`. Entries are sorted
//! and timestamps fixed, so the archives are reproducible.
//!
//! Run: `cargo run --release -p fmu_build [-- [--native | --native-without-zig] [--out-dir DIR] [--binary PLATFORM=PATH ...]]`
//!
//! The linux64 binaries are built with cargo-zigbuild against glibc 2.17 when it and Zig
//! are there (see [`build_binaries`]); `--native` (or `DYNFTS_FMU_NATIVE=1`, which the
//! benches and tests pass through) builds with this machine's toolchain, and
//! `--native-without-zig` does so only when cargo-zigbuild is absent (for binaries that run
//! here, as the demo's).
//!
//! `--binary linux64=PATH` (or `win64=`, `darwin64=`, ...) places a binary built elsewhere
//! into DynamicForceSensor's archive under `binaries/PLATFORM/`; `--binary
//! CantileverBeam:PLATFORM=PATH` names the model. A linux64 binary given this way replaces
//! the one built here.

mod system_copy;

use dynfts_logger::import::description::ModelDescription;
use dynfts_logger::system::ssd::Ssd;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use zip::write::SimpleFileOptions;

/// The models: identifier (modelIdentifier, archive and binary name) and the workspace
/// package whose cdylib is its binary.
const MODELS: [(&str, &str); 2] = [
    ("DynamicForceSensor", "dynamic_force_sensor"),
    ("CantileverBeam", "cantilever_beam"),
];

/// The glibc the linux64 binaries are built against (manylinux2014), with cargo-zigbuild.
const GLIBC_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";
/// The glibc version of [`GLIBC_TARGET`].
const GLIBC: &str = "2.17";

/// Platform folders FMI 2.0 names, each one's shared-library suffix, and FMI 3.0's
/// platform tuple for it (None: FMI 3.0 names no such platform).
const PLATFORMS: [(&str, &str, Option<&str>); 6] = [
    ("linux64", "so", Some("x86_64-linux")),
    ("linux32", "so", Some("x86-linux")),
    ("win64", "dll", Some("x86_64-windows")),
    ("win32", "dll", Some("x86-windows")),
    ("darwin64", "dylib", Some("x86_64-darwin")),
    ("darwin32", "dylib", None),
];

/// The archive of a model under FMI 3.0: `<Model>-fmi3.fmu`, from
/// `modelDescription/<Model>/fmi3/`. The binary is the FMI 2.0 archive's: it exports both
/// standards' entry points.
const FMI3_SUFFIX: &str = "-fmi3";

fn main() -> ExitCode {
    match run() {
        Ok(paths) => {
            for path in paths {
                let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
                println!("{} ({size} bytes)", path.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn read(path: &Path) -> Result<Vec<u8>, String> {
    std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))
}

/// A binary placed from elsewhere: (model, platform, path).
type Placed = (String, String, PathBuf);

fn parse_binaries() -> Result<Vec<Placed>, String> {
    let mut out = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let spec = match a.as_str() {
            "--binary" => args
                .next()
                .ok_or("--binary needs PLATFORM=PATH or MODEL:PLATFORM=PATH")?,
            _ if a.starts_with("--binary=") => a["--binary=".len()..].to_string(),
            "--native" | "--native-without-zig" => continue,
            "--out-dir" => {
                args.next();
                continue;
            }
            _ => {
                return Err(format!(
                    "unknown argument {a:?} (usage: fmu_build [--binary [MODEL:]PLATFORM=PATH]...)"
                ));
            }
        };
        let (target, path) = spec
            .split_once('=')
            .ok_or_else(|| format!("--binary {spec:?}: expected [MODEL:]PLATFORM=PATH"))?;
        let (model, platform) = target.split_once(':').unwrap_or((MODELS[0].0, target));
        if !MODELS.iter().any(|(m, _)| *m == model) {
            return Err(format!(
                "--binary {spec:?}: unknown model {model:?} (one of {})",
                MODELS.map(|m| m.0).join(", ")
            ));
        }
        if !PLATFORMS.iter().any(|(p, _, _)| *p == platform) {
            return Err(format!(
                "--binary {spec:?}: unknown platform {platform:?} (FMI 2.0 names: {})",
                PLATFORMS.map(|p| p.0).join(", ")
            ));
        }
        let path = PathBuf::from(path);
        if !path.is_file() {
            return Err(format!(
                "--binary {spec:?}: {} is not a file",
                path.display()
            ));
        }
        out.push((model.to_string(), platform.to_string(), path));
    }
    Ok(out)
}

fn run() -> Result<Vec<PathBuf>, String> {
    let native = std::env::args().any(|a| a == "--native")
        || std::env::var_os("DYNFTS_FMU_NATIVE").is_some_and(|v| v == "1");
    // For a build that runs here (the demo): zig-built when cargo-zigbuild is there.
    let fallback = std::env::args().any(|a| a == "--native-without-zig");
    let placed = parse_binaries()?;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .ok_or("fmu_build must sit in the dynfts workspace")?
        .to_path_buf();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let target =
        std::env::var("CARGO_TARGET_DIR").map_or_else(|_| root.join("target"), PathBuf::from);
    let release = build_binaries(&root, &cargo, native, fallback)?;
    let out_dir = match std::env::args().skip_while(|a| a != "--out-dir").nth(1) {
        Some(d) => PathBuf::from(d),
        None => target.join("fmu"),
    };
    std::fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    let mut written = Vec::new();
    for (model, package) in MODELS {
        let so = target.join(&release).join(format!("lib{package}.so"));
        let mut binaries = vec![("linux64".to_string(), so)];
        for (m, platform, path) in &placed {
            if m == model {
                binaries.retain(|(p, _)| p != platform);
                binaries.push((platform.clone(), path.clone()));
            }
        }
        written.push(package_model(
            &root,
            &out_dir,
            model,
            Standard::Fmi2,
            &binaries,
        )?);
        written.push(package_model(
            &root,
            &out_dir,
            model,
            Standard::Fmi3,
            &binaries,
        )?);
    }
    written.push(package_system(&root, &out_dir)?);
    Ok(written)
}

/// Writes `<out_dir>/SensorOnBeam.ssp` (SSP 1.0): `SystemStructure.ssd` from
/// `modelDescription/SensorOnBeam/`, and under `resources/` each component's copy of the
/// FMU just packaged, carrying the system's parameter values as its start values and
/// without the inputs the system leaves unconnected (see the module [`mod@system_copy`]).
fn package_system(root: &Path, out_dir: &Path) -> Result<PathBuf, String> {
    let ssd_bytes = read(&root.join("modelDescription/SensorOnBeam/SystemStructure.ssd"))?;
    let ssd_text = String::from_utf8(ssd_bytes.clone()).map_err(|e| e.to_string())?;
    let ssd = Ssd::parse(&ssd_text).map_err(|e| format!("SystemStructure.ssd: {e}"))?;
    let mut entries = vec![("SystemStructure.ssd".to_string(), ssd_bytes, 0o644)];
    for (model, _) in MODELS {
        let source = format!("resources/{model}.fmu");
        let component = ssd
            .components
            .iter()
            .find(|c| c.source == source)
            .ok_or_else(|| format!("SystemStructure.ssd has no component with source {source}"))?;
        let fmu = read(&out_dir.join(format!("{model}.fmu")))?;
        entries.push((source, system_copy(&fmu, &ssd, component)?, 0o644));
    }
    write_atomically(out_dir, "SensorOnBeam.ssp", entries)
}

/// The archive `fmu` rewritten as `component`'s copy in `ssd`.
fn system_copy(
    fmu: &[u8],
    ssd: &Ssd,
    component: &dynfts_logger::system::ssd::Component,
) -> Result<Vec<u8>, String> {
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(fmu)).map_err(|e| e.to_string())?;
    let mut files: Vec<(String, Vec<u8>, u32)> = Vec::new();
    for i in 0..zip.len() {
        let mut f = zip.by_index(i).map_err(|e| e.to_string())?;
        let mut data = Vec::new();
        f.read_to_end(&mut data).map_err(|e| e.to_string())?;
        files.push((
            f.name().to_string(),
            data,
            f.unix_mode().unwrap_or(0o644) & 0o777,
        ));
    }
    let xml_entry = files
        .iter_mut()
        .find(|(n, _, _)| n == "modelDescription.xml")
        .ok_or("the FMU has no modelDescription.xml")?;
    let xml = String::from_utf8(xml_entry.1.clone()).map_err(|e| e.to_string())?;
    let md = ModelDescription::parse(&xml)?;
    let connected = |input: &str| {
        ssd.connections.iter().any(|c| {
            c.end.element.as_deref() == Some(component.name.as_str()) && c.end.connector == input
        })
    };
    let drop: Vec<String> = md
        .variables
        .iter()
        .filter(|v| v.causality == dynfts_fmi::variable::Causality::Input)
        .filter(|v| !connected(&v.name))
        .map(|v| v.name.clone())
        .collect();
    let starts: Vec<(String, String)> = component
        .parameters
        .iter()
        .filter_map(|(n, v)| system_copy::value_text(v).map(|t| (n.clone(), t)))
        .collect();
    let copy = system_copy::model_description(&xml, &starts, &drop)
        .map_err(|e| format!("{}'s copy: {e}", component.name))?;
    xml_entry.1 = copy.into_bytes();
    files.push((
        "resources/startValues.txt".into(),
        system_copy::start_file(&component.name, &starts).into_bytes(),
        0o644,
    ));
    let tmp = std::env::temp_dir().join(format!(
        "fmu_build-{}-{}.zip",
        component.name,
        std::process::id()
    ));
    write_zip(&tmp, files)?;
    let bytes = read(&tmp);
    let _ = std::fs::remove_file(&tmp);
    bytes
}

/// Builds every model's cdylib; returns the folder under the target directory that holds
/// them. With cargo-zigbuild (and Zig: on PATH, or the `ziglang` package of the repo's
/// `.venv`) against glibc 2.17, so they load on RHEL 7 and later, Ubuntu 14.04 and later;
/// otherwise (or with `--native`) with this machine's toolchain, saying so.
fn build_binaries(
    root: &Path,
    cargo: &str,
    native: bool,
    fallback: bool,
) -> Result<PathBuf, String> {
    let packages = MODELS.iter().flat_map(|(_, p)| ["-p", p]);
    // Hot loops aligned to 32 bytes: without it the step's cost moved by up to 10 ns
    // (a quarter) with unrelated code changes, as the kernels' loops fell across fetch
    // boundaries (benches/fmu_step, one build against the next).
    let rustflags = format!(
        "{} -C llvm-args=-align-loops=32",
        std::env::var("RUSTFLAGS").unwrap_or_default()
    );
    // cargo-zigbuild present? Asked first, so its absence is named, not cargo's
    // "no such command".
    let has_zigbuild = || {
        Command::new(cargo)
            .args(["zigbuild", "--help"])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if !native && (!fallback || has_zigbuild()) {
        if !has_zigbuild() {
            return Err(format!(
                "cargo-zigbuild is not installed, and it builds the FMU binaries against glibc \
                 {GLIBC} so that they load on RHEL 7, Ubuntu 14.04 and later. Install it and \
                 Zig (`cargo install --locked cargo-zigbuild`, `pip install ziglang` into \
                 .venv; `bash scripts/test` does both), or pass --native (or set \
                 DYNFTS_FMU_NATIVE=1) to build for this machine's glibc, which the binaries \
                 then need"
            ));
        }
        let mut zig = Command::new(cargo);
        zig.current_dir(root)
            .args([
                "zigbuild",
                "--profile",
                "fmu-release",
                "--target",
                GLIBC_TARGET,
            ])
            .args(packages.clone())
            .env("RUSTFLAGS", rustflags.trim());
        let venv_python = root.join(".venv/bin/python");
        if std::env::var_os("CARGO_ZIGBUILD_ZIG_PATH").is_none() && venv_python.exists() {
            zig.env("CARGO_ZIGBUILD_PYTHON_PATH", &venv_python);
        }
        let status = zig
            .status()
            .map_err(|e| format!("running {cargo} zigbuild: {e}"))?;
        if !status.success() {
            return Err(format!(
                "cargo zigbuild for glibc {GLIBC} failed ({status}); is Zig installed (`pip \
                 install ziglang` into .venv, or on PATH)? --native builds for this machine's \
                 glibc instead"
            ));
        }
        return Ok(PathBuf::from("x86_64-unknown-linux-gnu/fmu-release"));
    }
    let status = Command::new(cargo)
        .current_dir(root)
        .args(["build", "--profile", "fmu-release"])
        .args(packages)
        .env("RUSTFLAGS", rustflags.trim())
        .status()
        .map_err(|e| format!("running {cargo}: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build of the FMU binaries failed ({status})"));
    }
    eprintln!(
        "note: built natively (--native, or no cargo-zigbuild with --native-without-zig): the FMU \
         binaries are built against this machine's glibc and need it \
         or newer (not glibc {GLIBC}, which cargo-zigbuild targets)"
    );
    Ok(PathBuf::from("fmu-release"))
}

/// The standard an archive is packaged for.
#[derive(Clone, Copy, PartialEq)]
enum Standard {
    Fmi2,
    Fmi3,
}

/// Writes `<out_dir>/<model>.fmu` (FMI 2.0) or `<out_dir>/<model>-fmi3.fmu` (FMI 3.0)
/// with these (FMI 2.0 platform, binary) pairs.
fn package_model(
    root: &Path,
    out_dir: &Path,
    model: &str,
    standard: Standard,
    binaries: &[(String, PathBuf)],
) -> Result<PathBuf, String> {
    let source = root.join("modelDescription").join(model);
    let (description, archive) = match standard {
        Standard::Fmi2 => (source.join("modelDescription.xml"), format!("{model}.fmu")),
        Standard::Fmi3 => (
            source.join("fmi3/modelDescription.xml"),
            format!("{model}{FMI3_SUFFIX}.fmu"),
        ),
    };
    let mut entries: Vec<(String, Vec<u8>, u32)> = vec![
        (
            "documentation/index.html".into(),
            read(&source.join("documentation/index.html"))?,
            0o644,
        ),
        ("modelDescription.xml".into(), read(&description)?, 0o644),
    ];
    for (platform, path) in binaries {
        let Some(&(_, suffix, tuple)) = PLATFORMS.iter().find(|(p, _, _)| p == platform) else {
            continue;
        };
        let folder = match standard {
            Standard::Fmi2 => platform.as_str(),
            Standard::Fmi3 => match tuple {
                Some(t) => t,
                None => continue,
            },
        };
        entries.push((
            format!("binaries/{folder}/{model}.{suffix}"),
            read(path)?,
            0o755,
        ));
    }
    write_atomically(out_dir, &archive, entries)
}

/// Writes the zip `<out_dir>/<name>` through a temporary file, so a reader never sees half.
fn write_atomically(
    out_dir: &Path,
    name: &str,
    entries: Vec<(String, Vec<u8>, u32)>,
) -> Result<PathBuf, String> {
    let out = out_dir.join(name);
    let tmp = out_dir.join(format!(".{name}.tmp{}", std::process::id()));
    let result = write_zip(&tmp, entries)
        .and_then(|()| std::fs::rename(&tmp, &out).map_err(|e| e.to_string()));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map(|()| out)
}

fn write_zip(path: &Path, mut entries: Vec<(String, Vec<u8>, u32)>) -> Result<(), String> {
    entries.sort_by(|a, b| a.0.cmp(&b.0));
    let file = std::fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    for (name, data, mode) in entries {
        let options = SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .last_modified_time(zip::DateTime::default())
            .unix_permissions(mode);
        zip.start_file(name.as_str(), options)
            .map_err(|e| e.to_string())?;
        zip.write_all(&data).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(())
}
