//! A derived [`System`] JIT-compiled into a [`MechanicalSystem`]: the
//! kernels the analyses need (M, F and the forcing Jacobians ∂F/∂q, ∂F/∂q'),
//! differentiated symbolically and compiled with Cranelift.
//!
//! The analyses are for autonomous systems, so time is set to 0 before
//! anything is differentiated (a model such as the bead on a spinning hoop
//! writes `t` but does not depend on it: ∂L/∂t ≡ 0). Two sets of kernels are
//! compiled:
//! - **static** kernels over q alone, with q' = 0 substituted before
//!   differentiating: F(q, 0), ∂F/∂q and ∂F/∂q' at q' = 0. They are what the
//!   equilibrium search and the linearization call, thousands of times, and
//!   are much smaller than the general ones (the velocity terms vanish);
//! - **general** kernels over (q, q'): F and its two Jacobians anywhere, used
//!   when a caller asks at a non-zero velocity. They are compiled on first
//!   use, so an analysis that only looks at rest pays nothing for them.
//!
//! The mass matrix is evaluated at q' = 0 (for a Lagrangian quadratic in the
//! velocities it does not depend on them). A model with constraints also gets
//! a kernel for its constraints at rest (values, rows and their derivatives),
//! through which [`ConstrainedSystem`] is implemented.

use std::collections::HashMap;

use crate::derive::System;
use crate::jit::{self, JitError, Kernel, KernelSpec};
use crate::symbolic::{ExprArena, ExprId, SymbolId};

use super::constrained::{ConstrainedSystem, ConstraintLayout};
use super::system::MechanicalSystem;

/// The compiled kernels of one autonomous system, with parameter values baked in at call time.
#[derive(Clone)]
pub struct CompiledMechanics {
    /// The number of coordinates.
    n: usize,
    /// The coordinate names, in order.
    names: Vec<String>,
    /// Which coordinates are angles.
    angles: Vec<bool>,
    /// The natural size of each non-angle coordinate.
    scales: Vec<f64>,
    /// The parameter values, in declaration order.
    params: Vec<f64>,
    /// M(q) at q' = 0, n×n row-major, over vars [q].
    mass: Kernel,
    /// F(q, 0), over vars [q].
    static_forcing: Kernel,
    /// [∂F/∂q, ∂F/∂q'] at q' = 0 (2n² outputs), over vars [q].
    static_jacobians: Kernel,
    /// The symbolic inputs of the general kernels, kept until they are compiled.
    general_source: Option<GeneralSource>,
    /// F(q, q') and [∂F/∂q, ∂F/∂q'], over vars [q, q'], once compiled.
    general: Option<(Kernel, Kernel)>,
    /// ∂M_ab/∂q_c (n³ outputs, index (a n + b) n + c), over vars [q], once compiled.
    mass_derivatives: Option<Kernel>,
    /// The number of inputs (parameters declared with `input`).
    n_inputs: usize,
    /// ∂F_a/∂u_j (n × r, row-major), over vars [q, q'], once compiled.
    input_jacobian: Option<Kernel>,
    /// The constraints at rest in the layout of [`ConstraintLayout`], over
    /// vars [q]; `None` without constraints.
    constraints: Option<Kernel>,
    /// The number of constraints.
    n_constraints: usize,
    /// Scratch for the variables of a general kernel call.
    vars: Vec<f64>,
    /// Scratch for both Jacobians (2n²).
    jacobian_scratch: Vec<f64>,
}

/// What the general kernels are compiled from.
#[derive(Clone)]
struct GeneralSource {
    /// The arena holding the expressions below.
    arena: ExprArena,
    /// [q, q'] symbols.
    vars: Vec<SymbolId>,
    /// Parameter symbols.
    params: Vec<SymbolId>,
    /// F (with t, until the general kernels are compiled; then with t = 0).
    forcing: Vec<ExprId>,
    /// The substitution t → 0.
    no_time: HashMap<SymbolId, ExprId>,
    /// ∂F/∂q then ∂F/∂q', row-major, with t = 0.
    jacobians: Vec<ExprId>,
    /// M at rest and t = 0, row-major.
    mass: Vec<ExprId>,
    /// The symbols of the inputs, in declaration order.
    inputs: Vec<SymbolId>,
}

