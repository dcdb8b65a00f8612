//! Every example teaches something: run each and check its key numbers
//! against closed forms.

use mech::session::Report;

use super::support::{assert_close, last_run, printed, run, session_after};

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
    let r = reports("pendulum");
    let w = mode_frequencies(&r);
    assert_close(w[0], (9.81f64 / 1.0).sqrt(), 1e-9, "ω");
    // At 0.5 rad the period is the elliptic integral's, longer than 2π/ω.
    let period = r.iter().find_map(|x| if let Report::Period(p) = x { Some(p.period) } else { None });
    let exact = super::support::pendulum_period(9.81f64.sqrt(), 0.5);
    assert_close(period.expect("the example measures its period"), exact, 1e-10, "the period at 0.5 rad");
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
fn bead_hoop_sweep_finds_the_pitchfork_at_w_squared_g_over_a() {
    let r = reports("bead_hoop_sweep");
    assert_close(printed(&r)[0], 9.81f64.sqrt(), 1e-12, "printed sqrt(g/a)");
    let Some(Report::Swept { sweep, .. }) = r.iter().find(|r| matches!(r, Report::Swept { .. })) else {
        panic!("a sweep")
    };
    assert_eq!(sweep.rows.len(), 61);
    let bifurcations = &sweep.continuation.as_ref().expect("branches").bifurcations;
    assert_eq!(bifurcations.len(), 1, "{bifurcations:?}");
    assert_eq!(bifurcations[0].kind, mech::analysis::BifurcationKind::Pitchfork);
    assert_close(bifurcations[0].p, 9.81f64.sqrt(), 1e-10, "the pitchfork at w = sqrt(g/a)");
}

#[test]
fn kepler_circular_orbit_and_epicycles() {
    let r = reports("kepler");
    // p_phi = m r0^2 phi'0 = 1.2; a circular orbit has r = p^2/(G M m^2).
    let eq = equilibria(&r);
    assert_close(eq[0][0], 1.44, 1e-9, "circular orbit radius");
    // Radial oscillations about it have the orbital frequency: orbits close.
    assert_close(mode_frequencies(&r)[0], 1.2 / 1.44f64.powi(2), 1e-9, "epicyclic frequency");
    // Ten periods of the ellipse with `method taylor`: back at r = 1, φ' = 1.2.
    let back = printed(&r);
    assert_close(back[0], 1.0, 1e-11, "r after ten periods");
    assert_close(back[1], 1.2, 1e-11, "φ' after ten periods");
}

#[test]
fn pendulum_on_a_sliding_cart() {
    let (big_m, m, l, g) = (2.0f64, 1.0, 1.0, 9.81);
    let w = mode_frequencies(&reports("pendulum_on_cart"));
    assert_close(w[0], (g * (big_m + m) / (big_m * l)).sqrt(), 1e-9, "ω");
}

