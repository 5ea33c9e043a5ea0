//! Right eigenvectors by complex inverse iteration (for MAC tracking, §F5).
//!
//! `(A − λ I) w = v` is solved with one LU factorisation (partial pivoting); pivots below
//! `ε ‖A‖₁` are replaced by `ε ‖A‖₁` (LAPACK `hsein`'s device), so an exact eigenvalue does not
//! make the factorisation fail — it makes `w` huge, dominated by the wanted eigenvector. A few
//! steps from up to three start vectors, each accepted by its residual. The iteration works in
//! one `n`-vector buffer per eigenvector and reads the matrix in place (no copy, no transpose).

use super::lu::{Entry, LuBuffers, ShiftedLu};
use std::cell::Cell;
use nalgebra::{Complex, DMatrix, DVector, DVectorView};

/// Complex f64.
type C = Complex<f64>;
/// A complex eigenvector.
type Vector = DVector<C>;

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
pub fn eigenvector(a: &DMatrix<f64>, lambda: C) -> Option<Vector> {
    let n = a.nrows();
    if n == 0 || a.ncols() != n || !is_finite(lambda) || a.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let norm = one_norm(a.column_iter().map(|c| c.iter().map(|v| v.abs()).sum())).max(lambda.norm());
    let entry = |i: usize, j: usize| a[(i, j)];
    let lu = ShiftedLu::<0>::new(n, n, entry, lambda, f64::EPSILON * norm);
    let mut v = vec![C::new(0.0, 0.0); n];
    iterate(&mut v, norm, |x| lu.solve(x), |x| residual(n, entry, lambda, x, false)).then(|| {
        let mut v = DVector::from_vec(v);
        fix_phase(&mut v);
        v
    })
}

/// A matrix reduced once to upper Hessenberg form `H = Qᴴ B Q` (`Q` unitary) of `B = D⁻¹ A D`
/// (`D` the power-of-two balancing of a real `A`, the identity for a complex one), so that each
/// eigenvector costs `O(n²)` instead of a dense `O(n³)` factorisation: `B − λI` becomes
/// `Q (H − λI) Qᴴ`, whose LU has one subdiagonal (LAPACK `hsein`'s route), and a vector `y` of
/// `H` is `D Q y` for `A` (`D⁻¹ Q y` for `Aᵀ`). Same start vectors, pivot floor, step cap and
/// residual test (`‖·‖₂` is unitarily invariant) as [`eigenvector`], relative to `‖A‖₁` of the
/// complex matrix or `‖H‖₁` of the balanced real one (the matrix its eigenvalues came from).
pub struct HessenbergVectors {
    form: Form,
    norm: f64,
    /// The factorisation's buffers, kept from one eigenvalue to the next.
    spare: Cell<LuBuffers>,
}

/// `H` and the map `y ↦ x` from a vector of `H` to one of the reduced matrix.
enum Form {
    /// `x = Q y` (complex matrices).
    Complex { q: DMatrix<C>, h: DMatrix<C> },
    /// `x = D Q y` (`D⁻¹ Q y` for `Aᵀ`) with a real `Q` kept as its reflectors and a real
    /// row-major `H` (real matrices).
    Real(Reduction),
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
    /// A real solver for order `n`, to be filled through [`Self::refill`] and [`Self::filled`].
    pub(crate) fn real(n: usize) -> Self {
        HessenbergVectors { form: Form::Real(Reduction::new(n)), norm: f64::MIN_POSITIVE, spare: Cell::default() }
    }

    /// The reduction to refill for a real matrix of order `n`: unit scales, no reflectors (as
    /// [`Reduction::new`], reusing the buffers).
    pub(crate) fn refill(&mut self, n: usize) -> &mut Reduction {
        match &mut self.form {
            Form::Real(r) if r.scale.len() == n => {
                r.scale.fill(1.0);
                r.reflectors.fill(0.0);
            }
            form => *form = Form::Real(Reduction::new(n)),
        }
        match &mut self.form {
            Form::Real(r) => r,
            Form::Complex { .. } => unreachable!("set to real just above"),
        }
    }

    /// Takes the refilled reduction into use (sets the tolerance scale `‖H‖₁`).
    pub(crate) fn filled(&mut self) {
        if let Form::Real(r) = &self.form {
            let (n, h) = (r.scale.len(), &r.h);
            // Column sums over the Hessenberg part (the zeros below it add nothing).
            self.norm = one_norm((0..n).map(|j| (0..n.min(j + 2)).map(|i| h[i * n + j].abs()).sum()));
        }
    }

