//! Aeroelastic stability: the reduced modal model (§F1) and its solvers — p (§F2), p-k (§F3),
//! lag-state p (§F4), divergence (§F2) and mode tracking (§F5).

mod analysis;
mod base_grid;
pub mod core;
pub(crate) mod eigen;
mod hermite;
mod model;
mod pk;
mod pk_assess;
mod pk_root;
mod solvers;
mod track;

pub use analysis::{analyse, max_oscillatory_real, Crossing, CrossingKind, LocusPoint, Method, Stability};
pub(crate) use analysis::{check_speeds, Core};
pub(crate) use base_grid::core_base_grid;
pub use model::{reference_frequency, Flow, ModalModel, OSCILLATORY_FRACTION};
pub use solvers::{divergence_speed, state_eigenvalues};
pub(crate) use pk::PkSolver;
pub(crate) use solvers::{structural_roots, SpeedDerivative, StateSpace};
pub use track::{BranchSolver, Extremes, Root};

/// Failures of the stability solvers.
#[derive(Debug, thiserror::Error)]
pub enum FlutterError {
    /// An iteration hit its cap.
    #[error("{what} did not converge in {iterations} iterations")]
    NotConverged {
        /// Which iteration.
        what: &'static str,
        /// Its cap.
        iterations: usize,
    },
    /// `M_s − M_0` is singular (apparent mass as large as the structural mass).
    #[error("the aeroelastic mass matrix M_s − M_0 is singular")]
    SingularMass,
    /// The speed list is empty, unsorted or not positive.
    #[error("speeds must be positive, finite and strictly increasing")]
    BadSpeeds,
}
