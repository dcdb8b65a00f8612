//! Constraints with multipliers (issue 5): holonomic and velocity
//! constraints against closed forms and against the same system in
//! unconstrained coordinates, the multipliers as constraint forces, drift
//! control over long runs, consistent initial states, and located errors for
//! badly posed constraints.

use mech::numeric::ode::{self, Method, NoMonitor, OdeSystem, Options, RhsError};
use mech::session::Report;
use mech::simulation::{CompiledSystem, ConstrainedRhs};
use mech::symbolic::identity::Rng;

use super::support::{assert_close, derive, errors, last_run, measured_period, pendulum_period, run, session_after};

/// A pendulum in Cartesian coordinates, released at theta0 with rate w0.
const CARTESIAN: &str = "param m = 1.3, l = 0.8, g = 9.81, theta0 = 0.9, w0 = 0.5
coord x, y
particle bob mass m at (x, y)
gravity (0, -g)
constraint rod: x^2 + y^2 = l^2
init x = l*sin(theta0), y = -l*cos(theta0), x' = w0*l*cos(theta0), y' = w0*l*sin(theta0)
";

/// The same pendulum in its angle.
const ANGLE: &str = "param m = 1.3, l = 0.8, g = 9.81, theta0 = 0.9, w0 = 0.5
coord theta: angle
particle bob mass m at l*(sin(theta), -cos(theta))
gravity (0, -g)
init theta = theta0, theta' = w0
";

#[test]
fn cartesian_pendulum_matches_the_angle_form_and_its_multiplier_is_the_rod_tension() {
    let run_cmd = "simulate 10 dt 0.01 rtol 1e-12 atol 1e-12\n";
    let (cart, _) = session_after(&format!("{CARTESIAN}{run_cmd}"));
    let (angle, _) = session_after(&format!("{ANGLE}{run_cmd}"));
    let (cart, angle) = (last_run(&cart), last_run(&angle));
    let (tc, ta) = (&cart.outcome.trajectory, &angle.outcome.trajectory);
    assert_eq!(tc.t, ta.t, "both runs sample the same grid");
    let track = cart.multipliers.as_ref().expect("multipliers are recorded");
    assert_eq!(track.names, ["rod"]);
    let (m, l, g) = (1.3, 0.8, 9.81);
    for i in 0..tc.len() {
        let (c, a) = (tc.state(i), ta.state(i));
        let (theta, w) = (a[0], a[1]);
        let tol = if i + 1 == tc.len() { 1e-7 } else { 1e-6 };
        assert!((c[0] - l * theta.sin()).abs() < tol, "x at t = {}: {} vs {}", tc.t[i], c[0], l * theta.sin());
        assert!((c[1] + l * theta.cos()).abs() < tol, "y at t = {}", tc.t[i]);
        assert!((c[2] - l * w * theta.cos()).abs() < 10.0 * tol, "x' at t = {}", tc.t[i]);
        assert!((c[3] - l * w * theta.sin()).abs() < 10.0 * tol, "y' at t = {}", tc.t[i]);
        // The force on the bob is rod*(2x, 2y); a rod in tension T pulls it inwards: T = -2 l rod.
        let tension = -2.0 * l * track.at(i)[0];
        let expected = m * g * theta.cos() + m * l * w * w;
        assert_close(tension, expected, 1e-6, &format!("rod tension at t = {}", tc.t[i]));
        let residual = c[0] * c[0] + c[1] * c[1] - l * l;
        assert!(residual.abs() < 1e-9, "constraint residual {residual:e} at t = {}", tc.t[i]);
    }
    let (_, last) = ta.last().expect("samples");
    let (_, last_cart) = tc.last().expect("samples");
    assert!((last_cart[0] - l * last[0].sin()).abs() < 1e-7 && (last_cart[1] + l * last[0].cos()).abs() < 1e-7);
    assert!(track.max_position_residual < 1e-9 && track.max_velocity_residual < 1e-9);
}

/// The constrained right-hand side without its projection, to show what
/// drift control prevents.
struct Unprojected<'a>(ConstrainedRhs<'a>);

impl OdeSystem for Unprojected<'_> {
    fn dim(&self) -> usize {
        self.0.dim()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        self.0.rhs(t, y, dy)
    }
}

