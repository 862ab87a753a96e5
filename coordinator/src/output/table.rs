//! A column-oriented table written to one Parquet file (arrow-rs, snappy). Files are
//! written to `NAME.parquet.tmp`, synced, renamed into place and the folder synced, so a
//! reader never sees half a file and an interrupted write (or a full disk) leaves the
//! previous results intact.
//!
//! Provenance (lbsweep version, the parameters' fingerprint `model_fingerprint`, the command) goes into the Parquet
//! key–value metadata and on the Arrow schema's metadata, readable by DuckDB
//! (`parquet_kv_metadata`), pyarrow (`read_table(..).schema.metadata`) and Polars.

use std::collections::HashMap;
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::types::Float64Type;
use arrow_array::{Array, ArrayRef, BooleanArray, Float64Array, ListArray, RecordBatch, StringArray, UInt64Array};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

use super::durable;

/// One column's values.
#[derive(Debug, Clone)]
pub enum Column {
    F64(Vec<f64>),
    /// Nullable floats (None is written as null, e.g. τ_v before the first shedding).
    OptF64(Vec<Option<f64>>),
    U64(Vec<u64>),
    /// Nullable unsigned integers (e.g. the attractor id of a diverged run).
    OptU64(Vec<Option<u64>>),
    Bool(Vec<bool>),
    Str(Vec<String>),
    /// A list of floats per row (an orbit's Floquet multipliers).
    ListF64(Vec<Vec<f64>>),
}

impl Column {
    fn len(&self) -> usize {
        match self {
            Column::F64(v) => v.len(),
            Column::OptF64(v) => v.len(),
            Column::U64(v) => v.len(),
            Column::OptU64(v) => v.len(),
            Column::Bool(v) => v.len(),
            Column::Str(v) => v.len(),
            Column::ListF64(v) => v.len(),
        }
    }

    fn to_arrow(&self) -> (DataType, bool, ArrayRef) {
        match self {
            Column::F64(v) => (DataType::Float64, false, Arc::new(Float64Array::from(v.clone()))),
            Column::OptF64(v) => (DataType::Float64, true, Arc::new(Float64Array::from(v.clone()))),
            Column::U64(v) => (DataType::UInt64, false, Arc::new(UInt64Array::from(v.clone()))),
            Column::OptU64(v) => (DataType::UInt64, true, Arc::new(UInt64Array::from(v.clone()))),
            Column::Bool(v) => (DataType::Boolean, false, Arc::new(BooleanArray::from(v.clone()))),
            Column::Str(v) => (DataType::Utf8, false, Arc::new(StringArray::from(v.clone()))),
            Column::ListF64(v) => {
                let a = ListArray::from_iter_primitive::<Float64Type, _, _>(v.iter().map(|r| Some(r.iter().map(|x| Some(*x)))));
                (a.data_type().clone(), false, Arc::new(a))
            }
        }
    }
}

/// A named set of equal-length columns plus file metadata.
#[derive(Debug, Clone, Default)]
pub struct Table {
    columns: Vec<(String, Column)>,
    metadata: Vec<(String, String)>,
}

/// Failure to write a table.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error("column {name} has {len} rows, expected {expected}")]
    Ragged { name: String, len: usize, expected: usize },
    #[error("writing {path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error("encoding {path}: {source}")]
    Parquet { path: String, source: parquet::errors::ParquetError },
    #[error("arrow: {0}")]
    Arrow(#[from] arrow_schema::ArrowError),
    #[error("{path}: a piece with other columns than the first")]
    Schema { path: String },
    #[error("{path}: no rows were ever appended")]
    Empty { path: String },
}

impl Table {
    pub fn new() -> Self {
        Table::default()
    }

    pub fn column(mut self, name: impl Into<String>, c: Column) -> Self {
        self.columns.push((name.into(), c));
        self
    }

    pub fn push(&mut self, name: impl Into<String>, c: Column) {
        self.columns.push((name.into(), c));
    }

