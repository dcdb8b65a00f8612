//! One table that binds the symbols of a derived system to values: the
//! time, parameters, coordinates, velocities, accelerations and
//! multipliers, each to its slot in a [`StateValues`]. Every evaluation of
//! an expression at a state (printing, plotting, exporting, held momenta)
//! goes through it; a symbol it does not know evaluates to NaN, so an
//! expression that needs what a state does not give is not finite.

use crate::symbolic::{ExprArena, ExprId, SymbolId};

use super::System;

/// What a symbol stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Slot {
    /// The time t.
    Time,
    /// Parameter `i`, in declaration order.
    Param(usize),
    /// Coordinate q_i.
    Position(usize),
    /// Velocity q_i'.
    Velocity(usize),
    /// Acceleration q_i''.
    Acceleration(usize),
    /// Multiplier λ_k of constraint `k`.
    Multiplier(usize),
    /// Momentum p_i = ∂L/∂q_i', evaluated from the state.
    Momentum(usize),
}

/// The values at one state: t, the parameters, q and q', and, when known,
/// q'' and the multipliers.
#[derive(Clone, Copy, Debug)]
pub struct StateValues<'a> {
    /// The time.
    pub t: f64,
    /// Parameter values in declaration order.
    pub params: &'a [f64],
    /// The coordinates.
    pub q: &'a [f64],
    /// The velocities.
    pub v: &'a [f64],
    /// The accelerations, when known.
    pub acc: Option<&'a [f64]>,
    /// The multipliers, when known.
    pub multipliers: Option<&'a [f64]>,
}

impl StateValues<'_> {
    /// The value in a slot (NaN when the state does not give it).
    pub fn get(&self, slot: Slot) -> f64 {
        let at = |values: Option<&[f64]>, i: usize| values.and_then(|v| v.get(i)).copied().unwrap_or(f64::NAN);
        match slot {
            Slot::Time => self.t,
            Slot::Param(i) => at(Some(self.params), i),
            Slot::Position(i) => at(Some(self.q), i),
            Slot::Velocity(i) => at(Some(self.v), i),
            Slot::Acceleration(i) => at(self.acc, i),
            Slot::Multiplier(k) => at(self.multipliers, k),
            // Evaluated by the valuation from the momenta's expressions.
            Slot::Momentum(_) => f64::NAN,
        }
    }
}

/// The slot of every symbol of a system, indexed by symbol (no search),
/// and the momenta's expressions, for the momentum symbols `p_<coord>`.
#[derive(Clone, Debug, Default)]
pub struct Valuation {
    slots: Vec<Option<Slot>>,
    /// The momentum symbols that exist.
    momentum_symbols: Vec<SymbolId>,
    /// p_a = ∂L/∂q_a', one per coordinate.
    momenta: Vec<ExprId>,
}

impl Valuation {
    /// The table of a derived system's symbols.
    pub fn of(system: &System) -> Valuation {
        let model = &system.model;
        let mut table = Valuation { slots: vec![None; model.arena.n_symbols()], ..Valuation::default() };
        table.bind(model.time, Slot::Time);
        for (i, p) in model.params.iter().enumerate() {
            table.bind(p.symbol, Slot::Param(i));
        }
        for (i, c) in model.coords.iter().enumerate() {
            table.bind(c.q, Slot::Position(i));
            table.bind(c.velocity, Slot::Velocity(i));
            table.bind(c.acceleration, Slot::Acceleration(i));
        }
        for (k, c) in system.constraints.iter().enumerate() {
            table.bind(c.multiplier, Slot::Multiplier(k));
        }
        for (i, p) in system.momentum_symbols.iter().enumerate() {
            if let Some(p) = *p {
                table.bind(p, Slot::Momentum(i));
                table.momentum_symbols.push(p);
            }
        }
        table.momenta = system.momenta.clone();
        table
    }

    fn bind(&mut self, s: SymbolId, slot: Slot) {
        if self.slots.len() <= s.index() {
            self.slots.resize(s.index() + 1, None);
        }
        self.slots[s.index()] = Some(slot);
    }

    /// What a symbol stands for, if it is one of the system's.
    pub fn slot(&self, s: SymbolId) -> Option<Slot> {
        self.slots.get(s.index()).copied().flatten()
    }

    /// The value of a symbol at a state (NaN for a symbol not in the table).
    pub fn value(&self, s: SymbolId, at: &StateValues) -> f64 {
        self.slot(s).map_or(f64::NAN, |slot| at.get(slot))
    }

    /// The value of `e` (of `arena`, the system's or a scratch over it) at a state.
    pub fn eval(&self, arena: &ExprArena, e: ExprId, at: &StateValues) -> f64 {
        self.eval_many(arena, &[e], at)[0]
    }

    /// The values of several expressions at a state, sharing their common
    /// parts; the momenta are computed from the state when one is used.
    pub fn eval_many(&self, arena: &ExprArena, roots: &[ExprId], at: &StateValues) -> Vec<f64> {
        let uses_momenta = roots.iter().any(|&e| arena.depends_on_any(e, &self.momentum_symbols));
        let momenta = if uses_momenta {
            crate::symbolic::eval::eval_many(arena, &self.momenta, &mut |s| self.value(s, at))
        } else {
            Vec::new()
        };
        crate::symbolic::eval::eval_many(arena, roots, &mut |s| match self.slot(s) {
            Some(Slot::Momentum(i)) => momenta.get(i).copied().unwrap_or(f64::NAN),
            _ => self.value(s, at),
        })
    }
}
