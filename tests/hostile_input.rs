//! The hostile-input reproductions of issue 9, through the binary: each is refused as bad input
//! (exit 2) naming the field, the value and what is allowed, at once — never an abort, a hang
//! or a NaN printed at exit 0.

use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn barchain(args: &[&str]) -> (Output, Duration) {
    let started = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_barchain"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run barchain");
    (out, started.elapsed())
}

/// Exit 2, every needle in stderr, nothing on stdout, no panic.
fn refused(args: &[&str], needles: &[&str]) {
    let (out, _) = barchain(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(out.stdout.is_empty(), "{args:?} printed {}", String::from_utf8_lossy(&out.stdout));
    assert!(!stderr.contains("panicked"), "{stderr}");
    for needle in needles {
        assert!(stderr.contains(needle), "{args:?}: `{needle}` not in {stderr}");
    }
}

#[test]
fn a_default_speed_grid_of_terabytes_is_refused_naming_the_divergence_and_the_limit() {
    for set in ["wing.chord=1e-9", "density=1e-30"] {
        refused(&["flutter", "cases/goland.toml", "--set", set, "--json"], &["default speed grid", "divergence", "100000", "--speeds"]);
    }
}

#[test]
fn ill_conditioned_structures_are_refused_with_the_field_and_the_ratio() {
    refused(&["flutter", "cases/goland.toml", "--set", "structure.GJ=1e-300"], &["structure.GJ", "1e-300", "ill-conditioned", "1e8"]);
    refused(&["modes", "cases/goland.toml", "--set", "structure.GJ=1e-300", "--json"], &["structure.GJ", "ill-conditioned"]);
    refused(&["static", "cases/goland.toml", "--alpha", "1", "--set", "structure.GJ=1e-50"], &["structure.GJ", "1e-50", "ill-conditioned"]);
    refused(&["check", "cases/goland.toml", "--set", "wing.semi_span=1e-9"], &["ill-conditioned", "structure.EI"]);
    refused(&["check", "cases/goland.toml", "--set", "structure.EI=1e-300"], &["structure.EI", "ill-conditioned"]);
    refused(&["check", "cases/pazy.toml", "--set", "structure.point_mass.0.mass=1e12"], &["structure.point_mass.0.mass", "1e6"]);
}

#[test]
fn shipped_cases_are_well_conditioned() {
    for case in ["goland", "loring", "pazy"] {
        let path = format!("cases/{case}.toml");
        let (out, _) = barchain(&["check", &path]);
        assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    }
}

#[test]
fn mode_counts_past_what_solves_well_are_refused_with_the_allowed_range() {
    refused(&["modes", "cases/goland.toml", "--modes", "200"], &["analysis.modes", "200", "[1, 40]"]);
    let dir = tempfile::tempdir().expect("tempdir");
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("cases/goland.toml")).expect("goland");
    let case = dir.path().join("many.toml");
    std::fs::write(&case, text.replace("modes = 3", "modes = 400")).expect("write");
    refused(&["check", case.to_str().expect("utf8")], &["analysis.modes", "400", "[1, 40]"]);
    let (out, _) = barchain(&["modes", "cases/goland.toml", "--modes", "40", "--json"]);
    assert_eq!(out.status.code(), Some(0), "the largest allowed count solves");
}

#[test]
fn stability_work_is_bounded_by_speeds_times_modes() {
    refused(&["flutter", "cases/goland.toml", "--modes", "20"], &["504 speeds with 20 modes", "at most 300 speeds"]);
    refused(&["flutter", "cases/goland.toml", "--speeds", "1:300:0.001"], &["--speeds", "at most 100000 speeds"]);
    refused(&["modes", "cases/goland.toml", "--dense", "--segments", "5000"], &["--dense", "at most 1000"]);
    refused(&["flutter", "cases/goland.toml", "--alpha", "1", "--quasi-linear", "--speeds", "1:400:0.01"], &["--quasi-linear", "at most 8000"]);
    let (out, _) = barchain(&["flutter", "cases/goland.toml", "--modes", "20", "--speeds", "100:170:1", "--json"]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn bad_output_files_are_refused_before_the_analysis() {
    refused(&["flutter", "cases/goland.toml", "--plot", "x.pdf"], &["--plot x.pdf", ".svg or .png"]);
    refused(&["flutter", "cases/goland.toml", "--locus", "cases/goland.toml"], &["is the case file"]);
    refused(&["static", "cases/goland.toml", "--alpha", "1", "--csv", "no/such/folder/x.csv"], &["does not exist"]);
    refused(&["static", "cases/goland.toml", "--alpha", "1", "--plot", "cases"], &["--plot cases", "unknown format"]);
}

/// Frequencies of `modes --json` with `extra` arguments.
fn frequencies(extra: &[&str]) -> Vec<f64> {
    let mut args = vec!["modes", "cases/goland.toml", "--json"];
    args.extend_from_slice(extra);
    let (out, _) = barchain(&args);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    report["modes"].as_array().expect("modes").iter().map(|m| m["frequency_hz"].as_f64().expect("number")).collect()
}

#[test]
fn structures_just_inside_the_conditioning_bound_solve_alike_with_the_banded_and_dense_solvers() {
    // Goland's bending EI/(m l⁴) is 198 s⁻²; these GJ put the torsion value 5·10⁷ times above
    // and below it, inside the 10⁸ bound.
    for gj in ["structure.GJ=2.7e12", "structure.GJ=1.1e-3"] {
        let banded = frequencies(&["--set", gj]);
        let dense = frequencies(&["--set", gj, "--dense"]);
        for (b, d) in banded.iter().zip(&dense) {
            assert!((b - d).abs() <= 1e-6 * d.abs(), "{gj}: banded {banded:?} vs dense {dense:?}");
        }
    }
}
