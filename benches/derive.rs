//! Parsing and deriving the planar n-link pendulum, n = 2 … 100: source
//! text → equations of motion M q'' = F (what `mech check` does); and the
//! same followed by the `eom` command, which simplifies and prints every
//! row, the mass matrix and the forcing (what `mech eom` does).
//!
//! Run briefly with `cargo bench --bench derive -- --warm-up-time 1 --measurement-time 3`
//! (the `eom/100` point takes seconds per iteration).

mod common;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use mech::session::{Mode, Report, Session};

use common::{chain_source, load};

fn parse_and_derive(c: &mut Criterion) {
    let mut group = c.benchmark_group("derive");
    group.sample_size(10);
    for n in [2, 5, 10, 20, 40, 100] {
        let source = chain_source(n);
        group.bench_with_input(BenchmarkId::from_parameter(n), &source, |b, source| b.iter(|| load(source)));
    }
    group.finish();
}

/// Parses, derives and runs `eom` on `source`; the printed rows.
fn eom(source: &str) -> usize {
    let mut session = Session::new(Mode::Script);
    let id = session.add_source("chain.mech", format!("{source}eom\n"));
    let mut rows = 0;
    let run = session.run_source(id, &mut |_, report| {
        if let Report::Eom(e) = report {
            rows += e.rows.len();
        }
    });
    if run.is_err() || rows == 0 {
        panic!("the chain model prints its equations");
    }
    rows
}

fn derive_and_print(c: &mut Criterion) {
    let mut group = c.benchmark_group("eom");
    group.sample_size(10);
    for n in [2, 5, 10, 20, 40, 100] {
        let source = chain_source(n);
        group.bench_with_input(BenchmarkId::from_parameter(n), &source, |b, source| b.iter(|| eom(source)));
    }
    group.finish();
}

criterion_group!(benches, parse_and_derive, derive_and_print);
criterion_main!(benches);
