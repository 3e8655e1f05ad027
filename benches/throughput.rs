//! Throughput benches: car-steps per second per model, 1 vs 2 threads, the portable back
//! end (the fallback of CPUs without AVX2 + FMA), road generation.
//!
//! They call the engine's entry points, the same compiled kernel `sweep run` calls.
//!
//! `cargo bench --bench throughput` measures; `cargo test` runs each bench once as a smoke
//! test (criterion's test mode, no `--bench` argument), never as a timing gate, on a
//! workload 320 times smaller (the full one took 24 s of the test command).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use quarter_sweep_analysis::MetricConfig;
use quarter_sweep_engine::{run_metrics_on, Job};
use quarter_sweep_model::{
    Backend, CarParams, ControlMode, Cutoff, Iso8608, ModelKind, Param, Road, RoadClass,
    RoadProfile,
};
use rayon::prelude::*;
use std::hint::black_box;

/// The workload of the performance targets: 4096 cars (a 64 x 64 P0 x zeta_sky grid),
/// dt = 1 ms, 10,000 steps on a sine road.
const CARS: usize = 4096;
const STEPS: usize = 10_000;
const BATCH: usize = 64;

/// `(cars, steps)`: `bench`'s under `cargo bench`; under `cargo test` (criterion's test
/// mode: no `--bench` argument) a smoke workload: 128 cars (two batches, so both threads
/// work) and 1000 steps.
fn workload(bench: (usize, usize)) -> (usize, usize) {
    if std::env::args().any(|a| a == "--bench") {
        bench
    } else {
        (2 * BATCH, 1000)
    }
}

/// `cars` cars of a P0 x zeta_sky grid, split into batches (built outside the timed
/// closure).
fn batches(cars: usize) -> Vec<Vec<CarParams>> {
    let cars: Vec<CarParams> = (0..cars)
        .map(|i| {
            CarParams::default()
                .with(Param::P0, 0.5e6 + 0.4e6 * (i % 64) as f64 / 63.0)
                .with(Param::ZetaSky, 0.1 + 0.9 * (i / 64) as f64 / 63.0)
        })
        .collect();
    cars.chunks(BATCH).map(<[CarParams]>::to_vec).collect()
}

fn run(backend: Backend, batches: &[Vec<CarParams>], model: ModelKind, road: &RoadProfile) -> f64 {
    let config = MetricConfig {
        dt_s: 1e-3,
        warmup_steps: 0,
        step: None,
    };
    batches
        .par_iter()
        .map(|cars| {
            run_metrics_on(
                backend,
                &Job {
                    model,
                    cars,
                    road,
                    control: ControlMode::PerStep,
                    metrics: &config,
                },
            )
            .expect("the back end runs on this CPU")
            .iter()
            .filter_map(|l| l.metrics.map(|m| m.rms_acc_m_s2))
            .sum::<f64>()
        })
        .sum()
}

fn models(c: &mut Criterion) {
    let (cars, steps) = workload((CARS, STEPS));
    let road = Road::Sine {
        amplitude_m: 0.02,
        frequency_hz: 1.5,
    }
    .profile(1e-3, steps);
    let batches = batches(cars);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut group = c.benchmark_group(format!("car_steps/{threads}_threads"));
        group.throughput(Throughput::Elements((cars * steps) as u64));
        group.sample_size(10);
        for model in ModelKind::ALL {
            group.bench_with_input(
                BenchmarkId::from_parameter(model.name()),
                &model,
                |b, &m| {
                    b.iter(|| {
                        pool.install(|| black_box(run(Backend::detected(), &batches, m, &road)))
                    })
                },
            );
        }
        group.finish();
    }
}

/// The portable back end on one thread, for the five models of `sweeps/bench/`, on a
/// workload 40 times smaller (512 cars, 2000 steps): it runs where AVX2 + FMA do not
/// (`f64::mul_add` is a libm call there).
fn portable(c: &mut Criterion) {
    let (cars, steps) = workload((8 * BATCH, 2000));
    let road = Road::Sine {
        amplitude_m: 0.02,
        frequency_hz: 1.5,
    }
    .profile(1e-3, steps);
    let batches = batches(cars);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut group = c.benchmark_group("portable/1_thread");
    group.throughput(Throughput::Elements((cars * steps) as u64));
    group.sample_size(10);
    for model in [
        ModelKind::LINEAR_PASSIVE,
        ModelKind::LINEAR_SKYHOOK,
        ModelKind::AIR_PASSIVE,
        ModelKind::AIR_SKYHOOK,
        ModelKind::AIR2_PASSIVE,
    ] {
        group.bench_with_input(
            BenchmarkId::from_parameter(model.name()),
            &model,
            |b, &m| {
                b.iter(|| pool.install(|| black_box(run(Backend::Portable, &batches, m, &road))))
            },
        );
    }
    group.finish();
}

fn road_generation(c: &mut Criterion) {
    let road = Road::Iso8608(Iso8608 {
        gd_n0_m3: RoadClass::C.gd_n0_m3(),
        speed_mps: 20.0,
        cutoff: Cutoff::default(),
        seed: 1,
    });
    let mut group = c.benchmark_group("road");
    group.throughput(Throughput::Elements(20_000));
    group.bench_function("iso8608_20s_at_1ms", |b| {
        b.iter(|| black_box(road.profile(1e-3, 20_000)))
    });
    group.finish();
}

criterion_group!(benches, models, portable, road_generation);
criterion_main!(benches);
