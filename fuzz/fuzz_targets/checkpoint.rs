//! The checkpoint a `--resume` finds ([`quarter_sweep::fuzzing::checkpoint`]), in a
//! scratch directory under /dev/shm (or the temporary directory).
#![no_main]
use std::path::PathBuf;
use std::sync::OnceLock;

fn scratch() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let base = if std::path::Path::new("/dev/shm").is_dir() {
            PathBuf::from("/dev/shm")
        } else {
            std::env::temp_dir()
        };
        base.join(format!("qs-fuzz-checkpoint-{}", std::process::id()))
    })
}

/// A real part of runs 0..3 of the target's spec (after the corpus file's mode byte).
const SEED: &[u8] = include_bytes!("../corpus/checkpoint/seed_part");

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    quarter_sweep::fuzzing::checkpoint(data, scratch(), &SEED[1..])
});
