//! The f64 eigenvalue kernel (`barchain::eig`) against independent references: matrices of
//! known spectrum `P D P⁻¹`, companion matrices of known polynomials, Jordan blocks and
//! near-coalescent pairs, nalgebra's capped Schur form on random and p-method matrices.
//!
//! Tolerances are backward-stable bounds: a simple eigenvalue moves by at most
//! `κ_λ · c n ε ‖A‖` (`κ_λ` its condition number, `c` a small constant); one of a defective
//! (Jordan) pair by `~ (ε ‖A‖²)^{1/2}`.

#[path = "eig_support/spectra.rs"]
mod spectra;
#[path = "eig_support/synthetic.rs"]
mod synthetic;

use barchain::eig::{self, EigError};
use barchain::flutter::Flow;
use nalgebra::{Complex, DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spectra::*;

const EPS: f64 = f64::EPSILON;

fn row_major(a: &DMatrix<f64>) -> Vec<f64> {
    a.transpose().as_slice().to_vec()
}

fn max_abs(a: &DMatrix<f64>) -> f64 {
    a.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

#[test]
fn known_spectra_of_well_conditioned_similarities_are_recovered() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut worst = 0.0f64;
    for n in 1..=24 {
        for _ in 0..20 {
            let spectrum = random_spectrum(&mut rng, n, 2.0);
            let p = conditioned_basis(&mut rng, n, 2.0); // κ(P) ≤ 4
            let a = &p * real_block_diagonal(&spectrum) * p.clone().try_inverse().unwrap();
            let got = eig::eigenvalues(&a).unwrap();
            let err = spectrum_distance(&got, &expand_pairs(&spectrum));
            // κ_λ ≤ κ(P) = 4; c = 16 covers the accumulated Householder/QR rounding (the
            // measured worst case is ~5 % of this bound).
            let bound = 4.0 * 16.0 * n as f64 * EPS * max_abs(&a).max(1.0);
            worst = worst.max(err / bound);
            assert!(err <= bound, "n = {n}: error {err:e} > {bound:e}");
        }
    }
    println!("worst error / bound = {worst:.3}");
}

#[test]
fn companion_matrices_give_the_roots_of_their_polynomial() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for degree in 2..=10 {
        for _ in 0..20 {
            let roots = random_spectrum(&mut rng, degree, 1.0);
            let a = companion(&roots);
            let got = eig::eigenvalues(&a).unwrap();
            let want = expand_pairs(&roots);
            // Companion matrices are far from normal (root condition numbers grow like the
            // coefficient size / root separation); 1e-9 ≈ 5e6 ε for degree ≤ 10 with roots in
            // the unit disc (measured worst: 9e-12).
            for (i, j, d) in match_spectra(&got, &want) {
                assert!(d <= 1e-9, "degree {degree}: root {} vs {}: {d:e}", got[i], want[j]);
            }
        }
    }
}

#[test]
fn cyclic_permutation_needs_and_gets_exceptional_shifts() {
    // The cyclic shift has all |λ| = 1 and makes the standard Francis shifts stall: it only
    // converges through the exceptional shifts.
    for n in [3, 6, 12, 24] {
        let a = DMatrix::from_fn(n, n, |i, j| if i == (j + 1) % n { 1.0 } else { 0.0 });
        let got = eig::eigenvalues(&a).unwrap();
        let want: Vec<Complex<f64>> =
            (0..n).map(|k| Complex::from_polar(1.0, std::f64::consts::TAU * k as f64 / n as f64)).collect();
        let err = spectrum_distance(&got, &want);
        assert!(err <= 1e-12, "n = {n}: {err:e}");
    }
}

#[test]
fn defective_jordan_pairs_are_found_to_sqrt_epsilon_with_exact_mean() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for n in [2, 6, 12, 24] {
        for _ in 0..20 {
            let lambda = rng.gen_range(-1.0..1.0);
            let mut d = real_block_diagonal(&random_spectrum(&mut rng, n - 2, 1.0));
            d = d.resize(n, n, 0.0);
            d[(n - 2, n - 2)] = lambda;
            d[(n - 1, n - 1)] = lambda;
            d[(n - 2, n - 1)] = 1.0; // Jordan block J₂(λ)
            let p = conditioned_basis(&mut rng, n, 1.5);
            let a = &p * d * p.clone().try_inverse().unwrap();
            let got = eig::eigenvalues(&a).unwrap();
            // The two eigenvalues nearest λ.
            let mut near: Vec<Complex<f64>> = got.clone();
            near.sort_by(|x, y| (x - lambda).norm().total_cmp(&(y - lambda).norm()));
            let scale = max_abs(&a).max(1.0);
            // A perturbation δ = c n ε ‖A‖ of J₂ splits λ by √(δ·‖J‖): with c n ≤ 400 that is
            // ≤ 3e-7 ‖A‖ (measured worst 2.2e-8 ≈ √ε); the pair's mean is as well conditioned
            // as a simple eigenvalue: 1e-13 ≈ 450 ε (measured worst 1.1e-15).
            for z in &near[..2] {
                assert!((z - lambda).norm() <= 3e-7 * scale, "n = {n}: {z} vs {lambda}");
            }
            let mean = (near[0] + near[1]) / 2.0;
            assert!((mean - lambda).norm() <= 1e-13 * scale, "n = {n}: mean {mean} vs {lambda}");
        }
    }
}

