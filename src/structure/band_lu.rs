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
    fn at(&mut self, i: usize, j: usize) -> &mut f64 {
        &mut self.cols[j][i + 2 * B - j]
    }

    fn get(&self, i: usize, j: usize) -> f64 {
        self.cols[j][i + 2 * B - j]
    }

    /// Factor the `size × size` matrix whose entry `(i, j)` (`|i − j| ≤ B`) is `entry(i, j)`.
    pub(super) fn factor(size: usize, entry: impl Fn(usize, usize) -> f64) -> Result<BandLu, ModeError> {
        let mut lu = BandLu { cols: vec![[0.0; WIDTH]; size], pivots: vec![0; size] };
        for j in 0..size {
            for i in j.saturating_sub(B)..(j + B + 1).min(size) {
                *lu.at(i, j) = entry(i, j);
            }
        }
        for k in 0..size {
            let last = (k + B).min(size - 1);
            let right = (k + 2 * B).min(size - 1);
            let p = (k..=last).max_by(|&a, &b| lu.get(a, k).abs().total_cmp(&lu.get(b, k).abs())).unwrap_or(k);
            let pivot = lu.get(p, k);
            if pivot == 0.0 || !pivot.is_finite() {
                return Err(ModeError::Singular);
            }
            lu.pivots[k] = p;
            if p != k {
                for j in k..=right {
                    let (a, b) = (lu.get(k, j), lu.get(p, j));
                    *lu.at(k, j) = b;
                    *lu.at(p, j) = a;
                }
            }
            // Column by column (each a contiguous slice of the band storage): the multipliers
            // `l_i = a_ik / a_kk` in column k, then `a_ij −= l_i a_kj` down each column j > k.
            let rows = 2 * B + 1..2 * B + 1 + last - k;
            let mut multipliers = [0.0; B];
            for (m, a) in multipliers.iter_mut().zip(&mut lu.cols[k][rows.clone()]) {
                *a /= pivot;
                *m = *a;
            }
            for j in k + 1..=right {
                let column = &mut lu.cols[j];
                let u = column[k + 2 * B - j];
                for (a, m) in column[k + 1 + 2 * B - j..=last + 2 * B - j].iter_mut().zip(&multipliers) {
                    *a -= m * u;
                }
            }
        }
        Ok(lu)
    }

    /// Solve `A x = b` in place (column-oriented, as LAPACK's `gbtrs`).
    pub(super) fn solve(&self, x: &mut [f64]) {
        let size = x.len();
        for k in 0..size {
            x.swap(k, self.pivots[k]);
            let below = (k + B).min(size - 1) - k;
            let xk = x[k];
            for (xi, l) in x[k + 1..=k + below].iter_mut().zip(&self.cols[k][2 * B + 1..]) {
                *xi -= l * xk;
            }
        }
        for k in (0..size).rev() {
            let column = &self.cols[k];
            x[k] /= column[2 * B];
            let xk = x[k];
            let top = k.saturating_sub(2 * B);
            for (xi, u) in x[top..k].iter_mut().zip(&column[top + 2 * B - k..2 * B]) {
                *xi -= u * xk;
            }
        }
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
