//! `--shard K/N` parsing and the shard ranges ([`quarter_sweep::fuzzing::shard`]).
#![no_main]
libfuzzer_sys::fuzz_target!(|data: &[u8]| quarter_sweep::fuzzing::shard(data));
