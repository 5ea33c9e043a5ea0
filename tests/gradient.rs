//! Flutter- and divergence-speed gradients (theory.md §G) against central finite differences
//! of the whole analysis (`analyse` at p ± h, at two steps whose agreement is asserted first).

mod common;
use barchain::aero::{Scaling, StripTheory::{self, Mst, Sst, Tst}};
use barchain::wing::modal_model;
use barchain::structure::{BarChain, ModeSolver, Modes};
use barchain::case::Case;
use barchain::flutter::{analyse, Method};
use barchain::gradient::{gradients, Parameter};
use barchain::WingModel;
use common::{case, speeds};

/// Flutter speed, flutter frequency and divergence speed of one whole analysis, with the modes
/// from the dense well-conditioned solver (§S4: smooth in the design to machine precision; the
/// banded solver's shapes carry ≈1e-8 rounding noise that a fine difference would amplify).
fn outputs(c: &Case, theory: StripTheory, method: Method, top: f64) -> [f64; 3] {
    let chain = BarChain::from_case(c, c.analysis.segments);
    let modes = Modes::compute(&chain, c.analysis.modes, ModeSolver::Dense).expect("modes");
    let y_mid: Vec<f64> = chain.segments.iter().map(|s| s.y_mid).collect();
    let scaling = Scaling::for_case(c, theory, &y_mid).expect("aero model");
    let model = modal_model(c, &chain, &modes, &scaling);
    let r = analyse(&model, method, &speeds(1.0, top, 1.0)).expect("analysis runs");
    let f = r.flutter().expect("flutters");
    [f.speed_m_s, f.frequency_hz, r.divergence_m_s.unwrap_or(f64::NAN)]
}

/// Central difference of the whole analysis at step `h` (field units, or relative for a group).
fn whole_difference(c: &Case, p: &Parameter, h: f64, theory: StripTheory, method: Method, top: f64) -> [f64; 3] {
    let plus = outputs(&p.moved(c, h).expect("moves"), theory, method, top);
    let minus = outputs(&p.moved(c, -h).expect("moves"), theory, method, top);
    [0, 1, 2].map(|i| (plus[i] - minus[i]) / (2.0 * h))
}

/// Assert the gradient of every parameter against the whole-analysis difference: central
/// differences at 10 h and 20 h (h = the gradient's own step, 1e-4 of the natural scale: the
/// crossing is located to 1e-7 m/s, so the whole analysis needs a larger step; dense modes)
/// must agree to 1e-3 (smooth, and converged enough for their Richardson extrapolation to be
/// far more accurate), then the gradient must match that extrapolation to `tol`.
fn check(name: &str, overrides: &[&str], theory: StripTheory, method: Method, params: &[&str], tol: f64) {
    let c = case(name, overrides);
    let wing = WingModel::build(&c, theory).expect("wing builds");
    let base = outputs(&c, theory, method, 400.0);
    let top = (1.3 * base[0]).ceil();
    let stability = analyse(&wing.model, method, &speeds(1.0, top, 1.0)).expect("analysis runs");
    let parameters: Vec<Parameter> = params.iter().map(|p| Parameter::parse(p, &c).expect("parameter parses")).collect();
    let g = gradients(&wing, theory, method, &stability, &parameters).expect("gradients");
    assert!(g.nonsmooth.is_empty(), "{name}: unexpected non-smooth flags {:?}", g.nonsmooth);
    for (p, (key, s)) in parameters.iter().zip(&g.entries) {
        let scale = p.step(&c).unwrap() / barchain::gradient::RELATIVE_STEP;
        let h = 10.0 * p.step(&c).unwrap();
        let fine = whole_difference(&c, p, h, theory, method, top);
        let coarse = whole_difference(&c, p, 2.0 * h, theory, method, top);
        let fd = [0, 1, 2].map(|i| (4.0 * fine[i] - coarse[i]) / 3.0);
        let got = [s.flutter_speed_m_s, s.flutter_frequency_hz, s.divergence_speed_m_s];
        for (i, what) in ["U_F", "f_F", "U_D"].iter().enumerate() {
            // Scale of a derivative: the output per natural unit of the parameter.
            // Relative error, with an absolute floor of 1e-5 output per relative change of the
            // parameter's natural scale (the banded modes' difference noise, §G3).
            let unit = base[i] / scale;
            let fd_spread = (fine[i] - coarse[i]).abs() / (fd[i].abs() + 0.1 * unit.abs());
            let g = got[i].expect("gradient defined");
            let err = (g - fd[i]).abs() / (fd[i].abs() + 0.1 * unit.abs());
            println!("{name} {theory:?} {method:?} d{what}/d{key}: gradient {g:.8e}, FD {:.8e} (rel {err:.1e}; FD steps 10h vs 20h {fd_spread:.1e})", fd[i]);
            assert!(fd_spread < 1e-3, "{name} d{what}/d{key}: the finite difference itself is not converged ({fd_spread:.1e})");
            assert!(err < tol, "{name} {theory:?} {method:?} d{what}/d{key}: gradient {g} vs FD {} (rel {err:.1e})", fd[i]);
        }
    }
}

