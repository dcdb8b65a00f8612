//! mech: a compiler and REPL for classical mechanics.
#![warn(missing_docs)]

pub mod derive;
pub mod model;
pub mod numeric;
pub mod session;
pub mod symbolic;
pub mod syntax;
