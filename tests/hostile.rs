//! Hostile and careless input: the checkpoint path, the output directory, the spec file
//! and the command line must not be turned against the user. One test per defect, named
//! for it (`defect_NN_...`, the numbering of the reliability section of the README).

use crate::util::{concat, parquet_files, read_parquet, run_ok, run_sweep, sweep, Scratch};
use arrow_array::cast::AsArray;
use arrow_array::types::Float64Type;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod memory;
mod messages;
mod output_dir;
mod resume;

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
