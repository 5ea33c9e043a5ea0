//! The well-conditioned dense reference solver of §S4: spring-deformation coordinates
//! `u = S^{1/2} D χ`, in which `K = I` and the modes solve the standard symmetric problem
//! `H u = u / ω²` with `H = G⁻ᵀ M G⁻¹`. O(n³), exact to machine precision.

use super::{BarChain, ModeError};
use nalgebra::{DMatrix, SymmetricEigen};

/// Iteration cap of the symmetric QR of `H`.
const MAX_SWEEPS: usize = 10_000;

/// `H = BᵀB`, where each row of `B` is one inertial coordinate (a lumped translation or
/// rotation, weighted by √mass) expressed in deformation coordinates: a unit rotation of the
/// spring at the inboard joint of segment `k` moves a point outboard of it by its lever arm
/// (§S3), so `G⁻¹` never has to be formed.
fn inertia_in_deformation_coordinates(chain: &BarChain) -> DMatrix<f64> {
    let n = chain.len();
    let segs = &chain.segments;
    let mut inboard = vec![0.0; n];
    for k in 1..n {
        inboard[k] = inboard[k - 1] + segs[k - 1].length;
    }
    let rows = 2 * n + 2 * chain.bodies.len();
    let mut b = DMatrix::zeros(rows, 2 * n);
    let mut put_point = |row: usize, weight: f64, up_to: usize, y: f64, x: f64| {
        for k in 0..=up_to {
            b[(row, k)] = weight * (y - inboard[k]) / segs[k].bending_spring.sqrt();
            b[(row, n + k)] = -weight * x / segs[k].torsion_spring.sqrt();
        }
    };
    for (i, s) in segs.iter().enumerate() {
        put_point(2 * i, (s.mass * s.length).sqrt(), i, s.y_mid, s.x_cg);
    }
    for (j, p) in chain.bodies.iter().enumerate() {
        let tip = inboard[p.joint] + segs[p.joint].length;
        put_point(2 * n + 2 * j, p.mass.sqrt(), p.joint, tip, p.x);
    }
    let mut put_rotation = |row: usize, weight: f64, up_to: usize| {
        for k in 0..=up_to {
            b[(row, n + k)] = weight / segs[k].torsion_spring.sqrt();
        }
    };
    for (i, s) in segs.iter().enumerate() {
        put_rotation(2 * i + 1, (s.inertia * s.length).sqrt(), i);
    }
    for (j, p) in chain.bodies.iter().enumerate() {
        put_rotation(2 * n + 2 * j + 1, p.inertia.sqrt(), p.joint);
    }
    b.transpose() * b
}

/// Lowest `count` modes: `(ω² ascending, mass-normalised shapes χ = (φ, θ) as columns)`.
pub(crate) fn lowest_modes(chain: &BarChain, count: usize) -> Result<(Vec<f64>, DMatrix<f64>), ModeError> {
    let n = chain.len();
    let h = inertia_in_deformation_coordinates(chain);
    let eig = SymmetricEigen::try_new(h, f64::EPSILON, MAX_SWEEPS)
        .ok_or(ModeError::NotConverged { solver: "dense symmetric QR", iterations: MAX_SWEEPS })?;
    let mut order: Vec<usize> = (0..2 * n).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let mut omega_sq = Vec::with_capacity(count);
    let mut shapes = DMatrix::zeros(2 * n, count);
    for (c, &idx) in order.iter().take(count).enumerate() {
        let lambda = eig.eigenvalues[idx];
        if !(lambda > 0.0) {
            return Err(ModeError::Singular);
        }
        // χ = G⁻¹ u = L S^{-1/2} u per chain; ‖u‖ = 1 gives χᵀMχ = λ, hence the 1/√λ.
        let u = eig.eigenvectors.column(idx);
        let scale = 1.0 / lambda.sqrt();
        let (mut phi, mut theta) = (0.0, 0.0);
        for k in 0..n {
            phi += u[k] / chain.segments[k].bending_spring.sqrt();
            theta += u[n + k] / chain.segments[k].torsion_spring.sqrt();
            shapes[(k, c)] = phi * scale;
            shapes[(n + k, c)] = theta * scale;
        }
        omega_sq.push(1.0 / lambda);
    }
    Ok((omega_sq, shapes))
}