fn compiled(src: &str) -> CompiledSystem {
    let system = derive(src);
    let params = system.model.parameter_values(&Default::default());
    CompiledSystem::compile(&system, params).expect("compiles")
}

#[test]
fn projection_keeps_the_residual_below_1e_12_over_long_runs() {
    let system = compiled(CARTESIAN);
    let mut rhs = ConstrainedRhs::new(&system).expect("constrained");
    let (theta0, w0, l) = (0.9f64, 0.5, 0.8);
    let y0 = [l * theta0.sin(), -l * theta0.cos(), w0 * l * theta0.cos(), w0 * l * theta0.sin()];
    let options = Options::new(0.0, 500.0).with_dt(0.05).with_tolerances(1e-8, 1e-8);
    let max_residual = |rhs: &mut ConstrainedRhs<'_>, traj: &ode::Trajectory| {
        traj.iter().map(|(t, y)| rhs.residuals(t, y).0).fold(0.0f64, f64::max)
    };
    for method in [Method::Dop853, Method::Dopri5] {
        let projected = ode::integrate(&mut rhs, method, &y0, &options, &mut NoMonitor).expect("runs");
        assert!(projected.stop.is_reached(), "{:?}", projected.stop);
        let kept = max_residual(&mut rhs, &projected.trajectory);
        let mut free = Unprojected(ConstrainedRhs::new(&system).expect("constrained"));
        let drifted = ode::integrate(&mut free, method, &y0, &options, &mut NoMonitor).expect("runs");
        let drift = max_residual(&mut free.0, &drifted.trajectory);
        assert!(kept < 1e-12, "{method}: residual {kept:e} with projection");
        assert!(drift > 1e3 * kept.max(1e-16), "{method}: without projection the residual only reached {drift:e}");
    }
    let fixed = Options::new(0.0, 100.0).with_dt(0.05).with_step(0.005);
    for method in [Method::Rk4, Method::Gauss4] {
        let outcome = ode::integrate(&mut rhs, method, &y0, &fixed, &mut NoMonitor).expect("runs");
        assert!(outcome.stop.is_reached(), "{method}: {:?}", outcome.stop);
        let kept = max_residual(&mut rhs, &outcome.trajectory);
        assert!(kept < 1e-9, "{method}: residual {kept:e}");
    }
}

#[test]
fn a_cylinder_rolling_inside_a_cylinder_oscillates_with_omega_squared_two_g_over_three_gaps() {
    let src = "use \"stdlib/bodies\"
param m = 2, r = 0.15, R = 0.9, g = 9.81
coord theta: angle, phi: angle
body wheel mass m at (R - r)*(sin(theta), -cos(theta)) inertia cylinder(m, r) angle phi
gravity (0, -g)
constraint roll: (R - r)*theta' = -r*phi'
init theta = 0.02
simulate 12 dt 0.001 rtol 1e-12 atol 1e-12
";
    let (session, _) = session_after(src);
    let sim = last_run(&session);
    let (r, big_r, g) = (0.15f64, 0.9f64, 9.81f64);
    let omega0 = (2.0 * g / (3.0 * (big_r - r))).sqrt();
    // The motion is exactly a pendulum with this omega0, so its period is known at any amplitude.
    let expected = pendulum_period(omega0, 0.02);
    let period = measured_period(sim, 0);
    assert_close(period, expected, 1e-7, "rolling period");
    assert_close(period, 2.0 * std::f64::consts::PI / omega0, 1e-4, "small-oscillation period");
    for (t, y) in sim.outcome.trajectory.iter() {
        let slip = (big_r - r) * y[2] + r * y[3];
        assert!(slip.abs() < 1e-12, "the contact point slips at {slip:e} at t = {t}");
    }
    // The multiplier is the friction force at the contact (its torque about the
    // centre is Q_phi = r*roll): I phi'' = r*roll with phi'' = -(R - r)*theta''/r and
    // theta'' = -omega0^2 sin(theta) give roll = m g sin(theta)/3 at any amplitude.
    let track = sim.multipliers.as_ref().expect("multipliers");
    let m = 2.0;
    for (i, (t, y)) in sim.outcome.trajectory.iter().enumerate() {
        let friction = track.at(i)[0];
        assert!((friction - m * g * y[0].sin() / 3.0).abs() < 1e-9, "friction {friction} at t = {t}");
    }
}

