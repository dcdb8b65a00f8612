//! Rigid bodies (issue 5): planar bodies (the physical pendulum, bodies
//! rolling down an incline), a torque-free asymmetric body in z-x-z Euler
//! angles (the tennis-racket theorem), the stdlib inertias, and errors.

use mech::session::Report;

use super::support::{
    assert_close, check_equations, derive, errors, last_run, measured_period, pendulum_period, printed, run,
    session_after,
};

#[test]
fn a_rod_pivoted_at_one_end_swings_with_omega_squared_three_g_over_two_l() {
    let src = "use \"stdlib/bodies\"
param m = 0.8, l = 1.2, g = 9.81
coord theta: angle
body rod mass m at l/2*(sin(theta), -cos(theta)) inertia rod_center(m, l) angle theta
gravity (0, -g)
init theta = 0.05
";
    let (m, l, g) = (0.8, 1.2, 9.81);
    let system = derive(src);
    check_equations(&system, |_| vec![vec![m * l * l / 3.0]], |s| vec![-m * g * l / 2.0 * s.get("theta").sin()]);
    // Written out with the moment about the pivot, the equations are the same.
    let by_hand = derive(
        "use \"stdlib/bodies\"
param m = 0.8, l = 1.2, g = 9.81
coord theta: angle
T = 1/2*rod_end(m, l)*theta'^2
V = -m*g*l/2*cos(theta)",
    );
    check_equations(&by_hand, |_| vec![vec![m * l * l / 3.0]], |s| vec![-m * g * l / 2.0 * s.get("theta").sin()]);

    let (session, _) = session_after(&format!("{src}simulate 12 dt 0.001 rtol 1e-12 atol 1e-12\n"));
    let omega0 = (3.0 * g / (2.0 * l)).sqrt();
    let period = measured_period(last_run(&session), 0);
    assert_close(period, pendulum_period(omega0, 0.05), 1e-7, "physical pendulum period");
    assert_close(period, 2.0 * std::f64::consts::PI / omega0, 2e-4, "small-oscillation period");
}

#[test]
fn bodies_rolling_down_an_incline_accelerate_by_their_moment_of_inertia() {
    // x is the distance down the slope; rolling without slipping is x' = r*phi'.
    let (m, g, alpha) = (2.0, 9.81, 0.4f64);
    for (shape, k) in [("disk", 0.5), ("ring", 1.0), ("solid_sphere", 0.4), ("hollow_sphere", 2.0 / 3.0)] {
        let src = format!(
            "use \"stdlib/bodies\"
param m = 2, r = 0.3, g = 9.81, alpha = 0.4
coord x, phi: angle
body ball mass m at x*(cos(alpha), -sin(alpha)) inertia {shape}(m, r) angle phi
gravity (0, -g)
constraint roll: x' = r*phi'
print x''
print roll
"
        );
        let reports = run(&src).unwrap_or_else(|e| panic!("{shape}: {e}"));
        let value = |i: usize| match &reports[i] {
            Report::Print(mech::session::report::PrintReport { value: Some(v), .. }) => v[0],
            other => panic!("{shape}: expected a value, got {other:?}"),
        };
        let acceleration = g * alpha.sin() / (1.0 + k);
        assert_close(value(0), acceleration, 1e-12, &format!("{shape}: acceleration"));
        // The multiplier is the friction force along the slope (it holds the body back).
        assert_close(value(1), m * acceleration - m * g * alpha.sin(), 1e-12, &format!("{shape}: friction"));
    }
}

/// The body-frame angular velocity of z-x-z Euler angles at a state (φ, θ, ψ, φ', θ', ψ').
fn body_rates(y: &[f64]) -> [f64; 3] {
    let (theta, psi, dphi, dtheta, dpsi) = (y[1], y[2], y[3], y[4], y[5]);
    [
        dphi * theta.sin() * psi.sin() + dtheta * psi.cos(),
        dphi * theta.sin() * psi.cos() - dtheta * psi.sin(),
        dphi * theta.cos() + dpsi,
    ]
}

