//! The one stability core (§F5): the crossings, labels and flutter point of an analysis must not
//! depend on the speed step, nor on which command asked. References are independent of the
//! step under test: the same model analysed on a 0.05 m/s grid, and a tracking-free scan of the
//! largest oscillatory real part of the state matrix (§F2/§F4) on a 0.01 m/s grid.

mod common;
use barchain::aero::StripTheory;
use barchain::case::Case;
use barchain::flutter::{analyse, max_oscillatory_real, CrossingKind, Method, Stability};
use barchain::WingModel;
use common::{case, speeds};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A random design around a shipped wing: stiffnesses ×[0.7, 1.3], section mass and inertia
/// ×[0.8, 1.2] together, CG ±3 % chord, and for Pazy a tip mass of 0.01–0.07 kg.
fn random_design(name: &str, rng: &mut ChaCha8Rng) -> Case {
    let mut c = case(name, &[]);
    let f = |rng: &mut ChaCha8Rng, lo: f64, hi: f64| rng.gen_range(lo..hi);
    let (ei, gj, m, x_cg) = (f(rng, 0.7, 1.3), f(rng, 0.7, 1.3), f(rng, 0.8, 1.2), f(rng, -0.03, 0.03));
    for (field, value) in [
        ("structure.EI", c.get("structure.EI").unwrap() * ei),
        ("structure.GJ", c.get("structure.GJ").unwrap() * gj),
        ("structure.mass", c.get("structure.mass").unwrap() * m),
        ("structure.inertia", c.get("structure.inertia").unwrap() * m),
        ("structure.x_cg", c.get("structure.x_cg").unwrap() + x_cg),
    ] {
        c.set(field, value).unwrap();
    }
    if name == "pazy" {
        c.set("structure.point_mass.0.mass", f(rng, 0.01, 0.07)).unwrap();
    }
    c
}

/// `(first onset speed, its mode, number of crossings, unstable at start)`.
fn summary(s: &Stability) -> (Option<f64>, Option<String>, usize, bool) {
    let f = s.flutter();
    (f.map(|c| c.speed_m_s), f.map(|c| c.mode.clone()), s.crossings.len(), f.is_some_and(|c| c.unstable_at_start))
}

/// The first speed (to 0.01 m/s) where an oscillatory root of the state matrix is unstable.
fn tracking_free_onset(wing: &WingModel, method: Method, top: f64) -> Option<f64> {
    let grid = speeds(1.0, top, 0.01);
    let envelope = max_oscillatory_real(&wing.model, method.flow(), &grid).unwrap();
    grid.iter().zip(&envelope).find(|(_, e)| **e >= 0.0).map(|(u, _)| *u)
}

/// Compare coarse-step analyses with the 0.05 m/s one for `count` random designs of each
/// configuration.
fn check_step_independence(name: &str, theory: StripTheory, methods: &[Method], top: f64, count: usize, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for design in 0..count {
        let c = random_design(name, &mut rng);
        let wing = WingModel::build(&c, theory).expect("wing");
        for &method in methods {
            let fine = analyse(&wing.model, method, &speeds(1.0, top, 0.05)).expect("fine analysis");
            let want = summary(&fine);
            let what = format!("{name} {theory:?} {method:?} design {design}");
            if let (Some(u), false) = (want.0, want.3) {
                let free = tracking_free_onset(&wing, method, top).expect("the scan sees the onset too");
                assert!(free >= u - 1e-9 && free <= u + 0.0101, "{what}: tracked onset {u} vs tracking-free {free}");
            }
            for step in [20.0, 10.0, 5.0, 2.0] {
                // The coarse grid ends at `top` too, as the sweep's base grid does.
                let mut coarse = speeds(1.0, top, step);
                coarse.extend((coarse.last() < Some(&top)).then_some(top));
                let got = summary(&analyse(&wing.model, method, &coarse).expect("coarse analysis"));
                println!("{what} step {step}: {got:?} (fine {want:?})");
                assert_eq!((&got.1, got.2, got.3), (&want.1, want.2, want.3), "{what}, step {step} m/s");
                if let (Some(g), Some(w)) = (got.0, want.0) {
                    assert!((g - w).abs() <= 1e-3 * w, "{what}, step {step}: onset {g} vs {w}");
                }
            }
        }
    }
}

#[test]
fn pazy_sst_and_mst_random_designs_give_the_fine_grid_answer_at_steps_up_to_20_m_s() {
    check_step_independence("pazy", StripTheory::Sst, &[Method::Pk, Method::SquP], 150.0, 6, 8);
    check_step_independence("pazy", StripTheory::Mst, &[Method::LagStateP, Method::SquP], 150.0, 4, 9);
}

