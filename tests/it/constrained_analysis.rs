//! Equilibria and normal modes of constrained models (issue 5), on the
//! constraint manifold: the same physics as in coordinates that satisfy the
//! constraints, against closed forms; rigid bodies held by constraints; and
//! the located error for an analysis where the coordinates are singular.

use mech::analysis::Stability;
use mech::session::Report;
use mech::session::report::{EquilibriaReport, ModesReport};

use super::support::{assert_close, errors, run};

/// The `equilibria` report and the `modes` report of `model` followed by
/// `equilibria` and `modes`.
fn analyze(model: &str) -> (EquilibriaReport, ModesReport) {
    let reports = run(&format!("{model}\nequilibria\nmodes\n")).unwrap_or_else(|e| panic!("the script fails:\n{e}"));
    match reports.as_slice() {
        [.., Report::Equilibria(e), Report::Modes(m)] => (e.clone(), m.clone()),
        other => panic!("expected equilibria and modes reports, got {other:?}"),
    }
}

/// A pendulum of length l in Cartesian coordinates, held by a rod constraint.
const CARTESIAN: &str = "param m = 1.3, l = 0.8, g = 9.81
coord x, y
particle bob mass m at (x, y)
gravity (0, -g)
constraint rod: x^2 + y^2 = l^2
init x = 0.3, y = -0.7";

/// The same pendulum in its angle.
const ANGLE: &str = "param m = 1.3, l = 0.8, g = 9.81
coord theta: angle
particle bob mass m at l*(sin(theta), -cos(theta))
gravity (0, -g)";

#[test]
fn a_cartesian_pendulum_has_the_equilibria_and_frequency_of_the_angle_form() {
    let (l, g) = (0.8, 9.81);
    let (cartesian, cartesian_modes) = analyze(CARTESIAN);
    let (angle, angle_modes) = analyze(ANGLE);
    assert_eq!(cartesian.points.len(), 2, "{cartesian:?}");
    assert_eq!(angle.points.len(), 2, "{angle:?}");
    assert!(cartesian.families.is_empty() && cartesian.singular.is_empty());
    for (c, a) in cartesian.points.iter().zip(&angle.points) {
        assert_eq!(c.point.stability, a.point.stability);
        // Each equilibrium in (x, y) is the bob's position at the angle's equilibrium.
        let theta = a.point.q[0];
        assert_close(c.point.q[0], l * theta.sin(), 1e-12, "x");
        assert_close(c.point.q[1], -l * theta.cos(), 1e-12, "y");
        assert_eq!(c.point.frequencies.len(), a.point.frequencies.len());
        for (wc, wa) in c.point.frequencies.iter().zip(&a.point.frequencies) {
            assert_close(*wc, *wa, 1e-10, "omega");
        }
        assert_eq!(c.point.eigenvalues.len(), 2, "one degree of freedom: {:?}", c.point.eigenvalues);
    }
    assert_eq!(cartesian.points[0].point.stability, Stability::Stable);
    assert_close(cartesian.points[0].point.frequencies[0], (g / l).sqrt(), 1e-10, "omega = sqrt(g/l)");
    assert_eq!(cartesian.points[1].point.stability, Stability::Unstable);
    // The rod's multiplier at rest: the force rod·(2x, 2y) balances the weight, so
    // −2 l rod = m g at the bottom (tension) and −m g at the top (compression).
    let m = 1.3;
    assert_eq!(cartesian.constraints, vec!["rod".to_string()]);
    assert_close(cartesian.points[0].multipliers[0], -m * g / (2.0 * l), 1e-12, "tension at the bottom");
    assert_close(cartesian.points[1].multipliers[0], m * g / (2.0 * l), 1e-12, "thrust at the top");
    assert!(angle.constraints.is_empty() && angle.points[0].multipliers.is_empty());
    let omega = cartesian_modes.modes.modes[0].omega;
    assert_close(omega, angle_modes.modes.modes[0].omega, 1e-10, "mode frequency");
    // The bob swings sideways at the bottom.
    assert_eq!(cartesian_modes.modes.modes[0].shape, vec![1.0, 0.0]);
}

