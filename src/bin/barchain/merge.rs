//! `barchain merge`: join shard datasets into one and say in a few lines what came of it.

use crate::error::CliError;
use barchain::sweep::manifest::manifest_path;
use barchain::report::sweep::write_summary_plot;
use barchain::sweep::{merge, MergeOptions, MergeReport};
use clap::Args;
use std::path::{Path, PathBuf};

/// Options of `barchain merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// Shard datasets (CSV with their .manifest.json beside them).
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// Merged dataset (CSV); its manifest goes to OUT.manifest.json, its plot to OUT with .svg.
    #[arg(long)]
    out: PathBuf,
    /// Merge even when designs of the sweep are in no part (they are listed).
    #[arg(long)]
    allow_missing: bool,
    /// Replace an existing dataset or manifest at --out (never a part).
    #[arg(long)]
    force: bool,
}

/// `barchain merge`.
pub fn run(args: MergeArgs) -> Result<(), CliError> {
    let report = merge(&args.parts, &args.out, MergeOptions { allow_missing: args.allow_missing, force: args.force })?;
    let plot = write_summary_plot(&args.out, &report.manifest.spec)?;
    print!("{}", summary(&report, &plot));
    Ok(())
}

/// The merge's summary: the report's line with the plot, then the counts and every file written.
fn summary(report: &MergeReport, plot: &Path) -> String {
    let counts = &report.manifest.counts;
    format!(
        "{report}; plot {}\n  {} flagged, {} refined, {} re-run with twice the modes ({} moved)\n  dataset {}\n  manifest {}\n",
        plot.display(),
        counts.flagged,
        counts.refined,
        counts.modes_checked,
        counts.modes_unconverged,
        report.out.display(),
        manifest_path(&report.out).display()
    )
}
