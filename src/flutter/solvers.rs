//! Branch solvers: the state-space "p" method (SQU companion §F2, lag states §F4), plus exact
//! divergence from the steady stiffness pencil (§F2); the p-k solver is in [`super::pk`].

use super::eigen::{real_eigen_with_vectors, real_eigenvalues, vector_not_converged, C64};
use super::track::{assign_exclusive, best_match, best_match_nearest, BranchSolver, Extremes, Root};
use super::{Flow, FlutterError, ModalModel};
use crate::eig::RealEigenWorkspace;
use nalgebra::{DMatrix, DVector};
use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::Rc;

/// The state matrix as a polynomial in speed, `A(U) = A₀ + U A₁ + U² A₂` (§F1: every term of
/// §F2/§F4 carries `U⁰`, `U¹` or `U²`, and `(M_s − M_0)⁻¹` does not depend on `U`), kept as
/// `A₁`, `A₂` for the speed derivative `dA/dU = A₁ + 2U A₂` (exact: from `A(0)`, `A(±1)`).
pub(crate) struct SpeedDerivative {
    linear: DMatrix<f64>,
    quadratic: DMatrix<f64>,
}

impl SpeedDerivative {
    /// `A₁`, `A₂` of `model`'s state matrix for `flow`; `None` when `M_s − M_0` is singular.
    pub(crate) fn new(model: &ModalModel, flow: Flow) -> Option<Self> {
        let (a0, a1, am1) = (model.state_matrix(flow, 0.0)?, model.state_matrix(flow, 1.0)?, model.state_matrix(flow, -1.0)?);
        Some(SpeedDerivative { linear: (&a1 - &am1) * 0.5, quadratic: (&a1 + &am1) * 0.5 - a0 })
    }

    /// `dA/dU = A₁ + 2U A₂` at `speed_m_s` as a matrix.
    pub(crate) fn matrix(&self, speed_m_s: f64) -> DMatrix<f64> {
        DMatrix::from_vec(self.linear.nrows(), self.linear.ncols(), self.at(speed_m_s))
    }

    /// `dA/dU = A₁ + 2U A₂` at `speed_m_s`, column-major.
    fn at(&self, speed_m_s: f64) -> Vec<f64> {
        let two_u = 2.0 * speed_m_s;
        self.linear.as_slice().iter().zip(self.quadratic.as_slice()).map(|(l, q)| l + q * two_u).collect()
    }
}

/// `uᵀ D v` for a real `D` (column-major, `n × n`) without making `D` complex: `(uᵀ D) v`,
/// summed in the order of the dense complex product.
fn bilinear(d: &[f64], u: &[C64], v: &[C64]) -> C64 {
    d.chunks_exact(u.len()).zip(v).fold(C64::new(0.0, 0.0), |num, (column, vj)| {
        let row = column.iter().zip(u).fold(C64::new(0.0, 0.0), |r, (d, uk)| r + uk * *d);
        num + row * vj
    })
}

/// `uᵀ v` (no conjugate).
fn product(u: &[C64], v: &[C64]) -> C64 {
    u.iter().zip(v).fold(C64::new(0.0, 0.0), |sum, (a, b)| sum + a * b)
}

/// The oscillatory roots (`Im s` above [`ModalModel::oscillatory_threshold_rad_s`]) of the
/// first-order state matrix `a` at one speed, with their modal shapes and `ds/dU` (§F5:
/// `ds/dU = uᵀ (dA/dU) v / (uᵀ v)` with `v` the right eigenvector of `A` and `u` the right
/// eigenvector of `Aᵀ` for the same `s`, the conjugate of the left eigenvector of the real `A`).
fn roots_with_slopes(work: &mut RealEigenWorkspace, model: &ModalModel, a: &DMatrix<f64>, speed_m_s: f64, derivative: &SpeedDerivative) -> Result<Vec<Root>, FlutterError> {
    let n = model.n_modes();
    let tol = model.oscillatory_threshold_rad_s();
    let (values, vectors) = real_eigen_with_vectors(work, a)?;
    let da = derivative.at(speed_m_s);
    let mut roots = Vec::with_capacity(values.len() / 2);
    for s in values.iter().copied().filter(|s| s.im > tol) {
        let (v, u) = vectors.pair(s).ok_or_else(vector_not_converged)?;
        roots.push(Root { s, shape: v.rows(0, n).into_owned(), slope: slope(&da, u.as_ref(), &v) });
    }
    Ok(roots)
}

