//! The sweep evaluator: per design on the CPU, modes (cached by structural signature) and the
//! modal model (§F1); screening of every (design, speed) by the p-method state matrix (GPU or
//! CPU, [`crate::screen`]), which decides only where to look; every design the screen cannot
//! clear is analysed by the one stability core ([`crate::flutter::analyse`], the code
//! `barchain flutter --method ss|p` runs), so a dataset row and a single analysis agree.

use super::dataset::{DesignResult, Flag};
use super::designs::Designs;
use super::screened::{suspicious, Screened};
use super::spec::SweepSpec;
use crate::screen::{Backend, CpuScreener, ScreenError, ScreenPoint, Screener};
use super::SweepError;
use crate::aero::{Scaling, StripTheory};
use crate::case::Case;
use crate::flutter::{analyse, core_base_grid, divergence_speed, Flow, Method, ModalModel, Stability};
use crate::gradient::{gradients_at, CriticalPoint, Gradients, Parameter};
use crate::wing::{modal_model, WingModel};
use crate::structure::{BarChain, ModeSolver, Modes};
use rayon::prelude::*;
use super::cache::BoundedCache;
use super::keys::{scaling_key, structure_key};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

/// A flutter speed that moves by more than this fraction with twice the modes is unconverged.
pub(crate) const MODAL_CONVERGENCE_TOLERANCE: f64 = 0.02;

/// A design's bar chain with its retained modes (cached per structure).
type Structure = (BarChain, Modes);

/// Everything fixed for a sweep: the base case, the flow and strip theory, the speeds, and the
/// caches of modes and 3-D scaling shared by all designs.
pub struct Evaluator<'a> {
    base: Case,
    designs: &'a Designs,
    theory: StripTheory,
    method: Method,
    speeds: Vec<f64>,
    core_speeds: Vec<f64>,
    check_every: Option<usize>,
    gradients: Vec<Parameter>,
    modes: BoundedCache<Vec<u64>, Structure>,
    scalings: BoundedCache<Vec<u64>, Scaling>,
    /// Where the time went.
    pub times: PhaseTimes,
}

/// Time spent per phase by all workers together — worker-seconds: each worker's wall time in
/// the phase, summed, so they can exceed the wall time on several cores and equal the CPU time
/// only while every worker has a core to itself (the batched GPU screen, one batch per chunk,
/// counts its wall time) — and the work done: the manifest's throughput figures.
#[derive(Default, Debug)]
pub struct PhaseTimes {
    modes_ns: AtomicU64,
    screen_ns: AtomicU64,
    core_ns: AtomicU64,
    screen_eigenproblems: AtomicU64,
    core_designs: AtomicU64,
    gradient_ns: AtomicU64,
    modes_check_ns: AtomicU64,
}

impl PhaseTimes {
    fn add(counter: &AtomicU64, since: Instant) {
        counter.fetch_add(since.elapsed().as_nanos() as u64, Ordering::Relaxed);
    }

    /// `(phase, worker-seconds)` for modes (with the modal model), screen, stability core,
    /// gradients and the modal-convergence re-runs (`check_modes`).
    pub fn seconds(&self) -> [(&'static str, f64); 5] {
        let s = |c: &AtomicU64| c.load(Ordering::Relaxed) as f64 * 1e-9;
        [("modes", s(&self.modes_ns)), ("screen", s(&self.screen_ns)), ("refine", s(&self.core_ns)), ("gradient", s(&self.gradient_ns)), ("modes_check", s(&self.modes_check_ns))]
    }

    /// Screen eigenproblems solved and designs analysed by the stability core.
    pub fn counts(&self) -> (u64, u64) {
        (self.screen_eigenproblems.load(Ordering::Relaxed), self.core_designs.load(Ordering::Relaxed))
    }
}

/// What the screen says of one design.
struct Summary {
    /// Some oscillatory root is unstable, or damped less than [`SCREEN_CLEAR_DAMPING_RATIO`].
    suspicious: bool,
    /// Least damping ratio of the oscillatory roots below divergence.
    min_damping: Option<f64>,
    /// Some point's eigenvalues were not obtained.
    unconverged: bool,
}

impl<'a> Evaluator<'a> {
    /// An evaluator for `spec` over `designs`; every design's case is validated up front so a
    /// bad axis range fails before any work, naming the design and the field.
    pub fn new(spec: &SweepSpec, base: Case, designs: &'a Designs) -> Result<Self, SweepError> {
        for index in 0..designs.len() {
            design_case(&base, designs, index)?;
        }
        let theory = spec.aero();
        let method = match spec.flow() {
            Flow::Unsteady => Method::LagStateP,
            Flow::Squ => Method::SquP,
        };
        let checks = spec.check_modes(designs.len());
        let speeds = spec.speeds().speeds_m_s();
        let gradients = Parameter::parse_names(spec.gradients(), &base)?;
        Ok(Evaluator {
            base,
            designs,
            theory,
            method,
            core_speeds: core_base_grid(&speeds),
            speeds,
            check_every: (checks > 0).then(|| designs.len() / checks),
            gradients,
            modes: BoundedCache::default(),
            scalings: BoundedCache::default(),
            times: PhaseTimes::default(),
        })
    }

