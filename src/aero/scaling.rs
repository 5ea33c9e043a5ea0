//! Three-dimensional corrections of strip theory: the spanwise scaling `κ` (§A3) and the 3-D
//! lift-deficiency pole (§A4).

use super::{AeroError, LiftDeficiency};
use crate::case::{Case, EdgeVelocityFactor, KappaSource, MstSource};

/// Which strip theory (§A3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum StripTheory {
    /// Standard 2-D strip theory: `κ = 1`, two-pole Jones `C`.
    Sst,
    /// Tuned strip theory: uniform `κ̄`, one-pole 3-D `C`.
    Tst,
    /// Modified strip theory: spanwise `κ(y)`, one-pole 3-D `C`.
    Mst,
}

/// Planform numbers of §A1: full-wing aspect ratio `η = 4l²/S` and its normal value
/// `η̄ = η cos² Λ`, for the rectangular planforms barchain models.
#[derive(Clone, Copy, Debug)]
pub struct Planform3d {
    /// `η`.
    pub aspect_ratio: f64,
    /// `η̄ = η cos² Λ`.
    pub(crate) normal_aspect_ratio: f64,
    /// `cos Λ`.
    pub cos_sweep: f64,
    /// `sin Λ`.
    pub(crate) sin_sweep: f64,
    /// Edge-velocity factor `e`.
    pub edge_factor: f64,
}

impl Planform3d {
    /// Planform numbers of a case; TST/MST need `edge_velocity_factor` and the validity range
    /// `η > 4`, `|Λ| < 45°` (§A3).
    pub fn of(case: &Case, theory: StripTheory) -> Result<Planform3d, AeroError> {
        let sweep = case.sweep_rad();
        let aspect_ratio = 2.0 * case.wing.semi_span / case.wing.chord;
        let name = format!("{theory:?}").to_uppercase();
        if aspect_ratio <= 4.0 {
            return Err(AeroError::OutOfRange(format!(
                "{name} needs aspect ratio η = 2·semi_span/chord > 4; this wing has η = {aspect_ratio:.3}"
            )));
        }
        if case.wing.sweep_deg.abs() >= 45.0 {
            return Err(AeroError::OutOfRange(format!(
                "{name} needs |sweep| < 45°; wing.sweep_deg = {}",
                case.wing.sweep_deg
            )));
        }
        let normal_aspect_ratio = aspect_ratio * sweep.cos().powi(2);
        let edge_factor = match case.wing.edge_velocity_factor {
            Some(EdgeVelocityFactor::Value(e)) => e,
            Some(EdgeVelocityFactor::Vlm) => {
                let lattice_ratio = vortex_lattice(case)?.lift_slope_ratio / sweep.cos();
                matched_edge_factor(lattice_ratio, normal_aspect_ratio, sweep.cos(), sweep.sin())?
            }
            None => {
                return Err(AeroError::OutOfRange(format!(
                    "{name} needs wing.edge_velocity_factor (Jones' e, §A3) in the case: a number in [1, 2], or \"vlm\" for the e that matches barchain's vortex lattice (§A3.3)"
                )))
            }
        };
        Ok(Planform3d { aspect_ratio, normal_aspect_ratio, cos_sweep: sweep.cos(), sin_sweep: sweep.sin(), edge_factor })
    }

    /// Jones' edge-corrected lift-slope ratio `K = η̄ / (e η̄ + 2 cos Λ)` (§A3.1).
    pub(crate) fn jones_ratio(&self) -> f64 {
        self.normal_aspect_ratio / (self.edge_factor * self.normal_aspect_ratio + 2.0 * self.cos_sweep)
    }

    /// MST scaling at `y/l` (§A3.1, reconstructed): Schrenk's mean of the elliptic loading and
    /// the planform-shaped one, times `K`. Rectangular wing: `2S/(π l c̄) = 4/π`.
    pub fn mst_kappa(&self, eta: f64) -> f64 {
        self.jones_ratio() * 0.5 * schrenk_sum(eta, self.sin_sweep)
    }

    /// Spanwise mean of [`Planform3d::mst_kappa`].
    pub(crate) fn mst_mean(&self) -> f64 {
        span_mean(|eta| self.mst_kappa(eta))
    }

    /// One-pole 3-D lift deficiency (§A4): `A = ½ − cos Λ/(e η̄)` (Jones: impulsive over final
    /// lift) and the reconstructed `B = ¼ (e η̄ + 2 cos Λ) / ((2e − 1) η̄ − 2 cos Λ)`
    /// (medium-low confidence), each overridable from the case.
    pub fn lift_deficiency(&self, a: Option<f64>, b: Option<f64>) -> LiftDeficiency {
        let (e, eta, c) = (self.edge_factor, self.normal_aspect_ratio, self.cos_sweep);
        let weight = a.unwrap_or(0.5 - c / (e * eta));
        let pole = b.unwrap_or(0.25 * (e * eta + 2.0 * c) / ((2.0 * e - 1.0) * eta - 2.0 * c));
        LiftDeficiency { weights: vec![weight], poles: vec![pole] }
    }
}

/// Elliptic plus planform-shaped loading of §A3.1 at `y/l = eta` (twice Schrenk's mean; its
/// spanwise mean is 2 for an unswept rectangular wing).
fn schrenk_sum(eta: f64, sin_sweep: f64) -> f64 {
    let eta = eta.clamp(0.0, 1.0);
    let r = 1.0 - eta * eta;
    let elliptic = 4.0 / std::f64::consts::PI * r.sqrt();
    let planform = r.powf(std::f64::consts::FRAC_PI_2 * (1.0 - eta) * sin_sweep);
    elliptic + planform
}

