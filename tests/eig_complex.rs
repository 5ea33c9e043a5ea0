//! The complex Hessenberg QR (`eig::hessenberg_eigenvalues`) and the Hessenberg eigenvectors
//! (`eig::HessenbergVectors`) against independent references: matrices of known spectrum
//! `P D P⁻¹`, nalgebra's capped complex Schur form, the dense inverse iteration
//! (`eig::eigenvector`) and eigen-residuals.

#[path = "eig_support/spectra.rs"]
mod spectra;

use barchain::eig::{self, HessenbergVectors};
use nalgebra::{Complex, DMatrix, DVector, Schur};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spectra::spectrum_distance;

type C64 = Complex<f64>;

fn random_complex(rng: &mut impl Rng, n: usize) -> DMatrix<C64> {
    DMatrix::from_fn(n, n, |_, _| C64::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)))
}

fn eigenvalues(a: &DMatrix<C64>) -> Vec<C64> {
    HessenbergVectors::complex(a).expect("finite square").eigenvalues(30 * a.nrows().max(1)).expect("converged")
}

#[test]
fn known_complex_spectra_are_recovered() {
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    for n in [1, 2, 3, 6, 12, 20, 40] {
        let d: Vec<C64> = (0..n).map(|_| C64::new(rng.gen_range(-5.0..5.0), rng.gen_range(-50.0..50.0))).collect();
        // P = I + 0.2 R: well conditioned, so the eigenvalues are well conditioned too.
        let p = DMatrix::identity(n, n) + random_complex(&mut rng, n) * C64::new(0.2 / (n as f64).sqrt(), 0.0);
        let a = &p * DMatrix::from_diagonal(&DVector::from_vec(d.clone())) * p.clone().try_inverse().expect("invertible");
        let scale = a.iter().map(|z| z.norm()).fold(0.0, f64::max);
        let dist = spectrum_distance(&eigenvalues(&a), &d);
        assert!(dist <= 1e-11 * scale, "n = {n}: distance {dist:e}, scale {scale}");
    }
}

#[test]
fn random_complex_matrices_match_the_capped_nalgebra_schur() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for n in 1..=25 {
        let a = random_complex(&mut rng, n);
        let (_, t) = Schur::try_new(a.clone(), 1e-14, 2_000).expect("reference converged").unpack();
        let reference: Vec<C64> = (0..n).map(|i| t[(i, i)]).collect();
        let dist = spectrum_distance(&eigenvalues(&a), &reference);
        assert!(dist <= 1e-10, "n = {n}: distance {dist:e}");
    }
}

#[test]
fn cyclic_permutation_converges_and_the_cap_is_an_error() {
    // The cyclic shift has the n-th roots of unity as eigenvalues (the unshifted QR stalls on it).
    let n = 8;
    let a = DMatrix::from_fn(n, n, |i, j| C64::new(if i == (j + 1) % n { 1.0 } else { 0.0 }, 0.0));
    let roots: Vec<C64> = (0..n).map(|k| C64::from_polar(1.0, 2.0 * std::f64::consts::PI * k as f64 / n as f64)).collect();
    assert!(spectrum_distance(&eigenvalues(&a), &roots) <= 1e-12);
    assert!(HessenbergVectors::complex(&a).expect("finite").eigenvalues(2).is_none(), "two QR steps cannot converge here");
    assert!(HessenbergVectors::complex(&DMatrix::from_element(2, 2, C64::new(f64::NAN, 0.0))).is_none());
}

#[test]
fn hessenberg_vectors_have_small_residuals_and_agree_with_the_dense_ones() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for n in [2, 5, 12, 24, 60] {
        let a = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
        let ac = a.map(|x| C64::new(x, 0.0));
        let (values, vectors) = eig::eigenvalues_and_vectors(&a).expect("converged");
        let reference = eig::eigenvalues(&a).expect("converged");
        assert_eq!(values, reference, "n = {n}: one reduction gives the eigenvalues to the bit");
        let complex = HessenbergVectors::complex(&ac).expect("finite square");
        let norm = a.column_iter().map(|c| c.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
        for lambda in reference {
            let (v, u) = vectors.pair(lambda).expect("right vector");
            let u = u.expect("left vector");
            assert!((&ac * &v - &v * lambda).norm() <= 1e-9 * norm, "n = {n}: right residual");
            assert!((ac.transpose() * &u - &u * lambda).norm() <= 1e-9 * norm, "n = {n}: left residual");
            let w = complex.right(lambda).expect("complex right vector");
            let dense = eig::eigenvector(&a, lambda).expect("dense vector");
            for other in [&w, &dense] {
                // Same normalisation: unit norm, largest component real positive.
                assert!((other - &v).norm() <= 1e-7, "n = {n}: vectors differ by {:e}", (other - &v).norm());
            }
        }
        assert!(vectors.pair(C64::new(1e3, 1e3)).is_none(), "not an eigenvalue");
    }
}

#[test]
fn complex_matrix_eigenvectors_are_the_known_basis_and_a_non_eigenvalue_is_refused() {
    // A = P D P⁻¹ with complex P and D: the right eigenvector of d_i is P's column i. The p-k
    // solver (§F3) takes its shapes from these vectors, with no other fallback.
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for n in [2, 3, 6, 12] {
        // Distinct, well separated eigenvalues (gap ≥ 1 on a 0..n·10 scale).
        let d: Vec<C64> = (0..n).map(|i| C64::new(rng.gen_range(-1.0..1.0), 10.0 * i as f64 + 5.0)).collect();
        let p = DMatrix::identity(n, n) + random_complex(&mut rng, n) * C64::new(0.2 / (n as f64).sqrt(), 0.0);
        let a = &p * DMatrix::from_diagonal(&DVector::from_vec(d.clone())) * p.clone().try_inverse().expect("invertible");
        let vectors = HessenbergVectors::complex(&a).expect("finite square");
        let norm = a.column_iter().map(|c| c.iter().map(|z| z.norm()).sum::<f64>()).fold(0.0, f64::max);
        for (i, lambda) in d.iter().enumerate() {
            let v = vectors.right(*lambda).expect("converged");
            // The residual bound the inverse iteration itself accepts at (1e-6 ‖A‖₁) is loose;
            // a well-conditioned simple eigenvalue reaches rounding level.
            assert!((&a * &v - &v * *lambda).norm() <= 1e-10 * norm, "n = {n}, root {i}: residual");
            let reference = p.column(i).into_owned();
            let mac = v.dotc(&reference).norm_sqr() / (v.dotc(&v).re * reference.dotc(&reference).re);
            assert!((1.0 - mac).abs() <= 1e-10, "n = {n}, root {i}: MAC {mac}");
        }
        // Halfway between two eigenvalues: no vector has a small residual there.
        assert!(vectors.right(C64::new(0.0, 10.0)).is_none(), "n = {n}: not an eigenvalue");
    }
}
