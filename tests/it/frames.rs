//! Moving frames (SPEC §10): particles placed `in` rotating and
//! accelerating frames, checked against the closed forms of the course —
//! the bead on a spinning hoop and on a spinning parabola, the Lagrange
//! points of the restricted three-body problem with Routh's stability
//! bound, Foucault's precession, the pendulum in an accelerating cab — and
//! the generalized fictitious forces `fictitious` names.

use mech::Report;
use mech::analysis::Stability;

use super::support::{assert_close, equilibria_report, errors, run, session_after};

/// The text of a script's reports.
fn text(src: &str) -> String {
    let reports = run(src).unwrap_or_else(|e| panic!("the script fails:\n{e}"));
    reports.iter().map(mech::session::output::text::render).collect()
}

const HOOP: &str = "param m = 1, a = 0.5, g = 9.81, w = 6
coord theta: angle
frame spin rotating w about (0, 0, 1)
particle bead mass m at (a*sin(theta), 0, -a*cos(theta)) in spin
gravity (0, 0, -g)
";

#[test]
fn the_bead_on_a_spinning_hoop_leaves_the_bottom_at_cos_theta_g_over_a_w2() {
    let (a, g, w) = (0.5f64, 9.81f64, 6.0f64);
    let e = equilibria_report(&format!("{HOOP}equilibria\n"));
    let stable: Vec<_> = e.points.iter().filter(|p| p.point.stability == Stability::Stable).collect();
    assert_eq!(stable.len(), 2, "the two off-axis points are the stable ones above the critical rate");
    let theta0 = (g / (a * w * w)).acos();
    for p in &stable {
        assert_close(p.point.q[0].abs(), theta0, 1e-10, "θ0 = acos(g/(a w²))");
        // Small oscillations about θ0: ω² = w² sin²θ0.
        assert_close(p.point.frequencies[0], w * theta0.sin(), 1e-9, "ω = w sin θ0");
    }
    // Below the critical rate w² = g/a the bottom is stable again and alone.
    let slow = equilibria_report(&format!("{}equilibria\n", HOOP.replace("w = 6", "w = 4")));
    let bottom = slow.points.iter().find(|p| p.point.stability == Stability::Stable).expect("a stable point");
    assert_close(bottom.point.q[0], 0.0, 1e-12, "the bottom");
    assert_close(bottom.point.frequencies[0], (g / a - 16.0).sqrt(), 1e-9, "ω² = g/a − w²");
    // The centrifugal force is named, and h is the Jacobi integral, conserved.
    let out = text(&format!("{HOOP}fictitious\nconserved\n"));
    assert!(out.contains("theta:  centrifugal    a^2*m*w^2*cos(theta)*sin(theta)"), "{out}");
    assert!(!out.contains("Coriolis"), "a one-coordinate bead feels no generalized Coriolis force:\n{out}");
    assert!(out.contains("Jacobi integral h = ") && out.contains("(conserved)"), "{out}");
    // A run says so too, and keeps it to the tolerance.
    let reports = run(&format!("{HOOP}init theta = 0.3\nsimulate 5 rtol 1e-12 atol 1e-12\n")).expect("runs");
    let Some(Report::Simulation(s)) = reports.last() else { panic!("a run") };
    let energy = s.energy.as_ref().expect("h is conserved");
    assert!(energy.jacobi && energy.max_rel_drift < 1e-10, "{energy:?}");
    assert!(mech::session::output::text::render(&reports[0]).contains("Jacobi integral: "));
    let plain = run("coord x\nT = x'^2/2\nV = x^2/2\ninit x = 1\nsimulate 1\n").expect("runs");
    let Some(Report::Simulation(s)) = plain.last() else { panic!("a run") };
    assert!(s.energy.as_ref().is_some_and(|e| !e.jacobi), "T + V is the energy");
}

