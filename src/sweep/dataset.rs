//! The sweep dataset: one CSV row per design, written in chunks as they finish, resumable after
//! a kill, published atomically with a JSON manifest ([`super::manifest`]).
//!
//! Files for an output `OUT`:
//! - `OUT.partial` — the CSV being written (header, then every committed chunk);
//! - `OUT.progress.json` — the sidecar: committed byte length, the completed design indices,
//!   running counts and the identity (spec hash, shard, header) a resume must match;
//! - at the end `OUT` (renamed from `OUT.partial`) and `OUT.manifest.json`; the sidecar goes.
//!
//! A chunk is appended and fsynced before the sidecar (itself replaced atomically) records it,
//! so a kill loses at most the chunk in flight: a resume truncates the partial file to the
//! committed length and carries on with the designs not yet recorded. Rows must arrive in
//! ascending design order, which makes a resumed file byte-identical to an uninterrupted one.

use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::designs::{setting_error, DesignSet, Designs, Shard};
use super::manifest::{
    io, manifest_path, partial_path, progress_path, rename_into_place, write_atomically, Counts,
    Manifest,
};
use super::SweepError;

/// Columns after the swept values, in order.
pub const RESULT_COLUMNS: [&str; 10] = [
    "flutter_speed_m_s",
    "flutter_frequency_hz",
    "flutter_reduced_frequency",
    "flutter_mode",
    "crossings",
    "first_offset_m_s",
    "divergence_speed_m_s",
    "subcritical_damping_ratio",
    "flags",
    "backend",
];

/// The environment variable of the kill-simulation test hook (see [`DatasetWriter::open`]).
pub const ABORT_AFTER_CHUNKS_VAR: &str = "BARCHAIN_ABORT_AFTER_CHUNKS";

/// A remark on how a design's result was obtained; written as `;`-joined snake_case names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Flag {
    /// The screen's answer was refined on the CPU in f64.
    Refined,
    /// Only the screen's answer is given (refinement not done).
    ScreenOnly,
    /// The GPU eigen iteration hit its cap for some speed.
    GpuUnconverged,
    /// Mode tracking stayed ambiguous at the smallest speed step, or disagreed with the
    /// tracking-free check.
    TrackingAmbiguous,
    /// A branch is unstable at the first swept speed: the flutter columns give that speed.
    UnstableAtStart,
    /// The design was re-run with twice the retained modes (spec `check_modes`).
    ModesChecked,
    /// With twice the modes the flutter speed moved by more than 2 % or its mode changed.
    ModesUnconverged,
}

impl Flag {
    /// The name written in the `flags` column.
    pub fn as_str(self) -> &'static str {
        match self {
            Flag::Refined => "refined",
            Flag::ScreenOnly => "screen_only",
            Flag::GpuUnconverged => "gpu_unconverged",
            Flag::TrackingAmbiguous => "tracking_ambiguous",
            Flag::UnstableAtStart => "unstable_at_start",
            Flag::ModesChecked => "modes_checked",
            Flag::ModesUnconverged => "modes_unconverged",
        }
    }
}

/// Where a design's screen ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// The f64 CPU screen.
    Cpu,
    /// The f32 GPU (WGSL) screen.
    Gpu,
}

impl Backend {
    /// The name written in the `backend` column.
    pub fn as_str(self) -> &'static str {
        match self {
            Backend::Cpu => "cpu",
            Backend::Gpu => "gpu",
        }
    }
}

/// The result of one design: one dataset row (the swept values come from the [`Designs`]).
/// `None` is written as an empty cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignResult {
    /// Global design index.
    pub design: usize,
    /// Flutter speed, m/s (`None`: no flutter in the speed range).
    pub flutter_speed_m_s: Option<f64>,
    /// Flutter frequency, Hz.
    pub flutter_frequency_hz: Option<f64>,
    /// Reduced frequency at flutter, `k = ω c_r / (2U)`.
    pub flutter_reduced_frequency: Option<f64>,
    /// Label of the mode that goes unstable (`1T`, `2B`, …).
    pub flutter_mode: Option<String>,
    /// Number of damping zero crossings found in the speed range.
    pub crossings: usize,
    /// Speed where the first flutter re-stabilises (its offset, hump modes), m/s.
    pub first_offset_m_s: Option<f64>,
    /// Divergence speed, m/s (`None`: none in range).
    pub divergence_speed_m_s: Option<f64>,
    /// The margin: least damping ratio of the oscillatory roots at the swept speeds below the
    /// first instability (onset or divergence), or over the whole range when stable
    /// ([`crate::flutter::Stability::subcritical_damping_ratio`]); empty when unstable at the
    /// first speed.
    pub subcritical_damping_ratio: Option<f64>,
    /// Remarks; written sorted and without repeats.
    pub flags: Vec<Flag>,
    /// Where the screen ran.
    pub backend: Backend,
}

