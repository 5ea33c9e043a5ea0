//! Mode tracking over speed (§F5): each structural mode is followed as a branch of roots `s(U)`,
//! candidate roots are paired with branches by the modal assurance criterion, and a zero of a
//! branch's damping between two speeds is located by a safeguarded Newton iteration on the
//! damping and its speed derivative, kept in a bracket ([`locate_zero`]).

use super::eigen::{mac, C64};
use super::hermite::Hermite;
use super::FlutterError;
use nalgebra::DVector;

/// One tracked root: eigenvalue, modal shape `q̃` and, where the solver knows it, `ds/dU`.
#[derive(Clone, Debug)]
pub struct Root {
    /// `s` [1/s].
    pub s: C64,
    /// Modal-coordinate shape (first `n_r` state components).
    pub shape: DVector<C64>,
    /// `ds/dU` [1/m] from the left and right eigenvectors (§F5), when the solver provides it.
    pub slope: Option<C64>,
}

/// Anything that can continue a branch to a new speed from a seed root of the same branch.
/// Generic over its error type, so a solver that builds its model per speed (quasi-linear, §N)
/// reports its own failures.
pub trait BranchSolver {
    /// What can go wrong while solving at one speed.
    type Error: From<FlutterError>;

    /// The root at `speed_m_s` that continues `seed`; `None` when the branch is lost
    /// (no oscillatory root continues it, §F3). The flag is true when the pairing was ambiguous.
    fn follow(&self, speed_m_s: f64, seed: &Root) -> Result<Option<(Root, bool)>, Self::Error>;

    /// Continue several branches at once. The default follows each independently (p-k
    /// iterates per mode); solvers that see every root at once assign them exclusively.
    fn follow_all(&self, speed_m_s: f64, seeds: &[Option<Root>]) -> Result<Vec<Option<(Root, bool)>>, Self::Error> {
        seeds.iter().map(|s| s.as_ref().map_or(Ok(None), |seed| self.follow(speed_m_s, seed))).collect()
    }

    /// The extremes over every oscillatory root at `speed_m_s`, tracked or not (the
    /// tracking-free check of §F5 and the margin), for solvers that see all roots at once;
    /// `None` otherwise.
    fn extremes(&self, _speed_m_s: f64) -> Result<Option<Extremes>, Self::Error> {
        Ok(None)
    }
}

/// Extremes over every oscillatory root at one speed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremes {
    /// The largest `Re s` [1/s] (`−∞` without oscillatory roots).
    pub(crate) max_real: f64,
    /// The least damping ratio `−Re s/|s|` (`+∞` without oscillatory roots).
    pub min_damping_ratio: f64,
}

impl Extremes {
    /// The extremes of `roots`.
    pub fn of(roots: impl IntoIterator<Item = C64>) -> Extremes {
        roots.into_iter().fold(Extremes { max_real: f64::NEG_INFINITY, min_damping_ratio: f64::INFINITY }, |e, s| Extremes {
            max_real: e.max_real.max(s.re),
            min_damping_ratio: e.min_damping_ratio.min(-s.re / s.norm()),
        })
    }
}

/// Two candidates whose pairing scores differ by less than this, for a seed whose best MAC is
/// below [`CLEAR_MAC`], make the pairing ambiguous (§F5).
const AMBIGUITY_MARGIN: f64 = 0.05;
/// A pairing with at least this MAC is never ambiguous.
const CLEAR_MAC: f64 = 0.9;

/// Exclusive assignment of candidate roots to branch seeds: repeatedly take the best
/// (seed, candidate) pair by [`pairing_score`]; a branch left without a candidate is lost.
/// A pairing is ambiguous when the seed's runner-up scored within [`AMBIGUITY_MARGIN`] and its
/// MAC is below [`CLEAR_MAC`].
pub(crate) fn assign_exclusive(seeds: &[Option<Root>], candidates: &[Root]) -> Vec<Option<(Root, bool)>> {
    let mut pairs: Vec<(usize, usize, f64)> = Vec::new();
    for (b, seed) in seeds.iter().enumerate() {
        if let Some(seed) = seed {
            pairs.extend(candidates.iter().enumerate().map(|(c, r)| (b, c, pairing_score(seed, r))));
        }
    }
    pairs.sort_by(|x, y| y.2.total_cmp(&x.2));
    let mut out: Vec<Option<(Root, bool)>> = vec![None; seeds.len()];
    let mut taken = vec![false; candidates.len()];
    for &(b, c, score) in &pairs {
        if out[b].is_some() || taken[c] {
            continue;
        }
        let Some(seed) = &seeds[b] else { continue };
        let runner_up = pairs.iter().filter(|p| p.0 == b && p.1 != c).map(|p| p.2).fold(f64::NEG_INFINITY, f64::max);
        let ambiguous = score - runner_up < AMBIGUITY_MARGIN && mac(&seed.shape, &candidates[c].shape) < CLEAR_MAC;
        taken[c] = true;
        out[b] = Some((candidates[c].clone(), ambiguous));
    }
    out
}

