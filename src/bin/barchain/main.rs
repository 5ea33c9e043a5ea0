//! The barchain command line: one file per command, each parsing its options and calling the
//! library; the shared argument groups live in [`args`], the output checks in [`outputs`], and
//! the exit codes are decided in one place, [`error::exit_code`]. No physics here.

mod args;
mod check;
mod error;
mod flutter;
mod merge;
mod modes;
mod outputs;
mod plot;
mod quasi_linear;
mod section;
mod slurm;
mod static_;
mod sweep;

use args::{CaseArgs, CASE_HELP};
use clap::{Parser, Subcommand};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "barchain", version, about = "Flutter and divergence of slender wings with Hencky's bar-chain model", after_help = CASE_HELP)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Natural modes of the bar chain (§S4): index, label, frequency [Hz], bending-energy fraction.
    #[command(after_help = CASE_HELP)]
    Modes(modes::ModesArgs),
    /// Flutter and divergence (§F2–§F5): crossings (onset/offset) [m/s], frequencies [Hz], divergence [m/s].
    #[command(after_help = CASE_HELP)]
    Flutter(flutter::FlutterArgs),
    /// Static aeroelastic response at an incidence (§N): bending and torsion along the span, tip
    /// deflection and twist, root bending moment; refuses speeds at or beyond divergence.
    #[command(name = "static", after_help = CASE_HELP)]
    Static(static_::StaticArgs),
    /// Typical-section flutter (paper Appendix B): pitch–plunge section at 75 % span with springs
    /// tuned to the uncoupled bar-chain frequencies; same airload, solvers and output as `flutter`.
    #[command(after_help = CASE_HELP, mut_arg("aero", section::section_aero))]
    Section(section::SectionArgs),
    /// Flutter and divergence boundary of every design of a design space (grid / LHS / Sobol):
    /// screened on the GPU (or CPU), flagged designs refined in f64; CSV dataset + JSON manifest + plot.
    Sweep(sweep::SweepArgs),
    /// Join shard datasets (from `sweep --shard I/N`) into one, sorted by design index.
    Merge(merge::MergeArgs),
    /// Re-plot a sweep dataset (CSV or Parquet): flutter speed by unstable mode, or coloured by speed.
    Plot(plot::PlotArgs),
    /// Validate a case file (and overrides) or a sweep spec (and the case it names) without
    /// analysing it; every error of the file that can be found is reported.
    #[command(after_help = CASE_HELP, mut_arg("case", |arg| arg.help("Case file or sweep spec (TOML)")))]
    Check(CaseArgs),
}

fn main() -> ExitCode {
    let result = match Cli::parse().command {
        Command::Modes(args) => modes::run(args),
        Command::Flutter(args) => flutter::run(args),
        Command::Static(args) => static_::run(args),
        Command::Section(args) => section::run(args),
        Command::Sweep(args) => sweep::run(args),
        Command::Merge(args) => merge::run(args),
        Command::Plot(args) => plot::run(args),
        Command::Check(args) => check::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(error::exit_code(&e))
        }
    }
}
