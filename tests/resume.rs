//! Crash safety: `kill -9` at chosen and at arbitrary moments, then `--resume`, gives the
//! uninterrupted run's output; Ctrl-C stops cleanly; a changed spec is refused; the output
//! directory never holds a Parquet file that does not open.

use crate::util::{concat, parquet_files, read_parquet, run_ok, run_sweep, Scratch};
use arrow_array::RecordBatch;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// 196 runs, one of them flagged, 6 of them recorded (all in the last part); with
/// `--checkpoint-every 8` it is sealed in 14 parts (the runs of one road realisation and
/// model make one batch, so waves hold 10 or 18 runs).
const RESUME: &str = "\
name: resume
simulation: {dt_s: 0.001, duration_s: 4.0, warmup_s: 0.5, seed: 7}
air_spring: {p0_pa: {start: 0.5e6, stop: 0.8e6, steps: 6}}
skyhook: {zeta_sky: [0.2, 0.5, 1.0]}
models: [linear_passive, linear_skyhook, air_passive, air_skyhook]
roads:
  - iso8608: {class: [B, C], speed_mps: 20, replicates: 3}
  - step: {amplitude_m: 0.04}
record: [{model: air_skyhook, road: step}]
";

const EVERY: &[&str] = &["--checkpoint-every", "8", "--threads", "2"];

/// The checkpoint directory of `out` (a hidden sibling).
pub(crate) fn checkpoint_of(out: &Path) -> PathBuf {
    out.parent().unwrap().join(format!(
        ".{}.sweep-partial",
        out.file_name().unwrap().to_string_lossy()
    ))
}

pub(crate) fn sealed_parts(out: &Path) -> usize {
    std::fs::read_dir(checkpoint_of(out))
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .filter(|e| {
                    e.file_name()
                        .to_string_lossy()
                        .ends_with(".results.parquet")
                })
                .count()
        })
        .unwrap_or(0)
}

pub(crate) fn spawn(spec: &Path, out: &Path, extra: &[&str], pause_at: Option<&str>) -> Child {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_sweep"));
    cmd.arg("run")
        .arg(spec)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .args(extra)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    if let Some(p) = pause_at {
        cmd.env("QUARTER_SWEEP_TEST_PAUSE_AT", p);
    }
    cmd.spawn().expect("spawn sweep")
}

/// Every `.parquet` file in `dir` opens and reads to the end.
fn assert_all_parquet_readable(dir: &Path) {
    for name in parquet_files(dir) {
        let path = dir.join(&name);
        let file = std::fs::File::open(&path).unwrap();
        let reader = ParquetRecordBatchReaderBuilder::try_new(file)
            .and_then(|b| b.build())
            .unwrap_or_else(|e| panic!("{} does not open: {e}", path.display()));
        for b in reader {
            b.unwrap_or_else(|e| panic!("{} does not read: {e}", path.display()));
        }
    }
}

fn table(path: &Path) -> RecordBatch {
    concat(&read_parquet(path).0)
}

/// The uninterrupted run (one wave, published directly) to compare against.
fn reference(s: &Scratch, spec: &Path) -> (RecordBatch, RecordBatch) {
    let dir = s.path().join("reference");
    run_ok(spec, &dir, &[]);
    assert!(!checkpoint_of(&dir).exists(), "checkpoint left behind");
    (
        table(&dir.join("results.parquet")),
        table(&crate::util::timeseries_of(&dir)),
    )
}

fn assert_equals_reference(out: &Path, want: &(RecordBatch, RecordBatch), what: &str) {
    assert_eq!(
        table(&out.join("results.parquet")),
        want.0,
        "{what}: results"
    );
    assert_eq!(
        table(&crate::util::timeseries_of(out)),
        want.1,
        "{what}: time series"
    );
    assert!(
        !checkpoint_of(out).exists(),
        "{what}: checkpoint left behind"
    );
}

