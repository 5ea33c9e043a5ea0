//! Stability screening of p-method state matrices (§F2 SQU, §F4 lag-state): for each
//! `(design, speed)` build the state matrix `A(U)`, take its eigenvalues and reduce them to a
//! [`ScreenPoint`]. The CPU twin here ([`screen_cpu`], f64) and the GPU kernel
//! (`shaders/screen.wgsl`, f32, driven by `crate::gpu`) run the same algorithm on the same
//! scaled matrices and apply the same reduction rule ([`ScreenPoint::from_scaled_eigenvalues`]);
//! both implement the contract [`Screener`]. This module sits below `sweep` and `gpu`.
//!
//! # Time scaling
//! With `ω_ref` the largest retained structural frequency, time `τ = ω_ref t` and the state
//! `z = (q, q̇/ω_ref, y_1 … y_N)`, the scaled state matrix `Â(U) = D⁻¹ A(U) D / ω_ref`
//! (`D = diag(I, ω_ref I, I …)`) has eigenvalues `σ = s/ω_ref` and `O(1)` entries:
//!
//! ```text
//!        ⎡ 0                 I                 0          …  ⎤
//!   Â =  ⎢ P₀ + U² P₂        V₀ + U V₁         U² G₁      …  ⎥   P₀ = −M⁻¹K_s/ω², V₀ = −M⁻¹C_s/ω
//!        ⎢ U ℓ I             0                 −U ℓ B₁ I  …  ⎥   ℓ = 2/(c_r ω_ref)
//!        ⎣ …                                                  ⎦
//! ```
//!
//! with `M = M_s − M_0` and, for unsteady flow (`a₀ = 1 − Σ A_j`, `Σ_AB = Σ A_j B_j`),
//! `P₂ = M⁻¹(a₀ K₂ᶜ + Σ_AB (2/c_r) C₁ᶜ)/ω²`, `V₁ = M⁻¹(C₁ + a₀ C₁ᶜ)/ω`,
//! `G_j = A_j B_j M⁻¹(K₂ᶜ − (2/c_r) B_j C₁ᶜ)/ω²`; for SQU `P₂ = M⁻¹K₂ᶜ/ω²`,
//! `V₁ = M⁻¹(C₁ + C₁ᶜ_SQU)/ω` and no lag states. This is exactly
//! [`ModalModel::state_matrix`] (similarity-transformed), combined per power of `U` in f64 so
//! that the f32 GPU copy ([`PackedModel`]) only rounds `O(1)` numbers.

mod screener;

use nalgebra::DMatrix;
use thiserror::Error;

use crate::eig;
use crate::flutter::{Flow, ModalModel};

pub use crate::flutter::{reference_frequency, OSCILLATORY_FRACTION};
pub use screener::{Backend, CpuScreener, ScreenError, Screener};

/// Most retained modes a [`PackedModel`] holds.
pub(crate) const MAX_MODES: usize = 6;
/// Most lift-deficiency poles a [`PackedModel`] holds.
pub(crate) const MAX_POLES: usize = 4;
/// Largest state `(2 + N) n_r` the GPU kernel handles (its function-scope arrays are this big).
pub const MAX_STATE: usize = 24;

/// Stability summary of one `(design, speed)` point, from the eigenvalues `s` of `A(U)`.
///
/// Real parts `Re s` are growth rates \[1/s\]: positive means an exponentially growing motion.
/// A class with no root at this point (e.g. no real root in SQU at low speed) reports
/// `max = −∞` (and frequency 0, damping `+∞`). When `converged` is false (QR sweep cap hit,
/// non-finite matrix or singular mass) every number is NaN.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScreenPoint {
    /// Largest `Re s` over the oscillatory roots \[1/s\]; `> 0` means flutter at this speed.
    pub max_oscillatory_real: f64,
    /// `|Im s|/2π` of that root \[Hz\].
    pub oscillatory_frequency_hz: f64,
    /// Smallest damping ratio `−Re s/|s|` over the oscillatory roots (dimensionless).
    pub min_damping_ratio: f64,
    /// Largest `Re s` over the real (non-oscillatory) roots \[1/s\]; its sign change with speed
    /// marks divergence (§F2). Lag-state roots (`≈ −2U B_j/c_r`) are real too.
    pub max_real_root: f64,
    /// Whether the eigenvalues were obtained (see above).
    pub converged: bool,
}

