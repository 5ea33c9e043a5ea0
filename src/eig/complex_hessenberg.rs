//! Householder reduction of a complex square matrix to upper Hessenberg form, `A = Q H Qᴴ`
//! with `Q` unitary (the p-k matrices of §F3): one Hermitian reflector per column, applied
//! from both sides, then `Q` accumulated backwards from the reflectors. Column norms are
//! scaled sums of squares (no `hypot` per entry).

use nalgebra::{Complex, DMatrix};

type C64 = Complex<f64>;

/// `(Q, H)` with `A = Q H Qᴴ`, `H` upper Hessenberg (exact zeros below the subdiagonal) and
/// `Q` unitary. `a` must be square.
pub fn reduce(mut a: DMatrix<C64>) -> (DMatrix<C64>, DMatrix<C64>) {
    let n = a.nrows();
    assert_eq!(a.ncols(), n, "complex Hessenberg reduction of a non-square matrix");
    // Reflector k acts on rows/columns k+1..n: P_k = I − β_k u uᴴ, u = reflectors[k*n + k+1..n].
    let mut reflectors = vec![C64::new(0.0, 0.0); n * n];
    let mut betas = vec![0.0; n];
    let mut w = vec![C64::new(0.0, 0.0); n];
    let h = a.as_mut_slice(); // column-major: (i, j) at i + j n
    for k in 0..n.saturating_sub(2) {
        let u = &mut reflectors[k * n..(k + 1) * n];
        let Some(beta) = reflector(&h[k * n..(k + 1) * n], k + 1, u) else { continue };
        betas[k] = beta;
        // Left: H ← P H on columns k.., rows k+1..; column k becomes (…, α, 0, …, 0).
        for j in k..n {
            let col = &mut h[j * n..(j + 1) * n];
            let dot: C64 = (k + 1..n).map(|i| u[i].conj() * col[i]).sum();
            let f = dot * beta;
            for i in k + 1..n {
                col[i] -= u[i] * f;
            }
        }
        for i in k + 2..n {
            h[k * n + i] = C64::new(0.0, 0.0);
        }
        // Right: H ← H P on every row, columns k+1...
        w.iter_mut().for_each(|x| *x = C64::new(0.0, 0.0));
        for j in k + 1..n {
            let uj = u[j];
            for (wi, hij) in w.iter_mut().zip(&h[j * n..(j + 1) * n]) {
                *wi += hij * uj;
            }
        }
        for j in k + 1..n {
            let f = u[j].conj() * beta;
            for (hij, wi) in h[j * n..(j + 1) * n].iter_mut().zip(&w) {
                *hij -= wi * f;
            }
        }
    }
    // Q = P_0 P_1 … P_{n−3}, accumulated backwards (P_k only touches rows and columns k+1..).
    let mut q = DMatrix::<C64>::identity(n, n);
    let qs = q.as_mut_slice();
    for k in (0..n.saturating_sub(2)).rev() {
        let beta = betas[k];
        if beta == 0.0 {
            continue;
        }
        let u = &reflectors[k * n..(k + 1) * n];
        for j in k + 1..n {
            let col = &mut qs[j * n..(j + 1) * n];
            let f = (k + 1..n).map(|i| u[i].conj() * col[i]).sum::<C64>() * beta;
            for i in k + 1..n {
                col[i] -= u[i] * f;
            }
        }
    }
    (q, a)
}

/// The Hermitian reflector `P = I − β u uᴴ` with `P x = −e^{iθ}‖x‖ e₁` for `x = column[from..]`
/// (`θ = arg x₀`), written into `u[from..]`; `None` when `x` already has zeros below its first
/// entry. `u₀ = x₀ + e^{iθ}‖x‖`, so `uᴴu = 2‖x‖(‖x‖ + |x₀|)` and `β = 2/uᴴu`.
fn reflector(column: &[C64], from: usize, u: &mut [C64]) -> Option<f64> {
    let x = &column[from..];
    let scale = x[1..].iter().map(|z| z.re.abs().max(z.im.abs())).fold(0.0, f64::max);
    if scale == 0.0 {
        return None;
    }
    let scale = scale.max(x[0].re.abs()).max(x[0].im.abs());
    let inv = 1.0 / scale;
    let norm = scale * x.iter().map(|z| (z * inv).norm_sqr()).sum::<f64>().sqrt();
    let abs0 = scale * (x[0] * inv).norm();
    let phase = if abs0 == 0.0 { C64::new(1.0, 0.0) } else { x[0] / abs0 };
    u[from..].copy_from_slice(x);
    u[from] += phase * norm;
    Some(1.0 / (norm * (norm + abs0)))
}
