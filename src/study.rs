//! One flutter study as the command line and the Python package run it: the speed grid
//! (`--speeds FROM:TO:STEP`, the case's `analysis.speeds`, or the default up to twice the
//! divergence speed), the finiteness checks of a result, and the `flutter --json` object.

use crate::case::Case;
use crate::flutter::{divergence_speed, Flow, Method, ModalModel, Stability};
use crate::structure::ModeInfo;
use crate::{report, Error};

/// The stability method for a flow: `pk` (unsteady) or `p` (SQU) by default; `ss` is unsteady only.
pub fn method_for(method: Option<Method>, flow: Flow) -> Result<Method, Error> {
    match (method, flow) {
        (None | Some(Method::Pk), Flow::Unsteady) => Ok(Method::Pk),
        (None | Some(Method::P), Flow::Squ) => Ok(Method::P),
        (Some(Method::Ss), Flow::Unsteady) => Ok(Method::Ss),
        (Some(Method::P), Flow::Unsteady) => Err(Error::Usage(
            "--method p is the SQU p method: use --flow squ, or --method ss for the unsteady lag-state p method".into(),
        )),
        (Some(_), Flow::Squ) => Err(Error::Usage("--flow squ is solved by --method p only".into())),
    }
}

/// Parses `FROM:TO:STEP` (m/s) into the speed grid, refusing what [`crate::case::validate_speeds`] refuses.
pub fn parse_speeds(text: &str) -> Result<Vec<f64>, Error> {
    let bad = |why: &str| Error::Usage(format!("--speeds `{text}`: {why} (expected FROM:TO:STEP in m/s, e.g. 1:300:1)"));
    let parts: Vec<f64> = text.split(':').map(|p| p.trim().parse::<f64>()).collect::<Result<_, _>>().map_err(|_| bad("not numbers"))?;
    let [from, to, step] = parts[..] else { return Err(bad("need three numbers")) };
    crate::case::validate_speeds("--speeds", from, to, step).map_err(|(_, v, why)| bad(&format!("{v}: {why}")))?;
    Ok(speed_grid(from.max(1e-3), to, step))
}

/// `from, from + step, …` up to and including `to` (within a rounding tolerance).
pub fn speed_grid(from: f64, to: f64, step: f64) -> Vec<f64> {
    let count = ((to - from) / step + 1e-9).floor() as usize + 1;
    (0..count).map(|i| from + i as f64 * step).collect()
}

/// `--speeds`, else the case's `analysis.speeds`, else 1 : (2 × divergence or 400) : 1 m/s.
pub fn flutter_speeds(text: Option<&str>, case: &Case, model: &ModalModel) -> Result<Vec<f64>, Error> {
    let speeds = match (text, case.analysis.speeds) {
        (Some(text), _) => parse_speeds(text)?,
        (None, Some(r)) => speed_grid(r.from.max(1e-3), r.to, r.step),
        (None, None) => {
            let divergence = divergence_speed(model)?;
            let top = divergence.map_or(400.0, |u| (2.0 * u).ceil());
            if top.is_nan() || top > crate::case::MAX_SPEEDS as f64 {
                return Err(Error::Usage(format!(
                    "the default speed grid 1 : 2 × divergence ({:.4e} m/s) : 1 m/s would hold {top:.4e} speeds, more than the {} allowed: give --speeds FROM:TO:STEP (or analysis.speeds) for this case",
                    divergence.unwrap_or(f64::NAN), crate::case::MAX_SPEEDS
                )));
            }
            speed_grid(1.0, top, 1.0)
        }
    };
    crate::case::validate_work(speeds.len(), case.analysis.modes).map_err(Error::Usage)?;
    Ok(speeds)
}

/// Refuses modes with a non-finite frequency or bending fraction.
pub fn check_finite_modes(modes: &[ModeInfo]) -> Result<(), Error> {
    crate::ensure_finite("a natural mode", modes.iter().flat_map(|m| [m.frequency_hz, m.bending_fraction]))
}

/// Refuses a stability result (and its modes) with a non-finite crossing or divergence speed.
pub fn check_finite_result(modes: &[ModeInfo], result: &Stability) -> Result<(), Error> {
    check_finite_modes(modes)?;
    crate::ensure_finite("a flutter crossing", result.crossings.iter().flat_map(|c| [c.speed_m_s, c.frequency_hz, c.reduced_frequency]))?;
    crate::ensure_finite("the divergence speed", result.divergence_m_s)
}

/// The `barchain flutter --json` object ([`report::FlutterReport`]); `names` are the aero, flow
/// and method names as written on the command line.
pub fn flutter_report_json(
    case: &Case,
    names: &[String; 3],
    modes: &[ModeInfo],
    result: &Stability,
    kappa_source: &str,
    gradient: Option<&crate::gradient::Gradients>,
) -> Result<serde_json::Value, Error> {
    let rep = report::FlutterReport {
        case: &case.name,
        aero: &names[0],
        flow: &names[1],
        method: &names[2],
        modes,
        flutter: result.flutter(),
        crossings: &result.crossings,
        divergence: result.divergence_m_s.map(|speed_m_s| report::DivergenceReport { speed_m_s }),
        subcritical_damping_ratio: result.subcritical_damping_ratio,
        warnings: &result.warnings,
        kappa_source,
        gradient,
        gradient_nonsmooth: gradient.map(|g| g.nonsmooth.as_slice()),
        version: crate::VERSION,
    };
    serde_json::to_value(&rep).map_err(|e| Error::Output(e.to_string()))
}
