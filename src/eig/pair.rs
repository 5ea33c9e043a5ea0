//! Two independent eigenvalue problems of one order solved together, their Francis QR chases
//! interleaved one bulge step at a time.
//!
//! A chase step's reflector needs the previous step's column update (a square root, two
//! divisions and a few multiply-adds in a row), so one 12×12 chase is bound by that dependent
//! chain, not by the core's throughput. Two chases in one loop — a step of the first matrix,
//! then a step of the second — give an out-of-order core two independent chains to overlap.
//! Each matrix keeps its own window, shifts, deflations, sweep count and cap; every entry sees
//! the operations of the one-matrix kernel ([`super::eigenvalues_in_place`]) in the same order,
//! so the eigenvalues, sweep counts and errors are its bits.

use super::balance::balance;
use super::francis::{chase_start, chase_step, Bulge, Sweeps};
use super::hessenberg::reduce_to_hessenberg;
use super::rows::{Flat, Rows};
use super::{all_finite, eigenvalues_in_place, max_sweeps, EigError};

/// [`eigenvalues_in_place`] of two row-major `n × n` matrices (both destroyed), element `i` of
/// each array belonging to matrix `i`: the same results to the bit as two calls, with the two QR
/// iterations interleaved so that their dependent chains overlap.
///
/// # Errors
/// Per matrix, as [`eigenvalues_in_place`]; one matrix's error does not affect the other's result.
pub fn eigenvalues_pair_in_place(a: [&mut [f64]; 2], n: usize, out_re: [&mut [f64]; 2], out_im: [&mut [f64]; 2]) -> [Result<usize, EigError>; 2] {
    let [a0, a1] = a;
    let [re0, re1] = out_re;
    let [im0, im1] = out_im;
    let fits = |a: &[f64], re: &[f64], im: &[f64]| a.len() == n * n && re.len() >= n && im.len() >= n && all_finite(a);
    if !fits(a0, re0, im0) || !fits(a1, re1, im1) {
        // A matrix the kernel refuses has no chase to share: one after the other.
        return [eigenvalues_in_place(a0, n, re0, im0), eigenvalues_in_place(a1, n, re1, im1)];
    }
    let caps = [max_sweeps(n); 2];
    at_order!(n, pair([a0, a1], n, [re0, re1], [im0, im1], caps))
}

/// Eigenvalues of `count` matrices of order `n` in order: `fill(i, a)` writes matrix `i`
/// (row-major) into `a`, `take` gets its eigenvalues `(re, im)` (as [`eigenvalues_in_place`]
/// orders them) or its error and returns whether to go on. The first matrix is solved alone,
/// the others two at a time ([`eigenvalues_pair_in_place`]): a stop after the first wastes no
/// solve, a later one at most one.
pub fn eigenvalues_in_order(
    n: usize,
    count: usize,
    mut fill: impl FnMut(usize, &mut [f64]),
    mut take: impl FnMut(Result<(&[f64], &[f64]), EigError>) -> bool,
) {
    let [mut a0, mut a1] = [vec![0.0; n * n], vec![0.0; n * n]];
    let [mut re0, mut re1, mut im0, mut im1] = [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let mut i = 0;
    while i < count {
        let two = i > 0 && i + 1 < count;
        fill(i, &mut a0);
        let results = if two {
            fill(i + 1, &mut a1);
            eigenvalues_pair_in_place([&mut a0, &mut a1], n, [&mut re0, &mut re1], [&mut im0, &mut im1])
        } else {
            [eigenvalues_in_place(&mut a0, n, &mut re0, &mut im0), Ok(0)]
        };
        for (result, (re, im)) in results.into_iter().zip([(&re0, &im0), (&re1, &im1)]).take(1 + usize::from(two)) {
            if !take(result.map(|_| (&re[..], &im[..]))) {
                return;
            }
        }
        i += 1 + usize::from(two);
    }
}

/// Balancing and reduction one matrix after the other, then the two QR iterations interleaved
/// (`N` as in the one-matrix kernel: the order if fixed at compile time, else 0), each matrix
/// with its own sweep cap.
fn pair<const N: usize>(a: [&mut [f64]; 2], n: usize, re: [&mut [f64]; 2], im: [&mut [f64]; 2], [cap0, cap1]: [usize; 2]) -> [Result<usize, EigError>; 2] {
    let [a0, a1] = a;
    let [re0, re1] = re;
    let [im0, im1] = im;
    for (a, re, im) in [(&mut *a0, &mut *re0, &mut *im0), (&mut *a1, &mut *re1, &mut *im1)] {
        balance::<N>(a, n, None);
        reduce_to_hessenberg::<N>(a, n, re, im, None);
    }
    let (re0, im0, re1, im1) = (&mut re0[..n], &mut im0[..n], &mut re1[..n], &mut im1[..n]);
    if N == 0 {
        let (mut h0, mut h1) = (Flat { h: &mut a0[..n * n], n }, Flat { h: &mut a1[..n * n], n });
        interleave(Lane::new(&mut h0, n, re0, im0, cap0), Lane::new(&mut h1, n, re1, im1, cap1))
    } else {
        let (h0, h1) = (&mut a0.as_chunks_mut::<N>().0[..N], &mut a1.as_chunks_mut::<N>().0[..N]);
        interleave(Lane::new(h0, N, re0, im0, cap0), Lane::new(h1, N, re1, im1, cap1))
    }
}

/// One step of each lane per round while both run, then the one left on its own.
#[inline(never)]
fn interleave<R: Rows + ?Sized>(mut a: Lane<'_, R>, mut b: Lane<'_, R>) -> [Result<usize, EigError>; 2] {
    // `&`, not `&&`: both lanes step in every round.
    while a.advance() & b.advance() {}
    while a.advance() {}
    while b.advance() {}
    [a.result(), b.result()]
}

/// One matrix's QR iteration, resumable after every chase step.
struct Lane<'a, R: ?Sized> {
    h: &'a mut R,
    wr: &'a mut [f64],
    wi: &'a mut [f64],
    state: Sweeps,
    /// The sweep under way and its next chase step `k`.
    chase: Option<(Bulge, usize)>,
    /// `Some` once the iteration has ended.
    end: Option<Result<(), EigError>>,
}

