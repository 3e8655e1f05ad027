//! Parquet files: footer metadata, writer properties, the atomic writer (a temporary
//! file outside the dataset, fsynced, renamed into place) and the concatenation of
//! sealed parts into one file.

use super::{OutputError, ROW_GROUP_ROWS};
use arrow_array::RecordBatch;
use arrow_schema::{DataType, Schema, SchemaRef};
use parquet::arrow::arrow_writer::{compute_leaves, ArrowColumnWriter, ArrowRowGroupWriterFactory};
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, ZstdLevel};
use parquet::column::writer::ColumnCloseResult;
use parquet::file::metadata::{KeyValue, PageIndexPolicy, ParquetMetaDataReader};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::ColumnPath;
use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The footer key-value metadata of a Parquet file (the I/O layer's one reader).
pub fn footer_metadata(path: &Path) -> Result<HashMap<String, String>, OutputError> {
    quarter_sweep_io::read_footer(path).map_err(OutputError::Footer)
}

/// Writer properties shared by every file: zstd, bounded row groups, footer metadata.
pub fn writer_properties(metadata: &[(String, String)]) -> WriterProperties {
    WriterProperties::builder()
        .set_compression(Compression::ZSTD(ZstdLevel::default()))
        .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
        .set_key_value_metadata(Some(
            metadata
                .iter()
                .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
                .collect(),
        ))
        .build()
}

/// [`writer_properties`] for a file of `schema`, as every file is written: dictionary
/// pages only for the string columns (on the f64 columns, every value distinct, they cost
/// a hash per value for nothing; measured 0.6 ms of the 3.5 ms a 4096-row results file
/// takes to write).
pub fn file_properties(schema: &Schema, metadata: &[(String, String)]) -> WriterProperties {
    let mut props = writer_properties(metadata)
        .into_builder()
        .set_dictionary_enabled(false);
    for field in schema.fields() {
        if matches!(field.data_type(), DataType::Dictionary(..) | DataType::Utf8) {
            props =
                props.set_column_dictionary_enabled(ColumnPath::from(field.name().as_str()), true);
        }
    }
    props.build()
}

/// A Parquet file being written to a temporary path and published by [`Self::finish`].
pub struct AtomicParquetWriter {
    final_path: PathBuf,
    temp_path: PathBuf,
    writer: Option<ArrowWriter<quarter_sweep_io::Crc32Writer<File>>>,
}

/// Where the temporary file for `final_path` lives: beside the dataset directory (same
/// file system), never inside it, so directory readers never pick it up.
pub fn temp_path_for(final_path: &Path) -> PathBuf {
    let dir = final_path.parent().unwrap_or(Path::new("."));
    let dir_name = dir
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let parent = dir
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let file = final_path
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    parent.join(format!(".{dir_name}.{file}.{}.partial", std::process::id()))
}

impl AtomicParquetWriter {
    /// Opens the temporary file, [`temp_path_for`] `final_path`.
    pub fn create(
        final_path: &Path,
        schema: SchemaRef,
        metadata: &[(String, String)],
    ) -> Result<Self, OutputError> {
        Self::create_at(&temp_path_for(final_path), final_path, schema, metadata)
    }

    /// Opens `temp_path` (on the file system of `final_path`, never inside a dataset
    /// directory) to be renamed to `final_path` by [`Self::finish`].
    pub fn create_at(
        temp_path: &Path,
        final_path: &Path,
        schema: SchemaRef,
        metadata: &[(String, String)],
    ) -> Result<Self, OutputError> {
        let temp_path = temp_path.to_path_buf();
        let props = file_properties(&schema, metadata);
        let file = quarter_sweep_io::create_temp(&temp_path).map_err(|source| OutputError::Io {
            op: "creating",
            path: temp_path.clone(),
            source,
        })?;
        let file = quarter_sweep_io::Crc32Writer::new(file);
        let writer = ArrowWriter::try_new(file, schema, Some(props)).map_err(|source| {
            OutputError::Parquet {
                path: temp_path.clone(),
                source,
            }
        })?;
        Ok(Self {
            final_path: final_path.to_path_buf(),
            temp_path,
            writer: Some(writer),
        })
    }

    /// Writes a batch (buffered into row groups of [`ROW_GROUP_ROWS`]).
    pub fn write(&mut self, batch: &RecordBatch) -> Result<(), OutputError> {
        let w = self.writer.as_mut().expect("writer used after finish");
        w.write(batch).map_err(|source| OutputError::Parquet {
            path: self.temp_path.clone(),
            source,
        })
    }

    /// Changes where [`Self::finish`] publishes the file (same file system).
    pub fn set_final_path(&mut self, final_path: &Path) {
        self.final_path = final_path.to_path_buf();
    }

    /// Adds footer metadata known only at the end (a run summary).
    pub fn append_metadata(&mut self, key: &str, value: String) {
        if let Some(w) = self.writer.as_mut() {
            w.append_key_value_metadata(KeyValue::new(key.to_string(), value));
        }
    }

    /// Closes the file, fsyncs it, renames it into place and fsyncs the directory.
    pub fn finish(self) -> Result<PathBuf, OutputError> {
        self.finish_with_checksum().map(|(path, _)| path)
    }

    /// [`Self::finish`], also returning the whole file's `CRC LEN` checksum
    /// ([`quarter_sweep_io::CHECKSUM_SUFFIX`]).
    pub fn finish_with_checksum(mut self) -> Result<(PathBuf, String), OutputError> {
        let writer = self.writer.take().expect("finish called twice");
        let file = writer.into_inner().map_err(|source| OutputError::Parquet {
            path: self.temp_path.clone(),
            source,
        })?;
        let checksum = file.checksum();
        drop(file.into_inner());
        // fsync, rename into place, fsync the directory: the one publishing helper.
        quarter_sweep_io::publish(&self.temp_path, &self.final_path)
            .map_err(OutputError::Publish)?;
        Ok((self.final_path.clone(), checksum))
    }
}

impl Drop for AtomicParquetWriter {
    /// An unfinished writer (an error, or a panic elsewhere) removes its temporary file.
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.temp_path);
        }
    }
}

