//! The last step of the banded mode solver (§S4): inverse iteration of each Ritz pair of the
//! pencil `(K, M)` at its Ritz value (one band LU of `K − σM` per mode), and the certificate
//! that the refined pairs are the lowest modes, none skipped or repeated: each shape's residual,
//! their mutual `M`-orthogonality, and the Sturm count — the number of negative pivots of
//! `K − σM = LDLᵀ` is the number of eigenvalues below `σ` (Sylvester's law of inertia; the
//! Sturm-sequence check of subspace iteration, Bathe & Wilson).
//!
//! In joint variables `K` has entries ≈ 10¹¹ where `ω² M` has ≈ 10⁴ (§S4 conditioning): a plain
//! solve there leaves the shapes ≈ 1e-8 off. Each step is therefore taken in correction form,
//! `x ← x − (K − σM)⁻¹ r`, with the residual `r = (K − ω²M) x` from the bar-angle operators
//! (spring moments and inertial forces, no large entries cancel): the solve's error is then
//! relative to the small correction, and the shapes converge to the dense solver's.

use super::banded::{dot, from_joint_into, joint_transpose_into, Band, HALF_BAND};
use super::{BarChain, ModeError};
use nalgebra::DMatrix;
use std::f64::consts::TAU;

/// Inverse-iteration steps allowed per mode. Each divides the error by the ratio of the shift's
/// distances to this mode and the nearest other (≈ 1e-4 and below from the first subspace
/// iteration; on goland_doe 1.3 correction steps after the plain one at n = 200), or, at
/// n ≈ 10⁴ where the joint-variable factor itself is inaccurate, by about 3 (twenty steps).
const STEPS: usize = 60;
/// Largest change `‖δ‖∞ / ‖x‖∞` of the last step: the error left is that times the ratio.
const TOLERANCE: f64 = 1e-10;
/// Error bound at which the iteration stops before [`TOLERANCE`] is met: the error left
/// after a step is its change times the ratio `|ω² − σ| / |ω_j² − σ|`, estimated with half the
/// distance from `σ` to the nearest other Ritz value (an upper bound of the eigenvalue above, a
/// close one of the eigenvalue below).
const ERROR_BOUND: f64 = 1e-14;
/// Below this change, a step no smaller than half the one before has reached the rounding
/// floor of the joint variables (≈ 1e-10 at n = 20 000) and ends the iteration too.
const FLOOR: f64 = 1e-8;
/// Largest accepted residual `‖χ − ω² K⁻¹Mχ‖∞ / ‖χ‖∞` of a certified mode (bar-angle
/// coordinates, [`BarChain::flexibility_times`]): a shape error `ε` along mode `j` gives
/// `ε |1 − ω²/ω_j²|`.
const RESIDUAL_TOLERANCE: f64 = 1e-9;
/// Largest accepted `|χ_iᵀ M χ_j − δ_ij|` of certified modes.
const ORTHONORMALITY_TOLERANCE: f64 = 1e-8;

/// Vectors of [`inverse_iteration`], reused from mode to mode (each written in full before it
/// is read).
struct Work {
    step: Vec<f64>,
    shape: Vec<f64>,
    mass: Vec<f64>,
    residual: Vec<f64>,
}

impl Work {
    fn new(size: usize) -> Work {
        Work { step: vec![0.0; size], shape: vec![0.0; size], mass: vec![0.0; size], residual: vec![0.0; size] }
    }
}