    /// Reduces a complex square matrix (right eigenvectors only); `None` for a non-square,
    /// empty or non-finite one.
    pub fn complex(a: &DMatrix<C>) -> Option<Self> {
        if a.nrows() == 0 || a.ncols() != a.nrows() || a.iter().any(|v| !is_finite(*v)) {
            return None;
        }
        let (q, h) = super::complex_hessenberg(a.clone());
        Some(HessenbergVectors { form: Form::Complex { q, h }, norm: one_norm(a.column_iter().map(|c| c.iter().map(|v| v.norm()).sum())), spare: Cell::default() })
    }

    /// Every eigenvalue of `A` (complex Hessenberg QR, [`super::hessenberg_eigenvalues`]);
    /// `None` when more than `max_iterations` QR steps are needed.
    pub fn eigenvalues(&self, max_iterations: usize) -> Option<Vec<C>> {
        let mut h = match &self.form {
            Form::Complex { h, .. } => h.clone(),
            Form::Real(Reduction { h, scale, .. }) => {
                let n = scale.len();
                DMatrix::from_fn(n, n, |i, j| C::new(h[i * n + j], 0.0))
            }
        };
        super::hessenberg_eigenvalues(&mut h, max_iterations)
    }

    /// The right eigenvector of `A` for `lambda`, normalised as in [`eigenvector`]; `None`
    /// when it does not converge.
    pub fn right(&self, lambda: C) -> Option<Vector> {
        self.vectors(lambda, false).map(|(v, _)| v)
    }

    /// The right eigenvector `v` of `A` for `lambda` and the right eigenvector `u` of `Aᵀ` for
    /// the same `lambda` (the conjugate of the left eigenvector: `uᵀ A = λ uᵀ`), from one
    /// factorisation of `H − λI`, normalised as in [`eigenvector`]. `None` when the right one
    /// does not converge; the left one is `None` alone when only it does not.
    /// (For a real `A`, made by [`super::eigenvalues_and_vectors`].)
    pub fn pair(&self, lambda: C) -> Option<(Vector, Option<Vector>)> {
        self.vectors(lambda, true)
    }

    /// The right vector and, with `left`, the vector of `Aᵀ` (`None` without `left`).
    fn vectors(&self, lambda: C, left: bool) -> Option<(Vector, Option<Vector>)> {
        if !is_finite(lambda) {
            return None;
        }
        match &self.form {
            // The orders the screen and the core use most get a compile-time `N` (as the
            // eigenvalue kernel), which folds the index arithmetic of every loop below.
            Form::Real(Reduction { h, scale, .. }) => at_order!(scale.len(), real_vectors(self, h, scale.len(), lambda, left)),
            Form::Complex { h, .. } => self.vectors_of::<0, _>(h.nrows(), |i, j| h[(i, j)], lambda, left),
        }
    }

    /// [`Self::vectors`] with `H` read through `entry`: `H − λI` factored once, with the
    /// tolerance scale `max(norm, |λ|)` (`norm` as in the type's doc). `N`: the order if fixed
    /// at compile time, else 0 and the order is `n`.
    fn vectors_of<const N: usize, E: Entry>(&self, n: usize, entry: impl Fn(usize, usize) -> E + Copy, lambda: C, left: bool) -> Option<(Vector, Option<Vector>)> {
        let n = if N == 0 { n } else { N };
        let norm = self.norm.max(lambda.norm());
        let lu = ShiftedLu::<N>::new_in(self.spare.take(), n, 1, entry, lambda, f64::EPSILON * norm);
        let mut v = vec![C::new(0.0, 0.0); n];
        let found = iterate(&mut v, norm, |y| lu.solve(y), |y| residual(1, entry, lambda, y, false)).then(|| {
            let right = self.original::<N>(&v, false);
            // Aᵀ = D⁻¹ Q Hᵀ Qᵀ D for a real Q: the left vector of A is D⁻¹ Q times that of H.
            let left = (left && iterate(&mut v, norm, |w| lu.solve_transposed(w), |w| residual(1, entry, lambda, w, true))).then(|| self.original::<N>(&v, true));
            (right, left)
        });
        self.spare.set(lu.into_buffers());
        found
    }

