//! `barchain static`, `barchain section` and `barchain flutter --alpha DEG --quasi-linear`
//! (theory.md §N, paper Appendix B): argument structs and printing only — the physics lives in
//! `barchain::statics` and `barchain::section`. A child module of the CLI, so it reuses its
//! case/speed arguments and helpers.

use super::{parse_speeds, AeroArg, CaseArgs, FlowArg, FlutterArgs, MethodArg};
use barchain::aero::StripTheory;
use barchain::case::Case;
use barchain::flutter::{analyse, Flow, Method, Stability};
use barchain::study::{flutter_report_json, flutter_speeds};
use barchain::section::{TypicalSection, DEFAULT_SPAN_FRACTION};
use barchain::statics::{quasi_linear_flutter, static_response_plot, QuasiLinear, QuasiLinearOptions, StaticProblem, StaticResponse};
use barchain::{report, Error, Wing};
use clap::Args;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Options of `barchain static`.
#[derive(Args)]
pub(super) struct StaticArgs {
    #[command(flatten)]
    case: CaseArgs,
    /// Incidence α [deg] of every section, normal to the elastic axis (the root angle of attack when unswept).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    alpha: f64,
    /// Strip theory of the steady airload: sst (2-D), tst (uniform κ̄), mst (spanwise κ(y)).
    #[arg(long, value_enum, default_value = "sst")]
    aero: AeroArg,
    /// Speeds FROM:TO:STEP in m/s, all below divergence. Default: about ten round speeds below the static divergence.
    #[arg(long, value_name = "FROM:TO:STEP")]
    speeds: Option<String>,
    /// Print one JSON object {case, aero, alpha_deg, speeds: [{speed_m_s, tip_deflection_m, tip_twist_deg, root_bending_moment_n_m, y, bending_m, torsion_deg}], divergence, normalisation, version}.
    #[arg(long)]
    json: bool,
    /// Write the spanwise responses as CSV (speed_m_s, y_m, bending_m, torsion_deg, y_over_span, bending_over_span, torsion_over_alpha).
    #[arg(long, value_name = "FILE.csv")]
    csv: Option<PathBuf>,
    /// Draw ζ/l and θ/α against y/l (the paper's Figure 12), SVG or PNG by extension.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
}

/// Options of `barchain section`.
#[derive(Args)]
pub(super) struct SectionArgs {
    #[command(flatten)]
    case: CaseArgs,
    /// Strip theory: sst (2-D) or tst (uniform κ̄); MST does not apply to a section.
    #[arg(long, value_enum, default_value = "sst")]
    aero: AeroArg,
    /// Airload: unsteady (C(k), lag states) or squ (simplified quasi-unsteady).
    #[arg(long, value_enum, default_value = "unsteady")]
    flow: FlowArg,
    /// Method: pk (unsteady), p (squ), ss (lag-state p method, unsteady). Default: pk for unsteady, p for squ.
    #[arg(long, value_enum)]
    method: Option<MethodArg>,
    /// Representative station as a fraction of the span (Appendix B: about 0.75).
    #[arg(long, value_name = "FRACTION", default_value_t = DEFAULT_SPAN_FRACTION)]
    at: f64,
    /// Speeds FROM:TO:STEP in m/s. Default: the case's analysis.speeds, else 1 : (2 × divergence or 400) : 1.
    #[arg(long, value_name = "FROM:TO:STEP")]
    speeds: Option<String>,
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

/// The strip theory named on the command line.
pub(super) fn theory_of(aero: AeroArg) -> StripTheory {
    match aero {
        AeroArg::Sst => StripTheory::Sst,
        AeroArg::Tst => StripTheory::Tst,
        AeroArg::Mst => StripTheory::Mst,
    }
}

/// The stability method for a flow ([`barchain::study::method_for`]).
pub(super) fn method_of(method: Option<MethodArg>, flow: FlowArg) -> Result<Method, Error> {
    let method = method.map(|m| match m {
        MethodArg::Pk => Method::Pk,
        MethodArg::P => Method::P,
        MethodArg::Ss => Method::Ss,
    });
    barchain::study::method_for(method, if flow == FlowArg::Squ { Flow::Squ } else { Flow::Unsteady })
}

fn output_error(path: &Path) -> impl Fn(String) -> Error + '_ {
    move |e| Error::Output(format!("{}: {e}", path.display()))
}