/// Pairing score of a candidate for a seed: MAC minus a quarter of the eigenvalue distance
/// relative to |seed| (capped at 1) — MAC first, distance as tie-breaker (§F5).
fn pairing_score(seed: &Root, r: &Root) -> f64 {
    let scale = seed.s.norm().max(1e-12);
    mac(&seed.shape, &r.shape) - 0.25 * ((r.s - seed.s).norm() / scale).min(1.0)
}

/// Pick, from candidate roots, the one that best continues `seed` by [`pairing_score`].
/// Returns the index and whether the choice was ambiguous (as in [`assign_exclusive`]).
pub(crate) fn best_match(seed: &Root, candidates: &[Root]) -> Option<(usize, bool)> {
    let mut ranked: Vec<(usize, f64, f64)> =
        candidates.iter().enumerate().map(|(i, r)| (i, pairing_score(seed, r), mac(&seed.shape, &r.shape))).collect();
    ranked.sort_by(|a, b| b.1.total_cmp(&a.1));
    let best = *ranked.first()?;
    let ambiguous = ranked.get(1).is_some_and(|second| best.1 - second.1 < AMBIGUITY_MARGIN && best.2 < CLEAR_MAC);
    Some((best.0, ambiguous))
}

/// [`best_match`] over candidate eigenvalues whose shapes are made on demand, nearest first: a
/// candidate whose score could not come within [`AMBIGUITY_MARGIN`] of the best so far (its
/// MAC taken as 1) is never shaped, so the choice and the flag are those of `best_match` over
/// all of them, at the cost of the few near ones.
pub(crate) fn best_match_nearest<E>(
    seed: &Root,
    values: &[C64],
    mut shape: impl FnMut(C64) -> Result<DVector<C64>, E>,
) -> Result<Option<(Root, bool)>, E> {
    let bound = |s: C64| score_bound(seed, 1.0, (s - seed.s).norm());
    let mut order: Vec<C64> = values.to_vec();
    order.sort_by(|a, b| (a - seed.s).norm_sqr().total_cmp(&(b - seed.s).norm_sqr()));
    let mut shaped: Vec<Root> = Vec::new();
    let mut best = f64::NEG_INFINITY;
    for s in order {
        if bound(s) < best - AMBIGUITY_MARGIN {
            break;
        }
        let root = Root { s, shape: shape(s)?, slope: None };
        best = best.max(pairing_score(seed, &root));
        shaped.push(root);
    }
    Ok(best_match(seed, &shaped).map(|(i, amb)| (shaped.swap_remove(i), amb)))
}

/// Whether no candidate with a MAC to `seed` of at most `rival_mac` and at least
/// `rival_distance` from `seed.s` could score within [`AMBIGUITY_MARGIN`] (less `slack`) of
/// `root`. Then [`best_match_nearest`] over `root` and any such candidates picks `root`,
/// unambiguously: it shapes `root` (its distance bound is at least its score) and no rival
/// comes near its score.
pub(crate) fn unrivalled(seed: &Root, root: &Root, rival_mac: f64, rival_distance: f64, slack: f64) -> bool {
    score_bound(seed, rival_mac, rival_distance) < pairing_score(seed, root) - AMBIGUITY_MARGIN - slack
}

/// The most a candidate with a MAC to `seed` of at most `mac` and at least `distance` from
/// `seed.s` can score by [`pairing_score`] (with `1e-12` for the MAC's rounding): the one bound
/// behind both [`best_match_nearest`]'s cut-off and [`unrivalled`].
fn score_bound(seed: &Root, mac: f64, distance: f64) -> f64 {
    let scale = seed.s.norm().max(1e-12);
    mac.min(1.0) + 1e-12 - 0.25 * (distance / scale).min(1.0)
}

