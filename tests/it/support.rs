//! Helpers shared by the integration tests: load a model from source,
//! evaluate its derived expressions at a state, and check diagnostics.

use std::collections::HashMap;

use mech::derive::System;
use mech::session::{Mode, Report, Session};
use mech::symbolic::identity::Rng;
use mech::symbolic::{ExprId, SymbolId};
use mech::syntax::diagnostic::Diagnostics;

/// Loads a model (statements only) and derives it, panicking with the
/// rendered diagnostics on error.
pub fn derive(src: &str) -> System {
    let mut session = Session::new(Mode::Script);
    let id = session.add_source("test.mech", src);
    if let Err(d) = session.load_model_only(id) {
        panic!("{}", mech::syntax::render::render(session.sources(), &d, false));
    }
    session.system().expect("derived").clone()
}

/// Runs a whole script and returns its reports, or the diagnostics rendered.
pub fn run(src: &str) -> Result<Vec<Report>, String> {
    let mut session = Session::new(Mode::Script);
    let id = session.add_source("test.mech", src);
    let mut reports = Vec::new();
    session
        .run_source(id, &mut |_, r| reports.push(r))
        .map_err(|d| mech::syntax::render::render(session.sources(), &d, false))?;
    Ok(reports)
}

/// Runs a whole script and returns the session after it (holding the last
/// trajectory) with the reports, panicking with the rendered diagnostics
/// on error.
pub fn session_after(src: &str) -> (Session, Vec<Report>) {
    let mut session = Session::new(Mode::Script);
    let id = session.add_source("test.mech", src);
    let mut reports = Vec::new();
    if let Err(d) = session.run_source(id, &mut |_, r| reports.push(r)) {
        panic!("{}", mech::syntax::render::render(session.sources(), &d, false));
    }
    (session, reports)
}

/// A model loaded into an engine and run with `settings` (the run must start).
pub fn simulated(src: &str, settings: mech::RunSettings) -> (mech::Engine, mech::engine::SimReport) {
    let mut engine = mech::Engine::from_source("model.mech", src).expect("the model loads");
    let report = engine.simulate(&settings, &mut mech::NoMonitor).expect("the run starts");
    (engine, report)
}

/// The last simulation of a session.
pub fn last_run(session: &Session) -> &mech::simulation::Simulation {
    session.last_run().expect("the script simulates")
}

/// The complete elliptic integral of the first kind K(k), by the
/// arithmetic–geometric mean.
pub fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0f64, (1.0 - k * k).sqrt());
    // Quadratic convergence: a few steps reach rounding; then a and b may
    // alternate in the last bit, so stop by count as well.
    for _ in 0..40 {
        if (a - b).abs() <= 4.0 * f64::EPSILON * a {
            break;
        }
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    std::f64::consts::PI / (2.0 * a)
}

/// The exact period of a pendulum-like motion θ'' = −ω0² sin θ released
/// from rest at amplitude θ0: 4 K(sin(θ0/2)) / ω0.
pub fn pendulum_period(omega0: f64, theta0: f64) -> f64 {
    4.0 * elliptic_k((0.5 * theta0).sin()) / omega0
}