impl<'a, R: Rows + ?Sized> Lane<'a, R> {
    fn new(h: &'a mut R, n: usize, wr: &'a mut [f64], wi: &'a mut [f64], cap: usize) -> Self {
        let state = Sweeps::new(h, n, cap);
        Lane { h, wr, wi, state, chase: None, end: None }
    }

    /// The next chase step (the one-matrix chase's, [`chase_step`]), after the deflations and
    /// shifts of a new sweep when none is under way; `false` once ended.
    #[inline(always)]
    fn advance(&mut self) -> bool {
        if self.end.is_some() {
            return false;
        }
        let (bulge, k) = match self.chase {
            Some(under_way) => under_way,
            None => match self.state.next(self.h, self.wr, self.wi) {
                Ok(Some(bulge)) => {
                    let first = chase_start(self.h, bulge.m, self.state.hi, bulge.first);
                    (Bulge { first, ..bulge }, bulge.m)
                }
                Ok(None) => return self.ended(Ok(())),
                Err(e) => return self.ended(Err(e)),
            },
        };
        self.chase = if chase_step(self.h, bulge, k, self.state.hi) { None } else { Some((bulge, k + 1)) };
        true
    }

    fn ended(&mut self, end: Result<(), EigError>) -> bool {
        self.end = Some(end);
        false
    }

