//! The lift-deficiency operator `C` (§A4): Theodorsen's function in R. T. Jones' rational form,
//! in the frequency domain and as a Laplace-domain transfer function for lag states (§F4).

use nalgebra::Complex;
use serde::Serialize;

/// Rational lift-deficiency function `C(p̄) = (1 − Σ A_j) + Σ A_j B_j / (p̄ + B_j)` (§A4).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LiftDeficiency {
    /// Pole weights `A_j`.
    pub weights: Vec<f64>,
    /// Pole positions `B_j` (in reduced-frequency units, `p̄ = s c_r / 2U`).
    pub poles: Vec<f64>,
}

impl LiftDeficiency {
    /// R. T. Jones' two-pole approximation of Theodorsen's function (2-D, SST).
    pub fn jones_2d() -> Self {
        LiftDeficiency { weights: vec![0.165, 0.335], poles: vec![0.0455, 0.3] }
    }

    /// Steady part `1 − Σ A_j`.
    pub(crate) fn steady_part(&self) -> f64 {
        1.0 - self.weights.iter().sum::<f64>()
    }

    /// `C(ik)` for harmonic motion at reduced frequency `k` (§A4, frequency domain).
    pub(crate) fn at_reduced_frequency(&self, k: f64) -> Complex<f64> {
        let ik = Complex::new(0.0, k);
        self.at_laplace(ik)
    }

    /// `C(p̄)` at a complex reduced Laplace variable `p̄ = s c_r / 2U`.
    pub(crate) fn at_laplace(&self, p: Complex<f64>) -> Complex<f64> {
        let mut c = Complex::new(self.steady_part(), 0.0);
        for (a, b) in self.weights.iter().zip(&self.poles) {
            c += a * b / (p + b);
        }
        c
    }
}
