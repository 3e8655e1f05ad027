//! The output directory as a dataset: where each file lives ([`Layout`]), the footer keys
//! and the one footer reader ([`read_footer`]), and the one atomic-write helper
//! ([`write_atomic`], [`publish`]) that results, checkpoints, figures and reports go
//! through.
//!
//! `DIR` is a dataset of results only: `DIR/results.parquet` (or one
//! `results-shard-K-of-N.parquet` per shard), and nothing else, so that pandas
//! (`pd.read_parquet(DIR)`), Polars (`pl.read_parquet(DIR + "/*.parquet")` and
//! `pl.scan_parquet(DIR)`) and DuckDB read it as the results table. Everything else a
//! command writes lives beside it: the time series in `DIR.timeseries/` and `sweep
//! report`'s output in `DIR.report/`. (A `_`-prefixed entry inside `DIR` was tried first:
//! pandas and DuckDB skip it, but Polars 2.2's `scan_parquet(DIR)` reads every file below
//! the directory, `_` and `.` entries included, and fails on the report's files.)
//!
//! ```
//! use quarter_sweep_io::{read_footer, write_atomic, Layout, SPEC_KEY};
//! let dir = tempfile::tempdir().unwrap();
//! let layout = Layout::new(dir.path(), None);
//! assert!(layout.results().ends_with("results.parquet"));
//! assert!(layout.timeseries().to_string_lossy().ends_with(".timeseries/results.parquet"));
//! write_atomic(&layout.report_dir().join("report.md"), b"# report\n").unwrap();
//! assert_eq!(std::fs::read(layout.report_dir().join("report.md")).unwrap(), b"# report\n");
//! assert!(read_footer(&layout.results()).is_err()); // nothing written there yet
//! # let _ = SPEC_KEY;
//! ```

pub mod columns;

use parquet::file::reader::{FileReader, SerializedFileReader};
use std::collections::HashMap;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Footer key of the spec text, verbatim.
pub const SPEC_KEY: &str = "quarter_sweep.spec";
/// Footer key of the spec file's path as given.
pub const SPEC_FILE_KEY: &str = "quarter_sweep.spec_file";
/// Footer key of the tool version.
pub const VERSION_KEY: &str = "quarter_sweep.version";
/// Footer key of the run summary (JSON).
pub const SUMMARY_KEY: &str = "quarter_sweep.summary";

/// Suffix of the directory beside `DIR` holding the recorded time series.
pub const TIMESERIES_SUFFIX: &str = ".timeseries";

/// Suffix of a sealed checkpoint part's checksum file, `PART.crc32`: `CRC LEN`, the
/// CRC-32 (hex) and length of the whole part, written once the part is sealed. A resume
/// trusts a part only if its bytes still match: the Parquet reader can loop forever on a
/// damaged file (pages, or the footer's page offsets), which the fuzzer found.
pub const CHECKSUM_SUFFIX: &str = ".crc32";

/// The checksum file of the part at `path` (`PATH.crc32`).
pub fn checksum_path(path: &Path) -> PathBuf {
    let mut name = path.as_os_str().to_owned();
    name.push(CHECKSUM_SUFFIX);
    PathBuf::from(name)
}

/// The `CRC LEN` checksum of the whole file at `path`.
pub fn file_checksum(path: &Path) -> std::io::Result<String> {
    let mut w = Crc32Writer::new(std::io::sink());
    std::io::copy(&mut File::open(path)?, &mut w)?;
    Ok(w.checksum())
}

/// A writer that counts and CRC-32s what passes through it.
#[derive(Debug)]
pub struct Crc32Writer<W> {
    inner: W,
    hasher: crc32fast::Hasher,
    len: u64,
}

impl<W: std::io::Write> Crc32Writer<W> {
    /// Wraps `inner`.
    pub fn new(inner: W) -> Self {
        Self {
            inner,
            hasher: crc32fast::Hasher::new(),
            len: 0,
        }
    }

    /// `CRC LEN` of what was written so far ([`CHECKSUM_SUFFIX`]).
    pub fn checksum(&self) -> String {
        format!("{:08x} {}", self.hasher.clone().finalize(), self.len)
    }

    /// The wrapped writer.
    pub fn into_inner(self) -> W {
        self.inner
    }
}

impl<W: std::io::Write> std::io::Write for Crc32Writer<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.hasher.update(&buf[..n]);
        self.len += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// Whether the file at `path` is whole and unchanged: its checksum file
