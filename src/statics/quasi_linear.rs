//! Quasi-linear static-displacement effects (theory.md §N, paper §6.3 last part, Figures 13–14):
//! the statically bent wing's outboard segments sit off the extended axis of each inboard
//! segment, which raises the torsional inertia that segment's twist has to carry. At every speed
//! the static response is computed, the inertia updated, the "wind-off" modes recomputed and the
//! flutter roots found with the unchanged §F solvers on the model of that speed.

use super::{StaticBasis, StaticProblem, StaticResponse};
use crate::flutter::{
    check_speeds, structural_roots, Extremes, BranchSolver, Core, LocusPoint, Method, Root, Stability, StateSpace, PkSolver,
};
use crate::structure::{BarChain, ModeSolver, Modes};
use crate::wing::modal_model;
use crate::{Error, WingModel};
use crate::flutter::ModalModel;
use nalgebra::DMatrix;
use std::cell::RefCell;
use std::f64::consts::TAU;
use std::rc::Rc;

/// Options of the quasi-linear analysis (§N).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuasiLinearOptions {
    /// Incidence `α` of the static response \[rad\] (see the module notes of [`super`]).
    pub alpha_rad: f64,
    /// Whether point bodies (the Pazy tip rod) enter the sum of `Δμ_i` as extra masses at their
    /// joints. The paper does not say; §N includes them by default.
    pub include_bodies: bool,
    /// Where the static response is solved (full chain by default).
    pub static_basis: StaticBasis,
}

impl Default for QuasiLinearOptions {
    fn default() -> Self {
        QuasiLinearOptions { alpha_rad: 0.0, include_bodies: true, static_basis: StaticBasis::Full }
    }
}

/// Inertia increments `Δμ_i` [kg·m²] of §N from the static bending angles `φ_k`:
/// `o_{i,j} = Σ_{k=i+1}^{j−1} l_k (φ_k − φ_i) + (l_j/2)(φ_j − φ_i)` is the offset of segment
/// `j`'s midpoint from the extended axis of segment `i`, and
/// `Δμ_i = Σ_{j>i} m_j (o_{i,j}² − o_{i+1,j}²)` with `m_j = m l_j`: the outboard wing's
/// inertia about segment `i`'s axis minus that about segment `i + 1`'s. A body at the
/// outboard joint of segment `p` is an extra mass with offset `Σ_{k=i+1}^{p} l_k (φ_k − φ_i)`
/// (for `i < p`) when `include_bodies`. O(n²).
pub fn effective_inertia_increments(chain: &BarChain, bending_angles: &[f64], include_bodies: bool) -> Vec<f64> {
    let n = chain.len().min(bending_angles.len());
    let segs = &chain.segments;
    // outboard[i] = Σ_{j>i} m_j o_{i,j}² (+ bodies): inertia of the wing outboard of segment i
    // about the extended axis of segment i.
    let mut outboard = vec![0.0; n + 1];
    for i in 0..n {
        let phi_i = bending_angles[i];
        let mut along = 0.0; // Σ_{k=i+1}^{j−1} l_k (φ_k − φ_i)
        let mut sum = 0.0;
        for j in i + 1..n {
            let relative = bending_angles[j] - phi_i;
            let offset = along + 0.5 * segs[j].length * relative;
            sum += segs[j].mass * segs[j].length * offset * offset;
            along += segs[j].length * relative;
            if include_bodies {
                for body in chain.bodies.iter().filter(|b| b.joint == j) {
                    sum += body.mass * along * along;
                }
            }
        }
        outboard[i] = sum;
    }
    (0..n).map(|i| outboard[i] - outboard[i + 1]).collect()
}

/// The wing's model at one speed of the quasi-linear analysis.
#[derive(Clone, Debug)]
pub(crate) struct SpeedModel {
    /// The reduced model with the updated inertia and recomputed modes, ordered and signed as
    /// the wind-off modes at rest.
    pub model: ModalModel,
    /// The static response it was built from.
    pub response: StaticResponse,
}

/// Quasi-linear analysis of one wing and incidence: builds, and caches by speed, the model of
/// every speed the solvers ask for.
pub struct QuasiLinear<'a> {
    /// The wing at rest (α-independent).
    pub wing: &'a WingModel,
    /// Its steady problem (§N).
    pub problem: StaticProblem,
    /// Incidence and Δμ options.
    pub options: QuasiLinearOptions,
    cache: RefCell<Vec<(f64, Rc<SpeedModel>)>>,
}

