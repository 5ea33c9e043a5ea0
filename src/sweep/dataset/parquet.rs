//! Parquet datasets (feature `parquet`): written from the CSV working file once a dataset is
//! complete, read back as the CSV's text cells.
//!
//! Columns are typed by [`column_kind`]: INT64 for `design` and `crossings`, nullable DOUBLE for
//! every number (null where the CSV cell is empty), UTF-8 strings for `status` and `backend`
//! and a nullable one for `flutter_mode`. The manifest JSON is in the file's key-value metadata
//! under [`MANIFEST_KEY`]. Row groups hold [`ROW_GROUP_ROWS`] rows; pages are Snappy-compressed.
//! Reading a value back gives the CSV's cell exactly (numbers in their shortest round-trip form).

use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use parquet::basic::{Compression, LogicalType, Repetition, Type as Physical};
use parquet::column::writer::ColumnWriter;
use parquet::data_type::ByteArray;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::record::Field;
use parquet::schema::types::Type;

use super::row::number;
use super::columns::{column_kind, ColumnKind, Table, MANIFEST_KEY};
use crate::sweep::manifest::{io, Manifest};
use crate::sweep::SweepError;

/// Rows per row group of a written file.
pub(crate) const ROW_GROUP_ROWS: usize = 65_536;

fn failure(path: &Path) -> impl Fn(String) -> SweepError + '_ {
    move |message| SweepError::Dataset { path: path.to_path_buf(), message }
}

