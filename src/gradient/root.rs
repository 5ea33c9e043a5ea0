//! Sensitivities of one simple eigenvalue (theory.md §G1): the exact speed derivative of the
//! state matrix, the first-order eigenvalue perturbation `∂λ = uᵀ(∂A)v / (uᵀv)` from the right
//! and left eigenvectors, and the choice of the eigenvalue that continues a given one.

use crate::eig;
use crate::flutter::eigen::{complexify, C64};
use crate::flutter::{Flow, ModalModel};
use nalgebra::DMatrix;

/// `∂A/∂U` at speed `u ≠ 0`, exact: `A(U) = A_0 + U A_1 + U² A_2` (§F1, §F4: every entry of
/// the SQU and lag-state matrices is a polynomial of degree ≤ 2 in `U`), so
/// `∂A/∂U = [A(u) − A(−u)]/(2u) + [A(u) + A(−u) − 2A(0)]/u`. `None` when `M_s − M_0` is singular.
pub(crate) fn state_matrix_speed_derivative(model: &ModalModel, flow: Flow, u: f64) -> Option<DMatrix<f64>> {
    let plus = model.state_matrix(flow, u)?;
    let minus = model.state_matrix(flow, -u)?;
    let zero = model.state_matrix(flow, 0.0)?;
    Some((&plus - &minus) / (2.0 * u) + (&plus + &minus - zero * 2.0) / u)
}

/// `∂λ/∂x = uᵀ (∂A/∂x) v / (uᵀ v)` for a simple eigenvalue `lambda` of the real matrix `a`,
/// with `A v = λ v` and `Aᵀ u = λ u` (so `uᵀ A = λ uᵀ`, the left eigenvector; §G1). `None`
/// when either vector cannot be found or `uᵀv` vanishes (a defective, i.e. non-simple, root).
pub(crate) fn eigenvalue_derivative(a: &DMatrix<f64>, da: &DMatrix<f64>, lambda: C64) -> Option<C64> {
    let v = eig::eigenvector(a, lambda)?;
    let u = eig::eigenvector(&a.transpose(), lambda)?;
    let den = u.transpose() * &v;
    if den[(0, 0)].norm() <= 1e-8 * u.norm() * v.norm() {
        return None;
    }
    let num = u.transpose() * complexify(da) * &v;
    Some(num[(0, 0)] / den[(0, 0)])
}

/// The eigenvalue of `values` that continues `target`: the nearest one, accepted only when it
/// is at most a quarter as far from `target` as any other (so a small perturbation of the
/// matrix cannot swap it with a neighbour, §G2). Returns it and its distance to the nearest
/// other eigenvalue.
pub(crate) fn continuing(values: &[C64], target: C64) -> Option<(C64, f64)> {
    let (i, best) = values.iter().enumerate().min_by(|a, b| (a.1 - target).norm().total_cmp(&(b.1 - target).norm()))?;
    let near = (best - target).norm();
    let gap = values.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, v)| (v - best).norm()).fold(f64::INFINITY, f64::min);
    let others = values.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, v)| (v - target).norm()).fold(f64::INFINITY, f64::min);
    (4.0 * near <= others).then_some((*best, gap))
}

/// Eigenvalues of a real matrix (barchain's capped Francis kernel), `None` if it fails.
pub fn eigenvalues(a: &DMatrix<f64>) -> Option<Vec<C64>> {
    eig::eigenvalues(a).ok()
}

/// The divergence pencil `K_s⁻¹ K_2^c` (§F2), whose largest positive real eigenvalue `ν` gives
/// `U_D = ν^{−1/2}`.
pub(crate) fn divergence_pencil(model: &ModalModel) -> Option<DMatrix<f64>> {
    Some(model.structure.stiffness.clone().try_inverse()? * &model.aero.circulatory_stiffness)
}
