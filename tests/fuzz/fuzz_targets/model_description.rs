//! Fuzz target: the modelDescription parser (see harness/model_description.rs).
#![no_main]
#[path = "../harness/model_description.rs"]
mod harness;
libfuzzer_sys::fuzz_target!(|data: &[u8]| harness::run(data));
