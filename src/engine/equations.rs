//! The equations as text: `eom`, `lagrangian`, `momenta`, `conserved` and
//! `hamiltonian`. Every expression is simplified and printed in a scratch
//! arena over the frozen system's, so asking for them leaves the system as
//! it was.

use std::time::Instant;

use crate::Error;
use crate::derive::hamiltonian::{HamiltonianForm, MAX_EXACT_BLOCK};
use crate::derive::solved::solved_accelerations;
use crate::derive::{Hamiltonian, System};
use crate::symbolic::{ExprArena, ExprId, SymbolId};

use super::domains::coordinate_domains;
use super::error::{ConstrainedFeature, EngineError};
use super::report::{
    CanonicalRow, ConservedReport, ConstraintReport, EomReport, EomRow, FictitiousReport, FictitiousRow,
    HamiltonianReport, LagrangianReport, MomentumRow, NotConserved,
};
use super::{Engine, Loaded};

impl Engine {
    /// The equations of motion: rows Σ_b M_ab q_b'' = F_a (+ Σ_k G_ka λ_k
    /// with constraints, which are listed as rows of G q'' = γ), solved for
    /// q'' when there are one or two coordinates and no constraints.
    ///
    /// # Errors
    ///
    /// [`EngineError::NoModel`].
    pub fn eom(&self) -> Result<EomReport, EngineError> {
        let system = self.loaded()?.system.as_ref();
        let params = self.parameter_values();
        let arena = &mut system.model.arena.scratch();
        let n = system.n_coords();
        let accelerations: Vec<SymbolId> = system.model.coords.iter().map(|c| c.acceleration).collect();
        let solved = solved_accelerations(system, arena);
        let mut rows = Vec::with_capacity(n);
        for a in 0..n {
            let terms: Vec<ExprId> = (0..n)
                .map(|b| {
                    let qdd = arena.sym(accelerations[b]);
                    arena.mul2(system.mass_matrix[a * n + b], qdd)
                })
                .collect();
            let lhs = arena.add(&terms);
            let lhs = arena.simplify(lhs);
            let mut forces = vec![system.forcing[a]];
            for c in &system.constraints {
                let lambda = arena.sym(c.multiplier);
                forces.push(arena.mul2(c.row[a], lambda));
            }
            let rhs = arena.add(&forces);
            let rhs = arena.simplify(rhs);
            let euler = system.model.is_path().then(|| {
                let q = system.model.coords[a].q;
                let dl = arena.diff(system.model.lagrangian, q);
                let right = arena.add2(dl, system.model.forces[a]);
                (text(arena, system.momenta[a]), text(arena, right))
            });
            rows.push(EomRow {
                euler,
                coord: system.model.coords[a].name.clone(),
                lhs: arena.to_text(lhs),
                rhs: arena.to_text(rhs),
                latex: format!("{} = {}", arena.to_latex(lhs), arena.to_latex(rhs)),
                sympy: (arena.to_sympy(lhs), arena.to_sympy(rhs)),
                solved: solved.as_ref().map(|s| arena.to_text(s[a])),
            });
        }
        let mass_matrix =
            (0..n).map(|a| (0..n).map(|b| text(arena, system.mass_matrix[a * n + b])).collect()).collect();
        let forcing = system.forcing.iter().map(|&f| text(arena, f)).collect();
        let constraints = system
            .constraints
            .iter()
            .map(|c| ConstraintReport {
                name: c.name.clone(),
                kind: c.kind,
                function: text(arena, c.function),
                row: c.row.iter().map(|&g| text(arena, g)).collect(),
                gamma: text(arena, c.gamma),
            })
            .collect();
        let domains = system
            .model
            .coords
            .iter()
            .zip(coordinate_domains(system, &params)?)
            .filter_map(|(c, d)| Some((c.name.clone(), d?)))
            .collect();
        Ok(EomReport {
            coordinates: system.model.coords.iter().map(|c| c.name.clone()).collect(),
            parameters: system.model.params.iter().map(|p| p.name.clone()).zip(params).collect(),
            rows,
            mass_matrix,
            forcing,
            constraints,
            cyclic: cyclic_names(system),
            autonomous: system.autonomous,
            domains,
            along: along(system),
        })
    }