/// ([`checksum_path`]) must exist and match it (`Err` says why not).
pub fn check_file_checksum(path: &Path) -> Result<(), String> {
    let sealed = std::fs::read_to_string(checksum_path(path))
        .map_err(|e| format!("its checksum file cannot be read ({e})"))?;
    let ok = sealed
        .trim()
        .split_once(' ')
        .and_then(|(c, l)| Some((u32::from_str_radix(c, 16).ok()?, l.parse::<u64>().ok()?)))
        .is_some();
    if !ok {
        return Err(format!("its checksum file holds {sealed:?}, not `CRC LEN`"));
    }
    let actual = file_checksum(path).map_err(|e| format!("it cannot be read ({e})"))?;
    if actual != sealed.trim() {
        return Err(
            "its bytes do not match the checksum sealed with it (the file was damaged)".into(),
        );
    }
    Ok(())
}
/// Suffix of the directory beside `DIR` holding `sweep report`'s output.
pub const REPORT_SUFFIX: &str = ".report";

/// Suffix of the Sobol' indices table beside `DIR` (`DIR.sensitivity.parquet`).
pub const SENSITIVITY_SUFFIX: &str = ".sensitivity.parquet";

/// Errors of the I/O layer, naming the path and what was attempted.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// A file-system operation failed.
    #[error("{op} {path}: {source}")]
    Fs {
        /// What was attempted.
        op: &'static str,
        /// The path.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A Parquet footer could not be read.
    #[error("reading the Parquet footer of {path}: {source}")]
    Footer {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: parquet::errors::ParquetError,
    },
}

fn fs<'a>(op: &'static str, path: &'a Path) -> impl FnOnce(std::io::Error) -> IoError + 'a {
    move |source| IoError::Fs {
        op,
        path: path.to_path_buf(),
        source,
    }
}

/// Where the files of one output directory (and shard) live.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    dir: PathBuf,
    /// `-shard-K-of-N` or empty.
    shard: Option<(u64, u64)>,
}

impl Layout {
    /// The layout of `dir`, for shard `(k, n)` (1-based) or the whole sweep.
    pub fn new(dir: &Path, shard: Option<(u64, u64)>) -> Self {
        Self {
            dir: dir.to_path_buf(),
            shard,
        }
    }

    /// The dataset directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// `DIR/results.parquet` or `DIR/results-shard-K-of-N.parquet`.
    pub fn results(&self) -> PathBuf {
        match self.shard {
            None => self.dir.join("results.parquet"),
            Some((k, n)) => self.dir.join(format!("results-shard-{k}-of-{n}.parquet")),
        }
    }

    /// `DIR` with `suffix` added to its last component (`out/paper` -> `out/paper.report`).
    fn beside(&self, suffix: &str) -> PathBuf {
        let mut name = self
            .dir
            .file_name()
            .map(|n| n.to_os_string())
            .unwrap_or_else(|| "out".into());
        name.push(suffix);
        self.dir.with_file_name(name)
    }

    /// `DIR.timeseries/`, the time-series dataset.
    pub fn timeseries_dir(&self) -> PathBuf {
        self.beside(TIMESERIES_SUFFIX)
    }

    /// `DIR.timeseries/results.parquet` or `DIR.timeseries/shard-K-of-N.parquet`.
    pub fn timeseries(&self) -> PathBuf {
        let d = self.timeseries_dir();
        match self.shard {
            None => d.join("results.parquet"),
            Some((k, n)) => d.join(format!("shard-{k}-of-{n}.parquet")),
        }
    }

    /// `DIR.report/`.
    pub fn report_dir(&self) -> PathBuf {
        self.beside(REPORT_SUFFIX)
    }

    /// `DIR.sensitivity.parquet`, what `sweep sensitivity` writes.
    pub fn sensitivity(&self) -> PathBuf {
        self.beside(SENSITIVITY_SUFFIX)
    }

    /// `DIR.report/figures`.
    pub fn figures_dir(&self) -> PathBuf {
        self.report_dir().join("figures")
    }
}

