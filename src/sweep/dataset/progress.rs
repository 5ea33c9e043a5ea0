//! The progress sidecar (`OUT.progress.json`) and the partial file it vouches for: starting a
//! partial dataset, and checking one before a resume continues it (identity, header and the
//! SHA-256 of every committed chunk).

use std::collections::BTreeSet;
use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::Path;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::row::{csv_bytes, Backend};
use crate::sweep::{DesignSet, Shard};
use crate::sweep::manifest::{io, progress_path, write_atomically, Counts};
use crate::sweep::spec::hex;
use crate::sweep::SweepError;

/// One committed chunk: its designs, its length in the partial file and its SHA-256 (hex).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ChunkRecord {
    pub(crate) first_design: usize,
    pub(crate) last_design: usize,
    pub bytes: u64,
    pub(crate) sha256: String,
}

impl ChunkRecord {
    pub fn of(bytes: &[u8], first_design: usize, last_design: usize) -> ChunkRecord {
        ChunkRecord {
            first_design,
            last_design,
            bytes: bytes.len() as u64,
            sha256: hex(&Sha256::digest(bytes)),
        }
    }
}

/// The sidecar's content.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Progress {
    pub format: u32,
    pub spec_hash: String,
    pub case_sha256: String,
    pub shard: Shard,
    pub header: Vec<String>,
    pub(crate) committed_bytes: u64,
    pub chunks: Vec<ChunkRecord>,
    pub completed: DesignSet,
    pub counts: Counts,
    pub backends: BTreeSet<Backend>,
}

const PROGRESS_FORMAT: u32 = 2;

impl Progress {
    /// An empty progress record for a run with this identity and header.
    pub fn new(spec_hash: String, case_sha256: String, shard: Shard, header: Vec<String>, designs_total: usize) -> Progress {
        Progress {
            format: PROGRESS_FORMAT,
            spec_hash,
            case_sha256,
            shard,
            header,
            committed_bytes: 0,
            chunks: Vec::new(),
            completed: DesignSet::default(),
            counts: Counts {
                designs_total,
                ..Counts::default()
            },
            backends: BTreeSet::new(),
        }
    }

    /// Why a resume with `expected` must not continue this record, if it must not.
    fn mismatch(&self, expected: &Progress) -> Option<String> {
        if self.format != PROGRESS_FORMAT {
            Some(format!("sidecar format {} (this barchain writes {PROGRESS_FORMAT})", self.format))
        } else if self.spec_hash != expected.spec_hash {
            Some(format!("a different spec (hash {}; the spec now hashes to {}): the spec file was edited", self.spec_hash, expected.spec_hash))
        } else if self.case_sha256 != expected.case_sha256 {
            Some(format!("a different case file (SHA-256 {}; the case now has {}): the case file was edited", self.case_sha256, expected.case_sha256))
        } else if self.shard != expected.shard {
            Some(format!("shard {} (this run is shard {})", self.shard, expected.shard))
        } else if self.header != expected.header || self.counts.designs_total != expected.counts.designs_total {
            Some(format!(
                "columns {:?} over {} designs (this spec gives {:?} over {})",
                self.header, self.counts.designs_total, expected.header, expected.counts.designs_total
            ))
        } else {
            None
        }
    }
}

pub(super) fn write_progress(out: &Path, progress: &Progress) -> Result<(), SweepError> {
    let path = progress_path(out);
    let json = serde_json::to_vec(progress).map_err(|e| SweepError::Dataset {
        path: path.clone(),
        message: format!("cannot serialise progress: {e}"),
    })?;
    write_atomically(&path, &json)
}