#[test]
fn the_bead_on_a_spinning_parabola_is_held_at_the_bottom_below_w2_equal_g_k() {
    let model = |w: f64| {
        format!(
            "param m = 1, k = 2, g = 9.81, w = {w}\ncoord r\nframe spin rotating w about (0, 0, 1)
particle bead mass m at (r, 0, k*r^2/2) in spin\ngravity (0, 0, -g)\nequilibria r in -1..1\n"
        )
    };
    let critical = (9.81f64 * 2.0).sqrt();
    let below = equilibria_report(&model(critical * 0.9));
    let bottom = &below.points[0].point;
    assert_eq!(bottom.stability, Stability::Stable);
    // ω² = g k − w² at the bottom.
    assert_close(bottom.frequencies[0], (9.81f64 * 2.0 * (1.0 - 0.81)).sqrt(), 1e-9, "ω at the bottom");
    let above = equilibria_report(&model(critical * 1.1));
    assert_eq!(above.points.len(), 1);
    assert_eq!(above.points[0].point.stability, Stability::Unstable, "spun past √(g k)");
}

/// The restricted three-body problem in the frame turning with the primaries (G = 1, unit distance).
fn three_body(mu: f64) -> String {
    format!(
        "param mu = {mu}\ncoord x, y\nframe rot rotating 1 about (0, 0, 1)\nparticle s mass 1 at (x, y) in rot
V = -(1 - mu)/sqrt((x + mu)^2 + y^2) - mu/sqrt((x - 1 + mu)^2 + y^2)\nequilibria x in -2..2, y in -2..2\n"
    )
}

#[test]
fn the_lagrange_points_and_routh_s_bound() {
    let mu = 0.01;
    let e = equilibria_report(&three_body(mu));
    assert_eq!(e.points.len(), 5, "L1 to L5");
    let on_axis: Vec<f64> = e.points.iter().filter(|p| p.point.q[1].abs() < 1e-9).map(|p| p.point.q[0]).collect();
    assert_eq!(on_axis.len(), 3, "L1, L2, L3 on the line of the primaries");
    // Each collinear point solves x − (1−μ)(x+μ)/|x+μ|³ − μ(x−1+μ)/|x−1+μ|³ = 0.
    for x in on_axis {
        let (d1, d2) = (x + mu, x - 1.0 + mu);
        let residual = x - (1.0 - mu) * d1 / d1.abs().powi(3) - mu * d2 / d2.abs().powi(3);
        assert!(residual.abs() < 1e-10, "x = {x}: residual {residual}");
    }
    // L4 and L5: equilateral with the primaries, stable for μ = 0.01, with
    // ω² = (1 ± √(1 − 27 μ(1 − μ)))/2 (gyroscopic: the Coriolis force holds them).
    let triangle: Vec<_> = e.points.iter().filter(|p| p.point.q[1].abs() > 0.1).collect();
    assert_eq!(triangle.len(), 2);
    let root = (1.0 - 27.0 * mu * (1.0 - mu)).sqrt();
    for p in triangle {
        assert_close(p.point.q[0], 0.5 - mu, 1e-10, "x of L4/L5");
        assert_close(p.point.q[1].abs(), 3f64.sqrt() / 2.0, 1e-10, "|y| of L4/L5");
        assert_eq!(p.point.stability, Stability::Stable, "L4/L5 below Routh's ratio");
        assert_close(p.point.frequencies[0], ((1.0 - root) / 2.0).sqrt(), 1e-8, "slow L4 frequency");
        assert_close(p.point.frequencies[1], ((1.0 + root) / 2.0).sqrt(), 1e-8, "fast L4 frequency");
    }
    // Routh: stable exactly while 27 μ(1 − μ) < 1, μ < (1 − √(23/27))/2 ≈ 0.0385209.
    let routh = (1.0 - (23.0f64 / 27.0).sqrt()) / 2.0;
    for (mu, stable) in [(routh * 0.99, true), (routh * 1.01, false)] {
        let e = equilibria_report(&three_body(mu));
        let l4 = e.points.iter().find(|p| p.point.q[1] > 0.1).expect("L4");
        assert_eq!(l4.point.stability == Stability::Stable, stable, "L4 at μ = {mu}");
    }
    let out = text(&three_body(0.01).replace("equilibria x in -2..2, y in -2..2", "fictitious\nconserved"));
    for row in ["x:  centrifugal    x", "Coriolis       2*y'", "y:  centrifugal    y", "Coriolis       -2*x'"] {
        assert!(out.contains(row), "`{row}` in\n{out}");
    }
    assert!(out.contains("Jacobi integral h"), "{out}");
}