/// The mean period of a coordinate's oscillation in the last run: the time
/// between its first and last downward zero crossings (linearly
/// interpolated between samples) divided by the number of cycles between.
pub fn measured_period(sim: &mech::simulation::Simulation, coord: usize) -> f64 {
    let traj = &sim.outcome.trajectory;
    let mut crossings = Vec::new();
    for i in 1..traj.len() {
        let (a, b) = (traj.state(i - 1)[coord], traj.state(i)[coord]);
        if a > 0.0 && b <= 0.0 {
            let (ta, tb) = (traj.t[i - 1], traj.t[i]);
            crossings.push(ta + (tb - ta) * a / (a - b));
        }
    }
    assert!(crossings.len() >= 2, "fewer than two crossings in the run");
    (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64
}

/// The diagnostics of a script that must fail, with the session's sources.
pub fn errors(src: &str) -> (Diagnostics, String) {
    let mut session = Session::new(Mode::Script);
    let id = session.add_source("bad.mech", src);
    match session.run_source(id, &mut |_, _| {}) {
        Ok(()) => panic!("expected an error for:\n{src}"),
        Err(d) => {
            let text = mech::syntax::render::render(session.sources(), &d, false);
            (d, text)
        }
    }
}

/// A state: values by symbol name (`theta`, `theta'`, parameters, `t`).
pub struct State {
    pub values: HashMap<String, f64>,
}

impl State {
    /// A random state: coordinates and velocities in [-2, 2], time in [0, 3];
    /// parameters take their model values.
    pub fn random(system: &System, rng: &mut Rng) -> State {
        let mut values = HashMap::new();
        let params = system.model.parameter_values(&HashMap::new());
        for (p, v) in system.model.params.iter().zip(params) {
            values.insert(p.name.clone(), v);
        }
        for c in &system.model.coords {
            values.insert(c.name.clone(), rng.uniform(-2.0, 2.0));
            values.insert(format!("{}'", c.name), rng.uniform(-2.0, 2.0));
        }
        values.insert("t".into(), rng.uniform(0.0, 3.0));
        State { values }
    }

    /// A named value.
    pub fn get(&self, name: &str) -> f64 {
        self.values[name]
    }

    /// Evaluates a derived expression at this state.
    pub fn eval(&self, system: &System, e: ExprId) -> f64 {
        self.eval_in(&system.model.arena, e)
    }

    /// Evaluates an expression of `arena` (a Hamiltonian's, a compiled
    /// system's) at this state.
    pub fn eval_in(&self, arena: &mech::symbolic::ExprArena, e: ExprId) -> f64 {
        mech::symbolic::eval::eval(arena, e, &mut |s: SymbolId| {
            let name = arena.symbol_name(s);
            *self.values.get(name).unwrap_or_else(|| panic!("no value for `{name}`"))
        })
    }
}

/// Asserts `a ≈ b` relative to their size.
pub fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol * (1.0 + a.abs().max(b.abs())), "{what}: {a} vs {b}");
}

/// Checks M and F of a system against closed forms at random states.
pub fn check_equations(system: &System, mass: impl Fn(&State) -> Vec<Vec<f64>>, forcing: impl Fn(&State) -> Vec<f64>) {
    let n = system.n_coords();
    let mut rng = Rng::new(2026);
    for _ in 0..50 {
        let s = State::random(system, &mut rng);
        let m = mass(&s);
        let f = forcing(&s);
        for a in 0..n {
            for b in 0..n {
                assert_close(s.eval(system, system.mass(a, b)), m[a][b], 1e-11, &format!("M[{a}][{b}]"));
            }
            assert_close(s.eval(system, system.forcing[a]), f[a], 1e-11, &format!("F[{a}]"));
        }
    }
}

/// The source of a planar chain of `n` point masses `m` on massless rods
/// `l` under gravity `g` (coordinates `q1..qn`, angles from the downward
/// vertical), every angle 0.5 rad at rest: the model of
/// `tests/data/reference/reference_states.json`.
pub fn chain_source(n: usize) -> String {
    let mut src = String::from("param m = 1, l = 1, g = 9.81\ncoord ");
    src += &(1..=n).map(|i| format!("q{i}: angle")).collect::<Vec<_>>().join(", ");
    src += "\nlet r1 = l*(sin(q1), -cos(q1))\n";
    for i in 2..=n {
        src += &format!("let r{i} = r{} + l*(sin(q{i}), -cos(q{i}))\n", i - 1);
    }
    for i in 1..=n {
        src += &format!("particle b{i} mass m at r{i}\n");
    }
    src += "gravity (0, -g)\ninit ";
    src += &(1..=n).map(|i| format!("q{i} = 0.5")).collect::<Vec<_>>().join(", ");
    src += "\n";
    src
}