    pub fn meta(mut self, key: impl Into<String>, value: impl Into<String>) -> Self {
        self.metadata.push((key.into(), value.into()));
        self
    }

    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |(_, c)| c.len())
    }

    /// Writes the table to `path` atomically (temp file + rename), as one row group.
    pub fn write(&self, path: &Path) -> Result<(), TableError> {
        self.write_with(path, self.metadata.clone())
    }

    /// [`Table::write`] with the file metadata `metadata` (a sweep's, shared by its tables).
    pub fn write_with(&self, path: &Path, metadata: Vec<(String, String)>) -> Result<(), TableError> {
        let mut w = TableWriter::create(path, metadata);
        w.append(self)?;
        w.finish().map(|_| ())
    }

    /// The table as an Arrow batch whose schema carries `metadata`.
    fn to_batch(&self, metadata: &[(String, String)]) -> Result<RecordBatch, TableError> {
        let n = self.rows();
        let mut fields = Vec::with_capacity(self.columns.len());
        let mut arrays = Vec::with_capacity(self.columns.len());
        for (name, c) in &self.columns {
            if c.len() != n {
                return Err(TableError::Ragged { name: name.clone(), len: c.len(), expected: n });
            }
            let (dt, nullable, a) = c.to_arrow();
            fields.push(Field::new(name, dt, nullable));
            arrays.push(a);
        }
        // The key–value pairs go on the Arrow schema too: pyarrow's `read_table(..).schema
        // .metadata` and Polars read them there, DuckDB and `ParquetFile(..).metadata` from
        // the Parquet footer.
        let meta: HashMap<String, String> = metadata.iter().cloned().collect();
        let schema = Arc::new(Schema::new(fields).with_metadata(meta));
        Ok(RecordBatch::try_new(schema, arrays)?)
    }
}

/// A Parquet file written in pieces: each [`TableWriter::append`] becomes one row group
/// (so memory holds one piece, not the table), and [`TableWriter::finish`] syncs the
/// temporary and renames it into place. Dropped unfinished, it removes the temporary: a
/// reader never sees a partial table, and an interrupted write leaves the old one intact.
pub struct TableWriter {
    path: PathBuf,
    tmp: PathBuf,
    metadata: Vec<(String, String)>,
    writer: Option<ArrowWriter<File>>,
    schema: Option<Arc<Schema>>,
    rows: usize,
    finished: bool,
}

impl TableWriter {
    /// A writer of `path` whose file metadata (and Arrow schema metadata) is `metadata`.
    pub fn create(path: &Path, metadata: Vec<(String, String)>) -> TableWriter {
        let tmp = path.with_extension("parquet.tmp");
        TableWriter { path: path.to_path_buf(), tmp, metadata, writer: None, schema: None, rows: 0, finished: false }
    }

    fn display(&self) -> String {
        self.path.display().to_string()
    }

    /// Appends the rows of `t` as one row group; every piece must have the same columns.
    pub fn append(&mut self, t: &Table) -> Result<(), TableError> {
        let batch = t.to_batch(&self.metadata)?;
        let p = self.display();
        let perr = |source| TableError::Parquet { path: p.clone(), source };
        if self.writer.is_none() {
            let file = File::create(&self.tmp).map_err(|source| TableError::Io { path: p.clone(), source })?;
            let kv = self.metadata.iter().map(|(k, v)| KeyValue::new(k.clone(), v.clone())).collect();
            let props = WriterProperties::builder().set_compression(Compression::SNAPPY).set_key_value_metadata(Some(kv)).build();
            self.writer = Some(ArrowWriter::try_new(file, batch.schema(), Some(props)).map_err(perr)?);
            self.schema = Some(batch.schema());
        }
        if self.schema.as_ref().is_some_and(|s| s.fields() != batch.schema().fields()) {
            return Err(TableError::Schema { path: p.clone() });
        }
        let w = self.writer.as_mut().expect("created above");
        w.write(&batch).map_err(perr)?;
        w.flush().map_err(perr)?;
        self.rows += batch.num_rows();
        Ok(())
    }

    /// Closes the file, syncs it, renames it into place and syncs the folder; returns the
    /// rows written.
    pub fn finish(mut self) -> Result<usize, TableError> {
        let p = self.display();
        let io = |source| TableError::Io { path: p.clone(), source };
        let perr = |source| TableError::Parquet { path: p.clone(), source };
        let w = self.writer.take().ok_or_else(|| TableError::Empty { path: p.clone() })?;
        let file = w.into_inner().map_err(perr)?;
        file.sync_all().map_err(io)?;
        std::fs::rename(&self.tmp, &self.path).map_err(io)?;
        self.finished = true;
        durable::sync_parent(&self.path).map_err(io)?;
        Ok(self.rows)
    }
}

impl Drop for TableWriter {
    fn drop(&mut self) {
        // Unfinished (an error, a panic): the temporary goes; a finished one was renamed.
        if !self.finished {
            self.writer = None;
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// A float column value, or null where a run has none: NaN (and ±∞) never reach a table,
/// so `IS NULL` finds every missing value.
pub fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}