#[test]
fn a_double_pendulum_in_cartesian_coordinates_has_the_frequencies_g_over_l_two_minus_and_plus_root_two() {
    let src = "param m = 1, l = 1.5, g = 9.81
coord x1, y1, x2, y2
particle bob1 mass m at (x1, y1)
particle bob2 mass m at (x2, y2)
gravity (0, -g)
constraint upper: x1^2 + y1^2 = l^2
constraint lower: (x2 - x1)^2 + (y2 - y1)^2 = l^2
init x1 = 0.1, y1 = -1.4, x2 = 0.2, y2 = -2.9";
    let (l, g) = (1.5, 9.81);
    let (equilibria, modes) = analyze(src);
    // Both bobs below, above, or one of each: four equilibria, one stable.
    assert_eq!(equilibria.points.len(), 4, "{equilibria:?}");
    let bottom = &equilibria.points[0].point;
    assert_eq!(bottom.stability, Stability::Stable);
    let expected = [0.0, -l, 0.0, -2.0 * l];
    for (x, e) in bottom.q.iter().zip(expected) {
        assert_close(*x, e, 1e-12, "the hanging configuration");
    }
    let root2 = 2f64.sqrt();
    let omegas: Vec<f64> = modes.modes.modes.iter().map(|m| m.omega).collect();
    assert_eq!(omegas.len(), 2);
    assert_close(omegas[0], (g / l * (2.0 - root2)).sqrt(), 1e-10, "slow mode");
    assert_close(omegas[1], (g / l * (2.0 + root2)).sqrt(), 1e-10, "fast mode");
    // The slow mode: angles (1, √2) as sideways displacements x1 = l δθ1, x2 = l (δθ1 + δθ2).
    let slow = &modes.modes.modes[0].shape;
    assert_close(slow[0], 1.0 / (1.0 + root2), 1e-10, "x1 of the slow mode");
    assert_close(slow[2], 1.0, 1e-12, "x2 of the slow mode");
    assert!(slow[1].abs() < 1e-12 && slow[3].abs() < 1e-12, "{slow:?}");
    assert!(equilibria.points[1..].iter().all(|p| p.point.stability == Stability::Unstable));
}

#[test]
fn a_rod_pinned_at_its_end_by_constraints_swings_with_omega_squared_three_g_over_two_l() {
    // The rod's centre (x, y) and angle phi are free coordinates; two
    // constraints pin its upper end to the origin.
    let src = "use \"stdlib/bodies\"
param M = 0.4, l = 1.2, g = 9.81
coord x, y, phi: angle
body rod mass M at (x, y) inertia rod_center(M, l) angle phi
gravity (0, -g)
constraint pin_x: x = l/2*sin(phi)
constraint pin_y: y = -l/2*cos(phi)
init x = 0.1, y = -0.55, phi = 0.2";
    let (l, g) = (1.2, 9.81);
    let (equilibria, modes) = analyze(src);
    assert_eq!(equilibria.points.len(), 2, "{equilibria:?}");
    let hanging = &equilibria.points[0].point;
    assert_eq!(hanging.stability, Stability::Stable);
    assert_close(hanging.q[1], -l / 2.0, 1e-12, "the centre hangs l/2 below the pin");
    assert_close(hanging.frequencies[0], (3.0 * g / (2.0 * l)).sqrt(), 1e-10, "physical pendulum");
    assert_close(modes.modes.modes[0].omega, (3.0 * g / (2.0 * l)).sqrt(), 1e-10, "mode");
    // The same rod as a body on its angle alone.
    let body = "use \"stdlib/bodies\"
param M = 0.4, l = 1.2, g = 9.81
coord phi: angle
body rod mass M at l/2*(sin(phi), -cos(phi)) inertia rod_center(M, l) angle phi
gravity (0, -g)";
    let (_, modes) = analyze(body);
    assert_close(modes.modes.modes[0].omega, (3.0 * g / (2.0 * l)).sqrt(), 1e-10, "physical pendulum by angle");
}

