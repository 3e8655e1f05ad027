//! Running a plan: batches over a rayon pool, rows streamed to Parquet in run order.

use crate::checkpoint::{Checkpoint, Identity, Part};
use crate::error::RunError;
use crate::plan::{Batch, Plan};
use arrow_array::RecordBatch;
use arrow_select::concat::concat_batches;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use quarter_sweep_analysis::{
    footer_metadata, timeseries_batch, timeseries_schema, AtomicParquetWriter, MetricConfig,
    ResultRow, ResultsSchema, StepTarget,
};
use quarter_sweep_engine::{run_metrics, run_recorded, Job};
use quarter_sweep_model::{LaneStatus, Road, RoadProfile, Sample};
use rayon::prelude::*;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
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
    /// Finish the unfinished sweep saved for `out_dir` (see [`crate::checkpoint`]): only
    /// the missing runs are simulated. Without it, a checkpoint holding saved runs is an
    /// error ([`RunError::Unfinished`]), so nothing is thrown away silently.
    pub resume: bool,
    /// Runs per wave; each finished wave is sealed in the checkpoint. Waves are also
    /// bounded by [`WAVE_CAR_STEPS`]. Results do not depend on it.
    pub checkpoint_runs: u64,
    /// Set (e.g. by a Ctrl-C handler) to stop after the batches in flight: the finished
    /// runs are sealed and [`RunError::Interrupted`] says how many.
    pub cancel: Option<Arc<AtomicBool>>,
}

impl RunOptions {
    /// All cores, default batches and checkpoints, no progress bar, the whole plan.
    pub fn new(out_dir: impl Into<PathBuf>) -> Self {
        Self {
            out_dir: out_dir.into(),
            threads: 0,
            batch_size: DEFAULT_BATCH_SIZE,
            progress: false,
            shard: None,
            resume: false,
            checkpoint_runs: DEFAULT_CHECKPOINT_RUNS,
            cancel: None,
        }
    }
}

/// Default runs per wave, i.e. between checkpoints.
pub const DEFAULT_CHECKPOINT_RUNS: u64 = 16_384;

/// Car-steps per wave, at most (about 7 s of one core's `air_skyhook` work on the
/// README's machine), so that progress is sealed often even for long simulations.
pub const WAVE_CAR_STEPS: u64 = 1_000_000_000;

/// Road realisations per wave, at most.
const WAVE_ROADS: usize = 64;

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
    /// Rows in the results file.
    pub runs: u64,
    /// Of those, runs taken from a checkpoint rather than simulated by this process.
    pub resumed_runs: u64,
    /// `--resume` found the results already complete: nothing was done, and
    /// `status_counts` are zero.
    pub already_complete: bool,
    /// Runs per status, in the order ok, stroke_exceeded, diverged.
    pub status_counts: Vec<(&'static str, u64)>,
    /// Wall time, s.
    pub wall_s: f64,
    /// Car-steps simulated by this process.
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
            "{{\"runs\": {}, \"resumed_runs\": {}, \"status\": {{{}}}, \"wall_s\": {:.3}, \"car_steps\": {}, \"car_steps_per_s\": {:.4e}, \"threads\": {}}}",
            self.runs,
            self.resumed_runs,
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
    /// The rows as Arrow columns, built by the worker (in parallel).
    table: Result<RecordBatch, arrow_schema::ArrowError>,
    series: Vec<(u64, Vec<Sample>)>,
}

/// Simulates one batch: one road realisation shared by all its cars.
fn run_batch(
    plan: &Plan,
    schema: &ResultsSchema,
    batch: &Batch,
    profile: &RoadProfile,
) -> BatchOutput {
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
    let job = Job {
        model: group.model,
        cars: &cars,
        road: profile,
        control: sim.control,
        metrics: &config,
    };
    let mut rows = Vec::with_capacity(cars.len());
    let mut series = Vec::new();
    let mut push = |index: usize, lane: quarter_sweep_engine::LaneResult| {
        let run_id = group.first_run_id + batch.start + index as u64;
        rows.push(ResultRow {
            run_id,
            model: group.model,
            road: case.kind.name(),
            road_class: case.class.map(|c| c.letter()),
            speed_mps: case.speed_mps,
            replicate: case.replicate,
            params: plan.param_values(group, &cars[index]),
            status: lane.outcome.status,
            metrics: lane.metrics,
        });
        run_id
    };
    // Without recorders the observer is the metrics alone: a simpler time loop.
    if group.record {
        for (index, (lane, samples)) in run_recorded(&job).into_iter().enumerate() {
            let run_id = push(index, lane);
            series.push((run_id, samples));
        }
    } else {
        for (index, lane) in run_metrics(&job).into_iter().enumerate() {
            push(index, lane);
        }
    }
    BatchOutput {
        table: schema.record_batch(&rows),
        rows,
        series,
    }
}

