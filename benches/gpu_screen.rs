//! GPU screening throughput, transfers included (upload of the packed models and speeds,
//! dispatch, readback): `(design, speed)` eigenproblems/s for 3-mode wings, SQU (6×6) and
//! lag-state (12×12). The CPU twin (`screen_cpu`, one thread) runs on the same designs for
//! the ratio. Prints a notice and does nothing when no adapter exists; a software adapter
//! (llvmpipe) is used when it is the only one, and its name is printed.

#[path = "../tests/eig_support/synthetic.rs"]
mod synthetic;

use std::time::Duration;

use barchain::flutter::{Flow, ModalModel};
use barchain::gpu::GpuScreen;
use barchain::screen::{screen_cpu, PackedModel};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const SPEEDS: usize = 64;

fn designs(count: usize) -> Vec<ModalModel> {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    (0..count).map(|_| synthetic::wing(&mut rng, 3)).collect()
}

fn bench_screen(c: &mut Criterion) {
    let gpu = match GpuScreen::new(true) {
        Ok(Some(gpu)) => gpu,
        Ok(None) => {
            eprintln!("notice: no GPU adapter found; gpu_screen bench skipped");
            return;
        }
        Err(e) => {
            eprintln!("notice: GPU adapter unusable ({e}); gpu_screen bench skipped");
            return;
        }
    };
    let software = if gpu.is_software() { ", software" } else { "" };
    println!("adapter: {}{software}", gpu.adapter_summary());
    // Enough work to fill a real GPU (10⁵–10⁶ invocations); fewer on a software adapter.
    let n_designs = if gpu.is_software() { 200 } else { 8192 };
    let models = designs(n_designs);
    let speeds = synthetic::speeds(250.0, SPEEDS);
    let mut group = c.benchmark_group("screen");
    group.sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(5));
    for flow in [Flow::Squ, Flow::Unsteady] {
        let packed: Vec<PackedModel> = models.iter().map(|m| PackedModel::new(m, flow).expect("packable")).collect();
        let n = packed[0].state_size();
        group.throughput(Throughput::Elements((n_designs * SPEEDS) as u64));
        group.bench_function(format!("gpu_{n}x{n}_{n_designs}_designs"), |b| {
            b.iter(|| gpu.screen(&packed, &speeds).expect("GPU screen"))
        });
        // The CPU twin on a slice of the designs (one thread), for the ratio.
        let cpu_designs = 100.min(n_designs);
        group.throughput(Throughput::Elements((cpu_designs * SPEEDS) as u64));
        group.bench_function(format!("cpu_{n}x{n}_{cpu_designs}_designs"), |b| {
            b.iter(|| models[..cpu_designs].iter().map(|m| screen_cpu(m, flow, &speeds)).collect::<Vec<_>>())
        });
    }
    group.finish();
}

criterion_group!(benches, bench_screen);
criterion_main!(benches);
