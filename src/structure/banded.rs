//! The banded pencil of §S4: joint variables `(w_i, θ_i)` interleaved, in which the mass
//! matrix is banded and the stiffness pentadiagonal (half-bandwidth 4), with its band kernels.

use super::{BarChain, ModeError};

/// Half-bandwidth of the interleaved pencil: `w_i` couples to `w_{i−2}` through the bending
/// springs (index distance 4).
pub(super) const HALF_BAND: usize = 4;
/// Symmetric band matrix, lower band stored by rows: `band[i][d] = A[i][i−d]`.
pub(super) struct Band {
    pub(super) band: Vec<[f64; HALF_BAND + 1]>,
}

impl Band {
    pub(super) fn zeros(size: usize) -> Band {
        Band { band: vec![[0.0; HALF_BAND + 1]; size] }
    }

    /// `A += weight · cᵀc` for a sparse row `c` of `L` (index, coefficient) pairs (`L` fixed at
    /// compile time, so the loops unroll).
    fn add_outer<const L: usize>(&mut self, row: [(usize, f64); L], weight: f64) {
        for &(i, ci) in &row {
            for &(j, cj) in &row {
                if j <= i {
                    self.band[i][i - j] += weight * ci * cj;
                }
            }
        }
    }

    /// `y = A x` ([`Band::mul_rows`] with one column).
    pub(super) fn mul(&self, x: &[f64], y: &mut [f64]) {
        self.mul_rows_fixed::<1>(x, y, 1);
    }

    /// In-place banded Cholesky `A = LLᵀ`; fails when `A` is not positive definite.
    pub(super) fn cholesky(mut self) -> Result<Band, ModeError> {
        for i in 0..self.band.len() {
            let (above, rest) = self.band.split_at_mut(i);
            let above = &*above;
            let row = &mut rest[0];
            let positive = match i {
                0 => cholesky_row::<0>(row, &[]),
                1 => cholesky_row::<1>(row, above.try_into().expect("one row above")),
                2 => cholesky_row::<2>(row, above.try_into().expect("two rows above")),
                3 => cholesky_row::<3>(row, above.try_into().expect("three rows above")),
                _ => cholesky_row::<HALF_BAND>(row, above[i - HALF_BAND..].try_into().expect("a full band above")),
            };
            if !positive {
                return Err(ModeError::Singular);
            }
        }
        Ok(self)
    }

    /// `Y = A X` for a block `X` of `b` columns stored by rows (`x[i b + c] = X[i][c]`, and
    /// `y` alike): each column gets exactly the operations of [`Band::mul`], in the same order;
    /// row by row, the columns are adjacent, so they run in SIMD lanes.
    pub(super) fn mul_rows(&self, x: &[f64], y: &mut [f64], b: usize) {
        match b {
            5 => self.mul_rows_fixed::<5>(x, y, b),
            9 => self.mul_rows_fixed::<9>(x, y, b),
            _ => self.mul_rows_fixed::<0>(x, y, b),
        }
    }

    /// [`Band::mul_rows`] with the block width `B` fixed at compile time (single vectors from
    /// [`Band::mul`], the 3- and 6-mode blocks), or `B = 0` and the width `b_dyn`.
    #[inline(always)]
    fn mul_rows_fixed<const B: usize>(&self, x: &[f64], y: &mut [f64], b_dyn: usize) {
        let b = if B == 0 { b_dyn } else { B };
        for (i, band) in self.band.iter().enumerate() {
            let (done, rest) = y.split_at_mut(i * b);
            let (yi, xi) = (&mut rest[..b], &x[i * b..(i + 1) * b]);
            // Rows below i are not yet touched: each starts as `0.0 + A_ii x_i`, as if zeroed.
            yi.iter_mut().zip(xi).for_each(|(y, x)| *y = 0.0 + band[0] * x);
            // The rows i − width … i − 1 above (the full band a constant width, so it unrolls).
            let width = HALF_BAND.min(i);
            let (xs, ys) = (&x[(i - width) * b..i * b], &mut done[(i - width) * b..]);
            with_width(width, |width| mul_rows_above::<B>(band, width, b, xs, ys, yi, xi));
        }
    }

    /// Solve `LLᵀ X = B` in place with this Cholesky factor for a block stored by rows (as in
    /// [`Band::mul_rows`]): per column the substitutions of a single right-hand side, in the
    /// same order, the columns side by side.
    pub(super) fn solve_rows(&self, x: &mut [f64], b: usize) {
        match b {
            5 => self.solve_rows_fixed::<5>(x, b),
            9 => self.solve_rows_fixed::<9>(x, b),
            _ => self.solve_rows_fixed::<0>(x, b),
        }
    }

