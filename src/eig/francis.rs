//! Francis implicit double-shift QR on an upper Hessenberg matrix (EISPACK `hqr`), eigenvalues
//! only, with deflation, exceptional shifts and a total sweep cap.
//!
//! The active window is rows/columns `l..=nn`. Each sweep:
//! 1. deflation — the lowest `l` with a non-negligible subdiagonal `h[l][l−1]`, negligible
//!    meaning `|h[l][l−1]| ≤ ε (|h[l−1][l−1]| + |h[l][l]|)`; a 1×1 or 2×2 bottom block whose
//!    subdiagonal is negligible yields one real root or a pair (real or complex conjugate);
//! 2. shifts — the eigenvalues of the trailing 2×2 block (Francis), or after 10, 20, 30 …
//!    sweeps without deflation the exceptional shift `x = y = ¾ s`, `w = −0.4375 s²` with
//!    `s = |h[nn][nn−1]| + |h[nn−1][nn−2]|` that breaks cycles (e.g. permutation-like blocks);
//! 3. the bulge start `m` — two consecutive small subdiagonals let the sweep start lower;
//! 4. the bulge chase with 3×3 Householder reflectors restricted to the active window.
//!
//! Both tests are relative comparisons against `ε` (never `a + b == b`), so the f32 shader twin
//! behaves the same under compilers that reassociate floating point.
//!
//! Layout, for speed only: a compile-time order `N` sees the buffer as rows `[f64; N]` (so most
//! index checks fold away), any other order as the flat buffer, both behind [`Rows`]; the chase
//! runs out of line. Every entry sees the same operations in the same order in either layout,
//! so all orders and both layouts
//! give the same bits as the plain EISPACK loop (and as the shader's sequence of operations).

use super::rows::{Flat, Rows};
use super::{sign, EigError};

/// Range of `|p| + |q| + |r|` in which `p² + q² + r²` is safe without normalisation.
const SAFE_MIN: f64 = 1e-150;
const SAFE_MAX: f64 = 1e150;

/// Francis double-shift QR on the row-major upper Hessenberg `h` (`n × n`, destroyed).
///
/// Writes eigenvalue `i` to `(wr[i], wi[i])`, in deflation position; complex conjugate pairs are
/// adjacent with the positive imaginary part first. At most `max_sweeps` QR sweeps in total;
/// returns the number used.
/// `N`: the order if fixed at compile time, else 0 and the order is `n_dyn`.
pub(crate) fn francis_eigenvalues<const N: usize>(
    h: &mut [f64],
    n_dyn: usize,
    wr: &mut [f64],
    wi: &mut [f64],
    max_sweeps: usize,
) -> Result<usize, EigError> {
    if N == 0 {
        let n = n_dyn;
        qr(&mut Flat { h: &mut h[..n * n], n }, n, &mut wr[..n], &mut wi[..n], max_sweeps)
    } else {
        qr(&mut h.as_chunks_mut::<N>().0[..N], N, &mut wr[..N], &mut wi[..N], max_sweeps)
    }
}

/// The QR iteration on `h` (order `n`; `wr`, `wi` of length `n`).
#[inline(always)]
fn qr<R: Rows + ?Sized>(h: &mut R, n: usize, wr: &mut [f64], wi: &mut [f64], max_sweeps: usize) -> Result<usize, EigError> {
    let mut state = Sweeps::new(h, n, max_sweeps);
    while let Some(bulge) = state.next(h, wr, wi)? {
        chase(h, bulge, state.hi);
    }
    Ok(state.sweeps)
}

/// The QR iteration between two sweeps (so that [`super::pair`] can interleave two of them).
pub(super) struct Sweeps {
    /// `Σ |h[i][j]|` over the Hessenberg band, the deflation test's fallback scale.
    anorm: f64,
    /// One past the bottom of the active window (`nn = hi − 1`).
    pub(super) hi: usize,
    /// Accumulated exceptional shift, added back to every root.
    t: f64,
    /// Sweeps since the last deflation, and in total.
    its: usize,
    sweeps: usize,
    max_sweeps: usize,
}

/// The next sweep's window top `l`, bulge start `m` and first column there.
#[derive(Clone, Copy)]
pub(super) struct Bulge {
    pub(super) l: usize,
    pub(super) m: usize,
    pub(super) first: [f64; 3],
}

