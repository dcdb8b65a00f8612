//! The Euler–Lagrange boundary-value problem of a functional ∫L dx,
//! compiled: the first-order system the collocation of `numeric::bvp`
//! solves, with its exact Jacobian.
//!
//! The state is z = (y, v, w, λ, S): the n coordinates y and their
//! derivatives v = y', one running integral w_k = ∫G_k dx per
//! isoperimetric constraint, its multiplier λ_k (constant, λ' = 0), and the
//! running value S = ∫L dx of the functional. With L̂ = L + Σ λ_k G_k the
//! integrand of the constrained problem (the multipliers are parameters of
//! its derived system), z' = (v, a, G, 0, L), where M a = F are the
//! Euler–Lagrange equations of L̂.
//!
//! The Jacobian follows as in `tangent`: with R(x, y, v, λ, a) = F − M a,
//! M ∂a/∂z = ∂R/∂z at a = M⁻¹F, the accelerations held fixed in R, so M is
//! never inverted symbolically. One kernel gives M and F, one ∂R/∂(y, v, λ)
//! with G, L and their derivatives, and one the momenta p = ∂L̂/∂v with
//! their derivatives, for natural boundary conditions p = 0 at a free end.
//!
//! Boundary conditions: at each end every coordinate is given (y_a = value)
//! or free (p_a = 0); at the first end w = 0 and S = 0, at the last
//! w_k = c_k. The first end has n + m + 1 conditions, the last n + m.

use crate::derive::System;
use crate::jit::{self, JitError, Kernel, KernelSpec};
use crate::numeric::banded::{dense_lu_factor, dense_lu_solve};
use crate::numeric::bvp::BvpSystem;
use crate::numeric::ode::RhsError;
use crate::symbolic::double::{Double, DoubleTape};
use crate::symbolic::{ExprId, SymbolId};

/// The compiled kernels of one extremal problem.
#[derive(Clone, Debug)]
pub struct CompiledExtremal {
    /// Coordinates n.
    pub n: usize,
    /// Isoperimetric constraints m.
    pub m: usize,
    /// `[x, y, v, λ]` → M (n², row-major), F (n).
    dynamics: Kernel,
    /// `[x, y, v, λ, a]` → ∂R/∂y (n²), ∂R/∂v (n²), ∂R/∂λ (n m), G (m),
    /// ∂G/∂y (m n), ∂G/∂v (m n), L, ∂L/∂y (n), ∂L/∂v (n).
    jacobian: Kernel,
    /// `[x, y, v, λ]` → p (n), ∂p/∂y (n²), ∂p/∂v (n²), ∂p/∂λ (n m).
    momenta: Kernel,
    /// The values of the model's parameters (not the multipliers).
    pub params: Vec<f64>,
    /// M and F in double-double near the ends where their terms cancel.
    precise: Option<PreciseEnds>,
}

/// Where M and F are evaluated in double-double ([`CompiledExtremal::precise_near`]).
#[derive(Clone, Debug)]
struct PreciseEnds {
    /// M and F over (x, y, v, λ) then the parameters.
    tape: DoubleTape,
    /// The ends it is used at.
    ends: Vec<f64>,
    /// Within this distance of one of them.
    width: f64,
}

/// What an end of the path fixes of one coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EndCondition {
    /// y = value.
    Fixed(f64),
    /// Free: the natural boundary condition ∂L̂/∂y' = 0.
    Free,
}

