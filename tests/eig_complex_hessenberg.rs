//! barchain's own complex Hessenberg reduction (`eig::complex_hessenberg`, the p-k matrices of
//! §F3) and complex square root (`eig::complex_sqrt`) against independent references: the
//! reconstruction `Q H Qᴴ = A` with `Q` unitary, nalgebra's Hessenberg-free complex Schur
//! eigenvalues of `A` and of `H`, and `num_complex`'s polar-form square root.

#[path = "eig_support/spectra.rs"]
mod spectra;

use barchain::eig;
use nalgebra::{Complex, DMatrix, Schur};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use spectra::spectrum_distance;

type C64 = Complex<f64>;

fn random_complex(rng: &mut impl Rng, n: usize, scale: f64) -> DMatrix<C64> {
    DMatrix::from_fn(n, n, |_, _| C64::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)) * scale)
}

fn schur_eigenvalues(a: &DMatrix<C64>) -> Vec<C64> {
    let (_, t) = Schur::try_new(a.clone(), 1e-14, 2_000).expect("reference converged").unpack();
    (0..a.nrows()).map(|i| t[(i, i)]).collect()
}

#[test]
fn the_reduction_is_unitary_hessenberg_and_reconstructs_the_matrix() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    for n in [1, 2, 3, 4, 7, 12, 20, 33] {
        for scale in [1e-150, 1.0, 1e6, 1e150] {
            let a = random_complex(&mut rng, n, scale);
            let (q, h) = eig::complex_hessenberg(a.clone());
            for j in 0..n {
                for i in j + 2..n {
                    assert_eq!(h[(i, j)], C64::new(0.0, 0.0), "n = {n}: H[{i}][{j}] below the subdiagonal");
                }
            }
            let unitary = (q.adjoint() * &q - DMatrix::<C64>::identity(n, n)).norm();
            assert!(unitary <= 1e-14 * n as f64, "n = {n}, scale {scale:e}: ‖QᴴQ − I‖ = {unitary:e}");
            let back = (&q * &h * q.adjoint() - &a).norm() / a.norm();
            assert!(back <= 1e-14 * n as f64, "n = {n}, scale {scale:e}: ‖QHQᴴ − A‖/‖A‖ = {back:e}");
        }
    }
}

#[test]
fn the_hessenberg_form_has_the_spectrum_of_nalgebras_schur() {
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    for n in 1..=24 {
        let a = random_complex(&mut rng, n, 10.0);
        let (_, mut h) = eig::complex_hessenberg(a.clone());
        let values = eig::hessenberg_eigenvalues(&mut h, 30 * n).expect("converged");
        let dist = spectrum_distance(&values, &schur_eigenvalues(&a));
        assert!(dist <= 1e-9, "n = {n}: distance {dist:e}");
    }
}

#[test]
fn an_already_reduced_column_is_left_alone() {
    // Upper triangular: every column is already reduced, so Q = I and H = A exactly.
    let a = DMatrix::from_fn(5, 5, |i, j| if i <= j { C64::new(1.0 + i as f64, j as f64 - 2.0) } else { C64::new(0.0, 0.0) });
    let (q, h) = eig::complex_hessenberg(a.clone());
    assert_eq!(q, DMatrix::identity(5, 5));
    assert_eq!(h, a);
}

#[test]
fn the_square_root_is_the_principal_one() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let mut zs: Vec<C64> = (0..2_000).map(|_| C64::new(rng.gen_range(-1e3..1e3), rng.gen_range(-1e3..1e3))).collect();
    zs.extend([C64::new(-4.0, 0.0), C64::new(-4.0, -0.0), C64::new(4.0, 0.0), C64::new(0.0, 2.0), C64::new(0.0, -2.0), C64::new(1e-300, 1e-300), C64::new(-1e300, 1e300)]);
    for z in zs {
        let (ours, reference) = (eig::complex_sqrt(z), z.sqrt());
        assert!((ours - reference).norm() <= 4.0 * f64::EPSILON * reference.norm(), "√{z}: {ours} vs {reference}");
        assert!(ours.re >= 0.0, "√{z} = {ours} is not the principal root");
    }
    assert_eq!(eig::complex_sqrt(C64::new(0.0, 0.0)), C64::new(0.0, 0.0));
}
