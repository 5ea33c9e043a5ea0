//! `barchain section`: typical-section flutter (paper Appendix B): a pitch–plunge section at a
//! station of the span with springs tuned to the uncoupled bar-chain frequencies; the physics
//! lives in `barchain::section`.

use crate::args::{CaseArgs, StudyArgs};
use crate::error::CliError;
use crate::outputs::{check_table_and_plot, print_json, write_locus_and_plot};
use barchain::aero::StripTheory;
use barchain::flutter::analyse;
use barchain::section::{TypicalSection, DEFAULT_SPAN_FRACTION};
use barchain::study::{check_finite_result, flutter_report_json, flutter_speeds};
use barchain::{report, Error};
use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Arg, Args, ValueEnum};
use std::path::PathBuf;

/// Options of `barchain section`.
#[derive(Args)]
pub struct SectionArgs {
    #[command(flatten)]
    case: CaseArgs,
    #[command(flatten)]
    study: StudyArgs,
    /// Representative station as a fraction of the span (Appendix B: about 0.75).
    #[arg(long, value_name = "FRACTION", default_value_t = DEFAULT_SPAN_FRACTION)]
    at: f64,
    /// Print the `flutter --json` object plus "section": {section, span_fraction, bending_hz, torsion_hz}.
    #[arg(long)]
    json: bool,
    /// Write the tracked eigenvalues per speed as CSV (as `flutter --locus`).
    #[arg(long, value_name = "FILE.csv")]
    locus: Option<PathBuf>,
    /// Draw the root locus, SVG or PNG by extension.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
}

/// `--aero` of `section`: the strip theories with one κ for the whole section (sst, tst); MST's
/// spanwise κ(y) does not apply to a section, so it is neither listed nor accepted.
pub fn section_aero(arg: Arg) -> Arg {
    let uniform = StripTheory::value_variants().iter().filter(|t| **t != StripTheory::Mst).filter_map(|t| t.to_possible_value());
    let parser = PossibleValuesParser::new(uniform).try_map(|name| StripTheory::from_str(&name, false));
    arg.value_parser(parser).help("Strip theory: sst (2-D) or tst (uniform κ̄); MST does not apply to a section.")
}

/// `barchain section`.
pub fn run(args: SectionArgs) -> Result<(), CliError> {
    check_table_and_plot(("--locus", &args.locus), &args.plot, &args.case.case)?;
    let case = args.case.load()?;
    let method = args.study.method()?;
    let tuned = TypicalSection::from_case(&case, args.at)?;
    let (model, modes, scaling) = tuned.section.modal_model(&case, args.study.aero)?;
    let speeds = flutter_speeds(args.study.speeds, &case, &model)?;
    let result = analyse(&model, method, &speeds).map_err(Error::from)?;
    check_finite_result(&modes.info, &result)?;
    let names = args.study.names(method);
    let title = format!("{} — typical section at {:.0} % span — {}, {} flow, {} method", case.name, 100.0 * args.at, names[0], names[1], names[2]);
    write_locus_and_plot(&args.locus, &args.plot, &title, &result)?;
    if args.json {
        let mut value = flutter_report_json(&case, &names, &modes.info, &result, &scaling.source, None)?;
        value["section"] = serde_json::to_value(&tuned).map_err(|e| Error::Output(e.to_string()))?;
        print_json(&value)
    } else {
        let s = &tuned.section;
        println!(
            "{} — typical section (Appendix B) at {:.0} % span: {}, {} flow, {} method ({})",
            case.name, 100.0 * args.at, names[0], names[1], names[2], scaling.source
        );
        println!(
            "tuned to uncoupled bar-chain 1B {:.4} Hz, 1T {:.4} Hz: m = {} kg/m, μ = {} kg·m, x_CG = {:.5} m, k_ζ = {:.6e} N/m², k_θ = {:.6e} N·m/m",
            tuned.bending_hz, tuned.torsion_hz, s.mass, s.inertia, s.x_cg, s.plunge_stiffness, s.pitch_stiffness
        );
        print!("{}", report::modes_table(&modes.info));
        print!("{}", report::stability_text(&result));
        Ok(())
    }
}
