//! The O(n) mode solver of §S4 on the banded pencil of [`super::banded`]: subspace iteration
//! with a banded Cholesky factor of `K` and Rayleigh–Ritz on a small block, until the Ritz
//! pairs are close enough for [`refine`] (inverse iteration at each Ritz value, then the
//! certificate that they are the lowest modes).

use super::banded::{assemble, dot, from_joint, spring_deformations, Band};
use super::nearby::lowest_modes_near;
use super::refine::{certify, refine};
use super::{BarChain, ModeError};
use nalgebra::{DMatrix, DVector, SymmetricEigen};
use std::cell::RefCell;

/// Subspace-iteration cap.
const MAX_ITERATIONS: usize = 500;
/// Relative change of the Ritz values (the retained modes' and the next) below which the
/// Ritz pairs go to [`refine`] after a refinement from the first iteration's failed (the first
/// iteration's go at once: from the uniform wing's shapes they are within ≈ 1e-4 in `ω²` on the
/// shipped wings, and the certificate decides). A refinement that fails later (a Ritz pair went
/// to another mode, or one is missing) waits for a 1000× smaller change.
const REFINE_FROM: f64 = 1e-1;
/// Smallest pivot of the scaled Gram factor (`L_ii² / G_ii`, ≈ 1 / its condition) for which one
/// Cholesky QR pass is enough: it leaves the columns `M`-orthonormal to ≈ ε / that, 1e-10,
/// which moves the Ritz values (shifts and starts for [`refine`]) by as little.
const ONE_PASS: f64 = 1e-6;
/// Relative change of the Ritz values at which the subspace has converged: a refinement that
/// fails then (or a second time) hands over to [`lowest_modes_exactly`].
const TOLERANCE: f64 = 1e-12;

/// Buffers reused through one extraction: a block's entries by rows (`X[i][c]` at `i b + c`,
/// the layout of [`Band::mul_rows`]), its image by rows, and the image as a matrix.
struct Workspace {
    rows: Vec<f64>,
    image: Vec<f64>,
    product: DMatrix<f64>,
}

impl Workspace {
    fn new(size: usize, block: usize) -> Workspace {
        Workspace { rows: vec![0.0; size * block], image: vec![0.0; size * block], product: DMatrix::zeros(size, block) }
    }

    /// `image = A X` (by rows).
    fn times(&mut self, a: &Band, x: &DMatrix<f64>) {
        let b = x.ncols();
        for (r, row) in self.rows.chunks_exact_mut(b).enumerate() {
            row.iter_mut().enumerate().for_each(|(c, v)| *v = x[(r, c)]);
        }
        a.mul_rows(&self.rows, &mut self.image, b);
    }
}

/// Copy a block stored by rows into the matrix `x`.
fn from_rows(rows: &[f64], x: &mut DMatrix<f64>) {
    let b = x.ncols();
    for (r, row) in rows.chunks_exact(b).enumerate() {
        row.iter().enumerate().for_each(|(c, v)| x[(r, c)] = *v);
    }
}

/// Make the columns of `x` orthonormal in the `M` inner product: Cholesky QR (`G = XᵀMX = LLᵀ`,
/// `X ← X L⁻ᵀ`), a second pass where the first `G` was poorly conditioned ([`ONE_PASS`]),
/// falling back to classical Gram–Schmidt with re-orthogonalisation when `G` is numerically
/// singular (where `K⁻¹` amplifies every column towards the lowest mode).
fn m_orthonormalise(x: &mut DMatrix<f64>, m: &Band, work: &mut Workspace) {
    for _pass in 0..2 {
        work.times(m, x);
        from_rows(&work.image, &mut work.product);
        let gram = x.tr_mul(&work.product);
        let gram = (&gram + gram.transpose()) * 0.5;
        let factor = gram.clone().cholesky().map(|c| c.l());
        let well_conditioned = factor.as_ref().is_some_and(|l| {
            let d = l.diagonal();
            d.min() > 1e-6 * d.max()
        });
        match factor.filter(|_| well_conditioned) {
            Some(l) => {
                let one_pass = (0..l.nrows()).all(|i| l[(i, i)] * l[(i, i)] >= ONE_PASS * gram[(i, i)]);
                match l.try_inverse() {
                    // X ← X L⁻ᵀ with the small inverse formed once (a block × block matrix).
                    Some(linv) => *x = &*x * linv.transpose(),
                    None => return gram_schmidt(x, m),
                }
                if one_pass {
                    return;
                }
            }
            None => return gram_schmidt(x, m),
        }
    }
}

