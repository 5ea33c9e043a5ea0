//! What the aerodynamics hands to the coupling: the airload on the retained modes as operators
//! split by power of `U` and by non-circulatory / circulatory part (§F1), with the lift
//! deficiency that shapes the circulatory part in time (§A4) — the seam a different
//! aerodynamic model (an unsteady lattice) would fill in the same form.

use super::LiftDeficiency;
use nalgebra::DMatrix;

/// Modal aerodynamic operators of one wing (§F1): the modal airload is
///
/// `Q = M_0 q̈ + U C_1 q̇ + C ∗ (U C_1^c q̇ + U² K_2^c q)`,
///
/// with `C ∗` the lift-deficiency operator (§A4) acting on the circulatory part and the sweep
/// factors (`Ū = U cos Λ`) folded into the matrices. All `n_r × n_r`.
#[derive(Clone, Debug)]
pub struct ModalAero {
    /// Non-circulatory apparent mass `M_0` [per U⁰].
    pub mass: DMatrix<f64>,
    /// Non-circulatory aerodynamic damping `C_1` [per U].
    pub damping: DMatrix<f64>,
    /// Circulatory damping `C_1^c` [per U], full downwash (unsteady flow).
    pub circulatory_damping: DMatrix<f64>,
    /// Circulatory damping without the `x_CP θ̇` downwash term (SQU, §A5) [per U].
    pub circulatory_damping_squ: DMatrix<f64>,
    /// Circulatory stiffness `K_2^c` [per U²].
    pub circulatory_stiffness: DMatrix<f64>,
    /// Lift deficiency of the circulatory part: its poles are the lag states of §F4.
    pub lift_deficiency: LiftDeficiency,
    /// Reference (root) chord `c_r` of the reduced frequency `k = ω c_r / 2U` and of the lag
    /// rate `2U/c_r` [m].
    pub reference_chord_m: f64,
}
