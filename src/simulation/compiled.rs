//! The kernels of one derived system, compiled once; parameter values live
//! in a buffer beside them, so `set` takes effect without recompiling.

use super::prepare::Preparer;
use crate::derive::System;
use crate::derive::conservation::{EnergyForm, energy_form};
use crate::jit::{self, JitError, Kernel, KernelSpec};
use crate::symbolic::{ExprArena, ExprId, SymbolId};

/// Native kernels of a system: M(t, q) and F(t, q, q') together, and the
/// energy function h(t, q, q').
///
/// Every kernel reads `vars = [t, q_1..q_n, q_1'..q_n']` and the
/// parameter buffer in declaration order.
#[derive(Clone, Debug)]
pub struct CompiledSystem {
    /// Number of coordinates.
    pub n: usize,
    /// Coordinate names (for messages).
    pub coord_names: Vec<String>,
    /// M and F in one kernel: outputs `0..n²` are M row-major, outputs
    /// `n²..n² + n` are F. One kernel instead of two means the
    /// subexpressions M and F share (the sines and cosines of the angles)
    /// are computed once per right-hand side, and one call instead of two.
    /// When F depends on constraint forces (`coupling`), its `vars` are
    /// `[t, q, q', λ_1..λ_m]`.
    pub dynamics: Kernel,
    /// The energy function h, one output.
    pub energy: Kernel,
    /// Current parameter values.
    pub params: Vec<f64>,
    /// Whether h is conserved.
    pub energy_conserved: bool,
    /// Whether h is the Jacobi integral T₂ − T₀ + V rather than the energy
    /// T + V (a rotating frame or a prescribed motion; false when the model
    /// gives L alone, where T + V is not known).
    pub energy_is_jacobi: bool,
    /// The constraint kernels, when the system has constraints.
    pub constraints: Option<super::constrained::CompiledConstraints>,
    /// How F depends on the multipliers, when it does (friction μ|N|).
    pub coupling: Option<super::coupled::Coupling>,
    /// The switching surfaces s = 0 of the `sign(s)` in F, when it has any.
    pub switching: Option<super::switching::Switching>,
    /// The expressions compiled, with the arena they live in (equal in
    /// value to the derived ones; the kernels compute exactly what
    /// `symbolic::eval` computes for these).
    pub exprs: CompiledExprs,
}

/// The expressions behind the kernels of a [`CompiledSystem`].
#[derive(Clone, Debug)]
pub struct CompiledExprs {
    /// The arena of the expressions below: a scratch layer over the
    /// system's, so every id of the system is valid in it too.
    pub arena: ExprArena,
    /// The symbols of the `vars` buffer: `[t, q_1..q_n, q_1'..q_n']`.
    pub vars: Vec<SymbolId>,
    /// The symbols of the parameter buffer.
    pub params: Vec<SymbolId>,
    /// M, row-major n×n.
    pub mass: Vec<ExprId>,
    /// F, n entries.
    pub forcing: Vec<ExprId>,
    /// h.
    pub energy: ExprId,
    /// The multipliers the dynamics kernel reads after `vars` when F depends
    /// on them (all of the system's, in order), else empty.
    pub multipliers: Vec<SymbolId>,
    /// ∂F_a/∂λ_j of the coupled multipliers, row-major n × k (the
    /// `force_jacobian` kernel of [`super::coupled::Coupling`]), else empty.
    pub force_jacobian: Vec<ExprId>,
}

