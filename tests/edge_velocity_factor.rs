//! `wing.edge_velocity_factor = "vlm"` (theory.md §A3.3): Jones' `e` solved so that the §A3.1
//! loading carries the total steady lift of barchain's vortex lattice.

use barchain::aero::{matched_edge_factor, Planform3d, Scaling, StripTheory};
use barchain::case::{Case, EdgeVelocityFactor, KappaSource};
use std::path::{Path, PathBuf};

fn case_file(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("cases").join(format!("{name}.toml"))
}

/// A shipped case with its `edge_velocity_factor` line replaced by `edge_velocity_factor = value`.
fn case_with_edge(name: &str, value: &str) -> Result<Case, barchain::case::CaseError> {
    let text = std::fs::read_to_string(case_file(name)).expect("shipped case");
    let line = text.lines().find(|l| l.starts_with("edge_velocity_factor")).expect("the case gives e");
    Case::parse(&text.replace(line, &format!("edge_velocity_factor = {value}")), Path::new(&format!("{name}-edited.toml")))
}

fn shipped_edge_factor(name: &str) -> f64 {
    match Case::load(&case_file(name)).expect("shipped case").wing.edge_velocity_factor {
        Some(EdgeVelocityFactor::Value(e)) => e,
        other => panic!("{name}: shipped e is {other:?}"),
    }
}

fn lattice_edge_factor(name: &str) -> f64 {
    let case = case_with_edge(name, "\"vlm\"").expect("parses");
    Planform3d::of(&case, StripTheory::Mst).expect("lattice e in range").edge_factor
}

#[test]
fn lattice_e_of_the_benchmark_wings_is_near_the_papers_values() {
    // Independent references: the paper's e (tuned so that the §A3.1 curve is tangent to a DLM
    // loading from above, theory.md §A3.1) — a different condition, so only the neighbourhood
    // (±15 %) is expected; and Jones' geometric edge-velocity factor, semi-perimeter over span,
    // `1 + c/(2l) = 1 + 1/η` for a rectangle (NACA TN 817; exact for the lift slope of an
    // elliptic wing, a heuristic for a rectangle), within 2 %.
    for (name, aspect_ratio) in [("goland", 2.0 * 6.096 / 1.829), ("loring", 2.0 * 2.057 / 0.305), ("pazy", 2.0 * 0.55 / 0.1)] {
        let (e, paper) = (lattice_edge_factor(name), shipped_edge_factor(name));
        let jones = 1.0 + 1.0 / aspect_ratio;
        println!("{name}: e = {e:.4} from the lattice; paper {paper} ({:+.1} %); 1 + 1/η = {jones:.4} ({:+.2} %)",
            100.0 * (e / paper - 1.0), 100.0 * (e / jones - 1.0));
        assert!((e / paper - 1.0).abs() <= 0.15, "{name}: e = {e} vs the paper's {paper}");
        assert!((e / jones - 1.0).abs() <= 0.02, "{name}: e = {e} vs Jones' 1 + 1/η = {jones}");
    }
}

#[test]
fn lattice_e_makes_the_mst_lift_equal_the_lattice_lift_unswept_and_swept() {
    // The defining condition: with that e, the spanwise mean of the §A3.1 κ(y) (TST "formula")
    // is the lattice's κ̄ (TST "vlm") — up to the 2000-strip quadrature, which both share, so
    // to rounding.
    for (name, sweep) in [("goland", "0.0"), ("goland", "30.0"), ("loring", "0.0"), ("pazy", "20.0")] {
        let mut case = case_with_edge(name, "\"vlm\"").expect("parses");
        case.set("wing.sweep_deg", sweep.parse().expect("number")).expect("field");
        let y = [0.5 * case.wing.semi_span];
        let lattice = Scaling::for_case(&case, StripTheory::Tst, &y).expect("lattice κ̄").kappa[0];
        case.aero.tst_kappa = KappaSource::Formula;
        let formula = Scaling::for_case(&case, StripTheory::Tst, &y).expect("formula κ̄").kappa[0];
        assert!((formula / lattice - 1.0).abs() <= 1e-12, "{name} at {sweep}°: §A3.1 mean {formula} vs lattice {lattice}");
    }
}

#[test]
fn a_lift_no_e_in_range_matches_is_refused_naming_the_field_and_the_range() {
    // An unswept rectangle of η̄ = 6: κ̄ = 0.3 would need e = 1/0.3 − 1/3 = 3.
    let err = matched_edge_factor(0.3, 6.0, 1.0, 0.0).expect_err("e = 3 is out of range").to_string();
    for part in ["wing.edge_velocity_factor", "vlm", "0.3000", "3.0000", "[1, 2]"] {
        assert!(err.contains(part), "{err:?} lacks {part:?}");
    }
    let e = matched_edge_factor(0.75, 6.0, 1.0, 0.0).expect("in range");
    // Unswept, Schrenk's shape has mean 1 (to the midpoint rule's 6e-7 at the √(1 − y²/l²) tip).
    assert!((e - (1.0 / 0.75 - 1.0 / 3.0)).abs() <= 1e-5, "closed form, to the quadrature: {e}");
    assert!(matched_edge_factor(f64::NAN, 6.0, 1.0, 0.0).is_err());
}

#[test]
fn an_unknown_keyword_is_an_error_naming_file_field_value_and_allowed_values() {
    let err = case_with_edge("goland", "\"lattice\"").expect_err("unknown keyword").to_string();
    for part in ["goland-edited.toml", "edge_velocity_factor", "lattice", "a number in [1, 2] or \"vlm\""] {
        assert!(err.contains(part), "{err:?} lacks {part:?}");
    }
}

#[test]
fn a_missing_e_says_how_to_get_one_and_set_overrides_vlm() {
    let text = std::fs::read_to_string(case_file("loring")).expect("shipped case");
    let line = text.lines().find(|l| l.starts_with("edge_velocity_factor")).expect("the case gives e");
    let case = Case::parse(&text.replace(line, ""), Path::new("loring.toml")).expect("parses");
    let err = Planform3d::of(&case, StripTheory::Tst).expect_err("TST needs e").to_string();
    assert!(err.contains("\"vlm\"") && err.contains("§A3.3"), "{err}");
    let mut case = case_with_edge("loring", "\"vlm\"").expect("parses");
    assert!(case.get("wing.edge_velocity_factor").is_err(), "\"vlm\" has no numeric value to read");
    case.set("wing.edge_velocity_factor", 1.2).expect("field");
    assert_eq!(Planform3d::of(&case, StripTheory::Tst).expect("number").edge_factor, 1.2);
}
