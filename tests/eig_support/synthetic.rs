//! Synthetic but physically built modal models (shared by tests/gpu.rs, tests/eig.rs and the
//! benches through `#[path]`): a cantilever-like wing of `STATIONS` strips whose retained modes
//! are assumed bending/torsion shapes, with the strip airload of theory.md §A2 (unswept, SST
//! scaling, Jones' 2-D lift deficiency) integrated by virtual work. Mass-normalised (`M_s = I`)
//! with mass ratios of real wings, so the aero matrices have realistic relative size.

#![allow(dead_code)]

use barchain::aero::{LiftDeficiency, ModalAero};
use barchain::structure::ModalStructure;
use barchain::flutter::ModalModel;
use nalgebra::DMatrix;
use rand::Rng;

/// Strips along the span.
const STATIONS: usize = 8;
/// Air density [kg/m³].
const RHO: f64 = 1.225;

/// A random wing with `n_modes` modes between 1 and 50 Hz.
pub fn wing(rng: &mut impl Rng, n_modes: usize) -> ModalModel {
    wing_with(rng, n_modes, true)
}

/// As [`wing`]; `aero_damping = false` drops every velocity term (no C_s, C_1, C_1^c), which
/// makes flutter a true coalescence (defective double root of the state matrix).
///
/// The air density is finally rescaled (within 1/50 … 50 of sea level, i.e. altitude / mass
/// ratio variation) so that the divergence speed lies between 60 and 350 m/s, as for real
/// wings (theory.md §V: 90–300 m/s).
pub fn wing_with(rng: &mut impl Rng, n_modes: usize, aero_damping: bool) -> ModalModel {
    loop {
        let mut model = raw_wing(rng, n_modes, aero_damping);
        let Some(u_d) = divergence_speed(&model) else { continue };
        let density_factor = (u_d / rng.gen_range(60.0..350.0)).powi(2);
        if !(0.02..=50.0).contains(&density_factor) {
            continue;
        }
        for m in [
            &mut model.aero.mass,
            &mut model.aero.damping,
            &mut model.aero.circulatory_damping,
            &mut model.aero.circulatory_damping_squ,
            &mut model.aero.circulatory_stiffness,
        ] {
            *m *= density_factor;
        }
        return model;
    }
}