/// The footer key-value metadata of a Parquet file.
pub fn read_footer(path: &Path) -> Result<HashMap<String, String>, IoError> {
    let file = File::open(path).map_err(fs("opening", path))?;
    let reader = SerializedFileReader::new(file).map_err(|source| IoError::Footer {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(reader
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kv| {
            kv.iter()
                .map(|kv| (kv.key.clone(), kv.value.clone().unwrap_or_default()))
                .collect()
        })
        .unwrap_or_default())
}

/// What a Parquet file's footer says of it: key-value metadata, row count and the Arrow
/// schema its writer stored.
#[derive(Debug)]
pub struct FooterSummary {
    /// Key-value metadata.
    pub kv: HashMap<String, String>,
    /// Rows in the file.
    pub num_rows: i64,
    /// The Arrow schema.
    pub schema: arrow_schema::Schema,
}

/// Reads the footer of `path`: metadata, row count and schema, without reading a page.
pub fn read_footer_summary(path: &Path) -> Result<FooterSummary, IoError> {
    let file = File::open(path).map_err(fs("opening", path))?;
    let footer_err = |source| IoError::Footer {
        path: path.to_path_buf(),
        source,
    };
    let reader = SerializedFileReader::new(file).map_err(footer_err)?;
    let meta = reader.metadata().file_metadata();
    let schema =
        parquet::arrow::parquet_to_arrow_schema(meta.schema_descr(), meta.key_value_metadata())
            .map_err(footer_err)?;
    Ok(FooterSummary {
        kv: meta
            .key_value_metadata()
            .map(|kv| {
                kv.iter()
                    .map(|kv| (kv.key.clone(), kv.value.clone().unwrap_or_default()))
                    .collect()
            })
            .unwrap_or_default(),
        num_rows: meta.num_rows(),
        schema,
    })
}

/// Fsyncs a directory, so a rename into it survives a power cut (best effort: some file
/// systems cannot sync a directory).
pub fn sync_dir(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

/// The temporary name of `path` while it is written: `.NAME.partial` beside it (a
/// `.`-prefixed name, which dataset readers skip).
pub fn temp_beside(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.partial", std::process::id()))
}

/// Creates the temporary file `path` for writing, as a new file: a file or symbolic link
/// already at `path` (a killed process's leftover, or one planted there) is removed, never
/// written through, and the file is then created with `O_CREAT | O_EXCL`, which does not
/// follow a symbolic link. Every temporary file of the tool is opened here.
pub fn create_temp(path: &Path) -> std::io::Result<File> {
    let open = || {
        std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
    };
    match open() {
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            std::fs::remove_file(path)?;
            open()
        }
        r => r,
    }
}

/// Renames the finished temporary file `temp` to `path`, after fsyncing it, and fsyncs
/// the directory: readers see the old file or the whole new one, never a part.
pub fn publish(temp: &Path, path: &Path) -> Result<(), IoError> {
    File::open(temp)
        .and_then(|f| f.sync_all())
        .map_err(fs("syncing", temp))?;
    std::fs::rename(temp, path).map_err(fs("renaming into place", path))?;
    if let Some(dir) = path.parent() {
        sync_dir(dir);
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically (creating its directory): a temporary file beside
/// it, fsynced, renamed into place, the directory fsynced.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(fs("creating", dir))?;
    }
    let temp = temp_beside(path);
    let result = create_temp(&temp)
        .and_then(|mut f| f.write_all(bytes))
        .map_err(fs("writing", &temp))
        .and_then(|()| publish(&temp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_paths_and_dataset_rule() {
        let l = Layout::new(Path::new("out/x"), Some((2, 3)));
        assert_eq!(l.results(), Path::new("out/x/results-shard-2-of-3.parquet"));
        assert_eq!(
            l.timeseries(),
            Path::new("out/x.timeseries/shard-2-of-3.parquet")
        );
        assert_eq!(l.figures_dir(), Path::new("out/x.report/figures"));
        // Nothing but the results lives inside DIR.
        for p in [l.timeseries(), l.report_dir(), l.figures_dir()] {
            assert!(!p.starts_with("out/x/"), "{p:?}");
        }
    }

    #[test]
    #[cfg(unix)]
    fn a_link_planted_at_the_temporary_name_is_replaced_not_written_through() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim.txt");
        std::fs::write(&victim, b"precious").unwrap();
        let path = dir.path().join("report.md");
        std::os::unix::fs::symlink(&victim, temp_beside(&path)).unwrap();
        write_atomic(&path, b"# report\n").unwrap();
        assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
        assert_eq!(std::fs::read(&path).unwrap(), b"# report\n");
        assert!(!temp_beside(&path).exists() && !temp_beside(&path).is_symlink());
    }

    #[test]
    fn atomic_write_replaces_and_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a/b.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(p.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("b.txt")]);
    }
}
