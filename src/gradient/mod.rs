//! Flutter-speed, flutter-frequency and divergence-speed gradients with respect to any numeric
//! case field (theory.md §G): the implicit-function derivative of the critical root at the
//! crossing, `∂λ = uᵀ(∂A)v/(uᵀv)` from its eigenvectors for the speed (§G1) and for each
//! parameter, with `∂A/∂p` from the modal model's first-order change (§G6: `diag dω²` and the
//! strip operators bilinear in the exact mode derivatives of §G5) — no model rebuild and no
//! perturbed eigen-solve. Smoothness at the step scale is checked by the roots' second-order
//! term (§G6, the analytic form of §G3's one-sided differences); non-smooth points are flagged,
//! never differentiated (§G4).

mod model;
mod parameter;
mod point;
mod root;

pub use parameter::{Parameter, RELATIVE_STEP};
pub(crate) use point::CriticalPoint;

use crate::aero::StripTheory;
use crate::eig;
use crate::flutter::eigen::C64;
use crate::flutter::{Flow, Method, Stability};
use crate::{Error, WingModel};
use model::Linearisation;
use nalgebra::DMatrix;
use root::SimpleRoot;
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
/// Largest change of a mode over the step, relative to the mode (§G6): `√(STEP_AGREEMENT · h)`
/// at `h = RELATIVE_STEP`, where the modes' own curvature would make the one-sided differences
/// of §G3 disagree.
pub(crate) const MODE_STEP: f64 = 1e-3;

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

/// The critical root at the flutter point, its state matrix and exact speed derivative (§G1).
struct FlutterRoot {
    speed: f64,
    matrix: DMatrix<f64>,
    root: SimpleRoot,
    gap: f64,
    d_speed: C64,
}

