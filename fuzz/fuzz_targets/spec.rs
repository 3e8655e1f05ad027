//! The spec parser and validator ([`quarter_sweep::fuzzing::spec`]).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| quarter_sweep::fuzzing::spec(data));
