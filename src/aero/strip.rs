//! Strip-theory airloads (§A2) generalised onto the retained modes by virtual work, split by
//! power of `U` and by circulatory / non-circulatory part (§F1).

use super::scaling::Scaling;
use super::{ModalAero, OPERATORS};
use crate::case::Case;
use crate::structure::{BarChain, Modes};
use nalgebra::DMatrix;
use std::f64::consts::PI;

/// What one strip's airload is made of (§A2): width `l`, semichord `b`, the offsets from the
/// elastic axis `x_AC`, `x_MC`, `x_CP` (§C), `πρb²`, `κρbC̄_lα` and the sweep's `cos Λ`, `tan Λ`.
struct Strip {
    l: f64,
    semichord: f64,
    x_ac: f64,
    x_mc: f64,
    x_cp: f64,
    apparent: f64,
    lift_gain: f64,
    cos: f64,
    tan: f64,
}

/// The strips of a case's chain with its 3-D scaling `κ`.
fn strips<'a>(case: &'a Case, chain: &'a BarChain, scaling: &'a Scaling) -> impl Iterator<Item = Strip> + 'a {
    let sweep = case.sweep_rad();
    let (cos, tan) = (sweep.cos(), sweep.tan());
    let rho = case.density;
    let chord = case.wing.chord;
    let semichord = chord / 2.0;
    let apparent = PI * rho * semichord * semichord; // πρb²
    chain.segments.iter().zip(&scaling.kappa).map(move |(seg, kappa)| Strip {
        l: seg.length,
        semichord,
        x_ac: (0.25 - seg.x_ea_fraction) * chord,
        x_mc: (0.5 - seg.x_ea_fraction) * chord,
        x_cp: (0.75 - seg.x_ea_fraction) * chord,
        apparent,
        lift_gain: kappa * rho * semichord * case.wing.lift_slope, // κρbC̄_lα per Ū
        cos,
        tan,
    })
}

/// One strip's contribution to entry `(r, s)` of the five operators, in [`OPERATORS`] order, for
/// the motion `a = (ζ, φ, θ)` of mode `r` (the virtual work) and `b` of mode `s`: bilinear in
/// `a` and `b`.
fn entries(w: &Strip, a: [f64; 3], b: [f64; 3]) -> [f64; OPERATORS] {
    entries_of(w, a, &motion_terms(w, b))
}

/// The factors of [`entries`] that depend on the motion `b = (ζ, φ, θ)` of mode `s` alone
/// (formed once per strip and mode).
fn motion_terms(w: &Strip, [zs, ps, ts]: [f64; 3]) -> [f64; 6] {
    let (x_mc, x_cp, tan) = (w.x_mc, w.x_cp, w.tan);
    [
        -zs + x_mc * ts,
        x_mc * zs - (x_mc * x_mc + w.semichord * w.semichord / 8.0) * ts,
        ts - tan * ps,
        -x_cp * ts + x_mc * tan * ps,
        -zs + x_cp * ts,
        -zs,
    ]
}

/// [`entries`] for the motion `a` of mode `r` and the [`motion_terms`] `t` of mode `s`.
fn entries_of(w: &Strip, [zr, _, tr]: [f64; 3], t: &[f64; 6]) -> [f64; OPERATORS] {
    let (l, apparent, lift_gain, cos) = (w.l, w.apparent, w.lift_gain, w.cos);
    let force_shape = zr - w.x_ac * tr; // lift at the AC, virtual work on mode r
    [
        l * apparent * (zr * t[0] + tr * t[1]),
        l * apparent * cos * (zr * t[2] + tr * t[3]),
        l * lift_gain * cos * force_shape * t[4],
        l * lift_gain * cos * force_shape * t[5],
        l * lift_gain * cos * cos * force_shape * t[2],
    ]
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
    let motion = motions(chain, &modes.shapes);
    let (rows, motion) = (motion.nrows(), motion.as_slice());
    // Entry `(r, s)` of every operator, summed strip by strip from the root: `sums[r · n_r + s]`.
    let mut sums = vec![[0.0; OPERATORS]; nr * nr];
    // The strip's motion in every mode, and their `motion_terms`.
    let (mut strip, mut terms) = (vec![[0.0; 3]; nr], vec![[0.0; 6]; nr]);
    for (i, w) in strips(case, chain, scaling).enumerate() {
        for (r, (a, t)) in strip.iter_mut().zip(&mut terms).enumerate() {
            *a = std::array::from_fn(|k| motion[r * rows + 3 * i + k]);
            *t = motion_terms(&w, *a);
        }
        for (row, &a) in sums.chunks_exact_mut(nr).zip(&strip) {
            for (sum, t) in row.iter_mut().zip(&terms) {
                for (sum, e) in sum.iter_mut().zip(entries_of(&w, a, t)) {
                    *sum += e;
                }
            }
        }
    }
    let ops: [DMatrix<f64>; OPERATORS] = std::array::from_fn(|k| DMatrix::from_fn(nr, nr, |r, s| sums[r * nr + s][k]));
    let [m0, c1, c1c, c1c_squ, k2c] = ops;
    ModalAero {
        mass: m0,
        damping: c1,
        circulatory_damping: c1c,
        circulatory_damping_squ: c1c_squ,
        circulatory_stiffness: k2c,
        lift_deficiency: scaling.lift_deficiency.clone(),
        reference_chord_m: case.wing.chord,
    }
}

/// The coefficients of [`entries`] of every strip (theory.md §G6): `W[k][a][b]`, entry
/// `(r, s)` of operator `k` being `Σ_i Σ_ab W_i[k][a][b] a_i^r b_i^s` over the strip motions
/// `(ζ, φ, θ)` ([`motions`]). Read off the one strip-theory expression at unit motions.
pub(crate) fn strip_coefficients(case: &Case, chain: &BarChain, scaling: &Scaling) -> Vec<[[[f64; 3]; 3]; OPERATORS]> {
    let unit = |a: usize| std::array::from_fn(|i| f64::from(u8::from(i == a)));
    strips(case, chain, scaling)
        .map(|w| {
            let mut c = [[[0.0; 3]; 3]; OPERATORS];
            for a in 0..3 {
                for b in 0..3 {
                    for (k, e) in entries(&w, unit(a), unit(b)).into_iter().enumerate() {
                        c[k][a][b] = e;
                    }
                }
            }
            c
        })
        .collect()
}

/// The strip motions of mode shapes (columns, rows as [`Modes::shapes`]): rows `3i, 3i+1, 3i+2`
/// are `ζ_i, φ_i, θ_i` of strip `i` (linear in the shapes).
pub(crate) fn motions(chain: &BarChain, shapes: &DMatrix<f64>) -> DMatrix<f64> {
    let n = chain.len();
    let mut out = DMatrix::zeros(3 * n, shapes.ncols());
    let columns = shapes.as_slice().chunks_exact(shapes.nrows());
    for (column, motion) in columns.zip(out.as_mut_slice().chunks_exact_mut(3 * n)) {
        let (phi, theta) = (&column[..n], &column[n..2 * n]);
        let zeta = chain.midpoint_deflection(phi);
        for (((m, z), &p), &t) in motion.chunks_exact_mut(3).zip(zeta).zip(phi).zip(theta) {
            m.copy_from_slice(&[z, p, t]);
        }
    }
    out
}
