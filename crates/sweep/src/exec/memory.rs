//! Running a plan into memory: the results as Arrow record batches instead of files, for
//! a caller that keeps the table itself (the Python package). The batches are simulated
//! by the same waves and workers as [`super::run`], so the rows are the bits of
//! `results.parquet`; nothing is written and nothing is checkpointed.

use super::concat::concat_batches;
use super::publish::{arrow_err, count_statuses};
use super::{build_pool, footer_pairs, next_wave, simulate_wave, wave_runs, Shard, Wave};
use crate::error::RunError;
use crate::plan::Plan;
use arrow_array::RecordBatch;
use arrow_schema::{Schema, SchemaRef};
use quarter_sweep_analysis::{timeseries_schema, ResultRow, ResultsSchema};
use quarter_sweep_model::{LaneStatus, StatusCounts};
use std::collections::HashMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// How to run into memory.
#[derive(Clone, Debug, Default)]
pub struct TableOptions {
    /// Worker threads; 0 means all cores.
    pub threads: usize,
    /// Cars per batch (results do not depend on it); 0 means [`super::DEFAULT_BATCH_SIZE`].
    pub batch_size: u64,
    /// Run only this part of the plan.
    pub shard: Option<Shard>,
    /// Allow more than [`super::OVERSUBSCRIBE_FACTOR`] threads per core.
    pub oversubscribe: bool,
    /// Set to stop after the batches in flight: [`RunError::Cancelled`].
    pub cancel: Option<Arc<AtomicBool>>,
    /// Counts the finished runs as they finish (for a progress bar).
    pub progress: Option<Arc<AtomicU64>>,
}

/// A plan's results held in memory.
#[derive(Clone, Debug)]
pub struct Tables {
    /// The results' schema, with the footer's key-value metadata of `results.parquet`
    /// (spec text, spec file, tool version) as schema metadata.
    pub schema: SchemaRef,
    /// The rows in run order, one batch per wave.
    pub results: Vec<RecordBatch>,
    /// The time series' schema.
    pub timeseries_schema: SchemaRef,
    /// The recorded runs' time series in run order (long format, one batch per wave).
    pub timeseries: Vec<RecordBatch>,
    /// Runs per status: ok, stroke_exceeded, diverged, flow_unstable.
    pub status_counts: StatusCounts,
    /// Wall time, s.
    pub wall_s: f64,
    /// Threads used.
    pub threads: usize,
}

impl Tables {
    /// Rows in the results.
    pub fn rows(&self) -> usize {
        self.results.iter().map(RecordBatch::num_rows).sum()
    }
}

/// The results' schema of `plan` with `results.parquet`'s footer metadata.
fn schema_with_metadata(plan: &Plan, schema: &ResultsSchema) -> SchemaRef {
    let metadata: HashMap<String, String> = footer_pairs(plan).into_iter().collect();
    Arc::new(Schema::clone(&schema.arrow_schema()).with_metadata(metadata))
}

