//! The typical section (paper Appendix B; theory.md §N last bullet, §S5): a two-degree-of-freedom
//! pitch–plunge section with springs tuned to the wing's uncoupled bending and torsion
//! frequencies, `k_ζ = m ω_ζ²`, `k_θ = μ ω_θ²` (`μ` about the CG), optional Rayleigh damping
//! `υ_ζ = 2ς m ω_ζ`, `υ_θ = 2ς μ ω_θ`, loaded by the same §A2 airload with the bending slope
//! `ζ' ≈ 2ζ/l`, and representative of the section at about 75 % of the span.
//!
//! The section is built as a **one-segment bar chain** of length `l`: its midpoint deflection is
//! `ζ = (l/2) φ`, so `φ = 2ζ/l` exactly as Appendix B assumes; with springs
//! `k^φ = k_ζ l³/4`, `k^θ = k_θ l`, the segment's kinetic and strain energies and its strip
//! airload are `l` times those of the section per unit span, and the eigenvalues are the
//! section's. The reduced model therefore comes from the very same [`crate::aero::modal_aero`]
//! as the wing, and every §F solver (p-k, p, lag-state) and report applies unchanged.

use crate::aero::{modal_aero, Scaling, StripTheory};
use crate::case::Case;
use crate::flutter::ModalModel;
use crate::structure::{BarChain, JointBody, ModalStructure, ModeSolver, Modes, Segment};
use crate::Error;
use nalgebra::DMatrix;
use std::f64::consts::TAU;

/// Default representative station of the section, as a fraction of the span (Appendix B).
pub const DEFAULT_SPAN_FRACTION: f64 = 0.75;

/// Section data per unit span of a typical section (Appendix B).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TypicalSection {
    /// Mass per unit span `m` [kg/m].
    pub mass: f64,
    /// Torsional inertia about the CG per unit span `μ` [kg·m].
    pub inertia: f64,
    /// CG offset aft of the elastic axis `x_CG` \[m\].
    pub x_cg: f64,
    /// Elastic axis, chord fraction from the leading edge.
    pub x_ea_fraction: f64,
    /// Plunge spring per unit span `k_ζ` [N/m²].
    pub plunge_stiffness: f64,
    /// Pitch spring per unit span `k_θ` [N·m/m].
    pub pitch_stiffness: f64,
    /// Plunge damper per unit span `υ_ζ` [N·s/m²].
    pub plunge_damping: f64,
    /// Pitch damper per unit span `υ_θ` [N·m·s/m].
    pub pitch_damping: f64,
    /// Length `l` of the bending-slope estimate `ζ' ≈ 2ζ/l` \[m\] (the semi-span).
    pub slope_length_m: f64,
}

/// A section tuned to a wing case (Appendix B), with the data it was tuned from.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TunedSection {
    /// The section.
    pub section: TypicalSection,
    /// Station as a fraction of the span.
    pub span_fraction: f64,
    /// Uncoupled first bending frequency of the bar chain (`x_CG = x_EA`) \[Hz\].
    pub bending_hz: f64,
    /// Uncoupled first torsion frequency of the bar chain (`x_CG = x_EA`) \[Hz\].
    pub torsion_hz: f64,
}

/// Largest number of uncoupled chain modes searched for the first bending and torsion modes.
const MAX_UNCOUPLED_MODES: usize = 8;

impl TypicalSection {
    /// Tune a section to a case (Appendix B): section properties at `span_fraction · l`;
    /// `ω_ζ`, `ω_θ` the first bending and torsion frequencies of the case's bar chain made
    /// uncoupled (every CG and body moved onto the elastic axis, as §V's "uncoupled"), point
    /// bodies included; `ς` from `analysis.damping_ratio`.
    pub fn from_case(case: &Case, span_fraction: f64) -> Result<TunedSection, Error> {
        if !(span_fraction > 0.0 && span_fraction <= 1.0) {
            return Err(Error::Invalid(format!("section station {span_fraction}: the span fraction must be in (0, 1]")));
        }
        let mut chain = BarChain::from_case(case, case.analysis.segments);
        chain.segments.iter_mut().for_each(|s| s.x_cg = 0.0);
        chain.bodies.iter_mut().for_each(|b| b.x = 0.0);
        let count = MAX_UNCOUPLED_MODES.min(chain.dofs());
        let modes = Modes::compute(&chain, count, ModeSolver::Banded)?;
        let first = |bending: bool| {
            modes.info.iter().zip(&modes.omega).find(|(m, _)| (m.bending_fraction >= 0.5) == bending).map(|(_, w)| *w)
        };
        let (Some(omega_b), Some(omega_t)) = (first(true), first(false)) else {
            return Err(Error::Invalid(format!(
                "typical section: no first bending and first torsion mode among the lowest {count} uncoupled modes"
            )));
        };
        let span = case.wing.semi_span;
        let s = case.section_at(span_fraction * span);
        let zeta = case.analysis.damping_ratio.unwrap_or(0.0);
        let section = TypicalSection {
            mass: s.mass,
            inertia: s.inertia,
            x_cg: (s.x_cg - s.x_ea) * case.wing.chord,
            x_ea_fraction: s.x_ea,
            plunge_stiffness: s.mass * omega_b * omega_b,
            pitch_stiffness: s.inertia * omega_t * omega_t,
            plunge_damping: 2.0 * zeta * s.mass * omega_b,
            pitch_damping: 2.0 * zeta * s.inertia * omega_t,
            slope_length_m: span,
        };
        Ok(TunedSection { section, span_fraction, bending_hz: omega_b / TAU, torsion_hz: omega_t / TAU })
    }

