//! Rigid bodies oriented by unit quaternions (SPEC §9, `body … rotation q`),
//! checked against the closed forms of rigid-body motion: the free
//! symmetric top's two precessions, the tennis racket's flip period from the
//! complete elliptic integral, the sleeping top's threshold I₃²W² = 4 I₁ M g ℓ
//! in a frame turning with it, |q| = 1 kept to round-off over 10⁴ spin
//! periods, agreement with the z-x-z Euler form, no singular point at θ = 0,
//! and located errors for every bad input.

use mech::Report;
use mech::analysis::{Equilibrium, Stability};
use mech::engine::report::EquilibriaReport;

use super::support::{
    assert_close, elliptic_k, equilibria_report, errors, last_run, printed_vectors, run, session_after,
};

/// ω in body axes from (q, q'): vec(2 q̄ ⊗ q') / |q|².
fn body_omega(q: &[f64], v: &[f64]) -> [f64; 3] {
    let [w, x, y, z] = [q[0], q[1], q[2], q[3]];
    let [dw, dx, dy, dz] = [v[0], v[1], v[2], v[3]];
    let n = w * w + x * x + y * y + z * z;
    [
        2.0 * (w * dx - x * dw - y * dz + z * dy) / n,
        2.0 * (w * dy - y * dw - z * dx + x * dz) / n,
        2.0 * (w * dz - z * dw - x * dy + y * dx) / n,
    ]
}

/// The body's third axis in space axes, the third column of R(q) / |q|².
fn symmetry_axis(q: &[f64]) -> [f64; 3] {
    let [w, x, y, z] = [q[0], q[1], q[2], q[3]];
    let n = w * w + x * x + y * y + z * z;
    [2.0 * (x * z + w * y) / n, 2.0 * (y * z - w * x) / n, (w * w - x * x - y * y + z * z) / n]
}

/// `v` turned by `angle` about the unit axis `k` (Rodrigues).
fn turned(v: [f64; 3], k: [f64; 3], angle: f64) -> [f64; 3] {
    let (c, s) = (angle.cos(), angle.sin());
    let kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
    let cross = [k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]];
    [0, 1, 2].map(|i| v[i] * c + cross[i] * s + k[i] * kv * (1.0 - c))
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    norm([a[0] - b[0], a[1] - b[1], a[2] - b[2]])
}

/// The points and the families' representatives of a report, as listed.
fn listed(report: &EquilibriaReport) -> Vec<Equilibrium> {
    let points = report.points.iter().map(|p| p.point.clone());
    points.chain(report.families.iter().map(|f| f.branch.representative.clone())).collect()
}

#[test]
fn the_free_symmetric_top_precesses_at_both_closed_form_rates() {
    let (i1, i3) = (1.2f64, 2.1f64);
    let src = "param I1 = 1.2, I3 = 2.1
body top mass 1 at (0, 0, 0) inertia (I1, I1, I3) rotation q
init top.omega = (0.4, -0.3, 3), top.orientation = euler_zxz(0.3, 0.7, -0.2)
simulate 20 rtol 1e-13 atol 1e-13
print top.omega at end
";
    let (session, reports) = session_after(src);
    let traj = &last_run(&session).outcome.trajectory;
    let first = traj.state(0);
    let omega0 = body_omega(&first[..4], &first[4..]);
    assert_close(omega0[0], 0.4, 1e-14, "ω1 as given");
    assert_close(omega0[2], 3.0, 1e-14, "ω3 as given");
    // In body axes, ω turns about e3 at Ω = (I3 − I1)/I1 ω3.
    let big_omega = (i3 - i1) / i1 * 3.0;
    // In space, L is fixed and the symmetry axis turns about it at |L|/I1.
    let axis0 = symmetry_axis(&first[..4]);
    let l_body = [i1 * 0.4, i1 * -0.3, i3 * 3.0];
    let l_norm = norm(l_body);
    let mut worst_body = 0.0f64;
    let mut worst_space = 0.0f64;
    // L in space from the first sample: R(q) (I ω_b), with R's columns from q.
    let q = &first[..4];
    let [w, x, y, z] = [q[0], q[1], q[2], q[3]];
    let r = [
        [w * w + x * x - y * y - z * z, 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), w * w - x * x + y * y - z * z, 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), w * w - x * x - y * y + z * z],
    ];
    let l = [0, 1, 2].map(|i| (0..3).map(|j| r[i][j] * l_body[j]).sum::<f64>());
    let l_hat = l.map(|c| c / l_norm);
    for (k, &t) in traj.t.iter().enumerate() {
        let s = traj.state(k);
        let omega = body_omega(&s[..4], &s[4..]);
        let expected = [
            0.4 * (big_omega * t).cos() + 0.3 * (big_omega * t).sin(),
            0.4 * (big_omega * t).sin() - 0.3 * (big_omega * t).cos(),
            3.0,
        ];
        worst_body = worst_body.max(distance(omega, expected) / norm(expected));
        let axis = symmetry_axis(&s[..4]);
        worst_space = worst_space.max(distance(axis, turned(axis0, l_hat, l_norm / i1 * t)));
    }
    assert!(traj.t.len() > 50, "a run of many samples");
    assert!(worst_body <= 1e-8, "ω in body axes against the closed form: {worst_body:e}");
    assert!(worst_space <= 1e-8, "the symmetry axis against its precession about L: {worst_space:e}");
    // `top.omega` prints the same ω as the state gives.
    let end = traj.state(traj.len() - 1);
    let omega_end = body_omega(&end[..4], &end[4..]);
    let printed = printed_vectors(&reports);
    for i in 0..3 {
        assert_close(printed[0][i], omega_end[i], 1e-12, "top.omega");
    }
}

