//! `linearize`, `linearize at …` and `modes … full` against closed forms:
//! the double pendulum's M and K, a particle in a rotating frame (G = ±2mΩ)
//! with Rayleigh damping (C), the block carrying a pendulum (one zero mode
//! and ω² = g(M + m)/(M l)), the spring chain's normal coordinates, the
//! dimensionless λ; three cases ported from SymPy's
//! `physics/mechanics/tests/test_linearize.py`; and errors located at the
//! word at fault.

use mech::analysis::{ModeKind, Stability};
use mech::session::Report;
use mech::session::report::{LinearizeReport, LinearizedAbout, ModesReport};

use super::support::{assert_close, errors, run};

/// The last report of a script, which must be a `linearize` report.
fn linearized(src: &str) -> LinearizeReport {
    match run(src).unwrap_or_else(|e| panic!("the script fails:\n{e}")).pop() {
        Some(Report::Linearize(r)) => r,
        other => panic!("expected a linearize report, got {other:?}"),
    }
}

/// The last report of a script, which must be a `modes` report.
fn modes(src: &str) -> ModesReport {
    match run(src).unwrap_or_else(|e| panic!("the script fails:\n{e}")).pop() {
        Some(Report::Modes(m)) => m,
        other => panic!("expected a modes report, got {other:?}"),
    }
}

/// Asserts two matrices agree entry by entry, relative to the largest entry of `expected`.
fn assert_matrix(found: &[Vec<f64>], expected: &[Vec<f64>], tol: f64, what: &str) {
    assert_eq!(found.len(), expected.len(), "{what}: rows");
    let size = expected.iter().flatten().fold(0.0_f64, |m, x| m.max(x.abs())).max(1e-300);
    for (i, (f, e)) in found.iter().zip(expected).enumerate() {
        assert_eq!(f.len(), e.len(), "{what}: columns of row {i}");
        for (j, (a, b)) in f.iter().zip(e).enumerate() {
            assert!(
                (a - b).abs() <= tol * size,
                "{what}[{i}][{j}]: {a} vs {b}\nfound {found:?}\nexpected {expected:?}"
            );
        }
    }
}

/// Whether every entry is exactly 0.
fn is_zero(m: &[Vec<f64>]) -> bool {
    m.iter().flatten().all(|&x| x == 0.0)
}

const DOUBLE_PENDULUM: &str = "param m1 = 1.3, m2 = 0.7, l1 = 1.1, l2 = 0.9, g = 9.81
coord theta1: angle, theta2: angle
let r1 = l1*(sin(theta1), -cos(theta1))
let r2 = r1 + l2*(sin(theta2), -cos(theta2))
particle a mass m1 at r1
particle b mass m2 at r2
gravity (0, -g)
init theta1 = 0.1";

#[test]
fn double_pendulum_at_the_bottom_has_the_textbook_m_and_k() {
    let r = linearized(&format!("{DOUBLE_PENDULUM}\nlinearize"));
    let (m1, m2, l1, l2, g) = (1.3, 0.7, 1.1, 0.9, 9.81);
    assert_eq!(r.about, LinearizedAbout::Equilibrium { number: 1, on_family: false });
    assert_eq!(r.q, vec![0.0, 0.0]);
    let mass = vec![vec![(m1 + m2) * l1 * l1, m2 * l1 * l2], vec![m2 * l1 * l2, m2 * l2 * l2]];
    let stiffness = vec![vec![(m1 + m2) * g * l1, 0.0], vec![0.0, m2 * g * l2]];
    assert_matrix(&r.mass, &mass, 1e-12, "M");
    assert_matrix(&r.stiffness, &stiffness, 1e-12, "K");
    assert!(is_zero(&r.damping) && is_zero(&r.gyroscopic), "no velocity terms: {r:?}");
    assert!(r.natural && r.residual.balanced() && r.stability == Stability::Stable);
    // A = [[0, I], [−M⁻¹K, 0]] with M⁻¹ by hand.
    let det = mass[0][0] * mass[1][1] - mass[0][1] * mass[1][0];
    let inverse = [[mass[1][1] / det, -mass[0][1] / det], [-mass[1][0] / det, mass[0][0] / det]];
    let mut a = vec![vec![0.0; 4]; 4];
    a[0][2] = 1.0;
    a[1][3] = 1.0;
    for i in 0..2 {
        for j in 0..2 {
            a[2 + i][j] = -(0..2).map(|k| inverse[i][k] * stiffness[k][j]).sum::<f64>();
        }
    }
    assert_matrix(&r.first_order, &a, 1e-12, "A");
    // ω² are the roots of det(K − ω² M) = 0: a quadratic.
    let (qa, qb, qc) =
        (det, -(stiffness[0][0] * mass[1][1] + stiffness[1][1] * mass[0][0]), stiffness[0][0] * stiffness[1][1]);
    let root = (qb * qb - 4.0 * qa * qc).sqrt();
    let expected = [(-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa)];
    assert_eq!(r.omega_squared.len(), 2);
    for (found, want) in r.omega_squared.iter().zip(expected) {
        assert_close(*found, want, 1e-10, "ω²");
    }
    let frequencies: Vec<f64> = r.eigenvalues.iter().filter(|(_, im)| *im > 0.0).map(|(_, im)| im * im).collect();
    for (found, want) in frequencies.iter().zip(expected) {
        assert_close(*found, want, 1e-10, "Im λ² of A");
    }
    // Two masses and two lengths: no single scale, so no λ.
    assert!(r.scale.is_none() && r.lambda.is_empty(), "{:?}", r.scale);
}