/// One mode of `(K, M)` by inverse iteration at the shift `sigma` (its Ritz value) from the
/// joint-variable vector `x`: `ω²` (the Rayleigh quotient, from the strain energy) and the
/// mass-normalised shape `χ = (φ, θ)`, with the sign of the start. The first step is the plain
/// `x ← (K − σM)⁻¹ M x`; the later ones, the same iteration in correction form (its Rayleigh
/// quotient now differs from `σ`). `gap` is the distance from `σ` to the nearest other Ritz value.
fn inverse_iteration(chain: &BarChain, k: &Band, m: &Band, mut x: Vec<f64>, sigma: f64, gap: f64, work: &mut Work) -> Result<(f64, Vec<f64>), ModeError> {
    let factors = Ldlt::factor(k, m, sigma).ok_or(ModeError::Singular)?;
    // The step; the shape, then the step's; its inertial forces; the residual.
    let Work { step, shape, mass, residual } = work;
    m.mul(&x, step);
    factors.solve(step);
    let sign = dot(step, &x).signum();
    x.iter_mut().zip(step.iter()).for_each(|(v, y)| *v = sign * y);
    let mut previous = f64::INFINITY;
    for _ in 0..STEPS {
        from_joint_into(chain, &x, shape);
        chain.mass_times_into(shape, mass);
        let norm = dot(shape, mass);
        let (bending, torsion) = chain.strain_energies(shape);
        let omega_sq = 2.0 * (bending + torsion) / norm;
        chain.stiffness_times_into(shape, residual);
        residual.iter_mut().zip(mass.iter()).for_each(|(s, f)| *s -= omega_sq * f);
        joint_transpose_into(chain, residual, step);
        factors.solve(step);
        // The step's part along x only rescales it (and carries the solve's error along the
        // mode, amplified by 1/(ω² − σ)): the change is measured without it.
        from_joint_into(chain, step, shape);
        let along = dot(mass, shape) / norm;
        let size = x.iter().fold(0.0, |a: f64, v| a.max(v.abs()));
        let change = step.iter().zip(&x).fold(0.0, |a: f64, (d, v)| a.max((d - along * v).abs())) / size;
        if !change.is_finite() {
            break;
        }
        let scale = 1.0 / norm.sqrt();
        x.iter_mut().zip(step.iter()).for_each(|(v, d)| *v = (*v - d) * scale);
        let ratio = (omega_sq - sigma).abs() / (0.5 * gap);
        if change <= TOLERANCE || change * ratio <= ERROR_BOUND || (change <= FLOOR && change >= 0.5 * previous) {
            from_joint_into(chain, &x, shape);
            chain.mass_times_into(shape, mass);
            let norm = dot(shape, mass);
            let (bending, torsion) = chain.strain_energies(shape);
            return Ok((2.0 * (bending + torsion) / norm, shape.iter().map(|v| v / norm.sqrt()).collect()));
        }
        previous = change;
    }
    Err(ModeError::NotConverged { solver: "inverse iteration of the Ritz pairs", iterations: STEPS })
}

/// The lowest `count` modes from the first `count` Ritz pairs of a subspace (`ritz_vectors` in
/// joint variables, `M`-orthonormal; `ritz` its values ascending): `(ω² ascending, shapes
/// χ = (φ, θ))`, refined and certified ([`certify`], cut below the next Ritz value).
pub(super) fn refine(chain: &BarChain, k: &Band, m: &Band, ritz_vectors: &DMatrix<f64>, ritz: &[f64], count: usize) -> Result<(Vec<f64>, DMatrix<f64>), ModeError> {
    let mut work = Work::new(2 * chain.len());
    let mut modes = (0..count)
        .map(|c| {
            let gap = ritz.iter().enumerate().filter(|&(j, _)| j != c).fold(f64::INFINITY, |g, (_, r)| g.min((r - ritz[c]).abs()));
            inverse_iteration(chain, k, m, ritz_vectors.column(c).as_slice().to_vec(), ritz[c], gap, &mut work)
        })
        .collect::<Result<Vec<_>, ModeError>>()?;
    modes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let values: Vec<f64> = modes.iter().map(|m| m.0).collect();
    let shapes = DMatrix::from_fn(2 * chain.len(), count, |r, c| modes[c].1[r]);
    certify(chain, k, m, &values, &shapes, ritz.get(count).copied())?;
    Ok((values, shapes))
}

fn uncertified(found: usize, check: String) -> ModeError {
    ModeError::Uncertified { found, check }
}

fn hz(omega_sq: f64) -> f64 {
    omega_sq.sqrt() / TAU
}