#[test]
fn a_free_asymmetric_body_spins_stably_about_axes_one_and_three_and_tumbles_about_axis_two() {
    // A solid box with sides 3 > 2 > 1 has I = (5, 10, 13) for mass 12.
    let inertia = [5.0, 10.0, 13.0];
    let spin = 3.0;
    // With theta = pi/2 the body rates are (phi', -theta', psi') at psi = pi/2 and
    // (theta', phi', psi') at psi = 0; each run spins about one axis with a 0.1 % wobble.
    let cases = [
        (0, "psi = pi/2, phi' = 3, theta' = 0.003, psi' = 0.003"),
        (1, "psi = 0, phi' = 3, theta' = 0.003, psi' = 0.003"),
        (2, "psi = 0, psi' = 3, theta' = 0.003, phi' = 0.003"),
    ];
    for (axis, init) in cases {
        let src = format!(
            "use \"stdlib/bodies\"
param M = 12, a = 3, b = 2, c = 1
coord phi: angle, theta: angle, psi: angle
body brick mass M at (0, 0, 0) inertia box_axes(M, a, b, c) euler (phi, theta, psi)
init theta = pi/2, {init}
simulate 30 dt 0.01 rtol 1e-12 atol 1e-12
"
        );
        let (session, _) = session_after(&src);
        let sim = last_run(&session);
        assert!(sim.outcome.stop.is_reached(), "axis {}: {:?}", axis + 1, sim.outcome.stop);
        let traj = &sim.outcome.trajectory;
        let invariants = |y: &[f64]| {
            let w = body_rates(y);
            let energy: f64 = (0..3).map(|i| 0.5 * inertia[i] * w[i] * w[i]).sum();
            let momentum: f64 = (0..3).map(|i| (inertia[i] * w[i]).powi(2)).sum::<f64>().sqrt();
            (energy, momentum)
        };
        let (e0, l0) = invariants(traj.state(0));
        let mut along_axis = f64::INFINITY;
        for (t, y) in traj.iter() {
            let (e, l) = invariants(y);
            assert!(((e - e0) / e0).abs() < 1e-9, "axis {}: energy drift {:e} at t = {t}", axis + 1, (e - e0) / e0);
            assert!(((l - l0) / l0).abs() < 1e-9, "axis {}: |L| drift {:e} at t = {t}", axis + 1, (l - l0) / l0);
            along_axis = along_axis.min(body_rates(y)[axis] / spin);
        }
        if axis == 1 {
            assert!(along_axis < -0.9, "the intermediate axis flips over: min omega2/spin = {along_axis}");
        } else {
            assert!(along_axis > 0.99, "axis {} stays put: min omega/spin = {along_axis}", axis + 1);
        }
        let energy = sim.energy.as_ref().expect("h is conserved");
        assert!(energy.max_rel_drift < 1e-9, "h drift {:e}", energy.max_rel_drift);
    }
}

#[test]
fn stdlib_inertias_are_the_textbook_moments() {
    let cases: &[(&str, &[f64])] = &[
        ("rod_center(2, 3)", &[1.5]),
        ("rod_end(2, 3)", &[6.0]),
        ("disk(2, 3)", &[9.0]),
        ("ring(2, 3)", &[18.0]),
        ("cylinder(2, 3)", &[9.0]),
        ("solid_sphere(2, 3)", &[7.2]),
        ("hollow_sphere(2, 3)", &[12.0]),
        ("plate(2, 3, 4)", &[50.0 / 12.0]),
        ("disk_axes(2, 3)", &[4.5, 4.5, 9.0]),
        ("cylinder_axes(2, 3, 4)", &[86.0 / 12.0, 86.0 / 12.0, 9.0]),
        ("plate_axes(2, 3, 4)", &[32.0 / 12.0, 18.0 / 12.0, 50.0 / 12.0]),
        ("box_axes(2, 3, 4, 5)", &[82.0 / 12.0, 68.0 / 12.0, 50.0 / 12.0]),
    ];
    let mut src = String::from("use \"stdlib/bodies\"\ncoord x\nL = 1/2*x'^2\n");
    for (call, _) in cases {
        src.push_str(&format!("print {call}\n"));
    }
    let reports = run(&src).expect("runs");
    for ((call, expected), report) in cases.iter().zip(&reports) {
        let Report::Print(mech::session::report::PrintReport { value: Some(v), .. }) = report else {
            panic!("{call}: no value")
        };
        assert_eq!(v.len(), expected.len(), "{call}");
        for (a, b) in v.iter().zip(expected.iter()) {
            assert_close(*a, *b, 1e-14, call);
        }
    }
    // Every stdlib function is checked here.
    let stdlib = std::fs::read_to_string("stdlib/bodies.mech").expect("stdlib");
    let defined = stdlib.lines().filter(|l| l.starts_with("fn ")).count();
    assert_eq!(defined, cases.len(), "a stdlib/bodies function is not tested");
}

