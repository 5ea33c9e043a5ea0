//! `barchain modes`: the natural modes of the bar chain (§S4).

use crate::args::CaseArgs;
use crate::error::CliError;
use crate::outputs::print_json;
use barchain::report;
use barchain::structure::{BarChain, ModeSolver, Modes};
use clap::Args;

/// The dense reference is O(n³): about 10 s at 1 000 segments.
const MAX_DENSE_SEGMENTS: usize = 1_000;

/// Options of `barchain modes`.
#[derive(Args)]
pub struct ModesArgs {
    #[command(flatten)]
    case: CaseArgs,
    /// Print one JSON object {case, segments, modes: [{index, label, frequency_hz, bending_fraction}], version}.
    #[arg(long)]
    json: bool,
    /// Use the dense O(n³) reference solver instead of the banded O(n) one (at most 1 000 segments).
    #[arg(long)]
    dense: bool,
}

/// `barchain modes`.
pub fn run(args: ModesArgs) -> Result<(), CliError> {
    let case = args.case.load()?;
    if args.dense && case.analysis.segments > MAX_DENSE_SEGMENTS {
        return Err(CliError::Usage(format!(
            "--dense: {} segments, at most {MAX_DENSE_SEGMENTS} for the O(n³) dense reference (the banded solver takes up to {})",
            case.analysis.segments,
            barchain::case::MAX_SEGMENTS
        )));
    }
    let chain = BarChain::from_case(&case, case.analysis.segments);
    let solver = if args.dense { ModeSolver::Dense } else { ModeSolver::Banded };
    let modes = Modes::compute(&chain, case.analysis.modes, solver).map_err(barchain::Error::from)?;
    barchain::study::check_finite_modes(&modes.info)?;
    if args.json {
        print_json(&report::ModesReport { case: &case.name, segments: case.analysis.segments, modes: &modes.info, version: barchain::VERSION })
    } else {
        println!("{} — {} segments", case.name, case.analysis.segments);
        print!("{}", report::modes_table(&modes.info));
        Ok(())
    }
}
