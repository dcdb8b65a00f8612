//! `method taylor`: closed forms on the compiled path (a constant mass
//! matrix: Kepler in Cartesian coordinates, the pendulum, Hénon–Heiles)
//! and on the interpreted one (a mass matrix that varies: the chain
//! references are in `simulate.rs`), events on the series, and the models
//! it refuses, each a located error.

use mech::session::Report;

use super::support::{assert_close, elliptic_k, errors, exponents, run, section};

/// The final state of the first `simulate` of a script, by name.
fn final_state(src: &str) -> (mech::engine::SimReport, impl Fn(&str) -> f64) {
    let reports = run(src).unwrap_or_else(|e| panic!("{e}"));
    let sim = reports
        .into_iter()
        .find_map(|r| match r {
            Report::Simulation(s) => Some(s),
            _ => None,
        })
        .expect("the script simulates");
    let state = sim.state.clone();
    let value = move |name: &str| state.iter().find(|(n, _)| n == name).map(|(_, v)| *v).expect("a state name");
    (sim, value)
}

#[test]
fn a_kepler_ellipse_closes_after_ten_periods_and_keeps_energy_and_angular_momentum() {
    // GM = 1, r = 1, v = 1.2 across: a = 1/(2 − v²), T = 2π a^{3/2}.
    let a: f64 = 1.0 / (2.0 - 1.44);
    let period = 2.0 * std::f64::consts::PI * a.powf(1.5);
    let src = format!(
        "coord x, y\nL = (x'^2 + y'^2)/2 + 1/sqrt(x^2 + y^2)\ninit x = 1, y = 0, x' = 0, y' = 1.2\n\
         simulate {} method taylor rtol 1e-15 atol 1e-15\n",
        10.0 * period
    );
    let (sim, value) = final_state(&src);
    assert!(sim.stop.is_reached(), "{:?}", sim.stop);
    for (name, start) in [("x", 1.0), ("y", 0.0), ("x'", 0.0), ("y'", 1.2)] {
        assert!((value(name) - start).abs() < 1e-11, "{name} = {} after ten periods, started at {start}", value(name));
    }
    let energy = sim.energy.as_ref().expect("energy is conserved");
    assert!(energy.max_rel_drift < 1e-13, "energy drift {:e}", energy.max_rel_drift);
    let momentum = value("x") * value("y'") - value("y") * value("x'");
    assert_close(momentum, 1.2, 1e-12, "angular momentum");
}

#[test]
fn a_pendulum_swinging_to_two_radians_keeps_the_elliptic_period() {
    // θ'' = −(g/ℓ) sin θ from θ0 = 2 at rest: after one period 4K(sin(θ0/2))/ω0 it is back.
    let (g, l, theta0): (f64, f64, f64) = (9.81, 0.7, 2.0);
    let omega0 = (g / l).sqrt();
    let period = 4.0 * elliptic_k((theta0 / 2.0).sin()) / omega0;
    let src = format!(
        "param g = {g}, l = {l}\ncoord th: angle\nL = l^2*th'^2/2 + g*l*cos(th)\ninit th = {theta0}\n\
         simulate {period} method taylor rtol 1e-14 atol 1e-14\n"
    );
    let (sim, value) = final_state(&src);
    assert!(sim.stop.is_reached());
    assert!((value("th") - theta0).abs() < 1e-11, "θ = {} after one period", value("th"));
    assert!(value("th'").abs() < 1e-10, "θ' = {} after one period", value("th'"));
}

#[test]
fn a_driven_oscillator_follows_its_closed_form() {
    // x'' + x = cos(2t) from rest at x = 0: x = (cos t − cos 2t)/3.
    let src = "coord x\nL = x'^2/2 - x^2/2 + x*cos(2*t)\nsimulate 30 method taylor rtol 1e-14 atol 1e-14\n";
    let (sim, value) = final_state(src);
    assert!(sim.stop.is_reached());
    let t: f64 = 30.0;
    assert_close(value("x"), (t.cos() - (2.0 * t).cos()) / 3.0, 1e-12, "x(30)");
    assert_close(value("x'"), (-t.sin() + 2.0 * (2.0 * t).sin()) / 3.0, 1e-12, "x'(30)");
}

