//! mech: a compiler and REPL for classical mechanics.
#![warn(missing_docs)]

pub mod analysis;
pub mod derive;
pub mod jit;
pub mod model;
pub mod numeric;
pub mod plot;
pub mod session;
pub mod simulation;
pub mod symbolic;
pub mod syntax;
