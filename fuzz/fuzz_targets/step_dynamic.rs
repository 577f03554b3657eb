//! Fuzz target `step_dynamic`: see `nfcore_fuzz::targets::step_dynamic`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| nfcore_fuzz::targets::step_dynamic(data));
