//! The stability core (§F5): every branch followed over speed by adaptive continuation, every
//! zero of a branch's damping found — including humps narrower than the speed step — and
//! located to [`StabilityParams::crossing_tolerance_m_s`]. `flutter`, quasi-linear flutter and the
//! sweep's refinement all run this code, so one design and one method give the same crossings,
//! labels and numbers whichever command asked.
//!
//! # Continuation
//! From the structural roots at rest, each requested speed is reached in steps. A step `h` is
//! accepted when, for every branch, (a) the pairing is unambiguous, (b) the root moved by at most
//! [`StabilityParams::max_move`] of its *separation* `d` (the distance to the nearest other root,
//! its conjugate `2 Im s` included, but at least [`MIN_SEPARATION_FRACTION`] `|s|`), and (c) where
//! the solver gives `ds/dU`, the linear predictions from both ends miss by at most
//! [`StabilityParams::max_prediction_error`] `d`; a lost branch (no oscillatory root continues
//! it) is located the same way. Otherwise the step is halved, down to the floor
//! `min_step_fraction × U_max`, where it is accepted and an ambiguous pairing is reported — except
//! that a branch whose nearest candidate is still more than `max_move` separations away is
//! lost there (its root turned real; the candidate is another root). After a shorter step is
//! accepted, the nearest speed rejected on the way is tried again, then the next, up to the
//! requested one: a step that must shrink `2^k`-fold (a branch lost at a speed the
//! continuation closes in on) costs about `k` solves, not `k²/2`, since the solver keeps the
//! roots of the speeds it rejected ([`super::solvers::StateSpace`]).
//! The pairing is therefore decided on steps over which every root moves little against its
//! neighbours, whatever the user's speed step.
//!
//! # Zeros between samples
//! On each accepted interval `[a, c]` where a branch's `g = ±Re s` (oriented so that `g < 0` at
//! both ends) keeps its sign, the cubic Hermite model `p` of `g` from the end values and slopes
//! is a fourth-order accurate description whose error is below the linear-prediction error
//! `e = max |g(c) − g(a) − h g'(a)|, |g(a) − g(c) + h g'(c)|` (which controls `h² g''`). The
//! interval is *safe* when `max p + e < 0`; otherwise the branch is sampled again at the
//! model's maximum (or the midpoint) and both halves are examined, down to the floor. A sign
//! change of `Re s` between samples is then located on the branch by a safeguarded Newton
//! iteration on `Re s` and `Re ds/dU` from the zero of the same Hermite model, kept in a bracket
//! that shrinks to the tolerance (`track::locate_zero`).

use super::hermite::Hermite;
use super::track::{refine_crossing, BranchSolver, Extremes, Root};

/// Separation floor of a root, as a fraction of `|s|` (so that a repeated root does not force
/// the smallest step everywhere).
pub const MIN_SEPARATION_FRACTION: f64 = 0.02;
/// Solver evaluations allowed per requested speed (beyond it steps are forced and reported).
const EVALUATIONS_PER_SPEED: usize = 40;

/// Tuning of the stability core, with documented defaults (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabilityParams {
    /// Crossing speeds are located to this tolerance [m/s] (`1e-7`).
    pub crossing_tolerance_m_s: f64,
    /// Largest root motion per step, as a fraction of its separation (`0.25`).
    pub max_move: f64,
    /// Largest linear-prediction error per step, as a fraction of the separation (`0.05`).
    pub max_prediction_error: f64,
    /// Smallest step and hump-search interval, as a fraction of the largest speed (`1e-6`).
    pub min_step_fraction: f64,
}

impl Default for StabilityParams {
    fn default() -> Self {
        StabilityParams { crossing_tolerance_m_s: 1e-7, max_move: 0.25, max_prediction_error: 0.05, min_step_fraction: 1e-6 }
    }
}

/// Every branch's root at one speed.
#[derive(Clone, Debug)]
pub struct Sample {
    /// Speed [m/s].
    pub speed_m_s: f64,
    /// Root per branch (`None` once the branch is lost).
    pub roots: Vec<Option<Root>>,
    /// Whether the speed was asked for (rather than inserted by the core).
    pub requested: bool,
    /// The extremes over every oscillatory root there, tracked or not, where the solver sees
    /// them all ([`BranchSolver::extremes`]).
    pub extremes: Option<Extremes>,
}