    /// `D Q y` (or `D⁻¹ Q y` for a vector of `Aᵀ`), at unit norm and with the phase fixed
    /// (`N` as in [`Self::vectors_of`]).
    fn original<const N: usize>(&self, y: &[C], transposed: bool) -> Vector {
        let mut x = match &self.form {
            Form::Complex { q, .. } => q * DVectorView::from_slice(y, y.len()),
            Form::Real(Reduction { reflectors, scale, .. }) => {
                let mut x = DVector::from_column_slice(y);
                super::hessenberg::apply_reflectors::<N>(reflectors, scale.len(), x.as_mut_slice());
                for (xi, &d) in x.iter_mut().zip(scale) {
                    *xi *= if transposed { 1.0 / d } else { d };
                }
                let norm = C::new(x.norm(), 0.0);
                for xi in x.iter_mut() {
                    *xi = *xi / norm;
                }
                x
            }
        };
        fix_phase(&mut x);
        x
    }
}

/// [`HessenbergVectors::vectors_of`] of `solver` for its real row-major `h`; `N` as there.
fn real_vectors<const N: usize>(solver: &HessenbergVectors, h: &[f64], n_dyn: usize, lambda: C, left: bool) -> Option<(Vector, Option<Vector>)> {
    let n = if N == 0 { n_dyn } else { N };
    solver.vectors_of::<N, _>(n, |i, j| h[i * n + j], lambda, left)
}

/// Whether both parts are finite.
pub(super) fn is_finite(z: C) -> bool {
    z.re.is_finite() && z.im.is_finite()
}

/// `max(‖A‖₁, …)` from the column sums, at least the smallest positive f64.
pub(super) fn one_norm(column_sums: impl Iterator<Item = f64>) -> f64 {
    column_sums.fold(0.0, f64::max).max(f64::MIN_POSITIVE)
}

/// Inverse iteration in `v` with `solve` (in place) from each start vector until `residual` is
/// small; on success `v` holds the vector at unit 2-norm (phase not fixed).
fn iterate(v: &mut [C], norm: f64, solve: impl Fn(&mut [C]), residual: impl Fn(&[C]) -> f64) -> bool {
    for start in 0..MAX_STARTS {
        start_vector(v, start);
        for _ in 0..MAX_STEPS {
            solve(v);
            let w_norm = DVectorView::from_slice(v, v.len()).norm();
            if !w_norm.is_finite() || w_norm == 0.0 {
                break;
            }
            let w_norm = C::new(w_norm, 0.0);
            for z in v.iter_mut() {
                *z = *z / w_norm;
            }
            if residual(v) <= RESIDUAL_TOL * norm {
                return true;
            }
        }
    }
    false
}

/// `‖A v − λ v‖₂` (or `‖Aᵀ v − λ v‖₂`) for an `A` (read through `entry`) with `lower` nonzero
/// subdiagonals.
fn residual<E: Entry>(lower: usize, entry: impl Fn(usize, usize) -> E, lambda: C, v: &[C], transposed: bool) -> f64 {
    let n = v.len();
    (0..n)
        .map(|i| {
            let mut sum = -lambda * v[i];
            if transposed {
                for (j, &vj) in v.iter().enumerate().take(n.min(i + lower + 1)) {
                    sum += entry(j, i).times(vj);
                }
            } else {
                for (j, &vj) in v.iter().enumerate().skip(i.saturating_sub(lower)) {
                    sum += entry(i, j).times(vj);
                }
            }
            sum.norm_sqr()
        })
        .sum::<f64>()
        .sqrt()
}

/// Deterministic, mutually independent start vectors.
fn start_vector(v: &mut [C], start: usize) {
    for (i, z) in v.iter_mut().enumerate() {
        *z = match start {
            0 => C::new(1.0, 0.0),
            1 => C::new(if i % 2 == 0 { 1.0 } else { -1.0 }, 0.5),
            _ => C::new(1.0 / (i as f64 + 1.0), (i as f64 * 0.7).sin()),
        };
    }
}

/// Scales `v` so that its largest-modulus component is real and positive.
/// The largest component is found by `|z|²` (no `hypot` per component: `v` has unit norm,
/// so `|z|² ≤ 1` cannot overflow, and the largest `|z|² ≥ 1/n` is far from underflow).
pub(super) fn fix_phase(v: &mut Vector) {
    let (mut big, mut big_sqr) = (C::new(0.0, 0.0), 0.0);
    for z in v.iter() {
        let sqr = z.norm_sqr();
        if sqr > big_sqr {
            (big, big_sqr) = (*z, sqr);
        }
    }
    let phase = big.conj() / big.norm();
    for z in v.iter_mut() {
        *z = *z * phase;
    }
}
