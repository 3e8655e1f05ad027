//! Running a plan: batches over a rayon pool, rows streamed to Parquet in run order.

use crate::error::RunError;
use crate::plan::{Batch, Plan};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use quarter_sweep_analysis::{
    timeseries_batch, timeseries_schema, AtomicParquetWriter, MetricChunk, MetricConfig, ResultRow,
    ResultsSchema, StepTarget,
};
use quarter_sweep_model::{CarBatch, LaneStatus, PerLane, Recorder, Road, RoadProfile, Sample};
use rayon::prelude::*;
use std::path::PathBuf;
use std::time::Instant;

/// Version written into every output footer.
pub const TOOL_VERSION: &str = env!("CARGO_PKG_VERSION");

/// Default cars per batch.
pub const DEFAULT_BATCH_SIZE: u64 = 64;

/// How to run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Output directory.
    pub out_dir: PathBuf,
    /// Worker threads; 0 means all cores.
    pub threads: usize,
    /// Cars per batch (results do not depend on it).
    pub batch_size: u64,
    /// Show a progress bar (it also hides itself when stderr is not a terminal).
    pub progress: bool,
    /// Run only this part of the plan.
    pub shard: Option<Shard>,
}

/// Part `k` of `n` of a plan (`k` from 1, as in `--shard K/N`): consecutive runs of about
/// `1/n` of the estimated cost ([`Plan::shard_runs`]), written to
/// `results-shard-K-of-N.parquet`. The `n` shards' rows together are the whole sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which part, 1..=n.
    pub k: u64,
    /// How many parts.
    pub n: u64,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("{s:?}: expected K/N with 1 <= K <= N, e.g. 2/8");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (u64, u64) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if n == 0 || k == 0 || k > n {
            return Err(bad());
        }
        Ok(Self { k, n })
    }
}

impl Shard {
    /// `-shard-K-of-N`, the file-name suffix.
    pub fn suffix(&self) -> String {
        format!("-shard-{}-of-{}", self.k, self.n)
    }
}

/// What a finished sweep did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// Runs simulated.
    pub runs: u64,
    /// Runs per status, in the order ok, stroke_exceeded, diverged.
    pub status_counts: Vec<(&'static str, u64)>,
    /// Wall time, s.
    pub wall_s: f64,
    /// Car-steps simulated.
    pub car_steps: u128,
    /// Threads used.
    pub threads: usize,
    /// The results file.
    pub results_path: PathBuf,
    /// The time-series file, if any run was recorded.
    pub timeseries_path: Option<PathBuf>,
}

impl RunSummary {
    /// Car-steps per second of wall time.
    pub fn car_steps_per_s(&self) -> f64 {
        self.car_steps as f64 / self.wall_s.max(1e-9)
    }

    /// The summary as a small JSON object (stored in the results footer).
    pub fn to_json(&self) -> String {
        let counts: Vec<String> = self
            .status_counts
            .iter()
            .map(|(k, v)| format!("\"{k}\": {v}"))
            .collect();
        format!(
            "{{\"runs\": {}, \"status\": {{{}}}, \"wall_s\": {:.3}, \"car_steps\": {}, \"car_steps_per_s\": {:.4e}, \"threads\": {}}}",
            self.runs,
            counts.join(", "),
            self.wall_s,
            self.car_steps,
            self.car_steps_per_s(),
            self.threads
        )
    }
}

/// Output of one batch.
struct BatchOutput {
    rows: Vec<ResultRow>,
    series: Vec<(u64, Vec<Sample>)>,
}

/// Simulates one batch: one road realisation shared by all its cars.
fn run_batch(plan: &Plan, batch: &Batch, profile: &RoadProfile) -> BatchOutput {
    let group = &plan.groups[batch.group];
    let case = plan.case(group);
    let sim = &plan.spec.simulation;
    let config = MetricConfig {
        dt_s: sim.dt_s,
        warmup_steps: sim.warmup_steps,
        step: match case.road {
            Road::Step { amplitude_m, t0_s } => Some(StepTarget {
                t0_s,
                final_value_m: amplitude_m,
            }),
            _ => None,
        },
    };
    let cars: Vec<_> = (batch.start..batch.start + batch.len)
        .map(|i| plan.car(group, i))
        .collect();
    let chunks = CarBatch::from_cars(&cars).simulate_chunks(
        group.model,
        profile,
        sim.control,
        |_, lanes| {
            let recorders = group.record.then(|| {
                PerLane(
                    (0..lanes)
                        .map(|_| Recorder::with_steps(sim.n_steps))
                        .collect(),
                )
            });
            (MetricChunk::new(&config), recorders)
        },
    );
    let mut rows = Vec::with_capacity(cars.len());
    let mut series = Vec::new();
    let mut index = 0;
    for (outcomes, (metrics, recorders)) in chunks {
        let mut recorders = recorders.map(|r| r.0.into_iter());
        for (lane, outcome) in outcomes.iter().enumerate() {
            let run_id = group.first_run_id + batch.start + index as u64;
            rows.push(ResultRow {
                run_id,
                model: group.model,
                road: case.kind,
                road_class: case.class.map(|c| c.letter()),
                speed_mps: case.speed_mps,
                replicate: case.replicate,
                params: plan.param_values(group, &cars[index]),
                status: outcome.status,
                metrics: if outcome.status.is_ok() {
                    metrics.finish(lane)
                } else {
                    None
                },
            });
            if let Some(rec) = recorders.as_mut().and_then(|r| r.next()) {
                series.push((run_id, rec.samples));
            }
            index += 1;
        }
    }
    BatchOutput { rows, series }
}

