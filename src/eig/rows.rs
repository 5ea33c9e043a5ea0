//! Row access to the row-major matrix buffer of the Francis QR kernels: a compile-time order
//! `N` sees the buffer as rows `[f64; N]` (so most index checks fold away), any other order as
//! the flat buffer (layout only: both give the same entries in the same order).

/// Row access to a row-major `n × n` matrix: entries and whole rows (each of length `n`).
pub(super) trait Rows {
    /// Entry `(i, j)`.
    fn at(&self, i: usize, j: usize) -> f64;
    /// Entry `(i, j)`, writable.
    fn at_mut(&mut self, i: usize, j: usize) -> &mut f64;
    /// Rows `k`, `k + 1`.
    fn two(&mut self, k: usize) -> [&mut [f64]; 2];
    /// Rows `k`, `k + 1`, `k + 2`.
    fn three(&mut self, k: usize) -> [&mut [f64]; 3];
    /// `f` on rows `rows`, in order.
    fn each(&mut self, rows: std::ops::Range<usize>, f: impl FnMut(&mut [f64]));
}

/// A compile-time order: rows are `[f64; N]`, so that every column index is checked against a
/// constant (and most checks fold away).
impl<const N: usize> Rows for [[f64; N]] {
    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> f64 {
        self[i][j]
    }
    #[inline(always)]
    fn at_mut(&mut self, i: usize, j: usize) -> &mut f64 {
        &mut self[i][j]
    }
    #[inline(always)]
    fn two(&mut self, k: usize) -> [&mut [f64]; 2] {
        let [a, b] = &mut self[k..k + 2] else { unreachable!("two rows") };
        [a, b]
    }
    #[inline(always)]
    fn three(&mut self, k: usize) -> [&mut [f64]; 3] {
        let [a, b, c] = &mut self[k..k + 3] else { unreachable!("three rows") };
        [a, b, c]
    }
    #[inline(always)]
    fn each(&mut self, rows: std::ops::Range<usize>, mut f: impl FnMut(&mut [f64])) {
        let mut rest = &mut self[rows];
        while let [row, tail @ ..] = rest {
            f(row);
            rest = tail;
        }
    }
}

/// Any order: the flat row-major buffer of length `n²`.
pub(super) struct Flat<'a> {
    pub(super) h: &'a mut [f64],
    pub(super) n: usize,
}

impl Rows for Flat<'_> {
    #[inline(always)]
    fn at(&self, i: usize, j: usize) -> f64 {
        self.h[i * self.n + j]
    }
    #[inline(always)]
    fn at_mut(&mut self, i: usize, j: usize) -> &mut f64 {
        &mut self.h[i * self.n + j]
    }
    #[inline(always)]
    fn two(&mut self, k: usize) -> [&mut [f64]; 2] {
        let n = self.n;
        let (a, b) = self.h[k * n..(k + 2) * n].split_at_mut(n);
        [a, b]
    }
    #[inline(always)]
    fn three(&mut self, k: usize) -> [&mut [f64]; 3] {
        let n = self.n;
        let (a, rest) = self.h[k * n..(k + 3) * n].split_at_mut(n);
        let (b, c) = rest.split_at_mut(n);
        [a, b, c]
    }
    #[inline(always)]
    fn each(&mut self, rows: std::ops::Range<usize>, f: impl FnMut(&mut [f64])) {
        let n = self.n;
        self.h[rows.start * n..rows.end * n].chunks_exact_mut(n).for_each(f);
    }
}