/// Creates `OUT.partial` with the header; the sidecar is written first, so a sidecar without a
/// partial file (a crash in between) just means "nothing done yet".
pub(super) fn start_partial(out: &Path, partial: &Path, mut progress: Progress) -> Result<(File, Progress), SweepError> {
    let header_bytes = csv_bytes([&progress.header], partial)?;
    progress.committed_bytes = header_bytes.len() as u64;
    write_progress(out, &progress)?;
    let mut file = File::create(partial).map_err(io(partial, "create"))?;
    file.write_all(&header_bytes).map_err(io(partial, "write"))?;
    file.sync_all().map_err(io(partial, "sync"))?;
    Ok((file, progress))
}

/// Reopens `OUT.partial` for a resume: checks the sidecar against `expected`, the header and
/// every committed chunk's checksum, truncates to the committed length and positions at the end.
pub(super) fn continue_partial(out: &Path, partial: &Path, expected: Progress) -> Result<(File, Progress), SweepError> {
    let sidecar = progress_path(out);
    let refuse = |path: &Path, message: String| SweepError::Dataset {
        path: path.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(&sidecar).map_err(|e| {
        refuse(&sidecar, format!("cannot read the progress sidecar ({e}), so the rows of {} cannot be trusted: delete it (or pass --force) to start over", partial.display()))
    })?;
    let progress: Progress = serde_json::from_str(&text).map_err(|e| {
        refuse(&sidecar, format!("not a barchain progress sidecar of this version ({e}): delete it and {} (or pass --force) to start over", partial.display()))
    })?;
    if let Some(what) = progress.mismatch(&expected) {
        return Err(refuse(partial, format!("resume refused: it was started with {what}; rerun with the original spec, case and shard, or pass --force (without --resume) to start over")));
    }
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .open(partial)
        .map_err(io(partial, "open for resuming"))?;
    let header_bytes = csv_bytes([&expected.header], partial)?;
    let mut head = vec![0; header_bytes.len()];
    if file.read_exact(&mut head).is_err() || head != header_bytes {
        return Err(refuse(partial, "does not start with the header this spec gives: the file is damaged; delete it (or pass --force) to start over".to_string()));
    }
    verify_chunks(&mut file, partial, &progress, header_bytes.len() as u64)?;
    file.set_len(progress.committed_bytes)
        .map_err(io(partial, "truncate to the last committed chunk"))?;
    file.sync_all().map_err(io(partial, "sync"))?;
    drop(file);
    let file = OpenOptions::new()
        .append(true)
        .open(partial)
        .map_err(io(partial, "open for appending"))?;
    Ok((file, progress))
}

/// Reads every committed chunk after the header and compares its SHA-256 with the sidecar's;
/// refuses naming the first chunk that differs (or is cut short).
fn verify_chunks(file: &mut File, partial: &Path, progress: &Progress, header_bytes: u64) -> Result<(), SweepError> {
    let length = file.metadata().map_err(io(partial, "inspect"))?.len();
    let mut buffer = Vec::new();
    let mut start = header_bytes;
    for (k, chunk) in progress.chunks.iter().enumerate() {
        let present = start.saturating_add(chunk.bytes) <= length;
        if present {
            buffer.resize(chunk.bytes as usize, 0);
        }
        let intact = present && file.read_exact(&mut buffer).is_ok() && hex(&Sha256::digest(&buffer)) == chunk.sha256;
        if !intact {
            return Err(SweepError::Dataset {
                path: partial.to_path_buf(),
                message: format!(
                    "chunk {} of {} (designs {}–{}, bytes {}–{}) differs from the checksum recorded when it was written: the partial file was edited or damaged; delete it and its .progress.json (or pass --force) to start over",
                    k + 1,
                    progress.chunks.len(),
                    chunk.first_design,
                    chunk.last_design,
                    start,
                    start + chunk.bytes
                ),
            });
        }
        start += chunk.bytes;
    }
    if start != progress.committed_bytes {
        return Err(SweepError::Dataset {
            path: partial.to_path_buf(),
            message: format!("its progress sidecar records {} committed bytes but its chunks add up to {start}: the sidecar is damaged; delete it and {} (or pass --force) to start over", progress.committed_bytes, partial.display()),
        });
    }
    Ok(())
}