#[test]
fn foucault_s_pendulum_turns_at_omega_sin_latitude() {
    // The laboratory's axes: x east, y north, z up, turning with the Earth
    // at Ω about its axis (0, cos λ, sin λ); gravity is fixed in it. Ω is
    // exaggerated so that a few swings show the turn.
    let (omega, latitude, l, g) = (0.02f64, 0.8f64, 1.0f64, 9.81f64);
    let src = format!(
        "param l = {l}, g = {g}, W = {omega}, lat = {latitude}\ncoord x, y
frame earth rotating W about (0, cos(lat), sin(lat))
particle bob mass 1 at (x, y, -sqrt(l^2 - x^2 - y^2)) in earth
gravity (0, 0, -g) in earth\ninit x = 0.01\nsimulate 60 dt 0.001 rtol 1e-12 atol 1e-12\n"
    );
    let (session, _) = session_after(&src);
    let traj = &super::support::last_run(&session).outcome.trajectory;
    // The swing's direction at the turning point nearest to each time: its angle from east.
    let direction_near = |t: f64| {
        let window = traj.iter().filter(|(s, _)| (s - t).abs() < 0.6);
        let (_, y) = window
            .max_by(|(_, a), (_, b)| (a[0] * a[0] + a[1] * a[1]).total_cmp(&(b[0] * b[0] + b[1] * b[1])))
            .expect("samples");
        (y[1] / y[0]).atan()
    };
    let (t1, t2) = (10.0, 59.0);
    let rate = (direction_near(t2) - direction_near(t1)) / (t2 - t1);
    // Clockwise seen from above in the northern hemisphere: −Ω sin λ, to O(Ω/ω0).
    let expected = -omega * latitude.sin();
    assert!((rate - expected).abs() < 0.02 * expected.abs(), "precession {rate}, expected {expected}");
}

#[test]
fn a_pendulum_in_an_accelerating_cab_hangs_back_at_tan_theta_a_over_g() {
    let (a, g) = (3.0f64, 9.81f64);
    let tilt = -(a / g).atan();
    let src = format!(
        "param l = 1, g = {g}, a = {a}\ncoord theta: angle\nframe cab accelerating (a*t^2/2, 0)
particle bob mass 1 at l*(sin(theta), -cos(theta)) in cab\ngravity (0, -g)\ninit theta = {tilt}
fictitious\nsimulate 5 rtol 1e-12 atol 1e-12\n"
    );
    let reports = run(&src).unwrap_or_else(|e| panic!("{e}"));
    let out: String = reports.iter().map(mech::session::output::text::render).collect();
    assert!(out.contains("theta:  translational  -a*l*cos(theta)"), "{out}");
    let Some(Report::Simulation(s)) = reports.last() else { panic!("a simulation last") };
    let theta = s.state[0].1;
    assert!((theta - tilt).abs() < 1e-9, "at rest in the cab at tan θ = −a/g: θ = {theta}, expected {tilt}");
}

#[test]
fn a_frame_spun_up_names_the_euler_force() {
    let src = "param c = 0.5\ncoord x, y\nframe spin rotating c*t about (0, 0, 1)\nparticle p mass 1 at (x, y) in spin
fictitious\n";
    let out = text(src);
    for row in ["centrifugal    c^2*t^2*x", "Euler          c*y", "Euler          -c*x"] {
        assert!(out.contains(row), "`{row}` in\n{out}");
    }
    assert!(text("coord x\nT = x'^2/2\nfictitious\n").contains("no moving frame"));
}

