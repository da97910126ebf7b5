#![no_main]
//! Fuzz target: see `loadplan::fuzz::planning_scene`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| loadplan::fuzz::planning_scene(data));
