//! Equilibria, stability, normal modes and steady motions of models written
//! in `.mech`, against closed forms and the reference frequencies of
//! tests/data/reference; the compiled analysis kernels against finite
//! differences; and the JSON of `mech equilibria` and `mech modes`.

use std::f64::consts::PI;

use mech::analysis::{CompiledMechanics, MechanicalSystem, ModeKind, SearchOptions, Stability, find_equilibria};
use mech::session::Report;
use mech::session::report::{EquilibriaReport, ModesReport};

use super::support::{assert_close, derive, errors, run};

/// The reports of a script whose commands are all `equilibria` or `modes`.
fn analyses(src: &str) -> Vec<Report> {
    run(src).unwrap_or_else(|e| panic!("the script fails:\n{e}"))
}

/// The one `equilibria` report of `model` followed by `command`.
fn equilibria_of(model: &str, command: &str) -> EquilibriaReport {
    match analyses(&format!("{model}\n{command}")).pop() {
        Some(Report::Equilibria(e)) => e,
        other => panic!("expected an equilibria report, got {other:?}"),
    }
}

/// The one `modes` report of `model` followed by `command`.
fn modes_of(model: &str, command: &str) -> ModesReport {
    match analyses(&format!("{model}\n{command}")).pop() {
        Some(Report::Modes(m)) => m,
        other => panic!("expected a modes report, got {other:?}"),
    }
}

/// The angular frequencies of a modes report.
fn omegas(m: &ModesReport) -> Vec<f64> {
    m.modes.modes.iter().map(|md| md.omega).collect()
}

/// The planar chain of n links (point masses m on massless rods l, angles from the downward vertical).
fn n_link(n: usize) -> String {
    let mut s = String::from("param m = 1, l = 1, g = 9.81\ncoord ");
    s += &(1..=n).map(|i| format!("theta{i}: angle")).collect::<Vec<_>>().join(", ");
    s += "\nlet r1 = l*(sin(theta1), -cos(theta1))\n";
    for i in 2..=n {
        s += &format!("let r{i} = r{} + l*(sin(theta{i}), -cos(theta{i}))\n", i - 1);
    }
    for i in 1..=n {
        s += &format!("particle bob{i} mass m at r{i}\n");
    }
    s + "gravity (0, -g)\n"
}

const PENDULUM: &str = "param m = 0.7, l = 2.5, g = 9.81
coord theta: angle
particle bob mass m at l*(sin(theta), -cos(theta))
gravity (0, -g)";

#[test]
fn simple_pendulum_hangs_stably_and_balances_unstably() {
    let e = equilibria_of(PENDULUM, "equilibria");
    let (g, l) = (9.81_f64, 2.5_f64);
    assert_eq!(e.points.len(), 2, "{e:?}");
    assert!(e.families.is_empty() && e.cyclic.is_empty());
    let bottom = &e.points[0].point;
    assert_eq!(bottom.q, vec![0.0]);
    assert_eq!(bottom.stability, Stability::Stable);
    assert_close(bottom.frequencies[0], (g / l).sqrt(), 1e-12, "ω at the bottom");
    let top = &e.points[1].point;
    assert_close(top.q[0], PI, 1e-12, "the top");
    assert_eq!(top.stability, Stability::Unstable);
    assert!(top.frequencies.is_empty());
    let growth = top.eigenvalues.iter().fold(0.0_f64, |acc, &(re, _)| acc.max(re));
    assert_close(growth, (g / l).sqrt(), 1e-12, "growth rate at the top");

    let m = modes_of(PENDULUM, "modes");
    assert_eq!(m.number, 1);
    assert_close(m.modes.modes[0].omega, (g / l).sqrt(), 1e-12, "ω");
    assert_close(m.modes.modes[0].period.expect("oscillates"), 2.0 * PI * (l / g).sqrt(), 1e-12, "period");
    assert_eq!(m.modes.modes[0].shape, vec![1.0]);
    // About the top, the mode is a growing direction, not an oscillation.
    let top_modes = modes_of(PENDULUM, "modes 2");
    assert!(top_modes.modes.modes.is_empty());
    assert_close(top_modes.modes.real_modes[0].exponent, (g / l).sqrt(), 1e-12, "exponent");
}

