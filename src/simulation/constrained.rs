//! Constrained motion: M q'' = F + Gᵀλ with G q'' = γ, solved as one
//! saddle-point system per right-hand-side call ([`ConstrainedRhs`]), with
//! drift control by projection and consistent initial states.
//!
//! **Sign convention.** λ_k is the multiplier of constraint k, and the
//! generalized constraint force on coordinate a is Q_a = Σ_k λ_k ∂g_k/∂q_a
//! for a holonomic constraint g_k = lhs − rhs (or Σ_k λ_k ∂c_k/∂q_a' for a
//! velocity constraint c_k = lhs − rhs). So for `constraint rod: x^2 + y^2 =
//! l^2` the force on a bob at (x, y) is 2λ(x, y): a rod in tension T pulls
//! it towards the pivot, and λ = −T/(2l).
//!
//! **Drift control.** The integrators call [`OdeSystem::project`] after
//! every accepted step. It moves q onto g(q, t) = 0 by Gauss–Newton steps
//! Δq = M⁻¹Gᵀ(G M⁻¹ Gᵀ)⁻¹ g (the nearest point in the kinetic metric), then
//! q' onto the tangent space G q' + ∂g/∂t = 0 and the velocity constraints
//! (one such step is exact, the constraints being linear in q'). The
//! residual therefore stays at rounding level for as long as the run lasts,
//! instead of growing like the integration error; the projection only
//! corrects by the local error of each step, so the order of the method is
//! unchanged. Baumgarte stabilisation was not chosen: it needs tuned gains
//! and leaves a residual of the size of the integration error.
//!
//! **Initial states.** [`ConstrainedRhs::consistent_initial_state`]
//! projects `init` the same way with a damped Newton iteration, and reports
//! what it changed; a velocity projection is the state just after an
//! impulsive constraint force, which is what a physicist expects.

use crate::derive::{ConstraintKind, System};
use crate::jit::{self, JitError, Kernel, KernelSpec};
use crate::numeric::ode::{self, Method, Monitor, OdeSystem, Options, RhsError, SetupError, Trajectory};
use crate::numeric::saddle::{SaddleError, SaddleSolver};
use crate::symbolic::{ExprId, SymbolId};

use super::compiled::CompiledSystem;
use super::coupled::CoupledFailure;
use super::run::{Simulation, energy_stats};

/// Gauss–Newton iterations of the projection after a step.
const DRIFT_ITERATIONS: usize = 6;
/// Damped Newton iterations of the initial projection.
const INITIAL_ITERATIONS: usize = 60;
/// A constraint holds when its residual, as a distance |g|/|∂g/∂q|, is
/// below this times max(1, |q|∞) (positions) or max(1, |q'|∞) (velocities).
const RELATIVE_TOLERANCE: f64 = 1e-13;

/// The native kernels of a system's constraints, over the same `vars = [t,
/// q, q']` and parameter buffer as [`CompiledSystem`]'s kernels.
#[derive(Clone, Debug)]
pub struct CompiledConstraints {
    /// The multipliers' names, one per constraint.
    pub names: Vec<String>,
    /// The kind of each constraint.
    pub kinds: Vec<ConstraintKind>,
    /// G (m×n, row-major) followed by γ (m).
    pub rows: Kernel,
    /// g_k(q, t) of the holonomic constraints, in order.
    pub positions: Kernel,
    /// The velocity form of every constraint (ġ_k or c_k), zero on every allowed motion.
    pub velocities: Kernel,
    /// Which constraints are holonomic (indices into `names`).
    pub holonomic: Vec<usize>,
}

