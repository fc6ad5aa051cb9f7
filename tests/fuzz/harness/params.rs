//! The parameter-file reader on arbitrary bytes: a checked file or an error, never a
//! panic; an accepted file has a physical beam and its gauge on it.

pub fn run(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    if let Ok(p) = dynfts::io::params::parse("fuzz", &text) {
        assert!(p.beam.length > 0.0 && p.beam.ei > 0.0 && p.beam.mass_per_length > 0.0);
        assert!(p.gauge_position > 0.0 && p.gauge_position < p.beam.length);
        assert!(p.fmu_settings().iter().all(|s| s.contains('=')));
    }
}
