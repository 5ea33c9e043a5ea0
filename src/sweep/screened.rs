//! One design's CPU screen, computed only as far as its dataset row needs it.
//!
//! The screen decides whether the stability core must look at a design, and gives the row its
//! margin. Once one point is suspicious ([`suspicious`]) the design goes to the core whatever
//! the higher speeds show, and the row's margin (`Stability::margin_from`) takes only the points
//! below the core's first onset or divergence. So the CPU screen stops at the first suspicious
//! point and, after the core, screens on only up to that limit: every point a row uses is the
//! one the full screen computes (the same kernel on the same matrix), and no other is computed.

use crate::screen::{ScaledModel, ScreenPoint};
use crate::flutter::{Flow, ModalModel};

/// A design is left to the screen (flag `screen_only`) only when no oscillatory root is
/// unstable at any screened speed and every one is damped by at least this ratio: a crossing
/// hidden between two screened speeds would need a branch to lose 5 % of critical damping and
/// regain it within one speed step. Everything else goes to the stability core.
pub(crate) const SCREEN_CLEAR_DAMPING_RATIO: f64 = 0.05;

/// Whether the screen cannot clear a design because of this point: an oscillatory root is
/// unstable, or damped less than [`SCREEN_CLEAR_DAMPING_RATIO`].
pub(crate) fn suspicious(p: &ScreenPoint) -> bool {
    p.max_oscillatory_real >= 0.0 || p.min_damping_ratio < SCREEN_CLEAR_DAMPING_RATIO
}

/// Screen points of the first `points.len()` speeds of a sweep, and what screens the others.
pub struct Screened {
    /// Points of the sweep's first speeds, in order.
    pub points: Vec<ScreenPoint>,
    /// The scaled model, while speeds are left to screen on the CPU.
    rest: Option<ScaledModel>,
}

impl Screened {
    /// Every speed's point, already computed (the GPU screen).
    pub fn all(points: Vec<ScreenPoint>) -> Screened {
        Screened { points, rest: None }
    }

    /// The CPU screen of `model` on `speeds` (ascending) up to and including the first point
    /// that is suspicious or not converged (either sends the design to the core); every speed
    /// when there is none. A model that cannot be scaled is unconverged everywhere.
    pub(crate) fn until_suspicious(model: &ModalModel, flow: Flow, speeds: &[f64]) -> Screened {
        let Ok(scaled) = ScaledModel::new(model, flow) else {
            return Screened::all(vec![ScreenPoint::unconverged(); speeds.len()]);
        };
        let mut points = Vec::with_capacity(speeds.len());
        let done = scaled.screen_until(speeds, &mut points, |p| !p.converged || suspicious(p));
        Screened { points, rest: (done < speeds.len()).then_some(scaled) }
    }

    /// Screens the speeds not yet screened that lie below `limit_m_s`; returns how many.
    pub(crate) fn extend_below(&mut self, speeds: &[f64], limit_m_s: f64) -> usize {
        let Some(scaled) = &self.rest else { return 0 };
        let (from, to) = (self.points.len(), speeds.partition_point(|&u| u < limit_m_s));
        if to <= from {
            return 0;
        }
        scaled.screen_until(&speeds[from..to], &mut self.points, |_| false)
    }
}
