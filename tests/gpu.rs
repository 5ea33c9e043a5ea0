//! The WGSL kernel (`shaders/screen.wgsl`, f32) against the f64 kernel (`barchain::eig`) and
//! the CPU screen, on a software adapter when no hardware one exists.
//!
//! Without any adapter these tests print a notice and pass, unless `BARCHAIN_REQUIRE_GPU=1`,
//! when they fail.
//!
//! # Tolerance
//! QR is normwise backward stable: the f32 kernel returns the exact eigenvalues of `A + E`
//! with `‖E‖ ≲ n ε₃₂ ‖A‖` (input rounding to f32 and the shader's f32 assembly of `Â(U)`
//! included). A simple eigenvalue then moves by at most `κ_i ‖E‖` (`κ_i` its condition
//! number, measured in f64 from left and right eigenvectors); an eigenvalue of a defective or
//! nearly defective pair only by `~ (‖E‖ ‖A‖)^{1/2}` (√ε-conditioned). Each eigenvalue gets
//! `tol_i = min(K_SIMPLE n ε₃₂ ‖A‖_F κ_i, K_DEFECTIVE (n ε₃₂)^{1/2} ‖A‖_F)`; the constants
//! are this bound's slack, chosen from the worst ratios measured (printed by each test).

#![cfg(feature = "gpu")]

#[path = "eig_support/spectra.rs"]
mod spectra;
#[path = "eig_support/synthetic.rs"]
mod synthetic;

use std::sync::{Mutex, MutexGuard, OnceLock};

use barchain::eig;
use barchain::flutter::{Flow, ModalModel};
use barchain::gpu::GpuScreen;
use barchain::screen::{screen_cpu, PackedModel, ScaledModel, ScreenPoint, OSCILLATORY_FRACTION};
use nalgebra::{Complex, DMatrix};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spectra::{condition_numbers, match_spectra};

const EPS32: f64 = f32::EPSILON as f64;
/// Slack of the first-order bound: measured worst `error / (n ε₃₂ ‖A‖_F κ_i)` = 1.8 (3×3
/// random), 0.8 (6×6 p-method), 0.25 (12×12 lag-state).
const K_SIMPLE: f64 = 4.0;
/// Slack of the √ bound: measured worst `error / ((n ε₃₂)^{1/2} ‖A‖_F)` = 0.32, at flutter
/// coalescence (defective); ≤ 0.002 elsewhere.
const K_DEFECTIVE: f64 = 1.0;

static GPU: OnceLock<Option<Mutex<GpuScreen>>> = OnceLock::new();

/// The shared test device (software adapters allowed), or `None` with a notice. Tests hold it
/// one at a time: a software adapter uses every core anyway, and wgpu's OpenGL backend (the
/// fallback without Vulkan) does not take concurrent devices.
fn gpu() -> Option<MutexGuard<'static, GpuScreen>> {
    let gpu = GPU.get_or_init(|| GpuScreen::new(true).expect("an adapter exists but cannot be used").map(Mutex::new));
    match gpu {
        Some(g) => Some(g.lock().unwrap_or_else(|poisoned| poisoned.into_inner())),
        None if std::env::var("BARCHAIN_REQUIRE_GPU").as_deref() == Ok("1") => {
            panic!("BARCHAIN_REQUIRE_GPU=1 but no GPU adapter (not even a software one) was found")
        }
        None => {
            eprintln!("notice: no GPU adapter found (install mesa-vulkan-drivers for llvmpipe); GPU test skipped");
            None
        }
    }
}

/// Per-eigenvalue tolerances of the f32 kernel for `a` (see the module docs).
fn tolerances(a: &DMatrix<f64>, values: &[Complex<f64>]) -> Vec<f64> {
    let n = a.nrows() as f64;
    let norm = a.norm();
    condition_numbers(a, values)
        .into_iter()
        .map(|kappa| (K_SIMPLE * n * EPS32 * norm * kappa).min(K_DEFECTIVE * (n * EPS32).sqrt() * norm))
        .collect()
}

