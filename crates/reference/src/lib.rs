//! The plain scalar reference path of `quarter-sweep-model` (`scalar`: one car, the laws'
//! scalar forms, no SIMD), compiled once, with the observer behind `dyn`, for the tests
//! that hold the chunk kernel against it. Called through the model crate's generic
//! functions, every test binary compiled the whole path again for its own observer type
//! (10-20 s each on 2 cores); these two functions are compiled here alone, and only the
//! test build compiles this crate.
//!
//! # Example
//!
//! ```
//! use quarter_sweep_model::{CarParams, ControlMode, ModelKind, Recorder, Road};
//! use quarter_sweep_reference::simulate_car_scalar;
//!
//! let road = Road::Step { amplitude_m: 0.05, t0_s: 0.0 }.profile(1e-3, 2000);
//! let mut rec = Recorder::with_steps(road.n_steps());
//! let outcome = simulate_car_scalar(&CarParams::default(), ModelKind::AIR_SKYHOOK, &road,
//!                                   ControlMode::PerStep, &mut rec);
//! assert!(outcome.status.is_ok());
//! assert_eq!(rec.samples.len(), 2001);
//! ```

use quarter_sweep_model::{CarParams, ControlMode, LaneOutcome, ModelKind, Observer, RoadProfile};

/// [`quarter_sweep_model::simulate_car_scalar`]: one car on the scalar path.
pub fn simulate_car_scalar(
    car: &CarParams,
    model: ModelKind,
    road: &RoadProfile,
    control: ControlMode,
    obs: &mut dyn Observer,
) -> LaneOutcome {
    quarter_sweep_model::simulate_car_scalar(car, model, road, control, obs)
}

/// [`quarter_sweep_model::simulate_car_scalar_kernel_order`]: the spring's force in the
/// kernel's order of operations.
pub fn simulate_car_scalar_kernel_order(
    car: &CarParams,
    model: ModelKind,
    road: &RoadProfile,
    control: ControlMode,
    obs: &mut dyn Observer,
) -> LaneOutcome {
    quarter_sweep_model::simulate_car_scalar_kernel_order(car, model, road, control, obs)
}
