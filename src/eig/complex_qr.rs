//! Eigenvalues of a complex upper Hessenberg matrix by the shifted QR iteration (EISPACK
//! `comqr`, Wilkinson shifts, exceptional shifts every ten iterations on one eigenvalue),
//! eigenvalues only: each QR step touches only the active window, and no Schur vectors are
//! accumulated (a third or less of a full complex Schur decomposition).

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
    let root = (half * half + b * c).sqrt();
    let (p, m) = (d + half + root, d + half - root);
    if (p - d).norm() <= (m - d).norm() {
        p
    } else {
        m
    }
}

/// One explicit shifted QR step `H − σI = QR`, `H ← RQ + σI` on rows and columns `lo..=top`,
/// by Givens rotations.
fn qr_step(h: &mut DMatrix<C64>, lo: usize, top: usize, shift: C64, rotations: &mut [(C64, C64)]) {
    for k in lo..=top {
        h[(k, k)] -= shift;
    }
    for k in lo..top {
        let (x, y) = (h[(k, k)], h[(k + 1, k)]);
        let r = (x.norm_sqr() + y.norm_sqr()).sqrt();
        let (c, s) = if r == 0.0 { (C64::new(1.0, 0.0), C64::new(0.0, 0.0)) } else { (x / r, y / r) };
        rotations[k] = (c, s);
        // Rows k, k+1 ← [[c̄, s̄], [−s, c]] · rows (zeroes h[k+1][k]).
        for j in k..=top {
            let (a, b) = (h[(k, j)], h[(k + 1, j)]);
            h[(k, j)] = c.conj() * a + s.conj() * b;
            h[(k + 1, j)] = c * b - s * a;
        }
    }
    for k in lo..top {
        let (c, s) = rotations[k];
        // Columns k, k+1 ← columns · [[c, −s̄], [s, c̄]] (the conjugate transpose).
        for i in lo..=(k + 1).min(top) {
            let (a, b) = (h[(i, k)], h[(i, k + 1)]);
            h[(i, k)] = a * c + b * s;
            h[(i, k + 1)] = b * c.conj() - a * s.conj();
        }
    }
    for k in lo..=top {
        h[(k, k)] += shift;
    }
}
