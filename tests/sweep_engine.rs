//! The sweep engine end to end: refined results equal the single-analysis solvers, the paper's
//! Figure-8 trends, interrupt/resume and shard/merge through the real CLI.

mod common;
use barchain::aero::StripTheory;
use barchain::flutter::{analyse, Method};
use barchain::sweep::engine::{design_case, Evaluator};
use barchain::screen::{screen_cpu, CpuScreener};
use barchain::sweep::{Designs, SweepSpec};
use barchain::WingModel;
use std::path::{Path, PathBuf};
use std::process::Command;

fn spec_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("cases/sweeps").join(name)
}

/// Load a shipped spec with its case, designs and evaluator inputs.
fn load(name: &str) -> (SweepSpec, barchain::case::Case, Designs) {
    let spec = SweepSpec::load(&spec_path(name)).expect("spec");
    let case = barchain::case::Case::load(spec.case_path()).expect("case");
    let base = spec.validate_fields(|f| case.get(f).map_err(|e| e.to_string())).expect("fields");
    let designs = Designs::new(&spec, &base).expect("designs");
    (spec, case, designs)
}

#[test]
fn refined_flutter_speeds_equal_the_single_analysis_lag_state_solver() {
    // Every refined crossing is located on the f64 tracking-free envelope to 1e-7 m/s; the
    // tracked lag-state p method (§F4, ≡ p-k to 1e-10) must give the same first onset to 1e-6.
    let (spec, case, designs) = load("loring_density_modulus.toml");
    let speeds = spec.speeds().speeds_m_s();
    let evaluator = Evaluator::new(&spec, case.clone(), &designs).expect("evaluator");
    let sample: Vec<usize> = (0..designs.len()).step_by(10).collect();
    let rows = evaluator.evaluate(&sample, &CpuScreener).expect("rows");
    for (row, &i) in rows.iter().zip(&sample) {
        let design = design_case(&case, &designs, i).expect("design case");
        let wing = WingModel::build(&design, StripTheory::Tst).expect("wing");
        let tracked = analyse(&wing.model, Method::LagStateP, &speeds).expect("analysis");
        let want = tracked.flutter().map(|f| f.speed_m_s);
        let got = row.flutter_speed_m_s;
        match (got, want) {
            (Some(g), Some(w)) => assert!((g - w).abs() / w < 1e-6, "design {i}: sweep {g} vs flutter {w}"),
            (None, None) => {}
            _ => panic!("design {i}: sweep {got:?} vs flutter {want:?}"),
        }
    }
}

#[test]
fn figure_8_flutter_speed_rises_with_modulus_falls_with_density_and_matches_v5_at_unity() {
    let (spec, case, designs) = load("loring_density_modulus.toml");
    let evaluator = Evaluator::new(&spec, case, &designs).expect("evaluator");
    let all: Vec<usize> = (0..designs.len()).collect();
    let rows = evaluator.evaluate(&all, &CpuScreener).expect("rows");
    let speed = |density: usize, modulus: usize| rows[density * 11 + modulus].flutter_speed_m_s.expect("flutter");
    for k in 0..11 {
        for j in 1..11 {
            assert!(speed(k, j) > speed(k, j - 1), "rises with modulus at density index {k}");
            assert!(speed(j, k) < speed(j - 1, k), "falls with density at modulus index {k}");
        }
    }
    // Factor 1 × 1 is Loring TST, row V5 (barchain p-k 92.89 m/s, flutter_paper.rs).
    assert!((speed(5, 5) - 92.89).abs() / 92.89 < 0.005, "V5 at unity: {}", speed(5, 5));
}

fn barchain(args: &[&str], envs: &[(&str, &str)]) -> std::process::Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_barchain"));
    cmd.args(args);
    for (k, v) in envs {
        cmd.env(k, v);
    }
    cmd.output().expect("run barchain")
}

fn rows_of(path: &Path) -> String {
    std::fs::read_to_string(path).expect("dataset")
}

