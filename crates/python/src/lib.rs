//! The native half of the `quarter_sweep` Python package: the engine's spec parser, plan
//! and in-memory run ([`quarter_sweep::run_tables`]) behind PyO3, the tables handed to
//! Python through the Arrow C data interface (pyo3-arrow; no copy). The Python half
//! (`python/quarter_sweep/__init__.py`) turns specs given as paths, text or dicts into
//! calls of these functions and the tables into Polars or pyarrow.
//!
//! # Example (Python)
//!
//! ```text
//! import quarter_sweep as qs
//! df = qs.run("sweeps/smoke.yaml")          # a polars.DataFrame, one row per run
//! ```
//!
//! The engine runs on its own thread with the GIL released; the calling thread wakes
//! every 50 ms to deliver Ctrl-C (`KeyboardInterrupt`: the engine stops after the
//! batches in flight, and its threads end) and to draw the progress callback. A panic in
//! the engine becomes `quarter_sweep.InternalError`, never an abort of the interpreter.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use pyo3_arrow::PyTable;
use quarter_sweep::{
    check_figures, check_report, parse_points_csv, plan_table, run_tables, worker_threads, Plan,
    RunError, Shard, Spec, SpecError, TableOptions, Tables,
};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

/// The exception classes (`quarter_sweep.SpecError` and the others).
mod exc {
    use pyo3::exceptions::{PyRuntimeError, PyValueError};
    pyo3::create_exception!(
        quarter_sweep,
        SpecError,
        PyValueError,
        "A spec that cannot be run: the message names the file, line, column and key; the \
         attributes `path`, `line`, `column` and `key` hold them (None where unknown)."
    );
    pyo3::create_exception!(
        quarter_sweep,
        EngineError,
        PyRuntimeError,
        "The engine could not finish a run (threads, the output, a points table)."
    );
    pyo3::create_exception!(
        quarter_sweep,
        InternalError,
        EngineError,
        "A bug in the engine (a Rust panic), caught at the boundary: please report it."
    );
}
use exc::{EngineError, InternalError};

/// The Python exception of a spec error, with its location as attributes.
fn spec_error(py: Python<'_>, e: &SpecError) -> PyErr {
    let err = exc::SpecError::new_err(quarter_sweep::printable_lines(&e.to_string()));
    let loc = e.loc();
    let value = err.value(py);
    let set = |name: &str, v: Option<Py<PyAny>>| {
        let _ = value.setattr(name, v);
    };
    set(
        "path",
        Some(
            loc.file
                .clone()
                .into_pyobject(py)
                .unwrap()
                .into_any()
                .unbind(),
        ),
    );
    set(
        "line",
        loc.line
            .map(|l| l.into_pyobject(py).unwrap().into_any().unbind()),
    );
    set(
        "column",
        loc.column
            .map(|c| c.into_pyobject(py).unwrap().into_any().unbind()),
    );
    set(
        "key",
        e.key()
            .map(|k| k.into_pyobject(py).unwrap().into_any().unbind()),
    );
    err
}

fn engine_error(e: impl std::fmt::Display) -> PyErr {
    EngineError::new_err(quarter_sweep::printable_lines(&e.to_string()))
}

/// The spec from a file (`is_path`) or from text named `label` in messages.
fn load_spec(py: Python<'_>, source: &str, label: &str, is_path: bool) -> PyResult<Spec> {
    let spec = if is_path {
        Spec::load(std::path::Path::new(source))
    } else {
        Spec::parse(label, source.as_bytes())
    };
    spec.map_err(|e| spec_error(py, &e))
}

fn shard_of(shard: Option<(u64, u64)>) -> PyResult<Option<Shard>> {
    match shard {
        None => Ok(None),
        Some((k, n)) if n >= 1 && (1..=n).contains(&k) => Ok(Some(Shard { k, n })),
        Some((k, n)) => Err(PyValueError::new_err(format!(
            "shard=({k}, {n}): expected (k, n) with 1 <= k <= n, e.g. (2, 8)"
        ))),
    }
}

/// The text of a panic's payload.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".into())
}

