//! A recorded run's time series on its way to its part file. Its samples are held in
//! memory up to [`SPOOL_PIECE_POINTS`] step points; a longer run streams them, piece by
//! piece as it is simulated, into a temporary Parquet file of its own in the checkpoint
//! directory (one row group per piece), whose row groups the part then copies in run
//! order. So a recorded run of any length holds at most one piece in memory (7.3 MB),
//! and the time series of a wave in memory are only those of its short runs.

use crate::error::RunError;
use arrow_array::RecordBatch;
use parquet::arrow::ArrowWriter;
use quarter_sweep_analysis::{
    file_properties, timeseries_batch, timeseries_schema, OutputError, ParquetConcat,
};
use quarter_sweep_model::{Observer, Sample};
use std::fs::File;
use std::path::{Path, PathBuf};

/// Step points of a recorded run held in memory before they are streamed to its spool
/// file: one row group of the time-series file (65,536 points, 7.3 MB of samples).
pub const SPOOL_PIECE_POINTS: usize = crate::plan::RECORD_PIECE_POINTS as usize;

/// Whether the runs of a plan of `n_steps` steps spool their time series.
pub(crate) fn spools(n_steps: usize) -> bool {
    n_steps + 1 > SPOOL_PIECE_POINTS
}

/// A recorded run's finished time series.
pub(crate) enum Series {
    /// A short run's, as Arrow columns.
    Memory(RecordBatch),
    /// A long run's, in its spool file.
    Spooled(SpoolFile),
}

/// A finished spool file, removed when dropped (once copied into its part, or when its
/// wave is abandoned).
pub(crate) struct SpoolFile {
    pub path: PathBuf,
}

impl Drop for SpoolFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Where a batch's recorded runs spool: the directory, or `None` to hold every series
/// in memory (the in-memory tables of the Python package, which return them whole).
#[derive(Clone, Copy)]
pub(crate) struct Spool<'a> {
    pub dir: Option<&'a Path>,
}

impl Spool<'_> {
    /// The spool file of run `run_id`: a temporary file of the checkpoint (removed on a
    /// resume if a killed process left it).
    fn path(dir: &Path, run_id: u64) -> PathBuf {
        dir.join(format!("series-{run_id}.partial"))
    }
}

/// The observer of one recorded run: collects its samples and spools them when long.
pub(crate) struct SeriesRecorder {
    run_id: u64,
    samples: Vec<Sample>,
    /// The spool file's path, when the run may spool.
    spool: Option<PathBuf>,
    writer: Option<ArrowWriter<File>>,
    /// The first failure to spool; later pieces are dropped, and [`Self::finish`] says it.
    error: Option<OutputError>,
}

impl SeriesRecorder {
    /// The recorder of run `run_id` of `n_steps` steps (`n_steps + 1` points).
    pub fn new(run_id: u64, n_steps: usize, spool: Spool) -> Self {
        let points = n_steps + 1;
        let spool = spool.dir.map(|d| Spool::path(d, run_id));
        let capacity = match spool {
            Some(_) => points.min(SPOOL_PIECE_POINTS),
            None => points,
        };
        Self {
            run_id,
            samples: Vec::with_capacity(capacity),
            spool,
            writer: None,
            error: None,
        }
    }

    /// Writes the samples held to the spool file (opened on the first piece) as one row
    /// group, and empties them.
    fn spill(&mut self) {
        if self.error.is_none() {
            if let Err(e) = self.try_spill() {
                self.error = Some(e);
                self.writer = None;
            }
        }
        self.samples.clear();
    }

    fn try_spill(&mut self) -> Result<(), OutputError> {
        let path = self.spool.as_ref().expect("only a spooling run spills");
        let parquet_err = |source| OutputError::Parquet {
            path: path.clone(),
            source,
        };
        if self.writer.is_none() {
            let file = quarter_sweep_io::create_temp(path).map_err(|source| OutputError::Io {
                op: "creating",
                path: path.clone(),
                source,
            })?;
            let schema = timeseries_schema();
            let props = file_properties(&schema, &[]);
            self.writer =
                Some(ArrowWriter::try_new(file, schema, Some(props)).map_err(parquet_err)?);
        }
        let batch =
            timeseries_batch(self.run_id, &self.samples).map_err(|source| OutputError::Arrow {
                path: path.clone(),
                source,
            })?;
        let w = self.writer.as_mut().expect("opened above");
        w.write(&batch).map_err(parquet_err)?;
        w.flush().map_err(parquet_err)?;
        super::publish::test_pause("spooled");
        Ok(())
    }

    /// The run's series: in memory if it never spooled, else its closed spool file.
    pub fn finish(mut self) -> Result<Series, OutputError> {
        if self.writer.is_none() && self.error.is_none() {
            return timeseries_batch(self.run_id, &self.samples)
                .map(Series::Memory)
                .map_err(|source| OutputError::Arrow {
                    path: PathBuf::from("the time series"),
                    source,
                });
        }
        if !self.samples.is_empty() {
            self.spill();
        }
        let path = self.spool.take().expect("a spooled run has a spool path");
        // From here the file is removed whatever happens.
        let file = SpoolFile { path };
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        let w = self.writer.take().expect("a spooled run has its writer");
        w.close().map_err(|source| OutputError::Parquet {
            path: file.path.clone(),
            source,
        })?;
        Ok(Series::Spooled(file))
    }
}

impl Observer for SeriesRecorder {
    #[inline]
    fn observe(&mut self, sample: &Sample) {
        self.samples.push(*sample);
        if self.samples.len() == SPOOL_PIECE_POINTS && self.spool.is_some() {
            self.spill();
        }
    }
}

impl Drop for SeriesRecorder {
    /// A recorder dropped unfinished (a panic elsewhere) removes its spool file.
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            if let Some(path) = &self.spool {
                let _ = std::fs::remove_file(path);
            }
        }
    }
}

/// Appends the series of `series` (in run order) to `w` (made by
/// [`ParquetConcat::create_for`]): short runs' batches encoded in row groups of [`quarter_sweep_analysis::ROW_GROUP_ROWS`] rows as one writer of them
/// all would cut them, each spooled run's row groups copied.
pub(crate) fn append_series(w: &mut ParquetConcat, series: &[Series]) -> Result<(), RunError> {
    for s in series {
        match s {
            Series::Memory(b) => w.append_batch(b)?,
            Series::Spooled(file) => {
                w.append_file(&file.path)?;
            }
        }
    }
    Ok(())
}