#[test]
fn interrupted_sweep_resumes_to_the_same_bytes_as_an_uninterrupted_run() {
    let dir = tempfile::tempdir().expect("tmp");
    let spec = spec_path("pazy_grid.toml");
    let (full, cut) = (dir.path().join("full.csv"), dir.path().join("cut.csv"));
    let s = spec.to_str().expect("utf8");
    let ok = barchain(&["sweep", s, "--backend", "cpu", "--quiet", "--chunk", "16", "--out", full.to_str().unwrap()], &[]);
    assert!(ok.status.success(), "{}", String::from_utf8_lossy(&ok.stderr));
    let killed = barchain(&["sweep", s, "--backend", "cpu", "--quiet", "--chunk", "16", "--out", cut.to_str().unwrap()], &[("BARCHAIN_ABORT_AFTER_CHUNKS", "3")]);
    assert!(!killed.status.success(), "the abort hook stops the run");
    assert!(!cut.exists(), "no final file before completion");
    let resumed = barchain(&["sweep", s, "--backend", "cpu", "--quiet", "--chunk", "16", "--resume", "--out", cut.to_str().unwrap()], &[]);
    assert!(resumed.status.success(), "{}", String::from_utf8_lossy(&resumed.stderr));
    assert_eq!(rows_of(&full), rows_of(&cut));
}

#[test]
fn three_shards_merged_equal_the_unsharded_run() {
    let dir = tempfile::tempdir().expect("tmp");
    let spec = spec_path("pazy_grid.toml");
    let s = spec.to_str().expect("utf8");
    let full = dir.path().join("full.csv");
    assert!(barchain(&["sweep", s, "--backend", "cpu", "--quiet", "--out", full.to_str().unwrap()], &[]).status.success());
    let mut parts = Vec::new();
    for i in 0..3 {
        let part = dir.path().join(format!("part{i}.csv"));
        let shard = format!("{i}/3");
        let out = barchain(&["sweep", s, "--backend", "cpu", "--quiet", "--shard", &shard, "--out", part.to_str().unwrap()], &[]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        parts.push(part.to_str().unwrap().to_owned());
    }
    let merged = dir.path().join("merged.csv");
    let mut args = vec!["merge"];
    args.extend(parts.iter().map(String::as_str));
    args.extend(["--out", merged.to_str().unwrap()]);
    let out = barchain(&args, &[]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(rows_of(&full), rows_of(&merged));
}

#[test]
fn a_spec_axis_that_is_not_a_case_field_is_refused_with_exit_2() {
    let dir = tempfile::tempdir().expect("tmp");
    let spec = dir.path().join("bad.toml");
    let case = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("cases/goland.toml");
    std::fs::write(&spec, format!(
        "case = {:?}\naero = \"sst\"\nflow = \"squ\"\nspeeds = {{ from = 1.0, to = 10.0, step = 1.0 }}\nsampling = \"grid\"\n[[axis]]\nparam = \"structure.EIx\"\nvalues = [1.0]\n",
        case.to_str().unwrap()
    )).expect("write");
    let out = barchain(&["sweep", spec.to_str().unwrap(), "--quiet", "--out", dir.path().join("o.csv").to_str().unwrap()], &[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("structure.EIx"));
}

#[test]
fn row_margin_equals_the_full_screen_below_onset_and_divergence() {
    // The CPU screen stops at its first suspicious point and carries on only below the core's
    // limit (sweep::screened): the row's margin must be exactly the least damping ratio of the
    // complete screen below the first onset and divergence, and a screen-only row's over every
    // speed below divergence.
    for name in ["goland_doe.toml", "loring_density_modulus.toml"] {
        let (spec, case, designs) = load(name);
        let speeds = spec.speeds().speeds_m_s();
        let evaluator = Evaluator::new(&spec, case, &designs).expect("evaluator");
        let sample: Vec<usize> = (0..designs.len()).step_by(designs.len() / 12).collect();
        let rows = evaluator.evaluate(&sample, &CpuScreener).expect("rows");
        for (row, &i) in rows.iter().zip(&sample) {
            let model = evaluator.model(i).expect("model");
            let points = screen_cpu(&model, Method::LagStateP.flow(), &speeds);
            let limit = row.flutter_speed_m_s.into_iter().chain(row.divergence_speed_m_s).fold(f64::INFINITY, f64::min);
            let want = speeds
                .iter()
                .zip(&points)
                .filter(|(&u, p)| u < limit && p.min_damping_ratio.is_finite())
                .map(|(_, p)| p.min_damping_ratio)
                .fold(None, |acc: Option<f64>, z| Some(acc.map_or(z, |a| a.min(z))));
            assert_eq!(row.subcritical_damping_ratio, want, "{name} design {i}");
        }
    }
}
