//! Mode derivatives by Nelson's method (theory.md §G5) against central finite differences of
//! the dense well-conditioned modes (§S4), sign-aligned to the base modes.

mod common;
use barchain::case::Case;
use barchain::gradient::Parameter;
use barchain::structure::{BarChain, ModeSolver, Modes};
use common::case;

/// Dense modes of `c` with each shape's sign aligned to `base` (positive mass-weighted overlap).
fn dense_aligned(c: &Case, count: usize, base: &Modes) -> Modes {
    let chain = BarChain::from_case(c, c.analysis.segments);
    let mut m = Modes::compute(&chain, count, ModeSolver::Dense).expect("dense modes");
    for k in 0..count {
        if m.shapes.column(k).dot(&base.shapes.column(k)) < 0.0 {
            m.shapes.column_mut(k).neg_mut();
        }
    }
    m
}

/// Central difference of the dense modes at step `h` (field units): `(dω², dχ)`.
fn dense_difference(c: &Case, p: &Parameter, h: f64, count: usize, base: &Modes) -> (Vec<f64>, nalgebra::DMatrix<f64>) {
    let plus = dense_aligned(&p.moved(c, h).unwrap(), count, base);
    let minus = dense_aligned(&p.moved(c, -h).unwrap(), count, base);
    let dw = (0..count).map(|k| (plus.omega[k].powi(2) - minus.omega[k].powi(2)) / (2.0 * h)).collect();
    (dw, (&plus.shapes - &minus.shapes) / (2.0 * h))
}

/// Nelson's derivatives from `solver`'s base modes against the Richardson extrapolation of
/// dense differences at 10 h and 20 h: frequencies and shapes (max norm, relative to the
/// mode's own scale per natural unit of the parameter) within `tol`.
fn check(name: &str, overrides: &[&str], params: &[&str], count: usize, solver: ModeSolver, tol: f64) {
    let c = case(name, overrides);
    let chain = BarChain::from_case(&c, c.analysis.segments);
    let base = Modes::compute(&chain, count, solver).expect("modes");
    let dense = dense_aligned(&c, count, &base);
    let sensitivity = base.sensitivity(&chain).expect("Nelson factors");
    for text in params {
        let p = Parameter::parse(text, &c).unwrap();
        let h = p.step(&c).unwrap();
        let natural = h / barchain::gradient::RELATIVE_STEP;
        let chains = [h, -h].map(|d| {
            let m = p.moved(&c, d).unwrap();
            BarChain::from_case(&m, m.analysis.segments)
        });
        let d = sensitivity.derivative(&chains[0], &chains[1], h);
        let fine = dense_difference(&c, &p, 10.0 * h, count, &dense);
        let coarse = dense_difference(&c, &p, 20.0 * h, count, &dense);
        for k in 0..count {
            let fd_w = (4.0 * fine.0[k] - coarse.0[k]) / 3.0;
            let fd_x = (&fine.1.column(k) * 4.0 - coarse.1.column(k)) / 3.0;
            let w_scale = dense.omega[k].powi(2) / natural;
            let x_scale = dense.shapes.column(k).amax() / natural;
            let err_w = (d.omega_sq[k] - fd_w).abs() / (fd_w.abs() + 0.1 * w_scale);
            let err_x = (d.shapes.column(k) - &fd_x).amax() / (fd_x.amax() + 0.1 * x_scale);
            println!("{name} {solver:?} mode {} d/d{text}: dω² {:.8e} vs FD {fd_w:.8e} (rel {err_w:.1e}), dχ rel {err_x:.1e}", base.info[k].label, d.omega_sq[k]);
            assert!(err_w < tol && err_x < tol, "{name} mode {k} d/d{text}: dω² rel {err_w:.1e}, dχ rel {err_x:.1e}");
        }
    }
}

const FIELDS: [&str; 6] = ["structure.EI", "structure.GJ", "structure.mass", "structure.inertia", "structure.x_cg", "structure.x_ea"];

#[test]
fn goland_section_fields_from_dense_and_banded_modes() {
    check("goland", &[], &FIELDS, 4, ModeSolver::Dense, 1e-6);
    check("goland", &[], &FIELDS, 4, ModeSolver::Banded, 1e-6);
}

#[test]
fn pazy_tip_body_span_chord_and_streamwise_sweep() {
    // Swept 20° with the streamwise root (torsion springs over l cos Λ), the tip body offset
    // aft: every way a field reaches the chain — springs, lengths, offsets, joint bodies.
    let params = [
        "structure.point_mass.0.mass",
        "structure.point_mass.0.inertia",
        "structure.point_mass.0.x",
        "wing.semi_span",
        "wing.chord",
        "wing.sweep_deg",
        "structure.EI+structure.GJ",
    ];
    check("pazy", &["wing.sweep_deg=20", "structure.point_mass.0.x=0.5"], &params, 4, ModeSolver::Dense, 1e-6);
}
