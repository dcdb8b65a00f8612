//! Hamilton's equations compiled to native kernels and integrated in
//! phase space (q, p).
//!
//! [`CompiledHamiltonian`] holds the canonical kernels of a
//! [`Hamiltonian`]; [`CanonicalRhs`] is y = (q, p) → y' = (∂H/∂p, −∂H/∂q +
//! Q − ∂R/∂q'), and [`simulate_canonical`] runs a whole integration.
//!
//! - Exact form: one kernel computes (q', p') from (t, q, p) directly.
//! - Structured form: a kernel gives M(q, t) and b(q, t), q' is found by
//!   solving M q' = p − b (Cholesky, then LU) at every call, and a second
//!   kernel gives p' = ∂L/∂q + Q − ∂R/∂q' at (q, q', t).
//!
//! Störmer–Verlet ([`Method::Verlet`]) integrates y = (q, v) with q' = v;
//! for a separable H (M and b constant) it is run on v = M⁻¹(p − b), an
//! affine change of variables under which the kick–drift–kick steps in
//! (q, v) are exactly the Störmer–Verlet steps in (q, p), and the
//! trajectory is mapped back to (q, p).

use crate::derive::hamiltonian::HamiltonianForm;
use crate::derive::{Hamiltonian, System};
use crate::jit::{self, JitError, Kernel, KernelSpec};
use crate::numeric::linalg::solve_in_place;
use crate::numeric::ode::{self, Method, Monitor, OdeSystem, Options, Outcome, RhsError, SetupError};
use crate::symbolic::{ExprId, SymbolId};

use super::compiled::CompiledSystem;
use super::run::{EnergyStats, Simulation, StateVariables};

/// The canonical kernels of one Hamiltonian, with the parameter buffer.
#[derive(Clone, Debug)]
pub struct CompiledHamiltonian {
    /// Number of coordinates.
    pub n: usize,
    /// Coordinate names (for messages and state names).
    pub coord_names: Vec<String>,
    /// Momentum names `p_<coord>`.
    pub momentum_names: Vec<String>,
    /// The form-specific kernels.
    pub form: CompiledForm,
    /// [t, q, q'] → p = ∂L/∂q' (the momenta of a Lagrangian state).
    pub momenta: Kernel,
    /// [t, q] → [M (n×n, row-major), b (n)].
    pub velocity_map: Kernel,
    /// Current parameter values.
    pub params: Vec<f64>,
    /// H is conserved.
    pub energy_conserved: bool,
    /// Störmer–Verlet applies (separable H, velocity-free forces).
    pub verlet_applies: bool,
}

/// The kernels that differ between the exact and the structured form.
#[derive(Clone, Debug)]
pub enum CompiledForm {
    /// Explicit H.
    Exact {
        /// [t, q, p] → [q' = ∂H/∂p (n), p' (n)].
        rates: Kernel,
        /// [t, q, p] → H.
        hamiltonian: Kernel,
    },
    /// q' from a numerical solve of M q' = p − b.
    Structured {
        /// [t, q, q'] → p' = ∂L/∂q + Q − ∂R/∂q'.
        momentum_rates: Kernel,
        /// [t, q, q'] → h, which equals H at q' = M⁻¹(p − b).
        energy: Kernel,
    },
}

