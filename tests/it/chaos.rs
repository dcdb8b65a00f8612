//! Poincaré sections of the Hénon–Heiles system against its energy
//! surface, an independent fixed-step reference integrator, and the shape
//! of regular and chaotic orbits; and the errors of `poincare`.

use mech::session::{Mode, Report, Session};

use super::support::{assert_close, errors, exponents, run, section};

/// The Hénon–Heiles model at energy `energy`, started on the section x = 0
/// at y = y0 with y' = 0 (x' > 0 from the energy).
fn henon_heiles(energy: &str, y0: f64) -> String {
    format!(
        "param E = {energy}, y0 = {y0}\ncoord x, y\nL = (x'^2 + y'^2)/2 - (x^2 + y^2)/2 - x^2*y + y^3/3\n\
         init x = 0, y = y0, y' = 0, x' = sqrt(2*E - y0^2 + 2*y0^3/3)\n"
    )
}

/// The energy of a Hénon–Heiles state (x, y, x', y'), written out independently of mech.
fn hh_energy(s: &[f64]) -> f64 {
    let (x, y, vx, vy) = (s[0], s[1], s[2], s[3]);
    (vx * vx + vy * vy) / 2.0 + (x * x + y * y) / 2.0 + x * x * y - y * y * y / 3.0
}

/// The Hénon–Heiles right-hand side, for the reference integrator.
fn hh_rhs(s: &[f64; 4]) -> [f64; 4] {
    let (x, y, vx, vy) = (s[0], s[1], s[2], s[3]);
    [vx, vy, -x - 2.0 * x * y, -y - x * x + y * y]
}

/// The times at which x rises through 0 over [0, t_end], by classical RK4
/// with step h, each located by cubic Hermite interpolation and bisection.
fn rk4_rising_crossings(y0: [f64; 4], t_end: f64, h: f64) -> Vec<f64> {
    let mut s = y0;
    let mut times = Vec::new();
    let steps = (t_end / h).round() as usize;
    for k in 0..steps {
        let k1 = hh_rhs(&s);
        let at = |k: &[f64; 4], c: f64| std::array::from_fn::<f64, 4, _>(|i| s[i] + c * h * k[i]);
        let k2 = hh_rhs(&at(&k1, 0.5));
        let k3 = hh_rhs(&at(&k2, 0.5));
        let k4 = hh_rhs(&at(&k3, 1.0));
        let next: [f64; 4] = std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        if s[0] < 0.0 && next[0] >= 0.0 {
            // x on the step: Hermite from x, x' at both ends.
            let (x0, x1, v0, v1) = (s[0], next[0], s[2], next[2]);
            let x_at = |theta: f64| {
                let (h00, h10) =
                    (2.0 * theta.powi(3) - 3.0 * theta.powi(2) + 1.0, theta.powi(3) - 2.0 * theta.powi(2) + theta);
                let (h01, h11) = (-2.0 * theta.powi(3) + 3.0 * theta.powi(2), theta.powi(3) - theta.powi(2));
                h00 * x0 + h10 * h * v0 + h01 * x1 + h11 * h * v1
            };
            let (mut a, mut b) = (0.0, 1.0);
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                if x_at(m) < 0.0 { a = m } else { b = m }
            }
            times.push((k as f64 + 0.5 * (a + b)) * h);
        }
        s = next;
    }
    times
}

#[test]
fn every_point_of_a_henon_heiles_section_lies_on_the_energy_surface_and_the_plane() {
    for y0 in [0.1, -0.2] {
        let src = format!("{}simulate 10 rtol 1e-12 atol 1e-12\npoincare x = 0 rising n 300", henon_heiles("1/8", y0));
        let s = section(&src);
        assert_eq!(s.points.len(), 300, "y0 = {y0}");
        assert!(matches!(s.run.stop, mech::StopReason::Event { .. }), "stopped at the 300th point: {:?}", s.run.stop);
        let energy = s.energy.expect("Hénon–Heiles conserves its energy");
        assert!((energy.initial - 0.125).abs() < 1e-14, "h0 = {}", energy.initial);
        assert!(energy.max_deviation < 1e-10, "max |h − h0| = {}", energy.max_deviation);
        let mut last = 0.0;
        for p in &s.points {
            assert!(p.t > last, "points in time order");
            last = p.t;
            assert!(p.state[0].abs() < 1e-10, "x = {} on the section x = 0 at t = {}", p.state[0], p.t);
            assert!(p.state[2] > 0.0, "x rises through the section: x' = {}", p.state[2]);
            assert!((hh_energy(&p.state) - 0.125).abs() < 1e-10, "h = {} at t = {}", hh_energy(&p.state), p.t);
        }
    }
}

