//! `barchain flutter`: flutter and divergence of a wing (§F2–§F5), with the optional modal
//! convergence check, gradients (§G) and the quasi-linear variant ([`crate::quasi_linear`]).

use crate::args::{CaseArgs, StudyArgs};
use crate::error::CliError;
use crate::outputs::{check_table_and_plot, print_json, write_locus_and_plot};
use barchain::flutter::{analyse, Stability};
use barchain::gradient::{gradients, Parameter};
use barchain::{report, study, WingModel};
use clap::Args;
use std::path::PathBuf;

/// Options of `barchain flutter`.
#[derive(Args)]
pub struct FlutterArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    #[command(flatten)]
    pub study: StudyArgs,
    /// Print one JSON object {case, aero, flow, method, modes, flutter, crossings, divergence, warnings, version}.
    #[arg(long)]
    pub json: bool,
    /// Write the tracked eigenvalues per speed as CSV (speed_m_s, mode, real [1/s], imag [rad/s], damping_ratio, frequency_hz).
    #[arg(long, value_name = "FILE.csv")]
    pub locus: Option<PathBuf>,
    /// Draw the root locus (real part and frequency vs speed), SVG or PNG by extension.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Repeat with twice the modes and warn when the flutter speed moves > 2 % or its mode changes.
    #[arg(long)]
    pub check_modes: bool,
    /// With --quasi-linear: incidence α [deg] of the static response (§N).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub alpha: Option<f64>,
    /// Quasi-linear inertia (§N): at each speed the static response at --alpha, the effective torsional
    /// inertia μ l + Δμ, recomputed wind-off modes (added to --locus/--plot) and the flutter roots.
    #[arg(long)]
    pub quasi_linear: bool,
    /// Gradients of the flutter speed, flutter frequency and divergence speed (theory.md §G) with
    /// respect to case fields, comma-separated; `a+b` scales fields together (per unit relative change).
    #[arg(long, value_name = "FIELD,…")]
    pub gradient: Option<String>,
    /// With --quasi-linear: leave point bodies (tip rod) out of Δμ (§N option; default: included).
    #[arg(long)]
    pub exclude_bodies: bool,
}

/// `barchain flutter`.
pub fn run(args: FlutterArgs) -> Result<(), CliError> {
    check_table_and_plot(("--locus", &args.locus), &args.plot, &args.case.case)?;
    let case = args.case.load()?;
    let theory = args.study.aero;
    let method = args.study.method()?;
    let wing = WingModel::build(&case, theory)?;
    let speeds = study::flutter_speeds(args.study.speeds, &case, &wing.model)?;
    if args.quasi_linear || args.alpha.is_some() {
        if args.gradient.is_some() {
            return Err(CliError::Usage("--gradient is for the linear analysis; it cannot be combined with --quasi-linear/--alpha".into()));
        }
        return crate::quasi_linear::run(&args, &case, &wing, method, &speeds);
    }
    let mut result = analyse(&wing.model, method, &speeds).map_err(barchain::Error::from)?;
    study::check_finite_result(&wing.modes.info, &result)?;
    if args.check_modes {
        barchain::case::validate_work(speeds.len(), 2 * case.analysis.modes).map_err(|e| CliError::Usage(format!("--check-modes: {e}")))?;
        let mut doubled = case.clone();
        doubled.analysis.modes = 2 * case.analysis.modes;
        let wide = analyse(&WingModel::build(&doubled, theory)?.model, method, &speeds).map_err(barchain::Error::from)?;
        if let Some(w) = modal_convergence_warning(&result, &wide, case.analysis.modes) {
            result.warnings.push(w);
        }
    }
    let gradient_of = |list: &str| gradients(&wing, theory, method, &result, &Parameter::parse_list(list, &case)?);
    let gradient = args.gradient.as_deref().map(gradient_of).transpose()?;
    let names = args.study.names(method);
    let title = format!("{} — {}, {} flow, {} method", case.name, names[0], names[1], names[2]);
    write_locus_and_plot(&args.locus, &args.plot, &title, &result)?;
    if args.json {
        print_json(&study::flutter_report_json(&case, &names, &wing.modes.info, &result, &wing.scaling.source, gradient.as_ref())?)
    } else {
        println!(
            "{} — {}, {} flow, {} method, {} segments, {} modes ({})",
            case.name, names[0], names[1], names[2], case.analysis.segments, case.analysis.modes, wing.scaling.source
        );
        print!("{}", report::modes_table(&wing.modes.info));
        print!("{}", report::stability_text(&result));
        if let Some(g) = &gradient {
            print!("{}", report::gradient_text(g));
        }
        Ok(())
    }
}

/// §F5/issue: warn when doubling the modes moves the first flutter speed by > 2 % or changes
/// the unstable mode.
fn modal_convergence_warning(base: &Stability, wide: &Stability, modes: usize) -> Option<String> {
    let describe = |s: &Stability| s.flutter().map_or("no flutter".to_string(), |f| format!("{:.2} m/s ({})", f.speed_m_s, f.mode));
    let moved = match (base.flutter(), wide.flutter()) {
        (Some(a), Some(b)) => (a.speed_m_s - b.speed_m_s).abs() > 0.02 * a.speed_m_s || a.mode != b.mode,
        (None, None) => false,
        _ => true,
    };
    moved.then(|| format!("modal convergence: {modes} modes give flutter {}, {} modes give {}", describe(base), 2 * modes, describe(wide)))
}
