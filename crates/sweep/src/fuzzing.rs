//! What the coverage-guided fuzz targets (`fuzz/`) exercise, one function per target, so
//! that the committed corpus is replayed by `cargo test` (`tests/fuzz_corpus.rs`) through
//! the same code. Each panics only where the code under test is wrong.
//!
//! ```
//! quarter_sweep::fuzzing::shard(b"2/8");
//! quarter_sweep::fuzzing::spec(b"models: [linear_passive]\nroads:\n  - step: {}\n");
//! ```

use crate::{Plan, Shard, Spec, TOOL_VERSION};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The spec parser and validator: any bytes give a spec or a `SpecError`, never a panic;
/// a valid spec expands into a plan with the spec's run count, and its warnings and
/// errors render.
pub fn spec(data: &[u8]) {
    match Spec::parse("fuzz.yaml", data) {
        Ok(spec) => {
            let runs = spec.total_runs();
            let plan = Plan::new(spec);
            assert_eq!(u128::from(plan.total_runs()), runs);
            for w in &plan.spec.warnings {
                let _ = crate::printable(w);
            }
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
}

/// `--shard K/N` parsing and the shard ranges: any text gives a shard or an error, and
/// the ranges of a parsed `N` are consecutive, in order, and cover the plan.
pub fn shard(data: &[u8]) {
    static PLAN: OnceLock<Plan> = OnceLock::new();
    let plan = PLAN.get_or_init(|| {
        let yaml = "vehicle: {spring_stiffness_n_per_m: {start: 1.0e4, stop: 3.0e4, steps: 7}}\n\
                    models: [linear_passive, air_skyhook]\n\
                    roads:\n  - step: {amplitude_m: 0.05}\n  \
                    - iso8608: {class: [B, C], speed_mps: 20}\n";
        Plan::new(Spec::parse("shard.yaml", yaml.as_bytes()).expect("a valid spec"))
    });
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(shard) = text.parse::<Shard>() else {
        return;
    };
    assert!(shard.k >= 1 && shard.k <= shard.n, "{text:?} -> {shard:?}");
    let _ = shard.suffix();
    let total = plan.total_runs();
    let r = plan.shard_runs(shard.k - 1, shard.n);
    assert!(r.start <= r.end && r.end <= total, "{r:?} of {total}");
    if shard.k > 1 {
        assert_eq!(plan.shard_runs(shard.k - 2, shard.n).end, r.start);
    } else {
        assert_eq!(r.start, 0);
    }
    if shard.k == shard.n {
        assert_eq!(r.end, total);
    }
}

/// The spec of the checkpoint target's seed part (`fuzz/spec_checkpoint.yaml`).
pub const CHECKPOINT_SPEC: &str = "\
# The spec of the checkpoint fuzz target's seed part: 16 runs, parts of 3 runs.
simulation: {dt_s: 0.001, duration_s: 0.5, warmup_s: 0.1}
skyhook: {zeta_sky: {start: 0.1, stop: 0.4, steps: 4}}
models: [linear_skyhook, air_skyhook]
roads:
  - step: {amplitude_m: 0.05}
  - iso8608: {class: C, speed_mps: 20}
";

/// The checkpoint a `--resume` finds, under `scratch` (a directory of the caller's):
/// the first byte picks what is fuzzed, 0 the manifest text, 1 the bytes of the part of
/// runs 0..3 (its checksum file `seed_part`'s), 2 a part file's name (its bytes and
/// checksum `seed_part`'s, a real part of [`CHECKPOINT_SPEC`]), 3 the part's checksum
/// file. Trusted parts or a `RunError`, never a panic; a trusted part
/// must read back or fail with an error (what the merge then copies).
pub fn checkpoint(data: &[u8], scratch: &Path, seed_part: &[u8]) {
    static PLAN: OnceLock<Plan> = OnceLock::new();
    let plan = PLAN.get_or_init(|| {
        Plan::new(
            Spec::parse("spec_checkpoint.yaml", CHECKPOINT_SPEC.as_bytes()).expect("a valid spec"),
        )
    });
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let dir: PathBuf = scratch.join(".x.sweep-partial");
    let _ = std::fs::remove_dir_all(&dir);
    let mut builder = std::fs::DirBuilder::new();
    #[cfg(unix)]
    std::os::unix::fs::DirBuilderExt::mode(&mut builder, 0o700);
    builder
        .recursive(true)
        .create(&dir)
        .expect("scratch directory");
    let manifest = format!(
        "quarter-sweep checkpoint 1\nversion = {TOOL_VERSION}\nruns = 0..{}\n",
        plan.total_runs()
    );
    let write = |name: &str, bytes: &[u8]| std::fs::write(dir.join(name), bytes).expect("write");
    write("spec.yaml", plan.spec.text.as_bytes());
    let part = |start: u64, end: u64| format!("part-{start:020}-{end:020}.results.parquet");
    let seed_checksum = || {
        let mut w = quarter_sweep_io::Crc32Writer::new(std::io::sink());
        std::io::Write::write_all(&mut w, seed_part).expect("a sink");
        w.checksum()
    };
    let checksum_of = |name: &str| format!("{name}{}", quarter_sweep_io::CHECKSUM_SUFFIX);
    match mode % 4 {
        0 => {
            write("manifest.txt", rest);
            write(&part(0, 3), seed_part);
            write(&checksum_of(&part(0, 3)), seed_checksum().as_bytes());
        }
        1 => {
            // Damage the seed would have: its sealed checksum stays.
            write("manifest.txt", manifest.as_bytes());
            write(&part(0, 3), rest);
            write(&checksum_of(&part(0, 3)), seed_checksum().as_bytes());
        }
        3 => {
            write("manifest.txt", manifest.as_bytes());
            write(&part(0, 3), seed_part);
            write(&checksum_of(&part(0, 3)), rest);
        }
        _ => {
            write("manifest.txt", manifest.as_bytes());
            let name: String = String::from_utf8_lossy(rest)
                .chars()
                .filter(|c| *c != '/' && *c != '\0')
                .collect();
            // A name the file system refuses (too long, say) is not a case to fuzz.
            if name == "."
                || name == ".."
                || std::fs::write(dir.join(&name), seed_part).is_err()
                || std::fs::write(dir.join(checksum_of(&name)), seed_checksum()).is_err()
            {
                return;
            }
        }
    }
    if let Ok(parts) = crate::resume_checkpoint(&dir, plan) {
        for p in parts {
            assert!(
                p.runs.start < p.runs.end && p.runs.end <= plan.total_runs(),
                "{p:?}"
            );
            let file = std::fs::File::open(&p.results).expect("a trusted part exists");
            if let Ok(reader) =
                ParquetRecordBatchReaderBuilder::try_new(file).and_then(|b| b.build())
            {
                for batch in reader {
                    let _ = batch.map(|b| b.num_rows());
                }
            }
        }
    }
}
