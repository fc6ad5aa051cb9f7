//! Fuzz target: FMI call sequences (see harness/fmi_calls.rs).
#![no_main]
#[path = "../harness/fmi_calls.rs"]
mod harness;
libfuzzer_sys::fuzz_target!(|data: &[u8]| harness::run(data));
