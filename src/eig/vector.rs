//! Right eigenvectors by complex inverse iteration (for MAC tracking, §F5).
//!
//! `(A − λ I) w = v` is solved with one LU factorisation (partial pivoting); pivots below
//! `ε ‖A‖₁` are replaced by `ε ‖A‖₁` (LAPACK `hsein`'s device), so an exact eigenvalue does not
//! make the factorisation fail — it makes `w` huge, dominated by the wanted eigenvector. A few
//! steps from up to three start vectors, each accepted by its residual.

use nalgebra::{Complex, DMatrix, DVector};

/// A complex eigenvector.
type Vector = DVector<Complex<f64>>;

/// Inverse-iteration steps per start vector (one or two are normally enough).
const MAX_STEPS: usize = 4;
/// Start vectors tried before giving up.
const MAX_STARTS: usize = 3;
/// Most inverse-iteration solves one eigenvector may take (every start vector, every step).
pub const INVERSE_ITERATION_CAP: usize = MAX_STEPS * MAX_STARTS;
/// Accepted relative residual `‖A v − λ v‖₂ / ‖A‖₁` for a unit `v`. Between the `√ε ≈ 1.5e-8`
/// accuracy of an eigenvalue of a defective (Jordan) pair, where no vector has a smaller
/// residual, and a shift that is plainly not an eigenvalue.
const RESIDUAL_TOL: f64 = 1e-6;

/// Right eigenvector of `a` for the eigenvalue `lambda` (as returned by
/// [`eigenvalues`](super::eigenvalues)), by bounded complex inverse iteration.
///
/// Normalised to unit 2-norm with its largest-modulus component real and positive (a fixed
/// phase, so vectors at neighbouring speeds compare directly; MAC is phase-free anyway).
/// Returns `None` for a non-square or non-finite input, or when no start vector reaches the
/// residual `1e-6 ‖A‖₁` within the step cap (i.e. `lambda` is not an eigenvalue of `a`).
pub fn eigenvector(a: &DMatrix<f64>, lambda: Complex<f64>) -> Option<DVector<Complex<f64>>> {
    let (lu, norm) = factor(a, lambda)?;
    let a = a.map(|x| Complex::new(x, 0.0));
    iterate(&lu, norm, |v| residual(&a, a.nrows(), lambda, v, false), |v| lu.solve(v)).map(fix_phase)
}

/// A matrix reduced once to upper Hessenberg form `H = Qᴴ B Q` (`Q` unitary) of `B = D⁻¹ A D`
/// (`D` the power-of-two balancing of a real `A`, the identity for a complex one), so that each
/// eigenvector costs `O(n²)` instead of a dense `O(n³)` factorisation: `B − λI` becomes
/// `Q (H − λI) Qᴴ`, whose LU has one subdiagonal (LAPACK `hsein`'s route), and a vector `y` of
/// `H` is `D Q y` for `A` (`D⁻¹ Q y` for `Aᵀ`). Same start vectors, pivot floor, step cap and
/// residual test (`‖·‖₂` is unitarily invariant) as [`eigenvector`], relative to `‖A‖₁` of the
/// complex matrix or `‖H‖₁` of the balanced real one (the matrix its eigenvalues came from).
pub struct HessenbergVectors {
    q: Basis,
    h: DMatrix<Complex<f64>>,
    norm: f64,
}

/// The map `y ↦ x` from a vector of `H` to one of the reduced matrix.
enum Basis {
    /// `x = Q y` (complex matrices).
    Complex(DMatrix<Complex<f64>>),
    /// `x = D Q y` (`D⁻¹ Q y` for `Aᵀ`) with a real `Q` kept as its reflectors (real matrices).
    Real { reflectors: Vec<f64>, scale: Vec<f64> },
}

/// What [`super::eigenvalues_and_vectors`] keeps of its reduction (row-major buffers): the
/// balancing scales, the Householder reflectors of `Q` and the Hessenberg form.
pub(crate) struct Reduction {
    pub(crate) scale: Vec<f64>,
    pub(crate) reflectors: Vec<f64>,
    pub(crate) h: Vec<f64>,
}

