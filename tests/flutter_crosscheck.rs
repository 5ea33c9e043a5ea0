//! Second-method cross-checks (issue 3): p-k ≡ lag-state p method at the flutter point (same
//! rational C, exact on the boundary, §F3/§F4); exact divergence from the pencil ≡ the p-method
//! real-root crossing (§F2).

mod common;
use barchain::aero::StripTheory::{self, Mst, Sst, Tst};
use barchain::flutter::{analyse, divergence_speed, state_eigenvalues, Flow, Method};
use barchain::WingModel;
use common::{case, speeds};

fn pk_vs_lag_state(name: &str, overrides: &[&str], theory: StripTheory, top: f64) {
    let wing = WingModel::build(&case(name, overrides), theory).expect("wing");
    let grid = speeds(1.0, top, 1.0);
    let pk = analyse(&wing.model, Method::Pk, &grid).expect("pk");
    let ss = analyse(&wing.model, Method::LagStateP, &grid).expect("ss");
    let (a, b) = (pk.flutter().expect("pk flutter"), ss.flutter().expect("ss flutter"));
    let rel = (a.speed_m_s - b.speed_m_s).abs() / b.speed_m_s;
    println!("{name} {overrides:?} {theory:?}: p-k {} vs lag-state {} (rel {rel:.2e})", a.speed_m_s, b.speed_m_s);
    // Both locate Re s = 0 to 1e-7 m/s; on the boundary s = iω both solve the same equation.
    assert!(rel < 1e-6, "p-k {} vs lag-state {}", a.speed_m_s, b.speed_m_s);
    assert!((a.frequency_hz - b.frequency_hz).abs() / b.frequency_hz < 1e-6);
    assert_eq!(a.mode, b.mode);
}

#[test]
fn pk_equals_lag_state_for_goland_sst() {
    pk_vs_lag_state("goland", &[], Sst, 300.0);
}
#[test]
fn pk_equals_lag_state_for_goland_tst() {
    pk_vs_lag_state("goland", &[], Tst, 300.0);
}
#[test]
fn pk_equals_lag_state_for_goland_tst_swept() {
    pk_vs_lag_state("goland", &["wing.sweep_deg=30"], Tst, 300.0);
}
#[test]
fn pk_equals_lag_state_for_loring_sst() {
    pk_vs_lag_state("loring", &[], Sst, 250.0);
}
#[test]
fn pk_equals_lag_state_for_loring_tst() {
    pk_vs_lag_state("loring", &[], Tst, 250.0);
}
#[test]
fn pk_equals_lag_state_for_pazy_sst() {
    pk_vs_lag_state("pazy", &[], Sst, 150.0);
}
#[test]
fn pk_equals_lag_state_for_pazy_mst() {
    pk_vs_lag_state("pazy", &[], Mst, 150.0);
}
#[test]
fn pk_equals_lag_state_for_pazy_mst_swept() {
    pk_vs_lag_state("pazy", &["wing.sweep_deg=30"], Mst, 150.0);
}

/// The real root of the SQU state matrix nearest zero, signed (§F2 p method, no pencil).
fn real_root_nearest_zero(wing: &WingModel, u: f64) -> f64 {
    let scale = wing.model.structure.frequencies_rad_s.iter().cloned().fold(1.0, f64::max);
    state_eigenvalues(&wing.model, Flow::Squ, u)
        .expect("roots")
        .into_iter()
        .filter(|s| s.im.abs() < 1e-7 * scale)
        .map(|s| s.re)
        .min_by(|a, b| a.abs().total_cmp(&b.abs()))
        .expect("a real root near divergence")
}

fn divergence_pencil_vs_scan(name: &str, theory: StripTheory) {
    let wing = WingModel::build(&case(name, &[]), theory).expect("wing");
    let exact = divergence_speed(&wing.model).expect("pencil").expect("divergence");
    // Bisection on the sign of the p method's real root, bracket ±2 % around the pencil value.
    let (mut lo, mut hi) = (0.98 * exact, 1.02 * exact);
    let f_lo = real_root_nearest_zero(&wing, lo);
    assert!(f_lo < 0.0 && real_root_nearest_zero(&wing, hi) > 0.0, "real root crosses zero in the bracket");
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if real_root_nearest_zero(&wing, mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let scanned = 0.5 * (lo + hi);
    println!("{name} {theory:?}: pencil {exact} vs p-method real root {scanned}");
    assert!((scanned - exact).abs() / exact < 1e-6);
}

#[test]
fn divergence_pencil_equals_p_method_real_root_crossing_goland() {
    divergence_pencil_vs_scan("goland", Sst);
}
#[test]
fn divergence_pencil_equals_p_method_real_root_crossing_loring_tst() {
    divergence_pencil_vs_scan("loring", Tst);
}
#[test]
fn divergence_pencil_equals_p_method_real_root_crossing_pazy_mst() {
    divergence_pencil_vs_scan("pazy", Mst);
}

#[test]
fn crossing_speed_is_independent_of_the_speed_grid() {
    // The refined crossing must not depend on where the grid brackets it (located to 1e-7 m/s).
    let wing = WingModel::build(&case("goland", &[]), Sst).expect("wing");
    let coarse = analyse(&wing.model, Method::Pk, &speeds(5.0, 300.0, 5.0)).expect("coarse");
    let fine = analyse(&wing.model, Method::Pk, &speeds(1.0, 300.0, 0.5)).expect("fine");
    let (a, b) = (coarse.flutter().expect("f").speed_m_s, fine.flutter().expect("f").speed_m_s);
    assert!((a - b).abs() < 1e-3, "{a} vs {b}");
}
