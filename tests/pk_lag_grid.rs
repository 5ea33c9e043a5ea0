//! p-k takes its crossings, warnings, margin and tracking-free check from the lag-state
//! branches, which it follows on the stability core's coarse base grid (every k-th requested
//! speed). References: the same lag-state core on every requested speed (`--method ss`, the same
//! characteristic equation at `s = iω`, §F3/§F4), and the margin's definition evaluated directly
//! from the eigenvalues of the state matrix at every requested speed (no tracking, no core).

mod common;
use barchain::aero::StripTheory;
use barchain::flutter::{analyse, state_eigenvalues, Flow, Method, Stability};
use barchain::WingModel;
use common::{case, speeds};

/// The least damping ratio `−Re s/|s|` of the oscillatory state-matrix roots over the requested
/// speeds below the first onset and divergence (the definition of the margin, §F5).
fn margin_by_definition(wing: &WingModel, grid: &[f64], result: &Stability) -> Option<f64> {
    if result.unstable_at_start.is_some() {
        return None;
    }
    let onset = result.crossings.iter().find(|c| c.kind == barchain::flutter::CrossingKind::Onset).map(|c| c.speed_m_s);
    let limit = onset.into_iter().chain(result.divergence_m_s).fold(f64::INFINITY, f64::min);
    let tol = wing.model.oscillatory_threshold_rad_s();
    grid.iter().filter(|u| **u < limit).map(|&u| {
        let roots = state_eigenvalues(&wing.model, Flow::Unsteady, u).unwrap();
        roots.iter().filter(|s| s.im > tol).map(|s| -s.re / s.norm()).fold(f64::INFINITY, f64::min)
    }).fold(None, |m: Option<f64>, z| Some(m.map_or(z, |m| m.min(z))))
}

fn without_lost_warnings(s: &Stability) -> Vec<&String> {
    s.warnings.iter().filter(|w| !w.contains(" lost from ")).collect()
}

#[test]
fn pk_on_the_base_grid_gives_the_crossings_warnings_and_margin_of_the_core_on_every_requested_speed() {
    for name in ["goland", "loring", "pazy"] {
        for theory in [StripTheory::Sst, StripTheory::Tst] {
            let wing = WingModel::build(&case(name, &[]), theory).expect("wing");
            for (from, to, step) in [(1.0, 300.0, 1.0), (1.0, 300.0, 0.2), (150.0, 300.0, 1.0), (3.0, 250.0, 2.5)] {
                let grid = speeds(from, to, step);
                let what = format!("{name} {theory:?} {from}:{to}:{step}");
                let pk = analyse(&wing.model, Method::Pk, &grid).expect("p-k");
                let ss = analyse(&wing.model, Method::LagStateP, &grid).expect("lag-state");
                assert_eq!(pk.crossings.len(), ss.crossings.len(), "{what}: crossings");
                for (p, s) in pk.crossings.iter().zip(&ss.crossings) {
                    assert_eq!((&p.mode, p.kind), (&s.mode, s.kind), "{what}");
                    // Each located to 1e-7 m/s of the true zero.
                    assert!((p.speed_m_s - s.speed_m_s).abs() <= 2e-7, "{what}: {} vs {}", p.speed_m_s, s.speed_m_s);
                }
                assert_eq!(pk.unstable_at_start, ss.unstable_at_start, "{what}: unstable at start");
                assert_eq!(pk.tracking_ambiguous, ss.tracking_ambiguous, "{what}: tracking flag");
                assert_eq!(without_lost_warnings(&pk), without_lost_warnings(&ss), "{what}: warnings");
                let want = margin_by_definition(&wing, &grid, &pk);
                assert_eq!(pk.subcritical_damping_ratio.is_some(), want.is_some(), "{what}: margin");
                if let (Some(got), Some(want)) = (pk.subcritical_damping_ratio, want) {
                    assert!((got - want).abs() <= 1e-12 * want.abs().max(1e-6), "{what}: margin {got} vs {want}");
                    assert_eq!(Some(got), ss.subcritical_damping_ratio, "{what}: margin against the lag-state run");
                }
            }
        }
    }
}