#[test]
fn double_pendulum_modes_and_slow_shape() {
    let (g, l) = (9.81_f64, 1.5_f64);
    let model = "param m = 1.3, l = 1.5, g = 9.81
        coord theta1: angle, theta2: angle
        let r1 = l*(sin(theta1), -cos(theta1))
        let r2 = r1 + l*(sin(theta2), -cos(theta2))
        particle bob1 mass m at r1
        particle bob2 mass m at r2
        gravity (0, -g)";
    let m = modes_of(model, "modes");
    let expected = [(g / l * (2.0 - 2f64.sqrt())).sqrt(), (g / l * (2.0 + 2f64.sqrt())).sqrt()];
    for (w, x) in omegas(&m).iter().zip(expected) {
        assert_close(*w, x, 1e-12, "ω");
    }
    let slow = &m.modes.modes[0].shape;
    assert_close(slow[0], 1.0 / 2f64.sqrt(), 1e-12, "slow shape θ1");
    assert_eq!(slow[1], 1.0);
    let fast = &m.modes.modes[1].shape;
    assert_close(fast[0], -1.0 / 2f64.sqrt(), 1e-12, "fast shape θ1");
    // All four combinations of hanging and inverted rods, only the first stable.
    let e = equilibria_of(model, "equilibria");
    assert_eq!(e.points.len(), 4);
    assert_eq!(e.points.iter().filter(|p| p.point.stability == Stability::Stable).count(), 1);
}

#[test]
fn n_link_pendulum_matches_the_reference_frequencies() {
    let text = std::fs::read_to_string("tests/data/reference/reference_modes.json").expect("reference file");
    let reference: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    for n in [2usize, 3, 5] {
        let expected: Vec<f64> = reference["omega"][n.to_string()]
            .as_array()
            .expect("frequencies")
            .iter()
            .map(|x| x.as_f64().expect("number"))
            .collect();
        let reports = analyses(&format!("{}\nequilibria\nmodes", n_link(n)));
        let [Report::Equilibria(e), Report::Modes(m)] = reports.as_slice() else { panic!("two reports") };
        let hanging = &e.points[0].point;
        assert_eq!(hanging.q, vec![0.0; n]);
        assert_eq!(hanging.stability, Stability::Stable);
        assert_eq!(omegas(m).len(), n);
        for k in 0..n {
            assert_close(omegas(m)[k], expected[k], 1e-9, &format!("{n}-link mode {k}"));
            assert_close(hanging.frequencies[k], expected[k], 1e-9, &format!("{n}-link equilibrium ω {k}"));
        }
    }
}

#[test]
fn two_equal_masses_between_walls_with_three_springs() {
    let (m, k) = (2.0_f64, 3.0_f64);
    let model = "param m = 2, k = 3
        coord x1, x2
        T = 1/2*m*(x1'^2 + x2'^2)
        V = 1/2*k*(x1^2 + (x2 - x1)^2 + x2^2)";
    let e = equilibria_of(model, "equilibria");
    assert_eq!(e.points.len(), 1);
    assert_eq!(e.points[0].point.q, vec![0.0, 0.0]);
    let modes = modes_of(model, "modes");
    let w = omegas(&modes);
    assert_close(w[0] * w[0], k / m, 1e-12, "in phase");
    assert_close(w[1] * w[1], 3.0 * k / m, 1e-12, "out of phase");
    assert_eq!(modes.modes.modes[0].shape, vec![1.0, 1.0]);
    let out_of_phase = &modes.modes.modes[1].shape;
    assert_close(out_of_phase[0] + out_of_phase[1], 0.0, 1e-12, "out-of-phase shape");
}

/// A bead on a hoop of radius a turning at rate w about its vertical diameter.
fn hoop(w: f64) -> String {
    format!(
        "param m = 0.3, a = 0.5, w = {w}, g = 9.81
         coord theta: angle
         let phi = w*t
         particle bead mass m at a*(sin(theta)*cos(phi), sin(theta)*sin(phi), -cos(theta))
         gravity (0, 0, -g)"
    )
}

