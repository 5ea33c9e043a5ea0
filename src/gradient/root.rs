//! Sensitivities of one simple eigenvalue (theory.md §G1, §G6): the exact speed derivative of
//! the state matrix, the first- and second-order eigenvalue perturbation from the right and left
//! eigenvectors (`∂λ = uᵀ(∂A)v / (uᵀv)`), and the choice of the eigenvalue that continues a
//! given one.

use crate::eig;
use crate::flutter::eigen::{complexify, C64};
use crate::flutter::{Flow, ModalModel};
use nalgebra::{DMatrix, DVector};

/// `∂A/∂U` at speed `u ≠ 0`, exact: `A(U) = A_0 + U A_1 + U² A_2` (§F1, §F4: every entry of
/// the SQU and lag-state matrices is a polynomial of degree ≤ 2 in `U`), so
/// `∂A/∂U = [A(u) − A(−u)]/(2u) + [A(u) + A(−u) − 2A(0)]/u`. `None` when `M_s − M_0` is singular.
pub(crate) fn state_matrix_speed_derivative(model: &ModalModel, flow: Flow, u: f64) -> Option<DMatrix<f64>> {
    let plus = model.state_matrix(flow, u)?;
    let minus = model.state_matrix(flow, -u)?;
    let zero = model.state_matrix(flow, 0.0)?;
    Some((&plus - &minus) / (2.0 * u) + (&plus + &minus - zero * 2.0) / u)
}

/// A simple eigenvalue `λ` of a real matrix `A` prepared for its derivatives along any
/// `∂A` (theory.md §G1, §G6): the right and left eigenvectors `A v = λ v`, `Aᵀ u = λ u`, and
/// the LU factors of the bordered matrix `[[A − λI, v], [uᵀ, 0]]`, nonsingular exactly when
/// `λ` is simple, which gives the eigenvector derivative.
pub(crate) struct SimpleRoot {
    pub(crate) lambda: C64,
    v: DVector<C64>,
    u: DVector<C64>,
    uv: C64,
    bordered: nalgebra::LU<C64, nalgebra::Dyn, nalgebra::Dyn>,
}

impl SimpleRoot {
    /// `lambda`, an eigenvalue of `a` whose eigenvector solver is `vectors`; `None` when either
    /// vector cannot be found or `uᵀv` vanishes (a defective, i.e. non-simple, root).
    pub(crate) fn new(a: &DMatrix<f64>, vectors: &eig::HessenbergVectors, lambda: C64) -> Option<SimpleRoot> {
        let (v, u) = vectors.pair(lambda)?;
        let u = u?;
        let uv = u.dot(&v);
        if uv.norm() <= 1e-8 * u.norm() * v.norm() {
            return None;
        }
        let n = a.nrows();
        let mut b = DMatrix::zeros(n + 1, n + 1);
        b.view_mut((0, 0), (n, n)).copy_from(&(complexify(a) - DMatrix::from_diagonal_element(n, n, lambda)));
        b.view_mut((0, n), (n, 1)).copy_from(&v);
        b.view_mut((n, 0), (1, n)).copy_from(&u.transpose());
        Some(SimpleRoot { lambda, v, u, uv, bordered: b.lu() })
    }

    /// `∂λ = uᵀ(∂A)v / (uᵀv)` (§G1).
    pub(crate) fn first(&self, da: &DMatrix<f64>) -> C64 {
        self.u.dot(&(complexify(da) * &self.v)) / self.uv
    }

    /// The eigenvalue's second derivative along `∂A` with `∂²A = 0` (§G6): `2 uᵀ(∂A)v′/(uᵀv)`
    /// with `(A − λI) v′ = −(∂A − ∂λ) v`, `uᵀv′ = 0`; `first` = [`SimpleRoot::first`]. It is
    /// `Σ_k 2 (uᵀ∂A v_k)(u_kᵀ∂A v)/((λ − λ_k) uᵀv u_kᵀv_k)`: large where another root is near
    /// relative to its coupling. NaN when the bordered system cannot be solved.
    pub(crate) fn second(&self, da: &DMatrix<f64>, first: C64) -> C64 {
        let n = self.v.len();
        let dav = complexify(da) * &self.v;
        let mut rhs = DVector::zeros(n + 1);
        rhs.rows_mut(0, n).copy_from(&(&self.v * first - &dav));
        match self.bordered.solve(&rhs) {
            Some(x) => 2.0 * self.u.dot(&(complexify(da) * x.rows(0, n))) / self.uv,
            None => C64::new(f64::NAN, f64::NAN),
        }
    }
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

/// The divergence pencil `K_s⁻¹ K_2^c` (§F2), whose largest positive real eigenvalue `ν` gives
/// `U_D = ν^{−1/2}`.
pub(crate) fn divergence_pencil(model: &ModalModel) -> Option<DMatrix<f64>> {
    Some(model.structure.stiffness.clone().try_inverse()? * &model.aero.circulatory_stiffness)
}
