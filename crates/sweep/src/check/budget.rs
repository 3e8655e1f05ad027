//! What a sweep will need: disk for its results and time series (and for the merge at
//! its peak) and memory at its peak, from the plan's waves as `sweep run` forms them.

use crate::exec::publish::run_batch;
use crate::exec::spool::{spools, Series, Spool};
use crate::exec::{next_wave, wave_runs};
use crate::plan::{Batch, Plan};
use crate::{DEFAULT_BATCH_SIZE, DEFAULT_CHECKPOINT_RUNS, RECORD_PIECE_POINTS};
use arrow_array::RecordBatch;
use parquet::arrow::ArrowWriter;
use quarter_sweep_analysis::{file_properties, ResultRow, ResultsSchema, ROW_GROUP_ROWS};
use quarter_sweep_model::ModelKind;
use std::time::Instant;

/// Resident memory of the process before any wave: binary, allocator, rayon workers
/// (a run that stops before simulating peaks at 9.6 MB; 12 MB leaves room for the pool).
const BASE_BYTES: f64 = 12e6;

/// Bytes of one step point of a recorded run: 80 as Arrow columns (u64 run id, 9 f64,
/// one bit), while sealed; 112 as a `Sample` while its batch is simulated.
const TS_ARROW_BYTES: f64 = 80.0;
const TS_SAMPLE_BYTES: f64 = 112.0;

/// Compressed (zstd) bytes on disk per result row, per column (measured 3.2 on a 1e7-run
/// grid, 998 MB for 31 columns; 4.5 leaves room for less regular metrics).
const RESULT_DISK_BYTES_PER_COLUMN: f64 = 4.5;

/// Compressed bytes on disk per recorded step point (measured 54 on an ISO 8608 road:
/// 521 MB for 24 runs of 400,001 points, of the 80 uncompressed).
const TS_DISK_BYTES_PER_POINT: f64 = 55.0;

/// Columns of the time-series file.
const TS_COLUMNS: f64 = 11.0;

/// A Parquet file's fixed bytes besides the spec text in its footer: schema, summary,
/// statistics (a 24-row results file measured 10.8 kB, its 300-byte spec included).
const FILE_BYTES: f64 = 8e3;

/// Bytes a Parquet writer holds per buffered cell (a row group of [`ROW_GROUP_ROWS`]
/// rows at most): encoders, pages and the compressed chunk (23 to 31 fitted to the peak
/// RSS of the decoding merge of 1e6- and 1e7-run grids, which it no longer does; it
/// still bounds a wave's writer).
const WRITER_BYTES_PER_CELL: f64 = 30.0;

/// Memory of a writer of `rows` rows of `columns` columns.
fn writer_bytes(rows: u64, columns: f64) -> f64 {
    rows.min(ROW_GROUP_ROWS as u64) as f64 * columns * WRITER_BYTES_PER_CELL
}

/// What [`needs`] finds.
pub(super) struct Needs {
    /// Bytes of the published results file.
    pub results_bytes: f64,
    /// Bytes of the published time-series file.
    pub timeseries_bytes: f64,
    /// Bytes on the output's file system at the merge's peak (sealed parts and the
    /// merged files at once), or the published bytes for a sweep of one wave.
    pub peak_disk_bytes: f64,
    /// Resident memory at the peak, bytes.
    pub peak_memory_bytes: f64,
    /// The largest wave's runs, realisations and recorded step points held in memory.
    pub wave: (u64, usize, u64),
    /// How many waves (sealed parts).
    pub waves: usize,
}

