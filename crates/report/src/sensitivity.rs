//! Sobol' indices of a Saltelli sweep, per group of runs: computed from the results
//! table, printed, written to `DIR.sensitivity.parquet` and read back for the figure.

use crate::data::{Column, Results, Table};
use crate::ReportError;
use arrow_array::builder::{Float64Builder, StringBuilder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use quarter_sweep_design::{complete_blocks, sobol_indices};
use quarter_sweep_io::columns as col;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;

/// The columns of the sensitivity table after the group keys.
pub const SENSITIVITY_COLUMNS: [&str; 7] = [
    "parameter",
    "s1",
    "s1_conf",
    "st",
    "st_conf",
    "metric",
    "base_points",
];

/// Most of a group's base points that may be left out (failed runs) before its indices
/// are not computed at all.
pub const MAX_DROPPED_SHARE: f64 = 0.1;

/// What to compute.
#[derive(Clone, Debug, PartialEq)]
pub struct SensitivityRequest {
    /// The sampled parameters' columns, in design order.
    pub parameters: Vec<String>,
    /// Points of the design, `N (d + 2)`: the runs each group must hold.
    pub points: u64,
    /// Metrics (numeric result columns).
    pub metrics: Vec<String>,
    /// Group keys; `None`: every column that identifies a run apart from the design
    /// (model, road, class, speed, replicate and the other swept columns) that varies.
    pub by: Option<Vec<String>>,
    /// Bootstrap resamples for the 95 % intervals (0: none).
    pub bootstrap: usize,
    /// Seed of the bootstrap resamples.
    pub seed: u64,
}

/// One parameter's indices in one group.
#[derive(Clone, Debug, PartialEq)]
pub struct SensitivityRow {
    /// The group's key values (text), in [`Sensitivity::keys`] order.
    pub group: Vec<String>,
    /// The parameter's column.
    pub parameter: String,
    /// First-order index (NaN when it could not be computed).
    pub s1: f64,
    /// Half-width of its 95 % interval (NaN without bootstrap).
    pub s1_conf: f64,
    /// Total index.
    pub st: f64,
    /// Half-width of its 95 % interval.
    pub st_conf: f64,
    /// The metric.
    pub metric: String,
    /// Base points the estimate used: those whose `d + 2` runs are all ok.
    pub base_points: u64,
}

/// The indices of every group, parameter and metric.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Sensitivity {
    /// Group key columns.
    pub keys: Vec<String>,
    /// Rows: group by group, metric by metric, parameters in design order.
    pub rows: Vec<SensitivityRow>,
    /// Groups whose indices could not be computed, and why.
    pub warnings: Vec<String>,
}

fn no_data(what: String) -> ReportError {
    ReportError::NoData { what }
}

/// The default group keys: those of the identifying columns that vary.
fn default_keys(results: &Results, parameters: &[String]) -> Vec<String> {
    let t = &results.table;
    let mut keys = Vec::new();
    let all: Vec<usize> = (0..t.rows).collect();
    let varies = |name: &str| match t.columns.get(name) {
        Some(Column::Str(_)) => t.distinct_str(name, &all).is_ok_and(|v| v.len() > 1),
        Some(Column::Num(_)) => t.distinct_num(name, &all).is_ok_and(|v| v.len() > 1),
        None => false,
    };
    for k in [col::MODEL, col::ROAD] {
        if t.columns.contains_key(k) {
            keys.push(k.to_string());
        }
    }
    for k in [col::ROAD_CLASS, col::SPEED_MPS, col::REPLICATE] {
        if varies(k) {
            keys.push(k.to_string());
        }
    }
    for a in results.swept_axes() {
        if !parameters.contains(&a) && !keys.contains(&a) {
            keys.push(a);
        }
    }
    keys
}

