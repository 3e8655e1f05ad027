//! The kernel compiled in one place: one non-generic, `#[inline(never)]` entry point per
//! model (spring x damper) and observer set, which `sweep run`, `sweep check`'s time
//! estimate and the criterion benches all call, so a bench measures the code the binary
//! runs and unrelated code elsewhere cannot change how the kernel is compiled.
//!
//! - [`run_metrics`]: the metrics of every car ([`MetricChunk`]), on the fastest back end
//!   or a chosen one ([`run_metrics_on`]; every back end gives the same bits);
//! - [`run_recorded`]: the metrics and the whole time series of every car.
//!
//! # Example
//!
//! ```
//! use quarter_sweep_analysis::MetricConfig;
//! use quarter_sweep_engine::{run_metrics, Job};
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
    simulate_laws, Backend, CarParams, ControlMode, LaneOutcome, ModelKind, PerLane, Recorder,
    RoadProfile, Sample,
};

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

fn collect_metrics(chunks: Vec<(Vec<LaneOutcome>, MetricChunk)>) -> Vec<LaneResult> {
    let mut out = Vec::new();
    for (outcomes, m) in chunks {
        for (lane, outcome) in outcomes.into_iter().enumerate() {
            out.push(lane_result(outcome, &m, lane));
        }
    }
    out
}

type Recorded = (MetricChunk, PerLane<Recorder>);

fn collect_recorded(chunks: Vec<(Vec<LaneOutcome>, Recorded)>) -> Vec<(LaneResult, Vec<Sample>)> {
    let mut out = Vec::new();
    for (outcomes, (m, recorders)) in chunks {
        for ((lane, outcome), rec) in outcomes.into_iter().enumerate().zip(recorders.0) {
            out.push((lane_result(outcome, &m, lane), rec.samples));
        }
    }
    out
}

/// One `metrics` and one `recorded` entry point per model, and the run-time dispatch.
macro_rules! entry_points {
    ($($model:ident: $s:ty, $d:ty;)+) => {
        mod entry {
            use super::*;
            $(
                #[allow(non_snake_case)]
                pub mod $model {
                    use super::*;
                    /// The metrics of every car.
                    #[inline(never)]
                    pub fn metrics(backend: Backend, job: &Job) -> Option<Vec<LaneResult>> {
                        let config = job.metrics;
                        simulate_laws::<$s, $d, MetricChunk>(
                            backend, job.cars, job.road, job.control,
                            |_, _| MetricChunk::new(config),
                        )
                        .map(collect_metrics)
                    }
                    /// The metrics and time series of every car.
                    #[inline(never)]
                    pub fn recorded(backend: Backend, job: &Job) -> Option<Vec<(LaneResult, Vec<Sample>)>> {
                        let (config, n) = (job.metrics, job.road.n_steps());
                        simulate_laws::<$s, $d, Recorded>(
                            backend, job.cars, job.road, job.control,
                            |_, lanes| (
                                MetricChunk::new(config),
                                PerLane((0..lanes).map(|_| Recorder::with_steps(n)).collect()),
                            ),
                        )
                        .map(collect_recorded)
                    }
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

        /// [`run_recorded`] on a chosen back end; `None` if this CPU cannot run it.
        pub fn run_recorded_on(backend: Backend, job: &Job) -> Option<Vec<(LaneResult, Vec<Sample>)>> {
            macro_rules! go {
                ($ss:ty, $dd:ty) => {
                    <($ss, $dd) as Entry>::recorded(backend, job)
                };
            }
            quarter_sweep_model::with_laws!(job.model, go)
        }

        /// Maps a law pair to its entry point (a type-level lookup, resolved at compile time).
        trait Entry {
            fn metrics(backend: Backend, job: &Job) -> Option<Vec<LaneResult>>;
            fn recorded(backend: Backend, job: &Job) -> Option<Vec<(LaneResult, Vec<Sample>)>>;
        }
        $(
            impl Entry for ($s, $d) {
                fn metrics(backend: Backend, job: &Job) -> Option<Vec<LaneResult>> {
                    entry::$model::metrics(backend, job)
                }
                fn recorded(backend: Backend, job: &Job) -> Option<Vec<(LaneResult, Vec<Sample>)>> {
                    entry::$model::recorded(backend, job)
                }
            }
        )+
    };
}

use quarter_sweep_model::laws::{
    Add, Air, Air2, Groundhook, Hybrid, Linear, Lqr, Passive, ShAdd, Skyhook, SkyhookOnOff,
};

entry_points! {
    linear_passive: Linear, Passive;
    linear_skyhook: Linear, Skyhook;
    linear_skyhook_onoff: Linear, SkyhookOnOff;
    linear_groundhook: Linear, Groundhook;
    linear_hybrid: Linear, Hybrid;
    linear_add: Linear, Add;
    linear_sh_add: Linear, ShAdd;
    linear_lqr: Linear, Lqr;
    air_passive: Air, Passive;
    air_skyhook: Air, Skyhook;
    air_skyhook_onoff: Air, SkyhookOnOff;
    air_groundhook: Air, Groundhook;
    air_hybrid: Air, Hybrid;
    air_add: Air, Add;
    air_sh_add: Air, ShAdd;
    air_lqr: Air, Lqr;
    air2_passive: Air2, Passive;
    air2_skyhook: Air2, Skyhook;
    air2_skyhook_onoff: Air2, SkyhookOnOff;
    air2_groundhook: Air2, Groundhook;
    air2_hybrid: Air2, Hybrid;
    air2_add: Air2, Add;
    air2_sh_add: Air2, ShAdd;
    air2_lqr: Air2, Lqr;
}

/// The metrics of every car of `job`, on the fastest back end this CPU runs.
pub fn run_metrics(job: &Job) -> Vec<LaneResult> {
    run_metrics_on(Backend::detected(), job).expect("the detected back end is available")
}

/// The metrics and the time series of every car of `job`, on the fastest back end.
pub fn run_recorded(job: &Job) -> Vec<(LaneResult, Vec<Sample>)> {
    run_recorded_on(Backend::detected(), job).expect("the detected back end is available")
}