#[test]
fn the_tennis_racket_flips_with_the_period_of_the_elliptic_integral() {
    let (i1, i2, i3) = (1.0f64, 2.0f64, 3.0f64);
    let w = [0.1f64, 2.0, 0.1];
    let src = "param I1 = 1, I2 = 2, I3 = 3
body racket mass 1 at (0, 0, 0) inertia (I1, I2, I3) rotation q
init racket.omega = (0.1, 2, 0.1)
events racket.omega.y = 0 rising
simulate 40 rtol 1e-13 atol 1e-13
";
    let reports = run(src).unwrap_or_else(|e| panic!("{e}"));
    let Some(Report::Simulation(s)) = reports.iter().find(|r| matches!(r, Report::Simulation(_))) else {
        panic!("a run")
    };
    let times: Vec<f64> = s.crossings.iter().map(|c| c.t).collect();
    assert!(times.len() >= 3, "three flips back in 40 s: {times:?}");
    // Landau §37: with 2E = Σ I ω², M² = Σ I² ω², near the intermediate axis
    // ω2 ∝ sn(λ t, k), of period 4K(k)/λ.
    let e2: f64 = (0..3).map(|i| [i1, i2, i3][i] * w[i] * w[i]).sum();
    let m2: f64 = (0..3).map(|i| [i1, i2, i3][i].powi(2) * w[i] * w[i]).sum();
    let (lambda, k2) = if m2 > e2 * i2 {
        (
            (((i3 - i2) * (m2 - e2 * i1)) / (i1 * i2 * i3)).sqrt(),
            (i2 - i1) * (e2 * i3 - m2) / ((i3 - i2) * (m2 - e2 * i1)),
        )
    } else {
        (
            (((i2 - i1) * (e2 * i3 - m2)) / (i1 * i2 * i3)).sqrt(),
            (i3 - i2) * (m2 - e2 * i1) / ((i2 - i1) * (e2 * i3 - m2)),
        )
    };
    let period = 4.0 * elliptic_k(k2.sqrt()) / lambda;
    for pair in times.windows(2) {
        assert_close(pair[1] - pair[0], period, 1e-8 * period, "the flip period 4K(k)/λ");
    }
    let energy = s.energy.as_ref().expect("the energy is tracked");
    assert!(energy.max_rel_drift < 1e-10, "energy drift {:e}", energy.max_rel_drift);
}

const SLEEPING: &str = "param M = 0.5, l = 0.03, g = 9.81, A0 = 2e-4, C = 4e-4, W = 60
frame spin rotating W about (0, 0, 1)
body top mass M at l*top.axis(3) inertia (A0, A0, C) rotation q in spin
gravity (0, 0, -g)
";

const NEAR_UPRIGHT: &str = "q.w in 0.9..1.1, q.x in -0.1..0.1, q.y in -0.1..0.1, q.z in -0.1..0.1";

