//! The barchain command line: parse arguments, call the library, print. No physics here.

use barchain::case::Case;
use barchain::report;
use barchain::flutter::{analyse, Stability};
use barchain::structure::{BarChain, ModeSolver, Modes};
use barchain::study::parse_speeds;
use barchain::{Error, Wing};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[path = "../cli/static_section.rs"]
mod static_section;
#[path = "../cli/slurm.rs"]
mod slurm;
#[path = "../cli/outputs.rs"]
mod outputs;
#[path = "../cli/sweep.rs"]
mod sweep;
#[path = "../cli/plot.rs"]
mod plot;

const CASE_HELP: &str = "\
CASE FILE (TOML; chord fractions from the leading edge, SI units):
  name, density [kg/m³]
  [wing]       semi_span [m], chord [m], sweep_deg (0), edge_velocity_factor (TST/MST only),
               lift_slope (2π), sweep_root = \"rotated\" | \"streamwise\" (rotated)
  [structure]  mass [kg/m], inertia [kg·m, about the CG], x_cg, x_ea, EI, GJ [N·m²]
               or [[structure.station]] rows (y plus the same fields; linear in y; 0..semi_span)
  [[structure.point_mass]]  y [m] or \"tip\", mass [kg], inertia [kg·m²], x (local x_cg);
               lumped at the nearest joint
  [aero]       tst_kappa = number | \"formula\" | \"vlm\" (vlm), mst_kappa = \"formula\" | \"vlm\",
               deficiency_a, deficiency_b (3-D lift deficiency; default §A4 formulas)
  [analysis]   segments (200), modes (3), damping_ratio (none), speeds = {from, to, step}
Any numeric field can be overridden: --set structure.EI=1.2e7 (repeatable);
station and point-mass fields are addressed as structure.station.2.GJ, structure.point_mass.0.mass.
Exit codes: 0 ok, 2 bad input, 1 analysis failure.";

#[derive(Parser)]
#[command(name = "barchain", version, about = "Flutter and divergence of slender wings with Hencky's bar-chain model", after_help = CASE_HELP)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Natural modes of the bar chain (§S4): index, label, frequency, bending-energy fraction.
    #[command(after_help = CASE_HELP)]
    Modes {
        #[command(flatten)]
        case: CaseArgs,
        /// Print one JSON object {case, segments, modes: [{index, label, frequency_hz, bending_fraction}], version}.
        #[arg(long)]
        json: bool,
        /// Use the dense O(n³) reference solver instead of the banded O(n) one.
        #[arg(long)]
        dense: bool,
    },
    /// Flutter and divergence (§F2–§F5): crossings (onset/offset), frequencies, divergence.
    #[command(after_help = CASE_HELP)]
    Flutter(FlutterArgs),
    /// Static aeroelastic response at an incidence (§N): bending and torsion along the span, tip
    /// deflection and twist, root bending moment; refuses speeds at or beyond divergence.
    #[command(name = "static", after_help = CASE_HELP)]
    Static(static_section::StaticArgs),
    /// Typical-section flutter (paper Appendix B): pitch–plunge section at 75 % span with springs
    /// tuned to the uncoupled bar-chain frequencies; same airload, solvers and output as `flutter`.
    #[command(after_help = CASE_HELP)]
    Section(static_section::SectionArgs),
    /// Flutter and divergence boundary of every design of a design space (grid / LHS / Sobol):
    /// screened on the GPU (or CPU), flagged designs refined in f64; CSV dataset + JSON manifest + plot.
    Sweep(sweep::SweepArgs),
    /// Join shard datasets (from `sweep --shard I/N`) into one, sorted by design index.
    Merge {
        /// Shard datasets (CSV with their .manifest.json beside them).
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Merged dataset.
        #[arg(long)]
        out: PathBuf,
        /// Merge even when designs of the sweep are in no part (they are listed).
        #[arg(long)]
        allow_missing: bool,
        /// Replace an existing dataset or manifest at --out (never a part).
        #[arg(long)]
        force: bool,
    },
    /// Re-plot a sweep dataset (CSV or Parquet): flutter speed by unstable mode, or coloured by speed.
    Plot(plot::PlotArgs),
    /// Validate a case file (and overrides) without analysing it.
    #[command(after_help = CASE_HELP)]
    Check {
        #[command(flatten)]
        case: CaseArgs,
    },
}