impl Reduction {
    /// Unit scales, no reflectors yet, `H` to be filled.
    pub(crate) fn new(n: usize) -> Self {
        Reduction { scale: vec![1.0; n], reflectors: vec![0.0; n * n], h: vec![0.0; n * n] }
    }
}

impl HessenbergVectors {
    /// The vectors of a real matrix from its kept reduction.
    pub(crate) fn from_reduction(r: Reduction) -> Self {
        let n = r.scale.len();
        let complexify = |m: &[f64]| DMatrix::from_fn(n, n, |i, j| Complex::new(m[i * n + j], 0.0));
        let norm = one_norm((0..n).map(|j| (0..n).map(|i| r.h[i * n + j].abs()).sum()));
        HessenbergVectors { q: Basis::Real { reflectors: r.reflectors, scale: r.scale }, h: complexify(&r.h), norm }
    }

    /// Reduces a complex square matrix (right eigenvectors only); `None` for a non-square,
    /// empty or non-finite one.
    pub fn complex(a: &DMatrix<Complex<f64>>) -> Option<Self> {
        if a.nrows() == 0 || a.ncols() != a.nrows() || a.iter().any(|v| !(v.re.is_finite() && v.im.is_finite())) {
            return None;
        }
        let (q, h) = super::complex_hessenberg(a.clone());
        Some(HessenbergVectors { q: Basis::Complex(q), h, norm: one_norm(a.column_iter().map(|c| c.iter().map(|v| v.norm()).sum())) })
    }

    /// Every eigenvalue of `A` (complex Hessenberg QR, [`super::hessenberg_eigenvalues`]);
    /// `None` when more than `max_iterations` QR steps are needed.
    pub fn eigenvalues(&self, max_iterations: usize) -> Option<Vec<Complex<f64>>> {
        super::hessenberg_eigenvalues(&mut self.h.clone(), max_iterations)
    }

    /// The right eigenvector of `A` for `lambda`, normalised as in [`eigenvector`]; `None`
    /// when it does not converge.
    pub fn right(&self, lambda: Complex<f64>) -> Option<DVector<Complex<f64>>> {
        let (lu, norm) = self.factor(lambda)?;
        let right = iterate(&lu, norm, |y| residual(&self.h, 1, lambda, y, false), |y| lu.solve(y))?;
        Some(self.original(right, false))
    }

    /// `D Q y` (or `D⁻¹ Q y` for a vector of `Aᵀ`), at unit norm and with the phase fixed.
    fn original(&self, y: Vector, transposed: bool) -> Vector {
        match &self.q {
            Basis::Complex(q) => fix_phase(q * y),
            Basis::Real { reflectors, scale } => {
                let mut x = y;
                super::hessenberg::apply_reflectors(reflectors, scale.len(), x.as_mut_slice());
                for (xi, &d) in x.iter_mut().zip(scale) {
                    *xi *= if transposed { 1.0 / d } else { d };
                }
                let norm = x.norm();
                fix_phase(x / Complex::new(norm, 0.0))
            }
        }
    }

    /// `H − λI` factored, with the tolerance scale `max(norm, |λ|)` (`norm` as in the type's doc).
    fn factor(&self, lambda: Complex<f64>) -> Option<(ShiftedLu, f64)> {
        if !lambda.re.is_finite() || !lambda.im.is_finite() {
            return None;
        }
        let norm = self.norm.max(lambda.norm());
        Some((ShiftedLu::new(&self.h, 1, lambda, f64::EPSILON * norm), norm))
    }