#[test]
fn the_sleeping_top_is_stable_above_the_threshold_and_unstable_below() {
    let (m, l, g, a0, c) = (0.5f64, 0.03f64, 9.81f64, 2e-4f64, 4e-4f64);
    let i1 = a0 + m * l * l;
    let threshold = 2.0 * (i1 * m * g * l).sqrt() / c;
    // Above: the inertial roots of I₁λ² − I₃Wλ + M g ℓ = 0, seen from the
    // frame turning with the top, are λ − W.
    for w in [60.0f64, 150.0] {
        let src = format!("{}equilibria {NEAR_UPRIGHT}\n", SLEEPING.replace("W = 60", &format!("W = {w}")));
        let rows = listed(&equilibria_report(&src));
        let upright = rows.first().expect("the sleeping top");
        assert_close(upright.q[1].abs() + upright.q[2].abs(), 0.0, 1e-12, "the axis vertical");
        assert_eq!(upright.stability, Stability::Stable, "above the threshold (W = {w}), across the family");
        let root = (c * c * w * w - 4.0 * i1 * m * g * l).sqrt();
        let mut expected = [((c * w + root) / (2.0 * i1) - w).abs(), ((c * w - root) / (2.0 * i1) - w).abs()];
        expected.sort_by(f64::total_cmp);
        let found: Vec<f64> = upright.frequencies.iter().copied().filter(|&f| f > 1e-6).collect();
        assert_eq!(found.len(), 2, "two frequencies: {found:?}");
        for (f, e) in found.iter().zip(expected) {
            assert_close(*f, e, 1e-8 * e, "a frequency of the sleeping top in the turning frame");
        }
        assert!(upright.eigenvalues.iter().all(|&(re, _)| re.abs() < 1e-6), "no growth: {:?}", upright.eigenvalues);
    }
    // Below: the roots are complex, λ = (I₃W ± i √(4 I₁ M g ℓ − I₃²W²)) / 2I₁.
    let w = 40.0f64;
    let src = format!("{}equilibria {NEAR_UPRIGHT}\n", SLEEPING.replace("W = 60", "W = 40"));
    let rows = listed(&equilibria_report(&src));
    let upright = rows.first().expect("the sleeping top");
    assert_eq!(upright.stability, Stability::Unstable, "below the threshold");
    let growth = (4.0 * i1 * m * g * l - c * c * w * w).sqrt() / (2.0 * i1);
    let turning = (c * w / (2.0 * i1) - w).abs();
    let fastest = upright.eigenvalues.iter().copied().fold((0.0f64, 0.0f64), |a, e| if e.0 > a.0 { e } else { a });
    assert_close(fastest.0, growth, 1e-8 * growth, "the growth rate below the threshold");
    assert_close(fastest.1.abs(), turning, 1e-8 * turning, "its turning in the frame");
    // The two tilt modes turn the axis in a circle: shape along q.x, quadrature along q.y, exactly.
    let reports = run(&format!("{SLEEPING}equilibria {NEAR_UPRIGHT}\nmodes\n")).unwrap_or_else(|e| panic!("{e}"));
    let Some(Report::Modes(modes)) = reports.last() else { panic!("modes: {reports:?}") };
    for mode in modes.modes.modes.iter().filter(|m| m.omega > 0.0) {
        assert_eq!(mode.shape, vec![0.0, 1.0, 0.0, 0.0], "ω = {}", mode.omega);
        let quadrature: Vec<f64> = mode.quadrature.iter().map(|x| x.abs()).collect();
        assert_eq!([quadrature[0], quadrature[1], quadrature[3]], [0.0; 3], "{quadrature:?}");
        assert_close(quadrature[2], 1.0, 1e-12, "the quarter period behind, along q.y");
    }
    // The threshold itself, to 1e-9 relative: stable just above it, unstable just below.
    for (factor, expected) in [(1.0 + 1e-9, Stability::Stable), (1.0 - 1e-9, Stability::Unstable)] {
        let w = threshold * factor;
        let src = format!("{}equilibria {NEAR_UPRIGHT}\n", SLEEPING.replace("W = 60", &format!("W = {w:.17e}")));
        let rows = listed(&equilibria_report(&src));
        let upright = rows.first().expect("the sleeping top");
        assert_eq!(upright.stability, expected, "W = threshold × {factor}: {:?}", upright.eigenvalues);
    }
    // A sweep across the threshold changes the stability between the two rows around it.
    let src = format!("{SLEEPING}sweep W in 44..54 steps 11 equilibria {NEAR_UPRIGHT}\n");
    let reports = run(&src).unwrap_or_else(|e| panic!("{e}"));
    let text: String = reports.iter().map(mech::session::output::text::render).collect();
    let mut rows: Vec<(f64, bool)> = Vec::new();
    for line in text.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        let Some(value) = words.first().and_then(|w| w.parse::<f64>().ok()) else { continue };
        if words.contains(&"unstable") {
            rows.push((value, false));
        } else if words.contains(&"marginal") || words.contains(&"stable") {
            rows.push((value, true));
        }
    }
    assert_eq!(rows.len(), 11, "one row per value:\n{text}");
    let first_stable = rows.iter().position(|r| r.1).expect("stable above");
    assert!(rows[..first_stable].iter().all(|r| !r.1) && rows[first_stable..].iter().all(|r| r.1), "{text}");
    assert!(rows[first_stable - 1].0 < threshold && threshold < rows[first_stable].0, "{threshold} in\n{text}");
}

