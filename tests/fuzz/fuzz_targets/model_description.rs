//! Fuzz target: the modelDescription parser (see harness/model_description.rs).
#![no_main]
#[path = "../../../src/master/description.rs"]
#[allow(dead_code)]
mod description;
#[path = "../harness/model_description.rs"]
mod harness;
libfuzzer_sys::fuzz_target!(|data: &[u8]| harness::run(data));