#[test]
fn bead_on_a_slowly_spinning_hoop_rests_at_the_bottom() {
    let (a, g, w) = (0.5_f64, 9.81_f64, 3.0_f64);
    assert!(w * w < g / a);
    let e = equilibria_of(&hoop(w), "equilibria");
    assert_eq!(e.points.len(), 2, "only the bottom and the top");
    let bottom = &e.points[0].point;
    assert_eq!((bottom.q[0], bottom.stability), (0.0, Stability::Stable));
    assert_close(bottom.frequencies[0].powi(2), g / a - w * w, 1e-12, "Ω² = g/a − w²");
    assert_eq!(e.points[1].point.stability, Stability::Unstable);
}

#[test]
fn bead_on_a_fast_spinning_hoop_rides_up_the_side() {
    let (a, g, w) = (0.5_f64, 9.81_f64, 8.0_f64);
    assert!(w * w > g / a);
    let e = equilibria_of(&hoop(w), "equilibria");
    let theta0 = (g / (a * w * w)).acos();
    let stable: Vec<_> = e.points.iter().filter(|p| p.point.stability == Stability::Stable).collect();
    assert_eq!(stable.len(), 2, "±θ0: {e:?}");
    for p in &stable {
        assert_close(p.point.q[0].abs(), theta0, 1e-10, "cos θ0 = g/(a w²)");
        assert_close(p.point.frequencies[0], w * theta0.sin(), 1e-10, "Ω = w sin θ0");
    }
    let bottom = e.points.iter().find(|p| p.point.q[0] == 0.0).expect("the bottom");
    assert_eq!(bottom.point.stability, Stability::Unstable);
    let growth = bottom.point.eigenvalues.iter().fold(0.0_f64, |acc, &(re, _)| acc.max(re));
    assert_close(growth * growth, w * w - g / a, 1e-10, "growth at the bottom");
}

const SPHERICAL: &str = "param m = 1.2, l = 0.8, g = 9.81
coord theta: angle, phi: angle
particle bob mass m at l*(sin(theta)*cos(phi), sin(theta)*sin(phi), -cos(theta))
gravity (0, 0, -g)";

#[test]
fn spherical_pendulum_turning_steadily_is_a_conical_pendulum() {
    let (m, l, g, theta0) = (1.2_f64, 0.8_f64, 9.81_f64, 0.7_f64);
    let rate = (g / (l * theta0.cos())).sqrt();
    let model = format!("{SPHERICAL}\ninit theta = 0.7, phi' = sqrt(g/(l*cos(0.7)))");
    let e = equilibria_of(&model, "equilibria");
    assert_eq!(e.cyclic, vec!["phi".to_string()]);
    assert_eq!(e.coordinates, vec!["theta".to_string()]);
    let p_phi = m * l * l * theta0.sin().powi(2) * rate;
    assert_close(e.momenta[0], p_phi, 1e-12, "p_phi from init");
    // The cone at ±θ0 (the same cone: θ → −θ, φ → φ + π), nothing else.
    assert_eq!(e.points.len(), 2, "{e:?}");
    for row in &e.points {
        let p = &row.point;
        assert_close(p.q[0].abs(), theta0, 1e-10, "θ0");
        assert_eq!(p.stability, Stability::Stable);
        assert_close(row.velocities[0], rate, 1e-10, "φ'² = g/(l cos θ0)");
        let omega2 = rate * rate * (1.0 + 3.0 * theta0.cos().powi(2));
        assert_close(p.frequencies[0].powi(2), omega2, 1e-10, "Ω² = φ'²(1 + 3cos²θ0)");
    }
    let modes = modes_of(&model, "modes 2");
    assert_close(modes.modes.equilibrium[0], theta0, 1e-10, "modes about +θ0");
    assert_close(modes.velocities[0], rate, 1e-10, "its φ'");

    // A given momentum: the cone where p = m l² sin²θ φ' and φ'² = g/(l cos θ).
    let e = equilibria_of(&model, "equilibria p_phi = 0.25");
    assert_eq!(e.momenta, vec![0.25]);
    let row = e.points.iter().find(|r| r.point.q[0] > 0.0).expect("a cone");
    let (theta, phi_rate) = (row.point.q[0], row.velocities[0]);
    assert_close(m * l * l * theta.sin().powi(2) * phi_rate, 0.25, 1e-10, "p_phi");
    assert_close(phi_rate * phi_rate, g / (l * theta.cos()), 1e-9, "φ'²");
}

