//! The chunked, resumable, locked writer of one dataset.

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

use super::files::{check_output_location, refuse_existing_outputs, WriteMode};
use super::lock::OutputLock;
use super::progress::{continue_partial, start_partial, write_progress, ChunkRecord, Progress};
use super::row::{csv_bytes, header, DesignResult};
use crate::sweep::{setting_error, DesignSet, Designs, Shard};
use crate::sweep::manifest::{io, manifest_path, partial_path, progress_path, Counts, Manifest};
use crate::sweep::spec::SweepSpec;
use crate::sweep::SweepError;

/// The environment variable of the kill-simulation test hook (see [`DatasetWriter::open`]).
pub const ABORT_AFTER_CHUNKS_VAR: &str = "BARCHAIN_ABORT_AFTER_CHUNKS";

/// What a dataset is a part of: a resume must match it exactly.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunIdentity {
    /// [`SweepSpec::spec_hash`] of the sweep (the spec's content, wherever the file lies).
    pub spec_hash: String,
    /// [`SweepSpec::case_sha256`]: the case file's content.
    pub case_sha256: String,
    /// The shard this run evaluates.
    pub shard: Shard,
    /// Columns after the result columns: the spec's gradient columns (§G).
    pub(crate) gradient_columns: Vec<String>,
}

impl RunIdentity {
    /// The identity of `shard` of `spec`: its content hash and its case file's (read now).
    pub fn of(spec: &SweepSpec, shard: Shard) -> Result<RunIdentity, SweepError> {
        Ok(RunIdentity {
            spec_hash: spec.spec_hash()?,
            case_sha256: spec.case_sha256()?,
            shard,
            gradient_columns: crate::gradient::columns_of(spec.gradients().iter().map(String::as_str)),
        })
    }

    fn matches(&self, manifest: &Manifest) -> bool {
        manifest.spec_hash == self.spec_hash && manifest.case_sha256 == self.case_sha256 && manifest.shard == self.shard
    }
}

/// The chunked, resumable writer of one dataset (one shard, or the whole sweep). It holds the
/// output's lock ([`OutputLock`]) from [`DatasetWriter::open`] until it is dropped.
#[derive(Debug)]
pub struct DatasetWriter<'d> {
    out: PathBuf,
    partial: PathBuf,
    designs: &'d Designs,
    file: File,
    progress: Progress,
    abort_after_chunks: Option<usize>,
    chunks_this_run: usize,
    _lock: OutputLock,
}

impl<'d> DatasetWriter<'d> {
    /// [`DatasetWriter::open_with`] with `resume` only (no `--force`, no inputs to protect),
    /// after checking the output location and taking its lock.
    pub fn open(out: &Path, designs: &'d Designs, identity: RunIdentity, resume: bool) -> Result<Self, SweepError> {
        check_output_location(out, &[])?;
        let mode = WriteMode { resume, ..WriteMode::default() };
        Self::open_with(OutputLock::acquire(out)?, designs, identity, &mode)
    }