/// Branches followed over speed.
#[derive(Clone, Debug)]
pub struct Continuation {
    /// Accepted samples, by increasing speed.
    pub samples: Vec<Sample>,
    /// Per branch: a pairing stayed ambiguous down to the smallest step.
    pub ambiguous: Vec<bool>,
    /// Per branch: the speed from which it was lost (no oscillatory root continues it).
    pub lost_at: Vec<Option<f64>>,
    /// Whether the evaluation budget ran out and steps were accepted unchecked.
    pub budget_exhausted: bool,
}

/// A zero of one branch's damping `Re s`.
#[derive(Clone, Debug)]
pub struct BranchCrossing {
    /// Branch (mode) index.
    pub branch: usize,
    /// Speed [m/s].
    pub speed_m_s: f64,
    /// The root there.
    pub root: Root,
    /// Onset (stable below) or offset.
    pub onset: bool,
}

/// Follows every branch from `starts` (the roots at rest) through `speeds` (ascending, > 0),
/// adaptively (module docs).
pub fn continue_branches<S: BranchSolver + ?Sized>(
    solver: &S,
    speeds: &[f64],
    starts: Vec<Root>,
    params: &StabilityParams,
) -> Result<Continuation, S::Error> {
    let n = starts.len();
    let floor = floor_step(speeds, params);
    let mut out = Continuation { samples: Vec::with_capacity(speeds.len()), ambiguous: vec![false; n], lost_at: vec![None; n], budget_exhausted: false };
    let mut budget = EVALUATIONS_PER_SPEED * speeds.len();
    let (mut prev_u, mut prev): (f64, Vec<Option<Root>>) = (0.0, starts.into_iter().map(Some).collect());
    for &target in speeds {
        // Speeds rejected on the way to `target`, nearest last (each below the one before).
        let mut rejected: Vec<f64> = Vec::new();
        let mut u = target;
        loop {
            let mut next = solver.follow_all(u, &prev)?;
            budget = budget.saturating_sub(1);
            out.budget_exhausted |= budget == 0;
            let forced = u - prev_u <= floor || budget == 0;
            if !forced && !step_is_good(&prev, &next, u - prev_u, params) {
                rejected.push(u);
                u = 0.5 * (prev_u + u);
                continue;
            }
            if forced {
                drop_jumps(&prev, &mut next, params);
            }
            for (b, found) in next.iter().enumerate() {
                match found {
                    Some((_, true)) => out.ambiguous[b] = true,
                    None if prev[b].is_some() => out.lost_at[b] = Some(u),
                    _ => {}
                }
            }
            prev = next.into_iter().map(|f| f.map(|(r, _)| r)).collect();
            let extremes = solver.extremes(u)?;
            out.samples.push(Sample { speed_m_s: u, roots: prev.clone(), requested: u == target, extremes });
            prev_u = u;
            if u == target {
                break;
            }
            u = rejected.pop().unwrap_or(target);
        }
    }
    Ok(out)
}

