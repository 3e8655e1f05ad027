//! Physics of the quarter-car models of the seed paper: parameters, springs, dampers,
//! roads, a structure-of-arrays batch and its fixed-step RK4 kernel.
//!
//! The crate knows nothing of metrics or files: a caller passes an [`Observer`] that sees
//! every step point of every car. Units are SI and are written in every name.
//!
//! - Springs: `linear` (`F = k_s (x_s - x_u)`) and `air` ([`AirSpring`]: seed eqs. 4-8 with
//!   a bag-plus-reservoir volume).
//! - Dampers: `passive` (`F = c_s (v_s - v_u)`) and on/off `skyhook` (seed Section 3 with
//!   its sign corrected), controlled [`ControlMode::PerStep`] or [`ControlMode::PerStage`].
//! - Roads ([`Road`]): `step`, `bump`, `sine` and ISO 8608 random roads, sampled once on
//!   a `dt/2` grid into a shared [`RoadProfile`].
//!
//! # Example
//!
//! ```
//! use quarter_sweep_model::{CarBatch, CarParams, ControlMode, ModelKind, Recorder, Road};
//!
//! let road = Road::Step { amplitude_m: 0.05, t0_s: 0.0 }.profile(1e-3, 5000);
//! let batch = CarBatch::from_cars(&[CarParams::default()]);
//! let lanes = batch.simulate(ModelKind::AIR_SKYHOOK, &road, ControlMode::PerStep, |_| {
//!     Recorder::with_steps(road.n_steps())
//! });
//! let (outcome, rec) = &lanes[0];
//! assert!(outcome.status.is_ok());
//! // After 5 s the body has settled on the 5 cm step.
//! let last = rec.samples.last().unwrap();
//! assert!((last.x_s_m - 0.05).abs() < 1e-3);
//! ```
#![deny(missing_docs)]

mod air;
mod chunk;
mod fastmath;
mod kernel;
mod params;
mod road;
mod simd;

pub use air::{effective_area_m2, effective_area_slope_m, AirSpring};
pub use chunk::{
    simulate_chunk, simulate_chunk_on, simulate_chunks_together, ChunkObserver, ChunkSample, Lanes,
    PerLane, WideSample, LANES,
};
pub use fastmath::{
    eval_series, in_series_domain, pow_near_one, BinomialSeries, SERIES_EXPONENT_MAX, SERIES_X_MAX,
    SERIES_X_MIN,
};
pub use kernel::{
    simulate_car, simulate_car_scalar, CarBatch, LaneOutcome, LaneStatus, Observer, Recorder,
    Sample,
};
pub use params::{
    AirSpringParams, CarParams, ControlMode, DamperKind, ModelKind, SkyhookParams, SpringKind,
    GRAVITY_M_S2,
};
pub use road::{
    Cutoff, Iso8608, Road, RoadClass, RoadProfile, ISO8608_N0_CYCLES_PER_M, SEED_CUTOFF_HZ,
};
pub use simd::{dispatch, dispatch_on, Backend, Portable, Wide, WideOp};
