//! One stability analysis: the stability core ([`super::core`]) on the state-space form of the
//! method's airload (lag states for p-k and `ss`, the SQU companion for `p`) gives the
//! crossings, their labels and the margin; p-k adds its own root locus; a tracking-free
//! criterion checks the result; divergence comes from the exact pencil (§F2–§F5).
//!
//! p-k and the lag-state p method share every zero of the damping exactly: at `s = iω` the
//! p-k equation with harmonic aero at `k = ω c_r/2U` is the lag-state characteristic equation
//! (same rational `C`, §F3/§F4). So the crossings of `--method pk` are located on the lag-state
//! branches, where the damping and its speed derivative are exact, followed on the core's base
//! grid ([`super::pk_assess`]); p-k supplies the locus.

use super::core::{continue_branches, locate_crossings, Continuation, StabilityParams};
use super::pk::PkSolver;
use super::solvers::{divergence_speed, state_eigenvalues, structural_roots, StateSpace};
use super::track::{BranchSolver, Extremes, Root};
use super::{Flow, FlutterError, ModalModel};
use serde::Serialize;
use std::f64::consts::TAU;

/// Stability method (§F2–§F4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// `pk`: p-k with harmonic unsteady aero (§F3).
    Pk,
    /// `p`: p method on the SQU companion matrix (§F2).
    #[serde(rename = "p")]
    #[value(name = "p")]
    SquP,
    /// `ss`: p method on the lag-state (state-space) matrix of the unsteady model (§F4).
    #[serde(rename = "ss")]
    #[value(name = "ss")]
    LagStateP,
}

impl Method {
    /// The airload the method solves: SQU for `p`, unsteady for `pk` and `ss`.
    pub fn flow(self) -> Flow {
        match self {
            Method::SquP => Flow::Squ,
            Method::Pk | Method::LagStateP => Flow::Unsteady,
        }
    }
}

/// Onset (damping goes from negative to positive with speed) or offset (back to negative).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum CrossingKind {
    /// Becomes unstable.
    Onset,
    /// Re-stabilises.
    Offset,
}

/// A zero crossing of a mode's damping.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Crossing {
    /// Speed [m/s].
    pub speed_m_s: f64,
    /// Frequency of the crossing root [Hz].
    pub frequency_hz: f64,
    /// Reduced frequency `k = ω c_r / 2U`.
    pub reduced_frequency: f64,
    /// Label of the mode the branch started from.
    pub mode: String,
    /// Onset or offset.
    pub kind: CrossingKind,
    /// True when this is no crossing but the first analysed speed, where the branch is already
    /// unstable (the flutter speed is then at or below that speed).
    pub unstable_at_start: bool,
}

impl Crossing {
    /// The crossing of `mode` located at `speed_m_s` with root `root`; `onset` when the branch
    /// was stable below it.
    pub fn at(speed_m_s: f64, root: &Root, reference_chord_m: f64, mode: &str, onset: bool) -> Crossing {
        Crossing {
            speed_m_s,
            frequency_hz: root.s.im / TAU,
            reduced_frequency: root.s.im * reference_chord_m / (2.0 * speed_m_s),
            mode: mode.to_owned(),
            kind: if onset { CrossingKind::Onset } else { CrossingKind::Offset },
            unstable_at_start: false,
        }
    }
}

/// One tracked root for the root-locus output.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LocusPoint {
    /// Speed [m/s].
    pub speed_m_s: f64,
    /// Mode label.
    pub mode: String,
    /// `Re s` [1/s].
    pub real: f64,
    /// `Im s` [rad/s].
    pub imag: f64,
    /// Damping ratio `−Re s / |s|`.
    pub damping_ratio: f64,
    /// `Im s / 2π` [Hz].
    pub frequency_hz: f64,
}

