//! What the command line writes: checks of the output files (`--locus`, `--csv`, `--plot`)
//! before anything is computed (a bad output path is bad input, exit 2, found in milliseconds;
//! an input file is never written over), the locus CSV and root-locus plot, and JSON on stdout.

use crate::error::{output_error, CliError};
use barchain::flutter::Stability;
use barchain::{report, Error};
use std::path::{Path, PathBuf};

/// Refuses `path` given to `flag` when its folder is missing, it is a folder, its extension is
/// not one of `extensions` (lower case, empty: any), or it is the case file `input`.
pub fn check_output_file(flag: &str, path: &Path, extensions: &[&str], input: &Path) -> Result<(), CliError> {
    let refuse = |why: String| Err(CliError::Usage(format!("{flag} {}: {why}", path.display())));
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    if !extensions.is_empty() && !extensions.contains(&ext.as_str()) {
        return refuse(format!("unknown format `.{ext}`: use {}", extensions.iter().map(|e| format!(".{e}")).collect::<Vec<_>>().join(" or ")));
    }
    if path.is_dir() {
        return refuse("is a folder: give a file name".into());
    }
    let folder = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    if !folder.is_dir() {
        return refuse(format!("the folder {} does not exist", folder.display()));
    }
    if matches!((path.canonicalize(), input.canonicalize()), (Ok(a), Ok(b)) if a == b) {
        return refuse("is the case file: it is never written over; choose another file".into());
    }
    Ok(())
}

/// [`check_output_file`] for the usual pair: a CSV table (any extension) and an SVG/PNG plot.
pub fn check_table_and_plot(table: (&str, &Option<PathBuf>), plot: &Option<PathBuf>, input: &Path) -> Result<(), CliError> {
    if let Some(path) = table.1 {
        check_output_file(table.0, path, &[], input)?;
    }
    if let Some(path) = plot {
        check_output_file("--plot", path, &["svg", "png"], input)?;
    }
    Ok(())
}

/// Writes the tracked eigenvalues (`--locus`) and the root-locus plot (`--plot`) when asked.
pub fn write_locus_and_plot(locus: &Option<PathBuf>, plot: &Option<PathBuf>, title: &str, result: &Stability) -> Result<(), CliError> {
    if let Some(path) = locus {
        let text = report::locus_csv(&result.locus).map_err(|e| output_error(path)(e.to_string()))?;
        std::fs::write(path, text).map_err(|e| output_error(path)(e.to_string()))?;
    }
    if let Some(path) = plot {
        report::plot::root_locus(path, title, result).map_err(output_error(path))?;
    }
    Ok(())
}

/// Prints one JSON object on a line.
pub fn print_json(value: &impl serde::Serialize) -> Result<(), CliError> {
    println!("{}", serde_json::to_string(value).map_err(|e| Error::Output(e.to_string()))?);
    Ok(())
}
