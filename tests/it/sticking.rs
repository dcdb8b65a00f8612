//! Dry friction that sticks: runs across the switching surfaces of `sign`
//! in Filippov's sense, against closed forms (a block on a spring, a block
//! on a moving belt, a box sliding to rest on the ground).

use mech::{Method, RunSettings};

use super::support::{assert_close, simulated};

/// m x'' = −k x − μ m g sign(x') from x = A at rest: each half-cycle is a
/// half-oscillation (ω = √(k/m)) about ∓d, d = μ m g / k, so each turning
/// point is 2d closer to 0 than the last, until one lies within d of 0,
/// where static friction holds the block for good.
const SPRING_BLOCK: &str = "param m = 1, k = 4, mu = 0.3, g = 1, A = 1
coord x
T = 1/2*m*x'^2
V = 1/2*k*x^2
force on x -mu*m*g*sign(x')
init x = A";

fn get(report: &mech::engine::SimReport, name: &str) -> f64 {
    report.state.iter().find(|(n, _)| n == name).map(|v| v.1).expect("a state component")
}

/// The turning points of the spring block and the time it sticks.
fn spring_block_closed_form(a: f64, d: f64, omega: f64) -> (Vec<f64>, f64) {
    let mut turning = vec![a];
    while turning.last().is_some_and(|x: &f64| x.abs() > d) {
        let x = *turning.last().unwrap_or(&0.0);
        turning.push(-(x.abs() - 2.0 * d) * x.signum());
    }
    let half_cycles = turning.len() - 1;
    (turning, half_cycles as f64 * std::f64::consts::PI / omega)
}

#[test]
fn a_block_on_a_spring_with_dry_friction_sticks_where_the_spring_cannot_overcome_it() {
    let (k, m, mu, g) = (4.0_f64, 1.0, 0.3, 1.0);
    let (d, omega) = (mu * m * g / k, (k / m).sqrt());
    let (turning, t_stick) = spring_block_closed_form(1.0, d, omega);
    let stuck_at = *turning.last().expect("a turning point");
    assert!((stuck_at - 0.05).abs() < 1e-12 && turning.len() == 8, "{turning:?}");
    let (engine, report) = simulated(SPRING_BLOCK, RunSettings::new(20.0).with_tolerances(1e-12, 1e-12));
    assert!(report.stop.is_reached(), "{:?}", report.stop);
    assert_close(get(&report, "x"), stuck_at, 1e-10, "where the block sticks");
    assert_eq!(get(&report, "x'"), 0.0, "stuck: at rest exactly");
    // Every turning point, and rest from t_stick on.
    let trajectory = &engine.last_run().expect("a run").outcome.trajectory;
    for (t, y) in trajectory.iter() {
        if t > t_stick + 1e-9 {
            assert_close(y[0], stuck_at, 1e-10, "stays stuck");
            assert_eq!(y[1], 0.0, "stays at rest at t = {t}");
        }
    }
    for (i, &x) in turning.iter().enumerate() {
        let t = i as f64 * std::f64::consts::PI / omega;
        let sample = trajectory.t.iter().position(|&s| (s - t).abs() < 1e-9).expect("a sample at each turn");
        assert_close(trajectory.state(sample)[0], x, 1e-10, "turning point");
    }
    // A fixed step sticks too (no dithering by μ g dt), at the same place.
    let (_, report) = simulated(SPRING_BLOCK, RunSettings::new(20.0).with_method(Method::Rk4).with_dt(0.001));
    assert_close(get(&report, "x"), stuck_at, 1e-10, "rk4 sticks at the same place");
    assert_eq!(get(&report, "x'"), 0.0);
}

#[test]
fn a_block_at_rest_stays_while_the_spring_is_weaker_than_static_friction() {
    // Released at x = 0.05 < d = 0.075 the block never moves; at 0.1 it does.
    let held = SPRING_BLOCK.replace("A = 1", "A = 0.05");
    let (engine, report) = simulated(&held, RunSettings::new(5.0));
    assert!(report.stop.is_reached());
    let trajectory = &engine.last_run().expect("a run").outcome.trajectory;
    assert!(trajectory.iter().all(|(_, y)| y[0] == 0.05 && y[1] == 0.0), "held by static friction");
    let (_, report) =
        simulated(&SPRING_BLOCK.replace("A = 1", "A = 0.1"), RunSettings::new(5.0).with_tolerances(1e-12, 1e-12));
    // One half-oscillation about d: 0.1 → 2d − 0.1 = 0.05, then stuck.
    assert_close(get(&report, "x"), 0.05, 1e-10, "one swing, then stuck");
}

#[test]
fn a_block_on_a_belt_rides_with_it_until_the_spring_pulls_it_off() {
    // m x'' = −k x − μ m g sign(x' − v): from x = 0 moving with the belt it
    // sticks (x = v t) until k x = μ m g, at t* = μ m g/(k v); then it slips,
    // oscillating about d = μ m g/k: x = d + (v/ω) sin ω(t − t*).
    let (m, k, mu, g, v) = (1.0_f64, 4.0, 0.3, 1.0, 0.05);
    let src = format!(
        "param m = {m}, k = {k}, mu = {mu}, g = {g}, v = {v}
coord x
T = 1/2*m*x'^2
V = 1/2*k*x^2
force on x -mu*m*g*sign(x' - v)
init x' = v"
    );
    let (d, omega) = (mu * m * g / k, (k / m).sqrt());
    let t_slip = d / v;
    let (engine, report) =
        simulated(&src, RunSettings::new(t_slip + std::f64::consts::PI / (2.0 * omega)).with_tolerances(1e-12, 1e-12));
    assert!(report.stop.is_reached(), "{:?}", report.stop);
    assert_close(get(&report, "x"), d + v / omega, 1e-10, "a quarter swing after slipping");
    assert_close(get(&report, "x'"), 0.0, 1e-10, "at the top of the swing");
    let trajectory = &engine.last_run().expect("a run").outcome.trajectory;
    for (t, y) in trajectory.iter() {
        if t <= t_slip {
            assert_close(y[0], v * t, 1e-12, "rides with the belt");
            assert_close(y[1], v, 1e-15, "at the belt's speed");
        }
    }
    // The slip starts at t*: the last sample at the belt's speed.
    let last_stuck = trajectory.iter().filter(|(_, y)| (y[1] - v).abs() < 1e-15).map(|(t, _)| t).fold(0.0, f64::max);
    assert_close(last_stuck, t_slip, 1e-9, "slips when k x reaches μ m g");
}

#[test]
fn a_box_that_slides_to_rest_on_the_ground_stays_at_rest() {
    // Friction μ|N| with N the ground's constraint force: the box stops at
    // t = v0/(μ g) after v0²/(2 μ g) and stays there.
    let (g, mu, v0) = (9.81_f64, 0.3, 3.0);
    let src = "param m = 2, g = 9.81, mu = 0.3\ncoord x, y\nparticle box mass m at (x, y)\ngravity (0, -g)\n\
               constraint ground: y = 0\nforce at (x, y) (-mu*|ground|*sign(x'), 0)\ninit x' = 3\n";
    let (engine, report) = simulated(src, RunSettings::new(3.0).with_tolerances(1e-12, 1e-12));
    assert!(report.stop.is_reached(), "{:?}", report.stop);
    assert_close(get(&report, "x"), v0 * v0 / (2.0 * mu * g), 1e-10, "stopping distance");
    assert_eq!(get(&report, "x'"), 0.0, "at rest");
    let sim = engine.last_run().expect("a run");
    let track = sim.multipliers.as_ref().expect("multipliers");
    let normal = *track.values.last().expect("N at the end");
    assert_close(normal, 2.0 * g, 1e-10, "still pressed on the ground with m g");
}

#[test]
fn user_events_and_the_sampling_grid_run_across_the_switches() {
    // x = 0 is crossed in every swing (turning points 1, −0.85, 0.7, …,
    // 0.1, then stuck at 0.05 > 0): six crossings, the first where
    // d + (1 − d) cos ωt = 0 (moving left, friction pushes right: about +d).
    let (d, omega) = (0.075_f64, 2.0_f64);
    let (session, reports) = super::support::session_after(&format!(
        "{SPRING_BLOCK}\nevents x = 0\nsimulate 20 dt 0.5 rtol 1e-12 atol 1e-12"
    ));
    let Some(mech::Report::Simulation(report)) = reports.last() else { panic!("{reports:?}") };
    assert_eq!(report.crossings.len(), 6, "{:?}", report.crossings);
    assert_close(report.crossings[0].t, (-d / (1.0 - d)).acos() / omega, 1e-10, "first crossing of x = 0");
    let trajectory = &super::support::last_run(&session).outcome.trajectory;
    assert_eq!(trajectory.len(), 41, "the dt grid, 0 to 20 by 0.5, whatever the switches");
    for (i, &t) in trajectory.t.iter().enumerate() {
        assert!((t - 0.5 * i as f64).abs() < 1e-12, "sample {i} at {t}");
    }
}

#[test]
fn a_section_counts_its_points_across_the_switches() {
    // x = 0 falling is crossed once per swing to the left (swings 1, 3, 5,
    // from 1, 0.7, 0.4, each about +d): the third point, which ends the run,
    // is in the fifth swing, x = d + (0.4 − d) cos ω(t − t4), t4 = 4π/ω.
    let (d, omega) = (0.075_f64, 2.0_f64);
    let reports =
        super::support::run(&format!("{SPRING_BLOCK}\nsimulate 20 rtol 1e-12 atol 1e-12\npoincare x = 0 falling n 3"))
            .expect("runs");
    let Some(mech::Report::Section { section, .. }) = reports.last() else { panic!("{reports:?}") };
    assert_eq!(section.points.len(), 3, "{:?}", section.points);
    let t4 = 4.0 * std::f64::consts::PI / omega;
    let expected = t4 + (-d / (0.4 - d)).acos() / omega;
    assert_close(section.points[2].t, expected, 1e-10, "the third crossing to the left");
    assert_close(section.run.t, expected, 1e-10, "the run ends there");
}
