//! The columns of a dataset as both formats type them, and a dataset read as text cells
//! (shared by the CSV and Parquet readers, [`super::table`]).

use crate::sweep::SweepError;

/// The key of the manifest JSON in a Parquet dataset's key-value metadata.
pub const MANIFEST_KEY: &str = "barchain.manifest";

/// What a dataset column holds, which is its Parquet type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnKind {
    /// A count or index (`design`, `crossings`): INT64, never empty.
    Integer,
    /// A number (swept values, results, gradients): nullable DOUBLE, null where the CSV is empty.
    Float,
    /// Text (`status`, `backend`; `status` is `""` for no flag): UTF-8 string, never null.
    Text,
    /// A mode label (`flutter_mode`): nullable UTF-8 string, null where there is no flutter.
    Label,
}

/// The kind of the dataset column `name` (every column not named here is a number).
#[cfg(feature = "parquet")]
pub(crate) fn column_kind(name: &str) -> ColumnKind {
    match name {
        "design" | "crossings" => ColumnKind::Integer,
        "status" | "backend" => ColumnKind::Text,
        "flutter_mode" => ColumnKind::Label,
        _ => ColumnKind::Float,
    }
}

/// The header and rows (as CSV text cells) of a dataset file of either format.
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// The rows, in file order; each has one cell per column.
    pub rows: Box<dyn Iterator<Item = Result<Vec<String>, SweepError>>>,
}

