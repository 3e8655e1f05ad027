//! Analysis of quarter-car runs: streaming metric accumulators (per lane and per 8-lane
//! chunk), Ogata step characteristics, ISO 2631-1 Wk comfort, linear analysis with faer (modes, frequency
//! response, exact responses, stationary RMS from the Lyapunov equation), and the Parquet
//! output (results and time-series tables, written atomically).
//!
//! The crate knows nothing of YAML: it turns what the kernel observes into numbers and
//! files.
//!
//! # Example
//!
//! ```
//! use quarter_sweep_analysis::{LinearQuarterCar, MetricAccumulator, MetricConfig, StepTarget};
//! use quarter_sweep_engine::simulate_car;
//! use quarter_sweep_model::{CarParams, ControlMode, ModelKind, Road};
//!
//! let car = CarParams::default();
//! let road = Road::Step { amplitude_m: 0.05, t0_s: 0.0 }.profile(1e-3, 10_000);
//! let config = MetricConfig {
//!     dt_s: 1e-3,
//!     warmup_steps: 0,
//!     step: Some(StepTarget { t0_s: 0.0, final_value_m: 0.05 }),
//! };
//! let mut acc = MetricAccumulator::new(&config);
//! let outcome = simulate_car(&car, ModelKind::LINEAR_PASSIVE, &road, ControlMode::PerStep, &mut acc);
//! assert!(outcome.status.is_ok());
//! let metrics = acc.finish().unwrap();
//! let overshoot = metrics.step.unwrap().overshoot_pct.unwrap();
//! // The body mode of the seed car (0.78 Hz) is damped at about 10 %.
//! let body = LinearQuarterCar::linear(&car).modes().unwrap()[0];
//! assert!((body.damping_ratio - 0.10).abs() < 0.02);
//! // Its x_s step response overshoots by about 76 % (the damper zero adds to it).
//! assert!(overshoot > 60.0 && overshoot < 90.0);
//! ```

mod air2_linear;
mod comfort;
mod linear;
mod metrics;
mod output;

pub use air2_linear::LinearAir2QuarterCar;
pub use comfort::{comfort_class, wk_magnitude, Biquad, WkFilter, COMFORT_CLASSES};
pub use linear::{
    active_lqr_random_road, active_lqr_random_road_with_gain, ActiveLqr, FrequencyResponse,
    LinearError, LinearQuarterCar, LqrAnalysisError, Mode, StationaryRms,
};
pub use metrics::{
    MetricAccumulator, MetricChunk, MetricConfig, MetricRegs, Metrics, RoadHolding,
    StepCharacteristics, StepTarget,
};
pub use output::{
    file_properties, footer_metadata, temp_path_for, timeseries_batch, timeseries_schema,
    writer_properties, AtomicParquetWriter, OutputError, ParquetConcat, ResultRow, ResultsSchema,
    ROW_GROUP_ROWS,
};