/// Finds every zero of every branch's damping on the samples at or above `from_m_s`, sampling
/// again where a zero could hide between samples (module docs), and locates each one.
pub fn locate_crossings<S: BranchSolver + ?Sized>(
    solver: &S,
    continuation: &mut Continuation,
    from_m_s: f64,
    params: &StabilityParams,
) -> Result<Vec<BranchCrossing>, S::Error> {
    let speeds: Vec<f64> = continuation.samples.iter().map(|s| s.speed_m_s).collect();
    let floor = floor_step(&speeds, params);
    let mut budget = EVALUATIONS_PER_SPEED * speeds.len().max(1);
    let mut samples = Vec::with_capacity(continuation.samples.len());
    let mut old = std::mem::take(&mut continuation.samples).into_iter().peekable();
    while let Some(a) = old.next() {
        let next_start = old.peek().filter(|_| a.speed_m_s >= from_m_s).cloned();
        samples.push(a.clone());
        if let Some(c) = next_start {
            let mut inserted = Vec::new();
            budget = search_interval(solver, &a, &c, floor, budget, &mut inserted)?;
            samples.extend(inserted);
        }
    }
    continuation.budget_exhausted |= budget == 0;
    continuation.samples = samples;
    let mut found = Vec::new();
    for pair in continuation.samples.windows(2).filter(|w| w[0].speed_m_s >= from_m_s) {
        for (branch, (lo, hi)) in pair[0].roots.iter().zip(&pair[1].roots).enumerate() {
            let (Some(lo), Some(hi)) = (lo, hi) else { continue };
            if (lo.s.re < 0.0) == (hi.s.re < 0.0) {
                continue;
            }
            let bracket = ((pair[0].speed_m_s, lo), (pair[1].speed_m_s, hi));
            if let Some((speed_m_s, root)) = refine_crossing(solver, bracket.0, bracket.1, params.crossing_tolerance_m_s)? {
                found.push(BranchCrossing { branch, speed_m_s, root, onset: lo.s.re < 0.0 });
            }
        }
    }
    found.sort_by(|x, y| x.speed_m_s.total_cmp(&y.speed_m_s));
    Ok(found)
}

/// The smallest step [m/s]: `min_step_fraction` of the largest speed.
fn floor_step(speeds: &[f64], params: &StabilityParams) -> f64 {
    params.min_step_fraction * speeds.iter().copied().fold(f64::MIN_POSITIVE, f64::max)
}

/// Whether the step from `prev` to `next` (length `h`) resolves every branch (module docs).
fn step_is_good(prev: &[Option<Root>], next: &[Option<(Root, bool)>], h: f64, params: &StabilityParams) -> bool {
    prev.iter().zip(next).enumerate().all(|(b, pair)| match pair {
        (Some(_), None) => false,
        (Some(p), Some((r, ambiguous))) => {
            let d = separation(prev, b, p);
            let moved_ok = (r.s - p.s).norm() <= params.max_move * d;
            let predicted_ok = match (p.slope, r.slope) {
                (Some(dp), Some(dr)) => {
                    let miss = (r.s - p.s - dp * h).norm().max((p.s - r.s + dr * h).norm());
                    miss <= params.max_prediction_error * d
                }
                _ => true,
            };
            !ambiguous && moved_ok && predicted_ok
        }
        _ => true,
    })
}

/// At the smallest step a branch whose best candidate is still far away (more than
/// `max_move` separations) has no continuation: its root left the oscillatory set (it turned
/// real) and another root happens to be nearest. The branch is lost there, never continued
/// onto that other root.
fn drop_jumps(prev: &[Option<Root>], next: &mut [Option<(Root, bool)>], params: &StabilityParams) {
    for (b, found) in next.iter_mut().enumerate() {
        if let (Some(p), Some((r, _))) = (&prev[b], &*found) {
            if (r.s - p.s).norm() > params.max_move * separation(prev, b, p) {
                *found = None;
            }
        }
    }
}

/// Distance from branch `b`'s root `p` to the nearest other root (its conjugate included),
/// at least [`MIN_SEPARATION_FRACTION`] `|s|`.
fn separation(roots: &[Option<Root>], b: usize, p: &Root) -> f64 {
    let others = roots.iter().enumerate().filter(|(c, _)| *c != b).filter_map(|(_, r)| r.as_ref()).map(|r| (r.s - p.s).norm());
    others.fold(2.0 * p.s.im.abs(), f64::min).max(MIN_SEPARATION_FRACTION * p.s.norm())
}

