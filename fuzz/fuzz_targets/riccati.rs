//! Fuzz target `riccati`: see `nfcore_fuzz::targets::riccati`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| nfcore_fuzz::targets::riccati(data));