const SECTION: [&str; 6] = [
    "structure.EI",
    "structure.GJ",
    "structure.mass+structure.inertia",
    "structure.x_cg",
    "structure.x_ea",
    "density",
];

#[test]
fn goland_sst_pk_every_section_field_and_sweep() {
    let mut params = SECTION.to_vec();
    params.push("wing.sweep_deg");
    check("goland", &[], Sst, Method::Pk, &params, 1e-4);
}

#[test]
fn goland_sst_squ_p_method() {
    check("goland", &[], Sst, Method::SquP, &SECTION, 1e-4);
}

#[test]
fn loring_tst_pk_and_lag_state() {
    check("loring", &[], Tst, Method::Pk, &SECTION[..4], 1e-4);
    check("loring", &[], Tst, Method::LagStateP, &["structure.x_ea", "density"], 1e-4);
}

#[test]
fn pazy_mst_squ_point_mass_and_sweep() {
    let params = ["structure.point_mass.0.mass", "structure.point_mass.0.inertia", "structure.GJ", "structure.x_cg", "density", "wing.sweep_deg"];
    check("pazy", &[], Mst, Method::SquP, &params, 1e-4);
}

#[test]
fn pazy_sst_pk_point_mass() {
    check("pazy", &[], Sst, Method::Pk, &["structure.EI", "structure.point_mass.0.mass", "structure.x_ea"], 1e-4);
}

#[test]
fn random_designs_around_the_three_wings() {
    // Seeded draws of ±20 % stiffness/mass factors and ±0.02 chord CG shifts.
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
    for (name, theory, method) in [("goland", Sst, Method::LagStateP), ("loring", Sst, Method::Pk), ("pazy", Mst, Method::SquP)] {
        let base = case(name, &[]);
        let s = base.section_at(0.0);
        let set = [
            format!("structure.EI={}", s.bending_stiffness * rng.gen_range(0.8..1.2)),
            format!("structure.GJ={}", s.torsional_stiffness * rng.gen_range(0.8..1.2)),
            format!("structure.mass={}", s.mass * rng.gen_range(0.8..1.2)),
            format!("structure.x_cg={}", base.get("structure.x_cg").unwrap() + rng.gen_range(-0.02..0.02)),
        ];
        let overrides: Vec<&str> = set.iter().map(String::as_str).collect();
        println!("{name}: {overrides:?}");
        check(name, &overrides, theory, method, &["structure.EI", "structure.GJ", "structure.x_cg", "density"], 1e-4);
    }
}

