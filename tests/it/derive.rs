//! Derivation of the equations of motion from `.mech` sources, compared
//! with hand-written closed forms at random states (issue: front end).

use super::support::{State, assert_close, check_equations, derive, run};
use mech::session::Report;

#[test]
fn simple_pendulum() {
    let sys = derive(
        "param m = 1.3, l = 0.7, g = 9.81
         coord theta: angle
         particle bob mass m at l*(sin(theta), -cos(theta))
         gravity (0, -g)",
    );
    check_equations(
        &sys,
        |s| vec![vec![s.get("m") * s.get("l").powi(2)]],
        |s| vec![-s.get("m") * s.get("g") * s.get("l") * s.get("theta").sin()],
    );
    assert!(sys.autonomous && sys.energy_conserved);
    assert_eq!(sys.cyclic, vec![false]);
}

#[test]
fn double_pendulum_from_particles_and_gravity() {
    let sys = derive(
        "param m1 = 1.5, m2 = 0.7, l1 = 1.1, l2 = 0.8, g = 9.81
         coord theta1: angle, theta2: angle
         let r1 = l1*(sin(theta1), -cos(theta1))
         let r2 = r1 + l2*(sin(theta2), -cos(theta2))
         particle a mass m1 at r1
         particle b mass m2 at r2
         gravity (0, -g)",
    );
    check_equations(
        &sys,
        |s| {
            let (m1, m2, l1, l2) = (s.get("m1"), s.get("m2"), s.get("l1"), s.get("l2"));
            let c = (s.get("theta1") - s.get("theta2")).cos();
            vec![vec![(m1 + m2) * l1 * l1, m2 * l1 * l2 * c], vec![m2 * l1 * l2 * c, m2 * l2 * l2]]
        },
        |s| {
            let (m1, m2, l1, l2, g) = (s.get("m1"), s.get("m2"), s.get("l1"), s.get("l2"), s.get("g"));
            let (t1, t2) = (s.get("theta1"), s.get("theta2"));
            let (w1, w2) = (s.get("theta1'"), s.get("theta2'"));
            let sd = (t1 - t2).sin();
            vec![
                -m2 * l1 * l2 * w2 * w2 * sd - (m1 + m2) * g * l1 * t1.sin(),
                m2 * l1 * l2 * w1 * w1 * sd - m2 * g * l2 * t2.sin(),
            ]
        },
    );
}

#[test]
fn spherical_pendulum_has_a_cyclic_azimuth() {
    let sys = derive(
        "param m = 2, l = 1.5, g = 9.81
         coord theta: angle, phi: angle
         particle bob mass m at l*(sin(theta)*cos(phi), sin(theta)*sin(phi), -cos(theta))
         gravity (0, 0, -g)",
    );
    check_equations(
        &sys,
        |s| {
            let (m, l, th) = (s.get("m"), s.get("l"), s.get("theta"));
            vec![vec![m * l * l, 0.0], vec![0.0, m * l * l * th.sin().powi(2)]]
        },
        |s| {
            let (m, l, g, th) = (s.get("m"), s.get("l"), s.get("g"), s.get("theta"));
            let (wt, wp) = (s.get("theta'"), s.get("phi'"));
            vec![
                m * l * l * th.sin() * th.cos() * wp * wp - m * g * l * th.sin(),
                -2.0 * m * l * l * th.sin() * th.cos() * wt * wp,
            ]
        },
    );
    assert_eq!(sys.cyclic, vec![false, true]);
}

