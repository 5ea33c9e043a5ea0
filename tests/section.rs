//! Typical section (paper Appendix B; theory.md §N last bullet, §S5): a textbook reference, the
//! analytic coupled frequencies, an exact divergence identity with the bar chain, and the
//! section-vs-chain comparison for Goland.

mod common;
use barchain::aero::StripTheory::{Mst, Sst, Tst};
use barchain::case::Case;
use barchain::flutter::{analyse, divergence_speed, Method};
use barchain::section::{TypicalSection, DEFAULT_SPAN_FRACTION};
use barchain::statics::StaticProblem;
use barchain::structure::analytic::typical_section_frequencies;
use barchain::{Error, WingModel};
use common::{assert_close, case, speeds};
use std::f64::consts::{PI, TAU};
use std::path::Path;

/// Flow environment of the textbook section: ρ = 1 kg/m³, b = 1 m (chord 2 m), unswept, 2π.
/// The structure table only satisfies the case schema; the section below carries its own data.
fn textbook_flow() -> Case {
    let text = r#"
        name = "Hodges & Pierce typical section"
        density = 1.0
        [wing]
        semi_span = 20.0
        chord = 2.0
        [structure]
        mass = 1.0
        inertia = 1.0
        x_cg = 0.45
        x_ea = 0.4
        EI = 1.0
        GJ = 1.0
    "#;
    Case::parse(text, Path::new("hodges-pierce.toml")).expect("textbook flow case parses")
}

#[test]
fn hodges_pierce_section_flutters_at_2_17_b_omega_theta_with_jones_lift_deficiency() {
    // Hodges & Pierce, Introduction to Structural Dynamics and Aeroelasticity, §5.5 (p-k):
    // a = −1/5, e = −1/10 (x_θ = 0.1), μ = m/(πρb²) = 20, r² = 6/25 about the EA, σ = 2/5.
    // The issue's independent computation with the two-pole Jones C(k): U/(bω_θ) = 2.170,
    // ω/ω_θ = 0.642; asserted to 1 % (the textbook figure read to two decimals).
    let (b, rho, omega_theta): (f64, f64, f64) = (1.0, 1.0, 50.0);
    let m = 20.0 * PI * rho * b * b;
    let inertia_ea = m * 6.0 / 25.0 * b * b;
    let x_theta = 0.1 * b;
    let section = TypicalSection {
        mass: m,
        inertia: inertia_ea - m * x_theta * x_theta, // about the CG
        x_cg: x_theta,
        x_ea_fraction: 0.5 * (1.0 - 0.2), // a = −1/5 semichords from mid-chord
        plunge_stiffness: m * (0.4 * omega_theta).powi(2),
        pitch_stiffness: inertia_ea * omega_theta * omega_theta, // textbook ω_θ is about the EA
        plunge_damping: 0.0,
        pitch_damping: 0.0,
        slope_length_m: 20.0,
    };
    let (model, _, _) = section.modal_model(&textbook_flow(), Sst).expect("section model");
    let result = analyse(&model, Method::Pk, &speeds(1.0, 200.0, 1.0)).expect("p-k runs");
    let f = result.flutter().expect("the textbook section flutters");
    assert_close("U_F / (b ω_θ)", f.speed_m_s / (b * omega_theta), 2.170, 0.01);
    assert_close("ω_F / ω_θ", f.frequency_hz * TAU / omega_theta, 0.642, 0.01);
    // The p-k point must equal the lag-state p method's (same rational C, §F4).
    let ss = analyse(&model, Method::LagStateP, &speeds(1.0, 200.0, 1.0)).expect("lag-state runs");
    assert_close("p-k vs lag-state speed", f.speed_m_s, ss.flutter().expect("ss flutter").speed_m_s, 1e-6);
}

#[test]
fn section_natural_frequencies_equal_the_appendix_b_coupled_formula() {
    // §S5: ω² = ½[ω_θ² + (μ_θ/μ) ω_ζ² ∓ √(…)] is exact for the two-DOF section; the one-segment
    // chain reproduces it to solver precision (dense symmetric eigen, 1e-10).
    for name in ["goland", "loring", "pazy"] {
        let c = case(name, &[]);
        let tuned = TypicalSection::from_case(&c, DEFAULT_SPAN_FRACTION).expect("tuned");
        let s = tuned.section;
        let (wz, wt) = s.uncoupled_frequencies();
        let ratio = (s.inertia + s.mass * s.x_cg * s.x_cg) / s.inertia;
        let (w1, w2) = typical_section_frequencies(wz, wt, ratio);
        let modes = s.modes().expect("modes");
        assert_close(&format!("{name} section mode 1"), modes.omega[0], w1, 1e-10);
        assert_close(&format!("{name} section mode 2"), modes.omega[1], w2, 1e-10);
        assert_eq!(modes.info[0].label, "1B");
        assert_eq!(modes.info[1].label, "1T");
    }
}

#[test]
fn section_is_tuned_to_the_uncoupled_bar_chain_frequencies() {
    // §V: Goland uncoupled 1B 7.85 Hz, 1T 14.9 Hz (bar chain, n = 200: −0.2 %, −0.05 %).
    let tuned = TypicalSection::from_case(&case("goland", &[]), DEFAULT_SPAN_FRACTION).expect("tuned");
    assert_close("Goland uncoupled 1B", tuned.bending_hz, 7.85, 0.005);
    assert_close("Goland uncoupled 1T", tuned.torsion_hz, 14.9, 0.005);
    let (wz, wt) = tuned.section.uncoupled_frequencies();
    assert_close("k_ζ = m ω_ζ²", wz / TAU, tuned.bending_hz, 1e-12);
    assert_close("k_θ = μ ω_θ²", wt / TAU, tuned.torsion_hz, 1e-12);
}

