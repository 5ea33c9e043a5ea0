//! Small dense eigenvalue kernel: the f64 twin of the GPU screen (`shaders/screen.wgsl`).
//!
//! Eigenvalues of a general real `n × n` matrix in three steps, all in place on a flat
//! row-major buffer and without heap allocation:
//! 1. Parlett–Reinsch balancing by powers of two (`balance`), exact in floating point;
//! 2. Householder reduction to upper Hessenberg form (`hessenberg`);
//! 3. Francis implicit double-shift QR with deflation and exceptional shifts (`francis`),
//!    capped at [`max_sweeps`]`(n) = 30 n` sweeps in total; hitting the cap is an error, never a
//!    hang (nalgebra's `Schur::new` has no such cap — never use it on user data).
//!
//! Independent problems of one order can be solved two at a time with their QR chases interleaved
//! ([`eigenvalues_pair_in_place`]; [`eigenvalues_in_order`] for a sequence, as the CPU screen
//! runs its speeds), to the bit the one-at-a-time results.
//!
//! Right eigenvectors for a known eigenvalue come from complex inverse iteration: dense
//! ([`eigenvector`]) or, for many eigenvalues of one matrix, on its Hessenberg form
//! ([`HessenbergVectors`], `O(n²)` per vector, left vectors too) — what the lag-state and p-k
//! solvers use for MAC tracking and `ds/dU` (§F5); for a real matrix
//! [`eigenvalues_and_vectors`] gives both from one balancing + reduction. Complex matrices (p-k, §F3) get their
//! eigenvalues from the same Hessenberg form by a shifted complex QR
//! ([`hessenberg_eigenvalues`]) and their right eigenvectors from
//! [`HessenbergVectors::complex`]; the one eigenvalue nearest a shift, with the radius it is
//! alone in, by shift-invert iteration ([`nearest_eigenpair`]). Every vector is accepted by its residual; one that does not
//! reach it within [`INVERSE_ITERATION_CAP`] solves is `None`, never an unchecked guess.
//!
//! The p-method state matrices of §F2/§F4 are 6×6 … 24×24; the kernel is written for that size
//! range (it works for any `n`, with `O(n³)` cost).

/// `f::<N>(args…)` at the orders the kernels are compiled for — 6 (3-mode SQU), 12 (3-mode
/// lag-state) and 24 (the sweep's 6-mode check of a 3-mode lag-state row) — and `f::<0>` (the
/// order at run time) for any other `n`: the one place those orders are listed.
macro_rules! at_order {
    ($n:expr, $f:ident($($arg:expr),* $(,)?)) => {
        match $n {
            6 => $f::<6>($($arg),*),
            12 => $f::<12>($($arg),*),
            24 => $f::<24>($($arg),*),
            _ => $f::<0>($($arg),*),
        }
    };
}

mod balance;
mod complex_hessenberg;
mod complex_qr;
mod francis;
mod hessenberg;
mod lu;
mod pair;
mod rows;
mod shift_invert;
mod vector;

use nalgebra::{Complex, DMatrix};
use thiserror::Error;

pub use complex_hessenberg::reduce as complex_hessenberg;
pub use complex_qr::{hessenberg_eigenvalues, sqrt as complex_sqrt};
pub use pair::{eigenvalues_in_order, eigenvalues_pair_in_place};
pub use shift_invert::{nearest_eigenpair, Isolated, RATIO_MARGIN};
use vector::Reduction;
pub use vector::{eigenvector, HessenbergVectors, INVERSE_ITERATION_CAP};

/// Why an eigenvalue computation failed.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum EigError {
    /// The buffers do not fit an `n × n` problem.
    #[error("eigenvalue buffers do not fit a {n}×{n} matrix (matrix {matrix_len}, outputs {out_re_len}/{out_im_len})")]
    Dimension {
        /// Matrix order.
        n: usize,
        /// Length of the matrix buffer (needs `n²`).
        matrix_len: usize,
        /// Length of the real-part output (needs `≥ n`).
        out_re_len: usize,
        /// Length of the imaginary-part output (needs `≥ n`).
        out_im_len: usize,
    },
    /// The matrix holds a NaN or an infinity.
    #[error("matrix has non-finite entries")]
    NonFinite,
    /// The QR iteration hit its sweep cap.
    #[error("QR iteration did not converge: {sweeps} sweeps, {unresolved} eigenvalues unresolved")]
    NoConvergence {
        /// Sweeps performed (the cap).
        sweeps: usize,
        /// Eigenvalues still unresolved (the active window's size).
        unresolved: usize,
    },
}

/// Total QR sweep cap for an `n × n` problem: `30 n` (LAPACK's per-eigenvalue budget spread
/// over the whole matrix; typical problems use 1.5–3 sweeps per eigenvalue pair).
pub const fn max_sweeps(n: usize) -> usize {
    30 * if n < 1 { 1 } else { n }
}

