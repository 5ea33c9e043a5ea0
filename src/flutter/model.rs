//! The reduced modal model (§F1): the seam between everything that builds a wing and everything
//! that evaluates its stability. Small (a few `n_r × n_r` matrices), cheap to copy, and the unit
//! the sweep engine ships to the GPU.

use crate::aero::ModalAero;
use crate::structure::ModalStructure;
use nalgebra::DMatrix;
use serde::Serialize;

/// A root is *oscillatory* when `|Im s| > OSCILLATORY_FRACTION · ω_ref` (equivalently
/// `|Im σ| > OSCILLATORY_FRACTION` in the screen's scaled units `σ = s/ω_ref`), i.e. when its
/// frequency exceeds `10⁻³ f_ref` (0.05 Hz for a 50 Hz reference mode); the others are *real*.
/// This one threshold serves every solver, the CPU screen and the GPU shader.
///
/// Why this value: slower "oscillations" are quasi-static for flutter, and an exact double
/// real root (a mode driven to zero frequency, divergence) is split by rounding into a pair
/// with `|Im σ| ~ √(ε ‖Â‖)`: `~1e-8` in f64 (far below the threshold) and `~3e-4` in f32
/// (below it by a factor ~3). Only roots within that f32 splitting distance of coalescence
/// can be classified differently by the GPU and the CPU.
pub const OSCILLATORY_FRACTION: f64 = 1e-3;

/// The time scale `ω_ref` of a model \[rad/s\]: its highest retained natural frequency (which
/// also keeps the screen's scaled state-matrix entries `O(1)`); `f64::MIN_POSITIVE` for a model
/// without one.
pub fn reference_frequency(model: &ModalModel) -> f64 {
    model.structure.frequencies_rad_s.iter().copied().fold(f64::MIN_POSITIVE, f64::max)
}

/// Which airload enters the equations (§A4, §A5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Flow {
    /// Unsteady strip theory with the rational lift-deficiency `C` (§A4).
    Unsteady,
    /// Simplified quasi-unsteady: `C = 1`, no `x_CP θ̇` in the circulatory downwash (§A5).
    Squ,
}

/// Reduced aeroelastic matrices split by power of the free-stream speed `U` and by
/// circulatory / non-circulatory part (§F1). The modal equations are
///
/// `(M_s − M_0) q̈ + (C_s − U C_1 − U C ∗ C_1^c) q̇ + (K_s − U² C ∗ K_2^c) q = 0`,
///
/// where `C ∗` is the lift-deficiency operator (§A4) acting on the circulatory airload and the
/// sweep factors (`Ū = U cos Λ`) are already folded into the matrices.
#[derive(Clone, Debug)]
pub struct ModalModel {
    /// The structure's reduced matrices `M_s`, `K_s`, `C_s`, frequencies and labels (§S4).
    pub structure: ModalStructure,
    /// The aerodynamic operators `M_0`, `C_1`, `C_1^c`, `K_2^c` and the lift deficiency (§F1, §A4).
    pub aero: ModalAero,
}

impl ModalModel {
    /// Couples the structure's reduced matrices (§S4) with the aerodynamic operators on the
    /// same modes (§F1): the aero matrices enter as `M_s − M_0`, `C_s − U C_1 − …`.
    pub fn new(structure: ModalStructure, aero: ModalAero) -> ModalModel {
        ModalModel { structure, aero }
    }

    /// Number of retained modes `n_r`.
    pub fn n_modes(&self) -> usize {
        self.structure.frequencies_rad_s.len()
    }

    /// Roots with `|Im s|` above this [rad/s] are oscillatory ([`OSCILLATORY_FRACTION`]).
    pub fn oscillatory_threshold_rad_s(&self) -> f64 {
        OSCILLATORY_FRACTION * reference_frequency(self)
    }

    /// Total mass matrix `M_s − M_0`.
    pub(crate) fn total_mass(&self) -> DMatrix<f64> {
        &self.structure.mass - &self.aero.mass
    }

    /// Steady aeroelastic stiffness `K_s − U² K_2^c` (`C(0) = 1`), whose singularity is divergence.
    pub(crate) fn steady_stiffness(&self, speed_m_s: f64) -> DMatrix<f64> {
        &self.structure.stiffness - &self.aero.circulatory_stiffness * (speed_m_s * speed_m_s)
    }

    /// Size of the first-order state for a flow model: `2 n_r` (SQU) or `(2 + N) n_r` (§F4).
    pub fn state_size(&self, flow: Flow) -> usize {
        match flow {
            Flow::Squ => 2 * self.n_modes(),
            Flow::Unsteady => (2 + self.aero.lift_deficiency.poles.len()) * self.n_modes(),
        }
    }
}