/// f64 spectrum and tolerances of one matrix.
struct Reference {
    values: Vec<Complex<f64>>,
    tol: Vec<f64>,
}

impl Reference {
    fn new(a: &DMatrix<f64>) -> Self {
        let values = eig::eigenvalues(a).expect("f64 kernel converges");
        let tol = tolerances(a, &values);
        Reference { values, tol }
    }
}

fn row_major_f32(a: &DMatrix<f64>) -> Vec<f32> {
    a.transpose().iter().map(|&v| v as f32).collect()
}

/// Runs a batch of same-size matrices through the GPU kernel; returns the worst
/// `error / tol` and checks every matrix converged.
fn gpu_vs_f64(gpu: &GpuScreen, matrices: &[DMatrix<f64>]) -> f64 {
    let n = matrices[0].nrows();
    let batch: Vec<f32> = matrices.iter().flat_map(row_major_f32).collect();
    let got = gpu.eigenvalues(&batch, n).expect("GPU eigenvalues");
    assert_eq!(got.converged.len(), matrices.len());
    let mut worst = 0.0f64;
    for (k, a) in matrices.iter().enumerate() {
        assert!(got.converged[k], "GPU kernel did not converge on matrix {k} ({n}×{n})");
        let reference = Reference::new(a);
        let values: Vec<Complex<f64>> =
            (0..n).map(|i| Complex::new(f64::from(got.re[k * n + i]), f64::from(got.im[k * n + i]))).collect();
        for (i, j, d) in match_spectra(&reference.values, &values) {
            let ratio = d / reference.tol[i];
            worst = worst.max(ratio);
            assert!(
                ratio <= 1.0,
                "{n}×{n} matrix {k}: f64 {} vs f32 {}: error {d:e} > tol {:e}",
                reference.values[i],
                values[j],
                reference.tol[i]
            );
        }
    }
    worst
}

#[test]
fn the_adapter_is_reported() {
    let Some(gpu) = gpu() else { return };
    println!("adapter: {} (software: {})", gpu.adapter_summary(), gpu.is_software());
    assert!(!gpu.adapter_name().is_empty());
}

#[test]
fn random_matrices_match_the_f64_kernel() {
    let Some(gpu) = gpu() else { return };
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut total = 0;
    for (n, count) in
        [(1, 100), (2, 200), (3, 200), (4, 200), (5, 300), (6, 3500), (8, 500), (12, 3000), (18, 1000), (24, 1000)]
    {
        let matrices: Vec<DMatrix<f64>> =
            (0..count).map(|_| DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0))).collect();
        let worst = gpu_vs_f64(&gpu, &matrices);
        println!("random {n}×{n}: {count} matrices, worst error/tol = {worst:.3}");
        total += count;
    }
    assert!(total >= 10_000);
}

/// Speeds for one wing and flow: up to 30 % past its first instability (flutter or
/// divergence, found by the f64 screen), plus a few points hugging the divergence speed, where
/// a real root passes through a double (defective) root at zero.
fn test_speeds(model: &ModalModel, flow: Flow, count: usize) -> Vec<f64> {
    let u_d = synthetic::divergence_speed(model).expect("synthetic wings diverge");
    let scan = synthetic::speeds(1.5 * u_d, 300);
    let points = screen_cpu(model, flow, &scan);
    let u_first = scan.iter().zip(&points).find(|(_, p)| p.max_real_part() > 0.0).map_or(1.5 * u_d, |(u, _)| *u);
    let mut speeds = synthetic::speeds(1.3 * u_first, count);
    speeds.extend([1e-4, 1e-6, 0.0, -1e-6, -1e-4].map(|d| u_d * (1.0 + d)));
    speeds
}