    /// L, simplified, in mech syntax and LaTeX.
    ///
    /// # Errors
    ///
    /// [`EngineError::NoModel`].
    pub fn lagrangian(&self) -> Result<LagrangianReport, EngineError> {
        let system = self.loaded()?.system.as_ref();
        let arena = &mut system.model.arena.scratch();
        let l = arena.simplify(system.model.lagrangian);
        Ok(LagrangianReport { text: arena.to_text(l), latex: arena.to_latex(l) })
    }

    /// The momenta p_a = ∂L/∂q_a', each marked conserved when its coordinate is cyclic.
    ///
    /// # Errors
    ///
    /// [`EngineError::NoModel`].
    pub fn momenta(&self) -> Result<Vec<MomentumRow>, EngineError> {
        let system = self.loaded()?.system.as_ref();
        Ok(momentum_rows(system, &mut system.model.arena.scratch()))
    }

    /// The energy function h and whether it is conserved, and the conserved momenta.
    ///
    /// # Errors
    ///
    /// [`EngineError::NoModel`].
    pub fn conserved(&self) -> Result<ConservedReport, EngineError> {
        let system = self.loaded()?.system.as_ref();
        let reason = if system.energy_conserved {
            None
        } else if !system.autonomous {
            Some(NotConserved::ExplicitTime)
        } else {
            Some(NotConserved::Work)
        };
        let arena = &mut system.model.arena.scratch();
        // With T given, h that is not T + V is the Jacobi integral T₂ − T₀ + V
        // (a rotating frame, a prescribed motion); expanded, its velocities'
        // cross terms cancel.
        let form = crate::derive::conservation::energy_form(&system.model, system.energy, arena);
        let jacobi = form == crate::derive::conservation::EnergyForm::Jacobi;
        let energy = if jacobi { arena.expand(system.energy) } else { system.energy };
        // Along x the first integral is written as Beltrami's, L − Σ q'·∂L/∂q' = −h.
        let first_integral = if system.model.is_path() { arena.neg(energy) } else { energy };
        Ok(ConservedReport {
            along: along(system),
            energy: text(arena, first_integral),
            energy_conserved: system.energy_conserved,
            reason,
            momenta: momentum_rows(system, arena).into_iter().filter(|m| m.conserved).collect(),
            jacobi,
        })
    }

    /// The generalized fictitious forces of the model's moving frames
    /// (SPEC §10): per coordinate, the centrifugal, Coriolis, Euler and
    /// translational parts of m r''·∂r/∂q_a for the particles placed in them
    /// and the bodies' centres, and the gyroscopic, centrifugal and Euler
    /// forces on the bodies' turning.
    ///
    /// # Errors
    ///
    /// [`EngineError::NoModel`].
    pub fn fictitious(&self) -> Result<FictitiousReport, EngineError> {
        let model = &self.loaded()?.system.model;
        let arena = &mut model.arena.scratch();
        let forces = crate::model::frames::generalized_fictitious_forces(model, arena);
        let rows = forces
            .into_iter()
            .map(|(a, kind, q)| {
                let q = arena.expand(q);
                FictitiousRow { coord: model.coords[a].name.clone(), kind, expr: text(arena, q) }
            })
            .collect();
        Ok(FictitiousReport { frames: model.frames.iter().map(|f| f.name.clone()).collect(), rows })
    }

