//! The CPU screen (`barchain::screen`): the scaled state matrix against
//! `ModalModel::state_matrix`, the reduction rule, divergence against the steady stiffness
//! (§F2), and the GPU packing layout.

#[path = "eig_support/synthetic.rs"]
mod synthetic;

use barchain::eig;
use barchain::flutter::Flow;
use barchain::screen::{
    reference_frequency, screen_cpu, PackError, PackedModel, ScaledModel, ScreenPoint, MAX_STATE, OSCILLATORY_FRACTION,
};
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// [`ScreenPoint::from_scaled_eigenvalues`] of separate real and imaginary parts.
fn reduce(re: &[f64], im: &[f64], omega_ref: f64) -> ScreenPoint {
    ScreenPoint::from_scaled_eigenvalues(re.iter().copied().zip(im.iter().copied()), omega_ref)
}

#[test]
fn scaled_state_matrix_is_the_time_scaled_model_state_matrix() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for n_modes in [1, 2, 3, 6] {
        let model = synthetic::wing(&mut rng, n_modes);
        for flow in [Flow::Squ, Flow::Unsteady] {
            let scaled = ScaledModel::new(&model, flow).unwrap();
            let w = scaled.omega_ref_rad_s;
            assert_eq!(w, model.structure.frequencies_rad_s.iter().copied().fold(0.0, f64::max));
            assert_eq!(w, reference_frequency(&model));
            for u in [0.0, 17.0, 140.0] {
                let a = model.state_matrix(flow, u).unwrap();
                let size = a.nrows();
                assert_eq!(scaled.state_size(), size);
                // Â = D⁻¹ A D / ω_ref with D = diag(I, ω_ref I, I …).
                let d = |i: usize| if (n_modes..2 * n_modes).contains(&i) { w } else { 1.0 };
                let want = DMatrix::from_fn(size, size, |i, j| a[(i, j)] * d(j) / (d(i) * w));
                let got = scaled.state_matrix(u);
                // Same sums in another order and grouping (per power of U): 1e-12 of the
                // largest entry is ~5e3 ε.
                let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                let err = (&got - &want).abs().max();
                assert!(err <= 1e-12 * scale, "{n_modes} modes, {flow:?}, U = {u}: {err:e}");
            }
        }
    }
}

#[test]
fn screen_cpu_reduces_the_model_eigenvalues() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let model = synthetic::wing(&mut rng, 3);
    let speeds = synthetic::speeds(200.0, 20);
    for flow in [Flow::Squ, Flow::Unsteady] {
        let points = screen_cpu(&model, flow, &speeds);
        assert_eq!(points.len(), speeds.len());
        let w = ScaledModel::new(&model, flow).unwrap().omega_ref_rad_s;
        for (p, &u) in points.iter().zip(&speeds) {
            // Independent path: unscaled A(U), eigenvalues, then σ = s/ω_ref.
            let z = eig::eigenvalues(&model.state_matrix(flow, u).unwrap()).unwrap();
            let re: Vec<f64> = z.iter().map(|s| s.re / w).collect();
            let im: Vec<f64> = z.iter().map(|s| s.im / w).collect();
            let want = reduce(&re, &im, w);
            assert!(p.converged);
            // Well-separated simple roots of two similar matrices: 1e-9 relative to ω_ref.
            for (got, want) in [
                (p.max_oscillatory_real, want.max_oscillatory_real),
                (
                    p.oscillatory_frequency_hz * std::f64::consts::TAU,
                    want.oscillatory_frequency_hz * std::f64::consts::TAU,
                ),
                (p.max_real_root, want.max_real_root),
            ] {
                assert!(got == want || (got - want).abs() <= 1e-9 * w, "{flow:?}, U = {u}: {got} vs {want}");
            }
            assert!((p.min_damping_ratio - want.min_damping_ratio).abs() <= 1e-9, "{flow:?}, U = {u}");
        }
    }
}