    /// The modal model of one design (§F1), reusing cached modes and scalings.
    pub fn model(&self, index: usize) -> Result<ModalModel, SweepError> {
        let started = Instant::now();
        let model = self.build_model(index);
        PhaseTimes::add(&self.times.modes_ns, started);
        model
    }

    fn build_model(&self, index: usize) -> Result<ModalModel, SweepError> {
        let case = design_case(&self.base, self.designs, index)?;
        let (structure, scaling) = self.parts(index, &case)?;
        Ok(modal_model(&case, &structure.0, &structure.1, &scaling))
    }

    /// The (cached) bar chain with its modes, and 3-D scaling, of design `index`'s `case`.
    fn parts(&self, index: usize, case: &Case) -> Result<(Arc<Structure>, Arc<Scaling>), SweepError> {
        let structure = self.structure(case).map_err(|e| design_error(index, e))?;
        let scaling = self.scaling(case, &structure.0).map_err(|e| design_error(index, e))?;
        Ok((structure, scaling))
    }

    fn structure(&self, case: &Case) -> Result<Arc<Structure>, crate::Error> {
        self.modes.get_or_try_insert(structure_key(case), || {
            let chain = BarChain::from_case(case, case.analysis.segments);
            let modes = Modes::compute(&chain, case.analysis.modes, ModeSolver::Banded)?;
            Ok((chain, modes))
        })
    }

    fn scaling(&self, case: &Case, chain: &BarChain) -> Result<Arc<Scaling>, crate::Error> {
        self.scalings.get_or_try_insert(scaling_key(case, self.theory, chain.len()), || {
            let y_mid: Vec<f64> = chain.segments.iter().map(|s| s.y_mid).collect();
            Ok(Scaling::for_case(case, self.theory, &y_mid)?)
        })
    }

    /// Screens `models` on the sweep's speeds with `screener`, counting the time and the
    /// eigenproblems; `indices[d]` is the design of `models[d]`, for messages.
    fn screen(&self, screener: &dyn Screener, indices: &[usize], models: &[ModalModel]) -> Result<Vec<ScreenPoint>, SweepError> {
        let started = Instant::now();
        let points = screener.screen_models(models, self.flow(), &self.speeds).map_err(|e| SweepError::Evaluator {
            message: match e {
                ScreenError::Pack { position, error } => format!("design {}: {error}", indices[position]),
                device => device.to_string(),
            },
        })?;
        self.screened(started, points.len());
        Ok(points)
    }

    /// Counts `eigenproblems` screen solves, begun at `started`.
    fn screened(&self, started: Instant, eigenproblems: usize) {
        PhaseTimes::add(&self.times.screen_ns, started);
        self.times.screen_eigenproblems.fetch_add(eigenproblems as u64, Ordering::Relaxed);
    }

    /// The airload the screen and the core solve.
    fn flow(&self) -> Flow {
        self.method.flow()
    }

