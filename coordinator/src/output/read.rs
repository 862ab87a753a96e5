//! Reading Parquet tables back (for `lbsweep plot` and `lbsweep inspect`): whole columns
//! by name, nulls as NaN / None, with errors naming the file and the column.

use std::fs::File;
use std::path::Path;

use arrow_array::{Array, BooleanArray, Float64Array, ListArray, RecordBatch, RecordBatchReader, StringArray, UInt64Array};
use arrow_schema::SchemaRef;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

/// What a Parquet file's footer says: its schema, key–value metadata and row count.
pub struct Footer {
    pub schema: SchemaRef,
    pub metadata: Vec<(String, String)>,
    pub rows: i64,
}

/// A table read into memory.
pub struct ReadTable {
    pub path: String,
    pub schema: SchemaRef,
    pub metadata: Vec<(String, String)>,
    batches: Vec<RecordBatch>,
}

impl ReadTable {
    pub fn open(path: &Path) -> Result<ReadTable, String> {
        Self::open_columns(path, None)
    }

    /// Only the columns named (all with None): a million-row runs table holds ~60 columns,
    /// of which a figure needs a few.
    pub fn open_columns(path: &Path, columns: Option<&[&str]>) -> Result<ReadTable, String> {
        let p = path.display().to_string();
        let file = File::open(path).map_err(|e| format!("{p}: {e}"))?;
        let b = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| format!("{p}: not a readable Parquet file ({e})"))?;
        let metadata = b
            .metadata()
            .file_metadata()
            .key_value_metadata()
            .map(|kv| kv.iter().map(|k| (k.key.clone(), k.value.clone().unwrap_or_default())).collect())
            .unwrap_or_default();
        let b = match columns {
            None => b,
            Some(cols) => {
                let fields = b.parquet_schema().root_schema().get_fields();
                let mut roots = Vec::new();
                for c in cols {
                    roots.push(fields.iter().position(|f| f.name() == *c).ok_or_else(|| format!("{p}: no column {c}"))?);
                }
                let mask = parquet::arrow::ProjectionMask::roots(b.parquet_schema(), roots);
                b.with_projection(mask)
            }
        };
        let reader = b.build().map_err(|e| format!("{p}: {e}"))?;
        let schema = reader.schema();
        let batches = reader.collect::<Result<Vec<_>, _>>().map_err(|e| format!("{p}: {e}"))?;
        Ok(ReadTable { path: p, schema, metadata, batches })
    }

    /// The schema, key–value metadata and row count of a Parquet file, from its footer
    /// alone (no data is read).
    pub fn footer(path: &Path) -> Result<Footer, String> {
        let p = path.display().to_string();
        let file = File::open(path).map_err(|e| format!("{p}: {e}"))?;
        let b = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| format!("{p}: not a readable Parquet file ({e})"))?;
        let meta = b.metadata().file_metadata();
        let kv = meta
            .key_value_metadata()
            .map(|kv| kv.iter().map(|k| (k.key.clone(), k.value.clone().unwrap_or_default())).collect())
            .unwrap_or_default();
        Ok(Footer { schema: b.schema().clone(), metadata: kv, rows: meta.num_rows() })
    }

    /// The Arrow schema of a Parquet file, from its footer alone.
    pub fn schema_of(path: &Path) -> Result<SchemaRef, String> {
        let p = path.display().to_string();
        let file = File::open(path).map_err(|e| format!("{p}: {e}"))?;
        let b = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| format!("{p}: not a readable Parquet file ({e})"))?;
        Ok(b.schema().clone())
    }

    pub fn rows(&self) -> usize {
        self.batches.iter().map(|b| b.num_rows()).sum()
    }

    pub fn meta(&self, key: &str) -> Option<&str> {
        self.metadata.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    fn column<T: 'static>(&self, name: &str) -> Result<Vec<&T>, String> {
        self.batches
            .iter()
            .map(|b| {
                b.column_by_name(name)
                    .ok_or_else(|| format!("{}: no column {name}", self.path))?
                    .as_any()
                    .downcast_ref::<T>()
                    .ok_or_else(|| format!("{}: column {name} has an unexpected type", self.path))
            })
            .collect()
    }

    /// A column of lists of floats (an orbit's multipliers, its α at each return).
    pub fn list_f64(&self, name: &str) -> Result<Vec<Vec<f64>>, String> {
        let mut out = Vec::new();
        for a in self.column::<ListArray>(name)? {
            for i in 0..a.len() {
                let v = a.value(i);
                let v = v
                    .as_any()
                    .downcast_ref::<Float64Array>()
                    .ok_or_else(|| format!("{}: column {name} is not a list of floats", self.path))?;
                out.push((0..v.len()).map(|j| if v.is_null(j) { f64::NAN } else { v.value(j) }).collect());
            }
        }
        Ok(out)
    }

    pub fn f64(&self, name: &str) -> Result<Vec<f64>, String> {
        Ok(self
            .column::<Float64Array>(name)?
            .iter()
            .flat_map(|a| (0..a.len()).map(|i| if a.is_null(i) { f64::NAN } else { a.value(i) }))
            .collect())
    }

    pub fn u64(&self, name: &str) -> Result<Vec<Option<u64>>, String> {
        Ok(self
            .column::<UInt64Array>(name)?
            .iter()
            .flat_map(|a| (0..a.len()).map(|i| (!a.is_null(i)).then(|| a.value(i))))
            .collect())
    }

    pub fn bool(&self, name: &str) -> Result<Vec<bool>, String> {
        Ok(self.column::<BooleanArray>(name)?.iter().flat_map(|a| (0..a.len()).map(|i| a.value(i))).collect())
    }

    pub fn str(&self, name: &str) -> Result<Vec<String>, String> {
        Ok(self.column::<StringArray>(name)?.iter().flat_map(|a| (0..a.len()).map(|i| a.value(i).to_string())).collect())
    }
}