#[test]
fn roots_are_oscillatory_only_above_the_imaginary_tolerance() {
    let w = 100.0;
    let tol = OSCILLATORY_FRACTION;
    // σ: a damped pair, an undamped slow "pair" below the tolerance (counts as real), a real root.
    let re = [-0.01, -0.01, 0.002, 0.002, -0.5];
    let im = [0.3, -0.3, 0.5 * tol, -0.5 * tol, 0.0];
    let p = reduce(&re, &im, w);
    assert!(p.converged);
    assert_eq!(p.max_oscillatory_real, -0.01 * w);
    assert_eq!(p.oscillatory_frequency_hz, 0.3 * w / std::f64::consts::TAU);
    assert_eq!(p.max_real_root, 0.002 * w);
    assert_eq!(p.max_real_part(), 0.002 * w);
    // Damping ratio −Re σ/|σ| of the only oscillatory pair.
    assert_eq!(p.min_damping_ratio, 0.01 / 0.01f64.hypot(0.3));
    // The largest real part wins within a class; its frequency is reported.
    let p = reduce(&[-0.2, -0.2, 0.1, 0.1], &[2.0 * tol, -2.0 * tol, 0.7, -0.7], w);
    assert_eq!(p.oscillatory_frequency_hz, 0.7 * w / std::f64::consts::TAU);
    assert_eq!(p.min_damping_ratio, -0.1 / 0.1f64.hypot(0.7));
    // The least damped root need not have the largest real part: a slow pair at −0.001 ± 0.01i
    // (damping ≈ 0.1) beside a fast one at −0.05 ± 1i (damping ≈ 0.05).
    let slow = reduce(&[-0.001, -0.001, -0.05, -0.05], &[0.01, -0.01, 1.0, -1.0], w);
    assert_eq!(slow.max_oscillatory_real, -0.001 * w);
    assert_eq!(slow.min_damping_ratio, 0.05 / 0.05f64.hypot(1.0));
}

#[test]
fn a_class_without_roots_reports_negative_infinity() {
    let p = reduce(&[-0.1, -0.1], &[1.0, -1.0], 10.0);
    assert_eq!(p.max_real_root, f64::NEG_INFINITY);
    let p = reduce(&[-0.1, 0.3], &[0.0, 0.0], 10.0);
    assert_eq!(p.max_oscillatory_real, f64::NEG_INFINITY);
    assert_eq!(p.oscillatory_frequency_hz, 0.0);
    assert_eq!(p.min_damping_ratio, f64::INFINITY);
}

#[test]
fn real_root_growth_changes_sign_at_the_steady_divergence_speed() {
    // §F2: divergence is det(K_s − U² K_2^c) = 0, independent of damping and of the lag
    // states (C(0) = 1); the screen must see a real root cross zero there, in both flows.
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let mut checked = 0;
    for _ in 0..20 {
        let model = synthetic::wing(&mut rng, 3);
        let Some(u_d) = synthetic::divergence_speed(&model) else { continue };
        for flow in [Flow::Squ, Flow::Unsteady] {
            let p = screen_cpu(&model, flow, &[0.999 * u_d, 1.001 * u_d]);
            assert!(p[0].max_real_root < 0.0, "{flow:?} below U_D = {u_d}: {:?}", p[0]);
            assert!(p[1].max_real_root > 0.0, "{flow:?} above U_D = {u_d}: {:?}", p[1]);
            checked += 1;
        }
    }
    assert!(checked >= 20, "only {checked} divergent wings");
}

#[test]
fn singular_mass_is_reported_and_screens_as_not_converged() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let mut model = synthetic::wing(&mut rng, 3);
    model.aero.mass = model.structure.mass.clone(); // M_s − M_0 = 0
    assert_eq!(ScaledModel::new(&model, Flow::Squ).unwrap_err(), PackError::SingularMass);
    let p = screen_cpu(&model, Flow::Squ, &[10.0, 20.0]);
    assert!(p.iter().all(|p| !p.converged && p.max_oscillatory_real.is_nan() && p.min_damping_ratio.is_nan()));
}

#[test]
fn packing_refuses_models_beyond_the_shader_arrays() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let six = synthetic::wing(&mut rng, 6);
    assert_eq!(PackedModel::new(&six, Flow::Unsteady).unwrap().state_size(), MAX_STATE);
    let mut three_poles = six.clone();
    three_poles.aero.lift_deficiency.weights.push(0.01);
    three_poles.aero.lift_deficiency.poles.push(1.0);
    assert_eq!(
        PackedModel::new(&three_poles, Flow::Unsteady).unwrap_err(),
        PackError::TooLarge { n_modes: 6, n_poles: 3 }
    );
    // SQU ignores the lag poles: 12 states fit.
    assert!(PackedModel::new(&three_poles, Flow::Squ).is_ok());
    let seven = synthetic::wing(&mut rng, 7);
    assert!(matches!(PackedModel::new(&seven, Flow::Squ), Err(PackError::TooLarge { n_modes: 7, .. })));
}

