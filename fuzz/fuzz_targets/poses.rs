#![no_main]
//! Fuzz target: see `loadplan::fuzz::poses`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| loadplan::fuzz::poses(data));