#[test]
fn the_norm_stays_unit_over_ten_thousand_spin_periods() {
    // ω3 = 200: 10⁴ spin periods are 100π s.
    let src = "param M = 0.5, l = 0.03, g = 9.81, A0 = 2e-4, C = 4e-4
body top mass M at l*top.axis(3) inertia (A0, A0, C) rotation q
gravity (0, 0, -g)
init top.omega = (0.1, 0, 200), top.orientation = euler_zxz(0, 0.01, 0)
simulate 314.16 rtol 1e-10 atol 1e-10
";
    let (session, reports) = session_after(src);
    let traj = &last_run(&session).outcome.trajectory;
    let worst = (0..traj.len())
        .map(|k| {
            let q = traj.state(k);
            ((q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt() - 1.0).abs()
        })
        .fold(0.0f64, f64::max);
    assert!(worst <= 1e-12, "| |q| − 1 | = {worst:e}");
    let Some(Report::Simulation(s)) = reports.last() else { panic!("a run") };
    let energy = s.energy.as_ref().expect("the run reports its energy drift");
    assert!(energy.max_rel_drift < 1e-6, "energy drift {:e}", energy.max_rel_drift);
    let (positions, _) = s.constraint_residual.expect("the residual is reported");
    assert!(positions <= 1e-12, "residual {positions:e}");
}

/// The heavy top of `examples/heavy_top.mech` in both forms, started at the same state.
fn heavy_top(orientation: &str, tail: &str) -> Vec<Vec<f64>> {
    let head = "use \"stdlib/bodies\"\nuse \"stdlib/rotations\"
param M = 0.5, r = 0.04, l = 0.03, g = 9.81, w3 = 150, theta0 = pi/3\n";
    let src = format!("{head}{orientation}gravity (0, 0, -g)\n{tail}");
    printed_vectors(&run(&src).unwrap_or_else(|e| panic!("{e}")))
}

#[test]
fn the_quaternion_top_moves_as_the_euler_top_away_from_theta_zero() {
    let euler = "coord phi: angle, theta: angle, psi: angle
body top mass M at l*euler_axis(phi, theta) inertia disk_axes(M, r) euler (phi, theta, psi)
init theta = theta0, phi' = 1.5, psi' = w3 - 1.5*cos(theta0)\n";
    let quaternion = "body top mass M at l*top.axis(3) inertia disk_axes(M, r) rotation q
init top.orientation = euler_zxz(0, theta0, 0), top.omega = (0, 1.5*sin(theta0), w3)\n";
    let tail = "simulate 0.5 rtol 1e-13 atol 1e-13\nprint top.axis(3) at end\nprint top.L at end\nprint T at end
print top.omega at end\nprint top.L at start\n";
    let a = heavy_top(euler, tail);
    let b = heavy_top(quaternion, tail);
    assert_eq!(a.len(), 5);
    for (what, k, tol) in [("the axis", 0, 1e-9), ("L", 1, 1e-9), ("T", 2, 1e-9), ("ω", 3, 1e-9)] {
        let scale = a[k].iter().fold(1.0f64, |m, x| m.max(x.abs()));
        for (x, y) in a[k].iter().zip(&b[k]) {
            assert_close(*x, *y, tol * scale, what);
        }
    }
    // About the fixed pivot the vertical angular momentum is conserved.
    assert_close(b[1][2], b[4][2], 1e-9 * b[4][2].abs(), "L_z");
    // The tilt: cos θ = 1 − 2(q.x² + q.y²) = the axis's z component.
    let tilt = heavy_top(quaternion, "print 1 - 2*(q.x^2 + q.y^2) - top.axis(3).z\n");
    assert_close(tilt[0][0], 0.0, 1e-15, "cos tilt from q");
}

#[test]
fn a_bare_search_finds_the_top_s_three_families_of_relative_equilibria() {
    // In the frame turning at W the top rests upright (the sleeping top),
    // hanging down, or tilted where the turning balances gravity:
    // (C − I₁) W² cos θ = M g ℓ. Each is a family (turned about the
    // vertical, and the tilted one about its own axis too: a surface whose
    // pieces are joined into one), listed once each.
    let (m, l, g, a0, c, w) = (0.5f64, 0.03f64, 9.81f64, 2e-4f64, 4e-4f64, 60.0f64);
    let i1 = a0 + m * l * l;
    let report = equilibria_report(&format!("{SLEEPING}equilibria\n"));
    assert!(report.points.is_empty(), "{:?}", report.points);
    let mut tilts: Vec<(f64, usize)> = report
        .families
        .iter()
        .map(|f| {
            let q = &f.branch.representative.q;
            ((1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2])) / (q.iter().map(|x| x * x).sum::<f64>()), f.branch.tangent.len())
        })
        .collect();
    tilts.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert_eq!(tilts.len(), 3, "{tilts:?}");
    assert_close(tilts[0].0, -1.0, 1e-9, "hanging down");
    assert_close(tilts[1].0, m * g * l / ((c - i1) * w * w), 1e-9, "cos θ of the tilted top");
    assert_eq!(tilts[1].1, 2, "the tilted top's family is a surface");
    assert_close(tilts[2].0, 1.0, 1e-9, "the sleeping top");
    assert!(report.families.iter().all(|f| f.branch.representative.stability == Stability::Stable));
}