#[test]
fn the_crossings_over_a_fixed_time_are_those_of_a_tiny_step_reference() {
    // The chaotic orbit (y0 = −0.2) amplifies the reference's own error
    // (about 1e-10) by some 10⁴ over the run: its times agree less closely.
    for (y0, time_tolerance) in [(0.1, 1e-8), (-0.2, 1e-4)] {
        let t_end = 200.0;
        let src = format!("{}simulate {t_end} rtol 1e-12 atol 1e-12\npoincare x = 0 rising", henon_heiles("1/8", y0));
        let s = section(&src);
        assert!(s.run.stop.is_reached());
        let vx0 = (2.0 * 0.125 - y0 * y0 + 2.0 * y0.powi(3) / 3.0).sqrt();
        let reference = rk4_rising_crossings([0.0, y0, vx0, 0.0], t_end, 1e-3);
        assert_eq!(s.points.len(), reference.len(), "y0 = {y0}: mech vs RK4 (h = 1e-3)");
        for (p, t) in s.points.iter().zip(&reference) {
            assert!((p.t - t).abs() < time_tolerance, "y0 = {y0}: crossing at {} vs {t}", p.t);
        }
        // Both directions: the falling crossings lie between the rising ones.
        let both =
            section(&format!("{}simulate {t_end} rtol 1e-12 atol 1e-12\npoincare x = 0", henon_heiles("1/8", y0)));
        let rising = both.points.iter().filter(|p| p.state[2] > 0.0).count();
        assert_eq!(rising, reference.len());
        assert!((both.points.len() as i64 - 2 * rising as i64).abs() <= 1, "{} crossings", both.points.len());
    }
}

/// How far a set of points in the plane is from one closed curve around
/// its centroid: with the coordinates scaled to unit spread, the points
/// ordered by angle about the centroid, the largest jump in radius between
/// neighbours relative to the mean radius (small for points on a smooth
/// closed curve, of order one for points scattered over an area).
fn radius_roughness(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (cx, cy) = (points.iter().map(|p| p.0).sum::<f64>() / n, points.iter().map(|p| p.1).sum::<f64>() / n);
    let spread = |f: &dyn Fn(&(f64, f64)) -> f64| (points.iter().map(|p| f(p).powi(2)).sum::<f64>() / n).sqrt();
    let (sx, sy) = (spread(&|p| p.0 - cx), spread(&|p| p.1 - cy));
    let mut polar: Vec<(f64, f64)> = points
        .iter()
        .map(|p| {
            let (u, v) = ((p.0 - cx) / sx, (p.1 - cy) / sy);
            (v.atan2(u), u.hypot(v))
        })
        .collect();
    polar.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mean = polar.iter().map(|p| p.1).sum::<f64>() / n;
    let jumps = (0..polar.len()).map(|i| (polar[(i + 1) % polar.len()].1 - polar[i].1).abs());
    jumps.fold(0.0, f64::max) / mean
}

#[test]
fn a_regular_orbit_lies_on_one_closed_curve_and_a_chaotic_one_does_not() {
    let curve = |energy: &str, y0: f64| {
        let src = format!(
            "{}simulate 10 rtol 1e-12 atol 1e-12\npoincare x = 0 rising n 300 plot y' vs y to \"{}\"",
            henon_heiles(energy, y0),
            std::env::temp_dir().join(format!("mech_section_{y0}.png")).display()
        );
        let s = section(&src);
        let points: Vec<(f64, f64)> = s.points.iter().map(|p| (p.values[1], p.values[0])).collect();
        for (p, (y, vy)) in s.points.iter().zip(&points) {
            assert_eq!((p.state[1], p.state[3]), (*y, *vy), "the plotted values are y and y'");
        }
        radius_roughness(&points)
    };
    // A torus of the regular region at E = 1/8, and at E = 1/12.
    for (energy, y0) in [("1/8", 0.1), ("1/12", 0.1), ("1/12", 0.2)] {
        let roughness = curve(energy, y0);
        assert!(roughness < 0.05, "E = {energy}, y0 = {y0}: roughness {roughness}");
    }
    // The chaotic sea at E = 1/8.
    let roughness = curve("1/8", -0.2);
    assert!(roughness > 0.5, "chaotic: roughness {roughness}");
}

