//! Natural modes of the bar chain (issue 2 item 7; theory.md §S, §D, §V).
//!
//! Every check compares against a source independent of the code under test: the analytic
//! uniform-beam formulas of §S5 (themselves checked against textbook roots below), the paper's
//! bar-chain frequencies of §V, the dense well-conditioned solver against the banded one, the
//! mass form `RᵀMR`, or a convergence ratio.

use barchain::case::Case;
use barchain::structure::{analytic, BarChain, ModeSolver, Modes};
use std::f64::consts::{PI, TAU};
use std::path::{Path, PathBuf};

fn case_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("cases").join(name)
}

fn load(name: &str) -> Case {
    Case::load(&case_path(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The shipped case with its CG moved onto the elastic axis ("uncoupled", §V).
fn uncoupled(name: &str) -> Case {
    let mut case = load(name);
    let x_ea = case.get("structure.x_ea").unwrap();
    case.set("structure.x_cg", x_ea).unwrap();
    case.validate().unwrap();
    case
}

fn modes(case: &Case, n: usize, count: usize, solver: ModeSolver) -> Modes {
    let chain = BarChain::from_case(case, n);
    Modes::compute(&chain, count, solver).unwrap_or_else(|e| panic!("{} n = {n}: {e}", case.name))
}

fn hz(omega: f64) -> f64 {
    omega / TAU
}

/// Which uncoupled family a mode belongs to.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Family {
    Bending,
    Torsion,
}

/// One uncoupled analytic reference: the `k`-th mode of a family and its §S5 frequency [Hz].
#[derive(Clone, Copy, Debug)]
struct Reference {
    wing: &'static str,
    family: Family,
    k: usize,
    analytic_hz: f64,
}

impl Reference {
    fn name(&self) -> String {
        let tag = match self.family {
            Family::Bending => "B",
            Family::Torsion => "T",
        };
        format!("{} {}{}", self.wing, self.k, tag)
    }
}

/// §S5 references for an uncoupled wing: `(family, k)` pairs that are among its lowest modes.
/// With `x_cg = x_ea` the inertia about the EA is `μ` itself, and a point mass (whose `x`
/// defaults to the local `x_cg`) sits on the EA, so its torsional inertia about the EA is its
/// own `μ_P`.
fn references(file: &str, wing: &'static str, wanted: &[(Family, usize)]) -> Vec<Reference> {
    let case = uncoupled(file);
    let s = case.section_at(0.0);
    let l = case.wing.semi_span;
    let (tip_mass, tip_inertia) = case
        .structure
        .point_mass
        .iter()
        .fold((0.0, 0.0), |(m, i), p| (m + p.mass, i + p.inertia));
    wanted
        .iter()
        .map(|&(family, k)| {
            let omega = match family {
                Family::Bending => analytic::bending_frequency(k, l, s.bending_stiffness, s.mass, tip_mass),
                Family::Torsion => analytic::torsion_frequency(k, l, s.torsional_stiffness, s.inertia, tip_inertia),
            };
            Reference { wing, family, k, analytic_hz: hz(omega) }
        })
        .collect()
}

/// Goland: 1B 7.85, 1T 14.9, 2T 44.7 Hz are its lowest three (§V); 2B (≈ 49 Hz) is not.
/// Loring: 1B, 2B, 1T. Pazy: 1B, 2B, 1T (§V).
fn all_references() -> Vec<(&'static str, Vec<Reference>)> {
    use Family::*;
    vec![
        ("goland.toml", references("goland.toml", "Goland", &[(Bending, 1), (Torsion, 1), (Torsion, 2)])),
        ("loring.toml", references("loring.toml", "Loring", &[(Bending, 1), (Bending, 2), (Torsion, 1)])),
        ("pazy.toml", references("pazy.toml", "Pazy", &[(Bending, 1), (Bending, 2), (Torsion, 1)])),
    ]
}

/// The bar-chain frequency [Hz] of the `k`-th mode of a family among the lowest modes of an
/// uncoupled wing, picked by its strain-energy split (pure in the uncoupled case).
fn bar_chain_hz(case: &Case, n: usize, r: &Reference) -> f64 {
    let m = modes(case, n, 4, ModeSolver::Banded);
    let pick: Vec<_> = m
        .info
        .iter()
        .filter(|i| (i.bending_fraction > 0.5) == (r.family == Family::Bending))
        .collect();
    let info = pick.get(r.k - 1).unwrap_or_else(|| panic!("{}: not among the lowest 4 modes at n = {n}", r.name()));
    // Uncoupled modes are pure bending or pure torsion; a mixed one would mean the CG shift
    // did not take or the mode pick is wrong.
    let purity = if r.family == Family::Bending { info.bending_fraction } else { 1.0 - info.bending_fraction };
    assert!(purity > 1.0 - 1e-9, "{}: uncoupled mode is mixed, bending fraction {}", r.name(), info.bending_fraction);
    info.frequency_hz
}

// ---------------------------------------------------------------------------------------------
// The analytic references themselves (§S5), against textbook roots.

#[test]
fn analytic_bending_roots_without_tip_mass_are_the_textbook_cantilever_roots() {
    // γ_1 = 1.875104069, γ_2 = 4.694091133 (roots of 1 + cos γ cosh γ = 0). With l = EI = m = 1
    // the frequency is γ²; bisection reaches f64 resolution, so 1e-9 relative is generous.
    for (k, gamma) in [(1, 1.875_104_069_f64), (2, 4.694_091_133), (3, 7.854_757_438)] {
        let omega = analytic::bending_frequency(k, 1.0, 1.0, 1.0, 0.0);
        assert!((omega / gamma.powi(2) - 1.0).abs() < 1e-9, "k = {k}: ω = {omega}, expected {}", gamma * gamma);
    }
}

#[test]
fn analytic_bending_root_with_tip_mass_equal_to_beam_mass_is_the_tabulated_one() {
    // Cantilever with a tip mass equal to the beam's mass: γ_1 = 1.24792 (Blevins, Formulas for
    // Natural Frequency and Mode Shape, Table 8-8). 5 published digits → 1e-5 absolute on γ.
    let omega = analytic::bending_frequency(1, 1.0, 1.0, 1.0, 1.0);
    let gamma = omega.sqrt();
    assert!((gamma - 1.24792).abs() < 1e-5, "γ_1 = {gamma}");
}

#[test]
fn analytic_higher_bending_roots_with_tip_mass_are_the_tabulated_ones() {
    // Same table, same mass ratio 1: γ_2 = 4.03114, γ_3 = 7.13413 (also re-derived with an
    // independent bisection of 1 + cos γ cosh γ + γ (cos γ sinh γ − sin γ cosh γ) = 0).
    // Regression: the k ≥ 2 bracket once started below γ_1 and returned the first root.
    for (k, expected) in [(2, 4.03114), (3, 7.13413)] {
        let gamma = analytic::bending_frequency(k, 1.0, 1.0, 1.0, 1.0).sqrt();
        assert!((gamma - expected).abs() < 1e-5, "k = {k}: γ = {gamma}, expected {expected}");
    }
}

#[test]
fn analytic_torsion_roots_match_quarter_waves_and_the_root_of_x_tan_x_equal_one() {
    // No tip body: λ_k = (2k−1)π/2 exactly. Tip inertia = shaft inertia: λ tan λ = 1, whose
    // first root is 0.8603335890 (a standard transcendental root). Bisection: 1e-9 relative.
    for k in 1..=3 {
        let omega = analytic::torsion_frequency(k, 1.0, 1.0, 1.0, 0.0);
        let expected = (2 * k - 1) as f64 * PI / 2.0;
        assert!((omega / expected - 1.0).abs() < 1e-12, "k = {k}: {omega} vs {expected}");
    }
    let omega = analytic::torsion_frequency(1, 1.0, 1.0, 1.0, 1.0);
    assert!((omega / 0.860_333_589_0 - 1.0).abs() < 1e-9, "λ_1 = {omega}");
}

// ---------------------------------------------------------------------------------------------
// Uncoupled wings against §S5.

#[test]
fn uncoupled_frequencies_of_all_three_wings_are_within_0_6_percent_of_analytic_at_200_segments() {
    // Issue 2 item 7: 0.6 % at n = 200. §S5 expects the chain to be about −0.5 % in 1B.
    for (file, refs) in all_references() {
        let case = uncoupled(file);
        for r in &refs {
            let f = bar_chain_hz(&case, 200, r);
            let err = f / r.analytic_hz - 1.0;
            println!("{:<10} n = 200: bar chain {f:9.4} Hz, analytic {:9.4} Hz, error {:+.3} %", r.name(), r.analytic_hz, 100.0 * err);
            assert!(err.abs() < 0.006, "{}: {f} Hz vs analytic {} Hz ({:+.3} %)", r.name(), r.analytic_hz, 100.0 * err);
        }
    }
}

#[test]
fn uncoupled_bar_chain_is_softer_than_the_continuum() {
    // §S5: inboard-joint springs make the chain slightly soft, so every frequency lies below
    // the analytic one (at n = 200 by at least 1e-5 relative, far above solver noise ~1e-12).
    for (file, refs) in all_references() {
        let case = uncoupled(file);
        for r in &refs {
            let f = bar_chain_hz(&case, 200, r);
            assert!(f < r.analytic_hz * (1.0 - 1e-5), "{}: {f} Hz not below analytic {} Hz", r.name(), r.analytic_hz);
        }
    }
}

#[test]
fn uncoupled_errors_halve_when_the_segments_double() {
    // O(1/n) convergence (§S5): e(n)/e(2n) → 2. At n = 100…400 the O(1/n²) remainder moves the
    // ratio by a few per cent at most, hence the 1.8–2.2 band of the brief.
    for (file, refs) in all_references() {
        let case = uncoupled(file);
        for r in &refs {
            let e: Vec<f64> = [100, 200, 400].iter().map(|&n| 1.0 - bar_chain_hz(&case, n, r) / r.analytic_hz).collect();
            let ratios = [e[0] / e[1], e[1] / e[2]];
            println!(
                "{:<10} e(100) = {:.3e}, e(200) = {:.3e}, e(400) = {:.3e}; e(100)/e(200) = {:.4}, e(200)/e(400) = {:.4}",
                r.name(), e[0], e[1], e[2], ratios[0], ratios[1]
            );
            for q in ratios {
                assert!((1.8..=2.2).contains(&q), "{}: error ratio {q} (errors {e:?})", r.name());
            }
        }
    }
}

#[test]
fn uncoupled_modes_are_labelled_in_the_analytic_frequency_order() {
    // Labels come from the strain-energy split; the analytic frequencies fix the expected order
    // (Goland 1B 7.9 < 1T 14.9 < 2T 44.7 < 2B 49; Loring 1B < 2B < 1T; Pazy 1B < 2B < 1T).
    for (file, refs) in all_references() {
        let mut sorted = refs.clone();
        sorted.sort_by(|a, b| a.analytic_hz.total_cmp(&b.analytic_hz));
        let expected: Vec<String> = sorted.iter().map(|r| r.name().split(' ').nth(1).unwrap().to_owned()).collect();
        let m = modes(&uncoupled(file), 200, 3, ModeSolver::Banded);
        let labels: Vec<String> = m.info.iter().map(|i| i.label.clone()).collect();
        assert_eq!(labels, expected, "{file}");
    }
}

// ---------------------------------------------------------------------------------------------
// Coupled wings against the paper (§V).

fn assert_paper_frequencies(file: &str, paper_hz: [f64; 3]) {
    let m = modes(&load(file), 200, 3, ModeSolver::Banded);
    for (info, paper) in m.info.iter().zip(paper_hz) {
        let err = info.frequency_hz / paper - 1.0;
        println!("{file} mode {} ({}): {:.4} Hz, paper {paper} Hz, {:+.3} %", info.index, info.label, info.frequency_hz, 100.0 * err);
        // 1 %: the issue's tolerance; the paper gives 3 significant figures (up to 0.4 % rounding
        // for 1.21 Hz) from its own n ≈ 200 chain.
        assert!(err.abs() < 0.01, "{file} mode {}: {} Hz vs paper {paper} Hz", info.index, info.frequency_hz);
    }
}

#[test]
fn coupled_goland_frequencies_match_the_paper_within_1_percent() {
    assert_paper_frequencies("goland.toml", [7.65, 15.2, 38.7]);
}

#[test]
fn coupled_loring_frequencies_match_the_paper_within_1_percent() {
    assert_paper_frequencies("loring.toml", [1.21, 7.53, 17.9]);
}

#[test]
fn typical_section_estimate_is_within_3_percent_of_the_coupled_goland_pair() {
    // §S5 typical section from the analytic uncoupled 1B and 1T (torsion with μ about the CG)
    // and μ_θ/μ. It assumes bending and torsion share one mode shape, i.e. full inertial
    // coupling; by Cauchy–Schwarz the real wing couples less, so the estimate can only be
    // expected to agree to a few per cent: 3 % for both frequencies, beyond the 0.5 % chain
    // discretisation error at n = 200.
    let case = load("goland.toml");
    let s = case.section_at(0.0);
    let l = case.wing.semi_span;
    let x_cg = (s.x_cg - s.x_ea) * case.wing.chord;
    let mu_theta = s.inertia + s.mass * x_cg * x_cg;
    let w_b = analytic::bending_frequency(1, l, s.bending_stiffness, s.mass, 0.0);
    let w_t = analytic::torsion_frequency(1, l, s.torsional_stiffness, s.inertia, 0.0);
    let (w1, w2) = analytic::typical_section_frequencies(w_b, w_t, mu_theta / s.inertia);
    let m = modes(&case, 200, 2, ModeSolver::Banded);
    for (estimate, bar) in [(hz(w1), m.info[0].frequency_hz), (hz(w2), m.info[1].frequency_hz)] {
        let err = estimate / bar - 1.0;
        println!("typical section {estimate:.4} Hz vs bar chain {bar:.4} Hz: {:+.3} %", 100.0 * err);
        assert!(err.abs() < 0.03, "typical section {estimate} Hz vs bar chain {bar} Hz");
    }
}

// ---------------------------------------------------------------------------------------------
// Mass normalisation and the two solvers.

/// `RᵀMR − I` in the max norm, with `M` applied by the chain's own kinetic-energy form.
fn orthonormality_defect(chain: &BarChain, m: &Modes) -> f64 {
    let cols: Vec<Vec<f64>> = (0..m.shapes.ncols()).map(|c| m.shapes.column(c).iter().copied().collect()).collect();
    let mut worst: f64 = 0.0;
    for (a, ca) in cols.iter().enumerate() {
        for (b, cb) in cols.iter().enumerate() {
            let target = if a == b { 1.0 } else { 0.0 };
            worst = worst.max((chain.mass_form(ca, cb) - target).abs());
        }
    }
    worst
}

#[test]
fn banded_modes_are_mass_orthonormal_to_1e_10() {
    // RᵀMR = I (§S4) for the coupled Goland wing and the Pazy wing with its tip body, 6 modes.
    for file in ["goland.toml", "pazy.toml"] {
        let chain = BarChain::from_case(&load(file), 200);
        let m = Modes::compute(&chain, 6, ModeSolver::Banded).unwrap();
        let defect = orthonormality_defect(&chain, &m);
        println!("{file} banded: max |RᵀMR − I| = {defect:.2e}");
        assert!(defect < 1e-10, "{file}: {defect}");
    }
}

#[test]
fn dense_modes_are_mass_orthonormal_to_1e_10() {
    for file in ["goland.toml", "pazy.toml"] {
        let chain = BarChain::from_case(&load(file), 200);
        let m = Modes::compute(&chain, 6, ModeSolver::Dense).unwrap();
        let defect = orthonormality_defect(&chain, &m);
        println!("{file} dense: max |RᵀMR − I| = {defect:.2e}");
        assert!(defect < 1e-10, "{file}: {defect}");
    }
}

#[test]
fn mode_frequencies_equal_the_rayleigh_quotient_of_their_shapes() {
    // For a mass-normalised shape, χᵀKχ = 2 (V_φ + V_θ) must equal ω². The strain energies are
    // sums of squares, so this holds to round-off; 1e-9 relative.
    for solver in [ModeSolver::Banded, ModeSolver::Dense] {
        let chain = BarChain::from_case(&load("goland.toml"), 200);
        let m = Modes::compute(&chain, 6, solver).unwrap();
        for c in 0..6 {
            let (vb, vt) = chain.strain_energies(m.shapes.column(c).as_slice());
            let rq = 2.0 * (vb + vt);
            let w2 = m.omega[c] * m.omega[c];
            assert!((rq / w2 - 1.0).abs() < 1e-9, "{solver:?} mode {}: χᵀKχ = {rq}, ω² = {w2}", c + 1);
        }
    }
}

/// A linearly tapered, inertially coupled wing given by stations (Goland-sized): EI, GJ, mass
/// and inertia fall from root to tip, the EA and CG drift, and a store sits at mid-span.
const TAPERED: &str = r#"
name = "tapered"
density = 1.225

[wing]
semi_span = 6.0
chord = 1.8

[[structure.station]]
y = 0.0
mass = 50.0
inertia = 10.0
x_cg = 0.45
x_ea = 0.33
EI = 2.0e7
GJ = 2.0e6

[[structure.station]]
y = 6.0
mass = 20.0
inertia = 3.0
x_cg = 0.40
x_ea = 0.36
EI = 4.0e6
GJ = 4.0e5
"#;

/// The same tapered wing with a store (point mass) at 40 % span, ahead of the EA.
fn tapered_with_store() -> String {
    format!("{TAPERED}\n[[structure.point_mass]]\ny = 2.4\nmass = 60.0\ninertia = 5.0\nx = 0.2\n")
}

fn mac(a: &[f64], b: &[f64]) -> f64 {
    let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(x, y)| x * y).sum::<f64>();
    dot(a, b).powi(2) / (dot(a, a) * dot(b, b))
}

fn assert_solvers_agree(label: &str, case: &Case, n: usize, count: usize) {
    let chain = BarChain::from_case(case, n);
    let banded = Modes::compute(&chain, count, ModeSolver::Banded).unwrap();
    let dense = Modes::compute(&chain, count, ModeSolver::Dense).unwrap();
    for c in 0..count {
        let rel = (banded.omega[c] / dense.omega[c] - 1.0).abs();
        let m = mac(banded.shapes.column(c).as_slice(), dense.shapes.column(c).as_slice());
        println!("{label} n = {n} mode {}: banded {:.6} Hz, dense {:.6} Hz, rel {rel:.1e}, 1 − MAC {:.1e}", c + 1,
            hz(banded.omega[c]), hz(dense.omega[c]), 1.0 - m);
        // The banded solver's refinement stops at a 1e-10 step; the dense path is exact to
        // round-off. 1e-9 leaves room for the conditioning of the pencil (§S4).
        assert!(rel < 1e-9, "{label} mode {}: banded {} vs dense {}", c + 1, banded.omega[c], dense.omega[c]);
        // Shape error ~ √(eigenvalue error) at worst, so 1 − MAC ≲ 1e-6 … 1e-12; 1e-8 asserted.
        assert!(1.0 - m < 1e-8, "{label} mode {}: MAC {m}", c + 1);
    }
}

#[test]
fn banded_and_dense_solvers_agree_on_the_shipped_wings() {
    for file in ["goland.toml", "loring.toml", "pazy.toml"] {
        assert_solvers_agree(file, &load(file), 200, 6);
    }
}

#[test]
fn banded_and_dense_solvers_agree_on_a_tapered_wing_with_a_store() {
    let case = Case::parse(&tapered_with_store(), Path::new("tapered.toml")).unwrap();
    assert_solvers_agree("tapered + store", &case, 200, 6);
    assert_solvers_agree("tapered + store", &case, 37, 6);
}

// ---------------------------------------------------------------------------------------------
// Heterogeneous wings (stations).

#[test]
fn tapered_station_wing_frequencies_converge_at_first_order() {
    // No analytic reference exists, so use successive differences d(n) = f(2n) − f(n): for an
    // O(1/n) error d(n)/d(2n) → 2. Midpoint sampling of the linear properties is O(1/n²) and
    // does not disturb the ratio; band 1.8–2.2 as for the uniform wings.
    let case = Case::parse(TAPERED, Path::new("tapered.toml")).unwrap();
    let f: Vec<Vec<f64>> = [50, 100, 200, 400]
        .iter()
        .map(|&n| modes(&case, n, 3, ModeSolver::Banded).info.iter().map(|i| i.frequency_hz).collect())
        .collect();
    for mode in 0..3 {
        let d: Vec<f64> = (0..3).map(|j| f[j + 1][mode] - f[j][mode]).collect();
        let ratios = [d[0] / d[1], d[1] / d[2]];
        println!("tapered mode {}: f(50…400) = {:?} Hz; d ratios {:.4}, {:.4}", mode + 1,
            f.iter().map(|row| row[mode]).collect::<Vec<_>>(), ratios[0], ratios[1]);
        for q in ratios {
            assert!((1.8..=2.2).contains(&q), "mode {}: difference ratio {q}, differences {d:?}", mode + 1);
        }
    }
}

#[test]
fn station_wing_with_constant_rows_reproduces_the_uniform_wing_exactly() {
    // Linear interpolation between equal values is exact in floating point, so the chain (and
    // everything computed from it) must be bit-identical to the uniform Goland wing.
    let uniform = load("goland.toml");
    let text = std::fs::read_to_string(case_path("goland.toml")).unwrap();
    let (head, tail) = text.split_once("[structure]").unwrap();
    let (_, rest) = tail.split_once("[aero]").unwrap();
    let row = |y: &str| {
        format!("[[structure.station]]\ny = {y}\nmass = 35.72\ninertia = 7.452\nx_cg = 0.43\nx_ea = 0.33\nEI = 9772200.0\nGJ = 987600.0\n\n")
    };
    let stations = format!("{head}{}{}{}[aero]{rest}", row("0.0"), row("2.5"), row("6.096"));
    let stations = Case::parse(&stations, Path::new("goland-stations.toml")).unwrap();
    for n in [7, 200] {
        let (a, b) = (BarChain::from_case(&uniform, n), BarChain::from_case(&stations, n));
        assert_eq!(a, b, "n = {n}: chains differ");
        let (ma, mb) = (Modes::compute(&a, 3, ModeSolver::Banded).unwrap(), Modes::compute(&b, 3, ModeSolver::Banded).unwrap());
        assert_eq!(ma.omega, mb.omega, "n = {n}");
    }
}

// ---------------------------------------------------------------------------------------------
// The banded solver (subspace iteration, inverse-iteration refinement, Sturm certificate)
// against the dense reference at the solver's own tolerances.

/// Largest relative frequency difference and largest shape difference `‖a − ±b‖∞ / ‖b‖∞`
/// (sign-aligned) between the banded and dense modes of `case` at n = 200.
fn banded_against_dense(case: &Case, count: usize) -> (f64, f64) {
    let chain = BarChain::from_case(case, 200);
    let banded = Modes::compute(&chain, count, ModeSolver::Banded).unwrap_or_else(|e| panic!("{}: {e}", case.name));
    let dense = Modes::compute(&chain, count, ModeSolver::Dense).unwrap();
    let (mut frequency, mut shape) = (0.0f64, 0.0f64);
    for c in 0..count {
        frequency = frequency.max((banded.omega[c] / dense.omega[c] - 1.0).abs());
        let (a, b) = (banded.shapes.column(c), dense.shapes.column(c));
        shape = shape.max((a - b * a.dot(&b).signum()).amax() / b.amax());
    }
    (frequency, shape)
}

fn assert_banded_equals_dense(label: &str, case: &Case, count: usize) {
    let (frequency, shape) = banded_against_dense(case, count);
    println!("{label}, {count} modes: frequency {frequency:.1e}, shape {shape:.1e}");
    // The refinement stops at a 1e-10 step (or a 1e-14 error bound) and the dense solver is exact to rounding: 1e-10 in
    // frequency (which converges as the square of the shape) and 1e-8 in shape are the issue's.
    assert!(frequency <= 1e-10, "{label}: frequencies differ by {frequency:e}");
    assert!(shape <= 1e-8, "{label}: shapes differ by {shape:e}");
}

#[test]
fn banded_modes_equal_the_dense_ones_to_1e_10_in_frequency_and_1e_8_in_shape() {
    for file in ["goland.toml", "loring.toml", "pazy.toml"] {
        for count in [3, 6] {
            assert_banded_equals_dense(file, &load(file), count);
        }
    }
    let tapered = Case::parse(&tapered_with_store(), Path::new("tapered.toml")).unwrap();
    assert_banded_equals_dense("tapered + store", &tapered, 6);
}

#[test]
fn banded_modes_equal_the_dense_ones_on_random_designs() {
    // Random Goland and Pazy designs over the goland_doe ranges (stiffness, inertia, CG and EA,
    // sweep), widened; the tip body of Pazy moved along the chord.
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    for (file, extra) in [("goland.toml", None), ("pazy.toml", Some("structure.point_mass.0.x"))] {
        for design in 0..12 {
            let mut case = load(file);
            for field in ["structure.EI", "structure.GJ", "structure.mass", "structure.inertia"] {
                let v = case.get(field).unwrap();
                case.set(field, v * rng.gen_range(0.5..1.5)).unwrap();
            }
            case.set("structure.x_cg", rng.gen_range(0.36..0.5)).unwrap();
            case.set("structure.x_ea", rng.gen_range(0.25..0.36)).unwrap();
            case.set("wing.sweep_deg", rng.gen_range(0.0..35.0)).unwrap();
            if let Some(field) = extra {
                case.set(field, rng.gen_range(0.2..0.8)).unwrap();
            }
            case.validate().unwrap();
            assert_banded_equals_dense(&format!("{file} design {design}"), &case, 3 + design % 4);
        }
    }
}

#[test]
fn modes_refined_from_the_first_subspace_iteration_are_the_dense_ones_to_rounding() {
    // goland_doe's designs take the solver's shortest path: the Ritz pairs of the first subspace
    // iteration (one Cholesky QR pass) go straight to the refinement, whose steps stop on the
    // estimated error bound 1e-14 before the change itself is below 1e-10. Were the bound's
    // ratio estimate wrong, the shapes would stop short of the dense ones by far more than the
    // rounding asserted here (a step's change is 1e-6 … 1e-10 on these designs).
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    for design in 0..16 {
        let mut case = load("goland.toml");
        for (fields, range) in [(&["structure.EI"][..], 0.7..1.3), (&["structure.GJ"], 0.7..1.3), (&["structure.mass", "structure.inertia"], 0.8..1.2)] {
            let scale = rng.gen_range(range);
            for field in fields {
                let v = case.get(field).unwrap();
                case.set(field, v * scale).unwrap();
            }
        }
        case.set("structure.x_cg", rng.gen_range(0.38..0.48)).unwrap();
        case.set("structure.x_ea", rng.gen_range(0.28..0.36)).unwrap();
        case.set("wing.sweep_deg", rng.gen_range(0.0..30.0)).unwrap();
        case.validate().unwrap();
        let (frequency, shape) = banded_against_dense(&case, 3);
        println!("goland_doe-like design {design}: frequency {frequency:.1e}, shape {shape:.1e}");
        assert!(frequency <= 1e-13 && shape <= 1e-11, "design {design}: frequency {frequency:e}, shape {shape:e}");
    }
}

#[test]
fn goland_and_loring_at_20000_segments_are_certified_and_on_the_richardson_line_of_5000_and_10000() {
    // Regression: at n = 20 000 the joint-variable factors are only ≈ 10 % accurate, the
    // Goland 1T refinement converged to a mixture (ω² ≈ 4 600 between 1B and 1T) and the
    // solver gave up after 500 subspace iterations. Reference: the frequencies converge as
    // O(1/n) (§S5), so f(20 000) ≈ f(10 000) + (f(10 000) − f(5 000))/2; the O(1/n²) term
    // left is ≈ 1e-8 relative (it predicts f(10 000) from 1 000 and 5 000 to 1e-7). The
    // previous solver's 20 000-segment modes were 2.3e-5 (Goland 1B) off this line.
    for file in ["goland.toml", "loring.toml"] {
        let case = load(file);
        let [coarse, fine, finest] = [5_000, 10_000, 20_000].map(|n| modes(&case, n, 3, ModeSolver::Banded));
        for c in 0..3 {
            let (a, b) = (hz(coarse.omega[c]), hz(fine.omega[c]));
            let predicted = b + 0.5 * (b - a);
            let error = hz(finest.omega[c]) / predicted - 1.0;
            println!("{file} mode {}: {} Hz, Richardson {predicted} Hz, {error:.1e}", c + 1, hz(finest.omega[c]));
            assert!(error.abs() < 1e-7, "{file} mode {}: {} Hz against {predicted} Hz ({error:e})", c + 1, hz(finest.omega[c]));
        }
        let chain = BarChain::from_case(&case, 20_000);
        let defect = orthonormality_defect(&chain, &finest);
        assert!(defect < 1e-10, "{file}: RᵀMR − I = {defect:e}");
    }
}

#[test]
fn a_chain_too_long_for_the_banded_factor_is_refused_naming_the_segments_not_as_singular_data() {
    // Pazy's springs are positive (the case validates), yet at 15 000 segments the joint-variable
    // Cholesky factor of K fails in rounding (conditioned like n⁴, §S4): the error must say so
    // and point at `analysis.segments`, not blame the data; 10 000 segments still work.
    use barchain::structure::ModeError;
    let case = load("pazy.toml");
    let chain = BarChain::from_case(&case, 15_000);
    match Modes::compute(&chain, 3, ModeSolver::Banded) {
        Err(ModeError::IllConditioned { segments }) => assert_eq!(segments, 15_000),
        other => panic!("expected IllConditioned, got {:?}", other.map(|m| m.omega)),
    }
    assert_eq!(modes(&case, 10_000, 3, ModeSolver::Banded).omega.len(), 3);
}
