//! Simulation: the derived equations, prepared for compiling
//! ([`prepare`]) and compiled to native kernels ([`CompiledSystem`]), the
//! first-order right-hand side y' = (q', M⁻¹F)
//! solved without allocation ([`MechanicalRhs`]), and whole runs with
//! energy bookkeeping ([`simulate`]).

pub mod compiled;
pub mod prepare;
pub mod rhs;
pub mod run;

pub use compiled::{CompiledExprs, CompiledSystem};
pub use rhs::MechanicalRhs;
pub use run::{EnergyStats, Simulation, simulate};
