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
    let n = if N == 0 { n_dyn } else { N };
    let eps = f64::EPSILON;
    let mut anorm = 0.0;
    for i in 0..n {
        for j in i.saturating_sub(1)..n {
            anorm += h[i * n + j].abs();
        }
    }
    // `hi` is one past the bottom of the active window (`nn = hi − 1`).
    let mut hi = n;
    // Accumulated exceptional shift, added back to every root.
    let mut t = 0.0;
    // Sweeps since the last deflation, and in total.
    let mut its = 0usize;
    let mut sweeps = 0usize;
    while hi > 0 {
        let nn = hi - 1;
        // 1. Deflation: find the top `l` of the unreduced bottom block.
        let mut l = nn;
        while l > 0 {
            let mut s = h[(l - 1) * n + l - 1].abs() + h[l * n + l].abs();
            if s == 0.0 {
                s = anorm;
            }
            if h[l * n + l - 1].abs() <= eps * s {
                h[l * n + l - 1] = 0.0;
                break;
            }
            l -= 1;
        }
        let mut x = h[nn * n + nn];
        if l == nn {
            wr[nn] = x + t;
            wi[nn] = 0.0;
            hi -= 1;
            its = 0;
            continue;
        }
        let mut y = h[(nn - 1) * n + nn - 1];
        let mut w = h[nn * n + nn - 1] * h[(nn - 1) * n + nn];
        if l + 1 == nn {
            // Bottom 2×2 block: eigenvalues of [[y, ·], [·, x]] with off-diagonal product w.
            let p = 0.5 * (y - x);
            let q = p * p + w;
            let z = q.abs().sqrt();
            x += t;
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
            hi -= 2;
            its = 0;
            continue;
        }
        if sweeps >= max_sweeps {
            return Err(EigError::NoConvergence { sweeps, unresolved: hi });
        }
        // 2. Shifts (exceptional every 10 sweeps without deflation).
        if its > 0 && its.is_multiple_of(10) {
            t += x;
            for i in 0..hi {
                h[i * n + i] -= x;
            }
            let s = h[nn * n + nn - 1].abs() + h[(nn - 1) * n + nn - 2].abs();
            x = 0.75 * s;
            y = x;
            w = -0.4375 * s * s;
        }
        its += 1;
        sweeps += 1;
        // 3. Bulge start: the direction of the first column of (H − s₁)(H − s₂) at row m,
        //    scaled by h[m+1][m] so that no division is needed (the reflector and both tests
        //    depend only on the direction of (p, q, r)); normalised once m is chosen.
        let mut m = nn - 2;
        let (mut p, mut q, mut r);
        loop {
            let z = h[m * n + m];
            let rr = x - z;
            let ss = y - z;
            let sub = h[(m + 1) * n + m];
            p = rr * ss - w + h[m * n + m + 1] * sub;
            q = (h[(m + 1) * n + m + 1] - z - rr - ss) * sub;
            r = h[(m + 2) * n + m + 1] * sub;
            if m == l {
                break;
            }
            let u = h[m * n + m - 1].abs() * (q.abs() + r.abs());
            let v = p.abs() * (h[(m - 1) * n + m - 1].abs() + z.abs() + h[(m + 1) * n + m + 1].abs());
            if u <= eps * v {
                break;
            }
            m -= 1;
        }
        let inv_s = 1.0 / (p.abs() + q.abs() + r.abs());
        p *= inv_s;
        q *= inv_s;
        r *= inv_s;
        for i in m + 2..hi {
            h[i * n + i - 2] = 0.0;
            if i != m + 2 {
                h[i * n + i - 3] = 0.0;
            }
        }
        // 4. Chase the bulge from row m to the bottom of the window.
        for k in m..nn {
            let last = k + 1 == nn;
            // Rows k, k+1 (and k+2 but at the last step), split once: the reflector's inputs
            // and outputs in column k − 1 and the row update over the window's columns k..hi.
            let (r0, rest) = h[k * n..].split_at_mut(n);
            let (r1, rest) = rest.split_at_mut(n);
            let mut scale = 0.0;
            if k != m {
                p = r0[k - 1];
                q = r1[k - 1];
                r = if last { 0.0 } else { rest[k - 1] };
                // Normalise only when p² + q² + r² could over- or underflow: keeps a
                // division off the bulge chase's critical path.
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
                continue;
            }
            if k == m {
                if l != m {
                    r0[k - 1] = -r0[k - 1];
                }
            } else {
                r0[k - 1] = -s * scale;
            }
            p += s;
            let inv_s = 1.0 / s;
            let xr = p * inv_s;
            let yr = q * inv_s;
            let zr = r * inv_s;
            let inv_p = 1.0 / p;
            q *= inv_p;
            r *= inv_p;
            // Rows k, k+1, k+2 over the window's columns k..hi, then columns k, k+1, k+2 over
            // the window's rows l..=min(nn, k + 3) (whole rows as exact chunks, so that the
            // loops carry no index arithmetic; the column range is checked once per row against
            // the row length, a loop invariant).
            let (r0, r1) = (&mut r0[k..hi], &mut r1[k..hi]);
            let rows = l * n..(nn.min(k + 3) + 1) * n;
            if last {
                for (a0, a1) in r0.iter_mut().zip(r1.iter_mut()) {
                    let pp = *a0 + q * *a1;
                    *a1 -= pp * yr;
                    *a0 -= pp * xr;
                }
                for row in h[rows].chunks_exact_mut(n) {
                    if let [c0, c1] = &mut row[k..k + 2] {
                        let pp = xr * *c0 + yr * *c1;
                        *c1 -= pp * q;
                        *c0 -= pp;
                    }
                }
            } else {
                let r2 = &mut rest[k..hi];
                for ((a0, a1), a2) in r0.iter_mut().zip(r1.iter_mut()).zip(r2.iter_mut()) {
                    let pp = *a0 + q * *a1 + r * *a2;
                    *a2 -= pp * zr;
                    *a1 -= pp * yr;
                    *a0 -= pp * xr;
                }
                for row in h[rows].chunks_exact_mut(n) {
                    if let [c0, c1, c2] = &mut row[k..k + 3] {
                        let pp = xr * *c0 + yr * *c1 + zr * *c2;
                        *c2 -= pp * r;
                        *c1 -= pp * q;
                        *c0 -= pp;
                    }
                }
            }
        }
    }
    Ok(sweeps)
}