    /// [`Band::solve_rows`] with the block width fixed as in [`Band::mul_rows_fixed`].
    #[inline(always)]
    fn solve_rows_fixed<const B: usize>(&self, x: &mut [f64], b_dyn: usize) {
        let b = if B == 0 { b_dyn } else { B };
        let n = self.band.len();
        for i in 0..n {
            let (done, rest) = x.split_at_mut(i * b);
            let xi = &mut rest[..b];
            let width = HALF_BAND.min(i);
            let above = &done[(i - width) * b..];
            with_width(width, |width| {
                for d in 1..width + 1 {
                    let (a, xd) = (self.band[i][d], &above[(width - d) * b..(width - d + 1) * b]);
                    xi.iter_mut().zip(xd).for_each(|(s, x)| *s -= a * x);
                }
            });
            xi.iter_mut().for_each(|s| *s /= self.band[i][0]);
        }
        for i in (0..n).rev() {
            let (head, later) = x.split_at_mut((i + 1) * b);
            let xi = &mut head[i * b..];
            let width = HALF_BAND.min(n - 1 - i);
            let (below, later) = (&self.band[i + 1..i + 1 + width], &later[..width * b]);
            with_width(width, |width| {
                for d in 1..width + 1 {
                    let (a, xd) = (below[d - 1][d], &later[(d - 1) * b..d * b]);
                    xi.iter_mut().zip(xd).for_each(|(s, x)| *s -= a * x);
                }
            });
            xi.iter_mut().for_each(|s| *s /= self.band[i][0]);
        }
    }
}

/// Row `i` of the banded Cholesky factor in place, from the `W` factor rows above it (`W` =
/// `min(i, HALF_BAND)`, a compile-time constant so the loops unroll): for `d = W … 0`
/// (`j = i − d`), `s = A_ij − Σ_k L_ik L_jk` over `k` ascending, then `L_ij = s / L_jj`, or
/// `L_ii = √s` (`false` when `s` is not positive).
#[inline(always)]
fn cholesky_row<const W: usize>(row: &mut [f64; HALF_BAND + 1], above: &[[f64; HALF_BAND + 1]; W]) -> bool {
    for d in (1..W + 1).rev() {
        let lj = &above[W - d];
        let mut sum = row[d];
        for e in (d + 1..W + 1).rev() {
            sum -= row[e] * lj[e - d];
        }
        row[d] = sum / lj[0];
    }
    let mut sum = row[0];
    for e in (1..W + 1).rev() {
        sum -= row[e] * row[e];
    }
    row[0] = sum.sqrt();
    sum > 0.0
}

/// `f(width)` for a row's count of band neighbours, with the full band as a compile-time
/// constant (the interior rows), so that the loops over it unroll.
#[inline(always)]
fn with_width<T>(width: usize, mut f: impl FnMut(usize) -> T) -> T {
    if width == HALF_BAND {
        f(HALF_BAND)
    } else {
        f(width)
    }
}

/// The off-diagonal part of row `i` of [`Band::mul_rows`]: for `d = 1 … width`,
/// `Y_i += A_{i,i−d} X_{i−d}` and `Y_{i−d} += A_{i,i−d} X_i`, where `xs`, `ys` hold the rows
/// `i − width … i − 1` and `yi`, `xi` row `i`.
#[inline(always)]
fn mul_rows_above<const B: usize>(band: &[f64; HALF_BAND + 1], width: usize, b: usize, xs: &[f64], ys: &mut [f64], yi: &mut [f64], xi: &[f64]) {
    let b = if B == 0 { b } else { B };
    for d in 1..width + 1 {
        let at = (width - d) * b;
        let (a, xd, yd) = (band[d], &xs[at..at + b], &mut ys[at..at + b]);
        for c in 0..b {
            yi[c] += a * xd[c];
            yd[c] += a * xi[c];
        }
    }
}

/// `aᵀ b` of two shapes (summed in order).
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Interleaved index of `w_i` and `θ_i`.
pub(super) fn w(i: usize) -> usize {
    2 * i
}
pub(super) fn th(i: usize) -> usize {
    2 * i + 1
}