impl CompiledConstraints {
    /// Compiles the constraint kernels of a system, or `None` when it has no constraints.
    pub fn compile(system: &System) -> Result<Option<CompiledConstraints>, JitError> {
        if system.constraints.is_empty() {
            return Ok(None);
        }
        let model = &system.model;
        let mut vars: Vec<SymbolId> = vec![model.time];
        vars.extend(model.coords.iter().map(|c| c.q));
        vars.extend(model.coords.iter().map(|c| c.velocity));
        let params: Vec<SymbolId> = model.params.iter().map(|p| p.symbol).collect();
        let mut arena = system.model.arena.scratch();
        let mut rows: Vec<ExprId> = Vec::new();
        for r in &system.constraints {
            rows.extend(r.row.iter().map(|&g| arena.simplify(g)));
        }
        rows.extend(system.constraints.iter().map(|r| r.gamma));
        let holonomic: Vec<usize> = (0..system.constraints.len())
            .filter(|&k| system.constraints[k].kind == ConstraintKind::Holonomic)
            .collect();
        let positions: Vec<ExprId> = holonomic.iter().map(|&k| system.constraints[k].function).collect();
        let velocities: Vec<ExprId> = system.constraints.iter().map(|r| r.velocity_form).collect();
        let specs = [
            KernelSpec { name: "constraint_rows", vars: &vars, params: &params, outputs: &rows },
            KernelSpec { name: "constraint_positions", vars: &vars, params: &params, outputs: &positions },
            KernelSpec { name: "constraint_velocities", vars: &vars, params: &params, outputs: &velocities },
        ];
        let compiled = jit::compile(&arena, &specs)?;
        Ok(Some(CompiledConstraints {
            names: system.constraints.iter().map(|r| r.name.clone()).collect(),
            kinds: system.constraints.iter().map(|r| r.kind).collect(),
            rows: compiled.kernel(0).clone(),
            positions: compiled.kernel(1).clone(),
            velocities: compiled.kernel(2).clone(),
            holonomic,
        }))
    }

    /// The number of constraints (and multipliers).
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// True when there are no constraints (never, for a compiled set).
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }
}

/// Why a state cannot be put on the constraint manifold.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProjectionError {
    /// The rows are dependent at the state (a constraint's gradient vanishes
    /// there, or two constraints restrict the same direction).
    #[error("the constraint `{name}` is singular at this state: its row depends on the others (or vanishes)")]
    Singular {
        /// The index of the dependent constraint.
        constraint: usize,
        /// Its multiplier's name.
        name: String,
    },
    /// Newton's method found no nearby state that satisfies the constraints.
    #[error("no state near the initial one satisfies the constraint `{name}` (residual {residual:e})")]
    Unsatisfiable {
        /// The index of the constraint with the largest residual.
        constraint: usize,
        /// Its multiplier's name.
        name: String,
        /// Its residual |g| when the iteration stopped.
        residual: f64,
    },
}

impl ProjectionError {
    /// The index of the constraint the error is about.
    pub fn constraint(&self) -> usize {
        match self {
            ProjectionError::Singular { constraint, .. } | ProjectionError::Unsatisfiable { constraint, .. } => {
                *constraint
            }
        }
    }
}

/// A consistent initial state and what changed to get it.
#[derive(Clone, Debug, PartialEq)]
pub struct InitialProjection {
    /// The state (q, q') on the constraint manifold.
    pub state: Vec<f64>,
    /// `(state index, old value, new value)` of every component that moved.
    pub changes: Vec<(usize, f64, f64)>,
}

/// The multipliers along a trajectory, and how well the constraints held.
#[derive(Clone, Debug, PartialEq)]
pub struct MultiplierTrack {
    /// The multipliers' names.
    pub names: Vec<String>,
    /// λ at each sample: row `i` (length `names.len()`) for sample `i`.
    pub values: Vec<f64>,
    /// max |g_k| over samples and holonomic constraints (in the constraint's own units).
    pub max_position_residual: f64,
    /// max |ġ_k| or |c_k| over samples and constraints.
    pub max_velocity_residual: f64,
}

impl MultiplierTrack {
    /// λ of sample `i`.
    pub fn at(&self, i: usize) -> &[f64] {
        let m = self.names.len();
        &self.values[i * m..(i + 1) * m]
    }
}

/// y = (q, q') → y' = (q', q'') for a constrained system, solving the
/// saddle-point system into buffers allocated once; also the projection
/// onto the constraint manifold.
pub struct ConstrainedRhs<'a> {
    system: &'a CompiledSystem,
    constraints: &'a CompiledConstraints,
    vars: Vec<f64>,
    /// M then F, as the fused dynamics kernel writes them.
    terms: Vec<f64>,
    /// G then γ, as the rows kernel writes them.
    rows: Vec<f64>,
    /// The holonomic rows of G.
    holonomic_rows: Vec<f64>,
    positions: Vec<f64>,
    velocities: Vec<f64>,
    delta: Vec<f64>,
    lambda: Vec<f64>,
    trial: Vec<f64>,
    solver: SaddleSolver,
    /// The buffers of the coupled solve, when forces use multipliers.
    coupled: Option<CoupledBuffers>,
}