#[test]
fn a_top_at_theta_zero_runs_and_analyses_with_no_singular_point() {
    let src = "param M = 0.5, l = 0.03, g = 9.81, A0 = 2e-4, C = 4e-4
body top mass M at l*top.axis(3) inertia (A0, A0, C) rotation q
gravity (0, 0, -g)
init top.omega = (0, 0, 200)
simulate 2 rtol 1e-12 atol 1e-12
print q.x^2 + q.y^2 at end
conserved
equilibria
modes
";
    let reports = run(src).unwrap_or_else(|e| panic!("{e}"));
    let text: String = reports.iter().map(mech::session::output::text::render).collect();
    assert!(!text.to_lowercase().contains("singular"), "{text}");
    let Some(Report::Simulation(s)) = reports.iter().find(|r| matches!(r, Report::Simulation(_))) else {
        panic!("a run")
    };
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    // Sleeping exactly upright, it stays so.
    let tilt = printed_vectors(&reports);
    assert!(tilt[0][0] < 1e-20, "the axis stays vertical: {}", tilt[0][0]);
    // At rest, the hanging top swings at √(M g ℓ / I₁) about the pivot.
    let e = equilibria_report(src);
    let hanging = listed(&e).into_iter().find(|p| p.stability != Stability::Unstable).expect("the hanging top");
    let i1 = 2e-4 + 0.5 * 0.03 * 0.03;
    let omega = (0.5f64 * 9.81 * 0.03 / i1).sqrt();
    let found = hanging.frequencies.iter().copied().fold(0.0f64, f64::max);
    assert_close(found, omega, 1e-8 * omega, "the hanging top's swing");
}

#[test]
fn the_orientation_forms_and_the_order_of_init_agree() {
    let base = "body top mass 1 at (0, 0, 0) inertia (1, 2, 3) rotation q\n";
    let show = "print (q.x, q.y, q.z) at start\nprint q.w at start\nprint q.w' at start\nprint top.omega at start\n";
    let values = |init: &str| printed_vectors(&run(&format!("{base}{init}{show}")).unwrap_or_else(|e| panic!("{e}")));
    // A turn by α about z is euler_zxz(α, 0, 0), axis_angle((0, 0, 1), α) and (cos α/2, 0, 0, sin α/2).
    let a = values("init top.orientation = euler_zxz(0.8, 0, 0), top.omega = (0.1, 0.2, 0.3)\n");
    let b = values("init top.omega = (0.1, 0.2, 0.3), top.orientation = axis_angle((0, 0, 2), 0.8)\n");
    let c =
        values("init top.orientation = quaternion(3*cos(0.4), 0, 0, 3*sin(0.4))\ninit top.omega = (0.1, 0.2, 0.3)\n");
    for other in [&b, &c] {
        for (x, y) in a.iter().flatten().zip(other.iter().flatten()) {
            assert_close(*x, *y, 1e-15, "the same orientation and ω");
        }
    }
    assert_close(a[1][0], 0.4f64.cos(), 1e-15, "q.w = cos α/2");
    assert_close(a[3][2], 0.3, 1e-15, "ω as given");
    // Without an orientation the body starts unturned, at rest.
    let rest = values("");
    assert_eq!(rest[1][0], 1.0);
    assert_eq!(rest[2][0], 0.0);
}

/// The final state of a script's last run.
fn final_state(src: &str) -> Vec<(String, f64)> {
    let reports = run(src).unwrap_or_else(|e| panic!("{e}"));
    let Some(Report::Simulation(s)) = reports.iter().rev().find(|r| matches!(r, Report::Simulation(_))) else {
        panic!("a run")
    };
    s.state.clone()
}

