//! End to end on the GPU screen (lavapipe in CI): about 1000 random designs around the three
//! wings, screened in f32 on the GPU and in f64 on the CPU, then refined in f64. Both paths
//! must give the same flags and the same flutter speeds (0.1 %), and every refined flutter
//! speed must equal the tracked single-analysis solver on that design (1e-6).
//!
//! Without an adapter the test prints a notice and passes, unless `BARCHAIN_REQUIRE_GPU=1`.

#![cfg(feature = "gpu")]

mod common;
use barchain::aero::StripTheory;
use barchain::flutter::{analyse, Method};
use barchain::gpu::GpuScreen;
use barchain::screen::CpuScreener;
use barchain::sweep::engine::{design_case, Evaluator};
use barchain::sweep::{Designs, Flag, SweepSpec};
use barchain::WingModel;
use std::path::PathBuf;

/// An LHS spec of `samples` designs around a shipped wing: ±20 % stiffness, ±10 % mass.
fn spec(dir: &std::path::Path, wing: &str, aero: &str, top: f64, samples: usize, seed: u64) -> SweepSpec {
    let case = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("cases").join(format!("{wing}.toml"));
    let text = format!(
        "case = {case:?}\naero = \"{aero}\"\nflow = \"unsteady\"\nspeeds = {{ from = 1.0, to = {top}, step = 1.0 }}\n\
         sampling = \"lhs\"\nsamples = {samples}\nseed = {seed}\n\
         [[axis]]\nparam = \"structure.EI\"\nscale = true\nfrom = 0.8\nto = 1.2\n\
         [[axis]]\nparam = \"structure.GJ\"\nscale = true\nfrom = 0.8\nto = 1.2\n\
         [[axis]]\nparam = [\"structure.mass\", \"structure.inertia\"]\nscale = true\nfrom = 0.9\nto = 1.1\n"
    );
    let path = dir.join(format!("{wing}.toml"));
    std::fs::write(&path, text).expect("write spec");
    SweepSpec::load(&path).expect("spec")
}

fn gpu() -> Option<GpuScreen> {
    match GpuScreen::new(true).expect("an adapter exists but cannot be used") {
        Some(g) => Some(g),
        None if std::env::var("BARCHAIN_REQUIRE_GPU").as_deref() == Ok("1") => {
            panic!("BARCHAIN_REQUIRE_GPU=1 but no GPU adapter (not even a software one) was found")
        }
        None => {
            eprintln!("notice: no GPU adapter found (install mesa-vulkan-drivers for llvmpipe); GPU sweep test skipped");
            None
        }
    }
}

#[test]
fn gpu_and_cpu_screens_agree_after_refinement_and_match_the_tracked_solver() {
    let Some(gpu) = gpu() else { return };
    let dir = tempfile::tempdir().expect("tmp");
    let wings = [("goland", "sst", StripTheory::Sst, 300.0), ("loring", "tst", StripTheory::Tst, 250.0), ("pazy", "mst", StripTheory::Mst, 150.0)];
    let mut checked = 0;
    let mut labels_agree = 0;
    for (k, (wing, aero, theory, top)) in wings.into_iter().enumerate() {
        let spec = spec(dir.path(), wing, aero, top, 340, 7 + k as u64);
        let case = barchain::case::Case::load(spec.case_path()).expect("case");
        let base = spec.validate_fields(|f| case.get(f).map_err(|e| e.to_string())).expect("fields");
        let designs = Designs::new(&spec, &base).expect("designs");
        let evaluator = Evaluator::new(&spec, case.clone(), &designs).expect("evaluator");
        let all: Vec<usize> = (0..designs.len()).collect();
        let on_gpu = evaluator.evaluate(&all, &gpu).expect("gpu rows");
        let on_cpu = evaluator.evaluate(&all, &CpuScreener).expect("cpu rows");
        let speeds = spec.speeds().speeds_m_s();
        for ((g, c), &i) in on_gpu.iter().zip(&on_cpu).zip(&all) {
            let flags = |r: &barchain::sweep::DesignResult| r.flags.iter().filter(|f| **f != Flag::GpuUnconverged).copied().collect::<Vec<_>>();
            assert_eq!(flags(g), flags(c), "{wing} design {i}: flags differ");
            match (g.flutter_speed_m_s, c.flutter_speed_m_s) {
                (Some(a), Some(b)) => assert!((a - b).abs() / b < 1e-3, "{wing} design {i}: gpu {a} vs cpu {b}"),
                (None, None) => {}
                other => panic!("{wing} design {i}: flutter gpu/cpu {other:?}"),
            }
            let design = design_case(&case, &designs, i).expect("design case");
            let wing_model = WingModel::build(&design, theory).expect("wing");
            let tracked = analyse(&wing_model.model, Method::LagStateP, &speeds).expect("analysis");
            if let (Some(got), Some(want)) = (g.flutter_speed_m_s, tracked.flutter()) {
                assert!((got - want.speed_m_s).abs() / want.speed_m_s < 1e-6, "{wing} design {i}: sweep {got} vs flutter {}", want.speed_m_s);
                if g.flutter_mode.as_deref() == Some(want.mode.as_str()) {
                    labels_agree += 1;
                }
                checked += 1;
            } else {
                assert_eq!(g.flutter_speed_m_s.is_some(), tracked.flutter().is_some(), "{wing} design {i}: flutter found by one only");
            }
        }
    }
    println!("{checked} refined flutter speeds equal the tracked lag-state solver; {labels_agree} with the same mode label");
    assert!(checked >= 1000);
    // The sweep names the unstable mode by tracking from rest on ≤ 40 of its speeds, the single
    // analysis on every 1 m/s: the labels must agree.
    assert_eq!(labels_agree, checked, "mode labels differ from the tracked solver");
}
