//! The tangent (variational) equations of M(q, t) q'' = F(q, q', t),
//! derived symbolically and compiled beside the equations of motion.
//!
//! With R(q, q', a, t) = F − M a, the motion has R = 0 at a = q'', so a
//! variation (δq, δq') of the state moves the accelerations by δa with
//! M δa = ∂R/∂q δq + ∂F/∂q' δq' (∂R/∂q = ∂F/∂q − ∂M/∂q · q'', the
//! accelerations held fixed): M is never inverted symbolically. One kernel
//! over `[t, q, q', a]` gives M, ∂R/∂q and ∂F/∂q'; at run time q'' comes
//! from the dynamics kernel, then δa from one factorisation of M per
//! evaluation and one substitution per tangent vector.

use crate::derive::System;
use crate::jit::{self, JitError, Kernel, KernelSpec};
use crate::numeric::linalg::{cholesky_factor, cholesky_substitute, solve_in_place};
use crate::numeric::ode::{OdeSystem, RhsError};
use crate::symbolic::{ExprId, SymbolId};

use super::compiled::CompiledSystem;
use super::rhs::MechanicalRhs;

/// The compiled tangent kernel of an unconstrained system.
#[derive(Clone, Debug)]
pub struct CompiledTangent {
    /// vars `[t, q, q', a]` → M (n², row-major), ∂R/∂q (n²), ∂F/∂q' (n²).
    kernel: Kernel,
    /// Coordinates.
    n: usize,
}

impl CompiledTangent {
    /// Differentiates the compiled M and F of `compiled` (which belongs to
    /// `system`, possibly driven by inputs) and compiles the tangent kernel.
    ///
    /// # Errors
    ///
    /// [`JitError`] (a bug in mech, or an unsupported machine).
    pub fn compile(system: &System, compiled: &CompiledSystem) -> Result<CompiledTangent, JitError> {
        let exprs = &compiled.exprs;
        let mut arena = exprs.arena.scratch();
        let n = compiled.n;
        let coords = &system.model.coords;
        let acc: Vec<SymbolId> = coords.iter().map(|c| c.acceleration).collect();
        let mut vars = exprs.vars.clone();
        vars.extend(&acc);
        let mut residual = Vec::with_capacity(n);
        for a in 0..n {
            let mut terms = vec![exprs.forcing[a]];
            for (b, &symbol) in acc.iter().enumerate() {
                let a_b = arena.sym(symbol);
                let m_a_b = arena.mul2(exprs.mass[a * n + b], a_b);
                terms.push(arena.neg(m_a_b));
            }
            residual.push(arena.add(&terms));
        }
        let mut outputs: Vec<ExprId> = exprs.mass.clone();
        for &r in &residual {
            for c in coords {
                outputs.push(arena.diff(r, c.q));
            }
        }
        for &f in &exprs.forcing {
            for c in coords {
                outputs.push(arena.diff(f, c.velocity));
            }
        }
        let spec = KernelSpec { name: "tangent", vars: &vars, params: &exprs.params, outputs: &outputs };
        let kernel = jit::compile(&arena, &[spec])?.kernel(0).clone();
        Ok(CompiledTangent { kernel, n })
    }

    /// The flow of `system` with `k` tangent vectors: state `[y, δ_1..δ_k]`.
    pub fn flow<'a>(&'a self, system: &'a CompiledSystem, k: usize) -> TangentFlow<'a> {
        let n = self.n;
        TangentFlow {
            tangent: self,
            rhs: MechanicalRhs::new(system),
            params: &system.params,
            k,
            vars: vec![0.0; 1 + 3 * n],
            terms: vec![0.0; 3 * n * n],
            factor: vec![0.0; n * n],
            backup: vec![0.0; n * n],
            pivots: vec![0; n],
        }
    }
}

/// y = (q, q') with k tangent vectors δ = (δq, δq'): y' = (q', q''),
/// δ' = (δq', δa).
pub struct TangentFlow<'a> {
    tangent: &'a CompiledTangent,
    rhs: MechanicalRhs<'a>,
    params: &'a [f64],
    k: usize,
    vars: Vec<f64>,
    /// The kernel's outputs: M, ∂R/∂q, ∂F/∂q'.
    terms: Vec<f64>,
    /// M's Cholesky factor (or scratch for LU).
    factor: Vec<f64>,
    backup: Vec<f64>,
    pivots: Vec<usize>,
}

impl TangentFlow<'_> {
    /// The Jacobian ∂y'/∂y of the first-order right-hand side at (t, y), 2n × 2n row-major.
    ///
    /// # Errors
    ///
    /// As the right-hand side (a singular M).
    pub fn jacobian(&mut self, t: f64, y: &[f64]) -> Result<Vec<f64>, RhsError> {
        let n = self.tangent.n;
        let d = 2 * n;
        let mut columns = vec![0.0; d * d];
        let mut state = y[..d].to_vec();
        let mut unit = vec![0.0; d];
        let saved = self.k;
        self.k = 1;
        for j in 0..d {
            state.truncate(d);
            unit.fill(0.0);
            unit[j] = 1.0;
            state.extend_from_slice(&unit);
            let mut out = vec![0.0; 2 * d];
            let result = self.rhs(t, &state, &mut out);
            if let Err(e) = result {
                self.k = saved;
                return Err(e);
            }
            for i in 0..d {
                columns[i * d + j] = out[d + i];
            }
        }
        self.k = saved;
        Ok(columns)
    }
}

impl OdeSystem for TangentFlow<'_> {
    fn dim(&self) -> usize {
        2 * self.tangent.n * (1 + self.k)
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let n = self.tangent.n;
        let d = 2 * n;
        self.rhs.rhs(t, &y[..d], &mut dy[..d])?;
        self.vars[0] = t;
        self.vars[1..=d].copy_from_slice(&y[..d]);
        self.vars[1 + d..].copy_from_slice(&dy[n..d]);
        self.tangent.kernel.call(&self.vars, self.params, &mut self.terms);
        let (mass, jacobians) = self.terms.split_at(n * n);
        let (by_q, by_v) = jacobians.split_at(n * n);
        self.factor.copy_from_slice(mass);
        let cholesky = cholesky_factor(&mut self.factor, n, 1e-14).is_ok();
        for j in 0..self.k {
            let delta = &y[d * (1 + j)..d * (2 + j)];
            let out = &mut dy[d * (1 + j)..d * (2 + j)];
            let (dq, dv) = delta.split_at(n);
            let (out_q, out_a) = out.split_at_mut(n);
            out_q.copy_from_slice(dv);
            for a in 0..n {
                let row = a * n..(a + 1) * n;
                let q_part: f64 = by_q[row.clone()].iter().zip(dq).map(|(m, x)| m * x).sum();
                let v_part: f64 = by_v[row].iter().zip(dv).map(|(m, x)| m * x).sum();
                out_a[a] = q_part + v_part;
            }
            if cholesky {
                cholesky_substitute(&self.factor, out_a, n);
            } else {
                self.backup.copy_from_slice(mass);
                let mut scratch = vec![0.0; n * n];
                solve_in_place(&mut self.backup, out_a, n, &mut scratch, &mut self.pivots)
                    .map_err(|_| RhsError::new("the mass matrix is singular in the tangent equations"))?;
            }
        }
        Ok(())
    }
}
