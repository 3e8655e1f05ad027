//! Errors of spec parsing, validation and sweep execution.

use std::fmt;
use std::path::PathBuf;

/// Where in the spec file something is: `file:line:column`, or just `file`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Loc {
    /// The spec file as given.
    pub file: String,
    /// 1-based line, when known.
    pub line: Option<u64>,
    /// 1-based column, when known.
    pub column: Option<u64>,
}

impl fmt::Display for Loc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.line, self.column) {
            (Some(l), Some(c)) => write!(f, "{}:{l}:{c}", self.file),
            (Some(l), None) => write!(f, "{}:{l}", self.file),
            _ => write!(f, "{}", self.file),
        }
    }
}

/// A spec that cannot be run. Every message names the file, the line and column where
/// known, the key path, the bad value and what is allowed.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// The file could not be read.
    #[error("{file}: cannot read the spec: {source}")]
    Read {
        /// The file.
        file: String,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The file is not UTF-8.
    #[error("{loc}: the spec is not valid UTF-8 text (first bad byte here); save it as UTF-8")]
    NotUtf8 {
        /// Where the first invalid byte is.
        loc: Loc,
    },
    /// The path is not a regular file.
    #[error("{file}: cannot read the spec: it is {what}; a spec is a YAML text file")]
    NotAFile {
        /// The path.
        file: String,
        /// What it is.
        what: &'static str,
    },
    /// The file is larger than a spec can be.
    #[error("{file}: the spec is {bytes} bytes, more than the {max} a spec may have; is it the right file?")]
    TooBig {
        /// The path.
        file: String,
        /// Its size (or what was read of it).
        bytes: u64,
        /// The limit.
        max: u64,
    },
    /// The file holds a NUL byte: binary data, not YAML text.
    #[error("{loc}: the spec holds a NUL byte (here): it is binary data, not YAML text")]
    NotText {
        /// Where the first NUL byte is.
        loc: Loc,
    },
    /// The file holds no YAML document.
    #[error(
        "{file}: the spec is empty; it needs at least a `roads:` list (see README, Spec reference)"
    )]
    Empty {
        /// The file.
        file: String,
    },
    /// The YAML does not parse or does not fit the spec's shape (unknown key, wrong type).
    #[error("{loc}: {key}{message}")]
    Yaml {
        /// Where.
        loc: Loc,
        /// The key on that line, as `key `<name>`: `, or empty.
        key: String,
        /// The parser's message.
        message: String,
    },
    /// A value is out of its allowed range.
    #[error("{loc}: {key} = {value} is not allowed: {allowed}")]
    Invalid {
        /// Where.
        loc: Loc,
        /// Key path, `section.key`.
        key: String,
        /// The offending value.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// The sweep is larger than the cap.
    #[error("{loc}: the sweep has {runs} runs, more than the cap of {cap}; the largest axes are {largest}: narrow them or split the spec into several")]
    TooLarge {
        /// Where (the file).
        loc: Loc,
        /// Runs in the sweep.
        runs: u128,
        /// The cap.
        cap: u64,
        /// The largest axes with their sizes.
        largest: String,
    },
}

impl SpecError {
    /// Where the error is: the file, and the line and column where known.
    pub fn loc(&self) -> Loc {
        let file = |f: &String| Loc {
            file: f.clone(),
            line: None,
            column: None,
        };
        match self {
            Self::Read { file: f, .. }
            | Self::NotAFile { file: f, .. }
            | Self::TooBig { file: f, .. }
            | Self::Empty { file: f } => file(f),
            Self::NotUtf8 { loc }
            | Self::NotText { loc }
            | Self::Yaml { loc, .. }
            | Self::Invalid { loc, .. }
            | Self::TooLarge { loc, .. } => loc.clone(),
        }
    }

    /// The key the error is about (`section.key` for a value out of range, the key on
    /// the line for a parse error), when there is one.
    pub fn key(&self) -> Option<String> {
        match self {
            Self::Invalid { key, .. } => Some(key.clone()),
            // Written as "key `name`: " (see the variant).
            Self::Yaml { key, .. } => key
                .split('`')
                .nth(1)
                .filter(|k| !k.is_empty())
                .map(str::to_string),
            _ => None,
        }
    }
}

