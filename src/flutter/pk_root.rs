//! The root of the p-k problem with the aero frozen at one frequency (§F3) that continues a
//! branch's seed: the eigenproblem is `A` = `M_s⁻¹(K_s − Q)` (eigenvalues `μ = −s²`, no
//! structural damping) or its `2n_r` companion form (eigenvalues `s`). Two routes that pick
//! the same root:
//! - [`isolated_root`]: the one eigenvalue nearest the seed, by
//!   shift-invert iteration ([`crate::eig::nearest_eigenpair`]), accepted only when bounds on
//!   every other root's MAC and distance show that none could score near it in
//!   [`best_match_nearest`] ([`unrivalled`]) — then that root is the full pick, unambiguous;
//! - [`full_root`]: every eigenvalue (complex Hessenberg QR) and [`best_match_nearest`].

use super::eigen::{mac, vector_not_converged, C64};
use super::track::{best_match_nearest, unrivalled, Root};
use super::FlutterError;
use nalgebra::DMatrix;

/// The shift-invert route is taken from this matrix order on; below it the complex QR of every
/// root costs less (callgrind, Goland at 1..300 m/s: p-k 33 M instructions with shift-invert
/// against 29 M at 3 modes, 55 M against 65 M at 4).
pub(super) const SHIFT_INVERT_FROM: usize = 4;
/// Slack on the score comparison for the rounding between the two routes (their scores of the
/// same root agree to ≈ 1e-12) and on the rival MAC bound for that of the left vector.
const SLACK: f64 = 1e-8;

/// `s` of an eigenvalue of `A`: `i√μ` without damping, `s` itself with.
fn root_of(value: C64, undamped: bool) -> C64 {
    if undamped {
        C64::new(0.0, 1.0) * crate::eig::complex_sqrt(value)
    } else {
        value
    }
}

/// The root continuing `seed` by shift-invert iteration about `seed.s` (from its shape), or
/// `None` when it cannot prove that this root is [`full_root`]'s pick ([`unrivalled`]). `n` is
/// the number of modes (the shape is the first `n` components). A rival root `s'` is bounded
/// two ways:
/// - its MAC to the seed: its eigenvector `v'` is orthogonal to the left eigenvector `w` of the
///   root (`wᴴ v' = 0`), so `MAC(seed, v') ≤ 1 − MAC(seed, w)` (`|ŝᴴ v̂'| ≤ ‖ŝ − α ŵ‖` for every
///   `α`); without damping only, where the shape is the whole eigenvector;
/// - its distance from the seed, from the isolation radius `r` about the shift:
///   `|s' − s| ≥ r` with damping, `|s'² − s²| ≥ r` without, i.e. `|s' − s| ≥ √(|s|² + r) − |s|`
///   (`|s'² − s²| ≤ |s' − s|(|s' − s| + 2|s|)`).
pub(super) fn isolated_root(a: &DMatrix<C64>, undamped: bool, n: usize, seed: &Root) -> Option<Root> {
    let shift = if undamped { -seed.s * seed.s } else { seed.s };
    let found = crate::eig::nearest_eigenpair(a, shift, undamped.then_some(&seed.shape))?;
    let s = root_of(found.value, undamped);
    if s.im.is_nan() || s.im <= 0.0 {
        return None;
    }
    let root = Root { s, shape: found.vector.rows(0, n).into_owned(), slope: None };
    let rival_mac = if undamped {
        let left = found.transposed.map(|z| z.conj());
        ((1.0 - mac(&seed.shape, &left)).max(0.0).sqrt() + SLACK).powi(2)
    } else {
        1.0
    };
    let r = found.alone_within;
    let rival_distance = if undamped { r / ((seed.s.norm_sqr() + r).sqrt() + seed.s.norm()) } else { r };
    unrivalled(seed, &root, rival_mac, rival_distance, SLACK).then_some(root)
}