fn print_json(value: &Value) -> Result<(), Error> {
    println!("{}", serde_json::to_string(value).map_err(|e| Error::Output(e.to_string()))?);
    Ok(())
}

/// The largest 1–2–5 step not above `x`.
fn round_step(x: f64) -> f64 {
    let decade = 10f64.powf(x.log10().floor());
    [5.0, 2.0, 1.0].into_iter().map(|m| m * decade).find(|s| *s <= x).unwrap_or(decade)
}

/// `barchain static`.
pub(super) fn static_command(args: StaticArgs) -> Result<(), Error> {
    super::outputs::check_table_and_plot(("--csv", &args.csv), &args.plot, &args.case.case)?;
    let case = args.case.load()?;
    if !args.alpha.is_finite() || args.alpha.abs() >= 90.0 {
        return Err(Error::Usage(format!("--alpha {}: give a finite incidence in degrees, |α| < 90", args.alpha)));
    }
    let theory = theory_of(args.aero);
    let problem = StaticProblem::for_case(&case, theory)?;
    let divergence = problem.divergence_m_s;
    let speeds = match &args.speeds {
        Some(text) => parse_speeds(text)?,
        None => {
            let top = divergence.unwrap_or(problem.divergence_scan_limit_m_s / 2.0);
            let step = round_step(top / 10.0);
            (1..).map(|k| k as f64 * step).take_while(|u| *u < top * (1.0 - 1e-6)).take(20).collect()
        }
    };
    let beyond = |u_d: f64| speeds.iter().copied().find(|u| *u >= u_d * (1.0 - 1e-9)).map(|bad| (u_d, bad));
    if let Some((u_d, bad)) = divergence.and_then(beyond) {
        return Err(Error::Usage(format!(
            "speed {bad} m/s is at or beyond the static divergence speed {u_d:.3} m/s ({} aero): the static response does not exist there; ask for speeds below it",
            format!("{:?}", args.aero).to_lowercase()
        )));
    }
    let alpha = args.alpha.to_radians();
    let responses: Vec<StaticResponse> = speeds.iter().map(|&u| problem.solve(u, alpha)).collect::<Result<_, _>>()?;
    for r in &responses {
        let fields = [&r.y_mid, &r.bending_angles, &r.torsion, &r.midpoint_deflection, &r.joint_deflection, &r.lift];
        let totals = [r.root_shear_n, r.root_bending_moment_n_m, r.root_torque_n_m];
        barchain::ensure_finite(&format!("the static response at {} m/s", r.speed_m_s), fields.into_iter().flatten().copied().chain(totals))?;
    }
    let span = case.wing.semi_span;
    let aero = format!("{:?}", args.aero).to_lowercase();
    if let Some(path) = &args.csv {
        let mut text = String::from("speed_m_s,y_m,bending_m,torsion_deg,y_over_span,bending_over_span,torsion_over_alpha\n");
        for r in &responses {
            for i in 0..r.y_mid.len() {
                let over_alpha = if alpha != 0.0 { r.torsion[i] / alpha } else { 0.0 };
                text += &format!(
                    "{},{},{:e},{:e},{},{:e},{:e}\n",
                    r.speed_m_s,
                    r.y_mid[i],
                    r.midpoint_deflection[i],
                    r.torsion[i].to_degrees(),
                    r.y_mid[i] / span,
                    r.midpoint_deflection[i] / span,
                    over_alpha
                );
            }
        }
        std::fs::write(path, text).map_err(|e| output_error(path)(e.to_string()))?;
    }
    if let Some(path) = &args.plot {
        let title = format!("{} — static response, {aero}, α = {}°", case.name, args.alpha);
        static_response_plot(path, &title, span, &responses).map_err(output_error(path))?;
    }
    let divergence_json = divergence.map(|u| json!({"speed_m_s": u, "method": "full-order steady bar chain, det(K − U²A) = 0"}));
    if args.json {
        let speeds_json: Vec<Value> = responses
            .iter()
            .map(|r| {
                json!({
                    "speed_m_s": r.speed_m_s,
                    "tip_deflection_m": r.tip_deflection_m(),
                    "tip_twist_deg": r.tip_twist_rad().to_degrees(),
                    "root_bending_moment_n_m": r.root_bending_moment_n_m,
                    "root_torque_n_m": r.root_torque_n_m,
                    "lift_n": r.root_shear_n,
                    "y": r.y_mid,
                    "bending_m": r.midpoint_deflection,
                    "torsion_deg": r.torsion.iter().map(|t| t.to_degrees()).collect::<Vec<f64>>(),
                })
            })
            .collect();
        print_json(&json!({
            "case": case.name,
            "aero": aero,
            "alpha_deg": args.alpha,
            "segments": case.analysis.segments,
            "speeds": speeds_json,
            "divergence": divergence_json,
            "normalisation": "y: segment midpoints [m]; bending ζ at the midpoints [m]; the plot shows y/l, ζ/l and θ/α (l the semi-span)",
            "version": barchain::VERSION,
        }))
    } else {
        println!("{} — static response (§N), {aero} steady airload, α = {}°, {} segments", case.name, args.alpha, case.analysis.segments);
        println!("{:>10}  {:>14}  {:>8}  {:>14}  {:>16}  {:>12}", "speed m/s", "tip defl. m", "tip/l %", "tip twist deg", "root moment N·m", "lift N");
        for r in &responses {
            println!(
                "{:>10.3}  {:>14.6e}  {:>8.3}  {:>14.6}  {:>16.6e}  {:>12.6e}",
                r.speed_m_s,
                r.tip_deflection_m(),
                100.0 * r.tip_deflection_m() / span,
                r.tip_twist_rad().to_degrees(),
                r.root_bending_moment_n_m,
                r.root_shear_n
            );
        }
        match divergence {
            Some(u) => println!("static divergence: {u:.3} m/s (full-order)"),
            None => println!("static divergence: none below {:.1} m/s", problem.divergence_scan_limit_m_s),
        }
        Ok(())
    }
}