    /// Evaluate a chunk of designs: models on the CPU (rayon), then the screen, then the f64
    /// stability core. A per-design screen ([`Screener::per_design`], the CPU) runs with each
    /// design and stops at its first suspicious point (`Screened`); a batched one (the GPU)
    /// screens every (design, speed) of the chunk at once.
    pub fn evaluate(&self, indices: &[usize], screener: &dyn Screener) -> Result<Vec<DesignResult>, SweepError> {
        if screener.per_design() {
            return indices
                .par_iter()
                .map(|&i| {
                    let model = self.model(i)?;
                    let started = Instant::now();
                    let screened = Screened::until_suspicious(&model, self.flow(), &self.speeds);
                    self.screened(started, screened.points.len());
                    self.finish(i, &model, screened, screener.backend())
                })
                .collect();
        }
        let models: Vec<ModalModel> = indices.par_iter().map(|&i| self.model(i)).collect::<Result<_, _>>()?;
        let points = self.screen(screener, indices, &models)?;
        let per_design = self.speeds.len();
        indices
            .par_iter()
            .zip(models.par_iter())
            .zip(points.par_chunks(per_design))
            .map(|((&i, model), design_points)| self.finish(i, model, Screened::all(design_points.to_vec()), screener.backend()))
            .collect()
    }

    /// Turn one design's screen into a dataset row: designs the screen cannot clear are
    /// analysed by the stability core on the sweep's speeds (a CPU screen that stopped at its
    /// first suspicious point is carried on below the core's margin limit, `Screened`).
    pub fn finish(&self, index: usize, model: &ModalModel, mut screened: Screened, backend: Backend) -> Result<DesignResult, SweepError> {
        let divergence = divergence_speed(model).map_err(|e| design_error(index, e.into()))?;
        let mut summary = summarise(&screened.points, &self.speeds, divergence);
        let mut flags = Vec::new();
        if summary.unconverged && backend == Backend::Gpu {
            // A GPU point whose QR hit its cap: screen this design again in f64 on the CPU.
            flags.push(Flag::GpuUnconverged);
            screened = Screened::all(self.screen(&CpuScreener, &[index], std::slice::from_ref(model))?);
            summary = summarise(&screened.points, &self.speeds, divergence);
        }
        let mut row = DesignResult {
            divergence_speed_m_s: divergence,
            subcritical_damping_ratio: summary.min_damping,
            flags,
            ..DesignResult::new(index, backend)
        };
        let mut point = CriticalPoint { divergence_m_s: divergence, ..CriticalPoint::default() };
        if !(summary.suspicious || summary.unconverged) {
            row.flags.push(Flag::ScreenOnly);
        } else {
            let started = Instant::now();
            let stability = analyse(model, self.method, &self.core_speeds).map_err(|e| design_error(index, e.into()));
            PhaseTimes::add(&self.times.core_ns, started);
            self.times.core_designs.fetch_add(1, Ordering::Relaxed);
            let stability = stability?;
            row.flags.push(Flag::Refined);
            fill_row(&mut row, &stability);
            // The margin on the swept speeds, from the screen's points (§F5 definition).
            if let Some(limit) = stability.margin_limit_m_s() {
                let started = Instant::now();
                let more = screened.extend_below(&self.speeds, limit);
                self.screened(started, more);
            }
            let points = self.speeds.iter().zip(&screened.points);
            row.subcritical_damping_ratio = stability.margin_from(points.map(|(&u, p)| (u, p.min_damping_ratio)));
            point = CriticalPoint::of(&stability);
        }
        if !self.gradients.is_empty() {
            let started = Instant::now();
            let gradients = self.gradients(index, &point, model);
            PhaseTimes::add(&self.times.gradient_ns, started);
            let gradients = gradients?;
            row.gradients = gradients.row();
            if !gradients.nonsmooth.is_empty() {
                row.flags.push(Flag::GradientNonsmooth);
            }
        }
        if self.check_every.is_some_and(|every| every > 0 && index.is_multiple_of(every)) {
            row.flags.push(Flag::ModesChecked);
            let started = Instant::now();
            let unconverged = self.modes_unconverged(index, &row);
            PhaseTimes::add(&self.times.modes_check_ns, started);
            if unconverged? {
                row.flags.push(Flag::ModesUnconverged);
            }
        }
        Ok(row)
    }

