//! Hamiltonian mechanics (issue 8): H from the Legendre transform against
//! closed forms, H(q, p(q, q')) against the energy function h(q, q'),
//! canonical against Lagrangian simulations, and long symplectic runs.

use std::collections::HashMap;

use mech::derive::System;
use mech::derive::hamiltonian::{Hamiltonian, HamiltonianForm, TransformOptions};
use mech::numeric::ode::{Method, NoMonitor, Options};
use mech::session::Report;
use mech::simulation::{CanonicalRhs, CompiledHamiltonian, simulate_canonical};
use mech::symbolic::identity::Rng;

use super::support::{State, assert_close, derive, errors, run};

const SPRING_ON_A_TABLE: &str = "
param m = 1.5, k = 4, a = 0.8
coord r, phi: angle
L = 1/2*m*(r'^2 + r^2*phi'^2) - 1/2*k*(r - a)^2
init r = 1.2, phi' = 0.8
";

const DOUBLE_PENDULUM: &str = "
param m1 = 1.5, m2 = 0.7, l1 = 1.1, l2 = 0.8, g = 9.81
coord theta1: angle, theta2: angle
let r1 = l1*(sin(theta1), -cos(theta1))
let r2 = r1 + l2*(sin(theta2), -cos(theta2))
particle a mass m1 at r1
particle b mass m2 at r2
gravity (0, -g)
init theta1 = 0.5, theta2 = -0.3
";

const CHARGED_PARTICLE: &str = "
param m = 1.3, q = 0.9, B = 2.5
coord x, y
let A = B/2*(-y, x)
L = 1/2*m*(x'^2 + y'^2) + q*dot(A, (x', y'))
init x = 1, x' = 0.4, y' = 1
";

/// A random state with the momenta p = ∂L/∂q' filled in as `p_<coord>`.
fn random_phase_state(system: &System, h: &Hamiltonian, rng: &mut Rng) -> State {
    let mut s = State::random(system, rng);
    for (a, &p) in h.momenta.iter().enumerate() {
        let value = s.eval(system, system.momenta[a]);
        s.values.insert(h.arena.symbol_name(p).to_string(), value);
    }
    s
}

fn exact(h: &Hamiltonian) -> &mech::derive::hamiltonian::ExactHamiltonian {
    h.exact().expect("the exact form")
}

fn compile(system: &System, h: &Hamiltonian) -> CompiledHamiltonian {
    let params = system.model.parameter_values(&HashMap::new());
    CompiledHamiltonian::compile(system, h, params).expect("compiles")
}

/// The final state of the `i`-th simulation among the reports.
fn final_state(reports: &[Report], i: usize) -> HashMap<String, f64> {
    let sims: Vec<_> = reports
        .iter()
        .filter_map(|r| match r {
            Report::Simulation(s) => Some(s),
            _ => None,
        })
        .collect();
    sims[i].state.iter().cloned().collect()
}

#[test]
fn spring_on_a_table_has_the_closed_form_hamiltonian() {
    let sys = derive(SPRING_ON_A_TABLE);
    let h = Hamiltonian::derive(&sys).expect("quadratic L");
    assert_eq!(h.blocks, vec![vec![0], vec![1]]);
    assert!(!h.separable && h.energy_conserved);
    let e = exact(&h);
    let mut rng = Rng::new(8);
    for _ in 0..50 {
        let s = random_phase_state(&sys, &h, &mut rng);
        let (m, k, a, r) = (s.get("m"), s.get("k"), s.get("a"), s.get("r"));
        let (pr, pphi) = (s.get("p_r"), s.get("p_phi"));
        let closed = pr * pr / (2.0 * m) + pphi * pphi / (2.0 * m * r * r) + 0.5 * k * (r - a).powi(2);
        assert_close(s.eval_in(&h.arena, e.h), closed, 1e-12, "H");
        // Hamilton's equations.
        assert_close(s.eval_in(&h.arena, e.coordinate_rates[0]), pr / m, 1e-12, "r'");
        assert_close(s.eval_in(&h.arena, e.coordinate_rates[1]), pphi / (m * r * r), 1e-12, "phi'");
        assert_close(
            s.eval_in(&h.arena, e.momentum_rates[0]),
            pphi * pphi / (m * r.powi(3)) - k * (r - a),
            1e-12,
            "p_r'",
        );
        assert_close(s.eval_in(&h.arena, e.momentum_rates[1]), 0.0, 1e-12, "p_phi'");
    }
}

