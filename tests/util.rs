//! Helpers: run the real binary, read its Parquet output.

use arrow_array::RecordBatch;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A scratch directory removed at the end of the test.
pub struct Scratch {
    pub dir: tempfile::TempDir,
}

impl Scratch {
    pub fn new() -> Self {
        Self {
            dir: tempfile::tempdir().expect("temp dir"),
        }
    }

    pub fn path(&self) -> &Path {
        self.dir.path()
    }

    /// Writes a spec file and returns its path.
    pub fn spec(&self, name: &str, text: impl AsRef<[u8]>) -> PathBuf {
        let p = self.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    }
}

/// Runs `sweep` with the arguments.
pub fn sweep<I, S>(args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    Command::new(env!("CARGO_BIN_EXE_sweep"))
        .args(args)
        .output()
        .expect("run sweep")
}

/// Runs `sweep run SPEC --out OUT` plus extra arguments.
pub fn run_sweep(spec: &Path, out: &Path, extra: &[&str]) -> Output {
    run_sweep_with_env(spec, out, extra, &[])
}

/// [`run_sweep`] with environment variables set for the process.
pub fn run_sweep_with_env(spec: &Path, out: &Path, extra: &[&str], env: &[(&str, &str)]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sweep"))
        .arg("run")
        .arg(spec)
        .arg("--out")
        .arg(out)
        .args(extra)
        .envs(env.iter().copied())
        .output()
        .expect("run sweep")
}

/// Runs `sweep run SPEC --out OUT --quiet` plus extra arguments and asserts success.
pub fn run_ok(spec: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec!["--quiet"];
    args.extend_from_slice(extra);
    let o = run_sweep(spec, out, &args);
    assert!(
        o.status.success(),
        "sweep run {} --out {} {args:?} failed: {}",
        spec.display(),
        out.display(),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Reads a whole Parquet file: its batches and footer key-value metadata.
pub fn read_parquet(path: &Path) -> (Vec<RecordBatch>, HashMap<String, String>) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("open {}: {e}", path.display()));
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).unwrap();
    let kv = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|v| {
            v.iter()
                .map(|kv| (kv.key.clone(), kv.value.clone().unwrap_or_default()))
                .collect()
        })
        .unwrap_or_default();
    let batches = builder
        .build()
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
    (batches, kv)
}

/// Concatenates batches into one.
pub fn concat(batches: &[RecordBatch]) -> RecordBatch {
    arrow_select::concat::concat_batches(&batches[0].schema(), batches).unwrap()
}

/// Names of the `.parquet` files in a directory.
pub fn parquet_files(dir: &Path) -> Vec<String> {
    match std::fs::read_dir(dir) {
        Err(_) => vec![],
        Ok(rd) => rd
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".parquet"))
            .collect(),
    }
}

/// The time series of an output directory (`DIR.timeseries/results.parquet`).
pub fn timeseries_of(out: &Path) -> PathBuf {
    quarter_sweep_io::Layout::new(out, None).timeseries()
}

/// The report directory of an output directory (`DIR.report/`).
pub fn report_of(out: &Path) -> PathBuf {
    quarter_sweep_io::Layout::new(out, None).report_dir()
}