impl Sweeps {
    /// The iteration's start on the Hessenberg `h` of order `n`.
    #[inline(always)]
    pub(super) fn new<R: Rows + ?Sized>(h: &R, n: usize, max_sweeps: usize) -> Sweeps {
        let mut anorm = 0.0;
        for i in 0..n {
            for j in i.saturating_sub(1)..n {
                anorm += h.at(i, j).abs();
            }
        }
        Sweeps { anorm, hi: n, t: 0.0, its: 0, sweeps: 0, max_sweeps }
    }

    /// Sweeps used so far.
    pub(super) fn sweeps(&self) -> usize {
        self.sweeps
    }

    /// Deflates (writing the roots found) up to the next sweep and sets its shifts: that sweep's
    /// bulge, or `None` once every root is found.
    #[inline(always)]
    pub(super) fn next<R: Rows + ?Sized>(&mut self, h: &mut R, wr: &mut [f64], wi: &mut [f64]) -> Result<Option<Bulge>, EigError> {
        let eps = f64::EPSILON;
        while self.hi > 0 {
            let nn = self.hi - 1;
            // 1. Deflation: find the top `l` of the unreduced bottom block (`below` = |h[l][l]|,
            //    carried up the diagonal).
            let mut l = nn;
            let mut below = h.at(nn, nn).abs();
            while l > 0 {
                let above = h.at(l - 1, l - 1).abs();
                let mut s = above + below;
                if s == 0.0 {
                    s = self.anorm;
                }
                let sub = h.at_mut(l, l - 1);
                if sub.abs() <= eps * s {
                    *sub = 0.0;
                    break;
                }
                below = above;
                l -= 1;
            }
            let mut x = h.at(nn, nn);
            if l == nn {
                wr[nn] = x + self.t;
                wi[nn] = 0.0;
                self.hi -= 1;
                self.its = 0;
                continue;
            }
            let mut y = h.at(nn - 1, nn - 1);
            let mut w = h.at(nn, nn - 1) * h.at(nn - 1, nn);
            if l + 1 == nn {
                // Bottom 2×2 block: eigenvalues of [[y, ·], [·, x]] with off-diagonal product w.
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let z = q.abs().sqrt();
                x += self.t;
                if q >= 0.0 {
                    let z = p + sign(z, p);
                    wr[nn - 1] = x + z;
                    wr[nn] = if z != 0.0 { x - w / z } else { x + z };
                    wi[nn - 1] = 0.0;
                    wi[nn] = 0.0;
                } else {
                    wr[nn - 1] = x + p;
                    wr[nn] = x + p;
                    wi[nn - 1] = z;
                    wi[nn] = -z;
                }
                self.hi -= 2;
                self.its = 0;
                continue;
            }
            if self.sweeps >= self.max_sweeps {
                return Err(EigError::NoConvergence { sweeps: self.sweeps, unresolved: self.hi });
            }
            // 2. Shifts (exceptional every 10 sweeps without deflation).
            if self.its > 0 && self.its.is_multiple_of(10) {
                self.t += x;
                for i in 0..self.hi {
                    *h.at_mut(i, i) -= x;
                }
                let s = h.at(nn, nn - 1).abs() + h.at(nn - 1, nn - 2).abs();
                x = 0.75 * s;
                y = x;
                w = -0.4375 * s * s;
            }
            self.its += 1;
            self.sweeps += 1;
            let (m, first) = bulge_start(h, l, nn, [x, y, w]);
            return Ok(Some(Bulge { l, m, first }));
        }
        Ok(None)
    }
}

/// The first column of `(H − s₁)(H − s₂)` at row `m` (shifts with sum `x + y` and product
/// `x y − w`), scaled by `h[m+1][m]` so that no division is needed (the reflector and the start
/// test depend only on the direction of `(p, q, r)`). `z, up, sub, next, below` are
/// `h[m][m], h[m][m+1], h[m+1][m], h[m+1][m+1], h[m+2][m+1]`.
#[inline(always)]
fn first_column([x, y, w]: [f64; 3], [z, up, sub, next, below]: [f64; 5]) -> (f64, f64, f64) {
    let rr = x - z;
    let ss = y - z;
    (rr * ss - w + up * sub, (next - z - rr - ss) * sub, below * sub)
}

