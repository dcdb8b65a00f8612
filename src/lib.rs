//! mech: a compiler and REPL for classical mechanics.
//!
//! A model in the mech language (see `docs/language.md`) goes through five
//! stages, each a plain value: source → [`syntax::ast::Ast`] →
//! [`model::Model`] → [`derive::System`] (symbolic M(q,t) q'' = F, frozen
//! once derived) → compiled kernels ([`simulation::CompiledSystem`]) →
//! simulations and analyses. A model that writes units (`param m = 2 kg`)
//! has its dimensions checked by [`units`] while it is built, and its
//! values converted to SI (`docs/units.md`).
//!
//! [`Engine`] holds one model and answers with typed reports: the
//! equations, simulations, equilibria, normal modes, potentials. Its errors
//! are one type, [`Error`]. [`Session`] runs whole scripts (statements and
//! commands) the way `mech run` and the REPL do, over an engine.
//!
//! ```
//! use mech::{CancelToken, Engine, RunSettings, SearchSettings};
//!
//! let mut engine = Engine::from_source(
//!     "pendulum.mech",
//!     "param m = 1, l = 2, g = 9.81
//!      coord theta: angle
//!      particle bob mass m at l*(sin(theta), -cos(theta))
//!      gravity (0, -g)
//!      init theta = 0.1",
//! )?;
//! let eom = engine.eom()?;
//! assert_eq!(eom.rows[0].solved.as_deref(), Some("-g*sin(theta)/l"));
//!
//! // Small oscillations: ω = √(g/l).
//! let modes = engine.modes(&SearchSettings::default(), None)?;
//! assert!((modes.modes.modes[0].omega - (9.81f64 / 2.0).sqrt()).abs() < 1e-12);
//!
//! // A new parameter value takes effect without recompiling.
//! engine.set("g", 1.62)?;
//! let run = engine.simulate(&RunSettings::new(1.0), &mut CancelToken::new())?;
//! assert!(run.stop.is_reached());
//!
//! // The derived system is a value: evaluate M at any state.
//! let system = engine.system().expect("derived");
//! let m11 = mech::symbolic::eval::eval(&system.model.arena, system.mass(0, 0), &mut |s| {
//!     match system.model.arena.symbol_name(s) { "m" => 1.0, "l" => 2.0, _ => 0.0 }
//! });
//! assert_eq!(m11, 4.0);
//! # Ok::<(), mech::Error>(())
//! ```
#![warn(missing_docs)]

pub mod analysis;
pub mod derive;
pub mod engine;
pub mod error;
pub mod jit;
pub mod model;
pub mod numeric;
pub mod plot;
pub mod repl;
pub mod session;
pub mod simulation;
pub mod symbolic;
pub mod syntax;
pub mod units;

pub use engine::{
    ConservedReport, EomReport, EquilibriaReport, HamiltonianReport, ModesReport, PotentialCurve, PotentialSettings,
    PrintReport, RunSettings, SearchSettings, SimReport, Target, Warning,
};
pub use engine::{Engine, EngineError};
pub use error::Error;
pub use numeric::ode::{CancelToken, Method, Monitor, NoMonitor, StopReason};
pub use session::{FileLoader, Mode, Report, Session};
pub use syntax::diagnostic::{Code, Diagnostic, Diagnostics};
