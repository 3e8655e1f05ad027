//! Running a plan: batches over a rayon pool, rows streamed to Parquet in run order
//! ([`publish`] writes them).

mod concat;
mod dataset;
mod memory;
pub(crate) mod publish;
pub(crate) mod spool;
pub use dataset::{check_output_dir, Shard};
pub use memory::{plan_table, run_tables, TableOptions, Tables};

use crate::checkpoint::{Checkpoint, Identity};
use crate::error::RunError;
use crate::plan::{Batch, Plan};
use dataset::{foreign_dataset, published_is, relative_to_cwd};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use publish::{part_counts, run_batch, test_pause, BatchOutput, Output};
use quarter_sweep_analysis::{footer_metadata, ResultsSchema};
use quarter_sweep_model::{Backend, LaneStatus, RoadProfile, StatusCounts};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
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
    /// Replace a dataset of another spec (or another shard layout) in `out_dir`: its
    /// results, time series and report are removed as this run's results are published.
    /// Without it such a directory is refused ([`RunError::ForeignDataset`]).
    pub force: bool,
    /// Allow more than [`OVERSUBSCRIBE_FACTOR`] threads per available core (never more
    /// than [`MAX_THREADS`]).
    pub oversubscribe: bool,
}

/// Threads per available core accepted without [`RunOptions::oversubscribe`].
pub const OVERSUBSCRIBE_FACTOR: usize = 4;
/// The most worker threads a run starts, whatever it is asked.
pub const MAX_THREADS: usize = 1024;

/// The worker threads a run uses for `threads` (0: one per available core), or the error
/// for more than [`OVERSUBSCRIBE_FACTOR`] per core (unless `oversubscribe`) or more than
/// [`MAX_THREADS`]: each is a spawned thread, and 100,000 of them take minutes to start
/// and leave the process deaf to signals meanwhile.
pub fn worker_threads(threads: usize, oversubscribe: bool) -> Result<usize, RunError> {
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    if threads == 0 {
        return Ok(cores.min(MAX_THREADS));
    }
    if threads > MAX_THREADS || (threads > OVERSUBSCRIBE_FACTOR * cores && !oversubscribe) {
        return Err(RunError::TooManyThreads {
            threads,
            cores,
            allowed: if oversubscribe {
                MAX_THREADS
            } else {
                (OVERSUBSCRIBE_FACTOR * cores).min(MAX_THREADS)
            },
        });
    }
    Ok(threads)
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
            force: false,
            oversubscribe: false,
        }
    }
}

/// Default runs per wave, i.e. between checkpoints.
pub const DEFAULT_CHECKPOINT_RUNS: u64 = 16_384;

/// Car-steps per wave, at most (about 7 s of one core's `air_skyhook` work on the
/// README's machine), so that progress is sealed often even for long simulations.
pub const WAVE_CAR_STEPS: u64 = 1_000_000_000;

/// Recorded step points held in memory per wave, at most (unless one batch has more):
/// 4,194,304 points, 336 MB of Arrow columns at 80 bytes a point. Batches of recorded
/// runs hold at most [`crate::RECORD_BATCH_POINTS`] each while they are simulated. Runs
/// longer than [`crate::RECORD_PIECE_POINTS`] stream their series to disk as they are
/// simulated ([`spool`]) and hold none in the wave.
pub const RECORD_WAVE_POINTS: u64 = 1 << 22;

/// Road realisations per wave, at most.
const WAVE_ROADS: usize = 64;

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
    /// Runs per status, in the order ok, stroke_exceeded, diverged, flow_unstable.
    pub status_counts: Vec<(&'static str, u64)>,
    /// Wall time, s.
    pub wall_s: f64,
    /// Car-steps simulated by this process.
    pub car_steps: u128,
    /// Threads used.
    pub threads: usize,
    /// The kernels' back end ([`Backend::name`]: `avx512`, `avx2` or `portable`).
    pub backend: &'static str,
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
            "{{\"runs\": {}, \"resumed_runs\": {}, \"status\": {{{}}}, \"wall_s\": {:.3}, \"car_steps\": {}, \"car_steps_per_s\": {:.4e}, \"threads\": {}, \"backend\": \"{}\"}}",
            self.runs,
            self.resumed_runs,
            counts.join(", "),
            self.wall_s,
            self.car_steps,
            self.car_steps_per_s(),
            self.threads,
            self.backend
        )
    }
}

/// Runs per wave, at most: `--checkpoint-every`, and [`WAVE_CAR_STEPS`] worth of runs.
pub(crate) fn wave_runs(checkpoint_runs: u64, n_steps: usize) -> u64 {
    checkpoint_runs
        .min(WAVE_CAR_STEPS / (n_steps as u64).max(1))
        .max(1)
}

/// The batches simulated together between two seals.
pub(crate) struct Wave {
    /// One past the wave's last batch.
    pub end: usize,
    /// Road realisations the wave needs, each generated once and shared by its batches.
    pub cases: Vec<usize>,
    /// Runs in the wave.
    pub runs: u64,
    /// Step points of time series the wave holds in memory until it is sealed.
    pub recorded_points: u64,
}