/// The schema of a dataset with `header`.
fn schema(header: &[String], path: &Path) -> Result<Arc<Type>, SweepError> {
    let fail = failure(path);
    let fields = header
        .iter()
        .map(|name| {
            let (physical, repetition, logical) = match column_kind(name) {
                ColumnKind::Integer => (Physical::INT64, Repetition::REQUIRED, None),
                ColumnKind::Float => (Physical::DOUBLE, Repetition::OPTIONAL, None),
                ColumnKind::Text => (Physical::BYTE_ARRAY, Repetition::REQUIRED, Some(LogicalType::String)),
                ColumnKind::Label => (Physical::BYTE_ARRAY, Repetition::OPTIONAL, Some(LogicalType::String)),
            };
            Type::primitive_type_builder(name, physical)
                .with_repetition(repetition)
                .with_logical_type(logical)
                .build()
                .map(Arc::new)
                .map_err(|e| fail(format!("column {name:?}: {e}")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let schema = Type::group_type_builder("barchain_dataset").with_fields(fields).build();
    schema.map(Arc::new).map_err(|e| fail(format!("schema: {e}")))
}

/// One column's values of a row group being assembled (definition levels: 1 present, 0 null).
enum Column {
    Integer(Vec<i64>),
    Float(Vec<f64>, Vec<i16>),
    Text(Vec<ByteArray>, Vec<i16>),
}

impl Column {
    fn new(kind: ColumnKind) -> Column {
        match kind {
            ColumnKind::Integer => Column::Integer(Vec::new()),
            ColumnKind::Float => Column::Float(Vec::new(), Vec::new()),
            ColumnKind::Text | ColumnKind::Label => Column::Text(Vec::new(), Vec::new()),
        }
    }

    /// Adds the CSV cell `text` (row `row`, column `name`).
    fn push(&mut self, text: &str, nullable: bool, row: usize, name: &str) -> Result<(), String> {
        let bad = |what: &str| format!("row {row}, column {name}: {text:?} is not {what}");
        match self {
            Column::Integer(values) => values.push(text.parse().map_err(|_| bad("an integer"))?),
            Column::Float(values, levels) => {
                levels.push(i16::from(!text.is_empty()));
                if !text.is_empty() {
                    values.push(text.parse().map_err(|_| bad("a number"))?);
                }
            }
            Column::Text(values, levels) => {
                let present = !(nullable && text.is_empty());
                levels.push(i16::from(present));
                if present {
                    values.push(ByteArray::from(text));
                }
            }
        }
        Ok(())
    }

    /// Writes the values into the row group's column writer and empties them.
    fn write(&mut self, writer: &mut ColumnWriter<'_>, nullable: bool) -> parquet::errors::Result<()> {
        let levels = |levels: &[i16]| if nullable { Some(levels.to_vec()) } else { None };
        match (self, writer) {
            (Column::Integer(values), ColumnWriter::Int64ColumnWriter(w)) => {
                w.write_batch(values, None, None)?;
                values.clear();
            }
            (Column::Float(values, defs), ColumnWriter::DoubleColumnWriter(w)) => {
                w.write_batch(values, Some(defs), None)?;
                values.clear();
                defs.clear();
            }
            (Column::Text(values, defs), ColumnWriter::ByteArrayColumnWriter(w)) => {
                w.write_batch(values, levels(defs).as_deref(), None)?;
                values.clear();
                defs.clear();
            }
            _ => return Err(parquet::errors::ParquetError::General("column type differs from the schema".into())),
        }
        Ok(())
    }
}

/// Writes `table` (the CSV working file of a complete dataset) as a Parquet file at `dest`,
/// with `manifest` in its metadata, and syncs it.
pub(crate) fn write(table: Table, dest: &Path, manifest: &Manifest) -> Result<(), SweepError> {
    let fail = failure(dest);
    let json = serde_json::to_string(manifest).map_err(|e| fail(format!("cannot serialise the manifest: {e}")))?;
    let properties = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_created_by(format!("barchain {}", crate::VERSION))
        .set_key_value_metadata(Some(vec![KeyValue::new(MANIFEST_KEY.to_string(), json)]))
        .build();
    let file = File::create(dest).map_err(io(dest, "create"))?;
    let written = |e: parquet::errors::ParquetError| fail(format!("cannot write Parquet: {e}"));
    let mut writer = SerializedFileWriter::new(file, schema(&table.header, dest)?, Arc::new(properties)).map_err(written)?;
    let kinds: Vec<ColumnKind> = table.header.iter().map(|name| column_kind(name)).collect();
    let nullable = |kind: ColumnKind| matches!(kind, ColumnKind::Float | ColumnKind::Label);
    let mut columns: Vec<Column> = kinds.iter().map(|&kind| Column::new(kind)).collect();
    let flush = |columns: &mut [Column], writer: &mut SerializedFileWriter<File>| -> Result<(), SweepError> {
        let mut group = writer.next_row_group().map_err(written)?;
        for (column, &kind) in columns.iter_mut().zip(&kinds) {
            let Some(mut out) = group.next_column().map_err(written)? else { break };
            column.write(out.untyped(), nullable(kind)).map_err(written)?;
            out.close().map_err(written)?;
        }
        group.close().map_err(written)?;
        Ok(())
    };
    let mut pending = 0;
    for (line, row) in table.rows.enumerate() {
        let row = row?;
        if row.len() != kinds.len() {
            return Err(fail(format!("row {} has {} cells for {} columns", line + 1, row.len(), kinds.len())));
        }
        for ((column, cell), (&kind, name)) in columns.iter_mut().zip(&row).zip(kinds.iter().zip(&table.header)) {
            column.push(cell, nullable(kind), line + 1, name).map_err(&fail)?;
        }
        pending += 1;
        if pending == ROW_GROUP_ROWS {
            flush(&mut columns, &mut writer)?;
            pending = 0;
        }
    }
    if pending > 0 {
        flush(&mut columns, &mut writer)?;
    }
    let file = writer.into_inner().map_err(written)?;
    file.sync_all().map_err(io(dest, "sync"))
}

/// The CSV text of one Parquet value.
fn cell(field: &Field) -> String {
    match field {
        Field::Null => String::new(),
        Field::Double(x) => number(*x),
        Field::Long(n) => n.to_string(),
        Field::Str(text) => text.clone(),
        other => other.to_string(),
    }
}

/// Opens the Parquet dataset `path` as a [`Table`].
pub(crate) fn table(path: &Path) -> Result<Table, SweepError> {
    let reader = open(path)?;
    let header = reader.metadata().file_metadata().schema_descr().columns().iter().map(|c| c.name().to_string()).collect();
    let owned = path.to_path_buf();
    let rows = reader.into_iter().enumerate().map(move |(line, row)| {
        row.map(|row| row.get_column_iter().map(|(_, field)| cell(field)).collect())
            .map_err(|e| SweepError::Dataset { path: owned.clone(), message: format!("unreadable row {}: {e}", line + 1) })
    });
    Ok(Table { header, rows: Box::new(rows) })
}

fn open(path: &Path) -> Result<SerializedFileReader<File>, SweepError> {
    let file = File::open(path).map_err(io(path, "open"))?;
    SerializedFileReader::new(file).map_err(|e| failure(path)(format!("not a readable Parquet file: {e}")))
}

/// The manifest stored in the metadata of the Parquet dataset `path`.
pub(crate) fn read_manifest(path: &Path) -> Result<Manifest, SweepError> {
    let fail = failure(path);
    let reader = open(path)?;
    let metadata = reader.metadata().file_metadata().key_value_metadata();
    let json = metadata
        .and_then(|pairs| pairs.iter().find(|kv| kv.key == MANIFEST_KEY))
        .and_then(|kv| kv.value.clone())
        .ok_or_else(|| fail(format!("has no {MANIFEST_KEY:?} entry in its metadata: not a barchain dataset")))?;
    serde_json::from_str(&json).map_err(|e| fail(format!("its {MANIFEST_KEY:?} metadata is not a barchain manifest: {e}")))
}
