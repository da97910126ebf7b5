#![no_main]
//! Fuzz target: see `loadplan::fuzz::urdf`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| loadplan::fuzz::urdf(data));