impl ScreenPoint {
    /// The reduction rule shared by the CPU and GPU screens (`reduce_roots` in the shader):
    /// eigenvalues `σ = (re, im)` in scaled units (`σ = s/ω_ref`) to a point in physical units.
    ///
    /// Roots with `|im| > OSCILLATORY_FRACTION` are oscillatory, the others real; each class
    /// reports the root with the largest real part (the first one found on ties, so a conjugate
    /// pair gives its positive frequency).
    pub fn from_scaled_eigenvalues(roots: impl IntoIterator<Item = (f64, f64)>, omega_ref_rad_s: f64) -> ScreenPoint {
        let mut p = ScreenPoint {
            max_oscillatory_real: f64::NEG_INFINITY,
            oscillatory_frequency_hz: 0.0,
            min_damping_ratio: f64::INFINITY,
            max_real_root: f64::NEG_INFINITY,
            converged: true,
        };
        for (re, im) in roots {
            if im.abs() > OSCILLATORY_FRACTION {
                if re * omega_ref_rad_s > p.max_oscillatory_real {
                    p.max_oscillatory_real = re * omega_ref_rad_s;
                    p.oscillatory_frequency_hz = im.abs() * omega_ref_rad_s / std::f64::consts::TAU;
                }
                p.min_damping_ratio = p.min_damping_ratio.min(-re / re.hypot(im));
            } else {
                p.max_real_root = p.max_real_root.max(re * omega_ref_rad_s);
            }
        }
        p
    }

    /// The point reported when no eigenvalues could be obtained (all numbers NaN).
    pub const fn unconverged() -> ScreenPoint {
        ScreenPoint {
            max_oscillatory_real: f64::NAN,
            oscillatory_frequency_hz: f64::NAN,
            min_damping_ratio: f64::NAN,
            max_real_root: f64::NAN,
            converged: false,
        }
    }

    /// The largest real part of any root \[1/s\] (NaN when not converged).
    pub fn max_real_part(&self) -> f64 {
        self.max_oscillatory_real.max(self.max_real_root)
    }
}

/// Why a modal model cannot be prepared for screening.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum PackError {
    /// `M_s − M_0` is singular (the same condition as `ModalModel::state_matrix → None`).
    #[error("total mass matrix M_s - M_0 is singular")]
    SingularMass,
    /// No positive finite structural frequency to scale time with.
    #[error("no positive structural frequency for the time scaling")]
    NoReferenceFrequency,
    /// The model's matrices or lift-deficiency data hold NaN or ∞.
    #[error("modal model has non-finite entries")]
    NonFinite,
    /// Too big for the GPU layout.
    #[error("model too large for the GPU screen: {n_modes} modes, {n_poles} lag poles (limits {MAX_MODES} modes, {MAX_POLES} poles, state {MAX_STATE})")]
    TooLarge {
        /// Retained modes `n_r`.
        n_modes: usize,
        /// Lag poles `N`.
        n_poles: usize,
    },
}