/// Examines `[a, c]` for zeros hidden between the samples, appending (in speed order) every
/// sample it adds; returns the evaluation budget left.
fn search_interval<S: BranchSolver + ?Sized>(
    solver: &S,
    a: &Sample,
    c: &Sample,
    floor: f64,
    mut budget: usize,
    inserted: &mut Vec<Sample>,
) -> Result<usize, S::Error> {
    let h = c.speed_m_s - a.speed_m_s;
    if h <= floor || budget == 0 {
        return Ok(budget);
    }
    let probe = a.roots.iter().zip(&c.roots).filter_map(|(ra, rc)| hump_probe(ra.as_ref()?, rc.as_ref()?, h)).fold(None, |acc: Option<f64>, t| {
        Some(acc.map_or(t, |best| if (t - 0.5).abs() < (best - 0.5).abs() { t } else { best }))
    });
    let Some(t) = probe else { return Ok(budget) };
    let u = a.speed_m_s + t * h;
    let roots = solver.follow_all(u, &a.roots)?.into_iter().map(|f| f.map(|(r, _)| r)).collect();
    let mid = Sample { speed_m_s: u, roots, requested: false, extremes: solver.extremes(u)? };
    budget = search_interval(solver, a, &mid, floor, budget - 1, inserted)?;
    inserted.push(mid.clone());
    search_interval(solver, &mid, c, floor, budget, inserted)
}

/// Where to sample `[a, c]` again for one branch (a fraction `t ∈ (0, 1)`), or `None` when the
/// interval is safe or its ends already differ in sign (module docs).
fn hump_probe(ra: &Root, rc: &Root, h: f64) -> Option<f64> {
    let (fa, fc) = (ra.s.re, rc.s.re);
    if (fa < 0.0) != (fc < 0.0) {
        return None;
    }
    let sigma = if fa < 0.0 { 1.0 } else { -1.0 };
    let (ga, gc) = (sigma * fa, sigma * fc);
    let (ma, mc) = match (ra.slope, rc.slope) {
        (Some(da), Some(dc)) => (sigma * da.re * h, sigma * dc.re * h),
        _ => (gc - ga, gc - ga),
    };
    let error = (gc - ga - ma).abs().max((ga - gc + mc).abs());
    let model = Hermite { g0: ga, m0: ma, g1: gc, m1: mc };
    let interior = model.stationary_points().into_iter().flatten().filter(|t| *t > 0.0 && *t < 1.0);
    let (t_max, p_max) = interior.map(|t| (t, model.at(t))).fold((f64::NAN, ga.max(gc)), |best, cand| if cand.1 > best.1 { cand } else { best });
    if p_max + error < 0.0 {
        return None;
    }
    Some(if t_max.is_finite() { t_max.clamp(0.1, 0.9) } else { 0.5 })
}

#[cfg(test)]
mod tests {
    use super::super::solvers::{structural_roots, StateSpace};
    use super::super::track::{BranchSolver, Root};
    use crate::flutter::Flow;
    use crate::{Case, StripTheory, WingModel};

    /// The crossing location's `follow` at a speed the solver does not keep (vectors for the
    /// near candidates only, the slope for the one chosen) gives bit for bit the root, shape,
    /// slope and flag of the full solve at that speed (every vector, as the continuation keeps
    /// them), from seeds at rest (poor matches: several candidates shaped) and just below.
    #[test]
    fn follow_with_vectors_for_the_near_candidates_only_is_the_full_solve_bit_for_bit() {
        let case = Case::load(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/goland.toml").as_ref()).unwrap();
        let model = WingModel::build(&case, StripTheory::Sst).unwrap().model;
        let at_rest: Vec<Option<Root>> = structural_roots(&model).into_iter().map(Some).collect();
        for u in [2.0, 60.0, 137.0, 200.0, 250.0] {
            let below = StateSpace::new(&model, Flow::Unsteady).follow_all(u - 0.5, &at_rest).unwrap();
            let seeds = at_rest.iter().flatten().chain(below.iter().flatten().map(|(r, _)| r));
            for seed in seeds {
                let near_only = StateSpace::new(&model, Flow::Unsteady).follow(u, seed).unwrap();
                let full_solver = StateSpace::new(&model, Flow::Unsteady);
                full_solver.extremes(u).unwrap();
                let full = full_solver.follow(u, seed).unwrap();
                let key = |f: &Option<(Root, bool)>| f.as_ref().map(|(r, amb)| (r.s, r.shape.clone(), r.slope, *amb));
                assert_eq!(key(&near_only), key(&full), "{u} m/s, seed {}", seed.s);
                assert!(full.is_some_and(|(r, _)| r.slope.is_some()), "{u} m/s: a slope");
            }
        }
    }
}
