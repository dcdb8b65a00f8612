//! The derivation stage: Euler–Lagrange equations in the form
//! M(q, t) q'' = F(q, q', t), never inverting M; momenta, the energy
//! function, and which quantities are conserved; constraints become rows of
//! G q'' = γ with one multiplier each ([`constraints`]).
//!
//! Entry point: [`System::derive`]. Identities (autonomy, cyclic
//! coordinates, singular M) are decided by random evaluation, not by the
//! simplifier.

pub mod conservation;
pub mod constraints;
pub mod error;
pub mod euler_lagrange;
pub mod hamiltonian;
pub mod solved;
pub mod valuation;

use crate::model::Model;
use crate::symbolic::{ExprId, SymbolId};

pub use constraints::{ConstraintKind, ConstraintRow};
pub use error::DeriveError;
pub use hamiltonian::Hamiltonian;
pub use valuation::{Slot, StateValues, Valuation};

/// The derived equations of motion and conservation facts of a model.
#[derive(Clone, Debug)]
pub struct System {
    /// The model the equations come from (its arena holds every expression below).
    pub model: Model,
    /// p_a = ∂L/∂q_a'.
    pub momenta: Vec<ExprId>,
    /// The symbol `p_<coord>` of each momentum, which commands use (`print
    /// p_x`, `plot p_theta vs theta`) and the Hamiltonian is written in;
    /// `None` where the model uses that name for something else.
    pub momentum_symbols: Vec<Option<SymbolId>>,
    /// M_ab = ∂²L/∂q_a'∂q_b', row-major n×n (symmetric).
    pub mass_matrix: Vec<ExprId>,
    /// F_a = ∂L/∂q_a − Σ_b ∂²L/∂q_a'∂q_b q_b' − ∂²L/∂q_a'∂t + Q_a − ∂R/∂q_a'.
    pub forcing: Vec<ExprId>,
    /// The energy function h = Σ q_a' p_a − L.
    pub energy: ExprId,
    /// ∂L/∂t ≡ 0 (and forces and dissipation do not depend on t).
    pub autonomous: bool,
    /// h is conserved: autonomous, with no generalized forces or dissipation.
    pub energy_conserved: bool,
    /// Per coordinate: ∂L/∂q_a ≡ 0 with no force on it, so p_a is conserved.
    pub cyclic: Vec<bool>,
    /// Constraint rows G q'' = γ, one per constraint (empty when unconstrained).
    /// With them the equations are M q'' = F + Gᵀλ.
    pub constraints: Vec<ConstraintRow>,
    /// The constraints (indices into `constraints`) whose multipliers the
    /// forcing F depends on, through a force of the model (friction μ|N|).
    /// Empty in the usual case, where λ follows from one linear solve;
    /// otherwise M q'' = F(q, q', t, λ) + Gᵀλ is coupled in λ (see
    /// [`System::is_coupled`]).
    pub force_multipliers: Vec<usize>,
}

impl System {
    /// Derives the equations of motion of a model.
    pub fn derive(model: Model) -> Result<System, DeriveError> {
        euler_lagrange::derive(model)
    }

    /// Number of coordinates.
    pub fn n_coords(&self) -> usize {
        self.model.coords.len()
    }

    /// Number of constraints (and multipliers).
    pub fn n_constraints(&self) -> usize {
        self.constraints.len()
    }

    /// Whether the forcing depends on constraint multipliers, so that the
    /// accelerations and multipliers are found together
    /// (`simulation::coupled`), not by one saddle-point solve.
    pub fn is_coupled(&self) -> bool {
        !self.force_multipliers.is_empty()
    }

    /// The first constraint whose multiplier the forcing still depends on
    /// with every velocity zero (equilibria and modes cannot take such a
    /// force; friction `−μ|N| sign(v)` vanishes at rest).
    pub fn multiplier_force_at_rest(&self) -> Option<&ConstraintRow> {
        if !self.is_coupled() {
            return None;
        }
        let mut arena = self.model.arena.scratch();
        let zero = arena.zero();
        let at_rest: std::collections::HashMap<SymbolId, ExprId> =
            self.model.coords.iter().map(|c| (c.velocity, zero)).collect();
        let forcing: Vec<ExprId> = arena.substitute_many(&self.forcing, &at_rest);
        self.force_multipliers
            .iter()
            .map(|&k| &self.constraints[k])
            .find(|row| forcing.iter().any(|&f| arena.depends_on(f, row.multiplier)))
    }

    /// Entry M_ab.
    pub fn mass(&self, a: usize, b: usize) -> ExprId {
        self.mass_matrix[a * self.n_coords() + b]
    }
}