/// Test hook: `QUARTER_SWEEP_TEST_PAUSE_AT=POINT[:N]` makes the process stop for good at
/// the `N`th (default first) time it reaches `POINT`, after saying so on stderr, so that a
/// test can `kill -9` it at an exact moment. Points: `part-written` (a part's rows are in
/// its temporary file), `between-seals` (a part's time series is sealed, its results are
/// not), `merged` (the merged results are in their temporary file, the merged time series
/// already published), `published` (results published, checkpoint not yet removed).
fn test_pause(point: &str) {
    static SEEN: AtomicU64 = AtomicU64::new(0);
    let Ok(want) = std::env::var("QUARTER_SWEEP_TEST_PAUSE_AT") else {
        return;
    };
    let (name, nth) = match want.split_once(':') {
        Some((n, k)) => (n.to_string(), k.parse().unwrap_or(1)),
        None => (want, 1),
    };
    if name == point && SEEN.fetch_add(1, Ordering::SeqCst) + 1 == nth {
        eprintln!("quarter-sweep: paused at {point}");
        loop {
            std::thread::sleep(std::time::Duration::from_secs(3600));
        }
    }
}

/// Footer key of a part's status counts (`ok stroke_exceeded diverged`).
const PART_STATUS_KEY: &str = "quarter_sweep.part_status";

fn status_index(status: LaneStatus) -> usize {
    match status {
        LaneStatus::Ok => 0,
        LaneStatus::StrokeExceeded => 1,
        LaneStatus::Diverged => 2,
    }
}

/// Everything a run writes with: the shared pieces of [`run`].
struct Output<'a> {
    schema: ResultsSchema,
    metadata: Vec<(String, String)>,
    results_path: PathBuf,
    ts_path: PathBuf,
    checkpoint: &'a Checkpoint,
}

