//! Fuzz target: see harness/params.rs.
#![no_main]
#[path = "../harness/params.rs"]
mod harness;
libfuzzer_sys::fuzz_target!(|data: &[u8]| harness::run(data));