impl DesignResult {
    /// The CSV cells of this row, given its swept values.
    fn cells(&self, values: &[f64]) -> Vec<String> {
        let mut flags = self.flags.clone();
        flags.sort_unstable();
        flags.dedup();
        let mut cells = Vec::with_capacity(1 + values.len() + RESULT_COLUMNS.len());
        cells.push(self.design.to_string());
        cells.extend(values.iter().map(|&v| number(v)));
        cells.extend([
            optional(self.flutter_speed_m_s),
            optional(self.flutter_frequency_hz),
            optional(self.flutter_reduced_frequency),
            self.flutter_mode.clone().unwrap_or_default(),
            self.crossings.to_string(),
            optional(self.first_offset_m_s),
            optional(self.divergence_speed_m_s),
            optional(self.subcritical_damping_ratio),
            flags
                .iter()
                .map(|f| f.as_str())
                .collect::<Vec<_>>()
                .join(";"),
            self.backend.as_str().to_string(),
        ]);
        cells
    }
}

/// A float in the shortest form that reads back to the same bits (`1e-7`, `137.1`, `inf`);
/// NaN is written as an empty cell.
fn number(x: f64) -> String {
    if x.is_nan() {
        String::new()
    } else {
        format!("{x:?}")
    }
}

fn optional(x: Option<f64>) -> String {
    x.map(number).unwrap_or_default()
}

/// The dataset header for the swept `columns`: `design`, the swept fields, [`RESULT_COLUMNS`].
pub fn header(columns: &[String]) -> Vec<String> {
    std::iter::once("design".to_string())
        .chain(columns.iter().cloned())
        .chain(RESULT_COLUMNS.iter().map(|c| c.to_string()))
        .collect()
}

/// CSV bytes of records (the one CSV dialect of every dataset file).
pub(crate) fn csv_bytes<I, R>(records: I, path: &Path) -> Result<Vec<u8>, SweepError>
where
    I: IntoIterator<Item = R>,
    R: IntoIterator,
    R::Item: AsRef<[u8]>,
{
    let mut writer = csv::Writer::from_writer(Vec::new());
    for record in records {
        writer
            .write_record(record)
            .map_err(|e| SweepError::Dataset {
                path: path.to_path_buf(),
                message: format!("cannot format a CSV row: {e}"),
            })?;
    }
    writer.into_inner().map_err(|e| SweepError::Dataset {
        path: path.to_path_buf(),
        message: format!("cannot format CSV rows: {e}"),
    })
}

/// What a dataset is a part of: a resume must match it exactly.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunIdentity {
    /// [`super::SweepSpec::spec_hash`] of the sweep.
    pub spec_hash: String,
    /// The shard this run evaluates.
    pub shard: Shard,
}

/// The progress sidecar (`OUT.progress.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Progress {
    format: u32,
    spec_hash: String,
    shard: Shard,
    header: Vec<String>,
    committed_bytes: u64,
    chunks: usize,
    completed: DesignSet,
    counts: Counts,
}

const PROGRESS_FORMAT: u32 = 1;

/// The chunked, resumable writer of one dataset (one shard, or the whole sweep).
#[derive(Debug)]
pub struct DatasetWriter<'d> {
    out: PathBuf,
    partial: PathBuf,
    designs: &'d Designs,
    file: File,
    progress: Progress,
    abort_after_chunks: Option<usize>,
    chunks_this_run: usize,
}

