//! Crash-safe progress: finished runs sealed in a checkpoint directory beside the output
//! directory, and resuming from it.
//!
//! While `sweep run` works, each finished wave of runs is written as a Parquet *part*
//! (`part-START-END.results.parquet`, plus `part-START-END.timeseries.parquet` when the
//! wave recorded runs) to a temporary file, fsynced and renamed into
//! `<parent>/.<dir>.sweep-partial[-shard-K-of-N]/`. That directory is outside `DIR`, so a
//! reader of `DIR/*.parquet` never sees a part or a temporary file, and on the same file
//! system, so the finished files are renamed into `DIR`. A part's time series is sealed
//! before its results: a results part on disk means its whole wave is safe. The spec text,
//! the tool version and the run range are stored beside the parts and compared on resume.
//!
//! The parts always cover a prefix `START..done` of the run range, so `--resume` runs only
//! `done..END`; results do not depend on batching, so the merged file equals an
//! uninterrupted run's.

use crate::error::RunError;
use std::cell::Cell;
use std::ops::Range;
use std::path::{Path, PathBuf};

const MANIFEST: &str = "manifest.txt";
const SPEC_COPY: &str = "spec.yaml";
const HEADER: &str = "quarter-sweep checkpoint 1";

/// What makes two runs the same sweep: resuming requires all of it to match.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Identity {
    /// The spec's text, byte for byte.
    pub spec_text: String,
    /// The tool version (another version may give other bits).
    pub version: String,
    /// The run ids of this process's part of the plan.
    pub runs: Range<u64>,
}

/// A sealed part: runs `runs` of the plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Part {
    /// The part's runs (`run_id`s).
    pub runs: Range<u64>,
    /// The part's results file.
    pub results: PathBuf,
    /// The part's time series, if its runs recorded any.
    pub timeseries: Option<PathBuf>,
}

/// The checkpoint directory of one output directory (and shard).
#[derive(Debug)]
pub(crate) struct Checkpoint {
    pub dir: PathBuf,
    /// The manifest and spec copy are on disk.
    identity_sealed: Cell<bool>,
    /// The directory, locked (flock) while this process uses it: a second process on the
    /// same output directory and shard is refused instead of mixing its files with ours.
    /// The kernel releases the lock when the process ends, however it ends.
    _lock: std::fs::File,
}

/// Locks the checkpoint directory `dir` for this process.
fn lock(dir: &Path) -> Result<std::fs::File, RunError> {
    let f = std::fs::File::open(dir).map_err(io_err("opening", dir))?;
    match f.try_lock() {
        Ok(()) => Ok(f),
        Err(std::fs::TryLockError::WouldBlock) => Err(RunError::Busy {
            checkpoint: dir.to_path_buf(),
        }),
        // A file system without locks (some network or FUSE mounts) must not stop the
        // sweep: it then runs unprotected against a concurrent second process.
        Err(std::fs::TryLockError::Error(_)) => Ok(f),
    }
}

