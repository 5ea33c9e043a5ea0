//! Small eigenproblems of the single-analysis solvers: real eigenvalues from [`crate::eig`]
//! (eigenvectors come from [`crate::eig::HessenbergVectors`], residual-checked), and the modal
//! assurance criterion (§F5).

use super::FlutterError;
use crate::eig::{HessenbergVectors, RealEigenWorkspace};
use nalgebra::{Complex, DMatrix, DVector};

/// Complex f64.
pub(crate) type C64 = Complex<f64>;

/// A real matrix as complex.
pub(crate) fn complexify(a: &DMatrix<f64>) -> DMatrix<C64> {
    a.map(|x| C64::new(x, 0.0))
}

/// Eigenvalues of a small real matrix by barchain's capped balancing + Hessenberg + Francis
/// kernel ([`crate::eig`], the f64 twin of the GPU shader).
pub(crate) fn real_eigenvalues(a: &DMatrix<f64>) -> Result<Vec<C64>, FlutterError> {
    crate::eig::eigenvalues(a).map_err(|_| FlutterError::NotConverged {
        what: "real Francis QR",
        iterations: crate::eig::max_sweeps(a.nrows()),
    })
}

/// [`real_eigenvalues`] and the eigenvector solver of the same matrix from one reduction, in the
/// reused buffers of `work` ([`crate::eig::RealEigenWorkspace::solve`]); a non-finite matrix is
/// [`FlutterError::SingularMass`].
pub fn real_eigen_with_vectors<'w>(
    work: &'w mut RealEigenWorkspace,
    a: &DMatrix<f64>,
) -> Result<(&'w [C64], &'w HessenbergVectors), FlutterError> {
    work.solve(a).map_err(|e| match e {
        crate::eig::EigError::NonFinite => FlutterError::SingularMass,
        _ => FlutterError::NotConverged { what: "real Francis QR", iterations: crate::eig::max_sweeps(a.nrows()) },
    })
}

/// The error of an eigenvector that [`crate::eig`]'s inverse iteration did not resolve to its
/// residual tolerance (tracking needs every oscillatory root's shape, §F5).
pub(crate) fn vector_not_converged() -> FlutterError {
    FlutterError::NotConverged { what: "eigenvector inverse iteration", iterations: crate::eig::INVERSE_ITERATION_CAP }
}

/// Modal assurance criterion `|aᴴb|² / ((aᴴa)(bᴴb))` (§F5).
pub(crate) fn mac(a: &DVector<C64>, b: &DVector<C64>) -> f64 {
    let ab = a.dotc(b).norm_sqr();
    let aa = a.dotc(a).re;
    let bb = b.dotc(b).re;
    if aa == 0.0 || bb == 0.0 {
        0.0
    } else {
        ab / (aa * bb)
    }
}
