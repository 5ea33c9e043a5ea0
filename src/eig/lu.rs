//! `A − λI` factored once for complex inverse iteration ([`super::vector`]): partial pivoting
//! within `A`'s band (one subdiagonal for a Hessenberg `H`, `O(n²)`), a floor on tiny pivots,
//! and in-place solves with `A − λI` and its transpose.

use nalgebra::Complex;

/// Complex f64.
type C = Complex<f64>;

/// An entry of the matrix being iterated on: real (a real `H` or `A`) or complex.
pub(super) trait Entry: Copy {
    /// As a complex number.
    fn complex(self) -> C;
    /// `v · self`: for a real entry `(v.re·a, v.im·a)`, which differs from the complex product
    /// `v · (a + 0i)` at most in the sign of a zero part (`±0` terms do not change the squared
    /// residual norm they are summed into).
    fn times(self, v: C) -> C;
}

impl Entry for f64 {
    fn complex(self) -> C {
        C::new(self, 0.0)
    }
    fn times(self, v: C) -> C {
        C::new(v.re * self, v.im * self)
    }
}

impl Entry for C {
    fn complex(self) -> C {
        self
    }
    fn times(self, v: C) -> C {
        v * self
    }
}

/// LU factors of `A − λ I` with row pivoting, LAPACK `getf2` style: step `k` swaps rows `k` and
/// `pivot[k]` in columns `k..` only and stores its multipliers below the diagonal in column `k`
/// (row-major, unit lower triangle implied); the solves replay the steps in order. Against a
/// dense substitution with the row-permuted `L` this only skips `L`'s structural zeros: the same
/// operations in the same order on every other term, so the same results (an exactly zero
/// component could at most differ in the sign of its zero).
/// `N`: the order if fixed at compile time (folds the index arithmetic), else 0.
pub(super) struct ShiftedLu<const N: usize> {
    n: usize,
    lower: usize,
    lu: Vec<C>,
    pivot: Vec<usize>,
}

/// The buffers of a [`ShiftedLu`], kept to factor again without allocating
/// ([`ShiftedLu::new_in`]).
#[derive(Default)]
pub(super) struct LuBuffers {
    lu: Vec<C>,
    pivot: Vec<usize>,
}

impl<const N: usize> ShiftedLu<N> {
    /// The order.
    #[inline(always)]
    fn n(&self) -> usize {
        if N == 0 {
            self.n
        } else {
            N
        }
    }

    /// Factors `A − λI` for an `A` (read through `entry`) with `lower` nonzero subdiagonals
    /// (1: Hessenberg, `O(n²)`; `n`: dense). Partial pivoting keeps the band: only rows
    /// `k..=k + lower` can hold a nonzero in column `k` at step `k`.
    pub(super) fn new<E: Entry>(n: usize, lower: usize, entry: impl Fn(usize, usize) -> E, lambda: C, tiny_pivot: f64) -> Self {
        Self::new_in(LuBuffers::default(), n, lower, entry, lambda, tiny_pivot)
    }

    /// [`Self::new`] in `buffers` (from [`Self::into_buffers`]). Only the band (columns from
    /// `i − lower` on in row `i`) is written where the buffer already has `n²` entries: nothing
    /// left of it is read, by the factorisation (its pivot rows and updates stay in the band)
    /// or by the solves (`U` and the band's multipliers), so the values are those of `new`.
    #[inline]
    pub(super) fn new_in<E: Entry>(buffers: LuBuffers, n: usize, lower: usize, entry: impl Fn(usize, usize) -> E, lambda: C, tiny_pivot: f64) -> Self {
        let n = if N == 0 { n } else { N };
        let LuBuffers { mut lu, mut pivot } = buffers;
        if lu.len() != n * n {
            lu.clear();
            lu.resize(n * n, C::new(0.0, 0.0));
        }
        let lu_all = &mut lu[..n * n];
        for i in 0..n {
            for j in i.saturating_sub(lower)..n {
                lu_all[i * n + j] = entry(i, j).complex();
            }
            lu_all[i * n + i] -= lambda;
        }
        pivot.clear();
        for k in 0..n {
            let rows = k..n.min(k + lower + 1);
            let pivot_row = rows.clone().max_by(|&x, &y| lu[x * n + k].l1_norm().total_cmp(&lu[y * n + k].l1_norm())).unwrap_or(k);
            if pivot_row != k {
                for j in k..n {
                    lu.swap(k * n + j, pivot_row * n + j);
                }
            }
            pivot.push(pivot_row);
            if lu[k * n + k].l1_norm() < tiny_pivot {
                lu[k * n + k] = C::new(tiny_pivot, 0.0);
            }
            let pivot = lu[k * n + k];
            for i in rows.skip(1) {
                let l = lu[i * n + k] / pivot;
                lu[i * n + k] = l;
                let (upper, lower_rows) = lu.split_at_mut(i * n);
                for (x, &u) in lower_rows[k + 1..n].iter_mut().zip(&upper[k * n + k + 1..(k + 1) * n]) {
                    *x -= l * u;
                }
            }
        }
        ShiftedLu { n, lower, lu, pivot }
    }

    /// The buffers, for [`Self::new_in`].
    pub(super) fn into_buffers(self) -> LuBuffers {
        LuBuffers { lu: self.lu, pivot: self.pivot }
    }

