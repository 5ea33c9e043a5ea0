//! Householder reduction to upper Hessenberg form (EISPACK `orthes`; the reflectors are kept
//! only on request, for eigenvectors: [`apply_reflectors`] maps a vector of `H` back).
//!
//! Step `m` annihilates column `m − 1` below the subdiagonal with the reflector
//! `P = I − u uᵀ / h`, `h = ½ uᵀu`, applied from both sides (`A ← P A P`). The reflector is
//! kept in caller-provided scratch (the eigenvalue outputs, not yet in use), so the reduction
//! allocates nothing.

use super::sign;
use nalgebra::Complex;

/// Reduces the row-major `n × n` matrix `a` in place to upper Hessenberg form (orthogonal
/// similarity; eigenvalues unchanged). Entries below the subdiagonal are set to exactly zero.
/// `u` and `f` (length `≥ n`) are scratch: contiguous copies of the reflector and of the
/// row/column products, so that the inner loops run over contiguous row slices.
/// With `kept` (row-major `n × n`, zero on entry) step `m`'s reflector is stored in row `m`:
/// `u` in columns `m..n`, `1/h` in column `m − 1` (a skipped step leaves `P = I`: all zero).
/// `N`: the order if fixed at compile time (at most [`MAX_FIXED_ORDER`]), else 0 and the order
/// is `n_dyn`. A fixed order runs every step with its `m` fixed too, so that each loop has a
/// constant length: unrolled, without bounds checks.
pub(crate) fn reduce_to_hessenberg<const N: usize>(a: &mut [f64], n_dyn: usize, u: &mut [f64], f: &mut [f64], mut kept: Option<&mut [f64]>) {
    if N == 0 {
        for m in 1..n_dyn.saturating_sub(1) {
            step::<0, 0>(a, n_dyn, m, u, f, kept.as_deref_mut());
        }
        return;
    }
    const { assert!(N <= MAX_FIXED_ORDER) };
    macro_rules! steps {
        ($($m:literal)*) => { $( if $m + 1 < N { step::<N, $m>(a, N, $m, u, f, kept.as_deref_mut()); } )* };
    }
    steps!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22);
}

/// The largest order [`reduce_to_hessenberg`] takes fixed at compile time.
pub(crate) const MAX_FIXED_ORDER: usize = 24;

/// Step `m` (`M` when `N` is fixed, else `m_dyn` of the order `n_dyn`): the reflector `P` of
/// column `m − 1`, then `A ← P A P`.
#[inline(always)]
fn step<const N: usize, const M: usize>(a: &mut [f64], n_dyn: usize, m_dyn: usize, u: &mut [f64], f: &mut [f64], kept: Option<&mut [f64]>) {
    let (n, m) = if N == 0 { (n_dyn, m_dyn) } else { (N, M) };
    let col = m - 1;
    // The exact lengths, so that the compiler can see indices in range; `u[0]`, `f[0]` are row m's.
    let (a, u, f) = (&mut a[..n * n], &mut u[m..n], &mut f[m..n]);
    let mut scale = 0.0;
    for i in m..n {
        scale += a[i * n + col].abs();
    }
    if scale == 0.0 {
        return;
    }
    // u = x / scale (x the column below the diagonal).
    let inv_scale = 1.0 / scale;
    let mut h = 0.0;
    for (i, ui) in (m..n).zip(u.iter_mut()) {
        let v = a[i * n + col] * inv_scale;
        *ui = v;
        h += v * v;
    }
    let um = u[0];
    let g = -sign(h.sqrt(), um);
    h -= um * g;
    u[0] = um - g;
    let inv_h = 1.0 / h;
    let u = &*u;
    if let Some(kept) = kept {
        kept[m * n + m..(m + 1) * n].copy_from_slice(u);
        kept[m * n + col] = inv_h;
    }
    // A ← P A on columns m.. (column m − 1 is set analytically below):
    // f_j = (Σ_i u_i a_ij) / h, a_ij −= f_j u_i.
    f.fill(0.0);
    for (i, &ui) in (m..n).zip(u) {
        pairwise(f, &a[i * n + m..(i + 1) * n], |fj, aij| *fj += ui * aij);
    }
    for fj in f.iter_mut() {
        *fj *= inv_h;
    }
    // A ← A P on all rows: f_i = (Σ_j a_ij u_j) / h, a_ij −= f_i u_j — for rows m.. straight
    // after their P A update (each row's A P update reads only that row).
    for i in 0..m {
        reflect_row(&mut a[i * n + m..(i + 1) * n], u, inv_h);
    }
    for (i, &ui) in (m..n).zip(u) {
        let row = &mut a[i * n + m..(i + 1) * n];
        pairwise(row, f, |aij, fj| *aij -= fj * ui);
        reflect_row(row, u, inv_h);
    }
    // P x = (scale·g) e_m.
    a[m * n + col] = scale * g;
    for i in m + 1..n {
        a[i * n + col] = 0.0;
    }
}

/// `row ← row P` on the row's columns `m..`: `f = (Σ_j row_j u_j) / h`, `row_j −= f u_j`.
#[inline(always)]
fn reflect_row(row: &mut [f64], u: &[f64], inv_h: f64) {
    let mut f = 0.0;
    for (&aj, &uj) in row.iter().zip(u) {
        f += aj * uj;
    }
    f *= inv_h;
    pairwise(row, u, |aj, uj| *aj -= f * uj);
}

/// `op(y_j, x_j)` for every `j` (over the shorter of the two), two `j` per step so that the
/// compiler can put them in the two lanes of one SIMD register: each element sees the same
/// operations as in a plain loop, so the results are the same to the bit.
#[inline(always)]
fn pairwise(y: &mut [f64], x: &[f64], op: impl Fn(&mut f64, f64)) {
    let (mut y2, mut x2) = (y.chunks_exact_mut(2), x.chunks_exact(2));
    for (y, x) in (&mut y2).zip(&mut x2) {
        op(&mut y[0], x[0]);
        op(&mut y[1], x[1]);
    }
    for (y, &x) in y2.into_remainder().iter_mut().zip(x2.remainder()) {
        op(y, x);
    }
}

/// `x ← Q x` for the `Q = P₁ P₂ ⋯ P_{n−2}` of `H = Qᵀ A Q`, from the reflectors kept by
/// [`reduce_to_hessenberg`] (`O(n²)`, no `Q` formed; `x` complex, `Q` real).
/// `N`: the order if fixed at compile time, else 0 and the order is `n_dyn`.
pub(crate) fn apply_reflectors<const N: usize>(kept: &[f64], n_dyn: usize, x: &mut [Complex<f64>]) {
    let n = if N == 0 { n_dyn } else { N };
    for m in (1..n.saturating_sub(1)).rev() {
        let (u, inv_h) = (&kept[m * n + m..(m + 1) * n], kept[m * n + m - 1]);
        let mut f = Complex::new(0.0, 0.0);
        for (&ui, xi) in u.iter().zip(&x[m..n]) {
            f += xi * ui;
        }
        f *= inv_h;
        for (&ui, xi) in u.iter().zip(&mut x[m..n]) {
            *xi -= f * ui;
        }
    }
}