#[test]
fn bead_on_a_spinning_hoop_is_autonomous_although_t_appears() {
    let src = "param m = 0.3, a = 0.5, w = 4, g = 9.81
         coord theta: angle
         let phi = w*t
         particle bead mass m at a*(sin(theta)*cos(phi), sin(theta)*sin(phi), -cos(theta))
         gravity (0, 0, -g)";
    let sys = derive(src);
    assert!(sys.model.arena.depends_on(sys.model.lagrangian, sys.model.time), "t appears in L as written");
    check_equations(
        &sys,
        |s| vec![vec![s.get("m") * s.get("a").powi(2)]],
        |s| {
            let (m, a, w, g, th) = (s.get("m"), s.get("a"), s.get("w"), s.get("g"), s.get("theta"));
            vec![m * a * a * w * w * th.sin() * th.cos() - m * g * a * th.sin()]
        },
    );
    assert!(sys.autonomous, "∂L/∂t ≡ 0 must be found by evaluation");
    assert!(sys.energy_conserved);
    let reports = run(&format!("{src}\nconserved")).expect("runs");
    let Report::Conserved(c) = &reports[0] else { panic!("expected a conserved report") };
    assert!(c.energy_conserved);
    // h = T2 - T0 + V = 1/2 m a^2 (theta'^2 - w^2 sin^2 theta) - m g a cos theta.
    let mut rng = mech::symbolic::identity::Rng::new(5);
    for _ in 0..20 {
        let s = State::random(&sys, &mut rng);
        let (m, a, w, g, th, v) = (s.get("m"), s.get("a"), s.get("w"), s.get("g"), s.get("theta"), s.get("theta'"));
        let h = 0.5 * m * a * a * (v * v - w * w * th.sin().powi(2)) - m * g * a * th.cos();
        assert_close(s.eval(&sys, sys.energy), h, 1e-11, "energy function");
    }
}

#[test]
fn charged_particle_in_a_uniform_magnetic_field() {
    let sys = derive(
        "param m = 1.2, q = 0.8, B = 1.7
         coord x, y
         L = 1/2*m*(x'^2 + y'^2) + q*B/2*(x*y' - y*x')",
    );
    check_equations(
        &sys,
        |s| vec![vec![s.get("m"), 0.0], vec![0.0, s.get("m")]],
        |s| {
            let qb = s.get("q") * s.get("B");
            vec![qb * s.get("y'"), -qb * s.get("x'")]
        },
    );
    assert!(sys.energy_conserved);
}

#[test]
fn damped_oscillator_with_dissipation() {
    let sys = derive(
        "param m = 2, k = 3, c = 0.4
         coord x
         T = 1/2*m*x'^2
         V = 1/2*k*x^2
         dissipation 1/2*c*x'^2",
    );
    check_equations(&sys, |s| vec![vec![s.get("m")]], |s| vec![-s.get("k") * s.get("x") - s.get("c") * s.get("x'")]);
    assert!(sys.autonomous);
    assert!(!sys.energy_conserved, "dissipation removes energy");
}

#[test]
fn forces_on_coordinates_and_at_points() {
    let sys = derive(
        "param m = 1, k = 2, b = 0.3
         coord x, y
         particle p mass m at (x, y)
         force on x -b*x'
         force at (x, y) (0, -k*y)",
    );
    check_equations(
        &sys,
        |s| vec![vec![s.get("m"), 0.0], vec![0.0, s.get("m")]],
        |s| vec![-s.get("b") * s.get("x'"), -s.get("k") * s.get("y")],
    );
}

#[test]
fn stdlib_coordinates_are_usable() {
    let sys = derive(
        "use \"stdlib/coords\"
         param m = 1, k = 4, a = 1
         coord r, phi: angle
         particle p mass m at polar(r, phi)
         V = 1/2*k*(r - a)^2",
    );
    check_equations(
        &sys,
        |s| vec![vec![s.get("m"), 0.0], vec![0.0, s.get("m") * s.get("r").powi(2)]],
        |s| {
            let (m, k, a, r) = (s.get("m"), s.get("k"), s.get("a"), s.get("r"));
            let (vr, vp) = (s.get("r'"), s.get("phi'"));
            vec![m * r * vp * vp - k * (r - a), -2.0 * m * r * vr * vp]
        },
    );
    assert_eq!(sys.cyclic, vec![false, true]);
}

#[test]
fn eom_report_prints_readable_solved_equations() {
    let reports = run("param m = 1, l = 1, g = 9.81
         coord theta: angle
         particle bob mass m at l*(sin(theta), -cos(theta))
         gravity (0, -g)
         eom
         momenta
         lagrangian")
    .expect("runs");
    let Report::Eom(e) = &reports[0] else { panic!("expected eom") };
    assert_eq!(e.rows.len(), 1);
    // sin^2 + cos^2 = 1 must have been applied: the mass matrix is l^2*m.
    assert_eq!(e.mass_matrix[0][0], "l^2*m");
    assert_eq!(e.rows[0].solved.as_deref(), Some("-g*sin(theta)/l"));
    let Report::Momenta(p) = &reports[1] else { panic!("expected momenta") };
    assert_eq!(p[0].expr, "l^2*m*theta'");
}
