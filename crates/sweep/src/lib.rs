//! The sweep engine: YAML spec -> checked [`Spec`] -> [`Plan`] of runs -> batches on a
//! rayon pool -> rows -> Parquet.
//!
//! # Example
//!
//! ```
//! use quarter_sweep::{Plan, RunOptions, Spec};
//!
//! let yaml = "
//! simulation: {dt_s: 0.001, duration_s: 2.0, warmup_s: 0.5}
//! air_spring: {v0_m3: [0.08, 0.095]}
//! models: [linear_passive, air_passive]
//! roads:
//!   - step: {amplitude_m: 0.05}
//! ";
//! let spec = Spec::parse("inline.yaml", yaml.as_bytes()).unwrap();
//! let plan = Plan::new(spec);
//! // An air-spring key multiplies only the air spring: 1 linear run + 2 air runs.
//! assert_eq!(plan.total_runs(), 3);
//! let out = std::env::temp_dir().join(format!("qs-doc-{}", std::process::id()));
//! let opts = RunOptions { threads: 1, ..RunOptions::new(&out) };
//! let summary = quarter_sweep::run(&plan, &opts).unwrap();
//! assert_eq!(summary.status_counts[0], ("ok", 3));
//! assert!(out.join("results.parquet").exists());
//! # std::fs::remove_dir_all(out).unwrap();
//! ```
// Spec errors carry their location and values by value; they are built once per failed
// parse, so boxing them to shrink `Result` buys nothing.
#![allow(clippy::result_large_err)]

mod check;
pub mod checkpoint;
mod error;
mod exec;
#[doc(hidden)]
pub mod fuzzing;
mod param;
mod plan;
mod points;
mod spec;

pub use check::{
    check_figures, check_report, estimate_car_steps_per_s, printable, printable_lines,
    CheckFigures, RECORD_WARN_BYTES,
};
pub use error::{Loc, RunError, SpecError};
pub use exec::{
    check_output_dir, plan_table, resume_checkpoint, run, run_tables, worker_threads, RunOptions,
    RunSummary, Shard, TableOptions, Tables, DEFAULT_BATCH_SIZE, DEFAULT_CHECKPOINT_RUNS,
    MAX_THREADS, OVERSUBSCRIBE_FACTOR, RECORD_WAVE_POINTS, TOOL_VERSION, WAVE_CAR_STEPS,
};
pub use param::Values;
pub use plan::{Batch, Group, Plan, RECORD_BATCH_POINTS, RECORD_PIECE_POINTS};
pub use points::{load_points, parse_points_csv, Points, PointsError, MAX_POINTS};
pub use quarter_sweep_design::{Bounds, DesignKind, Scale};
pub use spec::{
    first_car, road_seed, Axis, RecordFilter, RoadCase, SampledDesign, Simulation, Spec, MAX_RUNS,
    MAX_SPEC_BYTES, RK4_STABILITY_LIMIT,
};
