#![no_main]
//! Fuzz target: see `loadplan::fuzz::task`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| loadplan::fuzz::task(data));