#[test]
fn near_coalescent_complex_pair_keeps_its_small_splitting() {
    // [[a, δ], [−δ, a]] inside an orthogonal similarity: eigenvalues a ± iδ, condition 1
    // (normal), so even δ = 1e-8 is resolved to ~ε.
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for delta in [1e-2, 1e-5, 1e-8] {
        for n in [4, 12, 24] {
            let mut spectrum = random_spectrum(&mut rng, n - 2, 1.0);
            spectrum.push(Complex::new(0.3, delta));
            let q = conditioned_basis(&mut rng, n, 1.0);
            let a = &q * real_block_diagonal(&spectrum) * q.transpose();
            let got = eig::eigenvalues(&a).unwrap();
            let err = spectrum_distance(&got, &expand_pairs(&spectrum));
            assert!(err <= 1e3 * EPS, "δ = {delta:e}, n = {n}: {err:e}");
        }
    }
}

#[test]
fn random_matrices_match_the_capped_nalgebra_schur_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut compared = 0;
    for n in 1..=24 {
        for _ in 0..40 {
            let a = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
            let got = eig::eigenvalues(&a).unwrap();
            let want = reference_eigenvalues(&a);
            // Both are backward stable; random matrices' eigenvalue condition numbers are
            // modest (≲ 1e3 here), so 1e-11 ‖A‖ ≈ 5e4 ε ‖A‖ (measured worst 7e-14).
            let err = spectrum_distance(&got, &want);
            assert!(err <= 1e-11 * max_abs(&a).max(1.0), "n = {n}: {err:e}");
            compared += 1;
        }
    }
    assert_eq!(compared, 24 * 40);
}

#[test]
fn badly_scaled_matrices_are_balanced_without_losing_accuracy() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    for n in [6, 12, 24] {
        let spectrum = random_spectrum(&mut rng, n, 1.0);
        let p = conditioned_basis(&mut rng, n, 1.5);
        let a = &p * real_block_diagonal(&spectrum) * p.clone().try_inverse().unwrap();
        // D A D⁻¹ with D spanning 1e±6: same eigenvalues, norm ~1e12 larger unbalanced.
        let d: Vec<f64> = (0..n).map(|_| 10f64.powf(rng.gen_range(-6.0..6.0))).collect();
        let scaled = DMatrix::from_fn(n, n, |i, j| d[i] * a[(i, j)] / d[j]);
        let got = eig::eigenvalues(&scaled).unwrap();
        let err = spectrum_distance(&got, &expand_pairs(&spectrum));
        // Balancing recovers a norm within a small factor of ‖A‖ = O(1).
        assert!(err <= 1e-10, "n = {n}: {err:e}");
    }
}

#[test]
fn p_method_state_matrices_match_the_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for n_modes in [2, 3, 4, 6] {
        for _ in 0..10 {
            let model = synthetic::wing(&mut rng, n_modes);
            let u_d = synthetic::divergence_speed(&model).unwrap_or(300.0);
            for flow in [Flow::Squ, Flow::Unsteady] {
                for u in synthetic::speeds(1.5 * u_d, 12) {
                    let a = model.state_matrix(flow, u).unwrap();
                    let got = eig::eigenvalues(&a).unwrap();
                    let want = reference_eigenvalues(&a);
                    // Unscaled state matrices have ‖A‖ ~ ω_ref² (up to ~1e5) next to O(1)
                    // identity blocks, and eigenvalues near coalescence: compare relative to the
                    // spectral radius, 1e-9 (measured worst 1.9e-11).
                    let radius = want.iter().map(|z| z.norm()).fold(1.0, f64::max);
                    let err = spectrum_distance(&got, &want);
                    assert!(err <= 1e-9 * radius, "{n_modes} modes, {flow:?}, U = {u}: {err:e} (radius {radius:e})");
                }
            }
        }
    }
}