    /// The right eigenvector `v` of `A` for `lambda` and the right eigenvector `u` of `Aᵀ` for
    /// the same `lambda` (the conjugate of the left eigenvector: `uᵀ A = λ uᵀ`), from one
    /// factorisation of `H − λI`, normalised as in [`eigenvector`]. `None` when the right one
    /// does not converge; the left one is `None` alone when only it does not.
    /// (For a real `A`, made by [`super::eigenvalues_and_vectors`].)
    pub fn pair(&self, lambda: Complex<f64>) -> Option<(Vector, Option<Vector>)> {
        let (lu, norm) = self.factor(lambda)?;
        let right = iterate(&lu, norm, |y| residual(&self.h, 1, lambda, y, false), |y| lu.solve(y))?;
        // Aᵀ = D⁻¹ Q Hᵀ Qᵀ D for a real Q: the left vector of A is D⁻¹ Q times that of H.
        let left = iterate(&lu, norm, |w| residual(&self.h, 1, lambda, w, true), |w| lu.solve_transposed(w));
        Some((self.original(right, false), left.map(|w| self.original(w, true))))
    }
}

/// `max(‖A‖₁, …)` from the column sums, at least the smallest positive f64.
fn one_norm(column_sums: impl Iterator<Item = f64>) -> f64 {
    column_sums.fold(0.0, f64::max).max(f64::MIN_POSITIVE)
}

/// `A − λ I` factored, with the norm `max(‖A‖₁, |λ|)` that scales the tolerances.
fn factor(a: &DMatrix<f64>, lambda: Complex<f64>) -> Option<(ShiftedLu, f64)> {
    let n = a.nrows();
    if n == 0 || a.ncols() != n || !lambda.re.is_finite() || !lambda.im.is_finite() {
        return None;
    }
    if a.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let norm = one_norm(a.column_iter().map(|c| c.iter().map(|v| v.abs()).sum())).max(lambda.norm());
    Some((ShiftedLu::new(&a.map(|x| Complex::new(x, 0.0)), n, lambda, f64::EPSILON * norm), norm))
}

/// Inverse iteration with `solve` from each start vector until `residual` is small (unit
/// 2-norm, phase not fixed).
fn iterate(
    lu: &ShiftedLu,
    norm: f64,
    residual: impl Fn(&DVector<Complex<f64>>) -> f64,
    solve: impl Fn(&DVector<Complex<f64>>) -> DVector<Complex<f64>>,
) -> Option<DVector<Complex<f64>>> {
    for start in 0..MAX_STARTS {
        let mut v = start_vector(lu.n, start);
        for _ in 0..MAX_STEPS {
            let w = solve(&v);
            let w_norm = w.norm();
            if !w_norm.is_finite() || w_norm == 0.0 {
                break;
            }
            v = w / Complex::new(w_norm, 0.0);
            if residual(&v) <= RESIDUAL_TOL * norm {
                return Some(v);
            }
        }
    }
    None
}

/// `‖A v − λ v‖₂` (or `‖Aᵀ v − λ v‖₂`) for an `A` with `lower` nonzero subdiagonals.
fn residual(a: &DMatrix<Complex<f64>>, lower: usize, lambda: Complex<f64>, v: &DVector<Complex<f64>>, transposed: bool) -> f64 {
    let n = a.nrows();
    (0..n)
        .map(|i| {
            let mut sum = -lambda * v[i];
            if transposed {
                for j in 0..n.min(i + lower + 1) {
                    sum += v[j] * a[(j, i)];
                }
            } else {
                for j in i.saturating_sub(lower)..n {
                    sum += v[j] * a[(i, j)];
                }
            }
            sum.norm_sqr()
        })
        .sum::<f64>()
        .sqrt()
}

/// Deterministic, mutually independent start vectors.
fn start_vector(n: usize, start: usize) -> DVector<Complex<f64>> {
    DVector::from_fn(n, |i, _| match start {
        0 => Complex::new(1.0, 0.0),
        1 => Complex::new(if i % 2 == 0 { 1.0 } else { -1.0 }, 0.5),
        _ => Complex::new(1.0 / (i as f64 + 1.0), (i as f64 * 0.7).sin()),
    })
}