/// Everything one analysis found.
#[derive(Clone, Debug, Default)]
pub struct Stability {
    /// Every onset and offset, by speed.
    pub crossings: Vec<Crossing>,
    /// Exact divergence speed [m/s], if any (§F2).
    pub divergence_m_s: Option<f64>,
    /// Tracked roots per speed and mode.
    pub locus: Vec<LocusPoint>,
    /// Things a user should know (lost modes, ambiguous tracking, disagreements).
    pub warnings: Vec<String>,
    /// Whether a branch pairing stayed ambiguous at the smallest step, or the result disagreed
    /// with the tracking-free check.
    pub tracking_ambiguous: bool,
    /// The most unstable branch at the first analysed speed, when one is unstable there.
    pub unstable_at_start: Option<Crossing>,
    /// The margin: the least damping ratio `−Re s/|s|` of the oscillatory roots at the
    /// requested speeds below the first instability (first onset or divergence), over the whole
    /// range when there is none; `None` when unstable at the first speed. It is sampled at the
    /// requested speeds, so compare values computed on the same speed grid.
    pub subcritical_damping_ratio: Option<f64>,
}

impl Stability {
    /// The flutter point: the first onset, or the first speed when a branch is unstable there.
    pub fn flutter(&self) -> Option<&Crossing> {
        self.unstable_at_start.as_ref().or_else(|| self.crossings.iter().find(|c| c.kind == CrossingKind::Onset))
    }

    /// The margin of [`Stability::subcritical_damping_ratio`] from `(speed [m/s], least damping
    /// ratio there)` pairs: the least ratio below the first onset and below divergence; `None`
    /// when unstable at the first speed or when no pair lies below.
    pub fn margin_from(&self, samples: impl IntoIterator<Item = (f64, f64)>) -> Option<f64> {
        let limit = self.margin_limit_m_s()?;
        samples
            .into_iter()
            .filter(|(u, z)| *u < limit && z.is_finite())
            .map(|(_, z)| z)
            .fold(None, |acc: Option<f64>, z| Some(acc.map_or(z, |a| a.min(z))))
    }

    /// The speed [m/s] below which [`Stability::margin_from`] takes its samples: the first onset
    /// or divergence, whichever is lower (`∞` when neither); `None` when unstable at the first
    /// speed (no margin).
    pub(crate) fn margin_limit_m_s(&self) -> Option<f64> {
        if self.unstable_at_start.is_some() {
            return None;
        }
        let onset = self.crossings.iter().find(|c| c.kind == CrossingKind::Onset).map(|c| c.speed_m_s);
        Some(onset.into_iter().chain(self.divergence_m_s).fold(f64::INFINITY, f64::min))
    }
}

/// Follow every mode of `model` over `speeds` (ascending, > 0) with `method`.
///
/// ```
/// use barchain::{analyse, Case, Method, StripTheory, WingModel};
/// let path = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/goland.toml");
/// let mut case = Case::load(path.as_ref())?;
/// case.analysis.segments = 40;
/// let wing = WingModel::build(&case, StripTheory::Sst)?;
/// let speeds: Vec<f64> = (1..=60).map(|i| 5.0 * i as f64).collect(); // 5 … 300 m/s
/// let result = analyse(&wing.model, Method::Pk, &speeds)?;
/// let (flutter, divergence) = (result.flutter().unwrap(), result.divergence_m_s.unwrap());
/// assert!(flutter.speed_m_s < divergence); // theory.md §V row V1: 137.1 and 253.9 m/s
/// assert!(analyse(&wing.model, Method::Pk, &[200.0, 100.0]).is_err()); // speeds must ascend
/// # Ok::<(), barchain::Error>(())
/// ```
pub fn analyse(model: &ModalModel, method: Method, speeds: &[f64]) -> Result<Stability, FlutterError> {
    check_speeds(speeds)?;
    let flow = method.flow();
    let state_space = StateSpace::new(model, flow);
    let core = Core { labels: &model.structure.labels, reference_chord_m: model.aero.reference_chord_m, divergence_m_s: divergence_speed(model)? };
    if method == Method::Pk {
        let mut out = core.assess_for_pk(&state_space, structural_roots(model), speeds)?;
        core.use_pk_locus(&mut out, &PkSolver::new(model), structural_roots(model), speeds)?;
        return Ok(out);
    }
    core.assess(&state_space, structural_roots(model), speeds)
}