/// Iteration cap of the crossing refinement.
const MAX_REFINE: usize = 200;

/// One end of a bracket: the abscissa, the function value and slope there and what produced it.
#[derive(Clone, Debug)]
pub(crate) struct BracketEnd<T> {
    /// Abscissa (a speed, m/s).
    pub x: f64,
    /// Function value (a real part, 1/s).
    pub value: f64,
    /// Its derivative in `x`, where known (`Re ds/dU`, 1/m).
    pub slope: Option<f64>,
    /// What the evaluation produced (a root, or nothing).
    pub payload: T,
}

/// How the next trial abscissa of [`locate_zero`] is chosen.
#[derive(Clone, Copy)]
enum Trial {
    /// The zero of the cubic Hermite model of both ends.
    Hermite,
    /// A Newton step from the newest point `(x, value, slope)`, taken when it is at most a
    /// quarter of the `previous` step (the last Newton step, else the bracket's width before the
    /// last trial).
    Newton { x: f64, value: f64, slope: f64, previous: f64 },
    /// The Illinois step on the bracket.
    Illinois,
}

/// Zero of a function whose sign differs at the bracket's ends (negative vs non-negative), to
/// `tolerance` in `x`: the bracket always holds the sign change and shrinks until it is no wider
/// than `tolerance`, capped. The first trial is the zero of the cubic Hermite model of both
/// ends' values and slopes (fourth order). Then a Newton step from the newest point where its
/// slope is known, the step lands inside the bracket and is at most a quarter of the step before
/// (Newton is kept only while it converges fast, as in Numerical Recipes' `rtsafe`, so that an
/// approximate slope such as the quasi-linear solver's falls back); a Newton step shorter than
/// half the tolerance is carried a quarter tolerance past the predicted zero, so that the next
/// evaluation closes the bracket. Otherwise the Illinois variant of regula falsi (superlinear,
/// never leaves the bracket). `eval(x, left)` gives `(value, slope, payload)` at `x` given the
/// current left end's payload (a branch seed); `None` means "undefined here" (a lost branch) and
/// shrinks the bracket towards the left. Returns the end with the smaller |value|, or `None`
/// when the ends do not bracket a sign change.
pub(crate) fn locate_zero<T: Clone, E>(
    mut lo: BracketEnd<T>,
    mut hi: BracketEnd<T>,
    tolerance: f64,
    mut eval: impl FnMut(f64, &T) -> Result<Option<(f64, Option<f64>, T)>, E>,
) -> Result<Option<BracketEnd<T>>, E> {
    if (lo.value < 0.0) == (hi.value < 0.0) || !(lo.value.is_finite() && hi.value.is_finite()) {
        return Ok(None);
    }
    let (mut f_lo, mut f_hi) = (lo.value, hi.value);
    let mut side = 0;
    let mut trial = Trial::Hermite;
    for _ in 0..MAX_REFINE {
        let width = (hi.x - lo.x).abs();
        if width <= tolerance {
            break;
        }
        let inside = |c: &f64| *c > lo.x.min(hi.x) && *c < lo.x.max(hi.x);
        let (newton_from, guess) = match trial {
            Trial::Hermite => (None, hermite_zero(&lo, &hi)),
            Trial::Newton { x, value, slope, previous } => {
                let step = -value / slope;
                let push = if step.abs() <= 0.5 * tolerance { 0.25 * tolerance * step.signum() } else { 0.0 };
                (Some(x), (step.abs() <= 0.25 * previous).then_some(x + step + push))
            }
            Trial::Illinois => (None, None),
        };
        let c = guess.filter(inside).unwrap_or_else(|| {
            let c = (lo.x * f_hi - hi.x * f_lo) / (f_hi - f_lo);
            if inside(&c) { c } else { 0.5 * (lo.x + hi.x) }
        });
        let Some((value, slope, payload)) = eval(c, &lo.payload)? else {
            hi.x = 0.5 * (lo.x + hi.x);
            trial = Trial::Illinois;
            continue;
        };
        let previous = newton_from.map_or(width, |x| (c - x).abs());
        trial = match slope {
            Some(slope) if slope != 0.0 && slope.is_finite() => Trial::Newton { x: c, value, slope, previous },
            _ => Trial::Illinois,
        };
        let end = BracketEnd { x: c, value, slope, payload };
        if (value < 0.0) == (f_lo < 0.0) {
            (lo, f_lo) = (end, value);
            if side == -1 {
                f_hi *= 0.5;
            }
            side = -1;
        } else {
            (hi, f_hi) = (end, value);
            if side == 1 {
                f_lo *= 0.5;
            }
            side = 1;
        }
    }
    Ok(Some(if lo.value.abs() <= hi.value.abs() { lo } else { hi }))
}

