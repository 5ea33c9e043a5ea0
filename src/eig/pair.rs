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
use super::francis::{chase_start, last_step, step3, Bulge, Sweeps};
use super::hessenberg::reduce_to_hessenberg;
use super::rows::{Flat, Rows};
use super::{all_finite, eigenvalues_in_place, max_sweeps, EigError};

/// [`eigenvalues_in_place`] of two row-major `n × n` matrices (both destroyed), element `i` of
/// each array belonging to matrix `i`: the same results to the bit, in less time than two calls.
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
    let cap = max_sweeps(n);
    match n {
        6 => pair::<6>([a0, a1], n, [re0, re1], [im0, im1], cap),
        12 => pair::<12>([a0, a1], n, [re0, re1], [im0, im1], cap),
        _ => pair::<0>([a0, a1], n, [re0, re1], [im0, im1], cap),
    }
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
/// (`N` as in the one-matrix kernel: the order if fixed at compile time, else 0).
fn pair<const N: usize>(a: [&mut [f64]; 2], n: usize, re: [&mut [f64]; 2], im: [&mut [f64]; 2], cap: usize) -> [Result<usize, EigError>; 2] {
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
        interleave(Lane::new(&mut h0, n, re0, im0, cap), Lane::new(&mut h1, n, re1, im1, cap))
    } else {
        let (h0, h1) = (&mut a0.as_chunks_mut::<N>().0[..N], &mut a1.as_chunks_mut::<N>().0[..N]);
        interleave(Lane::new(h0, N, re0, im0, cap), Lane::new(h1, N, re1, im1, cap))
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

    /// The next chase step, after the deflations and shifts of a new sweep when none is under
    /// way (the one-matrix chase's steps: the first from the bulge start's column, the one
    /// before the last over all the window's rows, then the last); `false` once ended.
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
        let (Bulge { l, m, first }, hi) = (bulge, self.state.hi);
        if k + 2 == hi {
            last_step(self.h, l, hi);
            self.chase = None;
        } else {
            if k == m {
                step3(self.h, k, l..hi.min(k + 4), hi, Some(first), l != m);
            } else {
                step3(self.h, k, l..hi.min(k + 4), hi, None, false);
            }
            self.chase = Some((bulge, k + 1));
        }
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