impl CompiledMechanics {
    /// Differentiates and compiles the kernels of `system` (which must be
    /// autonomous: time is set to 0), with parameter values `params` in
    /// declaration order and `scales` the natural size of each coordinate.
    ///
    /// # Errors
    ///
    /// A [`JitError`] when Cranelift cannot compile the kernels (a bug in
    /// mech or an unsupported host).
    pub fn compile(system: &System, params: Vec<f64>, scales: Vec<f64>) -> Result<CompiledMechanics, JitError> {
        let model = &system.model;
        let n = system.n_coords();
        let mut arena = model.arena.clone();
        let qs: Vec<SymbolId> = model.coords.iter().map(|c| c.q).collect();
        let vs: Vec<SymbolId> = model.coords.iter().map(|c| c.velocity).collect();
        let param_symbols: Vec<SymbolId> = model.params.iter().map(|p| p.symbol).collect();

        // Time is set to 0 everywhere; the velocities additionally for the static kernels.
        let zero = arena.zero();
        let no_time: HashMap<SymbolId, ExprId> = HashMap::from([(model.time, zero)]);
        let mut at_rest = no_time.clone();
        at_rest.extend(vs.iter().map(|&v| (v, zero)));

        let mass: Vec<ExprId> = arena.substitute_many(&system.mass_matrix, &at_rest);
        let static_forcing = static_forcing(system, &mut arena, &at_rest);
        let static_jacobians = static_jacobians(system, &mut arena, &static_forcing, &at_rest);
        let constraints = constraints_at_rest(system, &mut arena, &at_rest);
        let mut specs = vec![
            KernelSpec { name: "mass_matrix_at_rest", vars: &qs, params: &param_symbols, outputs: &mass },
            KernelSpec { name: "forcing_at_rest", vars: &qs, params: &param_symbols, outputs: &static_forcing },
            KernelSpec {
                name: "forcing_jacobians_at_rest",
                vars: &qs,
                params: &param_symbols,
                outputs: &static_jacobians,
            },
        ];
        if !constraints.is_empty() {
            specs.push(KernelSpec {
                name: "constraints_at_rest",
                vars: &qs,
                params: &param_symbols,
                outputs: &constraints,
            });
        }
        let compiled = jit::compile(&arena, &specs)?;

        let mut vars = qs.clone();
        vars.extend(&vs);
        let general_source = GeneralSource {
            arena,
            vars,
            params: param_symbols,
            forcing: system.forcing.clone(),
            no_time,
            jacobians: Vec::new(),
            mass,
            inputs: model.params.iter().filter(|p| p.input).map(|p| p.symbol).collect(),
        };
        Ok(CompiledMechanics {
            n,
            names: model.coords.iter().map(|c| c.name.clone()).collect(),
            angles: model.coords.iter().map(|c| c.angle).collect(),
            scales,
            params,
            mass: compiled.kernel(0).clone(),
            static_forcing: compiled.kernel(1).clone(),
            static_jacobians: compiled.kernel(2).clone(),
            general_source: Some(general_source),
            general: None,
            mass_derivatives: None,
            n_inputs: model.params.iter().filter(|p| p.input).count(),
            input_jacobian: None,
            constraints: (!constraints.is_empty()).then(|| compiled.kernel(3).clone()),
            n_constraints: system.n_constraints(),
            vars: vec![0.0; 2 * n],
            jacobian_scratch: vec![0.0; 2 * n * n],
        })
    }

    /// The coordinate names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Replaces the parameter values (declaration order) and the coordinate
    /// scales; nothing is recompiled.
    pub fn set_values(&mut self, params: Vec<f64>, scales: Vec<f64>) {
        self.params = params;
        self.scales = scales;
    }