#[test]
fn section_divergence_equals_the_uniform_chain_divergence_exactly() {
    // For a uniform unswept wing without bodies, k_θ = μ ω_θ² = λ₁(K_θ)/l with λ₁ the lowest
    // eigenvalue of the chain's torsion springs, and the chain's full-order divergence solves
    // K_θ v = U² (−x_AC g l) v with the same λ₁: the two divergence speeds are identical (the
    // residue is the mode solver's 1e-12 convergence).
    for (name, theory) in [("goland", Sst), ("goland", Tst), ("loring", Sst), ("loring", Tst)] {
        let c = case(name, &[]);
        let section = TypicalSection::from_case(&c, DEFAULT_SPAN_FRACTION).expect("tuned").section;
        let (model, _, _) = section.modal_model(&c, theory).expect("section model");
        let section_div = divergence_speed(&model).expect("pencil").expect("section diverges");
        let chain_div = StaticProblem::for_case(&c, theory).expect("static").divergence_m_s.expect("chain diverges");
        assert_close(&format!("{name} {theory:?} section vs chain divergence"), section_div, chain_div, 1e-9);
    }
}

#[test]
fn goland_section_flutter_is_within_three_percent_below_the_bar_chain() {
    // Measured (n = 200, 3 chain modes, 1 m/s grid, crossings refined to 1e-7 m/s):
    //   SST p-k: section 133.09 m/s / 11.21 Hz vs chain 137.04 / 11.00 (−2.9 %);
    //   TST p-k: section 141.22 / 11.21 vs chain 145.65 / 11.01 (−3.0 %);
    //   SST SQU: section 115.70 / 10.84 vs chain 119.34 (−3.0 %).
    // The paper calls the section "remarkably effective" for Goland without numbers; the 3 %
    // is the cost of representing the bending by one 75 %-span station (its 1B shape has
    // ζ' ≈ 2ζ/l only on average). Asserted: the measured values to 0.2 % and the gap below 4 %.
    let c = case("goland", &[]);
    let section = TypicalSection::from_case(&c, DEFAULT_SPAN_FRACTION).expect("tuned").section;
    let grid = speeds(1.0, 320.0, 1.0);
    for (theory, method, want_section) in [(Sst, Method::Pk, 133.09), (Tst, Method::Pk, 141.22), (Sst, Method::SquP, 115.70)] {
        let (model, _, _) = section.modal_model(&c, theory).expect("section model");
        let sec = analyse(&model, method, &grid).expect("section analysis");
        let chain = analyse(&WingModel::build(&c, theory).expect("wing").model, method, &grid).expect("chain analysis");
        let (fs, fc) = (sec.flutter().expect("section flutter"), chain.flutter().expect("chain flutter"));
        assert_close(&format!("Goland {theory:?} {method:?} section speed"), fs.speed_m_s, want_section, 0.002);
        assert_eq!(fs.mode, "1T");
        let gap = (fs.speed_m_s - fc.speed_m_s) / fc.speed_m_s;
        println!("Goland {theory:?} {method:?}: section {:.2} vs chain {:.2} ({:+.2} %)", fs.speed_m_s, fc.speed_m_s, 100.0 * gap);
        assert!(gap < 0.0 && gap > -0.04, "section vs chain gap {:+.2} %", 100.0 * gap);
    }
}

#[test]
fn section_refuses_modified_strip_theory() {
    let c = case("pazy", &[]);
    let section = TypicalSection::from_case(&c, DEFAULT_SPAN_FRACTION).expect("tuned").section;
    match section.modal_model(&c, Mst) {
        Err(e @ Error::Invalid(_)) => assert!(e.is_bad_input(), "{e}"),
        other => panic!("expected a refused request, got {:?}", other.map(|_| ())),
    }
}

#[test]
fn rayleigh_dampers_give_the_damping_ratio_of_an_uncoupled_section() {
    // With x_CG = 0 the modes are pure plunge and pitch and υ = 2ς m ω gives exactly ς at rest.
    let c = case("goland", &["structure.x_cg=0.33", "analysis.damping_ratio=0.02"]);
    let section = TypicalSection::from_case(&c, DEFAULT_SPAN_FRACTION).expect("tuned").section;
    let (model, modes, _) = section.modal_model(&c, Sst).expect("section model");
    for (r, w) in modes.omega.iter().enumerate() {
        assert_close("modal damping 2ςω", model.structure.damping[(r, r)], 2.0 * 0.02 * w, 1e-9);
    }
}

#[test]
fn section_command_prints_the_flutter_json_with_the_section_data() {
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_barchain"))
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("barchain runs")
    };
    let out = run(&["section", "cases/goland.toml", "--speeds", "1:300:1", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_close("CLI section flutter", v["flutter"]["speed_m_s"].as_f64().expect("flutter"), 133.09, 0.002);
    assert_eq!(v["section"]["span_fraction"], 0.75);
    assert_eq!(v["modes"].as_array().expect("modes").len(), 2);
    assert_eq!(run(&["section", "cases/pazy.toml", "--aero", "mst"]).status.code(), Some(2));
}
