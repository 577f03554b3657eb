//! Fuzz target `design`: see `nfcore_fuzz::targets::design`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| nfcore_fuzz::targets::design(data));
