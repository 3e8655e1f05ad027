//! Parquet output: the results table (one row per run) and the long-format time series,
//! written in row groups as the sweep goes and published atomically.
//!
//! Results columns (docs/design.md section 3): `run_id` (u64), `model`, `spring`, `damper`,
//! `road`, `road_class` (dictionary-encoded strings), `speed_mps`, `replicate`, one f64
//! column per swept parameter under its spec key, `status`, then the metrics (f64, null
//! when the run's status is not `ok` or the metric does not apply), the ISO 2631-1
//! columns `rms_acc_wk_m_s2`, `vdv_m_s1_75` and `comfort_class` (a string), and the
//! road-holding columns `dlc`, `min_contact_force_n`, `airborne_fraction` (f64) and
//! `lift_offs` (u32). A swept parameter written as a word (`contact`) is a string column
//! of its words, from the registry.
//!
//! A file is written to a temporary path outside the dataset directory, fsynced and then
//! renamed into place, so a reader never sees a partial file.

use arrow_array::builder::{
    BooleanBuilder, Float64Builder, Int32Builder, UInt32Builder, UInt64Builder,
};
use arrow_array::types::Int32Type;
use arrow_array::{ArrayRef, DictionaryArray, RecordBatch, StringArray};
use arrow_schema::{ArrowError, DataType, Field, Schema, SchemaRef};
use quarter_sweep_io::columns as col;
use quarter_sweep_model::{
    DamperKind, LaneStatus, ModelKind, Param, ParamDef, RoadClass, RoadKind, Sample, SpringKind,
};
use std::path::PathBuf;
use std::sync::{Arc, OnceLock};

use crate::Metrics;

mod parquet_files;

pub use parquet_files::{
    file_properties, footer_metadata, temp_path_for, writer_properties, AtomicParquetWriter,
    ParquetConcat,
};

/// Rows per Parquet row group: bounds the writer's memory.
pub const ROW_GROUP_ROWS: usize = 65_536;

/// Errors while writing output.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file-system operation failed.
    #[error("{op} {path}: {source}")]
    Io {
        /// What was attempted.
        op: &'static str,
        /// The path.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The Parquet writer failed.
    #[error("writing Parquet {path}: {source}")]
    Parquet {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: parquet::errors::ParquetError,
    },
    /// Reading a Parquet file failed.
    #[error("reading Parquet {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: parquet::errors::ParquetError,
    },
    /// A footer could not be read.
    #[error(transparent)]
    Footer(quarter_sweep_io::IoError),
    /// Publishing a finished file failed.
    #[error(transparent)]
    Publish(quarter_sweep_io::IoError),
    /// Building an Arrow batch failed (a bug: the columns are built together).
    #[error("building an Arrow batch for {path}: {source}")]
    Arrow {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: arrow_schema::ArrowError,
    },
}

/// One row of the results table.
#[derive(Clone, Debug, PartialEq)]
pub struct ResultRow {
    /// Stable run identifier.
    pub run_id: u64,
    /// The model.
    pub model: ModelKind,
    /// Road kind.
    pub road: RoadKind,
    /// ISO 8608 class letter, when given by class.
    pub road_class: Option<&'static str>,
    /// Vehicle speed, m/s, for bump and iso8608 roads.
    pub speed_mps: Option<f64>,
    /// Replicate index of a random road.
    pub replicate: Option<u32>,
    /// Index of the run's design point (designs other than the grid; see
    /// [`ResultsSchema::sample_id`]).
    pub sample_id: Option<u64>,
    /// Values of the swept parameters, in [`ResultsSchema::param_columns`] order; `None`
    /// where a parameter does not apply to the run.
    pub params: Vec<Option<f64>>,
    /// Health of the run.
    pub status: LaneStatus,
    /// Metrics, for `ok` runs.
    pub metrics: Option<Metrics>,
}

