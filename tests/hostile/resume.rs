//! Defects 03, 05 and 16: resuming, publishing and replacing a dataset.

use super::*;

/// Twelve runs in three waves with `--checkpoint-every 2` (a model's runs on one road make
/// one batch: 1 + 3 per road).
const THREE_WAVES: &str = "
name: waves
simulation: {dt_s: 0.001, duration_s: 1.0, warmup_s: 0.2, seed: SEED}
skyhook: {zeta_sky: [0.2, 0.5, 1.0]}
models: [linear_passive, linear_skyhook]
roads:
  - step: {amplitude_m: 0.02}
  - sine: {amplitude_m: 0.01, frequency_hz: 1.5}
  - iso8608: {class: C, speed_mps: 20}
";

/// `kill -9` once two parts are sealed (the third is in its temporary file).
fn killed_after_two_parts(spec: &Path, out: &Path) {
    kill(paused_run(
        spec,
        out,
        &["--checkpoint-every", "2", "--threads", "1"],
        "part-written:3",
    ));
}

fn sealed_results_parts(out: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(checkpoint_of(out))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with(".results.parquet"))
        .collect();
    v.sort();
    v
}

#[test]
fn defect_03_resume_checks_every_part_and_simulates_again_what_fails() {
    let s = Scratch::new();
    let spec = s.spec("waves.yaml", THREE_WAVES.replace("SEED", "7"));
    let other = s.spec("other.yaml", THREE_WAVES.replace("SEED", "8"));
    let reference = s.path().join("reference");
    run_ok(&spec, &reference, &[]);
    let want = concat(&read_parquet(&reference.join("results.parquet")).0);
    let other_out = s.path().join("other");
    killed_after_two_parts(&other, &other_out);
    let foreign = sealed_results_parts(&other_out);
    assert_eq!(foreign.len(), 2);

    // How each case tampers with the two sealed parts of an interrupted run.
    type Tamper = fn(&[PathBuf], &[PathBuf]);
    let cases: [(&str, Tamper, &str); 6] = [
        (
            "a part copied from a run with another seed",
            |ours, theirs| {
                // With its checksum file: the copy is whole, just not this sweep's.
                std::fs::copy(&theirs[1], &ours[1]).unwrap();
                std::fs::copy(
                    quarter_sweep_io::checksum_path(&theirs[1]),
                    quarter_sweep_io::checksum_path(&ours[1]),
                )
                .unwrap();
            },
            "another spec text",
        ),
        (
            "a part renamed to claim more runs than it holds",
            |ours, _| {
                // part-START-END: the first part renamed to end where the second ends.
                let field = |p: &Path, i: usize| {
                    p.file_name().unwrap().to_string_lossy()[5..]
                        .split(['-', '.'])
                        .nth(i)
                        .unwrap()
                        .to_string()
                };
                let renamed = ours[0].with_file_name(format!(
                    "part-{}-{}.results.parquet",
                    field(&ours[0], 0),
                    field(&ours[1], 1)
                ));
                std::fs::remove_file(&ours[1]).unwrap();
                std::fs::rename(
                    quarter_sweep_io::checksum_path(&ours[0]),
                    quarter_sweep_io::checksum_path(&renamed),
                )
                .unwrap();
                std::fs::rename(&ours[0], renamed).unwrap();
            },
            "its footer says runs",
        ),
        (
            "a part with another schema",
            |ours, _| {
                // The right footer entries and row count, other columns.
                use arrow_array::{Float64Array, RecordBatch};
                let (batches, kv) = read_parquet(&ours[0]);
                let rows: usize = batches.iter().map(|b| b.num_rows()).sum();
                let batch = RecordBatch::try_from_iter([(
                    "x",
                    std::sync::Arc::new(Float64Array::from(vec![1.0; rows])) as _,
                )])
                .unwrap();
                let props = parquet::file::properties::WriterProperties::builder()
                    .set_key_value_metadata(Some(
                        kv.into_iter()
                            .filter(|(k, _)| k.starts_with("quarter_sweep"))
                            .map(|(k, v)| parquet::file::metadata::KeyValue::new(k, v))
                            .collect(),
                    ))
                    .build();
                // With a checksum file of its own, as a careful forger would write.
                let f = std::fs::File::create(&ours[0]).unwrap();
                let mut w =
                    parquet::arrow::ArrowWriter::try_new(f, batch.schema(), Some(props)).unwrap();
                w.write(&batch).unwrap();
                w.close().unwrap();
                std::fs::write(
                    quarter_sweep_io::checksum_path(&ours[0]),
                    quarter_sweep_io::file_checksum(&ours[0]).unwrap(),
                )
                .unwrap();
            },
            "its columns are not this sweep's",
        ),
        (
            "a part damaged under an intact footer",
            |ours, _| {
                // One byte of the first page flipped: the Parquet reader may loop forever
                // on such pages (the fuzzer found one), so the checksum must catch it.
                let mut bytes = std::fs::read(&ours[0]).unwrap();
                bytes[64] ^= 0x5a;
                std::fs::write(&ours[0], bytes).unwrap();
            },
            "do not match the checksum sealed with it",
        ),
        (
            "a part whose footer was damaged",
            |ours, _| {
                // A byte of the footer's metadata (before its length and magic): the
                // fuzzer's second hang.
                let mut bytes = std::fs::read(&ours[1]).unwrap();
                let n = bytes.len();
                bytes[n - 40] ^= 0x01;
                std::fs::write(&ours[1], bytes).unwrap();
            },
            "do not match the checksum sealed with it",
        ),
        (
            "a part sealed without its checksum file (killed between the two)",
            |ours, _| {
                std::fs::remove_file(quarter_sweep_io::checksum_path(&ours[1])).unwrap();
            },
            "checksum file cannot be read",
        ),
    ];
    for (what, tamper, why) in cases {
        let out = s.path().join(what.replace(' ', "-"));
        killed_after_two_parts(&spec, &out);
        let ours = sealed_results_parts(&out);
        assert_eq!(ours.len(), 2, "{what}");
        tamper(&ours, &foreign);
        let o = run_sweep(
            &spec,
            &out,
            &["--quiet", "--resume", "--checkpoint-every", "2"],
        );
        let e = stderr(&o);
        assert!(o.status.success(), "{what}: {e}");
        assert!(
            e.contains("is not trusted") && e.contains(why),
            "{what}: {e}"
        );
        let got = concat(&read_parquet(&out.join("results.parquet")).0);
        assert_eq!(
            got, want,
            "{what}: the resumed results differ from an uninterrupted run"
        );
    }
}