/// Work space of the coupled solve (see [`super::coupled`]).
struct CoupledBuffers {
    /// `[t, q, q', λ]` for the dynamics kernel.
    vars: Vec<f64>,
    force_jacobian: Vec<f64>,
    column: Vec<f64>,
    scratch_acc: Vec<f64>,
    scratch_lambda: Vec<f64>,
    zeros: Vec<f64>,
    /// The names of the coupled multipliers.
    names: Vec<String>,
}

impl<'a> ConstrainedRhs<'a> {
    /// The right-hand side of a system with constraints (`None` without).
    pub fn new(system: &'a CompiledSystem) -> Option<ConstrainedRhs<'a>> {
        let constraints = system.constraints.as_ref()?;
        let (n, m, mh) = (system.n, constraints.len(), constraints.holonomic.len());
        Some(ConstrainedRhs {
            system,
            constraints,
            vars: vec![0.0; 1 + 2 * n],
            terms: vec![0.0; n * n + n],
            rows: vec![0.0; m * n + m],
            holonomic_rows: vec![0.0; mh * n],
            positions: vec![0.0; mh],
            velocities: vec![0.0; m],
            delta: vec![0.0; n],
            lambda: vec![0.0; m],
            trial: vec![0.0; 2 * n],
            solver: SaddleSolver::new(n, m),
            coupled: system.coupling.as_ref().map(|coupling| CoupledBuffers {
                vars: vec![0.0; 1 + 2 * n + m],
                force_jacobian: vec![0.0; n * coupling.multipliers.len()],
                column: vec![0.0; n],
                scratch_acc: vec![0.0; n],
                scratch_lambda: vec![0.0; m],
                zeros: vec![0.0; m],
                names: coupling.multipliers.iter().map(|&k| constraints.names[k].clone()).collect(),
            }),
        })
    }

    /// M and F at the loaded `vars` into `terms`, from the fused dynamics
    /// kernel; returns n², where F starts.
    ///
    /// With forces that use multipliers, F is the one at λ = 0 (M never
    /// depends on λ).
    fn load_dynamics(&mut self) -> usize {
        match self.coupled.as_mut() {
            None => self.system.dynamics.call(&self.vars, &self.system.params, &mut self.terms),
            Some(coupled) => {
                let state = self.vars.len();
                coupled.vars[..state].copy_from_slice(&self.vars);
                coupled.vars[state..].fill(0.0);
                self.system.dynamics.call(&coupled.vars, &self.system.params, &mut self.terms);
            }
        }
        self.system.n * self.system.n
    }

    /// q'' and λ at (t, q, q'), written into `acc` (n) and `lambda` (m).
    ///
    /// When forces use multipliers, λ is the one fixed point of the coupled
    /// system ([`super::coupled`]); none or several fail with
    /// [`RhsError::undetermined`].
    pub fn solve(&mut self, t: f64, y: &[f64], acc: &mut [f64], lambda: &mut [f64]) -> Result<(), RhsError> {
        if self.coupled.is_some() {
            return self.solve_coupled(t, y, acc, lambda);
        }
        let (n, m) = (self.system.n, self.constraints.len());
        self.load(t, y);
        let params = &self.system.params;
        let nn = self.load_dynamics();
        self.constraints.rows.call(&self.vars, params, &mut self.rows);
        let (g, gamma) = self.rows.split_at(m * n);
        self.solver.solve(&self.terms[..nn], g, &self.terms[nn..], gamma, acc, lambda).map_err(|e| self.rhs_error(e, y))
    }

    /// [`ConstrainedRhs::solve`] for forces that use multipliers.
    fn solve_coupled(&mut self, t: f64, y: &[f64], acc: &mut [f64], lambda: &mut [f64]) -> Result<(), RhsError> {
        let (Some(coupled), Some(coupling)) = (self.coupled.as_mut(), self.system.coupling.as_ref()) else {
            return Err(RhsError::new("the coupled constraint forces have no work space (a bug in mech)"));
        };
        self.vars[0] = t;
        self.vars[1..].copy_from_slice(y);
        coupled.vars[0] = t;
        coupled.vars[1..1 + y.len()].copy_from_slice(y);
        self.constraints.rows.call(&self.vars, &self.system.params, &mut self.rows);
        let mut map = super::coupled::MultiplierMap {
            dynamics: &self.system.dynamics,
            coupling,
            params: &self.system.params,
            vars: &mut coupled.vars,
            terms: &mut self.terms,
            rows: &self.rows,
            force_jacobian: &mut coupled.force_jacobian,
            column: &mut coupled.column,
            acc,
            scratch_acc: &mut coupled.scratch_acc,
            scratch_lambda: &mut coupled.scratch_lambda,
            zeros: &coupled.zeros,
            solver: &mut self.solver,
            n: self.system.n,
        };
        match map.solve(lambda) {
            Ok(()) => Ok(()),
            Err(CoupledFailure::Saddle(e)) => Err(self.rhs_error(e, y)),
            Err(CoupledFailure::Undetermined { solutions }) => {
                let names = self.coupled.as_ref().map_or(&[][..], |c| &c.names[..]);
                Err(super::coupled::undetermined_error(names, t, y, solutions))
            }
            Err(CoupledFailure::TooMany) => Err(RhsError::new(format!(
                "forces use {} constraint forces; at most {} can be solved for together",
                coupling.multipliers.len(),
                crate::numeric::piecewise::MAX_COUPLED
            ))),
        }
    }

    /// The constraint functions at (t, y): g_k of the holonomic constraints,
    /// then the velocity form of every constraint (all zero on the
    /// constraint manifold in state space).
    pub fn constraint_values(&mut self, t: f64, y: &[f64]) -> Vec<f64> {
        self.load(t, y);
        let params = &self.system.params;
        self.constraints.positions.call(&self.vars, params, &mut self.positions);
        self.constraints.velocities.call(&self.vars, params, &mut self.velocities);
        self.positions.iter().chain(&self.velocities).copied().collect()
    }

    /// max |g_k| over the holonomic constraints and max |velocity form| over
    /// all constraints, at (t, y).
    pub fn residuals(&mut self, t: f64, y: &[f64]) -> (f64, f64) {
        self.load(t, y);
        let params = &self.system.params;
        self.constraints.positions.call(&self.vars, params, &mut self.positions);
        self.constraints.velocities.call(&self.vars, params, &mut self.velocities);
        let max = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        (max(&self.positions), max(&self.velocities))
    }

    /// Projects `init` (y = (q, q')) onto the constraints: q by damped
    /// Newton steps of least kinetic norm, then q' onto the tangent space;
    /// checks that the multipliers are determined there.
    pub fn consistent_initial_state(&mut self, t: f64, y: &[f64]) -> Result<InitialProjection, ProjectionError> {
        let mut state = y.to_vec();
        self.project_positions(t, &mut state, INITIAL_ITERATIONS, true)?;
        self.project_velocities(t, &mut state)?;
        let (n, m) = (self.system.n, self.constraints.len());
        let mut acc = vec![0.0; n];
        let mut lambda = vec![0.0; m];
        self.load(t, &state);
        let params = &self.system.params;
        let nn = self.load_dynamics();
        self.constraints.rows.call(&self.vars, params, &mut self.rows);
        let (g, gamma) = self.rows.split_at(m * n);
        if let Err(e) = self.solver.solve(&self.terms[..nn], g, &self.terms[nn..], gamma, &mut acc, &mut lambda) {
            return Err(self.singular(e));
        }
        let changes = y
            .iter()
            .zip(&state)
            .enumerate()
            .filter(|(_, (old, new))| (*old - *new).abs() > 1e-12 * old.abs().max(1.0))
            .map(|(i, (&old, &new))| (i, old, new))
            .collect();
        Ok(InitialProjection { state, changes })
    }

    /// λ at every sample of a trajectory, with the largest residuals seen.
    pub fn multipliers_along(&mut self, trajectory: &Trajectory) -> Result<MultiplierTrack, RhsError> {
        let (n, m) = (self.system.n, self.constraints.len());
        let mut values = Vec::with_capacity(trajectory.len() * m);
        let mut acc = vec![0.0; n];
        let mut lambda = vec![0.0; m];
        let (mut max_position_residual, mut max_velocity_residual) = (0.0f64, 0.0f64);
        for (t, y) in trajectory.iter() {
            self.solve(t, y, &mut acc, &mut lambda)?;
            values.extend_from_slice(&lambda);
            let (p, v) = self.residuals(t, y);
            max_position_residual = max_position_residual.max(p);
            max_velocity_residual = max_velocity_residual.max(v);
        }
        Ok(MultiplierTrack {
            names: self.constraints.names.clone(),
            values,
            max_position_residual,
            max_velocity_residual,
        })
    }

    fn load(&mut self, t: f64, y: &[f64]) {
        self.vars[0] = t;
        self.vars[1..].copy_from_slice(y);
    }

    /// Evaluates M (into `terms`), the holonomic rows and g at (t, y); returns the largest
    /// residual as a distance |g_k| / |∂g_k/∂q| and the index of its constraint.
    fn position_residual(&mut self, t: f64, y: &[f64]) -> (f64, usize) {
        let (n, m) = (self.system.n, self.constraints.len());
        self.load(t, y);
        let params = &self.system.params;
        self.load_dynamics();
        self.constraints.rows.call(&self.vars, params, &mut self.rows);
        self.constraints.positions.call(&self.vars, params, &mut self.positions);
        let mut worst = (0.0, 0);
        for (j, &k) in self.constraints.holonomic.iter().enumerate() {
            let row = &self.rows[k * n..(k + 1) * n];
            self.holonomic_rows[j * n..(j + 1) * n].copy_from_slice(row);
            let norm = row.iter().map(|x| x * x).sum::<f64>();
            #[allow(clippy::disallowed_methods)]
            let norm = norm.sqrt();
            let distance = if norm > 0.0 { self.positions[j].abs() / norm } else { self.positions[j].abs() };
            let distance = if distance.is_nan() { f64::INFINITY } else { distance };
            if distance > worst.0 || j == 0 {
                worst = (distance, j);
            }
        }
        debug_assert!(m >= self.constraints.holonomic.len());
        worst
    }

    /// Newton's method on g(q, t) = 0 with corrections of least kinetic
    /// norm; `damped` halves a step that does not reduce the residual.
    /// Returns whether q changed.
    fn project_positions(
        &mut self,
        t: f64,
        y: &mut [f64],
        iterations: usize,
        damped: bool,
    ) -> Result<bool, ProjectionError> {
        let n = self.system.n;
        if self.constraints.holonomic.is_empty() {
            return Ok(false);
        }
        let scale = |y: &[f64]| RELATIVE_TOLERANCE * y[..n].iter().fold(1.0f64, |a, x| a.max(x.abs()));
        let mut changed = false;
        let (mut residual, mut worst) = self.position_residual(t, y);
        for _ in 0..iterations {
            if residual <= scale(y) {
                return Ok(changed);
            }
            let mh = self.constraints.holonomic.len();
            if let Err(e) = self.solver.min_norm_correction(
                &self.terms[..n * n],
                &self.holonomic_rows[..mh * n],
                &self.positions,
                &mut self.delta,
            ) {
                let e = match e {
                    SaddleError::DependentRow { row } => {
                        SaddleError::DependentRow { row: self.constraints.holonomic[row] }
                    }
                    other => other,
                };
                return Err(self.singular(e));
            }
            let mut step = 1.0;
            loop {
                self.trial.copy_from_slice(y);
                for (q, d) in self.trial[..n].iter_mut().zip(&self.delta) {
                    *q -= step * d;
                }
                let trial = std::mem::take(&mut self.trial);
                let (r, w) = self.position_residual(t, &trial);
                self.trial = trial;
                if !damped || r < residual || step < 1e-3 {
                    y.copy_from_slice(&self.trial);
                    changed = true;
                    (residual, worst) = (r, w);
                    break;
                }
                step *= 0.5;
            }
        }
        // After a step only rounding is left to remove: accept a floor a little above the target.
        let floor = if damped { 1.0 } else { 1e4 };
        if residual <= floor * scale(y) {
            return Ok(changed);
        }
        let k = self.constraints.holonomic[worst];
        Err(ProjectionError::Unsatisfiable {
            constraint: k,
            name: self.constraints.names[k].clone(),
            residual: self.positions[worst].abs(),
        })
    }

    /// Moves q' onto G q' + b = 0 (all constraints) with the correction of
    /// least kinetic norm; exact in one step. Returns whether q' changed.
    fn project_velocities(&mut self, t: f64, y: &mut [f64]) -> Result<bool, ProjectionError> {
        let (n, m) = (self.system.n, self.constraints.len());
        self.load(t, y);
        let params = &self.system.params;
        let nn = self.load_dynamics();
        self.constraints.rows.call(&self.vars, params, &mut self.rows);
        self.constraints.velocities.call(&self.vars, params, &mut self.velocities);
        let tolerance = RELATIVE_TOLERANCE * y[n..].iter().fold(1.0f64, |a, x| a.max(x.abs()));
        let g = &self.rows[..m * n];
        let needed = (0..m).any(|k| {
            let norm = g[k * n..(k + 1) * n].iter().map(|x| x * x).sum::<f64>();
            #[allow(clippy::disallowed_methods)]
            let norm = norm.sqrt();
            let residual = self.velocities[k].abs();
            residual.is_nan() || residual > tolerance * norm.max(f64::MIN_POSITIVE)
        });
        if !needed {
            return Ok(false);
        }
        if let Err(e) = self.solver.min_norm_correction(&self.terms[..nn], g, &self.velocities, &mut self.delta) {
            return Err(self.singular(e));
        }
        for (v, d) in y[n..].iter_mut().zip(&self.delta) {
            *v -= d;
        }
        Ok(true)
    }

    fn singular(&self, e: SaddleError) -> ProjectionError {
        let constraint = match e {
            SaddleError::DependentRow { row } => row,
            SaddleError::Singular => 0,
        };
        ProjectionError::Singular { constraint, name: self.constraints.names[constraint].clone() }
    }

    fn rhs_error(&self, e: SaddleError, y: &[f64]) -> RhsError {
        let at = self.system.configuration(y);
        match e {
            SaddleError::DependentRow { row } => RhsError::new(format!(
                "the constraint `{}` is singular at {} (its row depends on the other constraints there, \
                 so the constraint forces are not determined)",
                self.constraints.names[row], at
            )),
            SaddleError::Singular => RhsError::new(CompiledSystem::singular_message("the constrained system", &at)),
        }
    }
}

impl OdeSystem for ConstrainedRhs<'_> {
    fn dim(&self) -> usize {
        2 * self.system.n
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let n = self.system.n;
        let (dq, dv) = dy.split_at_mut(n);
        dq.copy_from_slice(&y[n..]);
        let mut lambda = std::mem::take(&mut self.lambda);
        let result = self.solve(t, y, dv, &mut lambda);
        self.lambda = lambda;
        result
    }