#[test]
fn bad_frames_are_located() {
    let base = "param w = 2, g = 9.81\ncoord x, y\n";
    let cases = [
        ("frame spin rotating w about (0, 0, 0)\nparticle p mass 1 at (x, y) in spin\n", "zero length", "(0, 0, 0)"),
        ("frame spin rotating w about (0, 1)\nparticle p mass 1 at (x, y) in spin\n", "3-vector", "(0, 1)"),
        (
            "frame spin rotating w about (0, 0, 1)\nparticle p mass 1 at (x, y) in spun\n",
            "unknown frame `spun`",
            "spun",
        ),
        ("frame spin rotating x about (0, 0, 1)\nparticle p mass 1 at (x, y) in spin\n", "rate of frame `spin`", "x"),
        (
            "frame spin rotating w about (0, 0, 1)\nparticle p mass 1 at (x, y)\ngravity (0, -g) in spin\n",
            "`p` is not in it",
            "gravity (0, -g) in spin",
        ),
        (
            "frame spin rotating w*t about (0, 0, 1)\nparticle p mass 1 at (x, y) in spin\ngravity (0, -g)\n",
            "rate changes in time",
            "gravity (0, -g)",
        ),
    ];
    for (model, message, underlined) in cases {
        let src = format!("{base}{model}");
        let (d, rendered) = errors(&src);
        assert!(d.0[0].message.contains(message), "`{message}` for\n{model}\n{rendered}");
        let span = d.0[0].span.expect("located");
        assert_eq!(&src[span.start as usize..span.end as usize], underlined, "{rendered}");
    }
    let (_, rendered) =
        errors(&format!("{base}frame spin rotating w about (0, 0, 1)\nparticle p mass 1 at (x, y) in spun\n"));
    assert!(rendered.contains("the frames are `spin`"), "{rendered}");
}

#[test]
fn a_body_at_rest_in_space_turns_back_in_a_turning_frame() {
    // An asymmetric body whose precession φ' = −W cancels the frame's spin
    // is at rest in inertial space: φ = φ0 − W t while θ and ψ stay, which
    // holds only if the frame's ω enters in body axes (Rᵀ Ω).
    let src = "param W = 0.7\ncoord phi: angle, theta: angle, psi: angle\nframe spin rotating W about (0, 0, 1)
body b mass 1 at (0.3, 0.1, 0) inertia (1, 2, 3) euler (phi, theta, psi) in spin
init theta = 0.5, phi = 0.2, psi = 0.4, phi' = -W\nsimulate 10 rtol 1e-12 atol 1e-12\n";
    let reports = run(src).unwrap_or_else(|e| panic!("{e}"));
    let Some(Report::Simulation(s)) = reports.last() else { panic!("a run") };
    let value = |name: &str| s.state.iter().find(|(n, _)| n == name).map(|(_, v)| *v).expect("a state");
    assert_close(value("phi"), 0.2 - 7.0, 1e-9, "φ0 − W t");
    assert_close(value("theta"), 0.5, 1e-10, "θ");
    assert_close(value("psi"), 0.4, 1e-10, "ψ");
    // A planar disc turning at −W in the frame stands still in space, and one at rest in the frame
    // is spun at W by it: its Jacobi integral is −½ I W².
    let planar = "param W = 0.7\ncoord a: angle\nframe spin rotating W about (0, 0, 1)
body d mass 1 at (0, 0) inertia 0.5 angle a in spin\ninit a' = -W\nsimulate 3\n";
    let reports = run(planar).unwrap_or_else(|e| panic!("{e}"));
    let Some(Report::Simulation(s)) = reports.last() else { panic!("a run") };
    assert_close(s.state[1].1, -0.7, 1e-12, "a' stays −W");
    let energy = s.energy.as_ref().expect("conserved");
    assert_close(energy.initial, 0.0, 1e-15, "at rest in space: T = 0");
    let tilted =
        "coord a: angle\nframe spin rotating 1 about (1, 0, 0)\nbody d mass 1 at (0, 0) inertia 0.5 angle a in spin\n";
    let (d, rendered) = errors(tilted);
    assert!(d.0[0].message.contains("planar body in a frame turning about another axis"), "{rendered}");
}

