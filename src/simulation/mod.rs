//! Simulation: the derived equations compiled to native kernels
//! ([`CompiledSystem`]), the first-order right-hand side y' = (q', M⁻¹F)
//! solved without allocation ([`MechanicalRhs`]), and whole runs with
//! energy bookkeeping ([`simulate`]); Hamilton's equations in phase space
//! ([`canonical`]).

pub mod canonical;
pub mod compiled;
pub mod rhs;
pub mod run;

pub use canonical::{CanonicalRhs, CompiledHamiltonian, simulate_canonical};
pub use compiled::CompiledSystem;
pub use rhs::MechanicalRhs;
pub use run::{EnergyStats, Simulation, StateVariables, simulate};