impl CompiledHamiltonian {
    /// Compiles the canonical kernels of `hamiltonian` (derived from
    /// `system`), with the given parameter values.
    pub fn compile(system: &System, hamiltonian: &Hamiltonian, params: Vec<f64>) -> Result<Self, JitError> {
        let model = &system.model;
        let n = model.coords.len();
        let qs: Vec<SymbolId> = model.coords.iter().map(|c| c.q).collect();
        let mut tq = vec![model.time];
        tq.extend(&qs);
        let mut tqv = tq.clone();
        tqv.extend(model.coords.iter().map(|c| c.velocity));
        let mut tqp = tq.clone();
        tqp.extend(&hamiltonian.momenta);
        let params_syms: Vec<SymbolId> = model.params.iter().map(|p| p.symbol).collect();
        let mut map_outputs: Vec<ExprId> = hamiltonian.mass_matrix.clone();
        map_outputs.extend(&hamiltonian.offset);
        let spec = |name, vars, outputs| KernelSpec { name, vars, params: &params_syms, outputs };
        let mut specs =
            vec![spec("momenta", &tqv[..], &system.momenta[..]), spec("velocity_map", &tq[..], &map_outputs[..])];
        let exact_rates: Vec<ExprId>;
        let h: [ExprId; 1];
        let energy = [system.energy];
        match &hamiltonian.form {
            HamiltonianForm::Exact(e) => {
                exact_rates = e.coordinate_rates.iter().chain(&e.momentum_rates).copied().collect();
                h = [e.h];
                specs.push(spec("hamilton", &tqp[..], &exact_rates[..]));
                specs.push(spec("hamiltonian", &tqp[..], &h[..]));
            }
            HamiltonianForm::Structured { .. } => {
                specs.push(spec("momentum_rates", &tqv[..], &hamiltonian.momentum_rates_at_velocities[..]));
                specs.push(spec("energy", &tqv[..], &energy[..]));
            }
        }
        let compiled = jit::compile(&hamiltonian.arena, &specs)?;
        let kernel = |i: usize| compiled.kernel(i).clone();
        let form = match &hamiltonian.form {
            HamiltonianForm::Exact(_) => CompiledForm::Exact { rates: kernel(2), hamiltonian: kernel(3) },
            HamiltonianForm::Structured { .. } => {
                CompiledForm::Structured { momentum_rates: kernel(2), energy: kernel(3) }
            }
        };
        Ok(CompiledHamiltonian {
            n,
            coord_names: model.coords.iter().map(|c| c.name.clone()).collect(),
            momentum_names: hamiltonian.momenta.iter().map(|&p| hamiltonian.arena.symbol_name(p).to_string()).collect(),
            form,
            momenta: kernel(0),
            velocity_map: kernel(1),
            params,
            energy_conserved: hamiltonian.energy_conserved,
            verlet_applies: hamiltonian.verlet_applies(),
        })
    }

    /// The name of phase-space component `i` (`q` or `p_q`).
    pub fn state_name(&self, i: usize) -> String {
        if i < self.n { self.coord_names[i].clone() } else { self.momentum_names[i - self.n].clone() }
    }

    /// The phase-space point (q, p) of a Lagrangian state (q, q') at `t`.
    pub fn phase_point(&self, t: f64, q: &[f64], v: &[f64]) -> Vec<f64> {
        let mut vars = vec![t];
        vars.extend_from_slice(q);
        vars.extend_from_slice(v);
        let mut p = vec![0.0; self.n];
        self.momenta.call(&vars, &self.params, &mut p);
        let mut y = q.to_vec();
        y.extend(p);
        y
    }
}

/// y = (q, p) → y' = (q', p'), with work buffers allocated once.
pub struct CanonicalRhs<'a> {
    system: &'a CompiledHamiltonian,
    vars: Vec<f64>,
    map: Vec<f64>,
    backup: Vec<f64>,
    pivots: Vec<usize>,
    rates: Vec<f64>,
    one: [f64; 1],
}

impl<'a> CanonicalRhs<'a> {
    /// A right-hand side over compiled kernels.
    pub fn new(system: &'a CompiledHamiltonian) -> Self {
        let n = system.n;
        CanonicalRhs {
            system,
            vars: vec![0.0; 1 + 2 * n],
            map: vec![0.0; n * n + n],
            backup: vec![0.0; n * n],
            pivots: vec![0; n],
            rates: vec![0.0; 2 * n],
            one: [0.0],
        }
    }

    /// q' at (t, q, p), written into `v`.
    pub fn velocities(&mut self, t: f64, y: &[f64], v: &mut [f64]) -> Result<(), RhsError> {
        let n = self.system.n;
        match &self.system.form {
            CompiledForm::Exact { rates, .. } => {
                self.vars[0] = t;
                self.vars[1..].copy_from_slice(y);
                rates.call(&self.vars, &self.system.params, &mut self.rates);
                v.copy_from_slice(&self.rates[..n]);
                Ok(())
            }
            CompiledForm::Structured { .. } => self.solve_velocities(t, y, v),
        }
    }

    /// Solves M q' = p − b at (t, q).
    fn solve_velocities(&mut self, t: f64, y: &[f64], v: &mut [f64]) -> Result<(), RhsError> {
        let n = self.system.n;
        self.vars[0] = t;
        self.vars[1..=n].copy_from_slice(&y[..n]);
        self.system.velocity_map.call(&self.vars[..=n], &self.system.params, &mut self.map);
        for a in 0..n {
            v[a] = y[n + a] - self.map[n * n + a];
        }
        solve_in_place(&mut self.map[..n * n], v, n, &mut self.backup, &mut self.pivots)
            .map_err(|_| singular(self.system, y))
    }

