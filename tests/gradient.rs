//! Flutter- and divergence-speed gradients (theory.md §G) against central finite differences
//! of the whole analysis (`analyse` at p ± h, at two steps whose agreement is asserted first).

mod common;
use barchain::aero::{modal_model, Scaling, StripTheory::{self, Mst, Sst, Tst}};
use barchain::structure::{BarChain, ModeSolver, Modes};
use barchain::case::Case;
use barchain::flutter::{analyse, Method};
use barchain::gradient::{gradients, Parameter};
use barchain::Wing;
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

/// Assert the gradient of every parameter against the whole-analysis difference: the
/// difference at steps h/2 and h (h = the gradient's own step) must agree to `fd_tol`
/// (so it is converged to better than that), then the gradient must match it to `tol`.
fn check(name: &str, overrides: &[&str], theory: StripTheory, method: Method, params: &[&str], tol: f64) {
    let c = case(name, overrides);
    let wing = Wing::build(&c, theory).expect("wing builds");
    let base = outputs(&c, theory, method, 400.0);
    let top = (1.3 * base[0]).ceil();
    let stability = analyse(&wing.model, method, &speeds(1.0, top, 1.0)).expect("analysis runs");
    let parameters: Vec<Parameter> = params.iter().map(|p| Parameter::parse(p, &c).expect("parameter parses")).collect();
    let g = gradients(&wing, theory, method, &stability, &parameters).expect("gradients");
    assert!(g.nonsmooth.is_empty(), "{name}: unexpected non-smooth flags {:?}", g.nonsmooth);
    for (p, (key, s)) in parameters.iter().zip(&g.entries) {
        let h = 0.5 * p.step(&c).unwrap();
        let fd = whole_difference(&c, p, h, theory, method, top);
        let fd2 = whole_difference(&c, p, 2.0 * h, theory, method, top);
        let got = [s.flutter_speed_m_s, s.flutter_frequency_hz, s.divergence_speed_m_s];
        for (i, what) in ["U_F", "f_F", "U_D"].iter().enumerate() {
            // Scale of a derivative: the output per natural unit of the parameter.
            // (relative error, with an absolute floor of 1e-6 output per relative parameter change)
            let unit = base[i] / (2.0 * h / barchain::gradient::RELATIVE_STEP);
            let fd_spread = (fd[i] - fd2[i]).abs() / (fd[i].abs() + 1e-2 * unit.abs());
            let g = got[i].expect("gradient defined");
            let err = (g - fd[i]).abs() / (fd[i].abs() + 1e-2 * unit.abs());
            println!("{name} {theory:?} {method:?} d{what}/d{key}: gradient {g:.8e}, FD {:.8e} (rel {err:.1e}; FD h vs 2h {fd_spread:.1e})", fd[i]);
            assert!(fd_spread < tol, "{name} d{what}/d{key}: the finite difference itself is not converged ({fd_spread:.1e})");
            assert!(err < tol, "{name} {theory:?} {method:?} d{what}/d{key}: gradient {g} vs FD {} (rel {err:.1e})", fd[i]);
        }
    }
}

#[test]
fn goland_sst_pk() {
    check("goland", &[], Sst, Method::Pk, &["structure.GJ", "structure.EI"], 1e-4);
}
