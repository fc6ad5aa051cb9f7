//! The SSD reader of `dynfts run --system`: the shipped SensorOnBeam description parses to
//! its components, bindings and connections; the SSP namespace is recognised whatever its
//! prefix; what the master cannot run is refused by name.

use dynfts::logger::system::ssd::{ConnectorKind, ParameterValue, Ssd};

fn shipped() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/modelDescription/SensorOnBeam/SystemStructure.ssd"
    ))
    .unwrap()
}

#[test]
fn the_shipped_system_parses_to_its_components_bindings_and_connections() {
    let ssd = Ssd::parse(&shipped()).unwrap();
    assert_eq!(ssd.name, "SensorOnBeam");
    let inputs: Vec<&str> = ssd
        .connectors
        .iter()
        .filter(|c| c.kind == ConnectorKind::Input)
        .map(|c| c.name.as_str())
        .collect();
    assert_eq!(inputs, ["force"]);
    let names: Vec<&str> = ssd.components.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["CantileverBeam", "DynamicForceSensor"]);
    let sensor = ssd.component("DynamicForceSensor").unwrap();
    assert_eq!(sensor.source, "resources/DynamicForceSensor.fmu");
    assert!(
        sensor
            .parameters
            .contains(&("estimator".into(), ParameterValue::Integer(1)))
    );
    assert!(
        sensor
            .parameters
            .contains(&("beam.EI".into(), ParameterValue::Real(2.6666666666666665)))
    );
    assert_eq!(ssd.connections.len(), 5);
    let c = &ssd.connections[1];
    assert_eq!(
        (c.start.element.as_deref(), c.start.connector.as_str()),
        (Some("CantileverBeam"), "strain")
    );
    assert_eq!(c.end.element.as_deref(), Some("DynamicForceSensor"));
    assert_eq!(ssd.default_stop, Some(1.0));
}

#[test]
fn any_prefix_of_the_ssp_namespaces_is_read() {
    let text = shipped()
        .replace("ssd:", "s:")
        .replace("xmlns:ssd=", "xmlns:s=");
    let ssd = Ssd::parse(&text).unwrap();
    assert_eq!(ssd.components.len(), 2);
    assert_eq!(ssd.connections.len(), 5);
}

#[test]
fn what_the_master_cannot_run_is_refused_by_name() {
    let nested = shipped().replace(
        "<ssd:Elements>",
        "<ssd:Elements><ssd:System name=\"inner\"></ssd:System>",
    );
    let e = Ssd::parse(&nested).unwrap_err();
    assert!(e.contains("nested system \"inner\""), "{e}");
    let external = shipped().replacen(
        "<ssd:ParameterBinding>",
        "<ssd:ParameterBinding source=\"resources/plant.ssv\">",
        1,
    );
    let e = Ssd::parse(&external).unwrap_err();
    assert!(e.contains("resources/plant.ssv"), "{e}");
    let e = Ssd::parse("<fmiModelDescription/>").unwrap_err();
    assert!(e.contains("not an SSP"), "{e}");
    let e = Ssd::parse(&shipped().replace("value=\"12\"", "value=\"twelve\"")).unwrap_err();
    assert!(e.contains("\"twelve\" is not a valid number"), "{e}");
}