/// Spanwise mean of `f(y/l)` over the semi-span (midpoint rule, 2000 strips: the `√(1 − y²/l²)`
/// tip makes the error `O(2000^{-3/2}) ≈ 1e-5` relative).
fn span_mean(f: impl Fn(f64) -> f64) -> f64 {
    let n = 2000;
    (0..n).map(|i| f((i as f64 + 0.5) / n as f64)).sum::<f64>() / n as f64
}

/// Jones' edge-velocity factor `e` for which the §A3.1 loading carries a given total steady
/// lift (§A3.3): its spanwise mean `K(e) · S̄` equals `kappa_bar` (the lattice's
/// `C_Lα/2π`, divided by `cos Λ` as for TST), with `S̄` the mean of Schrenk's shape. `e` enters
/// `κ(y)` only through `K = η̄/(e η̄ + 2 cos Λ)`, so `e = S̄/κ̄ − 2 cos Λ/η̄` exactly.
///
/// # Errors
/// [`AeroError::OutOfRange`] when that `e` is outside Jones' range `[1, 2]` (the range a case
/// number must have), or `kappa_bar` is not positive and finite.
pub fn matched_edge_factor(kappa_bar: f64, normal_aspect_ratio: f64, cos_sweep: f64, sin_sweep: f64) -> Result<f64, AeroError> {
    let shape_mean = span_mean(|eta| 0.5 * schrenk_sum(eta, sin_sweep));
    let e = shape_mean / kappa_bar - 2.0 * cos_sweep / normal_aspect_ratio;
    if kappa_bar > 0.0 && (1.0..=2.0).contains(&e) {
        Ok(e)
    } else {
        Err(AeroError::OutOfRange(format!(
            "wing.edge_velocity_factor = \"vlm\": the vortex lattice's lift-slope ratio κ̄ = {kappa_bar:.4} (η̄ = {normal_aspect_ratio:.3}) would need e = {e:.4}, outside Jones' range [1, 2] (§A3.3); give a number instead"
        )))
    }
}

/// The spanwise scaling and lift deficiency of one strip theory for one case.
#[derive(Clone, Debug)]
pub struct Scaling {
    /// `κ` at each segment midpoint, root first.
    pub kappa: Vec<f64>,
    /// Lift deficiency used by unsteady flow.
    pub lift_deficiency: LiftDeficiency,
    /// Human-readable provenance of `κ` (e.g. "vortex lattice, κ̄ = 0.6975").
    pub source: String,
}

impl Scaling {
    /// `κ` at each of the given midpoints `y_i` [m] (§A3).
    pub fn for_case(case: &Case, theory: StripTheory, y_mid: &[f64]) -> Result<Scaling, AeroError> {
        let span = case.wing.semi_span;
        if theory == StripTheory::Sst {
            return Ok(Scaling {
                kappa: vec![1.0; y_mid.len()],
                lift_deficiency: LiftDeficiency::jones_2d(),
                source: "2-D strip theory, κ = 1".into(),
            });
        }
        let planform = Planform3d::of(case, theory)?;
        let lift_deficiency = planform.lift_deficiency(case.aero.deficiency_a, case.aero.deficiency_b);
        let (kappa, source) = match theory {
            StripTheory::Tst => {
                let (value, source) = match case.aero.tst_kappa {
                    KappaSource::Value(v) => (v, "case value"),
                    KappaSource::Formula => (planform.mst_mean(), "mean of the §A3.1 formula"),
                    KappaSource::Vlm => (vortex_lattice(case)?.lift_slope_ratio / planform.cos_sweep, "vortex lattice"),
                };
                (vec![value; y_mid.len()], format!("TST, {source}, κ̄ = {value:.4}"))
            }
            _ => match case.aero.mst_kappa {
                MstSource::Formula => (
                    y_mid.iter().map(|y| planform.mst_kappa(y / span)).collect(),
                    format!("MST, §A3.1 formula, K = {:.4}", planform.jones_ratio()),
                ),
                MstSource::Vlm => {
                    let lattice = vortex_lattice(case)?;
                    let c = planform.cos_sweep;
                    (y_mid.iter().map(|&s| lattice.kappa_at(s * c) / c).collect(), "MST, vortex-lattice κ(y)".into())
                }
            },
        };
        let source = match case.wing.edge_velocity_factor {
            Some(EdgeVelocityFactor::Vlm) => format!("{source}; e = {:.4} from the vortex lattice (§A3.3)", planform.edge_factor),
            _ => source,
        };
        Ok(Scaling { kappa, lift_deficiency, source })
    }
}

/// Steady vortex-lattice solution of the case's rectangular planform (§A3.2), rotated by the
/// sweep (streamwise span `l cos Λ`, chord `c̄ / cos Λ`). Its lift is per streamwise `α` on the
/// streamwise chord; §A2 already carries one `cos Λ`, so callers divide `κ` by `cos Λ` and
/// read `κ(s)` at `y = s cos Λ`.
fn vortex_lattice(case: &Case) -> Result<super::vlm::VlmSolution, AeroError> {
    let planform = super::vlm::Planform::rotated_rectangular(case.wing.semi_span, case.wing.chord, case.wing.sweep_deg);
    super::vlm::solve(&planform, &super::vlm::VlmOptions::default()).map_err(AeroError::Lattice)
}