fn raw_wing(rng: &mut impl Rng, n_modes: usize, aero_damping: bool) -> ModalModel {
    let chord: f64 = rng.gen_range(0.1..2.0);
    let span = chord * rng.gen_range(3.0..8.0);
    let b = chord / 2.0;
    let x_ea = rng.gen_range(0.30..0.45); // chord fraction from the LE
    let x_cg = x_ea + rng.gen_range(0.0..0.12);
    let x_mc = (0.5 - x_ea) * chord;
    let x_cp = (0.75 - x_ea) * chord;
    let x_ac = (0.25 - x_ea) * chord;
    let x_cgo = (x_cg - x_ea) * chord;
    // Mass ratio m/(πρb²) of real wings (Goland ≈ 11, Loring ≈ 250, Pazy ≈ 57).
    let mass_ratio = rng.gen_range(5.0..100.0);
    let m = mass_ratio * std::f64::consts::PI * RHO * b * b;
    let mu_theta = m * (rng.gen_range(0.2..0.35) * chord).powi(2) + m * x_cgo * x_cgo;
    let dy = span / STATIONS as f64;
    // Assumed shapes: alternating bending-dominated and torsion-dominated modes.
    let mut freqs: Vec<f64> = (0..n_modes).map(|_| rng.gen_range(1.0f64.ln()..50.0f64.ln()).exp()).collect();
    freqs.sort_by(f64::total_cmp);
    let mut zeta = DMatrix::zeros(n_modes, STATIONS); // plunge ζ (up) per unit q
    let mut theta = DMatrix::zeros(n_modes, STATIONS); // pitch θ (nose up) per unit q
    for i in 0..n_modes {
        let order = (i / 2 + 1) as f64;
        let bending = i % 2 == 0;
        for s in 0..STATIONS {
            let eta = (s as f64 + 0.5) / STATIONS as f64;
            let bend = (eta * order).powi(2) * (1.0 - 0.3 * eta).cos();
            let twist = (std::f64::consts::FRAC_PI_2 * (2.0 * order - 1.0) * eta).sin();
            let (zw, tw) =
                if bending { (1.0, rng.gen_range(-0.3..0.3) / chord) } else { (rng.gen_range(-0.2..0.2) * chord, 1.0) };
            zeta[(i, s)] = zw * bend;
            theta[(i, s)] = tw * twist;
        }
        // Mass-normalise this shape (cross terms of different modes are ignored: M_s = I).
        let mut modal_mass = 0.0;
        for s in 0..STATIONS {
            let (z, t) = (zeta[(i, s)], theta[(i, s)]);
            modal_mass += dy * (m * (z - x_cgo * t).powi(2) + (mu_theta - m * x_cgo * x_cgo) * t * t);
        }
        let scale = 1.0 / modal_mass.sqrt();
        for s in 0..STATIONS {
            zeta[(i, s)] *= scale;
            theta[(i, s)] *= scale;
        }
    }
    // §A2 strip airload, per unit span, generalised by virtual work Q_i = Σ dy (ζ_i L + θ_i M).
    let apparent = std::f64::consts::PI * RHO * b * b;
    let circ = 2.0 * std::f64::consts::PI * RHO * b;
    let mut m0 = DMatrix::zeros(n_modes, n_modes);
    let mut c1 = DMatrix::zeros(n_modes, n_modes);
    let mut c1c = DMatrix::zeros(n_modes, n_modes);
    let mut c1c_squ = DMatrix::zeros(n_modes, n_modes);
    let mut k2c = DMatrix::zeros(n_modes, n_modes);
    for s in 0..STATIONS {
        for i in 0..n_modes {
            let (zi, ti) = (zeta[(i, s)], theta[(i, s)]);
            let lift_arm = zi - x_ac * ti;
            for j in 0..n_modes {
                let (zj, tj) = (zeta[(j, s)], theta[(j, s)]);
                m0[(i, j)] +=
                    dy * apparent * (zi * (-zj + x_mc * tj) + ti * (x_mc * zj - (x_mc * x_mc + b * b / 8.0) * tj));
                c1[(i, j)] += dy * apparent * (zi * tj - ti * x_cp * tj);
                k2c[(i, j)] += dy * circ * lift_arm * tj;
                c1c[(i, j)] += dy * circ * lift_arm * (-zj + x_cp * tj);
                c1c_squ[(i, j)] += dy * circ * lift_arm * (-zj);
            }
        }
    }
    let omega: Vec<f64> = freqs.iter().map(|f| f * std::f64::consts::TAU).collect();
    let damping_ratio = if aero_damping { rng.gen_range(0.0..0.02) } else { 0.0 };
    let (c1, c1c, c1c_squ) = if aero_damping {
        (c1, c1c, c1c_squ)
    } else {
        let z = DMatrix::zeros(n_modes, n_modes);
        (z.clone(), z.clone(), z)
    };
    let structure = ModalStructure {
        labels: (0..n_modes).map(|i| format!("M{}", i + 1)).collect(),
        mass: DMatrix::identity(n_modes, n_modes),
        stiffness: DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
            n_modes,
            omega.iter().map(|w| w * w),
        )),
        damping: DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
            n_modes,
            omega.iter().map(|w| 2.0 * damping_ratio * w),
        )),
        frequencies_rad_s: omega,
    };
    let aero = ModalAero {
        mass: m0,
        damping: c1,
        circulatory_damping: c1c,
        circulatory_damping_squ: c1c_squ,
        circulatory_stiffness: k2c,
        lift_deficiency: LiftDeficiency::jones_2d(),
        reference_chord_m: chord,
    };
    ModalModel::new(structure, aero)
}

/// Divergence speed from the steady stiffness (§F2): `U_D² =` smallest positive real eigenvalue
/// of `K_s⁻¹ K_2^c` inverted. `None` if the wing never diverges.
pub fn divergence_speed(model: &ModalModel) -> Option<f64> {
    let kinv = model.structure.stiffness.clone().try_inverse()?;
    let eig = barchain::eig::eigenvalues(&(kinv * &model.aero.circulatory_stiffness)).ok()?;
    eig.iter()
        .filter(|z| z.im.abs() < 1e-12 * z.norm().max(1e-300) && z.re > 0.0)
        .map(|z| 1.0 / z.re.sqrt())
        .min_by(f64::total_cmp)
}

/// `count` equally spaced speeds from `u_max / count` to `u_max` [m/s].
pub fn speeds(u_max: f64, count: usize) -> Vec<f64> {
    (1..=count).map(|i| u_max * i as f64 / count as f64).collect()
}
