//! Fuzz target `step_fixed`: see `nfcore_fuzz::targets::step_fixed`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| nfcore_fuzz::targets::step_fixed(data));