/// Speed where two undamped modes coalesce into flutter (SQU without velocity terms: the
/// state matrix is defective there), by bisection on "some σ² is complex".
fn coalescence_speed(model: &ModalModel) -> Option<f64> {
    let scaled = ScaledModel::new(model, Flow::Squ).ok()?;
    let coalesced = |u: f64| {
        let p = &scaled.displacement_u0 + &scaled.displacement_u2 * (u * u);
        eig::eigenvalues(&p).unwrap().iter().any(|z| z.im.abs() > 1e-9 * z.norm())
    };
    let u_d = synthetic::divergence_speed(model)?;
    let (mut lo, mut hi) = (0.0, 2.0 * u_d);
    if !coalesced(hi) {
        return None;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if coalesced(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// The realistic set: wings of 3 modes (most), 2, 4 and 6 modes in both flows, and undamped
/// wings at their flutter coalescence. Returns `(model, flow, speeds)`.
fn realistic_cases() -> Vec<(ModalModel, Flow, Vec<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    let mut cases = Vec::new();
    for (n_modes, wings) in [(3, 70), (2, 10), (4, 10), (6, 10)] {
        for _ in 0..wings {
            let model = synthetic::wing(&mut rng, n_modes);
            for flow in [Flow::Squ, Flow::Unsteady] {
                let speeds = test_speeds(&model, flow, 45);
                cases.push((model.clone(), flow, speeds));
            }
        }
    }
    let mut coalescent = 0;
    while coalescent < 40 {
        let model = synthetic::wing_with(&mut rng, 3, false);
        let Some(u_c) = coalescence_speed(&model) else { continue };
        let speeds: Vec<f64> = [-1e-2, -1e-3, -1e-4, -1e-5, -1e-6, 0.0, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2]
            .iter()
            .map(|d| u_c * (1.0 + d))
            .collect();
        cases.push((model, Flow::Squ, speeds));
        coalescent += 1;
    }
    cases
}

fn realistic() -> &'static [(ModalModel, Flow, Vec<f64>)] {
    static CASES: OnceLock<Vec<(ModalModel, Flow, Vec<f64>)>> = OnceLock::new();
    CASES.get_or_init(realistic_cases)
}

#[test]
fn realistic_state_matrices_match_the_f64_kernel() {
    let Some(gpu) = gpu() else { return };
    let mut by_size: std::collections::BTreeMap<usize, Vec<DMatrix<f64>>> = Default::default();
    for (model, flow, speeds) in realistic() {
        let scaled = ScaledModel::new(model, *flow).unwrap();
        for &u in speeds {
            by_size.entry(scaled.state_size()).or_default().push(scaled.state_matrix(u));
        }
    }
    let mut total = 0;
    for (n, matrices) in &by_size {
        let worst = gpu_vs_f64(&gpu, matrices);
        println!("p-method {n}×{n}: {} matrices, worst error/tol = {worst:.3}", matrices.len());
        total += matrices.len();
    }
    assert!(total >= 10_000, "{total}");
}

/// Counters of the screen-point comparison.
#[derive(Default)]
struct PointStats {
    points: usize,
    /// Points where every root's class (oscillatory or real) is certain within its tolerance.
    certain: usize,
    frequencies: usize,
}

/// A root `σ` (scaled units) with its tolerance.
type Root = (Complex<f64>, f64);

/// Whether a root can be / surely is oscillatory on the GPU (`|Im σ| > OSCILLATORY_FRACTION`
/// after an error of at most its tolerance).
fn maybe_oscillatory(r: &Root) -> bool {
    r.0.im.abs() + r.1 > OSCILLATORY_FRACTION
}
fn surely_oscillatory(r: &Root) -> bool {
    r.0.im.abs() - r.1 > OSCILLATORY_FRACTION
}

/// The GPU's class maximum `got` [1/s] must lie in `[max over the roots surely in the class of
/// (re − tol), max over the roots possibly in it of (re + tol)]`; −∞ (class empty on the GPU)
/// only when no root is surely in it.
fn check_class_max(got: f64, possible: &[&Root], sure: &[&Root], w: f64, what: &str) {
    if got == f64::NEG_INFINITY {
        assert!(sure.is_empty(), "{what}: GPU found no root of a class that has {}", sure.len());
        return;
    }
    assert!(!possible.is_empty(), "{what}: GPU reports {got} for a class without roots");
    let got = got / w;
    // The shader scales by ω_ref in f32: one more rounding of the result.
    let slack = 2.0 * EPS32 * got.abs();
    let lo = sure.iter().map(|(z, tol)| z.re - tol).fold(f64::NEG_INFINITY, f64::max);
    let hi = possible.iter().map(|(z, tol)| z.re + tol).fold(f64::NEG_INFINITY, f64::max);
    assert!(got >= lo - slack && got <= hi + slack, "{what}: {got} outside [{lo}, {hi}]");
}

/// The GPU's least damping ratio must lie in `[min over possible (ζ − δ), min over sure
/// (ζ + δ)]` with `ζ = −Re σ/|σ|` and `δ = tol/|σ|` (the gradient of ζ has norm `≤ 1/|σ|`);
/// `+∞` only when no root is surely oscillatory.
fn check_min_damping(got: f64, possible: &[&Root], sure: &[&Root], what: &str) {
    if got == f64::INFINITY {
        assert!(sure.is_empty(), "{what}: GPU found no oscillatory root");
        return;
    }
    let zeta = |(z, tol): &Root| (-z.re / z.norm(), tol / z.norm());
    let lo = possible.iter().map(|r| zeta(r)).map(|(d, e)| d - e).fold(f64::INFINITY, f64::min);
    let hi = sure.iter().map(|r| zeta(r)).map(|(d, e)| d + e).fold(f64::INFINITY, f64::min);
    let slack = 4.0 * EPS32;
    assert!(got >= lo - slack && got <= hi + slack, "{what}: {got} outside [{lo}, {hi}]");
}

/// Checks a GPU point against the f64 spectrum `σ` of the same scaled matrix: both class
/// maxima and the least damping ratio always; the frequency where the top oscillatory root is
/// unambiguous.
fn check_point(stats: &mut PointStats, got: &ScreenPoint, reference: &Reference, w: f64, what: &str) {
    stats.points += 1;
    assert!(got.converged, "{what}: GPU did not converge");
    let roots: Vec<Root> = reference.values.iter().copied().zip(reference.tol.iter().copied()).collect();
    let osc_possible: Vec<&Root> = roots.iter().filter(|r| maybe_oscillatory(r)).collect();
    let osc_sure: Vec<&Root> = roots.iter().filter(|r| surely_oscillatory(r)).collect();
    let real_possible: Vec<&Root> = roots.iter().filter(|r| !surely_oscillatory(r)).collect();
    let real_sure: Vec<&Root> = roots.iter().filter(|r| !maybe_oscillatory(r)).collect();
    check_class_max(got.max_oscillatory_real, &osc_possible, &osc_sure, w, &format!("{what} oscillatory"));
    check_class_max(got.max_real_root, &real_possible, &real_sure, w, &format!("{what} real"));
    check_min_damping(got.min_damping_ratio, &osc_possible, &osc_sure, &format!("{what} damping"));
    if osc_possible.len() == osc_sure.len() {
        stats.certain += 1;
    }
    // Frequency: the top sure oscillatory root must beat every other candidate (one member
    // per conjugate pair; possibly-oscillatory real roots compete too).
    let Some(top) = osc_sure.iter().filter(|r| r.0.im > 0.0).max_by(|a, b| a.0.re.total_cmp(&b.0.re)) else { return };
    let clear = osc_possible
        .iter()
        .filter(|r| r.0.im >= 0.0 && !std::ptr::eq(**r, *top))
        .all(|(z, t)| top.0.re - top.1 > z.re + t);
    if clear {
        stats.frequencies += 1;
        let got_im = got.oscillatory_frequency_hz * std::f64::consts::TAU / w;
        let slack = 2.0 * EPS32 * got_im;
        assert!((got_im - top.0.im).abs() <= top.1 + slack, "{what}: frequency {got_im} vs {} ± {}", top.0.im, top.1);
    }
}

#[test]
fn screen_points_match_the_f64_spectrum_and_the_cpu_screen() {
    let Some(gpu) = gpu() else { return };
    let mut stats = PointStats::default();
    let mut agree_with_cpu = 0;
    for (case, (model, flow, speeds)) in realistic().iter().enumerate() {
        let packed = PackedModel::new(model, *flow).unwrap();
        let got = gpu.screen(&[packed], speeds).expect("GPU screen");
        let cpu = screen_cpu(model, *flow, speeds);
        let scaled = ScaledModel::new(model, *flow).unwrap();
        let w = scaled.omega_ref_rad_s;
        for ((&u, g), c) in speeds.iter().zip(&got).zip(&cpu) {
            let reference = Reference::new(&scaled.state_matrix(u));
            let what = format!("case {case} {flow:?} U = {u}");
            check_point(&mut stats, g, &reference, w, &what);
            // The CPU screen is the f64 reduction of that same spectrum, so it passes the same
            // check with zero error; count where GPU and CPU agree to 1e-4 ω_ref as well.
            check_point(&mut PointStats::default(), c, &reference, w, &format!("{what} (CPU)"));
            let close = |a: f64, b: f64| a == b || (a - b).abs() <= 1e-4 * w;
            if close(g.max_oscillatory_real, c.max_oscillatory_real) && close(g.max_real_root, c.max_real_root) {
                agree_with_cpu += 1;
            }
        }
    }
    println!(
        "screen points: {}, classes certain {}, frequency compared {}, GPU = CPU to 1e-4 ω_ref: {}",
        stats.points, stats.certain, stats.frequencies, agree_with_cpu
    );
    assert!(stats.points >= 10_000, "{}", stats.points);
    // Not vacuous: most frequencies are pinned down.
    assert!(stats.frequencies as f64 >= 0.5 * stats.points as f64, "{}", stats.frequencies);
}

#[test]
fn many_designs_in_one_call_are_indexed_design_major_and_tiling_changes_nothing() {
    let Some(mut gpu) = gpu() else { return };
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let models: Vec<ModalModel> = (0..40).map(|_| synthetic::wing(&mut rng, 3)).collect();
    let packed: Vec<PackedModel> = models.iter().map(|m| PackedModel::new(m, Flow::Unsteady).unwrap()).collect();
    let speeds = synthetic::speeds(250.0, 37);
    let together = gpu.screen(&packed, &speeds).unwrap();
    assert_eq!(together.len(), models.len() * speeds.len());
    for (d, p) in packed.iter().enumerate() {
        let alone = gpu.screen(std::slice::from_ref(p), &speeds).unwrap();
        assert_eq!(&together[d * speeds.len()..(d + 1) * speeds.len()], &alone[..], "design {d}");
    }
    // Forced tiling: 100 invocations per dispatch → 2 designs per chunk, 20 submissions.
    gpu.set_max_invocations_per_dispatch(100);
    let tiled = gpu.screen(&packed, &speeds);
    // A single design's speeds exceed the cap: still one design per dispatch.
    gpu.set_max_invocations_per_dispatch(1);
    let one_by_one = gpu.screen(&packed[..3], &speeds);
    gpu.set_max_invocations_per_dispatch(barchain::gpu::DEFAULT_MAX_INVOCATIONS_PER_DISPATCH);
    assert_eq!(tiled.unwrap(), together);
    assert_eq!(one_by_one.unwrap(), together[..3 * speeds.len()]);
}

#[test]
fn empty_and_non_finite_requests_are_handled() {
    let Some(gpu) = gpu() else { return };
    assert!(gpu.screen(&[], &[10.0]).unwrap().is_empty());
    let mut rng = ChaCha8Rng::seed_from_u64(24);
    let packed = PackedModel::new(&synthetic::wing(&mut rng, 3), Flow::Squ).unwrap();
    assert!(gpu.screen(&[packed], &[]).unwrap().is_empty());
    let mut m = vec![1.0f32; 9];
    m[4] = f32::NAN;
    let out = gpu.eigenvalues(&m, 3).unwrap();
    assert_eq!(out.converged, vec![false]);
    assert!(gpu.eigenvalues(&m, 25).is_err());
    assert!(gpu.eigenvalues(&m[..8], 3).is_err());
}
