//! The stability core's base grid: a coarse subset of the requested speeds on which the core
//! (§F5, [`super::core`]) starts its continuation. The core refines where roots move, pairings
//! are ambiguous or a zero could hide, so its crossings do not depend on the base step
//! (tests/stability.rs checks steps up to 20 m/s against a 0.05 m/s grid). The sweep's
//! refinement and the p-k analysis's lag-state assessment both run on it.

/// Largest spacing of the base grid [m/s]: every k-th requested speed (and the last), spaced by
/// at most this much, with at least [`CORE_BASE_SAMPLES`] speeds.
pub(crate) const CORE_BASE_STEP_M_S: f64 = 20.0;
/// Fewest speeds of the base grid (when the requested speeds have that many).
pub(crate) const CORE_BASE_SAMPLES: usize = 20;

/// Every k-th of `speeds` and the last one ([`CORE_BASE_STEP_M_S`], [`CORE_BASE_SAMPLES`]).
pub(crate) fn core_base_grid(speeds: &[f64]) -> Vec<f64> {
    let step = speeds.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    let by_step = (CORE_BASE_STEP_M_S / step).floor() as usize;
    let k = by_step.min(speeds.len() / CORE_BASE_SAMPLES).max(1);
    let mut grid: Vec<f64> = speeds.iter().copied().step_by(k).collect();
    if let (Some(&last), Some(&end)) = (grid.last(), speeds.last()) {
        if last != end {
            grid.push(end);
        }
    }
    grid
}
