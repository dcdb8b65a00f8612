//! Analyses of a compiled mechanical system M(q) q'' = F(q, q'): equilibria,
//! their linear stability, and normal modes.
//!
//! The analyses see the system only through the [`MechanicalSystem`] trait
//! (mass matrix, forcing, forcing Jacobians, which coordinates are angles, and
//! a length scale per coordinate), which the JIT-compiled kernels implement and
//! which tests implement by hand. The pipeline is:
//! - [`find_equilibria`]: multi-start Newton search for F(q, 0) = 0 →
//!   [`EquilibriumSet`] (isolated points, plus a [`Continuum`] when the
//!   equilibria form a family);
//! - [`linearize`] and [`analyze`]: K = −∂F/∂q, C = −∂F/∂q' and M at an
//!   equilibrium → [`StabilityAnalysis`] (eigenvalues, [`Stability`],
//!   frequencies);
//! - [`normal_modes`]: → [`NormalModes`] (frequencies and shapes);
//! - [`linearize_state`]: M, K, C, G and A about any state, steady or not
//!   → [`StateLinearization`]; [`modal_decomposition`]: an initial state in
//!   normal coordinates;
//! - [`reduce`]: Routh reduction by the cyclic coordinates, whose equilibria
//!   are the model's steady motions ([`Reduction`]);
//! - [`constrained`]: the same questions on a constraint manifold
//!   ([`OnManifold`]: the equilibria where the applied forces are balanced by
//!   constraint forces, the linearization restricted to the allowed directions).
//!
//! [`CompiledMechanics`] is the trait's implementation for a derived model:
//! the kernels JIT-compiled from its symbolic M, F and forcing Jacobians.
//!
//! Errors are [`AnalysisError`]; nothing here panics on user input.

mod arclength;
pub mod compiled;
pub mod constrained;
pub mod continuation;
pub mod domain;
pub mod equilibria;
pub mod linear;
pub mod modes;
pub mod potential;
pub mod principal;
mod refine;
pub mod stability;
mod starts;
pub mod steady;
pub mod system;
mod trace;

#[cfg(test)]
mod tests;

pub use compiled::CompiledMechanics;
pub use constrained::{ConstrainedSystem, ConstraintLayout, OnManifold, multipliers_at_rest};
pub use continuation::{
    Bifurcation, BifurcationKind, Branch, BranchPoint, Continuation, Family, GridValue, continue_branches,
};
pub use domain::Domain;
pub use equilibria::{
    Continuum, ContinuumBranch, CoordRange, Curve, Equilibrium, EquilibriumSet, SearchOptions, coordinate_scales,
    find_equilibria,
};
pub use linear::{
    FrequencyScale, ModalAmplitude, ModalDecomposition, StateLinearization, StateResidual, frequency_scale,
    jacobians_at, linearize_state, modal_decomposition, state_residual,
};
pub use modes::{Mode, ModeKind, NormalModes, RealMode, normal_modes, normal_modes_of};
pub use potential::{
    PotentialKind, SampledPotential, StationaryKind, StationaryPoint, effective_potential, sample_along,
    static_potential,
};
pub use stability::{
    LinearMethod, Linearization, Stability, StabilityAnalysis, analyze, analyze_flow, analyze_in_family, linearize,
};
pub use steady::{Reduction, ReductionError, reduce, reducible_coordinates};
pub use system::MechanicalSystem;

use crate::numeric::eigen::EigenError;

/// Why an analysis could not be carried out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// The system has no coordinates.
    #[error("the system has no coordinates")]
    NoCoordinates,
    /// A configuration has the wrong number of coordinates.
    #[error("expected {expected} coordinates, found {found}")]
    WrongLength {
        /// The number of coordinates of the system.
        expected: usize,
        /// The number that was given.
        found: usize,
    },
    /// A search range names a coordinate the system does not have.
    #[error("search range for coordinate {coord}, but the system has {n_coords} coordinates")]
    UnknownCoordinate {
        /// The coordinate index given.
        coord: usize,
        /// The number of coordinates of the system.
        n_coords: usize,
    },
    /// A search range is empty or not finite.
    #[error("search range {lo}..{hi} for coordinate {coord} is empty or not finite")]
    InvalidRange {
        /// The coordinate index.
        coord: usize,
        /// The lower end given.
        lo: f64,
        /// The upper end given.
        hi: f64,
    },
    /// A coordinate's domain is empty, or does not meet its search range.
    #[error("the domain {lo}..{hi} of coordinate {coord} leaves nothing to search")]
    EmptyDomain {
        /// The coordinate index.
        coord: usize,
        /// The lower end of the domain.
        lo: f64,
        /// The upper end of the domain.
        hi: f64,
    },
    /// The model is undefined (NaN or infinite) at every start of a search.
    #[error("the {kernel} is not finite at any starting point of the search (for one, q = {q:?})")]
    UndefinedEverywhere {
        /// Which kernel.
        kernel: &'static str,
        /// One of the starts.
        q: Vec<f64>,
    },
    /// A configuration given to an analysis has a NaN or infinite coordinate.
    #[error("the configuration q = {q:?} is not finite")]
    NonFiniteConfiguration {
        /// The configuration.
        q: Vec<f64>,
    },
    /// A kernel returned NaN or an infinity.
    #[error("the {kernel} is not finite at q = {q:?}")]
    NonFinite {
        /// Which kernel: "mass matrix", "forcing" or "forcing Jacobians".
        kernel: &'static str,
        /// The configuration at which it was evaluated.
        q: Vec<f64>,
    },
    /// The mass matrix is not positive definite at a configuration.
    #[error("the mass matrix is not positive definite at q = {q:?}")]
    MassMatrixNotPositiveDefinite {
        /// The configuration.
        q: Vec<f64>,
    },
    /// Normal modes were asked for about a configuration that is not an equilibrium.
    #[error("q = {q:?} is not an equilibrium (residual {residual:e}, tolerance {tolerance:e})")]
    NotAnEquilibrium {
        /// The configuration.
        q: Vec<f64>,
        /// max |Fₐ(q, 0)|.
        residual: f64,
        /// The largest residual accepted there.
        tolerance: f64,
    },
    /// The constraint rows are linearly dependent at a configuration (the
    /// constraints are singular there, as x² + y² = l² is at the origin).
    #[error("the constraints are dependent at q = {q:?}")]
    DependentConstraints {
        /// The configuration.
        q: Vec<f64>,
    },
    /// An eigenvalue computation failed for a reason other than the mass matrix.
    #[error("eigenvalue computation failed: {0}")]
    Eigen(#[from] EigenError),
}
