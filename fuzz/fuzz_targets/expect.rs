#![no_main]
//! Fuzz target: see `loadplan::fuzz::expect`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| loadplan::fuzz::expect(data));
