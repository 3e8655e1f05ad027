//! The compiled entry points (chunk metrics in vector registers) against the model
//! crate's per-lane path with the per-lane metric accumulator: the same bits, on every
//! back end, for every model, both control timings and a recorded run.

use quarter_sweep_analysis::{MetricAccumulator, MetricConfig, StepTarget};
use quarter_sweep_engine::simulate_on;
use quarter_sweep_engine::{run_metrics, run_metrics_on, run_recorded, Job, LaneResult};
use quarter_sweep_model::{
    Backend, CarParams, ControlMode, Cutoff, Iso8608, ModelKind, Param, Road, RoadClass,
};

/// 21 cars: three chunks on the SIMD back ends, the first two stepped side by side where
/// the spring pairs chunks (`SpringLaw::PAIRED`), the third alone and padded.
fn cars() -> Vec<CarParams> {
    (0..21)
        .map(|i| {
            CarParams::default()
                .with(Param::P0, 0.5e6 + 2e4 * i as f64)
                .with(Param::ZetaSky, 0.1 + 0.04 * i as f64)
                .with(Param::Damping, 900.0 + 50.0 * i as f64)
        })
        .collect()
}

fn roads() -> Vec<(Road, Option<StepTarget>)> {
    vec![
        (
            Road::Iso8608(Iso8608 {
                gd_n0_m3: RoadClass::D.gd_n0_m3(),
                speed_mps: 20.0,
                cutoff: Cutoff::default(),
                seed: 9,
            }),
            None,
        ),
        (
            Road::Step {
                amplitude_m: 0.1,
                t0_s: 0.0,
            },
            Some(StepTarget {
                t0_s: 0.0,
                final_value_m: 0.1,
            }),
        ),
    ]
}

/// The per-lane path with the per-lane accumulator, for comparison.
fn per_lane(backend: Backend, job: &Job) -> Vec<LaneResult> {
    simulate_on(backend, job.model, job.cars, job.road, job.control, |_| {
        MetricAccumulator::new(job.metrics)
    })
    .expect("back end available")
    .into_iter()
    .map(|(outcome, acc)| LaneResult {
        outcome,
        metrics: outcome.status.is_ok().then(|| acc.finish()).flatten(),
    })
    .collect()
}

#[test]
fn entry_points_equal_the_per_lane_path_on_every_back_end() {
    let cars = cars();
    let mut compared = 0;
    for (road, step) in roads() {
        let profile = road.profile(1e-3, 3000);
        let config = MetricConfig {
            dt_s: 1e-3,
            warmup_steps: 500,
            step,
        };
        for model in ModelKind::ALL {
            for control in [ControlMode::PerStep, ControlMode::PerStage] {
                let job = Job {
                    model,
                    cars: &cars,
                    road: &profile,
                    control,
                    metrics: &config,
                };
                let portable = per_lane(Backend::Portable, &job);
                assert_eq!(portable.len(), cars.len());
                assert_eq!(run_metrics(&job), portable, "{model} {control:?}");
                for backend in [Backend::Avx512, Backend::Avx2Fma, Backend::Portable] {
                    if let Some(got) = run_metrics_on(backend, &job) {
                        assert_eq!(got, portable, "{backend:?} {model} {control:?}");
                        compared += 1;
                    }
                }
                // A recorded run gives the same metrics and every step of every car.
                let recorded = run_recorded(&job);
                for ((lane, samples), want) in recorded.iter().zip(&portable) {
                    assert_eq!(lane, want);
                    let expected = if lane.outcome.status.is_ok() {
                        profile.n_steps() + 1
                    } else {
                        lane.outcome.last_step + 1
                    };
                    assert!(samples.len() <= expected && samples.len() + 1 >= expected);
                }
            }
        }
    }
    // Portable always runs; on x86-64 hosts at least AVX2 + FMA as well.
    assert!(compared >= 2 * 4 * 2);
}
