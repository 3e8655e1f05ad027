//! Hostile and careless input: the checkpoint path, the output directory, the spec file
//! and the command line must not be turned against the user. One test per defect, named
//! for it (`defect_NN_...`, the numbering of the reliability section of the README).

use crate::util::{concat, parquet_files, read_parquet, run_ok, run_sweep, sweep, Scratch};
use arrow_array::cast::AsArray;
use arrow_array::types::Float64Type;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Six quick runs: one wave, written directly.
const TINY: &str = "
name: tiny
simulation: {dt_s: 0.001, duration_s: 1.0, warmup_s: 0.2, seed: 3}
skyhook: {zeta_sky: [0.3, 1.0]}
models: [linear_passive, linear_skyhook]
roads:
  - step: {amplitude_m: 0.02}
  - sine: {amplitude_m: 0.01, frequency_hz: 1.5}
";

fn checkpoint_of(out: &Path) -> PathBuf {
    out.parent().unwrap().join(format!(
        ".{}.sweep-partial",
        out.file_name().unwrap().to_string_lossy()
    ))
}

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A directory of the victim's files, and what it held.
/// `sweep run SPEC --out OUT EXTRA...` stopped for good at the test hook `point`
/// (`QUARTER_SWEEP_TEST_PAUSE_AT`); returned still running, for the caller to look at
/// and then [`kill`].
fn paused_run(spec: &Path, out: &Path, extra: &[&str], point: &str) -> std::process::Child {
    use std::io::{BufRead, BufReader};
    let mut child = Command::new(env!("CARGO_BIN_EXE_sweep"))
        .args(["run", &spec.display().to_string(), "--out"])
        .arg(out)
        .arg("--quiet")
        .args(extra)
        .env("QUARTER_SWEEP_TEST_PAUSE_AT", point)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stderr.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let name = point.split(':').next().unwrap();
    if !line.contains(&format!("paused at {name}")) {
        kill(child);
        panic!("not paused at {point}: {line}");
    }
    child
}

/// `kill -9` and reap.
fn kill(mut child: std::process::Child) {
    child.kill().unwrap();
    child.wait().unwrap();
}

fn victim(s: &Scratch) -> PathBuf {
    let v = s.path().join("victim");
    std::fs::create_dir(&v).unwrap();
    std::fs::write(v.join("thesis.tex"), "precious").unwrap();
    std::fs::create_dir(v.join("data")).unwrap();
    std::fs::write(v.join("data/run.csv"), "1,2,3").unwrap();
    v
}

fn victim_intact(v: &Path) {
    assert_eq!(
        std::fs::read_to_string(v.join("thesis.tex")).unwrap(),
        "precious"
    );
    assert_eq!(
        std::fs::read_to_string(v.join("data/run.csv")).unwrap(),
        "1,2,3"
    );
}

#[test]
fn defect_01_a_symlink_at_the_checkpoint_path_is_refused_and_its_target_kept() {
    let s = Scratch::new();
    let spec = s.spec("tiny.yaml", TINY);
    let out = s.path().join("out");
    let v = victim(&s);
    std::os::unix::fs::symlink(&v, checkpoint_of(&out)).unwrap();
    // A fresh run, and a --resume of a complete DIR (which removes a stale checkpoint).
    let o = run_sweep(&spec, &out, &["--quiet"]);
    assert!(
        !o.status.success(),
        "a run through a symlinked checkpoint succeeded"
    );
    assert!(stderr(&o).contains("symbolic link"), "{}", stderr(&o));
    victim_intact(&v);
    std::fs::remove_file(checkpoint_of(&out)).unwrap();
    run_ok(&spec, &out, &[]);
    std::os::unix::fs::symlink(&v, checkpoint_of(&out)).unwrap();
    let o = run_sweep(&spec, &out, &["--quiet", "--resume"]);
    assert!(
        !o.status.success(),
        "--resume through a symlinked checkpoint succeeded"
    );
    assert!(stderr(&o).contains("symbolic link"), "{}", stderr(&o));
    victim_intact(&v);
    assert!(
        checkpoint_of(&out).is_symlink(),
        "the link itself is not ours either"
    );
}

