#![no_main]
//! Fuzz target: see `loadplan::fuzz::srdf`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| loadplan::fuzz::srdf(data));