#[test]
fn spherical_pendulum_without_spin_reduces_to_the_plane_pendulum() {
    let (l, g) = (0.8_f64, 9.81_f64);
    let e = equilibria_of(SPHERICAL, "equilibria");
    assert_eq!(e.momenta, vec![0.0]);
    assert_eq!(e.points.len(), 2, "{e:?}");
    assert_eq!(e.points[0].point.q, vec![0.0]);
    assert_eq!(e.points[0].velocities, vec![0.0]);
    assert_close(e.points[0].point.frequencies[0], (g / l).sqrt(), 1e-12, "ω");
    assert_eq!(e.points[1].point.stability, Stability::Unstable);
}

#[test]
fn circular_orbits_of_central_forces() {
    // Kepler: V = −k/r. With p = m r² φ', the circle r0 = p²/(m k) and Ω = φ'.
    let (m, k) = (1.5_f64, 2.0_f64);
    let kepler = "param m = 1.5, k = 2
        coord r, phi: angle
        L = 1/2*m*(r'^2 + r^2*phi'^2) + k/r
        init r = 2, phi' = 0.3";
    let p = m * 4.0 * 0.3;
    let e = equilibria_of(kepler, "equilibria");
    assert_close(e.momenta[0], p, 1e-12, "p_phi");
    assert_eq!(e.points.len(), 1, "{e:?}");
    let row = &e.points[0];
    let r0 = p * p / (m * k);
    assert_close(row.point.q[0], r0, 1e-10, "r0");
    let rate = p / (m * r0 * r0);
    assert_close(row.velocities[0], rate, 1e-10, "φ'");
    assert_eq!(row.point.stability, Stability::Stable);
    assert_close(row.point.frequencies[0], rate, 1e-9, "the radial frequency equals the orbital one");

    // A spring to the centre: V = k r²/2, r0⁴ = p²/(m k) and the radial frequency is 2φ'.
    let spring = "param m = 1.5, k = 2
        coord r, phi: angle
        L = 1/2*m*(r'^2 + r^2*phi'^2) - 1/2*k*r^2";
    let e = equilibria_of(spring, "equilibria p_phi = 3, r in 0..5");
    let positive: Vec<_> = e.points.iter().filter(|row| row.point.q[0] > 0.0).collect();
    assert_eq!(positive.len(), 1, "{e:?}");
    let r0 = (9.0 / (m * k)).powf(0.25);
    assert_close(positive[0].point.q[0], r0, 1e-10, "r0");
    let rate = 3.0 / (m * r0 * r0);
    assert_close(positive[0].velocities[0], rate, 1e-10, "φ' = √(k/m)");
    assert_close(positive[0].point.frequencies[0], 2.0 * rate, 1e-9, "Ω = 2φ'");
}

#[test]
fn repeated_and_zero_frequencies_are_reported_as_such() {
    // The isotropic oscillator: one frequency, a two-dimensional family of modes.
    let iso = modes_of(
        "param m = 2, k = 8
         coord x, y
         L = 1/2*m*(x'^2 + y'^2) - 1/2*k*(x^2 + y^2)",
        "modes",
    );
    for w in omegas(&iso) {
        assert_close(w, 2.0, 1e-12, "ω = √(k/m)");
    }
    assert_eq!(omegas(&iso).len(), 2);
    assert!(iso.modes.modes.iter().all(|md| md.family == Some(0)));
    // Two masses joined by a spring, free to slide: a line of equilibria and a free translation.
    let free = "param m = 1, k = 2
        coord x1, x2
        L = 1/2*m*(x1'^2 + x2'^2) - 1/2*k*(x1 - x2)^2";
    let e = equilibria_of(free, "equilibria");
    assert!(e.points.is_empty(), "{e:?}");
    assert_eq!(e.families.len(), 1);
    assert_eq!(e.families[0].branch.free_coords, vec![0, 1]);
    let tangent = &e.families[0].branch.tangent;
    assert_eq!(tangent.len(), 1, "a one-parameter family");
    assert_close(tangent[0][0], 1.0, 1e-12, "along x1 = x2");
    assert_close(tangent[0][1], 1.0, 1e-12, "along x1 = x2");
    let modes = modes_of(free, "modes");
    assert!(modes.on_family);
    assert_eq!(modes.modes.modes[0].kind, ModeKind::ZeroFrequency);
    assert_eq!(modes.modes.modes[0].period, None);
    assert_close(modes.modes.modes[1].omega, 2.0, 1e-12, "ω² = 2k/m");
}

