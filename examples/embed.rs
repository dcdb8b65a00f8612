//! Embedding mech in a Rust program: load a model, simulate, change a
//! parameter without recompiling, read equilibria and normal modes as
//! typed values, handle errors with `?`, and cancel a long run from another
//! thread.
//!
//! Run with `cargo run --release --example embed`.

use std::error::Error;
use std::time::Duration;

use mech::{CancelToken, Engine, RunSettings, SearchSettings, StopReason};

const MODEL: &str = "
param m = 1, l = 1, g = 9.81
coord theta: angle
particle bob mass m at l*(sin(theta), -cos(theta))
gravity (0, -g)
init theta = 0.5
";

fn main() -> Result<(), Box<dyn Error>> {
    let mut engine = Engine::from_source("pendulum.mech", MODEL)?;
    let settings = RunSettings::new(10.0).with_dt(0.1).with_tolerances(1e-10, 1e-10);

    let on_earth = engine.simulate(&settings, &mut CancelToken::new())?;
    println!("on Earth, after {} s: {:?}", on_earth.t, on_earth.state);

    // On the Moon: a new parameter value takes effect without re-deriving or recompiling.
    engine.set("g", 1.62)?;
    let on_the_moon = engine.simulate(&settings, &mut CancelToken::new())?;
    println!(
        "on the Moon, after {} s: {:?} (compiled in {} s)",
        on_the_moon.t, on_the_moon.state, on_the_moon.timing.compile
    );

    for row in engine.equilibria(&SearchSettings::default())?.points {
        println!("equilibrium at {:?}: {:?}", row.point.q, row.point.stability);
    }
    let modes = engine.modes(&SearchSettings::default(), None)?;
    let omega = modes.modes.modes[0].omega;
    println!("small oscillations: ω = {omega:.6} rad/s (sqrt(g/l) = {:.6})", 1.62f64.sqrt());

    // Errors are typed values that `?` turns into `Box<dyn Error>`; their
    // text says what is wrong in physics words.
    if let Err(e) = engine.set("lenght", 2.0) {
        println!("refused: {e}");
    }

    // A long run, cancelled from another thread: it stops and keeps what it computed.
    let cancel = CancelToken::new();
    let stopper = {
        let cancel = cancel.clone();
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(50));
            cancel.cancel();
        })
    };
    let long = engine.simulate(&RunSettings::new(1e6), &mut cancel.clone())?;
    stopper.join().map_err(|_| "the stopping thread panicked")?;
    match long.stop {
        StopReason::Interrupted { t } => println!("cancelled at t = {t:.1} s, {} samples kept", long.samples),
        other => println!("the long run ended otherwise: {other:?}"),
    }
    Ok(())
}
