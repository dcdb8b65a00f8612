//! Forces that use constraint forces (issue 17 item 6): Coulomb friction
//! −μ|N| sign(v) with N the multiplier of a contact constraint, against the
//! closed forms of a pushed box, a box sliding to rest, a box pushed down at
//! an angle and a box on an incline; Painlevé's rod, whose contact force
//! has no solution or two above the critical friction coefficient; a ladder
//! with friction at both ends (two coupled multipliers) against Newton–Euler
//! equations written by hand; and
//! SymPy's `CoulombKineticFriction` block (sympy/physics/mechanics/tests/
//! test_actuator.py, `TestCoulombKineticFriction`) ported.

use std::collections::HashMap;

use mech::numeric::ode::Undetermined;
use mech::{Engine, Method, RunSettings, StopReason};

use super::support::{assert_close, derive, eval_many, simulated};

/// A box of mass m on the ground y = 0, pushed by (P cos α, −P sin α)
/// (α = 0: horizontally), with Coulomb friction μ|N| against its sliding.
fn pushed_box(m: f64, mu: f64, push: f64, alpha: f64, v0: f64) -> String {
    format!(
        "param m = {m}, g = 9.81, mu = {mu}, P = {push}, alpha = {alpha}
coord x, y
particle box mass m at (x, y)
gravity (0, -g)
constraint ground: y = 0
force at (x, y) (P*cos(alpha) - mu*|ground|*sign(x'), -P*sin(alpha))
init x' = {v0}
"
    )
}

/// Simulates `src` to `t_end` with tight tolerances (or `settings`) and
/// returns the engine holding the run.
fn tight(t_end: f64) -> RunSettings {
    RunSettings::new(t_end).with_tolerances(1e-12, 1e-12)
}

/// Checks a run of a box sliding in +x with constant deceleration or
/// acceleration `a` from x = 0, x' = v0, and its normal force `normal`.
fn check_uniform(engine: &Engine, v0: f64, a: f64, normal: f64, what: &str) {
    let sim = engine.last_run().expect("a run");
    let trajectory = &sim.outcome.trajectory;
    let track = sim.multipliers.as_ref().expect("multipliers are recorded");
    assert_eq!(track.names, ["ground"]);
    assert!(trajectory.len() > 3, "{what}: samples");
    for (i, (t, y)) in trajectory.iter().enumerate() {
        let (x, xd) = (v0 * t + 0.5 * a * t * t, v0 + a * t);
        assert!((y[0] - x).abs() < 1e-10 * (1.0 + x.abs()), "{what}: x({t}) = {} vs {x}", y[0]);
        assert!((y[2] - xd).abs() < 1e-10 * (1.0 + xd.abs()), "{what}: x'({t}) = {} vs {xd}", y[2]);
        assert!(y[1].abs() < 1e-12 && y[3].abs() < 1e-12, "{what}: on the ground at t = {t}: {y:?}");
        assert_close(track.at(i)[0], normal, 1e-10, &format!("{what}: N at t = {t}"));
    }
}

#[test]
fn a_box_pushed_harder_than_friction_accelerates_at_p_minus_mu_m_g_over_m() {
    let (m, mu, push, g) = (2.0, 0.3, 10.0, 9.81);
    assert!(push > mu * m * g, "the push overcomes friction");
    let (engine, report) = simulated(&pushed_box(m, mu, push, 0.0, 0.5), tight(3.0));
    assert_eq!(report.stop, StopReason::Reached);
    check_uniform(&engine, 0.5, (push - mu * m * g) / m, m * g, "pushed box");
    // Starting at rest: sign(0) = 0, so no friction acts at the first instant; once
    // the push has started the box, kinetic friction does.
    let (engine, _) = simulated(&pushed_box(m, mu, push, 0.0, 0.0), tight(1.0));
    let sim = engine.last_run().expect("a run");
    let (t, y) = sim.outcome.trajectory.last().expect("samples");
    let a = (push - mu * m * g) / m;
    assert!((y[2] - a * t).abs() < 1e-6, "from rest: x'({t}) = {} vs {}", y[2], a * t);
}

#[test]
fn a_box_pushed_down_at_an_angle_presses_with_m_g_plus_p_sin_alpha() {
    let (m, mu, push, alpha, g) = (1.5, 0.25, 12.0, 0.4f64, 9.81);
    let normal = m * g + push * alpha.sin();
    let a = (push * alpha.cos() - mu * normal) / m;
    assert!(a > 0.0 && (normal - m * g).abs() > 1.0, "the case is not the horizontal one");
    let (engine, report) = simulated(&pushed_box(m, mu, push, alpha, 1.0), tight(2.0));
    assert_eq!(report.stop, StopReason::Reached);
    check_uniform(&engine, 1.0, a, normal, "pushed down at an angle");
}

#[test]
fn a_box_slides_to_rest_at_v0_over_mu_g() {
    let (m, mu, v0, g) = (2.0, 0.3, 3.0, 9.81);
    let stop = v0 / (mu * g);
    // While it slides, x = v0 t − μ g t²/2 and N = m g.
    let (engine, report) = simulated(&pushed_box(m, mu, 0.0, 0.0, v0), tight(0.99 * stop));
    assert_eq!(report.stop, StopReason::Reached);
    check_uniform(&engine, v0, -mu * g, m * g, "sliding to rest");
    // Past the stop, sign(x') changes at every step: a fixed-step method
    // dithers x' about 0 by at most μ g dt, and the box stays where it stopped.
    let dt = 1e-3;
    let settings = RunSettings::new(2.0 * stop).with_method(Method::Rk4).with_dt(dt);
    let (engine, report) = simulated(&pushed_box(m, mu, 0.0, 0.0, v0), settings);
    assert_eq!(report.stop, StopReason::Reached);
    let sim = engine.last_run().expect("a run");
    let rest = v0 * stop - 0.5 * mu * g * stop * stop;
    let first_stop = sim.outcome.trajectory.iter().find(|(_, y)| y[2] < mu * g * dt).map(|(t, _)| t);
    let first_stop = first_stop.expect("the box stops");
    assert!((first_stop - stop).abs() <= dt, "stopped at {first_stop}, expected {stop}");
    for (t, y) in sim.outcome.trajectory.iter().filter(|(t, _)| *t > stop + dt) {
        assert!(y[2].abs() <= 2.0 * mu * g * dt, "x'({t}) = {}", y[2]);
        let bound = mu * g * dt * (t - stop) + mu * g * dt * dt;
        assert!((y[0] - rest).abs() <= bound, "x({t}) = {} vs rest at {rest} (bound {bound})", y[0]);
    }
}

#[test]
fn a_box_slides_down_an_incline_against_friction() {
    // The incline y = −x tan β: the multiplier's force is λ (tan β, 1), of size
    // |λ|/cos β = N; friction −μ N along the motion (cos β, −sin β) sign(x').
    let (m, mu, beta, g) = (1.2, 0.2, 0.5f64, 9.81);
    let src = format!(
        "param m = {m}, g = {g}, mu = {mu}, beta = {beta}
coord x, y
particle box mass m at (x, y)
gravity (0, -g)
constraint incline: y = -tan(beta)*x
force at (x, y) (-mu*|incline|*sign(x'), mu*|incline|*tan(beta)*sign(x'))
init x' = 0.1, y' = -0.1*tan(beta)
"
    );
    let (engine, report) = simulated(&src, tight(2.0));
    assert_eq!(report.stop, StopReason::Reached);
    let sim = engine.last_run().expect("a run");
    let track = sim.multipliers.as_ref().expect("multipliers");
    let along = g * (beta.sin() - mu * beta.cos());
    let normal = m * g * beta.cos();
    assert!((normal - m * g).abs() > 0.5, "N is not m g");
    let s0 = 0.1 / beta.cos();
    for (i, (t, y)) in sim.outcome.trajectory.iter().enumerate() {
        let s = s0 * t + 0.5 * along * t * t;
        assert!((y[0] - s * beta.cos()).abs() < 1e-10, "x({t}) = {} vs {}", y[0], s * beta.cos());
        assert!((y[1] + s * beta.sin()).abs() < 1e-10, "y({t})");
        assert_close(track.at(i)[0].abs() / beta.cos(), normal, 1e-10, &format!("N at t = {t}"));
    }
}

/// Painlevé's rod: a uniform rod (mass m, half-length l, I = m l²/3 about
/// its centre) at angle θ to the ground, its lower end A = (x − l cos θ,
/// y − l sin θ) held on the ground and sliding with friction.
fn painleve_rod(mu: f64, theta: f64, x_rate: f64, theta_rate: f64) -> String {
    format!(
        "param m = 1, l = 1, g = 9.81, mu = {mu}
coord x, y, theta
body rod mass m at (x, y) inertia m*l^2/3 angle theta
gravity (0, -g)
let a = (x - l*cos(theta), y - l*sin(theta))
constraint ground: y = l*sin(theta)
force at a (-mu*|ground|*sign(a.x'), 0)
init theta = {theta}, y = l*sin({theta}), x' = {x_rate}, theta' = {theta_rate}, y' = l*cos({theta})*{theta_rate}
"
    )
}

/// The normal force of the rod on each side of N = 0 (closed form): with σ
/// the sign of A's velocity, N (1 + 3cos²θ ± 3μσ sinθ cosθ) = m (g − l sinθ θ'²)
/// (+ for N > 0, − for N < 0); the fixed points in their own half-lines.
fn painleve_normal_forces(mu: f64, theta: f64, sigma: f64, theta_rate: f64) -> Vec<f64> {
    let (m, l, g) = (1.0, 1.0, 9.81);
    let c = m * (g - l * theta.sin() * theta_rate * theta_rate);
    let k = 3.0 * mu * sigma * theta.sin() * theta.cos();
    let base = 1.0 + 3.0 * theta.cos().powi(2);
    let mut roots = Vec::new();
    let positive = c / (base + k);
    if positive > 0.0 {
        roots.push(positive);
    }
    let negative = c / (base - k);
    if negative < 0.0 {
        roots.push(negative);
    }
    roots
}

fn undetermined(report: &mech::engine::SimReport) -> &Undetermined {
    match &report.stop {
        StopReason::Undetermined { at, .. } => at,
        other => panic!("expected the motion to be undetermined, found {other:?}"),
    }
}

#[test]
fn painleve_rod_below_the_critical_friction_has_the_closed_form_normal_force() {
    let (mu, theta) = (0.5, 1.1);
    // A slides towards −x: σ = −1.
    let (engine, report) = simulated(&painleve_rod(mu, theta, -1.0, 0.0), tight(0.05));
    assert_eq!(report.stop, StopReason::Reached);
    let expected = painleve_normal_forces(mu, theta, -1.0, 0.0);
    assert_eq!(expected.len(), 1, "one solution below the critical μ");
    let track = engine.last_run().and_then(|s| s.multipliers.as_ref()).expect("multipliers");
    assert_close(track.at(0)[0], expected[0], 1e-10, "N at the start");
}

#[test]
fn painleve_rod_above_the_critical_friction_has_no_solution_or_two() {
    let theta: f64 = 1.1;
    // The critical coefficient at θ: (1 + 3cos²θ)/(3 sinθ cosθ), 4/3 at its least.
    let critical = (1.0 + 3.0 * theta.cos().powi(2)) / (3.0 * theta.sin() * theta.cos());
    let mu = 2.0;
    assert!(mu > critical && critical > 4.0 / 3.0 - 1e-9);
    // At rest in θ, sliding towards −x: m(g − …) > 0 and no N fits.
    assert!(painleve_normal_forces(mu, theta, -1.0, 0.0).is_empty());
    let (_, report) = simulated(&painleve_rod(mu, theta, -1.0, 0.0), tight(1.0));
    let at = undetermined(&report);
    assert_eq!(at.solutions, 0, "{:?}", report.stop);
    assert_eq!(at.t, 0.0);
    assert!((at.state[2] - theta).abs() < 1e-12 && (at.state[3] + 1.0).abs() < 1e-12, "{:?}", at.state);
    // Spinning fast enough that m(g − l sinθ θ'²) < 0: two values of N fit.
    let (x_rate, theta_rate) = (-10.0, 5.0);
    assert!(x_rate + theta.sin() * theta_rate < 0.0, "A still slides towards −x");
    assert_eq!(painleve_normal_forces(mu, theta, -1.0, theta_rate).len(), 2);
    let (_, report) = simulated(&painleve_rod(mu, theta, x_rate, theta_rate), tight(1.0));
    assert_eq!(undetermined(&report).solutions, 2, "{:?}", report.stop);
    // The session says so in words, with the state.
    let script = format!("{}simulate 1\n", painleve_rod(mu, theta, -1.0, 0.0));
    let text = match super::support::run(&script) {
        Ok(reports) => format!("{reports:?}"),
        Err(rendered) => rendered,
    };
    assert!(text.contains("Painlevé") && text.contains("theta = "), "{text}");
}

#[test]
fn sympy_coulomb_kinetic_friction_block_on_a_surface() {
    // SymPy's `CoulombKineticFriction(mu_k, m*g, pathway, v_s=…, mu_s=…, sigma=…)` on a block at
    // q > 0 gives the force −(g m μ_k + (g m μ_s − g m μ_k) exp(−q'²/v_s²)) sign(q') − σ q'
    // on it, the normal force m g given. Here the normal force is the ground's multiplier.
    let src = "param m = 2, g = 9.81, mu_k = 0.3, mu_s = 0.5, v_s = 0.7, sigma = 0.4
coord q, y
particle block mass m at (q, y)
gravity (0, -g)
constraint ground: y = 0
force at (q, y) (-(mu_k*|ground| + (mu_s - mu_k)*|ground|*exp(-(q'/v_s)^2))*sign(q') - sigma*q', 0)
";
    let system = derive(src);
    let model = &system.model;
    let (m, g, mu_k, mu_s, v_s, sigma) = (2.0, 9.81, 0.3, 0.5, 0.7, 0.4);
    let symbol = |name: &str| model.arena.find_symbol(name).expect("a symbol");
    let mut rng = mech::symbolic::identity::Rng::new(17);
    for _ in 0..20 {
        let (q, qd) = (rng.uniform(0.1, 3.0), rng.uniform(-2.0, 2.0));
        let values: HashMap<_, _> = [
            ("m", m),
            ("g", g),
            ("mu_k", mu_k),
            ("mu_s", mu_s),
            ("v_s", v_s),
            ("sigma", sigma),
            ("q", q),
            ("q'", qd),
            ("y", 0.0),
            ("y'", 0.0),
            ("ground", m * g),
        ]
        .into_iter()
        .map(|(name, v)| (symbol(name), v))
        .collect();
        let forcing = eval_many(&model.arena, &system.forcing, &values);
        let sympy =
            -(g * m * mu_k + (g * m * mu_s - g * m * mu_k) * (-qd * qd / (v_s * v_s)).exp()) * qd.signum() - sigma * qd;
        assert_close(forcing[0], sympy, 1e-13, &format!("Q_q at q' = {qd}"));
    }
    // Its motion: N = m g throughout.
    let run = format!("{src}init q = 1, q' = 2\n");
    let (engine, report) = simulated(&run, tight(0.3));
    assert_eq!(report.stop, StopReason::Reached);
    let sim = engine.last_run().expect("a run");
    let track = sim.multipliers.as_ref().expect("multipliers");
    assert!((0..sim.outcome.trajectory.len()).all(|i| (track.at(i)[0] - m * g).abs() < 1e-10));
}

#[test]
fn equilibria_refuse_a_force_that_uses_a_constraint_force_at_rest_but_take_friction() {
    // Friction −μ|N| sign(x') vanishes at rest: the box is in equilibrium anywhere on the ground.
    let friction = format!("{}equilibria\n", pushed_box(2.0, 0.3, 0.0, 0.0, 0.0));
    assert!(super::support::run(&friction).is_ok());
    // A force proportional to N at rest is a coupled system at rest too.
    let coupled = "coord x, y\nparticle p mass 1 at (x, y)\ngravity (0, -9.81)\nV = x^2\n\
                   constraint ground: y = 0\nforce on x 0.1*ground\n";
    let mut engine = Engine::from_source("coupled.mech", coupled).expect("loads");
    let error = engine.equilibria(&mech::SearchSettings::default()).expect_err("refused");
    assert_eq!(error.code().0, "multiplier-force-at-rest", "{error}");
    // Its motion is found: x'' = 0.1 N − 2x with N = 9.81.
    let script = format!("{coupled}print x''\n");
    let text = format!("{:?}", super::support::run(&script).expect("runs"));
    assert!(text.contains("0.981"), "{text}");
}

/// The values of the `print` commands of a script, in order.
fn printed_values(script: &str) -> Vec<f64> {
    let reports = super::support::run(script).unwrap_or_else(|e| panic!("{e}"));
    reports
        .iter()
        .filter_map(|r| match r {
            mech::Report::Print(mech::session::report::PrintReport { value: Some(v), .. }) => Some(v[0]),
            _ => None,
        })
        .collect()
}

#[test]
fn a_ladder_sliding_down_a_wall_with_friction_at_both_ends() {
    // Two contacts, both in the forces: a rod (mass m, half-length l,
    // I = m l²/3, centre (x, y), angle θ from the floor) with its foot
    // B = (x − l cosθ, y − l sinθ) on the floor and its top
    // A = (x + l cosθ, y + l sinθ) against the wall x = 0 on its right.
    // The wall's multiplier λ2 is its force along +x (negative: it pushes
    // the ladder away). Newton–Euler by hand, with f1 = −μ1|N1|σB and
    // f2 = −μ2|λ2|σA, σB = sign(B.x') = −1 and σA = sign(A.y') = −1 as it
    // slides down:
    //   m x'' = f1 + λ2,   m y'' = N1 − m g + f2,
    //   I θ'' = −l cosθ N1 + l sinθ f1 + l cosθ f2 − l sinθ λ2,
    //   x'' = l sinθ θ'' + l cosθ θ'²,   y'' = l cosθ θ'' − l sinθ θ'².
    let (m, l, g, mu1, mu2, theta, rate) = (1.5, 0.8, 9.81, 0.3, 0.2, 1.0f64, -0.5);
    let script = format!(
        "param m = {m}, l = {l}, g = {g}, mu1 = {mu1}, mu2 = {mu2}
coord x, y, theta
body ladder mass m at (x, y) inertia m*l^2/3 angle theta
gravity (0, -g)
let foot = (x - l*cos(theta), y - l*sin(theta))
let top = (x + l*cos(theta), y + l*sin(theta))
constraint floor: y = l*sin(theta)
constraint wall: x + l*cos(theta) = 0
force at foot (-mu1*|floor|*sign(foot.x'), 0)
force at top (0, -mu2*|wall|*sign(top.y'))
init theta = {theta}, x = -l*cos({theta}), y = l*sin({theta}), theta' = {rate}
init x' = l*sin({theta})*{rate}, y' = l*cos({theta})*{rate}
print x''
print y''
print theta''
print floor
print wall
"
    );
    let v = printed_values(&script);
    let (xa, ya, ta, n1, l2) = (v[0], v[1], v[2], v[3], v[4]);
    let (s, c, inertia) = (theta.sin(), theta.cos(), m * l * l / 3.0);
    let (sigma_b, sigma_a) = (-1.0, -1.0);
    assert!(n1 > 0.0 && l2 < 0.0, "the floor pushes up and the wall pushes away: N1 = {n1}, λ2 = {l2}");
    let (f1, f2) = (-mu1 * n1.abs() * sigma_b, -mu2 * l2.abs() * sigma_a);
    let residuals = [
        m * xa - (f1 + l2),
        m * ya - (n1 - m * g + f2),
        inertia * ta - (-l * c * n1 + l * s * f1 + l * c * f2 - l * s * l2),
        xa - (l * s * ta + l * c * rate * rate),
        ya - (l * c * ta - l * s * rate * rate),
    ];
    for (i, r) in residuals.iter().enumerate() {
        assert!(r.abs() < 1e-10, "equation {i}: residual {r:e} ({v:?})");
    }
    // Friction changes the contact forces.
    let frictionless = script.replace("mu1 = 0.3", "mu1 = 0").replace("mu2 = 0.2", "mu2 = 0");
    let w = printed_values(&frictionless);
    assert!((w[3] - n1).abs() > 1e-3 && (w[4] - l2).abs() > 1e-3, "{w:?} vs {v:?}");
}