/// Options of `barchain flutter`.
#[derive(Args)]
struct FlutterArgs {
    #[command(flatten)]
    case: CaseArgs,
    /// Strip theory: sst (2-D), tst (uniform κ̄), mst (spanwise κ(y)).
    #[arg(long, value_enum, default_value = "sst")]
    aero: AeroArg,
    /// Airload: unsteady (C(k), lag states) or squ (simplified quasi-unsteady).
    #[arg(long, value_enum, default_value = "unsteady")]
    flow: FlowArg,
    /// Method: pk (unsteady), p (squ), ss (lag-state p method, unsteady). Default: pk for unsteady, p for squ.
    #[arg(long, value_enum)]
    method: Option<MethodArg>,
    /// Speeds FROM:TO:STEP in m/s. Default: the case's analysis.speeds, else 1 : (2 × divergence or 400) : 1.
    #[arg(long, value_name = "FROM:TO:STEP")]
    speeds: Option<String>,
    /// Print one JSON object {case, aero, flow, method, modes, flutter, crossings, divergence, warnings, version}.
    #[arg(long)]
    json: bool,
    /// Write the tracked eigenvalues per speed as CSV (speed_m_s, mode, real, imag, damping_ratio, frequency_hz).
    #[arg(long, value_name = "FILE.csv")]
    locus: Option<PathBuf>,
    /// Draw the root locus (real part and frequency vs speed), SVG or PNG by extension.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Repeat with twice the modes and warn when the flutter speed moves > 2 % or its mode changes.
    #[arg(long)]
    check_modes: bool,
    /// With --quasi-linear: incidence α [deg] of the static response (§N).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    alpha: Option<f64>,
    /// Quasi-linear inertia (§N): at each speed the static response at --alpha, the effective torsional
    /// inertia μ l + Δμ, recomputed wind-off modes (added to --locus/--plot) and the flutter roots.
    #[arg(long)]
    quasi_linear: bool,
    /// Gradients of the flutter speed, flutter frequency and divergence speed (theory.md §G) with
    /// respect to case fields, comma-separated; `a+b` scales fields together (per unit relative change).
    #[arg(long, value_name = "FIELD,…")]
    gradient: Option<String>,
    /// With --quasi-linear: leave point bodies (tip rod) out of Δμ (§N option; default: included).
    #[arg(long)]
    exclude_bodies: bool,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum AeroArg {
    Sst,
    Tst,
    Mst,
}

#[derive(Clone, Copy, Debug, PartialEq, clap::ValueEnum)]
enum FlowArg {
    Unsteady,
    Squ,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum MethodArg {
    Pk,
    P,
    Ss,
}

/// The case file and its overrides, shared by every analysis command.
#[derive(Args)]
struct CaseArgs {
    /// Wing case file (TOML).
    case: PathBuf,
    /// Bar-chain segments n (overrides analysis.segments; default 200).
    #[arg(long)]
    segments: Option<usize>,
    /// Retained coupled modes (overrides analysis.modes; default 3).
    #[arg(long)]
    modes: Option<usize>,
    /// Override a numeric case field, e.g. --set structure.EI=1.2e7 (repeatable).
    #[arg(long = "set", value_name = "FIELD=VALUE")]
    overrides: Vec<String>,
}

impl CaseArgs {
    fn load(&self) -> Result<Case, Error> {
        let mut overrides = self.overrides.clone();
        if let Some(n) = self.segments {
            overrides.push(format!("analysis.segments={n}"));
        }
        if let Some(k) = self.modes {
            overrides.push(format!("analysis.modes={k}"));
        }
        Case::load_with_overrides(&self.case, &overrides).map_err(Error::Case)
    }
}

fn flutter_command(args: FlutterArgs) -> Result<(), Error> {
    outputs::check_table_and_plot(("--locus", &args.locus), &args.plot, &args.case.case)?;
    let case = args.case.load()?;
    let theory = static_section::theory_of(args.aero);
    let method = static_section::method_of(args.method, args.flow)?;
    let wing = Wing::build(&case, theory)?;
    let speeds = barchain::study::flutter_speeds(args.speeds.as_deref(), &case, &wing.model)?;
    if args.quasi_linear || args.alpha.is_some() {
        if args.gradient.is_some() {
            return Err(Error::Usage("--gradient is for the linear analysis; it cannot be combined with --quasi-linear/--alpha".into()));
        }
        return static_section::quasi_linear_command(&args, &case, &wing, method, &speeds);
    }
    let mut result = analyse(&wing.model, method, &speeds)?;
    barchain::study::check_finite_result(&wing.modes.info, &result)?;
    if args.check_modes {
        barchain::case::validate_work(speeds.len(), 2 * case.analysis.modes).map_err(|e| Error::Usage(format!("--check-modes: {e}")))?;
        let mut doubled = case.clone();
        doubled.analysis.modes = 2 * case.analysis.modes;
        let wide = analyse(&Wing::build(&doubled, theory)?.model, method, &speeds)?;
        if let Some(w) = modal_convergence_warning(&result, &wide, case.analysis.modes) {
            result.warnings.push(w);
        }
    }
    let gradient_of = |list: &str| barchain::gradient::gradients(&wing, theory, method, &result, &barchain::gradient::Parameter::parse_list(list, &case)?);
    let gradient = args.gradient.as_deref().map(gradient_of).transpose()?;
    if let Some(path) = &args.locus {
        let text = report::locus_csv(&result.locus).map_err(|e| Error::Output(format!("{}: {e}", path.display())))?;
        std::fs::write(path, text).map_err(|e| Error::Output(format!("{}: {e}", path.display())))?;
    }
    let names = (format!("{:?}", args.aero).to_lowercase(), format!("{:?}", args.flow).to_lowercase(), format!("{method:?}").to_lowercase());
    if let Some(path) = &args.plot {
        let title = format!("{} — {}, {} flow, {} method", case.name, names.0, names.1, names.2);
        report::plot::root_locus(path, &title, &result).map_err(|e| Error::Output(format!("{}: {e}", path.display())))?;
    }
    if args.json {
        let names = [names.0.clone(), names.1.clone(), names.2.clone()];
        let rep = barchain::study::flutter_report_json(&case, &names, &wing.modes.info, &result, &wing.scaling.source, gradient.as_ref())?;
        println!("{rep}");
    } else {
        println!("{} — {}, {} flow, {} method, {} segments, {} modes ({})", case.name, names.0, names.1, names.2,
            case.analysis.segments, case.analysis.modes, wing.scaling.source);
        print!("{}", report::modes_table(&wing.modes.info));
        print!("{}", report::stability_text(&result));
        if let Some(g) = &gradient {
            print!("{}", report::gradient_text(g));
        }
    }
    Ok(())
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

fn run(cli: Cli) -> Result<(), Error> {
    match cli.command {
        Command::Modes { case, json, dense } => {
            let case = case.load()?;
            let chain = BarChain::from_case(&case, case.analysis.segments);
            // The dense reference is O(n³): about 10 s at 1 000 segments.
            const MAX_DENSE_SEGMENTS: usize = 1_000;
            if dense && case.analysis.segments > MAX_DENSE_SEGMENTS {
                return Err(Error::Usage(format!("--dense: {} segments, at most {MAX_DENSE_SEGMENTS} for the O(n³) dense reference (the banded solver takes up to {})", case.analysis.segments, barchain::case::MAX_SEGMENTS)));
            }
            let solver = if dense { ModeSolver::Dense } else { ModeSolver::Banded };
            let modes = Modes::compute(&chain, case.analysis.modes, solver)?;
            barchain::study::check_finite_modes(&modes.info)?;
            if json {
                let rep = report::ModesReport {
                    case: &case.name,
                    segments: case.analysis.segments,
                    modes: &modes.info,
                    version: barchain::VERSION,
                };
                println!("{}", serde_json::to_string(&rep).map_err(|e| Error::Output(e.to_string()))?);
            } else {
                println!("{} — {} segments", case.name, case.analysis.segments);
                print!("{}", report::modes_table(&modes.info));
            }
        }
        Command::Flutter(args) => flutter_command(args)?,
        Command::Static(args) => static_section::static_command(args)?,
        Command::Section(args) => static_section::section_command(args)?,
        Command::Sweep(args) => sweep::sweep_command(args)?,
        Command::Merge { parts, out, allow_missing, force } => {
            let report = barchain::sweep::merge(&parts, &out, barchain::sweep::MergeOptions { allow_missing, force })?;
            let plot = barchain::sweep::write_summary_plot(&out, &report.manifest.spec)?;
            println!("{report}; plot {}", plot.display());
        }
        Command::Plot(args) => plot::run(args)?,
        Command::Check { case } => {
            let path = case.case.clone();
            let case = case.load()?;
            println!("{}: ok ({})", path.display(), case.name);
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