    /// The equivalent one-segment bar chain (module notes): length `l`, springs
    /// `k^φ = k_ζ l³/4`, `k^θ = k_θ l`.
    pub fn chain(&self) -> BarChain {
        let l = self.slope_length_m;
        BarChain {
            segments: vec![Segment {
                length: l,
                y_mid: 0.5 * l,
                mass: self.mass,
                inertia: self.inertia,
                x_cg: self.x_cg,
                x_ea_fraction: self.x_ea_fraction,
                bending_spring: self.plunge_stiffness * l * l * l / 4.0,
                torsion_spring: self.pitch_stiffness * l,
            }],
            bodies: Vec::<JointBody>::new(),
        }
    }

    /// The two coupled natural modes (plunge-dominated first), mass-normalised on the
    /// one-segment chain (dense §S4 solver).
    pub fn modes(&self) -> Result<Modes, Error> {
        self.validate()?;
        Ok(Modes::compute(&self.chain(), 2, ModeSolver::Dense)?)
    }

    /// The reduced model of the section for a strip theory, with the flow data of `case`
    /// (density, chord, lift slope, sweep; κ̄ and lift deficiency as the wing's, §A3–§A4).
    /// MST is refused: a single section has no spanwise loading to shape (Appendix B).
    pub fn modal_model(&self, case: &Case, theory: StripTheory) -> Result<(ModalModel, Modes, Scaling), Error> {
        if theory == StripTheory::Mst {
            return Err(Error::Invalid(
                "the typical section has no spanwise loading: MST does not apply (Appendix B); use --aero sst or tst".into(),
            ));
        }
        let modes = self.modes()?;
        let chain = self.chain();
        let scaling = Scaling::for_case(case, theory, &[chain.segments[0].y_mid])?;
        // Appendix B's dampers act on ζ and θ: in chain coordinates (φ, θ), ζ = (l/2) φ.
        let l = self.slope_length_m;
        let physical = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
            self.plunge_damping * l * l * l / 4.0,
            self.pitch_damping * l,
        ]));
        let structure =
            ModalStructure { damping: modes.shapes.transpose() * physical * &modes.shapes, ..ModalStructure::from_modes(&modes, 0.0) };
        let model = ModalModel::new(structure, modal_aero(case, &chain, &modes, &scaling));
        Ok((model, modes, scaling))
    }

    /// Uncoupled plunge `ω_ζ = √(k_ζ/m)` and pitch `ω_θ = √(k_θ/μ)` [rad/s] (μ about the CG).
    pub fn uncoupled_frequencies(&self) -> (f64, f64) {
        ((self.plunge_stiffness / self.mass).sqrt(), (self.pitch_stiffness / self.inertia).sqrt())
    }

    fn validate(&self) -> Result<(), Error> {
        let positive = [
            ("mass", self.mass),
            ("inertia", self.inertia),
            ("plunge stiffness", self.plunge_stiffness),
            ("pitch stiffness", self.pitch_stiffness),
            ("slope length", self.slope_length_m),
        ];
        for (what, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::Invalid(format!("typical section: {what} = {v} must be positive and finite")));
            }
        }
        if !(self.plunge_damping >= 0.0 && self.pitch_damping >= 0.0 && self.x_cg.is_finite()) {
            return Err(Error::Invalid("typical section: dampers must be ≥ 0 and x_cg finite".into()));
        }
        Ok(())
    }
}