/// Scales `v` so that its largest-modulus component is real and positive.
/// The largest component is found by `|z|²` (no `hypot` per component: `v` has unit norm,
/// so `|z|² ≤ 1` cannot overflow, and the largest `|z|² ≥ 1/n` is far from underflow).
fn fix_phase(v: DVector<Complex<f64>>) -> DVector<Complex<f64>> {
    let (mut big, mut big_sqr) = (Complex::new(0.0, 0.0), 0.0);
    for z in v.iter() {
        let sqr = z.norm_sqr();
        if sqr > big_sqr {
            (big, big_sqr) = (*z, sqr);
        }
    }
    let phase = big.conj() / big.norm();
    v * phase
}

/// LU factors of `A − λ I` with row pivoting (row-major, unit lower triangle implied).
struct ShiftedLu {
    n: usize,
    lu: Vec<Complex<f64>>,
    perm: Vec<usize>,
}

impl ShiftedLu {
    /// Factors `A − λI` for an `A` with `lower` nonzero subdiagonals (1: Hessenberg, `O(n²)`;
    /// `n`: dense). Partial pivoting keeps the band: only rows `k..=k + lower` can hold a
    /// nonzero in column `k` at step `k`.
    fn new(a: &DMatrix<Complex<f64>>, lower: usize, lambda: Complex<f64>, tiny_pivot: f64) -> Self {
        let n = a.nrows();
        // nalgebra is column-major: the transpose's storage is the row-major buffer.
        let mut lu: Vec<Complex<f64>> = a.transpose().as_slice().to_vec();
        for i in 0..n {
            lu[i * n + i] -= lambda;
        }
        let mut perm: Vec<usize> = (0..n).collect();
        for k in 0..n {
            let rows = k..n.min(k + lower + 1);
            let pivot_row = rows.clone().max_by(|&x, &y| lu[x * n + k].l1_norm().total_cmp(&lu[y * n + k].l1_norm())).unwrap_or(k);
            if pivot_row != k {
                for j in 0..n {
                    lu.swap(k * n + j, pivot_row * n + j);
                }
                perm.swap(k, pivot_row);
            }
            if lu[k * n + k].l1_norm() < tiny_pivot {
                lu[k * n + k] = Complex::new(tiny_pivot, 0.0);
            }
            let pivot = lu[k * n + k];
            for i in rows.skip(1) {
                let l = lu[i * n + k] / pivot;
                lu[i * n + k] = l;
                for j in k + 1..n {
                    let u = lu[k * n + j];
                    lu[i * n + j] -= l * u;
                }
            }
        }
        ShiftedLu { n, lu, perm }
    }

    fn solve(&self, b: &DVector<Complex<f64>>) -> DVector<Complex<f64>> {
        let n = self.n;
        let mut x: Vec<Complex<f64>> = self.perm.iter().map(|&p| b[p]).collect();
        for i in 0..n {
            for j in 0..i {
                let l = self.lu[i * n + j];
                x[i] = x[i] - l * x[j];
            }
        }
        for i in (0..n).rev() {
            for j in i + 1..n {
                let u = self.lu[i * n + j];
                x[i] = x[i] - u * x[j];
            }
            x[i] /= self.lu[i * n + i];
        }
        DVector::from_vec(x)
    }

    /// Solves `(A − λI)ᵀ x = b` with the same factors: `P(A − λI) = LU`, so
    /// `(A − λI)ᵀ = Uᵀ Lᵀ P` (forward with `Uᵀ`, back with `Lᵀ`, then undo the permutation).
    fn solve_transposed(&self, b: &DVector<Complex<f64>>) -> DVector<Complex<f64>> {
        let n = self.n;
        let mut y: Vec<Complex<f64>> = b.iter().copied().collect();
        for i in 0..n {
            for j in 0..i {
                let u = self.lu[j * n + i];
                y[i] = y[i] - u * y[j];
            }
            y[i] /= self.lu[i * n + i];
        }
        for i in (0..n).rev() {
            for j in i + 1..n {
                let l = self.lu[j * n + i];
                y[i] = y[i] - l * y[j];
            }
        }
        let mut x = vec![Complex::new(0.0, 0.0); n];
        for (k, &p) in self.perm.iter().enumerate() {
            x[p] = y[k];
        }
        DVector::from_vec(x)
    }
}
