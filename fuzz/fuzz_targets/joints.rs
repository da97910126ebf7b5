#![no_main]
//! Fuzz target: see `loadplan::fuzz::joints`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| loadplan::fuzz::joints(data));