impl CompiledSystem {
    /// Compiles M, F and h of a system, with the given parameter values.
    ///
    /// M and F are first expanded into sums of monomials with like terms
    /// collected ([`super::expand::Expander`]: what cancels in the
    /// Euler–Lagrange F is gone); an entry whose expansion is over budget
    /// goes through [`Preparer`] instead (common factors taken out of sums,
    /// and the like terms of F cancelled one level deep); h is compiled as T + V
    /// when the two are identically equal (T quadratic in the velocities).
    /// The readability simplifier is not used: its `cos a cos b + sin a sin b
    /// = cos(a − b)` adds a libm call per pair of angles where the fused
    /// kernel already has the sine and cosine of every angle (the n-link
    /// chain's right-hand side took 1.3× longer at n = 5 and 2× at n = 10
    /// with M simplified), and simplifying F takes far longer than compiling
    /// it.
    pub fn compile(system: &System, params: Vec<f64>) -> Result<CompiledSystem, JitError> {
        let model = &system.model;
        let mut vars: Vec<SymbolId> = vec![model.time];
        vars.extend(model.coords.iter().map(|c| c.q));
        vars.extend(model.coords.iter().map(|c| c.velocity));
        let param_symbols: Vec<SymbolId> = model.params.iter().map(|p| p.symbol).collect();
        let n = model.coords.len();
        let mut preparer = Preparer::new();
        let mut arena = system.model.arena.scratch();
        let mut expander = super::expand::Expander::new();
        let mass: Vec<ExprId> = system
            .mass_matrix
            .iter()
            .map(|&m| expander.expand(&mut arena, m).unwrap_or_else(|| preparer.factor_sum_factors(&mut arena, m)))
            .collect();
        let forcing: Vec<ExprId> = system
            .forcing
            .iter()
            .map(|&f| expander.expand(&mut arena, f).unwrap_or_else(|| preparer.cancel_terms(&mut arena, f)))
            .collect();
        let form = energy_form(&system.model, system.energy, &mut arena);
        let energy_is_jacobi = form == EnergyForm::Jacobi;
        // T + V when it equals h: far smaller than h = Σ q_a' p_a − L as
        // derived (a fifth of it for the planar chain).
        let energy_expr = match form {
            EnergyForm::TPlusV(total) => total,
            EnergyForm::Jacobi | EnergyForm::EnergyFunction => system.energy,
        };
        let mut dynamics = mass.clone();
        dynamics.extend(&forcing);
        let energy = [energy_expr];
        // Forces that use constraint forces read the multipliers after the state.
        let mut dynamics_vars = vars.clone();
        let mut force_jacobian: Vec<ExprId> = Vec::new();
        if system.is_coupled() {
            dynamics_vars.extend(system.constraints.iter().map(|r| r.multiplier));
            for &f in &forcing {
                for &k in &system.force_multipliers {
                    force_jacobian.push(arena.diff(f, system.constraints[k].multiplier));
                }
            }
        }
        let mut specs = vec![
            KernelSpec { name: "dynamics", vars: &dynamics_vars, params: &param_symbols, outputs: &dynamics },
            KernelSpec { name: "energy", vars: &vars, params: &param_symbols, outputs: &energy },
        ];
        if system.is_coupled() {
            specs.push(KernelSpec {
                name: "force_jacobian",
                vars: &dynamics_vars,
                params: &param_symbols,
                outputs: &force_jacobian,
            });
        }
        let compiled = jit::compile(&arena, &specs)?;
        let coupling = system.is_coupled().then(|| super::coupled::Coupling {
            multipliers: system.force_multipliers.clone(),
            jacobian: compiled.kernel(2).clone(),
        });
        let constraints = super::constrained::CompiledConstraints::compile(system)?;
        let switching = super::switching::Switching::compile(&mut arena, &forcing, &vars, &param_symbols)?;
        Ok(CompiledSystem {
            n,
            coord_names: system.model.coords.iter().map(|c| c.name.clone()).collect(),
            dynamics: compiled.kernel(0).clone(),
            energy: compiled.kernel(1).clone(),
            params,
            energy_conserved: system.energy_conserved,
            energy_is_jacobi,
            exprs: CompiledExprs {
                arena,
                multipliers: dynamics_vars[vars.len()..].to_vec(),
                vars,
                params: param_symbols,
                mass,
                forcing,
                energy: energy_expr,
                force_jacobian,
            },
            constraints,
            coupling,
            switching,
        })
    }

    /// The name of state component `i` (`q` or `q'`).
    pub fn state_name(&self, i: usize) -> String {
        if i < self.n { self.coord_names[i].clone() } else { format!("{}'", self.coord_names[i - self.n]) }
    }

    /// The message for a state where the mass matrix (or the constrained
    /// system) is singular: `what` is singular at the configuration, why, and
    /// what to do.
    pub fn singular_message(what: &str, configuration: &str) -> String {
        format!(
            "{what} is singular at {configuration}: the coordinates are degenerate there \
             (z-x-z Euler angles at theta = 0 or pi, polar angles at r = 0); \
             choose coordinates that stay regular along the motion"
        )
    }

    /// The configuration part of a state, for messages: `theta = 0.5, x = 1`.
    pub fn configuration(&self, y: &[f64]) -> String {
        let parts: Vec<String> = self.coord_names.iter().zip(y).map(|(c, q)| format!("{c} = {q:.6}")).collect();
        parts.join(", ")
    }

    /// h at `(t, y)`; `vars` is scratch space of length `1 + 2n`.
    pub fn energy_at(&self, t: f64, y: &[f64], vars: &mut [f64]) -> f64 {
        vars[0] = t;
        vars[1..].copy_from_slice(y);
        let mut out = [0.0];
        self.energy.call(vars, &self.params, &mut out);
        out[0]
    }
}