/// Computes the indices. Every group must hold each `sample_id` of the design exactly
/// once (all `N (d + 2)` runs): a sharded sweep is read whole, and a column that varies
/// inside a group must be one of its keys.
pub fn sensitivity(
    results: &Results,
    req: &SensitivityRequest,
) -> Result<Sensitivity, ReportError> {
    let t = &results.table;
    let d = req.parameters.len();
    let ids = t.num(col::SAMPLE_ID).map_err(|_| {
        no_data(format!(
            "{} has no sample_id column: it is not a designed sweep (run a spec with `design: {{kind: saltelli, ...}}`)",
            results.dir.display()
        ))
    })?;
    for m in &req.metrics {
        t.num(m)?;
    }
    let keys = match &req.by {
        Some(by) => by.clone(),
        None => default_keys(results, &req.parameters),
    };
    for k in &keys {
        if !t.columns.contains_key(k) {
            return Err(ReportError::MissingColumn {
                name: k.clone(),
                kind: "group",
                available: t.names.clone(),
            });
        }
    }
    let mut groups: BTreeMap<Vec<String>, Vec<usize>> = BTreeMap::new();
    let mut order: Vec<Vec<String>> = Vec::new();
    for r in 0..t.rows {
        let key: Vec<String> = keys.iter().map(|k| t.columns[k].text(r)).collect();
        let entry = groups.entry(key.clone()).or_default();
        if entry.is_empty() {
            order.push(key);
        }
        entry.push(r);
    }
    let mut out = Sensitivity {
        keys: keys.clone(),
        ..Default::default()
    };
    for key in order {
        let rows = &groups[&key];
        let name = group_name(&keys, &key);
        if rows.len() as u64 > req.points {
            let other = varying_columns(t, rows, &keys, &req.parameters);
            return Err(no_data(format!(
                "{name}: {} runs, more than the design's {} points: other columns vary inside the group; give them to --by (they vary: {})",
                rows.len(),
                req.points,
                if other.is_empty() { "none found".to_string() } else { other.join(", ") }
            )));
        }
        if (rows.len() as u64) < req.points {
            return Err(no_data(format!(
                "{name}: {} of the design's {} points (sample_id 0..{}) are in {}: the indices need them all (a sharded sweep is read with every shard in DIR)",
                rows.len(),
                req.points,
                req.points,
                results.dir.display()
            )));
        }
        // The runs in sample_id order, each id once.
        let mut by_id: Vec<Option<usize>> = vec![None; rows.len()];
        for &r in rows {
            let id = ids[r].ok_or_else(|| no_data(format!("{name}: a run without a sample_id")))?
                as usize;
            if id >= rows.len() || by_id[id].is_some() {
                let other = varying_columns(t, rows, &keys, &req.parameters);
                return Err(no_data(format!(
                    "{name}: sample_id {id} appears more than once (or the group's ids do not run 0..{}): other columns vary inside the group; give them to --by (they vary: {})",
                    rows.len(),
                    if other.is_empty() { "none found".to_string() } else { other.join(", ") }
                )));
            }
            by_id[id] = Some(r);
        }
        let ordered: Vec<usize> = by_id
            .into_iter()
            .map(|r| r.expect("each id once"))
            .collect();
        for metric in &req.metrics {
            let v = t.num(metric)?;
            let y: Vec<f64> = ordered.iter().map(|&r| v[r].unwrap_or(f64::NAN)).collect();
            let nan = |_: ()| vec![f64::NAN; d];
            let base = y.len() / (d + 2);
            let (y, dropped) = complete_blocks(&y, d);
            if dropped > 0 {
                out.warnings.push(format!(
                    "{name}, {metric}: {dropped} of {base} base points left out (a run of their block is not ok); the indices describe the region where the runs succeed"
                ));
            }
            let estimate = if dropped as f64 > MAX_DROPPED_SHARE * base as f64 {
                Err(format!(
                    "more than {:.0} % of the base points have a failed run: indices not computed",
                    100.0 * MAX_DROPPED_SHARE
                ))
            } else {
                sobol_indices(&y, d, req.bootstrap, req.seed).map_err(|e| e.to_string())
            };
            let (s1, s1c, st, stc) = match estimate {
                Ok(ix) => {
                    let conf = |c: Vec<f64>| if c.is_empty() { nan(()) } else { c };
                    (ix.s1, conf(ix.s1_conf), ix.st, conf(ix.st_conf))
                }
                Err(e) => {
                    out.warnings.push(format!("{name}, {metric}: {e}"));
                    (nan(()), nan(()), nan(()), nan(()))
                }
            };
            for j in 0..d {
                // A parameter the group's model does not have (null column) is left out.
                let applies = t
                    .num(&req.parameters[j])
                    .is_ok_and(|v| rows.iter().any(|&r| v[r].is_some()));
                if !applies {
                    continue;
                }
                out.rows.push(SensitivityRow {
                    group: key.clone(),
                    parameter: req.parameters[j].clone(),
                    s1: s1[j],
                    s1_conf: s1c[j],
                    st: st[j],
                    st_conf: stc[j],
                    metric: metric.clone(),
                    base_points: (base - dropped) as u64,
                });
            }
        }
    }
    Ok(out)
}