impl<'a> QuasiLinear<'a> {
    /// Prepare the quasi-linear analysis of `wing` (its chain, scaling and modes at rest).
    pub fn new(wing: &'a WingModel, options: QuasiLinearOptions) -> Result<QuasiLinear<'a>, Error> {
        if !options.alpha_rad.is_finite() {
            return Err(Error::Invalid(format!("incidence {} rad is not finite", options.alpha_rad)));
        }
        let problem = StaticProblem::new(&wing.case, &wing.chain, &wing.scaling)?;
        Ok(QuasiLinear { wing, problem, options, cache: RefCell::new(Vec::new()) })
    }

    /// The model at speed `U` (§N): static response, `μ_i l_i + Δμ_i` on the `θ_i` diagonal,
    /// recomputed modes (matched to the modes at rest by the mass-weighted overlap, sign
    /// included, so the modal coordinates stay comparable from speed to speed for §F5
    /// tracking), and the §A2 airload on them.
    pub(crate) fn model_at(&self, speed_m_s: f64) -> Result<Rc<SpeedModel>, Error> {
        if let Some((_, m)) = self.cache.borrow().iter().find(|(u, _)| *u == speed_m_s) {
            return Ok(Rc::clone(m));
        }
        let response = match self.options.static_basis {
            StaticBasis::Full => self.problem.solve(speed_m_s, self.options.alpha_rad)?,
            StaticBasis::Modal => {
                let w = self.wing;
                self.problem.solve_modal(&w.chain, &w.modes, &w.model, speed_m_s, self.options.alpha_rad)?
            }
        };
        let increments = effective_inertia_increments(&self.wing.chain, &response.bending_angles, self.options.include_bodies);
        let mut chain = self.wing.chain.clone();
        for (seg, d) in chain.segments.iter_mut().zip(&increments) {
            seg.inertia += d / seg.length;
            if seg.inertia.is_nan() || seg.inertia <= 0.0 {
                return Err(Error::Invalid(format!(
                    "quasi-linear inertia at {speed_m_s:.3} m/s: the effective torsional inertia of the segment at y = {:.4} m is not positive",
                    seg.y_mid
                )));
            }
        }
        // The lowest modes as many as retained, as the paper keeps its first three; matched within
        // that set (extra candidates were tried: with large Δμ the torsion shape spreads over
        // several higher modes and the matching then jumps between them).
        let count = self.wing.modes.omega.len();
        let modes = aligned_modes(&self.wing.chain, &self.wing.modes, Modes::compute(&chain, count, ModeSolver::Banded)?);
        let mut model = modal_model(&self.wing.case, &chain, &modes, &self.wing.scaling);
        model.structure.labels = self.wing.model.structure.labels.clone();
        let built = Rc::new(SpeedModel { model, response });
        self.cache.borrow_mut().push((speed_m_s, Rc::clone(&built)));
        Ok(built)
    }
}

/// Reorder and re-sign the `new` modes to continue the `reference` modes of `chain` (largest
/// `|χ_refᵀ M χ_new|` first, greedily), keeping the reference labels.
fn aligned_modes(chain: &BarChain, reference: &Modes, new: Modes) -> Modes {
    let count = reference.omega.len().min(new.omega.len());
    let column = |m: &DMatrix<f64>, c: usize| m.column(c).iter().copied().collect::<Vec<f64>>();
    let mut overlaps: Vec<(usize, usize, f64)> = Vec::new();
    for r in 0..count {
        let a = column(&reference.shapes, r);
        for c in 0..new.omega.len() {
            overlaps.push((r, c, chain.mass_form(&a, &column(&new.shapes, c))));
        }
    }
    overlaps.sort_by(|x, y| y.2.abs().total_cmp(&x.2.abs()));
    let mut pick: Vec<Option<(usize, f64)>> = vec![None; count];
    let mut taken = vec![false; new.omega.len()];
    for &(r, c, o) in &overlaps {
        if pick[r].is_none() && !taken[c] {
            pick[r] = Some((c, if o < 0.0 { -1.0 } else { 1.0 }));
            taken[c] = true;
        }
    }
    let mut shapes = DMatrix::zeros(new.shapes.nrows(), count);
    let mut omega = Vec::with_capacity(count);
    let mut info = Vec::with_capacity(count);
    for (r, p) in pick.iter().enumerate() {
        let (c, sign) = p.unwrap_or((r, 1.0));
        shapes.set_column(r, &(new.shapes.column(c) * sign));
        omega.push(new.omega[c]);
        let mut mode_info = reference.info[r].clone();
        mode_info.frequency_hz = new.omega[c] / TAU;
        mode_info.bending_fraction = new.info[c].bending_fraction;
        info.push(mode_info);
    }
    Modes { omega, shapes, info }
}

/// A "wind-off" natural frequency of the statically deformed wing (paper Figure 13).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct WindOffPoint {
    /// Speed of the static state [m/s].
    pub speed_m_s: f64,
    /// Mode label (as at rest).
    pub mode: String,
    /// Natural frequency with the updated inertia \[Hz\].
    pub frequency_hz: f64,
}

/// Result of a quasi-linear flutter analysis.
#[derive(Clone, Debug)]
pub struct QuasiLinearResult {
    /// Crossings, locus (aeroelastic roots only), warnings; `divergence_m_s` is the full-order
    /// static divergence of §N.
    pub stability: Stability,
    /// Wind-off frequencies per analysed speed.
    pub wind_off: Vec<WindOffPoint>,
    /// The speeds actually analysed (the requested ones below the static divergence).
    pub speeds: Vec<f64>,
    /// Static tip deflection \[m\] and twist \[rad\] per analysed speed.
    pub tip_static: Vec<(f64, f64)>,
}