#[test]
fn the_printed_hamiltonian_parses_back_to_its_value() {
    let reports = run(&format!("{SPRING_ON_A_TABLE}\nhamiltonian\n")).expect("runs");
    let Some(Report::Hamiltonian(report)) = reports.first() else { panic!("expected a hamiltonian report") };
    let text = report.hamiltonian.clone().expect("exact form");
    // `print` of the printed H evaluates it at the initial state, with p from init.
    let reports = run(&format!("{SPRING_ON_A_TABLE}\nhamiltonian\nprint {text}\nprint p_phi\n")).expect("runs");
    let values: Vec<f64> = reports
        .iter()
        .filter_map(|r| match r {
            Report::Print(mech::session::report::PrintReport { value: Some(v), .. }) => Some(v[0]),
            _ => None,
        })
        .collect();
    let (m, k, a, r0, w0) = (1.5, 4.0, 0.8, 1.2, 0.8);
    let p_phi = m * r0 * r0 * w0;
    assert_close(values[0], p_phi * p_phi / (2.0 * m * r0 * r0) + 0.5 * k * (r0 - a) * (r0 - a), 1e-12, "H(init)");
    assert_close(values[1], p_phi, 1e-12, "p_phi(init)");
    let json = mech::session::output::json::render(&reports[0]).expect("finite");
    assert_eq!(json["form"], "exact");
    assert_eq!(json["hamiltonian"], text.as_str());
}

#[test]
fn double_pendulum_hamiltonian_equals_the_energy_function() {
    let sys = derive(DOUBLE_PENDULUM);
    let h = Hamiltonian::derive(&sys).expect("quadratic L");
    assert_eq!(h.blocks, vec![vec![0, 1]], "the two angles are coupled through M");
    let e = exact(&h);
    let mut rng = Rng::new(12);
    for _ in 0..100 {
        let s = random_phase_state(&sys, &h, &mut rng);
        assert_close(s.eval_in(&h.arena, e.h), s.eval_in(&h.arena, sys.energy), 1e-12, "H(q, p(q, q')) = h(q, q')");
        for (a, c) in sys.model.coords.iter().enumerate() {
            let v = s.get(&format!("{}'", c.name));
            assert_close(s.eval_in(&h.arena, e.coordinate_rates[a]), v, 1e-12, "∂H/∂p = q'");
            let lagrangian_rate = s.eval_in(&h.arena, h.momentum_rates_at_velocities[a]);
            assert_close(s.eval_in(&h.arena, e.momentum_rates[a]), lagrangian_rate, 1e-11, "-∂H/∂q = ∂L/∂q");
        }
    }
}

#[test]
fn triple_pendulum_is_inverted_as_one_three_by_three_block() {
    let sys = derive(
        "param m = 1.2, l = 0.9, g = 9.81
         coord a: angle, b: angle, c: angle
         let r1 = l*(sin(a), -cos(a))
         let r2 = r1 + l*(sin(b), -cos(b))
         let r3 = r2 + 1.3*l*(sin(c), -cos(c))
         particle p1 mass m at r1
         particle p2 mass 2*m at r2
         particle p3 mass m at r3
         gravity (0, -g)",
    );
    let h = Hamiltonian::derive(&sys).expect("quadratic L");
    assert_eq!(h.blocks, vec![vec![0, 1, 2]]);
    let e = exact(&h);
    let mut rng = Rng::new(3);
    for _ in 0..50 {
        let s = random_phase_state(&sys, &h, &mut rng);
        assert_close(s.eval_in(&h.arena, e.h), s.eval_in(&h.arena, sys.energy), 1e-11, "H = h");
        for (a, c) in sys.model.coords.iter().enumerate() {
            assert_close(s.eval_in(&h.arena, e.coordinate_rates[a]), s.get(&format!("{}'", c.name)), 1e-11, "q'");
        }
    }
}