/// Errors while running a sweep.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// Writing output failed.
    #[error(transparent)]
    Output(#[from] quarter_sweep_analysis::OutputError),
    /// The output directory could not be created.
    #[error("creating output directory {path}: {source}")]
    OutDir {
        /// The directory.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// `QUARTER_SWEEP_BACKEND` names a back end this process cannot use.
    #[error(transparent)]
    Backend(#[from] quarter_sweep_model::BackendError),
    /// The thread pool could not be built.
    #[error("building a pool of {threads} threads: {message}")]
    Pool {
        /// Requested threads.
        threads: usize,
        /// The cause.
        message: String,
    },
    /// More worker threads than allowed.
    #[error("--threads {threads} is more than {allowed} ({cores} core(s) available here): extra threads only add overhead; use --threads 0 for one per core{}", if *allowed < 1024 { ", or --oversubscribe to allow up to 1024" } else { "" })]
    TooManyThreads {
        /// Threads asked for.
        threads: usize,
        /// Cores available to this process.
        cores: usize,
        /// The most allowed.
        allowed: usize,
    },
    /// A file operation of the I/O layer failed.
    #[error(transparent)]
    Io(#[from] quarter_sweep_io::IoError),
    /// A checkpoint file operation failed.
    #[error("{op} {path}: {source}")]
    Checkpoint {
        /// What was attempted.
        op: &'static str,
        /// The path.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A checkpoint directory is not one this tool wrote.
    #[error("{path} is not a usable sweep checkpoint: {message}; remove it to start over")]
    BadCheckpoint {
        /// The checkpoint directory.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The output directory holds another sweep's dataset, and `--force` was not given.
    #[error("{dir} holds another sweep's dataset, which this run would mix with its own: {}. Run with --force to replace that whole dataset (results, time series, report) with this run's, or choose another --out", files.join("; "))]
    ForeignDataset {
        /// The output directory.
        dir: PathBuf,
        /// Each foreign file with the reason.
        files: Vec<String>,
    },
    /// The checkpoint path holds something this tool must not use or remove.
    #[error("{path} cannot be used as this sweep's checkpoint: {why}. Move it away and run again")]
    UnsafeCheckpoint {
        /// The checkpoint path.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// The output directory cannot receive the finished files.
    #[error("the output directory {path} cannot be used: {why}")]
    OutDirUnusable {
        /// The output directory.
        path: PathBuf,
        /// Why.
        why: String,
    },
    /// `--resume` with another spec, version or shard than the checkpoint's.
    #[error("cannot resume: the unfinished sweep in {checkpoint} was started with {what}. Run this spec with another --out, or remove {checkpoint} to start over")]
    SpecMismatch {
        /// The checkpoint directory.
        checkpoint: PathBuf,
        /// What differs.
        what: String,
    },
    /// `--resume` into a directory whose finished results come from another spec.
    #[error("cannot resume: {results} holds the finished results of a different spec ({what}). Run this spec with another --out, or without --resume to overwrite it")]
    FinishedMismatch {
        /// The finished results file.
        results: PathBuf,
        /// What differs.
        what: String,
    },
    /// A checkpoint holds saved runs and `--resume` was not given.
    #[error("{checkpoint} holds an unfinished sweep for this output directory ({done} of {total} runs saved). Finish it with --resume, or remove that directory to start over")]
    Unfinished {
        /// The checkpoint directory.
        checkpoint: PathBuf,
        /// Runs saved.
        done: u64,
        /// Runs in this process's part of the plan.
        total: u64,
    },
    /// Another process is running the same output directory (and shard).
    #[error("{checkpoint} is in use by another sweep running into the same output directory (and shard): wait for it to finish or stop it, then --resume")]
    Busy {
        /// The checkpoint directory.
        checkpoint: PathBuf,
    },
    /// An in-memory run ([`crate::run_tables`]) was cancelled: nothing is kept.
    #[error("interrupted after {done} of {total} runs; an in-memory run keeps nothing of an unfinished sweep")]
    Cancelled {
        /// Runs finished when it stopped.
        done: u64,
        /// Runs in this part of the plan.
        total: u64,
    },
    /// Stopped by a signal (Ctrl-C); the saved runs are kept.
    #[error("interrupted: {done} of {total} runs are saved in {checkpoint}")]
    Interrupted {
        /// The checkpoint directory.
        checkpoint: PathBuf,
        /// Runs saved.
        done: u64,
        /// Runs in this process's part of the plan.
        total: u64,
    },
}