impl Output<'_> {
    fn arrow_err(path: &Path) -> impl FnOnce(arrow_schema::ArrowError) -> RunError + '_ {
        move |source| {
            quarter_sweep_analysis::OutputError::Arrow {
                path: path.to_path_buf(),
                source,
            }
            .into()
        }
    }

    /// Writes the rows (and time series) of `outputs` (runs `runs`) into temporary files
    /// and publishes them: as sealed parts, or, when `summary` is given, straight into
    /// the output directory as the whole result.
    fn write_wave(
        &self,
        runs: Range<u64>,
        outputs: &[BatchOutput],
        summary: Option<&dyn Fn([u64; 3]) -> RunSummary>,
    ) -> Result<(Part, [u64; 3]), RunError> {
        let mut counts = [0u64; 3];
        for row in outputs.iter().flat_map(|o| &o.rows) {
            counts[status_index(row.status)] += 1;
        }
        let mut metadata = self.metadata.clone();
        if summary.is_none() {
            // A sealed part's counts, for the summary of a resumed run.
            metadata.push((
                PART_STATUS_KEY.to_string(),
                format!("{} {} {}", counts[0], counts[1], counts[2]),
            ));
        }
        let ck = self.checkpoint;
        let part = Part {
            runs: runs.clone(),
            results: ck.part_path(&runs, "results"),
            timeseries: outputs
                .iter()
                .any(|o| !o.series.is_empty())
                .then(|| ck.part_path(&runs, "timeseries")),
        };
        let summary = summary.map(|f| f(counts).to_json());
        let finals = |part_path: &Path, whole: &Path| match summary {
            Some(_) => whole.to_path_buf(),
            None => part_path.to_path_buf(),
        };
        if let Some(ts_part) = &part.timeseries {
            let mut w = AtomicParquetWriter::create_at(
                &ck.temp_path("timeseries"),
                &finals(ts_part, &self.ts_path),
                timeseries_schema(),
                &metadata,
            )?;
            for (run_id, samples) in outputs.iter().flat_map(|o| &o.series) {
                let b =
                    timeseries_batch(*run_id, samples).map_err(Self::arrow_err(&self.ts_path))?;
                w.write(&b)?;
            }
            if let Some(json) = &summary {
                w.append_metadata("quarter_sweep.summary", json.clone());
            }
            w.finish()?;
            test_pause("between-seals");
        }
        let mut w = AtomicParquetWriter::create_at(
            &ck.temp_path("results"),
            &finals(&part.results, &self.results_path),
            self.schema.arrow_schema(),
            &metadata,
        )?;
        // One write of the whole wave: far cheaper than one per batch.
        let tables = outputs
            .iter()
            .map(|o| {
                o.table
                    .as_ref()
                    .map_err(|e| arrow_schema::ArrowError::ComputeError(e.to_string()))
            })
            .collect::<Result<Vec<_>, _>>()
            .and_then(|t| concat_batches(&self.schema.arrow_schema(), t))
            .map_err(Self::arrow_err(&self.results_path))?;
        w.write(&tables)?;
        if let Some(json) = summary {
            w.append_metadata("quarter_sweep.summary", json);
        }
        test_pause("part-written");
        w.finish()?;
        Ok((part, counts))
    }

    /// Publishes the concatenation of the sealed parts (time series first, so published
    /// results always mean a finished sweep).
    fn merge(&self, parts: &[Part], summary: &RunSummary) -> Result<(), RunError> {
        let json = summary.to_json();
        if parts.iter().any(|p| p.timeseries.is_some()) {
            let mut w = AtomicParquetWriter::create_at(
                &self.checkpoint.temp_path("merged.timeseries"),
                &self.ts_path,
                timeseries_schema(),
                &self.metadata,
            )?;
            for p in parts.iter().filter_map(|p| p.timeseries.as_ref()) {
                w.copy_from(p)?;
            }
            w.append_metadata("quarter_sweep.summary", json.clone());
            w.finish()?;
        }
        let mut w = AtomicParquetWriter::create_at(
            &self.checkpoint.temp_path("merged.results"),
            &self.results_path,
            self.schema.arrow_schema(),
            &self.metadata,
        )?;
        for p in parts {
            w.copy_from(&p.results)?;
        }
        w.append_metadata("quarter_sweep.summary", json);
        test_pause("merged");
        w.finish()?;
        Ok(())
    }
}

/// The saved status counts of sealed parts.
fn part_counts(parts: &[Part]) -> Result<[u64; 3], RunError> {
    let mut counts = [0u64; 3];
    for p in parts {
        let kv = footer_metadata(&p.results)?;
        let parsed: Option<Vec<u64>> = kv
            .get(PART_STATUS_KEY)
            .map(|v| v.split(' ').map(|x| x.parse().ok()).collect())
            .and_then(|v: Option<Vec<u64>>| v.filter(|v| v.len() == 3));
        let Some(v) = parsed else {
            return Err(RunError::BadCheckpoint {
                path: p.results.clone(),
                message: format!("the part has no valid {PART_STATUS_KEY} footer entry"),
            });
        };
        for (c, x) in counts.iter_mut().zip(v) {
            *c += x;
        }
    }
    Ok(counts)
}