/// 3. The bulge start `m` in `l..=nn − 2` and the first column there: the lowest row where two
///    consecutive small subdiagonals make the first column's `q, r` negligible against its `p`.
///    The diagonal and subdiagonal entries of row `m` are carried to the next `m − 1`.
#[inline(always)]
fn bulge_start<R: Rows + ?Sized>(h: &R, l: usize, nn: usize, shift: [f64; 3]) -> (usize, [f64; 3]) {
    let eps = f64::EPSILON;
    let mut m = nn - 2;
    // h[m][m], h[m+1][m], h[m+1][m+1], h[m+2][m+1] for the current m.
    let (mut z, mut sub, mut next, mut below) = (h.at(m, m), h.at(m + 1, m), h.at(m + 1, m + 1), h.at(m + 2, m + 1));
    loop {
        let (p, q, r) = first_column(shift, [z, h.at(m, m + 1), sub, next, below]);
        if m == l {
            return (m, [p, q, r]);
        }
        let left = h.at(m, m - 1);
        let zl = h.at(m - 1, m - 1);
        let u = left.abs() * (q.abs() + r.abs());
        let v = p.abs() * (zl.abs() + z.abs() + next.abs());
        if u <= eps * v {
            return (m, [p, q, r]);
        }
        m -= 1;
        (below, sub, next, z) = (sub, left, z, zl);
    }
}

/// 4. Chase the bulge from row `m` (first column `(p, q, r)`) to the bottom `nn = hi − 1` of the
///    window `l..hi` with 3×3 Householder reflectors.
#[inline(never)]
fn chase<R: Rows + ?Sized>(h: &mut R, bulge: Bulge, hi: usize) {
    let bulge = Bulge { first: chase_start(h, bulge.m, hi, bulge.first), ..bulge };
    for k in bulge.m.. {
        if chase_step(h, bulge, k, hi) {
            break;
        }
    }
}

/// Chase step `k` of the sweep `bulge` (its first column normalised by [`chase_start`]) in the
/// window `l..hi`: the first (`k = m`) from that column, the others from column `k − 1`, each
/// over the rows `l..=min(hi − 1, k + 3)`; the last (`k = hi − 2`) on two rows. Returns whether
/// it was the last.
#[inline(always)]
pub(super) fn chase_step<R: Rows + ?Sized>(h: &mut R, Bulge { l, m, first }: Bulge, k: usize, hi: usize) -> bool {
    if k + 2 == hi {
        last_step(h, l, hi);
        return true;
    }
    step3(h, k, l..hi.min(k + 4), hi, (k == m).then_some(first), k == m && l != m);
    false
}

/// The chase's set-up: zeroes the stale entries below the subdiagonal that it reads and returns
/// the first column `(p, q, r)` normalised by `|p| + |q| + |r|`.
#[inline(always)]
pub(super) fn chase_start<R: Rows + ?Sized>(h: &mut R, m: usize, hi: usize, [p, q, r]: [f64; 3]) -> [f64; 3] {
    let inv_s = 1.0 / (p.abs() + q.abs() + r.abs());
    *h.at_mut(m + 2, m) = 0.0;
    for i in m + 3..hi {
        *h.at_mut(i, i - 2) = 0.0;
        *h.at_mut(i, i - 3) = 0.0;
    }
    [p * inv_s, q * inv_s, r * inv_s]
}

/// The chase's last step (`k = nn − 1`, `r = 0`): rows `nn − 1`, `nn` over columns `nn − 1`,
/// `nn`, and those two columns over the window's rows `l..hi`.
#[inline(always)]
fn last_step<R: Rows + ?Sized>(h: &mut R, l: usize, hi: usize) {
    let k = hi - 2;
    let [r0, r1] = h.two(k);
    let Some([q, _, xr, yr, _]) = reflector(r0, r1, None, k, None, false) else {
        return;
    };
    for (a0, a1) in r0[k..hi].iter_mut().zip(&mut r1[k..hi]) {
        let pp = *a0 + q * *a1;
        *a1 -= pp * yr;
        *a0 -= pp * xr;
    }
    h.each(l..hi, |row| {
        if let [c0, c1] = &mut row[k..k + 2] {
            let pp = xr * *c0 + yr * *c1;
            *c1 -= pp * q;
            *c0 -= pp;
        }
    });
}