impl CompiledExtremal {
    /// Compiles the problem of `system`, whose Lagrangian is L̂ = L + Σ λ_k
    /// G_k with the multipliers `multipliers` among its parameters;
    /// `integrands` are the G_k and `value` is L, in its arena; `params`
    /// are the values of its other parameters, in declaration order.
    ///
    /// # Errors
    ///
    /// [`JitError`] (a bug in mech, or an unsupported machine).
    pub fn compile(
        system: &System,
        multipliers: &[SymbolId],
        integrands: &[ExprId],
        value: ExprId,
        params: Vec<f64>,
    ) -> Result<CompiledExtremal, JitError> {
        let model = &system.model;
        let n = model.coords.len();
        let m = multipliers.len();
        let mut arena = model.arena.scratch();
        let qs: Vec<SymbolId> = model.coords.iter().map(|c| c.q).collect();
        let vs: Vec<SymbolId> = model.coords.iter().map(|c| c.velocity).collect();
        let accs: Vec<SymbolId> = model.coords.iter().map(|c| c.acceleration).collect();
        let mut vars: Vec<SymbolId> = vec![model.time];
        vars.extend(&qs);
        vars.extend(&vs);
        vars.extend(multipliers);
        let mut jacobian_vars = vars.clone();
        jacobian_vars.extend(&accs);
        let param_symbols: Vec<SymbolId> =
            model.params.iter().map(|p| p.symbol).filter(|s| !multipliers.contains(s)).collect();

        let mut dynamics = system.mass_matrix.clone();
        dynamics.extend(&system.forcing);

        let mut residual = Vec::with_capacity(n);
        for a in 0..n {
            let mut terms = vec![system.forcing[a]];
            for (b, &acc) in accs.iter().enumerate() {
                let ab = arena.sym(acc);
                let mab = arena.mul2(system.mass_matrix[a * n + b], ab);
                terms.push(arena.neg(mab));
            }
            residual.push(arena.add(&terms));
        }
        let mut jacobian = Vec::new();
        for &r in &residual {
            for &q in &qs {
                jacobian.push(arena.diff(r, q));
            }
        }
        for &r in &residual {
            for &v in &vs {
                jacobian.push(arena.diff(r, v));
            }
        }
        for &r in &residual {
            for &l in multipliers {
                jacobian.push(arena.diff(r, l));
            }
        }
        jacobian.extend(integrands);
        for &g in integrands {
            for &q in &qs {
                jacobian.push(arena.diff(g, q));
            }
        }
        for &g in integrands {
            for &v in &vs {
                jacobian.push(arena.diff(g, v));
            }
        }
        jacobian.push(value);
        for &q in &qs {
            jacobian.push(arena.diff(value, q));
        }
        for &v in &vs {
            jacobian.push(arena.diff(value, v));
        }

        let mut momenta = system.momenta.clone();
        for &p in &system.momenta {
            for &q in &qs {
                momenta.push(arena.diff(p, q));
            }
        }
        for &p in &system.momenta {
            for &v in &vs {
                momenta.push(arena.diff(p, v));
            }
        }
        for &p in &system.momenta {
            for &l in multipliers {
                momenta.push(arena.diff(p, l));
            }
        }
        let specs = [
            KernelSpec { name: "extremal_dynamics", vars: &vars, params: &param_symbols, outputs: &dynamics },
            KernelSpec { name: "extremal_jacobian", vars: &jacobian_vars, params: &param_symbols, outputs: &jacobian },
            KernelSpec { name: "extremal_momenta", vars: &vars, params: &param_symbols, outputs: &momenta },
        ];
        let compiled = jit::compile(&arena, &specs)?;
        Ok(CompiledExtremal {
            n,
            m,
            dynamics: compiled.kernel(0).clone(),
            jacobian: compiled.kernel(1).clone(),
            momenta: compiled.kernel(2).clone(),
            params,
            precise: None,
        })
    }

    /// The same kernels, with M and F evaluated in double-double
    /// (`symbolic::double`) within `width` of each of `ends`: where the
    /// equations have a singular point, their terms grow like an inverse
    /// power of the distance to it and cancel to a finite acceleration, and
    /// in `f64` that cancellation would leave rounding of the size of the
    /// terms (a stretched singular end, `engine::extremize`). `system` and
    /// `multipliers` are those the kernels were compiled from.
    pub fn precise_near(mut self, system: &System, multipliers: &[SymbolId], ends: Vec<f64>, width: f64) -> Self {
        let model = &system.model;
        let mut inputs: Vec<SymbolId> = vec![model.time];
        inputs.extend(model.coords.iter().map(|c| c.q));
        inputs.extend(model.coords.iter().map(|c| c.velocity));
        inputs.extend(multipliers);
        inputs.extend(model.params.iter().map(|p| p.symbol).filter(|s| !multipliers.contains(s)));
        let mut roots = system.mass_matrix.clone();
        roots.extend(&system.forcing);
        let tape = DoubleTape::new(&model.arena, &roots, &inputs);
        self.precise = Some(PreciseEnds { tape, ends, width });
        self
    }

