//! The standard library (`stdlib/*.mech`) against closed forms: the
//! coordinate maps give the textbook kinetic energies, the rotations turn
//! the right way and agree with the Euler angles of `body`, and every stdlib
//! function is used by at least one test.

use mech::session::Report;

use super::support::{assert_close, check_equations, derive, run};

#[test]
fn coordinate_maps_give_the_textbook_kinetic_energies() {
    // Free particles: M is the metric of the coordinates, F the fictitious forces.
    let polar = derive("use \"stdlib/coords\"\nparam m = 1.5\ncoord r, phi: angle\nparticle p mass m at polar(r, phi)");
    check_equations(
        &polar,
        |s| vec![vec![s.get("m"), 0.0], vec![0.0, s.get("m") * s.get("r").powi(2)]],
        |s| {
            let (m, r, vr, vp) = (s.get("m"), s.get("r"), s.get("r'"), s.get("phi'"));
            vec![m * r * vp * vp, -2.0 * m * r * vr * vp]
        },
    );
    let cylindrical = derive(
        "use \"stdlib/coords\"\nparam m = 1.5\ncoord rho, phi: angle, z\nparticle p mass m at cylindrical(rho, phi, z)",
    );
    check_equations(
        &cylindrical,
        |s| {
            let (m, rho) = (s.get("m"), s.get("rho"));
            vec![vec![m, 0.0, 0.0], vec![0.0, m * rho * rho, 0.0], vec![0.0, 0.0, m]]
        },
        |s| {
            let (m, rho, vr, vp) = (s.get("m"), s.get("rho"), s.get("rho'"), s.get("phi'"));
            vec![m * rho * vp * vp, -2.0 * m * rho * vr * vp, 0.0]
        },
    );
    let spherical = derive(
        "use \"stdlib/coords\"\nparam m = 1.5\ncoord r, theta: angle, phi: angle\nparticle p mass m at spherical(r, theta, phi)",
    );
    check_equations(
        &spherical,
        |s| {
            let (m, r, th) = (s.get("m"), s.get("r"), s.get("theta"));
            let diag = [m, m * r * r, m * (r * th.sin()).powi(2)];
            (0..3).map(|a| (0..3).map(|b| if a == b { diag[a] } else { 0.0 }).collect()).collect()
        },
        |s| {
            let (m, r, th) = (s.get("m"), s.get("r"), s.get("theta"));
            let (vr, vt, vp) = (s.get("r'"), s.get("theta'"), s.get("phi'"));
            let (sn, cs) = (th.sin(), th.cos());
            vec![
                m * r * vt * vt + m * r * sn * sn * vp * vp,
                -2.0 * m * r * vr * vt + m * r * r * sn * cs * vp * vp,
                -2.0 * m * r * vr * sn * sn * vp - 2.0 * m * r * r * sn * cs * vt * vp,
            ]
        },
    );
    let hanging = derive(
        "use \"stdlib/coords\"\nparam m = 1.5, l = 0.7, g = 9.81\ncoord theta: angle\nparticle bob mass m at hanging(l, theta)\ngravity (0, -g)",
    );
    check_equations(
        &hanging,
        |s| vec![vec![s.get("m") * s.get("l").powi(2)]],
        |s| vec![-s.get("m") * s.get("g") * s.get("l") * s.get("theta").sin()],
    );
    // Where the maps put a point: theta of `spherical` from +z, of `hanging` from -y.
    let values = printed(
        "use \"stdlib/coords\"\ncoord x\nL = 1/2*x'^2\nprint spherical(2, pi/2, pi/2)\nprint hanging(2, pi/2)\nprint cylindrical(2, pi, 3)",
    );
    let expected: [&[f64]; 3] = [&[0.0, 2.0, 0.0], &[2.0, 0.0], &[-2.0, 0.0, 3.0]];
    for (v, e) in values.iter().zip(expected) {
        assert_eq!(v.len(), e.len());
        for (a, b) in v.iter().zip(e) {
            assert!((a - b).abs() < 1e-15, "{values:?}");
        }
    }
}

/// The values of every `print` in a script, in order.
fn printed(src: &str) -> Vec<Vec<f64>> {
    let reports = run(src).unwrap_or_else(|e| panic!("{e}"));
    reports
        .into_iter()
        .filter_map(|r| match r {
            Report::Print(mech::session::report::PrintReport { value, .. }) => Some(value.expect("a finite value")),
            _ => None,
        })
        .collect()
}