/// The critical eigenvalue `ν` of the divergence pencil `P = K_s⁻¹K_2^c` (§G1).
struct DivergenceRoot {
    pencil: DMatrix<f64>,
    root: SimpleRoot,
    gap: f64,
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
/// for callers that locate the point themselves (a sweep's refined design, §G). Per parameter:
/// the model's first-order change (§G6), the roots' first derivatives from their eigenvectors
/// and the second-order check of their smoothness at the step scale (§G6).
pub(crate) fn gradients_at(wing: &WingModel, theory: StripTheory, flow: Flow, point: &CriticalPoint, parameters: &[Parameter]) -> Result<Gradients, Error> {
    let mut nonsmooth = point.flutter_nonsmooth.clone();
    let flutter = point.flutter.filter(|_| nonsmooth.is_empty()).and_then(|(u, f)| flutter_root(wing, flow, u, f, &mut nonsmooth));
    let divergence = point.divergence_m_s.and_then(|u| {
        let found = divergence_root(&wing.model, C64::new(1.0 / (u * u), 0.0));
        if found.is_none() {
            nonsmooth.push("divergence: the critical eigenvalue of K_s⁻¹K_2 is not simple".into());
        }
        found
    });
    let mut linearisation = Linearisation::new(wing, theory, flow);
    let mut entries = Vec::new();
    for p in parameters {
        let (h, moved) = p.stepped(&wing.case)?;
        let mut s = Sensitivity::default();
        let change = match moved.iter().zip([h, -h]).find_map(|(c, delta)| c.validate().err().map(|e| (delta, e))) {
            Some((delta, e)) => Err(format!("a step of {delta:.3e} leaves the valid range ({e})")),
            None if flutter.is_none() && divergence.is_none() => Err(String::new()),
            None => linearisation.change(&moved, h)?,
        };
        match change {
            Err(why) if why.is_empty() => {}
            Err(why) => nonsmooth.push(format!("{}: {why}", p.name)),
            Ok(change) => {
                let unit = RELATIVE_STEP / h;
                if let Some(f) = &flutter {
                    let d = change.state_matrix(&wing.model, flow, f.speed, &f.matrix).and_then(|da| step_derivatives(&f.root, f.gap, &da, h));
                    match d.map(|d| d.map(|dl| flutter_derivatives(f, dl))) {
                        Some([c, plus, minus]) if agree(plus.0, minus.0, f.speed * unit) && agree(plus.1, minus.1, f.root.lambda.im / TAU * unit) => {
                            (s.flutter_speed_m_s, s.flutter_frequency_hz) = (Some(c.0), Some(c.1));
                        }
                        other => nonsmooth.push(disagreement(&p.name, "flutter", other.map(|d| d.map(|x| x.0)))),
                    }
                }
                if let Some(d) = &divergence {
                    let nu = d.root.lambda.re;
                    let ud = 1.0 / nu.sqrt();
                    let dn = change.pencil(&wing.model, &d.pencil).and_then(|dp| step_derivatives(&d.root, d.gap, &dp, h));
                    match dn.map(|dn| dn.map(|x| -0.5 * ud / nu * x.re)) {
                        Some([c, plus, minus]) if agree(plus, minus, ud * unit) => s.divergence_speed_m_s = Some(c),
                        other => nonsmooth.push(disagreement(&p.name, "divergence", other)),
                    }
                }
            }
        }
        entries.push((p.name.clone(), s));
    }
    Ok(Gradients { entries, nonsmooth })
}

/// `[∂λ, ∂λ + h∂²λ/2, ∂λ − h∂²λ/2]` of a root along `∂A` (§G6): the derivative and what the
/// forward and backward differences at the step `h` would be to second order. `None` when the
/// root moves over the step by more than a fifth of its distance `gap` to the others (the rule
/// by which a perturbed root is accepted as its continuation, §G2).
fn step_derivatives(root: &SimpleRoot, gap: f64, da: &DMatrix<f64>, h: f64) -> Option<[C64; 3]> {
    let first = root.first(da);
    let half = 0.5 * h * root.second(da, first);
    (5.0 * h * first.norm() <= gap).then_some([first, first + half, first - half])
}

/// Why a parameter's derivatives of `what` are null: the root is not continued unambiguously
/// over the step, or its second-order term at the step is not small: the derivatives
/// `[central, forward, backward]` it implies disagree (§G6).
fn disagreement(name: &str, what: &str, speeds: Option<[f64; 3]>) -> String {
    match speeds {
        None => format!("{name}: {what}: the root moves over the step by more than a fifth of its distance to the others"),
        Some([c, f, b]) => format!("{name}: {what}: not smooth at the step scale: derivative {c:.6e}, to second order forward {f:.6e}, backward {b:.6e}"),
    }
}

/// `(dU_F/dp, df_F/dp)` from `∂λ/∂p` at fixed speed (§G1).
fn flutter_derivatives(f: &FlutterRoot, d_param: C64) -> (f64, f64) {
    let du = -d_param.re / f.d_speed.re;
    (du, (d_param.im + f.d_speed.im * du) / TAU)
}

/// Whether the forward and backward derivatives agree (§G3, §G6); `unit` is the output per
/// relative change of the parameter's natural scale.
fn agree(a: f64, b: f64, unit: f64) -> bool {
    a.is_finite() && b.is_finite() && (a - b).abs() <= STEP_AGREEMENT * b.abs() + ELASTICITY_FLOOR * unit.abs()
}

/// The eigenvalue of `a` continuing `target`, prepared as a [`SimpleRoot`], with its distance to
/// the other eigenvalues; `None` when it is not simple.
fn simple_root(a: &DMatrix<f64>, target: C64) -> Option<(SimpleRoot, f64)> {
    let (values, vectors) = eig::eigenvalues_and_vectors(a).ok()?;
    let (lambda, gap) = root::continuing(&values, target)?;
    Some((SimpleRoot::new(a, &vectors, lambda)?, gap))
}

/// The divergence pencil's eigenvalue continuing `nu`, if simple and separated (§G4).
fn divergence_root(model: &crate::flutter::ModalModel, nu: C64) -> Option<DivergenceRoot> {
    let pencil = root::divergence_pencil(model)?;
    let (root, gap) = simple_root(&pencil, nu)?;
    (gap > CROSSING_SEPARATION * root.lambda.norm()).then_some(DivergenceRoot { pencil, root, gap })
}

/// The critical root at the flutter point `(u, f_hz)` and `∂λ/∂U`, or `None` with the
/// reasons (§G4: not simple, or tangent to the axis).
fn flutter_root(wing: &WingModel, flow: Flow, u: f64, f_hz: f64, nonsmooth: &mut Vec<String>) -> Option<FlutterRoot> {
    let root = wing.model.state_matrix(flow, u).and_then(|matrix| {
        let (root, gap) = simple_root(&matrix, C64::new(0.0, f_hz * TAU))?;
        let d_speed = root.first(&crate::flutter::SpeedDerivative::new(&wing.model, flow)?.matrix(u));
        Some(FlutterRoot { speed: u, matrix, root, gap, d_speed })
    });
    let before = nonsmooth.len();
    match &root {
        None => nonsmooth.push("flutter: the critical root is not a simple eigenvalue of the state matrix".into()),
        Some(r) => {
            if r.gap <= CROSSING_SEPARATION * r.root.lambda.norm() {
                nonsmooth.push(format!("flutter: another root within {:.3e} 1/s of the critical one", r.gap));
            }
            let slope = u * r.d_speed.re / r.root.lambda.norm();
            if slope < MIN_CROSSING_SLOPE {
                nonsmooth.push(format!("flutter: the critical root crosses with slope U ∂Re λ/∂U / |λ| = {slope:.2e} (tangent: a hump appearing)"));
            }
        }
    }
    root.filter(|_| nonsmooth.len() == before)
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
