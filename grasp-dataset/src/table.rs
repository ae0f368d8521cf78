//! The Parquet layout of the rows: one column per field of [`GraspRow`], one float column per
//! metric, the simulation columns null where a batch does not simulate; the configuration in
//! the file's key-value metadata.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::types::Float64Type;
use arrow_array::{
    ArrayRef, BooleanArray, FixedSizeListArray, Float64Array, RecordBatch, StringArray, UInt32Array,
};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

use crate::{DatasetError, GraspRow};

/// The simulation columns, after the metric columns.
pub const SIM_COLUMNS: [&str; 8] = [
    "sim_trials",
    "sim_valid",
    "sim_successes",
    "sim_rate",
    "sim_approach_collision",
    "sim_no_grip",
    "sim_drop_during_lift",
    "sim_drop_during_shake",
];

fn list(name: &str, n: i32) -> Field {
    let item = Arc::new(Field::new("item", DataType::Float64, true));
    Field::new(name, DataType::FixedSizeList(item, n), false)
}

/// The rows' schema for score columns named `metrics`.
pub fn schema(metrics: &[&str]) -> SchemaRef {
    let mut fields = vec![
        Field::new("object_id", DataType::Utf8, false),
        Field::new("mesh_sha256", DataType::Utf8, false),
        Field::new("scale", DataType::Float64, false),
        Field::new("mass", DataType::Float64, false),
        Field::new("planned", DataType::Boolean, false),
        Field::new("rank", DataType::UInt32, true),
        list("X_OG", 16),
        list("contacts", 6),
        list("normals", 6),
        Field::new("width", DataType::Float64, false),
        Field::new("roll", DataType::Float64, false),
    ];
    fields.extend(
        metrics
            .iter()
            .map(|m| Field::new(*m, DataType::Float64, true)),
    );
    for c in SIM_COLUMNS {
        let t = if c == "sim_rate" {
            DataType::Float64
        } else {
            DataType::UInt32
        };
        fields.push(Field::new(c, t, true));
    }
    Arc::new(Schema::new(fields))
}

fn u32_of(v: usize) -> u32 {
    // Counts of trials and ranks stay far below 2^32.
    u32::try_from(v).unwrap_or(u32::MAX)
}

fn lists<const N: usize>(rows: &[GraspRow], f: impl Fn(&GraspRow) -> &[f64; N]) -> ArrayRef {
    Arc::new(
        FixedSizeListArray::from_iter_primitive::<Float64Type, _, _>(
            rows.iter()
                .map(|r| Some(f(r).iter().map(|&v| Some(v)).collect::<Vec<_>>())),
            N as i32,
        ),
    )
}

/// The rows as one record batch of [`schema`]`(metrics)`.
///
/// # Errors
/// [`DatasetError::Invalid`] when a row's score count is not `metrics.len()`.
pub fn record_batch(rows: &[GraspRow], metrics: &[&str]) -> Result<RecordBatch, DatasetError> {
    if let Some(r) = rows.iter().find(|r| r.scores.len() != metrics.len()) {
        return Err(DatasetError::Invalid {
            field: "row scores",
            expected: "one per metric column",
            got: format!("{} scores for {} metrics", r.scores.len(), metrics.len()),
        });
    }
    let f64s = |f: &dyn Fn(&GraspRow) -> f64| -> ArrayRef {
        Arc::new(Float64Array::from_iter_values(rows.iter().map(f)))
    };
    let mut columns: Vec<ArrayRef> = vec![
        Arc::new(StringArray::from_iter_values(
            rows.iter().map(|r| &r.object_id),
        )),
        Arc::new(StringArray::from_iter_values(
            rows.iter().map(|r| &r.mesh_sha256),
        )),
        f64s(&|r| r.scale),
        f64s(&|r| r.mass_kg),
        Arc::new(BooleanArray::from_iter(
            rows.iter().map(|r| Some(r.planned_rank.is_some())),
        )),
        Arc::new(UInt32Array::from_iter(
            rows.iter().map(|r| r.planned_rank.map(u32_of)),
        )),
        lists(rows, |r| &r.X_OG),
        lists(rows, |r| &r.contacts),
        lists(rows, |r| &r.normals),
        f64s(&|r| r.width),
        f64s(&|r| r.roll),
    ];
    for k in 0..metrics.len() {
        columns.push(Arc::new(Float64Array::from_iter(
            rows.iter().map(|r| r.scores[k]),
        )));
    }
    let count = |f: &dyn Fn(&crate::SimLabel) -> usize| -> ArrayRef {
        Arc::new(UInt32Array::from_iter(
            rows.iter().map(|r| r.sim.as_ref().map(|s| u32_of(f(s)))),
        ))
    };
    columns.push(count(&|s| s.trials));
    columns.push(count(&|s| s.valid));
    columns.push(count(&|s| s.successes));
    columns.push(Arc::new(Float64Array::from_iter(
        rows.iter().map(|r| r.sim.as_ref().and_then(|s| s.rate)),
    )));
    for k in 0..4 {
        columns.push(count(&|s| s.failures[k]));
    }
    RecordBatch::try_new(schema(metrics), columns).map_err(|e| DatasetError::Invalid {
        field: "rows",
        expected: "columns of the schema",
        got: e.to_string(),
    })
}

/// A Parquet file being written: rows are appended object by object and flushed in row
/// groups, so a worker's memory does not grow with the number of objects.
pub struct ParquetSink {
    writer: ArrowWriter<File>,
    metrics: Vec<&'static str>,
    path: PathBuf,
}

/// Rows per row group: a few thousand grasps, a few megabytes buffered.
const ROW_GROUP_ROWS: usize = 8192;

impl ParquetSink {
    /// Creates `path` for rows with score columns `metrics`, `metadata` as the file's
    /// key-value metadata.
    ///
    /// # Errors
    /// [`DatasetError::Io`] or [`DatasetError::Parquet`] when the file cannot be created.
    pub fn create(
        path: &Path,
        metrics: Vec<&'static str>,
        metadata: Vec<(String, String)>,
    ) -> Result<Self, DatasetError> {
        let file = File::create(path).map_err(|source| DatasetError::Io {
            action: "create",
            path: path.to_path_buf(),
            source,
        })?;
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
            .set_key_value_metadata(Some(
                metadata
                    .into_iter()
                    .map(|(k, v)| KeyValue::new(k, v))
                    .collect(),
            ))
            .build();
        let writer = ArrowWriter::try_new(file, schema(&metrics), Some(props))
            .map_err(|e| parquet_error(path, e))?;
        Ok(Self {
            writer,
            metrics,
            path: path.to_path_buf(),
        })
    }

    /// Appends rows.
    ///
    /// # Errors
    /// [`DatasetError::Parquet`] when the writer fails, [`DatasetError::Invalid`] for rows
    /// of another metric count.
    pub fn append(&mut self, rows: &[GraspRow]) -> Result<(), DatasetError> {
        if rows.is_empty() {
            return Ok(());
        }
        let batch = record_batch(rows, &self.metrics)?;
        self.writer
            .write(&batch)
            .map_err(|e| parquet_error(&self.path, e))
    }

    /// Writes the footer and closes the file.
    ///
    /// # Errors
    /// [`DatasetError::Parquet`] when the footer cannot be written.
    pub fn finish(self) -> Result<(), DatasetError> {
        let path = self.path;
        self.writer
            .close()
            .map(|_| ())
            .map_err(|e| parquet_error(&path, e))
    }
}

fn parquet_error(path: &Path, e: parquet::errors::ParquetError) -> DatasetError {
    DatasetError::Parquet {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}