#[test]
fn defect_16_a_kill_just_after_publishing_leaves_nothing_that_blocks_a_plain_re_run() {
    let s = Scratch::new();
    let spec = s.spec("waves.yaml", THREE_WAVES.replace("SEED", "7"));
    let out = s.path().join("out");
    kill(paused_run(
        &spec,
        &out,
        &["--checkpoint-every", "2", "--threads", "1"],
        "published",
    ));
    assert!(checkpoint_of(&out).exists() && out.join("results.parquet").exists());
    // A plain re-run (no --resume) finishes the clean-up and runs, instead of calling the
    // sweep "unfinished (12 of 12 saved)".
    run_ok(&spec, &out, &["--checkpoint-every", "2"]);
    assert!(!checkpoint_of(&out).exists());
}

#[test]
fn defect_16_the_footer_names_the_spec_file_relative_to_the_working_directory() {
    let s = Scratch::new();
    let spec = s.spec("tiny.yaml", TINY);
    let o = Command::new(env!("CARGO_BIN_EXE_sweep"))
        .args([
            "run",
            &spec.display().to_string(),
            "--out",
            "out",
            "--quiet",
        ])
        .current_dir(s.path())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let (_, kv) = read_parquet(&s.path().join("out/results.parquet"));
    assert_eq!(kv["quarter_sweep.spec_file"], "tiny.yaml");
    // The spec text is stored verbatim, comments included.
    assert_eq!(kv["quarter_sweep.spec"], TINY);
}

