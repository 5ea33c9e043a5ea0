//! Flutter-speed, flutter-frequency and divergence-speed gradients with respect to any numeric
//! case field (theory.md §G): the implicit-function derivative of the critical root at the
//! crossing, with `∂λ/∂U` exact from eigenvectors (§G1) and `∂λ/∂p` a central difference of the
//! modal model's eigenvalue at fixed speed (§G2) along the exact mode derivatives (Nelson's
//! method, §G5: no perturbed mode solve), checked by its one-sided halves (§G3); non-smooth
//! points are flagged, never differentiated (§G4).

mod parameter;
mod point;
mod root;

pub use parameter::{Parameter, RELATIVE_STEP};
pub(crate) use point::CriticalPoint;

use crate::aero::StripTheory;
use crate::flutter::eigen::C64;
use crate::flutter::{Flow, Method, Stability};
use crate::case::Case;
use crate::structure::{BarChain, ModeSensitivity};
use crate::{Error, WingModel};
use serde::ser::{Serialize, SerializeMap, Serializer};
use std::f64::consts::TAU;

/// Two crossings closer than this fraction of the flutter speed make it non-smooth (§G4).
pub(crate) const CROSSING_SEPARATION: f64 = 1e-3;
/// Smallest accepted dimensionless slope `U ∂Re λ/∂U / |λ|` at the crossing (§G4): below it the
/// root is tangent to the axis (a hump just appearing or vanishing).
pub(crate) const MIN_CROSSING_SLOPE: f64 = 1e-3;
/// A local damping maximum below the flutter speed under this damping ratio is a hump about to
/// cross, where the flutter speed jumps (§G4).
pub(crate) const HUMP_DAMPING_RATIO: f64 = 1e-4;
/// Accepted disagreement of the forward and backward differences (§G3), relative to the
/// derivative, plus [`ELASTICITY_FLOOR`]. At a smooth point they differ by `h f″`: with
/// `h = 1e-4` of the natural scale, about `1e-4 × (second elasticity)` output per relative
/// change — at most 1e-2 for second elasticities up to 100. A jump `J` (relative) of the
/// continued root inside the stencil makes them differ by ≈ `J/h`: anything above ≈1e-6 fails.
pub(crate) const STEP_AGREEMENT: f64 = 1e-2;
/// Absolute part of the one-sided agreement, in output per relative change of the parameter's
/// natural scale (the derivative's own scale when it is nearly zero by cancellation).
pub(crate) const ELASTICITY_FLOOR: f64 = 1e-2;

/// Derivatives of one parameter, per unit of the parameter (SI; per unit relative change for a
/// group). `None` where undefined (no flutter / divergence, or flagged non-smooth).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Sensitivity {
    /// `dU_F/dp` [m/s per unit].
    pub flutter_speed_m_s: Option<f64>,
    /// `df_F/dp` [Hz per unit].
    pub flutter_frequency_hz: Option<f64>,
    /// `dU_D/dp` [m/s per unit].
    pub divergence_speed_m_s: Option<f64>,
}

/// The gradients of one analysis: serialised as a map from parameter name to [`Sensitivity`].
#[derive(Clone, Debug, Default)]
pub struct Gradients {
    /// One entry per parameter, in the order asked.
    pub entries: Vec<(String, Sensitivity)>,
    /// Why some derivatives are `None` although the quantity exists (`gradient_nonsmooth`).
    pub nonsmooth: Vec<String>,
}

impl Serialize for Gradients {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.entries.len()))?;
        for (name, s) in &self.entries {
            map.serialize_entry(name, s)?;
        }
        map.end()
    }
}

/// The critical root at the flutter point and its exact speed derivative (§G1).
struct FlutterRoot {
    speed: f64,
    lambda: C64,
    d_speed: C64,
}

/// Gradients of the flutter point and divergence speed found by `stability` (an [`analyse`]
/// of `wing.model` with `method`) for each parameter (§G).
///
/// [`analyse`]: crate::flutter::analyse
pub fn gradients(wing: &WingModel, theory: StripTheory, method: Method, stability: &Stability, parameters: &[Parameter]) -> Result<Gradients, Error> {
    let flow = if method == Method::SquP { Flow::Squ } else { Flow::Unsteady };
    gradients_at(wing, theory, flow, &CriticalPoint::of(stability), parameters)
}