#[test]
fn two_lines_of_minima_with_a_maximum_between_stay_two_families() {
    // V = (x² − 1)²(1 + y²): minima along x = ±1 (any y), with the same
    // frequency √8 at y = 0, and a maximum at the origin between them:
    // no path of equilibria joins the lines, so they are not one family.
    let e =
        equilibria_of("coord x, y\nL = 1/2*(x'^2 + y'^2) - (x^2 - 1)^2*(1 + y^2)", "equilibria x in -2..2, y in -1..1");
    assert_eq!(e.points.len(), 1, "{e:?}");
    let mut lines: Vec<f64> = e.families.iter().map(|f| f.branch.representative.q[0]).collect();
    lines.sort_by(f64::total_cmp);
    assert_eq!(lines.len(), 2, "{e:?}");
    assert_close(lines[0], -1.0, 1e-9, "x = −1");
    assert_close(lines[1], 1.0, 1e-9, "x = 1");
    for f in &e.families {
        assert_close(f.branch.representative.frequencies[0], 8f64.sqrt(), 1e-9, "ω across the line");
    }
}

#[test]
fn a_ring_of_minima_is_one_curved_family() {
    // The "Mexican hat" V = (x² + y² − 1)²: a maximum at the origin and a ring of minima at r = 1,
    // across which ω² = V''(1)/m = 8.
    let e = equilibria_of(
        "param m = 1
         coord x, y
         L = 1/2*m*(x'^2 + y'^2) - (x^2 + y^2 - 1)^2",
        "equilibria",
    );
    assert_eq!(e.points.len(), 1, "{e:?}");
    assert_eq!((e.points[0].point.q.clone(), e.points[0].point.stability), (vec![0.0, 0.0], Stability::Unstable));
    assert_eq!(e.families.len(), 1, "{e:?}");
    let ring = &e.families[0].branch;
    let radius = |p: &[f64]| p[0].hypot(p[1]);
    assert_close(radius(&ring.representative.q), 1.0, 1e-9, "on the ring");
    // Judged across the ring (moving round it costs nothing): stable.
    assert_eq!(ring.representative.stability, Stability::Stable);
    assert_close(ring.representative.frequencies[0], 8f64.sqrt(), 1e-9, "ω across the ring");
    let curve = ring.curve.as_ref().expect("traced");
    assert!(curve.closed);
    assert!((50..=80).contains(&curve.points.len()), "about 2π/0.1 points: {}", curve.points.len());
    assert!(curve.points.iter().all(|p| (radius(p) - 1.0).abs() < 1e-9));
}

#[test]
fn damped_and_gyroscopic_equilibria_are_classified_from_the_first_order_system() {
    let damped = modes_of(
        "param m = 1, k = 4, c = 0.4
         coord x
         L = 1/2*m*x'^2 - 1/2*k*x^2
         dissipation 1/2*c*x'^2",
        "modes",
    );
    assert_close(damped.modes.modes[0].damping_rate, 0.2, 1e-12, "γ = c/2m");
    assert_close(damped.modes.modes[0].omega, (4.0_f64 - 0.04).sqrt(), 1e-12, "ω_d");
    // A charge in a magnetic field B, bound by a spring: ω = √(k/m + (qB/2m)²) ∓ qB/2m.
    let e = equilibria_of(
        "param m = 1, q = 1, B = 2, k = 1
         coord x, y
         L = 1/2*m*(x'^2 + y'^2) + 1/2*q*B*(x*y' - y*x') - 1/2*k*(x^2 + y^2)",
        "equilibria",
    );
    assert_eq!(e.points[0].point.stability, Stability::Stable);
    assert_close(e.points[0].point.frequencies[0], 2f64.sqrt() - 1.0, 1e-10, "slow circle");
    assert_close(e.points[0].point.frequencies[1], 2f64.sqrt() + 1.0, 1e-10, "fast circle");
}

