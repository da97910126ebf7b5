#![no_main]
//! Fuzz target: see `loadplan::fuzz::moveit_scene`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| loadplan::fuzz::moveit_scene(data));