#[test]
fn equal_double_pendulum_gives_lambda_in_units_of_g_over_l() {
    let src = "param m = 0.8, l = 1.7, g = 9.81
coord theta1: angle, theta2: angle
let r1 = l*(sin(theta1), -cos(theta1))
particle a mass m at r1
particle b mass m at r1 + l*(sin(theta2), -cos(theta2))
gravity (0, -g)
linearize";
    let r = linearized(src);
    assert_eq!(r.scale, Some(vec![("l".to_string(), -1), ("g".to_string(), 1)]));
    let root2 = 2.0_f64.sqrt();
    assert_close(r.lambda[0], 2.0 - root2, 1e-12, "λ1 = 2 − √2");
    assert_close(r.lambda[1], 2.0 + root2, 1e-12, "λ2 = 2 + √2");
    assert_close(r.omega_squared[0], (2.0 - root2) * 9.81 / 1.7, 1e-12, "ω1²");
}

const CHAIN: &str = "param m = 2, k = 3
coord x1, x2
T = 1/2*m*(x1'^2 + x2'^2)
V = 1/2*k*(x1^2 + (x2 - x1)^2 + x2^2)";

#[test]
fn spring_chain_has_lambda_one_and_three_in_units_of_k_over_m() {
    let r = linearized(&format!("{CHAIN}\nlinearize"));
    assert_eq!(r.scale, Some(vec![("m".to_string(), -1), ("k".to_string(), 1)]));
    assert_close(r.lambda[0], 1.0, 1e-12, "λ1");
    assert_close(r.lambda[1], 3.0, 1e-12, "λ2");
    assert_matrix(&r.stiffness, &[vec![6.0, -3.0], vec![-3.0, 6.0]], 1e-14, "K");
}

#[test]
fn particle_in_a_rotating_frame_has_gyroscopic_g_and_rayleigh_damping_c() {
    // Rotating-frame coordinates (x, y) of a particle written as inertial
    // positions; anisotropic springs in the rotating frame, damping along x.
    let (m, w, kx, ky, c) = (1.5, 0.7, 3.0, 5.0, 0.2);
    let src = format!(
        "param m = {m}, W = {w}, kx = {kx}, ky = {ky}, c = {c}
coord x, y
particle p mass m at (x*cos(W*t) - y*sin(W*t), x*sin(W*t) + y*cos(W*t))
V = 1/2*kx*x^2 + 1/2*ky*y^2
dissipation 1/2*c*x'^2
linearize"
    );
    let r = linearized(&src);
    assert_matrix(&r.mass, &[vec![m, 0.0], vec![0.0, m]], 1e-12, "M");
    assert_matrix(&r.stiffness, &[vec![kx - m * w * w, 0.0], vec![0.0, ky - m * w * w]], 1e-12, "K");
    assert_matrix(&r.gyroscopic, &[vec![0.0, -2.0 * m * w], vec![2.0 * m * w, 0.0]], 1e-12, "G");
    assert_matrix(&r.damping, &[vec![c, 0.0], vec![0.0, 0.0]], 1e-12, "C");
    assert!(!r.natural);
    // Every eigenvalue s of A solves det(s² M + s (C + G) + K) = 0.
    for &(re, im) in &r.eigenvalues {
        let s = (re, im);
        let mul = |a: (f64, f64), b: (f64, f64)| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
        let s2 = mul(s, s);
        let entry = |mass: f64, d: f64, k: f64| (mass * s2.0 + d * s.0 + k, mass * s2.1 + d * s.1);
        let a = entry(m, c, kx - m * w * w);
        let b = entry(0.0, -2.0 * m * w, 0.0);
        let cc = entry(0.0, 2.0 * m * w, 0.0);
        let d = entry(m, 0.0, ky - m * w * w);
        let (ad, bc) = (mul(a, d), mul(b, cc));
        let det = ((ad.0 - bc.0).powi(2) + (ad.1 - bc.1).powi(2)).sqrt();
        assert!(det < 1e-10 * (1.0 + kx * ky), "det at {s:?} = {det}");
    }
    assert_eq!(r.stability, Stability::Stable);
}

