//! One flutter study as the command line and the Python package run it: the speed grid
//! (`--speeds`, the case's `analysis.speeds`, or the default up to twice the
//! divergence speed), the finiteness checks of a result, and the `flutter --json` object.

use crate::case::{Case, SpeedRange};
use crate::flutter::{divergence_speed, Flow, Method, ModalModel, Stability};
use crate::structure::ModeInfo;
use crate::{report, Error};

/// The stability method for a flow: `pk` (unsteady) or `p` (SQU) by default; `ss` is unsteady only.
pub fn method_for(method: Option<Method>, flow: Flow) -> Result<Method, Error> {
    match (method, flow) {
        (None | Some(Method::Pk), Flow::Unsteady) => Ok(Method::Pk),
        (None | Some(Method::SquP), Flow::Squ) => Ok(Method::SquP),
        (Some(Method::LagStateP), Flow::Unsteady) => Ok(Method::LagStateP),
        (Some(Method::SquP), Flow::Unsteady) => Err(Error::Invalid(
            "--method p is the SQU p method: use --flow squ, or --method ss for the unsteady lag-state p method".into(),
        )),
        (Some(_), Flow::Squ) => Err(Error::Invalid("--flow squ is solved by --method p only".into())),
    }
}

/// The speeds of `range` [m/s], a zero first speed moved to 1 mm/s (the solvers scale by `U`).
pub(crate) fn speed_grid(range: SpeedRange) -> Vec<f64> {
    SpeedRange { from: range.from.max(1e-3), ..range }.speeds_m_s()
}

/// `--speeds`, else the case's `analysis.speeds`, else 1 : (2 × divergence or 400) : 1 m/s.
pub fn flutter_speeds(range: Option<SpeedRange>, case: &Case, model: &ModalModel) -> Result<Vec<f64>, Error> {
    let speeds = match range.or(case.analysis.speeds) {
        Some(range) => speed_grid(range),
        None => {
            let divergence = divergence_speed(model)?;
            let top = divergence.map_or(400.0, |u| (2.0 * u).ceil());
            if top.is_nan() || top > crate::case::MAX_SPEEDS as f64 {
                return Err(Error::Invalid(format!(
                    "the default speed grid 1 : 2 × divergence ({:.4e} m/s) : 1 m/s would hold {top:.4e} speeds, more than the {} allowed: give --speeds FROM:TO:STEP (or analysis.speeds) for this case",
                    divergence.unwrap_or(f64::NAN), crate::case::MAX_SPEEDS
                )));
            }
            speed_grid(SpeedRange { from: 1.0, to: top, step: 1.0 })
        }
    };
    crate::case::validate_work(speeds.len(), case.analysis.modes).map_err(Error::Invalid)?;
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
