//! The output directory as a dataset: a shard's part of the plan and its file names,
//! which files belong to another sweep (or another shard layout), whether a published
//! file is this sweep's, and what `sweep check` says of the directory before a run.

use super::TOOL_VERSION;
use crate::checkpoint::Checkpoint;
use crate::error::RunError;
use crate::plan::Plan;
use quarter_sweep_analysis::footer_metadata;
use std::path::{Path, PathBuf};

/// Part `k` of `n` of a plan (`k` from 1, as in `--shard K/N`): consecutive runs of about
/// `1/n` of the estimated cost ([`Plan::shard_runs`]), written to
/// `results-shard-K-of-N.parquet`. The `n` shards' rows together are the whole sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which part, 1..=n.
    pub k: u64,
    /// How many parts.
    pub n: u64,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("{s:?}: expected K/N with 1 <= K <= N, e.g. 2/8");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (u64, u64) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if n == 0 || k == 0 || k > n {
            return Err(bad());
        }
        Ok(Self { k, n })
    }
}

impl Shard {
    /// `-shard-K-of-N`, the file-name suffix.
    pub fn suffix(&self) -> String {
        format!("-shard-{}-of-{}", self.k, self.n)
    }
}

/// `results.parquet` -> `None`, `results-shard-K-of-N.parquet` (and the time series'
/// `shard-K-of-N.parquet`) -> `Some((K, N))`; anything else is not a dataset file.
fn parse_dataset_name(name: &str) -> Option<Option<(u64, u64)>> {
    let rest = name.strip_suffix(".parquet")?;
    if rest == "results" {
        return Some(None);
    }
    let rest = rest.strip_prefix("results-").unwrap_or(rest);
    let (k, n) = rest.strip_prefix("shard-")?.split_once("-of-")?;
    Some(Some((k.parse().ok()?, n.parse().ok()?)))
}

/// The files of `layout`'s dataset (results, time series, report) that this run must not
/// mix with: written for another spec text, or in another shard layout (a whole-sweep
/// file beside shards, or shards of another N). Each with the reason.
pub(super) fn foreign_dataset(
    layout: &quarter_sweep_io::Layout,
    plan: &Plan,
    shard: Option<Shard>,
) -> Vec<(PathBuf, String)> {
    let ours = shard.map(|s| s.n);
    let mut out = Vec::new();
    let mut scan = |dir: &Path| {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        let mut entries: Vec<_> = entries.filter_map(|e| e.ok()).collect();
        entries.sort_by_key(|e| e.file_name());
        for e in entries {
            let name = e.file_name().to_string_lossy().into_owned();
            let Some(their) = parse_dataset_name(&name) else {
                continue;
            };
            let path = e.path();
            let layout_of = |s: Option<(u64, u64)>| match s {
                None => "the whole sweep".to_string(),
                Some((_, n)) => format!("a shard of {n}"),
            };
            if their.map(|s| s.1) != ours {
                out.push((
                    path,
                    format!(
                        "it holds {}, this run {}",
                        layout_of(their),
                        layout_of(shard.map(|s| (s.k, s.n)))
                    ),
                ));
                continue;
            }
            match footer_metadata(&path) {
                Ok(kv) if kv.get(quarter_sweep_io::SPEC_KEY) == Some(&plan.spec.text) => {}
                Ok(kv) => out.push((
                    path,
                    format!(
                        "it was written for another spec ({})",
                        kv.get(quarter_sweep_io::SPEC_FILE_KEY)
                            .map_or("no spec file named", String::as_str)
                    ),
                )),
                Err(_) => out.push((path, "it is not a results file of this tool".into())),
            }
        }
    };
    scan(layout.dir());
    scan(&layout.timeseries_dir());
    let report = layout.report_dir();
    if !out.is_empty() && std::fs::symlink_metadata(&report).is_ok() {
        out.push((report, "the report of that dataset".into()));
    }
    let indices = layout.sensitivity();
    if !out.is_empty() && std::fs::symlink_metadata(&indices).is_ok() {
        out.push((indices, "the sensitivity indices of that dataset".into()));
    }
    out
}

/// Whether `results` is a published results file of `plan`'s spec text and this version.
pub(super) fn published_is(results: &Path, plan: &Plan) -> bool {
    results.exists()
        && footer_metadata(results).is_ok_and(|kv| {
            kv.get(quarter_sweep_io::SPEC_KEY) == Some(&plan.spec.text)
                && kv.get(quarter_sweep_io::VERSION_KEY).map(String::as_str) == Some(TOOL_VERSION)
        })
}

/// The spec file's path for the footer: relative to the working directory when it lies
/// below it (an absolute path given on the command line), else as given.
pub(super) fn relative_to_cwd(file: &str) -> String {
    let path = Path::new(file);
    if path.is_absolute() {
        if let Some(rel) = std::env::current_dir()
            .ok()
            .and_then(|cwd| path.strip_prefix(cwd).ok().map(Path::to_path_buf))
        {
            return rel.display().to_string();
        }
    }
    file.to_string()
}

/// What `sweep check` says of the output directory `out_dir`: an error if a run into it
/// would fail at the end (its checkpoint path is unusable, it is read-only, or it is on
/// another file system than its parent), else a line saying it is usable. Nothing is left
/// behind: a probe file is created and removed.
pub fn check_output_dir(out_dir: &Path) -> Result<String, RunError> {
    let unusable = |why: String| RunError::OutDirUnusable {
        path: out_dir.to_path_buf(),
        why,
    };
    if out_dir.exists() {
        if !out_dir.is_dir() {
            return Err(unusable("it is not a directory".into()));
        }
        let ckpt = Checkpoint::path_for(out_dir, "")?;
        Checkpoint::vet(&ckpt)?;
        let parent = ckpt.parent().unwrap_or(Path::new("/"));
        crate::checkpoint::probe_rename(parent, out_dir)?;
        return Ok(format!(
            "output: {} exists and can receive the finished files",
            out_dir.display()
        ));
    }
    // It will be created: its nearest existing ancestor must be writable.
    let mut ancestor = out_dir.parent();
    while let Some(a) = ancestor {
        let a = if a.as_os_str().is_empty() {
            Path::new(".")
        } else {
            a
        };
        if a.exists() {
            let probe = a.join(format!(
                ".quarter-sweep-probe.{}.partial",
                std::process::id()
            ));
            quarter_sweep_io::create_temp(&probe)
                .map_err(|e| unusable(format!("it cannot be created in {} ({e})", a.display())))?;
            let _ = std::fs::remove_file(&probe);
            return Ok(format!(
                "output: {} will be created in {}",
                out_dir.display(),
                a.display()
            ));
        }
        ancestor = a.parent();
    }
    Err(unusable("no parent directory of it exists".into()))
}