/// The disk and memory a run of `plan` needs on `threads` workers with the default batch
/// size and checkpoint interval.
pub(super) fn needs(plan: &Plan, threads: usize) -> Needs {
    let sim = &plan.spec.simulation;
    let schema = ResultsSchema {
        sample_id: plan.spec.design.is_some(),
        param_columns: plan.param_columns.clone(),
    };
    let columns = schema.arrow_schema().fields().len() as f64;
    // A row lives as a `ResultRow` (its parameters on the heap), as a batch's Arrow
    // columns, and once more in the wave's concatenated table while it is written.
    let row_bytes = std::mem::size_of::<ResultRow>() as f64
        + plan.param_columns.len() as f64 * 16.0
        + 2.0 * 8.0 * columns;
    let profile_bytes = (2.0 * sim.n_steps as f64 + 1.0) * 8.0;
    let points_per_run = sim.n_steps as f64 + 1.0;

    let batches = plan.batches(DEFAULT_BATCH_SIZE);
    let per_wave = wave_runs(DEFAULT_CHECKPOINT_RUNS, sim.n_steps);
    // A long recorded run holds one piece of its series in memory and streams the rest
    // to its spool file, which its part then copies: on disk twice while its wave seals.
    let spools = spools(sim.n_steps);
    let held_per_run = points_per_run.min(RECORD_PIECE_POINTS as f64);
    let (mut start, mut waves) = (0, 0);
    let mut peak_wave = 0.0f64;
    let mut wave = (0, 0, 0);
    while start < batches.len() {
        let w = next_wave(plan, &batches, start, per_wave);
        let in_flight = batches[start..w.end]
            .iter()
            .filter(|b| plan.groups[b.group].record)
            .map(|b| b.len)
            .max()
            .unwrap_or(0);
        let workers = (threads as f64).min((w.end - start) as f64);
        let bytes = w.cases.len() as f64 * profile_bytes
            + w.runs as f64 * row_bytes
            + w.recorded_points as f64 * TS_ARROW_BYTES
            + workers * in_flight as f64 * held_per_run * TS_SAMPLE_BYTES;
        // A spooling worker turns one piece at a time into Arrow columns and a row group.
        let spooling = if spools && in_flight > 0 {
            workers
                * (held_per_run * TS_ARROW_BYTES + writer_bytes(held_per_run as u64, TS_COLUMNS))
        } else {
            0.0
        };
        let writers = writer_bytes(w.runs, columns)
            + if w.recorded_points > 0 {
                writer_bytes(w.recorded_points, TS_COLUMNS)
            } else {
                0.0
            };
        let bytes = bytes + writers + spooling;
        if bytes > peak_wave {
            peak_wave = bytes;
            wave = (w.runs, w.cases.len(), w.recorded_points);
        }
        waves += 1;
        start = w.end;
    }
    let recorded_points: u64 = plan
        .groups
        .iter()
        .filter(|g| g.record)
        .map(|g| g.runs * (sim.n_steps as u64 + 1))
        .sum();
    // The merge copies the parts' column chunks one at a time: a chunk's bytes at most
    // (a row group of one column).
    let merge = if waves > 1 {
        writer_bytes(plan.total_runs(), 1.0)
    } else {
        0.0
    };
    let results_bytes = FILE_BYTES
        + plan.spec.text.len() as f64
        + plan.total_runs() as f64 * columns * RESULT_DISK_BYTES_PER_COLUMN;
    let timeseries_bytes = if recorded_points > 0 {
        FILE_BYTES + plan.spec.text.len() as f64 + recorded_points as f64 * TS_DISK_BYTES_PER_POINT
    } else {
        0.0
    };
    let published = results_bytes + timeseries_bytes;
    Needs {
        results_bytes,
        timeseries_bytes,
        peak_disk_bytes: if waves > 1 {
            2.0 * published
        } else if spools {
            published + timeseries_bytes
        } else {
            published
        },
        peak_memory_bytes: BASE_BYTES + peak_wave.max(merge),
        wave,
        waves,
    }
}

/// `bytes` as "12.3 MB".
pub(super) fn human_bytes(bytes: f64) -> String {
    if bytes < 1e6 {
        format!("{:.0} kB", bytes / 1e3)
    } else if bytes < 1e9 {
        format!("{:.1} MB", bytes / 1e6)
    } else {
        format!("{:.2} GB", bytes / 1e9)
    }
}

/// Car-steps a sample batch may take (about 10 ms of one core), so that `sweep check`
/// stays quick on long runs.
const SAMPLE_CAR_STEPS: u64 = 4_000_000;

/// For runs too long to sample, measured on a 2-core Intel Xeon (AVX-512) host: the
/// seconds recording adds to a step point's simulation, and to write one recorded point.
/// Writing is `sweep check`'s own figure on a 4e5-step ISO road (`linear_skyhook`,
/// `air_skyhook`); recording is what remains of two 5e6-step runs with `record` (4.90 s
/// on one thread) after the same runs without (0.67 s), the writing and the merge.
const RECORD_S_PER_POINT: f64 = 0.1e-6;
const TS_WRITE_S_PER_POINT: f64 = 0.19e-6;

/// Bytes a second the merge concatenates (parts read, merged file written and fsynced,
/// with the parts' own seals): a 1e6-run grid (100 MB of results) took 0.42 s more in
/// 62 waves than in one, on the host above; 240 MB/s, rounded.
const MERGE_BYTES_PER_S: f64 = 250e6;

