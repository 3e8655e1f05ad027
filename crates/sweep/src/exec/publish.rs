//! Writing a run's output: a batch's rows as Arrow columns, a wave sealed as a part
//! (or, for a one-wave sweep, published directly), and the parts merged into `DIR`.

use super::concat::concat_batches;
use super::spool::{append_series, Series, SeriesRecorder, Spool};
use super::RunSummary;
use crate::checkpoint::{Checkpoint, Identity, Part};
use crate::error::RunError;
use crate::plan::{Batch, Plan};
use arrow_array::RecordBatch;
use quarter_sweep_analysis::{
    footer_metadata, timeseries_schema, AtomicParquetWriter, MetricConfig, OutputError,
    ParquetConcat, ResultRow, ResultsSchema, StepTarget,
};
use quarter_sweep_engine::{run_metrics, run_observed, Job};
use quarter_sweep_model::{LaneStatus, Road, RoadProfile, StatusCounts};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Output of one batch.
pub(crate) struct BatchOutput {
    pub rows: Vec<ResultRow>,
    /// The rows as Arrow columns, built by the worker (in parallel).
    pub table: Result<RecordBatch, arrow_schema::ArrowError>,
    /// The recorded runs' time series, one per run in run order: a short run's as Arrow
    /// columns built by the worker (80 bytes a step point instead of the 112 of a
    /// [`quarter_sweep_model::Sample`]), a long run's in its spool file ([`super::spool`]).
    pub series: Vec<Result<Series, OutputError>>,
}

