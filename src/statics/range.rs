//! Where the linear static model answers (§N): default speeds that stop short of divergence,
//! and a warning for deflections beyond the small-deflection range the model assumes.
//!
//! The static response grows like `1/(1 − U²/U_D²)` towards divergence (the first-mode
//! amplification of `tests/statics.rs`), so a default range that runs up to `U_D` ends in a
//! deflection many times the span (Loring, α = 1°, SST: 258 m at 190 m/s, `U_D` = 190.9 m/s)
//! that flattens every other curve of a plot. Stopping at `0.9 U_D` caps that amplification
//! at `1/(1 − 0.81) ≈ 5.3`.

use super::{StaticProblem, StaticResponse};

/// Default speeds stop at this fraction of the static divergence speed.
pub(crate) const DEFAULT_TOP_FRACTION: f64 = 0.9;
/// Largest deflection, as a fraction of the semi-span, inside the linear model's validity
/// (small angles `φ ≈ ζ'`, lift normal to the undeformed wing, §S3, §A2).
pub(crate) const LINEAR_DEFLECTION_LIMIT: f64 = 0.1;
/// Most default speeds (about ten at 1–2–5 steps).
const MAX_DEFAULT_SPEEDS: usize = 20;

/// The speeds a static analysis runs without `--speeds`, and what they are.
#[derive(Clone, Debug, PartialEq)]
pub struct DefaultSpeeds {
    /// Ascending speeds [m/s], all at or below the top.
    pub speeds: Vec<f64>,
    /// Top of the range [m/s]: `0.9 U_D`, or half the divergence scan limit without divergence.
    pub(crate) top_m_s: f64,
    /// One sentence that says where the range stops and why.
    pub note: String,
}

impl StaticProblem {
    /// About ten round speeds (a 1–2–5 step) up to `0.9 U_D` (`DEFAULT_TOP_FRACTION`), or up
    /// to half the divergence scan limit when the wing does not diverge below it.
    pub fn default_speeds(&self) -> DefaultSpeeds {
        let (top, note) = match self.divergence_m_s {
            Some(u_d) => {
                let top = DEFAULT_TOP_FRACTION * u_d;
                (top, format!("default speeds stop at 0.9 U_D = {top:.1} m/s, short of the static divergence U_D = {u_d:.1} m/s; give --speeds to go closer"))
            }
            None => {
                let top = self.divergence_scan_limit_m_s / 2.0;
                (top, format!("default speeds stop at {top:.1} m/s: no static divergence below {:.1} m/s", self.divergence_scan_limit_m_s))
            }
        };
        let step = round_step(top / 10.0);
        let speeds = (1..).map(|k| k as f64 * step).take_while(|u| *u <= top).take(MAX_DEFAULT_SPEEDS).collect();
        DefaultSpeeds { speeds, top_m_s: top, note }
    }
}

impl StaticResponse {
    /// Largest `|w|` of the elastic axis over the joints [m].
    pub fn max_deflection_m(&self) -> f64 {
        self.joint_deflection.iter().fold(0.0, |m, w| m.max(w.abs()))
    }
}

/// A warning when a response's largest deflection exceeds `LINEAR_DEFLECTION_LIMIT` of the
/// semi-span `span_m` (the linear model no longer describes the wing there): from which speed
/// on, and the largest deflection. `None` when every response is inside the limit.
pub fn linear_range_warning(responses: &[StaticResponse], span_m: f64) -> Option<String> {
    let limit = LINEAR_DEFLECTION_LIMIT * span_m;
    let first = responses.iter().find(|r| r.max_deflection_m() > limit)?;
    let largest = responses.iter().map(StaticResponse::max_deflection_m).fold(0.0, f64::max);
    Some(format!(
        "from {:.3} m/s on the deflection exceeds 10 % of the semi-span (up to {largest:.4} m, {:.0} %): beyond the linear model's small-deflection validity",
        first.speed_m_s,
        100.0 * largest / span_m
    ))
}

/// The largest 1–2–5 step not above `x`.
fn round_step(x: f64) -> f64 {
    let decade = 10f64.powf(x.log10().floor());
    [5.0, 2.0, 1.0].into_iter().map(|m| m * decade).find(|s| *s <= x).unwrap_or(decade)
}
