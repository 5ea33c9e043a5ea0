//! Parlett–Reinsch balancing by powers of two (EISPACK `balanc` without the permutation step).
//!
//! A diagonal similarity `D⁻¹ A D` with `D = diag(2^k)` makes the off-diagonal row and column
//! norms of every index comparable. It changes no eigenvalue, and because the factors are powers
//! of two it introduces no rounding at all — also in the f32 shader twin. It shrinks the norm of
//! matrices whose rows are badly scaled (p-method state matrices have `O(1)` identity blocks next
//! to `O(ω²)` stiffness blocks when unscaled), which is what the QR backward error is relative to.

/// Scaling base (binary floating point: exact).
const RADIX: f64 = 2.0;
/// A rescale is kept only when it reduces `‖row‖ + ‖column‖` below this fraction.
const IMPROVEMENT: f64 = 0.95;
/// Sweep cap. Balancing converges in a handful of sweeps; the cap only guards the loop.
const MAX_BALANCE_SWEEPS: usize = 32;
/// Cap on the factor-of-two steps per index and sweep (a `4⁶⁴` change of `c`); guards the
/// loops against flushed-to-zero subnormals in the f32 twin, far beyond any useful scaling.
const MAX_SCALE_STEPS: usize = 64;

/// Balances the row-major `n × n` matrix `a` in place by a power-of-two diagonal similarity
/// `D⁻¹ A D`; with `scale` (length `≥ n`, holding ones on entry) `D`'s diagonal is multiplied
/// into it, so that an eigenvector `y` of the balanced matrix is `D y` for `A`.
/// `N`: the order if fixed at compile time (at most [`super::hessenberg::MAX_FIXED_ORDER`]),
/// else 0 and the order is `n_dyn`. A fixed order runs every index with its `i` fixed too, so
/// that the sums have a constant length and a known skipped term: unrolled, without bounds checks.
pub(crate) fn balance<const N: usize>(a: &mut [f64], n_dyn: usize, mut scale: Option<&mut [f64]>) {
    for _sweep in 0..MAX_BALANCE_SWEEPS {
        let mut done = true;
        if N == 0 {
            for i in 0..n_dyn {
                done &= !rescale::<0, 0>(a, n_dyn, i, scale.as_deref_mut());
            }
        } else {
            const { assert!(N <= super::hessenberg::MAX_FIXED_ORDER) };
            macro_rules! indices {
                ($($i:literal)*) => { $( if $i < N { done &= !rescale::<N, $i>(a, N, $i, scale.as_deref_mut()); } )* };
            }
            indices!(0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23);
        }
        if done {
            return;
        }
    }
}

/// One index `i` (`I` when `N` is fixed, else `i_dyn` of the order `n_dyn`): rescales row and
/// column `i` by a power of two when that reduces their off-diagonal norm enough; whether it did.
#[inline(always)]
fn rescale<const N: usize, const I: usize>(a: &mut [f64], n_dyn: usize, i_dyn: usize, scale: Option<&mut [f64]>) -> bool {
    let (n, i) = if N == 0 { (n_dyn, i_dyn) } else { (N, I) };
    // The exact length, so that the compiler can see every index in range.
    let a = &mut a[..n * n];
    let sqrdx = RADIX * RADIX;
    let mut c = 0.0;
    let mut r = 0.0;
    for j in 0..n {
        if j != i {
            c += a[j * n + i].abs();
            r += a[i * n + j].abs();
        }
    }
    if c == 0.0 || r == 0.0 {
        return false;
    }
    let s = c + r;
    let mut f = 1.0;
    let g = r / RADIX;
    let mut steps = 0;
    while steps < MAX_SCALE_STEPS && c < g {
        f *= RADIX;
        c *= sqrdx;
        steps += 1;
    }
    let g = r * RADIX;
    let mut steps = 0;
    while steps < MAX_SCALE_STEPS && c > g {
        f /= RADIX;
        c /= sqrdx;
        steps += 1;
    }
    if (c + r) / f >= IMPROVEMENT * s {
        return false;
    }
    scale_index::<N, I>(a, n, i, f);
    if let Some(d) = scale {
        d[i] *= f;
    }
    true
}

/// Row `i` of `a` times `1/f`, column `i` times `f`. Not inlined: the sums before it then keep
/// no matrix entries alive for it (fewer register spills in the unrolled sums).
#[inline(never)]
fn scale_index<const N: usize, const I: usize>(a: &mut [f64], n_dyn: usize, i_dyn: usize, f: f64) {
    let (n, i) = if N == 0 { (n_dyn, i_dyn) } else { (N, I) };
    let a = &mut a[..n * n];
    let g = 1.0 / f;
    for j in 0..n {
        a[i * n + j] *= g;
    }
    for j in 0..n {
        a[j * n + i] *= f;
    }
}