#[test]
fn defect_05_another_specs_dataset_in_dir_is_refused_unless_forced() {
    let s = Scratch::new();
    let recorded = format!("{TINY}record: [{{road: step}}]\n");
    let first = s.spec("first.yaml", &recorded);
    let second = s.spec("second.yaml", TINY.replace("seed: 3", "seed: 4"));
    let out = s.path().join("out");
    run_ok(&first, &out, &[]);
    let o = sweep(["report", &out.display().to_string()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let ts = crate::util::timeseries_of(&out);
    let report = crate::util::report_of(&out);
    assert!(ts.exists() && report.exists());
    // Another spec into the same DIR: refused, naming the file, nothing changed.
    let before = std::fs::read(out.join("results.parquet")).unwrap();
    let o = run_sweep(&second, &out, &["--quiet"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("another spec") && e.contains("--force"), "{e}");
    assert_eq!(std::fs::read(out.join("results.parquet")).unwrap(), before);
    // --force replaces the whole dataset: the old time series and report are gone.
    run_ok(&second, &out, &["--force"]);
    let (_, kv) = read_parquet(&out.join("results.parquet"));
    assert!(kv["quarter_sweep.spec"].contains("seed: 4"));
    assert!(
        !ts.exists(),
        "the other spec's time series survived --force"
    );
    assert!(!report.exists(), "the other spec's report survived --force");
    // The same spec again is no conflict.
    run_ok(&second, &out, &[]);
}

/// `--force` with a spec that records nothing, on the shard whose old time series holds
/// another spec's recorded runs: that file goes with the rest of the old dataset.
#[test]
fn defect_05_force_on_a_shard_that_records_nothing_removes_its_old_time_series() {
    let s = Scratch::new();
    let recorded = format!("{TINY}record: [{{road: sine}}]\n");
    let first = s.spec("first.yaml", &recorded);
    let second = s.spec("second.yaml", TINY.replace("seed: 3", "seed: 4"));
    let out = s.path().join("out");
    for k in 1..=2 {
        run_ok(&first, &out, &["--shard", &format!("{k}/2")]);
    }
    let ts_dir = crate::util::timeseries_of(&out);
    let ts_dir = ts_dir.parent().unwrap().to_path_buf();
    let old: Vec<String> = parquet_files(&ts_dir);
    assert!(!old.is_empty(), "the first spec recorded a time series");
    for k in 1..=2 {
        run_ok(&second, &out, &["--shard", &format!("{k}/2"), "--force"]);
    }
    let left = if ts_dir.exists() {
        parquet_files(&ts_dir)
    } else {
        Vec::new()
    };
    assert!(
        left.is_empty(),
        "old time series survived --force: {left:?}"
    );
    let mut names = parquet_files(&out);
    names.sort();
    assert_eq!(
        names,
        [
            "results-shard-1-of-2.parquet",
            "results-shard-2-of-2.parquet"
        ]
    );
}

#[test]
fn defect_05_mixed_shard_layouts_are_refused() {
    let s = Scratch::new();
    let spec = s.spec("tiny.yaml", TINY);
    let out = s.path().join("out");
    run_ok(&spec, &out, &["--shard", "1/2"]);
    run_ok(&spec, &out, &["--shard", "2/2"]);
    for extra in [vec![], vec!["--shard", "1/3"]] {
        let mut args = vec!["--quiet"];
        args.extend(&extra);
        let o = run_sweep(&spec, &out, &args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{extra:?}: {e}");
        assert!(e.contains("a shard of 2"), "{e}");
    }
    let mut names = parquet_files(&out);
    names.sort();
    assert_eq!(
        names,
        [
            "results-shard-1-of-2.parquet",
            "results-shard-2-of-2.parquet"
        ]
    );
    // --force: one whole-sweep file, the shards gone (no doubled rows).
    run_ok(&spec, &out, &["--force"]);
    assert_eq!(parquet_files(&out), ["results.parquet"]);
}