/// The scaled, speed-split state matrix of one model and flow (f64): see the module docs.
#[derive(Clone, Debug)]
pub struct ScaledModel {
    /// Reference frequency `ω_ref` \[rad/s\]: the largest retained structural frequency.
    pub omega_ref_rad_s: f64,
    /// Lag-state rate per unit speed `ℓ = 2/(c_r ω_ref)` \[s/m\] (unused for SQU).
    pub lag_rate_per_speed: f64,
    /// Lag pole positions `B_j` (empty for SQU).
    pub pole_positions: Vec<f64>,
    /// `P₀`: displacement block at `U = 0`.
    pub displacement_u0: DMatrix<f64>,
    /// `P₂`: displacement block per `U²`.
    pub displacement_u2: DMatrix<f64>,
    /// `V₀`: velocity block at `U = 0`.
    pub velocity_u0: DMatrix<f64>,
    /// `V₁`: velocity block per `U`.
    pub velocity_u1: DMatrix<f64>,
    /// `G_j`: lag-state coupling blocks per `U²`, one per pole.
    pub lag_coupling_u2: Vec<DMatrix<f64>>,
}

impl ScaledModel {
    /// Splits and scales the state matrix of `model` for `flow`.
    ///
    /// # Errors
    /// [`PackError::SingularMass`], [`PackError::NoReferenceFrequency`], [`PackError::NonFinite`].
    pub fn new(model: &ModalModel, flow: Flow) -> Result<Self, PackError> {
        let omega = reference_frequency(model);
        if !(omega > f64::MIN_POSITIVE && omega.is_finite()) {
            return Err(PackError::NoReferenceFrequency);
        }
        let minv = model.total_mass().try_inverse().ok_or(PackError::SingularMass)?;
        let (w1, w2) = (1.0 / omega, 1.0 / (omega * omega));
        let lag_per_speed = 2.0 / model.aero.reference_chord_m; // 2/c_r [1/m]
        let k2c = &model.aero.circulatory_stiffness;
        let c1c = &model.aero.circulatory_damping;
        let (displacement_u2, velocity_u1, poles, lag_coupling_u2) = match flow {
            Flow::Squ => (
                &minv * k2c * w2,
                &minv * (&model.aero.damping + &model.aero.circulatory_damping_squ) * w1,
                Vec::new(),
                Vec::new(),
            ),
            Flow::Unsteady => {
                let ld = &model.aero.lift_deficiency;
                let a0 = ld.steady_part();
                let sum_ab: f64 = ld.weights.iter().zip(&ld.poles).map(|(a, b)| a * b).sum();
                let couplings = ld
                    .weights
                    .iter()
                    .zip(&ld.poles)
                    .map(|(a, b)| &minv * (k2c - c1c * (lag_per_speed * b)) * (a * b * w2))
                    .collect();
                (
                    &minv * (k2c * a0 + c1c * (sum_ab * lag_per_speed)) * w2,
                    &minv * (&model.aero.damping + c1c * a0) * w1,
                    ld.poles.clone(),
                    couplings,
                )
            }
        };
        let scaled = ScaledModel {
            omega_ref_rad_s: omega,
            lag_rate_per_speed: lag_per_speed / omega,
            pole_positions: poles,
            displacement_u0: -(&minv * &model.structure.stiffness) * w2,
            displacement_u2,
            velocity_u0: -(&minv * &model.structure.damping) * w1,
            velocity_u1,
            lag_coupling_u2,
        };
        if !scaled.is_finite() {
            return Err(PackError::NonFinite);
        }
        Ok(scaled)
    }

    fn is_finite(&self) -> bool {
        let blocks = [&self.displacement_u0, &self.displacement_u2, &self.velocity_u0, &self.velocity_u1];
        self.lag_rate_per_speed.is_finite()
            && self.pole_positions.iter().all(|b| b.is_finite())
            && blocks.into_iter().chain(&self.lag_coupling_u2).all(|m| m.iter().all(|v| v.is_finite()))
    }

    /// Retained modes `n_r`.
    pub fn n_modes(&self) -> usize {
        self.displacement_u0.nrows()
    }

    /// State size `(2 + N) n_r`.
    pub fn state_size(&self) -> usize {
        (2 + self.pole_positions.len()) * self.n_modes()
    }