impl QuasiLinearResult {
    /// The stability result with the wind-off frequencies added to the locus as modes named
    /// `wind-off 1T` … (real part 0), for the `--locus` CSV and the root-locus plot.
    pub fn with_wind_off_locus(&self) -> Stability {
        let mut out = self.stability.clone();
        out.locus.extend(self.wind_off.iter().map(|w| LocusPoint {
            speed_m_s: w.speed_m_s,
            mode: format!("wind-off {}", w.mode),
            real: 0.0,
            imag: w.frequency_hz * TAU,
            damping_ratio: 0.0,
            frequency_hz: w.frequency_hz,
        }));
        out
    }
}

/// A branch solver on the speed-dependent model: at each speed the state-space form of the
/// method's airload (lag states for p-k and `ss`, §F4; SQU for `p`) on the model of that speed.
/// Its `ds/dU` holds the model fixed (the model's own change with speed is slow and enters only
/// the step control, the hump search and the choice of trial speeds while a crossing is
/// located, never where it is: that is a sign change bracketed to the tolerance).
/// With `method = pk` it is the p-k solver of each speed's model (for the locus only).
struct QuasiLinearSolver<'q, 'a> {
    ql: &'q QuasiLinear<'a>,
    method: Method,
}

impl BranchSolver for QuasiLinearSolver<'_, '_> {
    type Error = Error;

    fn follow(&self, speed_m_s: f64, seed: &Root) -> Result<Option<(Root, bool)>, Error> {
        let m = self.ql.model_at(speed_m_s)?;
        Ok(match self.method {
            Method::Pk => PkSolver::new(&m.model).follow(speed_m_s, seed)?,
            _ => StateSpace::new(&m.model, self.method.flow()).follow(speed_m_s, seed)?,
        })
    }

    fn follow_all(&self, speed_m_s: f64, seeds: &[Option<Root>]) -> Result<Vec<Option<(Root, bool)>>, Error> {
        let m = self.ql.model_at(speed_m_s)?;
        Ok(match self.method {
            Method::Pk => PkSolver::new(&m.model).follow_all(speed_m_s, seeds)?,
            _ => StateSpace::new(&m.model, self.method.flow()).follow_all(speed_m_s, seeds)?,
        })
    }

    fn extremes(&self, speed_m_s: f64) -> Result<Option<Extremes>, Error> {
        let m = self.ql.model_at(speed_m_s)?;
        Ok(StateSpace::new(&m.model, self.method.flow()).extremes(speed_m_s)?)
    }
}

/// Quasi-linear flutter (§N, §V row V9): every mode followed over `speeds` (ascending, > 0)
/// on the model of each speed by the same stability core as the linear analysis
/// ([`crate::flutter::analyse`]; p-k crossings are the lag-state ones, §F3/§F4); speeds at or
/// beyond the static divergence are dropped with a warning. With `α = 0` the static response
/// vanishes and the result is the linear analysis.
pub fn quasi_linear_flutter(ql: &QuasiLinear, method: Method, speeds: &[f64]) -> Result<QuasiLinearResult, Error> {
    check_speeds(speeds)?;
    let divergence = match ql.options.static_basis {
        StaticBasis::Full => ql.problem.divergence_m_s,
        StaticBasis::Modal => crate::flutter::divergence_speed(&ql.wing.model)?,
    };
    let kept: Vec<f64> = speeds.iter().copied().filter(|u| divergence.is_none_or(|d| *u < d * (1.0 - 1e-6))).collect();
    if kept.is_empty() {
        return Err(Error::Invalid("quasi-linear flutter: every requested speed is at or beyond static divergence".into()));
    }
    let base = &ql.wing.model;
    let solver = QuasiLinearSolver { ql, method: if method == Method::Pk { Method::LagStateP } else { method } };
    let core = Core { labels: &base.structure.labels, reference_chord_m: base.aero.reference_chord_m, divergence_m_s: divergence };
    let mut out: Stability = core.assess(&solver, structural_roots(base), &kept)?;
    if method == Method::Pk {
        core.use_pk_locus(&mut out, &QuasiLinearSolver { ql, method }, structural_roots(base), &kept)?;
    }
    if kept.len() < speeds.len() {
        out.warnings.push(format!(
            "quasi-linear analysis stops at {:.2} m/s: the static response does not exist at or beyond the static divergence speed {:.3} m/s",
            kept.last().copied().unwrap_or(0.0),
            divergence.unwrap_or(f64::NAN)
        ));
    }
    let mut wind_off = Vec::new();
    let mut tip_static = Vec::new();
    for &u in &kept {
        let m = ql.model_at(u)?;
        for (label, w) in m.model.structure.labels.iter().zip(&m.model.structure.frequencies_rad_s) {
            wind_off.push(WindOffPoint { speed_m_s: u, mode: label.clone(), frequency_hz: w / TAU });
        }
        tip_static.push((m.response.tip_deflection_m(), m.response.tip_twist_rad()));
    }
    Ok(QuasiLinearResult { stability: out, wind_off, speeds: kept, tip_static })
}