    /// H (or its structured form) and Hamilton's equations.
    ///
    /// # Errors
    ///
    /// [`EngineError::ConstraintsUnsupported`] for a model with constraints,
    /// [`Error::Derive`] when L is not quadratic in the velocities or a
    /// momentum name is taken.
    pub fn hamiltonian(&mut self) -> Result<HamiltonianReport, Error> {
        let h = self.hamiltonian_of_model(ConstrainedFeature::Hamiltonian)?;
        let system = self.loaded()?.system.as_ref();
        let n = system.n_coords();
        let arena = &mut h.arena.scratch();
        let coordinates: Vec<String> = system.model.coords.iter().map(|c| c.name.clone()).collect();
        let momenta: Vec<String> = h.momenta.iter().map(|&p| arena.symbol_name(p).to_string()).collect();
        let mass_matrix = (0..n).map(|a| (0..n).map(|b| arena.to_text(h.mass_matrix[a * n + b])).collect()).collect();
        let offset = h.offset.iter().map(|&b| arena.to_text(b)).collect();
        let effective_potential = arena.to_text(h.effective_potential);
        let (hamiltonian, latex, equations) = match &h.form {
            HamiltonianForm::Exact(e) => {
                let rows = (0..n)
                    .map(|a| CanonicalRow {
                        coord: coordinates[a].clone(),
                        momentum: momenta[a].clone(),
                        coordinate_rate: Some(arena.to_text(e.coordinate_rates[a])),
                        momentum_rate: arena.to_text(e.momentum_rates[a]),
                    })
                    .collect();
                (Some(arena.to_text(e.h)), Some(arena.to_latex(e.h)), rows)
            }
            HamiltonianForm::Structured { .. } => {
                let rows = (0..n)
                    .map(|a| {
                        let rate = arena.simplify(h.momentum_rates_at_velocities[a]);
                        CanonicalRow {
                            coord: coordinates[a].clone(),
                            momentum: momenta[a].clone(),
                            coordinate_rate: None,
                            momentum_rate: arena.to_text(rate),
                        }
                    })
                    .collect();
                (None, None, rows)
            }
        };
        let blocks = h.blocks.iter().map(|b| b.iter().map(|&a| coordinates[a].clone()).collect()).collect();
        Ok(HamiltonianReport {
            coordinates,
            momenta,
            hamiltonian,
            latex,
            mass_matrix,
            offset,
            effective_potential,
            blocks,
            max_exact_block: MAX_EXACT_BLOCK,
            equations,
            separable: h.separable,
            verlet: h.verlet_applies(),
            energy_conserved: h.energy_conserved,
        })
    }

    /// Fails when the model has constraints, which `feature` cannot honour yet.
    ///
    /// # Errors
    ///
    /// [`EngineError::ConstraintsUnsupported`], [`EngineError::NoModel`].
    pub fn refuse_constraints(&self, feature: ConstrainedFeature) -> Result<(), EngineError> {
        refuse_constraints(self.loaded()?, feature)
    }

    /// The Hamiltonian of the model, derived on first use and kept until the
    /// model changes; `feature` is what needs it (for the error on a model
    /// with constraints).
    ///
    /// # Errors
    ///
    /// [`EngineError::ConstraintsUnsupported`] for a model with constraints,
    /// [`Error::Derive`] when L is not quadratic in the velocities or a
    /// momentum name is taken.
    pub(super) fn hamiltonian_of_model(&mut self, feature: ConstrainedFeature) -> Result<Hamiltonian, Error> {
        let loaded = self.loaded_mut()?;
        refuse_constraints(loaded, feature)?;
        if let Some(h) = &loaded.derived.hamiltonian {
            return Ok(h.clone());
        }
        let start = Instant::now();
        let h = Hamiltonian::derive(&loaded.system)?;
        loaded.derived.hamiltonian = Some(h.clone());
        self.timing.derive += start.elapsed().as_secs_f64();
        Ok(h)
    }
}

/// Fails when the model has constraints and `feature` cannot honour them yet.
pub(super) fn refuse_constraints(loaded: &Loaded, feature: ConstrainedFeature) -> Result<(), EngineError> {
    match loaded.system.constraints.first() {
        None => Ok(()),
        Some(c) => Err(EngineError::ConstraintsUnsupported { feature, constraint: c.name.clone(), span: c.span }),
    }
}

/// Simplified text of an expression.
fn text(arena: &mut ExprArena, e: ExprId) -> String {
    let s = arena.simplify(e);
    arena.to_text(s)
}

/// The independent variable of a model `along x`.
pub(super) fn along(system: &System) -> Option<String> {
    system.model.is_path().then(|| system.model.independent().to_string())
}

/// The names of the cyclic coordinates.
pub(super) fn cyclic_names(system: &System) -> Vec<String> {
    system.model.coords.iter().zip(&system.cyclic).filter(|(_, c)| **c).map(|(c, _)| c.name.clone()).collect()
}

fn momentum_rows(system: &System, arena: &mut ExprArena) -> Vec<MomentumRow> {
    (0..system.n_coords())
        .map(|a| MomentumRow {
            coord: system.model.coords[a].name.clone(),
            expr: text(arena, system.momenta[a]),
            conserved: system.cyclic[a],
        })
        .collect()
}