    /// Writes `Â(U)` row-major into `out` (length `state_size()²`), exactly as the shader does.
    ///
    /// # Panics
    /// When `out` has the wrong length.
    pub fn state_matrix_into(&self, speed_m_s: f64, out: &mut [f64]) {
        let n = self.n_modes();
        let size = self.state_size();
        assert_eq!(out.len(), size * size, "state buffer length");
        let (u, u2) = (speed_m_s, speed_m_s * speed_m_s);
        out.fill(0.0);
        // The blocks are column-major: entry (i, j) at j·n + i.
        let (p0, p2) = (self.displacement_u0.as_slice(), self.displacement_u2.as_slice());
        let (v0, v1) = (self.velocity_u0.as_slice(), self.velocity_u1.as_slice());
        for i in 0..n {
            out[i * size + n + i] = 1.0;
            let row = &mut out[(n + i) * size..][..size];
            for j in 0..n {
                let k = j * n + i;
                row[j] = p0[k] + u2 * p2[k];
                row[n + j] = v0[k] + u * v1[k];
            }
        }
        let lag = u * self.lag_rate_per_speed;
        for (p, (coupling, b)) in self.lag_coupling_u2.iter().zip(&self.pole_positions).enumerate() {
            let col = (2 + p) * n;
            let coupling = coupling.as_slice();
            for i in 0..n {
                let row = &mut out[(n + i) * size + col..][..n];
                for (j, entry) in row.iter_mut().enumerate() {
                    *entry = u2 * coupling[j * n + i];
                }
                out[(col + i) * size + i] = lag;
                out[(col + i) * size + col + i] = -lag * b;
            }
        }
    }

    /// `Â(U)` as a matrix (tests and diagnostics; allocates).
    pub fn state_matrix(&self, speed_m_s: f64) -> DMatrix<f64> {
        let size = self.state_size();
        let mut buf = vec![0.0; size * size];
        self.state_matrix_into(speed_m_s, &mut buf);
        DMatrix::from_row_slice(size, size, &buf)
    }

    /// Screens every speed \[m/s\] (f64 kernel; one allocation for the whole list).
    pub fn screen(&self, speeds_m_s: &[f64]) -> Vec<ScreenPoint> {
        let mut points = Vec::with_capacity(speeds_m_s.len());
        self.screen_until(speeds_m_s, &mut points, |_| false);
        points
    }

    /// Screens `speeds_m_s` in order, appending to `points`, and stops after the first point
    /// for which `stop` holds; returns how many speeds were screened. The solves run two at a
    /// time after the first ([`eig::eigenvalues_in_order`]; the same bits as one at a time).
    pub fn screen_until(&self, speeds_m_s: &[f64], points: &mut Vec<ScreenPoint>, mut stop: impl FnMut(&ScreenPoint) -> bool) -> usize {
        let start = points.len();
        eig::eigenvalues_in_order(self.state_size(), speeds_m_s.len(), |i, a| self.state_matrix_into(speeds_m_s[i], a), |solved| {
            let point = match solved {
                Ok((re, im)) => ScreenPoint::from_scaled_eigenvalues(re.iter().copied().zip(im.iter().copied()), self.omega_ref_rad_s),
                Err(_) => ScreenPoint::unconverged(),
            };
            points.push(point);
            !stop(&point)
        });
        points.len() - start
    }
}

/// Screens one model at every speed \[m/s\] on the CPU (f64; same algorithm and reduction as the
/// GPU kernel). Result `i` belongs to `speeds_m_s[i]`. A model that cannot be scaled
/// ([`PackError`]: singular mass, no frequency, non-finite data) gives
/// [`ScreenPoint::unconverged`] everywhere; use [`ScaledModel::new`] to see why.
pub fn screen_cpu(model: &ModalModel, flow: Flow, speeds_m_s: &[f64]) -> Vec<ScreenPoint> {
    match ScaledModel::new(model, flow) {
        Ok(scaled) => scaled.screen(speeds_m_s),
        Err(_) => vec![ScreenPoint::unconverged(); speeds_m_s.len()],
    }
}

