//! The files around a dataset `OUT` and the checks that keep a run from writing where it must
//! not: into a missing folder or a directory, over one of its own inputs (ever), or over an
//! existing dataset, manifest or plot (unless `--force`).

use std::path::{Path, PathBuf};

use super::lock::lock_path;
use crate::sweep::manifest::{manifest_path, partial_path, progress_path, with_suffix};
use crate::sweep::SweepError;

/// How a run may treat what it finds at its output.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct WriteMode {
    /// Continue an interrupted run (`--resume`).
    pub resume: bool,
    /// Replace an existing dataset, manifest or plot, or discard an interrupted run (`--force`).
    pub force: bool,
    /// The run's inputs (spec, case, merge parts): never written over, even with `force`.
    pub inputs: Vec<PathBuf>,
}

/// The summary plot of dataset `out`: `out` with the extension `.svg`, or `OUT.plot.svg` when
/// that would be `out` itself (`--out x.svg`).
pub fn plot_path(out: &Path) -> PathBuf {
    let svg = out.with_extension("svg");
    if svg == out {
        with_suffix(out, ".plot.svg")
    } else {
        svg
    }
}

/// Every file a run writes for dataset `out` (the dataset, its partial, sidecar, manifest,
/// lock and plot, and the temporary files of atomic writes).
fn written_files(out: &Path) -> Vec<PathBuf> {
    let sidecar = progress_path(out);
    let manifest = manifest_path(out);
    vec![
        out.to_path_buf(),
        partial_path(out),
        with_suffix(&sidecar, ".tmp"),
        sidecar,
        with_suffix(&manifest, ".tmp"),
        manifest,
        lock_path(out),
        plot_path(out),
        super::table::assembly_path(out),
    ]
}

/// Checks where dataset `out` goes, before anything is computed: its format is supported by this
/// build, its folder exists and is a folder, `out` is not a folder, and no file the run writes is
/// one of `inputs`.
pub(crate) fn check_output_location(out: &Path, inputs: &[PathBuf]) -> Result<(), SweepError> {
    let refuse = |path: &Path, message: String| SweepError::Output {
        path: path.to_path_buf(),
        message,
    };
    super::table::check_format_supported(out)?;
    if out.as_os_str().is_empty() || out.file_name().is_none() {
        return Err(refuse(out, "is not a file name: give the dataset's file, e.g. --out results.csv".into()));
    }
    if out.is_dir() {
        return Err(refuse(out, "is a folder: give the dataset's file, e.g. --out folder/results.csv".into()));
    }
    let folder = match out.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    if !folder.is_dir() {
        return Err(refuse(folder, format!("the folder of {} does not exist (or is not a folder): create it first", out.display())));
    }
    for written in written_files(out) {
        if let Some(input) = inputs.iter().find(|input| same_file(&written, input)) {
            return Err(refuse(&written, format!("is an input of this run ({}): it is never written over, even with --force; choose another --out", input.display())));
        }
    }
    Ok(())
}

/// Refuses, unless `force`, a run whose dataset, manifest or plot already exists.
pub(crate) fn refuse_existing_outputs(out: &Path, force: bool) -> Result<(), SweepError> {
    if force {
        return Ok(());
    }
    let finals = [out.to_path_buf(), manifest_path(out), plot_path(out)];
    match finals.iter().find(|path| path.exists()) {
        Some(existing) => Err(SweepError::Output {
            path: existing.clone(),
            message: "exists already: pass --force to replace it, or choose another --out".into(),
        }),
        None => Ok(()),
    }
}

/// Whether `a` and `b` name the same existing file (through links and `..`).
fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}
