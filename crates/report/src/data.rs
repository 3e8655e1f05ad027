//! A results directory read into memory: every `results*.parquet` as one table, plus the
//! optional time series (`DIR.timeseries/*.parquet`) and the spec from the footer.

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int32Type, UInt32Type, UInt64Type};
use arrow_array::{Array, ArrayRef, RecordBatch};
use arrow_schema::DataType;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use quarter_sweep_io::columns as col;
use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};

use crate::ReportError;

/// One column: numbers (integers become f64) or strings; `None` is null.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    /// A numeric column.
    Num(Vec<Option<f64>>),
    /// A string column.
    Str(Vec<Option<String>>),
}

impl Column {
    fn len(&self) -> usize {
        match self {
            Column::Num(v) => v.len(),
            Column::Str(v) => v.len(),
        }
    }

    /// The value at `row` as text (empty for null).
    pub fn text(&self, row: usize) -> String {
        match self {
            Column::Num(v) => v[row].map(|x| format!("{x}")).unwrap_or_default(),
            Column::Str(v) => v[row].clone().unwrap_or_default(),
        }
    }
}

/// A table of equally long named columns, in file order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// Column names, in order.
    pub names: Vec<String>,
    /// The columns by name.
    pub columns: BTreeMap<String, Column>,
    /// Rows.
    pub rows: usize,
}

impl Table {
    /// The numeric column `name`, or an error listing the numeric columns there are.
    pub fn num(&self, name: &str) -> Result<&[Option<f64>], ReportError> {
        match self.columns.get(name) {
            Some(Column::Num(v)) => Ok(v),
            _ => Err(ReportError::MissingColumn {
                name: name.to_string(),
                kind: "numeric",
                available: self.names_of(|c| matches!(c, Column::Num(_))),
            }),
        }
    }

    /// The string column `name`, or an error listing the string columns there are.
    pub fn str(&self, name: &str) -> Result<&[Option<String>], ReportError> {
        match self.columns.get(name) {
            Some(Column::Str(v)) => Ok(v),
            _ => Err(ReportError::MissingColumn {
                name: name.to_string(),
                kind: "string",
                available: self.names_of(|c| matches!(c, Column::Str(_))),
            }),
        }
    }

    fn names_of(&self, f: impl Fn(&Column) -> bool) -> Vec<String> {
        self.names
            .iter()
            .filter(|n| f(&self.columns[n.as_str()]))
            .cloned()
            .collect()
    }

    /// Appends a record batch; its columns must match the table's (names and kinds).
    fn push(&mut self, batch: &RecordBatch, file: &Path) -> Result<(), ReportError> {
        let schema = batch.schema();
        if self.rows == 0 && self.names.is_empty() {
            self.names = schema.fields().iter().map(|f| f.name().clone()).collect();
        }
        for (field, array) in schema.fields().iter().zip(batch.columns()) {
            let col = convert(array).ok_or_else(|| ReportError::Unsupported {
                file: file.to_path_buf(),
                column: field.name().clone(),
                data_type: format!("{}", field.data_type()),
            })?;
            let entry = self
                .columns
                .entry(field.name().clone())
                .or_insert_with(|| match col {
                    Column::Num(_) => Column::Num(Vec::new()),
                    Column::Str(_) => Column::Str(Vec::new()),
                });
            match (entry, col) {
                (Column::Num(a), Column::Num(b)) => a.extend(b),
                (Column::Str(a), Column::Str(b)) => a.extend(b),
                _ => {
                    return Err(ReportError::Inconsistent {
                        file: file.to_path_buf(),
                        column: field.name().clone(),
                    })
                }
            }
        }
        self.rows += batch.num_rows();
        if let Some((name, _)) = self.columns.iter().find(|(_, c)| c.len() != self.rows) {
            return Err(ReportError::Inconsistent {
                file: file.to_path_buf(),
                column: name.clone(),
            });
        }
        Ok(())
    }

    /// Appends the rows of `other` (read from `file`), whose columns must be the same.
    fn append(&mut self, other: Table, file: &Path) -> Result<(), ReportError> {
        if self.names.is_empty() {
            *self = other;
            return Ok(());
        }
        if other.names != self.names {
            return Err(ReportError::Inconsistent {
                file: file.to_path_buf(),
                column: "(schema differs from the first file)".into(),
            });
        }
        for (name, col) in other.columns {
            match (self.columns.get_mut(&name), col) {
                (Some(Column::Num(a)), Column::Num(b)) => a.extend(b),
                (Some(Column::Str(a)), Column::Str(b)) => a.extend(b),
                _ => {
                    return Err(ReportError::Inconsistent {
                        file: file.to_path_buf(),
                        column: name,
                    })
                }
            }
        }
        self.rows += other.rows;
        Ok(())
    }