    /// M and F into `out` at `vars` = (x, y, v, λ): in double-double near
    /// the ends of [`CompiledExtremal::precise_near`], else by the kernel.
    fn dynamics_into(&self, vars: &[f64], out: &mut [f64], scratch: &mut (Vec<f64>, Vec<Double>)) {
        match &self.precise {
            Some(p) if p.ends.iter().any(|e| (vars[0] - e).abs() < p.width) => {
                let (inputs, values) = scratch;
                inputs.clear();
                inputs.extend_from_slice(vars);
                inputs.extend_from_slice(&self.params);
                p.tape.eval(inputs, values, out);
            }
            _ => self.dynamics.call(vars, &self.params, out),
        }
    }

    /// The components of the state z = (y, v, w, λ, S).
    pub fn dim(&self) -> usize {
        2 * self.n + 2 * self.m + 1
    }

    /// M and F at (x, y, v, λ).
    pub fn mass_and_forcing(&self, x: f64, y: &[f64], v: &[f64], lambda: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let n = self.n;
        let vars = self.vars(x, y, v, lambda, None);
        let mut out = vec![0.0; n * n + n];
        self.dynamics.call(&vars, &self.params, &mut out);
        let forcing = out.split_off(n * n);
        (out, forcing)
    }

    /// L and the G_k at (x, y, v), with the multipliers at `lambda`.
    pub fn integrands(&self, x: f64, y: &[f64], v: &[f64], lambda: &[f64]) -> (f64, Vec<f64>) {
        let (n, m) = (self.n, self.m);
        let acc = vec![0.0; n];
        let vars = self.vars(x, y, v, lambda, Some(&acc));
        let mut out = vec![0.0; self.jacobian.n_outputs()];
        self.jacobian.call(&vars, &self.params, &mut out);
        let g0 = 2 * n * n + n * m;
        (out[g0 + m + 2 * m * n], out[g0..g0 + m].to_vec())
    }

    /// The momenta p = ∂L̂/∂y' at (x, y, v, λ).
    pub fn momenta_at(&self, x: f64, y: &[f64], v: &[f64], lambda: &[f64]) -> Vec<f64> {
        let vars = self.vars(x, y, v, lambda, None);
        let mut out = vec![0.0; self.momenta.n_outputs()];
        self.momenta.call(&vars, &self.params, &mut out);
        out.truncate(self.n);
        out
    }

    fn vars(&self, x: f64, y: &[f64], v: &[f64], lambda: &[f64], acc: Option<&[f64]>) -> Vec<f64> {
        let mut vars = Vec::with_capacity(1 + 3 * self.n + self.m);
        vars.push(x);
        vars.extend_from_slice(y);
        vars.extend_from_slice(v);
        vars.extend_from_slice(lambda);
        if let Some(acc) = acc {
            vars.extend_from_slice(acc);
        }
        vars
    }

    /// The boundary-value problem from `first` to `last` (the independent
    /// variable's values at the ends) with each coordinate's conditions
    /// there and the values c_k of the constraints.
    pub fn problem<'a>(
        &'a self,
        ends: [f64; 2],
        start: Vec<EndCondition>,
        end: Vec<EndCondition>,
        targets: Vec<f64>,
    ) -> ExtremalBvp<'a> {
        ExtremalBvp {
            compiled: self,
            ends,
            start,
            end,
            targets,
            legendre: None,
            legendre_lost: false,
            scratch: Scratch::default(),
        }
    }
}