/// Simulates one batch: one road realisation shared by all its cars. Its recorded runs
/// spool to `spool`'s directory when long.
pub(crate) fn run_batch(
    plan: &Plan,
    schema: &ResultsSchema,
    batch: &Batch,
    profile: &RoadProfile,
    spool: Spool,
) -> BatchOutput {
    let group = &plan.groups[batch.group];
    let case = plan.case(group);
    let sim = &plan.spec.simulation;
    let config = MetricConfig {
        dt_s: sim.dt_s,
        // The warm-up skips a stationary road's start-up transient; a step or a bump is
        // the event itself, measured from t = 0.
        warmup_steps: if case.kind.is_stationary() {
            sim.warmup_steps
        } else {
            0
        },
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
            road: case.kind,
            road_class: case.class.map(|c| c.letter()),
            speed_mps: case.speed_mps,
            replicate: case.replicate,
            sample_id: plan.sample_id(group, batch.start + index as u64),
            params: plan.param_values(group, &cars[index]),
            status: lane.outcome.status,
            metrics: lane.metrics,
        });
        run_id
    };
    // Without recorders the observer is the metrics alone: a simpler time loop.
    if group.record {
        let first = group.first_run_id + batch.start;
        let mut recorders: Vec<SeriesRecorder> = (0..cars.len() as u64)
            .map(|i| SeriesRecorder::new(first + i, profile.n_steps(), spool))
            .collect();
        let lanes = run_observed(&job, &mut recorders);
        for ((index, lane), recorder) in lanes.into_iter().enumerate().zip(recorders) {
            push(index, lane);
            series.push(recorder.finish());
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
/// already published), `published` (results published, checkpoint not yet removed),
/// `spooled` (a piece of a long recorded run is in its spool file).
pub(super) fn test_pause(point: &str) {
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

/// Footer key of a part's status counts (`ok stroke_exceeded diverged flow_unstable`).
const PART_STATUS_KEY: &str = "quarter_sweep.part_status";
/// Footer key of a part's run range (`START..END`), checked against its name and rows.
const PART_RUNS_KEY: &str = "quarter_sweep.part_runs";

/// The error of building an Arrow batch for `path`.
pub(super) fn arrow_err(path: &Path) -> impl FnOnce(arrow_schema::ArrowError) -> RunError + '_ {
    move |source| {
        quarter_sweep_analysis::OutputError::Arrow {
            path: path.to_path_buf(),
            source,
        }
        .into()
    }
}

/// Runs per status ([`LaneStatus::ALL`]'s order) among `rows`, added to `counts`.
pub(super) fn count_statuses(counts: &mut StatusCounts, rows: &[ResultRow]) {
    for row in rows {
        counts[row.status.index()] += 1;
    }
}

/// Everything a run writes with: the shared pieces of [`super::run`].
pub(super) struct Output<'a> {
    pub schema: ResultsSchema,
    pub metadata: Vec<(String, String)>,
    pub results_path: PathBuf,
    pub ts_path: PathBuf,
    pub checkpoint: &'a Checkpoint,
    /// Another sweep's files in the dataset, replaced under `--force`: removed just
    /// before the results are renamed into place (never the paths this run writes).
    pub stale: Vec<PathBuf>,
}

impl Output<'_> {
    /// Removes [`Self::stale`]: files, or the old report directory. A symbolic link is
    /// removed itself, never followed.
    fn remove_stale(&self) -> Result<(), RunError> {
        for path in &self.stale {
            let removed = match std::fs::symlink_metadata(path) {
                Ok(m) if m.is_dir() => std::fs::remove_dir_all(path),
                Ok(_) => std::fs::remove_file(path),
                Err(_) => Ok(()),
            };
            removed.map_err(|source| RunError::OutDir {
                path: path.clone(),
                source,
            })?;
        }
        Ok(())
    }

    /// Creates `DIR/_timeseries/` for the time series about to be published.
    fn make_timeseries_dir(&self) -> Result<(), RunError> {
        let dir = self
            .ts_path
            .parent()
            .expect("the time series live in a directory");
        std::fs::create_dir_all(dir).map_err(|source| RunError::OutDir {
            path: dir.to_path_buf(),
            source,
        })
    }

    /// Writes the rows (and time series, taken from `outputs`) of `outputs` (runs `runs`)
    /// into temporary files and publishes them: as sealed parts, or, when `summary` is
    /// given, straight into the output directory as the whole result.
    pub fn write_wave(
        &self,
        runs: Range<u64>,
        outputs: &mut [BatchOutput],
        summary: Option<&dyn Fn(StatusCounts) -> RunSummary>,
    ) -> Result<(Part, StatusCounts), RunError> {
        let mut counts = StatusCounts::default();
        for o in outputs.iter() {
            count_statuses(&mut counts, &o.rows);
        }
        let mut metadata = self.metadata.clone();
        if summary.is_none() {
            // A sealed part's counts, for the summary of a resumed run, and its runs, so
            // that a resume can check the part is what its name says.
            metadata.push((
                PART_STATUS_KEY.to_string(),
                counts.map(|c| c.to_string()).join(" "),
            ));
            metadata.push((
                PART_RUNS_KEY.to_string(),
                format!("{}..{}", runs.start, runs.end),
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
        let summary_given = summary.is_some();
        let summary = summary.map(|f| f(counts).to_json());
        let finals = |part_path: &Path, whole: &Path| match summary {
            Some(_) => whole.to_path_buf(),
            None => part_path.to_path_buf(),
        };
        if let Some(ts_part) = &part.timeseries {
            if summary.is_some() {
                self.make_timeseries_dir()?;
            }
            let mut w = ParquetConcat::create_for(
                &ck.temp_path("timeseries"),
                &finals(ts_part, &self.ts_path),
                &metadata,
                timeseries_schema(),
            )?;
            let series = outputs
                .iter_mut()
                .flat_map(|o| std::mem::take(&mut o.series))
                .collect::<Result<Vec<_>, _>>()?;
            append_series(&mut w, &series)?;
            if let Some(json) = &summary {
                w.append_metadata(quarter_sweep_io::SUMMARY_KEY, json.clone());
            }
            let (path, checksum) = w.finish_with_checksum()?;
            if summary.is_none() {
                seal_checksum(&path, &checksum)?;
            }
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
            .map_err(arrow_err(&self.results_path))?;
        w.write(&tables)?;
        if let Some(json) = summary {
            w.append_metadata(quarter_sweep_io::SUMMARY_KEY, json);
        }
        test_pause("part-written");
        if summary_given {
            self.remove_stale()?;
        }
        let (path, checksum) = w.finish_with_checksum()?;
        if !summary_given {
            seal_checksum(&path, &checksum)?;
        }
        Ok((part, counts))
    }

    /// Publishes the concatenation of the sealed parts (time series first, so published
    /// results always mean a finished sweep).
    pub fn merge(&self, parts: &[Part], summary: &RunSummary) -> Result<(), RunError> {
        let json = summary.to_json();
        if parts.iter().any(|p| p.timeseries.is_some()) {
            self.make_timeseries_dir()?;
            let mut w = ParquetConcat::create_at(
                &self.checkpoint.temp_path("merged.timeseries"),
                &self.ts_path,
                &self.metadata,
            );
            for p in parts.iter().filter_map(|p| p.timeseries.as_ref()) {
                w.append_file(p)?;
            }
            w.append_metadata(quarter_sweep_io::SUMMARY_KEY, json.clone());
            w.finish()?;
        }
        // Row groups copied whole, never decoded: the merge costs a file copy.
        let mut w = ParquetConcat::create_at(
            &self.checkpoint.temp_path("merged.results"),
            &self.results_path,
            &self.metadata,
        );
        for p in parts {
            w.append_file(&p.results)?;
        }
        w.append_metadata(quarter_sweep_io::SUMMARY_KEY, json);
        test_pause("merged");
        self.remove_stale()?;
        w.finish()?;
        Ok(())
    }
}

/// Writes the checksum file of the sealed part at `path`. Not fsynced nor renamed into
/// place: a checksum file lost or cut short by a crash fails the check, and its part is
/// simulated again, so it needs neither (62 parts of a 1e6-run sweep would otherwise
/// cost 0.4 s of fsyncs).
fn seal_checksum(path: &Path, checksum: &str) -> Result<(), RunError> {
    use std::io::Write;
    let sum = quarter_sweep_io::checksum_path(path);
    quarter_sweep_io::create_temp(&sum)
        .and_then(|mut f| f.write_all(checksum.as_bytes()))
        .map_err(|source| RunError::Checkpoint {
            op: "writing",
            path: sum,
            source,
        })
}

/// Why the sealed part `p` cannot be trusted, if it cannot: its footers (results and time
/// series) must carry this sweep's spec text and tool version and its own run range, their
/// bytes must match the checksum files sealed with them, its
/// results must hold one row per run with this sweep's schema, and its status counts must
/// add up to its rows.
fn distrust(p: &Part, id: &Identity, schema: &ResultsSchema) -> Option<String> {
    let runs = format!("{}..{}", p.runs.start, p.runs.end);
    let check_kv = |kv: &std::collections::HashMap<String, String>| -> Option<String> {
        if kv.get(quarter_sweep_io::SPEC_KEY) != Some(&id.spec_text) {
            return Some("its footer holds another spec text (copied from another sweep?)".into());
        }
        if kv.get(quarter_sweep_io::VERSION_KEY) != Some(&id.version) {
            return Some("it was written by another version of the tool".into());
        }
        match kv.get(PART_RUNS_KEY) {
            Some(r) if *r == runs => None,
            Some(r) => Some(format!("its footer says runs {r}, its name {runs}")),
            None => Some(format!("its footer has no {PART_RUNS_KEY} entry")),
        }
    };
    // The bytes first: a damaged file is never parsed.
    if let Err(why) = quarter_sweep_io::check_file_checksum(&p.results) {
        return Some(why);
    }
    if let Some(ts) = &p.timeseries {
        if let Err(why) = quarter_sweep_io::check_file_checksum(ts) {
            return Some(format!("its time series: {why}"));
        }
    }
    let f = match quarter_sweep_io::read_footer_summary(&p.results) {
        Ok(f) => f,
        Err(e) => return Some(format!("its footer cannot be read ({e})")),
    };
    if let Some(why) = check_kv(&f.kv) {
        return Some(why);
    }
    let want_rows = p.runs.end - p.runs.start;
    if u64::try_from(f.num_rows).ok() != Some(want_rows) {
        return Some(format!("it holds {} rows for {want_rows} runs", f.num_rows));
    }
    let want = schema.arrow_schema();
    let same_columns = f.schema.fields().len() == want.fields().len()
        && f.schema
            .fields()
            .iter()
            .zip(want.fields())
            .all(|(a, b)| a.name() == b.name() && a.data_type() == b.data_type());
    if !same_columns {
        return Some("its columns are not this sweep's".into());
    }
    let counts: Option<Vec<u64>> =
        f.kv.get(PART_STATUS_KEY)
            .and_then(|v| v.split(' ').map(|x| x.parse().ok()).collect());
    if counts
        .filter(|c| status_count_len(c.len()))
        .map(|c| c.iter().sum::<u64>())
        != Some(want_rows)
    {
        return Some(format!(
            "its {PART_STATUS_KEY} entry does not count its rows"
        ));
    }
    if let Some(ts) = &p.timeseries {
        match quarter_sweep_io::read_footer_summary(ts) {
            Ok(f) => {
                if let Some(why) = check_kv(&f.kv) {
                    return Some(format!("its time series: {why}"));
                }
            }
            Err(e) => return Some(format!("its time series' footer cannot be read ({e})")),
        }
    }
    None
}

/// The sealed parts up to the first one that cannot be trusted ([`distrust`]); that one
/// and the later ones are removed from the checkpoint (they are this tool's files, under
/// this tool's names) and said on stderr, and their runs are simulated again.
pub(super) fn trusted_parts(
    parts: Vec<Part>,
    id: &Identity,
    schema: &ResultsSchema,
) -> Result<Vec<Part>, RunError> {
    let Some(bad) = parts.iter().position(|p| distrust(p, id, schema).is_some()) else {
        return Ok(parts);
    };
    let why = distrust(&parts[bad], id, schema).unwrap_or_default();
    eprintln!(
        "quarter-sweep: the sealed part {} is not trusted: {why}; runs {} to {} are simulated again",
        parts[bad].results.display(),
        parts[bad].runs.start,
        id.runs.end
    );
    for p in &parts[bad..] {
        for path in std::iter::once(&p.results).chain(&p.timeseries) {
            let _ = std::fs::remove_file(quarter_sweep_io::checksum_path(path));
            std::fs::remove_file(path).map_err(|source| RunError::Checkpoint {
                op: "removing",
                path: path.clone(),
                source,
            })?;
        }
    }
    let mut parts = parts;
    parts.truncate(bad);
    Ok(parts)
}

/// Whether a part's footer lists `n` status counts: one per [`LaneStatus`], or the three
/// of a part sealed before `flow_unstable` existed (its count is 0 then).
fn status_count_len(n: usize) -> bool {
    n == LaneStatus::COUNT || n == 3
}

/// The saved status counts of sealed parts.
pub(super) fn part_counts(parts: &[Part]) -> Result<StatusCounts, RunError> {
    let mut counts = StatusCounts::default();
    for p in parts {
        let kv = footer_metadata(&p.results)?;
        let parsed: Option<Vec<u64>> = kv
            .get(PART_STATUS_KEY)
            .map(|v| v.split(' ').map(|x| x.parse().ok()).collect())
            .and_then(|v: Option<Vec<u64>>| v.filter(|v| status_count_len(v.len())));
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