/// The dynamic part of the results schema: which swept parameters get columns.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ResultsSchema {
    /// Whether the table has a `sample_id` column (after `replicate`): sweeps of a
    /// design other than the grid, and `sweep evaluate`.
    pub sample_id: bool,
    /// Column names of the swept parameters (their spec keys).
    pub param_columns: Vec<String>,
}

const METRIC_COLUMNS: [&str; 14] = col::METRICS;

/// The road-holding columns after `comfort_class` (the last one, `lift_offs`, is u32).
const ROAD_HOLDING_COLUMNS: [&str; 3] = col::ROAD_HOLDING;

/// The declaration of a swept column written as words (see [`ParamDef::words`]).
fn words_of(column: &str) -> Option<&'static ParamDef> {
    Param::from_key(column)
        .map(|p| p.def())
        .filter(|d| !d.words.is_empty())
}

fn dict() -> DataType {
    DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8))
}

impl ResultsSchema {
    /// The Arrow schema of the results table.
    pub fn arrow_schema(&self) -> SchemaRef {
        let mut fields = vec![
            Field::new(col::RUN_ID, DataType::UInt64, false),
            Field::new(col::MODEL, dict(), false),
            Field::new(col::SPRING, dict(), false),
            Field::new(col::DAMPER, dict(), false),
            Field::new(col::ROAD, dict(), false),
            Field::new(col::ROAD_CLASS, dict(), true),
            Field::new(col::SPEED_MPS, DataType::Float64, true),
            Field::new(col::REPLICATE, DataType::UInt32, true),
        ];
        if self.sample_id {
            fields.push(Field::new(col::SAMPLE_ID, DataType::UInt64, false));
        }
        fields.extend(self.param_columns.iter().map(|c| {
            let ty = if words_of(c).is_some() {
                dict()
            } else {
                DataType::Float64
            };
            Field::new(c, ty, true)
        }));
        fields.push(Field::new(col::STATUS, dict(), false));
        fields.extend(
            METRIC_COLUMNS
                .iter()
                .map(|c| Field::new(*c, DataType::Float64, true)),
        );
        fields.push(Field::new(col::COMFORT_CLASS, dict(), true));
        fields.extend(
            ROAD_HOLDING_COLUMNS
                .iter()
                .map(|c| Field::new(*c, DataType::Float64, true)),
        );
        fields.push(Field::new(col::LIFT_OFFS, DataType::UInt32, true));
        Arc::new(Schema::new(fields))
    }

