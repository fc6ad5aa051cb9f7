//! The CSV readers on arbitrary bytes: an error or a table of finite, increasing times
//! and finite strains, never a panic; a moment calibration read from them fits to finite
//! gains or is refused.

pub fn run(data: &[u8]) {
    if let Ok(t) = dynfts::io::record::read_strain_csv("fuzz", data) {
        assert!(t.strain.iter().all(|v| v.is_finite()));
        assert!(t.time.windows(2).all(|w| w[1] > w[0]));
    }
    let _ = dynfts::io::record::read_table("fuzz", data, None);
    let _ = dynfts::io::record::read_table("fuzz", data, Some(&["time", "strain"]));
    for gauges in [1, 2] {
        let Ok(c) = dynfts::io::calibration::read_static_moments("fuzz", data, gauges) else {
            continue;
        };
        assert_eq!(c.strain.len(), gauges);
        assert!(c.strain.iter().all(|s| s.len() == c.moment.len()));
        assert!(
            c.moment
                .iter()
                .chain(c.strain.iter().flatten())
                .all(|v| v.is_finite())
        );
        if let Ok(fit) =
            dynfts::identification::calibration::fit_static_moments(&c.moment, &c.strain)
        {
            assert!(fit.static_gain.iter().all(|g| g.is_finite() && *g != 0.0));
            assert!(
                fit.static_gain_errors
                    .iter()
                    .all(|e| e.is_finite() && *e >= 0.0)
            );
        }
    }
}