/// One `n_r × n_r` block, row-major, padded to [`MAX_MODES`].
pub(crate) type PackedBlock = [[f32; MAX_MODES]; MAX_MODES];

/// The GPU copy of a [`ScaledModel`]: `#[repr(C)]`, only 4-byte scalars and arrays, so its
/// layout equals the WGSL `PackedModel` struct in `shaders/screen.wgsl` (no padding; 1184 bytes).
/// The flow is baked in: SQU packs `n_poles = 0`.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PackedModel {
    /// Retained modes `n_r`.
    pub n_modes: u32,
    /// Lag poles `N` (0 for SQU).
    pub n_poles: u32,
    /// `ω_ref` \[rad/s\].
    pub omega_ref_rad_s: f32,
    /// `ℓ = 2/(c_r ω_ref)` \[s/m\].
    pub lag_rate_per_speed: f32,
    /// `B_j`, zero-padded.
    pub pole_positions: [f32; MAX_POLES],
    /// `P₀`.
    pub displacement_u0: PackedBlock,
    /// `P₂` \[per U²\].
    pub displacement_u2: PackedBlock,
    /// `V₀`.
    pub velocity_u0: PackedBlock,
    /// `V₁` \[per U\].
    pub velocity_u1: PackedBlock,
    /// `G_j` \[per U²\], zero-padded.
    pub lag_coupling_u2: [PackedBlock; MAX_POLES],
}

impl PackedModel {
    /// Scales (f64) and packs (f32) a model for one flow.
    ///
    /// # Errors
    /// As [`ScaledModel::new`], plus [`PackError::TooLarge`].
    pub fn new(model: &ModalModel, flow: Flow) -> Result<Self, PackError> {
        Self::from_scaled(&ScaledModel::new(model, flow)?)
    }

    /// Packs an already scaled model.
    ///
    /// # Errors
    /// [`PackError::TooLarge`] beyond `MAX_MODES`, `MAX_POLES` or [`MAX_STATE`].
    pub fn from_scaled(scaled: &ScaledModel) -> Result<Self, PackError> {
        let (n_modes, n_poles) = (scaled.n_modes(), scaled.pole_positions.len());
        if n_modes > MAX_MODES || n_poles > MAX_POLES || scaled.state_size() > MAX_STATE {
            return Err(PackError::TooLarge { n_modes, n_poles });
        }
        let block = |m: &DMatrix<f64>| {
            let mut b = [[0.0f32; MAX_MODES]; MAX_MODES];
            for i in 0..n_modes {
                for j in 0..n_modes {
                    b[i][j] = m[(i, j)] as f32;
                }
            }
            b
        };
        let mut packed = PackedModel {
            n_modes: n_modes as u32,
            n_poles: n_poles as u32,
            omega_ref_rad_s: scaled.omega_ref_rad_s as f32,
            lag_rate_per_speed: scaled.lag_rate_per_speed as f32,
            pole_positions: [0.0; MAX_POLES],
            displacement_u0: block(&scaled.displacement_u0),
            displacement_u2: block(&scaled.displacement_u2),
            velocity_u0: block(&scaled.velocity_u0),
            velocity_u1: block(&scaled.velocity_u1),
            lag_coupling_u2: [[[0.0; MAX_MODES]; MAX_MODES]; MAX_POLES],
        };
        for (p, (b, g)) in scaled.pole_positions.iter().zip(&scaled.lag_coupling_u2).enumerate() {
            packed.pole_positions[p] = *b as f32;
            packed.lag_coupling_u2[p] = block(g);
        }
        Ok(packed)
    }

    /// State size `(2 + N) n_r`.
    pub fn state_size(&self) -> usize {
        (2 + self.n_poles as usize) * self.n_modes as usize
    }
}
