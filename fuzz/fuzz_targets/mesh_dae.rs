#![no_main]
//! Fuzz target: see `loadplan::fuzz::mesh_dae`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| loadplan::fuzz::mesh_dae(data));