#[test]
fn a_bead_on_a_rotating_wire_slides_out_like_cosh_and_is_pushed_by_the_coriolis_force() {
    // The wire turns at rate w through the origin; the bead starts at rest on
    // it, at distance r0, so its velocity must be moved onto the wire's motion.
    let src = "param m = 0.7, w = 1.2, r0 = 0.3
coord x, y
particle bead mass m at (x, y)
constraint wire: y*cos(w*t) = x*sin(w*t)
init x = r0
conserved
simulate 1.5 dt 0.01 rtol 1e-12 atol 1e-12
";
    let (session, reports) = session_after(src);
    let warnings = reports
        .iter()
        .find_map(|r| match r {
            Report::Simulation(s) => Some(s.warnings.clone()),
            _ => None,
        })
        .expect("a simulation report");
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(mech::session::output::text::warning(&warnings[0]).contains("y' 0 → 0.36"), "{warnings:?}");
    let Some(Report::Conserved(c)) = reports.first() else { panic!("conserved first") };
    assert!(!c.energy_conserved, "a moving constraint does work");
    let sim = last_run(&session);
    let track = sim.multipliers.as_ref().expect("multipliers");
    let (m, w, r0) = (0.7, 1.2, 0.3);
    for (i, (t, y)) in sim.outcome.trajectory.iter().enumerate() {
        let r = (y[0] * y[0] + y[1] * y[1]).sqrt();
        assert_close(r, r0 * (w * t).cosh(), 1e-9, &format!("distance at t = {t}"));
        assert_close(y[1].atan2(y[0]), w * t, 1e-9, &format!("angle at t = {t}"));
        // G = (-sin wt, cos wt) is the unit normal, so the multiplier is the
        // normal force 2 m w r' (the Coriolis force the wire must supply).
        let normal = 2.0 * m * w * (r0 * w * (w * t).sinh());
        assert_close(track.at(i)[0], normal, 1e-8, &format!("normal force at t = {t}"));
    }
}

#[test]
fn an_inconsistent_initial_state_is_moved_onto_the_constraint_with_a_warning() {
    let src = "param l = 2
coord x, y
particle bob mass 1 at (x, y)
gravity (0, -9.81)
constraint rod: x^2 + y^2 = l^2
init x = 1, y = -1.5, x' = 1, y' = 1
simulate 1
";
    let (session, reports) = session_after(src);
    let Some(Report::Simulation(s)) = reports.last() else { panic!("a simulation report") };
    assert_eq!(s.warnings.len(), 1);
    for moved in ["x 1 →", "y -1.5 →", "x' 1 →", "y' 1 →"] {
        assert!(
            mech::session::output::text::warning(&s.warnings[0]).contains(moved),
            "`{moved}` missing from {:?}",
            s.warnings
        );
    }
    let traj = &last_run(&session).outcome.trajectory;
    let y0 = traj.state(0);
    assert!((y0[0] * y0[0] + y0[1] * y0[1] - 4.0).abs() < 1e-12, "on the circle: {y0:?}");
    assert!((y0[0] * y0[2] + y0[1] * y0[3]).abs() < 1e-12, "tangent velocity: {y0:?}");
    // Equal masses: the nearest point is radial, and the normal velocity is removed.
    assert_close(y0[1] / y0[0], -1.5, 1e-12, "radial projection");
}