#[test]
fn conjugate_pairs_are_adjacent_with_positive_imaginary_part_first() {
    let a = real_block_diagonal(&[Complex::new(-0.1, 2.0), Complex::new(0.5, 0.0), Complex::new(0.2, 1.0)]);
    let got = eig::eigenvalues(&a).unwrap();
    let mut i = 0;
    while i < got.len() {
        if got[i].im != 0.0 {
            assert!(got[i].im > 0.0 && got[i + 1] == got[i].conj(), "{got:?}");
            i += 2;
        } else {
            i += 1;
        }
    }
}

#[test]
fn trivial_sizes_and_triangular_matrices_are_exact() {
    assert_eq!(eig::eigenvalues(&DMatrix::zeros(0, 0)).unwrap(), vec![]);
    assert_eq!(eig::eigenvalues(&DMatrix::from_element(1, 1, -3.5)).unwrap(), vec![Complex::new(-3.5, 0.0)]);
    let mut t = DMatrix::from_fn(5, 5, |i, j| if j >= i { (i + 2 * j) as f64 } else { 0.0 });
    t[(2, 2)] = -1.0;
    let mut got: Vec<f64> = eig::eigenvalues(&t).unwrap().iter().map(|z| z.re).collect();
    got.sort_by(f64::total_cmp);
    assert_eq!(got, vec![-1.0, 0.0, 3.0, 9.0, 12.0]);
    assert_eq!(eig::eigenvalues(&DMatrix::zeros(4, 4)).unwrap(), vec![Complex::new(0.0, 0.0); 4]);
}

#[test]
fn the_sweep_cap_is_reported_as_an_error() {
    let a = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0]);
    let mut buf = row_major(&a);
    let (mut re, mut im) = ([0.0; 3], [0.0; 3]);
    let err = eig::eigenvalues_in_place_with_cap(&mut buf, 3, &mut re, &mut im, 0).unwrap_err();
    assert!(matches!(err, EigError::NoConvergence { sweeps: 0, unresolved: 3 }), "{err:?}");
    assert_eq!(eig::max_sweeps(12), 360);
}

#[test]
fn bad_input_is_refused() {
    let mut nan = DMatrix::identity(3, 3);
    nan[(1, 2)] = f64::NAN;
    assert_eq!(eig::eigenvalues(&nan), Err(EigError::NonFinite));
    // ±∞ anywhere, and the largest finite values (which must not be taken for ∞), 12×12 and 6×6.
    for n in [6, 12] {
        for (v, refused) in [(f64::INFINITY, true), (f64::NEG_INFINITY, true), (f64::MAX, false), (-f64::MAX, false)] {
            let mut a = DMatrix::identity(n, n);
            a[(n - 1, 0)] = v;
            assert_eq!(eig::eigenvalues(&a) == Err(EigError::NonFinite), refused, "n = {n}, entry {v}");
            assert_eq!(eig::RealEigenWorkspace::default().solve(&a).err() == Some(EigError::NonFinite), refused, "n = {n}, entry {v}");
        }
    }
    assert!(matches!(eig::eigenvalues(&DMatrix::zeros(2, 3)), Err(EigError::Dimension { .. })));
    let (mut re, mut im) = ([0.0; 2], [0.0; 3]);
    let err = eig::eigenvalues_in_place(&mut [0.0; 9], 3, &mut re, &mut im).unwrap_err();
    assert!(matches!(err, EigError::Dimension { n: 3, .. }), "{err:?}");
}

#[test]
fn in_place_and_convenience_apis_agree() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let a = DMatrix::from_fn(12, 12, |_, _| rng.gen_range(-1.0..1.0));
    let mut buf = row_major(&a);
    let (mut re, mut im) = ([0.0; 12], [0.0; 12]);
    let sweeps = eig::eigenvalues_in_place(&mut buf, 12, &mut re, &mut im).unwrap();
    assert!(sweeps > 0 && sweeps <= eig::max_sweeps(12));
    let z = eig::eigenvalues(&a).unwrap();
    for i in 0..12 {
        assert_eq!((re[i], im[i]), (z[i].re, z[i].im));
    }
}

/// `|aᴴ b|² / (aᴴa · bᴴb)` (§F5).
fn mac(a: &DVector<Complex<f64>>, b: &DVector<Complex<f64>>) -> f64 {
    a.dotc(b).norm_sqr() / (a.norm_squared() * b.norm_squared())
}