#[test]
fn set_gives_a_body_the_omega_and_orientation_init_would() {
    // A heavy asymmetric body on a pivot in a turning frame: ω has the
    // frame's turning taken off, and the orientation enters q' too.
    let base = "param M = 0.5, l = 0.2, g = 9.81, W = 0.9
frame spin rotating W about (0, 0, 1)
body top mass M at l*top.axis(3) inertia (0.01, 0.02, 0.03) rotation q in spin
gravity (0, 0, -g)
";
    let run_for = "simulate 3 rtol 1e-11 atol 1e-11\n";
    let by_init = final_state(&format!(
        "{base}init top.omega = (0.4, -0.3, 3), top.orientation = axis_angle((1, 2, 0), 0.6)\n{run_for}"
    ));
    // In one `set` or two, either first, or with a value set before and replaced.
    for set in [
        "set top.omega = (0.4, -0.3, 3), top.orientation = axis_angle((1, 2, 0), 0.6)\n",
        "set top.orientation = axis_angle((1, 2, 0), 0.6)\nset top.omega = (0.4, -0.3, 3)\n",
        "set top.omega = (1, 1, 1)\nset top.orientation = axis_angle((1, 2, 0), 0.6)\nset top.omega = (0.4, -0.3, 3)\n",
    ] {
        let by_set = final_state(&format!("{base}{set}{run_for}"));
        assert_eq!(by_set, by_init, "bit for bit after\n{set}");
    }
    // `set` of one keeps the other as `init` gave it.
    let init_orientation = final_state(&format!(
        "{base}init top.orientation = axis_angle((1, 2, 0), 0.6)\nset top.omega = (0.4, -0.3, 3)\n{run_for}"
    ));
    assert_eq!(init_orientation, by_init, "the orientation from `init`, ω from `set`");
    // ω as set is the body's angular velocity, the frame's turning included.
    let reports = run(&format!("{base}set top.omega = (0.4, -0.3, 3)\nprint top.omega at start\n")).expect("runs");
    let omega = &printed_vectors(&reports)[0];
    for (got, want) in omega.iter().zip([0.4, -0.3, 3.0]) {
        assert_close(*got, want, 1e-14, "top.omega at the start");
    }
}

#[test]
fn bad_quaternion_inputs_are_located() {
    let base = "body top mass 1 at (0, 0, 0) inertia (1, 1, 2) rotation q\n";
    let cases = [
        ("print q\n", "`q` is a quaternion", "q"),
        ("let v = (1, 2, 3)\nprint v.w\n", "no component `.w`", "v.w"),
        ("init top.spin = 1\n", "cannot be given an initial value", "spin"),
        ("init top.omega = (0, 1)\n", "a 3-vector", "(0, 1)"),
        ("init top.orientation = quaternion(0, 0, 0, 0)\n", "zero quaternion", "quaternion(0, 0, 0, 0)"),
        ("init top.orientation = (1, 0, 0)\n", "expected an orientation", "(1, 0, 0)"),
        ("init top.orientation = euler_zxz(0, 1)\n", "takes 3 arguments", "euler_zxz(0, 1)"),
        ("init tpo.omega = (0, 0, 1)\n", "no body is called `tpo`", "tpo"),
        ("init top.omega = (0, 0, q.x)\n", "initial angular velocity", "(0, 0, q.x)"),
        ("init top.omega = (0, 0, 1), top.omega = (0, 0, 2)\n", "defined twice", "omega"),
        ("print top.axis(4)\n", "out of range", "4"),
        ("print top.spin\n", "unknown component `.spin`", ".spin"),
        ("print (1, 2, 3).omega\n", "follows a body's name", "(1, 2, 3)"),
        ("print top.omega(1)\n", "takes no argument", "1"),
        ("print tip.L\n", "no body is called `tip`", "tip"),
        ("body b mass 1 at (0, 0, 0) inertia (1, 1, 1) rotation q\n", "defined twice", "q"),
    ];
    for (tail, message, underlined) in cases {
        assert_located(&format!("{base}{tail}"), message, underlined);
    }
    let euler =
        "coord a, b, c\nbody rod mass 1 at (0, 0, 0) inertia (1, 1, 2) euler (a, b, c)\ninit rod.omega = (0, 0, 1)\n";
    let (d, rendered) = errors(euler);
    assert!(d.0[0].message.contains("`rod` has no quaternion orientation"), "{rendered}");
    assert!(rendered.contains("bad.mech:3:6"), "{rendered}");
    // `set` of a body's values checks what `init` checks, where it is written.
    let bad_sets = [
        ("set tpo.omega = (0, 0, 1)\n", "no body is called `tpo`", "tpo"),
        ("set top.omega = (0, 1)\n", "a 3-vector", "(0, 1)"),
        ("set top.omega = (0, 0, q.x)\n", "initial angular velocity", "(0, 0, q.x)"),
        ("set top.orientation = (1, 0, 0)\n", "expected an orientation", "(1, 0, 0)"),
        ("set top.orientation = quaternion(0, 0, 0, 0)\n", "zero quaternion", "quaternion(0, 0, 0, 0)"),
        ("set top.spin = (0, 0, 1)\n", "cannot be given an initial value", "spin"),
    ];
    for (tail, message, underlined) in bad_sets {
        assert_located(&format!("{base}print 1\n{tail}"), message, underlined);
    }
    let (d, rendered) =
        errors(&format!("{}set rod.omega = (0, 0, 1)\n", euler.replace("init rod.omega = (0, 0, 1)\n", "")));
    assert!(d.0[0].message.contains("`rod` has no quaternion orientation"), "{rendered}");
    assert!(rendered.contains("bad.mech:3:5"), "{rendered}");
}