/// Hénon–Heiles at E = 1/8, started on the section x = 0 (y0 = 0.1: a regular orbit).
const HENON_HEILES: &str = "param E = 1/8, y0 = 0.1\ncoord x, y\nL = (x'^2 + y'^2)/2 - (x^2 + y^2)/2 - x^2*y + y^3/3\n\
                            init x = 0, y = y0, y' = 0, x' = sqrt(2*E - y0^2 + 2*y0^3/3)\n";

#[test]
fn henon_heiles_sections_lie_on_the_energy_surface_and_match_dop853() {
    let model = HENON_HEILES;
    let taylor =
        section(&format!("{model}simulate 10 method taylor rtol 1e-15 atol 1e-15\npoincare x = 0 rising n 300"));
    let reference = section(&format!("{model}simulate 10 rtol 1e-13 atol 1e-13\npoincare x = 0 rising n 300"));
    assert_eq!(taylor.points.len(), 300);
    for p in &taylor.points {
        let (x, y, vx, vy) = (p.state[0], p.state[1], p.state[2], p.state[3]);
        let h = (vx * vx + vy * vy) / 2.0 + (x * x + y * y) / 2.0 + x * x * y - y * y * y / 3.0;
        assert!((h - 0.125).abs() < 1e-14, "h = {h} at t = {}", p.t);
        // Crossings are located to 1e-13 |t| in time.
        assert!(x.abs() < 1e-13 * p.t.max(1.0), "x = {x} on the section at t = {}", p.t);
    }
    // The regular orbit (y0 = 0.1) keeps DOP853's crossings to its tolerance.
    for (a, b) in taylor.points.iter().zip(&reference.points) {
        assert!((a.t - b.t).abs() < 1e-8, "crossing at {} vs {}", a.t, b.t);
    }
}

#[test]
fn models_without_a_series_are_located_errors() {
    let cases = [
        (
            "param g = 9.81\ncoord x, y\nconstraint x^2 + y^2 = 1\nL = (x'^2 + y'^2)/2 - g*y\ninit x = 1, y = 0\n\
             simulate 1 method taylor\n",
            "constraints",
        ),
        ("coord x\nL = x'^2/2 - x^2/2\ninit x = 1\nsimulate 1 method taylor canonical\n", "canonical"),
    ];
    for (src, words) in cases {
        let (diagnostics, rendered) = errors(src);
        assert!(!diagnostics.is_empty(), "{src}");
        assert!(rendered.contains("taylor") && rendered.contains(words), "{src}\n{rendered}");
        assert!(rendered.contains("bad.mech:"), "located: {rendered}");
    }
}

#[test]
fn lyapunov_after_a_taylor_run_integrates_the_tangents_with_dop853_at_its_tolerances() {
    // The tangent equations have no series: the exponents after a Taylor
    // run are DOP853's at the same tolerances, bit for bit.
    let model = HENON_HEILES;
    let after_taylor =
        exponents(&format!("{model}simulate 10 method taylor rtol 1e-11 atol 1e-11\nlyapunov 200 spectrum"));
    let dop853 = exponents(&format!("{model}simulate 10 method dop853 rtol 1e-11 atol 1e-11\nlyapunov 200 spectrum"));
    assert_eq!(after_taylor.run.method, mech::numeric::ode::Method::Dop853);
    assert_eq!((after_taylor.run.rtol, after_taylor.run.atol), (1e-11, 1e-11));
    assert_eq!(after_taylor.exponents, dop853.exponents);
    // A Hamiltonian system's spectrum: ± pairs summing to zero.
    let sum: f64 = after_taylor.exponents.iter().sum();
    assert!(sum.abs() < 1e-6, "the exponents sum to {sum}");
}
