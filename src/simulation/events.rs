//! Events written as expressions of a model (`until y = 0`, `events x' = 0
//! falling`): each g = EXPR − c compiled to one native kernel over
//! `[t, q, q', q'', λ]`, so watching an event costs a kernel call per
//! sample; the momenta `p_q` in an expression are replaced by their
//! expressions in (q, q', t) before compiling. The accelerations and
//! multipliers are solved for only when an expression uses them.

use std::collections::HashMap;

use crate::derive::System;
use crate::jit::{self, JitError, Kernel, KernelSpec};
use crate::numeric::ode::{EventFunctions, EventSpec, RhsError};
use crate::symbolic::{ExprArena, ExprId, Node, SymbolId};

use super::canonical::CanonicalRhs;
use super::compiled::CompiledSystem;
use super::constrained::ConstrainedRhs;
use super::rhs::MechanicalRhs;

/// One event of a run: the function g whose zeros are the event (in the
/// arena given to [`CompiledEvents::compile`]) and how it behaves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventCondition {
    /// g(t, q, q', q'', λ); the event is g = 0.
    pub g: ExprId,
    /// Direction and whether it ends the run.
    pub spec: EventSpec,
}

/// The event functions of a run, compiled.
#[derive(Clone, Debug)]
pub struct CompiledEvents {
    /// One output per event.
    kernel: Kernel,
    /// The events' specs.
    specs: Vec<EventSpec>,
    /// Whether some g reads q'' or λ.
    needs_dynamics: bool,
    /// Per event: `Some((i, c))` when g is state component i plus the constant c.
    components: Vec<Option<(usize, f64)>>,
    /// Coordinates and multipliers.
    n: usize,
    m: usize,
}

impl CompiledEvents {
    /// Compiles the events' functions, written in `arena` (the system's, or
    /// a scratch layer over it).
    ///
    /// # Errors
    ///
    /// [`JitError`] for a symbol that is not the model's (a bug) or an
    /// unsupported machine.
    pub fn compile(system: &System, arena: &ExprArena, conditions: &[EventCondition]) -> Result<Self, JitError> {
        let model = &system.model;
        let mut arena = arena.scratch();
        let momenta: HashMap<SymbolId, ExprId> = system
            .momentum_symbols
            .iter()
            .zip(&system.momenta)
            .filter_map(|(symbol, &p)| symbol.map(|s| (s, p)))
            .collect();
        let outputs: Vec<ExprId> = conditions.iter().map(|c| arena.substitute(c.g, &momenta)).collect();
        let mut vars: Vec<SymbolId> = vec![model.time];
        vars.extend(model.coords.iter().map(|c| c.q));
        vars.extend(model.coords.iter().map(|c| c.velocity));
        let state_vars = vars.len();
        vars.extend(model.coords.iter().map(|c| c.acceleration));
        vars.extend(system.constraints.iter().map(|c| c.multiplier));
        let needs_dynamics = outputs.iter().any(|&g| arena.depends_on_any(g, &vars[state_vars..]));
        let components = outputs.iter().map(|&g| state_component(&arena, g, &vars[1..state_vars])).collect();
        let params: Vec<SymbolId> = model.params.iter().map(|p| p.symbol).collect();
        let spec = KernelSpec { name: "events", vars: &vars, params: &params, outputs: &outputs };
        let compiled = jit::compile(&arena, &[spec])?;
        Ok(CompiledEvents {
            kernel: compiled.kernel(0).clone(),
            specs: conditions.iter().map(|c| c.spec).collect(),
            needs_dynamics,
            components,
            n: model.coords.len(),
            m: system.constraints.len(),
        })
    }

    /// The event functions over states (q, q') of `system`'s runs, with its
    /// current parameter values.
    pub fn at<'a>(&'a self, system: &'a CompiledSystem) -> EventsOfRun<'a> {
        let dynamics = match ConstrainedRhs::new(system) {
            Some(rhs) => Dynamics::Constrained(rhs),
            None => Dynamics::Free(MechanicalRhs::new(system)),
        };
        EventsOfRun {
            events: self,
            params: &system.params,
            vars: vec![0.0; 1 + 3 * self.n + self.m],
            dynamics,
            acc: vec![0.0; self.n],
            lambda: vec![0.0; self.m],
        }
    }
}