#[test]
fn badly_formed_bodies_are_located_errors() {
    let head = "coord phi: angle, theta: angle, psi: angle\n";
    let cases: &[(&str, &str, &str)] = &[
        ("body b mass 1 at (0, 0, 0) inertia 2 euler (phi, theta, psi)\n", "2:36", "three principal moments"),
        ("body b mass 1 at (0, 0) inertia (1, 2) euler (phi, theta, psi)\n", "2:33", "three principal moments"),
        ("body b mass 1 at (0, 0) inertia (1, 2, 3) angle phi\n", "2:33", "scalar moment of inertia"),
        ("body b mass 1 at (0, 0) inertia 1 angle phi''\n", "2:41", "accelerations cannot appear"),
        ("body b mass 1 at (0, 0) inertia 1 angle phi\nL = theta'^2 + psi'^2\n", "3:1", "body `b`"),
    ];
    for &(tail, at, words) in cases {
        let src = format!("{head}{tail}");
        let (_, text) = errors(&src);
        assert!(text.contains(&format!("bad.mech:{at}")), "for {tail:?} expected bad.mech:{at} in:\n{text}");
        assert!(text.contains(words), "for {tail:?} expected `{words}` in:\n{text}");
    }
}

/// A free body with principal moments (1, 2, 2.5) in Euler angles of
/// `order`, with the rates `init` gives.
fn free_in_order(order: &str, init: &str) -> String {
    format!(
        "coord a: angle, b: angle, c: angle
body box mass 1 at (0, 0, 0) inertia (1, 2, 2.5) euler (a, b, c) order {order}
init {init}
"
    )
}

#[test]
fn body_fixed_xyz_angles_give_the_tait_bryan_angular_velocity() {
    // Turns a about x, b about the new y, c about the newer z:
    // ω = (a' cos b cos c + b' sin c, −a' cos b sin c + b' cos c, a' sin b + c').
    let (a, b, c, da, db, dc) = (0.3_f64, 0.7_f64, -0.4_f64, 0.5, -1.1, 0.8);
    let init = format!("a = {a}, b = {b}, c = {c}, a' = {da}, b' = {db}, c' = {dc}");
    let reports = run(&format!("{}print T at start\n", free_in_order("xyz", &init))).expect("runs");
    let w = [da * b.cos() * c.cos() + db * c.sin(), -da * b.cos() * c.sin() + db * c.cos(), da * b.sin() + dc];
    let expected = 0.5 * (w[0] * w[0] + 2.0 * w[1] * w[1] + 2.5 * w[2] * w[2]);
    assert_close(printed(&reports)[0], expected, 1e-14, "T in body-fixed x-y-z angles");
}

#[test]
fn z_y_z_angles_are_z_x_z_angles_turned_by_a_quarter() {
    // Rz(φ) Rx(θ) Rz(ψ) = Rz(φ − π/2) Ry(θ) Rz(ψ + π/2): the same motion.
    let zxz = "a = 0.2, b = 1.1, c = 0.4, a' = 0.3, b' = 0.5, c' = 1.2";
    let zyz = "a = 0.2 - pi/2, b = 1.1, c = 0.4 + pi/2, a' = 0.3, b' = 0.5, c' = 1.2";
    let end = |order: &str, init: &str| {
        let script = format!(
            "{}print T at start\nsimulate 3 rtol 1e-12 atol 1e-12\nprint b\nprint a\n",
            free_in_order(order, init)
        );
        printed(&run(&script).expect("runs"))
    };
    let (p, q) = (end("zxz", zxz), end("zyz", zyz));
    assert_close(p[0], q[0], 1e-14, "the same kinetic energy");
    assert_close(p[1], q[1], 1e-8, "the same nutation");
    assert_close(p[2], q[2] + std::f64::consts::FRAC_PI_2, 1e-8, "precession a quarter turn apart");
}