#[test]
fn a_hump_appearing_is_flagged_not_differentiated() {
    // Pazy SST, SQU p method: the 1T hump (onset ≈ 50 m/s, offset ≈ 76 m/s at x_cg = 0.441)
    // shrinks as the CG moves forward and vanishes near x_cg ≈ 0.38, where the flutter speed
    // jumps to the 2B onset: the flutter speed is discontinuous there. Bisect x_cg onto the
    // edge; on both sides the gradient must be flagged and null.
    let analysis = |x_cg: f64| {
        let c = case("pazy", &[&format!("structure.x_cg={x_cg}")]);
        let wing = WingModel::build(&c, Sst).expect("wing builds");
        let r = analyse(&wing.model, Method::SquP, &speeds(1.0, 150.0, 1.0)).expect("analysis runs");
        (wing, r)
    };
    let hump = |x: f64| analysis(x).1.flutter().is_some_and(|f| f.mode == "1T");
    let (mut with_hump, mut without) = (0.40, 0.30);
    assert!(hump(with_hump) && !hump(without), "bracket of the hump's edge");
    for _ in 0..40 {
        let mid = 0.5 * (with_hump + without);
        if hump(mid) {
            with_hump = mid;
        } else {
            without = mid;
        }
    }
    let c = case("pazy", &[]);
    let params = [Parameter::parse("structure.GJ", &c).unwrap()];
    let mut speeds_at_edge = Vec::new();
    for x in [with_hump, without] {
        let (wing, r) = analysis(x);
        let f = r.flutter().expect("flutters").clone();
        let g = gradients(&wing, Sst, Method::SquP, &r, &params).expect("gradients");
        println!("x_cg = {x:.12}: flutter {:.4} m/s ({}), flags {:?}", f.speed_m_s, f.mode, g.nonsmooth);
        assert!(!g.nonsmooth.is_empty(), "x_cg = {x}: the hump edge must be flagged");
        assert_eq!(g.entries[0].1.flutter_speed_m_s, None, "no flutter-speed gradient at a flagged point");
        assert_eq!(g.entries[0].1.flutter_frequency_hz, None);
        assert!(g.entries[0].1.divergence_speed_m_s.is_some(), "divergence is smooth there");
        speeds_at_edge.push(f.speed_m_s);
    }
    assert!((speeds_at_edge[0] - speeds_at_edge[1]).abs() > 5.0, "the flutter speed jumps across the edge: {speeds_at_edge:?}");
}

#[test]
fn ambiguous_tracking_is_flagged() {
    // A Stability whose tracking was ambiguous: the gradient refuses the flutter derivatives.
    let c = case("goland", &[]);
    let wing = WingModel::build(&c, Sst).expect("wing builds");
    let mut r = analyse(&wing.model, Method::Pk, &speeds(1.0, 200.0, 1.0)).expect("analysis runs");
    r.tracking_ambiguous = true;
    let g = gradients(&wing, Sst, Method::Pk, &r, &[Parameter::parse("structure.GJ", &c).unwrap()]).expect("gradients");
    assert!(g.nonsmooth.iter().any(|w| w.contains("ambiguous")), "{:?}", g.nonsmooth);
    assert_eq!(g.entries[0].1.flutter_speed_m_s, None);
}

#[test]
fn modes_continued_from_a_nearby_design_equal_the_dense_reference() {
    // Modes::near (subspace iteration from the base modes in spring-deformation coordinates)
    // against the dense O(n³) solver on a chain 1 % stiffer in torsion, 2 % heavier, with the
    // Pazy tip body: frequencies to 1e-12 and shapes to 1e-9 (sign-aligned).
    let base = case("pazy", &[]);
    let s = base.section_at(0.0);
    let moved = case("pazy", &[&format!("structure.GJ={}", 1.01 * s.torsional_stiffness), &format!("structure.mass={}", 1.02 * s.mass)]);
    let start = Modes::compute(&BarChain::from_case(&base, 200), 4, ModeSolver::Banded).expect("modes");
    let chain = BarChain::from_case(&moved, 200);
    let near = start.near(&chain).expect("continued modes");
    let dense = Modes::compute(&chain, 4, ModeSolver::Dense).expect("dense modes");
    for c in 0..4 {
        let rel = (near.omega[c] - dense.omega[c]).abs() / dense.omega[c];
        let (a, b) = (near.shapes.column(c), dense.shapes.column(c));
        let sign = a.dot(&b).signum();
        let shape = (a - b * sign).amax() / b.amax();
        println!("mode {c}: ω {:.9} vs {:.9} rad/s (rel {rel:.1e}), shape {shape:.1e}", near.omega[c], dense.omega[c]);
        assert!(rel < 1e-12 && shape < 1e-9, "mode {c}: rel {rel:e}, shape {shape:e}");
        assert_eq!(near.info[c].label, dense.info[c].label);
    }
}