    /// The spec's gradients of design `index` at its critical `point` (§G), on the same modes,
    /// scaling and `model` the row was computed with.
    fn gradients(&self, index: usize, point: &CriticalPoint, model: &ModalModel) -> Result<Gradients, SweepError> {
        let case = design_case(&self.base, self.designs, index)?;
        let (structure, scaling) = self.parts(index, &case)?;
        let (chain, modes) = (structure.0.clone(), structure.1.clone());
        let wing = WingModel { case, chain, modes, scaling: (*scaling).clone(), model: model.clone() };
        gradients_at(&wing, self.theory, self.flow(), point, &self.gradients).map_err(|e| design_error(index, e))
    }

    /// Whether design `index` with twice the retained modes flutters more than
    /// [`MODAL_CONVERGENCE_TOLERANCE`] away from `row`, or on another mode, or not at all.
    fn modes_unconverged(&self, index: usize, row: &DesignResult) -> Result<bool, SweepError> {
        let mut case = design_case(&self.base, self.designs, index)?;
        case.analysis.modes *= 2;
        let (structure, scaling) = self.parts(index, &case)?;
        let model = modal_model(&case, &structure.0, &structure.1, &scaling);
        let wide = analyse(&model, self.method, &self.core_speeds).map_err(|e| design_error(index, e.into()))?;
        Ok(match (row.flutter_speed_m_s, wide.flutter()) {
            (Some(u), Some(f)) => (f.speed_m_s - u).abs() > MODAL_CONVERGENCE_TOLERANCE * u || row.flutter_mode.as_deref() != Some(f.mode.as_str()),
            (None, None) => false,
            _ => true,
        })
    }
}

/// The flutter columns of a row from the stability core's result.
fn fill_row(row: &mut DesignResult, stability: &Stability) {
    row.crossings = stability.crossings.len();
    if stability.tracking_ambiguous {
        row.flags.push(Flag::TrackingAmbiguous);
    }
    let Some(flutter) = stability.flutter() else { return };
    row.flutter_speed_m_s = Some(flutter.speed_m_s);
    row.flutter_frequency_hz = Some(flutter.frequency_hz);
    row.flutter_reduced_frequency = Some(flutter.reduced_frequency);
    row.flutter_mode = Some(flutter.mode.clone());
    if flutter.unstable_at_start {
        row.flags.push(Flag::UnstableAtStart);
    }
    row.first_offset_m_s = stability
        .crossings
        .iter()
        .find(|c| c.speed_m_s > flutter.speed_m_s && c.kind == crate::flutter::CrossingKind::Offset)
        .map(|c| c.speed_m_s);
}

fn design_error(index: usize, e: crate::Error) -> SweepError {
    SweepError::Design { index, source: e }
}

/// The case of design `index`: the base case with the design's overrides, validated.
pub fn design_case(base: &Case, designs: &Designs, index: usize) -> Result<Case, SweepError> {
    let mut case = base.clone();
    for (field, value) in designs.columns().iter().zip(designs.values(index)?) {
        case.set(field, value).map_err(|e| design_error(index, e.into()))?;
    }
    case.validate().map_err(|e| design_error(index, e.into()))?;
    Ok(case)
}

/// The screen's verdict on one design: suspicious when some oscillatory root is unstable or
/// damped less than [`SCREEN_CLEAR_DAMPING_RATIO`] at any screened speed; the least damping
/// ratio over the speeds below `divergence_m_s` (beyond static divergence a "damping ratio" of
/// the diverged real roots carries no meaning).
fn summarise(points: &[ScreenPoint], speeds: &[f64], divergence_m_s: Option<f64>) -> Summary {
    let mut s = Summary { suspicious: false, min_damping: None, unconverged: false };
    for (p, &u) in points.iter().zip(speeds) {
        s.unconverged |= !p.converged;
        s.suspicious |= suspicious(p);
        if p.min_damping_ratio.is_finite() && divergence_m_s.is_none_or(|d| u < d) {
            s.min_damping = Some(s.min_damping.map_or(p.min_damping_ratio, |z: f64| z.min(p.min_damping_ratio)));
        }
    }
    s
}
