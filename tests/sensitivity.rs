//! The paper's Figure 8 sensitivity check: Loring's wing, TST, p-k flutter speed against a
//! material-density factor (scaling `mass` and `inertia`) and an elastic-modulus factor
//! (scaling `EI` and `GJ`) over 0.5–1.5, applied with `Case::set` as `--set` would.

mod common;
use barchain::aero::StripTheory::Tst;
use barchain::case::Case;
use barchain::flutter::{analyse, Method};
use barchain::WingModel;
use common::{case, speeds};

const FACTORS: [f64; 5] = [0.5, 0.75, 1.0, 1.25, 1.5];

fn scaled(fields: &[&str], factor: f64) -> Case {
    let mut c = case("loring", &[]);
    let s = c.section_at(0.0);
    for &field in fields {
        let base = match field {
            "structure.mass" => s.mass,
            "structure.inertia" => s.inertia,
            "structure.EI" => s.bending_stiffness,
            "structure.GJ" => s.torsional_stiffness,
            other => panic!("unexpected field {other}"),
        };
        c.set(field, base * factor).expect("field exists");
    }
    c
}

fn flutter_speed(c: &Case) -> f64 {
    let wing = WingModel::build(c, Tst).expect("wing builds");
    let r = analyse(&wing.model, Method::Pk, &speeds(1.0, 250.0, 1.0)).expect("p-k runs");
    r.flutter().expect("Loring flutters").speed_m_s
}

#[test]
fn flutter_speed_scales_with_the_square_root_of_the_elastic_modulus() {
    // With ρ and the masses fixed, scaling every stiffness by f scales every natural frequency
    // by √f and leaves mode shapes, mass ratio and frequency ratios unchanged: the flutter point
    // keeps its reduced frequency, so U_F ∝ √f exactly for the linear model (the issue asks
    // 1 %; it holds to the crossing tolerance).
    let base = flutter_speed(&scaled(&[], 1.0));
    let mut previous = 0.0;
    for f in FACTORS {
        let u = flutter_speed(&scaled(&["structure.EI", "structure.GJ"], f));
        let law = base * f.sqrt();
        println!("modulus × {f}: U_F = {u:.3} m/s, √f law {law:.3} ({:+.4} %)", 100.0 * (u / law - 1.0));
        assert!((u / law - 1.0).abs() < 0.01, "modulus × {f}: {u} vs {law}");
        assert!(u > previous, "flutter speed must rise with the modulus");
        previous = u;
    }
}

#[test]
fn flutter_speed_is_monotone_in_the_material_density() {
    // Heavier structure at the same stiffness: lower natural frequencies but a larger mass
    // ratio, which nearly cancel (for a classical section U_F/(b ω_θ) grows like √μ while
    // ω_θ ∝ 1/√ρ_s). Measured here (n = 200, 3 modes, p-k): 94.43, 93.42, 92.89, 92.57,
    // 92.36 m/s for factors 0.5 … 1.5 — falling, by 2.2 % over the range. Asserted: strictly
    // falling, and the end values to 0.3 %.
    let speeds_by_factor: Vec<f64> =
        FACTORS.iter().map(|&f| flutter_speed(&scaled(&["structure.mass", "structure.inertia"], f))).collect();
    for (f, u) in FACTORS.iter().zip(&speeds_by_factor) {
        println!("density × {f}: U_F = {u:.3} m/s");
    }
    assert!(speeds_by_factor.windows(2).all(|w| w[1] < w[0]), "not monotone: {speeds_by_factor:?}");
    common::assert_close("density × 0.5", speeds_by_factor[0], 94.43, 0.003);
    common::assert_close("density × 1.5", speeds_by_factor[4], 92.36, 0.003);
}
