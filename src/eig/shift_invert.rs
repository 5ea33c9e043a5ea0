//! The one eigenvalue of a complex matrix nearest a shift `σ`, by shift-invert (inverse)
//! iteration, and a radius about `σ` in which it is alone (the p-k secant of §F3 needs only the
//! root that continues its branch, not all `n`).
//!
//! `A − σI` is factored once (dense LU with partial pivoting, `n³/3`), then each step is two
//! triangular solves (`n²`): `x ← (A − σI)⁻¹ x / ‖·‖`. The iterate converges to the eigenvector of
//! the eigenvalue `λ₁` nearest `σ`, its error shrinking by `ρ = |λ₁ − σ| / |λ₂ − σ|` per step
//! (`λ₂` the next-nearest eigenvalue the start vector holds). `ρ` is measured as the ratio of
//! successive corrections `‖x_k − x_{k−1}‖` while they stand well above rounding; the largest
//! ratio seen, times [`RATIO_MARGIN`], bounds `ρ`, so that no other eigenvalue lies within
//! `|λ₁ − σ| / (RATIO_MARGIN ρ̂)` of `σ` (none is claimed without two such ratios). The left
//! eigenvector comes from the same factors (solves with the transpose). Without convergence
//! within [`MAX_SOLVES`] steps or without small residuals the result is `None`: the caller
//! solves the whole spectrum instead.

use super::lu::ShiftedLu;
use super::vector::{fix_phase, is_finite, one_norm};
use nalgebra::{Complex, DMatrix, DVector};

/// Complex f64.
type C = Complex<f64>;

/// Inverse-iteration steps before giving up (a ratio of 0.2 reaches [`CONVERGED`] in ≈ 17).
const MAX_SOLVES: usize = 24;
/// The unit iterate has converged when a step changes it by at most this.
const CONVERGED: f64 = 1e-13;
/// Corrections above this measure the convergence ratio (far above the `≈ 1e-15` rounding of a
/// unit vector, so that the ratio of two is not noise).
const MEASURABLE: f64 = 1e-10;
/// Measured ratios needed: the first steps from the start vector mix several eigenvalues'
/// components, so one ratio alone is not trusted.
const MIN_RATIOS: usize = 2;
/// Safety factor on the measured convergence ratio: the isolation radius is
/// `|λ₁ − σ| / (RATIO_MARGIN · ρ̂)`, a quarter of what the ratio itself says.
pub const RATIO_MARGIN: f64 = 4.0;
/// Accepted residual `‖A x − λ x‖₂ / max(‖A‖₁, |σ|)` of the unit eigenvector.
const RESIDUAL_TOL: f64 = 1e-12;

/// An eigenpair found by [`nearest_eigenpair`].
#[derive(Clone, Debug)]
pub struct Isolated {
    /// The eigenvalue `λ₁` nearest the shift.
    pub value: C,
    /// Its right eigenvector at unit 2-norm, the largest-modulus component real and positive.
    pub vector: DVector<C>,
    /// The right eigenvector of `Aᵀ` for `λ₁` (the conjugate of the left eigenvector,
    /// `uᵀ A = λ₁ uᵀ`), normalised alike: `uᵀ v = 0` for every eigenvector `v` of another
    /// eigenvalue.
    pub transposed: DVector<C>,
    /// No other eigenvalue lies closer than this to the shift (by the measured ratio and
    /// [`RATIO_MARGIN`]); 0 where fewer than [`MIN_RATIOS`] ratios could be measured.
    pub alone_within: f64,
}

/// The eigenvalue of the square complex `a` nearest `shift`, its right and left eigenvectors and
/// its isolation radius about `shift`, from `start` (both iterations; a generic vector without
/// it, or where it is not a nonzero finite `n`-vector); `None` when the iteration does not converge to a small
/// residual, the two vectors' iterations disagree on the eigenvalue, or the input is not
/// square, empty or finite.
pub fn nearest_eigenpair(a: &DMatrix<C>, shift: C, start: Option<&DVector<C>>) -> Option<Isolated> {
    let n = a.nrows();
    if n == 0 || a.ncols() != n || !is_finite(shift) || a.iter().any(|v| !is_finite(*v)) {
        return None;
    }
    let norm = one_norm(a.column_iter().map(|c| c.iter().map(|v| v.norm()).sum())).max(shift.norm());
    let lu = ShiftedLu::<0>::new(n, n, |i, j| a[(i, j)], shift, f64::EPSILON * norm);
    // A generic start (every eigenvector's component nonzero in general) unless one is given.
    let mut x = match start {
        Some(v) if v.len() == n && v.iter().all(|z| is_finite(*z)) && v.norm() > 0.0 => v.clone(),
        _ => DVector::from_fn(n, |i, _| C::new(1.0 / (i as f64 + 1.0), (i as f64 * 0.7 + 0.3).sin())),
    };
    x.unscale_mut(x.norm());
    let right = converge(x.clone(), |x| lu.solve(x))?;
    let left = converge(x, |x| lu.solve_transposed(x))?;
    let value = shift + right.theta.inv();
    // Both iterations must have found the same eigenvalue, each vector with a small residual.
    let agree = (left.theta - right.theta).norm() <= 1e-10 * right.theta.norm();
    let residual = (a * &right.x - &right.x * value).norm().max((a.tr_mul(&left.x) - &left.x * value).norm());
    if !agree || residual.is_nan() || residual > RESIDUAL_TOL * norm {
        return None;
    }
    let ratio = right.ratio.zip(left.ratio).map(|(r, l)| r.max(l));
    let alone_within = ratio.map_or(0.0, |ratio| (value - shift).norm() / (RATIO_MARGIN * ratio));
    let (mut vector, mut transposed) = (right.x, left.x);
    fix_phase(&mut vector);
    fix_phase(&mut transposed);
    Some(Isolated { value, vector, transposed, alone_within })
}

/// A converged inverse iteration: the unit vector, `θ = xᴴ (A − σI)⁻¹ x → 1/(λ₁ − σ)` and the
/// largest measured convergence ratio (`None` with fewer than [`MIN_RATIOS`]).
struct Converged {
    x: DVector<C>,
    theta: C,
    ratio: Option<f64>,
}

/// Inverse iteration with `solve` (in place) from the unit `x` until a step changes the unit
/// iterate by at most [`CONVERGED`]; `None` without that within [`MAX_SOLVES`] steps.
fn converge(mut x: DVector<C>, solve: impl Fn(&mut [C])) -> Option<Converged> {
    let mut y = x.clone();
    let (mut previous, mut largest, mut ratios) = (f64::INFINITY, 0.0_f64, 0);
    for step in 0..MAX_SOLVES {
        y.copy_from(&x);
        solve(y.as_mut_slice());
        let theta = x.dotc(&y);
        let size = y.norm();
        if !size.is_finite() || size == 0.0 || theta == C::new(0.0, 0.0) {
            return None;
        }
        // Unit norm, phase matched to `x` (the correction is then the change of direction).
        y *= theta.conj() / (theta.norm() * size);
        let correction = (&y - &x).norm();
        std::mem::swap(&mut x, &mut y);
        // The first steps from the start vector are not yet the asymptotic regime.
        if step >= 2 && correction > MEASURABLE {
            largest = largest.max(correction / previous);
            ratios += 1;
        }
        previous = correction;
        if correction <= CONVERGED {
            return (largest < 1.0).then_some(Converged { x, theta, ratio: (ratios >= MIN_RATIOS).then_some(largest) });
        }
    }
    None
}