#[test]
fn structured_form_gives_the_same_equations_as_the_exact_form() {
    let sys = derive(DOUBLE_PENDULUM);
    let exact_h = Hamiltonian::derive(&sys).expect("exact");
    let structured_h = Hamiltonian::derive_with(&sys, TransformOptions { max_exact_block: 0 }).expect("structured");
    assert!(matches!(structured_h.form, HamiltonianForm::Structured { largest_block: 2 }));
    let (ce, cs) = (compile(&sys, &exact_h), compile(&sys, &structured_h));
    let (mut re, mut rs) = (CanonicalRhs::new(&ce), CanonicalRhs::new(&cs));
    let mut rng = Rng::new(5);
    let (mut de, mut ds) = ([0.0; 4], [0.0; 4]);
    for _ in 0..50 {
        let y: Vec<f64> = (0..4).map(|_| rng.uniform(-2.0, 2.0)).collect();
        let t = rng.uniform(0.0, 3.0);
        use mech::numeric::ode::OdeSystem;
        re.rhs(t, &y, &mut de).expect("regular");
        rs.rhs(t, &y, &mut ds).expect("regular");
        for i in 0..4 {
            assert_close(de[i], ds[i], 1e-11, &format!("component {i}"));
        }
        assert_close(re.hamiltonian(t, &y).unwrap(), rs.hamiltonian(t, &y).unwrap(), 1e-12, "H");
    }
}

#[test]
fn charged_particle_in_a_uniform_field() {
    let sys = derive(CHARGED_PARTICLE);
    let h = Hamiltonian::derive(&sys).expect("quadratic L");
    let e = exact(&h);
    let mut rng = Rng::new(21);
    for _ in 0..50 {
        let s = random_phase_state(&sys, &h, &mut rng);
        let (m, q, b, x, y) = (s.get("m"), s.get("q"), s.get("B"), s.get("x"), s.get("y"));
        let (ax, ay) = (-b * y / 2.0, b * x / 2.0);
        let (kx, ky) = (s.get("p_x") - q * ax, s.get("p_y") - q * ay);
        assert_close(s.eval_in(&h.arena, e.h), (kx * kx + ky * ky) / (2.0 * m), 1e-12, "H = |p - qA|²/2m");
    }
    assert!(!h.separable, "T depends on q through A");

    // Canonical and Lagrangian runs agree with each other and with the
    // circular orbit of angular frequency ω = qB/m.
    let script = format!(
        "{CHARGED_PARTICLE}
         simulate 4 canonical rtol 1e-12 atol 1e-12
         simulate 4 rtol 1e-12 atol 1e-12
         simulate 4 dt 0.01 method rk4 canonical
         simulate 4 dt 0.01 method rk4"
    );
    let reports = run(&script).expect("runs");
    let (m, q, b): (f64, f64, f64) = (1.3, 0.9, 2.5);
    let w = q * b / m;
    let t = 4.0;
    let (vx, vy) = (0.4, 1.0);
    let x = 1.0 + (vx * (w * t).sin() + vy * (1.0 - (w * t).cos())) / w;
    let y = (vx * ((w * t).cos() - 1.0) + vy * (w * t).sin()) / w;
    let (vxt, vyt) = (vx * (w * t).cos() + vy * (w * t).sin(), -vx * (w * t).sin() + vy * (w * t).cos());
    for (canonical, lagrangian, tol) in [(0, 1, 1e-9), (2, 3, 1e-12)] {
        let (c, l) = (final_state(&reports, canonical), final_state(&reports, lagrangian));
        assert_close(c["x"], l["x"], tol, "x");
        assert_close(c["y"], l["y"], tol, "y");
        assert_close(c["p_x"], m * l["x'"] - q * b * l["y"] / 2.0, tol, "p_x");
        assert_close(c["p_y"], m * l["y'"] + q * b * l["x"] / 2.0, tol, "p_y");
    }
    let c = final_state(&reports, 0);
    assert_close(c["x"], x, 1e-9, "x(t) on the circle");
    assert_close(c["y"], y, 1e-9, "y(t) on the circle");
    assert_close(c["p_x"], m * vxt + q * (-b * y / 2.0), 1e-9, "p_x(t)");
    assert_close(c["p_y"], m * vyt + q * (b * x / 2.0), 1e-9, "p_y(t)");
}