/// The key–value metadata of a Parquet file, from its footer alone (no data is read).
pub fn key_value_metadata(path: &Path) -> Result<Vec<(String, String)>, String> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let p = path.display().to_string();
    let file = File::open(path).map_err(|e| format!("{p}: {e}"))?;
    let r = SerializedFileReader::new(file).map_err(|e| format!("{p}: not a readable Parquet file ({e})"))?;
    Ok(r.metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kv| kv.iter().map(|k| (k.key.clone(), k.value.clone().unwrap_or_default())).collect())
        .unwrap_or_default())
}

/// The rows of `columns` of a Parquet file, one batch at a time (memory holds one batch
/// of those columns, whatever the size of the table).
pub fn for_each_batch(
    path: &Path,
    columns: &[&str],
    mut f: impl FnMut(&RecordBatch) -> Result<(), String>,
) -> Result<(), String> {
    use parquet::arrow::ProjectionMask;
    let p = path.display().to_string();
    let file = File::open(path).map_err(|e| format!("{p}: {e}"))?;
    let b = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| format!("{p}: not a readable Parquet file ({e})"))?;
    let schema = b.parquet_schema();
    let mut roots = Vec::new();
    for c in columns {
        let i = (0..schema.root_schema().get_fields().len())
            .find(|i| schema.root_schema().get_fields()[*i].name() == *c)
            .ok_or_else(|| format!("{p}: no column {c}"))?;
        roots.push(i);
    }
    let mask = ProjectionMask::roots(schema, roots);
    let reader = b.with_projection(mask).with_batch_size(65_536).build().map_err(|e| format!("{p}: {e}"))?;
    for batch in reader {
        f(&batch.map_err(|e| format!("{p}: {e}"))?)?;
    }
    Ok(())
}

/// Column `name` of a batch as a typed array.
pub fn column<'a, T: 'static>(b: &'a RecordBatch, name: &str) -> Result<&'a T, String> {
    b.column_by_name(name)
        .ok_or_else(|| format!("no column {name}"))?
        .as_any()
        .downcast_ref::<T>()
        .ok_or_else(|| format!("column {name} has an unexpected type"))
}
