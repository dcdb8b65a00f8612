//! Embedding mech in a Rust program: load a model, change a parameter,
//! simulate, and read equilibria and normal modes as typed values.
//!
//! Run with `cargo run --release --example embed`.

use mech::numeric::ode::Method;
use mech::session::analysis::SearchSettings;
use mech::session::simulate::RunSettings;
use mech::session::{Mode, Report, Session};

const MODEL: &str = "
param m = 1, l = 1, g = 9.81
coord theta: angle
particle bob mass m at l*(sin(theta), -cos(theta))
gravity (0, -g)
init theta = 0.5
";

fn main() -> Result<(), String> {
    let mut session = Session::new(Mode::Script);
    let id = session.add_source("pendulum.mech", MODEL);
    let render = |s: &Session, d| mech::syntax::render::render(&s.sources, &d, false);
    session.load_model_only(id).map_err(|d| render(&session, d))?;

    // On the Moon: parameters change without re-deriving or recompiling.
    session.set_override("g", 1.62)?;

    let settings = RunSettings { t_end: 10.0, dt: Some(0.1), method: Method::Dop853, rtol: 1e-10, atol: 1e-10 };
    let report = session.run_simulation(&settings, None).map_err(|d| render(&session, d.into()))?;
    if let Report::Simulation(run) = &report {
        println!("after {} s: {:?}", run.t, run.state);
    }

    let equilibria =
        session.equilibria_report(&SearchSettings::default(), None).map_err(|d| render(&session, d.into()))?;
    for row in &equilibria.points {
        println!("equilibrium at {:?}: {:?}", row.point.q, row.point.stability);
    }
    let modes = session.modes_report(&SearchSettings::default(), None, None).map_err(|d| render(&session, d.into()))?;
    let omega = modes.modes.modes[0].omega;
    println!("small oscillations: ω = {omega:.6} rad/s (sqrt(g/l) = {:.6})", 1.62f64.sqrt());
    Ok(())
}