/// The reflector of chase step `k` on its rows `k..k+3` (`k..k+2` at the last step, `r = 0`):
/// from `start` (the bulge start's `(p, q, r)`) at the first step, whose column-`k − 1` entry is
/// negated when `flip`, else from column `k − 1`, whose new entry it writes. Returns `q/p, r/p`
/// and `(p + s, q, r)/s` with `s = ±‖(p, q, r)‖`; `None` when `s = 0`.
#[inline(always)]
fn reflector(r0: &mut [f64], r1: &[f64], r2: Option<&[f64]>, k: usize, start: Option<[f64; 3]>, flip: bool) -> Option<[f64; 5]> {
    let mut scale = 0.0;
    let [mut p, mut q, mut r] = match start {
        Some(pqr) => pqr,
        None => [r0[k - 1], r1[k - 1], r2.map_or(0.0, |r2| r2[k - 1])],
    };
    if start.is_none() {
        // Normalise only when p² + q² + r² could over- or underflow: keeps a division off
        // the bulge chase's critical path.
        scale = p.abs() + q.abs() + r.abs();
        if scale != 0.0 && !(SAFE_MIN..=SAFE_MAX).contains(&scale) {
            let inv = 1.0 / scale;
            p *= inv;
            q *= inv;
            r *= inv;
        } else {
            scale = 1.0;
        }
    }
    let s = sign((p * p + q * q + r * r).sqrt(), p);
    if s == 0.0 {
        return None;
    }
    if start.is_none() {
        r0[k - 1] = -s * scale;
    } else if flip {
        r0[k - 1] = -r0[k - 1];
    }
    p += s;
    let inv_s = 1.0 / s;
    let inv_p = 1.0 / p;
    Some([q * inv_p, r * inv_p, p * inv_s, q * inv_s, r * inv_s])
}

/// Chase step `k` (not the last) of the window `l..hi`: the reflector, then rows `k..k+3` over
/// the window's columns `k..hi` and columns `k..k+3` over its `rows`, `l..=min(hi − 1, k + 3)`.
#[inline(always)]
fn step3<R: Rows + ?Sized>(h: &mut R, k: usize, rows: std::ops::Range<usize>, hi: usize, start: Option<[f64; 3]>, flip: bool) {
    let [r0, r1, r2] = h.three(k);
    let Some([q, r, xr, yr, zr]) = reflector(r0, r1, Some(r2), k, start, flip) else {
        return;
    };
    for ((a0, a1), a2) in r0[k..hi].iter_mut().zip(&mut r1[k..hi]).zip(&mut r2[k..hi]) {
        let pp = *a0 + q * *a1 + r * *a2;
        *a2 -= pp * zr;
        *a1 -= pp * yr;
        *a0 -= pp * xr;
    }
    h.each(rows, |row| {
        if let [c0, c1, c2] = &mut row[k..k + 3] {
            let pp = xr * *c0 + yr * *c1 + zr * *c2;
            *c2 -= pp * r;
            *c1 -= pp * q;
            *c0 -= pp;
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Result, final matrix and eigenvalues of order `n` with the layout of `N`, as bits.
    fn run<const N: usize>(h: &[f64], n: usize) -> (Result<usize, EigError>, Vec<u64>) {
        let (mut h, mut wr, mut wi) = (h.to_vec(), vec![0.0; n], vec![0.0; n]);
        let sweeps = francis_eigenvalues::<N>(&mut h, n, &mut wr, &mut wi, 30 * n);
        (sweeps, h.iter().chain(&wr).chain(&wi).map(|v| v.to_bits()).collect())
    }

    #[test]
    fn compile_time_orders_give_the_flat_layout_s_bits() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for n in [6, 12] {
            for case in 0..300 {
                // Random Hessenberg; every third with zero subdiagonals (early deflation), every
                // third scaled by 1e±152 (the normalised reflector); the cyclic shift (exceptional
                // shifts only).
                let scale = if case % 3 == 2 { [1e152, 1e-152][case % 2] } else { 1.0 };
                let h: Vec<f64> = (0..n * n)
                    .map(|idx| match (idx / n, idx % n) {
                        (i, j) if case == 0 => f64::from(u8::from(i == j + 1 || (i == 0 && j == n - 1))),
                        (i, j) if i > j + 1 || (i == j + 1 && case % 3 == 1 && rng.gen_range(0..4) == 0) => 0.0,
                        _ => scale * rng.gen_range(-1.0..1.0),
                    })
                    .collect();
                let fixed = if n == 6 { run::<6>(&h, n) } else { run::<12>(&h, n) };
                assert!(fixed.0.is_ok(), "n = {n}, case {case}: {:?}", fixed.0);
                assert_eq!(fixed, run::<0>(&h, n), "n = {n}, case {case}");
            }
        }
    }
}
