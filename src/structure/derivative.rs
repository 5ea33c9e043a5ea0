//! Derivatives of the natural modes with respect to a design parameter (theory.md §G5): Nelson's
//! method on the bar chain's pencil in the interleaved joint variables of §S4, where `K − ω_r² M`
//! is banded. One O(n) LU factor per mode for a design, one O(n) solve per mode and parameter:
//! no perturbed eigen-solve.

use super::band_lu::{band_entry, BandLu};
use super::banded::{assemble, dot, from_joint, joint_transpose, to_joint};
use super::{BarChain, ModeError, Modes};
use nalgebra::DMatrix;

/// The spring stiffnesses' derivatives `dS` (bending, then torsion), differenced from the
/// chains at `p ± h` (no cancellation of large entries).
fn spring_derivatives(plus: &BarChain, minus: &BarChain, h: f64) -> Vec<f64> {
    let pairs = || plus.segments.iter().zip(&minus.segments);
    let bending = pairs().map(|(a, b)| (a.bending_spring - b.bending_spring) / (2.0 * h));
    bending.chain(pairs().map(|(a, b)| (a.torsion_spring - b.torsion_spring) / (2.0 * h))).collect()
}

/// `dK χ` and `χᵀ dK χ` in bar-angle coordinates, where `K = D₁ᵀ S D₁` with `D₁` the unit joint
/// differences (§S2), so `dK = D₁ᵀ dS D₁` for any parameter: only the spring stiffnesses move,
/// by `d_spring` ([`spring_derivatives`]).
fn stiffness_derivative_times(d_spring: &[f64], shape: &[f64]) -> (Vec<f64>, f64) {
    let n = d_spring.len() / 2;
    let mut out = vec![0.0; 2 * n];
    let mut form = 0.0;
    for offset in [0, n] {
        for (i, dk) in d_spring[offset..offset + n].iter().enumerate() {
            let strain = shape[offset + i] - if i > 0 { shape[offset + i - 1] } else { 0.0 };
            form += dk * strain * strain;
            out[offset + i] += dk * strain;
            if i > 0 {
                out[offset + i - 1] -= dk * strain;
            }
        }
    }
    (out, form)
}

/// First-order change of a design's modes per unit parameter (§G5).
#[derive(Clone, Debug)]
pub struct ModeDerivative {
    /// `d(ω²)/dp` [rad²/s² per unit], one per mode.
    pub omega_sq: Vec<f64>,
    /// `dχ/dp` (columns, rows as [`Modes::shapes`]), for the normalisation `χᵀMχ = 1`.
    pub shapes: DMatrix<f64>,
    /// `S = Rᵀ M dR`: the part of the shapes' change inside the retained span (theory.md §G6).
    pub in_span: DMatrix<f64>,
}

/// One mode prepared for Nelson's method: `ω²`, its shape, `Mχ` (bar-angle coordinates), the
/// pinned joint variable and the LU factors of `K_w − ω² M_w` with that row and column replaced
/// by unit ones.
struct Prepared {
    omega_sq: f64,
    shape: Vec<f64>,
    mass_shape: Vec<f64>,
    pinned: usize,
    factors: BandLu,
}

/// Nelson's factors of one design's retained modes (§G5), shared by every parameter.
pub struct ModeSensitivity {
    chain: BarChain,
    modes: Vec<Prepared>,
}

impl Modes {
    /// Prepare the derivatives of these modes of `chain` (§G5): per mode, the band LU of
    /// `K_w − ω² M_w` in joint variables (partial pivoting: the matrix is indefinite) with
    /// Nelson's pinned joint variable, the one of largest `|x_k| √M_kk`.
    pub fn sensitivity(&self, chain: &BarChain) -> Result<ModeSensitivity, ModeError> {
        let n = chain.len();
        let (k, m) = assemble(chain);
        let modes = (0..self.omega.len())
            .map(|c| {
                let shape = self.shapes.column(c).as_slice().to_vec();
                let joint = to_joint(chain, &shape);
                let omega_sq = self.omega[c] * self.omega[c];
                let weight = |i: usize| joint[i].abs() * band_entry(&m, i, i).sqrt();
                let pinned = (0..2 * n).max_by(|&a, &b| weight(a).total_cmp(&weight(b))).unwrap_or(0);
                // `factor` asks only for entries inside the band.
                let entry = |i: usize, j: usize| match (i == pinned, j == pinned) {
                    (true, true) => 1.0,
                    (false, false) => {
                        let (hi, lo) = (i.max(j), i.min(j));
                        k.band[hi][hi - lo] - omega_sq * m.band[hi][hi - lo]
                    }
                    _ => 0.0,
                };
                let factors = BandLu::factor(2 * n, entry)?;
                let mass_shape = chain.mass_times(&shape);
                Ok(Prepared { omega_sq, shape, mass_shape, pinned, factors })
            })
            .collect::<Result<Vec<_>, ModeError>>()?;
        Ok(ModeSensitivity { chain: chain.clone(), modes })
    }

