//! `fmu_build --binary [MODEL:]PLATFORM=PATH` places a binary built elsewhere into the
//! archive under FMI 2.0's platform folder with that platform's suffix, and refuses an
//! unknown platform or model and a missing file by name.

fn fmu_build(args: &[&str]) -> std::process::Output {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    std::process::Command::new(cargo)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["run", "--quiet", "--release", "-p", "fmu_build", "--"])
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn a_binary_built_elsewhere_is_placed_and_bad_ones_are_refused() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = root.join("target/fmu-binary-test");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let dll = dir.join("sensor.dll");
    std::fs::write(&dll, b"MZ stand-in for a Windows build").unwrap();
    let dylib = dir.join("beam.dylib");
    std::fs::write(&dylib, b"stand-in for a macOS build").unwrap();
    let out_dir = dir.join("out");
    let win = format!("win64={}", dll.display());
    let mac = format!("CantileverBeam:darwin64={}", dylib.display());
    let out = fmu_build(&[
        "--out-dir",
        out_dir.to_str().unwrap(),
        "--binary",
        &win,
        "--binary",
        &mac,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let names = |model: &str| {
        let f = std::fs::File::open(out_dir.join(format!("{model}.fmu"))).unwrap();
        let z = zip::ZipArchive::new(f).unwrap();
        z.file_names().map(String::from).collect::<Vec<_>>()
    };
    let sensor = names("DynamicForceSensor");
    assert!(
        sensor.contains(&"binaries/win64/DynamicForceSensor.dll".to_string()),
        "{sensor:?}"
    );
    assert!(sensor.contains(&"binaries/linux64/DynamicForceSensor.so".to_string()));
    let beam = names("CantileverBeam");
    assert!(
        beam.contains(&"binaries/darwin64/CantileverBeam.dylib".to_string()),
        "{beam:?}"
    );
    assert!(!beam.iter().any(|n| n.starts_with("binaries/win64/")));
    for (arg, message) in [
        (
            format!("win65={}", dll.display()),
            "unknown platform \"win65\"",
        ),
        (
            format!("Pump:win64={}", dll.display()),
            "unknown model \"Pump\"",
        ),
        ("win64=/nonexistent/x.dll".to_string(), "is not a file"),
    ] {
        let out = fmu_build(&["--out-dir", out_dir.to_str().unwrap(), "--binary", &arg]);
        assert!(!out.status.success(), "{arg}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(message), "{arg}: {err}");
    }
}
