//! The sweep dataset: one CSV row per design (`row`), written in chunks as they finish by one
//! locked writer (`writer`, `lock`), resumable after a kill (`progress`), published
//! atomically with a JSON manifest ([`super::manifest`]), never over an input or, without
//! `--force`, over an existing dataset (`files`).
//!
//! Files for an output `OUT`:
//! - `OUT.lock` — the advisory lock of the one process writing the dataset, with its pid;
//! - `OUT.partial` — the CSV being written (header, then every committed chunk);
//! - `OUT.progress.json` — the sidecar: committed byte length, each chunk's designs, length and
//!   SHA-256, the completed design indices, running counts, the backends of the rows and the
//!   identity (spec hash, case file hash, shard, header) a resume must match;
//! - at the end `OUT` (renamed from `OUT.partial`), `OUT.manifest.json` and the summary plot
//!   ([`plot_path`]); the sidecar and the lock go.
//!
//! A Parquet dataset (`OUT` ending in `.parquet`, `table`) is written the same way: its rows
//! go to the CSV working file `OUT.partial` chunk by chunk, with the same sidecar and resume;
//! once complete, that file is converted to `OUT.tmp` (typed columns, the manifest in the
//! metadata), renamed to `OUT`, and only then removed.
//!
//! A chunk is appended and fsynced before the sidecar (itself replaced atomically) records it,
//! so a kill loses at most the chunk in flight: a resume checks every committed chunk against
//! its checksum, truncates the partial file to the committed length and carries on with the
//! designs not yet recorded. Rows must arrive in ascending design order, which makes a resumed
//! file byte-identical to an uninterrupted one.

mod files;
mod lock;
mod columns;
#[cfg(feature = "parquet")]
mod parquet;
mod progress;
mod row;
mod table;
mod writer;

pub use files::{plot_path, WriteMode};
pub(crate) use files::check_output_location;
pub(crate) use files::refuse_existing_outputs;
pub use lock::{lock_path, OutputLock};
pub use row::{Backend, DesignResult, Flag};
pub use columns::{ColumnKind, Table, MANIFEST_KEY};
pub use table::Format;
pub(crate) use table::dataset_manifest;
pub(crate) use table::publish;
pub use writer::{DatasetWriter, RunIdentity, ABORT_AFTER_CHUNKS_VAR};
