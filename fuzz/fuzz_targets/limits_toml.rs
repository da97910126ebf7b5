#![no_main]
//! Fuzz target: see `loadplan::fuzz::limits_toml`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| loadplan::fuzz::limits_toml(data));
