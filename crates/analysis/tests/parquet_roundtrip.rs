//! Parquet writing: round trip through memory, and the atomic file writer.

use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, UInt64Type};
use arrow_array::Array;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ArrowWriter;
use quarter_sweep_analysis::{
    temp_path_for, writer_properties, AtomicParquetWriter, Metrics, ResultRow, ResultsSchema,
    RoadHolding, StepCharacteristics,
};
use quarter_sweep_model::{LaneStatus, ModelKind, RoadKind};
use std::sync::Arc;

fn rows() -> Vec<ResultRow> {
    let metrics = Metrics {
        rms_acc_m_s2: 0.5,
        rms_disp_m: 0.01,
        rms_tire_force_n: 300.0,
        peak_acc_m_s2: 2.0,
        rms_travel_m: 0.005,
        max_travel_m: 0.02,
        rms_acc_wk_m_s2: 0.4,
        vdv_m_s1_75: 1.1,
        road_holding: RoadHolding {
            dlc: 0.036,
            min_contact_force_n: 7000.0,
            airborne_fraction: 0.0,
            lift_offs: 0,
        },
        step: Some(StepCharacteristics {
            delay_time_s: Some(0.2),
            ..Default::default()
        }),
    };
    vec![
        ResultRow {
            run_id: 0,
            model: ModelKind::AIR_SKYHOOK,
            road: RoadKind::Step,
            road_class: None,
            speed_mps: None,
            replicate: None,
            sample_id: None,
            params: vec![Some(0.7e6), None],
            status: LaneStatus::Ok,
            metrics: Some(metrics),
        },
        ResultRow {
            run_id: 1,
            model: ModelKind::LINEAR_PASSIVE,
            road: RoadKind::Iso8608,
            road_class: Some("C"),
            speed_mps: Some(20.0),
            replicate: Some(3),
            sample_id: None,
            params: vec![None, Some(0.4)],
            status: LaneStatus::StrokeExceeded,
            metrics: None,
        },
    ]
}

#[test]
fn results_round_trip_through_memory() {
    let schema = ResultsSchema {
        sample_id: false,
        param_columns: vec!["p0_pa".into(), "zeta_sky".into()],
    };
    let batch = schema.record_batch(&rows()).unwrap();
    let mut buf = Vec::new();
    let meta = vec![("quarter_sweep.spec".to_string(), "roads: []".to_string())];
    let mut w = ArrowWriter::try_new(
        &mut buf,
        schema.arrow_schema(),
        Some(writer_properties(&meta)),
    )
    .unwrap();
    w.write(&batch).unwrap();
    w.close().unwrap();
    let builder = ParquetRecordBatchReaderBuilder::try_new(bytes::Bytes::from(buf)).unwrap();
    let kv = builder
        .metadata()
        .file_metadata()
        .key_value_metadata()
        .unwrap()
        .clone();
    assert!(kv
        .iter()
        .any(|k| k.key == "quarter_sweep.spec" && k.value.as_deref() == Some("roads: []")));
    let back: Vec<_> = builder.build().unwrap().collect::<Result<_, _>>().unwrap();
    assert_eq!(back.len(), 1);
    let b = &back[0];
    assert_eq!(b, &batch, "what is read back equals what was written");
    assert_eq!(
        b.column_by_name("run_id")
            .unwrap()
            .as_primitive::<UInt64Type>()
            .value(1),
        1
    );
    let rms = b
        .column_by_name("rms_acc_m_s2")
        .unwrap()
        .as_primitive::<Float64Type>();
    assert_eq!(rms.value(0), 0.5);
    assert!(rms.is_null(1), "flagged run has null metrics");
    let rise = b
        .column_by_name("rise_time_s")
        .unwrap()
        .as_primitive::<Float64Type>();
    assert!(
        rise.is_null(0),
        "a metric that was never reached is null, not NaN"
    );
    let zeta = b
        .column_by_name("zeta_sky")
        .unwrap()
        .as_primitive::<Float64Type>();
    assert!(zeta.is_null(0) && zeta.value(1) == 0.4);
    // The comfort label follows rms_acc_wk_m_s2 (0.4 m/s^2: a little uncomfortable).
    let comfort = arrow_cast_strings(b.column_by_name("comfort_class").unwrap());
    assert_eq!(
        comfort,
        vec![Some("a little uncomfortable".to_string()), None]
    );
}