    /// Solves `(A − λI) x = b` in place (`x = b` on entry).
    pub(super) fn solve(&self, x: &mut [C]) {
        let n = self.n();
        for k in 0..n {
            x.swap(k, self.pivot[k]);
            let xk = x[k];
            for i in k + 1..n.min(k + self.lower + 1) {
                x[i] = x[i] - self.lu[i * n + k] * xk;
            }
        }
        for i in (0..n).rev() {
            let row = &self.lu[i * n..(i + 1) * n];
            let mut xi = x[i];
            for (&u, &xj) in row[i + 1..].iter().zip(&x[i + 1..]) {
                xi = xi - u * xj;
            }
            xi /= row[i];
            x[i] = xi;
        }
    }

    /// Solves `(A − λI)ᵀ x = b` in place with the same factors: `P(A − λI) = LU`, so
    /// `(A − λI)ᵀ = Uᵀ Lᵀ P` (forward with `Uᵀ`, back with `Lᵀ` undoing the swaps).
    pub(super) fn solve_transposed(&self, y: &mut [C]) {
        let n = self.n();
        for i in 0..n {
            let mut yi = y[i];
            for j in 0..i {
                yi = yi - self.lu[j * n + i] * y[j];
            }
            yi /= self.lu[i * n + i];
            y[i] = yi;
        }
        for k in (0..n).rev() {
            let mut yk = y[k];
            for i in k + 1..n.min(k + self.lower + 1) {
                yk = yk - self.lu[i * n + k] * y[i];
            }
            y[k] = yk;
            y.swap(k, self.pivot[k]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// `‖(A − λI) x − b‖` (or with `(A − λI)ᵀ`) for the row-major real `a`.
    fn misfit(a: &[f64], n: usize, lambda: C, x: &[C], b: &[C], transposed: bool) -> f64 {
        (0..n)
            .map(|i| {
                let ax: C = (0..n).map(|j| x[j] * if transposed { a[j * n + i] } else { a[i * n + j] }).sum();
                (ax - lambda * x[i] - b[i]).norm_sqr()
            })
            .sum::<f64>()
            .sqrt()
    }

    /// Factors in buffers left by a dense factorisation (every entry nonzero, left of the band
    /// included) solve bit for bit as fresh ones: nothing left of the band is read.
    #[test]
    fn refactoring_in_used_buffers_gives_the_fresh_factors_bit_for_bit() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for n in [2, 5, 12] {
            let dense: Vec<f64> = (0..n * n).map(|_| rng.gen_range(-1.0..1.0)).collect();
            let hessenberg: Vec<f64> = (0..n * n).map(|k| if k / n > k % n + 1 { 0.0 } else { rng.gen_range(-1.0..1.0) }).collect();
            let lambda = C::new(rng.gen_range(-0.5..0.5), rng.gen_range(-0.5..0.5));
            let used = ShiftedLu::<0>::new(n, n, |i, j| dense[i * n + j], C::new(0.3, -0.2), 1e-300).into_buffers();
            let again = ShiftedLu::<0>::new_in(used, n, 1, |i, j| hessenberg[i * n + j], lambda, 1e-300);
            let fresh = ShiftedLu::<0>::new(n, 1, |i, j| hessenberg[i * n + j], lambda, 1e-300);
            let b: Vec<C> = (0..n).map(|_| C::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0))).collect();
            let (mut x, mut y, mut xt, mut yt) = (b.clone(), b.clone(), b.clone(), b.clone());
            again.solve(&mut x);
            fresh.solve(&mut y);
            again.solve_transposed(&mut xt);
            fresh.solve_transposed(&mut yt);
            let bits = |v: &[C]| v.iter().map(|z| (z.re.to_bits(), z.im.to_bits())).collect::<Vec<_>>();
            assert_eq!(bits(&x), bits(&y), "n = {n}: solve");
            assert_eq!(bits(&xt), bits(&yt), "n = {n}: transposed solve");
        }
    }

    #[test]
    fn both_solves_invert_the_shifted_matrix_dense_and_hessenberg() {
        // Pivoting swaps rows at most steps (random entries, λ inside the spectrum's range), so
        // the replayed swaps and multipliers of both solves are exercised in both band modes.
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for n in [1, 2, 5, 9] {
            for lower in [1, n] {
                let a: Vec<f64> = (0..n * n).map(|k| if k / n > k % n + lower { 0.0 } else { rng.gen_range(-1.0..1.0) }).collect();
                let lambda = C::new(rng.gen_range(-0.5..0.5), rng.gen_range(-0.5..0.5));
                let lu = ShiftedLu::<0>::new(n, lower, |i, j| a[i * n + j], lambda, 1e-300);
                let b: Vec<C> = (0..n).map(|_| C::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0))).collect();
                for transposed in [false, true] {
                    let mut x = b.clone();
                    if transposed {
                        lu.solve_transposed(&mut x);
                    } else {
                        lu.solve(&mut x);
                    }
                    let size = x.iter().map(|z| z.norm()).fold(1.0, f64::max);
                    let err = misfit(&a, n, lambda, &x, &b, transposed);
                    assert!(err <= 1e-12 * size, "n = {n}, lower = {lower}, transposed = {transposed}: misfit {err:e}");
                }
            }
        }
    }
}
