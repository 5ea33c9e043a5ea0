//! Mode tracking over speed (§F5): each structural mode is followed as a branch of roots `s(U)`,
//! candidate roots are paired with branches by the modal assurance criterion, and a zero of a
//! branch's damping between two speeds is located by an Illinois (safeguarded regula falsi)
//! iteration.

use super::eigen::{mac, C64};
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
    let scale = seed.s.norm().max(1e-12);
    let bound = |s: C64| 1.0 + 1e-12 - 0.25 * ((s - seed.s).norm() / scale).min(1.0);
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

/// Iteration cap of the crossing refinement.
const MAX_REFINE: usize = 200;

/// One end of a bracket: the abscissa, the function value there and what produced it.
#[derive(Clone, Debug)]
pub(crate) struct BracketEnd<T> {
    /// Abscissa (a speed, m/s).
    pub x: f64,
    /// Function value (a real part, 1/s).
    pub value: f64,
    /// What the evaluation produced (a root, or nothing).
    pub payload: T,
}

/// Zero of a function whose sign differs at the bracket's ends (negative vs non-negative), by
/// the Illinois variant of regula falsi (superlinear, never leaves the bracket), to `tolerance`
/// in `x`, capped. `eval(x, left)` evaluates at `x` given the current left end's payload (a
/// branch seed); `None` means "undefined here" (a lost branch) and shrinks the bracket towards
/// the left. Returns the end with the smaller |value|, or `None` when the ends do not bracket
/// a sign change.
pub(crate) fn illinois<T: Clone, E>(
    mut lo: BracketEnd<T>,
    mut hi: BracketEnd<T>,
    tolerance: f64,
    mut eval: impl FnMut(f64, &T) -> Result<Option<(f64, T)>, E>,
) -> Result<Option<BracketEnd<T>>, E> {
    if (lo.value < 0.0) == (hi.value < 0.0) || !(lo.value.is_finite() && hi.value.is_finite()) {
        return Ok(None);
    }
    let (mut f_lo, mut f_hi) = (lo.value, hi.value);
    let mut side = 0;
    for _ in 0..MAX_REFINE {
        if (hi.x - lo.x).abs() <= tolerance {
            break;
        }
        let mut c = (lo.x * f_hi - hi.x * f_lo) / (f_hi - f_lo);
        if !(c > lo.x.min(hi.x) && c < lo.x.max(hi.x)) {
            c = 0.5 * (lo.x + hi.x);
        }
        let Some((value, payload)) = eval(c, &lo.payload)? else {
            hi.x = 0.5 * (lo.x + hi.x);
            continue;
        };
        let end = BracketEnd { x: c, value, payload };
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

/// Locate `Re s(U) = 0` on a branch between `(u_lo, root_lo)` and `(u_hi, root_hi)` (where the
/// sign of `Re s` differs) to `tolerance_m_s`, following the branch from the bracket's left
/// end. Returns the speed and the root there, or `None` when the ends do not bracket a zero.
pub(crate) fn refine_crossing<S: BranchSolver + ?Sized>(
    solver: &S,
    (u_lo, root_lo): (f64, &Root),
    (u_hi, root_hi): (f64, &Root),
    tolerance_m_s: f64,
) -> Result<Option<(f64, Root)>, S::Error> {
    let end = |x: f64, r: &Root| BracketEnd { x, value: r.s.re, payload: r.clone() };
    let found = illinois(end(u_lo, root_lo), end(u_hi, root_hi), tolerance_m_s, |u, seed| {
        Ok::<_, S::Error>(solver.follow(u, seed)?.map(|(root, _)| (root.s.re, root)))
    })?;
    Ok(found.map(|f| (f.x, f.payload)))
}