#[test]
fn every_euler_sequence_keeps_a_free_body_s_energy() {
    for order in ["xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz"] {
        let init = "a = 0.3, b = 0.9, c = 0.2, a' = 0.4, b' = 0.3, c' = 0.7";
        let script =
            format!("{}print T at start\nsimulate 2 rtol 1e-11 atol 1e-11\nprint T\n", free_in_order(order, init));
        let v = printed(&run(&script).unwrap_or_else(|e| panic!("{order}: {e}")));
        assert_close(v[1], v[0], 1e-8, &format!("{order}: energy"));
    }
}

#[test]
fn an_unknown_euler_sequence_is_located() {
    let (d, _) = errors(&free_in_order("xxz", "a = 0"));
    let span = d.0[0].span.expect("located");
    assert_eq!(d.0[0].message, "unknown Euler sequence `xxz`");
    let src = free_in_order("xxz", "a = 0");
    assert_eq!(&src[span.start as usize..span.end as usize], "xxz");
}

#[test]
fn a_torque_in_space_axes_turns_a_body_about_the_body_axis_it_lies_along() {
    // Turned by a quarter about x, the body's y axis points along space z:
    // a torque τ about space z gives ω̇ = I⁻¹ Rᵀ τ = (0, τ/I2, 0).
    let src = "param tau = 0.7
coord a: angle, b: angle, c: angle
body box mass 1 at (0, 0, 0) inertia (1, 2, 2.5) euler (a, b, c) order xyz
torque on box (0, 0, tau)
init a = pi/2
print a'' at start
print b'' at start
print c'' at start
";
    let v = printed(&run(src).expect("runs"));
    assert_close(v[0], 0.0, 1e-15, "a''");
    assert_close(v[1], 0.7 / 2.0, 1e-15, "b'' = τ/I2");
    assert_close(v[2], 0.0, 1e-15, "c''");
    // A planar body: I φ'' = τ.
    let planar = "param tau = 0.7
coord phi: angle
body d mass 1 at (0, 0) inertia 2 angle phi
torque on d tau
print phi''
";
    assert_close(printed(&run(planar).expect("runs"))[0], 0.35, 1e-15, "φ'' = τ/I");
}

#[test]
fn a_constant_torque_does_work_tau_times_the_angle_turned() {
    // A symmetric top spun about its fixed axis 3 (Tait–Bryan, regular at
    // rest) by a torque τ about that axis: T grows by τ Δc and c'' = τ/I3.
    let src = "param tau = 0.3
coord a: angle, b: angle, c: angle
body top mass 1 at (0, 0, 0) inertia (1, 1, 2) euler (a, b, c) order xyz
torque on top (0, 0, tau)
init c' = 0.5
simulate 4 rtol 1e-12 atol 1e-12
print T
print c
";
    let v = printed(&run(src).expect("runs"));
    let (w0, alpha, t) = (0.5_f64, 0.15_f64, 4.0_f64);
    let c = w0 * t + 0.5 * alpha * t * t;
    assert_close(v[1], c, 1e-9, "c = ω0 t + ½ (τ/I3) t²");
    assert_close(v[0], 0.5 * 2.0 * w0 * w0 + 0.3 * c, 1e-9, "T = T0 + τ Δc");
}

#[test]
fn a_torque_on_a_missing_body_is_located() {
    let src = "coord phi: angle\nbody d mass 1 at (0, 0) inertia 2 angle phi\ntorque on e 1\n";
    let (d, _) = errors(src);
    let span = d.0[0].span.expect("located");
    assert_eq!(&src[span.start as usize..span.end as usize], "e");
    assert_eq!(d.0[0].message, "no body is called `e`");
}