/// `ds/dU = uᵀ (dA/dU) v / (uᵀ v)` (§F5) from `dA/dU` (column-major) and the right vectors
/// `v` of `A` and `u` of `Aᵀ`; `None` without `u` or where `uᵀ v` vanishes.
fn slope(da: &[f64], u: Option<&DVector<C64>>, v: &DVector<C64>) -> Option<C64> {
    let u = u?;
    let (num, den) = (bilinear(da, u.as_slice(), v.as_slice()), product(u.as_slice(), v.as_slice()));
    let slope = num / den;
    (den.norm() > 1e-8 && slope.re.is_finite() && slope.im.is_finite()).then_some(slope)
}

/// The oscillatory root of the state matrix `a` that continues `seed` by [`best_match`]'s
/// choice, with vectors only for the candidates near enough to be chosen
/// ([`best_match_nearest`]) and `ds/dU` for the one chosen: the root and the flag are those
/// of [`roots_with_slopes`] followed by [`best_match`].
fn root_continuing(work: &mut RealEigenWorkspace, model: &ModalModel, a: &DMatrix<f64>, speed_m_s: f64, derivative: &SpeedDerivative, seed: &Root) -> Result<Option<(Root, bool)>, FlutterError> {
    let tol = model.oscillatory_threshold_rad_s();
    let (values, vectors) = real_eigen_with_vectors(work, a)?;
    let values: Vec<C64> = values.iter().copied().filter(|s| s.im > tol).collect();
    let mut shaped = Vec::new();
    let found = best_match_nearest(seed, &values, |s| {
        let (v, u) = vectors.pair(s).ok_or_else(vector_not_converged)?;
        let shape = v.rows(0, model.n_modes()).into_owned();
        shaped.push((s, v, u));
        Ok(shape)
    })?;
    Ok(found.map(|(mut root, ambiguous)| {
        if let Some((_, v, u)) = shaped.iter().find(|(s, ..)| *s == root.s) {
            root.slope = slope(&derivative.at(speed_m_s), u.as_ref(), v);
        }
        (root, ambiguous)
    }))
}

/// All eigenvalues of the state matrix at one speed (tracking-free checks).
pub fn state_eigenvalues(model: &ModalModel, flow: Flow, speed_m_s: f64) -> Result<Vec<C64>, FlutterError> {
    let a = model.state_matrix(flow, speed_m_s).ok_or(FlutterError::SingularMass)?;
    real_eigenvalues(&a)
}

/// Speeds whose roots a [`StateSpace`] keeps: the continuation asks again for every speed it
/// rejected on the way to a requested one (one per halving: about 20 from a 20 m/s step down
/// to the 1e-6 floor at 400 m/s) after the shorter steps it accepts, and the hump search and
/// the extremes ask again at a speed just solved ([`super::core`]).
const CACHED_SPEEDS: usize = 32;

/// The p method on the state matrix (§F2, §F4): exact damping at every speed.
pub struct StateSpace<'a> {
    /// The model.
    pub model: &'a ModalModel,
    /// SQU companion or unsteady lag-state form.
    pub flow: Flow,
    /// `(M_s − M_0)⁻¹` and `dA/dU` (`None` for a singular `M_s − M_0`).
    parts: Option<(DMatrix<f64>, SpeedDerivative)>,
    /// The roots of the [`CACHED_SPEEDS`] speeds last asked for, least recent first.
    cache: RefCell<VecDeque<(f64, Rc<[Root]>)>>,
    /// The eigen-solver's buffers, reused from speed to speed.
    work: RefCell<RealEigenWorkspace>,
}

impl<'a> StateSpace<'a> {
    /// A state-space solver for one model and flow.
    pub fn new(model: &'a ModalModel, flow: Flow) -> Self {
        let parts = model.inverse_total_mass().zip(SpeedDerivative::new(model, flow));
        StateSpace { model, flow, parts, cache: RefCell::new(VecDeque::with_capacity(CACHED_SPEEDS)), work: RefCell::default() }
    }
}

