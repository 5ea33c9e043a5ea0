//! Single-thread throughput of the f64 eigenvalue kernel on realistic p-method state matrices
//! (scaled, as the screen builds them): 6×6 (3 modes, SQU), 12×12 (3 modes, 2-pole lag
//! states), 24×24 (6 modes, lag states), and at 12×12 the stability core's eigenvalues + vector
//! pairs. Criterion reports `thrpt` in eigenproblems/s.
//!
//! The matrices are also written to `target/tmp/eig_bench_<n>.f64` (row-major little-endian
//! f64) so that `benches/numpy_eig.py`, run right after, times numpy on the very same set.

#[path = "../tests/eig_support/synthetic.rs"]
mod synthetic;

use std::hint::black_box;

use barchain::eig;
use barchain::flutter::Flow;
use barchain::screen::ScaledModel;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// 100 wings × 20 speeds up to 1.2 × their divergence speed.
fn state_matrices(flow: Flow, n_modes: usize) -> (usize, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut out = Vec::new();
    let mut n = 0;
    for _ in 0..100 {
        let model = synthetic::wing(&mut rng, n_modes);
        let scaled = ScaledModel::new(&model, flow).expect("scalable model");
        n = scaled.state_size();
        let u_d = synthetic::divergence_speed(&model).expect("divergent wing");
        for u in synthetic::speeds(1.2 * u_d, 20) {
            let mut a = vec![0.0; n * n];
            scaled.state_matrix_into(u, &mut a);
            out.extend(a);
        }
    }
    (n, out)
}

fn export(n: usize, matrices: &[f64]) {
    let path = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("eig_bench_{n}.f64"));
    let bytes: Vec<u8> = matrices.iter().flat_map(|v| v.to_le_bytes()).collect();
    if let Err(e) = std::fs::write(&path, bytes) {
        eprintln!("could not write {}: {e}", path.display());
    }
}

fn bench_eigenvalues(c: &mut Criterion) {
    let mut group = c.benchmark_group("eigenvalues_f64_single_thread");
    for (flow, n_modes) in [(Flow::Squ, 3), (Flow::Unsteady, 3), (Flow::Unsteady, 6)] {
        let (n, matrices) = state_matrices(flow, n_modes);
        export(n, &matrices);
        let count = matrices.len() / (n * n);
        group.throughput(Throughput::Elements(count as u64));
        let mut work = vec![0.0; n * n];
        let (mut re, mut im) = (vec![0.0; n], vec![0.0; n]);
        group.bench_function(format!("{n}x{n}"), |b| {
            b.iter(|| {
                for a in matrices.chunks_exact(n * n) {
                    work.copy_from_slice(a);
                    eig::eigenvalues_in_place(&mut work, n, &mut re, &mut im).expect("converges");
                    black_box(&re);
                }
            })
        });
    }
    group.finish();
}

/// The stability core's solve: eigenvalues, the eigenvector solver from the same reduction and
/// the right + left vector pair of every root with `Im s > 0` (3 pairs for 3 modes), 12×12.
fn bench_eigenvalues_and_vectors(c: &mut Criterion) {
    let mut group = c.benchmark_group("eigenvalues_and_vectors_f64_single_thread");
    let (n, matrices) = state_matrices(Flow::Unsteady, 3);
    let matrices: Vec<nalgebra::DMatrix<f64>> = matrices.chunks_exact(n * n).map(|a| nalgebra::DMatrix::from_row_slice(n, n, a)).collect();
    group.throughput(Throughput::Elements(matrices.len() as u64));
    group.bench_function(format!("{n}x{n}"), |b| {
        b.iter(|| {
            for a in &matrices {
                let (values, vectors) = eig::eigenvalues_and_vectors(a).expect("converges");
                for s in values.into_iter().filter(|s| s.im > 0.0) {
                    black_box(vectors.pair(s));
                }
            }
        })
    });
    group.finish();
}

criterion_group!(benches, bench_eigenvalues, bench_eigenvalues_and_vectors);
criterion_main!(benches);