/// The first error of `src` says `message`, underlines `underlined` and
/// names its line and column.
fn assert_located(src: &str, message: &str, underlined: &str) {
    let (d, rendered) = errors(src);
    assert!(d.0[0].message.contains(message), "`{message}` for\n{src}\n{rendered}");
    let span = d.0[0].span.expect("located");
    let start = span.start as usize;
    assert_eq!(&src[start..span.end as usize], underlined, "{rendered}");
    let line = src[..start].matches('\n').count() + 1;
    let column = src[..start].rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
    assert!(rendered.contains(&format!("bad.mech:{line}:{column}")), "{rendered}");
}

#[test]
fn euler_singularities_are_never_listed_as_steady_motions() {
    // The heavy top in z-x-z angles, started nearly upright: p_phi ≈ p_psi,
    // and at θ = 0 (where φ and ψ turn about the same axis) the cyclic
    // velocities that would carry both are without bound.
    let src = |theta0: &str| {
        format!(
            "use \"stdlib/bodies\"\nuse \"stdlib/rotations\"
param M = 0.5, r = 0.04, l = 0.03, g = 9.81, w3 = 150
coord phi: angle, theta: angle, psi: angle
body top mass M at l*euler_axis(phi, theta) inertia disk_axes(M, r) euler (phi, theta, psi)
gravity (0, 0, -g)
init theta = {theta0}, phi' = 2.5, psi' = w3 - 2.5*cos({theta0})
equilibria
"
        )
    };
    for theta0 in ["1e-3", "0"] {
        let e = equilibria_report(&src(theta0));
        for p in &e.points {
            assert!(p.point.q[0].abs() > 1e-6, "θ = {} listed as a motion (θ0 = {theta0})", p.point.q[0]);
            assert!(p.velocities.iter().all(|v| v.abs() < 1e4), "{:?}", p.velocities);
        }
        assert_eq!(e.singular.len(), 1, "θ = 0 once, apart (θ0 = {theta0}): {:?}", e.singular);
        assert!(e.singular[0][0].abs() < 1e-6);
    }
    // Away from it, the two tilted steady precessions remain (θ = ±θ0).
    let e = equilibria_report(&src("1e-3"));
    assert_eq!(e.points.len(), 2, "{:?}", e.points.iter().map(|p| p.point.q.clone()).collect::<Vec<_>>());
}

#[test]
fn a_torque_between_two_bodies_keeps_their_total_angular_momentum() {
    // Two asymmetric bodies on a common pivot, tumbling, pulled toward a
    // common axis by the torque k e3A × e3B on A and its opposite on B: the
    // torque is internal, so A.L + B.L stays; it is the torque of the
    // potential −k e3A·e3B, so T − k e3A·e3B stays too.
    let src = "param k = 0.7
body A mass 1 at (0, 0, 0) inertia (1, 2, 3) rotation p
body B mass 1 at (0, 0, 0) inertia (0.5, 0.8, 1.1) rotation q
torque on A k*cross(A.axis(3), B.axis(3)) from B
init A.omega = (0.3, -0.5, 1.2), B.omega = (-0.4, 0.9, 0.2), B.orientation = axis_angle((1, 0, 0), 0.8)
simulate 20 rtol 1e-12 atol 1e-12
print A.L + B.L at start
print A.L + B.L at end
print A.L at start
print A.L at end
print T - k*dot(A.axis(3), B.axis(3)) at start
print T - k*dot(A.axis(3), B.axis(3)) at end
";
    let v = printed_vectors(&run(src).unwrap_or_else(|e| panic!("{e}")));
    assert_eq!(v[0].len(), 3);
    for (end, start) in v[1].iter().zip(&v[0]) {
        assert_close(*end, *start, 1e-10, "A.L + B.L over the run");
    }
    assert!(distance([v[2][0], v[2][1], v[2][2]], [v[3][0], v[3][1], v[3][2]]) > 0.1, "A alone is turned: {v:?}");
    assert_close(v[5][0], v[4][0], 1e-10, "T − k e3A·e3B over the run");
}