#[test]
fn badly_posed_constraints_are_located_errors() {
    let head = "param l = 1\ncoord x, y\nparticle p mass 1 at (x, y)\ngravity (0, -9.81)\n";
    let cases: &[(&str, &str, &str)] = &[
        ("constraint a: x = y\nconstraint b: 2*x = 2*y\n", "6:1", "redundant"),
        ("constraint a: x = y\nconstraint b: x = y + 1\n", "6:1", "contradict each other"),
        ("constraint a: x^2 + y^2 = l^2\nconstraint b: x' = 2\nconstraint c: x'*y = 3*y\n", "7:1", "contradict"),
        ("constraint c: x'^2 = y'\n", "5:1", "not linear in the velocities"),
        ("constraint c: l = 2\n", "5:1", "does not involve the coordinates"),
        ("constraint c: x'' = 0\n", "5:15", "accelerations cannot appear in a constraint"),
        ("constraint c: (x, y) = (1, 2)\n", "5:15", "scalar"),
        ("constraint c: x = y\nV = c*x\n", "6:5", "multiplier `c` cannot appear in the model"),
        ("param c = 2\nconstraint c: x = y\n", "6:12", "defined twice"),
        ("constraint x = y\nconstraint lambda1: x = 2*y\n", "6:12", "defined twice"),
        ("constraint rod: x^2 + y^2 = -l^2\ninit x = 0.5, y = -0.5\nsimulate 1\n", "5:1", "constraint `rod`"),
        ("constraint rod: x^2 + y^2 = l^2\nsimulate 1\n", "5:1", "singular at the initial state"),
        ("constraint a: x^2 + y^2 = l^2\nconstraint b: y = -l\ninit y = -1\nsimulate 1\n", "6:1", "singular"),
        (
            "constraint rod: x^2 + y^2 = l^2\ninit y = -1\nsimulate 1 method verlet\n",
            "7:",
            "cannot integrate constraints",
        ),
    ];
    for &(tail, at, words) in cases {
        let src = format!("{head}{tail}");
        let (diagnostics, text) = errors(&src);
        assert!(diagnostics.has_errors(), "no error for {src:?}");
        assert!(text.contains(&format!("bad.mech:{at}")), "for {tail:?} expected bad.mech:{at} in:\n{text}");
        assert!(text.contains(words), "for {tail:?} expected `{words}` in:\n{text}");
        if words != "defined twice" {
            assert!(text.contains("hint:"), "for {tail:?} expected a hint in:\n{text}");
        }
    }
}

#[test]
fn eom_lists_the_constraint_rows_and_adds_the_constraint_forces() {
    let reports = run(&format!("{CARTESIAN}eom\nconserved\nprint -2*l*rod\n")).expect("runs");
    let Report::Eom(e) = &reports[0] else { panic!("eom first") };
    assert_eq!(e.rows[0].rhs, "2*rod*x");
    assert_eq!(e.rows[1].rhs, "-g*m + 2*rod*y");
    assert!(e.rows.iter().all(|r| r.solved.is_none()), "no unconstrained solution is shown");
    let c = &e.constraints[0];
    assert_eq!((c.name.as_str(), c.kind), ("rod", mech::derive::ConstraintKind::Holonomic));
    assert_eq!(c.function, "x^2 + y^2 - l^2");
    assert_eq!(c.row, ["2*x", "2*y"]);
    assert_eq!(c.gamma, "-2*x'^2 - 2*y'^2");
    let json = mech::session::output::json::render(&reports[0]).expect("finite");
    assert_eq!(json["constraints"][0]["name"], "rod");
    assert_eq!(json["constraints"][0]["row"][1], "2*y");
    let Report::Conserved(conserved) = &reports[1] else { panic!("conserved second") };
    assert!(conserved.energy_conserved, "a fixed rod does no work");
    let Report::Print(mech::session::report::PrintReport { value: Some(v), .. }) = &reports[2] else {
        panic!("a printed value")
    };
    let (m, l, g, theta0, w0) = (1.3f64, 0.8, 9.81, 0.9f64, 0.5);
    assert_close(v[0], m * g * theta0.cos() + m * l * w0 * w0, 1e-12, "tension at the start");
    let text = mech::session::output::text::render(&reports[0]);
    assert!(text.contains("rod (holonomic): x^2 + y^2 - l^2 = 0"), "{text}");
}