/// The wave that starts at batch `start`: at most `wave_runs` runs, [`WAVE_ROADS`] road
/// realisations and [`RECORD_WAVE_POINTS`] recorded step points, and at least one batch.
pub(crate) fn next_wave(plan: &Plan, batches: &[Batch], start: usize, wave_runs: u64) -> Wave {
    let points_per_run = plan.spec.simulation.n_steps as u64 + 1;
    // Only short recorded runs hold their series in the wave; long ones spool.
    let held = !spool::spools(plan.spec.simulation.n_steps);
    let mut wave = Wave {
        end: start,
        cases: Vec::new(),
        runs: 0,
        recorded_points: 0,
    };
    // Runs are ordered by realisation, so a wave's realisations are contiguous.
    while wave.end < batches.len() {
        let b = &batches[wave.end];
        let group = &plan.groups[b.group];
        let points = if group.record && held {
            b.len * points_per_run
        } else {
            0
        };
        if wave.end > start
            && (wave.runs >= wave_runs || wave.recorded_points + points > RECORD_WAVE_POINTS)
        {
            break;
        }
        if wave.cases.last() != Some(&group.case) {
            if wave.cases.len() == WAVE_ROADS {
                break;
            }
            wave.cases.push(group.case);
        }
        wave.runs += b.len;
        wave.recorded_points += points;
        wave.end += 1;
    }
    wave
}

/// What `sweep run --resume` does with an existing checkpoint directory `dir` of `plan`
/// before it simulates anything: open it (owner, mode, manifest, spec copy, part names),
/// distrust and remove the parts whose checksum files or footers do not match, and read
/// the kept parts' status counts. Returns the trusted parts. Public for the fuzz targets in `fuzz/`.
#[doc(hidden)]
pub fn resume_checkpoint(
    dir: &Path,
    plan: &Plan,
) -> Result<Vec<crate::checkpoint::Part>, RunError> {
    let id = Identity {
        spec_text: plan.spec.text.clone(),
        version: TOOL_VERSION.to_string(),
        runs: 0..plan.total_runs(),
    };
    let schema = ResultsSchema {
        sample_id: plan.spec.design.is_some(),
        param_columns: plan.param_columns.clone(),
    };
    let (checkpoint, sealed) = Checkpoint::open(dir.to_path_buf(), &id)?;
    let parts = publish::trusted_parts(sealed, &id, &schema)?;
    part_counts(&parts)?;
    drop(checkpoint);
    Ok(parts)
}

/// The key-value metadata every results file of `plan` carries in its footer: the spec
/// text, the spec file (relative to the working directory when below it) and the tool version.
pub(crate) fn footer_pairs(plan: &Plan) -> Vec<(String, String)> {
    vec![
        (
            quarter_sweep_io::SPEC_KEY.to_string(),
            plan.spec.text.clone(),
        ),
        (
            quarter_sweep_io::SPEC_FILE_KEY.to_string(),
            relative_to_cwd(&plan.spec.file),
        ),
        (
            quarter_sweep_io::VERSION_KEY.to_string(),
            TOOL_VERSION.to_string(),
        ),
    ]
}

/// The rayon pool of a run and its size ([`worker_threads`] of `threads`).
pub(crate) fn build_pool(
    threads: usize,
    oversubscribe: bool,
) -> Result<(rayon::ThreadPool, usize), RunError> {
    // Before any work: a back end asked for and not to be had is an error, not a silent
    // fallback to another instruction set.
    Backend::requested()?;
    let threads = worker_threads(threads, oversubscribe)?;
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
    Ok((pool, threads))
}

/// One wave's work: its batches, the road realisations they share, and where its long
/// recorded runs spool.
pub(crate) struct WaveWork<'a> {
    pub batches: &'a [Batch],
    pub cases: &'a [usize],
    pub spool: spool::Spool<'a>,
}

/// Simulates one wave's batches on `pool`: its road realisations are generated once and
/// shared. A batch started after `cancelled` turns true gives `None`; `done` is told the
/// runs of each finished batch.
pub(crate) fn simulate_wave(
    pool: &rayon::ThreadPool,
    plan: &Plan,
    schema: &ResultsSchema,
    work: WaveWork,
    cancelled: &(dyn Fn() -> bool + Sync),
    done: &(dyn Fn(u64) + Sync),
) -> Vec<Option<BatchOutput>> {
    let sim = &plan.spec.simulation;
    let WaveWork {
        batches,
        cases,
        spool,
    } = work;
    pool.install(|| {
        let profiles: Vec<RoadProfile> = cases
            .par_iter()
            .map(|&c| plan.spec.road_cases[c].road.profile(sim.dt_s, sim.n_steps))
            .collect();
        batches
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
                let out = run_batch(plan, schema, b, &profiles[slot], spool);
                done(b.len);
                Some(out)
            })
            .collect()
    })
}