#[test]
fn cart_pole_has_the_textbook_input_matrix() {
    let (big_m, m, l, g) = (1.5f64, 0.4, 0.8, 9.81);
    let r = reports("cart_pole");
    let Some(Report::Linearize(lin)) = r.first() else { panic!("the example linearizes first") };
    assert_close(lin.first_order[3][1], (big_m + m) * g / (big_m * l), 1e-12, "θ'' per θ");
    assert_close(lin.input_matrix[2][0], 1.0 / big_m, 1e-12, "B x'");
    assert_close(lin.input_matrix[3][0], -1.0 / (big_m * l), 1e-12, "B θ'");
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
fn sliding_box_decelerates_at_mu_g_against_the_normal_force_m_g() {
    let r = reports("sliding_box");
    let (m, g, mu, v0) = (2.0, 9.81, 0.3, 3.0);
    let values = printed(&r);
    assert_close(values[0], v0 / (mu * g), 1e-12, "stopping time");
    assert_close(values[1], v0 * v0 / (2.0 * mu * g), 1e-12, "stopping distance");
    assert_close(values[2], m * g, 1e-10, "the normal force is the multiplier `ground`");
    let Some(Report::Simulation(first)) = r.iter().find(|x| matches!(x, Report::Simulation(_))) else {
        panic!("the example simulates")
    };
    let get = |n: &str| first.state.iter().find(|(k, _)| k == n).map(|v| v.1).expect("state");
    assert_close(get("x"), v0 - 0.5 * mu * g, 1e-8, "x(1) = v0 - mu g/2");
    assert_close(get("x'"), v0 - mu * g, 1e-8, "x'(1) = v0 - mu g");
    // At the default tolerances (1e-9), over three seconds.
    assert_close(values[3], v0 * v0 / (2.0 * mu * g), 1e-7, "at rest where it stopped");
    assert_eq!(values[4], 0.0, "held by static friction");
}

#[test]
fn stick_slip_turning_points_fall_by_2d_and_the_block_sticks_within_d() {
    let r = reports("stick_slip");
    let (m, k, mu, g) = (1.0_f64, 4.0, 0.3, 1.0);
    let (d, omega) = (mu * m * g / k, (k / m).sqrt());
    let Some(Report::Simulation(run)) = r.iter().find(|x| matches!(x, Report::Simulation(_))) else { panic!("a run") };
    let mut x = 1.0_f64;
    for (i, crossing) in run.crossings.iter().enumerate() {
        x = -(x.abs() - 2.0 * d) * x.signum();
        assert_close(crossing.t, (i + 1) as f64 * std::f64::consts::PI / omega, 1e-10, "half a period per swing");
        assert_close(crossing.state[0], x, 1e-10, "each turning point 2d closer to 0");
    }
    assert!(x.abs() <= d && run.crossings.len() == 7, "stuck within d of the centre: {x}");
    assert_close(printed(&r)[0], x, 1e-10, "where it sticks");
    assert_eq!(printed(&r)[1], 0.0, "at rest");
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

/// The times at which `value(state)` crosses zero downwards, linearly
/// interpolated between the samples of the last run.
fn downward_crossings(sim: &mech::simulation::Simulation, value: impl Fn(&[f64]) -> f64) -> Vec<f64> {
    let traj = &sim.outcome.trajectory;
    let mut crossings = Vec::new();
    for i in 1..traj.len() {
        let (a, b) = (value(traj.state(i - 1)), value(traj.state(i)));
        if a > 0.0 && b <= 0.0 {
            crossings.push(traj.t[i - 1] + (traj.t[i] - traj.t[i - 1]) * a / (a - b));
        }
    }
    crossings
}

#[test]
fn heavy_top_precesses_steadily_and_nutates_between_two_tilts() {
    let src = std::fs::read_to_string("examples/heavy_top.mech").expect("example exists");
    let (session, r) = session_after(&src);
    let (m, rad, l, g, w3) = (0.5f64, 0.04, 0.03, 9.81, 150.0);
    let theta0 = std::f64::consts::FRAC_PI_3;
    let (i1, i3) = (m * rad * rad / 4.0, m * rad * rad / 2.0);
    let a = i1 + m * l * l;
    let (b, mgl) = (i3 * w3, m * g * l);
    // p_phi, p_psi and h are conserved.
    let conserved = r.iter().find_map(|r| match r {
        Report::Conserved(c) => Some(c),
        _ => None,
    });
    let conserved = conserved.expect("the example prints `conserved`");
    assert!(conserved.energy_conserved);
    let momenta: Vec<&str> = conserved.momenta.iter().map(|p| p.coord.as_str()).collect();
    assert_eq!(momenta, ["phi", "psi"]);
    assert!(conserved.momenta.iter().all(|p| p.conserved), "{:?}", conserved.momenta);
    // Steady precession: M g l = phi' (I3 w3 - A phi' cos theta0), slow root,
    // near the fast-top estimate M g l/(I3 w3).
    let slow = (b - (b * b - 4.0 * a * mgl * theta0.cos()).sqrt()) / (2.0 * a * theta0.cos());
    let p = printed(&r);
    assert_close(p[0], slow, 1e-12, "slow precession rate");
    assert_close(slow * (b - a * slow * theta0.cos()), mgl, 1e-12, "the steady-precession condition");
    assert_close(p[1], mgl / b, 1e-12, "fast-top estimate");
    assert!((slow - mgl / b).abs() < 0.02 * slow, "the estimate is within 2%");
    // The search with p_phi and p_psi held finds the cone theta0 ...
    let eq = equilibria(&r);
    assert_eq!(eq.len(), 1, "{eq:?}");
    assert_close(eq[0][0], theta0, 1e-9, "steady tilt");
    // ... about which the axis nutates at Omega.
    let omega = ((b / a - 2.0 * slow * theta0.cos()).powi(2) + (slow * theta0.sin()).powi(2)).sqrt();
    assert_close(mode_frequencies(&r)[0], omega, 1e-7, "nutation frequency");
    assert_close(p[2], omega, 1e-12, "printed nutation frequency");
    // Released without precession, theta runs between theta0 and theta2,
    // the root in (-1, 1) of 2 A M g l u^2 - b^2 u + b^2 cos theta0 - 2 A M g l = 0.
    let k = a * mgl;
    let (qa, qb, qc) = (2.0 * k, -b * b, b * b * theta0.cos() - 2.0 * k);
    let u2 = (-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    let theta2 = u2.acos();
    assert_close(p[3], theta2, 1e-12, "printed lowest tilt");
    let sim = last_run(&session);
    let traj = &sim.outcome.trajectory;
    let thetas: Vec<f64> = (0..traj.len()).map(|i| traj.state(i)[1]).collect();
    let (lo, hi) = thetas.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &t| (lo.min(t), hi.max(t)));
    assert!((lo - theta0).abs() < 1e-7, "highest tilt {lo} vs {theta0}");
    assert!((hi - theta2).abs() < 2e-5, "lowest tilt {hi} vs {theta2}");
    // The momenta stay at their initial values: p_psi = I3 w3, p_phi = I3 w3 cos theta0.
    let s = final_state(&r);
    let get = |n: &str| s.iter().find(|(k, _)| k == n).map(|v| v.1).expect("state");
    let (th, ph, ps) = (get("theta"), get("phi'"), get("psi'"));
    let w3_end = ps + ph * th.cos();
    assert_close(i3 * w3_end, b, 1e-8, "p_psi");
    assert_close(a * ph * th.sin().powi(2) + i3 * w3_end * th.cos(), b * theta0.cos(), 1e-8, "p_phi");
    // On average it precesses at about M g l/(I3 w3).
    let mean = get("phi") / 0.5;
    assert!((mean - mgl / b).abs() < 0.03 * mgl / b, "mean precession {mean} vs {}", mgl / b);
}

#[test]
fn a_fast_rolling_disk_stays_upright_and_wobbles_at_the_closed_form_rate() {
    let src = std::fs::read_to_string("examples/rolling_disk.mech").expect("example exists");
    let (session, r) = session_after(&src);
    let (rad, g, w) = (0.1f64, 9.81, 20.0);
    let p = printed(&r);
    assert_close(p[0], (g / (3.0 * rad)).sqrt(), 1e-12, "slowest stable spin");
    let omega = ((12.0 * w * w - 4.0 * g / rad) / 5.0).sqrt();
    assert_close(p[1], omega, 1e-12, "printed wobble frequency");
    let sim = last_run(&session);
    // The lean theta - pi/2 oscillates with period 2 pi/Omega.
    let crossings = downward_crossings(sim, |y| y[3] - std::f64::consts::FRAC_PI_2);
    assert!(crossings.len() >= 8, "{crossings:?}");
    let period = (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    assert_close(2.0 * std::f64::consts::PI / period, omega, 1e-5, "wobble frequency");
    // It rolls on at speed R W, its spin unchanged, the energy conserved and
    // the contact point at rest.
    let s = final_state(&r);
    let get = |n: &str| s.iter().find(|(k, _)| k == n).map(|v| v.1).expect("state");
    assert_close(get("psi'"), -w, 1e-5, "spin");
    assert_close(get("x"), 2.0 * rad * w, 1e-4, "distance rolled");
    let energy = sim.energy.as_ref().expect("h is conserved");
    assert!(energy.max_rel_drift < 1e-9, "{energy:?}");
    let report = r.iter().rev().find_map(|r| match r {
        Report::Simulation(s) => s.constraint_residual,
        _ => None,
    });
    let (positions, velocities) = report.expect("a constrained run reports its residual");
    assert!(positions < 1e-10 && velocities < 1e-10, "{positions} {velocities}");
}

#[test]
fn the_quaternion_coin_rolls_as_the_euler_angle_coin_does() {
    // The same coin from the same state, its orientation by z-x-z Euler
    // angles and by a unit quaternion: the centre and the disk's axis agree
    // along the run, which stays near upright, far from the flat disk.
    let tight = "simulate 2 dt 0.001 rtol 1e-12 atol 1e-12\n";
    let at_times = |axis: &str| {
        ["t = 0.5", "t = 1", "t = 1.5", "end"]
            .iter()
            .map(|at| format!("print (x, y, 0) at {at}\nprint {axis} at {at}\n"))
            .collect::<String>()
    };
    let euler = std::fs::read_to_string("examples/rolling_disk.mech").expect("example exists");
    let euler = euler.replace("simulate 2 dt 0.001\n", &format!("{tight}{}", at_times("euler_axis(phi, theta)")));
    let quaternion = std::fs::read_to_string("examples/rolling_disk_quaternion.mech").expect("example exists");
    let (before, _) = quaternion.split_once("simulate 2 dt 0.001\n").expect("the example simulates");
    let quaternion = format!("{before}{tight}{}", at_times("coin.axis(3)"));
    let (euler, quaternion) =
        (run(&euler).unwrap_or_else(|e| panic!("{e}")), run(&quaternion).unwrap_or_else(|e| panic!("{e}")));
    let (a, b) = (super::support::printed_vectors(&euler), super::support::printed_vectors(&quaternion));
    assert_eq!(a.len(), b.len() + 1, "the Euler coin prints one closed form more");
    for (i, (u, v)) in a[2..].iter().zip(&b[1..]).enumerate() {
        let what = if i % 2 == 0 { "the centre (x, y)" } else { "the disk's axis" };
        for (p, q) in u.iter().zip(v) {
            assert!((p - q).abs() < 1e-9, "{what} at print {i}: {u:?} vs {v:?}");
        }
    }
    // The coin rolled on at R W = 2 and wobbled: its axis moved off −y.
    let end = &b[b.len() - 2];
    assert!((end[0] - 4.0).abs() < 1e-3, "{end:?}");
    // Its energy stays, its wobble is the printed closed form, and its contact point is at rest.
    let r = reports("rolling_disk_quaternion");
    let (rad, g, w) = (0.1f64, 9.81, 20.0);
    assert_close(printed(&r)[0], ((12.0 * w * w - 4.0 * g / rad) / 5.0).sqrt(), 1e-12, "printed wobble");
    let sim = r.iter().rev().find_map(|x| if let Report::Simulation(s) = x { Some(s) } else { None });
    let sim = sim.expect("the example simulates");
    let energy = sim.energy.as_ref().expect("the energy is conserved");
    assert!(energy.max_rel_drift < 1e-8, "{energy:?}");
    let (positions, velocities) = sim.constraint_residual.expect("a constrained run reports its residual");
    assert!(positions < 1e-10 && velocities < 1e-10, "{positions} {velocities}");
}

#[test]
fn henon_heiles_section_lies_on_its_energy_surface_on_one_closed_curve() {
    let r = reports("henon_heiles");
    let section = r
        .iter()
        .find_map(|x| if let Report::Section { section, .. } = x { Some(section) } else { None })
        .expect("the example takes a section");
    assert_eq!(section.points.len(), 300);
    let energy = |s: &[f64]| {
        let (x, y, vx, vy) = (s[0], s[1], s[2], s[3]);
        (vx * vx + vy * vy) / 2.0 + (x * x + y * y) / 2.0 + x * x * y - y * y * y / 3.0
    };
    for p in &section.points {
        assert!(p.state[0].abs() < 1e-10 && p.state[2] > 0.0, "on x = 0, rising: {:?}", p.state);
        assert!((energy(&p.state) - 0.125).abs() < 1e-10, "h = {}", energy(&p.state));
    }
    // A regular orbit: the points (y, y') turn round one centre, between the
    // turning points of y on the section, y0 = 0.1 being the innermost.
    let ys: Vec<f64> = section.points.iter().map(|p| p.state[1]).collect();
    let lowest = ys.iter().copied().fold(f64::INFINITY, f64::min);
    assert!((lowest - 0.1).abs() < 1e-3, "the curve's lowest y is the start's: {lowest}");
    // The regular orbit's spectrum: near zero, summing to zero.
    let l = r.iter().find_map(|x| if let Report::Lyapunov(l) = x { Some(l) } else { None }).expect("exponents");
    assert_eq!(l.exponents.len(), 4);
    assert!(l.exponents.iter().all(|x| x.abs() < 2.0 * 1000f64.ln() / 1000.0), "{:?}", l.exponents);
    assert!(l.exponents.iter().sum::<f64>().abs() < 1e-6, "{:?}", l.exponents);
}

#[test]
fn the_lagrange_points_of_earth_and_moon_with_stable_l4_and_l5() {
    let r = reports("lagrange_points");
    let mu: f64 = 0.01215;
    let points = equilibria(&r);
    assert_eq!(points.len(), 5, "L1 to L5");
    let Some(Report::Equilibria(e)) = r.iter().find(|x| matches!(x, Report::Equilibria(_))) else {
        panic!("equilibria")
    };
    let root = (1.0 - 27.0 * mu * (1.0 - mu)).sqrt();
    for p in e.points.iter().filter(|p| p.point.q[1].abs() > 0.1) {
        assert_close(p.point.q[0], 0.5 - mu, 1e-10, "L4/L5 x");
        assert_close(p.point.q[1].abs(), 3f64.sqrt() / 2.0, 1e-10, "L4/L5 |y|");
        assert_close(p.point.frequencies[0], ((1.0 - root) / 2.0).sqrt(), 1e-8, "slow L4 frequency");
        assert_close(p.point.frequencies[1], ((1.0 + root) / 2.0).sqrt(), 1e-8, "fast L4 frequency");
    }
}

#[test]
fn foucault_s_plane_of_swing_turns_at_w_sin_latitude() {
    let r = reports("foucault");
    let values = printed(&r);
    let (rate, angle) = (values[0], values[1]);
    assert_close(rate, 0.02 * (48.85f64.to_radians()).sin(), 1e-12, "W sin(lat)");
    // After 17 swings, at a turning point, the plane has turned by −W sin(lat)·t, to
    // O(W/ω0) = 1% (W is exaggerated; the bob starts at rest in the turning laboratory).
    let t = 59.087;
    assert!((angle + t * rate).abs() < 0.015 * t * rate, "turned {angle}, expected {}", -t * rate);
}

#[test]
fn the_bead_on_a_spinning_parabola_loses_the_bottom_at_w2_equal_g_k() {
    let r = reports("rotating_parabola");
    let (g, k) = (9.81f64, 2.0f64);
    assert_close(printed(&r)[0], (g * k).sqrt(), 1e-12, "the critical rate");
    let found: Vec<_> = r.iter().filter_map(|x| if let Report::Equilibria(e) = x { Some(e) } else { None }).collect();
    assert_eq!(found.len(), 2);
    let below = &found[0].points[0].point;
    assert_eq!(below.stability, mech::analysis::Stability::Stable);
    assert_close(below.frequencies[0], (g * k - 16.0).sqrt(), 1e-10, "ω² = g k − w² at w = 4");
    let above = &found[1].points[0].point;
    assert_eq!(above.stability, mech::analysis::Stability::Unstable);
    let growth = above.eigenvalues.iter().map(|&(re, _)| re).fold(f64::MIN, f64::max);
    assert_close(growth, (25.0 - g * k).sqrt(), 1e-10, "growth √(w² − g k) at w = 5");
}

#[test]
fn cube_corner_has_principal_moments_ma2_over_6_and_11ma2_over_12() {
    let r = reports("cube_corner");
    let tensors: Vec<&mech::session::report::InertiaReport> =
        r.iter().filter_map(|x| if let Report::Inertia(i) = x { Some(i) } else { None }).collect();
    let corner = tensors[0];
    // M = a = 1: 2/3 on the diagonal, −1/4 off it, principal 1/6, 11/12, 11/12.
    for i in 0..3 {
        for j in 0..3 {
            let expected = if i == j { 2.0 / 3.0 } else { -0.25 };
            assert_close(corner.tensor[i][j], expected, 1e-15, "the tensor about the corner");
        }
    }
    for (m, e) in corner.principal.moments.iter().zip([1.0 / 6.0, 11.0 / 12.0, 11.0 / 12.0]) {
        assert_close(*m, e, 1e-14, "a principal moment");
    }
    assert_eq!(corner.principal.symmetry, mech::analysis::principal::Symmetry::Axial { axis: 0 });
    // Eight point masses M/8 at the corners: Ma²/2 about every axis through the centre.
    for (k, m) in tensors[1].principal.moments.iter().enumerate() {
        assert_close(*m, 0.5, 1e-15, &format!("corner masses, moment {k}"));
    }
    let p = printed(&r);
    assert_close(p[0], 1.0 / 6.0, 1e-15, "the moment about the diagonal");
    assert_close(p[1], 2.0 / 3.0, 1e-15, "the moment about an edge");
}

#[test]
fn fermat_bends_the_ray_by_snells_law() {
    // x is cyclic along y: n sin θ = n x'/√(1 + x'²) is the same in air
    // (n1 = 1, at y = -1) and in glass (n2 = 1.5, at y = 1), and equals ∂L/∂x'.
    let reports = reports("fermat");
    let e = reports
        .iter()
        .find_map(|r| match r {
            Report::Extremal(e) => Some(e),
            _ => None,
        })
        .expect("the example extremizes");
    let p = e.integrals.iter().find(|i| i.name == "p_x").expect("x is cyclic").value;
    let slopes = printed(&reports);
    // n at the ends, 1 + 0.5/(1 + e^(±20)): the layer is not quite a step.
    let n = |y: f64| 1.0 + 0.5 / (1.0 + (-y / 0.05f64).exp());
    let sin = |s: f64| s / (1.0 + s * s).sqrt();
    assert_close(n(-1.0) * sin(slopes[0]), p, 1e-9, "n1 sin θ1");
    assert_close(n(1.0) * sin(slopes[1]), p, 1e-9, "n2 sin θ2");
    assert!(sin(slopes[1]) < sin(slopes[0]), "the ray bends toward the normal in glass");
}

#[test]
fn the_sleeping_top_is_held_upright_by_its_spin_above_two_sqrt_i1_m_g_l_over_c() {
    let r = reports("sleeping_top");
    let (m, l, g, a0, c) = (0.5f64, 0.03f64, 9.81f64, 2e-4f64, 4e-4f64);
    let i1 = a0 + m * l * l;
    let p = printed(&r);
    assert_close(p[0], 2.0 * (i1 * m * g * l).sqrt() / c, 1e-12, "the threshold");
    // Above it (W = 60) the modes are the closed form's |λ − W|, printed beside them.
    let w = mode_frequencies(&r);
    let root = (c * c * 3600.0 - 4.0 * i1 * m * g * l).sqrt();
    let mut expected = [((c * 60.0 + root) / (2.0 * i1) - 60.0).abs(), ((c * 60.0 - root) / (2.0 * i1) - 60.0).abs()];
    expected.sort_by(f64::total_cmp);
    assert_close(w[0], 0.0, 1e-9, "turning about its own axis costs nothing");
    assert_close(w[1], expected[0], 1e-8 * expected[0], "the slow frequency");
    assert_close(w[2], expected[1], 1e-8 * expected[1], "the fast frequency");
    assert_close(p[1], expected[0], 1e-12, "printed");
    // Tilted by 0.01 rad, it stays near upright for a second.
    assert!(p[3] > 0.9999 * (0.01f64).cos() - 1e-3, "cos tilt {}", p[3]);
    // Below it (W = 40) it is unstable, growing at √(4 I1 M g l − C² W²)/(2 I1).
    let below = r.iter().filter_map(|x| if let Report::Equilibria(e) = x { Some(e) } else { None }).nth(1);
    let below = below.expect("a second search");
    let upright = below.families.first().map(|f| &f.branch.representative).expect("the upright family");
    assert_eq!(upright.stability, mech::analysis::Stability::Unstable);
    let growth = upright.eigenvalues.iter().fold(0.0f64, |a, e| a.max(e.0));
    let expected = (4.0 * i1 * m * g * l - c * c * 1600.0).sqrt() / (2.0 * i1);
    assert_close(growth, expected, 1e-8 * expected, "the growth rate");
}

#[test]
fn the_free_top_precesses_at_c_minus_a_over_a_w3_in_the_body() {
    let r = reports("free_top");
    let p: Vec<Vec<f64>> = r
        .iter()
        .filter_map(|x| match x {
            Report::Print(mech::session::report::PrintReport { value: Some(v), .. }) => Some(v.clone()),
            _ => None,
        })
        .collect();
    let (a, c) = (1.2f64, 2.1f64);
    let rate = (c - a) / a * 3.0;
    assert_close(p[0][0], rate, 1e-15, "the body-frame rate");
    let angle = rate * 20.0;
    let omega = [0.4 * angle.cos() + 0.3 * angle.sin(), 0.4 * angle.sin() - 0.3 * angle.cos(), 3.0];
    for i in 0..3 {
        assert_close(p[2][i], omega[i], 1e-9, "ω after 20 s");
    }
    // |L| at the start is √((A ω1)² + (A ω2)² + (C ω3)²); L stays put.
    let l = ((a * 0.4).powi(2) + (a * 0.3).powi(2) + (c * 3.0).powi(2)).sqrt();
    assert_close(p[1][0], l / a, 1e-12, "|L|/A");
    let l_end = (p[3][0].powi(2) + p[3][1].powi(2) + p[3][2].powi(2)).sqrt();
    assert_close(l_end, l, 1e-10, "|L| at the end");
    assert!(p[5][0].abs() < 1e-12, "|q| = 1: {}", p[5][0]);
}

#[test]
fn the_tennis_racket_flips_with_the_period_of_the_elliptic_integral() {
    let r = reports("tennis_racket");
    let Some(Report::Simulation(s)) = r.iter().find(|x| matches!(x, Report::Simulation(_))) else { panic!("a run") };
    // plate_axes(M, a, b): M b²/12, M a²/12, M (a² + b²)/12.
    let (m, a, b) = (0.3f64, 0.4f64, 0.3f64);
    let i = [m * b * b / 12.0, m * a * a / 12.0, m * (a * a + b * b) / 12.0];
    let w = [0.01f64, 10.0, 0.01];
    let e2: f64 = (0..3).map(|k| i[k] * w[k] * w[k]).sum();
    let l2: f64 = (0..3).map(|k| i[k] * i[k] * w[k] * w[k]).sum();
    assert!(l2 > e2 * i[1], "the case of the example's comment");
    let lambda = ((i[2] - i[1]) * (l2 - e2 * i[0]) / (i[0] * i[1] * i[2])).sqrt();
    let k2 = (i[1] - i[0]) * (e2 * i[2] - l2) / ((i[2] - i[1]) * (l2 - e2 * i[0]));
    let period = 4.0 * super::support::elliptic_k(k2.sqrt()) / lambda;
    let times: Vec<f64> = s.crossings.iter().map(|c| c.t).collect();
    assert_eq!(times.len(), 3, "{times:?}");
    for pair in times.windows(2) {
        assert_close(pair[1] - pair[0], period, 1e-8 * period, "4K(k)/λ");
    }
    // The spin axis has turned over: axis 2 points down after the third flip.
    let axes: Vec<Vec<f64>> = r
        .iter()
        .filter_map(|x| match x {
            Report::Print(mech::session::report::PrintReport { value: Some(v), .. }) if v.len() == 3 => Some(v.clone()),
            _ => None,
        })
        .collect();
    assert_close(axes[1][2], 1.0, 1e-15, "axis 2 starts along z");
    assert!(axes[2][2] < -0.99, "and ends nearly along −z: {:?}", axes[2]);
}
