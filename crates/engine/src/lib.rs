//! The kernel compiled in one place: one non-generic, `#[inline(never)]` entry point per
//! model (spring x damper) and observer set, which `sweep run`, `sweep check`'s time
//! estimate and the criterion benches all call, so a bench measures the code the binary
//! runs and unrelated code elsewhere cannot change how the kernel is compiled. The
//! `metrics` entry points (the sweep's hot path) are compiled in their own crate,
//! `quarter-sweep-engine-metrics`, re-exported here; the `observed` ones here, each crate
//! in one codegen unit, so that the two build in parallel. The `observed` ones use the
//! kernel's [`Compact`] build (one time loop for both control timings, one chunk at a
//! time: half the code, the same bits), since their observers cost more than the step.
//!
//! - [`run_metrics`]: the metrics of every car (`MetricChunk`), on the fastest back end
//!   or a chosen one ([`run_metrics_on`]; every back end gives the same bits);
//! - [`run_observed`]: the metrics of every car, and each car's samples handed to an
//!   [`Observer`] of the caller's as they are simulated (a sink that streams them to
//!   disk, so that a recorded run of any length is never held whole);
//! - [`run_recorded`]: the metrics and the whole time series of every car (its
//!   observers are [`Recorder`]s);
//! - [`simulate`], [`simulate_on`] and [`simulate_car`]: any per-lane [`Observer`], for
//!   tests and examples (through [`run_observed_on`], so they compile no kernel again).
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

use quarter_sweep_analysis::{MetricChunk, MetricConfig};
use quarter_sweep_engine_metrics::collect_metrics;
pub use quarter_sweep_engine_metrics::{run_metrics, run_metrics_on, Job, LaneResult};
use quarter_sweep_model::{
    simulate_laws, Backend, CarParams, Compact, ControlMode, LaneOutcome, ModelKind, Observer,
    PerLane, Recorder, RoadProfile, Sample, LANES,
};

/// A chunk's observers: the metrics, and the caller's observer of each lane, called
/// through `dyn` (once per lane and step point, beside a sample's conversion that costs
/// more), so that one instantiation of the kernel serves every sink.
type Observed<'o> = (MetricChunk, PerLane<&'o mut dyn Observer>);

/// One `observed` entry point per model, and the run-time dispatch.
macro_rules! observed_entry_points {
    ($($model:ident: $s:ty, $d:ty;)+) => {
        mod entry {
            use super::*;
            $(
                #[allow(non_snake_case)]
                pub mod $model {
                    use super::*;
                    /// The metrics of every car, car `i`'s samples handed to `observers[i]`.
                    #[inline(never)]
                    pub fn observed(
                        backend: Backend,
                        job: &Job,
                        observers: &mut [&mut dyn Observer],
                    ) -> Option<Vec<LaneResult>> {
                        let config = job.metrics;
                        // simulate_laws asks for the chunks' observers in chunk order.
                        let mut chunks = observers.chunks_mut(LANES);
                        simulate_laws::<$s, $d, Observed<'_>, Compact>(
                            backend, job.cars, job.road, job.control,
                            |_, lanes| {
                                let chunk = chunks.next().expect("one observer per car");
                                debug_assert_eq!(chunk.len(), lanes);
                                let lanes = chunk.iter_mut().map(|o| &mut **o as &mut dyn Observer);
                                (MetricChunk::new(config), PerLane(lanes.collect()))
                            },
                        )
                        .map(|chunks| {
                            collect_metrics(chunks.into_iter().map(|(o, (m, _))| (o, m)).collect())
                        })
                    }
                }
            )+
        }

        /// The `observed` entry point of `job.model`, on `backend`.
        fn dispatch_observed(
            backend: Backend,
            job: &Job,
            observers: &mut [&mut dyn Observer],
        ) -> Option<Vec<LaneResult>> {
            macro_rules! go {
                ($ss:ty, $dd:ty) => {
                    <($ss, $dd) as Entry>::observed(backend, job, observers)
                };
            }
            quarter_sweep_model::with_laws!(job.model, go)
        }

        /// Maps a law pair to its entry point (a type-level lookup, resolved at compile time).
        trait Entry {
            fn observed(
                backend: Backend,
                job: &Job,
                observers: &mut [&mut dyn Observer],
            ) -> Option<Vec<LaneResult>>;
        }
        $(
            impl Entry for ($s, $d) {
                fn observed(
                    backend: Backend,
                    job: &Job,
                    observers: &mut [&mut dyn Observer],
                ) -> Option<Vec<LaneResult>> {
                    entry::$model::observed(backend, job, observers)
                }
            }
        )+
    };
}

quarter_sweep_engine_metrics::for_each_model!(observed_entry_points);

