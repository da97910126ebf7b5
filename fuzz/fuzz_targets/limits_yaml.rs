#![no_main]
//! Fuzz target: see `loadplan::fuzz::limits_yaml`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| loadplan::fuzz::limits_yaml(data));