/// The zero of the cubic Hermite model between two bracket ends with known slopes.
fn hermite_zero<T>(lo: &BracketEnd<T>, hi: &BracketEnd<T>) -> Option<f64> {
    let h = hi.x - lo.x;
    let model = Hermite { g0: lo.value, m0: lo.slope? * h, g1: hi.value, m1: hi.slope? * h };
    Some(lo.x + model.zero()? * h)
}

/// Locate `Re s(U) = 0` on a branch between `(u_lo, root_lo)` and `(u_hi, root_hi)` (where the
/// sign of `Re s` differs) to `tolerance_m_s` by [`locate_zero`] on `Re s` and `Re ds/dU`,
/// following the branch from the bracket's left end. Returns the speed and the root there, or
/// `None` when the ends do not bracket a zero.
pub(crate) fn refine_crossing<S: BranchSolver + ?Sized>(
    solver: &S,
    (u_lo, root_lo): (f64, &Root),
    (u_hi, root_hi): (f64, &Root),
    tolerance_m_s: f64,
) -> Result<Option<(f64, Root)>, S::Error> {
    let end = |x: f64, r: &Root| BracketEnd { x, value: r.s.re, slope: r.slope.map(|d| d.re), payload: r.clone() };
    let found = locate_zero(end(u_lo, root_lo), end(u_hi, root_hi), tolerance_m_s, |u, seed| {
        Ok::<_, S::Error>(solver.follow(u, seed)?.map(|(root, _)| (root.s.re, root.slope.map(|d| d.re), root)))
    })?;
    Ok(found.map(|f| (f.x, f.payload)))
}

#[cfg(test)]
mod tests {
    use super::{locate_zero, BracketEnd};

    /// A hump `g(x) = 2 exp(−((x − 1)/w)²) − 1` with `w = 0.05`, zeros at `1 ± w √ln 2`, and
    /// its slope scaled by `slope_error` (`None`: no slope).
    fn hump(x: f64, slope_error: Option<f64>) -> (f64, Option<f64>) {
        let (w, z) = (0.05, (x - 1.0) / 0.05);
        let e = (-z * z).exp();
        (2.0 * e - 1.0, slope_error.map(|k| k * -4.0 * z * e / w))
    }

    /// The zero found on `[lo, hi]` and the evaluations it took.
    fn locate(lo: f64, hi: f64, slope_error: Option<f64>) -> (f64, usize) {
        let end = |x: f64| {
            let (value, slope) = hump(x, slope_error);
            BracketEnd { x, value, slope, payload: () }
        };
        let mut evaluations = 0;
        let found = locate_zero(end(lo), end(hi), 1e-7, |x, _| {
            evaluations += 1;
            let (value, slope) = hump(x, slope_error);
            Ok::<_, ()>(Some((value, slope, ())))
        });
        (found.unwrap().unwrap().x, evaluations)
    }

    #[test]
    fn both_zeros_of_a_narrow_hump_to_the_tolerance_with_exact_wrong_or_no_slopes() {
        let half_width = 0.05 * std::f64::consts::LN_2.sqrt();
        for (lo, hi, want) in [(0.9, 1.0, 1.0 - half_width), (1.0, 1.3, 1.0 + half_width), (0.5, 0.99, 1.0 - half_width)] {
            let (_, without) = locate(lo, hi, None);
            for slope_error in [None, Some(1.0), Some(1.5), Some(0.6), Some(-1.0)] {
                let (x, evaluations) = locate(lo, hi, slope_error);
                println!("[{lo}, {hi}] slopes ×{slope_error:?}: {evaluations} evaluations, {x} ({:+.1e})", x - want);
                assert!((x - want).abs() <= 1e-7, "[{lo}, {hi}] slopes ×{slope_error:?}: {x} vs {want}");
                if slope_error == Some(1.0) {
                    assert!(evaluations < without, "[{lo}, {hi}]: {evaluations} evaluations with exact slopes, {without} without");
                }
            }
        }
    }
}
