//! Small eigenproblems of the single-analysis solvers: real eigenvalues from [`crate::eig`],
//! a dense complex inverse-iteration eigenvector (the p-k fallback when the Hessenberg one of
//! [`crate::eig::HessenbergVectors`] does not converge), and the modal assurance criterion (§F5).

use super::FlutterError;
use nalgebra::{Complex, DMatrix, DVector};

/// Complex f64.
pub type C64 = Complex<f64>;

/// A real matrix as complex.
pub fn complexify(a: &DMatrix<f64>) -> DMatrix<C64> {
    a.map(|x| C64::new(x, 0.0))
}

/// Eigenvalues of a small real matrix by barchain's capped balancing + Hessenberg + Francis
/// kernel ([`crate::eig`], the f64 twin of the GPU shader).
pub fn real_eigenvalues(a: &DMatrix<f64>) -> Result<Vec<C64>, FlutterError> {
    crate::eig::eigenvalues(a).map_err(|_| FlutterError::NotConverged {
        what: "real Francis QR",
        iterations: crate::eig::max_sweeps(a.nrows()),
    })
}

/// Right eigenvector for an eigenvalue `lambda` by inverse iteration (three steps from a
/// shift perturbed by a relative 1e-10, enough for simple eigenvalues of small matrices).
pub fn eigenvector(a: &DMatrix<C64>, lambda: C64) -> DVector<C64> {
    let n = a.nrows();
    let scale = a.camax().max(1.0);
    let shift = lambda + C64::new(1e-10 * scale, 1e-10 * scale);
    let shifted = a - DMatrix::from_diagonal_element(n, n, shift);
    let lu = shifted.lu();
    let mut v = DVector::from_fn(n, |i, _| C64::new(1.0 + 0.1 * i as f64, 0.05 * i as f64));
    for _ in 0..3 {
        match lu.solve(&v) {
            Some(next) if next.iter().all(|z| z.re.is_finite() && z.im.is_finite()) => {
                let norm = next.norm();
                if norm == 0.0 {
                    break;
                }
                v = next / C64::new(norm, 0.0);
            }
            _ => break,
        }
    }
    v
}

/// Modal assurance criterion `|aᴴb|² / ((aᴴa)(bᴴb))` (§F5).
pub fn mac(a: &DVector<C64>, b: &DVector<C64>) -> f64 {
    let ab = a.dotc(b).norm_sqr();
    let aa = a.dotc(a).re;
    let bb = b.dotc(b).re;
    if aa == 0.0 || bb == 0.0 {
        0.0
    } else {
        ab / (aa * bb)
    }
}