#[test]
fn a_section_writes_its_points_as_csv_and_an_interrupted_one_keeps_its_points() {
    let path = std::env::temp_dir().join("mech_section_points.csv");
    let src = format!(
        "{}simulate 10 rtol 1e-12 atol 1e-12\npoincare x = 0 rising n 25 plot y' vs y to \"{}\"",
        henon_heiles("1/8", 0.1),
        path.display()
    );
    let s = section(&src);
    let text = std::fs::read_to_string(&path).expect("the CSV is written");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "t,x,y,x',y',y',y");
    assert_eq!(lines.len(), 26);
    let first: Vec<f64> = lines[1].split(',').map(|c| c.parse().expect("a number")).collect();
    assert_eq!(first[0], s.points[0].t);
    assert_eq!(&first[1..5], &s.points[0].state[..]);

    // A display that stops the run at t = 50 (as Ctrl-C does): the points before are kept.
    struct StopAt50;
    impl mech::Monitor for StopAt50 {
        fn on_step(&mut self, t: f64) -> bool {
            t < 50.0
        }
    }
    let mut session = Session::new(Mode::Script);
    session.set_progress(Box::new(StopAt50));
    let src = format!("{}poincare x = 0 rising n 300", henon_heiles("1/8", 0.1));
    let id = session.add_source("stopped.mech", src);
    let mut sections = Vec::new();
    // As an interrupted `simulate` does, the section is reported, then its command fails.
    let failed = session.run_source(id, &mut |_, r| {
        if let Report::Section { section, .. } = r {
            sections.push(section)
        }
    });
    let Err(d) = failed else { panic!("an interrupted section fails its command") };
    assert_eq!(d.0[0].code.as_ref().map(|c| c.0), Some("stopped-early"));
    assert!(d.0[0].message.starts_with("interrupted at t = "), "{}", d.0[0].message);
    let s = &sections[0];
    assert!(matches!(s.run.stop, mech::StopReason::Interrupted { .. }), "{:?}", s.run.stop);
    assert!(s.points.len() >= 7 && s.points.iter().all(|p| p.t < 51.0), "{} points", s.points.len());
    let text =
        mech::session::output::text::render(&Report::Section { section: s.clone(), axes: Vec::new(), wrote: None });
    assert!(text.contains("interrupted at t = "), "{text}");

    // The exponents of an interrupted run are those of the intervals it finished.
    let id = session.add_source("stopped_lyapunov.mech", "lyapunov 1000");
    let mut found = Vec::new();
    let failed = session.run_source(id, &mut |_, r| {
        if let Report::Lyapunov(l) = r {
            found.push(l)
        }
    });
    // As a section does, the exponents are reported, then the command fails.
    let Err(d) = failed else { panic!("an interrupted lyapunov fails its command") };
    assert_eq!(d.0[0].code.as_ref().map(|c| c.0), Some("stopped-early"));
    assert!(d.0[0].message.starts_with("interrupted at t = "), "{}", d.0[0].message);
    let l = &found[0];
    assert!(matches!(l.run.stop, mech::StopReason::Interrupted { .. }), "{:?}", l.run.stop);
    assert!(
        l.run.t <= 50.0 && (49..=50).contains(&l.history.len()),
        "{} intervals to t = {}",
        l.history.len(),
        l.run.t
    );
    assert_eq!(l.history.last().map(|(_, e)| e.clone()), Some(l.exponents.clone()));
}

#[test]
fn bad_sections_are_located() {
    let model = henon_heiles("1/8", 0.1);
    let (d, text) = errors(&format!("{model}poincare x = 0 rising n 0"));
    assert_eq!(d.0[0].code.as_ref().map(|c| c.0), Some("bad-option"), "{text}");
    assert!(text.contains("whole number"), "{text}");
    let (_, text) = errors(&format!("{model}poincare x = 0 to \"p.txt\""));
    assert!(text.contains(".csv") && text.contains("p.txt"), "{text}");
    let (_, text) = errors(&format!("{model}poincare x = 0 plot (x, y) vs y"));
    assert!(text.contains("scalar"), "{text}");
    let (_, text) = errors(&format!("{model}poincare (x, y) = 0"));
    assert!(text.contains("vector") || text.contains("number"), "{text}");
    let (_, text) = errors(&format!("{model}poincare x = 0 n 5 n 6"));
    assert!(text.contains("given twice"), "{text}");
    let (_, text) = errors(&format!("{model}poincare z = 0"));
    assert!(text.contains("`z`"), "{text}");
}