fn arrow_cast_strings(a: &arrow_array::ArrayRef) -> Vec<Option<String>> {
    let dict = a.as_dictionary::<arrow_array::types::Int32Type>();
    let values = dict.values().as_string::<i32>();
    (0..dict.len())
        .map(|i| dict.key(i).map(|k| values.value(k).to_string()))
        .collect()
}

#[test]
fn atomic_writer_publishes_only_on_finish() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("out");
    std::fs::create_dir(&dir).unwrap();
    let final_path = dir.join("results.parquet");
    let schema = ResultsSchema {
        sample_id: false,
        param_columns: vec!["p0_pa".into(), "zeta_sky".into()],
    };
    let mut w = AtomicParquetWriter::create(&final_path, schema.arrow_schema(), &[]).unwrap();
    w.write(&schema.record_batch(&rows()).unwrap()).unwrap();
    let temp = temp_path_for(&final_path);
    assert!(
        temp.exists() && !temp.starts_with(&dir),
        "temp file lives outside the dataset dir"
    );
    assert!(!final_path.exists(), "nothing visible before finish");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    w.finish().unwrap();
    assert!(final_path.exists() && !temp.exists());

    // A writer dropped without finishing leaves nothing behind.
    let other = dir.join("other.parquet");
    let w = AtomicParquetWriter::create(&other, schema.arrow_schema(), &[]).unwrap();
    drop(w);
    assert!(!other.exists() && !temp_path_for(&other).exists());
}

/// The string columns are built against fixed categories shared by every batch, but a
/// file's dictionary holds only the values it uses; a value outside the categories is an
/// error, not a panic or a silently wrong label.
#[test]
fn string_columns_share_categories_and_files_hold_only_used_values() {
    let schema = ResultsSchema {
        sample_id: false,
        param_columns: vec!["p0_pa".into(), "zeta_sky".into()],
    };
    let a = schema.record_batch(&rows()).unwrap();
    let b = schema.record_batch(&rows()[1..]).unwrap();
    let model = |batch: &arrow_array::RecordBatch| {
        batch
            .column_by_name("model")
            .unwrap()
            .as_dictionary::<arrow_array::types::Int32Type>()
            .values()
            .clone()
    };
    // One values array for every batch: concatenation needs no dictionary merge.
    assert!(Arc::ptr_eq(&model(&a), &model(&b)));

    let mut buf = Vec::new();
    let mut w = ArrowWriter::try_new(&mut buf, schema.arrow_schema(), None).unwrap();
    w.write(&b).unwrap();
    w.close().unwrap();
    let back: Vec<_> = ParquetRecordBatchReaderBuilder::try_new(bytes::Bytes::from(buf))
        .unwrap()
        .build()
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    let values = model(&back[0]);
    assert_eq!(values.len(), 1, "only linear_passive is used");
    assert_eq!(
        arrow_cast_strings(back[0].column_by_name("status").unwrap()),
        vec![Some("stroke_exceeded".to_string())]
    );

    let mut bad = rows();
    bad[0].road_class = Some("Z");
    let err = schema.record_batch(&bad).unwrap_err().to_string();
    assert!(err.contains("\"Z\"") && err.contains("\"H\""), "{err}");
}

#[test]
fn a_word_parameter_is_a_column_of_its_words_and_road_holding_is_written() {
    let schema = ResultsSchema {
        sample_id: false,
        param_columns: vec!["contact".into()],
    };
    let mut rows = rows();
    rows[0].params = vec![Some(0.0)];
    rows[1].params = vec![Some(1.0)];
    let batch = schema.record_batch(&rows).unwrap();
    assert_eq!(
        arrow_cast_strings(batch.column_by_name("contact").unwrap()),
        vec![Some("unilateral".into()), Some("bilateral".into())]
    );
    let dlc = batch.column_by_name("dlc").unwrap();
    assert_eq!(dlc.as_primitive::<Float64Type>().value(0), 0.036);
    assert!(dlc.is_null(1), "no metrics for a failed run");
    let lifts = batch.column_by_name("lift_offs").unwrap();
    assert_eq!(
        lifts
            .as_primitive::<arrow_array::types::UInt32Type>()
            .value(0),
        0
    );
    rows[1].params = vec![Some(2.0)];
    let err = schema.record_batch(&rows).unwrap_err().to_string();
    assert!(err.contains("contact = 2"), "{err}");
}