#[test]
fn a_driven_pendulum_has_a_time_dependent_velocity_map() {
    // The pivot moves as x_s = A cos(Ω t): b(q, t) ≠ 0 and H depends on t.
    let src = "param m = 1, l = 1, g = 9.81, A = 0.1, W = 3
               coord theta: angle
               particle bob mass m at (A*cos(W*t) + l*sin(theta), -l*cos(theta))
               gravity (0, -g)
               init theta = 0.4";
    let sys = derive(src);
    let h = Hamiltonian::derive(&sys).expect("quadratic L");
    assert!(!h.separable && !h.energy_conserved);
    let e = exact(&h);
    let mut rng = Rng::new(4);
    for _ in 0..30 {
        let s = random_phase_state(&sys, &h, &mut rng);
        assert_close(s.eval_in(&h.arena, e.h), s.eval_in(&h.arena, sys.energy), 1e-12, "H = h");
    }
    let reports = run(&format!("{src}\nsimulate 5 canonical rtol 1e-12 atol 1e-12\nsimulate 5 rtol 1e-12 atol 1e-12"))
        .expect("runs");
    let (c, l) = (final_state(&reports, 0), final_state(&reports, 1));
    assert_close(c["theta"], l["theta"], 1e-9, "theta");
    let (theta, w, t): (f64, f64, f64) = (l["theta"], 3.0, 5.0);
    let p = l["theta'"] - 0.1 * w * (w * t).sin() * theta.cos();
    assert_close(c["p_theta"], p, 1e-9, "p_theta = m l² θ' + m l ẋ_s cos θ");
}

#[test]
fn four_coupled_coordinates_use_the_structured_form() {
    let src = "param m = 1, l = 1, g = 9.81
               coord a: angle, b: angle, c: angle, d: angle
               let r1 = l*(sin(a), -cos(a))
               let r2 = r1 + l*(sin(b), -cos(b))
               let r3 = r2 + l*(sin(c), -cos(c))
               let r4 = r3 + l*(sin(d), -cos(d))
               particle p1 mass m at r1
               particle p2 mass m at r2
               particle p3 mass m at r3
               particle p4 mass m at r4
               gravity (0, -g)
               init a = 0.3, d = -0.2, b' = 0.5
               hamiltonian
               simulate 3 canonical rtol 1e-12 atol 1e-12
               simulate 3 rtol 1e-12 atol 1e-12";
    let reports = run(src).expect("runs");
    let Some(Report::Hamiltonian(report)) = reports.first() else { panic!("expected a hamiltonian report") };
    assert!(report.hamiltonian.is_none(), "no explicit H for four coupled coordinates");
    assert_eq!(report.mass_matrix.len(), 4);
    let (c, l) = (final_state(&reports, 0), final_state(&reports, 1));
    for name in ["a", "b", "c", "d"] {
        assert_close(c[name], l[name], 1e-9, name);
    }
}

#[test]
fn block_diagonal_mass_matrices_are_inverted_block_by_block() {
    // A double pendulum beside an independent cart: blocks {θ1, θ2} and {x}.
    let sys = derive(&format!(
        "{DOUBLE_PENDULUM}\ncoord x\nparam M = 2, k = 3\nparticle cart mass M at (x, 5)\nV = 1/2*k*x^2"
    ));
    let h = Hamiltonian::derive(&sys).expect("quadratic L");
    assert_eq!(h.blocks, vec![vec![0, 1], vec![2]]);
    let e = exact(&h);
    let mut rng = Rng::new(9);
    for _ in 0..30 {
        let s = random_phase_state(&sys, &h, &mut rng);
        assert_close(s.eval_in(&h.arena, e.h), s.eval_in(&h.arena, sys.energy), 1e-12, "H = h");
    }
}

/// max |H − H₀| / |H₀| over samples `from..to` of a (q, p) trajectory.
fn drift(rhs: &mut CanonicalRhs<'_>, traj: &mech::numeric::ode::Trajectory, to: usize) -> f64 {
    let h0 = rhs.hamiltonian(traj.t[0], traj.state(0)).unwrap();
    (0..to).map(|i| (rhs.hamiltonian(traj.t[i], traj.state(i)).unwrap() - h0).abs() / h0.abs()).fold(0.0, f64::max)
}

