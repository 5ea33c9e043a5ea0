//! The point a gradient is taken at: the flutter onset and divergence an analysis found, with the
//! reasons, read off the analysis, why the flutter speed is not differentiable there (§G4).

use super::{CROSSING_SEPARATION, HUMP_DAMPING_RATIO};
use crate::flutter::{LocusPoint, Stability};

/// What a gradient needs from an analysis (a single `analyse` or a sweep's refined design).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct CriticalPoint {
    /// First onset: `(speed [m/s], frequency [Hz])`.
    pub flutter: Option<(f64, f64)>,
    /// Divergence speed [m/s].
    pub divergence_m_s: Option<f64>,
    /// Reasons the flutter point is not smooth (tracking, neighbouring crossings, humps); the
    /// flutter derivatives are null when any is given.
    pub(crate) flutter_nonsmooth: Vec<String>,
}

impl CriticalPoint {
    /// The first onset and divergence of `stability`, with the §G4 checks that need its
    /// crossings and locus: ambiguous tracking, a mode unstable from the first speed, another
    /// crossing within [`CROSSING_SEPARATION`] of the flutter speed, a hump below it whose
    /// damping ratio peaks under [`HUMP_DAMPING_RATIO`].
    pub fn of(stability: &Stability) -> CriticalPoint {
        let mut point = CriticalPoint { divergence_m_s: stability.divergence_m_s, ..Default::default() };
        let Some(crossing) = stability.flutter() else { return point };
        let u = crossing.speed_m_s;
        point.flutter = Some((u, crossing.frequency_hz));
        let reasons = &mut point.flutter_nonsmooth;
        if stability.tracking_ambiguous {
            reasons.push("flutter: mode tracking is ambiguous".into());
        }
        if stability.unstable_at_start.is_some() {
            reasons.push("flutter: a mode is unstable from the first speed".into());
        }
        for c in stability.crossings.iter().filter(|c| !std::ptr::eq(*c, crossing)) {
            if (c.speed_m_s - u).abs() <= CROSSING_SEPARATION * u {
                reasons.push(format!(
                    "flutter: another crossing ({} {:?}) at {:.4} m/s, within {CROSSING_SEPARATION} of the flutter speed",
                    c.mode, c.kind, c.speed_m_s
                ));
            }
        }
        if let Some(p) = hump_below(&stability.locus, u) {
            reasons.push(format!(
                "flutter: mode {} peaks at damping ratio {:.2e} at {:.2} m/s, below the flutter speed (a hump about to cross)",
                p.mode, p.damping_ratio, p.speed_m_s
            ));
        }
        point
    }
}

/// A local maximum of a tracked root's real part below `speed` with damping ratio under
/// [`HUMP_DAMPING_RATIO`] (§G4).
fn hump_below(locus: &[LocusPoint], speed: f64) -> Option<&LocusPoint> {
    (1..locus.len().saturating_sub(1)).map(|j| (&locus[j - 1], &locus[j], &locus[j + 1])).find_map(|(a, p, b)| {
        let same = a.mode == p.mode && b.mode == p.mode;
        (same && p.speed_m_s < speed && p.real >= a.real && p.real >= b.real && p.damping_ratio < HUMP_DAMPING_RATIO).then_some(p)
    })
}