/// Interleaved joint variables `x = T⁻¹χ` of a shape `χ = (φ, θ)` (§S3: `w_i = Σ_{j≤i} l_j φ_j`).
pub(super) fn to_joint(chain: &BarChain, shape: &[f64]) -> Vec<f64> {
    let n = chain.len();
    let mut x = vec![0.0; 2 * n];
    for (i, wi) in chain.joint_deflection(&shape[..n]).into_iter().enumerate() {
        x[w(i)] = wi;
        x[th(i)] = shape[n + i];
    }
    x
}

/// The shape `χ = T x` of joint variables `x`: `φ_i = (w_i − w_{i−1})/l_i`.
pub(super) fn from_joint(chain: &BarChain, x: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; 2 * chain.len()];
    from_joint_into(chain, x, &mut out);
    out
}

/// [`from_joint`] into `out` (every entry written).
pub(super) fn from_joint_into(chain: &BarChain, x: &[f64], out: &mut [f64]) {
    let n = chain.len();
    let mut inboard = 0.0;
    for (i, s) in chain.segments.iter().enumerate() {
        out[i] = (x[w(i)] - inboard) / s.length;
        out[n + i] = x[th(i)];
        inboard = x[w(i)];
    }
}

/// `Tᵀ g` for a generalised force `g` on `χ = (φ, θ)`: `(Tᵀg)_{w_i} = g_i/l_i − g_{i+1}/l_{i+1}`.
pub(super) fn joint_transpose(chain: &BarChain, g: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; 2 * chain.len()];
    joint_transpose_into(chain, g, &mut out);
    out
}

/// [`joint_transpose`] into `out` (every entry written).
pub(super) fn joint_transpose_into(chain: &BarChain, g: &[f64], out: &mut [f64]) {
    let n = chain.len();
    for (i, s) in chain.segments.iter().enumerate() {
        let outboard = if i + 1 < n { g[i + 1] / chain.segments[i + 1].length } else { 0.0 };
        out[w(i)] = g[i] / s.length - outboard;
        out[th(i)] = g[n + i];
    }
}

/// Stiffness and mass of the chain in interleaved joint variables (§S2, §S3, §S4 cost note).
pub(super) fn assemble(chain: &BarChain) -> (Band, Band) {
    let n = chain.len();
    let mut k = Band::zeros(2 * n);
    let mut m = Band::zeros(2 * n);
    let segs = &chain.segments;
    for (i, s) in segs.iter().enumerate() {
        // Δφ_i = φ_i − φ_{i−1}, φ_i = (w_i − w_{i−1}) / l_i, w_{−1} = φ_{−1} = 0.
        let (outer, spring) = ((w(i), 1.0 / s.length), s.bending_spring);
        match i {
            0 => k.add_outer([outer], spring),
            1 => k.add_outer([outer, (w(0), -1.0 / s.length - 1.0 / segs[0].length)], spring),
            _ => {
                let prev = segs[i - 1].length;
                k.add_outer([outer, (w(i - 1), -1.0 / s.length - 1.0 / prev), (w(i - 2), 1.0 / prev)], spring);
            }
        }
        // Midpoint CG: ζ_i − x θ_i with ζ_i = (w_{i−1} + w_i)/2.
        let (cg, inertia) = ([(w(i), 0.5), (th(i), -s.x_cg)], s.mass * s.length);
        if i == 0 {
            k.add_outer([(th(i), 1.0)], s.torsion_spring);
            m.add_outer(cg, inertia);
        } else {
            k.add_outer([(th(i), 1.0), (th(i - 1), -1.0)], s.torsion_spring);
            m.add_outer([cg[0], cg[1], (w(i - 1), 0.5)], inertia);
        }
        m.add_outer([(th(i), 1.0)], s.inertia * s.length);
    }
    for p in &chain.bodies {
        m.add_outer([(w(p.joint), 1.0), (th(p.joint), -p.x)], p.mass);
        m.add_outer([(th(p.joint), 1.0)], p.inertia);
    }
    (k, m)
}

/// `G x = S^{1/2} D x`: each spring's √stiffness × its deformation, for interleaved joint
/// variables `x` (§S2, §S4).
pub(super) fn spring_deformations(chain: &BarChain, x: &[f64], out: &mut [f64]) {
    let (mut w_prev, mut phi_prev, mut theta_prev) = (0.0, 0.0, 0.0);
    for (i, s) in chain.segments.iter().enumerate() {
        let phi = (x[w(i)] - w_prev) / s.length;
        out[w(i)] = s.bending_spring.sqrt() * (phi - phi_prev);
        out[th(i)] = s.torsion_spring.sqrt() * (x[th(i)] - theta_prev);
        (w_prev, phi_prev, theta_prev) = (x[w(i)], phi, x[th(i)]);
    }
}