    /// These modes moved by `t` along `d` (first order): `ω² + t dω²`, `χ + t dχ`, labels kept.
    pub fn stepped(&self, d: &ModeDerivative, t: f64) -> Modes {
        let omega = self.omega.iter().zip(&d.omega_sq).map(|(w, dw)| (w * w + t * dw).max(0.0).sqrt()).collect();
        let mut info = self.info.clone();
        for (i, o) in info.iter_mut().zip(&omega) {
            i.frequency_hz = o / std::f64::consts::TAU;
        }
        Modes { omega, shapes: &self.shapes + &d.shapes * t, info }
    }
}

impl ModeSensitivity {
    /// `d(ω²)/dp` and `dχ/dp` of every mode, for a parameter whose chains at `p ± h` are `plus`
    /// and `minus` (§G5). In bar-angle coordinates `χ = (φ, θ)`, which do not depend on the
    /// design: `dK χ` from the spring derivatives, `dM χ` from the mass operators at `p ± h`
    /// (both exact for the section data, which enter linearly, and for `x_CG`, quadratically);
    /// `dω² = χᵀ(dK − ω² dM)χ`; `(K − ω²M) dχ = −(dK − ω² dM − dω² M) χ =: f`, solved as
    /// `Tᵀ(K − ω²M)T y = Tᵀf`, `dχ = v + cχ` with `v = T y` (`T`: joint variables to bar
    /// angles of the base chain; `y` pinned to 0 at one joint variable) and
    /// `c = −χᵀMv − ½ χᵀdMχ`.
    pub fn derivative(&self, plus: &BarChain, minus: &BarChain, h: f64) -> ModeDerivative {
        let n = self.chain.len();
        let mut shapes = DMatrix::zeros(2 * n, self.modes.len());
        let mut omega_sq = Vec::with_capacity(self.modes.len());
        // Only the data that move are differenced (the others' differences are exactly zero).
        let pairs = || plus.segments.iter().zip(&minus.segments);
        let mass_moves = plus.bodies != minus.bodies || pairs().any(|(a, b)| (a.length, a.mass, a.inertia, a.x_cg) != (b.length, b.mass, b.inertia, b.x_cg));
        let springs_move = pairs().any(|(a, b)| (a.bending_spring, a.torsion_spring) != (b.bending_spring, b.torsion_spring));
        let d_spring = springs_move.then(|| spring_derivatives(plus, minus, h));
        for (c, mode) in self.modes.iter().enumerate() {
            let x = &mode.shape;
            let dmx: Vec<f64> = match mass_moves {
                true => plus.mass_times(x).iter().zip(&minus.mass_times(x)).map(|(a, b)| (a - b) / (2.0 * h)).collect(),
                false => vec![0.0; 2 * n],
            };
            let (dkx, xdkx) = match &d_spring {
                Some(d) => stiffness_derivative_times(d, x),
                None => (vec![0.0; 2 * n], 0.0),
            };
            let xdmx = dot(x, &dmx);
            let d_omega_sq = xdkx - mode.omega_sq * xdmx;
            let f: Vec<f64> = dkx.iter().zip(&dmx).zip(&mode.mass_shape).map(|((k, m), ms)| -(k - mode.omega_sq * m - d_omega_sq * ms)).collect();
            let mut y = joint_transpose(&self.chain, &f);
            y[mode.pinned] = 0.0;
            mode.factors.solve(&mut y);
            let v = from_joint(&self.chain, &y);
            let scale = -dot(&mode.mass_shape, &v) - 0.5 * xdmx;
            for (i, (vi, xi)) in v.iter().zip(x).enumerate() {
                shapes[(i, c)] = vi + scale * xi;
            }
            omega_sq.push(d_omega_sq);
        }
        let in_span = DMatrix::from_fn(self.modes.len(), self.modes.len(), |r, c| dot(&self.modes[r].mass_shape, shapes.column(c).as_slice()));
        ModeDerivative { omega_sq, shapes, in_span }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::structure::banded::Band;
    use crate::structure::{JointBody, Segment};

    /// A non-uniform chain with an offset joint body, moved by `p` in one of its data.
    fn chain(field: usize, p: f64) -> BarChain {
        let n = 12;
        let on = |f: usize| if field == f { p } else { 0.0 };
        let segments = (0..n)
            .map(|i| {
                let t = i as f64 / n as f64;
                let s = [1.0 + on(0), 1.0 + on(1), 1.0 + on(2), 1.0 + on(3)];
                Segment {
                    length: 0.25,
                    y_mid: 0.25 * (i as f64 + 0.5),
                    mass: s[2] * (3.0 - t),
                    inertia: s[3] * (0.2 + 0.1 * t),
                    x_cg: 0.05 + 0.02 * t + on(4),
                    x_ea_fraction: 0.4,
                    bending_spring: s[0] * 4e3 * (2.0 - t),
                    torsion_spring: s[1] * 9e2 * (1.5 - t * t),
                }
            })
            .collect();
        let body = JointBody { joint: 7, mass: 0.7 * (1.0 + on(5)), inertia: 0.05, x: 0.1 + on(6) };
        BarChain { segments, bodies: vec![body] }
    }

    fn rough(size: usize) -> Vec<f64> {
        (0..size).map(|i| ((i * 7 + 3) as f64 * 0.61).sin()).collect()
    }

    fn times(a: &Band, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; x.len()];
        a.mul(x, &mut y);
        y
    }