/// Check that `(values, shapes)` (ascending `ω²`, mass-normalised shapes `χ = (φ, θ)`) are the
/// lowest `values.len()` modes of `chain`, whose pencil in joint variables is `(k, m)`: every
/// shape an eigenvector (residual), mass-orthonormal to the others (no mode repeated), and the
/// Sturm count of `K − σM` equal to the number found at a `σ` above the last, halfway to `next`
/// (an upper bound of the next eigenvalue, e.g. the next Ritz value; without one `σ` is twice the
/// last), so no mode below is skipped.
pub(super) fn certify(chain: &BarChain, k: &Band, m: &Band, values: &[f64], shapes: &DMatrix<f64>, next: Option<f64>) -> Result<(), ModeError> {
    let found = values.len();
    let masses: Vec<Vec<f64>> = (0..found).map(|c| chain.mass_times(shapes.column(c).as_slice())).collect();
    for (c, mass) in masses.iter().enumerate() {
        let column = shapes.column(c);
        let shape = column.as_slice();
        if c > 0 && !(values[c] > values[c - 1]) {
            return Err(uncertified(found, format!("mode {} ({} Hz) is not above mode {c} ({} Hz)", c + 1, hz(values[c]), hz(values[c - 1]))));
        }
        // One inverse-iteration step at σ = 0 from the shape, `λ K⁻¹ M χ`, moves it by
        // `ε |1 − λ/λ_j|` when it holds `ε` of another mode `j`: rounding leaves ≈ 1e-14.
        let flexed = chain.flexibility_times(mass);
        let size = shape.iter().fold(0.0, |a: f64, v| a.max(v.abs()));
        let residual = shape.iter().zip(&flexed).fold(0.0, |a: f64, (x, f)| a.max((x - values[c] * f).abs())) / size;
        if !(residual <= RESIDUAL_TOLERANCE) {
            return Err(uncertified(found, format!("mode {}: relative residual {residual:.1e} above {RESIDUAL_TOLERANCE:.0e}", c + 1)));
        }
        for (prev, prev_mass) in masses[..=c].iter().enumerate() {
            let overlap = dot(shape, prev_mass) - if prev == c { 1.0 } else { 0.0 };
            if !(overlap.abs() <= ORTHONORMALITY_TOLERANCE) {
                return Err(uncertified(found, format!("modes {} and {}: χᵀMχ off by {overlap:.1e} (a repeated or unnormalised mode)", prev + 1, c + 1)));
            }
        }
    }
    let last = values[found - 1];
    let cut = match next {
        Some(next) if next > last => 0.5 * (last + next),
        Some(next) => return Err(uncertified(found, format!("the next Ritz value ({} Hz) is not above the last mode ({} Hz)", hz(next), hz(last)))),
        None => 2.0 * last,
    };
    match eigenvalues_below(k, m, cut) {
        Some(below) if below == found => Ok(()),
        Some(below) => Err(uncertified(found, format!("the Sturm count of K − σM finds {below} modes below {} Hz", hz(cut)))),
        None => Err(uncertified(found, format!("K − σM has a zero pivot at {} Hz", hz(cut)))),
    }
}

/// Number of eigenvalues of the pencil `(k, m)` below `sigma`, by [`Ldlt`]; `None` when a
/// pivot vanishes.
pub(super) fn eigenvalues_below(k: &Band, m: &Band, sigma: f64) -> Option<usize> {
    Ldlt::factor(k, m, sigma).map(|f| f.negative)
}

/// `K − σM = LDLᵀ` of the band pencil without pivoting (`L` unit lower, half-bandwidth
/// [`HALF_BAND`]). Its negative pivots count the eigenvalues below `σ`; as a solver it serves
/// the correction steps of [`inverse_iteration`], whose residuals come from elsewhere, so its
/// rounding only slows them.
struct Ldlt {
    /// `l[i][d] = L[i][i−d]`.
    l: Vec<[f64; HALF_BAND + 1]>,
    pivots: Vec<f64>,
    negative: usize,
}