#[test]
fn a_long_canonical_run_keeps_the_energy_bounded() {
    let src = "param m = 1, l = 1, g = 9.81
               coord theta: angle
               particle bob mass m at l*(sin(theta), -cos(theta))
               gravity (0, -g)";
    let sys = derive(src);
    let h = Hamiltonian::derive(&sys).expect("quadratic L");
    assert!(h.separable && h.verlet_applies(), "H = p²/2ml² − mgl cos θ");
    let compiled = compile(&sys, &h);
    let period = 2.0 * std::f64::consts::PI * (1.0f64 / 9.81).sqrt();
    let y0 = compiled.phase_point(0.0, &[1.0], &[0.0]);
    // 10⁵ periods at 20 steps per period, 4000 samples.
    let t_end = 1e5 * period;
    let options = Options::new(0.0, t_end).with_step(period / 20.0).with_dt(t_end / 4000.0).with_max_steps(3_000_000);
    let sim = simulate_canonical(&compiled, &y0, Method::Verlet, &options, &mut NoMonitor).expect("starts");
    assert!(sim.outcome.stop.is_reached());
    assert_eq!(sim.outcome.steps, 2_000_000);
    let traj = &sim.outcome.trajectory;
    let mut rhs = CanonicalRhs::new(&compiled);
    let early = drift(&mut rhs, traj, traj.len() / 40);
    let whole = drift(&mut rhs, traj, traj.len());
    // Störmer–Verlet's energy error oscillates at O((hω)²) and does not grow.
    assert!(whole < 3e-2, "|ΔH/H| = {whole}");
    assert!(whole < 1.5 * early, "secular drift: {early} over the first 2.5%, {whole} over the run");

    // The same steps with RK4, which is not symplectic, drift steadily.
    let short = Options::new(0.0, 1e3 * period).with_step(period / 20.0).with_dt(1e3 * period / 400.0);
    let rk4 = simulate_canonical(&compiled, &y0, Method::Rk4, &short, &mut NoMonitor).expect("starts");
    let rk4_traj = &rk4.outcome.trajectory;
    let rk4_early = drift(&mut rhs, rk4_traj, rk4_traj.len() / 40);
    let rk4_whole = drift(&mut rhs, rk4_traj, rk4_traj.len());
    assert!(rk4_whole > 10.0 * rk4_early, "RK4 drift {rk4_early} → {rk4_whole}");
}

#[test]
fn gauss4_keeps_the_double_pendulum_hamiltonian() {
    let reports = run(&format!("{DOUBLE_PENDULUM}\nsimulate 20 dt 0.005 canonical")).expect("runs");
    let Some(Report::Simulation(s)) = reports.first() else { panic!("expected a simulation") };
    assert_eq!(s.method.name(), "gauss4", "a conservative non-separable H with a step gets Gauss4");
    let energy = s.energy.as_ref().expect("H is conserved");
    assert!(energy.max_rel_drift < 1e-9, "drift {}", energy.max_rel_drift);
}

#[test]
fn export_writes_momenta_and_velocities_of_a_canonical_run() {
    let path = std::env::temp_dir().join(format!("mech_canonical_{}.csv", std::process::id()));
    let p = path.display().to_string().replace('\\', "/");
    run(&format!("{SPRING_ON_A_TABLE}\nsimulate 2 dt 0.5 canonical\nexport \"{p}\" p_phi, p_r - m*r', phi'"))
        .expect("runs");
    let csv = std::fs::read_to_string(&path).expect("written");
    let _ = std::fs::remove_file(&path);
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,r,phi,p_r,p_phi,p_phi,p_r - m*r',phi'"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 5);
    let p_phi = 1.5 * 1.2 * 1.2 * 0.8;
    for row in &rows {
        assert_close(row[4], p_phi, 1e-12, "p_phi is conserved");
        assert_close(row[5], p_phi, 1e-12, "column p_phi");
        assert_close(row[6], 0.0, 1e-12, "p_r = m r'");
        assert_close(row[7], p_phi / (1.5 * row[1] * row[1]), 1e-12, "phi' = p_phi/(m r²)");
    }
}

#[test]
fn bad_canonical_requests_are_located_errors() {
    let cases: &[(&str, &str, &str)] = &[
        (
            "param m = 1, c = 10\ncoord x\nL = -m*c^2*sqrt(1 - x'^2/c^2)\nhamiltonian\n",
            "3:1",
            "not quadratic in the velocities (x')",
        ),
        ("param m = 1, p_x = 2\ncoord x\nL = 1/2*m*x'^2 - p_x*x\nhamiltonian\n", "1:14", "`p_x` already names"),
        (
            "param m = 1\ncoord x, y\nL = 1/2*m*(x'^2 + y'^2) + x*y'\nsimulate 1 dt 0.1 canonical method verlet\n",
            "4:36",
            "separable",
        ),
        (
            "param m = 1, c = 1\ncoord x\nL = 1/2*m*x'^2 - x^2\ndissipation 1/2*c*x'^2\nsimulate 1 dt 0.1 method verlet canonical\n",
            "5:26",
            "depends on the velocities",
        ),
    ];
    for &(src, at, words) in cases {
        let (d, text) = errors(src);
        assert!(d.has_errors());
        assert!(text.contains(&format!("bad.mech:{at}")), "expected bad.mech:{at} in:\n{text}");
        assert!(text.contains(words), "expected `{words}` in:\n{text}");
    }
}

