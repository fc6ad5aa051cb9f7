//! Builds the dynfts cdylib and packages it as `target/fmu/DynamicForceSensor.fmu`:
//! `modelDescription.xml`, `binaries/linux64/DynamicForceSensor.so` and
//! `documentation/index.html`, with sorted entries and fixed timestamps so the archive
//! is reproducible.
//!
//! Run: `cargo run --release -p fmu_build`

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use zip::write::SimpleFileOptions;

const MODEL_IDENTIFIER: &str = "DynamicForceSensor";

fn main() -> ExitCode {
    match run() {
        Ok(path) => {
            let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
            println!("{} ({size} bytes)", path.display());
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

fn run() -> Result<PathBuf, String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .ok_or("fmu_build must sit in the dynfts workspace")?
        .to_path_buf();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let target =
        std::env::var("CARGO_TARGET_DIR").map_or_else(|_| root.join("target"), PathBuf::from);
    let status = Command::new(&cargo)
        .current_dir(&root)
        .args(["build", "--release", "--lib", "-p", "dynfts"])
        .status()
        .map_err(|e| format!("running {cargo}: {e}"))?;
    if !status.success() {
        return Err(format!(
            "cargo build of the dynfts library failed ({status})"
        ));
    }
    let so = target.join("release").join("libdynfts.so");
    let entries: Vec<(String, Vec<u8>, u32)> = vec![
        (
            format!("binaries/linux64/{MODEL_IDENTIFIER}.so"),
            read(&so)?,
            0o755,
        ),
        (
            "documentation/index.html".into(),
            read(&root.join("modelDescription/documentation/index.html"))?,
            0o644,
        ),
        (
            "modelDescription.xml".into(),
            read(&root.join("modelDescription/modelDescription.xml"))?,
            0o644,
        ),
    ];
    let out_dir = target.join("fmu");
    std::fs::create_dir_all(&out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    let out = out_dir.join(format!("{MODEL_IDENTIFIER}.fmu"));
    let tmp = out_dir.join(format!(".{MODEL_IDENTIFIER}.fmu.tmp{}", std::process::id()));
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