impl ModalModel {
    /// First-order state matrix `A(U)` with `ẋ = A x` at free-stream speed `U` [m/s].
    ///
    /// SQU (§F2): `x = (q, q̇)`, `2 n_r` states. Unsteady (§F4): `x = (q, q̇, y_1 … y_N)` with
    /// the lag states `ẏ_j = (2U/c_r)(q − B_j y_j)` and
    /// `C ∗ F = (1 − Σ A_j) F(q, q̇) + Σ A_j B_j F(y_j, ẏ_j)` applied to the circulatory airload
    /// `F(q, q̇) = U² K_2^c q + U C_1^c q̇`. Returns `None` when `M_s − M_0` is singular.
    pub fn state_matrix(&self, flow: Flow, speed_m_s: f64) -> Option<DMatrix<f64>> {
        Some(self.state_matrix_with(flow, speed_m_s, &self.inverse_total_mass()?))
    }

    /// `(M_s − M_0)⁻¹`, which every [`ModalModel::state_matrix`] takes (`None` when singular).
    pub(crate) fn inverse_total_mass(&self) -> Option<DMatrix<f64>> {
        self.total_mass().try_inverse()
    }

    /// [`ModalModel::state_matrix`] with `minv` = [`ModalModel::inverse_total_mass`] given, for
    /// solvers that form it at many speeds.
    pub(crate) fn state_matrix_with(&self, flow: Flow, speed_m_s: f64, minv: &DMatrix<f64>) -> DMatrix<f64> {
        let n = self.n_modes();
        let u = speed_m_s;
        let size = self.state_size(flow);
        let mut a = DMatrix::zeros(size, size);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        let (ks, cs) = (&self.structure.stiffness, &self.structure.damping);
        let (k2c, c1c, c1) = (&self.aero.circulatory_stiffness, &self.aero.circulatory_damping, &self.aero.damping);
        // Each block is `±minv · bracket`, the bracket formed element by element in one reused
        // buffer with the operations, in the order, of its matrix expression, and multiplied
        // by nalgebra's product straight into `a`: every entry rounds as the expression does.
        let neg_minv = -minv;
        let mut bracket = DMatrix::zeros(n, n);
        let put = |a: &mut DMatrix<f64>, col: usize, m: &DMatrix<f64>, bracket: &DMatrix<f64>| {
            a.view_mut((n, col), (n, n)).gemm(1.0, m, bracket, 0.0);
        };
        match flow {
            Flow::Squ => {
                let squ = &self.aero.circulatory_damping_squ;
                for ((b, &k), &k2) in bracket.as_mut_slice().iter_mut().zip(ks.as_slice()).zip(k2c.as_slice()) {
                    *b = k - k2 * (u * u);
                }
                put(&mut a, 0, &neg_minv, &bracket);
                for (((b, &c), &d), &d_squ) in bracket.as_mut_slice().iter_mut().zip(cs.as_slice()).zip(c1.as_slice()).zip(squ.as_slice()) {
                    *b = c - (d + d_squ) * u;
                }
                put(&mut a, n, &neg_minv, &bracket);
            }
            Flow::Unsteady => {
                let ld = &self.aero.lift_deficiency;
                let a0 = ld.steady_part();
                let lag_rate = 2.0 * u / self.aero.reference_chord_m;
                let sum_ab: f64 = ld.weights.iter().zip(&ld.poles).map(|(a, b)| a * b).sum();
                for (j, (aj, bj)) in ld.weights.iter().zip(&ld.poles).enumerate() {
                    let col = (2 + j) * n;
                    // (K_2^c U² − C_1^c (2U/c_r) B_j U) A_j B_j
                    for ((b, &k2), &d) in bracket.as_mut_slice().iter_mut().zip(k2c.as_slice()).zip(c1c.as_slice()) {
                        *b = (k2 * (u * u) - d * (lag_rate * bj * u)) * (aj * bj);
                    }
                    put(&mut a, col, minv, &bracket);
                    for i in 0..n {
                        a[(col + i, i)] = lag_rate;
                        a[(col + i, col + i)] = -lag_rate * bj;
                    }
                }
                // K_s − a₀ U² K_2^c − Σ_AB (2U/c_r) U C_1^c
                for (((b, &k), &k2), &d) in bracket.as_mut_slice().iter_mut().zip(ks.as_slice()).zip(k2c.as_slice()).zip(c1c.as_slice()) {
                    *b = k - k2 * (a0 * u * u) - d * (sum_ab * lag_rate * u);
                }
                put(&mut a, 0, &neg_minv, &bracket);
                // C_s − U C_1 − a₀ U C_1^c
                for (((b, &c), &d), &dc) in bracket.as_mut_slice().iter_mut().zip(cs.as_slice()).zip(c1.as_slice()).zip(c1c.as_slice()) {
                    *b = c - d * u - dc * (a0 * u);
                }
                put(&mut a, n, &neg_minv, &bracket);
            }
        }
        a
    }
}