    /// H at (t, q, p).
    pub fn hamiltonian(&mut self, t: f64, y: &[f64]) -> Result<f64, RhsError> {
        let n = self.system.n;
        match &self.system.form {
            CompiledForm::Exact { hamiltonian, .. } => {
                self.vars[0] = t;
                self.vars[1..].copy_from_slice(y);
                hamiltonian.call(&self.vars, &self.system.params, &mut self.one);
            }
            CompiledForm::Structured { energy, .. } => {
                let mut v = vec![0.0; n];
                self.solve_velocities(t, y, &mut v)?;
                self.vars[0] = t;
                self.vars[1..=n].copy_from_slice(&y[..n]);
                self.vars[n + 1..].copy_from_slice(&v);
                energy.call(&self.vars, &self.system.params, &mut self.one);
            }
        }
        Ok(self.one[0])
    }
}

fn singular(system: &CompiledHamiltonian, y: &[f64]) -> RhsError {
    let at: Vec<String> = (0..system.n).map(|i| format!("{} = {:.6}", system.coord_names[i], y[i])).collect();
    RhsError::new(CompiledSystem::singular_message("the mass matrix", &at.join(", ")))
}

impl OdeSystem for CanonicalRhs<'_> {
    fn dim(&self) -> usize {
        2 * self.system.n
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let n = self.system.n;
        match &self.system.form {
            CompiledForm::Exact { rates, .. } => {
                self.vars[0] = t;
                self.vars[1..].copy_from_slice(y);
                rates.call(&self.vars, &self.system.params, dy);
            }
            CompiledForm::Structured { momentum_rates, .. } => {
                let (dq, dp) = dy.split_at_mut(n);
                self.solve_velocities(t, y, dq)?;
                self.vars[0] = t;
                self.vars[1..=n].copy_from_slice(&y[..n]);
                self.vars[n + 1..].copy_from_slice(dq);
                momentum_rates.call(&self.vars, &self.system.params, dp);
            }
        }
        Ok(())
    }
}

/// Hamilton's equations in y = (q, v), v = M⁻¹(p − b), for a separable H
/// (M and b constant), so that Störmer–Verlet's `q' = v` holds.
struct VerletRhs<'a> {
    canonical: CanonicalRhs<'a>,
    /// M, row-major.
    mass: Vec<f64>,
    /// b.
    offset: Vec<f64>,
    phase: Vec<f64>,
    rates: Vec<f64>,
    factors: Vec<f64>,
    backup: Vec<f64>,
    pivots: Vec<usize>,
}

impl VerletRhs<'_> {
    /// (q, p) from (q, v).
    fn to_phase(&self, y: &[f64], out: &mut [f64]) {
        let n = self.offset.len();
        out[..n].copy_from_slice(&y[..n]);
        for a in 0..n {
            out[n + a] = self.offset[a] + (0..n).map(|b| self.mass[a * n + b] * y[n + b]).sum::<f64>();
        }
    }
}

impl OdeSystem for VerletRhs<'_> {
    fn dim(&self) -> usize {
        2 * self.offset.len()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let n = self.offset.len();
        let mut phase = std::mem::take(&mut self.phase);
        self.to_phase(y, &mut phase);
        let result = self.canonical.rhs(t, &phase, &mut self.rates);
        self.phase = phase;
        result?;
        dy[..n].copy_from_slice(&y[n..]);
        dy[n..].copy_from_slice(&self.rates[n..]);
        self.factors.copy_from_slice(&self.mass);
        solve_in_place(&mut self.factors, &mut dy[n..], n, &mut self.backup, &mut self.pivots)
            .map_err(|_| singular(self.canonical.system, y))
    }
}

/// Why a canonical run cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CanonicalError {
    /// The integrator refused the run.
    #[error(transparent)]
    Setup(#[from] SetupError),
    /// Störmer–Verlet was asked for a Hamiltonian it does not apply to.
    #[error("Störmer–Verlet needs a separable Hamiltonian H = T(p) + V(q) and forces free of velocities")]
    NotSeparable,
    /// M is singular (or undefined) at the initial state.
    #[error("{0}")]
    Singular(RhsError),
}

