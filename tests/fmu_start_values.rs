//! Start values from the FMU's resources (`resources/startValues.txt`), through the C ABI
//! of the packaged binary: applied at fmi2Instantiate and again at fmi2Reset, checked as
//! fmi2Set* checks them, and refused with the file's line when wrong. This is what lets a
//! system's copy of the FMU run the system's values in masters that ignore SSP bindings.

mod fmu_support;

use dynfts::fmu::variables::vr;
use fmu_support::OK;

const GUID: &str = "{5f3c8a2e-9b1d-4e67-a0c4-d7f1e2b3c4a5}";

/// A resources folder (with a space, so the URI is percent-encoded) holding `text`.
fn resources(name: &str, text: &str) -> (std::path::PathBuf, String) {
    let dir = std::env::temp_dir()
        .join(format!("dynfts starts {name} {}", std::process::id()))
        .join("resources");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("startValues.txt"), text).unwrap();
    let uri = format!("file://{}/", dir.display()).replace(' ', "%20");
    (dir, uri)
}

#[test]
fn the_resources_start_values_hold_from_instantiation_and_after_reset() {
    let lib = fmu_support::fmu();
    let (_, uri) = resources("good", "# a system's values\nbeam.EI = 2.5\nmodes = 2\n");
    let mut inst = lib.instantiate_at("a", GUID, &uri).unwrap();
    // Values are read from initialisation mode on (FMI 2.0's state table).
    assert_eq!((inst.setup(0.0), inst.enter()), (OK, OK));
    assert_eq!(inst.real(vr::BEAM_EI), 2.5);
    assert_eq!(inst.integer(vr::MODES), 2);
    assert_eq!(inst.set_real(&[vr::BEAM_EI], &[3.0]), OK);
    assert_eq!(inst.real(vr::BEAM_EI), 3.0);
    assert_eq!(inst.reset(), OK);
    assert_eq!((inst.setup(0.0), inst.enter()), (OK, OK));
    assert_eq!(
        inst.real(vr::BEAM_EI),
        2.5,
        "fmi2Reset returns to the resources' values"
    );
    // The values initialise: the design outputs follow the new EI.
    assert_eq!(inst.exit(), OK, "{}", inst.log());
    let f1 = inst.real(vr::FIRST_NATURAL_FREQUENCY);
    let beam = dynfts::beam::steel().beam;
    let expected = 1.875104068711961f64.powi(2) / (2.0 * std::f64::consts::PI)
        * (2.5 / beam.mass_per_length).sqrt()
        / beam.length.powi(2);
    assert!(
        (f1 - expected).abs() < 1e-9 * expected,
        "{f1} Hz vs {expected} Hz"
    );
    // Without the file (the packaged FMU itself), the model's own start values stand.
    let mut plain = lib.instantiate("b", GUID).unwrap();
    assert_eq!((plain.setup(0.0), plain.enter()), (OK, OK));
    assert_eq!(plain.real(vr::BEAM_EI), beam.ei);
}

#[test]
fn a_wrong_start_value_file_is_refused_at_instantiation_with_its_line() {
    let lib = fmu_support::fmu();
    for (name, text, expect) in [
        (
            "unknown",
            "beam.EI = 2\nbeam.ie = 2\n",
            "line 2: no variable is named 'beam.ie'",
        ),
        ("output", "force = 1\n", "line 1: 'force' (causality output"),
        (
            "type",
            "modes = 3.5\n",
            "line 1: '3.5' is not a Integer value for 'modes'",
        ),
        ("syntax", "beam.EI 2\n", "line 1: expected NAME = VALUE"),
    ] {
        let (_, uri) = resources(name, text);
        let log = lib.instantiate_at("c", GUID, &uri).err().expect(name);
        assert!(
            log.contains("fmi2Instantiate") && log.contains(expect),
            "{name}: {log}"
        );
    }
    // Out of range is found where a value set by fmi2SetReal would be: at the exit of
    // initialisation, named.
    let (_, uri) = resources("range", "beam.EI = -1\n");
    let mut inst = lib.instantiate_at("d", GUID, &uri).unwrap();
    assert_eq!((inst.setup(0.0), inst.enter()), (OK, OK));
    assert_ne!(inst.exit(), OK);
    assert!(inst.log().contains("beam.EI = -1"), "{}", inst.log());
}