    /// Starts (or with `mode.resume`, continues) the dataset `lock.out()` for the designs of
    /// `identity.shard`. The caller has taken the output's lock ([`OutputLock::acquire`],
    /// refused while another process writes it) as soon as it knew the output, so that a second
    /// writer is refused before anything is computed; the output location is checked again
    /// (`check_output_location`) under the lock.
    ///
    /// Without `resume`, an existing `OUT.partial` is refused (it holds an interrupted run's
    /// work) unless `force`, which starts over. With `resume`, the partial file and its sidecar
    /// must belong to the same spec and case contents, shard and columns, and every committed
    /// chunk must match its checksum; rows past the last committed chunk are dropped. With
    /// `resume` and no partial file, a finished dataset of this identity gives
    /// [`SweepError::AlreadyComplete`]; otherwise a new dataset is started, so a requeued job
    /// can always pass `--resume`. A new dataset is refused where a dataset, manifest or plot
    /// exists, unless `force`.
    ///
    /// Test hook: when `BARCHAIN_ABORT_AFTER_CHUNKS=k` is set, the writer commits `k` chunks,
    /// then writes half of the next one and returns [`SweepError::Interrupted`], as a kill would.
    pub fn open_with(lock: OutputLock, designs: &'d Designs, identity: RunIdentity, mode: &WriteMode) -> Result<Self, SweepError> {
        let out = &lock.out().to_path_buf();
        let abort_after_chunks = match std::env::var(ABORT_AFTER_CHUNKS_VAR) {
            Ok(text) => Some(text.trim().parse::<usize>().map_err(|_| {
                setting_error(ABORT_AFTER_CHUNKS_VAR, &text, "must be a non-negative integer (chunks to commit before a simulated kill)")
            })?),
            Err(_) => None,
        };
        check_output_location(out, &mode.inputs)?;
        let partial = partial_path(out);
        let expected = Progress::new(
            identity.spec_hash.clone(),
            identity.case_sha256.clone(),
            identity.shard,
            header(designs.columns(), &identity.gradient_columns),
            designs.len(),
        );
        let (file, progress) = match (partial.exists(), mode.resume, mode.force) {
            (true, true, _) => continue_partial(out, &partial, expected)?,
            (true, false, true) => start_partial(out, &partial, expected)?,
            (true, false, false) => {
                return Err(SweepError::Dataset {
                    path: partial,
                    message: "exists from an interrupted run: pass --resume to continue it, or --force (or delete it) to start over".to_string(),
                })
            }
            (false, resume, force) => {
                if resume && finished(out, &identity) {
                    return Err(SweepError::AlreadyComplete { path: out.to_path_buf() });
                }
                refuse_existing_outputs(out, force)?;
                start_partial(out, &partial, expected)?
            }
        };
        Ok(DatasetWriter {
            out: out.to_path_buf(),
            partial,
            designs,
            file,
            progress,
            abort_after_chunks,
            chunks_this_run: 0,
            _lock: lock,
        })
    }

    /// Arms the kill-simulation hook directly, as `BARCHAIN_ABORT_AFTER_CHUNKS=chunks` does
    /// (for tests that cannot share the process environment).
    pub fn abort_after_chunks(mut self, chunks: usize) -> Self {
        self.abort_after_chunks = Some(chunks);
        self
    }