#[test]
fn goland_and_loring_random_designs_give_the_fine_grid_answer_at_steps_up_to_20_m_s() {
    check_step_independence("goland", StripTheory::Sst, &[Method::Pk, Method::SquP], 300.0, 3, 10);
    check_step_independence("goland", StripTheory::Tst, &[Method::LagStateP], 300.0, 2, 11);
    check_step_independence("loring", StripTheory::Tst, &[Method::Pk, Method::SquP], 250.0, 3, 12);
}

fn pazy_design(overrides: &[&str]) -> WingModel {
    WingModel::build(&case("pazy", overrides), StripTheory::Sst).expect("wing")
}

#[test]
fn a_hump_narrower_than_a_5_m_s_step_is_found_as_on_a_1_m_s_grid() {
    // issue 8: 5 m/s reported 61.55 m/s (2B); 1 m/s finds the 1T hump at 36.78 m/s (offset 39.86).
    let wing = pazy_design(&["structure.GJ=4.6531566238403315", "structure.EI=5.362594473361969", "structure.point_mass.0.mass=0.06594097898006439"]);
    let fine = analyse(&wing.model, Method::SquP, &speeds(1.0, 150.0, 1.0)).unwrap();
    for step in [5.0, 20.0] {
        let coarse = analyse(&wing.model, Method::SquP, &speeds(1.0, 150.0, step)).unwrap();
        for s in [&fine, &coarse] {
            let f = s.flutter().unwrap();
            assert_eq!(f.mode, "1T");
            assert!((f.speed_m_s - 36.78).abs() < 0.01, "step {step}: {}", f.speed_m_s);
            assert!((s.crossings[1].speed_m_s - 39.86).abs() < 0.01);
        }
        let (f, c) = (summary(&fine), summary(&coarse));
        assert_eq!((&f.1, f.2, f.3), (&c.1, c.2, c.3), "step {step}");
        assert!((f.0.unwrap() - c.0.unwrap()).abs() < 1e-6, "step {step}");
    }
}

#[test]
fn a_p_k_hump_between_2_m_s_samples_is_found() {
    // issue 8: the sweep at 2 m/s gave 75.69 m/s (2B); the first onset is a 1T hump at 58.93 m/s.
    let wing = pazy_design(&["structure.GJ=5.27", "structure.point_mass.0.mass=0.05075"]);
    for step in [2.0, 10.0, 20.0] {
        let f = analyse(&wing.model, Method::Pk, &speeds(1.0, 150.0, step)).unwrap().flutter().cloned().unwrap();
        assert_eq!(f.mode, "1T");
        assert!((f.speed_m_s - 58.93).abs() < 0.01, "step {step}: {}", f.speed_m_s);
    }
}

