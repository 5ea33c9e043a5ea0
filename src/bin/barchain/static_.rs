//! `barchain static`: the static aeroelastic response at an incidence (theory.md §N): bending and
//! torsion along the span, tip deflection and twist, root bending moment. Printing only — the
//! physics lives in `barchain::statics`.

use crate::args::{name, CaseArgs};
use crate::error::{output_error, CliError};
use crate::outputs::{check_table_and_plot, print_json};
use barchain::aero::StripTheory;
use barchain::case::SpeedRange;
use barchain::report::statics::static_response_plot;
use barchain::statics::{linear_range_warning, StaticProblem, StaticResponse};
use clap::Args;
use serde_json::{json, Value};
use std::path::PathBuf;

/// Options of `barchain static`.
#[derive(Args)]
pub struct StaticArgs {
    #[command(flatten)]
    case: CaseArgs,
    /// Incidence α [deg] of every section, normal to the elastic axis (the root angle of attack when unswept).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    alpha: f64,
    /// Strip theory of the steady airload: sst (2-D), tst (uniform κ̄), mst (spanwise κ(y)).
    #[arg(long, value_enum, default_value = "sst")]
    aero: StripTheory,
    /// Speeds FROM:TO:STEP [m/s], all below divergence. Default: about ten round speeds up to 0.9 × the static divergence speed.
    #[arg(long, value_name = "FROM:TO:STEP")]
    speeds: Option<SpeedRange>,
    /// Print one JSON object {case, aero, alpha_deg, speeds: [{speed_m_s, tip_deflection_m, tip_twist_deg, root_bending_moment_n_m, y, bending_m, torsion_deg}] (SI units, angles in degrees), divergence, normalisation, speeds_note, warnings, version}.
    #[arg(long)]
    json: bool,
    /// Write the spanwise responses as CSV (speed_m_s, y_m, bending_m, torsion_deg, y_over_span, bending_over_span, torsion_over_alpha; the last three dimensionless).
    #[arg(long, value_name = "FILE.csv")]
    csv: Option<PathBuf>,
    /// Draw ζ/l and θ/α against y/l (the paper's Figure 12), SVG or PNG by extension.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
}

/// `barchain static`.
pub fn run(args: StaticArgs) -> Result<(), CliError> {
    check_table_and_plot(("--csv", &args.csv), &args.plot, &args.case.case)?;
    let case = args.case.load()?;
    if !args.alpha.is_finite() || args.alpha.abs() >= 90.0 {
        return Err(CliError::Usage(format!("--alpha {}: give a finite incidence in degrees, |α| < 90", args.alpha)));
    }
    let theory = args.aero;
    let problem = StaticProblem::for_case(&case, theory)?;
    let divergence = problem.divergence_m_s;
    let (speeds, speeds_note) = match &args.speeds {
        Some(range) => (range.speeds_m_s(), None),
        None => {
            let defaults = problem.default_speeds();
            (defaults.speeds, Some(defaults.note))
        }
    };
    let beyond = |u_d: f64| speeds.iter().copied().find(|u| *u >= u_d * (1.0 - 1e-9)).map(|bad| (u_d, bad));
    if let Some((u_d, bad)) = divergence.and_then(beyond) {
        return Err(CliError::Usage(format!(
            "speed {bad} m/s is at or beyond the static divergence speed {u_d:.3} m/s ({} aero): the static response does not exist there; ask for speeds below it",
            name(args.aero)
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
    let warning = linear_range_warning(&responses, span);
    let aero = name(args.aero);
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
            "speeds_note": speeds_note,
            "warnings": warning.iter().collect::<Vec<_>>(),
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
        if let Some(note) = &speeds_note {
            println!("note: {note}");
        }
        if let Some(warning) = &warning {
            println!("warning: {warning}");
        }
        Ok(())
    }
}