#[test]
fn a_uniform_field_has_no_equilibrium() {
    let e = equilibria_of("param m = 1, g = 9.81\ncoord y\nL = 1/2*m*y'^2 - m*g*y", "equilibria");
    assert!(e.points.is_empty() && e.families.is_empty() && e.singular.is_empty());
    let (d, _) = errors("param m = 1, g = 9.81\ncoord y\nL = 1/2*m*y'^2 - m*g*y\nmodes");
    assert!(d.0[0].hints.iter().any(|h| h.contains("equilibria")), "{d:?}");
}

#[test]
fn an_explicitly_driven_model_has_no_equilibria() {
    let src = "param m = 1, k = 1, F0 = 1, w = 2
        coord x
        L = 1/2*m*x'^2 - 1/2*k*x^2 + F0*x*cos(w*t)
        equilibria";
    let (d, _) = errors(src);
    let diagnostic = &d.0[0];
    let span = diagnostic.span.expect("located");
    assert_eq!(&src[span.range()], "equilibria");
    assert!(diagnostic.hints.iter().any(|h| h.contains("simulate")), "{diagnostic:?}");
    assert_eq!(diagnostic.labels.len(), 1, "points at the Lagrangian");
}

#[test]
fn bad_equilibria_arguments_are_located() {
    let model = format!("{SPHERICAL}\n");
    for (command, at) in [
        ("equilibria p_theta = 1", "p_theta"),
        ("equilibria phi in 0..1", "phi"),
        ("equilibria psi in 0..1", "psi"),
        ("equilibria theta in 1..0", "1..0"),
        ("modes 7", "7"),
    ] {
        let src = format!("{model}{command}");
        let (d, text) = errors(&src);
        let span = d.0[0].span.expect("located");
        assert_eq!(&src[span.range()], at, "{text}");
    }
}

