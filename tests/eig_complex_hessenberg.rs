//! barchain's own complex Hessenberg reduction (`eig::complex_hessenberg`, the p-k matrices of
//! §F3) and complex square root (`eig::complex_sqrt`) against independent references: the
//! reconstruction `Q H Qᴴ = A` with `Q` unitary, nalgebra's Hessenberg-free complex Schur
//! eigenvalues of `A` and of `H`, and `num_complex`'s polar-form square root; the shift-invert
//! eigenpair (`eig::nearest_eigenpair`, the p-k fast route) against the same Schur spectrum.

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

/// Checks one shift-invert result against the Schur spectrum of `a`: the value is the eigenvalue
/// nearest the shift, its vector has a small residual, and no other eigenvalue lies within the
/// claimed isolation radius. Returns whether the iteration accepted.
fn check_nearest(a: &DMatrix<C64>, shift: C64, what: &str) -> bool {
    let Some(found) = eig::nearest_eigenpair(a, shift, None) else { return false };
    let mut spectrum = schur_eigenvalues(a);
    spectrum.sort_by(|x, y| (x - shift).norm().total_cmp(&(y - shift).norm()));
    let scale = a.norm().max(shift.norm());
    let err = (found.value - spectrum[0]).norm();
    assert!(err <= 1e-10 * scale, "{what}: value {} vs nearest {}: {err:e}", found.value, spectrum[0]);
    let residual = (a * &found.vector - &found.vector * found.value).norm();
    assert!((found.vector.norm() - 1.0).abs() <= 1e-12 && residual <= 1e-11 * scale, "{what}: residual {residual:e}");
    if let Some(second) = spectrum.get(1) {
        let distance = (second - shift).norm();
        assert!(distance >= found.alone_within, "{what}: {second} at {distance:e} inside the claimed radius {:e}", found.alone_within);
    }
    true
}

#[test]
fn the_shift_invert_eigenpair_is_the_nearest_and_alone_within_its_radius() {
    // Random dense matrices (near-normal) and strongly non-normal upper triangular ones
    // similarity-transformed (exact spectrum on the diagonal, eigenvectors far from
    // orthogonal), shifts just beside an eigenvalue as the p-k solver places them.
    let mut rng = ChaCha8Rng::seed_from_u64(24);
    let (mut tried, mut accepted) = (0, 0);
    for n in [1, 2, 3, 5, 8, 12, 20, 40] {
        for trial in 0..20 {
            let a = if trial % 2 == 0 {
                random_complex(&mut rng, n, 3.0)
            } else {
                let t = DMatrix::from_fn(n, n, |i, j| match i.cmp(&j) {
                    std::cmp::Ordering::Equal => C64::new(i as f64 + rng.gen_range(0.0..0.5), rng.gen_range(-1.0..1.0)),
                    std::cmp::Ordering::Less => C64::new(rng.gen_range(-4.0..4.0), rng.gen_range(-4.0..4.0)),
                    std::cmp::Ordering::Greater => C64::new(0.0, 0.0),
                });
                let p = random_complex(&mut rng, n, 1.0) + DMatrix::<C64>::identity(n, n) * C64::new(2.0, 0.0);
                let p_inv = p.clone().try_inverse().expect("invertible");
                &p * t * p_inv
            };
            let spectrum = schur_eigenvalues(&a);
            let target = spectrum[rng.gen_range(0..n)];
            let offset = C64::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)) * (1e-3 * target.norm().max(1.0));
            tried += 1;
            accepted += usize::from(check_nearest(&a, target + offset, &format!("n = {n}, trial {trial}")));
        }
    }
    println!("shift-invert accepted {accepted} of {tried}");
    assert!(accepted * 2 >= tried, "the route is exercised: {accepted} of {tried} accepted");
}

#[test]
fn a_shift_between_two_eigenvalues_or_on_a_jordan_block_is_refused() {
    // Equidistant eigenvalues: ratio 1, no convergence to either; a Jordan block: no ratio
    // below 1 to measure (the error shrinks like 1/k). Both must be left to the full solve.
    let diagonal = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![C64::new(1.0, 0.0), C64::new(3.0, 0.0), C64::new(10.0, 0.0)]));
    assert!(eig::nearest_eigenpair(&diagonal, C64::new(2.0, 0.0), None).is_none());
    let jordan = DMatrix::from_fn(4, 4, |i, j| C64::new(if i == j { 2.0 } else if j == i + 1 { 1.0 } else { 0.0 }, 0.0));
    assert!(eig::nearest_eigenpair(&jordan, C64::new(2.01, 0.0), None).is_none());
    // A well-separated eigenvalue is found, and its radius is below the true distance.
    assert!(check_nearest(&diagonal, C64::new(1.001, 0.0005), "diagonal"));
}
