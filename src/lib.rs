//! mech: a compiler and REPL for classical mechanics.
#![warn(missing_docs)]

pub mod symbolic;