#[test]
fn damped_oscillator_eigenvalues_are_the_closed_form() {
    let (m, k, c) = (2.0_f64, 8.0_f64, 0.6_f64);
    let r = linearized(&format!(
        "param m = {m}, k = {k}, c = {c}\ncoord x\nT = 1/2*m*x'^2\nV = 1/2*k*x^2\ndissipation 1/2*c*x'^2\nlinearize"
    ));
    assert_matrix(&r.damping, &[vec![c]], 1e-14, "C");
    let (gamma, omega) = (c / (2.0 * m), (k / m - (c / (2.0 * m)).powi(2)).sqrt());
    let upper = r.eigenvalues.iter().find(|(_, im)| *im > 0.0).expect("an oscillating pair");
    assert_close(upper.0, -gamma, 1e-12, "decay rate");
    assert_close(upper.1, omega, 1e-12, "damped frequency");
    assert_close(r.omega_squared[0], omega * omega, 1e-12, "ω² of the pair");
    assert!(r.scale.is_none(), "not natural: no λ");
}

const BLOCK_AND_PENDULUM: &str = "param M = 2, m = 0.5, l = 1.5, g = 9.81
coord x, theta: angle
particle block mass M at (x, 0)
particle bob mass m at (x + l*sin(theta), -l*cos(theta))
gravity (0, -g)
init x = 0.3, theta = 0.1, x' = 0.05, theta' = -0.2";

#[test]
fn modes_full_keeps_the_block_as_a_zero_mode() {
    let (big, m, l, g) = (2.0, 0.5, 1.5, 9.81);
    let full = modes(&format!("{BLOCK_AND_PENDULUM}\nmodes full"));
    assert!(full.full);
    assert_eq!(full.coordinates, vec!["x".to_string(), "theta".to_string()]);
    let list = &full.modes.modes;
    assert_eq!(list.len(), 2, "{list:?}");
    assert_eq!(list[0].kind, ModeKind::ZeroFrequency);
    assert_eq!(list[0].omega, 0.0);
    assert_eq!(list[0].shape, vec![1.0, 0.0], "the zero mode translates the block");
    assert_eq!(list[1].kind, ModeKind::Oscillation);
    assert_close(list[1].omega.powi(2), g * (big + m) / (big * l), 1e-12, "ω² = g(M + m)/(M l)");
    // The block moves against the bob so that the momentum stays zero: δx = −m l/(M + m) δθ.
    assert_close(list[1].shape[0], -m * l / (big + m), 1e-12, "shape x");
    assert_eq!(list[1].shape[1], 1.0);
    // Reduced away, the same oscillation is left alone.
    let reduced = modes(&format!("{BLOCK_AND_PENDULUM}\nmodes"));
    assert!(!reduced.full);
    assert_eq!(reduced.coordinates, vec!["theta".to_string()]);
    assert_eq!(reduced.modes.modes.len(), 1);
    // linearize keeps every coordinate too.
    let r = linearized(&format!("{BLOCK_AND_PENDULUM}\nlinearize"));
    assert_eq!(r.coordinates.len(), 2);
    assert_eq!(r.omega_squared[0], 0.0);
    assert_close(r.omega_squared[1], g * (big + m) / (big * l), 1e-12, "ω²");
    assert_eq!(r.stability, Stability::Marginal);
}

#[test]
fn the_zero_mode_carries_the_free_drift() {
    // About the steady motion with the block drifting at x' = p_x/(M + m)
    // (p_x from `init`), the zero mode u₀ = (1, 0)/√(M + m) has
    // η₀' = u₀ᵀ M δq' = ((M + m) δx' + m l δθ')/√(M + m) = m l θ'(0) (1 − cos θ(0))/√(M + m).
    let (big, m, l) = (2.0_f64, 0.5_f64, 1.5_f64);
    let full = modes(&format!("{BLOCK_AND_PENDULUM}\nmodes full"));
    let d = full.decomposition;
    assert!(d.complete(), "{d:?}");
    let zero = d.amplitudes[0];
    assert!(zero.amplitude.is_none() && zero.phase.is_none());
    let expected = m * l * (-0.2) * (1.0 - 0.1_f64.cos()) / (big + m).sqrt();
    assert_close(zero.velocity, expected, 1e-12, "η' of the drift");
    // The steady motion starts where the block starts, so only the bob's offset projects: η₀ = m l θ(0)/√(M + m).
    assert_close(zero.coordinate, m * l * 0.1 / (big + m).sqrt(), 1e-12, "η of the offset");
}