/// Runs the plan (or its shard) and returns its rows, with the same values as the
/// `results.parquet` that [`super::run`] writes for it.
pub fn run_tables(plan: &Plan, opts: &TableOptions) -> Result<Tables, RunError> {
    let started = Instant::now();
    let (pool, threads) = build_pool(opts.threads, opts.oversubscribe)?;
    let run_range = match opts.shard {
        Some(s) => plan.shard_runs(s.k - 1, s.n),
        None => 0..plan.total_runs(),
    };
    let total = run_range.end - run_range.start;
    let results_schema = ResultsSchema {
        sample_id: plan.spec.design.is_some(),
        param_columns: plan.param_columns.clone(),
    };
    let schema = schema_with_metadata(plan, &results_schema);
    let ts_schema = timeseries_schema();
    let batch_size = if opts.batch_size == 0 {
        super::DEFAULT_BATCH_SIZE
    } else {
        opts.batch_size
    };
    let batches = plan.batches_in(run_range, batch_size);
    let wave_runs = wave_runs(super::DEFAULT_CHECKPOINT_RUNS, plan.spec.simulation.n_steps);
    let cancelled = || {
        opts.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::SeqCst))
    };
    // Test hook: a panic on a worker, as a bug in the engine would raise (the Python
    // package must turn it into an exception, not abort the interpreter).
    let panic_for_test = std::env::var_os("QUARTER_SWEEP_TEST_PANIC").is_some();
    let progress = |runs: u64| {
        assert!(!panic_for_test, "QUARTER_SWEEP_TEST_PANIC is set");
        if let Some(p) = &opts.progress {
            p.fetch_add(runs, Ordering::Relaxed);
        }
    };
    let mut out = Tables {
        schema: schema.clone(),
        results: Vec::new(),
        timeseries_schema: ts_schema.clone(),
        timeseries: Vec::new(),
        status_counts: StatusCounts::default(),
        wall_s: 0.0,
        threads,
    };
    let mut done = 0;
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
            &results_schema,
            super::WaveWork {
                batches: &batches[wave_start..wave_end],
                cases: &cases,
                spool: super::spool::Spool { dir: None },
            },
            &cancelled,
            &progress,
        );
        if outputs.iter().any(Option::is_none) {
            let finished = outputs.iter().flatten().map(|o| o.rows.len() as u64);
            return Err(RunError::Cancelled {
                done: done + finished.sum::<u64>(),
                total,
            });
        }
        let outputs: Vec<_> = outputs.into_iter().flatten().collect();
        let mut tables = Vec::with_capacity(outputs.len());
        let mut series = Vec::new();
        for o in outputs {
            count_statuses(&mut out.status_counts, &o.rows);
            done += o.rows.len() as u64;
            tables.push(o.table.map_err(arrow_err(Path::new("the results table")))?);
            for s in o.series {
                match s? {
                    super::spool::Series::Memory(b) => series.push(b),
                    super::spool::Series::Spooled(_) => unreachable!("in-memory runs never spool"),
                }
            }
        }
        // One batch per wave: a few large chunks (a wave holds up to 16,384 runs)
        // rather than one per 64 cars, and the per-batch buffers are freed wave by wave.
        let wave =
            concat_batches(&schema, &tables).map_err(arrow_err(Path::new("the results table")))?;
        out.results.push(wave);
        if !series.is_empty() {
            out.timeseries.push(
                concat_batches(&ts_schema, &series)
                    .map_err(arrow_err(Path::new("the time series")))?,
            );
        }
        wave_start = wave_end;
    }
    out.wall_s = started.elapsed().as_secs_f64();
    Ok(out)
}

/// The plan's runs (or a shard's) as the leading columns of the results table, from
/// `run_id` to the last swept parameter: what would be simulated, without simulating.
pub fn plan_table(plan: &Plan, shard: Option<Shard>) -> Result<RecordBatch, RunError> {
    let run_range = match shard {
        Some(s) => plan.shard_runs(s.k - 1, s.n),
        None => 0..plan.total_runs(),
    };
    let results_schema = ResultsSchema {
        sample_id: plan.spec.design.is_some(),
        param_columns: plan.param_columns.clone(),
    };
    let mut rows = Vec::with_capacity((run_range.end - run_range.start) as usize);
    for b in plan.batches_in(run_range, super::DEFAULT_BATCH_SIZE) {
        let group = &plan.groups[b.group];
        let case = plan.case(group);
        for i in b.start..b.start + b.len {
            let car = plan.car(group, i);
            rows.push(ResultRow {
                run_id: group.first_run_id + i,
                model: group.model,
                road: case.kind,
                road_class: case.class.map(|c| c.letter()),
                speed_mps: case.speed_mps,
                replicate: case.replicate,
                sample_id: plan.sample_id(group, i),
                params: plan.param_values(group, &car),
                status: LaneStatus::Ok,
                metrics: None,
            });
        }
    }
    let full = results_schema
        .record_batch(&rows)
        .map_err(arrow_err(Path::new("the plan table")))?;
    let status = full
        .schema()
        .index_of(quarter_sweep_io::columns::STATUS)
        .map_err(arrow_err(Path::new("the plan table")))?;
    let leading: Vec<usize> = (0..status).collect();
    let table = full
        .project(&leading)
        .map_err(arrow_err(Path::new("the plan table")))?;
    let schema = schema_with_metadata(plan, &results_schema);
    let fields: Vec<_> = leading.iter().map(|&i| schema.field(i).clone()).collect();
    RecordBatch::try_new(
        Arc::new(Schema::new_with_metadata(fields, schema.metadata().clone())),
        table.columns().to_vec(),
    )
    .map_err(arrow_err(Path::new("the plan table")))
}
