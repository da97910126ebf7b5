#![no_main]
//! Fuzz target: see `loadplan::fuzz::key_points`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| loadplan::fuzz::key_points(data));