/// The double pendulum (unit masses and lengths) from θ1 = θ2 = `angle` at rest.
fn double_pendulum(angle: f64) -> String {
    format!(
        "param m1 = 1, m2 = 1, l1 = 1, l2 = 1, g = 9.81\ncoord theta1: angle, theta2: angle\n\
         let r1 = l1*(sin(theta1), -cos(theta1))\nlet r2 = r1 + l2*(sin(theta2), -cos(theta2))\n\
         particle bob1 mass m1 at r1\nparticle bob2 mass m2 at r2\ngravity (0, -g)\n\
         init theta1 = {angle}, theta2 = {angle}\n"
    )
}

#[test]
fn the_tangent_kernel_is_the_jacobian_of_the_right_hand_side() {
    let models = [
        double_pendulum(1.0),
        henon_heiles("1/8", 0.1),
        // Velocity- and time-dependent forces, a mass matrix that depends on q.
        "param m = 1, k = 20, g = 9.81, c = 0.3, F0 = 0.7\ncoord r, phi: angle\n\
         particle bob mass m at r*(sin(phi), -cos(phi))\ngravity (0, -g)\nV = 1/2*k*(r - 1)^2\n\
         force on phi (-c*phi' + F0*cos(2*t))\ndissipation 1/2*c*r'^2*r\ninit r = 1.2, phi = 0.4\n"
            .to_string(),
    ];
    let mut rng = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = |lo: f64, hi: f64| {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        lo + (hi - lo) * ((rng >> 11) as f64 / (1u64 << 53) as f64)
    };
    for src in &models {
        let mut engine = mech::Engine::from_source("model.mech", src).expect("the model loads");
        let compiled = engine.compiled().expect("compiles").clone();
        let system = engine.system().expect("derived");
        let tangent = mech::simulation::CompiledTangent::compile(system, &compiled).expect("the tangent compiles");
        let mut flow = tangent.flow(&compiled, 1);
        let mut rhs = mech::simulation::MechanicalRhs::new(&compiled);
        let d = 2 * compiled.n;
        for _ in 0..20 {
            let t = uniform(0.0, 3.0);
            let y: Vec<f64> = (0..d)
                .map(|i| if i < d / 2 { uniform(-1.0, 1.0) + 1.5 * (i % 2) as f64 * 0.0 } else { uniform(-2.0, 2.0) })
                .collect();
            let y: Vec<f64> = y
                .iter()
                .enumerate()
                .map(|(i, &v)| if src.contains("coord r,") && i == 0 { 1.0 + 0.3 * v } else { v })
                .collect();
            let jacobian = flow.jacobian(t, &y).expect("regular state");
            for j in 0..d {
                let h = 1e-6 * (1.0 + y[j].abs());
                let (mut plus, mut minus) = (y.clone(), y.clone());
                plus[j] += h;
                minus[j] -= h;
                let (mut f_plus, mut f_minus) = (vec![0.0; d], vec![0.0; d]);
                mech::numeric::ode::OdeSystem::rhs(&mut rhs, t, &plus, &mut f_plus).unwrap();
                mech::numeric::ode::OdeSystem::rhs(&mut rhs, t, &minus, &mut f_minus).unwrap();
                for i in 0..d {
                    let fd = (f_plus[i] - f_minus[i]) / (2.0 * h);
                    let exact = jacobian[i * d + j];
                    assert!((fd - exact).abs() < 1e-6 * (1.0 + exact.abs()), "∂f{i}/∂y{j}: {exact} vs {fd}\n{src}");
                }
            }
        }
    }
}