/// Runs the plan (or its shard) and publishes `results.parquet` (and
/// `DIR.timeseries/results.parquet`) for `opts.out_dir`; files appear only when complete.
/// Finished waves are sealed in a checkpoint beside the directory as the sweep goes
/// ([`crate::checkpoint`]); `opts.resume` continues from it.
pub fn run(plan: &Plan, opts: &RunOptions) -> Result<RunSummary, RunError> {
    let started = Instant::now();
    let (pool, threads) = build_pool(opts.threads, opts.oversubscribe)?;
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
    let layout = quarter_sweep_io::Layout::new(&opts.out_dir, opts.shard.map(|s| (s.k, s.n)));
    let results_path = layout.results();
    let ts_path = layout.timeseries();
    let ckpt_path = Checkpoint::path_for(&opts.out_dir, &suffix)?;
    // Before anything is read or removed there.
    Checkpoint::vet(&ckpt_path)?;
    let summary_of = |counts: StatusCounts, resumed_runs: u64, already_complete: bool| RunSummary {
        runs: total,
        resumed_runs,
        already_complete,
        status_counts: LaneStatus::ALL
            .iter()
            .map(|s| (s.name(), counts[s.index()]))
            .collect(),
        wall_s: started.elapsed().as_secs_f64(),
        car_steps: u128::from(total - resumed_runs) * plan.spec.simulation.n_steps as u128,
        threads,
        backend: Backend::detected().name(),
        results_path: results_path.clone(),
        timeseries_path: None,
    };

    if opts.resume && results_path.exists() {
        // Published results are only ever complete: done if they are this sweep's.
        let kv = footer_metadata(&results_path)?;
        let stored = kv.get(quarter_sweep_io::SPEC_KEY).map(String::as_str);
        let version = kv.get(quarter_sweep_io::VERSION_KEY).map(String::as_str);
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
            let mut s = summary_of(StatusCounts::default(), total, true);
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
    let records = plan.groups.iter().any(|g| g.record);
    // Another sweep's dataset is never mixed with this one's.
    let foreign = foreign_dataset(&layout, plan, opts.shard);
    if !foreign.is_empty() && !opts.force {
        return Err(RunError::ForeignDataset {
            dir: opts.out_dir.clone(),
            files: foreign
                .iter()
                .map(|(p, why)| format!("{} ({why})", p.display()))
                .collect(),
        });
    }
    // Another live process on this directory and shard is reported as such.
    Checkpoint::ensure_free(&ckpt_path)?;
    if !opts.resume && Checkpoint::saved_runs(&ckpt_path) > 0 && published_is(&results_path, plan) {
        // Killed after publishing this very sweep, before the clean-up: the saved runs are
        // all in the published file (or would be simulated to the same bits), so the
        // clean-up is finished now instead of calling the sweep unfinished.
        if let Ok((stale, _)) = Checkpoint::open(ckpt_path.clone(), &id) {
            stale.remove()?;
        }
    }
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
    if let Err(e) = checkpoint.check_rename_into(&opts.out_dir) {
        if sealed.is_empty() {
            // Created just now and empty: not left behind.
            let _ = checkpoint.remove();
        }
        return Err(e);
    }
    let schema = ResultsSchema {
        sample_id: plan.spec.design.is_some(),
        param_columns: plan.param_columns.clone(),
    };
    let mut sealed = publish::trusted_parts(sealed, &id, &schema)?;
    let mut done = sealed.last().map_or(run_range.start, |p| p.runs.end);
    let resumed_runs = done - run_range.start;
    let mut counts = part_counts(&sealed)?;

    let output = Output {
        schema,
        metadata: footer_pairs(plan),
        results_path: results_path.clone(),
        ts_path: ts_path.clone(),
        checkpoint: &checkpoint,
        stale: foreign
            .into_iter()
            .map(|(p, _)| p)
            // What this run publishes replaces the old file by its rename.
            .filter(|p| *p != results_path && (*p != ts_path || !records))
            .collect(),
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
    let wave_runs = wave_runs(opts.checkpoint_runs, sim.n_steps);
    let batches = plan.batches_in(done..run_range.end, opts.batch_size);
    let cancelled = || {
        opts.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::SeqCst))
    };
    let mut wave_start = 0;
    while wave_start < batches.len() {
        let Wave {
            end: wave_end,
            cases,
            ..
        } = next_wave(plan, &batches, wave_start, wave_runs);
        let outputs = simulate_wave(
            &pool,
            plan,
            &output.schema,
            WaveWork {
                batches: &batches[wave_start..wave_end],
                cases: &cases,
                spool: spool::Spool {
                    dir: Some(&checkpoint.dir),
                },
            },
            &cancelled,
            &|runs| bar.inc(runs),
        );
        // The finished prefix of the wave (all of it unless cancelled).
        let mut finished: Vec<BatchOutput> = outputs.into_iter().map_while(|o| o).collect();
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
            let summary = |c: StatusCounts| summary_of(c, resumed_runs, false);
            let (_, c) = output.write_wave(runs, &mut finished, Some(&summary))?;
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
            let (part, c) = output.write_wave(runs.clone(), &mut finished, None)?;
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
            &mut [],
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