/// Runs `plan` on an engine thread while this thread, GIL released, waits; every 50 ms
/// it takes the GIL to call `progress(done, total)` and to check for signals. Ctrl-C
/// (or any exception the signal handlers raise) cancels the run and is re-raised once
/// the engine thread has stopped.
fn run_plan(
    py: Python<'_>,
    plan: Plan,
    mut opts: TableOptions,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<Tables> {
    let total = match opts.shard {
        Some(s) => {
            let r = plan.shard_runs(s.k - 1, s.n);
            r.end - r.start
        }
        None => plan.total_runs(),
    };
    let cancel = Arc::new(AtomicBool::new(false));
    let done = Arc::new(AtomicU64::new(0));
    opts.cancel = Some(cancel.clone());
    opts.progress = Some(done.clone());
    // The engine thread sets the flag and notifies when it ends.
    let ended = Arc::new((Mutex::new(false), Condvar::new()));
    let signal = ended.clone();
    let engine = std::thread::Builder::new()
        .name("quarter-sweep".into())
        .spawn(move || {
            let result = catch_unwind(AssertUnwindSafe(|| run_tables(&plan, &opts)));
            let (flag, cv) = &*signal;
            *flag.lock().unwrap_or_else(|e| e.into_inner()) = true;
            cv.notify_all();
            result
        })
        .map_err(|e| engine_error(format!("starting the engine thread: {e}")))?;
    let mut failure: Option<PyErr> = None;
    loop {
        let finished = py.detach(|| {
            let (flag, cv) = &*ended;
            let guard = flag.lock().unwrap_or_else(|e| e.into_inner());
            let (guard, _) = cv
                .wait_timeout_while(guard, Duration::from_millis(50), |ended| !*ended)
                .unwrap_or_else(|e| e.into_inner());
            *guard
        });
        if let Some(cb) = &progress {
            if let Err(e) = cb.call1((done.load(Ordering::Relaxed), total)) {
                failure = Some(e);
                break;
            }
        }
        if finished {
            break;
        }
        if let Err(e) = py.check_signals() {
            failure = Some(e);
            break;
        }
    }
    if let Some(e) = failure {
        // The batches in flight finish (milliseconds each), then the pool's threads end.
        cancel.store(true, Ordering::SeqCst);
        let _ = py.detach(|| engine.join());
        return Err(e);
    }
    match py.detach(|| engine.join()) {
        Ok(Ok(Ok(tables))) => Ok(tables),
        Ok(Ok(Err(RunError::Cancelled { .. }))) => {
            Err(pyo3::exceptions::PyKeyboardInterrupt::new_err(()))
        }
        Ok(Ok(Err(e))) => Err(engine_error(e)),
        Ok(Err(payload)) | Err(payload) => Err(InternalError::new_err(format!(
            "the engine panicked: {} (a bug: please report it with the spec)",
            panic_text(payload.as_ref())
        ))),
    }
}

fn table(
    batches: Vec<arrow_array::RecordBatch>,
    schema: arrow_schema::SchemaRef,
) -> PyResult<PyTable> {
    PyTable::try_new(batches, schema)
}

/// Runs a spec in memory: `(results, timeseries)`, Arrow tables (the time series `None`
/// unless asked for).
#[pyfunction]
#[pyo3(signature = (source, label, is_path, threads=0, shard=None, progress=None, timeseries=false, batch_size=0))]
#[allow(clippy::too_many_arguments)]
fn run(
    py: Python<'_>,
    source: &str,
    label: &str,
    is_path: bool,
    threads: usize,
    shard: Option<(u64, u64)>,
    progress: Option<Bound<'_, PyAny>>,
    timeseries: bool,
    batch_size: u64,
) -> PyResult<(PyTable, Option<PyTable>)> {
    let spec = load_spec(py, source, label, is_path)?;
    run_spec(py, spec, threads, shard, progress, timeseries, batch_size)
}

fn run_spec(
    py: Python<'_>,
    spec: Spec,
    threads: usize,
    shard: Option<(u64, u64)>,
    progress: Option<Bound<'_, PyAny>>,
    timeseries: bool,
    batch_size: u64,
) -> PyResult<(PyTable, Option<PyTable>)> {
    let opts = TableOptions {
        threads,
        batch_size,
        shard: shard_of(shard)?,
        ..TableOptions::default()
    };
    let tables = run_plan(py, Plan::new(spec), opts, progress)?;
    let series = if timeseries {
        Some(table(tables.timeseries, tables.timeseries_schema)?)
    } else {
        None
    };
    Ok((table(tables.results, tables.schema)?, series))
}

/// The runs of a spec (the results' leading columns), without simulating.
#[pyfunction]
#[pyo3(signature = (source, label, is_path, shard=None))]
fn plan(
    py: Python<'_>,
    source: &str,
    label: &str,
    is_path: bool,
    shard: Option<(u64, u64)>,
) -> PyResult<PyTable> {
    let spec = load_spec(py, source, label, is_path)?;
    let shard = shard_of(shard)?;
    let batch = py
        .detach(|| plan_table(&Plan::new(spec), shard))
        .map_err(engine_error)?;
    let schema = batch.schema();
    table(vec![batch], schema)
}

/// What `sweep check` says of a spec, as a dict (the printed text under `text`).
#[pyfunction]
#[pyo3(signature = (source, label, is_path, threads=0))]
fn check<'py>(
    py: Python<'py>,
    source: &str,
    label: &str,
    is_path: bool,
    threads: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = load_spec(py, source, label, is_path)?;
    let threads = worker_threads(threads, false).map_err(engine_error)?;
    let plan = Plan::new(spec);
    let (text, figures) =
        py.detach(|| (check_report(&plan, threads), check_figures(&plan, threads)));
    let spec = &plan.spec;
    let sim = &spec.simulation;
    let d = PyDict::new(py);
    d.set_item("valid", true)?;
    d.set_item("name", &spec.name)?;
    d.set_item("file", &spec.file)?;
    let s = PyDict::new(py);
    s.set_item("dt_s", sim.dt_s)?;
    s.set_item("duration_s", sim.duration_s)?;
    s.set_item("warmup_s", sim.warmup_s)?;
    s.set_item("n_steps", sim.n_steps)?;
    s.set_item("control", sim.control.name())?;
    s.set_item("seed", sim.seed)?;
    d.set_item("simulation", s)?;
    let runs = PyDict::new(py);
    for (model, row) in &figures.runs {
        let r = PyDict::new(py);
        for (kind, n) in quarter_sweep_model::RoadKind::ALL.iter().zip(row) {
            r.set_item(kind.name(), n)?;
        }
        r.set_item("total", row.iter().sum::<u64>())?;
        runs.set_item(model.name(), r)?;
    }
    d.set_item("runs", runs)?;
    d.set_item("total_runs", figures.total_runs)?;
    d.set_item("road_realisations", figures.road_realisations)?;
    d.set_item("car_steps", figures.car_steps)?;
    d.set_item("swept_columns", &plan.param_columns)?;
    d.set_item("recorded_runs", figures.recorded_runs)?;
    d.set_item("results_bytes", figures.results_bytes)?;
    d.set_item("timeseries_bytes", figures.timeseries_bytes)?;
    d.set_item("peak_disk_bytes", figures.peak_disk_bytes)?;
    d.set_item("peak_memory_bytes", figures.peak_memory_bytes)?;
    d.set_item("threads", threads)?;
    d.set_item("estimated_s", figures.estimated_s)?;
    let notes: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with("warning: ") || l.starts_with("note: "))
        .collect();
    d.set_item("warnings", notes)?;
    d.set_item("text", &text)?;
    Ok(d)
}