#[test]
fn a_pure_mode_start_has_amplitude_only_in_that_mode() {
    let pure = modes(&format!("{CHAIN}\ninit x1 = 0.2, x2 = -0.2\nmodes"));
    let d = pure.decomposition;
    assert!(d.amplitudes[0].coordinate.abs() < 1e-15 && d.amplitudes[0].velocity.abs() < 1e-15, "{d:?}");
    let second = d.amplitudes[1];
    // u₂ = (1, −1)/√(2m): η = u₂ᵀ M δq = √(2m) · 0.2.
    assert_close(second.amplitude.expect("oscillates"), (2.0_f64 * 2.0).sqrt() * 0.2, 1e-12, "A₂");
    assert_close(second.phase.expect("oscillates"), 0.0, 1e-12, "φ₂");
}

#[test]
fn a_general_start_is_rebuilt_from_its_normal_coordinates() {
    let (x1, x2, v1, v2) = (0.31, -0.07, 0.4, 0.9);
    let m = modes(&format!("{CHAIN}\ninit x1 = {x1}, x2 = {x2}, x1' = {v1}, x2' = {v2}\nmodes"));
    let d = m.decomposition;
    let mut q = [0.0; 2];
    let mut v = [0.0; 2];
    for (mode, a) in m.modes.modes.iter().zip(&d.amplitudes) {
        // η(0) = A cos φ and η'(0) = A ω sin φ.
        let (amplitude, phase) = (a.amplitude.expect("oscillates"), a.phase.expect("oscillates"));
        assert_close(amplitude * phase.cos(), a.coordinate, 1e-14, "A cos φ");
        assert_close(amplitude * mode.omega * phase.sin(), a.velocity, 1e-14, "A ω sin φ");
        for i in 0..2 {
            q[i] += mode.mass_normalized[i] * a.coordinate;
            v[i] += mode.mass_normalized[i] * a.velocity;
        }
    }
    for (found, want) in q.iter().chain(&v).zip([x1, x2, v1, v2]) {
        assert!((found - want).abs() < 1e-12, "{found} vs {want}");
    }
    assert!(d.unexplained.0 < 1e-12 && d.unexplained.1 < 1e-12);
}

#[test]
fn linearize_at_a_state_that_is_not_balanced_warns_with_the_residual() {
    // SymPy test_linearize_pendulum_lagrange_minimal: gravity along +x, the
    // bob at l(cos q1, sin q1); A = [[0, 1], [−g cos(q1)/l, 0]] at any q1.
    let (l, g, q1) = (2.0_f64, 9.8_f64, 0.7_f64);
    let r = linearized(&format!(
        "param l = {l}, m = 1, g = {g}
coord q1: angle
particle p mass m at l*(cos(q1), sin(q1))
gravity (g, 0)
linearize at q1 = {q1}, q1' = 0.3"
    ));
    assert_eq!(r.about, LinearizedAbout::State);
    assert!(!r.residual.balanced());
    assert_close(r.residual.largest, 1.0 * g * l * q1.sin(), 1e-12, "|F| = m g l sin q1");
    assert_matrix(&r.first_order, &[vec![0.0, 1.0], vec![-g * q1.cos() / l, 0.0]], 1e-12, "A (SymPy)");
    assert!(r.scale.is_none(), "no λ away from balance");
}

#[test]
fn accelerating_states_include_the_mass_matrix_derivative() {
    // A bead on a turning rod: L = ½m(r'² + r²φ'²) − ½k r², at r = a, r' = u,
    // φ' = w (not balanced): A is the Jacobian of r'' = r φ'² − k r/m and
    // φ'' = −2 r' φ'/r, whose ∂φ''/∂r = 2uw/a² needs ∂M/∂r · φ''.
    let (m, k, a, u, w) = (1.2_f64, 3.0_f64, 0.8_f64, 0.3_f64, 0.5_f64);
    let r = linearized(&format!(
        "param m = {m}, k = {k}
coord r, phi: angle
L = 1/2*m*(r'^2 + r^2*phi'^2) - 1/2*k*r^2
linearize at r = {a}, r' = {u}, phi' = {w}"
    ));
    let expected = vec![
        vec![0.0, 0.0, 1.0, 0.0],
        vec![0.0, 0.0, 0.0, 1.0],
        vec![w * w - k / m, 0.0, 0.0, 2.0 * a * w],
        vec![2.0 * u * w / (a * a), 0.0, -2.0 * w / a, -2.0 * u / a],
    ];
    assert_matrix(&r.first_order, &expected, 1e-12, "A");
    assert!(!r.residual.balanced());
}

