//! One full `flutter` analysis (issue 3): modes + p-k over 1..300 m/s in 1 m/s steps, n = 200,
//! 3 modes, Goland SST; and the same with the lag-state p method for comparison.

use barchain::aero::StripTheory;
use barchain::case::Case;
use barchain::flutter::{analyse, Method};
use barchain::WingModel;
use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;

fn full_analysis(c: &mut Criterion) {
    let case = Case::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/goland.toml"))).expect("case");
    let speeds: Vec<f64> = (1..=300).map(f64::from).collect();
    let mut group = c.benchmark_group("flutter_goland_n200");
    for (name, method) in [("modes+pk", Method::Pk), ("modes+lag_state", Method::LagStateP)] {
        group.bench_function(name, |b| {
            b.iter(|| {
                let wing = WingModel::build(&case, StripTheory::Sst).expect("wing");
                analyse(&wing.model, method, &speeds).expect("analysis")
            })
        });
    }
    group.finish();
}

criterion_group!(benches, full_analysis);
criterion_main!(benches);
