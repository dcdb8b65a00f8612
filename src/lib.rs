//! mech: a compiler and REPL for classical mechanics.
//!
//! A model in the mech language (see `docs/language.md`) goes through five
//! stages, each a plain value: source → [`syntax::ast::Ast`] →
//! [`model::Model`] → [`derive::System`] (symbolic M(q,t) q'' = F) →
//! compiled kernels ([`simulation::CompiledSystem`]) → simulations and
//! analyses. [`session::Session`] runs whole scripts the way `mech run` does.
//!
//! ```
//! use mech::session::{Mode, Report, Session};
//!
//! let mut session = Session::new(Mode::Script);
//! let id = session.add_source(
//!     "pendulum.mech",
//!     "param m = 1, l = 2, g = 9.81
//!      coord theta: angle
//!      particle bob mass m at l*(sin(theta), -cos(theta))
//!      gravity (0, -g)
//!      eom",
//! );
//! let mut reports = Vec::new();
//! session.run_source(id, &mut |_, r| reports.push(r)).expect("a valid model");
//! let Report::Eom(eom) = &reports[0] else { panic!("eom prints the equations") };
//! assert_eq!(eom.rows[0].solved.as_deref(), Some("-g*sin(theta)/l"));
//!
//! // The derived system is a value: evaluate M at any state.
//! let system = session.system().expect("derived");
//! let m11 = mech::symbolic::eval::eval(&system.model.arena, system.mass(0, 0), &mut |s| {
//!     match system.model.arena.symbol_name(s) { "m" => 1.0, "l" => 2.0, _ => 0.0 }
//! });
//! assert_eq!(m11, 4.0);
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

pub use engine::Engine;
pub use error::Error;