#[test]
fn eigenvectors_of_known_bases_are_recovered() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for n in [2, 6, 12, 24] {
        let spectrum = random_spectrum(&mut rng, n, 1.0);
        let p = conditioned_basis(&mut rng, n, 2.0);
        let a = &p * real_block_diagonal(&spectrum) * p.clone().try_inverse().unwrap();
        let mut col = 0;
        for z in &spectrum {
            // Real λ: column `col` of P. Pair a ± ib with block [[a, b], [−b, a]]: the
            // eigenvector of a + ib is P (e_col + i e_{col+1}).
            let want = if z.im == 0.0 {
                p.column(col).map(|v| Complex::new(v, 0.0))
            } else {
                p.column(col).map(|v| Complex::new(v, 0.0)) + p.column(col + 1).map(|v| Complex::new(0.0, v))
            };
            let got = eig::eigenvector(&a, *z).expect("eigenvector found");
            assert!((got.norm() - 1.0).abs() < 1e-12);
            let big = got.iter().fold(Complex::new(0.0, 0.0), |m, v| if v.norm() > m.norm() { *v } else { m });
            assert!(big.im.abs() < 1e-12 && big.re > 0.0, "phase convention");
            // A simple eigenvector with condition ≲ κ(P)²/gap: MAC within 1e-10 of 1.
            let m = mac(&got, &want);
            assert!(m > 1.0 - 1e-10, "n = {n}, λ = {z}: MAC {m}");
            col += if z.im == 0.0 { 1 } else { 2 };
        }
    }
}

#[test]
fn eigenvector_of_a_defective_pair_and_of_a_non_eigenvalue() {
    // J₂(0.5) ⊕ diag(−1, 2): the only eigenvector of 0.5 is e₀.
    let mut a = DMatrix::from_diagonal(&DVector::from_vec(vec![0.5, 0.5, -1.0, 2.0]));
    a[(0, 1)] = 1.0;
    let lambda = eig::eigenvalues(&a).unwrap().into_iter().find(|z| (z.re - 0.5).abs() < 1e-6).unwrap();
    let v = eig::eigenvector(&a, lambda).expect("defective eigenvector");
    let e0 = DVector::from_fn(4, |i, _| Complex::new(if i == 0 { 1.0 } else { 0.0 }, 0.0));
    assert!(mac(&v, &e0) > 1.0 - 1e-12);
    assert!(eig::eigenvector(&a, Complex::new(1.2, 0.3)).is_none());
}

#[test]
fn eigenvectors_of_p_method_matrices_have_small_residuals() {
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    let model = synthetic::wing(&mut rng, 3);
    let a = model.state_matrix(Flow::Unsteady, 50.0).unwrap();
    let norm = a.column_iter().map(|c| c.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
    let ac = a.map(|v| Complex::new(v, 0.0));
    for z in eig::eigenvalues(&a).unwrap() {
        let v = eig::eigenvector(&a, z).expect("eigenvector");
        // Simple eigenvalues: residual at the ε‖A‖ level of the computed λ.
        let r = (&ac * &v - &v * z).norm();
        assert!(r <= 1e-12 * norm, "λ = {z}: residual {r:e} (‖A‖₁ = {norm:e})");
    }
}

#[test]
fn a_reused_workspace_gives_the_fresh_solver_s_values_and_vectors_to_the_bit() {
    // Orders change between solves (12, 6, 7, 12) and a refused matrix sits in between, so a
    // buffer that kept anything of an earlier solve (scales, reflectors of a skipped step, a
    // stale order) would show as a different bit.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut work = eig::RealEigenWorkspace::default();
    let mut bad = DMatrix::<f64>::identity(12, 12);
    bad[(3, 4)] = f64::NAN;
    assert_eq!(work.solve(&bad).err(), Some(EigError::NonFinite));
    for (modes, flow, speed) in [(3, Flow::Unsteady, 40.0), (3, Flow::Squ, 60.0), (0, Flow::Squ, 0.0), (3, Flow::Unsteady, 90.0)] {
        let a = if modes == 0 { DMatrix::from_fn(7, 7, |i, j| if j + 1 >= i { rng.gen_range(-1.0..1.0) } else { 0.0 }) } else { synthetic::wing(&mut rng, modes).state_matrix(flow, speed).unwrap() };
        let (values, vectors) = eig::eigenvalues_and_vectors(&a).unwrap();
        let (reused, reused_vectors) = work.solve(&a).unwrap();
        assert_eq!(reused, &values[..], "order {}", a.nrows());
        for &s in values.iter().filter(|s| s.im > 0.0) {
            assert_eq!(reused_vectors.pair(s), vectors.pair(s), "order {}, λ = {s}", a.nrows());
        }
        assert!(values.iter().any(|s| s.im > 0.0) || a.nrows() == 7, "oscillatory roots to compare");
        assert_eq!(work.solve(&bad).err(), Some(EigError::NonFinite));
    }
}
