//! Fuzz target: `dynfts recover` (see harness/recover.rs).
#![no_main]
#[path = "../harness/recover.rs"]
mod harness;
libfuzzer_sys::fuzz_target!(|data: &[u8]| harness::run(data));
