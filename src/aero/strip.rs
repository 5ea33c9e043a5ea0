//! Strip-theory airloads (§A2) generalised onto the retained modes by virtual work, split by
//! power of `U` and by circulatory / non-circulatory part (§F1).

use super::scaling::Scaling;
use super::ModalAero;
use crate::case::Case;
use crate::structure::{BarChain, Modes};
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// Modal displacements of one strip: `(ζ_i, φ_i, θ_i)` for every retained mode.
struct StripMotion {
    zeta: Vec<f64>,
    phi: Vec<f64>,
    theta: Vec<f64>,
}

fn strip_motions(chain: &BarChain, modes: &Modes) -> Vec<StripMotion> {
    let n = chain.len();
    let nr = modes.omega.len();
    let zetas: Vec<Vec<f64>> =
        (0..nr).map(|r| chain.midpoint_deflection(&modes.shapes.column(r).as_slice()[..n])).collect();
    (0..n)
        .map(|i| StripMotion {
            zeta: (0..nr).map(|r| zetas[r][i]).collect(),
            phi: (0..nr).map(|r| modes.shapes[(i, r)]).collect(),
            theta: (0..nr).map(|r| modes.shapes[(n + i, r)]).collect(),
        })
        .collect()
}

/// The modal aerodynamic operators of a case (§F1) from its chain, modes and 3-D scaling.
///
/// Per strip `i` (width `l_i`, semichord `b = c̄/2`, offsets from the elastic axis `x_AC`,
/// `x_MC`, `x_CP` of §C) the airload of §A2 is loaded at `ζ_i`, `θ_i`, and
/// `Q_r = Σ_i l_i (L_i ζ_i^r + M_i θ_i^r)`:
/// - non-circulatory: `M_0`, and `U C_1` with `Ū = U cos Λ`;
/// - circulatory: `κ ρ Ū b C̄_lα (ζ^r − x_AC θ^r) · C ∗ V̄`, `V̄ = Ū(θ − φ tan Λ) − ζ̇ + x_CP θ̇`,
///   giving `U² K_2^c` and `U C_1^c` (and `C_1^c` without `x_CP θ̇` for SQU, §A5).
pub fn modal_aero(case: &Case, chain: &BarChain, modes: &Modes, scaling: &Scaling) -> ModalAero {
    let nr = modes.omega.len();
    let sweep = case.sweep_rad();
    let (cos, tan) = (sweep.cos(), sweep.tan());
    let rho = case.density;
    let chord = case.wing.chord;
    let semichord = chord / 2.0;
    let apparent = PI * rho * semichord * semichord; // πρb²
    let mut m0 = DMatrix::zeros(nr, nr);
    let mut c1 = DMatrix::zeros(nr, nr);
    let mut c1c = DMatrix::zeros(nr, nr);
    let mut c1c_squ = DMatrix::zeros(nr, nr);
    let mut k2c = DMatrix::zeros(nr, nr);
    for ((seg, motion), kappa) in chain.segments.iter().zip(strip_motions(chain, modes)).zip(&scaling.kappa) {
        let x_ac = (0.25 - seg.x_ea_fraction) * chord;
        let x_mc = (0.5 - seg.x_ea_fraction) * chord;
        let x_cp = (0.75 - seg.x_ea_fraction) * chord;
        let l = seg.length;
        let lift_gain = kappa * rho * semichord * case.wing.lift_slope; // κρbC̄_lα per Ū
        let (z, p, t) = (&motion.zeta, &motion.phi, &motion.theta);
        for r in 0..nr {
            let force_shape = z[r] - x_ac * t[r]; // lift at the AC, virtual work on mode r
            for s in 0..nr {
                m0[(r, s)] += l * apparent
                    * (z[r] * (-z[s] + x_mc * t[s]) + t[r] * (x_mc * z[s] - (x_mc * x_mc + semichord * semichord / 8.0) * t[s]));
                c1[(r, s)] += l * apparent * cos
                    * (z[r] * (t[s] - tan * p[s]) + t[r] * (-x_cp * t[s] + x_mc * tan * p[s]));
                k2c[(r, s)] += l * lift_gain * cos * cos * force_shape * (t[s] - tan * p[s]);
                c1c[(r, s)] += l * lift_gain * cos * force_shape * (-z[s] + x_cp * t[s]);
                c1c_squ[(r, s)] += l * lift_gain * cos * force_shape * (-z[s]);
            }
        }
    }
    ModalAero {
        mass: m0,
        damping: c1,
        circulatory_damping: c1c,
        circulatory_damping_squ: c1c_squ,
        circulatory_stiffness: k2c,
        lift_deficiency: scaling.lift_deficiency.clone(),
        reference_chord_m: chord,
    }
}