/// Gradients at a critical point of `wing` (`flow`: lag states for p-k and ss, SQU for p),
/// for callers that locate the point themselves (a sweep's refined design, §G).
pub(crate) fn gradients_at(wing: &WingModel, theory: StripTheory, flow: Flow, point: &CriticalPoint, parameters: &[Parameter]) -> Result<Gradients, Error> {
    let mut nonsmooth = point.flutter_nonsmooth.clone();
    let flutter = point.flutter.filter(|_| nonsmooth.is_empty()).and_then(|(u, f)| flutter_root(wing, flow, u, f, &mut nonsmooth));
    let divergence = point.divergence_m_s.and_then(|u| {
        let nu = C64::new(1.0 / (u * u), 0.0);
        let found = root::divergence_pencil(&wing.model).and_then(|p| root::eigenvalues(&p)).and_then(|v| root::continuing(&v, nu));
        match found {
            Some((v, gap)) if gap > CROSSING_SEPARATION * v.norm() => Some(v),
            _ => {
                nonsmooth.push("divergence: the critical eigenvalue of K_s⁻¹K_2 is not simple".into());
                None
            }
        }
    });
    let centre = [flutter.as_ref().map(|f| f.lambda), divergence];
    let mut entries = Vec::new();
    let mut modal = None;
    for p in parameters {
        let h = p.step(&wing.case)?;
        let mut sides = [[None; 2]; 2];
        let moved = [p.moved(&wing.case, h)?, p.moved(&wing.case, -h)?];
        match moved.iter().zip([h, -h]).find_map(|(c, delta)| c.validate().err().map(|e| (delta, e))) {
            Some((delta, e)) => nonsmooth.push(format!("{}: a step of {delta:.3e} leaves the valid range ({e})", p.name)),
            None => {
                for (side, w) in sides.iter_mut().zip(perturbed(wing, theory, &moved, h, &mut modal)?) {
                    *side = continued_roots(&w, flow, flutter.as_ref(), divergence);
                }
            }
        }
        let unit = RELATIVE_STEP / h;
        let mut s = Sensitivity::default();
        if let Some(f) = &flutter {
            let d = differences(&sides, centre[0], 0, h).map(|d| d.map(|dl| flutter_derivatives(f, dl)));
            match d {
                Some([c, plus, minus]) if agree(plus.0, minus.0, f.speed * unit) && agree(plus.1, minus.1, f.lambda.im / TAU * unit) => {
                    (s.flutter_speed_m_s, s.flutter_frequency_hz) = (Some(c.0), Some(c.1));
                }
                other => nonsmooth.push(disagreement(&p.name, "flutter", other.map(|d| d.map(|x| x.0)))),
            }
        }
        if let Some(nu) = divergence {
            let ud = 1.0 / nu.re.sqrt();
            match differences(&sides, centre[1], 1, h).map(|d| d.map(|dn| -0.5 * ud / nu.re * dn.re)) {
                Some([c, plus, minus]) if agree(plus, minus, ud * unit) => s.divergence_speed_m_s = Some(c),
                other => nonsmooth.push(disagreement(&p.name, "divergence", other)),
            }
        }
        entries.push((p.name.clone(), s));
    }
    Ok(Gradients { entries, nonsmooth })
}

/// The wings of the cases `moved` = `p ± h` (§G2): the base modes where the bar chain is
/// unchanged (density, aerodynamic fields), else the base modes continued to first order along
/// their derivatives (§G5; `modal`: the base's Nelson factors, prepared once for all parameters).
fn perturbed(base: &WingModel, theory: StripTheory, moved: &[Case; 2], h: f64, modal: &mut Option<ModeSensitivity>) -> Result<[WingModel; 2], Error> {
    let chains = moved.clone().map(|c| BarChain::from_case(&c, c.analysis.segments));
    if chains.iter().any(|c| *c == base.chain || c.len() != base.chain.len()) {
        return Ok([base.rebuild(&moved[0], theory)?, base.rebuild(&moved[1], theory)?]);
    }
    let sensitivity = match modal {
        Some(s) => s,
        None => modal.insert(base.modes.sensitivity(&base.chain)?),
    };
    let d = sensitivity.derivative(&chains[0], &chains[1], h);
    let [plus, minus] = chains;
    Ok([base.rebuild_with(&moved[0], theory, plus, base.modes.stepped(&d, h))?, base.rebuild_with(&moved[1], theory, minus, base.modes.stepped(&d, -h))?])
}

/// The flutter root and divergence eigenvalue of a perturbed wing that continue the base ones,
/// at the base flutter speed (§G2).
fn continued_roots(w: &WingModel, flow: Flow, flutter: Option<&FlutterRoot>, divergence: Option<C64>) -> [Option<C64>; 2] {
    let critical = flutter.and_then(|f| {
        let a = w.model.state_matrix(flow, f.speed)?;
        root::continuing(&root::eigenvalues(&a)?, f.lambda)
    });
    let pencil = divergence.and_then(|nu| root::continuing(&root::eigenvalues(&root::divergence_pencil(&w.model)?)?, nu));
    [critical.map(|r| r.0), pencil.map(|r| r.0)]
}