/// A Parquet file made of other Parquet files of one schema, their row groups copied as
/// they are (column chunks and page indexes, never decoded: the merge of checkpoint parts
/// costs a file copy, not a decode and an encode), written to a temporary path and
/// published by [`Self::finish`]. The footer holds the given metadata and the Arrow
/// schema of the first file. A concatenation opened for a schema ([`Self::create_for`])
/// also takes Arrow batches ([`Self::append_batch`] encodes them as
/// [`AtomicParquetWriter`] would) between its files.
pub struct ParquetConcat {
    final_path: PathBuf,
    temp_path: PathBuf,
    metadata: Vec<(String, String)>,
    writer: Option<SerializedFileWriter<quarter_sweep_io::Crc32Writer<File>>>,
    /// The first file's schema, which every later one must have.
    schema: Option<parquet::schema::types::SchemaDescPtr>,
    rows: u64,
    /// The encoder of [`Self::append_batch`], for a concatenation made by
    /// [`Self::create_for`].
    encoder: Option<Encoder>,
}

/// Encodes batches into row groups of a [`ParquetConcat`].
struct Encoder {
    factory: ArrowRowGroupWriterFactory,
    /// The columns of the row group being encoded, and its rows so far.
    in_progress: Option<(Vec<ArrowColumnWriter>, usize)>,
}

impl ParquetConcat {
    /// A concatenation to be written at `temp_path` and published at `final_path`.
    pub fn create_at(temp_path: &Path, final_path: &Path, metadata: &[(String, String)]) -> Self {
        Self {
            final_path: final_path.to_path_buf(),
            temp_path: temp_path.to_path_buf(),
            metadata: metadata.to_vec(),
            writer: None,
            schema: None,
            rows: 0,
            encoder: None,
        }
    }

    fn parquet_err(&self, source: parquet::errors::ParquetError) -> OutputError {
        OutputError::Parquet {
            path: self.temp_path.clone(),
            source,
        }
    }

    /// Appends every row group of the Parquet file at `path`; returns its rows.
    pub fn append_file(&mut self, path: &Path) -> Result<u64, OutputError> {
        self.flush_encoded()?;
        let input = File::open(path).map_err(|source| OutputError::Io {
            op: "opening",
            path: path.to_path_buf(),
            source,
        })?;
        self.append_reader(&input, path)
    }

