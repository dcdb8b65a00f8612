//! The kernels of one derived system, compiled once; parameter values live
//! in a buffer beside them, so `set` takes effect without recompiling.

use crate::derive::System;
use crate::jit::{self, JitError, Kernel, KernelSpec};
use crate::symbolic::{ExprId, SymbolId};

/// Native kernels of a system: M(t, q), F(t, q, q') and h(t, q, q').
///
/// Every kernel reads `vars = [t, q_1..q_n, q_1'..q_n']` and the
/// parameter buffer in declaration order.
#[derive(Clone, Debug)]
pub struct CompiledSystem {
    /// Number of coordinates.
    pub n: usize,
    /// Coordinate names (for messages).
    pub coord_names: Vec<String>,
    /// M, row-major n×n.
    pub mass: Kernel,
    /// F, n outputs.
    pub forcing: Kernel,
    /// The energy function h, one output.
    pub energy: Kernel,
    /// Current parameter values.
    pub params: Vec<f64>,
    /// Whether h is conserved.
    pub energy_conserved: bool,
    /// The constraint kernels, when the system has constraints.
    pub constraints: Option<super::constrained::CompiledConstraints>,
}

impl CompiledSystem {
    /// Compiles M, F and h of a system, with the given parameter values.
    pub fn compile(system: &mut System, params: Vec<f64>) -> Result<CompiledSystem, JitError> {
        let model = &system.model;
        let mut vars: Vec<SymbolId> = vec![model.time];
        vars.extend(model.coords.iter().map(|c| c.q));
        vars.extend(model.coords.iter().map(|c| c.velocity));
        let param_symbols: Vec<SymbolId> = model.params.iter().map(|p| p.symbol).collect();
        let n = model.coords.len();
        // The readability simplifier also removes work (sin² + cos² = 1).
        let mass: Vec<ExprId> =
            system.mass_matrix.clone().into_iter().map(|m| system.model.arena.simplify(m)).collect();
        let energy = [system.energy];
        let specs = [
            KernelSpec { name: "mass_matrix", vars: &vars, params: &param_symbols, outputs: &mass },
            KernelSpec { name: "forcing", vars: &vars, params: &param_symbols, outputs: &system.forcing },
            KernelSpec { name: "energy", vars: &vars, params: &param_symbols, outputs: &energy },
        ];
        let compiled = jit::compile(&system.model.arena, &specs)?;
        let constraints = super::constrained::CompiledConstraints::compile(system)?;
        Ok(CompiledSystem {
            n,
            coord_names: system.model.coords.iter().map(|c| c.name.clone()).collect(),
            mass: compiled.kernel(0).clone(),
            forcing: compiled.kernel(1).clone(),
            energy: compiled.kernel(2).clone(),
            params,
            energy_conserved: system.energy_conserved,
            constraints,
        })
    }

    /// The name of state component `i` (`q` or `q'`).
    pub fn state_name(&self, i: usize) -> String {
        if i < self.n { self.coord_names[i].clone() } else { format!("{}'", self.coord_names[i - self.n]) }
    }

    /// h at `(t, y)`.
    pub fn energy_at(&self, t: f64, y: &[f64], vars: &mut Vec<f64>) -> f64 {
        vars.clear();
        vars.push(t);
        vars.extend_from_slice(y);
        let mut out = [0.0];
        self.energy.call(vars, &self.params, &mut out);
        out[0]
    }
}