/// Speeds must be positive, finite and strictly increasing.
pub(crate) fn check_speeds(speeds: &[f64]) -> Result<(), FlutterError> {
    if speeds.is_empty() || speeds.iter().any(|u| !(u.is_finite() && *u > 0.0)) || speeds.windows(2).any(|w| w[1] <= w[0]) {
        return Err(FlutterError::BadSpeeds);
    }
    Ok(())
}

const LOST: &str = " lost from ";

/// What the stability core needs to know of a model besides its solver.
pub(crate) struct Core<'a> {
    /// Mode labels, one per branch.
    pub labels: &'a [String],
    /// Reference chord of the reduced frequency [m].
    pub reference_chord_m: f64,
    /// Divergence speed [m/s], if any.
    pub divergence_m_s: Option<f64>,
}

impl Core<'_> {
    /// The one stability assessment (§F5, [`super::core`]): branches from `starts` over
    /// `speeds` by `solver`, every crossing, the start-of-range instability, the margin, and the
    /// tracking-free check against the largest real part of every oscillatory root at the
    /// samples ([`BranchSolver::extremes`]; skipped for solvers that do not see all roots).
    pub(crate) fn assess<S: BranchSolver + ?Sized>(&self, solver: &S, starts: Vec<Root>, speeds: &[f64]) -> Result<Stability, S::Error> {
        let (continuation, mut out) = self.branches(solver, starts, speeds)?;
        out.locus = self.locus(&continuation);
        out.subcritical_damping_ratio = self.subcritical_damping_ratio(&continuation, &out);
        let checked: Vec<(f64, f64)> =
            continuation.samples.iter().filter(|s| s.speed_m_s >= speeds[0]).filter_map(|s| Some((s.speed_m_s, s.extremes?.max_real))).collect();
        if !checked.is_empty() {
            let gap = checked.windows(2).map(|w| w[1].0 - w[0].0).fold(0.0, f64::max);
            tracking_free_check(gap, checked.iter().find(|(_, e)| *e >= 0.0).map(|(u, _)| *u), &mut out);
        }
        Ok(out)
    }

    /// The branches from `starts` over `speeds` by `solver` with every crossing located, and
    /// what follows from them alone: the crossings, the tracking warnings, the lost-mode
    /// warnings and the start-of-range instability.
    pub(crate) fn branches<S: BranchSolver + ?Sized>(&self, solver: &S, starts: Vec<Root>, speeds: &[f64]) -> Result<(Continuation, Stability), S::Error> {
        let params = StabilityParams::default();
        let mut continuation = continue_branches(solver, speeds, starts, &params)?;
        let found = locate_crossings(solver, &mut continuation, speeds[0], &params)?;
        let mut out = Stability { divergence_m_s: self.divergence_m_s, ..Default::default() };
        out.crossings = found.iter().map(|c| Crossing::at(c.speed_m_s, &c.root, self.reference_chord_m, &self.labels[c.branch], c.onset)).collect();
        for (label, ambiguous) in self.labels.iter().zip(&continuation.ambiguous) {
            if *ambiguous {
                out.tracking_ambiguous = true;
                out.warnings.push(format!("mode {label}: MAC pairing stayed ambiguous down to the smallest speed step; check the locus"));
            }
        }
        if continuation.budget_exhausted {
            out.tracking_ambiguous = true;
            out.warnings.push("mode tracking ran out of its step budget; some steps were accepted unchecked".into());
        }
        out.warnings.extend(self.lost_warnings(&continuation, speeds[0], "its roots turn real (non-oscillatory) and are not tracked further"));
        out.unstable_at_start = self.unstable_at_start(&continuation);
        Ok((continuation, out))
    }

    /// Replaces the locus and the lost-mode warnings of `out` by those of the p-k branches
    /// followed by `pk` (the crossings stay the lag-state ones, which p-k shares exactly).
    pub(crate) fn use_pk_locus<S: BranchSolver + ?Sized>(&self, out: &mut Stability, pk: &S, starts: Vec<Root>, speeds: &[f64]) -> Result<(), S::Error> {
        let branches = continue_branches(pk, speeds, starts, &StabilityParams::default())?;
        out.locus = self.locus(&branches);
        out.warnings.retain(|w| !w.contains(LOST));
        out.warnings.extend(self.lost_warnings(&branches, speeds[0], "its frequency is driven to zero and p-k carries no damping information there (§F3)"));
        Ok(())
    }

    fn lost_warnings<'c>(&'c self, continuation: &'c Continuation, from_m_s: f64, why: &'c str) -> impl Iterator<Item = String> + 'c {
        self.labels.iter().zip(&continuation.lost_at).filter_map(move |(label, lost)| {
            lost.map(|u| format!("mode {label}{LOST}{:.2} m/s on: {why}", u.max(from_m_s)))
        })
    }

    fn locus(&self, continuation: &Continuation) -> Vec<LocusPoint> {
        let mut locus = Vec::new();
        for (b, label) in self.labels.iter().enumerate() {
            for sample in continuation.samples.iter().filter(|s| s.requested) {
                if let Some(r) = &sample.roots[b] {
                    locus.push(locus_point(sample.speed_m_s, label, r));
                }
            }
        }
        locus
    }

    fn unstable_at_start(&self, continuation: &Continuation) -> Option<Crossing> {
        let first = continuation.samples.iter().find(|s| s.requested)?;
        let (b, root) = first
            .roots
            .iter()
            .enumerate()
            .filter_map(|(b, r)| r.as_ref().map(|r| (b, r)))
            .filter(|(_, r)| r.s.re >= 0.0)
            .max_by(|x, y| x.1.s.re.total_cmp(&y.1.s.re))?;
        let mut c = Crossing::at(first.speed_m_s, root, self.reference_chord_m, &self.labels[b], true);
        c.unstable_at_start = true;
        Some(c)
    }

    /// The margin at the requested samples, from every oscillatory root where the solver sees
    /// them all, else from the tracked branches.
    fn subcritical_damping_ratio(&self, continuation: &Continuation, out: &Stability) -> Option<f64> {
        out.margin_from(continuation.samples.iter().filter(|s| s.requested).map(|s| {
            (s.speed_m_s, s.extremes.unwrap_or_else(|| Extremes::of(s.roots.iter().flatten().map(|r| r.s))).min_damping_ratio)
        }))
    }
}

