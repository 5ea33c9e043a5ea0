//! Wing structure: Hencky's bar chain (§S1–§S3), its natural modes (§S4) and the analytic
//! uniform-beam references (§S5).

pub mod analytic;
mod band_lu;
mod banded;
mod chain;
mod dense;
mod derivative;
mod modal;
mod nearby;
mod refine;
mod subspace;

pub use chain::{BarChain, JointBody, Segment};
pub use derivative::{ModeDerivative, ModeSensitivity};
pub use modal::ModalStructure;

use nalgebra::DMatrix;
use serde::Serialize;

/// Failures of the mode solvers.
#[derive(Debug, thiserror::Error)]
pub enum ModeError {
    /// An iterative solver hit its cap.
    #[error("{solver} did not converge in {iterations} iterations")]
    NotConverged {
        /// Which solver.
        solver: &'static str,
        /// Its cap.
        iterations: usize,
    },
    /// The modes found are not certainly the lowest ones (§S4): a mode was skipped or repeated
    /// (by the Sturm count of `K − σM`), or a shape is not an eigenvector (by its residual).
    #[error("the {found} modes found are not certainly the lowest ones: {check}")]
    Uncertified {
        /// How many modes were found.
        found: usize,
        /// The check that failed, with its numbers.
        check: String,
    },
    /// The stiffness or mass matrix is not positive definite.
    #[error("the structural matrices are singular (zero stiffness or inertia somewhere)")]
    Singular,
    /// The banded solver's stiffness factor lost positive definiteness in rounding: the springs
    /// are positive (validated), but the joint-variable `K` of a long chain is conditioned like
    /// `n⁴` (§S4).
    #[error("with {segments} segments the bar chain's stiffness matrix is too ill-conditioned for the banded mode solver (its joint-variable Cholesky factor lost positive definiteness in rounding, §S4); use fewer segments (analysis.segments)")]
    IllConditioned {
        /// The chain's segment count.
        segments: usize,
    },
}

/// Which eigen-solver extracts the modes (§S4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ModeSolver {
    /// O(n) banded subspace iteration in joint variables, each mode refined by inverse
    /// iteration and certified by a Sturm count (default; checked against `Dense`).
    #[default]
    Banded,
    /// O(n³) dense well-conditioned reference in spring-deformation coordinates.
    Dense,
}

/// One natural mode's summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModeInfo {
    /// 1-based index in ascending frequency.
    pub index: usize,
    /// `1B`, `1T`, `2B` … from the dominant strain energy.
    pub label: String,
    /// Natural frequency [Hz].
    pub frequency_hz: f64,
    /// Share of the strain energy in the bending springs.
    pub bending_fraction: f64,
}

/// The lowest natural modes of a bar chain, mass-normalised: `RᵀMR = I`, `RᵀKR = diag(ω²)`.
#[derive(Clone, Debug)]
pub struct Modes {
    /// Circular frequencies `ω` [rad/s], ascending.
    pub omega: Vec<f64>,
    /// Shapes `R` (columns), rows `φ_1..φ_n, θ_1..θ_n`.
    pub shapes: DMatrix<f64>,
    /// Per-mode summaries with labels.
    pub info: Vec<ModeInfo>,
}

impl Modes {
    /// Extract the lowest `count` modes (§S4).
    pub fn compute(chain: &BarChain, count: usize, solver: ModeSolver) -> Result<Modes, ModeError> {
        let (omega_sq, shapes) = match solver {
            ModeSolver::Banded => subspace::lowest_modes(chain, count)?,
            ModeSolver::Dense => dense::lowest_modes(chain, count)?,
        };
        Ok(Modes::labelled(chain, &omega_sq, shapes))
    }

    /// The same number of modes for a nearby `chain` (a perturbed design), by subspace
    /// iteration from these shapes in spring-deformation coordinates (§S4, theory.md §G2):
    /// as accurate as the dense solver, at O(n) per iteration.
    pub fn near(&self, chain: &BarChain) -> Result<Modes, ModeError> {
        let (omega_sq, shapes) = nearby::lowest_modes_near(chain, &self.shapes)?;
        Ok(Modes::labelled(chain, &omega_sq, shapes))
    }

    /// Labels (`1B`, `1T`, … by the dominant strain energy) and summaries of solved modes.
    fn labelled(chain: &BarChain, omega_sq: &[f64], shapes: DMatrix<f64>) -> Modes {
        let omega: Vec<f64> = omega_sq.iter().map(|w2| w2.sqrt()).collect();
        let mut counts = (0, 0);
        let info = (0..omega.len())
            .map(|c| {
                let (vb, vt) = chain.strain_energies(shapes.column(c).as_slice());
                let bending_fraction = vb / (vb + vt);
                let label = if bending_fraction >= 0.5 {
                    counts.0 += 1;
                    format!("{}B", counts.0)
                } else {
                    counts.1 += 1;
                    format!("{}T", counts.1)
                };
                ModeInfo { index: c + 1, label, frequency_hz: omega[c] / std::f64::consts::TAU, bending_fraction }
            })
            .collect();
        Modes { omega, shapes, info }
    }
}
