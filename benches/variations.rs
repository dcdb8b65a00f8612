//! `extremize` from source: the brachistochrone from rest (a singular
//! start, solved in a stretched variable on graded meshes), the catenary
//! of a given length (one isoperimetric constraint), the catenoid (two
//! extremals) and a great circle (two coordinates), each parsed, derived,
//! compiled and solved per iteration to `tol 1e-12`, the tolerance at which
//! `tests/it/variations.rs` checks each against its closed form to 10⁻¹².
//! Issue 15 asks for each in 5 ms; for scale, SciPy's `solve_bvp` with the
//! equations and a guess written by hand takes 40–90 ms on the same
//! problems.
//!
//! Run briefly with `cargo bench --bench variations -- --warm-up-time 1 --measurement-time 3`.

use criterion::{Criterion, criterion_group, criterion_main};

use mech::session::{Mode, Report, Session};

const BRACHISTOCHRONE: &str = "along x\ncoord y\nparam g = 9.81, h = 10\n\
    L = sqrt((1 + y'^2)/(2*g*(h - y)))\nextremize from x = 0, y = 10 to x = 10, y = 5 tol 1e-12\n";

const CATENARY: &str = "along x\ncoord y\nL = y*sqrt(1 + y'^2)\n\
    extremize from x = -1, y = 1 to x = 1, y = 1 subject to integral sqrt(1 + y'^2) = 3 as lam tol 1e-12\n";

/// Runs a script from source and returns the value of its extremal.
fn extremize(source: &str) -> f64 {
    let mut session = Session::new(Mode::Script);
    let id = session.add_source("bench.mech", source);
    let mut value = f64::NAN;
    session
        .run_source(id, &mut |_, report| {
            if let Report::Extremal(e) = report {
                value = e.value;
            }
        })
        .expect("the script runs");
    value
}

const CATENOID: &str =
    "along x\ncoord y\nL = y*sqrt(1 + y'^2)\nextremize from x = -0.5, y = 1 to x = 0.5, y = 1 tol 1e-12\n";

const GREAT_CIRCLE: &str = "along s\ncoord th, ph\nL = 1/2*(th'^2 + sin(th)^2*ph'^2)\n\
    extremize from s = 0, th = 1, ph = 0 to s = 1, th = 1.2, ph = 1.5 tol 1e-12\n";

fn from_source(c: &mut Criterion) {
    let mut group = c.benchmark_group("extremize");
    group.sample_size(20);
    group.bench_function("brachistochrone", |b| b.iter(|| extremize(BRACHISTOCHRONE)));
    group.bench_function("catenary", |b| b.iter(|| extremize(CATENARY)));
    group.bench_function("catenoid", |b| b.iter(|| extremize(CATENOID)));
    group.bench_function("great_circle", |b| b.iter(|| extremize(GREAT_CIRCLE)));
    group.finish();
}

criterion_group!(benches, from_source);
criterion_main!(benches);