#[test]
fn a_rolling_cylinder_rests_at_the_bottom_at_any_spin_angle_and_oscillates_with_two_g_over_three_gaps() {
    // The example's model and commands (`modes` among them), then `equilibria` and `modes`.
    let src = std::fs::read_to_string("examples/rolling_cylinder.mech").expect("example exists");
    let (r, big_r, g): (f64, f64, f64) = (0.2, 1.0, 9.81);
    let (equilibria, modes) = analyze(&src);
    // A velocity constraint does not fix phi: the equilibria are families along it.
    assert!(equilibria.points.is_empty(), "{equilibria:?}");
    assert_eq!(equilibria.families.len(), 2, "{equilibria:?}");
    let bottom = &equilibria.families[0].branch;
    assert_eq!(bottom.representative.stability, Stability::Stable);
    assert_eq!(bottom.free_coords, vec![1]);
    assert!(bottom.representative.q[0].abs() < 1e-12);
    let omega = (2.0 * g / (3.0 * (big_r - r))).sqrt();
    assert_close(bottom.representative.frequencies[0], omega, 1e-10, "rolling frequency");
    assert_close(modes.modes.modes[0].omega, omega, 1e-10, "rolling mode");
    // Rolling: phi' = −(R − r)/r theta'.
    let shape = &modes.modes.modes[0].shape;
    assert_close(shape[0] / shape[1], -r / (big_r - r), 1e-12, "rolling shape");
}

#[test]
fn modes_where_euler_angles_are_singular_is_a_located_error_with_a_hint_to_change_coordinates() {
    let src = "param k = 2
coord phi: angle, theta: angle, psi: angle
body b mass 1 at (0, 0, 0) inertia (1, 2, 3) euler (phi, theta, psi)
V = k/2*(phi^2 + theta^2 + psi^2)
init phi = 0.1, theta = 0.2, psi = 0.3
modes
";
    let (diagnostics, text) = errors(src);
    assert!(diagnostics.has_errors());
    assert!(text.contains("bad.mech:6:1"), "{text}");
    assert!(text.contains("the coordinates are singular"), "{text}");
    assert!(text.contains("phi = 0, theta = 0, psi = 0"), "{text}");
    assert!(text.contains("hint: choose coordinates that are regular there"), "{text}");
}

#[test]
fn the_cartesian_pendulum_example_reports_its_equilibria() {
    let src = std::fs::read_to_string("examples/cartesian_pendulum.mech").expect("example exists");
    let reports = run(&src).unwrap_or_else(|e| panic!("examples/cartesian_pendulum.mech fails:\n{e}"));
    let Some(Report::Equilibria(e)) = reports.iter().find(|r| matches!(r, Report::Equilibria(_))) else {
        panic!("no equilibria report")
    };
    assert_eq!(e.points[0].point.q[0], 0.0);
    assert_close(e.points[0].point.q[1], -1.0, 1e-12, "hanging at y = -l");
    assert_close(e.points[0].point.frequencies[0], 9.81f64.sqrt(), 1e-10, "omega = sqrt(g/l)");
}

#[test]
fn a_constraint_that_moves_with_time_is_named_when_equilibria_are_asked_for() {
    let src = "param m = 1, w = 2
coord x, y
particle bead mass m at (x, y)
constraint wire: y*cos(w*t) = x*sin(w*t)
init x = 0.1
equilibria
";
    let (diagnostics, text) = errors(src);
    assert!(diagnostics.has_errors());
    assert!(text.contains("bad.mech:6:1"), "{text}");
    assert!(text.contains("the constraint `wire` depends on t"), "{text}");
    assert!(text.contains("4 │ constraint wire"), "the constraint is shown:\n{text}");
    assert!(text.contains("hint:"), "{text}");
}

#[test]
fn the_json_of_constrained_equilibria_carries_the_multipliers_at_rest() {
    let dir = std::env::temp_dir().join(format!("mech-constrained-json-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join("cartesian.mech");
    std::fs::write(&file, CARTESIAN).expect("writes");
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_mech"))
        .args(["equilibria", "--json"])
        .arg(&file)
        .output()
        .expect("mech runs");
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&output.stdout).expect("JSON");
    let bottom = &doc["equilibria"][0];
    let rod = bottom["multipliers"]["rod"].as_f64().expect("the rod's multiplier");
    assert_close(rod, -1.3 * 9.81 / (2.0 * 0.8), 1e-12, "tension at the bottom");
    assert_close(bottom["q"]["y"].as_f64().expect("y"), -0.8, 1e-12, "y");
}