/// Runs the plan (or its shard) and publishes `results.parquet` (and
/// `timeseries.parquet`) in `opts.out_dir`; files there appear only when complete.
/// Finished waves are sealed in a checkpoint beside the directory as the sweep goes
/// ([`crate::checkpoint`]); `opts.resume` continues from it.
pub fn run(plan: &Plan, opts: &RunOptions) -> Result<RunSummary, RunError> {
    let started = Instant::now();
    let threads = if opts.threads == 0 {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    } else {
        opts.threads
    };
    // With one worker per allowed core, pin worker i to core i: otherwise the scheduler
    // may start both workers on one core and move one only after milliseconds.
    let cores = core_affinity::get_core_ids().unwrap_or_default();
    let pin = threads > 1 && cores.len() == threads;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .start_handler(move |i| {
            if pin {
                core_affinity::set_for_current(cores[i]);
            }
        })
        .build()
        .map_err(|e| RunError::Pool {
            threads,
            message: e.to_string(),
        })?;
    std::fs::create_dir_all(&opts.out_dir).map_err(|source| RunError::OutDir {
        path: opts.out_dir.clone(),
        source,
    })?;
    let suffix = opts.shard.map(|s| s.suffix()).unwrap_or_default();
    let run_range = match opts.shard {
        Some(s) => plan.shard_runs(s.k - 1, s.n),
        None => 0..plan.total_runs(),
    };
    let total = run_range.end - run_range.start;
    let id = Identity {
        spec_text: plan.spec.text.clone(),
        version: TOOL_VERSION.to_string(),
        runs: run_range.clone(),
    };
    let results_path = opts.out_dir.join(format!("results{suffix}.parquet"));
    let ts_path = opts.out_dir.join(format!("timeseries{suffix}.parquet"));
    let ckpt_path = Checkpoint::path_for(&opts.out_dir, &suffix)?;
    let summary_of = |counts: [u64; 3], resumed_runs: u64, already_complete: bool| RunSummary {
        runs: total,
        resumed_runs,
        already_complete,
        status_counts: vec![
            ("ok", counts[0]),
            ("stroke_exceeded", counts[1]),
            ("diverged", counts[2]),
        ],
        wall_s: started.elapsed().as_secs_f64(),
        car_steps: u128::from(total - resumed_runs) * plan.spec.simulation.n_steps as u128,
        threads,
        results_path: results_path.clone(),
        timeseries_path: None,
    };

    if opts.resume && results_path.exists() {
        // Published results are only ever complete: done if they are this sweep's.
        let kv = footer_metadata(&results_path)?;
        let stored = kv.get("quarter_sweep.spec").map(String::as_str);
        let version = kv.get("quarter_sweep.version").map(String::as_str);
        if stored == Some(plan.spec.text.as_str()) && version == Some(TOOL_VERSION) {
            // A leftover checkpoint of this same sweep is redundant; one of another
            // spec is somebody's saved work and stays.
            if ckpt_path.exists() {
                match Checkpoint::open(ckpt_path.clone(), &id) {
                    Ok((stale, _)) => stale.remove()?,
                    Err(e @ RunError::Busy { .. }) => return Err(e),
                    Err(_) if Checkpoint::saved_runs(&ckpt_path) == 0 => {
                        Checkpoint::create(ckpt_path)?.remove()?
                    }
                    Err(_) => {}
                }
            }
            let mut s = summary_of([0; 3], total, true);
            s.timeseries_path = ts_path.exists().then_some(ts_path);
            return Ok(s);
        }
        return Err(RunError::FinishedMismatch {
            results: results_path,
            what: if stored == Some(plan.spec.text.as_str()) {
                format!("written by quarter-sweep {}", version.unwrap_or("?"))
            } else {
                "its footer holds another spec text".into()
            },
        });
    }
    // Another live process on this directory and shard is reported as such.
    Checkpoint::ensure_free(&ckpt_path)?;
    let saved = Checkpoint::saved_runs(&ckpt_path);
    let (checkpoint, sealed) = if saved > 0 && opts.resume {
        Checkpoint::open(ckpt_path, &id)?
    } else if saved > 0 {
        return Err(RunError::Unfinished {
            done: saved,
            checkpoint: ckpt_path,
            total,
        });
    } else {
        // Nothing saved (or only a killed process's temporary files): start afresh.
        (Checkpoint::create(ckpt_path)?, Vec::new())
    };
    let mut sealed = sealed;
    let mut done = sealed.last().map_or(run_range.start, |p| p.runs.end);
    let resumed_runs = done - run_range.start;
    let mut counts = part_counts(&sealed)?;

    let output = Output {
        schema: ResultsSchema {
            param_columns: plan.param_columns.clone(),
        },
        metadata: vec![
            ("quarter_sweep.spec".to_string(), plan.spec.text.clone()),
            (
                "quarter_sweep.spec_file".to_string(),
                plan.spec.file.clone(),
            ),
            (
                "quarter_sweep.version".to_string(),
                TOOL_VERSION.to_string(),
            ),
        ],
        results_path: results_path.clone(),
        ts_path: ts_path.clone(),
        checkpoint: &checkpoint,
    };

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
    bar.set_position(resumed_runs);
    bar.reset_eta();

    let sim = &plan.spec.simulation;
    let wave_runs = opts
        .checkpoint_runs
        .min(WAVE_CAR_STEPS / (sim.n_steps as u64).max(1))
        .max(1);
    let batches = plan.batches_in(done..run_range.end, opts.batch_size);
    let cancelled = || {
        opts.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::SeqCst))
    };
    let mut wave_start = 0;
    while wave_start < batches.len() {
        let mut wave_end = wave_start;
        let mut runs = 0;
        // Road realisations needed by this wave (runs are ordered by realisation, so they
        // are contiguous): each is generated once and shared by all its batches, of every
        // model. Bounded per wave so their memory stays small.
        let mut cases: Vec<usize> = Vec::new();
        while wave_end < batches.len() && (runs < wave_runs || wave_end == wave_start) {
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
        let outputs: Vec<Option<BatchOutput>> = pool.install(|| {
            let profiles: Vec<RoadProfile> = cases
                .par_iter()
                .map(|&c| plan.spec.road_cases[c].road.profile(sim.dt_s, sim.n_steps))
                .collect();
            batches[wave_start..wave_end]
                .par_iter()
                .map(|b| {
                    if cancelled() {
                        return None;
                    }
                    let case = plan.groups[b.group].case;
                    let slot = cases
                        .iter()
                        .position(|&c| c == case)
                        .expect("case of the wave");
                    let out = run_batch(plan, &output.schema, b, &profiles[slot]);
                    bar.inc(b.len);
                    Some(out)
                })
                .collect()
        });
        // The finished prefix of the wave (all of it unless cancelled).
        let finished: Vec<BatchOutput> = outputs.into_iter().map_while(|o| o).collect();
        let interrupted = finished.len() < wave_end - wave_start;
        let runs = done..done
            + batches[wave_start..wave_start + finished.len()]
                .iter()
                .map(|b| b.len)
                .sum::<u64>();
        let whole = !interrupted && wave_end == batches.len() && sealed.is_empty();
        if whole {
            // The sweep fitted in one wave: publish it directly.
            let has_series = finished.iter().any(|o| !o.series.is_empty());
            let summary = |c: [u64; 3]| summary_of(c, resumed_runs, false);
            let (_, c) = output.write_wave(runs, &finished, Some(&summary))?;
            bar.finish_and_clear();
            test_pause("published");
            checkpoint.remove()?;
            let mut s = summary_of(c, resumed_runs, false);
            s.timeseries_path = has_series.then_some(ts_path);
            // Freeing thousands of rows and Arrow buffers takes about a millisecond:
            // let a worker do it rather than delay the caller.
            pool.spawn(move || drop(finished));
            return Ok(s);
        }
        if !runs.is_empty() {
            checkpoint.seal_identity(&id)?;
            let (part, c) = output.write_wave(runs.clone(), &finished, None)?;
            for (a, b) in counts.iter_mut().zip(c) {
                *a += b;
            }
            sealed.push(part);
            done = runs.end;
        }
        if interrupted {
            bar.abandon();
            return Err(RunError::Interrupted {
                checkpoint: checkpoint.dir.clone(),
                done: done - run_range.start,
                total,
            });
        }
        wave_start = wave_end;
    }
    bar.finish_and_clear();
    let mut summary = summary_of(counts, resumed_runs, false);
    if sealed.is_empty() {
        // An empty shard: an empty (but valid) results file.
        output.write_wave(
            run_range.start..run_range.start,
            &[],
            Some(&|c| summary_of(c, 0, false)),
        )?;
    } else {
        output.merge(&sealed, &summary)?;
        summary.timeseries_path = sealed
            .iter()
            .any(|p| p.timeseries.is_some())
            .then_some(ts_path);
    }
    test_pause("published");
    checkpoint.remove()?;
    summary.wall_s = started.elapsed().as_secs_f64();
    Ok(summary)
}