    fn project(&mut self, t: f64, y: &mut [f64]) -> Result<bool, RhsError> {
        let positions = self.project_positions(t, y, DRIFT_ITERATIONS, false);
        let velocities = positions.and_then(|p| self.project_velocities(t, y).map(|v| p || v));
        velocities.map_err(|e| RhsError::new(format!("cannot keep the motion on the constraints: {e}")))
    }
}

/// Integrates a constrained system from a consistent `y0` (see
/// [`ConstrainedRhs::consistent_initial_state`]; an inconsistent one is
/// pulled onto the constraints only by the projection after the first
/// step) and records the multipliers at every sample.
pub fn simulate(
    mut rhs: ConstrainedRhs<'_>,
    y0: &[f64],
    method: Method,
    options: &Options,
    monitor: &mut dyn Monitor,
    events: &mut dyn ode::EventFunctions,
) -> Result<Simulation, SetupError> {
    let system = rhs.system;
    let mut outcome = super::run::integrate(system, &mut rhs, method, y0, options, monitor, events)?;
    let multipliers = match rhs.multipliers_along(&outcome.trajectory) {
        Ok(track) => Some(track),
        Err(e) => {
            if outcome.stop.is_reached() {
                let t = outcome.trajectory.last().map_or(options.t0, |(t, _)| t);
                outcome.stop = ode::StopReason::RhsFailed { t, message: e.message };
            }
            None
        }
    };
    let energy = system.energy_conserved.then(|| energy_stats(system, &outcome)).flatten();
    Ok(Simulation { outcome, energy, method, variables: super::run::StateVariables::Velocities, multipliers })
}