impl Ldlt {
    /// The factors, or `None` when a pivot vanishes or is not finite.
    fn factor(k: &Band, m: &Band, sigma: f64) -> Option<Ldlt> {
        let size = k.band.len();
        let mut f = Ldlt { l: Vec::with_capacity(size), pivots: Vec::with_capacity(size), negative: 0 };
        for (i, (kr, mr)) in k.band.iter().zip(&m.band).enumerate() {
            let (l, pivots) = (&f.l[..i], &f.pivots[..i]);
            let (row, d) = match i {
                0 => Ldlt::row::<0>(&[], &[], kr, mr, sigma),
                1 => Ldlt::row::<1>(l.try_into().ok()?, pivots.try_into().ok()?, kr, mr, sigma),
                2 => Ldlt::row::<2>(l.try_into().ok()?, pivots.try_into().ok()?, kr, mr, sigma),
                3 => Ldlt::row::<3>(l.try_into().ok()?, pivots.try_into().ok()?, kr, mr, sigma),
                _ => Ldlt::row::<HALF_BAND>(l[i - HALF_BAND..].try_into().ok()?, pivots[i - HALF_BAND..].try_into().ok()?, kr, mr, sigma),
            };
            if d == 0.0 || !d.is_finite() {
                return None;
            }
            f.negative += usize::from(d < 0.0);
            f.l.push(row);
            f.pivots.push(d);
        }
        Some(f)
    }

    /// Row `i` of `L` (its `W` entries left of the diagonal, `W = min(i, HALF_BAND)` fixed at
    /// compile time so the loops unroll) and its pivot, from the rows `i − W … i − 1` above
    /// (`above`, `pivots`): `t_j = A_ij − Σ_{q<j} L_iq D_q L_jq` for `j = i − W … i − 1` (each
    /// sum in ascending `q`), `L_ij = t_j / D_j`, `D_i = A_ii − Σ_j t_j L_ij`.
    #[inline(always)]
    fn row<const W: usize>(above: &[[f64; HALF_BAND + 1]; W], pivots: &[f64; W], kr: &[f64; HALF_BAND + 1], mr: &[f64; HALF_BAND + 1], sigma: f64) -> ([f64; HALF_BAND + 1], f64) {
        // `scaled[e] = L[i][i−e] D_{i−e}` of this row; `row` its `L` entries.
        let (mut scaled, mut row) = ([0.0; HALF_BAND + 1], [0.0; HALF_BAND + 1]);
        let mut d = kr[0] - sigma * mr[0];
        for dj in (1..W + 1).rev() {
            let (lj, pivot) = (&above[W - dj], pivots[W - dj]);
            let mut t = kr[dj] - sigma * mr[dj];
            for dq in (dj + 1..W + 1).rev() {
                t -= scaled[dq] * lj[dq - dj];
            }
            scaled[dj] = t;
            row[dj] = t / pivot;
            d -= t * row[dj];
        }
        (row, d)
    }

