//! Replays the coverage-guided fuzzers' committed corpus (`fuzz/corpus/<target>/`, inputs
//! that reach new code, minimised; crash inputs join it as they are fixed) through the
//! same functions the fuzz targets call ([`quarter_sweep::fuzzing`]), so what the fuzzers
//! found stays found. How to fuzz: `fuzz/README.md`.

use std::path::{Path, PathBuf};

fn corpus(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz/corpus")
        .join(target);
    let mut files: Vec<(PathBuf, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .map(|p| {
            let bytes = std::fs::read(&p).unwrap();
            (p, bytes)
        })
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no corpus in {}", dir.display());
    files
}

#[test]
fn spec_corpus_parses_or_errs_without_a_panic() {
    for (_, bytes) in corpus("spec") {
        quarter_sweep::fuzzing::spec(&bytes);
    }
}

#[test]
fn shard_corpus_keeps_the_ranges_a_partition() {
    for (_, bytes) in corpus("shard") {
        quarter_sweep::fuzzing::shard(&bytes);
    }
}

#[test]
fn checkpoint_corpus_is_trusted_or_refused_without_a_panic() {
    let files = corpus("checkpoint");
    let seed = files
        .iter()
        .find(|(p, _)| p.ends_with("seed_part"))
        .map(|(_, b)| b[1..].to_vec())
        .expect("the seed part");
    let scratch = tempfile::tempdir().unwrap();
    for (_, bytes) in &files {
        quarter_sweep::fuzzing::checkpoint(bytes, scratch.path(), &seed);
    }
    // The seed part itself is trusted: the target reaches the part reader.
    let plan = quarter_sweep::Plan::new(
        quarter_sweep::Spec::parse("s.yaml", quarter_sweep::fuzzing::CHECKPOINT_SPEC.as_bytes())
            .unwrap(),
    );
    let mut with_seed = vec![1u8];
    with_seed.extend_from_slice(&seed);
    quarter_sweep::fuzzing::checkpoint(&with_seed, scratch.path(), &seed);
    let parts =
        quarter_sweep::resume_checkpoint(&scratch.path().join(".x.sweep-partial"), &plan).unwrap();
    assert_eq!(parts.len(), 1, "the seed part is not trusted");
}