impl<'d> DatasetWriter<'d> {
    /// Starts (or with `resume`, continues) the dataset `out` for the designs of
    /// `identity.shard`.
    ///
    /// Without `resume`, an existing `OUT.partial` is refused (it holds an interrupted run's
    /// work). With `resume`, the partial file and its sidecar must belong to the same spec hash,
    /// shard and columns; rows past the last committed chunk are dropped. With `resume` and no
    /// partial file, a new dataset is started, so a requeued job can always pass `--resume`.
    ///
    /// Test hook: when `BARCHAIN_ABORT_AFTER_CHUNKS=k` is set, the writer commits `k` chunks,
    /// then writes half of the next one and returns [`SweepError::Interrupted`], as a kill would.
    pub fn open(
        out: &Path,
        designs: &'d Designs,
        identity: RunIdentity,
        resume: bool,
    ) -> Result<Self, SweepError> {
        let abort_after_chunks = match std::env::var(ABORT_AFTER_CHUNKS_VAR) {
            Ok(text) => Some(text.trim().parse::<usize>().map_err(|_| {
                setting_error(
                    ABORT_AFTER_CHUNKS_VAR,
                    &text,
                    "must be a non-negative integer (chunks to commit before a simulated kill)",
                )
            })?),
            Err(_) => None,
        };
        let partial = partial_path(out);
        let expected = Progress {
            format: PROGRESS_FORMAT,
            spec_hash: identity.spec_hash,
            shard: identity.shard,
            header: header(designs.columns()),
            committed_bytes: 0,
            chunks: 0,
            completed: DesignSet::default(),
            counts: Counts {
                designs_total: designs.len(),
                ..Counts::default()
            },
        };
        let (file, progress) = match (partial.exists(), resume) {
            (true, false) => {
                return Err(SweepError::Dataset {
                    path: partial,
                    message: "exists from an interrupted run: pass --resume to continue it, or delete it to start over".to_string(),
                })
            }
            (true, true) => continue_partial(out, &partial, expected)?,
            (false, _) => start_partial(out, &partial, expected)?,
        };
        Ok(DatasetWriter {
            out: out.to_path_buf(),
            partial,
            designs,
            file,
            progress,
            abort_after_chunks,
            chunks_this_run: 0,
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
    pub fn pending_designs(&self) -> impl Iterator<Item = usize> {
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
    /// far), syncs it and records it in the sidecar.
    pub fn write_chunk(&mut self, rows: &[DesignResult]) -> Result<(), SweepError> {
        if rows.is_empty() {
            return Ok(());
        }
        let mut completed = self.progress.completed.clone();
        let mut counts = self.progress.counts;
        let mut records = Vec::with_capacity(rows.len());
        for row in rows {
            let misplaced =
                !self.progress.shard.contains(row.design) || !completed.push(row.design);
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
            self.file
                .write_all(&bytes[..bytes.len() / 2])
                .map_err(io(&self.partial, "write"))?;
            return Err(SweepError::Interrupted {
                path: self.partial.clone(),
                chunks: self.chunks_this_run,
            });
        }
        self.file
            .write_all(&bytes)
            .map_err(io(&self.partial, "write"))?;
        self.file.sync_data().map_err(io(&self.partial, "sync"))?;
        self.progress.committed_bytes += bytes.len() as u64;
        self.progress.chunks += 1;
        self.progress.completed = completed;
        self.progress.counts = counts;
        write_progress(&self.out, &self.progress)?;
        self.chunks_this_run += 1;
        Ok(())
    }

    /// Publishes the complete dataset: writes `OUT.manifest.json` (with this writer's shard and
    /// counts filled in), renames `OUT.partial` to `OUT` and removes the sidecar. Refused while
    /// designs of the shard are missing. Returns the manifest written.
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
        if manifest.spec_hash != self.progress.spec_hash {
            return Err(SweepError::Dataset {
                path: manifest_path(&self.out),
                message: format!(
                    "manifest spec hash {} differs from the dataset's {}",
                    manifest.spec_hash, self.progress.spec_hash
                ),
            });
        }
        manifest.shard = shard;
        manifest.counts = self.progress.counts;
        manifest.write(&manifest_path(&self.out))?;
        drop(self.file);
        rename_into_place(&self.partial, &self.out)?;
        let sidecar = progress_path(&self.out);
        std::fs::remove_file(&sidecar).map_err(io(&sidecar, "remove the progress sidecar"))?;
        Ok(manifest)
    }
}

fn write_progress(out: &Path, progress: &Progress) -> Result<(), SweepError> {
    let path = progress_path(out);
    let json = serde_json::to_vec(progress).map_err(|e| SweepError::Dataset {
        path: path.clone(),
        message: format!("cannot serialise progress: {e}"),
    })?;
    write_atomically(&path, &json)
}

/// Creates `OUT.partial` with the header; the sidecar is written first, so a sidecar without a
/// partial file (a crash in between) just means "nothing done yet".
fn start_partial(
    out: &Path,
    partial: &Path,
    mut progress: Progress,
) -> Result<(File, Progress), SweepError> {
    let header_bytes = csv_bytes([&progress.header], partial)?;
    progress.committed_bytes = header_bytes.len() as u64;
    write_progress(out, &progress)?;
    let mut file = File::create(partial).map_err(io(partial, "create"))?;
    file.write_all(&header_bytes)
        .map_err(io(partial, "write"))?;
    file.sync_all().map_err(io(partial, "sync"))?;
    Ok((file, progress))
}

/// Reopens `OUT.partial` for a resume: checks the sidecar against `expected`, checks the header,
/// truncates to the committed length and positions at the end.
fn continue_partial(
    out: &Path,
    partial: &Path,
    expected: Progress,
) -> Result<(File, Progress), SweepError> {
    let sidecar = progress_path(out);
    let refuse = |path: &Path, message: String| SweepError::Dataset {
        path: path.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(&sidecar).map_err(|e| {
        refuse(&sidecar, format!("cannot read the progress sidecar ({e}), so the rows of {} cannot be trusted: delete it to start over", partial.display()))
    })?;
    let progress: Progress = serde_json::from_str(&text).map_err(|e| {
        refuse(
            &sidecar,
            format!(
                "not a barchain progress sidecar ({e}): delete it and {} to start over",
                partial.display()
            ),
        )
    })?;
    let mismatch = if progress.format != PROGRESS_FORMAT {
        Some(format!(
            "format {} (this barchain writes {PROGRESS_FORMAT})",
            progress.format
        ))
    } else if progress.spec_hash != expected.spec_hash {
        Some(format!(
            "spec hash {} (this spec has {})",
            progress.spec_hash, expected.spec_hash
        ))
    } else if progress.shard != expected.shard {
        Some(format!(
            "shard {} (this run is shard {})",
            progress.shard, expected.shard
        ))
    } else if progress.header != expected.header
        || progress.counts.designs_total != expected.counts.designs_total
    {
        Some(format!(
            "columns {:?} over {} designs (this spec gives {:?} over {})",
            progress.header,
            progress.counts.designs_total,
            expected.header,
            expected.counts.designs_total
        ))
    } else {
        None
    };
    if let Some(what) = mismatch {
        return Err(refuse(partial, format!("resume refused: it was started with {what}; delete it (and its .progress.json) or rerun with the original spec and shard")));
    }
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .open(partial)
        .map_err(io(partial, "open for resuming"))?;
    let length = file.metadata().map_err(io(partial, "inspect"))?.len();
    let header_bytes = csv_bytes([&expected.header], partial)?;
    let mut head = vec![0; header_bytes.len()];
    let readable = file.read_exact(&mut head).is_ok();
    if length < progress.committed_bytes || !readable || head != header_bytes {
        return Err(refuse(partial, format!("holds {length} bytes, but the sidecar committed {} bytes under the expected header: the file is damaged; delete it to start over", progress.committed_bytes)));
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_written_in_round_trip_form() {
        for x in [0.1, 1.0 / 3.0, 137.1, 1e-7, 2.5e20, -0.0, 5e-324, f64::MAX] {
            assert_eq!(
                number(x).parse::<f64>().ok().map(f64::to_bits),
                Some(x.to_bits())
            );
        }
        assert_eq!(
            (number(2.0).as_str(), number(f64::NAN).as_str()),
            ("2.0", "")
        );
    }

    #[test]
    fn flag_cell_names_are_the_serde_names_sorted_and_deduplicated() {
        let flags = [
            Flag::TrackingAmbiguous,
            Flag::GpuUnconverged,
            Flag::ScreenOnly,
            Flag::Refined,
        ];
        for flag in flags {
            let json = serde_json::to_string(&flag).ok();
            assert_eq!(json, Some(format!("\"{}\"", flag.as_str())));
        }
        let row = DesignResult {
            design: 0,
            flutter_speed_m_s: None,
            flutter_frequency_hz: None,
            flutter_reduced_frequency: None,
            flutter_mode: None,
            crossings: 0,
            first_offset_m_s: None,
            divergence_speed_m_s: None,
            subcritical_damping_ratio: None,
            flags: vec![
                Flag::TrackingAmbiguous,
                Flag::Refined,
                Flag::TrackingAmbiguous,
            ],
            backend: Backend::Cpu,
        };
        assert_eq!(row.cells(&[])[9], "refined;tracking_ambiguous");
    }
}
