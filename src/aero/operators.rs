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
    /// The operators formed (the others' derivatives are left zero) and where their blocks lie.
    blocks: Vec<Block>,
    /// `W Z` of each formed operator and `Wᵀ Z` of each non-symmetric one, side by side.
    weighted: DMatrix<f64>,
}

/// One operator's columns in [`AeroSensitivity`]'s `weighted`: `W Z` at `plain`, `Wᵀ Z` at
/// `transposed` (`None`: every strip's `W` is exactly symmetric, so `Wᵀ Z = W Z`).
struct Block {
    operator: usize,
    plain: usize,
    transposed: Option<usize>,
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
        // Bitwise, so that `Wᵀ Z` would be `W Z` to the last bit.
        let symmetric = |k: usize| coefficients.iter().all(|c| (0..3).all(|a| (0..3).all(|b| c[k][a][b].to_bits() == c[k][b][a].to_bits())));
        let mut width = 0;
        let mut next = || {
            width += nr;
            width - nr
        };
        let blocks: Vec<Block> = (0..OPERATORS)
            .filter(|&k| used[k])
            .map(|k| Block { operator: k, plain: next(), transposed: (!symmetric(k)).then(&mut next) })
            .collect();
        let mut weighted = DMatrix::zeros(motion.nrows(), width);
        for b in &blocks {
            block_product(coefficients, b.operator, false, &motion, &mut weighted, b.plain);
            if let Some(col) = b.transposed {
                block_product(coefficients, b.operator, true, &motion, &mut weighted, col);
            }
        }
        AeroSensitivity { motion, blocks, weighted }
    }

    /// The derivatives of the five operators (zero where not used) for a change `d_motion` of
    /// the strip motions (`None`: the modes do not move) and `d_coefficients` of the strip
    /// coefficients (`None`: the strip data do not change), both per unit parameter.
    pub(crate) fn derivative(&self, d_motion: Option<&DMatrix<f64>>, d_coefficients: Option<&[StripCoefficients]>) -> [DMatrix<f64>; OPERATORS] {
        let nr = self.motion.ncols();
        let mut out: [DMatrix<f64>; OPERATORS] = std::array::from_fn(|_| DMatrix::zeros(nr, nr));
        if let Some(dz) = d_motion {
            let p = dz.tr_mul(&self.weighted);
            for b in &self.blocks {
                out[b.operator] += p.columns(b.plain, nr) + p.columns(b.transposed.unwrap_or(b.plain), nr).transpose();
            }
        }
        if let Some(dc) = d_coefficients {
            let mut dwz = DMatrix::zeros(self.motion.nrows(), nr);
            for b in &self.blocks {
                block_product(dc, b.operator, false, &self.motion, &mut dwz, 0);
                out[b.operator] += self.motion.tr_mul(&dwz);
            }
        }
        out
    }
}
