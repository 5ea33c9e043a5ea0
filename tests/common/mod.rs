//! Shared helpers of the flutter tests: load a shipped case with overrides, build it, analyse.
#![allow(dead_code)]

use barchain::aero::StripTheory;
use barchain::case::{Case, SpeedRange};
use barchain::flutter::{analyse, Method, Stability};
use barchain::WingModel;
use std::path::PathBuf;

/// A shipped case with `--set`-style overrides.
pub fn case(name: &str, overrides: &[&str]) -> Case {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("cases").join(format!("{name}.toml"));
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    Case::load_with_overrides(&path, &overrides).expect("shipped case loads")
}

/// `from, from + step, …, to` (the case's and the command line's [`SpeedRange`]).
pub fn speeds(from: f64, to: f64, step: f64) -> Vec<f64> {
    SpeedRange { from, to, step }.speeds_m_s()
}

/// Build and analyse a shipped case over 1..top m/s in 1 m/s steps.
pub fn run(name: &str, overrides: &[&str], theory: StripTheory, method: Method, top: f64) -> Stability {
    let wing = WingModel::build(&case(name, overrides), theory).expect("wing builds");
    analyse(&wing.model, method, &speeds(1.0, top, 1.0)).expect("analysis runs")
}

/// Relative difference `(got − want) / want`.
pub fn rel(got: f64, want: f64) -> f64 {
    (got - want) / want
}

/// Assert `got` within `tol` (relative) of `want`, with a readable message.
pub fn assert_close(what: &str, got: f64, want: f64, tol: f64) {
    let r = rel(got, want);
    println!("{what}: {got:.4} vs {want:.4} ({:+.2} %)", 100.0 * r);
    assert!(r.abs() <= tol, "{what}: got {got}, expected {want} ± {:.1} % (off by {:+.2} %)", 100.0 * tol, 100.0 * r);
}