#[test]
fn flutter_gradient_cli_json_and_text() {
    let bin = env!("CARGO_BIN_EXE_barchain");
    let goland = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/goland.toml");
    let out = std::process::Command::new(bin)
        .args(["flutter", goland, "--json", "--gradient", "structure.GJ,structure.mass+structure.inertia"])
        .output()
        .expect("runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    for key in ["structure.GJ", "structure.mass+structure.inertia"] {
        for output in ["flutter_speed_m_s", "flutter_frequency_hz", "divergence_speed_m_s"] {
            assert!(json["gradient"][key][output].is_number(), "{key}.{output}: {}", json["gradient"]);
        }
    }
    assert_eq!(json["gradient_nonsmooth"], serde_json::json!([]));
    // The same number as the library call, and the same sign as the whole-analysis difference
    // asserted above (GJ raises the torsional frequency: flutter speed rises).
    assert!(json["gradient"]["structure.GJ"]["flutter_speed_m_s"].as_f64().unwrap() > 0.0);
    let text = std::process::Command::new(bin).args(["flutter", goland, "--gradient", "structure.GJ"]).output().expect("runs");
    assert!(String::from_utf8_lossy(&text.stdout).contains("gradient (per unit of the field)"));
    let bad = std::process::Command::new(bin).args(["flutter", goland, "--gradient", "analysis.segments"]).output().expect("runs");
    assert_eq!(bad.status.code(), Some(2), "a count is not a design variable: exit 2");
    assert!(String::from_utf8_lossy(&bad.stderr).contains("analysis.segments"));
}

#[test]
fn sweep_column_names_follow_the_contract() {
    let c = case("goland", &[]);
    let params = Parameter::parse_list("structure.GJ, structure.mass+structure.inertia", &c).expect("parameters");
    assert_eq!(
        barchain::gradient::column_names(&params),
        [
            "d_flutter_speed_m_s/d_structure.GJ",
            "d_flutter_frequency_hz/d_structure.GJ",
            "d_divergence_speed_m_s/d_structure.GJ",
            "d_flutter_speed_m_s/d_structure.mass+structure.inertia",
            "d_flutter_frequency_hz/d_structure.mass+structure.inertia",
            "d_divergence_speed_m_s/d_structure.mass+structure.inertia",
        ]
    );
    let wing = WingModel::build(&c, Sst).expect("wing builds");
    let r = analyse(&wing.model, Method::Pk, &speeds(1.0, 200.0, 1.0)).expect("analysis runs");
    let g = gradients(&wing, Sst, Method::Pk, &r, &params).expect("gradients");
    let row = g.row();
    assert_eq!(row.len(), 6);
    assert_eq!(row[0], g.entries[0].1.flutter_speed_m_s);
    assert_eq!(row[5], g.entries[1].1.divergence_speed_m_s);
}

#[test]
fn sweep_spec_gradients_key_parses_and_the_sweep_writes_its_columns() {
    use barchain::sweep::SweepSpec;
    let dir = tempfile::tempdir().expect("tempdir");
    let goland = concat!(env!("CARGO_MANIFEST_DIR"), "/cases/goland.toml");
    let write = |name: &str, extra: &str| {
        let path = dir.path().join(name);
        let text = format!(
            "case = {goland:?}\naero = \"sst\"\nflow = \"unsteady\"\nspeeds = {{ from = 2.0, to = 300.0, step = 2.0 }}\nsampling = \"grid\"\n{extra}\n[[axis]]\nparam = \"structure.EI\"\nvalues = [1e7]\n"
        );
        std::fs::write(&path, text).expect("write spec");
        path
    };
    let with = write("with.toml", "gradients = [\"structure.GJ\", [\"structure.mass\", \"structure.inertia\"]]");
    let spec = SweepSpec::load(&with).expect("spec loads");
    assert_eq!(spec.gradients(), ["structure.GJ", "structure.mass+structure.inertia"]);
    // An empty list is the default and leaves the spec hash (resume/merge identity) unchanged.
    let plain = SweepSpec::load(&write("plain.toml", "")).expect("spec loads");
    let empty = SweepSpec::load(&write("empty.toml", "gradients = []")).expect("spec loads");
    assert_eq!(plain.spec_hash().unwrap(), empty.spec_hash().unwrap());
    assert_ne!(plain.spec_hash().unwrap(), spec.spec_hash().unwrap());
    let bin = env!("CARGO_BIN_EXE_barchain");
    let out = std::process::Command::new(bin).args(["sweep", with.to_str().unwrap(), "--backend", "cpu", "--quiet"]).current_dir(dir.path()).output().expect("runs");
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(dir.path().join("with.csv")).expect("dataset");
    let header = csv.lines().next().unwrap();
    assert!(header.ends_with(
        ",backend,d_flutter_speed_m_s/d_structure.GJ,d_flutter_frequency_hz/d_structure.GJ,d_divergence_speed_m_s/d_structure.GJ,\
         d_flutter_speed_m_s/d_structure.mass+structure.inertia,d_flutter_frequency_hz/d_structure.mass+structure.inertia,\
         d_divergence_speed_m_s/d_structure.mass+structure.inertia"
    ), "{header}");
    let bad = write("bad.toml", "gradients = [\"structure.nope\"]");
    let out = std::process::Command::new(bin).args(["sweep", bad.to_str().unwrap(), "--backend", "cpu", "--quiet"]).current_dir(dir.path()).output().expect("runs");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("structure.nope"));
}