/// The generalized fictitious forces `fictitious` lists for a model, summed
/// per coordinate, at a state.
fn fictitious_sums(system: &mech::derive::System, state: &super::support::State) -> Vec<f64> {
    let mut arena = system.model.arena.scratch();
    let forces = mech::model::frames::generalized_fictitious_forces(&system.model, &mut arena);
    let mut sums = vec![0.0; system.n_coords()];
    for (a, _, q) in forces {
        sums[a] += state.eval_in(&arena, q);
    }
    sums
}

/// Checks, at random states with random accelerations, that the forces
/// `fictitious` lists are what the frame's motion adds to the equations:
/// their sum is (M q'' − F) with the frame held still minus the same in the
/// moving frame, with the keys in braces in `template` (`{rate}`,
/// `{origin}`) put to `moving` and to `still`.
fn check_fictitious_closes_the_equations(template: &str, moving: &[(&str, &str)], still: &[(&str, &str)]) {
    let fill = |values: &[(&str, &str)]| {
        values.iter().fold(template.to_string(), |src, (key, value)| src.replace(&format!("{{{key}}}"), value))
    };
    let (framed, inertial) = (super::support::derive(&fill(moving)), super::support::derive(&fill(still)));
    assert_eq!(framed.n_coords(), inertial.n_coords());
    let n = framed.n_coords();
    let residual = |system: &mech::derive::System, s: &super::support::State| -> Vec<f64> {
        (0..n)
            .map(|a| {
                let inertia: f64 = (0..n)
                    .map(|b| {
                        let accel = s.get(&format!("{}''", system.model.coords[b].name));
                        s.eval(system, system.mass(a, b)) * accel
                    })
                    .sum();
                inertia - s.eval(system, system.forcing[a])
            })
            .collect()
    };
    let mut rng = mech::symbolic::identity::Rng::new(16);
    for _ in 0..5 {
        let mut s = super::support::State::random(&framed, &mut rng);
        for c in &framed.model.coords {
            s.values.insert(format!("{}''", c.name), rng.uniform(-2.0, 2.0));
        }
        let listed = fictitious_sums(&framed, &s);
        let (moving, held) = (residual(&framed, &s), residual(&inertial, &s));
        for a in 0..n {
            let name = &framed.model.coords[a].name;
            assert_close(listed[a], held[a] - moving[a], 1e-12, &format!("Σ fictitious on {name}"));
        }
    }
}

#[test]
fn a_body_s_fictitious_forces_are_what_its_frame_adds_to_the_equations() {
    // An asymmetric quaternion body with products of inertia, off the
    // frame's point and axis, in a frame being spun up about a tilted axis.
    let quaternion = "param M = 0.7, l = 0.4
frame spin rotating {rate} about (1, 2, 3) at (0.1, 0, 0.2)
body b mass M at l*b.axis(3) + (0.2, -0.1, 0.3) inertia [[1, 0.1, 0], [0.1, 1.5, -0.2], [0, -0.2, 2]] rotation q in spin
";
    check_fictitious_closes_the_equations(quaternion, &[("rate", "0.8 + 0.3*t")], &[("rate", "0")]);
    // Euler angles in another order, a centre that moves on its own, and a particle beside it.
    let euler = "coord a: angle, b: angle, e: angle, x, y
frame spin rotating {rate} about (0, 1, 1)
body box mass 1.3 at (x, y, 0.5*sin(a)) inertia (1, 2, 2.5) euler (a, b, e) order xyz in spin
particle p mass 0.4 at (y, x*y, 1) in spin
";
    check_fictitious_closes_the_equations(euler, &[("rate", "0.9 - 0.2*t")], &[("rate", "0")]);
    let planar = "coord a: angle, x
frame spin rotating {rate} about (0, 0, -2)
body rod mass 2 at (x + 0.4*cos(a), 0.4*sin(a)) inertia 0.3 angle a in spin
";
    check_fictitious_closes_the_equations(planar, &[("rate", "1.1 + 0.5*t")], &[("rate", "0")]);
    // An accelerating frame moves the centre only.
    let cab = "coord a: angle, b: angle, e: angle, x
frame cab accelerating {origin}
body box mass 1.3 at (x, 0.2*cos(a), 0) inertia (1, 2, 2.5) euler (a, b, e) in cab
";
    check_fictitious_closes_the_equations(cab, &[("origin", "(0.3*t^2, sin(t), t^3)")], &[("origin", "(0, 0, 0)")]);
}