    /// Compiles the kernel of ∂F/∂u on first use; false if that fails.
    fn ensure_input_jacobian(&mut self) -> bool {
        if self.input_jacobian.is_none() {
            let Some(source) = self.general_source.as_mut() else { return false };
            let mut derivatives = Vec::with_capacity(self.n * source.inputs.len());
            for &f in &source.forcing {
                let f = source.arena.substitute(f, &source.no_time);
                for &u in &source.inputs {
                    derivatives.push(source.arena.diff(f, u));
                }
            }
            let specs = [KernelSpec {
                name: "input_jacobian",
                vars: &source.vars,
                params: &source.params,
                outputs: &derivatives,
            }];
            let Ok(compiled) = jit::compile(&source.arena, &specs) else { return false };
            self.input_jacobian = Some(compiled.kernel(0).clone());
        }
        true
    }

    /// Compiles the kernel of ∂M/∂q on first use; false if that fails.
    fn ensure_mass_derivatives(&mut self) -> bool {
        if self.mass_derivatives.is_none() {
            let Some(source) = self.general_source.as_mut() else { return false };
            let qs = &source.vars[..self.n];
            let mut derivatives = Vec::with_capacity(self.n * self.n * self.n);
            for &m in &source.mass {
                for &q in qs {
                    derivatives.push(source.arena.diff(m, q));
                }
            }
            let specs = [KernelSpec {
                name: "mass_matrix_derivatives",
                vars: qs,
                params: &source.params,
                outputs: &derivatives,
            }];
            let Ok(compiled) = jit::compile(&source.arena, &specs) else { return false };
            self.mass_derivatives = Some(compiled.kernel(0).clone());
        }
        true
    }

    /// Compiles the general kernels on first use; false if that fails.
    fn ensure_general(&mut self) -> bool {
        if self.general.is_none() {
            let Some(source) = self.general_source.as_mut() else { return false };
            source.forcing = source.arena.substitute_many(&source.forcing, &source.no_time);
            let mut jacobians = Vec::with_capacity(2 * self.n * self.n);
            let (qs, vs) = source.vars.split_at(self.n);
            for &f in &source.forcing {
                for &q in qs {
                    jacobians.push(source.arena.diff(f, q));
                }
            }
            for &f in &source.forcing {
                for &v in vs {
                    jacobians.push(source.arena.diff(f, v));
                }
            }
            source.jacobians = jacobians;
            let specs = [
                KernelSpec { name: "forcing", vars: &source.vars, params: &source.params, outputs: &source.forcing },
                KernelSpec {
                    name: "forcing_jacobians",
                    vars: &source.vars,
                    params: &source.params,
                    outputs: &source.jacobians,
                },
            ];
            let Ok(compiled) = jit::compile(&source.arena, &specs) else { return false };
            self.general = Some((compiled.kernel(0).clone(), compiled.kernel(1).clone()));
        }
        true
    }

    /// Fills the scratch variables with [q, q'].
    fn load_vars(&mut self, q: &[f64], qd: &[f64]) {
        self.vars[..self.n].copy_from_slice(q);
        self.vars[self.n..].copy_from_slice(qd);
    }
}

impl MechanicalSystem for CompiledMechanics {
    fn n_coords(&self) -> usize {
        self.n
    }

    fn is_angle(&self, a: usize) -> bool {
        self.angles.get(a).copied().unwrap_or(false)
    }

    fn mass_matrix(&mut self, q: &[f64], out: &mut [f64]) {
        self.mass.call(q, &self.params, out);
    }

    fn forcing(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        if qd.iter().all(|&v| v == 0.0) {
            self.static_forcing.call(q, &self.params, out);
            return;
        }
        self.load_vars(q, qd);
        self.ensure_general();
        match &self.general {
            Some((forcing, _)) => forcing.call(&self.vars, &self.params, out),
            None => out.fill(f64::NAN),
        }
    }

