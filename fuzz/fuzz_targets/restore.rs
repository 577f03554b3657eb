//! Fuzz target `restore`: see `nfcore_fuzz::targets::restore`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| nfcore_fuzz::targets::restore(data));