/// How the accelerations are solved for.
enum Dynamics<'a> {
    Free(MechanicalRhs<'a>),
    Constrained(ConstrainedRhs<'a>),
}

/// The compiled events evaluated at the states (q, q') of a run.
pub struct EventsOfRun<'a> {
    events: &'a CompiledEvents,
    params: &'a [f64],
    vars: Vec<f64>,
    dynamics: Dynamics<'a>,
    acc: Vec<f64>,
    lambda: Vec<f64>,
}

impl EventsOfRun<'_> {
    /// Fills q'' and λ into the kernel's inputs (NaN where they cannot be solved for).
    fn solve_dynamics(&mut self, t: f64, y: &[f64]) {
        let (n, m) = (self.events.n, self.events.m);
        let solved: Result<(), RhsError> = match &mut self.dynamics {
            Dynamics::Free(rhs) => rhs.accelerations(t, y, &mut self.acc),
            Dynamics::Constrained(rhs) => rhs.solve(t, y, &mut self.acc, &mut self.lambda),
        };
        let (acc, lambda) = self.vars[1 + 2 * n..].split_at_mut(n);
        if solved.is_ok() {
            acc.copy_from_slice(&self.acc);
            lambda[..m].copy_from_slice(&self.lambda);
        } else {
            acc.fill(f64::NAN);
            lambda.fill(f64::NAN);
        }
    }
}

impl EventFunctions for EventsOfRun<'_> {
    fn specs(&self) -> &[EventSpec] {
        &self.events.specs
    }

    fn eval(&mut self, t: f64, y: &[f64], out: &mut [f64]) {
        let n = self.events.n;
        self.vars[0] = t;
        self.vars[1..=2 * n].copy_from_slice(&y[..2 * n]);
        if self.events.needs_dynamics {
            self.solve_dynamics(t, y);
        }
        self.events.kernel.call(&self.vars, self.params, out);
    }

    fn component(&self, event: usize) -> Option<(usize, f64)> {
        self.events.components.get(event).copied().flatten()
    }
}

/// `Some((i, c))` when g is `state[i]` or `c + state[i]` (a component of
/// the state at a level), which the kernel computes as that one addition.
fn state_component(arena: &ExprArena, g: ExprId, state: &[SymbolId]) -> Option<(usize, f64)> {
    let index = |e: ExprId| match arena.node(e) {
        Node::Sym(s) => state.iter().position(|v| v == s),
        _ => None,
    };
    match arena.node(g) {
        Node::Sym(_) => index(g).map(|i| (i, 0.0)),
        Node::Add(terms) => match terms[..] {
            [a, b] => match (arena.node(a), arena.node(b)) {
                (Node::Num(c), _) => index(b).map(|i| (i, c.to_f64())),
                (_, Node::Num(c)) => index(a).map(|i| (i, c.to_f64())),
                _ => None,
            },
            _ => None,
        },
        _ => None,
    }
}

/// Event functions over (q, q') seen from the phase-space states (q, p) of
/// a canonical run: the velocities are solved for first.
pub struct InPhaseSpace<'a, 'b> {
    /// The events over (q, q').
    pub events: &'b mut dyn EventFunctions,
    /// Hamilton's equations, for the velocities.
    pub canonical: CanonicalRhs<'a>,
    /// Scratch for (q, q').
    pub state: Vec<f64>,
}

impl EventFunctions for InPhaseSpace<'_, '_> {
    fn specs(&self) -> &[EventSpec] {
        self.events.specs()
    }

    fn eval(&mut self, t: f64, y: &[f64], out: &mut [f64]) {
        let n = y.len() / 2;
        self.state[..n].copy_from_slice(&y[..n]);
        if self.canonical.velocities(t, y, &mut self.state[n..]).is_err() {
            out.fill(f64::NAN);
            return;
        }
        self.events.eval(t, &self.state, out);
    }
}