/// `sweep evaluate`: the base spec run at the points of a CSV table (a file, or CSV
/// text named `points_label`).
#[pyfunction]
#[pyo3(signature = (points, points_label, points_is_path, source, label, is_path, threads=0, progress=None, batch_size=0))]
#[allow(clippy::too_many_arguments)]
fn evaluate(
    py: Python<'_>,
    points: &str,
    points_label: &str,
    points_is_path: bool,
    source: &str,
    label: &str,
    is_path: bool,
    threads: usize,
    progress: Option<Bound<'_, PyAny>>,
    batch_size: u64,
) -> PyResult<PyTable> {
    let table_of = if points_is_path {
        quarter_sweep::load_points(std::path::Path::new(points))
    } else {
        parse_points_csv(points_label, points.as_bytes())
    };
    let points = table_of.map_err(|e| PyValueError::new_err(e.to_string()))?;
    let spec = load_spec(py, source, label, is_path)?
        .with_points(&points)
        .map_err(|e| spec_error(py, &e))?;
    Ok(run_spec(py, spec, threads, None, progress, false, batch_size)?.0)
}

/// The spec section a car parameter is written in (`vehicle`, `air_spring`, `control`,
/// `tire`), or None for a key that is not a car parameter.
#[pyfunction]
fn section_of(key: &str) -> Option<&'static str> {
    quarter_sweep_model::Param::from_key(key).map(|p| p.def().section.key())
}

/// The model names, in the order of `models: all`.
#[pyfunction]
fn model_names() -> Vec<&'static str> {
    quarter_sweep_model::ModelKind::ALL
        .iter()
        .map(|m| m.name())
        .collect()
}

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // The engine's linear algebra (Lyapunov and Riccati equations of 4 x 4 systems, in
    // `sweep check`'s estimates and the LQR gains) is too small to gain from threads; left
    // at faer's default it starts rayon's global pool, two idle threads that would stay in
    // the user's process for good.
    faer::set_global_parallelism(faer::Par::Seq);
    m.add("__version__", quarter_sweep::TOOL_VERSION)?;
    m.add("SpecError", py.get_type::<exc::SpecError>())?;
    m.add("EngineError", py.get_type::<EngineError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(plan, m)?)?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(section_of, m)?)?;
    m.add_function(wrap_pyfunction!(model_names, m)?)?;
    Ok(())
}