/// Integrates Hamilton's equations from `y0 = (q, p)`; the trajectory holds
/// (q, p) samples.
pub fn simulate_canonical(
    system: &CompiledHamiltonian,
    y0: &[f64],
    method: Method,
    options: &Options,
    monitor: &mut dyn Monitor,
) -> Result<Simulation, CanonicalError> {
    simulate_canonical_with_events(system, y0, method, options, monitor, &mut ode::NoEvents)
}

/// [`simulate_canonical`], watching `events`, functions of (t, q, q') (the
/// velocities are solved for at each phase-space state they are asked at);
/// the crossings' states are (q, p) like the trajectory's.
pub fn simulate_canonical_with_events(
    system: &CompiledHamiltonian,
    y0: &[f64],
    method: Method,
    options: &Options,
    monitor: &mut dyn Monitor,
    events: &mut dyn ode::EventFunctions,
) -> Result<Simulation, CanonicalError> {
    let n = system.n;
    if y0.len() != 2 * n {
        return Err(SetupError::DimensionMismatch { expected: 2 * n, found: y0.len() }.into());
    }
    if method == Method::Verlet && !system.verlet_applies {
        return Err(CanonicalError::NotSeparable);
    }
    // Where M is singular the velocities, and Hamilton's equations, are undefined.
    let mut vars = vec![options.t0];
    vars.extend_from_slice(&y0[..n]);
    let mut map = vec![0.0; n * n + n];
    system.velocity_map.call(&vars, &system.params, &mut map);
    let mut v0 = map[n * n..].iter().zip(&y0[n..]).map(|(b, p)| p - b).collect::<Vec<f64>>();
    let mut factors = map[..n * n].to_vec();
    let regular = map.iter().all(|x| x.is_finite())
        && solve_in_place(&mut factors, &mut v0, n, &mut vec![0.0; n * n], &mut vec![0; n]).is_ok();
    if !regular {
        return Err(CanonicalError::Singular(singular(system, y0)));
    }
    let outcome = if method == Method::Verlet {
        let canonical = CanonicalRhs::new(system);
        let mut rhs = VerletRhs {
            canonical,
            mass: map[..n * n].to_vec(),
            offset: map[n * n..].to_vec(),
            phase: vec![0.0; 2 * n],
            rates: vec![0.0; 2 * n],
            factors: vec![0.0; n * n],
            backup: vec![0.0; n * n],
            pivots: vec![0; n],
        };
        let mut start = y0[..n].to_vec();
        start.extend(v0);
        let mut outcome = ode::integrate_with_events(&mut rhs, method, &start, options, monitor, events)?;
        let mut phase = vec![0.0; 2 * n];
        for i in 0..outcome.trajectory.len() {
            rhs.to_phase(outcome.trajectory.state(i), &mut phase);
            outcome.trajectory.y[i * 2 * n..(i + 1) * 2 * n].copy_from_slice(&phase);
        }
        for crossing in &mut outcome.crossings {
            rhs.to_phase(&crossing.y, &mut phase);
            crossing.y.copy_from_slice(&phase);
        }
        outcome
    } else {
        let mut rhs = CanonicalRhs::new(system);
        let mut events =
            super::events::InPhaseSpace { events, canonical: CanonicalRhs::new(system), state: vec![0.0; 2 * n] };
        ode::integrate_with_events(&mut rhs, method, y0, options, monitor, &mut events)?
    };
    let energy = system.energy_conserved.then(|| energy_stats(system, &outcome)).flatten();
    Ok(Simulation { outcome, energy, method, variables: StateVariables::Momenta, multipliers: None })
}

fn energy_stats(system: &CompiledHamiltonian, outcome: &Outcome) -> Option<EnergyStats> {
    let mut rhs = CanonicalRhs::new(system);
    let traj = &outcome.trajectory;
    let initial = rhs.hamiltonian(traj.t[0], traj.state(0)).ok()?;
    let scale = if initial != 0.0 { initial.abs() } else { 1.0 };
    let mut max_rel_drift: f64 = 0.0;
    let mut last = initial;
    for (t, y) in traj.iter() {
        let h = rhs.hamiltonian(t, y).ok()?;
        max_rel_drift = max_rel_drift.max((h - initial).abs() / scale);
        last = h;
    }
    (initial.is_finite() && last.is_finite()).then_some(EnergyStats {
        initial,
        final_: last,
        max_rel_drift,
        jacobi: false,
    })
}