#[test]
fn a_regular_orbit_s_largest_exponent_decays_towards_zero() {
    // A harmonic oscillator (tangent vectors bounded) and a pendulum at
    // small amplitude (tangent vectors growing linearly through the shear
    // of its period with amplitude): |λ₁(T)| ≤ 2 ln T / T (a bounded
    // vector's estimate may dip below zero), the bound falling with T.
    let oscillator = "param w = 2\ncoord x\nL = x'^2/2 - w^2*x^2/2\ninit x = 1\n";
    let pendulum = "param g = 9.81, l = 1\ncoord theta: angle\nL = l^2*theta'^2/2 + g*l*cos(theta)\ninit theta = 0.1\n";
    for model in [oscillator, pendulum] {
        let l = exponents(&format!("{model}simulate 1 rtol 1e-11 atol 1e-11\nlyapunov 2000"));
        let at = |t: f64| l.history.iter().find(|(s, _)| (s - t).abs() < 1e-9).expect("a time of the history").1[0];
        for t in [20.0, 200.0, 2000.0] {
            assert!(at(t).abs() < 2.0 * t.ln() / t, "λ₁({t}) = {}", at(t));
        }
        assert!(at(2000.0).abs() < 0.01, "λ₁(2000) = {}", at(2000.0));
    }
}

#[test]
fn a_hamiltonian_spectrum_comes_in_plus_minus_pairs() {
    // Hénon–Heiles in its chaotic sea: M = 1, so phase-space volume in
    // (q, q') is kept and the spectrum sums to zero to the integration error.
    let l =
        exponents(&format!("{}simulate 1 rtol 1e-12 atol 1e-12\nlyapunov 2000 spectrum", henon_heiles("1/8", -0.2)));
    let s = &l.exponents;
    assert_eq!(s.len(), 4);
    let sum: f64 = s.iter().sum();
    assert!(sum.abs() < 1e-6, "Σλ = {sum}: {s:?}");
    assert!(s[0] > 0.02, "chaotic: {s:?}");
    assert!((s[0] + s[3]).abs() < 0.1 * s[0] && s[1].abs() < 0.1 * s[0] && s[2].abs() < 0.1 * s[0], "{s:?}");
    for pair in l.history.iter().map(|(_, e)| e.iter().sum::<f64>()) {
        assert!(pair.abs() < 1e-6, "the sum after every interval: {pair}");
    }

    // The double pendulum in (q, q'): volume is kept in (q, p) = (q, M q'),
    // so Σλ·T = ln det M(q₀) − ln det M(q(T)), with det M = 2 − cos²(θ1 − θ2).
    let l = exponents(&format!("{}simulate 1 rtol 1e-12 atol 1e-12\nlyapunov 500 spectrum", double_pendulum(2.0)));
    let value = |name: &str| l.state.iter().find(|(n, _)| n == name).expect("named").1;
    let det = |d: f64| 2.0 - d.cos().powi(2);
    let expected = (det(0.0).ln() - det(value("theta1") - value("theta2")).ln()) / l.run.t;
    let sum: f64 = l.exponents.iter().sum();
    assert!((sum - expected).abs() < 1e-6, "Σλ = {sum} vs {expected}: {:?}", l.exponents);
    let s = &l.exponents;
    assert!(s[0] > 1.0 && (s[0] + s[3]).abs() < 0.05 * s[0] && s[1].abs() < 0.05 * s[0], "{s:?}");
}

#[test]
fn a_chaotic_double_pendulum_s_largest_exponent_agrees_across_integrators() {
    // After t ≈ 20 the runs follow different trajectories of the chaotic
    // sea, so their finite-time estimates differ by the spread of those: at
    // T = 3000 by up to 6 % (a change in the last bit of a step's error
    // norm moved one from 1.35 to 1.40), at T = 10⁴ by well under 1 %
    // (1.334, 1.341, 1.337). They agree on λ₁ ≈ 1.34 to within 2 %.
    let settings = ["rtol 1e-10 atol 1e-10", "rtol 1e-12 atol 1e-12", "method rk45 rtol 1e-9 atol 1e-9"];
    let found: Vec<f64> = settings
        .iter()
        .map(|s| exponents(&format!("{}simulate 1 {s}\nlyapunov 10000", double_pendulum(2.5))).exponents[0])
        .collect();
    for &l in &found {
        assert!((l - found[0]).abs() < 0.02 * found[0], "{found:?}");
        assert!((l - 1.34).abs() < 0.03, "{found:?}");
    }
}

#[test]
fn bad_lyapunov_commands_are_located() {
    let (d, text) = errors(&format!("{}lyapunov -5", henon_heiles("1/8", 0.1)));
    assert_eq!(d.0[0].code.as_ref().map(|c| c.0), Some("bad-option"), "{text}");
}

