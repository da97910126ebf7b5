#![no_main]
//! Fuzz target: see `loadplan::fuzz::scene_json`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| loadplan::fuzz::scene_json(data));