    /// Indices of the rows where every `(column, value)` filter holds: a numeric column
    /// matches within 1e-9 relative, a string column exactly.
    pub fn select(&self, filters: &[(String, String)]) -> Result<Vec<usize>, ReportError> {
        let mut keep: Vec<usize> = (0..self.rows).collect();
        for (name, value) in filters {
            let col = self
                .columns
                .get(name)
                .ok_or_else(|| ReportError::MissingColumn {
                    name: name.clone(),
                    kind: "filter",
                    available: self.names.clone(),
                })?;
            match col {
                Column::Num(v) => {
                    let want: f64 = value.parse().map_err(|_| ReportError::BadFilter {
                        filter: format!("{name}={value}"),
                        why: "the column is numeric".into(),
                    })?;
                    keep.retain(|&r| {
                        v[r].is_some_and(|x| (x - want).abs() <= 1e-9 * want.abs().max(1e-300))
                    });
                }
                Column::Str(v) => keep.retain(|&r| v[r].as_deref() == Some(value.as_str())),
            }
        }
        Ok(keep)
    }

    /// Distinct values of a numeric column over `rows`, sorted.
    pub fn distinct_num(&self, name: &str, rows: &[usize]) -> Result<Vec<f64>, ReportError> {
        let v = self.num(name)?;
        let mut out: Vec<f64> = rows.iter().filter_map(|&r| v[r]).collect();
        out.sort_by(f64::total_cmp);
        out.dedup();
        Ok(out)
    }

    /// Distinct values of a string column over `rows`, in first-seen order.
    pub fn distinct_str(&self, name: &str, rows: &[usize]) -> Result<Vec<String>, ReportError> {
        let v = self.str(name)?;
        let mut out: Vec<String> = Vec::new();
        for &r in rows {
            if let Some(s) = &v[r] {
                if !out.contains(s) {
                    out.push(s.clone());
                }
            }
        }
        Ok(out)
    }
}

fn convert(a: &ArrayRef) -> Option<Column> {
    let num = |it: Vec<Option<f64>>| Some(Column::Num(it));
    match a.data_type() {
        DataType::Float64 => num(a.as_primitive::<Float64Type>().iter().collect()),
        DataType::UInt64 => num(a
            .as_primitive::<UInt64Type>()
            .iter()
            .map(|v| v.map(|x| x as f64))
            .collect()),
        DataType::UInt32 => num(a
            .as_primitive::<UInt32Type>()
            .iter()
            .map(|v| v.map(f64::from))
            .collect()),
        DataType::Boolean => num(a
            .as_boolean()
            .iter()
            .map(|v| v.map(|b| if b { 1.0 } else { 0.0 }))
            .collect()),
        DataType::Utf8 => Some(Column::Str(
            a.as_string::<i32>()
                .iter()
                .map(|v| v.map(str::to_string))
                .collect(),
        )),
        DataType::Dictionary(k, v) if **k == DataType::Int32 && **v == DataType::Utf8 => {
            let d = a.as_dictionary::<Int32Type>();
            let values = d.values().as_string::<i32>();
            Some(Column::Str(
                (0..d.len())
                    .map(|i| d.key(i).map(|k| values.value(k).to_string()))
                    .collect(),
            ))
        }
        _ => None,
    }
}

/// A results directory in memory.
#[derive(Clone, Debug)]
pub struct Results {
    /// The directory.
    pub dir: PathBuf,
    /// All `results*.parquet` files as one table.
    pub table: Table,
    /// Every `DIR.timeseries/*.parquet` (one file, or one per shard), if the sweep recorded
    /// any.
    pub timeseries: Option<Table>,
    /// The spec text from the footer (`quarter_sweep.spec`).
    pub spec: Option<String>,
    /// The footer's `quarter_sweep.version`.
    pub version: Option<String>,
}