    fn max_abs(v: &[f64]) -> f64 {
        v.iter().fold(0.0, |a, x| a.max(x.abs()))
    }

    #[test]
    fn mass_operator_equals_the_assembled_joint_variable_mass() {
        // Tᵀ M T y (bar-angle operator) against the banded joint-variable assembly M_w y.
        let c = chain(0, 0.0);
        let y = rough(2 * c.len());
        let got = joint_transpose(&c, &c.mass_times(&from_joint(&c, &y)));
        let want = times(&assemble(&c).1, &y);
        let err = got.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / max_abs(&want);
        assert!(err < 1e-13, "mass operator vs assembly: {err:e}");
    }

    #[test]
    fn pencil_derivatives_equal_differences_of_the_assembled_matrices() {
        // dK (spring derivatives) and dM (mass operator at p ± h) against central differences of
        // the banded K_w, M_w at a 100× larger step (exact: K, M are linear in the springs,
        // masses and inertias, quadratic in the offsets), on a rough vector (no cancellation).
        let (h, wide) = (1e-4, 1e-2);
        for field in 0..7 {
            let (plus, minus) = (chain(field, h), chain(field, -h));
            let y = rough(2 * plus.len());
            let x = from_joint(&chain(field, 0.0), &y);
            let dk = joint_transpose(&plus, &stiffness_derivative_times(&spring_derivatives(&plus, &minus, h), &x).0);
            let dm: Vec<f64> = plus.mass_times(&x).iter().zip(minus.mass_times(&x)).map(|(a, b)| (a - b) / (2.0 * h)).collect();
            let dm = joint_transpose(&plus, &dm);
            let ((kp, mp), (km, mm)) = (assemble(&chain(field, wide)), assemble(&chain(field, -wide)));
            for (got, a, b, what) in [(&dk, &kp, &km, "dK"), (&dm, &mp, &mm, "dM")] {
                let want: Vec<f64> = times(a, &y).iter().zip(times(b, &y)).map(|(p, m)| (p - m) / (2.0 * wide)).collect();
                let scale = max_abs(&want).max(1e-12 * max_abs(&times(a, &y)));
                let err = got.iter().zip(&want).map(|(g, w)| (g - w).abs()).fold(0.0, f64::max) / scale;
                assert!(err < 1e-9, "field {field} {what}: {err:e}");
            }
        }
    }
}
