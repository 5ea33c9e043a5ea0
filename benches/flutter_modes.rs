//! Cost growth with retained modes (issue 10 item 6): Goland SST, n = 200, `analyse` over
//! 1..300 m/s in 1 m/s steps with 3, 6, 10 and 20 modes, p-k and the lag-state p method (the
//! modes are computed once per mode count, outside the timing). The growth exponent is
//! `log(t₂₀/t₁₀) / log 2`; compare the rows side by side (ratios, not absolute times).

use barchain::aero::StripTheory;
use barchain::case::Case;
use barchain::flutter::{analyse, Method};
use barchain::WingModel;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::path::Path;
use std::time::Duration;

fn modes_growth(c: &mut Criterion) {
    let speeds: Vec<f64> = (1..=300).map(f64::from).collect();
    let mut group = c.benchmark_group("flutter_goland_modes");
    group.sample_size(10).measurement_time(Duration::from_secs(4));
    for modes in [3, 6, 10, 20] {
        let mut case = Case::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/goland.toml"))).expect("case");
        case.analysis.modes = modes;
        let wing = WingModel::build(&case, StripTheory::Sst).expect("wing");
        for (name, method) in [("pk", Method::Pk), ("lag_state", Method::LagStateP)] {
            group.bench_with_input(BenchmarkId::new(name, modes), &method, |b, &method| {
                b.iter(|| analyse(&wing.model, method, &speeds).expect("analysis"))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, modes_growth);
criterion_main!(benches);