/// Classical Gram–Schmidt in the `M` inner product, each column twice; a column that
/// collapses is replaced by a deterministic rough shape.
fn gram_schmidt(x: &mut DMatrix<f64>, m: &Band) {
    let size = x.nrows();
    let mut mx = DMatrix::zeros(size, x.ncols());
    let mut scratch = vec![0.0; size];
    for c in 0..x.ncols() {
        for attempt in 0..3 {
            for _pass in 0..2 {
                for prev in 0..c {
                    let proj = x.column(c).dot(&mx.column(prev));
                    let update = x.column(prev) * proj;
                    let mut col = x.column_mut(c);
                    col -= update;
                }
            }
            m.mul(x.column(c).as_slice(), &mut scratch);
            let norm = dot(x.column(c).as_slice(), &scratch).max(0.0).sqrt();
            if norm > 1e-300 && norm.is_finite() {
                x.column_mut(c).iter_mut().for_each(|v| *v /= norm);
                mx.column_mut(c).iter_mut().zip(&scratch).for_each(|(d, v)| *d = v / norm);
                break;
            }
            for r in 0..size {
                x[(r, c)] = (((r + 1) * (c + 7 + attempt)) as f64).sin();
            }
        }
    }
}

/// Lowest `count` modes by subspace iteration: `(ω² ascending, mass-normalised χ = (φ, θ))`.
pub(crate) fn lowest_modes(chain: &BarChain, count: usize) -> Result<(Vec<f64>, DMatrix<f64>), ModeError> {
    let n = chain.len();
    let size = 2 * n;
    let block = (count + 2).max(count * 3 / 2).min(size);
    let (k, m) = assemble(chain);
    // The springs are positive (case validation), so a failed factor is rounding, not data.
    let factor = Band { band: k.band.clone() }.cholesky().map_err(|_| ModeError::IllConditioned { segments: n })?;
    let mut x = start_block(n, block);
    let tracked = (count + 1).min(block);
    let mut previous = vec![f64::INFINITY; tracked];
    let mut refine_from = f64::INFINITY;
    let mut failed = false;
    let mut work = Workspace::new(size, block);
    let mut strains = DMatrix::zeros(size, block);
    for iteration in 0..MAX_ITERATIONS {
        // Y = K⁻¹ M X, then M-orthonormal, so the Rayleigh–Ritz pencil is (YᵀKY, I).
        work.times(&m, &x);
        factor.solve_rows(&mut work.image, block);
        from_rows(&work.image, &mut x);
        m_orthonormalise(&mut x, &m, &mut work);
        // YᵀKY = (GY)ᵀ(GY) from the spring deformations: summing squares avoids the
        // cancellation of xᵀKx with the huge entries of K in joint variables (§S4 conditioning).
        for c in 0..block {
            spring_deformations(chain, x.column(c).as_slice(), strains.column_mut(c).as_mut_slice());
        }
        let kr = strains.tr_mul(&strains);
        let (values, vectors) = symmetric_eigen_ascending(kr)?;
        x = &x * vectors;
        let change = values.iter().zip(&previous).fold(0.0, |a: f64, (v, p)| a.max((v - p).abs() / v.abs()));
        previous.copy_from_slice(&values[..tracked]);
        if change <= refine_from {
            match refine(chain, &k, &m, &x, &values, count) {
                Ok(modes) => {
                    return Ok(modes);
                }
                // A second failure, or one from a converged subspace: the joint-variable
                // factors are the limit (n ≳ 20 000, where they are only ≈ 10 % accurate).
                // The first iteration's Ritz pairs were not close enough: iterate as usual.
                Err(_) if iteration == 0 => refine_from = REFINE_FROM,
                Err(_) if failed || change <= TOLERANCE => return lowest_modes_exactly(chain, &k, &m, &x, count),
                // Rayleigh-quotient iteration went to another mode, or a mode is still missing
                // from the subspace: iterate on.
                Err(_) => (failed, refine_from) = (true, change * 1e-3),
            }
        }
    }
    lowest_modes_exactly(chain, &k, &m, &x, count)
}

thread_local! {
    /// The last [`uniform_wing_start`] built on this thread: it depends on n and the block
    /// width only, so a sweep's designs share it.
    static START: RefCell<Option<DMatrix<f64>>> = const { RefCell::new(None) };
}

/// [`uniform_wing_start`] for `n` segments and `block` columns, built once per thread.
fn start_block(n: usize, block: usize) -> DMatrix<f64> {
    START.with_borrow_mut(|cached| match cached {
        Some(x) if x.nrows() == 2 * n && x.ncols() == block => x.clone(),
        _ => cached.insert(uniform_wing_start(n, block)).clone(),
    })
}