#[test]
fn compiled_kernels_match_finite_differences() {
    // Gyroscopic, damped, forced and written with t although autonomous.
    let system = derive(
        "param m = 1.1, k = 2, c = 0.3, b = 0.7, w = 1.3
         coord x, y
         let s = w*t
         L = 1/2*m*(x'^2 + y'^2) + b*(x*y' - y*x')*(cos(s)^2 + sin(s)^2) - 1/2*k*(x^2 + x^4 + y^2)
         force on x -c*x'*y'
         force on y b*x*(1 + x'^2)
         dissipation 1/2*c*(x'^2 + x'*y' + y'^2)",
    );
    assert!(system.autonomous);
    let params = system.model.parameter_values(&Default::default());
    let mut compiled = CompiledMechanics::compile(&system, params, vec![1.0, 1.0]).expect("compiles");
    let n = 2;
    for (q, qd) in [([0.3, -0.2], [0.0, 0.0]), ([0.1, 0.5], [0.4, -0.7]), ([-0.6, 0.2], [1e-300, 0.0])] {
        let (mut dfdq, mut dfdqd) = (vec![0.0; n * n], vec![0.0; n * n]);
        compiled.forcing_jacobians(&q, &qd, &mut dfdq, &mut dfdqd);
        // The kernels at rest (used at q' = 0) agree with the general ones next to rest.
        let (mut at_rest, mut near_rest) = (vec![0.0; n], vec![0.0; n]);
        compiled.forcing(&q, &[0.0, 0.0], &mut at_rest);
        compiled.forcing(&q, &[1e-300, 0.0], &mut near_rest);
        for a in 0..n {
            assert_close(at_rest[a], near_rest[a], 1e-14, "F at rest");
        }
        let h = 1e-6;
        for b in 0..n {
            let (mut plus, mut minus) = (vec![0.0; n], vec![0.0; n]);
            let (mut qp, mut qm) = (q, q);
            qp[b] += h;
            qm[b] -= h;
            compiled.forcing(&qp, &qd, &mut plus);
            compiled.forcing(&qm, &qd, &mut minus);
            for a in 0..n {
                assert_close(dfdq[a * n + b], (plus[a] - minus[a]) / (2.0 * h), 1e-8, "∂F/∂q");
            }
            let (mut vp, mut vm) = (qd, qd);
            vp[b] += h;
            vm[b] -= h;
            compiled.forcing(&q, &vp, &mut plus);
            compiled.forcing(&q, &vm, &mut minus);
            for a in 0..n {
                assert_close(dfdqd[a * n + b], (plus[a] - minus[a]) / (2.0 * h), 1e-8, "∂F/∂q'");
            }
        }
    }
    // The mass matrix at rest.
    let mut mass = vec![0.0; n * n];
    compiled.mass_matrix(&[0.2, 0.1], &mut mass);
    assert_eq!(mass, vec![1.1, 0.0, 0.0, 1.1]);
}

mod cli {
    //! `mech equilibria` and `mech modes` on the command line.

    use std::process::Command;

    fn mech_json(args: &[&str]) -> serde_json::Value {
        let out = Command::new(env!("CARGO_BIN_EXE_mech")).args(args).env("NO_COLOR", "1").output().expect("runs");
        assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice(&out.stdout).expect("one JSON document")
    }

    fn temp_file(name: &str, contents: &str) -> String {
        let dir = std::env::temp_dir().join(format!("mech-analysis-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join(name);
        std::fs::write(&path, contents).expect("write");
        path.display().to_string()
    }

    #[test]
    fn equilibria_json_follows_the_spec() {
        let v = mech_json(&["equilibria", "examples/double_pendulum.mech", "--json"]);
        let list = v["equilibria"].as_array().expect("a list");
        assert_eq!(list.len(), 4);
        let first = &list[0];
        assert_eq!(first["q"], serde_json::json!({"theta1": 0.0, "theta2": 0.0}));
        assert_eq!(first["stability"], "stable");
        let eigenvalues = first["eigenvalues"].as_array().expect("eigenvalues");
        assert_eq!(eigenvalues.len(), 4);
        assert!(eigenvalues.iter().all(|e| e.as_array().is_some_and(|pair| pair.len() == 2)));
        assert_eq!(first["frequencies"].as_array().map(Vec::len), Some(2));
        assert!(first.get("momenta").is_none() && first.get("velocities").is_none());
        assert!(list[1..].iter().all(|e| e["stability"] == "unstable"));
    }

    #[test]
    fn modes_json_follows_the_spec() {
        let v = mech_json(&["modes", "examples/double_pendulum.mech", "--json"]);
        assert_eq!(v["equilibrium"], serde_json::json!({"theta1": 0.0, "theta2": 0.0}));
        let modes = v["modes"].as_array().expect("modes");
        assert_eq!(modes.len(), 2);
        let omega = modes[0]["omega"].as_f64().expect("omega");
        let expected = (9.81 * (2.0 - 2f64.sqrt())).sqrt();
        assert!((omega - expected).abs() < 1e-12, "{omega}");
        let frequency = modes[0]["frequency"].as_f64().expect("frequency");
        let period = modes[0]["period"].as_f64().expect("period");
        assert!((frequency * 2.0 * std::f64::consts::PI - omega).abs() < 1e-12);
        assert!((period * frequency - 1.0).abs() < 1e-12);
        assert_eq!(modes[0]["shape"]["theta2"], 1.0);
        assert!((modes[0]["shape"]["theta1"].as_f64().expect("shape") - 0.5f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn steady_motions_carry_momenta_and_velocities() {
        let v = mech_json(&["equilibria", "examples/conical_pendulum.mech", "--json"]);
        let first = &v["equilibria"][0];
        assert!(first["q"]["theta"].is_number() && first["q"].get("phi").is_none());
        assert!(first["momenta"]["p_phi"].is_number());
        let rate = first["velocities"]["phi'"].as_f64().expect("phi'");
        assert!((rate - (2.0f64 * 9.81).sqrt()).abs() < 1e-10, "{rate}");
        let modes = mech_json(&["modes", "examples/conical_pendulum.mech", "--json"]);
        assert!(modes["velocities"]["phi'"].is_number());
    }

    #[test]
    fn set_changes_the_parameters_of_the_analysis() {
        let v = mech_json(&["modes", "examples/pendulum.mech", "--set", "g=1.62", "--json"]);
        let omega = v["modes"][0]["omega"].as_f64().expect("omega");
        assert!((omega - 1.62f64.sqrt()).abs() < 1e-12, "{omega}");
    }

    #[test]
    fn no_equilibrium_is_an_empty_list() {
        let path = temp_file("falling.mech", "param m = 1, g = 9.81\ncoord y\nL = 1/2*m*y'^2 - m*g*y\n");
        assert_eq!(mech_json(&["equilibria", &path, "--json"]), serde_json::json!({"equilibria": []}));
    }

    #[test]
    fn a_driven_model_exits_1_with_a_location() {
        let path = temp_file("driven.mech", "param w = 2\ncoord x\nL = 1/2*x'^2 - 1/2*x^2 + x*cos(w*t)\n");
        let out = Command::new(env!("CARGO_BIN_EXE_mech")).args(["equilibria", &path]).output().expect("runs");
        assert_eq!(out.status.code(), Some(1));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(&format!("{path}:3:1")), "{err}");
    }
}

#[test]
fn a_steady_motion_at_the_euler_angle_singularity_is_listed_apart_not_as_a_motion() {
    // The heavy top searched over every tilt: θ = 0 (where φ and ψ turn about
    // one axis) gives no cyclic velocities that carry the held momenta.
    let src = std::fs::read_to_string("examples/heavy_top.mech").expect("example exists");
    let model: String = src.lines().take_while(|l| !l.starts_with("conserved")).map(|l| format!("{l}\n")).collect();
    let e = equilibria_of(&model, "equilibria");
    let theta0 = PI / 3.0;
    assert_eq!(e.points.len(), 2, "{e:?}");
    for (row, expected) in e.points.iter().zip([-theta0, theta0]) {
        assert_close(row.point.q[0], expected, 1e-9, "steady tilt");
        assert_eq!(row.point.stability, Stability::Stable);
    }
    assert_eq!(e.singular.len(), 1, "{e:?}");
    assert!(e.singular[0][0].abs() < 1e-6, "{:?}", e.singular);
}

#[test]
fn the_search_finds_the_same_points_on_one_core_and_on_several() {
    // The starts are refined on every core and recorded in start order
    // (ARCHITECTURE.md): the set must not depend on the number of threads,
    // bit for bit — for many isolated points (the 6-link chain, 2⁶
    // equilibria, more than the starts reach), for a ring of minima with an
    // isolated maximum, and for a degenerate point (x⁴).
    let models = [
        n_link(6),
        "param m = 1\ncoord x, y\nL = 1/2*m*(x'^2 + y'^2) - (x^2 + y^2 - 1)^2".to_string(),
        "coord x, y\nL = 1/2*(x'^2 + y'^2) - x^4 - (y^2 - 1)^2".to_string(),
    ];
    for model in &models {
        let system = derive(model);
        let params = system.model.parameter_values(&Default::default());
        let scales = vec![1.0; system.n_coords()];
        let search = |threads: usize| {
            let mut compiled = CompiledMechanics::compile(&system, params.clone(), scales.clone()).expect("compiles");
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("a pool");
            pool.install(|| find_equilibria(&mut compiled, &SearchOptions::default())).expect("searches")
        };
        let (one, two) = (search(1), search(2));
        assert!(!one.points.is_empty(), "{model}");
        assert_eq!(one, two, "{model}");
        // Two threads do take the parallel path: the compiled system can be copied.
        let compiled = CompiledMechanics::compile(&system, params.clone(), scales.clone()).expect("compiles");
        assert!(compiled.fork_at_rest().is_some());
    }
}