    fn forcing_jacobians(&mut self, q: &[f64], qd: &[f64], dfdq: &mut [f64], dfdqd: &mut [f64]) {
        let n2 = self.n * self.n;
        let mut both = std::mem::take(&mut self.jacobian_scratch);
        if qd.iter().all(|&v| v == 0.0) {
            self.static_jacobians.call(q, &self.params, &mut both);
        } else {
            self.load_vars(q, qd);
            self.ensure_general();
            match &self.general {
                Some((_, jacobians)) => jacobians.call(&self.vars, &self.params, &mut both),
                None => both.fill(f64::NAN),
            }
        }
        dfdq.copy_from_slice(&both[..n2]);
        dfdqd.copy_from_slice(&both[n2..]);
        self.jacobian_scratch = both;
    }

    fn scale(&self, a: usize) -> f64 {
        self.scales.get(a).copied().unwrap_or(1.0)
    }

    /// A copy without the symbolic sources of the kernels compiled on first
    /// use (the kernels already compiled are shared): at rest it needs none.
    fn fork_at_rest(&self) -> Option<Box<dyn MechanicalSystem + Send>> {
        Some(Box::new(CompiledMechanics {
            n: self.n,
            names: self.names.clone(),
            angles: self.angles.clone(),
            scales: self.scales.clone(),
            params: self.params.clone(),
            mass: self.mass.clone(),
            static_forcing: self.static_forcing.clone(),
            static_jacobians: self.static_jacobians.clone(),
            general_source: None,
            general: self.general.clone(),
            mass_derivatives: self.mass_derivatives.clone(),
            n_inputs: self.n_inputs,
            input_jacobian: self.input_jacobian.clone(),
            constraints: self.constraints.clone(),
            n_constraints: self.n_constraints,
            vars: self.vars.clone(),
            jacobian_scratch: self.jacobian_scratch.clone(),
        }))
    }

    fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    fn input_jacobian(&mut self, q: &[f64], qd: &[f64], out: &mut [f64]) -> bool {
        if self.n_inputs == 0 || !self.ensure_input_jacobian() {
            return false;
        }
        self.load_vars(q, qd);
        match &self.input_jacobian {
            Some(kernel) => {
                kernel.call(&self.vars, &self.params, out);
                true
            }
            None => false,
        }
    }

    fn mass_matrix_derivatives(&mut self, q: &[f64], out: &mut [f64]) -> bool {
        if !self.ensure_mass_derivatives() {
            return false;
        }
        match &self.mass_derivatives {
            Some(kernel) => {
                kernel.call(q, &self.params, out);
                true
            }
            None => false,
        }
    }
}

impl ConstrainedSystem for CompiledMechanics {
    fn n_constraints(&self) -> usize {
        self.n_constraints
    }

    fn constraints_at_rest(&mut self, q: &[f64], out: &mut [f64]) {
        match &self.constraints {
            Some(kernel) => kernel.call(q, &self.params, out),
            None => out.fill(f64::NAN),
        }
    }
}

/// The constraints at rest and t = 0 in the layout of [`ConstraintLayout`]:
/// values (g, or c(q, 0)), their gradients, the rows G and their derivatives.
fn constraints_at_rest(system: &System, arena: &mut ExprArena, at_rest: &HashMap<SymbolId, ExprId>) -> Vec<ExprId> {
    let layout = ConstraintLayout { n: system.n_coords(), m: system.n_constraints() };
    let qs: Vec<SymbolId> = system.model.coords.iter().map(|c| c.q).collect();
    let zero = arena.zero();
    let mut out = vec![zero; layout.len()];
    for (k, constraint) in system.constraints.iter().enumerate() {
        let value = arena.substitute(constraint.function, at_rest);
        out[layout.value(k)] = value;
        for (b, &q) in qs.iter().enumerate() {
            out[layout.gradient(k, b)] = arena.diff(value, q);
        }
        for (a, &entry) in constraint.row.iter().enumerate() {
            let entry = arena.substitute(entry, at_rest);
            out[layout.row(k, a)] = entry;
            for (b, &q) in qs.iter().enumerate() {
                out[layout.row_derivative(k, a, b)] = arena.diff(entry, q);
            }
        }
    }
    out
}