/// The zero of `f` between `lo` and `hi` (opposite signs, negative vs not) by bisection to
/// `1e-10` m/s.
fn bisect(f: impl Fn(f64) -> f64, (mut lo, mut hi): (f64, f64)) -> f64 {
    let below = f(lo) < 0.0;
    assert_ne!(below, f(hi) < 0.0, "bracket [{lo}, {hi}]");
    while hi - lo > 1e-10 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) < 0.0) == below {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn every_crossing_of_a_narrow_hump_is_where_a_fine_bisection_puts_it_to_the_tolerance() {
    // The located crossings against a bisection of the tracking-free envelope (the largest real
    // part of every oscillatory root, no tracking, no slopes) on ±0.5 m/s around each: the
    // Pazy 1T humps of the two tests above (3.1 m/s wide, SQU; lag states), each the only
    // unstable root between its onset and offset, at steps wider than the hump.
    let tolerance = barchain::flutter::core::StabilityParams::default().crossing_tolerance_m_s;
    let designs: [(&[&str], Method); 2] = [
        (&["structure.GJ=4.6531566238403315", "structure.EI=5.362594473361969", "structure.point_mass.0.mass=0.06594097898006439"], Method::SquP),
        (&["structure.GJ=5.27", "structure.point_mass.0.mass=0.05075"], Method::LagStateP),
    ];
    for (overrides, method) in designs {
        let wing = pazy_design(overrides);
        let envelope = |u: f64| max_oscillatory_real(&wing.model, method.flow(), &[u]).unwrap()[0];
        for step in [5.0, 10.0, 20.0] {
            let s = analyse(&wing.model, method, &speeds(1.0, 150.0, step)).unwrap();
            let hump: Vec<_> = s.crossings.iter().take(2).collect();
            assert_eq!(hump.iter().map(|c| (c.mode.as_str(), c.kind)).collect::<Vec<_>>(), [("1T", CrossingKind::Onset), ("1T", CrossingKind::Offset)]);
            for c in hump {
                let want = bisect(envelope, (c.speed_m_s - 0.5, c.speed_m_s + 0.5));
                println!("{method:?} step {step}: {:?} {} vs bisection {want} ({:+.1e})", c.kind, c.speed_m_s, c.speed_m_s - want);
                assert!((c.speed_m_s - want).abs() <= tolerance + 1e-10, "{method:?} step {step}: {:?} at {} vs {want}", c.kind, c.speed_m_s);
            }
        }
    }
}

#[test]
fn the_unstable_mode_label_does_not_depend_on_the_step() {
    // issue 8: 50.26 m/s was "1T" at 1 m/s and "2B" at 5 m/s (SQU).
    let wing = pazy_design(&["structure.GJ=4.13015811920166", "structure.EI=5.644731079339981", "structure.point_mass.0.mass=0.031918520212173465"]);
    for step in [0.05, 1.0, 5.0, 10.0, 20.0] {
        let f = analyse(&wing.model, Method::SquP, &speeds(1.0, 150.0, step)).unwrap().flutter().cloned().unwrap();
        assert_eq!(f.mode, "1T", "step {step}");
        assert!((f.speed_m_s - 50.26).abs() < 0.01, "step {step}: {}", f.speed_m_s);
    }
}

#[test]
fn a_wing_unstable_from_the_first_speed_reports_flutter_there() {
    let wing = WingModel::build(&case("goland", &["wing.sweep_deg=-79.99"]), StripTheory::Sst).unwrap();
    let s = analyse(&wing.model, Method::Pk, &speeds(1.0, 400.0, 1.0)).unwrap();
    let f = s.flutter().expect("flutter reported");
    assert!(f.unstable_at_start && f.speed_m_s == 1.0 && f.mode == "1B");
    assert!(s.subcritical_damping_ratio.is_none());
    // Independent check: at 1 m/s some oscillatory root of the lag-state matrix grows.
    assert!(max_oscillatory_real(&wing.model, Method::Pk.flow(), &[1.0]).unwrap()[0] > 0.0);
}

#[test]
fn p_k_and_lag_state_share_every_crossing_and_label() {
    // §F3/§F4: the two methods have the same zeros of the damping (same rational C).
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    for _ in 0..4 {
        let wing = WingModel::build(&random_design("pazy", &mut rng), StripTheory::Sst).unwrap();
        let grid = speeds(1.0, 150.0, 1.0);
        let (pk, ss) = (analyse(&wing.model, Method::Pk, &grid).unwrap(), analyse(&wing.model, Method::LagStateP, &grid).unwrap());
        // p-k follows the lag-state branches on the core's base grid, `ss` on every requested
        // speed: the same zeros, each located to 1e-7 m/s.
        assert_eq!(pk.crossings.len(), ss.crossings.len());
        for (p, s) in pk.crossings.iter().zip(&ss.crossings) {
            assert_eq!((&p.mode, p.kind, p.unstable_at_start), (&s.mode, s.kind, s.unstable_at_start));
            assert!((p.speed_m_s - s.speed_m_s).abs() <= 2e-7, "{} vs {}", p.speed_m_s, s.speed_m_s);
            assert!((p.frequency_hz - s.frequency_hz).abs() <= 1e-7 * s.frequency_hz, "{} vs {} Hz", p.frequency_hz, s.frequency_hz);
        }
    }
}

#[test]
fn the_margin_does_not_change_with_the_end_of_the_range() {
    let wing = WingModel::build(&case("goland", &[]), StripTheory::Sst).unwrap();
    let short = analyse(&wing.model, Method::Pk, &speeds(1.0, 200.0, 1.0)).unwrap();
    let long = analyse(&wing.model, Method::Pk, &speeds(1.0, 400.0, 1.0)).unwrap();
    let (a, b) = (short.subcritical_damping_ratio.unwrap(), long.subcritical_damping_ratio.unwrap());
    assert_eq!(a, b);
    // Below the 137 m/s onset every branch is damped: the margin is positive and below the
    // last pre-onset damping of the flutter branch.
    assert!(a > 0.0 && a < 0.05, "{a}");
}

/// A sweep spec over Pazy's GJ and tip mass (a grid that crosses hump and mode-switch
/// designs), with `extra` lines, written into `dir`.
fn pazy_spec(dir: &std::path::Path, flow: &str, step: f64, extra: &str) -> barchain::sweep::SweepSpec {
    let case = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("cases/pazy.toml");
    let text = format!(
        "case = {case:?}\naero = \"sst\"\nflow = \"{flow}\"\nspeeds = {{ from = 1.0, to = 150.0, step = {step} }}\nsampling = \"grid\"\n{extra}\n\
         [[axis]]\nparam = \"structure.GJ\"\nvalues = [4.13, 4.65, 5.27, 6.0]\n\n\
         [[axis]]\nparam = \"structure.point_mass.0.mass\"\nvalues = [0.029, 0.05075, 0.066]\n"
    );
    let path = dir.join(format!("pazy_{flow}.toml"));
    std::fs::write(&path, text).unwrap();
    barchain::sweep::SweepSpec::load(&path).unwrap()
}

fn evaluate_all(spec: &barchain::sweep::SweepSpec) -> (Case, barchain::sweep::Designs, Vec<barchain::sweep::DesignResult>) {
    let (case, designs, rows, _) = evaluate_all_timed(spec);
    (case, designs, rows)
}

/// [`evaluate_all`] with the evaluator's per-phase worker-seconds.
fn evaluate_all_timed(spec: &barchain::sweep::SweepSpec) -> (Case, barchain::sweep::Designs, Vec<barchain::sweep::DesignResult>, Vec<(&'static str, f64)>) {
    let base_case = Case::load(spec.case_path()).unwrap();
    let base = spec.validate_fields(|f| base_case.get(f).map_err(|e| e.to_string())).unwrap();
    let designs = barchain::sweep::Designs::new(spec, &base).unwrap();
    let evaluator = barchain::sweep::engine::Evaluator::new(spec, base_case.clone(), &designs).unwrap();
    let all: Vec<usize> = (0..designs.len()).collect();
    let rows = evaluator.evaluate(&all, &barchain::screen::CpuScreener).unwrap();
    let times = evaluator.times.seconds().to_vec();
    drop(evaluator);
    (base_case, designs, rows, times)
}

#[test]
fn a_sweep_row_equals_the_fine_grid_flutter_analysis_of_its_design() {
    let dir = tempfile::tempdir().unwrap();
    for (flow, method) in [("unsteady", Method::Pk), ("squ", Method::SquP)] {
        let spec = pazy_spec(dir.path(), flow, 5.0, "check_modes = 0");
        let (base, designs, rows) = evaluate_all(&spec);
        let mut humps = 0;
        for row in &rows {
            let c = barchain::sweep::engine::design_case(&base, &designs, row.design).unwrap();
            let wing = WingModel::build(&c, StripTheory::Sst).unwrap();
            let fine = analyse(&wing.model, method, &speeds(1.0, 150.0, 0.05)).unwrap();
            let f = fine.flutter().unwrap();
            let what = format!("{flow} design {}", row.design);
            assert_eq!(row.flutter_mode.as_deref(), Some(f.mode.as_str()), "{what}");
            assert_eq!(row.crossings, fine.crossings.len(), "{what}");
            assert!((row.flutter_speed_m_s.unwrap() - f.speed_m_s).abs() <= 1e-3 * f.speed_m_s, "{what}");
            humps += usize::from(fine.crossings.len() > 1);
        }
        assert!(humps >= 3, "the grid crosses hump designs ({flow}: {humps})");
    }
}

#[test]
fn a_sweep_checks_modal_convergence_and_finds_pazy_sst_unconverged() {
    // §V: Pazy SST with 3 modes flutters at 84.5 m/s (2B), with 6 at 68.8 m/s (1T).
    let dir = tempfile::tempdir().unwrap();
    let spec = pazy_spec(dir.path(), "unsteady", 5.0, "check_modes = 12");
    let (_, _, rows, times) = evaluate_all_timed(&spec);
    // The re-runs are timed in their own phase, so the manifest's split accounts for them.
    let check_time = times.iter().find(|(phase, _)| *phase == "modes_check").map(|p| p.1);
    assert!(check_time.is_some_and(|t| t > 0.0), "modes_check time {check_time:?}");
    let checked = rows.iter().filter(|r| r.flags.contains(&barchain::sweep::Flag::ModesChecked)).count();
    let unconverged = rows.iter().filter(|r| r.flags.contains(&barchain::sweep::Flag::ModesUnconverged)).count();
    assert_eq!(checked, 12);
    assert!(unconverged > 0, "some Pazy SST design moves with twice the modes");
    assert_eq!(spec.check_modes(10_000), 12);
    let default = pazy_spec(dir.path(), "squ", 5.0, "");
    assert_eq!((default.check_modes(12), default.check_modes(10_000)), (5, 100));
}