    /// The sweeps used, or the error (as the one-matrix kernel returns them).
    fn result(&self) -> Result<usize, EigError> {
        match &self.end {
            Some(Err(e)) => Err(e.clone()),
            _ => Ok(self.state.sweeps()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::eigenvalues_in_place_with_cap;
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Result, final matrix and eigenvalues, as bits.
    type Bits = (Result<usize, EigError>, Vec<u64>);

    fn bits(r: Result<usize, EigError>, a: &[f64], re: &[f64], im: &[f64]) -> Bits {
        (r, a.iter().chain(re).chain(im).map(|v| v.to_bits()).collect())
    }

    /// The one-matrix kernel with sweep cap `cap`.
    fn single(a: &[f64], n: usize, cap: usize) -> Bits {
        let (mut a, mut re, mut im) = (a.to_vec(), vec![0.0; n], vec![0.0; n]);
        let r = eigenvalues_in_place_with_cap(&mut a, n, &mut re, &mut im, cap);
        bits(r, &a, &re, &im)
    }

    /// The pair kernel: `caps` given (through `pair`), else the public entry.
    fn paired(a: [&[f64]; 2], n: usize, caps: Option<[usize; 2]>) -> [Bits; 2] {
        let [mut a0, mut a1] = a.map(<[f64]>::to_vec);
        let [mut re0, mut re1, mut im0, mut im1] = [(); 4].map(|()| vec![0.0; n]);
        let (ab, re, im) = ([&mut a0[..], &mut a1[..]], [&mut re0[..], &mut re1[..]], [&mut im0[..], &mut im1[..]]);
        let [r0, r1] = match caps {
            None => eigenvalues_pair_in_place(ab, n, re, im),
            Some(caps) => at_order!(n, pair(ab, n, re, im, caps)),
        };
        [bits(r0, &a0, &re0, &im0), bits(r1, &a1, &re1, &im1)]
    }

    /// A random matrix: dense, with a zero block (early deflation), scaled by 1e±150
    /// (balancing, the normalised reflector) or a cyclic shift (exceptional shifts only).
    fn matrix(rng: &mut ChaCha8Rng, n: usize, kind: usize) -> Vec<f64> {
        (0..n * n)
            .map(|idx| match (idx / n, idx % n, kind % 4) {
                (i, j, 3) => f64::from(u8::from(i == j + 1 || (i == 0 && j + 1 == n))),
                (i, j, 1) if i > n / 2 && j < n / 2 => 0.0,
                (_, _, 2) => 10f64.powi(rng.gen_range(-150..150)) * rng.gen_range(-1.0..1.0),
                _ => rng.gen_range(-1.0..1.0),
            })
            .collect()
    }

    #[test]
    fn pairs_give_the_single_kernel_s_bits_for_each_matrix() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for n in [0, 1, 2, 3, 5, 6, 7, 12, 13, 24] {
            for case in 0..40 {
                let (a, b) = (matrix(&mut rng, n, case), matrix(&mut rng, n, case / 4));
                let [got_a, got_b] = paired([&a, &b], n, None);
                assert_eq!(got_a, single(&a, n, max_sweeps(n)), "n = {n}, case {case}, first");
                assert_eq!(got_b, single(&b, n, max_sweeps(n)), "n = {n}, case {case}, second");
                assert!(got_a.0.is_ok() && got_b.0.is_ok(), "n = {n}, case {case}");
            }
        }
    }

    #[test]
    fn a_failing_matrix_leaves_its_partner_s_result_alone() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        for n in [5, 6, 12] {
            let (good, other) = (matrix(&mut rng, n, 0), matrix(&mut rng, n, 0));
            let mut bad = other.clone();
            bad[n + 1] = f64::NAN;
            let want = single(&good, n, max_sweeps(n));
            assert!(want.0.is_ok());
            // Non-finite: refused before any work, in either place.
            let [g, b] = paired([&good, &bad], n, None);
            assert_eq!((g, b.0), (want.clone(), Err(EigError::NonFinite)), "n = {n}");
            let [b, g] = paired([&bad, &good], n, None);
            assert_eq!((g, b.0), (want.clone(), Err(EigError::NonFinite)), "n = {n}");
            // The sweep cap: two sweeps are too few for the partner (the partly reduced matrix
            // as the single kernel leaves it), the good one runs to the end.
            for (caps, k) in [([max_sweeps(n), 2], 1), ([2, max_sweeps(n)], 0)] {
                let both = if k == 1 { [&good[..], &other[..]] } else { [&other[..], &good[..]] };
                let got = paired(both, n, Some(caps));
                let capped = single(&other, n, 2);
                assert!(matches!(capped.0, Err(EigError::NoConvergence { sweeps: 2, .. })), "n = {n}: {:?}", capped.0);
                assert_eq!(got[k], capped, "n = {n}, capped");
                assert_eq!(got[1 - k], want, "n = {n}, partner");
            }
        }
    }

    #[test]
    fn in_order_hands_every_solve_over_in_order_and_stops_when_told() {
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let n = 12;
        let mut matrices: Vec<Vec<f64>> = (0..7).map(|_| matrix(&mut rng, n, 0)).collect();
        matrices[4][3] = f64::INFINITY;
        let want: Vec<_> = matrices.iter().map(|a| single(a, n, max_sweeps(n))).collect();
        for stop_after in 1..=matrices.len() {
            let mut got = Vec::new();
            eigenvalues_in_order(n, matrices.len(), |i, a| a.copy_from_slice(&matrices[i]), |solved| {
                got.push(solved.map(|(re, im)| re.iter().chain(im).map(|v| v.to_bits()).collect::<Vec<_>>()));
                got.len() < stop_after
            });
            let want: Vec<_> = want[..stop_after].iter().map(|(r, b)| r.clone().map(|_| b[n * n..].to_vec())).collect();
            assert_eq!(got, want, "stop after {stop_after}");
        }
    }
}