fn assert_vec(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() <= tol, "{what}: {a:?} vs {b:?}");
    }
}

#[test]
fn rotations_follow_the_right_hand_rule_and_compose() {
    let v = printed(
        "use \"stdlib/rotations\"
coord x
L = 1/2*x'^2
print rotate((1, 0), pi/2)
print rot_x((0, 1, 0), pi/2)
print rot_y((0, 0, 1), pi/2)
print rot_z((1, 0, 0), pi/2)
print rot_z(rot_z((0.3, -0.4, 0.5), 0.7), 0.4) - rot_z((0.3, -0.4, 0.5), 1.1)
print |rot_y((0.3, -0.4, 1.2), 2.1)|
print rotate(rotate((0.6, 0.8), 1.3), -1.3)",
    );
    assert_vec(&v[0], &[0.0, 1.0], 1e-15, "x turns into y about z");
    assert_vec(&v[1], &[0.0, 0.0, 1.0], 1e-15, "y turns into z about x");
    assert_vec(&v[2], &[1.0, 0.0, 0.0], 1e-15, "z turns into x about y");
    assert_vec(&v[3], &[0.0, 1.0, 0.0], 1e-15, "x turns into y about z (3-D)");
    assert_vec(&v[4], &[0.0, 0.0, 0.0], 1e-15, "turns about one axis add");
    assert_close(v[5][0], 1.3, 1e-15, "a rotation keeps lengths");
    assert_vec(&v[6], &[0.6, 0.8], 1e-15, "turning back undoes a turn");
}

#[test]
fn euler_rotations_agree_with_the_angles_of_body() {
    // At a generic state: the axis, the body-frame angular velocity of
    // docs/constraints.md, and Poisson's d/dt (R p) = omega × (R p).
    let (phi, theta, psi, dphi, dtheta, dpsi): (f64, f64, f64, f64, f64, f64) = (0.4, 1.1, -0.7, 0.9, -1.3, 2.2);
    let v = printed(&format!(
        "use \"stdlib/rotations\"
coord phi: angle, theta: angle, psi: angle
T = 1/2*(phi'^2 + theta'^2 + psi'^2)
init phi = {phi}, theta = {theta}, psi = {psi}, phi' = {dphi}, theta' = {dtheta}, psi' = {dpsi}
let w = euler_omega(phi, theta, psi)
let p = euler_zxz(phi, theta, psi, (0.3, -0.5, 0.7))
print euler_zxz(phi, theta, psi, (0, 0, 1)) - euler_axis(phi, theta)
print (dot(w, euler_zxz(phi, theta, psi, (1, 0, 0))), dot(w, euler_zxz(phi, theta, psi, (0, 1, 0))), dot(w, euler_axis(phi, theta)))
print p' - cross(w, p)
print euler_zxz(0, pi/2, 0, (0, 1, 0))"
    ));
    assert_vec(&v[0], &[0.0; 3], 1e-15, "axis 3");
    let omega = [
        dphi * theta.sin() * psi.sin() + dtheta * psi.cos(),
        dphi * theta.sin() * psi.cos() - dtheta * psi.sin(),
        dphi * theta.cos() + dpsi,
    ];
    assert_vec(&v[1], &omega, 1e-14, "body-frame angular velocity");
    assert_vec(&v[2], &[0.0; 3], 1e-14, "a body point moves as omega × r");
    // theta tips axis 2 of the body up towards z.
    assert_vec(&v[3], &[0.0, 0.0, 1.0], 1e-15, "theta about the line of nodes");
}

#[test]
fn every_stdlib_function_is_used_by_a_test() {
    let tests: String = std::fs::read_dir("tests/it")
        .expect("tests/it")
        .flatten()
        .map(|e| std::fs::read_to_string(e.path()).unwrap_or_default())
        .collect();
    let mut count = 0;
    for (name, text) in mech::model::stdlib::STDLIB {
        for line in text.lines().filter(|l| l.starts_with("fn ")) {
            let function = line[3..].split('(').next().unwrap_or("").trim();
            // A call as written in a model: the name followed by `(`.
            let called = tests.match_indices(&format!("{function}(")).any(|(i, _)| {
                !tests[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_') && !tests[..i].ends_with("fn ")
            });
            assert!(called, "`{function}` of {name} is not used by any test in tests/it");
            count += 1;
        }
    }
    assert!(count >= 20, "only {count} stdlib functions found");
}