    /// A concatenation of files and batches of `schema`, opened now with the settings of
    /// every file ([`file_properties`]) so that [`Self::append_batch`] encodes batches as
    /// [`AtomicParquetWriter`] would.
    pub fn create_for(
        temp_path: &Path,
        final_path: &Path,
        metadata: &[(String, String)],
        schema: SchemaRef,
    ) -> Result<Self, OutputError> {
        let mut concat = Self::create_at(temp_path, final_path, metadata);
        let file = quarter_sweep_io::create_temp(temp_path).map_err(|source| OutputError::Io {
            op: "creating",
            path: temp_path.to_path_buf(),
            source,
        })?;
        let props = file_properties(&schema, metadata);
        let (writer, factory) = ArrowWriter::try_new(
            quarter_sweep_io::Crc32Writer::new(file),
            schema,
            Some(props),
        )
        .and_then(ArrowWriter::into_serialized_writer)
        .map_err(|e| concat.parquet_err(e))?;
        concat.schema = Some(Arc::new(writer.schema_descr().clone()));
        concat.writer = Some(writer);
        concat.encoder = Some(Encoder {
            factory,
            in_progress: None,
        });
        Ok(concat)
    }

    /// Appends `batch` (a concatenation [`Self::create_for`] its schema), encoded in row
    /// groups of [`ROW_GROUP_ROWS`] rows, cut as one [`AtomicParquetWriter`] of all the
    /// batches appended in a row would cut them: a row group is encoded in memory and
    /// written once full, or before a file is appended, or at the end.
    pub fn append_batch(&mut self, batch: &RecordBatch) -> Result<(), OutputError> {
        let mut rest = batch.clone();
        while rest.num_rows() > 0 {
            let (taken, full) = self.encode_rows(&rest).map_err(|e| self.parquet_err(e))?;
            rest = rest.slice(taken, rest.num_rows() - taken);
            if full {
                self.flush_encoded()?;
            }
        }
        Ok(())
    }

    /// Encodes the leading rows of `batch` that fit in the row group in progress (opened
    /// if none is): how many, and whether the row group is now full.
    fn encode_rows(&mut self, batch: &RecordBatch) -> parquet::errors::Result<(usize, bool)> {
        let encoder = self
            .encoder
            .as_mut()
            .expect("append_batch needs a concatenation made by create_for");
        let writer = self.writer.as_ref().expect("opened by create_for");
        let (columns, rows) = match &mut encoder.in_progress {
            Some(in_progress) => in_progress,
            none => none.insert((
                encoder
                    .factory
                    .create_column_writers(writer.flushed_row_groups().len())?,
                0,
            )),
        };
        let take = batch.num_rows().min(ROW_GROUP_ROWS - *rows);
        let part = batch.slice(0, take);
        let mut leaves = columns.iter_mut();
        for (field, array) in part.schema().fields().iter().zip(part.columns()) {
            for leaf in compute_leaves(field, array)? {
                leaves.next().expect("one writer per leaf").write(&leaf)?;
            }
        }
        *rows += take;
        Ok((take, *rows == ROW_GROUP_ROWS))
    }

    /// Writes the row group being encoded by [`Self::append_batch`], if any.
    fn flush_encoded(&mut self) -> Result<(), OutputError> {
        let Some((columns, _)) = self.encoder.as_mut().and_then(|e| e.in_progress.take()) else {
            return Ok(());
        };
        let writer = self.writer.as_mut().expect("opened by create_for");
        let written = writer.next_row_group().and_then(|mut rg| {
            for column in columns {
                column.close()?.append_to_row_group(&mut rg)?;
            }
            rg.close().map(|_| ())
        });
        written.map_err(|e| self.parquet_err(e))
    }