#[test]
fn a_constrained_pendulum_is_linearized_on_its_manifold() {
    // SymPy test_linearize_pendulum_lagrange_nonminimal: Cartesian q1, q2
    // with q1² + q2² = l², gravity along +x, about (l, 0): A = [[0, 1], [−g/l, 0]].
    let (l, g) = (2.0_f64, 9.8_f64);
    let model = format!(
        "param l = {l}, m = 1, g = {g}
coord q1, q2
particle p mass m at (q1, q2)
gravity (g, 0)
constraint rod: q1^2 + q2^2 = l^2
init q1 = {l}"
    );
    for command in ["linearize", &format!("linearize at q1 = {l}, q2 = 0")] {
        let r = linearized(&format!("{model}\n{command}"));
        let z = r.directions.as_ref().expect("allowed directions");
        assert_eq!(z.len(), 2);
        assert!(z[0][0].abs() < 1e-12 && (z[1][0].abs() - 1.0).abs() < 1e-12, "Z = ±(0, 1): {z:?}");
        assert_matrix(&r.first_order, &[vec![0.0, 1.0], vec![-g / l, 0.0]], 1e-12, "A (SymPy)");
        assert!(r.residual.balanced());
    }
    // Moving through the bottom: linearized in state space, on the 2-D
    // manifold of (position, velocity) along the circle; not a steady state.
    let moving = linearized(&format!("{model}\nlinearize at q1 = {l}, q2' = 1"));
    assert!(moving.state_space && moving.mass.is_empty());
    assert_eq!(moving.first_order.len(), 2, "one position and one velocity along the circle");
    assert!(!moving.residual.balanced(), "the bob accelerates towards the pivot");
}

/// The rolling disc of examples/rolling_disk.mech (non-holonomic: two
/// velocity constraints), rolling upright in a straight line with spin W.
fn rolling_disc(w: f64) -> LinearizeReport {
    let example = std::fs::read_to_string("examples/rolling_disk.mech").expect("the example");
    let model: String = example
        .lines()
        .take_while(|line| !line.starts_with("init"))
        .collect::<Vec<_>>()
        .join("\n")
        .replace("W = 20", &format!("W = {w}"));
    linearized(&format!("{model}\nlinearize at theta = pi/2, psi' = -W, x' = R*W"))
}

#[test]
fn the_upright_rolling_disc_wobbles_above_its_critical_spin() {
    // Thin disc: the lean wobbles at Ω² = (12 W² − 4 g/R)/5; below the
    // critical spin W² = g/(3R) it falls, at it every eigenvalue is zero.
    let (g, radius) = (9.81_f64, 0.1_f64);
    let critical = (g / (3.0 * radius)).sqrt();
    for w in [20.0, 8.0] {
        let r = rolling_disc(w);
        assert!(r.state_space && r.residual.balanced(), "steady rolling: {:?}", r.residual);
        assert_eq!(r.first_order.len(), 8, "10 states, 2 velocity constraints");
        let omega2 = (12.0 * w * w - 4.0 * g / radius) / 5.0;
        assert_eq!(r.omega_squared.len(), 1, "{:?}", r.eigenvalues);
        assert!((r.omega_squared[0] - omega2).abs() < 1e-6 * omega2, "Ω² = {} vs {omega2}", r.omega_squared[0]);
        assert!(r.eigenvalues.iter().all(|&(re, _)| re.abs() < 1e-6), "purely imaginary or zero: {:?}", r.eigenvalues);
    }
    let at = rolling_disc(critical);
    let largest = at.eigenvalues.iter().fold(0.0_f64, |m, &(re, im)| m.max(re.hypot(im)));
    assert!(largest < 1e-3, "all eigenvalues vanish at the critical spin: {:?}", at.eigenvalues);
    let slow = rolling_disc(0.5 * critical);
    assert!(slow.eigenvalues.iter().any(|&(re, _)| re > 1.0), "a slow disc falls: {:?}", slow.eigenvalues);
    assert_eq!(slow.stability, mech::analysis::Stability::Unstable);
}

