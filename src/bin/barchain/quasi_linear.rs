//! `barchain flutter --alpha DEG --quasi-linear` (theory.md §N): printing only — the physics
//! lives in `barchain::statics`.

use crate::error::CliError;
use crate::flutter::FlutterArgs;
use crate::outputs::{print_json, write_locus_and_plot};
use barchain::case::Case;
use barchain::flutter::Method;
use barchain::statics::{quasi_linear_flutter, QuasiLinear, QuasiLinearOptions};
use barchain::study::flutter_report_json;
use barchain::{report, WingModel};
use serde_json::{json, Value};

/// `barchain flutter --alpha DEG --quasi-linear` (§N, §V row V9).
pub fn run(args: &FlutterArgs, case: &Case, wing: &WingModel, method: Method, speeds: &[f64]) -> Result<(), CliError> {
    // Each speed re-solves the static response and the wind-off modes (about 1 ms at n = 200).
    const MAX_QUASI_LINEAR_SPEEDS: usize = 8_000;
    if speeds.len() > MAX_QUASI_LINEAR_SPEEDS {
        return Err(CliError::Usage(format!("--quasi-linear: {} speeds, at most {MAX_QUASI_LINEAR_SPEEDS} (each re-solves the static response and the modes): give a coarser --speeds", speeds.len())));
    }
    let Some(alpha_deg) = args.alpha.filter(|_| args.quasi_linear) else {
        return Err(CliError::Usage(
            "linear flutter does not depend on the incidence: --alpha needs --quasi-linear, and --quasi-linear needs --alpha DEG".into(),
        ));
    };
    if !alpha_deg.is_finite() || alpha_deg.abs() >= 90.0 {
        return Err(CliError::Usage(format!("--alpha {alpha_deg}: give a finite incidence in degrees, |α| < 90")));
    }
    if args.check_modes {
        return Err(CliError::Usage("--check-modes is not available with --quasi-linear".into()));
    }
    let options = QuasiLinearOptions { alpha_rad: alpha_deg.to_radians(), include_bodies: !args.exclude_bodies, ..Default::default() };
    let ql = QuasiLinear::new(wing, options)?;
    let result = quasi_linear_flutter(&ql, method, speeds)?;
    let names = args.study.names(method);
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