/// `barchain section`.
pub(super) fn section_command(args: SectionArgs) -> Result<(), Error> {
    super::outputs::check_table_and_plot(("--locus", &args.locus), &args.plot, &args.case.case)?;
    let case = args.case.load()?;
    let theory = theory_of(args.aero);
    let method = method_of(args.method, args.flow)?;
    let tuned = TypicalSection::from_case(&case, args.at)?;
    let (model, modes, scaling) = tuned.section.modal_model(&case, theory)?;
    let speeds = flutter_speeds(args.speeds.as_deref(), &case, &model)?;
    let result = analyse(&model, method, &speeds)?;
    barchain::study::check_finite_result(&modes.info, &result)?;
    let names = [format!("{:?}", args.aero).to_lowercase(), format!("{:?}", args.flow).to_lowercase(), format!("{method:?}").to_lowercase()];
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

fn write_locus_and_plot(locus: &Option<PathBuf>, plot: &Option<PathBuf>, title: &str, result: &Stability) -> Result<(), Error> {
    if let Some(path) = locus {
        let text = report::locus_csv(&result.locus).map_err(|e| output_error(path)(e.to_string()))?;
        std::fs::write(path, text).map_err(|e| output_error(path)(e.to_string()))?;
    }
    if let Some(path) = plot {
        report::plot::root_locus(path, title, result).map_err(output_error(path))?;
    }
    Ok(())
}

/// `barchain flutter --alpha DEG --quasi-linear` (§N, §V row V9).
pub(super) fn quasi_linear_command(args: &FlutterArgs, case: &Case, wing: &Wing, method: Method, speeds: &[f64]) -> Result<(), Error> {
    // Each speed re-solves the static response and the wind-off modes (about 1 ms at n = 200).
    const MAX_QUASI_LINEAR_SPEEDS: usize = 8_000;
    if speeds.len() > MAX_QUASI_LINEAR_SPEEDS {
        return Err(Error::Usage(format!("--quasi-linear: {} speeds, at most {MAX_QUASI_LINEAR_SPEEDS} (each re-solves the static response and the modes): give a coarser --speeds", speeds.len())));
    }
    let Some(alpha_deg) = args.alpha.filter(|_| args.quasi_linear) else {
        return Err(Error::Usage(
            "linear flutter does not depend on the incidence: --alpha needs --quasi-linear, and --quasi-linear needs --alpha DEG".into(),
        ));
    };
    if !alpha_deg.is_finite() || alpha_deg.abs() >= 90.0 {
        return Err(Error::Usage(format!("--alpha {alpha_deg}: give a finite incidence in degrees, |α| < 90")));
    }
    if args.check_modes {
        return Err(Error::Usage("--check-modes is not available with --quasi-linear".into()));
    }
    let options = QuasiLinearOptions { alpha_rad: alpha_deg.to_radians(), include_bodies: !args.exclude_bodies, ..Default::default() };
    let ql = QuasiLinear::new(wing, options)?;
    let result = quasi_linear_flutter(&ql, method, speeds)?;
    let names = [format!("{:?}", args.aero).to_lowercase(), format!("{:?}", args.flow).to_lowercase(), format!("{method:?}").to_lowercase()];
    let title = format!("{} — quasi-linear, α = {alpha_deg}° — {}, {} flow, {} method (with the wind-off frequencies)", case.name, names[0], names[1], names[2]);
    write_locus_and_plot(&args.locus, &args.plot, &title, &result.with_wind_off_locus())?;
    let stability = &result.stability;
    barchain::study::check_finite_result(&wing.modes.info, stability)?;
    if args.json {
        let mut value = flutter_report_json(case, &names, &wing.modes.info, stability, &wing.scaling.source, None)?;
        let tips: Vec<Value> = result
            .speeds
            .iter()
            .zip(&result.tip_static)
            .map(|(u, (w, t))| json!({"speed_m_s": u, "tip_deflection_m": w, "tip_twist_deg": t.to_degrees()}))
            .collect();
        value["quasi_linear"] = json!({
            "alpha_deg": alpha_deg,
            "include_bodies": options.include_bodies,
            "static_divergence_m_s": stability.divergence_m_s,
            "wind_off": result.wind_off,
            "static": tips,
        });
        print_json(&value)
    } else {
        println!(
            "{} — {}, {} flow, {} method, {} segments, {} modes ({}), quasi-linear inertia (§N) at α = {alpha_deg}°",
            case.name, names[0], names[1], names[2], case.analysis.segments, case.analysis.modes, wing.scaling.source
        );
        print!("{}", report::modes_table(&wing.modes.info));
        print!("{}", report::stability_text(stability).replace("divergence:", "static divergence (full-order):"));
        if let Some(f) = stability.flutter() {
            let j = result.speeds.iter().position(|u| *u >= f.speed_m_s).unwrap_or(result.speeds.len() - 1);
            let at = result.speeds[j];
            let freqs: Vec<String> = result
                .wind_off
                .iter()
                .filter(|w| w.speed_m_s == at)
                .map(|w| format!("{} {:.3} Hz", w.mode, w.frequency_hz))
                .collect();
            let (tip, twist) = result.tip_static[j];
            println!(
                "at {at:.2} m/s: static tip deflection {tip:.5} m ({:.2} % span), tip twist {:.4}°; wind-off {}",
                100.0 * tip / case.wing.semi_span,
                twist.to_degrees(),
                freqs.join(", ")
            );
        }
        Ok(())
    }
}
