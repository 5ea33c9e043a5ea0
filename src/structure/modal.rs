//! What the structure hands to the coupling: its reduced matrices on the retained modes (§S4).

use super::Modes;
use nalgebra::{DMatrix, DVector};

/// The structure reduced onto its retained mass-normalised modes (§S4): `M_s = I`,
/// `K_s = diag(ω²)`, `C_s = diag(2 ς ω)`.
#[derive(Clone, Debug)]
pub struct ModalStructure {
    /// Natural circular frequencies `ω_i` [rad/s] of the retained modes, ascending.
    pub frequencies_rad_s: Vec<f64>,
    /// Mode labels (`1B`, `1T`, …), one per retained mode.
    pub labels: Vec<String>,
    /// Structural mass `M_s`.
    pub mass: DMatrix<f64>,
    /// Structural stiffness `K_s`.
    pub stiffness: DMatrix<f64>,
    /// Structural damping `C_s`.
    pub damping: DMatrix<f64>,
}

impl ModalStructure {
    /// The reduced matrices of `modes` with a modal damping ratio `ς` (0 for none).
    pub(crate) fn from_modes(modes: &Modes, damping_ratio: f64) -> ModalStructure {
        let nr = modes.omega.len();
        let diagonal = |f: &dyn Fn(f64) -> f64| DMatrix::from_diagonal(&DVector::from_iterator(nr, modes.omega.iter().map(|&w| f(w))));
        ModalStructure {
            frequencies_rad_s: modes.omega.clone(),
            labels: modes.info.iter().map(|m| m.label.clone()).collect(),
            mass: DMatrix::identity(nr, nr),
            stiffness: diagonal(&|w| w * w),
            damping: diagonal(&|w| 2.0 * damping_ratio * w),
        }
    }
}
