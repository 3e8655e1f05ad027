//! The same spec gives bit-identical results whatever the thread count, batch size or
//! sharding.

use crate::end_to_end::SMALL;
use crate::util::{
    concat, parquet_files, read_parquet, run_ok, run_sweep_with_env, sweep, Scratch,
};
use std::path::Path;

#[test]
fn threads_and_batch_sizes_give_identical_results() {
    let s = Scratch::new();
    let spec = s.spec("small.yaml", SMALL);
    let reference_dir = s.path().join("t1");
    run_ok(&spec, &reference_dir, &["--threads", "1"]);
    let reference = concat(&read_parquet(&reference_dir.join("results.parquet")).0);
    let series = concat(&read_parquet(&crate::util::timeseries_of(&reference_dir)).0);
    for (threads, batch) in [("2", "64"), ("8", "64"), ("2", "1"), ("8", "5")] {
        let dir = s.path().join(format!("t{threads}-b{batch}"));
        run_ok(&spec, &dir, &["--threads", threads, "--batch-size", batch]);
        let got = concat(&read_parquet(&dir.join("results.parquet")).0);
        assert_eq!(got, reference, "threads {threads}, batch size {batch}");
        let got_series = concat(&read_parquet(&crate::util::timeseries_of(&dir)).0);
        assert_eq!(
            got_series, series,
            "time series, threads {threads}, batch size {batch}"
        );
    }
}

/// `--shard K/N` for K = 1..N, into one directory: the shards read back in order are the
/// full run, bit for bit, for N = 1, 3 and 7; each shard is written under its own name and
/// they split the cost about evenly.
#[test]
fn shards_together_equal_the_full_run() {
    let scratch = Scratch::new();
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/smoke.yaml");
    let full_dir = scratch.path().join("full");
    run_ok(&spec, &full_dir, &[]);
    let (full, _) = read_parquet(&full_dir.join("results.parquet"));
    let full = concat(&full);
    for n in [1u64, 3, 7] {
        let dir = scratch.path().join(format!("n{n}"));
        for k in 1..=n {
            run_ok(
                &spec,
                &dir,
                &["--shard", &format!("{k}/{n}"), "--threads", "2"],
            );
        }
        let mut files = parquet_files(&dir);
        files.retain(|f| f.starts_with("results"));
        files.sort();
        let want: Vec<String> = (1..=n)
            .map(|k| format!("results-shard-{k}-of-{n}.parquet"))
            .collect();
        let mut sorted_want = want.clone();
        sorted_want.sort();
        assert_eq!(files, sorted_want, "N = {n}");
        let mut batches = Vec::new();
        let mut sizes = Vec::new();
        for f in &want {
            let (b, kv) = read_parquet(&dir.join(f));
            sizes.push(b.iter().map(|b| b.num_rows()).sum::<usize>());
            batches.extend(b);
            assert!(
                kv.contains_key("quarter_sweep.spec"),
                "{f} carries the spec"
            );
        }
        let union = concat(&batches);
        assert_eq!(union.num_rows(), full.num_rows(), "N = {n}");
        assert_eq!(union, full, "N = {n}: the shards in order are the full run");
        // The smoke plan is 45 runs; no shard is empty or holds more than twice its share.
        assert!(
            sizes.iter().all(|&s| s >= 1 && s as u64 <= 2 * 45 / n + 2),
            "N = {n}: {sizes:?}"
        );
    }
}

#[test]
fn bad_shards_are_refused() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/smoke.yaml");
    for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
        let o = sweep([
            "run",
            spec.to_str().unwrap(),
            "--shard",
            bad,
            "--out",
            "/nonexistent/x",
        ]);
        assert!(!o.status.success(), "{bad}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains("expected K/N with 1 <= K <= N"), "{bad}: {e}");
    }
}

/// `sweep run` with `QUARTER_SWEEP_BACKEND` set: the exit status, stderr and the run's
/// summary stored in the results footer (`None` if no results were written).
fn run_on_backend(spec: &Path, out: &Path, backend: &str) -> (bool, String, Option<String>) {
    let o = run_sweep_with_env(
        spec,
        out,
        &["--quiet", "--threads", "2"],
        &[("QUARTER_SWEEP_BACKEND", backend)],
    );
    let results = out.join("results.parquet");
    let summary = results
        .exists()
        .then(|| read_parquet(&results).1["quarter_sweep.summary"].clone());
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        summary,
    )
}

/// `QUARTER_SWEEP_BACKEND` picks the kernels' instruction set: each back end this CPU
/// runs gives the default's bits, results and time series, and the run's summary names
/// the one used; one it does not run, or a word that is not a back end, is refused with
/// the allowed words before anything is written.
#[test]
fn every_back_end_gives_identical_results() {
    let s = Scratch::new();
    let spec = s.spec("small.yaml", SMALL);
    let reference_dir = s.path().join("auto");
    let (ok, err, summary) = run_on_backend(&spec, &reference_dir, "auto");
    assert!(ok, "{err}");
    let summary = summary.expect("results written");
    let fastest = ["avx512", "avx2", "portable"]
        .into_iter()
        .find(|b| summary.contains(&format!("\"backend\": \"{b}\"")))
        .unwrap_or_else(|| panic!("the summary names the back end: {summary}"));
    let reference = concat(&read_parquet(&reference_dir.join("results.parquet")).0);
    let series = concat(&read_parquet(&crate::util::timeseries_of(&reference_dir)).0);
    let mut ran = Vec::new();
    for backend in ["avx512", "avx2", "portable"] {
        let dir = s.path().join(backend);
        let (ok, err, summary) = run_on_backend(&spec, &dir, backend);
        if !ok {
            // Only one this CPU lacks, so faster than the one it picked by default.
            assert!(
                err.contains("asks for a back end this CPU does not run") && err.contains(fastest),
                "{backend}: {err}"
            );
            assert!(summary.is_none(), "{backend}: nothing written on refusal");
            continue;
        }
        ran.push(backend);
        let summary = summary.expect("results written");
        assert!(
            summary.contains(&format!("\"backend\": \"{backend}\"")),
            "{backend}: {summary}"
        );
        let got = concat(&read_parquet(&dir.join("results.parquet")).0);
        assert_eq!(got, reference, "results on {backend}");
        let got_series = concat(&read_parquet(&crate::util::timeseries_of(&dir)).0);
        assert_eq!(got_series, series, "time series on {backend}");
    }
    assert!(
        ran.contains(&"portable") && ran.contains(&fastest),
        "{ran:?}"
    );
    let dir = s.path().join("bogus");
    let (ok, err, summary) = run_on_backend(&spec, &dir, "sse9");
    assert!(!ok, "an unknown back end is an error");
    assert!(
        err.contains("QUARTER_SWEEP_BACKEND=\"sse9\" is not a back end")
            && err.contains("avx512, avx2, portable or auto"),
        "{err}"
    );
    assert!(summary.is_none() && !dir.exists(), "nothing written");
}
