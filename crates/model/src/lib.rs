//! Physics of the quarter-car models: the parameter registry, the suspension laws, roads,
//! and the one RK4 kernel that steps eight cars at a time.
//!
//! The crate knows nothing of metrics or files: a caller passes a [`ChunkObserver`] (or a
//! per-lane [`Observer`]) that sees every step point of every car. Units are SI and are
//! written in every name. The layers, each in its own file: [`simd`] (eight `f64` lanes on
//! AVX-512, AVX2 or portable code) -> [`lanes`] (samples, observers, outcomes) -> [`laws`]
//! (each spring and damper law, lane and scalar forms side by side) -> [`rk4`] (the time
//! loop, generic over the laws and the spring's own states) -> [`batch`] (cars into
//! chunks); [`scalar`] is the plain reference path.
//!
//! - Parameters: [`registry`] declares each once ([`Param`], [`CarParams`]).
//! - Springs: `linear` and `air` (seed eqs. 4-8 with a bag-plus-reservoir volume).
//! - Dampers: `passive`, the seed's semi-active `skyhook`, and `skyhook_onoff`,
//!   `groundhook`, `hybrid`, `add`, `sh_add` and the clipped optimal `lqr` (its gain from
//!   the Riccati equation in [`linalg`], with faer), controlled [`ControlMode::PerStep`]
//!   or [`ControlMode::PerStage`], with an optional valve lag.
//! - Roads ([`Road`]): `step`, `bump`, `sine` and ISO 8608 random roads, sampled once on
//!   a `dt/2` grid into a shared [`RoadProfile`].
//!
//! # Example
//!
//! ```
//! use quarter_sweep_model::{simulate_car_scalar, CarParams, ControlMode, ModelKind, Recorder, Road};
//!
//! // The scalar reference path (the chunk kernel runs in `quarter-sweep-engine`).
//! let road = Road::Step { amplitude_m: 0.05, t0_s: 0.0 }.profile(1e-3, 5000);
//! let mut rec = Recorder::with_steps(road.n_steps());
//! let car = CarParams::default();
//! let outcome = simulate_car_scalar(&car, ModelKind::AIR_SKYHOOK, &road, ControlMode::PerStep, &mut rec);
//! assert!(outcome.status.is_ok());
//! // After 5 s the body has settled on the 5 cm step.
//! let last = rec.samples.last().unwrap();
//! assert!((last.x_s_m - 0.05).abs() < 1e-3);
//! ```

pub mod batch;
mod fastmath;
mod kinds;
pub mod lanes;
pub mod laws;
pub mod linalg;
pub mod registry;
pub mod rk4;
mod road;
pub mod scalar;
pub mod simd;

pub use batch::simulate_laws;
pub use fastmath::{
    economise, eval_series, in_series_domain, pow_near_one, BinomialSeries, SERIES_EXPONENT_MAX,
    SERIES_X_MAX, SERIES_X_MIN,
};
pub use kinds::{ControlMode, DamperKind, ModelKind, SpringKind, GRAVITY_M_S2};
pub use lanes::{
    ChunkObserver, ChunkSample, LaneOutcome, LaneStatus, Lanes, Observer, PerLane, Recorder,
    Sample, StatusCounts, WideSample, LANES,
};
pub use laws::{
    c_sky_n_s_per_m, effective_area_m2, effective_area_slope_m, static_load_n, AirSpring,
    AirSpringParams, Contact, DamperLaw, SpringLaw,
};
pub use registry::{
    Applies, CarParams, Order, Param, ParamDef, Range, Relation, Section, RELATIONS,
};
pub use rk4::{Compact, Hot, KernelBuild};
pub use road::{
    Cutoff, Iso8608, Road, RoadClass, RoadKind, RoadProfile, ISO8608_N0_CYCLES_PER_M,
    SEED_CUTOFF_HZ,
};
pub use scalar::{simulate_car_scalar, simulate_car_scalar_kernel_order};
pub use simd::{dispatch, dispatch_on, Backend, BackendError, Portable, Wide, WideOp, BACKEND_ENV};
