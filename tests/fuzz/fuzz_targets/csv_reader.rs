//! Fuzz target: the CSV readers (see harness/csv_reader.rs).
#![no_main]
#[path = "../harness/csv_reader.rs"]
mod harness;
libfuzzer_sys::fuzz_target!(|data: &[u8]| harness::run(data));
