//! The right-hand side and the integration, JIT against hand-written Rust.
//!
//! - `rhs/jit/N` and `rhs/hand/N`: one evaluation of y' = (q', M⁻¹F) of the
//!   planar N-link pendulum, through mech's compiled kernels and through
//!   [`common::HandChain`], for N = 2, 5, 10.
//! - `compile/N`: compiling the kernels of the N-link chain (what
//!   `simulate` pays once per model), for N = 10, 20, 40, 100.
//! - `dop853_t100/mech` and `dop853_t100/hand`: the double pendulum from
//!   rest at 0.5 rad to t = 100 with DOP853 at rtol = atol = 1e-10, through
//!   `simulation::simulate` (energy bookkeeping included) and through the
//!   same integrator over the hand-written right-hand side.
//! - `events_t100/none` and `events_t100/theta1`: the same run, without
//!   events and recording every crossing of θ₁ = 0 (the overhead of event
//!   location: DOP853's dense-output stages and the samples of g per step).
//!
//! Run briefly with `cargo bench --bench rhs -- --warm-up-time 1 --measurement-time 3`.

mod common;

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use mech::numeric::ode::{self, Method, NoMonitor, OdeSystem, Options};
use mech::numeric::ode::{Direction, EventSpec};
use mech::simulation::{CompiledEvents, CompiledSystem, EventCondition, MechanicalRhs, simulate, simulate_with_events};

use common::{HandChain, chain_source, derive};

fn compiled_chain(n: usize) -> CompiledSystem {
    let (session, system) = derive(&chain_source(n));
    CompiledSystem::compile(&system, session.parameter_values()).expect("the chain compiles")
}

fn initial_state(n: usize) -> Vec<f64> {
    let mut y = vec![0.5; n];
    y.extend(vec![0.0; n]);
    y
}

/// A state with nonzero velocities, so every term of F counts.
fn moving_state(n: usize) -> Vec<f64> {
    (0..2 * n).map(|i| 0.3 + 0.1 * i as f64).collect()
}

fn rhs(c: &mut Criterion) {
    let mut group = c.benchmark_group("rhs");
    for n in [2, 5, 10] {
        let compiled = compiled_chain(n);
        let mut jit = MechanicalRhs::new(&compiled);
        let mut hand = HandChain::new(n);
        let y = moving_state(n);
        let mut dy = vec![0.0; 2 * n];
        group.bench_with_input(BenchmarkId::new("jit", n), &n, |b, _| {
            b.iter(|| jit.rhs(0.0, black_box(&y), &mut dy).expect("regular"))
        });
        group.bench_with_input(BenchmarkId::new("hand", n), &n, |b, _| {
            b.iter(|| hand.rhs(0.0, black_box(&y), &mut dy).expect("regular"))
        });
    }
    group.finish();
}

/// Compiling the derived chain (expansion of M and F, then the JIT), at the
/// scale points of the compile-time targets.
fn compile(c: &mut Criterion) {
    let mut group = c.benchmark_group("compile");
    group.sample_size(10);
    for n in [10, 20, 40, 100] {
        let (session, system) = derive(&chain_source(n));
        let params = session.parameter_values();
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| CompiledSystem::compile(&system, params.clone()).expect("compiles"))
        });
    }
    group.finish();
}

fn integration(c: &mut Criterion) {
    let mut group = c.benchmark_group("dop853_t100");
    let compiled = compiled_chain(2);
    let y0 = initial_state(2);
    let options = Options::new(0.0, 100.0).with_tolerances(1e-10, 1e-10);
    group.bench_function("mech", |b| {
        b.iter(|| simulate(&compiled, &y0, Method::Dop853, &options, &mut NoMonitor).expect("runs"))
    });
    group.bench_function("hand", |b| {
        b.iter(|| {
            let mut hand = HandChain::new(2);
            ode::integrate(&mut hand, Method::Dop853, &y0, &options, &mut NoMonitor).expect("runs")
        })
    });
    group.finish();
}

fn events(c: &mut Criterion) {
    let mut group = c.benchmark_group("events_t100");
    let (session, system) = derive(&chain_source(2));
    let compiled = CompiledSystem::compile(&system, session.parameter_values()).expect("the chain compiles");
    let mut arena = system.model.arena.scratch();
    let g = arena.sym(system.model.coords[0].q);
    let spec = EventSpec { direction: Direction::Either, terminal: false };
    let events = CompiledEvents::compile(&system, &arena, &[EventCondition { g, spec }]).expect("compiles");
    let y0 = initial_state(2);
    let options = Options::new(0.0, 100.0).with_tolerances(1e-10, 1e-10);
    group.bench_function("none", |b| {
        b.iter(|| simulate(&compiled, &y0, Method::Dop853, &options, &mut NoMonitor).expect("runs"))
    });
    group.bench_function("theta1", |b| {
        b.iter(|| {
            let mut watched = events.at(&compiled);
            simulate_with_events(&compiled, &y0, Method::Dop853, &options, &mut NoMonitor, &mut watched).expect("runs")
        })
    });
    group.finish();
}

criterion_group!(benches, rhs, compile, integration, events);
criterion_main!(benches);
