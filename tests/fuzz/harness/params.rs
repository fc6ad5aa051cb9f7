//! The parameter-file reader on arbitrary bytes: a checked file or an error, never a
//! panic; an accepted file has a physical beam and its gauge on it, and its modal model
//! (the moment's commissioning included) builds a finite model or is refused.

pub fn run(data: &[u8]) {
    use dynfts::model::multi::{Load, MultiModel};
    let text = String::from_utf8_lossy(data);
    if let Ok(p) = dynfts::io::params::parse("fuzz", &text) {
        assert!(p.beam.length > 0.0 && p.beam.ei > 0.0 && p.beam.mass_per_length > 0.0);
        assert!(p.gauge_position > 0.0 && p.gauge_position < p.beam.length);
        assert!(p.fmu_settings().iter().all(|s| s.contains('=')));
        if let (Some(modal), Some(gauges)) = (&p.modal, &p.gauges) {
            let n = modal.modes().min(12);
            let both = [Load::Force, Load::Moment];
            if let Ok(m) = MultiModel::from_modes(modal, gauges, &both, n) {
                let gain = m.full_static_gain();
                let mut all = m
                    .input_gain
                    .iter()
                    .chain(m.output_gain.iter())
                    .chain(gain.iter());
                assert!(all.all(|x| x.is_finite()));
            }
        }
    }
}
