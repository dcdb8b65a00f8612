//! Equilibria and normal modes of the 10-link pendulum, from source text to
//! the `modes` report, and the same split by stage: derivation, compilation
//! of the analysis kernels, and the search with the modes. Then constrained
//! analysis beside its baseline: the double pendulum in Cartesian coordinates
//! with two rod constraints against the same pendulum in its two angles.

mod common;

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use mech::analysis::{CompiledMechanics, SearchOptions, find_equilibria, normal_modes};
use mech::session::{Mode, Report, Session};

use common::chain_source;

/// Runs a script and returns the number of reports.
fn run_script(text: &str) -> usize {
    let mut session = Session::new(Mode::Script);
    let id = session.add_source("bench.mech", text);
    let mut reports: Vec<Report> = Vec::new();
    session.run_source(id, &mut |_, r| reports.push(r)).expect("the script runs");
    reports.len()
}

fn analysis(c: &mut Criterion) {
    let model = chain_source(10);
    let script = format!("{model}equilibria\nmodes\n");
    c.bench_function("10-link pendulum: source to equilibria + modes", |b| b.iter(|| run_script(black_box(&script))));

    let mut session = Session::new(Mode::Script);
    let id = session.add_source("bench.mech", model.clone());
    c.bench_function("10-link pendulum: parse and derive", |b| {
        b.iter(|| {
            let mut s = Session::new(Mode::Script);
            let id = s.add_source("bench.mech", black_box(model.clone()));
            s.load_model_only(id).expect("derives");
        })
    });
    session.load_model_only(id).expect("derives");
    let system = session.system().expect("derived").clone();
    let params = session.parameter_values();
    c.bench_function("10-link pendulum: compile analysis kernels", |b| {
        b.iter(|| CompiledMechanics::compile(black_box(&system), params.clone(), vec![1.0; 10]).expect("compiles"))
    });
    let mut compiled = CompiledMechanics::compile(&system, params, vec![1.0; 10]).expect("compiles");
    c.bench_function("10-link pendulum: search and modes", |b| {
        b.iter(|| {
            let set = find_equilibria(&mut compiled, &SearchOptions::default()).expect("search");
            let q = set.first_stable().expect("the hanging chain").q.clone();
            normal_modes(&mut compiled, &q).expect("modes")
        })
    });
}

/// The double pendulum in its angles (unit masses and rods).
const DOUBLE_ANGLES: &str = "param m = 1, l = 1, g = 9.81
coord theta1: angle, theta2: angle
let r1 = l*(sin(theta1), -cos(theta1))
particle bob1 mass m at r1
particle bob2 mass m at r1 + l*(sin(theta2), -cos(theta2))
gravity (0, -g)
equilibria
modes
";

/// The same pendulum in the Cartesian positions of its bobs, held by two rods.
const DOUBLE_CARTESIAN: &str = "param m = 1, l = 1, g = 9.81
coord x1, y1, x2, y2
particle bob1 mass m at (x1, y1)
particle bob2 mass m at (x2, y2)
gravity (0, -g)
constraint upper: x1^2 + y1^2 = l^2
constraint lower: (x2 - x1)^2 + (y2 - y1)^2 = l^2
init x1 = 0.1, y1 = -0.9, x2 = 0.2, y2 = -1.9
equilibria
modes
";

fn constrained(c: &mut Criterion) {
    c.bench_function("double pendulum in angles: source to equilibria + modes", |b| {
        b.iter(|| run_script(black_box(DOUBLE_ANGLES)))
    });
    c.bench_function("double pendulum, Cartesian with 2 constraints: source to equilibria + modes", |b| {
        b.iter(|| run_script(black_box(DOUBLE_CARTESIAN)))
    });
}

criterion_group!(benches, analysis, constrained);
criterion_main!(benches);
