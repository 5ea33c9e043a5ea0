//! Modes of a nearby bar chain (a perturbed design, theory.md §G2) by subspace iteration started
//! from known modes, in the spring-deformation coordinates `u = S^{1/2} D χ` of §S4, where
//! `K = I` and `H = G⁻ᵀ M G⁻¹ = BᵀB` applies in O(n) by prefix sums (the lever arms of the
//! dense reference, never formed). Converged to a relative residual of 1e-11: smooth in the
//! design to rounding, where the banded solver's shapes carry ≈1e-8 noise.

use super::{BarChain, ModeError};
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// Iteration cap (a start 1e-3 away converges in a few tens).
const MAX_ITERATIONS: usize = 2_000;
/// Accepted relative residual `‖H u − θ u‖ / θ` of each retained mode.
const RESIDUAL_TOL: f64 = 1e-11;
/// Guard vectors beyond the retained modes (they set the convergence rate).
const GUARDS: usize = 2;

/// `H u = Bᵀ(B u)`: each inertial coordinate (a lumped translation or rotation weighted by
/// √mass, §S3) of the deformation `u`, then its virtual work on every spring (§S4).
fn apply_h(chain: &BarChain, u: &[f64], out: &mut [f64]) {
    let n = chain.len();
    let segs = &chain.segments;
    let (mut phi, mut psi, mut theta) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut sp, mut sq, mut st, mut inboard) = (0.0, 0.0, 0.0, vec![0.0; n]);
    for k in 0..n {
        inboard[k] = if k == 0 { 0.0 } else { inboard[k - 1] + segs[k - 1].length };
        let a = u[k] / segs[k].bending_spring.sqrt();
        sp += a;
        sq += inboard[k] * a;
        st += u[n + k] / segs[k].torsion_spring.sqrt();
        (phi[k], psi[k], theta[k]) = (sp, sq, st);
    }
    // Per joint: Σ w·t, Σ w·t·y and the torsional virtual work of its coordinates.
    let (mut c0, mut c1, mut ct) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut add = |j: usize, weight: f64, y: f64, x: f64, rot_weight: f64| {
        let t = weight * (y * phi[j] - psi[j] - x * theta[j]);
        let r = rot_weight * theta[j];
        c0[j] += weight * t;
        c1[j] += weight * t * y;
        ct[j] += -weight * t * x + rot_weight * r;
    };
    for (i, s) in segs.iter().enumerate() {
        add(i, (s.mass * s.length).sqrt(), s.y_mid, s.x_cg, (s.inertia * s.length).sqrt());
    }
    for p in &chain.bodies {
        add(p.joint, p.mass.sqrt(), inboard[p.joint] + segs[p.joint].length, p.x, p.inertia.sqrt());
    }
    let (mut s0, mut s1, mut sth) = (0.0, 0.0, 0.0);
    for k in (0..n).rev() {
        s0 += c0[k];
        s1 += c1[k];
        sth += ct[k];
        out[k] = (s1 - inboard[k] * s0) / segs[k].bending_spring.sqrt();
        out[n + k] = sth / segs[k].torsion_spring.sqrt();
    }
}

/// Lowest `start.ncols()` modes of `chain` from the shapes `start` of a nearby chain:
/// `(ω² ascending, mass-normalised χ = (φ, θ))`, as [`super::dense`] would give them.
pub(crate) fn lowest_modes_near(chain: &BarChain, start: &DMatrix<f64>) -> Result<(Vec<f64>, DMatrix<f64>), ModeError> {
    let n = chain.len();
    let count = start.ncols();
    let block = (count + GUARDS).min(2 * n);
    let segs = &chain.segments;
    let mut u = DMatrix::from_fn(2 * n, block, |r, c| {
        if c >= count {
            return (0.37 * ((r + 1) * (c + 1)) as f64).sin();
        }
        let (k, base, spring) = if r < n { (r, 0, segs[r].bending_spring) } else { (r - n, n, segs[r - n].torsion_spring) };
        let inboard = if k == 0 { 0.0 } else { start[(base + k - 1, c)] };
        spring.sqrt() * (start[(base + k, c)] - inboard)
    });
    let mut w = DMatrix::zeros(2 * n, block);
    for _ in 0..MAX_ITERATIONS {
        u = u.qr().q();
        for c in 0..block {
            apply_h(chain, u.column(c).as_slice(), w.column_mut(c).as_mut_slice());
        }
        let g = u.tr_mul(&w);
        let eig = SymmetricEigen::try_new((&g + g.transpose()) * 0.5, f64::EPSILON, 10_000)
            .ok_or(ModeError::NotConverged { solver: "Rayleigh–Ritz", iterations: 10_000 })?;
        let mut order: Vec<usize> = (0..block).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
        let y = DMatrix::from_fn(block, block, |r, c| eig.eigenvectors[(r, order[c])]);
        let theta: Vec<f64> = order.iter().map(|&i| eig.eigenvalues[i]).collect();
        let (ritz, images) = (&u * &y, &w * &y);
        let converged = (0..count).all(|c| {
            let residual: DVector<f64> = images.column(c) - ritz.column(c) * theta[c];
            residual.norm() <= RESIDUAL_TOL * theta[c]
        });
        if converged {
            return shapes_of(chain, &ritz, &theta[..count]);
        }
        u = images;
    }
    Err(ModeError::NotConverged { solver: "subspace iteration from nearby modes", iterations: MAX_ITERATIONS })
}

/// `χ = G⁻¹ u / √θ` (so `χᵀMχ = 1`) and `ω² = 1/θ` for the first `theta.len()` columns.
fn shapes_of(chain: &BarChain, u: &DMatrix<f64>, theta: &[f64]) -> Result<(Vec<f64>, DMatrix<f64>), ModeError> {
    let n = chain.len();
    let mut shapes = DMatrix::zeros(2 * n, theta.len());
    for (c, &t) in theta.iter().enumerate() {
        if t.is_nan() || t <= 0.0 {
            return Err(ModeError::Singular);
        }
        let (mut phi, mut th) = (0.0, 0.0);
        for k in 0..n {
            phi += u[(k, c)] / chain.segments[k].bending_spring.sqrt();
            th += u[(n + k, c)] / chain.segments[k].torsion_spring.sqrt();
            shapes[(k, c)] = phi / t.sqrt();
            shapes[(n + k, c)] = th / t.sqrt();
        }
    }
    Ok((theta.iter().map(|t| 1.0 / t).collect(), shapes))
}