    /// Builds one record batch from rows.
    pub fn record_batch(
        &self,
        rows: &[ResultRow],
    ) -> Result<RecordBatch, arrow_schema::ArrowError> {
        let n = rows.len();
        let mut run_id = UInt64Builder::with_capacity(n);
        // Keys into the fixed categories of each string column (see `categories`).
        let mut keys: Vec<Int32Builder> = (0..7).map(|_| Int32Builder::with_capacity(n)).collect();
        let mut speed = Float64Builder::with_capacity(n);
        let mut replicate = UInt32Builder::with_capacity(n);
        let mut sample_id = UInt64Builder::with_capacity(if self.sample_id { n } else { 0 });
        let mut params: Vec<Float64Builder> = self
            .param_columns
            .iter()
            .map(|_| Float64Builder::with_capacity(n))
            .collect();
        let mut metrics: Vec<Float64Builder> = METRIC_COLUMNS
            .iter()
            .chain(&ROAD_HOLDING_COLUMNS)
            .map(|_| Float64Builder::with_capacity(n))
            .collect();
        let mut lift_offs = UInt32Builder::with_capacity(n);
        let cats = categories();
        let mut key = |col: usize, value: Option<&str>| -> Result<(), ArrowError> {
            let k = match value {
                None => None,
                Some(v) => Some(cats[col].0.iter().position(|c| *c == v).ok_or_else(|| {
                    ArrowError::InvalidArgumentError(format!(
                        "{v:?} is not one of the categories {:?}",
                        cats[col].0
                    ))
                })? as i32),
            };
            keys[col].append_option(k);
            Ok(())
        };
        for row in rows {
            run_id.append_value(row.run_id);
            key(0, Some(row.model.name()))?;
            key(1, Some(row.model.spring_name()))?;
            key(2, Some(row.model.damper_name()))?;
            key(3, Some(row.road.name()))?;
            key(4, row.road_class)?;
            key(5, Some(row.status.name()))?;
            speed.append_option(row.speed_mps);
            replicate.append_option(row.replicate);
            if self.sample_id {
                let id = row.sample_id.ok_or_else(|| {
                    ArrowError::InvalidArgumentError(format!(
                        "run {} has no sample_id in a designed sweep",
                        row.run_id
                    ))
                })?;
                sample_id.append_value(id);
            }
            assert_eq!(row.params.len(), params.len(), "row {} params", row.run_id);
            for (b, v) in params.iter_mut().zip(&row.params) {
                b.append_option(*v);
            }
            key(
                6,
                row.metrics
                    .as_ref()
                    .map(|m| crate::comfort_class(m.rms_acc_wk_m_s2)),
            )?;
            let values = metric_values(row.metrics.as_ref());
            for (b, v) in metrics.iter_mut().zip(values) {
                b.append_option(v);
            }
            lift_offs.append_option(row.metrics.as_ref().map(|m| m.road_holding.lift_offs));
        }
        let mut strings = Vec::with_capacity(7);
        for (k, (_, values)) in keys.iter_mut().zip(cats.iter()) {
            strings.push(Arc::new(DictionaryArray::<Int32Type>::try_new(
                k.finish(),
                values.clone(),
            )?) as ArrayRef);
        }
        let mut strings = strings.into_iter();
        let mut columns: Vec<ArrayRef> = vec![Arc::new(run_id.finish())];
        columns.extend(strings.by_ref().take(5));
        columns.push(Arc::new(speed.finish()));
        columns.push(Arc::new(replicate.finish()));
        if self.sample_id {
            columns.push(Arc::new(sample_id.finish()));
        }
        for (c, b) in self.param_columns.iter().zip(params.iter_mut()) {
            let values = b.finish();
            columns.push(match words_of(c) {
                None => Arc::new(values),
                Some(def) => word_column(c, def, &values)?,
            });
        }
        columns.extend(strings.by_ref().take(1));
        let mut metrics = metrics.iter_mut().map(|b| Arc::new(b.finish()) as ArrayRef);
        columns.extend(metrics.by_ref().take(METRIC_COLUMNS.len()));
        columns.extend(strings);
        columns.extend(metrics);
        columns.push(Arc::new(lift_offs.finish()));
        RecordBatch::try_new(self.arrow_schema(), columns)
    }
}

/// A word parameter's values (word indices) as a dictionary column of its words.
fn word_column(
    column: &str,
    def: &'static ParamDef,
    values: &arrow_array::Float64Array,
) -> Result<ArrayRef, ArrowError> {
    let words = def.words;
    let keys = values
        .iter()
        .map(|v| {
            v.map(|v| match def.word(v) {
                // `word` found it, so `v` is a whole index into `words`.
                Some(_) => Ok(v as i32),
                None => Err(ArrowError::InvalidArgumentError(format!(
                    "{column} = {v} is not the index of one of the words {words:?}"
                ))),
            })
            .transpose()
        })
        .collect::<Result<arrow_array::Int32Array, _>>()?;
    Ok(Arc::new(DictionaryArray::<Int32Type>::try_new(
        keys,
        Arc::new(StringArray::from(words.to_vec())),
    )?))
}