/// The boundary-value problem of a [`CompiledExtremal`] between two ends.
pub struct ExtremalBvp<'a> {
    compiled: &'a CompiledExtremal,
    /// x at the first and the last end.
    ends: [f64; 2],
    /// The coordinates' conditions at the first end.
    start: Vec<EndCondition>,
    /// The coordinates' conditions at the last end.
    end: Vec<EndCondition>,
    /// c_k.
    targets: Vec<f64>,
    /// The sign of det M where the equations were first evaluated.
    legendre: Option<f64>,
    /// Whether det M has since vanished or changed sign somewhere: the
    /// Legendre condition failed at a point the solver went to.
    legendre_lost: bool,
    /// Buffers reused by every evaluation.
    scratch: Scratch,
}

/// The buffers of [`ExtremalBvp::rhs`], kept between calls.
#[derive(Default)]
struct Scratch {
    vars: Vec<f64>,
    dynamics: Vec<f64>,
    jacobian: Vec<f64>,
    pivots: Vec<usize>,
    acc: Vec<f64>,
    column: Vec<f64>,
    precise: (Vec<f64>, Vec<Double>),
}

impl ExtremalBvp<'_> {
    /// Whether some point evaluated since the first had det ∂²L/∂y'∂y'
    /// zero or of the other sign (the soap film pinching to the axis).
    pub fn legendre_lost(&self) -> bool {
        self.legendre_lost
    }

    /// The conditions of one end: coordinates given or free, then w − (0 or
    /// c), then (at the first end) S.
    fn conditions(
        &self,
        x: f64,
        z: &[f64],
        coords: &[EndCondition],
        targets: Option<&[f64]>,
        residual: &mut [f64],
        jacobian: &mut [f64],
    ) -> Result<(), RhsError> {
        let (n, m) = (self.compiled.n, self.compiled.m);
        let d = self.compiled.dim();
        jacobian.fill(0.0);
        let (y, v, lambda) = (&z[..n], &z[n..2 * n], &z[2 * n + m..2 * n + 2 * m]);
        let momenta = if coords.contains(&EndCondition::Free) {
            let vars = self.compiled.vars(x, y, v, lambda, None);
            let mut out = vec![0.0; self.compiled.momenta.n_outputs()];
            self.compiled.momenta.call(&vars, &self.compiled.params, &mut out);
            out
        } else {
            Vec::new()
        };
        for (a, condition) in coords.iter().enumerate() {
            match *condition {
                EndCondition::Fixed(value) => {
                    residual[a] = y[a] - value;
                    jacobian[a * d + a] = 1.0;
                }
                EndCondition::Free => {
                    residual[a] = momenta[a];
                    for b in 0..n {
                        jacobian[a * d + b] = momenta[n + a * n + b];
                        jacobian[a * d + n + b] = momenta[n + n * n + a * n + b];
                    }
                    for k in 0..m {
                        jacobian[a * d + 2 * n + m + k] = momenta[n + 2 * n * n + a * m + k];
                    }
                }
            }
        }
        for k in 0..m {
            let row = n + k;
            residual[row] = z[2 * n + k] - targets.map_or(0.0, |t| t[k]);
            jacobian[row * d + 2 * n + k] = 1.0;
        }
        if targets.is_none() {
            let row = n + m;
            residual[row] = z[d - 1];
            jacobian[row * d + d - 1] = 1.0;
        }
        Ok(())
    }
}