#[test]
fn the_lagrangian_path_is_unchanged_by_a_canonical_run() {
    let reports = run(&format!(
        "{DOUBLE_PENDULUM}\nsimulate 2 rtol 1e-11 atol 1e-11\nsimulate 2 canonical\nsimulate 2 rtol 1e-11 atol 1e-11"
    ))
    .expect("runs");
    let (a, b) = (final_state(&reports, 0), final_state(&reports, 2));
    assert_eq!(a, b);
    assert!(a.contains_key("theta1'") && final_state(&reports, 1).contains_key("p_theta1"));
}

#[test]
fn gauss4_converges_from_a_momentum_at_rest() {
    // p_r starts at exactly zero, so its relative change jumps between
    // fixed-point iterations; that is not divergence.
    let reports = run(&format!(
        "{SPRING_ON_A_TABLE}\nsimulate 10 dt 0.01 method gauss4 canonical\nsimulate 10 canonical rtol 1e-12 atol 1e-12"
    ))
    .expect("runs");
    let (g, d) = (final_state(&reports, 0), final_state(&reports, 1));
    for name in ["r", "phi", "p_r", "p_phi"] {
        assert_close(g[name], d[name], 1e-8, name);
    }
}

#[test]
fn canonical_kernels_jit_vs_eval() {
    let sys = derive(DOUBLE_PENDULUM);
    let h = Hamiltonian::derive(&sys).expect("quadratic L");
    let compiled = compile(&sys, &h);
    let mut rhs = CanonicalRhs::new(&compiled);
    let e = exact(&h);
    let mut rng = Rng::new(77);
    let mut dy = [0.0; 4];
    for _ in 0..50 {
        let s = random_phase_state(&sys, &h, &mut rng);
        let y = [s.get("theta1"), s.get("theta2"), s.get("p_theta1"), s.get("p_theta2")];
        use mech::numeric::ode::OdeSystem;
        rhs.rhs(s.get("t"), &y, &mut dy).expect("regular");
        let expected: Vec<f64> =
            e.coordinate_rates.iter().chain(&e.momentum_rates).map(|&x| s.eval_in(&h.arena, x)).collect();
        for i in 0..4 {
            assert_eq!(dy[i].to_bits(), expected[i].to_bits(), "component {i}");
        }
        assert_eq!(rhs.hamiltonian(s.get("t"), &y).unwrap().to_bits(), s.eval_in(&h.arena, e.h).to_bits(), "H");
    }
}

#[test]
fn odd_models_give_located_errors_or_reports_never_panics() {
    let commands = "hamiltonian\nsimulate 1 canonical\nsimulate 1 dt 0.1 canonical\nprint p_x\n";
    let models = [
        // Not quadratic in the velocities.
        "coord x\nL = x'^4/4 + x'^2/2 - x^2/2\n",
        "coord x\nL = exp(x') - x^2\n",
        // A mass matrix singular at the initial state (the origin of polar coordinates).
        "coord x, y\nparticle p mass 1 at x*(cos(y), sin(y))\ninit y' = 1\n",
        // An indefinite mass matrix.
        "coord x, y\nL = x'*y' - x^2 - y^2\ninit x = 1\n",
        // A velocity-dependent force and a force growing without bound.
        "coord x\nL = 1/2*x'^2\nforce on x x'^3\ninit x' = 1\n",
        // Momentum names that clash.
        "coord x\nlet p_x = 2\nL = 1/2*x'^2 - p_x*x\n",
    ];
    for model in models {
        if let Err(text) = run(&format!("{model}{commands}")) {
            assert!(
                text.contains("error:") && text.contains("test.mech:"),
                "an unlocated error for {model:?}:\n{text}"
            );
        }
    }
}