/// Runs the `mech` binary from the crate root: (exit code, stdout, stderr).
pub fn mech_cli(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mech"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("NO_COLOR", "1")
        .output()
        .expect("the mech binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A fresh path `name` in a temporary directory private to this test
/// process (the file is not created).
pub fn temp_path(name: &str) -> String {
    let dir = std::env::temp_dir().join(format!("mech-it-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name).display().to_string()
}

/// Loads a model (statements only) under a source name (a path, so `use`
/// resolves next to it), derives it and compiles it as `simulate` does.
/// The returned system holds the expressions the kernels were compiled from.
pub fn compile(name: &str, src: &str) -> (System, mech::simulation::CompiledSystem) {
    let mut session = Session::new(Mode::Script);
    let id = session.add_source(name, src);
    if let Err(d) = session.load_model_only(id) {
        panic!("{}", mech::syntax::render::render(session.sources(), &d, false));
    }
    let params = session.parameter_values();
    let system = session.system().expect("derived").clone();
    let compiled = mech::simulation::CompiledSystem::compile(&system, params).unwrap_or_else(|e| panic!("{name}: {e}"));
    (system, compiled)
}

/// The reference evaluator on several roots of `arena`, with symbol values from a map.
pub fn eval_many(arena: &mech::symbolic::ExprArena, roots: &[ExprId], values: &HashMap<SymbolId, f64>) -> Vec<f64> {
    mech::symbolic::eval::eval_many(arena, roots, &mut |s| {
        *values.get(&s).unwrap_or_else(|| panic!("no value for `{}`", arena.symbol_name(s)))
    })
}

/// A seed model with byte edits applied (insert, remove or replace one of a
/// small alphabet of significant characters at a position), if the result is
/// still UTF-8: the inputs of the "mutated models never panic" tests.
pub fn mutate(seed: &str, edits: &[(usize, u8, u8)]) -> Option<String> {
    const ALPHABET: &[u8] = b"()+-*/^,.'|:=\n #xyz019e\"";
    let mut bytes = seed.as_bytes().to_vec();
    for &(pos, byte, op) in edits {
        let pos = pos % (bytes.len() + 1);
        let b = ALPHABET[byte as usize % ALPHABET.len()];
        match op {
            0 => bytes.insert(pos, b),
            1 if pos < bytes.len() => {
                bytes.remove(pos);
            }
            _ if pos < bytes.len() => bytes[pos] = b,
            _ => {}
        }
    }
    String::from_utf8(bytes).ok()
}

/// Runs a script, rendering any diagnostics and discarding everything: for
/// tests that only check that nothing panics.
pub fn run_quietly(src: &str) {
    let mut session = Session::new(Mode::Script);
    let id = session.add_source("fuzz.mech", src);
    if let Err(d) = session.run_source(id, &mut |_, _| {}) {
        let _ = mech::syntax::render::render(session.sources(), &d, false);
    }
}

/// The first value of every `print` of a script's reports that has one, in order.
pub fn printed(reports: &[Report]) -> Vec<f64> {
    reports
        .iter()
        .filter_map(|r| match r {
            Report::Print(mech::session::report::PrintReport { value: Some(v), .. }) => Some(v[0]),
            _ => None,
        })
        .collect()
}

/// Every value of every `print` of a script (a vector, or a scalar as one entry), in order.
pub fn printed_vectors(reports: &[Report]) -> Vec<Vec<f64>> {
    reports
        .iter()
        .filter_map(|r| match r {
            Report::Print(mech::session::report::PrintReport { value: Some(v), .. }) => Some(v.clone()),
            _ => None,
        })
        .collect()
}

/// The first equilibria report of a script, which must succeed.
pub fn equilibria_report(src: &str) -> mech::engine::report::EquilibriaReport {
    let reports = run(src).unwrap_or_else(|e| panic!("the script fails:\n{e}"));
    reports
        .into_iter()
        .find_map(|r| match r {
            Report::Equilibria(e) => Some(e),
            _ => None,
        })
        .expect("an equilibria report")
}

/// The report of a script's last `lyapunov`.
pub fn exponents(src: &str) -> mech::session::report::LyapunovReport {
    let reports = run(src).unwrap_or_else(|e| panic!("the script fails:\n{e}"));
    reports
        .into_iter()
        .filter_map(|r| match r {
            Report::Lyapunov(l) => Some(l),
            _ => None,
        })
        .last()
        .expect("the script computes exponents")
}

/// The section of a script's first `poincare`, which must succeed.
pub fn section(src: &str) -> mech::session::report::SectionReport {
    let reports = run(src).unwrap_or_else(|e| panic!("the script fails:\n{e}"));
    reports
        .into_iter()
        .find_map(|r| match r {
            Report::Section { section, .. } => Some(section),
            _ => None,
        })
        .expect("the script takes a section")
}