#[test]
fn export_writes_the_multipliers_and_expressions_of_them() {
    let dir = std::env::temp_dir().join(format!("mech-constraints-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("cartesian.csv");
    let src = format!(
        "{CARTESIAN}simulate 3 dt 0.1\nexport \"{}\" -2*l*rod, m*g*(-y/l) + m*(x'^2 + y'^2)/l\n",
        path.display()
    );
    run(&src).expect("runs");
    let csv = std::fs::read_to_string(&path).expect("written");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(header[..6], ["t", "x", "y", "x'", "y'", "rod"]);
    let mut rows = 0;
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().expect("number")).collect();
        assert_close(v[6], -2.0 * 0.8 * v[5], 1e-12, "tension column from the multiplier column");
        assert_close(v[6], v[7], 1e-8, "tension from the multiplier vs from the motion");
        rows += 1;
    }
    assert_eq!(rows, 31);
}

#[test]
fn constraint_kernels_agree_with_the_evaluator() {
    let mut system = derive(CARTESIAN);
    let params = system.model.parameter_values(&Default::default());
    let compiled = CompiledSystem::compile(&system, params.clone()).expect("compiles");
    let kernels = compiled.constraints.as_ref().expect("constraint kernels");
    let mut rows: Vec<_> = Vec::new();
    for c in system.constraints.clone() {
        rows.extend(c.row.iter().map(|&g| system.model.arena.simplify(g)));
    }
    rows.extend(system.constraints.iter().map(|c| c.gamma));
    let positions: Vec<_> = system.constraints.iter().map(|c| c.function).collect();
    let velocities: Vec<_> = system.constraints.iter().map(|c| c.velocity_form).collect();
    let model = &system.model;
    let mut vars_symbols = vec![model.time];
    vars_symbols.extend(model.coords.iter().map(|c| c.q));
    vars_symbols.extend(model.coords.iter().map(|c| c.velocity));
    let mut rng = Rng::new(5);
    for _ in 0..20 {
        let vars: Vec<f64> = vars_symbols.iter().map(|_| rng.uniform(-2.0, 2.0)).collect();
        let mut value_of = |s| {
            if let Some(i) = vars_symbols.iter().position(|&v| v == s) {
                return vars[i];
            }
            params[model.params.iter().position(|p| p.symbol == s).expect("a parameter")]
        };
        for (kernel, exprs) in
            [(&kernels.rows, &rows), (&kernels.positions, &positions), (&kernels.velocities, &velocities)]
        {
            let mut out = vec![0.0; exprs.len()];
            kernel.call(&vars, &params, &mut out);
            let expected = mech::symbolic::eval::eval_many(&model.arena, exprs, &mut value_of);
            assert_eq!(out, expected, "kernel `{}`", kernel.name());
        }
    }
}

#[test]
fn the_constraint_examples_run_as_written() {
    for file in ["examples/cartesian_pendulum.mech", "examples/rolling_cylinder.mech", "examples/tennis_racket.mech"] {
        let src = std::fs::read_to_string(file).expect("example exists");
        let reports = run(&src).unwrap_or_else(|e| panic!("{file}:\n{e}"));
        assert!(reports.iter().any(|r| matches!(r, Report::Simulation(s) if s.stop.is_reached())), "{file}");
    }
}

#[test]
fn the_repl_replaces_a_constraint_given_again_under_its_name() {
    use mech::session::{Mode, Session};
    let mut session = Session::new(Mode::Interactive);
    let lines = [CARTESIAN, "constraint rod: x^2 + y^2 = 4*l^2\n", "eom\n"];
    let mut reports = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let id = session.add_source(format!("<repl:{i}>"), *line);
        session.run_source(id, &mut |_, r| reports.push(r)).expect("accepted");
    }
    let Some(Report::Eom(e)) = reports.last() else { panic!("eom last") };
    assert_eq!(e.constraints.len(), 1);
    assert_eq!(e.constraints[0].function, "x^2 + y^2 - 4*l^2");
}

mod fuzz {
    //! Mutated constrained models and bodies never panic.

    use proptest::prelude::*;

    use crate::support::{mutate, run_quietly};