impl BvpSystem for ExtremalBvp<'_> {
    fn dim(&self) -> usize {
        self.compiled.dim()
    }

    fn n_start_conditions(&self) -> usize {
        self.compiled.n + self.compiled.m + 1
    }

    fn rhs(&mut self, x: f64, z: &[f64], f: &mut [f64], jac: &mut [f64]) -> Result<(), RhsError> {
        let c = self.compiled;
        let (n, m) = (c.n, c.m);
        let d = c.dim();
        let (y, v, lambda) = (&z[..n], &z[n..2 * n], &z[2 * n + m..2 * n + 2 * m]);
        // vars = [x, y, v, λ], then the accelerations for the Jacobian kernel.
        let scratch = &mut self.scratch;
        scratch.vars.clear();
        scratch.vars.push(x);
        scratch.vars.extend_from_slice(y);
        scratch.vars.extend_from_slice(v);
        scratch.vars.extend_from_slice(lambda);
        scratch.dynamics.resize(n * n + n, 0.0);
        c.dynamics_into(&scratch.vars, &mut scratch.dynamics, &mut scratch.precise);
        let (mass, forcing) = scratch.dynamics.split_at_mut(n * n);
        let acc = &mut scratch.acc;
        acc.clear();
        acc.extend_from_slice(forcing);
        let pivots = &mut scratch.pivots;
        pivots.resize(n, 0);
        if dense_lu_factor(mass, n, pivots).is_err() {
            self.legendre_lost = true;
            return Err(RhsError::new("the mass matrix is singular"));
        }
        let swaps = pivots.iter().enumerate().filter(|(i, p)| *i != **p).count();
        let det = (0..n).map(|i| mass[i * n + i]).product::<f64>() * if swaps % 2 == 0 { 1.0 } else { -1.0 };
        match self.legendre {
            None => self.legendre = Some(det.signum()),
            Some(sign) if det.signum() != sign => self.legendre_lost = true,
            Some(_) => {}
        }
        dense_lu_solve(mass, n, pivots, acc);
        scratch.vars.extend_from_slice(acc);
        scratch.jacobian.resize(c.jacobian.n_outputs(), 0.0);
        c.jacobian.call(&scratch.vars, &c.params, &mut scratch.jacobian);
        let mass: &[f64] = mass;
        let pivots: &[usize] = pivots;
        let (by_y, rest) = scratch.jacobian.split_at(n * n);
        let (by_v, rest) = rest.split_at(n * n);
        let (by_lambda, rest) = rest.split_at(n * m);
        let (g, rest) = rest.split_at(m);
        let (g_y, rest) = rest.split_at(m * n);
        let (g_v, rest) = rest.split_at(m * n);
        let (l, rest) = rest.split_at(1);
        let (l_y, l_v) = rest.split_at(n);
        jac.fill(0.0);
        f[..n].copy_from_slice(v);
        f[n..2 * n].copy_from_slice(acc);
        f[2 * n..2 * n + m].copy_from_slice(g);
        f[2 * n + m..2 * n + 2 * m].fill(0.0);
        f[d - 1] = l[0];
        for a in 0..n {
            jac[a * d + n + a] = 1.0;
        }
        // ∂a/∂z = M⁻¹ ∂R/∂z, column by column.
        let column = &mut scratch.column;
        column.resize(n, 0.0);
        let columns = (0..n)
            .map(|b| (b, by_y, n, b))
            .chain((0..n).map(|b| (n + b, by_v, n, b)))
            .chain((0..m).map(|k| (2 * n + m + k, by_lambda, m, k)));
        for (target, source, width, index) in columns {
            for a in 0..n {
                column[a] = source[a * width + index];
            }
            dense_lu_solve(mass, n, pivots, column);
            for a in 0..n {
                jac[(n + a) * d + target] = column[a];
            }
        }
        for k in 0..m {
            for b in 0..n {
                jac[(2 * n + k) * d + b] = g_y[k * n + b];
                jac[(2 * n + k) * d + n + b] = g_v[k * n + b];
            }
        }
        for b in 0..n {
            jac[(d - 1) * d + b] = l_y[b];
            jac[(d - 1) * d + n + b] = l_v[b];
        }
        Ok(())
    }

    fn start_conditions(&mut self, z: &[f64], residual: &mut [f64], jacobian: &mut [f64]) -> Result<(), RhsError> {
        let start = self.start.clone();
        self.conditions(self.ends[0], z, &start, None, residual, jacobian)
    }

    fn end_conditions(&mut self, z: &[f64], residual: &mut [f64], jacobian: &mut [f64]) -> Result<(), RhsError> {
        let (end, targets) = (self.end.clone(), self.targets.clone());
        self.conditions(self.ends[1], z, &end, Some(&targets), residual, jacobian)
    }
}
