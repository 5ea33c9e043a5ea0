//! Eigenvalues of a complex upper Hessenberg matrix by the shifted QR iteration (EISPACK
//! `comqr`, Wilkinson shifts, exceptional shifts every ten iterations on one eigenvalue; a
//! deflated 2×2 block is solved in closed form), eigenvalues only: each QR step touches only
//! the active window, and no Schur vectors are accumulated (a third or less of a full complex
//! Schur decomposition).

use nalgebra::{Complex, DMatrix};

type C64 = Complex<f64>;

/// Eigenvalues of the upper Hessenberg `h` (entries below the subdiagonal are ignored),
/// destroying it; `None` when more than `max_iterations` QR steps are needed in total.
pub fn hessenberg_eigenvalues(h: &mut DMatrix<C64>, max_iterations: usize) -> Option<Vec<C64>> {
    let n = h.nrows();
    let mut values = vec![C64::new(0.0, 0.0); n];
    let mut rotations = vec![(C64::new(1.0, 0.0), C64::new(0.0, 0.0)); n];
    let (mut total, mut its) = (0, 0);
    let mut hi = n;
    while hi > 0 {
        let top = hi - 1;
        // The active window is lo..=top: the largest lo with a negligible subdiagonal above it.
        let mut lo = top;
        while lo > 0 {
            let small = f64::EPSILON * (h[(lo, lo)].l1_norm() + h[(lo - 1, lo - 1)].l1_norm());
            if h[(lo, lo - 1)].l1_norm() <= small {
                break;
            }
            lo -= 1;
        }
        if lo == top {
            values[top] = h[(top, top)];
            (hi, its) = (top, 0);
            continue;
        }
        if lo + 1 == top {
            // A 2×2 block: its two eigenvalues in closed form, `m ± √(((a − d)/2)² + bc)`.
            let (a, b, c, d) = (h[(lo, lo)], h[(lo, top)], h[(top, lo)], h[(top, top)]);
            let (mean, half) = ((a + d) * 0.5, (a - d) * 0.5);
            let root = sqrt(half * half + b * c);
            (values[lo], values[top]) = (mean + root, mean - root);
            (hi, its) = (lo, 0);
            continue;
        }
        if total == max_iterations {
            return None;
        }
        (total, its) = (total + 1, its + 1);
        let shift = if its % 10 == 0 {
            // Exceptional shift (comqr): breaks a cycle of the Wilkinson shift.
            h[(top, top)] + C64::new(h[(top, top - 1)].re.abs() + if top >= 2 { h[(top - 1, top - 2)].re.abs() } else { 0.0 }, 0.0)
        } else {
            wilkinson(h[(top - 1, top - 1)], h[(top - 1, top)], h[(top, top - 1)], h[(top, top)])
        };
        qr_step(h, lo, top, shift, &mut rotations);
    }
    Some(values)
}

/// The eigenvalue of `[[a, b], [c, d]]` nearer `d`.
fn wilkinson(a: C64, b: C64, c: C64, d: C64) -> C64 {
    let half = (a - d) * 0.5;
    let root = sqrt(half * half + b * c);
    let (p, m) = (d + half + root, d + half - root);
    if (p - d).norm_sqr() <= (m - d).norm_sqr() {
        p
    } else {
        m
    }
}

/// The principal square root of `z` (`Re ≥ 0`, the sign of `Im z` on the negative real axis, as
/// `Complex::sqrt`) from one modulus and one real square root, without the polar form's
/// `atan2` and `sincos`.
pub fn sqrt(z: C64) -> C64 {
    if z.re == 0.0 && z.im == 0.0 {
        return C64::new(0.0, z.im);
    }
    let t = (0.5 * (z.norm() + z.re.abs())).sqrt();
    if z.re >= 0.0 {
        C64::new(t, z.im / (2.0 * t))
    } else {
        C64::new(z.im.abs() / (2.0 * t), t.copysign(z.im))
    }
}

/// One explicit shifted QR step `H − σI = QR`, `H ← RQ + σI` on rows and columns `lo..=top`,
/// by Givens rotations (on the column-major storage: `(i, j)` at `i + j n`).
fn qr_step(h: &mut DMatrix<C64>, lo: usize, top: usize, shift: C64, rotations: &mut [(C64, C64)]) {
    let n = h.nrows();
    let h = h.as_mut_slice();
    for k in lo..=top {
        h[k + k * n] -= shift;
    }
    for k in lo..top {
        let (x, y) = (h[k + k * n], h[k + 1 + k * n]);
        let r = (x.norm_sqr() + y.norm_sqr()).sqrt();
        let (c, s) = if r == 0.0 { (C64::new(1.0, 0.0), C64::new(0.0, 0.0)) } else { (x / r, y / r) };
        rotations[k] = (c, s);
        let (cc, sc) = (c.conj(), s.conj());
        // Rows k, k+1 ← [[c̄, s̄], [−s, c]] · rows (zeroes h[k+1][k]).
        for j in k..=top {
            let (a, b) = (h[k + j * n], h[k + 1 + j * n]);
            h[k + j * n] = cc * a + sc * b;
            h[k + 1 + j * n] = c * b - s * a;
        }
    }
    for k in lo..top {
        let (c, s) = rotations[k];
        let (cc, sc) = (c.conj(), s.conj());
        // Columns k, k+1 ← columns · [[c, −s̄], [s, c̄]] (the conjugate transpose).
        let end = (k + 1).min(top);
        let (left, right) = h.split_at_mut((k + 1) * n);
        let (col_k, col_k1) = (&mut left[k * n + lo..=k * n + end], &mut right[lo..=end]);
        for (a, b) in col_k.iter_mut().zip(col_k1.iter_mut()) {
            let (x, y) = (*a, *b);
            *a = x * c + y * s;
            *b = y * cc - x * sc;
        }
    }
    for k in lo..=top {
        h[k + k * n] += shift;
    }
}
