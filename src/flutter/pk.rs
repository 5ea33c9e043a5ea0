//! The "p-k" branch solver (§F3): per mode a secant iteration on `Im s(ω) = ω` with the aero
//! frozen at the iterate's frequency, each frozen root from [`super::pk_root`].

use super::eigen::{complexify, C64};
use super::pk_root::{full_root, isolated_root, SHIFT_INVERT_FROM};
use super::track::{BranchSolver, Root};
use super::{FlutterError, ModalModel};
use nalgebra::DMatrix;
use std::cell::RefCell;

/// The p-k method (§F3): aero matrices for harmonic motion at `k = ω c_r / 2U`, and per mode a
/// secant iteration on `Im s(ω) = ω`, warm-started from the branch's earlier results
/// ([`PkStart`]).
pub struct PkSolver<'a> {
    /// The model.
    pub model: &'a ModalModel,
    /// `M_s⁻¹` times `K_s`, `M_0`, `C_1`, `C_1^c`, `K_2^c` and `C_s`, as complex matrices
    /// (`None` for a singular `M_s`).
    matrices: Option<[DMatrix<C64>; 6]>,
    /// The latest results, newest last (at most [`PK_MEMORY_PER_MODE`] per mode).
    memory: RefCell<Vec<PkStart>>,
    /// Every root at every frequency, never the shift-invert route.
    full_only: bool,
}

/// What a converged p-k point leaves for the next speed of its branch: a seed equal to `s` is
/// recognised, its frequency extrapolated in speed through it and the branch's points before it
/// (`before`: the seed's seed and the one before that, where those were p-k results too;
/// quadratic through three points, linear through two), and the secant's first step taken with
/// the slope `dIm s/dω` measured at it (a pure fixed-point step, slope 0, without it). Only the
/// start changes: the iteration still stops at [`PK_TOLERANCE`] with the root found at that
/// `ω`, matched to its seed as before.
#[derive(Clone, Copy, Debug)]
struct PkStart {
    speed_m_s: f64,
    s: C64,
    before: [Option<(f64, f64)>; 2],
    slope: f64,
}

impl PkStart {
    /// The frequency extrapolated to `speed_m_s` (Newton's divided differences).
    fn predict(&self, speed_m_s: f64) -> f64 {
        let (u0, w0) = (self.speed_m_s, self.s.im);
        let Some((u1, w1)) = self.before[0] else { return w0 };
        let d01 = (w0 - w1) / (u0 - u1);
        let linear = w0 + d01 * (speed_m_s - u0);
        let Some((u2, w2)) = self.before[1] else { return linear };
        let d012 = (d01 - (w1 - w2) / (u1 - u2)) / (u0 - u2);
        linear + d012 * (speed_m_s - u0) * (speed_m_s - u1)
    }
}

/// Results kept per retained mode (a few continuation steps of every branch).
const PK_MEMORY_PER_MODE: usize = 8;
/// Secant iterations per p-k point.
const MAX_PK_ITERATIONS: usize = 60;
/// Convergence of the p-k frequency `ω`: the residual `|Im s(ω) − ω|` and the secant's estimate
/// of the error of `ω` both below `1e-9 ω` (the residual alone after [`PK_POLISH`] more steps).
const PK_TOLERANCE: f64 = 1e-9;
/// Secant steps allowed, once the residual is within [`PK_TOLERANCE`], for the error estimate
/// to follow it.
const PK_POLISH: usize = 2;

impl<'a> PkSolver<'a> {
    /// A p-k solver for one model (its matrices made complex once).
    pub fn new(model: &'a ModalModel) -> Self {
        let matrices = model.structure.mass.clone().try_inverse().map(|minv| {
            let m = model;
            [&m.structure.stiffness, &m.aero.mass, &m.aero.damping, &m.aero.circulatory_damping, &m.aero.circulatory_stiffness, &m.structure.damping]
                .map(|x| complexify(&(&minv * x)))
        });
        PkSolver { model, matrices, memory: RefCell::new(Vec::new()), full_only: false }
    }

    #[cfg(test)]
    /// A p-k solver that solves for every root at every frequency (the reference the
    /// shift-invert route is checked against).
    pub(crate) fn with_full_solves(model: &'a ModalModel) -> Self {
        PkSolver { full_only: true, ..Self::new(model) }
    }

    /// `M_s⁻¹ (K_s − Q(iω))` at speed `U` for harmonic aero at frequency `ω`, with
    /// `Q = −ω² M_0 + iω U (C_1 + C(ik) C_1^c) + U² C(ik) K_2^c` (§F3).
    fn harmonic_stiffness(&self, speed_m_s: f64, omega: f64) -> Option<DMatrix<C64>> {
        let [ks, m0, c1, c1c, k2c, _] = self.matrices.as_ref()?;
        let u = speed_m_s;
        let k = omega * self.model.aero.reference_chord_m / (2.0 * u);
        let c = self.model.aero.lift_deficiency.at_reduced_frequency(k);
        let iw = C64::new(0.0, omega);
        let (w2, c1_gain, c1c_gain, k2c_gain) = (C64::new(omega * omega, 0.0), iw * u, iw * u * c, c * u * u);
        Some(DMatrix::from_fn(ks.nrows(), ks.ncols(), |i, j| {
            ks[(i, j)] + m0[(i, j)] * w2 - c1[(i, j)] * c1_gain - c1c[(i, j)] * c1c_gain - k2c[(i, j)] * k2c_gain
        }))
    }