fn locus_point(speed_m_s: f64, label: &str, r: &Root) -> LocusPoint {
    LocusPoint {
        speed_m_s,
        mode: label.to_owned(),
        real: r.s.re,
        imag: r.s.im,
        damping_ratio: -r.s.re / r.s.norm(),
        frequency_hz: r.s.im / TAU,
    }
}

/// Largest real part among the oscillatory roots of the state matrix at each speed (§F5).
pub fn max_oscillatory_real(model: &ModalModel, flow: Flow, speeds: &[f64]) -> Result<Vec<f64>, FlutterError> {
    let tol = model.oscillatory_threshold_rad_s();
    speeds
        .iter()
        .map(|&u| {
            Ok(state_eigenvalues(model, flow, u)?
                .into_iter()
                .filter(|s| s.im.abs() > tol)
                .map(|s| s.re)
                .fold(f64::NEG_INFINITY, f64::max))
        })
        .collect()
}

/// Compare the flutter point with `free_first`, the first analysed sample where the largest
/// real part of the oscillatory state-space roots is non-negative — no tracking involved
/// (§F5); when they are more than 1.5 `gap` (the largest sample spacing) apart the result is
/// flagged with a warning.
pub(crate) fn tracking_free_check(gap: f64, free_first: Option<f64>, out: &mut Stability) {
    let tracked_first = out.flutter().map(|c| c.speed_m_s);
    let agree = match (tracked_first, free_first) {
        (Some(t), Some(f)) => (t - f).abs() <= 1.5 * gap,
        (None, None) => true,
        _ => false,
    };
    if !agree {
        out.tracking_ambiguous = true;
        out.warnings.push(format!(
            "tracking-free check disagrees: flutter of the tracked branches {} vs first speed where an oscillatory root is unstable {}",
            tracked_first.map_or("none".into(), |u| format!("{u:.3} m/s")),
            free_first.map_or("none".into(), |u| format!("≈{u:.3} m/s")),
        ));
    }
}
