//! Every example teaches something: run each and check its key numbers
//! against closed forms.

use mech::session::Report;

use super::support::{assert_close, run};

fn reports(name: &str) -> Vec<Report> {
    let src = std::fs::read_to_string(format!("examples/{name}.mech")).expect("example exists");
    run(&src).unwrap_or_else(|e| panic!("examples/{name}.mech fails:\n{e}"))
}

fn mode_frequencies(reports: &[Report]) -> Vec<f64> {
    let modes = reports.iter().rev().find_map(|r| match r {
        Report::Modes(m) => Some(m),
        _ => None,
    });
    modes.expect("the example prints modes").modes.modes.iter().map(|m| m.omega).collect()
}

fn equilibria(reports: &[Report]) -> Vec<Vec<f64>> {
    let eq = reports.iter().find_map(|r| match r {
        Report::Equilibria(e) => Some(e),
        _ => None,
    });
    eq.expect("the example prints equilibria").points.iter().map(|p| p.point.q.clone()).collect()
}

fn printed(reports: &[Report]) -> Vec<f64> {
    reports
        .iter()
        .filter_map(|r| match r {
            Report::Print { value: Some(v), .. } => Some(v[0]),
            _ => None,
        })
        .collect()
}

fn final_state(reports: &[Report]) -> Vec<(String, f64)> {
    reports
        .iter()
        .rev()
        .find_map(|r| match r {
            Report::Simulation(s) => Some(s.state.clone()),
            _ => None,
        })
        .expect("the example simulates")
}

#[test]
fn pendulum_period_is_two_pi_sqrt_l_over_g() {
    let w = mode_frequencies(&reports("pendulum"));
    assert_close(w[0], (9.81f64 / 1.0).sqrt(), 1e-9, "ω");
}

#[test]
fn double_pendulum_modes() {
    let w = mode_frequencies(&reports("double_pendulum"));
    let g = 9.81f64;
    assert_close(w[0], (g * (2.0 - 2f64.sqrt())).sqrt(), 1e-9, "slow mode");
    assert_close(w[1], (g * (2.0 + 2f64.sqrt())).sqrt(), 1e-9, "fast mode");
}

#[test]
fn coupled_oscillators_and_chain() {
    let w = mode_frequencies(&reports("coupled_oscillators"));
    assert_close(w[0], 1.0, 1e-9, "in phase");
    assert_close(w[1], 3f64.sqrt(), 1e-9, "out of phase");
    let w = mode_frequencies(&reports("chain"));
    for (j, wj) in w.iter().enumerate() {
        let exact = 2.0 * ((j as f64 + 1.0) * std::f64::consts::PI / 10.0).sin();
        assert_close(*wj, exact, 1e-9, "chain mode");
    }
}

#[test]
fn bead_on_a_fast_hoop_settles_off_the_bottom() {
    let r = reports("bead_on_hoop");
    let (g, a, w) = (9.81f64, 1.0, 4.0);
    let theta0 = (g / (a * w * w)).acos();
    assert_close(printed(&r)[0], theta0, 1e-12, "printed acos(g/(a w^2))");
    let eq = equilibria(&r);
    assert!(eq.iter().any(|q| (q[0].abs() - theta0).abs() < 1e-9), "{eq:?}");
    assert_close(mode_frequencies(&r)[0], w * theta0.sin(), 1e-9, "Ω = w sin θ0");
}

#[test]
fn kepler_circular_orbit_and_epicycles() {
    let r = reports("kepler");
    // p_phi = m r0^2 phi'0 = 1.2; a circular orbit has r = p^2/(G M m^2).
    let eq = equilibria(&r);
    assert_close(eq[0][0], 1.44, 1e-9, "circular orbit radius");
    // Radial oscillations about it have the orbital frequency: orbits close.
    assert_close(mode_frequencies(&r)[0], 1.2 / 1.44f64.powi(2), 1e-9, "epicyclic frequency");
}

#[test]
fn pendulum_on_a_sliding_cart() {
    let (big_m, m, l, g) = (2.0f64, 1.0, 1.0, 9.81);
    let w = mode_frequencies(&reports("pendulum_on_cart"));
    assert_close(w[0], (g * (big_m + m) / (big_m * l)).sqrt(), 1e-9, "ω");
}

#[test]
fn atwood_machine_accelerates_uniformly() {
    let r = reports("atwood");
    let a = (2.0 - 1.0) * 9.81 / 3.0;
    assert_close(printed(&r)[0], a, 1e-12, "printed acceleration");
    let x = final_state(&r).iter().find(|(n, _)| n == "x").map(|s| s.1).expect("x");
    assert_close(x, 0.5 * a, 1e-8, "x(1) = a/2");
}

#[test]
fn charged_particle_returns_after_one_cyclotron_period() {
    let s = final_state(&reports("charged_particle"));
    let get = |n: &str| s.iter().find(|(k, _)| k == n).map(|v| v.1).expect("state");
    // Radius m v/(q B) = 1 about the origin; period 2π m/(q B) = π.
    assert!((get("x") - 1.0).abs() < 1e-4 && get("y").abs() < 1e-4, "{s:?}");
}

#[test]
fn damped_driven_amplitude() {
    let r = reports("damped_driven");
    let (m, k, c, f0, w) = (1.0f64, 4.0, 0.2, 1.0, 1.5);
    assert_close(printed(&r)[0], f0 / ((k - m * w * w).powi(2) + (c * w).powi(2)).sqrt(), 1e-12, "amplitude");
}