impl StateSpace<'_> {
    /// Oscillatory roots (`Im s > 0`) at a speed, kept for repeated calls at that speed.
    fn oscillatory_roots(&self, speed_m_s: f64) -> Result<Rc<[Root]>, FlutterError> {
        if let Some(roots) = self.cached(speed_m_s) {
            return Ok(roots);
        }
        let (a, derivative) = self.state_matrix(speed_m_s)?;
        let roots: Rc<[Root]> = roots_with_slopes(&mut self.work.borrow_mut(), self.model, &a, speed_m_s, derivative)?.into();
        let mut cache = self.cache.borrow_mut();
        if cache.len() == CACHED_SPEEDS {
            cache.pop_front();
        }
        cache.push_back((speed_m_s, roots.clone()));
        Ok(roots)
    }

    /// The state matrix at `speed_m_s` and the solver's `dA/dU`.
    fn state_matrix(&self, speed_m_s: f64) -> Result<(DMatrix<f64>, &SpeedDerivative), FlutterError> {
        let (minv, derivative) = self.parts.as_ref().ok_or(FlutterError::SingularMass)?;
        Ok((self.model.state_matrix_with(self.flow, speed_m_s, minv), derivative))
    }

    /// The kept roots at `speed_m_s`, made the most recent; `None` when not kept.
    fn cached(&self, speed_m_s: f64) -> Option<Rc<[Root]>> {
        let mut cache = self.cache.borrow_mut();
        let i = cache.iter().position(|(u, _)| *u == speed_m_s)?;
        let entry = cache.remove(i)?;
        cache.push_back(entry.clone());
        Some(entry.1)
    }

    /// The extremes over every oscillatory root at a speed from the eigenvalues alone (no
    /// eigenvectors, nothing cached): the same values to the bit as [`BranchSolver::extremes`].
    pub(crate) fn eigenvalue_extremes(&self, speed_m_s: f64) -> Result<Extremes, FlutterError> {
        let (a, _) = self.state_matrix(speed_m_s)?;
        let tol = self.model.oscillatory_threshold_rad_s();
        Ok(Extremes::of(real_eigenvalues(&a)?.into_iter().filter(|s| s.im > tol)))
    }
}

impl BranchSolver for StateSpace<'_> {
    type Error = FlutterError;

    /// One branch at a time is the crossing location's call (a new speed per iteration, never
    /// asked again): a speed not kept is solved for the near candidates only and not kept.
    fn follow(&self, speed_m_s: f64, seed: &Root) -> Result<Option<(Root, bool)>, FlutterError> {
        if let Some(oscillatory) = self.cached(speed_m_s) {
            return Ok(best_match(seed, &oscillatory).map(|(i, amb)| (oscillatory[i].clone(), amb)));
        }
        let (a, derivative) = self.state_matrix(speed_m_s)?;
        root_continuing(&mut self.work.borrow_mut(), self.model, &a, speed_m_s, derivative, seed)
    }

    fn follow_all(&self, speed_m_s: f64, seeds: &[Option<Root>]) -> Result<Vec<Option<(Root, bool)>>, FlutterError> {
        Ok(assign_exclusive(seeds, &self.oscillatory_roots(speed_m_s)?))
    }

    fn extremes(&self, speed_m_s: f64) -> Result<Option<Extremes>, FlutterError> {
        Ok(Some(Extremes::of(self.oscillatory_roots(speed_m_s)?.iter().map(|r| r.s))))
    }
}

/// Divergence speed from the steady pencil (§F2): `det(K_s − U² K_2^c) = 0`, i.e. `U_D² = 1/ν`
/// for the largest positive real eigenvalue `ν` of `K_s⁻¹ K_2^c`. `None` when no real positive
/// `ν` exists (no divergence).
pub fn divergence_speed(model: &ModalModel) -> Result<Option<f64>, FlutterError> {
    let ks_inv = model.structure.stiffness.clone().try_inverse().ok_or(FlutterError::SingularMass)?;
    let p = ks_inv * &model.aero.circulatory_stiffness;
    let scale = p.amax().max(f64::MIN_POSITIVE);
    let nu = real_eigenvalues(&p)?
        .into_iter()
        .filter(|v| v.re > 0.0 && v.im.abs() <= 1e-9 * scale)
        .map(|v| v.re)
        .fold(None, |acc: Option<f64>, v| Some(acc.map_or(v, |a| a.max(v))));
    Ok(nu.map(|v| 1.0 / v.sqrt()))
}

/// Start roots of every mode at rest: `s = iω_r`, shape `e_r`.
pub fn structural_roots(model: &ModalModel) -> Vec<Root> {
    let n = model.n_modes();
    (0..n)
        .map(|r| Root {
            s: C64::new(0.0, model.structure.frequencies_rad_s[r]),
            shape: DVector::from_fn(n, |i, _| C64::new(if i == r { 1.0 } else { 0.0 }, 0.0)),
            slope: None,
        })
        .collect()
}
