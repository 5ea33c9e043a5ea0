//! Per-design cost of the shipped `goland_doe` sweep (issue 10 target 1): 16 of its designs
//! through `Evaluator::evaluate` with the `CpuScreener` (modes, f64 CPU screen, stability core) on one thread,
//! so the figure is CPU time per chunk and comparable across loaded runs; the manifest's
//! `timings_s` split the same work by phase.
//!
//! `cargo bench --bench sweep -- --warm-up-time 1 --measurement-time 10`

use barchain::case::Case;
use barchain::screen::CpuScreener;
use barchain::sweep::engine::Evaluator;
use barchain::sweep::{Designs, SweepSpec};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use std::path::Path;

fn goland_doe(c: &mut Criterion) {
    let spec = SweepSpec::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/sweeps/goland_doe.toml"))).expect("spec");
    let case = Case::load(spec.case_path()).expect("case");
    let base = spec.validate_fields(|f| case.get(f).map_err(|e| e.to_string())).expect("fields");
    let designs = Designs::new(&spec, &base).expect("designs");
    let chunk: Vec<usize> = (0..designs.len()).step_by(designs.len() / 16).take(16).collect();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool");
    let mut group = c.benchmark_group("sweep_goland_doe");
    group.sample_size(10);
    group.bench_function("16_designs_cpu_1_thread", |b| {
        // A fresh evaluator each time (untimed: it validates every design's case), so that its
        // mode cache does not carry over.
        b.iter_batched(
            || Evaluator::new(&spec, case.clone(), &designs).expect("evaluator"),
            |evaluator| pool.install(|| evaluator.evaluate(&chunk, &CpuScreener).expect("rows")),
            BatchSize::PerIteration,
        )
    });
    group.finish();
}

criterion_group!(benches, goland_doe);
criterion_main!(benches);
