//! The JSON manifest of a dataset, the file names around a dataset, and the crash-safe file
//! operations (synced writes, atomic renames) the writer and the merge share.

use std::collections::BTreeMap;
use std::ffi::OsString;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::shard::Shard;
use super::spec::SweepSpec;
use super::SweepError;

/// Row counts of a dataset (counted row by row by the dataset writer, `Counts::add`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Counts {
    /// Designs in the whole sweep.
    pub designs_total: usize,
    /// Rows in this dataset (its shard's designs, or all of them).
    pub designs: usize,
    /// Rows with at least one flag.
    pub flagged: usize,
    /// Rows flagged `refined`.
    pub refined: usize,
    /// Rows re-run with twice the modes (`modes_checked`).
    #[serde(default)]
    pub modes_checked: usize,
    /// Of those, rows whose flutter speed moved by > 2 % or whose mode changed (`modes_unconverged`).
    #[serde(default)]
    pub modes_unconverged: usize,
}

/// The JSON manifest written next to a dataset (`OUT.manifest.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Manifest {
    /// `barchain::VERSION` of the run.
    pub barchain_version: String,
    /// The spec as parsed.
    pub spec: SweepSpec,
    /// [`SweepSpec::spec_hash`] of `spec`.
    pub spec_hash: String,
    /// SHA-256 (hex) of the case file's bytes.
    pub case_sha256: String,
    /// The backend of the (last) run (`cpu`, `gpu`; a merge of parts that differ joins them
    /// with `+`).
    pub backend: String,
    /// Every backend that produced a row or ran a part of this dataset (over resumes and
    /// merged parts), sorted.
    #[serde(default)]
    pub backends: Vec<String>,
    /// The GPU adapter's name, if one was used.
    pub adapter: Option<String>,
    /// The shard this dataset holds ([`Shard::WHOLE`] for a complete or merged dataset).
    pub shard: Shard,
    /// Row counts, filled in by [`super::DatasetWriter::finish`] (or the merge).
    pub counts: Counts,
    /// Timings by phase, seconds: `total` and `evaluate` (wall clock), `write` (wall clock of
    /// the chunk writes), and by phase in worker-seconds (each worker's wall time in the phase,
    /// summed over workers: the CPU time when every worker has a core to itself, more when
    /// they share cores) `modes`, `screen`, `refine`, `gradient`, `modes_check` (the re-runs
    /// with twice the modes).
    pub timings_s: BTreeMap<String, f64>,
    /// Warnings about the spec against its case ([`SweepSpec::unscaled_axis_warnings`]), also
    /// printed when the run starts.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// Rates of this run: `designs_per_s` and `screen_eigenproblems_per_s` (over the wall time of
    /// the evaluation), `core_designs` (designs analysed by the stability core).
    #[serde(default)]
    pub throughput: BTreeMap<String, f64>,
    /// The case value of every swept field (what `scale = true` factors multiply), so that a
    /// plot can show factor axes; empty in manifests written before it was recorded.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub(crate) base_values: BTreeMap<String, f64>,
}

impl Manifest {
    /// A manifest for a run of `spec` on `backend` (hashing the spec and the case file); shard,
    /// counts and timings start empty.
    pub fn new(
        spec: &SweepSpec,
        backend: &str,
        adapter: Option<String>,
    ) -> Result<Manifest, SweepError> {
        Ok(Manifest {
            barchain_version: crate::VERSION.to_string(),
            spec: spec.clone(),
            spec_hash: spec.spec_hash()?,
            case_sha256: spec.case_sha256()?,
            backend: backend.to_string(),
            backends: vec![backend.to_string()],
            adapter,
            shard: Shard::WHOLE,
            counts: Counts::default(),
            timings_s: BTreeMap::new(),
            warnings: Vec::new(),
            throughput: BTreeMap::new(),
            base_values: BTreeMap::new(),
        })
    }

    /// Reads a manifest file.
    pub fn read(path: &Path) -> Result<Manifest, SweepError> {
        let text = std::fs::read_to_string(path).map_err(io(path, "read the manifest"))?;
        serde_json::from_str(&text).map_err(|e| SweepError::Dataset {
            path: path.to_path_buf(),
            message: format!("not a barchain sweep manifest: {e}"),
        })
    }

    /// Adds `backends` to [`Manifest::backends`], keeping it sorted and without repeats.
    pub(crate) fn add_backends(&mut self, backends: impl IntoIterator<Item = String>) {
        self.backends.extend(backends);
        self.backends.sort_unstable();
        self.backends.dedup();
    }

    /// Writes the manifest to `path` atomically.
    pub(crate) fn write(&self, path: &Path) -> Result<(), SweepError> {
        let mut json = serde_json::to_vec_pretty(self).map_err(|e| SweepError::Dataset {
            path: path.to_path_buf(),
            message: format!("cannot serialise the manifest: {e}"),
        })?;
        json.push(b'\n');
        write_atomically(path, &json)
    }
}

/// `OUT` with `suffix` appended to its file name.
pub(crate) fn with_suffix(out: &Path, suffix: &str) -> PathBuf {
    let mut name = OsString::from(out.as_os_str());
    name.push(suffix);
    PathBuf::from(name)
}

/// Where the manifest of dataset `out` lives: `OUT.manifest.json`.
pub fn manifest_path(out: &Path) -> PathBuf {
    with_suffix(out, ".manifest.json")
}

/// Where dataset `out` is written until it is complete: `OUT.partial`.
pub fn partial_path(out: &Path) -> PathBuf {
    with_suffix(out, ".partial")
}

/// Where the progress sidecar of dataset `out` lives: `OUT.progress.json`.
pub fn progress_path(out: &Path) -> PathBuf {
    with_suffix(out, ".progress.json")
}

/// Maps an I/O error on `path` to [`SweepError::Io`].
pub(crate) fn io<'a>(
    path: &'a Path,
    action: &'a str,
) -> impl FnOnce(std::io::Error) -> SweepError + 'a {
    move |source| SweepError::Io {
        path: path.to_path_buf(),
        action: action.to_string(),
        source,
    }
}

/// Writes `bytes` to `path` through a synced temporary file and a rename.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    let tmp = with_suffix(path, ".tmp");
    let mut file = File::create(&tmp).map_err(io(&tmp, "create"))?;
    file.write_all(bytes).map_err(io(&tmp, "write"))?;
    file.sync_all().map_err(io(&tmp, "sync"))?;
    rename_into_place(&tmp, path)
}

/// Renames `from` to `to` and syncs the folder, so the new name survives a crash.
pub(crate) fn rename_into_place(from: &Path, to: &Path) -> Result<(), SweepError> {
    std::fs::rename(from, to).map_err(io(from, "rename into place"))?;
    let dir = match to.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    // Folders cannot be opened for syncing on every platform; the rename itself is done.
    if let Ok(handle) = File::open(dir) {
        handle.sync_all().map_err(io(dir, "sync the folder"))?;
    }
    Ok(())
}
