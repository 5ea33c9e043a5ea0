//! The batched sweep engine: a sweep spec (`spec`) names a case and the fields to vary; its
//! designs (`designs`) are drawn deterministically (grid, Latin hypercube or Sobol), split
//! into [`shard`]s, evaluated chunk by chunk ([`engine`], screening through a
//! [`Screener`](crate::screen::Screener)), and written to a resumable, shardable CSV dataset
//! ([`dataset`]) whose shard parts can be joined again ([`merge`](mod@merge)) and summarised in
//! a plot ([`crate::report::sweep`]); on a cluster the shards run as a SLURM array job
//! ([`slurm`]).
//!
//! [`run_sweep`] is the generic driver: it owns the chunking, resume, sharding and progress
//! display, and takes the physics as a closure, so that all of that is testable with a fake
//! evaluator.

pub(crate) mod cache;
pub mod dataset;
pub mod design_set;
pub(crate) mod designs;
pub mod engine;
mod keys;
pub mod manifest;
pub mod merge;
pub mod run;
pub mod shard;
mod screened;
pub mod slurm;
pub(crate) mod spec;

use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

pub use dataset::{Backend, DatasetWriter, DesignResult, Flag, Format, RunIdentity, WriteMode};
pub use design_set::DesignSet;
pub use designs::Designs;
pub use shard::Shard;
pub use manifest::{Counts, Manifest};
pub use merge::{merge, MergeOptions, MergeReport};
pub use spec::{BaseValues, SweepSpec};

/// Errors of the sweep engine: spec validation, dataset I/O, resume, shards and merge.
///
/// Every message names the file (or variable) it is about, and for bad input the field, the
/// offending value and what is allowed.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A file could not be read, written, renamed or synced.
    #[error("{path}: cannot {action}: {source}")]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// What was attempted ("read", "write", "rename to …" …).
        action: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The spec file is not valid TOML or does not match the spec schema (message with line).
    #[error("{path}: {message}")]
    Parse {
        /// The spec file.
        path: PathBuf,
        /// The TOML parser's message, which names the line, the column and the field.
        message: String,
    },
    /// A spec field has a value outside what is allowed.
    #[error("{path}:{line}: {field} = {value}: {allowed}")]
    Invalid {
        /// The spec file.
        path: PathBuf,
        /// 1-based line of the offending value.
        line: usize,
        /// The field, e.g. `speeds.step` or `axis[2].param`.
        field: String,
        /// The offending value as written.
        value: String,
        /// What is allowed instead (or why the value is refused).
        allowed: String,
    },
    /// A run setting (`--shard I/N`, the SLURM array variables, `BARCHAIN_ABORT_AFTER_CHUNKS`)
    /// is malformed.
    #[error("{source_name} = {value:?}: {allowed}")]
    Setting {
        /// Where the value came from: `--shard`, `SLURM_ARRAY_TASK_ID` …
        source_name: String,
        /// The offending value.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A dataset, its progress sidecar or its manifest is inconsistent (or a resume is refused).
    #[error("{path}: {message}")]
    Dataset {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong and what to do about it.
        message: String,
    },
    /// The output location is unusable (no folder, a folder, not writable, one of the run's
    /// inputs) or holds files the run would replace without `--force`.
    #[error("{path}: {message}")]
    Output {
        /// The file or folder concerned.
        path: PathBuf,
        /// What is wrong and what to do about it.
        message: String,
    },
    /// Another process holds the output's lock: it is writing the same dataset.
    #[error("{path}: the output is locked by another barchain run ({holder}); wait for it to finish, or stop it and run again with --resume")]
    Locked {
        /// The lock file.
        path: PathBuf,
        /// Who holds it (`pid 1234`).
        holder: String,
    },
    /// `--resume` found the dataset already finished: there is nothing to do.
    #[error("{path}: the dataset is already complete (with its manifest); nothing to resume")]
    AlreadyComplete {
        /// The finished dataset.
        path: PathBuf,
    },
    /// The evaluator broke its contract (one row per requested design, in order).
    #[error("evaluator: {message}")]
    Evaluator {
        /// What it returned instead.
        message: String,
    },
    /// The test hook `BARCHAIN_ABORT_AFTER_CHUNKS` stopped the run as a kill would.
    #[error("{path}: interrupted after {chunks} chunk(s) (BARCHAIN_ABORT_AFTER_CHUNKS); run again with --resume")]
    Interrupted {
        /// The partial dataset left behind.
        path: PathBuf,
        /// Chunks committed by this run before the interruption.
        chunks: usize,
    },
    /// The analysis of one design failed (its case, modes, aerodynamics or solvers).
    #[error("design {index}: {source}")]
    Design {
        /// The design's index.
        index: usize,
        /// What failed.
        source: crate::Error,
    },
    /// An analysis step outside any one design failed or was refused (the spec's case, the
    /// screening backend, a run option).
    #[error(transparent)]
    Analysis(#[from] crate::Error),
    /// The summary plot could not be drawn.
    #[error("{path}: cannot draw the summary plot: {message}")]
    Plot {
        /// The SVG file.
        path: PathBuf,
        /// The plotting backend's message.
        message: String,
    },
}

impl SweepError {
    /// Whether the caller's input is at fault (the spec, a run setting, the output location, a
    /// locked output, a refused resume or merge, a bad design) rather than the run failing.
    pub fn is_bad_input(&self) -> bool {
        use SweepError as S;
        match self {
            S::Parse { .. } | S::Invalid { .. } | S::Setting { .. } | S::Output { .. } | S::Locked { .. } | S::Dataset { .. } => true,
            S::Analysis(e) => e.is_bad_input(),
            _ => false,
        }
    }
}

/// A refused run setting (a flag or an environment variable): [`SweepError::Setting`].
pub(crate) fn setting_error(source_name: &str, value: &str, allowed: &str) -> SweepError {
    SweepError::Setting {
        source_name: source_name.to_string(),
        value: value.to_string(),
        allowed: allowed.to_string(),
    }
}

/// Test hook: milliseconds to pause after each committed chunk, so that a test (the SLURM one)
/// can stop a run mid-way whatever the machine's speed. Unset in normal use.
pub const CHUNK_DELAY_VAR: &str = "BARCHAIN_CHUNK_DELAY_MS";

/// How [`run_sweep`] chunks and reports its work.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunOptions {
    /// Designs per chunk: the unit of evaluation, of writing and of loss on a kill (≥ 1).
    pub chunk_size: usize,
    /// Hide the progress bar (it is also hidden when stderr is not a terminal).
    pub quiet: bool,
}

