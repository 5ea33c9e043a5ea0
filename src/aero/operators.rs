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

/// Number of modal operators, in this order: `M_0`, `C_1`, `C_1^c`, `C_1^c` (SQU), `K_2^c`.
pub(crate) const OPERATORS: usize = 5;

/// Per-strip coefficients of the [`OPERATORS`] operators: `W[k][a][b]` over the strip motions
/// `(ζ, φ, θ)` (read off the strip theory at unit motions).
pub(crate) type StripCoefficients = [[[f64; 3]; 3]; OPERATORS];

/// The first-order change of a wing's modal operators (theory.md §G6). Every operator is
/// `X = Σ_i Z_iᵀ W_i Z_i` over the strips, with `Z_i` the strip motions `(ζ, φ, θ)` of the
/// retained modes (linear in the shapes) and `W_i` the strip's coefficients, so
/// `dX = Σ_i (dZ_iᵀ W_i Z_i + Z_iᵀ W_i dZ_i + Z_iᵀ dW_i Z_i)`: exact in the shapes, no second
/// copy of the strip theory (the coefficients are read off it).
pub(crate) struct AeroSensitivity {
    motion: DMatrix<f64>,
    /// Which operators are formed (the others' derivatives are left zero).
    used: [bool; OPERATORS],
    /// `[W Z | Wᵀ Z]` of each used operator side by side (`3n × 2·u·n_r`, `u` used operators).
    weighted: DMatrix<f64>,
}

/// `W Z` (or `Wᵀ Z`) of one operator's strip coefficients, block by block.
fn block_product(coefficients: &[StripCoefficients], k: usize, transposed: bool, z: &DMatrix<f64>, out: &mut DMatrix<f64>, col: usize) {
    for (i, c) in coefficients.iter().enumerate() {
        for r in 0..z.ncols() {
            for a in 0..3 {
                out[(3 * i + a, col + r)] = (0..3).map(|b| if transposed { c[k][b][a] } else { c[k][a][b] } * z[(3 * i + b, r)]).sum();
            }
        }
    }
}

impl AeroSensitivity {
    /// Prepared from the base strip coefficients and the strip motions of the base modes, for
    /// the operators marked in `used` (those a flow model and the divergence pencil read).
    pub(crate) fn new(coefficients: &[StripCoefficients], motion: DMatrix<f64>, used: [bool; OPERATORS]) -> AeroSensitivity {
        let nr = motion.ncols();
        let count = used.iter().filter(|&&u| u).count();
        let mut weighted = DMatrix::zeros(motion.nrows(), 2 * count * nr);
        for (slot, k) in slots(used) {
            block_product(coefficients, k, false, &motion, &mut weighted, slot * nr);
            block_product(coefficients, k, true, &motion, &mut weighted, (count + slot) * nr);
        }
        AeroSensitivity { motion, used, weighted }
    }

    /// The derivatives of the five operators (zero where not used) for a change `d_motion` of
    /// the strip motions (`None`: the modes do not move) and `d_coefficients` of the strip
    /// coefficients (`None`: the strip data do not change), both per unit parameter.
    pub(crate) fn derivative(&self, d_motion: Option<&DMatrix<f64>>, d_coefficients: Option<&[StripCoefficients]>) -> [DMatrix<f64>; OPERATORS] {
        let nr = self.motion.ncols();
        let count = self.weighted.ncols() / (2 * nr.max(1));
        let mut out: [DMatrix<f64>; OPERATORS] = std::array::from_fn(|_| DMatrix::zeros(nr, nr));
        let used = || slots(self.used);
        if let Some(dz) = d_motion {
            let p = dz.tr_mul(&self.weighted);
            for (slot, k) in used() {
                out[k] += p.columns(slot * nr, nr) + p.columns((count + slot) * nr, nr).transpose();
            }
        }
        if let Some(dc) = d_coefficients {
            let mut dwz = DMatrix::zeros(self.motion.nrows(), nr);
            for (_, k) in used() {
                block_product(dc, k, false, &self.motion, &mut dwz, 0);
                out[k] += self.motion.tr_mul(&dwz);
            }
        }
        out
    }
}

/// `(slot, operator)` of the used operators, in order.
fn slots(used: [bool; OPERATORS]) -> impl Iterator<Item = (usize, usize)> {
    (0..OPERATORS).filter(move |&k| used[k]).enumerate()
}
