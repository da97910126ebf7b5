#![no_main]
//! Fuzz target: see `loadplan::fuzz::xacro`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| loadplan::fuzz::xacro(data));