#[test]
fn a_motor_between_two_disks_on_a_shaft_turns_them_apart_at_half_tau_over_the_reduced_moment() {
    // Planar disks on one shaft, a constant torque between them: a'' = τ/I_A,
    // b'' = −τ/I_B, so the relative angle grows as ½ τ (1/I_A + 1/I_B) t².
    let (ia, ib, tau, t) = (2.0, 0.5, 0.3, 4.0);
    let src = format!(
        "param IA = {ia}, IB = {ib}, tau = {tau}\ncoord a: angle, b: angle
body A mass 1 at (0, 0) inertia IA angle a\nbody B mass 1 at (0, 0) inertia IB angle b
torque on A tau from B\ninit a' = 0.2, b' = 0.1\nsimulate {t} rtol 1e-12 atol 1e-12
print a - b at end\nprint IA*a' + IB*b' at end\n"
    );
    let p = super::support::printed(&run(&src).unwrap_or_else(|e| panic!("{e}")));
    assert_close(p[0], 0.1 * t + 0.5 * tau * (1.0 / ia + 1.0 / ib) * t * t, 1e-10, "a − b");
    assert_close(p[1], ia * 0.2 + ib * 0.1, 1e-12, "I_A a' + I_B b'");
    // The same with quaternion disks spinning about the common z axis, the
    // torque in space axes: each spin changes at ±τ over its own moment.
    let src = format!(
        "param tau = {tau}
body A mass 1 at (0, 0, 0) inertia (1, 1, {ia}) rotation p\nbody B mass 1 at (0, 0, 0) inertia (0.3, 0.3, {ib}) rotation q
torque on A (0, 0, tau) from B\ninit A.omega = (0, 0, 0.2), B.omega = (0, 0, 0.1)
simulate {t} rtol 1e-12 atol 1e-12\nprint A.omega at end\nprint B.omega at end\n"
    );
    let v = printed_vectors(&run(&src).unwrap_or_else(|e| panic!("{e}")));
    assert_close(v[0][2], 0.2 + tau * t / ia, 1e-10, "A's spin");
    assert_close(v[1][2], 0.1 - tau * t / ib, 1e-10, "B's spin");
    assert!(v[0][0].abs() + v[0][1].abs() + v[1][0].abs() + v[1][1].abs() < 1e-10, "no tilt: {v:?}");
}

#[test]
fn a_torque_between_bodies_names_bodies_that_exist() {
    let base = "coord a: angle, b: angle\nbody A mass 1 at (0, 0) inertia 1 angle a\nbody B mass 1 at (0, 0) inertia 2 angle b\n";
    for (tail, message, underlined) in [
        ("torque on A 1 from C\n", "no body is called `C`", "C"),
        ("torque on D 1 from B\n", "no body is called `D`", "D"),
        ("torque on A 1 from A\n", "between `A` and itself", "A"),
    ] {
        let src = format!("{base}{tail}");
        let (d, rendered) = errors(&src);
        assert!(d.0[0].message.contains(message), "`{message}` for\n{tail}\n{rendered}");
        let span = d.0[0].span.expect("located");
        let start = span.start as usize;
        assert_eq!(&src[start..span.end as usize], underlined, "{rendered}");
        let column = src[..start].rsplit('\n').next().map_or(0, |s| s.chars().count()) + 1;
        assert!(rendered.contains(&format!("bad.mech:4:{column}")), "{rendered}");
    }
    // A body's quantities are found by its name even where the name also
    // means something else: the stdlib's `fn disk` beside a body `disk`.
    let src = "use \"stdlib/bodies\"\nbody disk mass 1 at (0, 0, 0) inertia disk_axes(1, 1) rotation q
torque on disk 0.1*disk.axis(3)\ninit disk.orientation = axis_angle((1, 0, 0), 0.5)\nprint disk.axis(3) at start\n";
    let axis = &printed_vectors(&run(src).unwrap_or_else(|e| panic!("{e}")))[0];
    for (got, want) in axis.iter().zip([0.0, -(0.5f64.sin()), 0.5f64.cos()]) {
        assert_close(*got, want, 1e-15, "the disk's axis turned by 0.5 about x");
    }
}
