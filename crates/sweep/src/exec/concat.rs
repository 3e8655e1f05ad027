//! The rows of several record batches as one, for the one write of a wave.
//!
//! `arrow_select::concat::concat_batches` does the same, but arrow-select is built at
//! `opt-level = 0` (see the workspace `Cargo.toml`: at 1 it was a twelfth of the cold
//! build's CPU time, and nothing else of it runs on the sweep's path), where it would run
//! unoptimised code on every wave. Arrow's own `MutableArrayData` (arrow-data, built
//! optimised) copies the columns instead: the same values and nulls, dictionaries
//! concatenated rather than merged (the Parquet writer builds its own dictionary pages from
//! the values), checked against arrow-select's below.

use arrow_array::{make_array, ArrayRef, RecordBatch, RecordBatchOptions};
use arrow_data::transform::MutableArrayData;
use arrow_schema::{ArrowError, SchemaRef};

/// `batches`' rows one after the other, as one batch of `schema` (the batches' own schemas
/// must have its columns' types).
pub(crate) fn concat_batches<'a>(
    schema: &SchemaRef,
    batches: impl IntoIterator<Item = &'a RecordBatch>,
) -> Result<RecordBatch, ArrowError> {
    let batches: Vec<&RecordBatch> = batches.into_iter().collect();
    if batches.is_empty() {
        return Ok(RecordBatch::new_empty(schema.clone()));
    }
    let rows: usize = batches.iter().map(|b| b.num_rows()).sum();
    let columns = (0..schema.fields().len())
        .map(|i| concat_column(&batches, i, rows))
        .collect::<Result<Vec<_>, _>>()?;
    RecordBatch::try_new_with_options(
        schema.clone(),
        columns,
        &RecordBatchOptions::new().with_row_count(Some(rows)),
    )
}

/// Column `i` of every batch, concatenated.
fn concat_column(batches: &[&RecordBatch], i: usize, rows: usize) -> Result<ArrayRef, ArrowError> {
    if let [one] = batches {
        return Ok(one.column(i).clone());
    }
    let data: Vec<_> = batches.iter().map(|b| b.column(i).to_data()).collect();
    if let Some(other) = data.iter().find(|d| d.data_type() != data[0].data_type()) {
        return Err(ArrowError::InvalidArgumentError(format!(
            "column {i}: cannot concatenate {} with {}",
            data[0].data_type(),
            other.data_type()
        )));
    }
    let mut out = MutableArrayData::try_new(data.iter().collect(), false, rows)?;
    for (k, d) in data.iter().enumerate() {
        out.try_extend(k, 0, d.len())?;
    }
    Ok(make_array(out.freeze()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow_array::types::Int32Type;
    use arrow_array::{
        Array, BooleanArray, DictionaryArray, Float64Array, StringArray, UInt64Array,
    };
    use arrow_schema::{DataType, Field, Schema};
    use std::sync::Arc;

    fn batch(schema: &SchemaRef, k: u64) -> RecordBatch {
        let n = 3 + k as usize;
        let f = |i: usize| (i as f64 + 0.5) * (k as f64 + 1.0);
        let columns: Vec<ArrayRef> = vec![
            Arc::new(Float64Array::from_iter(
                (0..n).map(|i| (i % 3 != 1).then(|| f(i))),
            )),
            Arc::new(UInt64Array::from_iter_values(
                (0..n as u64).map(|i| i + 10 * k),
            )),
            Arc::new(BooleanArray::from_iter((0..n).map(|i| Some(i % 2 == 0)))),
            Arc::new(StringArray::from_iter(
                (0..n).map(|i| (i != 2).then(|| format!("run {k}-{i}"))),
            )),
            Arc::new(DictionaryArray::<Int32Type>::from_iter((0..n).map(|i| {
                ["ok", "diverged", "stroke_exceeded"][(i + k as usize) % 3]
            }))),
        ];
        RecordBatch::try_new(schema.clone(), columns).unwrap()
    }

    fn schema() -> SchemaRef {
        Arc::new(Schema::new(vec![
            Field::new("x", DataType::Float64, true),
            Field::new("id", DataType::UInt64, false),
            Field::new("flag", DataType::Boolean, true),
            Field::new("name", DataType::Utf8, true),
            Field::new(
                "status",
                DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8)),
                false,
            ),
        ]))
    }

    /// Arrow's own `concat_batches` (arrow-select) is the reference: the same values,
    /// nulls in the same rows, column by column (dictionaries compared as their values).
    #[test]
    fn the_rows_are_arrow_selects_concatenation() {
        let schema = schema();
        for n in [1, 2, 5] {
            let batches: Vec<_> = (0..n).map(|k| batch(&schema, k)).collect();
            let ours = concat_batches(&schema, &batches).unwrap();
            let arrows = arrow_select::concat::concat_batches(&schema, &batches).unwrap();
            assert_eq!(ours.num_rows(), arrows.num_rows());
            assert_eq!(ours.schema(), arrows.schema());
            for (a, b) in ours.columns().iter().zip(arrows.columns()) {
                let flat = |c: &ArrayRef| match c.data_type() {
                    DataType::Dictionary(..) => arrow_cast_free(c),
                    _ => c.to_data(),
                };
                assert_eq!(flat(a), flat(b), "{n} batches");
            }
        }
        assert_eq!(concat_batches(&schema, &[]).unwrap().num_rows(), 0);
    }

    /// A dictionary column's values, key by key, as a plain string array's data.
    fn arrow_cast_free(c: &ArrayRef) -> arrow_data::ArrayData {
        let d = c
            .as_any()
            .downcast_ref::<DictionaryArray<Int32Type>>()
            .unwrap();
        let values = d.values().as_any().downcast_ref::<StringArray>().unwrap();
        let strings: StringArray = d
            .keys()
            .iter()
            .map(|k| k.map(|k| values.value(k as usize)))
            .collect();
        strings.to_data()
    }

    #[test]
    fn mismatched_columns_are_an_error() {
        let schema = schema();
        let other = Arc::new(Schema::new(vec![Field::new("x", DataType::UInt64, false)]));
        let b = RecordBatch::try_new(
            other.clone(),
            vec![Arc::new(UInt64Array::from(vec![1_u64])) as ArrayRef],
        )
        .unwrap();
        let err = concat_batches(&other, &[batch(&schema, 0), b]).unwrap_err();
        assert!(err.to_string().contains("cannot concatenate"), "{err}");
    }
}