    const SEEDS: &[&str] = &[
        "param m = 1, l = 1, g = 9.81\ncoord x, y\nparticle bob mass m at (x, y)\ngravity (0, -g)\nconstraint rod: x^2 + y^2 = l^2\ninit x = 0.3, y = -0.9\neom\nprint rod\nsimulate 0.5\n",
        "use \"stdlib/bodies\"\nparam m = 1, r = 0.2, R = 1, g = 9.81\ncoord theta: angle, phi: angle\nbody w mass m at (R - r)*(sin(theta), -cos(theta)) inertia disk(m, r) angle phi\ngravity (0, -g)\nconstraint roll: (R - r)*theta' = -r*phi'\ninit theta = 0.1\nsimulate 0.5\n",
        "use \"stdlib/bodies\"\ncoord a: angle, b: angle, c: angle\nbody top mass 1 at (0, 0, cos(b)) inertia box_axes(1, 3, 2, 1) euler (a, b, c)\ngravity (0, 0, -9.81)\ninit b = 1, a' = 2, c' = 1\nsimulate 0.2\n",
    ];

    proptest! {
        #![proptest_config(ProptestConfig { cases: 150, ..ProptestConfig::default() })]

        #[test]
        fn mutated_constrained_models_never_panic(
            seed in 0..SEEDS.len(),
            edits in prop::collection::vec((any::<usize>(), any::<u8>(), 0u8..3), 1..5),
        ) {
            if let Some(src) = mutate(SEEDS[seed], &edits) {
                run_quietly(&src);
            }
        }
    }
}

#[test]
fn commands_that_cannot_honour_constraints_yet_refuse_them_with_located_errors() {
    let cases: &[(&str, &str)] =
        &[("simulate 1 dt 0.1 canonical\n", "`canonical`"), ("hamiltonian\n", "the Hamiltonian")];
    for &(command, words) in cases {
        let src = format!("{CARTESIAN}{command}");
        let (diagnostics, text) = errors(&src);
        assert!(diagnostics.has_errors(), "no error for {command:?}");
        assert!(text.contains("bad.mech:7:1"), "for {command:?} expected the command's location in:\n{text}");
        assert!(
            text.contains(&format!("constraints are not supported with {words}")),
            "for {command:?} expected `{words}` in:\n{text}"
        );
        assert!(text.contains("the constraint `rod`"), "for {command:?} expected the constraint labelled in:\n{text}");
        assert!(text.contains("hint:"), "for {command:?} expected a hint in:\n{text}");
    }
}

/// A disk held upright, rolling without slipping on a plane: the velocity
/// constraints x' = R psi' cos(phi), y' = R psi' sin(phi) (not integrable)
/// keep the spin and the heading rate constant, so the centre runs round a
/// circle of radius R psi'/phi', pushed by a friction force M (R psi') phi'
/// towards its centre.
#[test]
fn an_upright_rolling_disk_runs_round_a_circle_of_radius_r_psi_dot_over_phi_dot() {
    let (r, spin, turn) = (0.1f64, 10.0, 2.0);
    let src = format!(
        "use \"stdlib/bodies\"
param M = 1, R = {r}
coord x, y, phi: angle, psi: angle
body disk mass M at (x, y, R) inertia disk_axes(M, R) euler (phi, -pi/2, psi)
constraint ax: x' = R*psi'*cos(phi)
constraint ay: y' = R*psi'*sin(phi)
init psi' = {spin}, phi' = {turn}, x' = {}
simulate 5 dt 0.01
",
        r * spin
    );
    let (session, reports) = session_after(&src);
    let sim = last_run(&session);
    let radius = r * spin / turn;
    let traj = &sim.outcome.trajectory;
    for i in 0..traj.len() {
        let s = traj.state(i);
        // Started at the origin heading along x and turning left: the circle's centre is (0, radius).
        let distance = (s[0] * s[0] + (s[1] - radius).powi(2)).sqrt();
        assert!((distance - radius).abs() < 1e-7, "t = {}: {distance} from the centre", traj.t[i]);
        assert!((s[6] - turn).abs() < 1e-7 * turn && (s[7] - spin).abs() < 1e-7 * spin, "t = {}: {s:?}", traj.t[i]);
    }
    let Some(Report::Simulation(report)) = reports.last() else { panic!("the run reports") };
    let force = report.multipliers.iter().map(|(_, v)| v * v).sum::<f64>().sqrt();
    assert_close(force, r * spin * turn, 1e-7, "centripetal friction M v phi'");
    assert!(sim.energy.as_ref().is_some_and(|e| e.max_rel_drift < 1e-8), "{:?}", sim.energy);
}