/// `kill -9` while the process stands still at an exact moment (it says so on stderr):
/// a part half written, a part's time series sealed but not its results, the merged
/// results written but not published, and the results published but the checkpoint not
/// yet removed. Then `--resume` finishes only what is missing.
#[test]
fn kill_9_at_chosen_moments_then_resume_equals_an_uninterrupted_run() {
    let s = Scratch::new();
    let spec = s.spec("resume.yaml", RESUME);
    let want = reference(&s, &spec);
    for point in ["part-written:3", "between-seals", "merged", "published"] {
        let out = s.path().join(format!("kill-{}", point.replace(':', "-")));
        let mut child = spawn(&spec, &out, EVERY, Some(point));
        let mut stderr = BufReader::new(child.stderr.take().unwrap());
        let mut line = String::new();
        stderr.read_line(&mut line).unwrap();
        let name = point.split(':').next().unwrap();
        assert_eq!(line.trim(), format!("quarter-sweep: paused at {name}"));
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        assert_all_parquet_readable(&out);
        let saved = sealed_parts(&out);
        match name {
            // Parts 1 and 2 sealed, the third in its temporary file.
            "part-written" => assert_eq!(saved, 2, "{point}"),
            "merged" => {
                assert_eq!(saved, 14, "{point}");
                // The time series is published first; the results are not yet.
                assert!(!out.join("results.parquet").exists());
                assert!(crate::util::timeseries_of(&out).exists());
            }
            "published" => assert!(out.join("results.parquet").exists()),
            _ => {}
        }
        // Without --resume, saved work is not thrown away.
        if saved > 0 && name != "published" {
            let o = run_sweep(&spec, &out, &["--quiet"]);
            assert!(!o.status.success(), "{point}: rerun without --resume");
            let msg = String::from_utf8_lossy(&o.stderr);
            assert!(
                msg.contains("unfinished sweep") && msg.contains("--resume"),
                "{msg}"
            );
        }
        let o = run_sweep(&spec, &out, &["--resume", "--checkpoint-every", "8"]);
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success(),
            "{point}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        if name == "part-written" {
            assert!(
                stdout.contains("resumed: 28 of 196 runs were saved"),
                "{stdout}"
            );
        }
        if name == "published" {
            assert!(stdout.contains("already complete"), "{stdout}");
        }
        assert_equals_reference(&out, &want, point);
    }
}

/// `kill -9` at whatever the process is doing once it has sealed some parts, then again
/// during the resumed run; the second resume gives the uninterrupted output.
#[test]
fn kill_9_at_arbitrary_moments_then_resume_equals_an_uninterrupted_run() {
    let s = Scratch::new();
    let spec = s.spec("resume.yaml", RESUME);
    let want = reference(&s, &spec);
    let out = s.path().join("kill-async");
    for (after_parts, resume) in [(2, false), (6, true)] {
        let mut extra = EVERY.to_vec();
        if resume {
            extra.push("--resume");
        }
        let mut child = spawn(&spec, &out, &extra, None);
        let deadline = Instant::now() + Duration::from_secs(60);
        while sealed_parts(&out) < after_parts && child.try_wait().unwrap().is_none() {
            assert!(Instant::now() < deadline, "no progress");
            std::thread::sleep(Duration::from_micros(200));
        }
        child.kill().unwrap();
        child.wait().unwrap();
        assert_all_parquet_readable(&out);
    }
    run_ok(&spec, &out, &["--resume"]);
    assert_equals_reference(&out, &want, "arbitrary kills");
}

/// Ctrl-C (SIGINT) stops after the batches in flight, keeps the sealed runs, exits 130
/// and prints the command that resumes.
#[test]
fn ctrl_c_stops_cleanly_and_says_how_to_resume() {
    let s = Scratch::new();
    let spec = s.spec("resume.yaml", RESUME);
    let want = reference(&s, &spec);
    let out = s.path().join("ctrl-c");
    // One run per wave, one thread: slow enough to be caught in the middle.
    let child = spawn(
        &spec,
        &out,
        &["--checkpoint-every", "1", "--threads", "1"],
        None,
    );
    let deadline = Instant::now() + Duration::from_secs(60);
    while sealed_parts(&out) < 3 {
        assert!(Instant::now() < deadline, "no progress");
        std::thread::sleep(Duration::from_millis(1));
    }
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let o = child.wait_with_output().unwrap();
    let msg = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{msg}");
    assert!(
        msg.contains("interrupted:") && msg.contains("runs are saved"),
        "{msg}"
    );
    // The hint names the binary as invoked (#18, item 16), so it pastes as it is.
    let hint = format!(
        "{} run {} --out {}",
        env!("CARGO_BIN_EXE_sweep"),
        spec.display(),
        out.display()
    );
    assert!(msg.contains(&hint) && msg.contains("--resume"), "{msg}");
    assert!(sealed_parts(&out) >= 3);
    assert!(!out.join("results.parquet").exists());
    run_ok(&spec, &out, &["--resume"]);
    assert_equals_reference(&out, &want, "after Ctrl-C");
}