    /// Solve `LDLᵀ x = b` in place.
    fn solve(&self, x: &mut [f64]) {
        let size = x.len();
        // Each sum in ascending column order, as `Iterator::sum` (from −0.0) on the first rows.
        for i in 0..size.min(HALF_BAND) {
            let s: f64 = (0..i).map(|j| self.l[i][i - j] * x[j]).sum();
            x[i] -= s;
        }
        for i in HALF_BAND..size {
            let (l, x) = (&self.l[i], &mut x[i - HALF_BAND..=i]);
            let mut s = l[HALF_BAND] * x[0];
            for d in (1..HALF_BAND).rev() {
                s += l[d] * x[HALF_BAND - d];
            }
            x[HALF_BAND] -= s;
        }
        for (v, d) in x.iter_mut().zip(&self.pivots) {
            *v /= d;
        }
        for i in (0..size).rev() {
            if i + HALF_BAND < size {
                let (l, x) = (&self.l[i + 1..=i + HALF_BAND], &mut x[i..=i + HALF_BAND]);
                let mut s = l[0][1] * x[1];
                for d in 2..HALF_BAND + 1 {
                    s += l[d - 1][d] * x[d];
                }
                x[0] -= s;
            } else {
                let s: f64 = (i + 1..size).map(|j| self.l[j][j - i] * x[j]).sum();
                x[i] -= s;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;
    use crate::structure::banded::assemble;
    use crate::structure::{ModeSolver, Modes};

    fn chain(name: &str) -> BarChain {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases").join(name);
        BarChain::from_case(&Case::load(&path).expect("case"), 200)
    }

    /// The dense solver's modes `picked` (0-based) of `chain`, and `ω²` of the mode after them.
    fn dense(chain: &BarChain, picked: &[usize]) -> (Vec<f64>, DMatrix<f64>, f64) {
        let all = Modes::compute(chain, picked.iter().max().unwrap() + 2, ModeSolver::Dense).expect("dense modes");
        let values = picked.iter().map(|&c| all.omega[c].powi(2)).collect();
        let shapes = DMatrix::from_fn(all.shapes.nrows(), picked.len(), |r, c| all.shapes[(r, picked[c])]);
        (values, shapes, all.omega.last().unwrap().powi(2))
    }

    #[test]
    fn the_dense_modes_are_certified() {
        for name in ["goland.toml", "loring.toml", "pazy.toml"] {
            let c = chain(name);
            let (k, m) = assemble(&c);
            let (values, shapes, next) = dense(&c, &[0, 1, 2, 3, 4, 5]);
            certify(&c, &k, &m, &values, &shapes, Some(next)).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }

    fn check(name: &str, picked: &[usize], spoil: impl Fn(&mut Vec<f64>, &mut DMatrix<f64>)) -> Result<(), ModeError> {
        let c = chain(name);
        let (k, m) = assemble(&c);
        let (mut values, mut shapes, next) = dense(&c, picked);
        spoil(&mut values, &mut shapes);
        certify(&c, &k, &m, &values, &shapes, Some(next))
    }

    fn assert_uncertified(result: Result<(), ModeError>, what: &str, expect: &str) {
        match result {
            Err(ModeError::Uncertified { check, .. }) => assert!(check.contains(expect), "{what}: {check}"),
            other => panic!("{what}: certified or another error: {other:?}"),
        }
    }

    #[test]
    fn a_skipped_mode_fails_the_sturm_count() {
        // Modes 1, 2, 4 of each wing: every pair is an exact eigenpair, but 4 modes lie below.
        for name in ["goland.toml", "loring.toml", "pazy.toml"] {
            assert_uncertified(check(name, &[0, 1, 3], |_, _| {}), name, "Sturm count of K − σM finds 4 modes");
        }
        // The lowest mode skipped.
        assert_uncertified(check("goland.toml", &[1, 2, 3], |_, _| {}), "goland 2–4", "finds 4 modes");
    }

    #[test]
    fn a_repeated_mode_fails_the_orthogonality_check() {
        // Modes 1, 2, 2 with the last nudged up so that the order check passes.
        let result = check("goland.toml", &[0, 1, 1], |values, _| values[2] *= 1.0 + 1e-12);
        assert_uncertified(result, "goland 1, 2, 2", "a repeated or unnormalised mode");
    }

    #[test]
    fn a_shape_that_is_not_a_mode_fails_the_residual_check() {
        // Mode 2 mixed with 1e-5 of mode 3, renormalised: its residual is ≈ 1e-5 × the gap.
        let result = check("goland.toml", &[0, 1, 2], |_, shapes| {
            let mixed = (shapes.column(1) + shapes.column(2) * 1e-5) / (1.0f64 + 1e-10).sqrt();
            shapes.set_column(1, &mixed);
        });
        assert_uncertified(result, "goland mixed mode 2", "mode 2: relative residual");
    }

    #[test]
    fn sturm_counts_equal_the_dense_spectrum() {
        // Between consecutive dense eigenvalues of Pazy (tip body) the count steps by one.
        let c = chain("pazy.toml");
        let (k, m) = assemble(&c);
        let all = Modes::compute(&c, 8, ModeSolver::Dense).expect("dense modes");
        for j in 0..7 {
            let cut = 0.5 * (all.omega[j].powi(2) + all.omega[j + 1].powi(2));
            assert_eq!(eigenvalues_below(&k, &m, cut), Some(j + 1), "cut between modes {} and {}", j + 1, j + 2);
        }
        assert_eq!(eigenvalues_below(&k, &m, 0.5 * all.omega[0].powi(2)), Some(0));
    }
}
