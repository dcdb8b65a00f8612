//! What checking dimensions costs `mech check`: the planar 20-link pendulum
//! parsed and derived without units, and the same model with units on its
//! parameters, coordinates and initial angles (so every statement's
//! dimensions are inferred and checked). Issue 20 asks for under 5%.
//!
//! Run briefly with `cargo bench --bench units -- --warm-up-time 1 --measurement-time 5`.

mod common;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};

use common::{chain_source, chain_source_with_units, load};

fn check_with_and_without_units(c: &mut Criterion) {
    let mut group = c.benchmark_group("check");
    group.sample_size(20);
    for n in [20] {
        let plain = chain_source(n);
        let with_units = chain_source_with_units(n);
        group.bench_with_input(BenchmarkId::new("without units", n), &plain, |b, source| b.iter(|| load(source)));
        group.bench_with_input(BenchmarkId::new("with units", n), &with_units, |b, source| b.iter(|| load(source)));
        // The checking alone, on the parsed statements.
        let mut sources = mech::syntax::source::Sources::new();
        let id = sources.add("chain.mech", with_units.clone());
        let items = mech::syntax::parse(&sources, id).expect("the chain parses").into_items();
        group.bench_with_input(BenchmarkId::new("dimensions only", n), &items, |b, items| {
            b.iter(|| mech::units::check(items).expect("the chain's dimensions agree"))
        });
    }
    group.finish();
}

criterion_group!(benches, check_with_and_without_units);
criterion_main!(benches);
