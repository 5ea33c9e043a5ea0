//! A dataset file whatever its format: CSV (the default) or Parquet (`OUT.parquet`, feature
//! `parquet`). The format of an output follows its extension; the format of an existing file is
//! read from its first bytes. Rows are read as the text cells of the CSV form (Parquet values are
//! written back in the CSV's round-trip form), so that the merge, the plots and the tests treat
//! both formats alike, and publishing a finished dataset converts its CSV working file.

use std::fs::File;
use std::io::Read;
use std::path::Path;

use crate::sweep::manifest::{rename_into_place, with_suffix, Manifest};
use super::columns::Table;
use crate::sweep::SweepError;

/// The file format of a dataset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// Comma-separated text, one header line (the default).
    Csv,
    /// Apache Parquet with typed, nullable columns and the manifest in its metadata.
    Parquet,
}

impl Format {
    /// The format a dataset written to `path` gets: Parquet for a `.parquet` extension, else CSV.
    pub fn of_output(path: &Path) -> Format {
        match path.extension().and_then(|e| e.to_str()) {
            Some(ext) if ext.eq_ignore_ascii_case("parquet") => Format::Parquet,
            _ => Format::Csv,
        }
    }

    /// The format of the existing file `path`: Parquet when it starts with `PAR1`, else CSV.
    pub fn of_file(path: &Path) -> Result<Format, SweepError> {
        let mut magic = [0u8; 4];
        let mut file = File::open(path).map_err(crate::sweep::manifest::io(path, "open the dataset"))?;
        let read = file.read(&mut magic).map_err(crate::sweep::manifest::io(path, "read the dataset"))?;
        Ok(if read == 4 && &magic == b"PAR1" { Format::Parquet } else { Format::Csv })
    }

    /// The extension of the format's files, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Parquet => "parquet",
        }
    }
}

impl Table {
    /// Opens the dataset `path` (its format read from the file, [`Format::of_file`]).
    pub fn open(path: &Path) -> Result<Table, SweepError> {
        match Format::of_file(path)? {
            Format::Csv => csv_table(path),
            Format::Parquet => parquet_table(path),
        }
    }

    /// The position of column `name`, or an error naming the columns there are.
    pub fn column(&self, path: &Path, name: &str) -> Result<usize, SweepError> {
        self.header.iter().position(|h| h == name).ok_or_else(|| SweepError::Dataset {
            path: path.to_path_buf(),
            message: format!("has no column {name:?} (its columns: {})", self.header.join(", ")),
        })
    }
}

fn csv_table(path: &Path) -> Result<Table, SweepError> {
    let fail = |message: String| SweepError::Dataset { path: path.to_path_buf(), message };
    let mut reader = csv::Reader::from_path(path).map_err(|e| fail(format!("cannot open: {e}")))?;
    let header = reader.headers().map_err(|e| fail(format!("unreadable header: {e}")))?.iter().map(String::from).collect();
    let owned = path.to_path_buf();
    let rows = reader.into_records().enumerate().map(move |(line, record)| {
        record.map(|r| r.iter().map(String::from).collect()).map_err(|e| SweepError::Dataset {
            path: owned.clone(),
            message: format!("unreadable row {}: {e}", line + 1),
        })
    });
    Ok(Table { header, rows: Box::new(rows) })
}

#[cfg(feature = "parquet")]
fn parquet_table(path: &Path) -> Result<Table, SweepError> {
    super::parquet::table(path)
}

#[cfg(not(feature = "parquet"))]
fn parquet_table(path: &Path) -> Result<Table, SweepError> {
    Err(no_parquet(path))
}

/// The refusal of a Parquet dataset by a build without the `parquet` feature.
#[cfg(not(feature = "parquet"))]
pub(crate) fn no_parquet(path: &Path) -> SweepError {
    SweepError::Output {
        path: path.to_path_buf(),
        message: "Parquet datasets need barchain built with the cargo feature `parquet` (this build has none): rebuild with it, or use a .csv dataset".into(),
    }
}

/// The manifest of the dataset `path`: `PATH.manifest.json`, else (a Parquet dataset without
/// one beside it) the one in its metadata.
pub(crate) fn dataset_manifest(path: &Path) -> Result<Manifest, SweepError> {
    let beside = crate::sweep::manifest::manifest_path(path);
    if beside.exists() || Format::of_file(path)? == Format::Csv {
        return Manifest::read(&beside);
    }
    parquet_manifest(path)
}

#[cfg(feature = "parquet")]
fn parquet_manifest(path: &Path) -> Result<Manifest, SweepError> {
    super::parquet::read_manifest(path)
}

#[cfg(not(feature = "parquet"))]
fn parquet_manifest(path: &Path) -> Result<Manifest, SweepError> {
    Err(no_parquet(path))
}

/// Where a Parquet dataset is assembled before its rename into place: `OUT.tmp`.
pub(crate) fn assembly_path(out: &Path) -> std::path::PathBuf {
    with_suffix(out, ".tmp")
}

/// Publishes the complete CSV working file `partial` as the dataset `out`: renamed for CSV;
/// for Parquet converted (with `manifest` in the metadata) to `OUT.tmp`, renamed into place,
/// and only then `partial` removed, so that a crash at any point leaves the rows on disk.
pub(crate) fn publish(partial: &Path, out: &Path, manifest: &Manifest) -> Result<(), SweepError> {
    match Format::of_output(out) {
        Format::Csv => rename_into_place(partial, out),
        Format::Parquet => publish_parquet(partial, out, manifest),
    }
}

#[cfg(feature = "parquet")]
fn publish_parquet(partial: &Path, out: &Path, manifest: &Manifest) -> Result<(), SweepError> {
    let assembly = assembly_path(out);
    super::parquet::write(csv_table(partial)?, &assembly, manifest)?;
    rename_into_place(&assembly, out)?;
    std::fs::remove_file(partial).map_err(crate::sweep::manifest::io(partial, "remove the CSV working file"))
}

#[cfg(not(feature = "parquet"))]
fn publish_parquet(_partial: &Path, out: &Path, _manifest: &Manifest) -> Result<(), SweepError> {
    Err(no_parquet(out))
}

/// Refuses, before anything is computed, a Parquet output in a build without Parquet support.
pub(super) fn check_format_supported(out: &Path) -> Result<(), SweepError> {
    #[cfg(not(feature = "parquet"))]
    if Format::of_output(out) == Format::Parquet {
        return Err(no_parquet(out));
    }
    let _ = out;
    Ok(())
}