/// The subspace iteration's start for `n` segments (`block` columns, joint variables): the
/// uniform clamped wing's shapes, alternating bending (w) and torsion (θ) and ordered by
/// wavenumber (§S5), plus a small rough part so no mode is missed. Most of the lowest modes are
/// close to one of them, which saves subspace iterations.
fn uniform_wing_start(n: usize, block: usize) -> DMatrix<f64> {
    DMatrix::from_fn(2 * n, block, |r, c| {
        let eta = (r / 2 + 1) as f64 / n as f64;
        let wave = (2 * (c / 2) + 1) as f64 * std::f64::consts::FRAC_PI_2 * eta;
        // Deterministic noise in [−1e-3, 1e-3) from a multiplicative hash (no sine per entry).
        let hash = ((r + 1) * (c + 1)).wrapping_mul(2_654_435_761) % 1_048_576;
        let rough = 1e-3 * (hash as f64 / 524_288.0 - 1.0);
        let bending_column = c % 2 == 0;
        let smooth = match (bending_column, r % 2 == 0) {
            (true, true) => 1.0 - wave.cos(),
            (false, false) => wave.sin(),
            _ => 0.0,
        };
        smooth + rough
    })
}

/// The lowest `count` modes when the joint-variable factors are too inaccurate for [`refine`]:
/// subspace iteration in spring-deformation coordinates ([`lowest_modes_near`], where `K = I`
/// exactly and the rounding does not grow with n) from the Ritz vectors, one mode more than
/// retained, whose Ritz value bounds the next eigenvalue for the certificate ([`certify`]).
fn lowest_modes_exactly(chain: &BarChain, k: &Band, m: &Band, ritz_vectors: &DMatrix<f64>, count: usize) -> Result<(Vec<f64>, DMatrix<f64>), ModeError> {
    let columns = (count + 1).min(ritz_vectors.ncols());
    let mut start = DMatrix::zeros(ritz_vectors.nrows(), columns);
    for c in 0..columns {
        start.set_column(c, &DVector::from_vec(from_joint(chain, ritz_vectors.column(c).as_slice())));
    }
    let (values, shapes) = lowest_modes_near(chain, &start)?;
    let next = values.get(count).copied();
    let (values, shapes) = (values[..count].to_vec(), shapes.columns(0, count).into_owned());
    certify(chain, k, m, &values, &shapes, next)?;
    Ok((values, shapes))
}

/// Eigenpairs of a small symmetric matrix, ascending.
fn symmetric_eigen_ascending(a: DMatrix<f64>) -> Result<(Vec<f64>, DMatrix<f64>), ModeError> {
    let a = (&a + a.transpose()) * 0.5;
    let eig = SymmetricEigen::try_new(a, f64::EPSILON, 10_000)
        .ok_or(ModeError::NotConverged { solver: "Rayleigh–Ritz", iterations: 10_000 })?;
    let mut order: Vec<usize> = (0..eig.eigenvalues.len()).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
    let values = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    let v = &eig.eigenvectors;
    let sorted = DMatrix::from_fn(v.nrows(), v.ncols(), |r, c| v[(r, order[c])]);
    Ok((values, sorted))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;
    use crate::structure::banded::to_joint;
    use crate::structure::{ModeSolver, Modes};

    #[test]
    fn the_exact_finish_from_rough_ritz_vectors_gives_the_dense_modes() {
        // The path taken where the refinement fails (n ≳ 20 000), here at n = 200 against the
        // dense reference: start from the dense shapes of modes 1 … count + 1 spoiled by 1e-2.
        for (name, count) in [("goland.toml", 3), ("pazy.toml", 3), ("loring.toml", 6)] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases").join(name);
            let chain = BarChain::from_case(&Case::load(&path).expect("case"), 200);
            let dense = Modes::compute(&chain, count + 1, ModeSolver::Dense).expect("dense");
            let size = dense.shapes.nrows();
            let ritz = DMatrix::from_fn(size, count + 1, |r, c| {
                let spoiled: Vec<f64> = (0..size).map(|i| dense.shapes[(i, c)] + 1e-2 * dense.shapes[(i, (c + 1) % (count + 1))]).collect();
                to_joint(&chain, &spoiled)[r]
            });
            let (k, m) = assemble(&chain);
            let (values, shapes) = lowest_modes_exactly(&chain, &k, &m, &ritz, count).unwrap_or_else(|e| panic!("{name}: {e}"));
            for c in 0..count {
                let frequency = (values[c].sqrt() / dense.omega[c] - 1.0).abs();
                let (a, b) = (shapes.column(c), dense.shapes.column(c));
                let shape = (a - b * a.dot(&b).signum()).amax() / b.amax();
                assert!(frequency < 1e-12 && shape < 1e-9, "{name} mode {}: frequency {frequency:e}, shape {shape:e}", c + 1);
            }
        }
    }
}