    /// Appends every row group of the Parquet file `input` (read from `path`).
    fn append_reader<R: parquet::file::reader::ChunkReader>(
        &mut self,
        input: &R,
        path: &Path,
    ) -> Result<u64, OutputError> {
        let read_err = |source| OutputError::Read {
            path: path.to_path_buf(),
            source,
        };
        let meta = ParquetMetaDataReader::new()
            .with_page_index_policy(PageIndexPolicy::Optional)
            .parse_and_finish(input)
            .map_err(read_err)?;
        let schema = meta.file_metadata().schema_descr_ptr();
        match &self.schema {
            Some(first) if **first != *schema => {
                return Err(read_err(parquet::errors::ParquetError::General(
                    "its columns are not those of the files before it".into(),
                )))
            }
            Some(_) => {}
            None => {
                // The first file: its Arrow schema goes into the footer, as ArrowWriter
                // would have written it.
                let mut kv = self.metadata.clone();
                if let Some(arrow) = meta.file_metadata().key_value_metadata().and_then(|kv| {
                    kv.iter()
                        .find(|e| e.key == parquet::arrow::ARROW_SCHEMA_META_KEY)
                        .cloned()
                }) {
                    kv.push((arrow.key, arrow.value.unwrap_or_default()));
                }
                let file = quarter_sweep_io::create_temp(&self.temp_path).map_err(|source| {
                    OutputError::Io {
                        op: "creating",
                        path: self.temp_path.clone(),
                        source,
                    }
                })?;
                let writer = SerializedFileWriter::new(
                    quarter_sweep_io::Crc32Writer::new(file),
                    schema.root_schema_ptr(),
                    Arc::new(writer_properties(&kv)),
                )
                .map_err(|e| self.parquet_err(e))?;
                self.writer = Some(writer);
                self.schema = Some(schema.clone());
            }
        }
        let writer = self.writer.as_mut().expect("opened with the first file");
        let page_index = meta.page_index();
        let mut rows = 0;
        for (rg_idx, rg) in meta.row_groups().iter().enumerate() {
            let mut rg_out = writer
                .next_row_group()
                .map_err(|source| OutputError::Parquet {
                    path: self.temp_path.clone(),
                    source,
                })?;
            for (col_idx, column) in rg.columns().iter().enumerate() {
                let result = ColumnCloseResult {
                    bytes_written: column.compressed_size() as _,
                    rows_written: rg.num_rows() as _,
                    metadata: column.clone(),
                    bloom_filter: None,
                    column_index: page_index
                        .and_then(|pi| pi.column_index(rg_idx, col_idx))
                        .cloned(),
                    offset_index: page_index
                        .and_then(|pi| pi.offset_index(rg_idx, col_idx))
                        .cloned(),
                };
                rg_out
                    .append_column(input, result)
                    .map_err(|source| OutputError::Parquet {
                        path: self.temp_path.clone(),
                        source,
                    })?;
            }
            rg_out.close().map_err(|source| OutputError::Parquet {
                path: self.temp_path.clone(),
                source,
            })?;
            rows += rg.num_rows() as u64;
        }
        self.rows += rows;
        Ok(rows)
    }

    /// Adds footer metadata known only at the end (a run summary).
    pub fn append_metadata(&mut self, key: &str, value: String) {
        match self.writer.as_mut() {
            Some(w) => w.append_key_value_metadata(KeyValue::new(key.to_string(), value)),
            None => self.metadata.push((key.to_string(), value)),
        }
    }

    /// Closes the file, fsyncs it, renames it into place and fsyncs the directory.
    pub fn finish(self) -> Result<PathBuf, OutputError> {
        self.finish_with_checksum().map(|(path, _)| path)
    }

    /// [`Self::finish`], also returning the whole file's `CRC LEN` checksum
    /// ([`quarter_sweep_io::CHECKSUM_SUFFIX`]).
    pub fn finish_with_checksum(mut self) -> Result<(PathBuf, String), OutputError> {
        self.flush_encoded()?;
        let writer = self.writer.take().ok_or_else(|| {
            self.parquet_err(parquet::errors::ParquetError::General(
                "nothing to concatenate".into(),
            ))
        })?;
        let file = writer.into_inner().map_err(|e| self.parquet_err(e))?;
        let checksum = file.checksum();
        drop(file.into_inner());
        quarter_sweep_io::publish(&self.temp_path, &self.final_path)
            .map_err(OutputError::Publish)?;
        Ok((self.final_path.clone(), checksum))
    }
}

impl Drop for ParquetConcat {
    /// An unfinished concatenation removes its temporary file.
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.temp_path);
        }
    }
}
