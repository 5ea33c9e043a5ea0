//! `barchain plot`: re-plot a sweep dataset (CSV or Parquet, merged ones included).

use barchain::report::scatter::{plot_dataset, ColourBy, PlotRequest};
use crate::error::CliError;
use std::path::PathBuf;

/// Options of `barchain plot`.
#[derive(clap::Args)]
pub struct PlotArgs {
    /// The dataset (CSV or Parquet) with its manifest (DATASET.manifest.json, or a Parquet file's metadata).
    dataset: PathBuf,
    /// Swept field on the horizontal axis (any field of a grouped axis). Default: one panel per axis.
    #[arg(long, value_name = "FIELD")]
    x: Option<String>,
    /// Colour the points by the unstable mode (with a legend), or by the flutter speed (two axes against each other, with a colour bar).
    #[arg(long, value_enum, default_value = "mode")]
    color: ColorArg,
    /// Figure, .svg or .png. Default: DATASET's stem + .plot.svg (.speed.svg with --color speed), .png past 2 000 points.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Replace an existing figure (never the dataset).
    #[arg(long)]
    force: bool,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ColorArg {
    Mode,
    Speed,
}

/// Draws the figure and prints its path.
pub fn run(args: PlotArgs) -> Result<(), CliError> {
    let colour = match args.color {
        ColorArg::Mode => ColourBy::Mode,
        ColorArg::Speed => ColourBy::Speed,
    };
    let request = PlotRequest { x: args.x, colour, out: args.out, force: args.force };
    println!("{}", plot_dataset(&args.dataset, &request)?.display());
    Ok(())
}
