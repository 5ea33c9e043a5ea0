//! LU factors with partial pivoting of the indefinite band matrices `K − σM` of §S4 (Nelson's
//! mode derivatives, §G5).

use super::banded::{Band, HALF_BAND};
use super::ModeError;

/// Half-bandwidth of `K − ω² M` and of its `L` factor.
const B: usize = HALF_BAND;
/// Stored band of one column of the LU factors: rows `j − 2B ..= j + B` (`U` gains `B` upper
/// diagonals from the row interchanges).
const WIDTH: usize = 3 * B + 1;

/// LU factors with partial pivoting of a band matrix of half-bandwidth [`B`], stored by columns
/// (`L` as the elementary eliminations, as LAPACK's `gbtrf`).
pub(super) struct BandLu {
    cols: Vec<[f64; WIDTH]>,
    pivots: Vec<usize>,
}

impl BandLu {
    /// Factor the `size × size` matrix whose entry `(i, j)` (`|i − j| ≤ B`) is `entry(i, j)`.
    pub(super) fn factor(size: usize, entry: impl Fn(usize, usize) -> f64) -> Result<BandLu, ModeError> {
        // Entry (i, j) of the band is `cols[j][i + 2B − j]`. The storage is padded by zero rows
        // and 2B zero columns beyond the matrix, so that every elimination step has the fixed
        // shape of an interior one; the padding never enters a real entry (rows beyond the
        // matrix are only ever updated, and columns beyond it only updated from themselves).
        let mut cols = vec![[0.0; WIDTH]; size + 2 * B];
        for (j, column) in cols[..size].iter_mut().enumerate() {
            for i in j.saturating_sub(B)..(j + B + 1).min(size) {
                column[i + 2 * B - j] = entry(i, j);
            }
        }
        let mut pivots = vec![0; size];
        for k in 0..size {
            let last = (k + B).min(size - 1);
            // The last of the largest |a_ik|, i = k..=last (as `max_by`).
            let below = &cols[k][2 * B..=2 * B + last - k];
            let mut p = 0;
            for (i, a) in below.iter().enumerate().skip(1) {
                if a.abs().total_cmp(&below[p].abs()).is_ge() {
                    p = i;
                }
            }
            let pivot = below[p];
            if pivot == 0.0 || !pivot.is_finite() {
                return Err(ModeError::Singular);
            }
            pivots[k] = k + p;
            let step: &mut [[f64; WIDTH]; 2 * B + 1] = (&mut cols[k..=k + 2 * B]).try_into().expect("padded");
            if p != 0 {
                for (j, column) in step.iter_mut().enumerate() {
                    column.swap(2 * B - j, 2 * B - j + p);
                }
            }
            // Column by column (each a contiguous slice of the band storage): the multipliers
            // `l_i = a_ik / a_kk` in column k, then `a_ij −= l_i a_kj` down each column j > k.
            let (pivot_column, right) = step.split_first_mut().expect("2B + 1 columns");
            let mut multipliers = [0.0; B];
            for (m, a) in multipliers.iter_mut().zip(&mut pivot_column[2 * B + 1..]) {
                *a /= pivot;
                *m = *a;
            }
            for (d, column) in right.iter_mut().enumerate() {
                // Column j = k + 1 + d: row k at 2B − 1 − d, rows k + 1 ..= k + B below it.
                let u = column[2 * B - 1 - d];
                for (a, m) in column[2 * B - d..3 * B - d].iter_mut().zip(&multipliers) {
                    *a -= m * u;
                }
            }
        }
        cols.truncate(size);
        Ok(BandLu { cols, pivots })
    }

    /// Solve `A x = b` in place (column-oriented, as LAPACK's `gbtrs`).
    pub(super) fn solve(&self, x: &mut [f64]) {
        let size = x.len();
        // `x` at offset 2B, padded by 2B rows above and B below the matrix, so that every column
        // has the fixed shape of an interior one: the factors' entries in the padding rows are
        // zero (above) or never read back (below), and the padding is dropped.
        let pad = |rows: usize| std::iter::repeat_n(0.0, rows);
        let mut y: Vec<f64> = pad(2 * B).chain(x.iter().copied()).chain(pad(B)).collect();
        for k in 0..size {
            y.swap(2 * B + k, 2 * B + self.pivots[k]);
            let yk = y[2 * B + k];
            for (yi, l) in y[2 * B + k + 1..3 * B + k + 1].iter_mut().zip(&self.cols[k][2 * B + 1..]) {
                *yi -= l * yk;
            }
        }
        for k in (0..size).rev() {
            let column = &self.cols[k];
            y[2 * B + k] /= column[2 * B];
            let yk = y[2 * B + k];
            for (yi, u) in y[k..k + 2 * B].iter_mut().zip(&column[..2 * B]) {
                *yi -= u * yk;
            }
        }
        x.copy_from_slice(&y[2 * B..2 * B + size]);
    }
}

/// Entry `(i, j)` of a symmetric [`Band`] (zero outside the band).
pub(super) fn band_entry(a: &Band, i: usize, j: usize) -> f64 {
    let (hi, lo) = if i >= j { (i, j) } else { (j, i) };
    if hi - lo > B {
        0.0
    } else {
        a.band[hi][hi - lo]
    }
}
