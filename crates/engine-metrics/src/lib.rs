//! The sweep's hot path compiled once: one non-generic, `#[inline(never)]` `metrics`
//! entry point per model (spring x damper), in one codegen unit, which `sweep run`,
//! `sweep check`'s time estimate and the criterion benches all call (through
//! `quarter-sweep-engine`, which re-exports this crate's API), so a bench measures the
//! code the binary runs and unrelated code elsewhere cannot change how the kernel is
//! compiled. The engine's other entry points (observed, recorded) are compiled in the
//! engine crate itself, beside this one: the two build in parallel.
//!
//! [`for_each_model!`] holds the one list of models that both crates expand.
//!
//! # Example
//!
//! ```
//! use quarter_sweep_analysis::MetricConfig;
//! use quarter_sweep_engine_metrics::{run_metrics, Job};
//! use quarter_sweep_model::{CarParams, ControlMode, ModelKind, Road};
//!
//! let road = Road::Sine { amplitude_m: 0.02, frequency_hz: 1.5 }.profile(1e-3, 2000);
//! let cars = vec![CarParams::default(); 3];
//! let config = MetricConfig { dt_s: 1e-3, warmup_steps: 500, step: None };
//! let job = Job { model: ModelKind::AIR_SKYHOOK, cars: &cars, road: &road,
//!                 control: ControlMode::PerStep, metrics: &config };
//! let lanes = run_metrics(&job);
//! assert_eq!(lanes.len(), 3);
//! assert!(lanes.iter().all(|l| l.outcome.status.is_ok() && l.metrics.is_some()));
//! ```

use quarter_sweep_analysis::{MetricChunk, MetricConfig, Metrics};
use quarter_sweep_model::{
    simulate_laws, Backend, CarParams, ControlMode, Hot, LaneOutcome, ModelKind, RoadProfile,
};

#[doc(hidden)]
pub use quarter_sweep_model::laws;

/// One batch to simulate: cars of one model on one road.
#[derive(Clone, Copy, Debug)]
pub struct Job<'a> {
    /// The model.
    pub model: ModelKind,
    /// The cars, in run order.
    pub cars: &'a [CarParams],
    /// The road, shared by every car.
    pub road: &'a RoadProfile,
    /// Controller timing.
    pub control: ControlMode,
    /// What the metrics measure.
    pub metrics: &'a MetricConfig,
}

/// What one car gave.
#[derive(Clone, Debug, PartialEq)]
pub struct LaneResult {
    /// Health and last step.
    pub outcome: LaneOutcome,
    /// The metrics, when the run is `ok` and its window held a sample.
    pub metrics: Option<Metrics>,
}

/// Lane `lane` of a chunk: its outcome and, when `ok`, its metrics.
fn lane_result(outcome: LaneOutcome, m: &MetricChunk, lane: usize) -> LaneResult {
    let metrics = if outcome.status.is_ok() {
        m.finish(lane)
    } else {
        None
    };
    LaneResult { outcome, metrics }
}

/// Every car's [`LaneResult`], in car order, from its chunks' outcomes and metrics.
#[doc(hidden)]
pub fn collect_metrics(chunks: Vec<(Vec<LaneOutcome>, MetricChunk)>) -> Vec<LaneResult> {
    let mut out = Vec::new();
    for (outcomes, m) in chunks {
        for (lane, outcome) in outcomes.into_iter().enumerate() {
            out.push(lane_result(outcome, &m, lane));
        }
    }
    out
}

/// Calls `$go! { model: Spring, Damper; ... }` with every model, in `ModelKind` order:
/// the one list of the engine's entry points (a new law adds its lines here and in
/// [`quarter_sweep_model::with_laws!`]).
#[macro_export]
macro_rules! for_each_model {
    ($go:ident) => {
        $go! {
            linear_passive: $crate::laws::Linear, $crate::laws::Passive;
            linear_skyhook: $crate::laws::Linear, $crate::laws::Skyhook;
            linear_skyhook_onoff: $crate::laws::Linear, $crate::laws::SkyhookOnOff;
            linear_groundhook: $crate::laws::Linear, $crate::laws::Groundhook;
            linear_hybrid: $crate::laws::Linear, $crate::laws::Hybrid;
            linear_add: $crate::laws::Linear, $crate::laws::Add;
            linear_sh_add: $crate::laws::Linear, $crate::laws::ShAdd;
            linear_lqr: $crate::laws::Linear, $crate::laws::Lqr;
            air_passive: $crate::laws::Air, $crate::laws::Passive;
            air_skyhook: $crate::laws::Air, $crate::laws::Skyhook;
            air_skyhook_onoff: $crate::laws::Air, $crate::laws::SkyhookOnOff;
            air_groundhook: $crate::laws::Air, $crate::laws::Groundhook;
            air_hybrid: $crate::laws::Air, $crate::laws::Hybrid;
            air_add: $crate::laws::Air, $crate::laws::Add;
            air_sh_add: $crate::laws::Air, $crate::laws::ShAdd;
            air_lqr: $crate::laws::Air, $crate::laws::Lqr;
            air2_passive: $crate::laws::Air2, $crate::laws::Passive;
            air2_skyhook: $crate::laws::Air2, $crate::laws::Skyhook;
            air2_skyhook_onoff: $crate::laws::Air2, $crate::laws::SkyhookOnOff;
            air2_groundhook: $crate::laws::Air2, $crate::laws::Groundhook;
            air2_hybrid: $crate::laws::Air2, $crate::laws::Hybrid;
            air2_add: $crate::laws::Air2, $crate::laws::Add;
            air2_sh_add: $crate::laws::Air2, $crate::laws::ShAdd;
            air2_lqr: $crate::laws::Air2, $crate::laws::Lqr;
        }
    };
}

/// One `metrics` entry point per model, and the run-time dispatch.
macro_rules! metrics_entry_points {
    ($($model:ident: $s:ty, $d:ty;)+) => {
        mod entry {
            use super::*;
            $(
                /// The metrics of every car.
                #[inline(never)]
                pub fn $model(backend: Backend, job: &Job) -> Option<Vec<LaneResult>> {
                    let config = job.metrics;
                    simulate_laws::<$s, $d, MetricChunk, Hot>(
                        backend, job.cars, job.road, job.control,
                        |_, _| MetricChunk::new(config),
                    )
                    .map(collect_metrics)
                }
            )+
        }

        /// [`run_metrics`] on a chosen back end; `None` if this CPU cannot run it.
        pub fn run_metrics_on(backend: Backend, job: &Job) -> Option<Vec<LaneResult>> {
            macro_rules! go {
                ($ss:ty, $dd:ty) => {
                    <($ss, $dd) as Entry>::metrics(backend, job)
                };
            }
            quarter_sweep_model::with_laws!(job.model, go)
        }

        /// Maps a law pair to its entry point (a type-level lookup, resolved at compile time).
        trait Entry {
            fn metrics(backend: Backend, job: &Job) -> Option<Vec<LaneResult>>;
        }
        $(
            impl Entry for ($s, $d) {
                fn metrics(backend: Backend, job: &Job) -> Option<Vec<LaneResult>> {
                    entry::$model(backend, job)
                }
            }
        )+
    };
}

for_each_model!(metrics_entry_points);

/// The metrics of every car of `job`, on the fastest back end this CPU runs.
pub fn run_metrics(job: &Job) -> Vec<LaneResult> {
    run_metrics_on(Backend::detected(), job).expect("the detected back end is available")
}
