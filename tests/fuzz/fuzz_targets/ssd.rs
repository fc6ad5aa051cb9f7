//! Fuzz target: see harness/ssd.rs.
#![no_main]
#[path = "../harness/ssd.rs"]
mod harness;
libfuzzer_sys::fuzz_target!(|data: &[u8]| harness::run(data));
