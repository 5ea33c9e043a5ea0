//! Sensitivities of one simple eigenvalue (theory.md §G1, §G6): the first- and second-order
//! eigenvalue perturbation from the right and left eigenvectors (`∂λ = uᵀ(∂A)v / (uᵀv)`), and
//! the choice of the eigenvalue that continues a given one. The state matrix's exact speed
//! derivative is the stability core's [`crate::flutter::SpeedDerivative`].

use crate::eig;
use crate::flutter::eigen::{complexify, C64};
use crate::flutter::ModalModel;
use nalgebra::{DMatrix, DVector};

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

#[cfg(test)]
mod tests {
    use super::*;

    fn root_of(a: &DMatrix<f64>, target: C64) -> SimpleRoot {
        let (values, vectors) = eig::eigenvalues_and_vectors(a).unwrap();
        let (lambda, _) = continuing(&values, target).unwrap();
        SimpleRoot::new(a, &vectors, lambda).unwrap()
    }

    #[test]
    fn second_derivative_of_a_near_pair_equals_the_closed_form() {
        // A = diag(1, 1 + g), ∂A couples the two: λ(t) = 1 + g/2 − √(g²/4 + t²) exactly, so
        // λ′ = 0 and λ″ = −2/g — large as the other root comes near (the §G6 smoothness check).
        for g in [1e-3, 1.0, 10.0] {
            let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1.0 + g]);
            let da = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1.0, 0.0]);
            let r = root_of(&a, C64::new(1.0, 0.0));
            let first = r.first(&da);
            let second = r.second(&da, first);
            assert!(first.norm() < 1e-9, "g = {g}: λ′ = {first}");
            assert!((second - C64::new(-2.0 / g, 0.0)).norm() < 1e-9 * (2.0 / g), "g = {g}: λ″ = {second}");
        }
    }

    #[test]
    fn first_and_second_derivatives_equal_differences_of_the_eigenvalues() {
        // A complex root of a non-normal real 6×6 matrix along a rough ∂A, against central
        // differences of its eigenvalues at A ± t∂A (t = 1e-4, errors O(t²) and O(t²)).
        let rough = |i: usize| ((i * 7 + 3) as f64 * 0.61).sin();
        let a = DMatrix::from_fn(6, 6, |i, j| rough(6 * i + j) + if i == j { i as f64 } else { 0.0 });
        let da = DMatrix::from_fn(6, 6, |i, j| rough(36 + 6 * i + j));
        let (values, _) = eig::eigenvalues_and_vectors(&a).unwrap();
        let lambda = *values.iter().find(|v| v.im > 0.1).expect("a complex root");
        let r = root_of(&a, lambda);
        let t = 1e-4;
        let at = |s: f64| continuing(&eig::eigenvalues(&(&a + &da * s)).unwrap(), lambda).unwrap().0;
        let (plus, minus) = (at(t), at(-t));
        let first = r.first(&da);
        let second = r.second(&da, first);
        let fd_first = (plus - minus) / (2.0 * t);
        let fd_second = (plus + minus - lambda * 2.0) / (t * t);
        assert!((first - fd_first).norm() < 1e-6 * first.norm().max(1.0), "{first} vs {fd_first}");
        assert!((second - fd_second).norm() < 1e-4 * second.norm().max(1.0), "{second} vs {fd_second}");
    }
}