pub(crate) fn read_table(path: &Path) -> Result<(Table, Vec<(String, String)>), ReportError> {
    let pq = |source| ReportError::Parquet {
        file: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(pq)?;
    let meta: Vec<(String, String)> = quarter_sweep_io::read_footer(path)
        .map_err(|e| ReportError::Footer(e.to_string()))?
        .into_iter()
        .collect();
    let mut table = Table::default();
    for batch in builder.build().map_err(pq)? {
        let batch = batch.map_err(|e| pq(e.into()))?;
        table.push(&batch, path)?;
    }
    if table.names.is_empty() {
        // No batches: keep the schema's names for error messages.
        let file = File::open(path).map_err(|source| ReportError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let b = ParquetRecordBatchReaderBuilder::try_new(file).map_err(pq)?;
        table.names = b
            .schema()
            .fields()
            .iter()
            .map(|f| f.name().clone())
            .collect();
    }
    Ok((table, meta))
}

/// The `prefix*.parquet` files of `dir`, sorted by name.
fn parquet_files(dir: &Path, prefix: &str) -> Result<Vec<PathBuf>, ReportError> {
    let entries = std::fs::read_dir(dir).map_err(|source| ReportError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with(prefix) && n.ends_with(".parquet"))
        })
        .collect();
    files.sort();
    Ok(files)
}

impl Results {
    /// Reads `dir`: every `results*.parquet` (sorted by name, e.g. shards) as one table,
    /// and every `DIR.timeseries/*.parquet` (one file, or the shards') as another.
    pub fn load(dir: &Path) -> Result<Self, ReportError> {
        let files = parquet_files(dir, "results")?;
        if files.is_empty() {
            return Err(ReportError::NoResults {
                dir: dir.to_path_buf(),
            });
        }
        let mut table = Table::default();
        let (mut spec, mut version) = (None, None);
        for f in &files {
            let (t, meta) = read_table(f)?;
            for (k, v) in meta {
                match k.as_str() {
                    k if k == quarter_sweep_io::SPEC_KEY => spec = Some(v),
                    k if k == quarter_sweep_io::VERSION_KEY => version = Some(v),
                    _ => {}
                }
            }
            table.append(t, f)?;
        }
        let mut timeseries: Option<Table> = None;
        let ts_dir = quarter_sweep_io::Layout::new(dir, None).timeseries_dir();
        let ts_files = if ts_dir.is_dir() {
            parquet_files(&ts_dir, "")?
        } else {
            Vec::new()
        };
        for f in &ts_files {
            let (t, _) = read_table(f)?;
            timeseries.get_or_insert_with(Table::default).append(t, f)?;
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            table,
            timeseries,
            spec,
            version,
        })
    }

    /// The columns between `replicate` and `status`: the swept parameters' place in the
    /// results schema (with `sample_id` first in a designed sweep).
    fn parameter_columns(&self) -> &[String] {
        let names = &self.table.names;
        let start = names
            .iter()
            .position(|n| n == col::REPLICATE)
            .map_or(0, |i| i + 1);
        let end = names
            .iter()
            .position(|n| n == col::STATUS)
            .unwrap_or(names.len());
        &names[start..end]
    }

    /// The swept parameters written as words (`contact`): the string columns between
    /// `replicate` and `status` that take more than one value.
    pub fn swept_word_axes(&self) -> Vec<String> {
        let t = &self.table;
        let all: Vec<usize> = (0..t.rows).collect();
        self.parameter_columns()
            .iter()
            .filter(|n| matches!(t.columns.get(*n), Some(Column::Str(_))))
            .filter(|n| t.distinct_str(n, &all).is_ok_and(|v| v.len() > 1))
            .cloned()
            .collect()
    }

    /// The results columns that hold swept parameters: the numeric columns between
    /// `replicate` and `status`, and `speed_mps`, that take more than one value among the
    /// runs of one road kind (so that the road keys of a study of several roads, say the
    /// step's and the sine's `amplitude_m`, do not count).
    pub fn swept_axes(&self) -> Vec<String> {
        let t = &self.table;
        let roads = t.str(col::ROAD).ok();
        let mut by_road: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        for r in 0..t.rows {
            let key = roads.and_then(|v| v[r].clone()).unwrap_or_default();
            by_road.entry(key).or_default().push(r);
        }
        let mut axes: Vec<String> = Vec::new();
        let candidates = std::iter::once(col::SPEED_MPS).chain(
            self.parameter_columns()
                .iter()
                .map(String::as_str)
                .filter(|n| *n != col::SAMPLE_ID),
        );
        for name in candidates {
            let swept = by_road
                .values()
                .any(|rows| t.distinct_num(name, rows).is_ok_and(|v| v.len() > 1));
            if swept && !axes.iter().any(|a| a == name) {
                axes.push(name.to_string());
            }
        }
        axes
    }
}