/// Runs per wave: results of a wave are collected, then written in run order.
const WAVE_RUNS: u64 = 16_384;

/// Road realisations per wave, at most.
const WAVE_ROADS: usize = 64;

/// Runs the plan and writes `results.parquet` (and `timeseries.parquet`) into
/// `opts.out_dir`. Files appear only when complete.
pub fn run(plan: &Plan, opts: &RunOptions) -> Result<RunSummary, RunError> {
    let threads = if opts.threads == 0 {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    } else {
        opts.threads
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RunError::Pool {
            threads,
            message: e.to_string(),
        })?;
    std::fs::create_dir_all(&opts.out_dir).map_err(|source| RunError::OutDir {
        path: opts.out_dir.clone(),
        source,
    })?;
    let metadata = vec![
        ("quarter_sweep.spec".to_string(), plan.spec.text.clone()),
        (
            "quarter_sweep.spec_file".to_string(),
            plan.spec.file.clone(),
        ),
        (
            "quarter_sweep.version".to_string(),
            TOOL_VERSION.to_string(),
        ),
    ];
    let schema = ResultsSchema {
        param_columns: plan.param_columns.clone(),
    };
    let suffix = opts.shard.map(|s| s.suffix()).unwrap_or_default();
    let run_range = match opts.shard {
        Some(s) => plan.shard_runs(s.k - 1, s.n),
        None => 0..plan.total_runs(),
    };
    let results_path = opts.out_dir.join(format!("results{suffix}.parquet"));
    let mut results = AtomicParquetWriter::create(&results_path, schema.arrow_schema(), &metadata)?;
    let batches = plan.batches_in(run_range.clone(), opts.batch_size);
    let any_record = batches.iter().any(|b| plan.groups[b.group].record);
    let ts_path = opts.out_dir.join(format!("timeseries{suffix}.parquet"));
    let mut series_writer = if any_record {
        Some(AtomicParquetWriter::create(
            &ts_path,
            timeseries_schema(),
            &metadata,
        )?)
    } else {
        None
    };

    let total = run_range.end - run_range.start;
    let bar = if opts.progress {
        ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr())
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} runs ({per_sec}, ETA {eta})",
        )
        .expect("valid template"),
    );

    let started = Instant::now();
    let mut counts = [0u64; 3];
    let mut wave_start = 0;
    while wave_start < batches.len() {
        let mut wave_end = wave_start;
        let mut runs = 0;
        // Road realisations needed by this wave (runs are ordered by realisation, so they
        // are contiguous): each is generated once and shared by all its batches, of every
        // model. Bounded per wave so their memory stays small.
        let mut cases: Vec<usize> = Vec::new();
        while wave_end < batches.len() && (runs < WAVE_RUNS || wave_end == wave_start) {
            let case = plan.groups[batches[wave_end].group].case;
            if cases.last() != Some(&case) {
                if cases.len() == WAVE_ROADS {
                    break;
                }
                cases.push(case);
            }
            runs += batches[wave_end].len;
            wave_end += 1;
        }
        let sim = &plan.spec.simulation;
        let outputs: Vec<BatchOutput> = pool.install(|| {
            let profiles: Vec<RoadProfile> = cases
                .par_iter()
                .map(|&c| plan.spec.road_cases[c].road.profile(sim.dt_s, sim.n_steps))
                .collect();
            batches[wave_start..wave_end]
                .par_iter()
                .map(|b| {
                    let case = plan.groups[b.group].case;
                    let slot = cases
                        .iter()
                        .position(|&c| c == case)
                        .expect("case of the wave");
                    let out = run_batch(plan, b, &profiles[slot]);
                    bar.inc(b.len);
                    out
                })
                .collect()
        });
        for out in outputs {
            for row in &out.rows {
                counts[match row.status {
                    LaneStatus::Ok => 0,
                    LaneStatus::StrokeExceeded => 1,
                    LaneStatus::Diverged => 2,
                }] += 1;
            }
            let batch = schema.record_batch(&out.rows).map_err(|source| {
                quarter_sweep_analysis::OutputError::Arrow {
                    path: results_path.clone(),
                    source,
                }
            })?;
            results.write(&batch)?;
            if let Some(w) = series_writer.as_mut() {
                for (run_id, samples) in &out.series {
                    let b = timeseries_batch(*run_id, samples).map_err(|source| {
                        quarter_sweep_analysis::OutputError::Arrow {
                            path: ts_path.clone(),
                            source,
                        }
                    })?;
                    w.write(&b)?;
                }
            }
        }
        wave_start = wave_end;
    }
    bar.finish_and_clear();
    let summary = RunSummary {
        runs: total,
        status_counts: vec![
            ("ok", counts[0]),
            ("stroke_exceeded", counts[1]),
            ("diverged", counts[2]),
        ],
        wall_s: started.elapsed().as_secs_f64(),
        car_steps: u128::from(total) * plan.spec.simulation.n_steps as u128,
        threads,
        results_path: results_path.clone(),
        timeseries_path: series_writer.as_ref().map(|_| ts_path.clone()),
    };
    results.append_metadata("quarter_sweep.summary", summary.to_json());
    if let Some(mut w) = series_writer {
        w.append_metadata("quarter_sweep.summary", summary.to_json());
        w.finish()?;
    }
    results.finish()?;
    Ok(summary)
}
