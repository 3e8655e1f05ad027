//! Points from an outside sampler for `sweep evaluate`: a CSV or Parquet table whose
//! columns are car parameters (named by their spec key, `p0_pa` or `air_spring.p0_pa`)
//! and whose rows are the points, run in input order.

use arrow_array::cast::AsArray;
use arrow_array::types::{Float32Type, Float64Type, Int32Type, Int64Type, UInt32Type, UInt64Type};
use arrow_array::Array;
use arrow_schema::DataType;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use quarter_sweep_model::{Param, Section};
use std::path::Path;

/// Most points a table may hold (the sweep's run cap).
pub const MAX_POINTS: usize = crate::spec::MAX_RUNS as usize;

/// A table of points.
#[derive(Clone, Debug, PartialEq)]
pub struct Points {
    /// The file, as given.
    pub file: String,
    /// The parameter of each column, in file order.
    pub params: Vec<Param>,
    /// The values, row by row (`params.len()` per row).
    pub values: Vec<f64>,
    /// The file's CRC-32, recorded with the spec so that other points are another sweep.
    pub checksum: String,
}

impl Points {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.values.len() / self.params.len().max(1)
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

/// Why a points table was refused.
#[derive(Debug, thiserror::Error)]
pub enum PointsError {
    /// The file could not be read.
    #[error("{file}: cannot read the points: {source}")]
    Read {
        /// The file.
        file: String,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// Not a CSV or Parquet table, or a malformed one.
    #[error("{file}: {why}")]
    Format {
        /// The file.
        file: String,
        /// What is wrong.
        why: String,
    },
    /// A column that is not a numeric car parameter.
    #[error("{file}: column {column:?} is not a car parameter; columns are spec keys ({known})")]
    UnknownColumn {
        /// The file.
        file: String,
        /// The column.
        column: String,
        /// The keys there are.
        known: String,
    },
    /// One parameter in two columns.
    #[error("{file}: columns {first:?} and {second:?} are the same parameter: give it once")]
    Duplicate {
        /// The file.
        file: String,
        /// The first column.
        first: String,
        /// The second.
        second: String,
    },
    /// A value that is missing, not a number or out of range.
    #[error("{file}: {at}, column {column}: {problem}")]
    Value {
        /// The file.
        file: String,
        /// `row R` (1-based, data rows), with the CSV line.
        at: String,
        /// The column.
        column: String,
        /// What is wrong, with the allowed range.
        problem: String,
    },
    /// A header and no rows.
    #[error("{file}: the table has no points (no data rows)")]
    Empty {
        /// The file.
        file: String,
    },
    /// More rows than a sweep may run.
    #[error("{file}: {rows} points, more than the {max} a sweep may run")]
    TooMany {
        /// The file.
        file: String,
        /// Rows.
        rows: usize,
        /// The cap.
        max: usize,
    },
}

fn known_keys() -> String {
    Param::ALL
        .iter()
        .filter(|p| p.def().words.is_empty())
        .map(|p| p.key())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The parameter a column names: `key` or `section.key`.
fn column_param(file: &str, name: &str) -> Result<Param, PointsError> {
    let unknown = || PointsError::UnknownColumn {
        file: file.into(),
        column: name.into(),
        known: known_keys(),
    };
    let (section, key) = match name.trim().split_once('.') {
        Some((s, k)) => (Some(s), k),
        None => (None, name.trim()),
    };
    let p = Param::from_key(key).ok_or_else(unknown)?;
    if !p.def().words.is_empty()
        || section.is_some_and(|s| Section::from_key(s) != Some(p.def().section))
    {
        return Err(unknown());
    }
    Ok(p)
}

/// Reads a points table: `.csv` (a header of spec keys, one point per line) or
/// `.parquet` (numeric columns named by spec key). Every value must be a finite number in
/// its parameter's range.
pub fn load_points(path: &Path) -> Result<Points, PointsError> {
    let file = path.display().to_string();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let (names, rows) = match ext.as_deref() {
        Some("csv") => {
            let bytes = std::fs::read(path).map_err(|source| PointsError::Read {
                file: file.clone(),
                source,
            })?;
            read_csv(&file, &bytes)?
        }
        Some("parquet") => read_parquet(&file, path)?,
        _ => {
            return Err(PointsError::Format {
                file,
                why: "a points table is a .csv or a .parquet file".into(),
            })
        }
    };
    let checksum = quarter_sweep_io::file_checksum(path).unwrap_or_default();
    points_of(file, names, rows, ext.as_deref() == Some("csv"), checksum)
}

/// Reads a points table held in memory as CSV text (a header of spec keys, one point per
/// line), named `label` in messages: what [`load_points`] does with a `.csv` file.
pub fn parse_points_csv(label: &str, bytes: &[u8]) -> Result<Points, PointsError> {
    let (names, rows) = read_csv(label, bytes)?;
    let mut w = quarter_sweep_io::Crc32Writer::new(std::io::sink());
    // Writing into a sink cannot fail.
    let _ = std::io::Write::write_all(&mut w, bytes);
    points_of(label.to_string(), names, rows, true, w.checksum())
}

/// The points of a table's column names and cells (row-major), each checked.
fn points_of(
    file: String,
    names: Vec<String>,
    rows: Vec<Cell>,
    csv: bool,
    checksum: String,
) -> Result<Points, PointsError> {
    let mut params: Vec<Param> = Vec::with_capacity(names.len());
    for name in &names {
        let p = column_param(&file, name)?;
        if let Some(j) = params.iter().position(|q| *q == p) {
            return Err(PointsError::Duplicate {
                file,
                first: names[j].clone(),
                second: name.clone(),
            });
        }
        params.push(p);
    }
    if params.is_empty() {
        return Err(PointsError::Format {
            file,
            why: "the table has no columns".into(),
        });
    }
    let d = params.len();
    let n = rows.len() / d;
    if n == 0 {
        return Err(PointsError::Empty { file });
    }
    if n > MAX_POINTS {
        return Err(PointsError::TooMany {
            file,
            rows: n,
            max: MAX_POINTS,
        });
    }
    let mut values = Vec::with_capacity(rows.len());
    for (k, cell) in rows.into_iter().enumerate() {
        let (row, j) = (k / d, k % d);
        let at = || {
            if csv {
                format!("row {} (line {})", row + 1, row + 2)
            } else {
                format!("row {}", row + 1)
            }
        };
        let def = params[j].def();
        let bad = |problem: String| PointsError::Value {
            file: file.clone(),
            at: at(),
            column: names[j].clone(),
            problem,
        };
        let v = match cell {
            Cell::Missing => {
                return Err(bad("missing value: every point needs every column".into()))
            }
            Cell::Text(t) => return Err(bad(format!("{t:?} is not a number"))),
            Cell::Num(v) => v,
        };
        if !def.range.contains(v) {
            let why = if def.reason.is_empty() {
                String::new()
            } else {
                format!(" ({})", def.reason)
            };
            return Err(bad(format!(
                "{v} is out of range: {}{why}",
                def.range.describe()
            )));
        }
        values.push(v);
    }
    Ok(Points {
        file,
        params,
        values,
        checksum,
    })
}

enum Cell {
    Num(f64),
    Missing,
    Text(String),
}

fn read_csv(file: &str, bytes: &[u8]) -> Result<(Vec<String>, Vec<Cell>), PointsError> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let fmt = |e: csv::Error| PointsError::Format {
        file: file.into(),
        why: format!("not a CSV table: {e}"),
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(bytes);
    let names: Vec<String> = reader
        .headers()
        .map_err(fmt)?
        .iter()
        .map(String::from)
        .collect();
    let mut cells = Vec::new();
    for record in reader.records() {
        let record = record.map_err(fmt)?;
        for field in record.iter() {
            cells.push(if field.is_empty() {
                Cell::Missing
            } else {
                match field.parse::<f64>() {
                    Ok(v) if v.is_finite() => Cell::Num(v),
                    _ => Cell::Text(field.to_string()),
                }
            });
        }
        if cells.len() / names.len().max(1) > MAX_POINTS {
            break;
        }
    }
    Ok((names, cells))
}

fn read_parquet(file: &str, path: &Path) -> Result<(Vec<String>, Vec<Cell>), PointsError> {
    let fmt = |why: String| PointsError::Format {
        file: file.into(),
        why,
    };
    let handle = std::fs::File::open(path).map_err(|source| PointsError::Read {
        file: file.into(),
        source,
    })?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(handle)
        .map_err(|e| fmt(format!("not a Parquet table: {e}")))?;
    let schema = builder.schema().clone();
    let names: Vec<String> = schema.fields().iter().map(|f| f.name().clone()).collect();
    for f in schema.fields() {
        column_param(file, f.name())?;
        let numeric = matches!(
            f.data_type(),
            DataType::Float64
                | DataType::Float32
                | DataType::Int64
                | DataType::Int32
                | DataType::UInt64
                | DataType::UInt32
        );
        if !numeric {
            return Err(fmt(format!(
                "column {:?} is {}, not a number",
                f.name(),
                f.data_type()
            )));
        }
    }
    let reader = builder.build().map_err(|e| fmt(format!("reading: {e}")))?;
    let mut cells = Vec::new();
    for batch in reader {
        let batch = batch.map_err(|e| fmt(format!("reading: {e}")))?;
        let columns: Vec<Vec<Option<f64>>> =
            batch.columns().iter().map(|c| floats(c.as_ref())).collect();
        for r in 0..batch.num_rows() {
            for c in &columns {
                cells.push(match c[r] {
                    Some(v) if v.is_finite() => Cell::Num(v),
                    Some(v) => Cell::Text(v.to_string()),
                    None => Cell::Missing,
                });
            }
        }
        if cells.len() / names.len().max(1) > MAX_POINTS {
            break;
        }
    }
    Ok((names, cells))
}

/// A numeric column as f64 (integers converted exactly up to 2^53).
fn floats(c: &dyn Array) -> Vec<Option<f64>> {
    match c.data_type() {
        DataType::Float64 => c.as_primitive::<Float64Type>().iter().collect(),
        DataType::Float32 => c
            .as_primitive::<Float32Type>()
            .iter()
            .map(|v| v.map(f64::from))
            .collect(),
        DataType::Int64 => c
            .as_primitive::<Int64Type>()
            .iter()
            .map(|v| v.map(|x| x as f64))
            .collect(),
        DataType::Int32 => c
            .as_primitive::<Int32Type>()
            .iter()
            .map(|v| v.map(f64::from))
            .collect(),
        DataType::UInt64 => c
            .as_primitive::<UInt64Type>()
            .iter()
            .map(|v| v.map(|x| x as f64))
            .collect(),
        DataType::UInt32 => c
            .as_primitive::<UInt32Type>()
            .iter()
            .map(|v| v.map(f64::from))
            .collect(),
        _ => vec![None; c.len()],
    }
}
