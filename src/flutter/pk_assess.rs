//! The lag-state assessment of a p-k analysis (§F3, §F5). p-k takes its crossings, the tracking
//! warnings, the margin and the tracking-free check from the lag-state branches, never their
//! locus (its own replaces it), so the stability core runs on its base grid
//! ([`core_base_grid`]; its crossings do not depend on the base step), and the margin and the
//! check, defined at the requested speeds, take the eigenvalues alone there — only as far up
//! in speed as they need them.

use super::analysis::{tracking_free_check, Core, Stability};
use super::base_grid::core_base_grid;
use super::solvers::StateSpace;
use super::track::{Extremes, Root};
use super::FlutterError;

/// A speed of the margin and the check: requested, or a sample the core added (its extremes
/// known where the core solved there).
struct Probe {
    speed_m_s: f64,
    requested: bool,
    extremes: Option<Extremes>,
}

impl Core<'_> {
    /// [`Core::assess`] for p-k (module docs): the crossings (to the crossing tolerance), the
    /// warnings and the start-of-range instability of the core on the base grid; the margin at
    /// the requested speeds; the tracking-free check on the requested speeds and the core's
    /// samples. The lag-state locus is left empty.
    pub(crate) fn assess_for_pk(&self, solver: &StateSpace, starts: Vec<Root>, speeds: &[f64]) -> Result<Stability, FlutterError> {
        let grid = core_base_grid(speeds);
        if grid.len() == speeds.len() {
            return self.assess(solver, starts, speeds);
        }
        let (continuation, mut out) = self.branches(solver, starts, &grid)?;
        let added = continuation.samples.iter().filter(|s| s.speed_m_s >= speeds[0]).map(|s| (s.speed_m_s, s.extremes));
        let probes = merge(speeds, added);
        let gap = probes.windows(2).map(|w| w[1].speed_m_s - w[0].speed_m_s).fold(0.0, f64::max);
        let limit = out.margin_limit_m_s();
        let (mut margin, mut free_first) = (Vec::new(), None);
        for p in &probes {
            let for_margin = p.requested && limit.is_some_and(|l| p.speed_m_s < l);
            if free_first.is_some() && !for_margin {
                if limit.is_none_or(|l| p.speed_m_s >= l) {
                    break;
                }
                continue;
            }
            let e = match p.extremes {
                Some(e) => e,
                None => solver.eigenvalue_extremes(p.speed_m_s)?,
            };
            if for_margin {
                margin.push((p.speed_m_s, e.min_damping_ratio));
            }
            if free_first.is_none() && e.max_real >= 0.0 {
                free_first = Some(p.speed_m_s);
            }
        }
        out.subcritical_damping_ratio = out.margin_from(margin);
        tracking_free_check(gap, free_first, &mut out);
        Ok(out)
    }
}

/// The requested `speeds` and the core's `added` samples (both ascending) in one ascending
/// list, a speed in both once (requested, with the core's extremes).
fn merge(speeds: &[f64], added: impl Iterator<Item = (f64, Option<Extremes>)>) -> Vec<Probe> {
    let requested = speeds.iter().map(|&speed_m_s| Probe { speed_m_s, requested: true, extremes: None });
    let mut probes: Vec<Probe> = requested.chain(added.map(|(speed_m_s, extremes)| Probe { speed_m_s, requested: false, extremes })).collect();
    probes.sort_by(|a, b| a.speed_m_s.total_cmp(&b.speed_m_s));
    probes.dedup_by(|later, kept| {
        let same = later.speed_m_s == kept.speed_m_s;
        if same {
            kept.requested |= later.requested;
            kept.extremes = kept.extremes.or(later.extremes);
        }
        same
    });
    probes
}
