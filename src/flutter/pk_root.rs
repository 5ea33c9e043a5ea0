//! The root of the p-k problem with the aero frozen at one frequency (§F3) that continues a
//! branch's seed: the eigenproblem is `A` = `M_s⁻¹(K_s − Q)` (eigenvalues `μ = −s²`, no
//! structural damping) or its `2n_r` companion form (eigenvalues `s`). Two routes that pick
//! the same root:
//! - [`isolated_root`]: the one eigenvalue nearest a shift just beside the seed, by
//!   shift-invert iteration ([`crate::eig::nearest_eigenpair`]), accepted only when its
//!   isolation radius shows that no other root lies where [`best_match_nearest`] would shape
//!   it ([`rival_radius`]) — then that root is the full pick, unambiguous;
//! - [`full_root`]: every eigenvalue (complex Hessenberg QR) and [`best_match_nearest`].

use super::eigen::{vector_not_converged, C64};
use super::track::{best_match_nearest, rival_radius, Root};
use super::FlutterError;
use nalgebra::DMatrix;

/// The shift is the seed moved by this fraction of `|s|` along the real axis: far enough from
/// the root that the convergence ratio is measurable (≈ 1e-2 at 20 % separation), near enough
/// that it converges in a few steps.
const SHIFT_OFFSET: f64 = 2e-3;
/// Relative slack on the rival radius, for the rounding between the two routes' scores.
const RADIUS_SLACK: f64 = 1e-6;

/// `s` of an eigenvalue of `A`: `i√μ` without damping, `s` itself with.
fn root_of(value: C64, undamped: bool) -> C64 {
    if undamped {
        C64::new(0.0, 1.0) * crate::eig::complex_sqrt(value)
    } else {
        value
    }
}

/// The root continuing `seed` by shift-invert iteration about `seed.s + SHIFT_OFFSET |s|`, or
/// `None` when it cannot prove that this root is [`full_root`]'s pick. `n` is the number of
/// modes (the shape is the first `n` components).
pub(super) fn isolated_root(a: &DMatrix<C64>, undamped: bool, n: usize, seed: &Root) -> Option<Root> {
    let shift_s = seed.s + C64::new(SHIFT_OFFSET * seed.s.norm(), 0.0);
    let shift = if undamped { -shift_s * shift_s } else { shift_s };
    let found = crate::eig::nearest_eigenpair(a, shift)?;
    let s = root_of(found.value, undamped);
    if !(s.im > 0.0) {
        return None;
    }
    let root = Root { s, shape: found.vector.rows(0, n).into_owned(), slope: None };
    let need = rival_radius(seed, &root)? * (1.0 + RADIUS_SLACK);
    // Every `s'` within `need` of the seed has its eigenvalue within `reach` of the shift:
    // `|s'² − σ_s²| = |s' − σ_s| |s' + σ_s|` without damping.
    let near = (seed.s - shift_s).norm() + need;
    let reach = if undamped { near * ((seed.s + shift_s).norm() + need) } else { near };
    (reach < found.alone_within).then_some(root)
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
