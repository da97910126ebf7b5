#![no_main]
//! Fuzz target: see `loadplan::fuzz::trajectory_json`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| loadplan::fuzz::trajectory_json(data));