#[test]
fn a_sweep_writes_the_gradients_of_the_single_analysis_and_flags_nonsmooth_rows() {
    sweep_gradients_equal_single_analysis("pazy", "sst", "[\"structure.GJ\", \"structure.point_mass.0.mass\"]",
        "[[axis]]\nparam = \"structure.GJ\"\nvalues = [4.5, 5.27, 6.8]\n[[axis]]\nparam = \"structure.point_mass.0.mass\"\nvalues = [0.029, 0.05075]\n", 150.0);
    // Unstable from the first speed (issue 8's swept-forward Goland): flagged, no flutter gradient.
    let flagged = sweep_gradients_equal_single_analysis("goland", "sst", "[\"structure.GJ\"]",
        "[[axis]]\nparam = \"wing.sweep_deg\"\nvalues = [0.0, -79.99]\n", 400.0);
    assert_eq!(flagged, 1);
}

/// Runs a sweep of `name` with `gradients` over `axes` and checks every row against the
/// single analysis; returns how many rows were flagged `gradient_nonsmooth`.
fn sweep_gradients_equal_single_analysis(name: &str, aero: &str, gradient_list: &str, axes: &str, top: f64) -> usize {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("spec.toml");
    let case_path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("cases/{name}.toml"));
    std::fs::write(
        &path,
        format!("case = {case_path:?}\naero = \"{aero}\"\nflow = \"unsteady\"\nspeeds = {{ from = 1.0, to = {top:?}, step = 2.0 }}\nsampling = \"grid\"\ncheck_modes = 0\ngradients = {gradient_list}\n{axes}"),
    )
    .unwrap();
    let spec = barchain::sweep::SweepSpec::load(&path).unwrap();
    let base_case = Case::load(spec.case_path()).unwrap();
    let base = spec.validate_fields(|f| base_case.get(f).map_err(|e| e.to_string())).unwrap();
    let designs = barchain::sweep::Designs::new(&spec, &base).unwrap();
    let evaluator = barchain::sweep::engine::Evaluator::new(&spec, base_case.clone(), &designs).unwrap();
    let rows = evaluator.evaluate(&(0..designs.len()).collect::<Vec<_>>(), &barchain::screen::CpuScreener).unwrap();
    let mut flagged = 0;
    for row in &rows {
        let c = barchain::sweep::engine::design_case(&base_case, &designs, row.design).unwrap();
        let wing = WingModel::build(&c, Sst).unwrap();
        let stability = analyse(&wing.model, Method::LagStateP, &speeds(1.0, top, 0.5)).unwrap();
        let params: Vec<Parameter> = spec.gradients().iter().map(|p| Parameter::parse(p, &c).unwrap()).collect();
        let want = gradients(&wing, Sst, Method::LagStateP, &stability, &params).unwrap();
        assert_eq!(row.gradients.len(), 3 * params.len());
        let nonsmooth = row.flags.contains(&barchain::sweep::Flag::GradientNonsmooth);
        assert_eq!(nonsmooth, !want.nonsmooth.is_empty(), "design {}: {:?}", row.design, want.nonsmooth);
        flagged += usize::from(nonsmooth);
        for (got, want) in row.gradients.iter().zip(want.row()) {
            match (got, want) {
                (Some(g), Some(w)) => assert!((g - w).abs() <= 1e-6 * w.abs().max(1e-9), "design {}: {g} vs {w}", row.design),
                (None, None) => {}
                other => panic!("design {}: {other:?}", row.design),
            }
        }
    }
    flagged
}