/// The double pendulum of [`double_pendulum`] in Cartesian coordinates,
/// held by two rod constraints.
fn cartesian_double_pendulum(angle: f64) -> String {
    let (s, c) = (angle.sin(), angle.cos());
    format!(
        "param g = 9.81\ncoord x1, y1, x2, y2\nparticle bob1 mass 1 at (x1, y1)\nparticle bob2 mass 1 at (x2, y2)\n\
         gravity (0, -g)\nconstraint rod1: x1^2 + y1^2 = 1\nconstraint rod2: (x2 - x1)^2 + (y2 - y1)^2 = 1\n\
         init x1 = {s:.17e}, y1 = {:.17e}, x2 = {:.17e}, y2 = {:.17e}\n",
        -c,
        2.0 * s,
        -2.0 * c
    )
}

#[test]
fn exponents_on_a_constraint_manifold_are_those_of_its_independent_coordinates() {
    // The chaotic double pendulum written with two rods: the same λ₁ ≈ 1.34
    // as in angles (the runs part after t ≈ 20, so finite-time estimates
    // agree to their spread, 2 % at T = 10⁴), and a spectrum of the
    // manifold's four dimensions, not the eight of (x, y, x', y'): ± pairs
    // about two zeros (over intervals of T/1000 = 2, short enough that the
    // contracting direction is not lost to rounding: e^{−2λ₁·2} ≈ 5·10⁻³).
    let angles = exponents(&format!("{}simulate 1 rtol 1e-10 atol 1e-10\nlyapunov 10000", double_pendulum(2.5)));
    let largest =
        exponents(&format!("{}simulate 1 rtol 1e-10 atol 1e-10\nlyapunov 10000", cartesian_double_pendulum(2.5)));
    let (got, want) = (largest.exponents[0], angles.exponents[0]);
    assert!((got - want).abs() < 0.03 * want, "λ₁ = {got} on the rods, {want} in angles");
    let src = format!("{}simulate 1 rtol 1e-11 atol 1e-11\nlyapunov 2000 spectrum", cartesian_double_pendulum(2.5));
    let rods = exponents(&src);
    let s = &rods.exponents;
    assert_eq!(s.len(), 4, "{s:?}");
    assert!(s[0] > 1.2, "{s:?}");
    assert!((s[0] + s[3]).abs() < 0.02 * s[0] && s[1].abs() < 0.02 * s[0] && s[2].abs() < 0.02 * s[0], "{s:?}");
    // The motion stayed on the rods.
    let value = |name: &str| rods.state.iter().find(|(n, _)| n == name).expect("named").1;
    let (x1, y1, x2, y2) = (value("x1"), value("y1"), value("x2"), value("y2"));
    assert_close(x1.hypot(y1), 1.0, 1e-9, "rod 1");
    assert_close((x2 - x1).hypot(y2 - y1), 1.0, 1e-9, "rod 2");
    // A single pendulum on its rod, at small amplitude: regular, λ₁ → 0.
    let pendulum = "param g = 9.81\ncoord x, y\nparticle p mass 1 at (x, y)\ngravity (0, -g)\n\
                    constraint rod: x^2 + y^2 = 1\ninit x = 0.1, y = -0.99498743710662\n";
    let l = exponents(&format!("{pendulum}simulate 1 rtol 1e-11 atol 1e-11\nlyapunov 2000 spectrum"));
    assert_eq!(l.exponents.len(), 2, "{:?}", l.exponents);
    assert!(l.exponents.iter().all(|e| e.abs() < 0.01), "{:?}", l.exponents);
}

#[test]
fn plot_lyapunov_draws_the_convergence_of_the_last_exponents() {
    let (_, text) = errors(&format!("{}plot lyapunov", henon_heiles("1/8", 0.1)));
    assert!(text.contains("no Lyapunov exponents"), "{text}");
    let path = std::env::temp_dir().join("mech_lyapunov.png");
    let src = format!("{}lyapunov 50 spectrum\nplot lyapunov to \"{}\"", henon_heiles("1/8", -0.2), path.display());
    let reports = run(&src).unwrap_or_else(|e| panic!("{e}"));
    let wrote = reports.iter().find_map(|r| match r {
        Report::Wrote { content: mech::session::Written::Convergence { exponents, points }, .. } => {
            Some((*exponents, *points))
        }
        _ => None,
    });
    assert_eq!(wrote, Some((4, 1000)));
    assert!(std::fs::metadata(&path).expect("the figure is written").len() > 1000);
}
