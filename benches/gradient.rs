//! Cost of gradients (issue 12, theory.md §G): one full `flutter` analysis (modes + p-k over
//! 1..300 m/s, n = 200, 3 modes, Goland SST) against the same analysis plus gradients of
//! U_F, f_F and U_D for 6 parameters (EI, GJ, mass+inertia, x_cg, x_ea, density).

use barchain::aero::StripTheory;
use barchain::case::Case;
use barchain::flutter::{analyse, Method};
use barchain::gradient::{gradients, Parameter};
use barchain::WingModel;
use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;

const PARAMETERS: &str = "structure.EI,structure.GJ,structure.mass+structure.inertia,structure.x_cg,structure.x_ea,density";

fn analysis_with_gradients(c: &mut Criterion) {
    let case = Case::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/goland.toml"))).expect("case");
    let speeds: Vec<f64> = (1..=300).map(f64::from).collect();
    let parameters = Parameter::parse_list(PARAMETERS, &case).expect("parameters");
    let mut group = c.benchmark_group("gradient_goland_n200_pk");
    group.bench_function("analysis", |b| {
        b.iter(|| {
            let wing = WingModel::build(&case, StripTheory::Sst).expect("wing");
            analyse(&wing.model, Method::Pk, &speeds).expect("analysis")
        })
    });
    group.bench_function("analysis+6_gradients", |b| {
        b.iter(|| {
            let wing = WingModel::build(&case, StripTheory::Sst).expect("wing");
            let r = analyse(&wing.model, Method::Pk, &speeds).expect("analysis");
            gradients(&wing, StripTheory::Sst, Method::Pk, &r, &parameters).expect("gradients")
        })
    });
    group.finish();
}

criterion_group!(benches, analysis_with_gradients);
criterion_main!(benches);