/// `|a|` with the sign of `b` (`b = ±0` counts as positive), as the shader computes it.
#[inline(always)]
pub(crate) fn sign(a: f64, b: f64) -> f64 {
    if b >= 0.0 {
        a.abs()
    } else {
        -a.abs()
    }
}

/// Whether every entry is finite: `0 · v` is `±0` for a finite `v` and NaN for `±∞` or NaN, and
/// a sum of zeros stays zero while a NaN term makes it NaN — in whatever order it is summed, so
/// one branch-free pass with four independent partial sums (SIMD lanes) instead of a test and an
/// early exit per entry.
fn all_finite(a: &[f64]) -> bool {
    let mut sums = [0.0; 4];
    let chunks = a.chunks_exact(4);
    let rest = chunks.remainder().iter().fold(0.0, |sum, v| sum + 0.0 * v);
    for chunk in chunks {
        for (sum, v) in sums.iter_mut().zip(chunk) {
            *sum += 0.0 * v;
        }
    }
    sums.iter().sum::<f64>() + rest == 0.0
}

/// Eigenvalues of the row-major `n × n` matrix in `a` (destroyed: it holds the quasi-triangular
/// remains on return).
///
/// Eigenvalue `i` is `out_re[i] + i·out_im[i]`; complex conjugate pairs are adjacent with the
/// positive imaginary part first; the order is otherwise the deflation order (no sorting).
/// Allocation-free. Returns the number of QR sweeps used.
///
/// # Errors
/// [`EigError::Dimension`] when `a.len() != n²` or an output is shorter than `n`;
/// [`EigError::NonFinite`] for NaN/∞ entries; [`EigError::NoConvergence`] when the sweep cap
/// [`max_sweeps`] is hit (the outputs are then partly filled and must not be used).
pub fn eigenvalues_in_place(
    a: &mut [f64],
    n: usize,
    out_re: &mut [f64],
    out_im: &mut [f64],
) -> Result<usize, EigError> {
    eigenvalues_in_place_with_cap(a, n, out_re, out_im, max_sweeps(n))
}

/// [`eigenvalues_in_place`] with an explicit total QR sweep cap instead of [`max_sweeps`].
///
/// # Errors
/// As [`eigenvalues_in_place`].
pub fn eigenvalues_in_place_with_cap(
    a: &mut [f64],
    n: usize,
    out_re: &mut [f64],
    out_im: &mut [f64],
    max_sweeps: usize,
) -> Result<usize, EigError> {
    if a.len() != n * n || out_re.len() < n || out_im.len() < n {
        return Err(EigError::Dimension { n, matrix_len: a.len(), out_re_len: out_re.len(), out_im_len: out_im.len() });
    }
    if !all_finite(a) {
        return Err(EigError::NonFinite);
    }
    at_order!(n, kernel(a, n, out_re, out_im, max_sweeps, None))
}

/// The three stages. `N` is the order when it is fixed at compile time (the orders of
/// `at_order!`) and 0 for any order `n`: a constant order lets the compiler fold the
/// index arithmetic and unroll the loops (balancing and reduction in ≈ 40 % of the
/// instructions). With `keep`, the balancing scales, the reflectors of `Q` and the Hessenberg
/// form are kept for eigenvectors (the same operations on `a`, so the same eigenvalues to the
/// bit).
#[inline(always)]
fn kernel<const N: usize>(
    a: &mut [f64],
    n: usize,
    out_re: &mut [f64],
    out_im: &mut [f64],
    max_sweeps: usize,
    mut keep: Option<&mut Reduction>,
) -> Result<usize, EigError> {
    balance::balance::<N>(a, n, keep.as_deref_mut().map(|k| &mut k.scale[..]));
    hessenberg::reduce_to_hessenberg::<N>(a, n, out_re, out_im, keep.as_deref_mut().map(|k| &mut k.reflectors[..]));
    if let Some(k) = keep {
        k.h.copy_from_slice(a);
    }
    francis::francis_eigenvalues::<N>(a, n, out_re, out_im, max_sweeps)
}

/// Eigenvalues of a real square matrix (as [`eigenvalues`], the same values to the bit) and its
/// eigenvector solver, both from ONE balancing + Hessenberg reduction (§F5: the lag-state
/// solver needs both at every speed). Allocates its buffers; [`RealEigenWorkspace::solve`] is
/// the same computation in reused buffers.
///
/// # Errors
/// As [`eigenvalues`].
pub fn eigenvalues_and_vectors(a: &DMatrix<f64>) -> Result<(Vec<Complex<f64>>, HessenbergVectors), EigError> {
    let mut work = RealEigenWorkspace::default();
    work.solve(a)?;
    Ok((work.values, work.vectors))
}