fn group_name(keys: &[String], values: &[String]) -> String {
    if keys.is_empty() {
        return "all runs".into();
    }
    keys.iter()
        .zip(values)
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Columns other than the keys, the parameters and the metrics that take several values
/// among `rows`.
fn varying_columns(t: &Table, rows: &[usize], keys: &[String], params: &[String]) -> Vec<String> {
    let skip = [col::RUN_ID, col::SAMPLE_ID, col::STATUS];
    let stop = t
        .names
        .iter()
        .position(|n| n == col::STATUS)
        .unwrap_or(t.names.len());
    t.names[..stop]
        .iter()
        .filter(|n| !skip.contains(&n.as_str()) && !keys.contains(n) && !params.contains(n))
        .filter(|n| match &t.columns[*n] {
            Column::Str(_) => t.distinct_str(n, rows).is_ok_and(|v| v.len() > 1),
            Column::Num(_) => t.distinct_num(n, rows).is_ok_and(|v| v.len() > 1),
        })
        .cloned()
        .collect()
}

impl Sensitivity {
    /// The table as text, one line per group, metric and parameter.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let mut last: Option<(&[String], &str)> = None;
        for r in &self.rows {
            if last != Some((&r.group, &r.metric)) {
                let _ = writeln!(
                    s,
                    "\n{} -- {} ({} base points):",
                    group_name(&self.keys, &r.group),
                    r.metric,
                    r.base_points
                );
                let _ = writeln!(
                    s,
                    "  {:<26} {:>8} {:>9} {:>8} {:>9}",
                    "parameter", "S1", "+-95%", "ST", "+-95%"
                );
                last = Some((&r.group, &r.metric));
            }
            let f = |v: f64| {
                if v.is_finite() {
                    format!("{v:.4}")
                } else {
                    "-".into()
                }
            };
            let _ = writeln!(
                s,
                "  {:<26} {:>8} {:>9} {:>8} {:>9}",
                r.parameter,
                f(r.s1),
                f(r.s1_conf),
                f(r.st),
                f(r.st_conf)
            );
        }
        for w in &self.warnings {
            let _ = writeln!(s, "warning: {w}");
        }
        s
    }

    /// The table as one Arrow batch: the group keys (text), then
    /// [`SENSITIVITY_COLUMNS`]; NaN (not computed) is null.
    pub fn record_batch(&self) -> Result<RecordBatch, arrow_schema::ArrowError> {
        let mut fields: Vec<Field> = self
            .keys
            .iter()
            .map(|k| Field::new(k, DataType::Utf8, true))
            .collect();
        fields.push(Field::new("parameter", DataType::Utf8, false));
        for c in ["s1", "s1_conf", "st", "st_conf"] {
            fields.push(Field::new(c, DataType::Float64, true));
        }
        fields.push(Field::new("metric", DataType::Utf8, false));
        fields.push(Field::new("base_points", DataType::UInt64, false));
        let mut keys: Vec<StringBuilder> = self.keys.iter().map(|_| StringBuilder::new()).collect();
        let mut parameter = StringBuilder::new();
        let mut nums: Vec<Float64Builder> = (0..4).map(|_| Float64Builder::new()).collect();
        let mut metric = StringBuilder::new();
        let mut base_points = arrow_array::builder::UInt64Builder::new();
        for r in &self.rows {
            for (b, v) in keys.iter_mut().zip(&r.group) {
                b.append_value(v);
            }
            parameter.append_value(&r.parameter);
            for (b, v) in nums.iter_mut().zip([r.s1, r.s1_conf, r.st, r.st_conf]) {
                b.append_option(v.is_finite().then_some(v));
            }
            metric.append_value(&r.metric);
            base_points.append_value(r.base_points);
        }
        let mut columns: Vec<ArrayRef> = keys
            .iter_mut()
            .map(|b| Arc::new(b.finish()) as ArrayRef)
            .collect();
        columns.push(Arc::new(parameter.finish()));
        columns.extend(nums.iter_mut().map(|b| Arc::new(b.finish()) as ArrayRef));
        columns.push(Arc::new(metric.finish()));
        columns.push(Arc::new(base_points.finish()));
        RecordBatch::try_new(Arc::new(Schema::new(fields)), columns)
    }

    /// Writes the table to `path` atomically.
    pub fn write(&self, path: &Path) -> Result<(), ReportError> {
        let batch = self.record_batch().map_err(|e| ReportError::Draw {
            file: path.to_path_buf(),
            why: e.to_string(),
        })?;
        let pq = |source| ReportError::Parquet {
            file: path.to_path_buf(),
            source,
        };
        let mut bytes = Vec::new();
        let mut w = ArrowWriter::try_new(&mut bytes, batch.schema(), None).map_err(pq)?;
        w.write(&batch).map_err(pq)?;
        w.close().map_err(pq)?;
        quarter_sweep_io::write_atomic(path, &bytes)?;
        Ok(())
    }

    /// Reads a table [`Sensitivity::write`] wrote.
    pub fn read(path: &Path) -> Result<Self, ReportError> {
        let (t, _) = crate::data::read_table(path)?;
        let stop = t
            .names
            .iter()
            .position(|n| n == "parameter")
            .ok_or_else(|| {
                no_data(format!(
                    "{}: not a sensitivity table (no `parameter` column)",
                    path.display()
                ))
            })?;
        let keys: Vec<String> = t.names[..stop].to_vec();
        let (s1, s1c, st, stc) = (
            t.num("s1")?,
            t.num("s1_conf")?,
            t.num("st")?,
            t.num("st_conf")?,
        );
        let (param, metric) = (t.str("parameter")?, t.str("metric")?);
        let base = t.num("base_points")?;
        let rows = (0..t.rows)
            .map(|r| SensitivityRow {
                group: keys.iter().map(|k| t.columns[k].text(r)).collect(),
                parameter: param[r].clone().unwrap_or_default(),
                s1: s1[r].unwrap_or(f64::NAN),
                s1_conf: s1c[r].unwrap_or(f64::NAN),
                st: st[r].unwrap_or(f64::NAN),
                st_conf: stc[r].unwrap_or(f64::NAN),
                metric: metric[r].clone().unwrap_or_default(),
                base_points: base[r].unwrap_or(0.0) as u64,
            })
            .collect();
        Ok(Sensitivity {
            keys,
            rows,
            warnings: Vec::new(),
        })
    }
}