/// `--resume` with another spec is refused and names the first differing line; the
/// saved runs stay.
#[test]
fn resume_with_a_different_spec_is_refused() {
    let s = Scratch::new();
    let spec = s.spec("resume.yaml", RESUME);
    let out = s.path().join("out");
    let mut child = spawn(&spec, &out, EVERY, Some("part-written:3"));
    let mut line = String::new();
    BufReader::new(child.stderr.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    child.kill().unwrap();
    child.wait().unwrap();
    let other = s.spec("other.yaml", RESUME.replace("seed: 7", "seed: 8"));
    let o = run_sweep(&other, &out, &["--resume"]);
    assert!(!o.status.success());
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(
        msg.contains("cannot resume") && msg.contains("different spec") && msg.contains("line 2"),
        "{msg}"
    );
    assert!(msg.contains("seed: 8"), "{msg}");
    assert_eq!(sealed_parts(&out), 2, "saved runs must be kept");

    // Finished results of one spec are not "resumed" by another either.
    let done = s.path().join("done");
    run_ok(&spec, &done, &[]);
    let o = run_sweep(&other, &done, &["--resume"]);
    assert!(!o.status.success());
    let msg = String::from_utf8_lossy(&o.stderr);
    assert!(
        msg.contains("finished results of a different spec"),
        "{msg}"
    );
}

/// `--resume` with nothing saved runs the whole sweep; checkpoint size does not change
/// the results.
#[test]
fn resume_without_a_checkpoint_runs_everything() {
    let s = Scratch::new();
    let spec = s.spec("resume.yaml", RESUME);
    let want = reference(&s, &spec);
    let out = s.path().join("fresh");
    run_ok(&spec, &out, &["--resume", "--checkpoint-every", "5"]);
    assert_equals_reference(&out, &want, "fresh --resume");
}

/// While a sweep of many parts runs (and is killed and resumed), every Parquet file that
/// ever appears in the output directory opens.
#[test]
fn the_output_directory_never_holds_an_unreadable_parquet_file() {
    let s = Scratch::new();
    let spec = s.spec("resume.yaml", RESUME);
    let out = s.path().join("watched");
    std::fs::create_dir_all(&out).unwrap();
    let mut checks = 0;
    for extra in [
        &["--checkpoint-every", "8", "--threads", "1"][..],
        &["--checkpoint-every", "8", "--threads", "2", "--resume"][..],
    ] {
        let mut child = spawn(&spec, &out, extra, None);
        loop {
            let finished = child.try_wait().unwrap().is_some();
            for name in parquet_files(&out) {
                let path = out.join(&name);
                // A file may be replaced between listing and opening; one that exists
                // must be complete.
                if let Ok(file) = std::fs::File::open(&path) {
                    ParquetRecordBatchReaderBuilder::try_new(file)
                        .unwrap_or_else(|e| panic!("{name} seen unreadable: {e}"));
                    checks += 1;
                }
            }
            if finished {
                break;
            }
            if sealed_parts(&out) >= 10 && !extra.contains(&"--resume") {
                child.kill().unwrap();
            }
        }
        let _ = child.wait();
    }
    assert!(out.join("results.parquet").exists());
    assert!(checks > 0);
}

/// A second process on the same output directory (and shard) is refused while the first
/// runs, with or without --resume, and the first one's saved runs are untouched; once the
/// first is gone (kill -9 releases its lock), --resume finishes the sweep.
#[test]
fn a_second_process_on_the_same_directory_is_refused() {
    let s = Scratch::new();
    let spec = s.spec("resume.yaml", RESUME);
    let want = reference(&s, &spec);
    let out = s.path().join("shared");
    let mut first = spawn(&spec, &out, EVERY, Some("part-written:3"));
    let mut line = String::new();
    BufReader::new(first.stderr.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    assert!(line.contains("paused"), "{line}");
    for extra in [&[][..], &["--resume"][..]] {
        let o = run_sweep(&spec, &out, extra);
        assert!(!o.status.success(), "{extra:?}");
        let msg = String::from_utf8_lossy(&o.stderr);
        assert!(msg.contains("in use by another sweep"), "{extra:?}: {msg}");
    }
    assert_eq!(
        sealed_parts(&out),
        2,
        "the first process's parts are untouched"
    );
    first.kill().unwrap();
    first.wait().unwrap();
    run_ok(&spec, &out, &["--resume"]);
    assert_equals_reference(&out, &want, "after the first process died");
}