/// The buffers of [`eigenvalues_and_vectors`], kept between calls: the matrix copy, the
/// eigenvalues and the eigenvector solver (its Hessenberg form, reflectors and scales), so that
/// repeated solves of one order allocate nothing.
pub struct RealEigenWorkspace {
    buf: Vec<f64>,
    re: Vec<f64>,
    im: Vec<f64>,
    values: Vec<Complex<f64>>,
    vectors: HessenbergVectors,
}

impl Default for RealEigenWorkspace {
    fn default() -> Self {
        RealEigenWorkspace { buf: Vec::new(), re: Vec::new(), im: Vec::new(), values: Vec::new(), vectors: HessenbergVectors::real(0) }
    }
}

impl RealEigenWorkspace {
    /// [`eigenvalues_and_vectors`] of `a` in these buffers (the same values and vectors to the
    /// bit); both results borrow the workspace until the next solve.
    ///
    /// # Errors
    /// As [`eigenvalues`].
    pub fn solve(&mut self, a: &DMatrix<f64>) -> Result<(&[Complex<f64>], &HessenbergVectors), EigError> {
        let n = a.nrows();
        if a.ncols() != n {
            return Err(EigError::Dimension { n, matrix_len: a.len(), out_re_len: n, out_im_len: n });
        }
        if !all_finite(a.as_slice()) {
            return Err(EigError::NonFinite);
        }
        // nalgebra is column-major: the row-major buffer is its transpose.
        self.buf.resize(n * n, 0.0);
        if n > 0 {
            for (j, column) in a.as_slice().chunks_exact(n).enumerate() {
                for (row, &v) in self.buf.chunks_exact_mut(n).zip(column) {
                    row[j] = v;
                }
            }
        }
        self.re.resize(n, 0.0);
        self.im.resize(n, 0.0);
        let (buf, re, im) = (&mut self.buf[..], &mut self.re[..], &mut self.im[..]);
        let keep = self.vectors.refill(n);
        let cap = max_sweeps(n);
        at_order!(n, kernel(buf, n, re, im, cap, Some(keep)))?;
        self.vectors.filled();
        self.values.clear();
        self.values.extend(self.re.iter().zip(&self.im).map(|(&r, &i)| Complex::new(r, i)));
        Ok((&self.values, &self.vectors))
    }
}

/// Eigenvalues of a square matrix (convenience wrapper of [`eigenvalues_in_place`]; allocates).
///
/// # Errors
/// As [`eigenvalues_in_place`]; a non-square matrix is [`EigError::Dimension`].
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>, EigError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(EigError::Dimension { n, matrix_len: a.len(), out_re_len: n, out_im_len: n });
    }
    // nalgebra is column-major: the transpose's storage is the row-major buffer (and Aᵀ has the
    // same eigenvalues anyway).
    let mut buf: Vec<f64> = a.transpose().as_slice().to_vec();
    let mut re = vec![0.0; n];
    let mut im = vec![0.0; n];
    eigenvalues_in_place(&mut buf, n, &mut re, &mut im)?;
    Ok(re.into_iter().zip(im).map(|(r, i)| Complex::new(r, i)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The kernel at order `N` fixed and at order 0 (every loop bound at run time), with the
    /// reduction kept: eigenvalues, the quasi-triangular remains, balancing scales, reflectors
    /// and `H`, as bit patterns.
    fn run<const N: usize>(a: &[f64], n: usize) -> Vec<u64> {
        let (mut a, mut re, mut im, mut keep) = (a.to_vec(), vec![0.0; n], vec![0.0; n], Reduction::new(n));
        kernel::<N>(&mut a, n, &mut re, &mut im, max_sweeps(n), Some(&mut keep)).unwrap();
        [a, re, im, keep.scale, keep.reflectors, keep.h].concat().iter().map(|v| v.to_bits()).collect()
    }

    /// The fixed orders unroll every step at compile time; the same operations in the same order
    /// as the run-time order must give the same bits — on badly scaled matrices (balancing
    /// rescales) with zero columns below the diagonal (skipped reflectors).
    #[test]
    fn fixed_orders_give_the_run_time_order_s_bits() {
        let mut rng = ChaCha8Rng::seed_from_u64(10);
        for trial in 0..20 {
            for (n, fixed) in [(6, run::<6> as fn(&[f64], usize) -> Vec<u64>), (12, run::<12>), (24, run::<24>)] {
                let d: Vec<f64> = (0..n).map(|_| 10f64.powf(rng.gen_range(-4.0..4.0))).collect();
                let mut a: Vec<f64> = (0..n * n).map(|k| rng.gen_range(-1.0..1.0) * d[k / n] / d[k % n]).collect();
                if trial % 4 == 1 {
                    (1..n).for_each(|i| a[i * n] = 0.0);
                }
                assert_eq!(fixed(&a, n), run::<0>(&a, n), "order {n}, trial {trial}");
            }
        }
    }
}