#[test]
fn a_rolling_disc_matches_sympy_steady_upright_rolling() {
    // SymPy test_linearize_rolling_disc_lagrange: yaw q1, lean q2, spin q3;
    // T of a disc of radius r about its contact point, V = −m g r cos q2 as
    // written there, about q = 0, q1' = q2' = 0, q3' = W.
    let (r0, g, w) = (0.7_f64, 9.81_f64, 0.8_f64);
    let r = linearized(&format!(
        "param r = {r0}, m = 1.3, g = {g}
coord q1: angle, q2: angle, q3: angle
let wx = q2'
let wy = q1'*sin(q2) + q3'
let wz = q1'*cos(q2)
T = 1/2*m*r^2*(wx^2 + wy^2) + 1/2*(m*r^2/4*wx^2 + m*r^2/2*wy^2 + m*r^2/4*wz^2)
V = -m*g*r*cos(q2)
linearize at q1 = 0, q2 = 0, q3 = 0, q3' = {w}"
    ));
    assert!(r.residual.balanced(), "steady rolling");
    let expected = vec![
        vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
        vec![0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
        vec![0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        vec![0.0, 0.0, 0.0, 0.0, -6.0 * w, 0.0],
        vec![0.0, -4.0 * g / (5.0 * r0), 0.0, 6.0 * w / 5.0, 0.0, 0.0],
        vec![0.0; 6],
    ];
    assert_matrix(&r.first_order, &expected, 1e-12, "A (SymPy)");
    assert!(r.gyroscopic.iter().flatten().any(|&x| x != 0.0), "spin couples yaw and lean");
}

#[test]
fn the_json_of_linearize_has_every_matrix() {
    let reports = run(&format!("{CHAIN}\nlinearize")).expect("runs");
    let json = mech::session::output::json::render(&reports[0]).expect("finite");
    for key in ["M", "K", "C", "G", "A", "eigenvalues", "omega_squared", "lambda", "scale", "q", "stability"] {
        assert!(json.get(key).is_some(), "no `{key}` in {json}");
    }
    assert_eq!(json["K"][0][1], -3.0);
    assert_eq!(json["scale"]["k"], 1);
    assert_eq!(json["about"]["equilibrium"], 1);
    assert_eq!(json["q'"]["x1'"], 0.0);
    let reports = run(&format!("{BLOCK_AND_PENDULUM}\nmodes full")).expect("runs");
    let json = mech::session::output::json::render(&reports[0]).expect("finite");
    assert_eq!(json["full"], true);
    assert!(json["modes"][0]["period"].is_null(), "a zero mode has no period");
    assert!(json["initial"]["amplitudes"][0]["amplitude"].is_null());
    assert!(json["initial"]["amplitudes"][1]["phase"].is_number());
}

#[test]
fn bad_linearize_arguments_are_located() {
    for (command, at) in [
        ("linearize at k = 1", "k"),
        ("linearize at z = 1", "z"),
        ("linearize at x1' = 1, w' = 2", "w"),
        ("linearize 3", "3"),
        ("linearize 0.5", "0.5"),
        ("modes 4 full", "4"),
    ] {
        let src = format!("{CHAIN}\n{command}");
        let (d, text) = errors(&src);
        let span = d.0[0].span.expect("located");
        assert_eq!(&src[span.range()], at, "{text}");
    }
}

#[test]
fn linearize_text_labels_rows_and_columns() {
    let reports = run(&format!("{CHAIN}\nlinearize")).expect("runs");
    let text = mech::session::output::text::render(&reports[0]);
    assert!(text.contains("linearized about equilibrium 1 (x1 = 0, x2 = 0)"), "{text}");
    assert!(text.contains("λ = ω² / (k/m): 1, 3"), "{text}");
    assert!(text.contains("x1  6   -3"), "{text}");
}

const CART_POLE: &str = "param M = 1.5, m = 0.4, l = 0.8, g = 9.81
coord x, theta: angle
input u
particle cart mass M at (x, 0)
particle bob mass m at (x + l*sin(theta), l*cos(theta))
gravity (0, -g)
force on x u";

#[test]
fn an_inverted_pendulum_on_a_cart_has_the_control_textbook_a_and_b() {
    // θ from the upward vertical, u the force on the cart: about the upright,
    // x'' = −(m g/M) θ + u/M and θ'' = (M + m) g/(M l) θ − u/(M l).
    let (big, m, l, g) = (1.5, 0.4, 0.8, 9.81);
    let r = linearized(&format!("{CART_POLE}\nlinearize at x = 0, theta = 0"));
    assert!(r.residual.balanced());
    assert_eq!(r.stability, Stability::Unstable);
    assert_eq!(r.inputs, vec!["u".to_string()]);
    let a = vec![
        vec![0.0, 0.0, 1.0, 0.0],
        vec![0.0, 0.0, 0.0, 1.0],
        vec![0.0, -m * g / big, 0.0, 0.0],
        vec![0.0, (big + m) * g / (big * l), 0.0, 0.0],
    ];
    assert_matrix(&r.first_order, &a, 1e-12, "A");
    assert_matrix(&r.input_forces, &[vec![1.0], vec![0.0]], 1e-14, "F_u");
    assert_matrix(&r.input_matrix, &[vec![0.0], vec![0.0], vec![1.0 / big], vec![-1.0 / (big * l)]], 1e-12, "B");
    let growth = r.eigenvalues.iter().fold(0.0_f64, |acc, &(re, _)| acc.max(re));
    assert_close(growth, ((big + m) * g / (big * l)).sqrt(), 1e-10, "the upright falls at √((M + m) g/(M l))");
    let json = mech::session::output::json::render(&Report::Linearize(r)).expect("finite");
    assert_eq!(json["inputs"][0], "u");
    assert!(json["B"].is_array() && json["F_u"].is_array());
}

#[test]
fn simulate_with_an_input_drives_the_model() {
    // x'' + (k/m) x = (F0/m) cos(w t) from rest: x = F0/(m(Ω² − w²)) (cos wt − cos Ωt).
    let (m, k, f0, w, t) = (1.3_f64, 4.0_f64, 0.5_f64, 1.1_f64, 3.0_f64);
    let model = format!(
        "param m = {m}, k = {k}, F0 = {f0}, w = {w}
coord x
input u
T = 1/2*m*x'^2
V = 1/2*k*x^2
force on x u"
    );
    let (session, _) =
        super::support::session_after(&format!("{model}\nsimulate {t} with u = F0*cos(w*t) rtol 1e-12 atol 1e-12"));
    let run = super::support::last_run(&session);
    let omega2 = k / m;
    let expected = f0 / (m * (omega2 - w * w)) * ((w * t).cos() - (omega2.sqrt() * t).cos());
    let trajectory = &run.outcome.trajectory;
    let end = trajectory.y[trajectory.y.len() - trajectory.dim];
    assert!((end - expected).abs() < 1e-9, "{end} vs {expected}");
    // Without `with`, u keeps its constant value (0 unless `set`): the oscillator stays at rest.
    let (session, _) = super::support::session_after(&format!("{model}\nsimulate {t} with u = F0\nsimulate {t}"));
    let trajectory = &super::support::last_run(&session).outcome.trajectory;
    assert_eq!(trajectory.y[trajectory.y.len() - trajectory.dim], 0.0);
    for (command, at) in [
        ("simulate 1 with k = 1", "k"),
        ("simulate 1 with u = x", "x"),
        ("simulate 1 with u = 1 canonical", "simulate 1 with u = 1 canonical"),
    ] {
        let src = format!("{model}\n{command}");
        let (d, text) = errors(&src);
        let span = d.0[0].span.expect("located");
        assert_eq!(&src[span.range()], at, "{text}");
    }
}

#[test]
fn gyroscopic_and_damped_modes_carry_the_initial_state_and_predict_the_motion() {
    // An oscillator seen from a frame turning at W, with light damping: the
    // equations are linear, so the modes' motions summed from the reported
    // amplitudes and phases are the motion itself, which a tight run gives.
    let src = "param m = 1.5, k = 6, W = 0.7, c = 0.2
coord x, y
L = 1/2*m*((x' - W*y)^2 + (y' + W*x)^2) - 1/2*k*(x^2 + y^2)
force on x -c*x'
force on y -c*y'
init x = 0.1, y = -0.03, x' = 0.02, y' = 0.05
modes
simulate 1.3 rtol 1e-12 atol 1e-12
print x at end
print y at end";
    let reports = run(src).expect("runs");
    let Report::Modes(modes) = &reports[0] else { panic!("{:?}", reports[0]) };
    let d = &modes.decomposition;
    assert!(d.complete(), "the modes carry the whole deviation: {:?}", d.unexplained);
    assert!(modes.modes.modes.iter().all(|m| m.damping_rate > 0.0), "damped");
    let t = 1.3;
    let mut predicted = [0.0; 2];
    for (mode, a) in modes.modes.modes.iter().zip(&d.amplitudes) {
        let (amplitude, phase) = (a.amplitude.expect("oscillates"), a.phase.expect("oscillates"));
        let angle = mode.omega * t - phase;
        for (i, p) in predicted.iter_mut().enumerate() {
            *p += amplitude
                * (-mode.damping_rate * t).exp()
                * (mode.shape[i] * angle.cos() - mode.quadrature[i] * angle.sin());
        }
    }
    for (real, c) in modes.modes.real_modes.iter().zip(&d.non_oscillating) {
        for (i, p) in predicted.iter_mut().enumerate() {
            *p += c * real.shape[i] * (real.exponent * t).exp();
        }
    }
    let value = |r: &Report| match r {
        Report::Print(mech::session::report::PrintReport { value: Some(v), .. }) => v[0],
        other => panic!("{other:?}"),
    };
    assert_close(predicted[0], value(&reports[2]), 1e-9, "x(1.3) from the modes");
    assert_close(predicted[1], value(&reports[3]), 1e-9, "y(1.3) from the modes");
    let text = mech::session::output::text::render(&reports[0]);
    assert!(text.contains("A e^(−γt) cos(ωt − φ)"), "{text}");
}

#[test]
fn expressions_read_on_a_driven_run_see_the_input_as_driven() {
    // After `simulate … with u = F0 cos(w t)`, u in `print` and `integral` is
    // the drive: u(2) = F0 cos(2w), and the work ∫u x' dt of the drive from
    // rest is the energy the oscillator has at the end.
    let (m, k, f0, w) = (1.3_f64, 4.0_f64, 0.5_f64, 1.1_f64);
    let src = format!(
        "param m = {m}, k = {k}, F0 = {f0}, w = {w}
coord x
input u
T = 1/2*m*x'^2
V = 1/2*k*x^2
force on x u
simulate 3 with u = F0*cos(w*t) rtol 1e-12 atol 1e-12
print u at t = 2
integral u*x'
print 1/2*m*x'^2 + 1/2*k*x^2"
    );
    let reports = run(&src).expect("runs");
    let value = |r: &Report| match r {
        Report::Print(mech::session::report::PrintReport { value: Some(v), .. }) => v[0],
        Report::Integral(i) => i.value,
        other => panic!("{other:?}"),
    };
    assert_close(value(&reports[1]), f0 * (2.0 * w).cos(), 1e-12, "u(2)");
    let energy = value(&reports[3]);
    assert!(energy > 0.01, "the drive did work: {energy}");
    assert_close(value(&reports[2]), energy, 1e-9, "work of the drive = energy gained");
}

#[test]
fn steady_precession_of_a_spherical_pendulum_is_gyroscopic() {
    // θ from the downward vertical, φ cyclic: about the cone θ0 with φ' = Ω,
    // Ω² = g/(l cos θ0): M = diag(m l², m l² sin²θ0), K_θθ = m g l sin²θ0/cos θ0,
    // G_θφ = −G_φθ = −2 m l² sin θ0 cos θ0 Ω, and ω² = Ω²(1 + 3 cos²θ0).
    let (m, l, g) = (0.9_f64, 1.3_f64, 9.81_f64);
    let r = linearized(&format!(
        "param m = {m}, l = {l}, g = {g}
coord theta: angle, phi: angle
particle bob mass m at l*(sin(theta)*cos(phi), sin(theta)*sin(phi), -cos(theta))
gravity (0, 0, -g)
init theta = 0.8, phi' = 4
equilibria
linearize"
    ));
    assert_eq!(r.cyclic, vec!["phi".to_string()]);
    let (theta, omega) = (r.q[0], r.v[1]);
    assert_close(omega * omega, g / (l * theta.cos()), 1e-10, "Ω² = g/(l cos θ0)");
    let (s, c) = theta.sin_cos();
    assert_matrix(&r.mass, &[vec![m * l * l, 0.0], vec![0.0, m * l * l * s * s]], 1e-12, "M");
    assert_matrix(&r.stiffness, &[vec![m * g * l * s * s / c, 0.0], vec![0.0, 0.0]], 1e-10, "K");
    let coupling = 2.0 * m * l * l * s * c * omega;
    assert_matrix(&r.gyroscopic, &[vec![0.0, -coupling], vec![coupling, 0.0]], 1e-10, "G");
    assert!(r.damping.iter().flatten().all(|x| x.abs() < 1e-12), "no damping");
    let oscillating = r.omega_squared.last().expect("an oscillation");
    assert_close(*oscillating, omega * omega * (1.0 + 3.0 * c * c), 1e-10, "ω² = Ω²(1 + 3cos²θ0)");
}

#[test]
fn mass_matrix_derivatives_and_input_jacobian_kernels_match_finite_differences() {
    use mech::analysis::{CompiledMechanics, MechanicalSystem};
    let system = super::support::derive(&format!("{CART_POLE}\ndissipation 1/2*0.3*theta'^2*u^2"));
    let params = system.model.parameter_values(&std::collections::HashMap::new());
    let mut mechanics = CompiledMechanics::compile(&system, params.clone(), vec![1.0; 2]).expect("compiles");
    let (q, v) = ([0.3, -0.7], [0.4, 1.1]);
    let n = 2;
    let mut derivatives = vec![0.0; n * n * n];
    assert!(mechanics.mass_matrix_derivatives(&q, &mut derivatives));
    let h = 1e-6;
    for c in 0..n {
        let (mut plus, mut minus) = (q, q);
        plus[c] += h;
        minus[c] -= h;
        let (mut m_plus, mut m_minus) = (vec![0.0; n * n], vec![0.0; n * n]);
        mechanics.mass_matrix(&plus, &mut m_plus);
        mechanics.mass_matrix(&minus, &mut m_minus);
        for ab in 0..n * n {
            let numeric = (m_plus[ab] - m_minus[ab]) / (2.0 * h);
            assert_close(derivatives[ab * n + c], numeric, 1e-7, "∂M/∂q");
        }
    }
    assert_eq!(mechanics.n_inputs(), 1);
    let mut input = vec![0.0; n];
    // At u = 0.2 the dissipation depends on u: F_theta = −0.3 θ' u², ∂/∂u = −0.6 θ' u.
    let u = system.model.param_index("u").expect("u");
    let mut with_u = params.clone();
    with_u[u] = 0.2;
    mechanics.set_values(with_u, vec![1.0; 2]);
    assert!(mechanics.input_jacobian(&q, &v, &mut input));
    assert_close(input[0], 1.0, 1e-14, "∂F_x/∂u");
    assert_close(input[1], -0.6 * v[1] * 0.2, 1e-14, "∂F_theta/∂u");
}
