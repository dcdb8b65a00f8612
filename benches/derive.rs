//! Parsing and deriving the planar n-link pendulum, n = 2, 5, 10, 20, 40:
//! source text → equations of motion M q'' = F (what `mech check` does).
//!
//! Run briefly with `cargo bench --bench derive -- --warm-up-time 1 --measurement-time 3`.

mod common;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};

use common::{chain_source, load};

fn parse_and_derive(c: &mut Criterion) {
    let mut group = c.benchmark_group("derive");
    group.sample_size(10);
    for n in [2, 5, 10, 20, 40] {
        let source = chain_source(n);
        group.bench_with_input(BenchmarkId::from_parameter(n), &source, |b, source| b.iter(|| load(source)));
    }
    group.finish();
}

criterion_group!(benches, parse_and_derive);
criterion_main!(benches);