/// F(q, 0) at t = 0 from the parts of F rather than from F itself (whose
/// velocity terms make it much larger): with the definition of
/// [`System::forcing`], at q' = 0
///
/// F_a = ∂L₀/∂q_a − ∂p_a/∂t + Q_a − ∂R/∂q_a',
///
/// where L₀ is L at rest (T₀ − V, small) and the last three terms are taken
/// at rest after differentiating.
fn static_forcing(system: &System, arena: &mut ExprArena, at_rest: &HashMap<SymbolId, ExprId>) -> Vec<ExprId> {
    let model = &system.model;
    let lagrangian_at_rest = arena.substitute(model.lagrangian, at_rest);
    let mut sums = Vec::with_capacity(system.n_coords());
    for (a, coord) in model.coords.iter().enumerate() {
        let potential_force = arena.diff(lagrangian_at_rest, coord.q);
        let momentum_rate = arena.diff(system.momenta[a], model.time);
        let dissipative = arena.diff(model.dissipation, coord.velocity);
        let terms = [potential_force, arena.neg(momentum_rate), model.forces[a], arena.neg(dissipative)];
        sums.push(arena.add(&terms));
    }
    arena.substitute_many(&sums, at_rest)
}

/// [∂F/∂q, ∂F/∂q'] at q' = 0 and t = 0, row-major, from the parts of F
/// rather than from F itself (whose velocity terms make it much larger).
///
/// With F_a = ∂L/∂q_a − Σ_b (∂p_a/∂q_b) q_b' − ∂p_a/∂t + Q_a − ∂R/∂q_a'
/// (the definition of [`System::forcing`]) and p_a = ∂L/∂q_a', at q' = 0
///
/// ∂F_a/∂q_c' = ∂p_c/∂q_a − ∂p_a/∂q_c − ∂M_ac/∂t + ∂Q_a/∂q_c' − ∂²R/∂q_a'∂q_c',
///
/// where p, Q and R may be set to rest before differentiating by q (the
/// first two terms are the gyroscopic coupling, the last two damping).
/// ∂F/∂q at rest is the derivative of F(q, 0) itself.
fn static_jacobians(
    system: &System,
    arena: &mut ExprArena,
    static_forcing: &[ExprId],
    at_rest: &HashMap<SymbolId, ExprId>,
) -> Vec<ExprId> {
    let model = &system.model;
    let n = system.n_coords();
    let qs: Vec<SymbolId> = model.coords.iter().map(|c| c.q).collect();
    let vs: Vec<SymbolId> = model.coords.iter().map(|c| c.velocity).collect();
    let mut out = Vec::with_capacity(2 * n * n);
    for &f0 in static_forcing {
        for &q in &qs {
            out.push(arena.diff(f0, q));
        }
    }
    let momenta_at_rest: Vec<ExprId> = arena.substitute_many(&system.momenta, at_rest);
    let dissipation_rates: Vec<ExprId> = vs.iter().map(|&v| arena.diff(model.dissipation, v)).collect();
    let mut sums = Vec::with_capacity(n * n);
    for a in 0..n {
        for c in 0..n {
            let gyroscopic_ca = arena.diff(momenta_at_rest[c], qs[a]);
            let gyroscopic_ac = arena.diff(momenta_at_rest[a], qs[c]);
            let mass_rate = arena.diff(system.mass(a, c), model.time);
            let force_rate = arena.diff(model.forces[a], vs[c]);
            let damping = arena.diff(dissipation_rates[a], vs[c]);
            let terms = [gyroscopic_ca, arena.neg(gyroscopic_ac), arena.neg(mass_rate), force_rate, arena.neg(damping)];
            sums.push(arena.add(&terms));
        }
    }
    out.extend(arena.substitute_many(&sums, at_rest));
    out
}