    /// The designs this writer writes.
    pub fn designs(&self) -> &'d Designs {
        self.designs
    }

    /// The shard this writer writes.
    pub fn shard(&self) -> Shard {
        self.progress.shard
    }

    /// The designs already written (by this run or an interrupted earlier one).
    pub fn completed_designs(&self) -> &DesignSet {
        &self.progress.completed
    }

    /// The designs of the shard not written yet, ascending.
    pub(crate) fn pending_designs(&self) -> impl Iterator<Item = usize> {
        let completed = self.progress.completed.clone();
        self.designs
            .shard(self.progress.shard)
            .filter(move |d| !completed.contains(*d))
    }

    /// Row counts so far, over every chunk written (before and after a resume).
    pub fn counts(&self) -> Counts {
        self.progress.counts
    }

    /// Appends one chunk of rows (ascending designs of this shard, above every row written so
    /// far), syncs it and records it (with its checksum) in the sidecar.
    pub fn write_chunk(&mut self, rows: &[DesignResult]) -> Result<(), SweepError> {
        let (Some(first), Some(last)) = (rows.first(), rows.last()) else {
            return Ok(());
        };
        let mut completed = self.progress.completed.clone();
        let mut counts = self.progress.counts;
        let mut records = Vec::with_capacity(rows.len());
        for row in rows {
            let misplaced = !self.progress.shard.contains(row.design) || !completed.push(row.design);
            if misplaced {
                return Err(SweepError::Dataset {
                    path: self.partial.clone(),
                    message: format!(
                        "row for design {} refused: rows must be designs of shard {}, ascending, each written once",
                        row.design, self.progress.shard
                    ),
                });
            }
            records.push(row.cells(&self.designs.values(row.design)?));
            counts.add(row);
        }
        let bytes = csv_bytes(records, &self.partial)?;
        if self.abort_after_chunks == Some(self.chunks_this_run) {
            self.file.write_all(&bytes[..bytes.len() / 2]).map_err(io(&self.partial, "write"))?;
            return Err(SweepError::Interrupted {
                path: self.partial.clone(),
                chunks: self.chunks_this_run,
            });
        }
        self.file.write_all(&bytes).map_err(io(&self.partial, "write"))?;
        self.file.sync_data().map_err(io(&self.partial, "sync"))?;
        self.progress.committed_bytes += bytes.len() as u64;
        self.progress.chunks.push(ChunkRecord::of(&bytes, first.design, last.design));
        self.progress.completed = completed;
        self.progress.counts = counts;
        self.progress.backends.extend(rows.iter().map(|row| row.backend));
        write_progress(&self.out, &self.progress)?;
        self.chunks_this_run += 1;
        Ok(())
    }

    /// Removes the partial file and its sidecar when no chunk was ever committed (a run that
    /// failed before computing anything must not block the next plain run); otherwise keeps
    /// them for `--resume`.
    pub(crate) fn discard_if_empty(self) -> Result<(), SweepError> {
        if self.progress.chunks.is_empty() {
            drop(self.file);
            std::fs::remove_file(&self.partial).map_err(io(&self.partial, "remove the empty partial file"))?;
            let sidecar = progress_path(&self.out);
            std::fs::remove_file(&sidecar).map_err(io(&sidecar, "remove the progress sidecar"))?;
        }
        Ok(())
    }

    /// Publishes the complete dataset: writes `OUT.manifest.json` (with this writer's shard,
    /// counts and every backend its rows name filled in), renames `OUT.partial` to `OUT` (or for
    /// a `.parquet` output converts it, [`super::Format`]) and removes the sidecar. Refused while designs of the shard are missing. Returns the
    /// manifest written.
    pub fn finish(self, mut manifest: Manifest) -> Result<Manifest, SweepError> {
        let shard = self.progress.shard;
        let expected = shard.len_of(self.designs.len());
        if self.progress.completed.len() != expected {
            return Err(SweepError::Dataset {
                path: self.partial,
                message: format!(
                    "{} of the {expected} designs of shard {shard} are written; run again with --resume to complete it",
                    self.progress.completed.len()
                ),
            });
        }
        if manifest.spec_hash != self.progress.spec_hash || manifest.case_sha256 != self.progress.case_sha256 {
            return Err(SweepError::Dataset {
                path: manifest_path(&self.out),
                message: format!(
                    "manifest spec/case hashes {}/{} differ from the dataset's {}/{}",
                    manifest.spec_hash, manifest.case_sha256, self.progress.spec_hash, self.progress.case_sha256
                ),
            });
        }
        manifest.shard = shard;
        manifest.counts = self.progress.counts;
        let mut backends: Vec<String> = self.progress.backends.iter().map(|b| b.as_str().to_string()).collect();
        backends.push(manifest.backend.clone());
        manifest.add_backends(backends);
        manifest.write(&manifest_path(&self.out))?;
        drop(self.file);
        super::publish(&self.partial, &self.out, &manifest)?;
        let sidecar = progress_path(&self.out);
        std::fs::remove_file(&sidecar).map_err(io(&sidecar, "remove the progress sidecar"))?;
        Ok(manifest)
    }
}

/// Whether `out` is a finished dataset (with its manifest) of this identity.
fn finished(out: &Path, identity: &RunIdentity) -> bool {
    out.is_file() && Manifest::read(&manifest_path(out)).is_ok_and(|m| identity.matches(&m))
}