/// The categories of the string columns `model`, `spring`, `damper`, `road`,
/// `road_class`, `status` and `comfort_class`, each with its values as one shared Arrow
/// array: every batch's dictionary is the same array, so concatenating batches only
/// concatenates keys (no dictionary merge), and building needs no hashing. The Parquet
/// writer stores only the values a file uses.
fn categories() -> &'static [(Vec<&'static str>, ArrayRef); 7] {
    static CATEGORIES: OnceLock<[(Vec<&'static str>, ArrayRef); 7]> = OnceLock::new();
    CATEGORIES.get_or_init(|| {
        let lists: [Vec<&'static str>; 7] = [
            ModelKind::ALL.iter().map(|m| m.name()).collect(),
            SpringKind::ALL.iter().map(|k| k.name()).collect(),
            DamperKind::ALL.iter().map(|k| k.name()).collect(),
            RoadKind::ALL.iter().map(|k| k.name()).collect(),
            RoadClass::ALL.iter().map(|c| c.letter()).collect(),
            LaneStatus::ALL.iter().map(|s| s.name()).collect(),
            crate::COMFORT_CLASSES.to_vec(),
        ];
        lists.map(|l| {
            let values = Arc::new(StringArray::from(l.clone())) as ArrayRef;
            (l, values)
        })
    })
}

fn metric_values(m: Option<&Metrics>) -> [Option<f64>; 17] {
    let Some(m) = m else { return [None; 17] };
    let r = m.road_holding;
    let s = m.step.unwrap_or_default();
    [
        Some(m.rms_acc_m_s2),
        Some(m.rms_disp_m),
        Some(m.rms_tire_force_n),
        Some(m.peak_acc_m_s2),
        Some(m.rms_travel_m),
        Some(m.max_travel_m),
        s.delay_time_s,
        s.rise_time_s,
        s.rise_time_10_90_s,
        s.peak_time_s,
        s.overshoot_pct,
        s.settling_time_s,
        Some(m.rms_acc_wk_m_s2),
        Some(m.vdv_m_s1_75),
        Some(r.dlc),
        Some(r.min_contact_force_n),
        Some(r.airborne_fraction),
    ]
}

/// The Arrow schema of the time-series table (long format).
pub fn timeseries_schema() -> SchemaRef {
    let f = |n: &str| Field::new(n, DataType::Float64, false);
    Arc::new(Schema::new(vec![
        Field::new(col::RUN_ID, DataType::UInt64, false),
        f(col::T_S),
        f(col::X_S_M),
        f(col::X_U_M),
        f(col::V_S_M_S),
        f(col::V_U_M_S),
        f(col::A_S_M_S2),
        f(col::Z_M),
        f(col::TIRE_FORCE_N),
        Field::new(col::VALVE_ON, DataType::Boolean, false),
        f(col::CONTACT_FORCE_N),
    ]))
}

/// Builds a time-series record batch for one run's samples.
pub fn timeseries_batch(
    run_id: u64,
    samples: &[Sample],
) -> Result<RecordBatch, arrow_schema::ArrowError> {
    let n = samples.len();
    let mut id = UInt64Builder::with_capacity(n);
    let mut cols: Vec<Float64Builder> = (0..8).map(|_| Float64Builder::with_capacity(n)).collect();
    let mut valve = BooleanBuilder::with_capacity(n);
    let mut contact = Float64Builder::with_capacity(n);
    for s in samples {
        id.append_value(run_id);
        for (b, v) in cols.iter_mut().zip([
            s.t_s,
            s.x_s_m,
            s.x_u_m,
            s.v_s_m_s,
            s.v_u_m_s,
            s.a_s_m_s2,
            s.z_m,
            s.tire_force_n,
        ]) {
            b.append_value(v);
        }
        valve.append_value(s.valve_on);
        contact.append_value(s.contact_force_n);
    }
    let mut columns: Vec<ArrayRef> = vec![Arc::new(id.finish())];
    columns.extend(cols.iter_mut().map(|b| Arc::new(b.finish()) as ArrayRef));
    columns.push(Arc::new(valve.finish()));
    columns.push(Arc::new(contact.finish()));
    RecordBatch::try_new(timeseries_schema(), columns)
}