    /// The root of `[M_s s² + C_s s + K_s − Q(iω)] q = 0` (with `Im s > 0`) that continues
    /// `seed` for aero frozen at `ω` ([`super::pk_root`]). Without structural damping this is
    /// `s² = −μ` for the eigenvalues `μ` of the `n_r × n_r` matrix `M_s⁻¹(K_s − Q)`; with
    /// damping, the `2n_r` companion form. The one root by shift-invert iteration where that
    /// proves it the pick, every root otherwise (always below [`SHIFT_INVERT_FROM`], and with
    /// `with_full_solves`).
    fn root_at(&self, speed_m_s: f64, omega: f64, seed: &Root) -> Result<Option<(Root, bool)>, FlutterError> {
        let (a, undamped) = self.frozen(speed_m_s, omega)?;
        let n = self.model.n_modes();
        let fast = if self.full_only || a.nrows() < SHIFT_INVERT_FROM { None } else { isolated_root(&a, undamped, n, seed) };
        match fast {
            Some(root) => Ok(Some((root, false))),
            None => full_root(&a, undamped, n, seed),
        }
    }

    /// The eigenproblem of [`Self::root_at`] at `speed_m_s` and `ω`, and whether it is the
    /// undamped `n_r × n_r` form.
    pub(super) fn frozen(&self, speed_m_s: f64, omega: f64) -> Result<(DMatrix<C64>, bool), FlutterError> {
        let kq = self.harmonic_stiffness(speed_m_s, omega).ok_or(FlutterError::SingularMass)?;
        let n = self.model.n_modes();
        if self.model.structure.damping.iter().all(|&c| c == 0.0) {
            return Ok((kq, true));
        }
        let damping = &self.matrices.as_ref().ok_or(FlutterError::SingularMass)?[5];
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n)).copy_from(&(-&kq));
        a.view_mut((n, n), (n, n)).copy_from(&(-damping));
        Ok((a, false))
    }
}

impl PkSolver<'_> {
    /// The start of the secant for `seed` at `speed_m_s`: the first frequency, the slope
    /// `dIm s/dω` for the first step, and the points of the branch before (see [`PkStart`]).
    fn start(&self, speed_m_s: f64, seed: &Root) -> (f64, f64, [Option<(f64, f64)>; 2]) {
        let memory = self.memory.borrow();
        let Some(known) = memory.iter().rev().find(|m| m.s == seed.s) else { return (seed.s.im, 0.0, [None, None]) };
        let predicted = known.predict(speed_m_s);
        let first = if predicted.is_finite() && predicted > 0.0 { predicted } else { known.s.im };
        (first, known.slope, [Some((known.speed_m_s, known.s.im)), known.before[0]])
    }

    fn remember(&self, start: PkStart) {
        let mut memory = self.memory.borrow_mut();
        if memory.len() == PK_MEMORY_PER_MODE * self.model.n_modes().max(1) {
            memory.remove(0);
        }
        memory.push(start);
    }
}

impl BranchSolver for PkSolver<'_> {
    type Error = FlutterError;

    fn follow(&self, speed_m_s: f64, seed: &Root) -> Result<Option<(Root, bool)>, FlutterError> {
        let lost_below = 1e-4 * self.model.structure.frequencies_rad_s.first().copied().unwrap_or(1.0);
        let (start, slope, before) = self.start(speed_m_s, seed);
        let mut w0 = start.max(lost_below);
        let Some((r0, mut ambiguous)) = self.root_at(speed_m_s, w0, seed)? else { return Ok(None) };
        let mut g0 = r0.s.im - w0;
        let converged = |best: Root, ambiguous: bool, slope: f64| {
            self.remember(PkStart { speed_m_s, s: best.s, before, slope });
            Ok(Some((best, ambiguous)))
        };
        if g0.abs() <= PK_TOLERANCE * w0 && (g0 / (1.0 - slope)).abs() <= PK_TOLERANCE * w0 {
            return converged(r0, ambiguous, slope);
        }
        // The root of g(ω) = Im s(ω) − ω from the first point, with g' ≈ slope − 1.
        let first = w0 + g0 / (1.0 - slope);
        let mut w1 = if first.is_finite() && first > 0.0 { first } else { r0.s.im };
        let (mut best, mut polished) = (r0, 0);
        for _ in 0..MAX_PK_ITERATIONS {
            if w1 < lost_below {
                return Ok(None); // §F3: frequency driven to zero, the mode is lost
            }
            let Some((r1, amb)) = self.root_at(speed_m_s, w1, &best)? else { return Ok(None) };
            ambiguous |= amb;
            let g1 = r1.s.im - w1;
            best = r1;
            // The secant step `g₁/g'` is the error of `ω₁` to first order: both it and the
            // residual `g₁` must be within the tolerance, except that after [`PK_POLISH`] more
            // steps the residual alone decides (where rounding noise in `g` keeps the step
            // large: an ill-conditioned fixed point, `dIm s/dω → 1` as a frequency is driven to
            // zero).
            let next = if g1 != g0 { w1 - g1 * (w1 - w0) / (g1 - g0) } else { w1 + g1 };
            let residual_ok = g1.abs() <= PK_TOLERANCE * w1;
            if residual_ok && ((next - w1).abs() <= PK_TOLERANCE * w1 || polished == PK_POLISH) {
                let secant = (g1 - g0) / (w1 - w0);
                return converged(best, ambiguous, if secant.is_finite() { 1.0 + secant } else { slope });
            }
            polished += usize::from(residual_ok);
            (w0, g0) = (w1, g1);
            w1 = if next.is_finite() && next > 0.0 { next } else { 0.5 * w0 };
        }
        Err(FlutterError::NotConverged { what: "p-k secant iteration", iterations: MAX_PK_ITERATIONS })
    }
}