/// Why a parameter's derivatives of `what` are null: no continued root at a step, or the
/// one-sided speed derivatives `[central, forward, backward]` disagree.
fn disagreement(name: &str, what: &str, speeds: Option<[f64; 3]>) -> String {
    match speeds {
        None => format!("{name}: {what}: no continued root at p ± h"),
        Some([c, f, b]) => format!("{name}: {what}: one-sided differences disagree (central {c:.6e}, forward {f:.6e}, backward {b:.6e})"),
    }
}

/// The central, forward and backward differences of sample column `col` about `centre` (§G3).
fn differences(sides: &[[Option<C64>; 2]; 2], centre: Option<C64>, col: usize, h: f64) -> Option<[C64; 3]> {
    let (plus, minus, centre) = (sides[0][col]?, sides[1][col]?, centre?);
    Some([(plus - minus) / (2.0 * h), (plus - centre) / h, (centre - minus) / h])
}

/// `(dU_F/dp, df_F/dp)` from `∂λ/∂p` at fixed speed (§G1).
fn flutter_derivatives(f: &FlutterRoot, d_param: C64) -> (f64, f64) {
    let du = -d_param.re / f.d_speed.re;
    (du, (d_param.im + f.d_speed.im * du) / TAU)
}

/// Whether the forward and backward derivatives agree (§G3); `unit` is the output per
/// relative change of the parameter's natural scale.
fn agree(a: f64, b: f64, unit: f64) -> bool {
    a.is_finite() && b.is_finite() && (a - b).abs() <= STEP_AGREEMENT * b.abs() + ELASTICITY_FLOOR * unit.abs()
}

/// The critical root at the flutter point `(u, f_hz)` and `∂λ/∂U`, or `None` with the
/// reasons (§G4: not simple, or tangent to the axis).
fn flutter_root(wing: &WingModel, flow: Flow, u: f64, f_hz: f64, nonsmooth: &mut Vec<String>) -> Option<FlutterRoot> {
    let root = wing.model.state_matrix(flow, u).and_then(|a| {
        let (lambda, gap) = root::continuing(&root::eigenvalues(&a)?, C64::new(0.0, f_hz * TAU))?;
        let d_speed = root::eigenvalue_derivative(&a, &root::state_matrix_speed_derivative(&wing.model, flow, u)?, lambda)?;
        Some((FlutterRoot { speed: u, lambda, d_speed }, gap))
    });
    let before = nonsmooth.len();
    match &root {
        None => nonsmooth.push("flutter: the critical root is not a simple eigenvalue of the state matrix".into()),
        Some((r, gap)) => {
            if *gap <= CROSSING_SEPARATION * r.lambda.norm() {
                nonsmooth.push(format!("flutter: another root within {gap:.3e} 1/s of the critical one"));
            }
            let slope = u * r.d_speed.re / r.lambda.norm();
            if slope < MIN_CROSSING_SLOPE {
                nonsmooth.push(format!("flutter: the critical root crosses with slope U ∂Re λ/∂U / |λ| = {slope:.2e} (tangent: a hump appearing)"));
            }
        }
    }
    root.filter(|_| nonsmooth.len() == before).map(|(r, _)| r)
}

/// The sweep dataset's gradient columns, in [`Gradients::row`] order: for each parameter
/// `d_flutter_speed_m_s/d_NAME`, `d_flutter_frequency_hz/d_NAME`, `d_divergence_speed_m_s/d_NAME`.
pub fn column_names(parameters: &[Parameter]) -> Vec<String> {
    columns_of(parameters.iter().map(|p| p.name.as_str()))
}

/// [`column_names`] for parameter names as written (a spec's `gradients`).
pub(crate) fn columns_of<'a>(names: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    names
        .into_iter()
        .flat_map(|name| ["flutter_speed_m_s", "flutter_frequency_hz", "divergence_speed_m_s"].map(|o| format!("d_{o}/d_{name}")))
        .collect()
}

impl Gradients {
    /// The values of [`column_names`] (`None`: empty cell).
    pub fn row(&self) -> Vec<Option<f64>> {
        self.entries.iter().flat_map(|(_, s)| [s.flutter_speed_m_s, s.flutter_frequency_hz, s.divergence_speed_m_s]).collect()
    }
}
