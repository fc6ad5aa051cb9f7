//! The CSV readers on arbitrary bytes: an error or a table of finite, increasing times
//! and finite strains, never a panic.

pub fn run(data: &[u8]) {
    if let Ok(t) = dynfts::io::record::read_strain_csv("fuzz", data) {
        assert!(t.strain.iter().all(|v| v.is_finite()));
        assert!(t.time.windows(2).all(|w| w[1] > w[0]));
    }
    let _ = dynfts::io::record::read_table("fuzz", data, None);
    let _ = dynfts::io::record::read_table("fuzz", data, Some(&["time", "strain"]));
}
