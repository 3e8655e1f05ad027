//! The in-memory run (`run_tables`, what the Python package calls) against the file run
//! (`run`, what `sweep run` calls): the same rows, bit for bit; the plan table is the
//! results' leading columns; a cancelled in-memory run says so and keeps nothing.

use arrow_array::RecordBatch;
use arrow_select::concat::concat_batches;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use quarter_sweep::{
    plan_table, run, run_tables, Plan, RunError, RunOptions, Shard, Spec, TableOptions,
};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

const SPEC: &str = "
name: memory
simulation: {dt_s: 0.001, duration_s: 1.5, warmup_s: 0.5}
air_spring: {p0_pa: [0.6e6, 0.8e6]}
control: {zeta_sky: [0.3, 1.0]}
models: [linear_passive, air_skyhook]
roads:
  - iso8608: {class: [C], speed_mps: 20, replicates: 2}
  - step: {amplitude_m: 0.05}
record: [{model: air_skyhook, road: step}]
";

fn read(path: &std::path::Path) -> RecordBatch {
    let file = std::fs::File::open(path).unwrap();
    let reader = ParquetRecordBatchReaderBuilder::try_new(file)
        .unwrap()
        .build()
        .unwrap();
    let batches: Vec<RecordBatch> = reader.map(Result::unwrap).collect();
    concat_batches(&batches[0].schema(), &batches).unwrap()
}

/// Column by column: the same names and values (floats by their bits).
fn assert_same(a: &RecordBatch, b: &RecordBatch) {
    assert_eq!(a.num_rows(), b.num_rows());
    assert_eq!(a.num_columns(), b.num_columns());
    for (i, field) in a.schema().fields().iter().enumerate() {
        assert_eq!(field.name(), b.schema().field(i).name());
        let (x, y) = (a.column(i), b.column(i));
        // Parquet keeps only the dictionary values a file uses: compare as strings.
        assert_eq!(values(x), values(y), "column {}", field.name());
    }
}

/// A column's values as text: floats as their bits, dictionary entries as their words.
fn values(c: &arrow_array::ArrayRef) -> Vec<String> {
    use arrow_array::cast::AsArray;
    use arrow_array::types::{Float64Type, Int32Type, UInt32Type, UInt64Type};
    use arrow_schema::DataType;
    (0..c.len())
        .map(|i| {
            if c.is_null(i) {
                return "null".to_string();
            }
            match c.data_type() {
                DataType::Float64 => {
                    format!("{:#x}", c.as_primitive::<Float64Type>().value(i).to_bits())
                }
                DataType::UInt64 => c.as_primitive::<UInt64Type>().value(i).to_string(),
                DataType::UInt32 => c.as_primitive::<UInt32Type>().value(i).to_string(),
                DataType::Boolean => c.as_boolean().value(i).to_string(),
                DataType::Dictionary(..) => {
                    let d = c.as_dictionary::<Int32Type>();
                    let k = d.keys().value(i) as usize;
                    d.values().as_string::<i32>().value(k).to_string()
                }
                other => panic!("unexpected column type {other}"),
            }
        })
        .collect()
}

#[test]
fn in_memory_rows_equal_the_parquet_file() {
    let spec = Spec::parse("memory.yaml", SPEC.as_bytes()).unwrap();
    let plan = Plan::new(spec);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    run(
        &plan,
        &RunOptions {
            threads: 2,
            ..RunOptions::new(&out)
        },
    )
    .unwrap();
    let file = read(&out.join("results.parquet"));
    let series_file = read(&dir.path().join("out.timeseries").join("results.parquet"));
    for (threads, batch_size) in [(1, 0), (2, 7)] {
        let tables = run_tables(
            &plan,
            &TableOptions {
                threads,
                batch_size,
                ..Default::default()
            },
        )
        .unwrap();
        let ours = concat_batches(&tables.schema, &tables.results).unwrap();
        assert_same(&ours, &file);
        let series = concat_batches(&tables.timeseries_schema, &tables.timeseries).unwrap();
        assert_same(&series, &series_file);
        assert_eq!(tables.status_counts.iter().sum::<u64>(), plan.total_runs());
        assert_eq!(
            tables
                .schema
                .metadata()
                .get("quarter_sweep.spec")
                .map(String::as_str),
            Some(SPEC)
        );
    }
    // Shards in memory union to the whole.
    let mut parts = Vec::new();
    for k in 1..=3 {
        let t = run_tables(
            &plan,
            &TableOptions {
                shard: Some(Shard { k, n: 3 }),
                ..Default::default()
            },
        )
        .unwrap();
        parts.extend(t.results);
    }
    assert_same(&concat_batches(&file.schema(), &parts).unwrap(), &file);
    // The plan table is the leading columns, up to `status`.
    let planned = plan_table(&plan, None).unwrap();
    let status = file.schema().index_of("status").unwrap();
    assert_eq!(planned.num_columns(), status);
    assert_same(
        &planned,
        &file.project(&(0..status).collect::<Vec<_>>()).unwrap(),
    );
}

#[test]
fn a_cancelled_in_memory_run_is_an_error() {
    let spec = Spec::parse("memory.yaml", SPEC.as_bytes()).unwrap();
    let plan = Plan::new(spec);
    let cancel = Arc::new(AtomicBool::new(true));
    let err = run_tables(
        &plan,
        &TableOptions {
            cancel: Some(cancel),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(
        matches!(err, RunError::Cancelled { done: 0, total } if total == plan.total_runs()),
        "{err}"
    );
    assert!(err.to_string().contains("keeps nothing"));
}
