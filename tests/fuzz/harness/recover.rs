//! `dynfts recover` on arbitrary (truncated, corrupted) MCAP bytes: an error, or a
//! finished, indexed file that a reader decodes completely. Never a panic.

pub fn run(data: &[u8]) {
    let out = std::env::temp_dir().join(format!(
        "dynfts-fuzz-recover-{}-{:?}.mcap",
        std::process::id(),
        std::thread::current().id()
    ));
    if let Ok(kept) = dynfts::logger::recover::recover(data, &out) {
        let bytes = std::fs::read(&out).expect("recover wrote its output");
        let summary = mcap::Summary::read(&bytes).expect("the rebuilt file has a summary");
        assert!(summary.is_some(), "the rebuilt file is indexed");
        let mut n = 0u64;
        for m in mcap::MessageStream::new(&bytes).expect("the rebuilt file opens") {
            m.expect("every rebuilt message decodes");
            n += 1;
        }
        assert_eq!(
            n, kept.messages,
            "the rebuilt file holds what recover counted"
        );
    }
    let _ = std::fs::remove_file(&out);
}
