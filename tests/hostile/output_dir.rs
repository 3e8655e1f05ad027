//! Defect 04: an output directory that cannot take the results fails before simulating.

use super::*;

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
