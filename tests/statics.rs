//! Static aeroelastic response and quasi-linear inertia (theory.md §N): analytic references
//! (linearity, rigid-wing strip loads, the discrete torsional-divergence eigenproblem and its
//! static amplification), a dense second method, and the quasi-linear flutter of row V9.

mod common;
use barchain::aero::StripTheory::{self, Mst, Sst, Tst};
use barchain::case::Case;
use barchain::flutter::{analyse, divergence_speed, Method};
use barchain::statics::{
    effective_inertia_increments, linear_range_warning, quasi_linear_flutter, QuasiLinear, QuasiLinearOptions, StaticBasis,
    StaticProblem,
};
use barchain::structure::BarChain;
use barchain::{Error, WingModel};
use common::{assert_close, case, speeds};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

fn problem(c: &Case, theory: StripTheory) -> StaticProblem {
    StaticProblem::for_case(c, theory).expect("static problem")
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

#[test]
fn static_response_is_linear_in_the_incidence() {
    // (K − U²A) x = U² a α is linear in α: doubling α doubles every output (round-off only).
    let c = case("pazy", &[]);
    let p = problem(&c, Mst);
    let one = p.solve(60.0, 1f64.to_radians()).expect("α = 1°");
    let two = p.solve(60.0, 2f64.to_radians()).expect("α = 2°");
    let zero = p.solve(60.0, 0.0).expect("α = 0");
    for i in 0..one.torsion.len() {
        assert!((two.torsion[i] - 2.0 * one.torsion[i]).abs() <= 1e-12 * max_abs(&two.torsion));
        assert!((two.midpoint_deflection[i] - 2.0 * one.midpoint_deflection[i]).abs() <= 1e-12 * max_abs(&two.midpoint_deflection));
    }
    assert_close("root moment linear", two.root_bending_moment_n_m, 2.0 * one.root_bending_moment_n_m, 1e-12);
    assert_eq!(max_abs(&zero.torsion) + max_abs(&zero.midpoint_deflection), 0.0);
}

#[test]
fn low_speed_response_is_the_rigid_wing_strip_solution() {
    // At U → 0 the elastic feedback vanishes (relative size (U/U_D)² = 1e-4 at U = U_D/100) and
    // the loads are the rigid wing's strip loads L_i = q κ_i c̄ C_lα α. Independent method:
    // direct sums of the outboard moments (§S2 joint equilibrium), not the shooting solve.
    for (name, theory) in [("pazy", Mst), ("goland", Tst), ("loring", Sst)] {
        let c = case(name, &[]);
        let p = problem(&c, theory);
        let chain = BarChain::from_case(&c, c.analysis.segments);
        let u = p.divergence_m_s.expect("divergence") / 100.0;
        let alpha = 1f64.to_radians();
        let r = p.solve(u, alpha).expect("static");
        let n = chain.len();
        let lift: Vec<f64> = (0..n).map(|i| u * u * p.lift_gain[i] * alpha).collect();
        let (mut phi, mut theta, mut inboard) = (0.0, 0.0, 0.0);
        let (mut want_phi, mut want_theta) = (vec![0.0; n], vec![0.0; n]);
        for j in 0..n {
            let moment: f64 = (j..n).map(|i| chain.segments[i].length * lift[i] * (chain.segments[i].y_mid - inboard)).sum();
            let torque: f64 = (j..n).map(|i| -p.x_ac[i] * chain.segments[i].length * lift[i]).sum();
            phi += moment / chain.segments[j].bending_spring;
            theta += torque / chain.segments[j].torsion_spring;
            want_phi[j] = phi;
            want_theta[j] = theta;
            inboard += chain.segments[j].length;
        }
        assert_close(&format!("{name} rigid tip twist"), r.tip_twist_rad(), want_theta[n - 1], 5e-4);
        assert_close(&format!("{name} rigid tip bending angle"), r.bending_angles[n - 1], want_phi[n - 1], 5e-4);
        let want_moment: f64 = (0..n).map(|i| chain.segments[i].length * lift[i] * chain.segments[i].y_mid).sum();
        assert_close(&format!("{name} rigid root moment"), r.root_bending_moment_n_m, want_moment, 5e-4);
    }
}

#[test]
fn uniform_wing_at_low_speed_matches_the_continuous_beam() {
    // Uniform Goland, SST: uniform load L = q c C_lα α and torque t = −x_AC L per span give the
    // cantilever results w_tip = L l⁴/(8 EI), θ_tip = t l²/(2 GJ), M_root = L l²/2. With the
    // springs at the inboard joints (§S2) the chain sums the joint moments B_j = L (N_j h)²/2
    // (N_j segments outboard) by the left-endpoint rule, which gives in closed form
    // M_root exactly, θ_tip = (1 + 1/n) × continuum and w_tip = (1 + 1/n)² × continuum
    // (the chain is "slightly soft", §S5). Tolerance 1e-4: the aeroelastic feedback at
    // U = 2 m/s is (U/U_D)² ≈ 6e-5.
    let c = case("goland", &[]);
    let p = problem(&c, Sst);
    let n = p.len() as f64;
    let u = 2.0;
    let alpha = 0.5f64.to_radians();
    let r = p.solve(u, alpha).expect("static");
    let (l, chord) = (c.wing.semi_span, c.wing.chord);
    let s = c.section_at(0.0);
    let lift = 0.5 * c.density * u * u * chord * 2.0 * PI * alpha;
    let torque = -(0.25 - s.x_ea) * chord * lift;
    assert_close("root moment", r.root_bending_moment_n_m, lift * l * l / 2.0, 1e-4);
    let w_continuum = lift * l.powi(4) / (8.0 * s.bending_stiffness);
    let t_continuum = torque * l * l / (2.0 * s.torsional_stiffness);
    assert_close("tip deflection", r.tip_deflection_m(), w_continuum * (1.0 + 1.0 / n).powi(2), 1e-4);
    assert_close("tip twist", r.tip_twist_rad(), t_continuum * (1.0 + 1.0 / n), 1e-4);
}

#[test]
fn uniform_wing_divergence_is_the_discrete_torsion_eigenvalue() {
    // Unswept, uniform, SST: the lift depends on θ only, so divergence is K_θ v = U² δ v with
    // δ = −x_AC g l the torque per radian per U² of each strip. For the fixed–free spring chain
    // v_i = sin(iβ), β = π/(2n + 1), λ₁ = 4 k^θ sin²(β/2): U_D² = λ₁/δ exactly; the continuum
    // (π/2l)² GJ/(−x_AC g) is approached as O(1/n) (n = 200: +0.25 %).
    let c = case("goland", &["structure.x_cg=0.33"]);
    let p = problem(&c, Sst);
    let chain = BarChain::from_case(&c, c.analysis.segments);
    let n = chain.len() as f64;
    let seg = chain.segments[0];
    let beta = PI / (2.0 * n + 1.0);
    let delta = -p.x_ac[0] * p.lift_gain[0] * seg.length;
    let exact = (4.0 * seg.torsion_spring * (beta / 2.0).sin().powi(2) / delta).sqrt();
    let u_d = p.divergence_m_s.expect("divergence");
    assert_close("discrete divergence", u_d, exact, 1e-9);
    let continuum = ((PI / (2.0 * c.wing.semi_span)).powi(2) * c.section_at(0.0).torsional_stiffness / (-p.x_ac[0] * p.lift_gain[0])).sqrt();
    assert_close("continuum divergence", u_d, continuum, 0.004);
}

#[test]
fn first_torsion_projection_of_the_twist_is_amplified_by_one_over_one_minus_q_over_qd() {
    // Same wing: the rigid torque is uniform, θ(U) = U² (K_θ − U² δ I)⁻¹ d α, and its projection
    // on the first eigenvector v₁ = sin(iβ) is [U² v₁ᵀ d α / λ₁] / (1 − q/q_D) exactly (the issue
    // asks 0.5 %; the shooting solve holds it to 1e-8). The tip twist itself carries the higher
    // eigenvectors too and follows the law only approximately (printed).
    let c = case("goland", &["structure.x_cg=0.33"]);
    let p = problem(&c, Sst);
    let u_d = p.divergence_m_s.expect("divergence");
    let n = p.len();
    let beta = PI / (2.0 * n as f64 + 1.0);
    let v1: Vec<f64> = (1..=n).map(|i| (i as f64 * beta).sin()).collect();
    let alpha = 1f64.to_radians();
    let projection = |u: f64| {
        let r = p.solve(u, alpha).expect("static");
        (r.torsion.iter().zip(&v1).map(|(t, v)| t * v).sum::<f64>() / (u * u), r.tip_twist_rad() / (u * u))
    };
    let (rigid_projection, rigid_tip) = projection(1e-3 * u_d);
    for ratio in [0.3, 0.5, 0.7, 0.9] {
        let u = ratio * u_d;
        let law = 1.0 / (1.0 - ratio * ratio);
        let (proj, tip) = projection(u);
        // The reference point at 1e-3 U_D carries its own 1e-6 amplification: divide it out.
        let amplification = proj / (rigid_projection * (1.0 - 1e-6));
        assert_close(&format!("projection amplification at {ratio} U_D"), amplification, law, 1e-8);
        println!("tip-twist amplification at {ratio} U_D: {:.5} vs law {law:.5}", tip / (rigid_tip * (1.0 - 1e-6)));
    }
}

/// Independent dense assembly of the steady system in physical coordinates (§S2, §S3, §A2):
/// `K` from the springs, `Q = U² (A x + a α)` with `Q_φ = T_ζᵀ(l∘L)`, `Q_θ = −l∘x_AC∘L`,
/// `L_i = U² g_i (θ_i − φ_i tan Λ + α)`.
fn dense_system(chain: &BarChain, p: &StaticProblem) -> (DMatrix<f64>, DMatrix<f64>, DVector<f64>) {
    let n = chain.len();
    let mut k = DMatrix::zeros(2 * n, 2 * n);
    for (i, s) in chain.segments.iter().enumerate() {
        for (off, spring) in [(0, s.bending_spring), (n, s.torsion_spring)] {
            k[(off + i, off + i)] += spring;
            if i > 0 {
                k[(off + i - 1, off + i - 1)] += spring;
                k[(off + i, off + i - 1)] -= spring;
                k[(off + i - 1, off + i)] -= spring;
            }
        }
    }
    let mut t = DMatrix::zeros(n, n); // T_ζ
    for i in 0..n {
        for j in 0..i {
            t[(i, j)] = chain.segments[j].length;
        }
        t[(i, i)] = 0.5 * chain.segments[i].length;
    }
    // lift per U² per unit (φ, θ, α) on strip i, times l_i
    let mut lift_rows = DMatrix::zeros(n, 2 * n);
    let mut lift_alpha = DVector::zeros(n);
    for i in 0..n {
        let gl = p.lift_gain[i] * chain.segments[i].length;
        lift_rows[(i, i)] = -gl * p.tan_sweep;
        lift_rows[(i, n + i)] = gl;
        lift_alpha[i] = gl;
    }
    let mut force_map = DMatrix::zeros(2 * n, n);
    force_map.view_mut((0, 0), (n, n)).copy_from(&t.transpose());
    for i in 0..n {
        force_map[(n + i, i)] = -p.x_ac[i];
    }
    (k, &force_map * lift_rows, &force_map * lift_alpha)
}

#[test]
fn shooting_solve_equals_the_dense_physical_system_swept_wings_included() {
    // Second method: LU of the dense 2n × 2n system (n = 40 keeps it small) for swept-back and
    // swept-forward Goland wings, where bending and torsion couple through −φ tan Λ; and the
    // divergence from the dense pencil, U_D² = 1/ν for the largest real ν of K⁻¹A.
    for sweep in [0.0, 30.0, -20.0] {
        let c = case("goland", &["analysis.segments=40", &format!("wing.sweep_deg={sweep}")]);
        let p = problem(&c, Sst);
        let chain = BarChain::from_case(&c, 40);
        let (k, a, load) = dense_system(&chain, &p);
        let (u, alpha) = (80.0, 2f64.to_radians());
        let x = (&k - &a * (u * u)).lu().solve(&(load * (u * u * alpha))).expect("dense solve");
        let r = p.solve(u, alpha).expect("shooting solve");
        let shooting: Vec<f64> = r.bending_angles.iter().chain(&r.torsion).copied().collect();
        let scale = x.amax();
        for (s, d) in shooting.iter().zip(x.iter()) {
            assert!((s - d).abs() <= 1e-9 * scale, "sweep {sweep}: shooting {s} vs dense {d}");
        }
        let ka = k.clone().try_inverse().expect("K invertible") * &a;
        let nu = ka
            .complex_eigenvalues()
            .iter()
            .filter(|z| z.re > 0.0 && z.im.abs() <= 1e-9 * z.re)
            .map(|z| z.re)
            .fold(0.0, f64::max);
        match p.divergence_m_s {
            Some(u_d) => assert_close(&format!("sweep {sweep} divergence vs dense pencil"), u_d, 1.0 / nu.sqrt(), 1e-7),
            None => assert!(nu == 0.0 || 1.0 / nu.sqrt() > p.divergence_scan_limit_m_s, "dense pencil diverges at {}", 1.0 / nu.sqrt()),
        }
    }
}

#[test]
fn full_order_divergence_lies_below_the_three_mode_estimate() {
    // The 3-mode pencil is a Ritz approximation of the torsional divergence (§F2), so it lies
    // above the full-order value. Measured: Goland SST 251.70 vs 252.21 (modal; paper 253.9),
    // Pazy MST 100.18 vs 106.19 (modal; paper 104.5): the Pazy 1T mode, shaped by its tip
    // inertia, is a poor static shape.
    for (name, theory, full, modal) in [("goland", Sst, 251.70, 252.21), ("pazy", Mst, 100.18, 106.19)] {
        let c = case(name, &[]);
        let wing = WingModel::build(&c, theory).expect("wing");
        let u_full = problem(&c, theory).divergence_m_s.expect("full divergence");
        let u_modal = divergence_speed(&wing.model).expect("pencil").expect("modal divergence");
        assert_close(&format!("{name} full-order divergence"), u_full, full, 5e-4);
        assert_close(&format!("{name} 3-mode divergence"), u_modal, modal, 5e-4);
        assert!(u_full < u_modal);
    }
}

#[test]
fn speeds_at_or_beyond_divergence_are_refused_as_bad_input() {
    let c = case("pazy", &[]);
    let p = problem(&c, Mst);
    let u_d = p.divergence_m_s.expect("divergence");
    assert!(p.solve(0.999 * u_d, 0.01).is_ok());
    for u in [u_d, 1.2 * u_d] {
        match p.solve(u, 0.01) {
            Err(e @ Error::Invalid(_)) => {
                assert!(e.is_bad_input(), "{e}");
                assert!(e.to_string().contains("divergence"), "{e}");
            }
            other => panic!("expected refusal at {u}, got {:?}", other.map(|r| r.tip_twist_rad())),
        }
    }
}

#[test]
#[allow(clippy::needless_range_loop)] // index notation of §N
fn inertia_increments_follow_the_offset_formula() {
    // A straight (rigid-slope) deflection puts every segment on every extended axis: Δμ = 0.
    // For a kinked shape, Δμ_i must equal the geometric definition computed from positions
    // (offset = ζ_j − [w_i + (y_j − Y_i) φ_i]), and the increments telescope to the whole
    // outboard inertia about the root segment's axis.
    let c = case("pazy", &["analysis.segments=12"]);
    let chain = BarChain::from_case(&c, 12);
    let n = chain.len();
    let straight = vec![0.05; n];
    assert!(max_abs(&effective_inertia_increments(&chain, &straight, true)) < 1e-18);
    let phi: Vec<f64> = (0..n).map(|i| 0.02 * (i as f64 + 1.0).powf(1.3) - 0.003 * (i as f64).powi(2) / n as f64).collect();
    let zeta = chain.midpoint_deflection(&phi);
    let w = chain.joint_deflection(&phi);
    let outboard_joint = |i: usize| chain.segments[..=i].iter().map(|s| s.length).sum::<f64>();
    let about_axis = |i: usize, bodies: bool| {
        let mut sum = 0.0;
        for j in i + 1..n {
            let offset = zeta[j] - (w[i] + (chain.segments[j].y_mid - outboard_joint(i)) * phi[i]);
            sum += chain.segments[j].mass * chain.segments[j].length * offset * offset;
        }
        if bodies {
            for b in chain.bodies.iter().filter(|b| b.joint > i) {
                let offset = w[b.joint] - (w[i] + (outboard_joint(b.joint) - outboard_joint(i)) * phi[i]);
                sum += b.mass * offset * offset;
            }
        }
        sum
    };
    for bodies in [true, false] {
        let d = effective_inertia_increments(&chain, &phi, bodies);
        let scale = max_abs(&d);
        for i in 0..n {
            let want = about_axis(i, bodies) - if i + 1 < n { about_axis(i + 1, bodies) } else { 0.0 };
            assert!((d[i] - want).abs() <= 1e-10 * scale, "Δμ_{i}: {} vs {want}", d[i]);
        }
        assert_close("telescoping sum", d.iter().sum::<f64>(), about_axis(0, bodies), 1e-10);
    }
    assert_eq!(chain.bodies.len(), 1, "the Pazy tip body");
}

fn v9(method: Method, alpha_deg: f64, include_bodies: bool, basis: StaticBasis) -> (f64, f64, String) {
    let wing = WingModel::build(&case("pazy", &[]), Mst).expect("wing");
    let options = QuasiLinearOptions { alpha_rad: alpha_deg.to_radians(), include_bodies, static_basis: basis };
    let ql = QuasiLinear::new(&wing, options).expect("quasi-linear");
    let r = quasi_linear_flutter(&ql, method, &speeds(1.0, 120.0, 1.0)).expect("analysis");
    let f = r.stability.flutter().expect("flutter").clone();
    (f.speed_m_s, f.frequency_hz, f.mode)
}

#[test]
fn quasi_linear_flutter_at_zero_incidence_is_exactly_the_linear_v7() {
    // α = 0: no static deflection, Δμ = 0, identical chains, modes and models: the crossings
    // must be the linear analysis' to round-off (V7: p-k 66.82 m/s, SQU 60.75 m/s).
    let wing = WingModel::build(&case("pazy", &[]), Mst).expect("wing");
    let grid = speeds(1.0, 120.0, 1.0);
    for method in [Method::Pk, Method::SquP] {
        // Quasi-linear p-k takes its crossings from the lag-state branches on every requested
        // speed, as `ss` does; linear p-k follows them on the core's base grid and agrees with
        // `ss` to the crossing tolerance (tests/pk_lag_grid.rs).
        let same_grid = if method == Method::Pk { Method::LagStateP } else { method };
        let linear = analyse(&wing.model, same_grid, &grid).expect("linear");
        let ql = QuasiLinear::new(&wing, QuasiLinearOptions::default()).expect("quasi-linear");
        let quasi = quasi_linear_flutter(&ql, method, &grid).expect("quasi-linear analysis");
        let lin_on: Vec<_> = linear.crossings.iter().filter(|c| c.speed_m_s < 100.0).collect();
        assert_eq!(quasi.stability.crossings.len(), lin_on.len(), "{method:?}: crossings below the static divergence");
        for (q, l) in quasi.stability.crossings.iter().zip(lin_on) {
            assert_close(&format!("{method:?} {} {:?}", l.mode, l.kind), q.speed_m_s, l.speed_m_s, 1e-12);
            assert_close("frequency", q.frequency_hz, l.frequency_hz, 1e-12);
            assert_eq!((&q.mode, q.kind), (&l.mode, l.kind));
        }
    }
    let (u_pk, _, _) = v9(Method::Pk, 0.0, true, StaticBasis::Full);
    assert_close("V7 p-k", u_pk, 66.82, 5e-4);
}

#[test]
fn v9_pazy_quasi_linear_flutter_at_one_degree() {
    // Paper (V9): p-k 65.0 m/s / 32.7 Hz, SQU 59.6 / 34.2 (from V7 67.6 and 60.7: −3.8 %, −1.8 %).
    // barchain, §N as written (tip body in Δμ, full-order static response):
    //   p-k 61.60 / 32.81 (−5.2 % / +0.3 %), SQU 57.65 / 34.03 (−3.3 % / −0.5 %),
    // i.e. drops of −7.8 % and −5.1 % from barchain's own V7 (66.82, 60.75): the inertia effect
    // is about twice the paper's. Δμ grows with the square of the static deflection
    // (15 % of the span at the flutter speed here); the paper's smaller effect points at a
    // smaller static response or a different Δμ bookkeeping, which its text does not let us
    // pin down (tip body: −1.2 m/s of the drop, below; the modal static basis: +0.4 m/s).
    // Asserted: the values barchain reaches (0.3 %), the mode, and the frequencies to 2 %.
    let (u, f, mode) = v9(Method::Pk, 1.0, true, StaticBasis::Full);
    assert_close("V9 p-k speed (barchain)", u, 61.60, 0.003);
    assert_close("V9 p-k frequency vs paper", f, 32.7, 0.02);
    assert_eq!(mode, "1T");
    let (u, f, mode) = v9(Method::SquP, 1.0, true, StaticBasis::Full);
    assert_close("V9 SQU speed (barchain)", u, 57.65, 0.003);
    assert_close("V9 SQU frequency vs paper", f, 34.2, 0.02);
    assert_eq!(mode, "1T");
}

#[test]
fn v9_variants_tip_body_out_of_delta_mu_and_modal_static_response() {
    // The §N options the paper leaves open, measured: without the tip body p-k 62.76 / 32.94
    // (−3.4 % vs 65.0), SQU 58.44 / 34.17 (−1.9 % vs 59.6); with the static response in the 3
    // retained modes (tip body in) p-k 61.99, SQU 57.87.
    for (method, bodies, basis, want) in [
        (Method::Pk, false, StaticBasis::Full, 62.76),
        (Method::SquP, false, StaticBasis::Full, 58.44),
        (Method::Pk, true, StaticBasis::Modal, 61.99),
        (Method::SquP, true, StaticBasis::Modal, 57.87),
    ] {
        let (u, _, _) = v9(method, 1.0, bodies, basis);
        assert_close(&format!("V9 {method:?} bodies={bodies} {basis:?}"), u, want, 0.003);
    }
}

#[test]
fn quasi_linear_effect_is_even_in_alpha_and_lowers_the_torsion_wind_off_frequency() {
    // Δμ ∝ φ², so ±α give the same models; the wind-off 1T frequency falls monotonically with
    // speed (Figure 13) while the bending modes barely move (their inertia is not touched).
    let wing = WingModel::build(&case("pazy", &[]), Mst).expect("wing");
    let grid = speeds(5.0, 70.0, 5.0);
    let run = |alpha: f64| {
        let ql = QuasiLinear::new(&wing, QuasiLinearOptions { alpha_rad: alpha.to_radians(), ..Default::default() }).expect("ql");
        quasi_linear_flutter(&ql, Method::SquP, &grid).expect("analysis")
    };
    let (plus, minus) = (run(1.0), run(-1.0));
    assert_close("±α flutter", plus.stability.flutter().expect("f").speed_m_s, minus.stability.flutter().expect("f").speed_m_s, 1e-9);
    let series = |mode: &str| plus.wind_off.iter().filter(|w| w.mode == mode).map(|w| w.frequency_hz).collect::<Vec<f64>>();
    let torsion = series("1T");
    assert!(torsion.windows(2).all(|w| w[1] < w[0]), "1T wind-off must fall: {torsion:?}");
    assert!(torsion.last().copied().expect("1T") < 0.95 * wing.modes.info[2].frequency_hz);
    let bending = series("2B");
    assert!(bending.iter().all(|f| (f / wing.modes.info[1].frequency_hz - 1.0).abs() < 1e-3), "2B moved: {bending:?}");
}

fn barchain(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_barchain"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("barchain runs")
}

#[test]
fn static_command_prints_the_json_contract_and_refuses_speeds_beyond_divergence() {
    let out = barchain(&["static", "cases/pazy.toml", "--alpha", "1", "--aero", "mst", "--speeds", "20:60:20", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(v["case"], "Pazy wing");
    assert_eq!(v["alpha_deg"], 1.0);
    let speeds = v["speeds"].as_array().expect("speeds");
    assert_eq!(speeds.len(), 3);
    for key in ["speed_m_s", "tip_deflection_m", "tip_twist_deg", "y", "bending_m", "torsion_deg", "root_bending_moment_n_m"] {
        assert!(!speeds[0][key].is_null(), "missing {key}");
    }
    assert_eq!(speeds[2]["y"].as_array().expect("y").len(), 200);
    assert_close("divergence in JSON", v["divergence"]["speed_m_s"].as_f64().expect("divergence"), 100.18, 5e-4);
    let refused = barchain(&["static", "cases/pazy.toml", "--alpha", "1", "--aero", "mst", "--speeds", "90:110:10"]);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("divergence"));
}

#[test]
fn flutter_cli_needs_both_alpha_and_quasi_linear_and_reports_the_wind_off_frequencies() {
    let alone = barchain(&["flutter", "cases/pazy.toml", "--alpha", "1"]);
    assert_eq!(alone.status.code(), Some(2));
    let out = barchain(&[
        "flutter", "cases/pazy.toml", "--aero", "mst", "--flow", "squ", "--alpha", "1", "--quasi-linear", "--speeds", "1:80:1", "--json",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_close("CLI V9 SQU", v["flutter"]["speed_m_s"].as_f64().expect("flutter"), 57.65, 0.003);
    assert_eq!(v["quasi_linear"]["wind_off"].as_array().expect("wind-off").len(), 3 * 80);
}

#[test]
fn default_static_speeds_stop_at_nine_tenths_of_divergence_in_round_steps() {
    for (name, theory) in [("goland", Sst), ("loring", Sst), ("pazy", Mst)] {
        let p = problem(&case(name, &[]), theory);
        let u_d = p.divergence_m_s.expect("the benchmark wings diverge");
        let defaults = p.default_speeds();
        let (step, last) = (defaults.speeds[0], *defaults.speeds.last().expect("speeds"));
        let mantissa = step / 10f64.powf(step.log10().floor());
        assert!([1.0, 2.0, 5.0].iter().any(|m| (mantissa - m).abs() < 1e-9), "{name}: step {step} is not 1–2–5");
        assert!(defaults.speeds.windows(2).all(|w| (w[1] - w[0] - step).abs() <= 1e-9 * step), "{name}: uneven");
        assert!(last <= 0.9 * u_d && last > 0.9 * u_d - step, "{name}: last {last} vs 0.9 U_D = {}", 0.9 * u_d);
        assert!((5..=20).contains(&defaults.speeds.len()), "{name}: {} speeds", defaults.speeds.len());
        assert!(defaults.note.contains(&format!("{u_d:.1} m/s")), "{name}: {}", defaults.note);
    }
}

#[test]
fn deflections_beyond_a_tenth_of_the_span_are_warned_about() {
    // Loring, SST, α = 1°: its tip rises 8.1 % of the semi-span at 50 m/s and 12.1 % at 60 m/s
    // (printed by `barchain static cases/loring.toml --alpha 1`); the largest |w| is the tip's.
    let c = case("loring", &[]);
    let (p, span, alpha) = (problem(&c, Sst), c.wing.semi_span, 1f64.to_radians());
    let (inside, outside) = (p.solve(50.0, alpha).expect("static"), p.solve(60.0, alpha).expect("static"));
    assert_eq!(outside.max_deflection_m(), outside.tip_deflection_m());
    assert!((0.07..0.1).contains(&(inside.tip_deflection_m() / span)) && (0.1..0.13).contains(&(outside.tip_deflection_m() / span)));
    assert_eq!(linear_range_warning(std::slice::from_ref(&inside), span), None);
    let warning = linear_range_warning(&[inside, outside], span).expect("60 m/s is beyond 10 %");
    assert!(warning.contains("from 60.000 m/s") && warning.contains("10 % of the semi-span"), "{warning}");
}

#[test]
fn static_command_by_default_stops_short_of_divergence_and_says_so() {
    let out = barchain(&["static", "cases/loring.toml", "--alpha", "1", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let u_d = v["divergence"]["speed_m_s"].as_f64().expect("divergence");
    let speeds = v["speeds"].as_array().expect("speeds");
    let top = speeds.last().and_then(|s| s["speed_m_s"].as_f64()).expect("a speed");
    assert!(top <= 0.9 * u_d, "top {top} vs U_D {u_d}");
    assert!(v["speeds_note"].as_str().expect("note").contains("0.9 U_D"), "{}", v["speeds_note"]);
    assert!(v["warnings"][0].as_str().expect("warning").contains("10 % of the semi-span"), "{}", v["warnings"]);
    let given = barchain(&["static", "cases/loring.toml", "--alpha", "0.01", "--speeds", "10:20:10", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&given.stdout).expect("one JSON object");
    assert!(v["speeds_note"].is_null() && v["warnings"].as_array().is_some_and(|w| w.is_empty()), "{v}");
}