#[test]
fn defect_01_a_checkpoint_holding_foreign_files_is_not_emptied() {
    let s = Scratch::new();
    let spec = s.spec("tiny.yaml", TINY);
    let out = s.path().join("out");
    let ck = checkpoint_of(&out);
    std::fs::create_dir(&ck).unwrap();
    std::fs::write(ck.join("notes.txt"), "mine").unwrap();
    let o = run_sweep(&spec, &out, &["--quiet"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("notes.txt"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(ck.join("notes.txt")).unwrap(),
        "mine"
    );
}

#[test]
fn defect_02_a_checkpoint_directory_others_may_write_is_refused() {
    use std::os::unix::fs::PermissionsExt;
    let s = Scratch::new();
    let spec = s.spec("tiny.yaml", TINY);
    let out = s.path().join("out");
    let ck = checkpoint_of(&out);
    std::fs::create_dir(&ck).unwrap();
    std::fs::set_permissions(&ck, std::fs::Permissions::from_mode(0o777)).unwrap();
    let o = run_sweep(&spec, &out, &["--quiet"]);
    assert!(!o.status.success(), "a world-writable checkpoint was used");
    assert!(stderr(&o).contains("mode 777"), "{}", stderr(&o));
    assert!(parquet_files(&out).is_empty());
    // Owned by another user (only root can hand a directory to someone else).
    std::fs::set_permissions(&ck, std::fs::Permissions::from_mode(0o700)).unwrap();
    if std::os::unix::fs::chown(&ck, Some(65534), None).is_ok() {
        let o = run_sweep(&spec, &out, &["--quiet"]);
        assert!(!o.status.success(), "another user's checkpoint was used");
        assert!(
            stderr(&o).contains("owned by user id 65534"),
            "{}",
            stderr(&o)
        );
    } else {
        eprintln!("note: not root, the other-owner case is not exercised");
    }
}

#[test]
fn defect_02_the_checkpoint_is_created_with_mode_700() {
    use std::os::unix::fs::PermissionsExt;
    let s = Scratch::new();
    // Two waves, so a checkpoint is used; paused once the first part is written.
    let spec = s.spec("tiny.yaml", TINY);
    let out = s.path().join("out");
    let child = paused_run(
        &spec,
        &out,
        &["--checkpoint-every", "2", "--threads", "1"],
        "part-written",
    );
    let mode = std::fs::metadata(checkpoint_of(&out))
        .unwrap()
        .permissions()
        .mode();
    kill(child);
    assert_eq!(mode & 0o777, 0o700, "checkpoint mode {:o}", mode & 0o777);
}

#[test]
fn defect_06_the_spec_name_is_one_plain_path_component() {
    let s = Scratch::new();
    for name in [
        "../../x",
        "/tmp/abs",
        "a/b",
        "..",
        ".",
        "\"\"",
        "\"a\\x1b[31mred\"",
    ] {
        let spec = s.spec(
            "named.yaml",
            format!("name: {name}\nroads:\n  - step: {{amplitude_m: 0.02}}\n"),
        );
        for cmd in ["check", "run"] {
            let o = std::process::Command::new(env!("CARGO_BIN_EXE_sweep"))
                .args([cmd, &spec.display().to_string()])
                .current_dir(s.path())
                .output()
                .unwrap();
            assert!(!o.status.success(), "{cmd} accepted name: {name}");
            let e = stderr(&o);
            assert!(
                e.contains(":1:") && e.contains("plain directory name"),
                "{e}"
            );
        }
    }
    // Nothing was written anywhere under the scratch directory but the spec.
    let entries: Vec<_> = std::fs::read_dir(s.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(entries, vec![std::ffi::OsString::from("named.yaml")]);
}

/// `sh -c 'ulimit -v KB; exec sweep check SPEC'`: the check with its address space capped.
fn check_capped(spec: &Path, kb: u64) -> (std::process::Output, Duration) {
    let t = Instant::now();
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v {kb} && exec \"$0\" check \"$1\" --threads 1"
        ))
        .arg(env!("CARGO_BIN_EXE_sweep"))
        .arg(spec)
        .output()
        .unwrap();
    (o, t.elapsed())
}

#[test]
fn defect_07_run_counts_are_checked_before_anything_is_expanded() {
    let s = Scratch::new();
    let grid = |lo: f64, hi: f64| format!("{{start: {lo}, stop: {hi}, steps: 100000000}}");
    // Eight axes of 1e8 values each (6.4 GB if expanded), and 1e9 road replicates.
    let eight = format!(
        "vehicle: {{sprung_mass_kg: {}, unsprung_mass_kg: {}, spring_stiffness_n_per_m: {}, \
         tire_stiffness_n_per_m: {}, damping_n_s_per_m: {}}}\n\
         air_spring: {{p0_pa: {}, v0_m3: {}, pa_pa: {}}}\nroads:\n  - step: {{}}\n",
        grid(200.0, 400.0),
        grid(20.0, 40.0),
        grid(2e4, 3e4),
        grid(2e5, 3e5),
        grid(1e3, 2e3),
        grid(0.5e6, 0.9e6),
        grid(0.01, 0.02),
        grid(0.9e5, 1.0e5),
    );
    let cases = [
        (
            s.spec("eight.yaml", eight),
            "vehicle.sprung_mass_kg (100000000)",
        ),
        (
            s.spec(
                "replicates.yaml",
                "roads:\n  - iso8608: {class: C, replicates: 1000000000}\n",
            ),
            "roads (realisations) (1000000000)",
        ),
    ];
    for (spec, largest) in cases {
        // 512 MB of address space: one axis expanded is 800 MB.
        let (o, took) = check_capped(&spec, 512 * 1024);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{}: {e}", spec.display());
        assert!(
            e.contains("more than the cap of 100000000") && e.contains(largest),
            "{e}"
        );
        assert!(
            took < Duration::from_secs(5),
            "{}: {took:?}",
            spec.display()
        );
    }
}

#[test]
fn defect_09_only_regular_files_of_at_most_16_mb_are_read_as_specs() {
    let s = Scratch::new();
    let fifo = s.path().join("fifo.yaml");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let big = s.spec("big.yaml", vec![b'#'; (16 << 20) + 1]);
    let cases: [(PathBuf, &str); 5] = [
        ("/dev/zero".into(), "not a regular file"),
        ("/dev/urandom".into(), "not a regular file"),
        (fifo, "not a regular file"),
        (s.path().to_path_buf(), "a directory"),
        (big, "more than the 16777216"),
    ];
    for (path, want) in cases {
        let mut child = Command::new(env!("CARGO_BIN_EXE_sweep"))
            .arg("check")
            .arg(&path)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let t = Instant::now();
        while child.try_wait().unwrap().is_none() {
            if t.elapsed() > Duration::from_secs(20) {
                child.kill().unwrap();
                panic!("sweep check {} hangs", path.display());
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let o = child.wait_with_output().unwrap();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{}: {e}", path.display());
        assert!(e.contains(want), "{}: {e}", path.display());
    }
    // /proc/self/environ is a regular file of binary data: refused without echoing it.
    let o = sweep(["check", "/proc/self/environ"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("NUL byte") && !e.contains("PATH="), "{e}");
}

#[test]
fn defect_11_plot_sizes_are_bounded_with_an_error() {
    let s = Scratch::new();
    let spec = s.spec("tiny.yaml", TINY);
    let out = s.path().join("out");
    run_ok(&spec, &out, &[]);
    let figure = s.path().join("f.png");
    for (w, h) in [("100000", "100000"), ("900", "20000"), ("10", "650")] {
        let o = sweep([
            "plot",
            &out.display().to_string(),
            "improvement",
            "--width",
            w,
            "--height",
            h,
            "--out",
            &figure.display().to_string(),
        ]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{w} x {h}: {e}");
        assert!(e.contains("64 to 16384 px"), "{e}");
        assert!(!figure.exists());
    }
}

#[test]
fn defect_12_thread_counts_are_bounded() {
    let s = Scratch::new();
    let spec = s.spec("tiny.yaml", TINY);
    let out = s.path().join("out");
    let cores = std::thread::available_parallelism().unwrap().get();
    let over = (4 * cores + 1).to_string();
    for threads in ["100000", "1025", over.as_str()] {
        let t = Instant::now();
        let o = run_sweep(&spec, &out, &["--quiet", "--threads", threads]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "--threads {threads}: {e}");
        assert!(
            e.contains(&format!("--threads {threads} is more than")),
            "{e}"
        );
        assert!(t.elapsed() < Duration::from_secs(10));
        assert!(parquet_files(&out).is_empty());
    }
    let o = run_sweep(
        &spec,
        &out,
        &["--quiet", "--threads", "1025", "--oversubscribe"],
    );
    assert_eq!(
        o.status.code(),
        Some(1),
        "1025 threads with --oversubscribe"
    );
    run_ok(&spec, &out, &["--threads", &over, "--oversubscribe"]);
}

#[test]
fn defect_15_grid_values_are_stored_as_the_decimals_written() {
    let s = Scratch::new();
    let spec = s.spec(
        "grid.yaml",
        "name: grid\nsimulation: {dt_s: 0.001, duration_s: 0.5, warmup_s: 0.1}\n\
         skyhook: {zeta_sky: {start: 0.1, stop: 0.5, steps: 5}}\nmodels: [linear_skyhook]\n\
         roads:\n  - sine: {amplitude_m: 0.01, frequency_hz: 1.5}\n",
    );
    let out = s.path().join("out");
    run_ok(&spec, &out, &[]);
    let (batches, _) = read_parquet(&out.join("results.parquet"));
    let t = concat(&batches);
    let zeta: Vec<f64> = t
        .column_by_name("zeta_sky")
        .unwrap()
        .as_primitive::<Float64Type>()
        .values()
        .to_vec();
    // Float arithmetic would store 0.30000000000000004 for the third.
    assert_eq!(zeta, vec![0.1, 0.2, 0.3, 0.4, 0.5]);
}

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

#[test]
fn defect_10_physical_ranges_and_the_stability_check_names_what_sets_the_fastest_mode() {
    let with_roads = |head: &str| format!("{head}roads:\n  - step: {{amplitude_m: 0.05}}\n");
    // (what, spec, substrings of the message)
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "tire stiffness 1e308",
            with_roads("vehicle:\n  tire_stiffness_n_per_m: 1e308\n"),
            vec![":2:", "vehicle.tire_stiffness_n_per_m", "[1, 1e9]"],
        ),
        (
            "sprung mass 5e-324",
            with_roads("vehicle:\n  sprung_mass_kg: 5e-324\n"),
            vec![":2:", "vehicle.sprung_mass_kg", "[0.1, 1e5]"],
        ),
        (
            "damping 1e308",
            with_roads("vehicle:\n  damping_n_s_per_m: 1e308\n"),
            vec![":2:", "vehicle.damping_n_s_per_m", "[0, 1e7]"],
        ),
        (
            "a stiff tire sets the fastest mode",
            with_roads("vehicle:\n  tire_stiffness_n_per_m: [1e5, 1e9]\n"),
            vec![
                ":2:",
                "vehicle.tire_stiffness_n_per_m",
                "largest value",
                "tire_stiffness_n_per_m <= ",
                "dt_s <= ",
            ],
        ),
        (
            "pressure in bar",
            with_roads("air_spring:\n  p0_pa: 4\n"),
            vec![":2:", "air_spring.p0_pa", "4 bar is 4e5"],
        ),
        (
            "a light wheel sets the fastest mode",
            with_roads("vehicle:\n  unsprung_mass_kg: 0.02\n"),
            vec![
                ":2:",
                "vehicle.unsprung_mass_kg",
                "smallest value",
                "unsprung_mass_kg >= ",
                "dt_s <= ",
            ],
        ),
        (
            "c_max sets the fastest mode",
            with_roads("models: [linear_skyhook]\ncontrol:\n  c_max_n_s_per_m: 1e7\n"),
            vec![
                ":3:",
                "control.c_max_n_s_per_m",
                "c_max_n_s_per_m <= 117700",
                "dt_s <= ",
            ],
        ),
    ];
    let s = Scratch::new();
    for (what, text, needles) in cases {
        let spec = s.spec("bad.yaml", text);
        let o = sweep(["check", &spec.display().to_string()]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{what}: {e}");
        for n in needles {
            assert!(e.contains(n), "{what}: message lacks {n:?}: {e}");
        }
        // No number of hundreds of digits, whatever the input.
        assert!(
            e.split(|c: char| !c.is_ascii_digit()).all(|d| d.len() < 20),
            "{what}: {e}"
        );
    }
}

#[test]
fn defect_13_parser_jargon_never_reaches_the_user() {
    let s = Scratch::new();
    let nodes = format!("roads: [{}]\n", vec!["step: {}"; 100_000].join(", "));
    // (what, spec, substrings the message must hold)
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "a duplicate key",
            "roads: [step: {}]\nroads: [step: {}]\n".into(),
            vec![":2:", "`roads` is given twice"],
        ),
        (
            "two documents",
            "roads: [step: {}]\n---\nroads: [step: {}]\n".into(),
            vec![":3:", "more than one YAML document"],
        ),
        (
            "no roads",
            "name: x\n".into(),
            vec!["needs a `roads:` list"],
        ),
        (
            "a negative seed",
            "simulation: {seed: -1}\nroads: [step: {}]\n".into(),
            vec![":1:20", "at `seed`", "whole number"],
        ),
        (
            "a word for replicates",
            "roads: [iso8608: {replicates: x}]\n".into(),
            vec!["at `replicates`", "whole number"],
        ),
        (
            "a road without its mapping",
            "roads: [step: ~]\n".into(),
            vec!["at `step`", "null value"],
        ),
        (
            "a number for a road's mapping",
            "roads: [step: 5]\n".into(),
            vec!["at `step`", "mapping of keys"],
        ),
        (
            "a tagged number",
            "simulation: {dt_s: !!str 0.001}\nroads: [step: {}]\n".into(),
            vec!["at `dt_s`", "a number"],
        ),
        ("250001 nodes", nodes, vec!["too large", "grids"]),
    ];
    let jargon = [
        "DuplicateKeyPolicy",
        "from_str_multiple",
        "budget breached",
        "Nodes {",
        "invalid u64",
        "invalid u32",
        "missing field",
        "at `name`",
        "invalid floating point",
        "mapping start",
    ];
    for (what, text, needles) in cases {
        let spec = s.spec("bad.yaml", text);
        let o = sweep(["check", &spec.display().to_string()]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{what}: {e}");
        for n in needles {
            assert!(e.contains(n), "{what}: message lacks {n:?}: {e}");
        }
        for j in jargon {
            assert!(!e.contains(j), "{what}: parser jargon {j:?} in {e}");
        }
    }
}

#[test]
fn defect_13_an_io_error_says_the_os_text_once() {
    let s = Scratch::new();
    let spec = s.spec("tiny.yaml", TINY);
    std::fs::write(s.path().join("file"), "").unwrap();
    let missing = s.path().join("missing.yaml");
    let cases = [
        sweep(["check", &missing.display().to_string()]),
        run_sweep(&spec, &s.path().join("file/x"), &["--quiet"]),
        sweep(["report", &s.path().join("nowhere").display().to_string()]),
    ];
    for o in cases {
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{e}");
        assert_eq!(e.matches("(os error").count(), 1, "{e}");
    }
}

#[test]
fn defect_14_check_warns_of_a_record_filter_that_matches_no_run_and_escapes_names() {
    let s = Scratch::new();
    let spec = s.spec(
        "rec.yaml",
        format!("{TINY}record: [{{model: air_skyhook, road: step}}, {{road: sine}}]\n"),
    );
    let o = sweep(["check", &spec.display().to_string()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        out.contains("record filter 1 ({model: air_skyhook, road: step}) matches no run"),
        "{out}"
    );
    assert!(!out.contains("record filter 2"), "{out}");
    // A spec file whose name holds an escape code: printed escaped.
    let evil = s.spec("evil\u{1b}[2J.yaml", TINY.replace("name: tiny\n", ""));
    let o = sweep(["check", &evil.display().to_string()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out.contains('\u{1b}') && out.contains("\\u{1b}"), "{out}");
}

#[test]
fn defect_14_null_values_and_unknown_tags_are_errors() {
    let s = Scratch::new();
    let cases = [
        (
            "simulation: {dt_s: ~}\nroads: [step: {}]\n",
            ":1:",
            "null value",
        ),
        (
            "simulation:\n  dt_s: null\nroads: [step: {}]\n",
            ":2:",
            "null value",
        ),
        (
            "air_spring:\n  p0_pa:\nroads: [step: {}]\n",
            ":2:",
            "null value",
        ),
        (
            "simulation: {dt_s: !foo 0.001}\nroads: [step: {}]\n",
            ":1:",
            "!foo",
        ),
    ];
    for (text, at, want) in cases {
        let spec = s.spec("bad.yaml", text);
        let o = sweep(["check", &spec.display().to_string()]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{text}: {e}");
        assert!(e.contains(at) && e.contains(want), "{text}: {e}");
    }
}

#[test]
fn defect_13_a_speed_that_looks_like_km_h_is_warned_of() {
    let s = Scratch::new();
    let spec = s.spec(
        "fast.yaml",
        "models: [linear_passive]\nroads:\n  - iso8608: {class: C, speed_mps: [20, 90]}\n  - bump: {speed_mps: 72}\n",
    );
    let o = sweep(["check", &spec.display().to_string()]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        out.contains(":3:") && out.contains("speed_mps = 90 is in m/s (324 km/h)"),
        "{out}"
    );
    assert!(
        out.contains(":4:") && out.contains("speed_mps = 72 is in m/s"),
        "{out}"
    );
    assert!(!out.contains("speed_mps = 20 "), "{out}");
    let o = run_sweep(&spec, &s.path().join("out"), &["--quiet"]);
    assert!(o.status.success());
    assert!(
        stderr(&o).contains("speed_mps = 90 is in m/s"),
        "{}",
        stderr(&o)
    );
}

/// Peak resident memory (VmHWM) of a `sweep run` stopped at the `published` test hook,
/// i.e. after simulating, sealing and merging everything, in bytes.
fn peak_rss_at_publish(spec: &Path, out: &Path, threads: &str) -> f64 {
    let child = paused_run(spec, out, &["--threads", threads], "published");
    let status = std::fs::read_to_string(format!("/proc/{}/status", child.id())).unwrap();
    kill(child);
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmHWM in /proc/PID/status");
    kb * 1024.0
}

/// The figure after `memory: about ` in `sweep check`'s output, in bytes.
fn check_memory_estimate(spec: &Path, threads: &str) -> f64 {
    let o = sweep(["check", &spec.display().to_string(), "--threads", threads]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let figure = out
        .lines()
        .find_map(|l| l.strip_prefix("memory: about "))
        .unwrap_or_else(|| panic!("no memory estimate in\n{out}"));
    bytes_figure(figure)
}

/// `sweep check`'s memory estimate for `spec` is 0.8x to 2x the `peak` a run measured.
fn assert_check_estimates(spec: &Path, threads: &str, peak: f64) {
    let estimate = check_memory_estimate(spec, threads);
    assert!(
        estimate >= peak * 0.8 && estimate <= peak * 2.0,
        "sweep check says {:.0} MB, the run peaked at {:.0} MB",
        estimate / 1e6,
        peak / 1e6
    );
}

/// A figure such as `12.3 MB` or `660 kB` at the start of `text`, in bytes.
fn bytes_figure(text: &str) -> f64 {
    let mut words = text.split(' ');
    let value: f64 = words.next().unwrap().parse().unwrap();
    value
        * match words.next().unwrap().trim_end_matches([',', ';']) {
            "kB" => 1e3,
            "MB" => 1e6,
            "GB" => 1e9,
            u => panic!("unit {u}"),
        }
}

#[test]
fn defect_08_recorded_time_series_are_bounded_in_memory_and_check_says_the_peak() {
    // 24 recorded runs of 400,001 step points each (9.6e6 points): held for the whole
    // wave, as before, that is 1.08 GB of samples (112 bytes a point) and more while they
    // are converted; bounded, at most 4,194,304 points (336 MB as Arrow columns) plus one
    // batch of at most 1,048,576 points per worker.
    if !Path::new("/proc/self/status").exists() {
        eprintln!("skipped: no /proc to read the peak memory from");
        return;
    }
    let s = Scratch::new();
    let spec = s.spec(
        "record.yaml",
        "simulation: {dt_s: 0.001, duration_s: 400.0, warmup_s: 1.0}\n\
         control: {zeta_sky: {start: 0.1, stop: 0.5, steps: 12}}\n\
         models: [linear_skyhook, air_skyhook]\n\
         roads:\n  - iso8608: {class: C, speed_mps: 20}\n\
         record:\n  - {model: linear_skyhook}\n  - {model: air_skyhook}\n",
    );
    let peak = peak_rss_at_publish(&spec, &s.path().join("out"), "2");
    // The README's bound: 336 MB + 2 x 117 MB + the rest.
    assert!(peak < 700e6, "peak memory {:.0} MB", peak / 1e6);
    assert_check_estimates(&spec, "2", peak);
    // All 24 runs' series are published, in run order.
    let (batches, _) = read_parquet(&crate::util::timeseries_of(&s.path().join("out")));
    let ids = concat(&batches);
    let ids = ids
        .column_by_name("run_id")
        .unwrap()
        .as_primitive::<arrow_array::types::UInt64Type>();
    // (A run that leaves its stroke stops its series there.)
    assert!(ids.values().windows(2).all(|w| w[0] <= w[1]));
    let mut distinct = ids.values().to_vec();
    distinct.dedup();
    assert_eq!(distinct, (0..24).collect::<Vec<u64>>());
}

#[test]
fn defect_08_a_long_recorded_run_streams_its_series_to_disk() {
    // One recorded run of 2,000,000 steps. Held whole, as before, that is 224 MB of
    // samples and then 160 MB of Arrow columns (the build before streaming peaked at
    // 403 MB on this spec, 2026-12-18); streamed, the run holds one piece of 65,536
    // points (7.3 MB) at a time and its spool file takes the rest.
    if !Path::new("/proc/self/status").exists() {
        eprintln!("skipped: no /proc to read the peak memory from");
        return;
    }
    let s = Scratch::new();
    let spec = s.spec(
        "long.yaml",
        "simulation: {dt_s: 0.001, duration_s: 2000.0, warmup_s: 1.0}\n\
         models: [linear_passive]\n\
         roads:\n  - sine: {amplitude_m: 0.01, frequency_hz: 1.5}\n\
         record:\n  - {model: linear_passive}\n",
    );
    let out = s.path().join("out");
    let peak = peak_rss_at_publish(&spec, &out, "2");
    assert!(peak < 150e6, "peak memory {:.0} MB", peak / 1e6);
    assert_check_estimates(&spec, "2", peak);
    // (peak_rss_at_publish stops the run after publishing: its checkpoint is left.)
    std::fs::remove_dir_all(checkpoint_of(&out)).unwrap();
    let series_of = |out: &Path| {
        let path = crate::util::timeseries_of(out);
        let meta = parquet::file::reader::FileReader::metadata(
            &parquet::file::serialized_reader::SerializedFileReader::new(
                std::fs::File::open(&path).unwrap(),
            )
            .unwrap(),
        )
        .clone();
        let sizes: Vec<i64> = meta.row_groups().iter().map(|g| g.num_rows()).collect();
        (concat(&read_parquet(&path).0), sizes)
    };
    let (series, sizes) = series_of(&out);
    // Every point once, in time order: a piece lost, repeated or misplaced breaks t = i dt.
    assert_eq!(series.num_rows(), 2_000_001);
    let t = series
        .column_by_name("t_s")
        .unwrap()
        .as_primitive::<Float64Type>();
    for (i, t) in t.values().iter().enumerate() {
        assert!((t - i as f64 * 1e-3).abs() < 1e-9, "point {i}: t = {t}");
    }
    assert!(sizes.iter().all(|&n| n <= 65_536), "row groups {sizes:?}");
    // The series agrees with the metrics, which the kernel computes apart from it: the
    // RMS of a_s after the 1 s warm-up.
    let a = series
        .column_by_name("a_s_m_s2")
        .unwrap()
        .as_primitive::<Float64Type>();
    let tail = &a.values()[1000..];
    let rms = (tail.iter().map(|x| x * x).sum::<f64>() / tail.len() as f64).sqrt();
    let (rows, _) = read_parquet(&out.join("results.parquet"));
    let want = concat(&rows)
        .column_by_name("rms_acc_m_s2")
        .unwrap()
        .as_primitive::<Float64Type>()
        .value(0);
    assert!((rms - want).abs() < 1e-5 * want, "rms {rms} against {want}");

    // Killed while it spools (the third piece just written), a plain re-run starts
    // afresh, removes the spool file left behind and writes the same series.
    let again = s.path().join("again");
    let child = paused_run(&spec, &again, &["--threads", "2"], "spooled:3");
    let ckpt = checkpoint_of(&again);
    let spooled: Vec<String> = std::fs::read_dir(&ckpt)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("series-"))
        .collect();
    assert_eq!(spooled, ["series-0.partial"]);
    kill(child);
    run_ok(&spec, &again, &[]);
    assert!(!ckpt.exists(), "checkpoint left behind");
    assert_eq!(series_of(&again).0, series);
}

#[test]
fn defect_08_check_s_memory_estimate_is_within_2x_of_the_peak() {
    // Many road realisations of long runs (profiles dominate) and many short runs (rows
    // dominate): the estimate must follow both.
    if !Path::new("/proc/self/status").exists() {
        eprintln!("skipped: no /proc to read the peak memory from");
        return;
    }
    let s = Scratch::new();
    for (name, text) in [
        (
            "roads.yaml",
            "simulation: {dt_s: 0.001, duration_s: 100.0, warmup_s: 1.0}\n\
             models: [linear_passive]\n\
             roads:\n  - iso8608: {class: C, speed_mps: 20, replicates: 70}\n",
        ),
        (
            "rows.yaml",
            "simulation: {dt_s: 0.001, duration_s: 0.05, warmup_s: 0.0}\n\
             vehicle: {sprung_mass_kg: {start: 200, stop: 500, steps: 200}, \
             damping_n_s_per_m: {start: 500, stop: 3000, steps: 200}}\n\
             models: [linear_passive]\n\
             roads:\n  - step: {amplitude_m: 0.05}\n",
        ),
    ] {
        let spec = s.spec(name, text);
        let peak = peak_rss_at_publish(&spec, &s.path().join(format!("out-{name}")), "1");
        let estimate = check_memory_estimate(&spec, "1");
        assert!(
            estimate >= peak * 0.8 && estimate <= peak * 2.0,
            "{name}: sweep check says {:.0} MB, the run peaked at {:.0} MB",
            estimate / 1e6,
            peak / 1e6
        );
    }
}

#[test]
fn defect_14_check_estimates_the_results_size_and_the_time_within_2x() {
    // Today's check printed only a kernel-rate time (5x low on 1e7 short runs: the rows,
    // Parquet and the merge were not counted) and no size at all.
    let s = Scratch::new();
    let spec = s.spec(
        "grid.yaml",
        "simulation: {dt_s: 0.001, duration_s: 0.2, warmup_s: 0.0}\n\
         vehicle: {sprung_mass_kg: {start: 200, stop: 500, steps: 300}, \
         damping_n_s_per_m: {start: 500, stop: 3000, steps: 300}}\n\
         models: [linear_passive, linear_skyhook]\n\
         roads:\n  - step: {amplitude_m: 0.05}\n\
         record:\n  - {model: linear_skyhook}\n",
    );
    let o = sweep(["check", &spec.display().to_string(), "--threads", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let line = |prefix: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(prefix))
            .unwrap_or_else(|| panic!("no {prefix:?} in\n{text}"))
            .to_string()
    };
    let output = line("output: results about ");
    let results_estimate = bytes_figure(&output);
    let ts_estimate = bytes_figure(output.split("time series about ").nth(1).unwrap());
    let peak_disk = bytes_figure(output.split("; ").nth(1).unwrap());
    let seconds_estimate: f64 = {
        let t = line("estimated time: about ");
        let mut w = t.split(' ');
        let v: f64 = w.next().unwrap().parse().unwrap();
        v * if w.next() == Some("min") { 60.0 } else { 1.0 }
    };

    let out = s.path().join("out");
    let started = Instant::now();
    run_ok(&spec, &out, &["--threads", "1"]);
    let seconds = started.elapsed().as_secs_f64();
    let results = std::fs::metadata(out.join("results.parquet"))
        .unwrap()
        .len() as f64;
    let ts = std::fs::metadata(crate::util::timeseries_of(&out))
        .unwrap()
        .len() as f64;
    for (what, estimate, actual) in [
        ("results", results_estimate, results),
        ("time series", ts_estimate, ts),
    ] {
        assert!(
            estimate >= actual / 2.0 && estimate <= actual * 2.0,
            "{what}: check says {estimate:.0} bytes, the file has {actual:.0}\n{text}"
        );
    }
    // The merge holds the sealed parts and the merged files at once.
    assert!(
        peak_disk >= 1.5 * (results_estimate + ts_estimate),
        "{text}"
    );
    // Wall time on a shared test machine: 3x either way (the README records the 2x
    // figures measured on an idle one).
    assert!(
        seconds_estimate >= seconds / 3.0 && seconds_estimate <= seconds * 3.0,
        "check estimated {seconds_estimate} s, the run took {seconds:.1} s\n{text}"
    );
}

#[test]
fn defect_14_error_messages_never_send_escape_codes_to_the_terminal() {
    // Before: `Error: .../evil<ESC>[2J.yaml: cannot read the spec ...` cleared the screen.
    let s = Scratch::new();
    let missing = s.path().join("evil\u{1b}[2J.yaml");
    let o = sweep(["check", &missing.display().to_string()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(!e.contains('\u{1b}') && e.contains("\\u{1b}[2J"), "{e}");
    // A bad spec whose message quotes its line: the escape is shown, the line break kept.
    let bad = s.spec("bad.yaml", "models: [linear_passive]\nroads: [\u{1b}[2J]\n");
    let o = sweep(["check", &bad.display().to_string()]);
    assert!(!o.status.success());
    assert!(!stderr(&o).contains('\u{1b}'), "{}", stderr(&o));
}

/// Ten million car-seconds: minutes of simulation, so an answer within seconds was given
/// before simulating.
const LONG: &str = "
name: long
simulation: {dt_s: 0.001, duration_s: 10.0, warmup_s: 0.5, seed: 3}
models: [linear_passive]
roads:
  - iso8608: {class: C, speed_mps: 20, replicates: 1000000}
";

/// A tmpfs mounted for the test (root with mount rights only), unmounted on drop.
struct TmpfsMount(PathBuf);

impl TmpfsMount {
    fn new(at: &Path) -> Option<Self> {
        std::fs::create_dir_all(at).ok()?;
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "none"])
            .arg(at)
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        ok.then(|| Self(at.to_path_buf()))
    }

    fn remount_read_only(&self) -> bool {
        Command::new("mount")
            .args(["-o", "remount,ro"])
            .arg(&self.0)
            .status()
            .is_ok_and(|s| s.success())
    }
}

impl Drop for TmpfsMount {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// `sweep check` and `sweep run` both refuse OUT within seconds of a spec that would
/// simulate for minutes, name the path, and leave nothing behind.
fn refused_up_front(s: &Scratch, out: &Path, why: &[&str]) {
    let spec = s.spec("long.yaml", LONG);
    let started = Instant::now();
    let o = run_sweep(&spec, out, &["--quiet"]);
    let err = stderr(&o);
    assert!(!o.status.success(), "{}: ran", out.display());
    assert!(
        started.elapsed() < Duration::from_secs(5),
        "{}: refused only after {:?}: {err}",
        out.display(),
        started.elapsed()
    );
    assert!(
        why.iter().any(|w| err.contains(w))
            && err.contains(&out.parent().unwrap().display().to_string()),
        "{}: {err}",
        out.display()
    );
    let o = sweep([
        "check".as_ref(),
        spec.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    let err = stderr(&o);
    assert!(
        !o.status.success() && why.iter().any(|w| err.contains(w)),
        "check --out {}: {err}",
        out.display()
    );
    assert!(
        !checkpoint_of(out).exists(),
        "{}: a checkpoint",
        out.display()
    );
}

#[test]
fn defect_04_an_output_directory_that_cannot_take_the_results_fails_before_simulating() {
    let s = Scratch::new();
    // sysfs takes no new file even from root: a read-only directory for every user.
    let sys = Path::new("/sys/fs");
    if sys.is_dir() {
        refused_up_front(&s, sys, &["Permission denied", "Operation not permitted"]);
    } else {
        eprintln!("note: no /sys/fs here; the read-only directory case is not exercised");
    }
    // A mount point (the checkpoint sits in its parent, on another file system), and a
    // directory on a read-only mount, with a tmpfs where this user may mount one.
    let mnt = s.path().join("mnt");
    let Some(mount) = TmpfsMount::new(&mnt) else {
        eprintln!("note: cannot mount a tmpfs here; the mount point cases are not exercised");
        return;
    };
    refused_up_front(&s, &mnt, &["another file system"]);
    // Inside the mount it works: the checkpoint and DIR share its file system.
    let inside = mnt.join("sweep");
    run_ok(&s.spec("tiny.yaml", TINY), &inside, &[]);
    assert_eq!(parquet_files(&inside), ["results.parquet"]);
    std::fs::create_dir(mnt.join("empty")).unwrap();
    assert!(mount.remount_read_only(), "remount read-only");
    refused_up_front(&s, &mnt.join("empty"), &["Read-only file system"]);
    refused_up_front(&s, &mnt.join("new"), &["Read-only file system"]);
}