fn io_err<'a>(op: &'static str, path: &'a Path) -> impl FnOnce(std::io::Error) -> RunError + 'a {
    move |source| RunError::Checkpoint {
        op,
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `text` to `path` atomically (the I/O layer's helper: temporary file, fsync,
/// rename, fsync of the directory).
fn write_atomic(path: &Path, text: &str) -> Result<(), RunError> {
    quarter_sweep_io::write_atomic(path, text.as_bytes()).map_err(RunError::Io)
}

use quarter_sweep_io::sync_dir;

/// `part-START-END.KIND.parquet`, zero-padded so names sort in run order.
fn part_name(runs: &Range<u64>, kind: &str) -> String {
    format!("part-{:020}-{:020}.{kind}.parquet", runs.start, runs.end)
}

fn parse_part_name(name: &str) -> Option<(Range<u64>, &str)> {
    let rest = name.strip_prefix("part-")?.strip_suffix(".parquet")?;
    let (range, kind) = rest.split_once('.')?;
    let (a, b) = range.split_once('-')?;
    Some((a.parse().ok()?..b.parse().ok()?, kind))
}

/// The first line where two texts differ, for the mismatch message.
fn first_difference(stored: &str, given: &str) -> String {
    let (mut a, mut b) = (stored.lines(), given.lines());
    for line in 1.. {
        match (a.next(), b.next()) {
            (Some(x), Some(y)) if x == y => continue,
            (None, None) => return "the texts differ only in line endings".into(),
            (x, y) => {
                return format!(
                    "line {line}: the stored spec has {:?}, this one {:?}",
                    x.unwrap_or("<end of file>"),
                    y.unwrap_or("<end of file>")
                )
            }
        }
    }
    unreachable!()
}

impl Checkpoint {
    /// The checkpoint directory for `out_dir` (which must exist): a hidden sibling.
    pub fn path_for(out_dir: &Path, suffix: &str) -> Result<PathBuf, RunError> {
        let abs = out_dir
            .canonicalize()
            .map_err(io_err("resolving", out_dir))?;
        let (Some(parent), Some(name)) = (abs.parent(), abs.file_name()) else {
            return Err(RunError::OutDir {
                path: out_dir.to_path_buf(),
                source: std::io::Error::other(
                    "the output directory needs a parent directory for its checkpoint",
                ),
            });
        };
        Ok(parent.join(format!(".{}.sweep-partial{suffix}", name.to_string_lossy())))
    }

    /// Fails with [`RunError::Busy`] if another process holds the checkpoint at `dir`.
    pub fn ensure_free(dir: &Path) -> Result<(), RunError> {
        if Self::vet(dir)? {
            drop(lock(dir)?);
        }
        Ok(())
    }

    /// Runs sealed in the checkpoint at `dir`, from the part names alone (0 if none).
    pub fn saved_runs(dir: &Path) -> u64 {
        std::fs::read_dir(dir)
            .into_iter()
            .flatten()
            .filter_map(|e| e.ok())
            .filter_map(
                |e| match parse_part_name(&e.file_name().to_string_lossy()) {
                    Some((r, "results")) => Some(r.end.saturating_sub(r.start)),
                    _ => None,
                },
            )
            .sum()
    }

    /// Refuses a checkpoint path this tool must not use, before anything is read, written
    /// or removed there: a symbolic link (never followed), anything but a directory, and
    /// a directory that another user owns or that others may write into (they could
    /// plant files in it). Returns whether a directory is there.
    pub fn vet(dir: &Path) -> Result<bool, RunError> {
        let unsafe_ = |why: String| RunError::UnsafeCheckpoint {
            path: dir.to_path_buf(),
            why,
        };
        let meta = match std::fs::symlink_metadata(dir) {
            Ok(m) => m,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(false),
            Err(e) => return Err(io_err("inspecting", dir)(e)),
        };
        if meta.file_type().is_symlink() {
            let target = std::fs::read_link(dir)
                .map(|t| t.display().to_string())
                .unwrap_or_else(|_| "?".into());
            return Err(unsafe_(format!(
                "it is a symbolic link (to {target}), and a checkpoint is never followed through a link"
            )));
        }
        if !meta.is_dir() {
            return Err(unsafe_("it is not a directory".into()));
        }
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            let me = rustix::process::geteuid().as_raw();
            if meta.uid() != me {
                return Err(unsafe_(format!(
                    "it is owned by user id {}, not by this user (id {me})",
                    meta.uid()
                )));
            }
            if meta.mode() & 0o022 != 0 {
                return Err(unsafe_(format!(
                    "other users may write into it (mode {:o}); this tool creates it with mode 700",
                    meta.mode() & 0o777
                )));
            }
        }
        Ok(true)
    }

    /// A fresh, empty checkpoint directory at `dir`, created with mode 700 (an old one
    /// left by this tool is emptied of the files this tool writes there). Its identity is
    /// written by [`Self::seal_identity`] before the first part: a sweep of one wave never
    /// needs it.
    pub fn create(dir: PathBuf) -> Result<Self, RunError> {
        if !Self::vet(&dir)? {
            let mut builder = std::fs::DirBuilder::new();
            #[cfg(unix)]
            std::os::unix::fs::DirBuilderExt::mode(&mut builder, 0o700);
            builder.create(&dir).map_err(io_err("creating", &dir))?;
        }
        let lock = lock(&dir)?;
        // Emptied, not removed: the lock is on this directory.
        remove_own_files(&dir)?;
        Ok(Self {
            dir,
            identity_sealed: Cell::new(false),
            _lock: lock,
        })
    }

    /// Writes the spec text and the manifest (once), fsynced, so that parts sealed after
    /// it can be checked on resume.
    pub fn seal_identity(&self, id: &Identity) -> Result<(), RunError> {
        if self.identity_sealed.get() {
            return Ok(());
        }
        write_atomic(&self.dir.join(SPEC_COPY), &id.spec_text)?;
        write_atomic(
            &self.dir.join(MANIFEST),
            &format!(
                "{HEADER}\nversion = {}\nruns = {}..{}\n",
                id.version, id.runs.start, id.runs.end
            ),
        )?;
        sync_dir(&self.dir);
        self.identity_sealed.set(true);
        Ok(())
    }

    /// Opens an existing checkpoint, checks it belongs to `id`, removes temporary files
    /// and parts past the first gap, and returns the sealed parts in run order.
    pub fn open(dir: PathBuf, id: &Identity) -> Result<(Self, Vec<Part>), RunError> {
        Self::vet(&dir)?;
        let lock = lock(&dir)?;
        let bad = |message: String| RunError::BadCheckpoint {
            path: dir.clone(),
            message,
        };
        let manifest = std::fs::read_to_string(dir.join(MANIFEST))
            .map_err(|e| bad(format!("its {MANIFEST} cannot be read ({e})")))?;
        let field = |key: &str| {
            manifest
                .lines()
                .find_map(|l| l.strip_prefix(key)?.trim().strip_prefix('=').map(str::trim))
                .map(str::to_string)
        };
        if manifest.lines().next() != Some(HEADER) {
            return Err(bad(format!("{MANIFEST} does not start with {HEADER:?}")));
        }
        let version = field("version").ok_or_else(|| bad("no version".into()))?;
        let runs = field("runs").ok_or_else(|| bad("no runs".into()))?;
        let spec_text = std::fs::read_to_string(dir.join(SPEC_COPY))
            .map_err(|e| bad(format!("its {SPEC_COPY} cannot be read ({e})")))?;
        let mismatch = |what: String| RunError::SpecMismatch {
            checkpoint: dir.clone(),
            what,
        };
        if spec_text != id.spec_text {
            return Err(mismatch(format!(
                "a different spec ({})",
                first_difference(&spec_text, &id.spec_text)
            )));
        }
        if version != id.version {
            return Err(mismatch(format!(
                "quarter-sweep {version}, this is {}",
                id.version
            )));
        }
        let want_runs = format!("{}..{}", id.runs.start, id.runs.end);
        if runs != want_runs {
            return Err(mismatch(format!(
                "the run range {runs}, this run covers {want_runs} (another --shard?)"
            )));
        }

        let mut results = Vec::new();
        let mut series = Vec::new();
        for entry in std::fs::read_dir(&dir).map_err(io_err("listing", &dir))? {
            let entry = entry.map_err(io_err("listing", &dir))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            let path = entry.path();
            if name.ends_with(".partial") {
                // An unfinished write of the killed process.
                std::fs::remove_file(&path).map_err(io_err("removing", &path))?;
                continue;
            }
            match parse_part_name(&name) {
                Some((r, "results")) => results.push((r, path)),
                Some((r, "timeseries")) => series.push((r, path)),
                _ => {}
            }
        }
        results.sort_by_key(|(r, _)| r.start);
        let mut parts = Vec::new();
        let mut done = id.runs.start;
        for (r, path) in results {
            if r.start == done && r.end > r.start && r.end <= id.runs.end {
                done = r.end;
                let timeseries = series
                    .iter()
                    .position(|(s, _)| *s == r)
                    .map(|i| series.swap_remove(i).1);
                parts.push(Part {
                    runs: r,
                    results: path,
                    timeseries,
                });
            } else {
                std::fs::remove_file(&path).map_err(io_err("removing", &path))?;
            }
        }
        // Time series whose results part was never sealed.
        for (_, path) in series {
            std::fs::remove_file(&path).map_err(io_err("removing", &path))?;
        }
        Ok((
            Self {
                dir,
                identity_sealed: Cell::new(true),
                _lock: lock,
            },
            parts,
        ))
    }

    /// Where part `runs` of `kind` (`results` or `timeseries`) is sealed.
    pub fn part_path(&self, runs: &Range<u64>, kind: &str) -> PathBuf {
        self.dir.join(part_name(runs, kind))
    }

    /// A temporary file in the checkpoint directory (removed on resume if left behind).
    pub fn temp_path(&self, name: &str) -> PathBuf {
        self.dir.join(format!("{name}.partial"))
    }

    /// Removes the checkpoint once its results are published: the files this tool wrote,
    /// then the (empty) directory. Anything else found there stays, and is named.
    pub fn remove(self) -> Result<(), RunError> {
        remove_own_files(&self.dir)?;
        std::fs::remove_dir(&self.dir).map_err(io_err("removing", &self.dir))?;
        if let Some(parent) = self.dir.parent() {
            sync_dir(parent);
        }
        Ok(())
    }

    /// Fails fast, before anything is simulated, when the finished files cannot be
    /// renamed from this checkpoint into `out_dir`: a read-only `out_dir`, or one on
    /// another file system (a mount point), which would otherwise fail only at the end.
    pub fn check_rename_into(&self, out_dir: &Path) -> Result<(), RunError> {
        probe_rename(&self.dir, out_dir)
    }
}

/// Whether `name` is a file this tool writes in a checkpoint directory.
fn is_own_file(name: &str) -> bool {
    name == MANIFEST
        || name == SPEC_COPY
        || name.ends_with(".partial")
        || parse_part_name(name).is_some()
        || name
            .strip_suffix(quarter_sweep_io::CHECKSUM_SUFFIX)
            .is_some_and(|part| parse_part_name(part).is_some())
}

/// Removes the files this tool writes in the checkpoint `dir` (regular files only; a
/// symbolic link is removed itself, never followed). Refuses, removing nothing, when the
/// directory holds anything else.
fn remove_own_files(dir: &Path) -> Result<(), RunError> {
    let mut own = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io_err("listing", dir))? {
        let entry = entry.map_err(io_err("listing", dir))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let kind = entry
            .file_type()
            .map_err(io_err("inspecting", &entry.path()))?;
        if kind.is_dir() || !is_own_file(&name) {
            return Err(RunError::UnsafeCheckpoint {
                path: dir.to_path_buf(),
                why: format!(
                    "it holds {name:?}, which this tool did not write there (nothing was removed)"
                ),
            });
        }
        own.push(entry.path());
    }
    for path in own {
        std::fs::remove_file(&path).map_err(io_err("removing", &path))?;
    }
    Ok(())
}

/// Creates a probe file in `from` and renames it into `into` (then removes it), mapping
/// the two failures a user can act on to a clear [`RunError::OutDirUnusable`].
pub(crate) fn probe_rename(from: &Path, into: &Path) -> Result<(), RunError> {
    let name = format!(".quarter-sweep-probe.{}.partial", std::process::id());
    let probe = from.join(&name);
    quarter_sweep_io::create_temp(&probe).map_err(io_err("creating", &probe))?;
    let target = into.join(&name);
    let renamed = std::fs::rename(&probe, &target);
    let _ = std::fs::remove_file(&probe);
    let _ = std::fs::remove_file(&target);
    renamed.map_err(|source| {
        let why = if source.kind() == std::io::ErrorKind::CrossesDevices {
            let parent = into
                .canonicalize()
                .ok()
                .and_then(|p| p.parent().map(Path::to_path_buf))
                .unwrap_or_else(|| from.to_path_buf());
            format!(
                "it is on another file system than its parent {} (a mount point?), where the \
                 checkpoint lives and finished files are renamed into it from, which cannot \
                 cross file systems; write into a directory inside it instead, e.g. --out {}",
                parent.display(),
                into.join("sweep").display()
            )
        } else if source.kind() == std::io::ErrorKind::ReadOnlyFilesystem {
            "it is on a read-only file system".to_string()
        } else {
            format!("a file cannot be renamed into it ({source})")
        };
        RunError::OutDirUnusable {
            path: into.to_path_buf(),
            why,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn part_names_round_trip_and_sort_in_run_order() {
        let a = part_name(&(0..16384), "results");
        let b = part_name(&(16384..20000), "results");
        assert!(a < b);
        assert_eq!(parse_part_name(&a), Some((0..16384, "results")));
        assert_eq!(
            parse_part_name(&part_name(&(5..9), "timeseries")),
            Some((5..9, "timeseries"))
        );
        assert_eq!(parse_part_name("manifest.txt"), None);
        assert_eq!(parse_part_name("part-1-x.results.parquet"), None);
    }

    #[test]
    fn first_difference_names_the_line() {
        let d = first_difference("a\nb\nc\n", "a\nB\nc\n");
        assert!(
            d.contains("line 2") && d.contains("\"b\"") && d.contains("\"B\""),
            "{d}"
        );
        let d = first_difference("a\n", "a\nb\n");
        assert!(d.contains("line 2") && d.contains("<end of file>"), "{d}");
    }

    #[test]
    fn a_rename_across_file_systems_is_refused_up_front_with_the_remedy() {
        // /dev/shm is a tmpfs on Linux; the scratch directory sits on the disk.
        let disk = tempfile::tempdir().unwrap();
        let Ok(shm) = tempfile::tempdir_in("/dev/shm") else {
            eprintln!("note: no /dev/shm here; the cross-device case is not exercised");
            return;
        };
        use std::os::unix::fs::MetadataExt;
        let dev = |p: &Path| std::fs::metadata(p).unwrap().dev();
        if dev(disk.path()) == dev(shm.path()) {
            eprintln!("note: /dev/shm is on the scratch file system here; not exercised");
            return;
        }
        let e = probe_rename(shm.path(), disk.path()).unwrap_err();
        let msg = e.to_string();
        assert!(
            matches!(e, RunError::OutDirUnusable { .. })
                && msg.contains("another file system")
                && msg.contains("--out"),
            "{msg}"
        );
        // Nothing is left behind on either side, and a same-file-system probe passes.
        assert_eq!(std::fs::read_dir(shm.path()).unwrap().count(), 0);
        assert_eq!(std::fs::read_dir(disk.path()).unwrap().count(), 0);
        let sub = disk.path().join("sub");
        std::fs::create_dir(&sub).unwrap();
        probe_rename(disk.path(), &sub).unwrap();
        assert_eq!(std::fs::read_dir(&sub).unwrap().count(), 0);
    }
}