/// Wall seconds `sweep run` is expected to take on `threads` workers, measured on this
/// machine: one sample batch of each model (and of a recorded group) goes through the
/// same path as in `sweep run` (road, simulation, metrics, rows, Arrow columns) and its
/// rows and series are encoded as Parquet in memory; the merge copies bytes. Simulation
/// runs on every worker; writing and the merge run on one, between waves.
pub(super) fn seconds(plan: &Plan, threads: usize, needs: &Needs) -> f64 {
    let sim = &plan.spec.simulation;
    let schema = ResultsSchema {
        sample_id: plan.spec.design.is_some(),
        param_columns: plan.param_columns.clone(),
    };
    let n_steps = sim.n_steps as u64;
    let sample_len = (SAMPLE_CAR_STEPS / n_steps.max(1)).clamp(1, DEFAULT_BATCH_SIZE);
    // Seconds per run (simulated) and per row and per step point (written), by
    // (model, recorded).
    let mut per_run: Vec<((ModelKind, bool), f64)> = Vec::new();
    let mut write_per_row = 0.0f64;
    let mut write_per_point = 0.0f64;
    let mut road_s = 0.0f64;
    for (g, group) in plan.groups.iter().enumerate() {
        let key = (group.model, group.record);
        if per_run.iter().any(|(k, _)| *k == key) {
            continue;
        }
        let batch = Batch {
            group: g,
            start: 0,
            len: sample_len.min(group.runs),
        };
        if batch.len == 0 {
            continue;
        }
        if n_steps > SAMPLE_CAR_STEPS {
            // One run is too long to sample: the kernel's measured rate (a run's fixed
            // costs are nothing beside its steps), recording at its measured cost.
            let rate = super::estimate_car_steps_per_s(group.model, sim.control);
            let record = if group.record {
                RECORD_S_PER_POINT * (n_steps as f64 + 1.0)
            } else {
                0.0
            };
            per_run.push((key, n_steps as f64 / rate + record));
            write_per_point = write_per_point.max(TS_WRITE_S_PER_POINT);
            continue;
        }
        let started = Instant::now();
        let profile = plan.case(group).road.profile(sim.dt_s, sim.n_steps);
        road_s = road_s.max(started.elapsed().as_secs_f64());
        // The quickest of repeats (for 20 ms at most): a single short batch is mostly
        // the cold caches of its first call.
        let (mut t, mut spent, mut out) = (f64::INFINITY, 0.0, None);
        while out.is_none() || (spent < 0.02 && t < 0.005) {
            let started = Instant::now();
            let o = run_batch(plan, &schema, &batch, &profile, Spool { dir: None });
            let dt = started.elapsed().as_secs_f64();
            (t, spent, out) = (t.min(dt), spent + dt, Some(o));
        }
        let out = out.expect("one sample at least");
        per_run.push((key, t / batch.len as f64));
        if let Ok(table) = &out.table {
            let rows = table.num_rows().max(1) as f64;
            write_per_row = write_per_row.max(encode_seconds(table) / rows);
        }
        if let Some(Ok(Series::Memory(series))) = out.series.first() {
            let points = series.num_rows().max(1) as f64;
            write_per_point = write_per_point.max(encode_seconds(series) / points);
        }
    }
    let cost = |key: (ModelKind, bool)| {
        per_run
            .iter()
            .find(|(k, _)| *k == key)
            .map_or(0.0, |(_, c)| *c)
    };
    let simulate: f64 = plan
        .groups
        .iter()
        .map(|g| g.runs as f64 * cost((g.model, g.record)))
        .sum();
    let points: f64 = plan
        .groups
        .iter()
        .filter(|g| g.record)
        .map(|g| g.runs as f64 * (n_steps as f64 + 1.0))
        .sum();
    // The merge copies the parts' bytes, never decoding them.
    let merge = if needs.waves > 1 {
        (needs.results_bytes + needs.timeseries_bytes) / MERGE_BYTES_PER_S
    } else {
        0.0
    };
    (simulate + plan.spec.road_cases.len() as f64 * road_s) / threads as f64
        + plan.total_runs() as f64 * write_per_row
        + points * write_per_point
        + merge
}

/// Seconds to encode `table` as Parquet (zstd, the run's writer settings) in memory, at
/// least 4,096 rows' worth so that the figure is not one row group's fixed cost.
fn encode_seconds(table: &RecordBatch) -> f64 {
    let rows = table.num_rows().max(1);
    let copies = 4096usize.div_ceil(rows);
    let started = Instant::now();
    let encoded = ArrowWriter::try_new(
        Vec::<u8>::new(),
        table.schema(),
        Some(file_properties(&table.schema(), &[])),
    )
    .ok()
    .and_then(|mut w| {
        for _ in 0..copies {
            w.write(table).ok()?;
        }
        w.into_inner().ok()
    });
    std::hint::black_box(encoded);
    started.elapsed().as_secs_f64() / copies as f64
}