#[test]
fn packed_model_holds_the_scaled_blocks_in_f32() {
    let mut rng = ChaCha8Rng::seed_from_u64(16);
    let model = synthetic::wing(&mut rng, 3);
    let scaled = ScaledModel::new(&model, Flow::Unsteady).unwrap();
    let packed = PackedModel::from_scaled(&scaled).unwrap();
    assert_eq!((packed.n_modes, packed.n_poles), (3, 2));
    assert_eq!(packed.omega_ref_rad_s, scaled.omega_ref_rad_s as f32);
    assert_eq!(packed.lag_rate_per_speed, scaled.lag_rate_per_speed as f32);
    for i in 0..3 {
        for j in 0..3 {
            assert_eq!(packed.displacement_u0[i][j], scaled.displacement_u0[(i, j)] as f32);
            assert_eq!(packed.velocity_u1[i][j], scaled.velocity_u1[(i, j)] as f32);
            assert_eq!(packed.lag_coupling_u2[1][i][j], scaled.lag_coupling_u2[1][(i, j)] as f32);
        }
    }
    // Padding stays zero (the shader never reads it, but the bytes are deterministic).
    assert_eq!(packed.displacement_u2[3], [0.0; 6]);
    assert_eq!(packed.lag_coupling_u2[2], [[0.0; 6]; 6]);
    assert_eq!(packed.pole_positions[2..], [0.0, 0.0]);
}

#[test]
fn packed_model_layout_matches_the_wgsl_struct() {
    use std::mem::{offset_of, size_of};
    // WGSL storage layout of `struct PackedModel` (shaders/screen.wgsl): 4-byte scalars and
    // arrays of f32 with stride 4, no padding.
    assert_eq!(offset_of!(PackedModel, omega_ref_rad_s), 8);
    assert_eq!(offset_of!(PackedModel, pole_positions), 16);
    assert_eq!(offset_of!(PackedModel, displacement_u0), 32);
    assert_eq!(offset_of!(PackedModel, displacement_u2), 32 + 144);
    assert_eq!(offset_of!(PackedModel, velocity_u0), 32 + 2 * 144);
    assert_eq!(offset_of!(PackedModel, velocity_u1), 32 + 3 * 144);
    assert_eq!(offset_of!(PackedModel, lag_coupling_u2), 32 + 4 * 144);
    assert_eq!(size_of::<PackedModel>(), 32 + 8 * 144);
    let wgsl = include_str!("../shaders/screen.wgsl");
    for field in [
        "n_modes: u32,",
        "n_poles: u32,",
        "omega_ref_rad_s: f32,",
        "lag_rate_per_speed: f32,",
        "pole_positions: array<f32, 4>,",
        "displacement_u0: array<f32, 36>,",
        "displacement_u2: array<f32, 36>,",
        "velocity_u0: array<f32, 36>,",
        "velocity_u1: array<f32, 36>,",
        "lag_coupling_u2: array<f32, 144>,",
    ] {
        assert!(wgsl.contains(field), "shader struct lacks `{field}`");
    }
    assert!(wgsl.contains(&format!("const OSCILLATORY_FRACTION: f32 = {OSCILLATORY_FRACTION:e};")));
}

#[test]
fn screen_until_stops_after_the_first_stopping_point_and_resumes_to_the_full_screen() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let model = synthetic::wing(&mut rng, 3);
    let speeds = synthetic::speeds(300.0, 30);
    let scaled = ScaledModel::new(&model, Flow::Unsteady).unwrap();
    let full = scaled.screen(&speeds);
    let stop_at = 11;
    let mut points = Vec::new();
    let done = scaled.screen_until(&speeds, &mut points, |p| *p == full[stop_at]);
    assert_eq!(done, stop_at + 1);
    let rest = scaled.screen_until(&speeds[done..], &mut points, |_| false);
    assert_eq!(rest, speeds.len() - done);
    assert_eq!(points, full);
}