/// What one call of [`run_sweep`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSummary {
    /// Designs evaluated and written by this call.
    pub evaluated: usize,
    /// Designs of the shard found already written (by an interrupted earlier run).
    pub already_done: usize,
    /// Wall-clock time of this call, seconds.
    pub(crate) elapsed_s: f64,
    /// Wall-clock time spent writing chunks (append, fsync, sidecar), seconds.
    pub(crate) write_s: f64,
}

/// Evaluates every design of the writer's shard that is not written yet, `chunk_size` designs at a
/// time, and writes each chunk as it finishes.
///
/// `evaluate` receives the global design indices of one chunk (ascending) and must return one
/// [`DesignResult`] per index, in the same order, or an error that stops the run (chunks
/// already written stay written). Resume and sharding come from `writer`
/// ([`DatasetWriter::open`]); call [`DatasetWriter::finish`] afterwards to publish the dataset.
pub fn run_sweep<F>(
    writer: &mut DatasetWriter<'_>,
    options: &RunOptions,
    mut evaluate: F,
) -> Result<RunSummary, SweepError>
where
    F: FnMut(&[usize]) -> Result<Vec<DesignResult>, SweepError>,
{
    if options.chunk_size == 0 {
        return Err(SweepError::Setting {
            source_name: "chunk size".to_string(),
            value: "0".to_string(),
            allowed: "a chunk holds at least one design".to_string(),
        });
    }
    let started = Instant::now();
    let already_done = writer.completed_designs().len();
    let total = writer.shard().len_of(writer.designs().len());
    let progress = progress_bar(total, already_done, options.quiet);
    let mut pending = writer.pending_designs();
    let mut evaluated = 0;
    let mut write_s = 0.0;
    let chunk_delay = std::env::var(CHUNK_DELAY_VAR).ok().and_then(|ms| ms.parse().ok()).map(std::time::Duration::from_millis);
    loop {
        let chunk: Vec<usize> = pending.by_ref().take(options.chunk_size).collect();
        if chunk.is_empty() {
            break;
        }
        let rows = evaluate(&chunk)?;
        check_rows(&chunk, &rows)?;
        let writing = Instant::now();
        writer.write_chunk(&rows)?;
        write_s += writing.elapsed().as_secs_f64();
        evaluated += chunk.len();
        progress.inc(chunk.len() as u64);
        if let Some(pause) = chunk_delay {
            std::thread::sleep(pause);
        }
    }
    progress.finish_and_clear();
    Ok(RunSummary {
        evaluated,
        already_done,
        elapsed_s: started.elapsed().as_secs_f64(),
        write_s,
    })
}

/// Refuses evaluator output that does not answer the requested designs one for one.
fn check_rows(requested: &[usize], rows: &[DesignResult]) -> Result<(), SweepError> {
    if rows.len() != requested.len() {
        return Err(SweepError::Evaluator {
            message: format!(
                "returned {} rows for a chunk of {} designs (starting at design {})",
                rows.len(),
                requested.len(),
                requested.first().copied().unwrap_or_default()
            ),
        });
    }
    match requested
        .iter()
        .zip(rows)
        .find(|(want, row)| **want != row.design)
    {
        Some((want, row)) => Err(SweepError::Evaluator {
            message: format!(
                "returned a row for design {} where design {} was expected",
                row.design, want
            ),
        }),
        None => Ok(()),
    }
}

/// A progress bar on stderr counting designs, hidden when `quiet` or stderr is not a terminal.
fn progress_bar(total: usize, done: usize, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} designs ({eta} left)",
    ) {
        bar.set_style(style);
    }
    bar.set_position(done as u64);
    bar
}

/// A request refused as bad input (exit 2 in the CLI): a wrapped [`crate::Error::Invalid`].
pub fn refused(message: String) -> SweepError {
    SweepError::Analysis(crate::Error::Invalid(message))
}