/// [`run_observed`] on a chosen back end; `None` if this CPU cannot run it.
pub fn run_observed_on<O: Observer>(
    backend: Backend,
    job: &Job,
    observers: &mut [O],
) -> Option<Vec<LaneResult>> {
    assert_eq!(observers.len(), job.cars.len(), "one observer per car");
    // One short Vec per batch (not in the time loop): the kernel calls them through dyn.
    let mut dyns: Vec<&mut dyn Observer> = observers
        .iter_mut()
        .map(|o| o as &mut dyn Observer)
        .collect();
    dispatch_observed(backend, job, &mut dyns)
}

/// The metrics of every car of `job`, on the fastest back end, car `i`'s samples handed to
/// `observers[i]` as they are simulated, in time order.
pub fn run_observed<O: Observer>(job: &Job, observers: &mut [O]) -> Vec<LaneResult> {
    run_observed_on(Backend::detected(), job, observers)
        .expect("the detected back end is available")
}

/// [`run_recorded`] on a chosen back end; `None` if this CPU cannot run it.
pub fn run_recorded_on(backend: Backend, job: &Job) -> Option<Vec<(LaneResult, Vec<Sample>)>> {
    let n = job.road.n_steps();
    let mut recorders: Vec<Recorder> = job.cars.iter().map(|_| Recorder::with_steps(n)).collect();
    let lanes = run_observed_on(backend, job, &mut recorders)?;
    Some(
        lanes
            .into_iter()
            .zip(recorders)
            .map(|(l, r)| (l, r.samples))
            .collect(),
    )
}

/// The metrics and the time series of every car of `job`, on the fastest back end.
pub fn run_recorded(job: &Job) -> Vec<(LaneResult, Vec<Sample>)> {
    run_recorded_on(Backend::detected(), job).expect("the detected back end is available")
}

/// The outcomes of `cars`, car `i` observed by `observers[i]`, on `backend` (the metrics
/// are computed beside the observers and dropped).
fn observe_on<O: Observer>(
    backend: Backend,
    model: ModelKind,
    cars: &[CarParams],
    road: &RoadProfile,
    control: ControlMode,
    observers: &mut [O],
) -> Option<Vec<LaneOutcome>> {
    let config = MetricConfig {
        dt_s: road.dt_s(),
        warmup_steps: 0,
        step: None,
    };
    let job = Job {
        model,
        cars,
        road,
        control,
        metrics: &config,
    };
    let lanes = run_observed_on(backend, &job, observers)?;
    Some(lanes.into_iter().map(|l| l.outcome).collect())
}

/// Runs every car with one per-lane [`Observer`] each (`make_observer(i)` for car `i`) on
/// `backend`; `None` if this CPU cannot run it. Every back end gives the same bits.
pub fn simulate_on<O: Observer>(
    backend: Backend,
    model: ModelKind,
    cars: &[CarParams],
    road: &RoadProfile,
    control: ControlMode,
    make_observer: impl FnMut(usize) -> O,
) -> Option<Vec<(LaneOutcome, O)>> {
    let mut observers: Vec<O> = (0..cars.len()).map(make_observer).collect();
    let outcomes = observe_on(backend, model, cars, road, control, &mut observers)?;
    Some(outcomes.into_iter().zip(observers).collect())
}

/// Runs every car with one per-lane [`Observer`] each (`make_observer(i)` for car `i`),
/// on the fastest back end.
///
/// ```
/// use quarter_sweep_engine::simulate;
/// use quarter_sweep_model::{CarParams, ControlMode, ModelKind, Recorder, Road};
///
/// let road = Road::Step { amplitude_m: 0.05, t0_s: 0.0 }.profile(1e-3, 5000);
/// let cars = [CarParams::default()];
/// let lanes = simulate(ModelKind::AIR_SKYHOOK, &cars, &road, ControlMode::PerStep, |_| {
///     Recorder::with_steps(road.n_steps())
/// });
/// let (outcome, rec) = &lanes[0];
/// assert!(outcome.status.is_ok());
/// // After 5 s the body has settled on the 5 cm step.
/// let last = rec.samples.last().unwrap();
/// assert!((last.x_s_m - 0.05).abs() < 1e-3);
/// ```
pub fn simulate<O: Observer>(
    model: ModelKind,
    cars: &[CarParams],
    road: &RoadProfile,
    control: ControlMode,
    make_observer: impl FnMut(usize) -> O,
) -> Vec<(LaneOutcome, O)> {
    simulate_on(
        Backend::detected(),
        model,
        cars,
        road,
        control,
        make_observer,
    )
    .expect("the detected back end is available")
}

/// Simulates one car through the chunk kernel (padded with copies of itself). A failing
/// lane stops at the step point where it failed; that point is not observed.
pub fn simulate_car<O: Observer>(
    car: &CarParams,
    model: ModelKind,
    road: &RoadProfile,
    control: ControlMode,
    obs: &mut O,
) -> LaneOutcome {
    let cars = std::slice::from_ref(car);
    let observers = std::slice::from_mut(obs);
    observe_on(Backend::detected(), model, cars, road, control, observers)
        .expect("the detected back end is available")
        .remove(0)
}
