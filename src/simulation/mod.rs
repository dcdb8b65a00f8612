//! Simulation: the derived equations, prepared for compiling
//! ([`prepare`]) and compiled to native kernels ([`CompiledSystem`]), the
//! first-order right-hand side y' = (q', M⁻¹F)
//! solved without allocation ([`MechanicalRhs`]), and whole runs with
//! energy bookkeeping ([`simulate`]); Hamilton's equations in phase space
//! ([`canonical`]); constrained systems solve a saddle-point system per call
//! and are projected onto their constraints after each step ([`constrained`]);
//! when a force depends on the constraint forces (friction μ|N|), the
//! multipliers are the fixed points of a piecewise-affine map ([`coupled`]);
//! forces with `sign(s)` switch across the surfaces s = 0, which runs cross
//! in Filippov's sense, sticking where both sides push onto them
//! ([`switching`]); `method taylor` sums the motion's own Taylor series
//! ([`taylor`]).

pub mod canonical;
pub mod compiled;
pub mod constrained;
pub mod constrained_tangent;
pub mod coupled;
pub mod events;
pub mod expand;
pub mod extremal;
pub mod flow;
pub mod portrait;
pub mod prepare;
pub mod rhs;
pub mod run;
pub mod samples;
pub mod switching;
pub mod tangent;
pub mod taylor;

pub use canonical::{CanonicalRhs, CompiledHamiltonian, simulate_canonical, simulate_canonical_with_events};
pub use compiled::{CompiledExprs, CompiledSystem};
pub use constrained::{CompiledConstraints, ConstrainedRhs, MultiplierTrack};
pub use events::{CompiledEvents, EventCondition, EventsOfRun};
pub use rhs::MechanicalRhs;
pub use run::{
    EnergyStats, Simulation, StateVariables, advance, simulate, simulate_series, simulate_with_events, state_at_time,
};
pub use samples::Samples;
pub use switching::Switching;
pub use tangent::{CompiledTangent, TangentFlow};
pub use taylor::{NoSeries, TaylorRhs};