/// The root continuing `seed` among every eigenvalue of `A` with `Im s > 0`
/// ([`best_match_nearest`]: shapes only for the near roots).
pub(super) fn full_root(a: &DMatrix<C64>, undamped: bool, n: usize, seed: &Root) -> Result<Option<(Root, bool)>, FlutterError> {
    let cap = crate::eig::max_sweeps(a.nrows());
    let not_converged = || FlutterError::NotConverged { what: "complex Hessenberg QR", iterations: cap };
    let vectors = crate::eig::HessenbergVectors::complex(a).ok_or_else(not_converged)?;
    let values = vectors.eigenvalues(cap).ok_or_else(not_converged)?;
    let values: Vec<C64> = values.into_iter().map(|v| root_of(v, undamped)).filter(|s| s.im > 0.0).collect();
    best_match_nearest(seed, &values, |s| {
        let lambda = if undamped { -s * s } else { s };
        Ok(vectors.right(lambda).ok_or_else(vector_not_converged)?.rows(0, n).into_owned())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flutter::pk::PkSolver;
    use crate::flutter::solvers::structural_roots;
    use crate::flutter::track::BranchSolver;
    use crate::{Case, StripTheory, WingModel};

    fn wing(file: &str, modes: usize, damping_ratio: Option<f64>) -> WingModel {
        let mut case = Case::load(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("cases").join(file).as_ref()).unwrap();
        (case.analysis.modes, case.analysis.damping_ratio) = (modes, damping_ratio);
        WingModel::build(&case, StripTheory::Sst).unwrap()
    }

    /// Checks the shift-invert route on one frozen matrix against the full pick for the same
    /// seed; true where it accepted.
    fn same_pick(solver: &PkSolver, speed_m_s: f64, omega: f64, seed: &Root) -> bool {
        let (a, undamped) = solver.frozen(speed_m_s, omega).unwrap();
        let n = solver.model.n_modes();
        let Some(fast) = isolated_root(&a, undamped, n, seed) else { return false };
        let (full, ambiguous) = full_root(&a, undamped, n, seed).unwrap().expect("the full solve finds a root");
        let at = format!("U = {speed_m_s}, ω = {omega}, seed {}", seed.s);
        assert!(!ambiguous, "{at}: the full pick is ambiguous, the shift-invert route accepted");
        // The same eigenvalue to a backward error of both solvers' order, `1e-12 ‖A‖`.
        let lambda = |s: C64| if undamped { -s * s } else { s };
        let gap = (lambda(fast.s) - lambda(full.s)).norm();
        assert!(gap <= 1e-12 * a.norm(), "{at}: shift-invert {} vs full {} ({gap:e} in λ, ‖A‖ = {:e})", fast.s, full.s, a.norm());
        assert!(mac(&fast.shape, &full.shape) >= 1.0 - 1e-10, "{at}: shapes differ");
        true
    }

    /// Every branch followed over `speeds` with the shift-invert solver and with full solves
    /// only: the same points to the p-k tolerance and the same ambiguity flags; and at every
    /// point of the full-solve locus the route checked on the seed's and the converged
    /// frequency ([`same_pick`]). Returns `(accepted, checked)`.
    fn compare(model: &super::super::ModalModel, speeds: &[f64]) -> (usize, usize) {
        let (fast, full) = (PkSolver::new(model), PkSolver::with_full_solves(model));
        let mut seeds: Vec<Option<(Root, Root)>> = structural_roots(model).into_iter().map(|r| Some((r.clone(), r))).collect();
        let (mut accepted, mut checked) = (0, 0);
        for &u in speeds {
            for (mode, pair) in seeds.iter_mut().enumerate() {
                let Some((seed_fast, seed_full)) = pair.take() else { continue };
                match (fast.follow(u, &seed_fast).unwrap(), full.follow(u, &seed_full).unwrap()) {
                    (Some((a, amb_a)), Some((b, amb_b))) => {
                        let at = format!("mode {mode}, U = {u}");
                        assert!((a.s - b.s).norm() <= 1e-9 * b.s.im, "{at}: {} vs {}", a.s, b.s);
                        assert_eq!(amb_a, amb_b, "{at}: ambiguity");
                        for omega in [seed_full.s.im, b.s.im] {
                            accepted += usize::from(same_pick(&full, u, omega, &seed_full));
                            checked += 1;
                        }
                        *pair = Some((a, b));
                    }
                    (None, None) => {}
                    (a, b) => panic!("mode {mode}, U = {u}: lost by one route only ({:?} vs {:?})", a.map(|r| r.0.s), b.map(|r| r.0.s)),
                }
            }
        }
        println!("{} modes: same picks at {accepted} of {checked} checks", model.n_modes());
        (accepted, checked)
    }

    #[test]
    fn shift_invert_picks_the_full_solves_root_on_ten_mode_loci() {
        let speeds: Vec<f64> = (1..=300).map(f64::from).collect();
        for (file, damping_ratio) in [("goland.toml", None), ("pazy.toml", None), ("goland.toml", Some(0.02))] {
            let (accepted, checked) = compare(&wing(file, 10, damping_ratio).model, &speeds);
            // The route must be exercised for the comparison to mean anything (with damping it
            // has only the distance bound, and accepts rarely).
            let least = if damping_ratio.is_none() { checked / 2 } else { checked / 20 };
            assert!(accepted >= least, "{file}: shift-invert accepted at {accepted} of {checked} checks");
        }
    }
}
