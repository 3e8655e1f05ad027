//! Pictures and the reproduction report of a quarter-sweep results directory.
//!
//! [`Results::load`] reads every `results*.parquet` of a directory as one table (shards
//! included) plus the optional `DIR.timeseries/*.parquet`; [`plot`] draws one of five figure
//! kinds to PNG or SVG with plotters and an embedded DejaVu font (no system font library);
//! [`write_report`] writes `DIR.report/report.md` with its tables and
//! `DIR.report/figures/`.
//!
//! Every number in a figure or the report is read from the Parquet files; where several
//! runs share a point (replicates of a random road), their mean is shown and said so.
//!
//! ```no_run
//! use quarter_sweep_report::{plot, PlotKind, PlotRequest, Results};
//! use std::path::Path;
//!
//! let results = Results::load(Path::new("out/pressure_vs_zeta"))?;
//! plot(&results, &PlotRequest {
//!     kind: PlotKind::Heatmap {
//!         metric: "rms_acc_m_s2".into(),
//!         x: "sprung_mass_kg".into(),
//!         y: "damping_n_s_per_m".into(),
//!     },
//!     filters: vec![("model".into(), "linear_passive".into())],
//!     out: "heatmap.png".into(),
//!     size: (900, 650),
//! })?;
//! # Ok::<(), quarter_sweep_report::ReportError>(())
//! ```

mod claims;
mod claims_where;
mod data;
mod groups;
mod plot;
mod report;
mod sensitivity;

pub use claims::{evaluate, Claim, ClaimKind, Claims, Reading, Verdict};
#[doc(hidden)]
pub use claims_where::air_stiffness_side;
pub use data::{Column, Results, Table};
pub use plot::{
    decimate_min_max, fit_title, label, pareto_front, plot, road_label, PlotKind, PlotRequest,
    TimeRange, MAX_SIDE_PX, MIN_SIDE_PX,
};
pub use report::{write_report, ReportSummary, REPORT_METRICS, ROAD_HOLDING_METRICS};
pub use sensitivity::{
    sensitivity, Sensitivity, SensitivityRequest, SensitivityRow, SENSITIVITY_COLUMNS,
};

use std::path::PathBuf;

/// Errors of loading, plotting and reporting.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file-system operation failed.
    #[error("{path}: {source}")]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A Parquet file could not be read.
    #[error("reading {file}: {source}")]
    Parquet {
        /// The file.
        file: PathBuf,
        /// The cause.
        #[source]
        source: parquet::errors::ParquetError,
    },
    /// The directory holds no results file.
    #[error("{dir} holds no results*.parquet (run `sweep run SPEC --out {dir}` first)")]
    NoResults {
        /// The directory.
        dir: PathBuf,
    },
    /// A footer could not be read.
    #[error("{0}")]
    Footer(String),
    /// Publishing a finished file failed.
    #[error(transparent)]
    Publish(#[from] quarter_sweep_io::IoError),
    /// A column type the reader does not know.
    #[error("{file}: column {column} has unsupported type {data_type}")]
    Unsupported {
        /// The file.
        file: PathBuf,
        /// The column.
        column: String,
        /// Its Arrow type.
        data_type: String,
    },
    /// Files or batches disagree on a column.
    #[error("{file}: column {column} does not match the other results files")]
    Inconsistent {
        /// The file.
        file: PathBuf,
        /// The column.
        column: String,
    },
    /// A column the plot needs is not there.
    #[error("no {kind} column {name:?}; available: {}", available.join(", "))]
    MissingColumn {
        /// The column asked for.
        name: String,
        /// What kind of column was needed.
        kind: &'static str,
        /// The columns there are.
        available: Vec<String>,
    },
    /// An axis that was not swept.
    #[error("{axis:?} was not swept in this sweep; swept axes: {}", if available.is_empty() { "none".to_string() } else { available.join(", ") })]
    NotSwept {
        /// The axis asked for.
        axis: String,
        /// The swept axes.
        available: Vec<String>,
    },
    /// A filter that cannot apply.
    #[error("filter {filter}: {why}")]
    BadFilter {
        /// The filter as given.
        filter: String,
        /// Why.
        why: String,
    },
    /// A claims file that does not parse or check.
    #[error("{file}: {why}")]
    Claims {
        /// The claims file.
        file: PathBuf,
        /// What is wrong, with the line and column where known.
        why: String,
    },
    /// Nothing to draw.
    #[error("nothing to draw: {what}")]
    NoData {
        /// What was missing.
        what: String,
    },
    /// An output file name without `.png` or `.svg`.
    #[error("{file}: the figure's file name must end in .png or .svg")]
    BadOutput {
        /// The file.
        file: PathBuf,
    },
    /// A figure size outside the drawable range.
    #[error("{file}: a figure of {width} x {height} px cannot be drawn: each side must be {min} to {max} px (a {max} x {max} PNG already takes 800 MB to draw)")]
    BadSize {
        /// The file.
        file: PathBuf,
        /// Width asked for, px.
        width: u32,
        /// Height asked for, px.
        height: u32,
        /// Smallest side, px.
        min: u32,
        /// Largest side, px.
        max: u32,
    },
    /// plotters failed.
    #[error("drawing {file}: {why}")]
    Draw {
        /// The file.
        file: PathBuf,
        /// plotters' error.
        why: String,
    },
}