#[test]
fn a_turning_body_feels_the_euler_and_centrifugal_forces_of_its_frame_in_closed_form() {
    // A rod pivoted on the axis of a frame spun up at W = c t: the Euler
    // force on its angle is −(I + M d²) c, its centre's and its turning's
    // together; its centre feels no Coriolis force on that angle.
    let src = "param M = 2, I = 0.3, d = 0.4, c = 0.5\ncoord a: angle
frame spin rotating c*t about (0, 0, 1)
body rod mass M at d*(cos(a), sin(a)) inertia I angle a in spin
";
    let system = super::support::derive(src);
    let mut arena = system.model.arena.scratch();
    let forces = mech::model::frames::generalized_fictitious_forces(&system.model, &mut arena);
    let mut rng = mech::symbolic::identity::Rng::new(7);
    let s = super::support::State::random(&system, &mut rng);
    let kinds: Vec<_> = forces.iter().map(|(_, k, _)| *k).collect();
    assert_eq!(
        kinds,
        [mech::model::frames::Fictitious::Euler],
        "only the Euler force: {}",
        text(&format!("{src}fictitious\n"))
    );
    assert_close(s.eval_in(&arena, forces[0].2), -(0.3 + 2.0 * 0.16) * 0.5, 1e-14, "−(I + M d²) c");
    // A body tilted by θ about x in a frame turning at W about z: its
    // turning's centrifugal force is W² (B − C) sin θ cos θ, and nothing
    // else acts on θ (Ω stays in the plane normal to the tilt axis).
    let tilted = "param A = 1, B = 2, C = 3, W = 0.7\ncoord theta: angle
frame spin rotating W about (0, 0, 1)
body b mass 1 at (0, 0, 0) inertia (A, B, C) euler (0, theta, 0) in spin
";
    let system = super::support::derive(tilted);
    let mut arena = system.model.arena.scratch();
    let forces = mech::model::frames::generalized_fictitious_forces(&system.model, &mut arena);
    assert_eq!(forces.len(), 1);
    assert_eq!(forces[0].1, mech::model::frames::Fictitious::Centrifugal);
    for theta in [0.3, 1.1, -2.0] {
        let mut s = super::support::State::random(&system, &mut rng);
        s.values.insert("theta".into(), theta);
        let expected = 0.49 * (2.0 - 3.0) * theta.sin() * theta.cos();
        assert_close(s.eval_in(&arena, forces[0].2), expected, 1e-14, "W² (B − C) sin θ cos θ");
    }
    // The sleeping top in its turning frame is listed, with its gyroscopic force.
    let top = "param M = 0.5, l = 0.03, g = 9.81, A0 = 2e-4, C = 4e-4, W = 60
frame spin rotating W about (0, 0, 1)
body top mass M at l*top.axis(3) inertia (A0, A0, C) rotation q in spin
gravity (0, 0, -g)
fictitious
";
    let out = text(top);
    assert!(out.contains("q.x:  centrifugal") && out.contains("Coriolis") && !out.contains("none"), "{out}");
}
