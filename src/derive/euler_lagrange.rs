//! Euler–Lagrange equations: momenta, mass matrix and forcing (and the
//! constraint rows, from `constraints`).

use crate::model::Model;
use crate::symbolic::{ExprId, SymbolId};

use super::System;
use super::conservation;
use super::constraints;
use super::error::DeriveError;

/// Derives M, F, p and h (see [`System`]).
pub fn derive(mut model: Model) -> Result<System, DeriveError> {
    let n = model.coords.len();
    let l = model.lagrangian;
    let time = model.time;
    let qs: Vec<SymbolId> = model.coords.iter().map(|c| c.q).collect();
    let vs: Vec<SymbolId> = model.coords.iter().map(|c| c.velocity).collect();
    let arena = &mut model.arena;

    let momenta: Vec<ExprId> = vs.iter().map(|&v| arena.diff(l, v)).collect();
    let mut mass_matrix = vec![arena.zero(); n * n];
    for a in 0..n {
        for b in a..n {
            let m = arena.diff(momenta[a], vs[b]);
            mass_matrix[a * n + b] = m;
            mass_matrix[b * n + a] = m;
        }
    }
    let mut forcing = Vec::with_capacity(n);
    for a in 0..n {
        let mut terms = vec![arena.diff(l, qs[a])];
        for b in 0..n {
            let d = arena.diff(momenta[a], qs[b]);
            let v = arena.sym(vs[b]);
            let dv = arena.mul2(d, v);
            terms.push(arena.neg(dv));
        }
        let dt = arena.diff(momenta[a], time);
        terms.push(arena.neg(dt));
        terms.push(model.forces[a]);
        let dr = arena.diff(model.dissipation, vs[a]);
        terms.push(arena.neg(dr));
        forcing.push(arena.add(&terms));
    }
    let mut h_terms: Vec<ExprId> = Vec::with_capacity(n + 1);
    for a in 0..n {
        let v = arena.sym(vs[a]);
        h_terms.push(arena.mul2(v, momenta[a]));
    }
    h_terms.push(arena.neg(l));
    let energy = arena.add(&h_terms);

    conservation::check_mass_matrix(&model, &mass_matrix)?;
    let mut facts = conservation::facts(&mut model);
    let constraints = constraints::derive_constraints(&mut model)?;
    constraints::adjust_facts(&mut model, &constraints, &mut facts);
    let force_multipliers: Vec<usize> = (0..constraints.len())
        .filter(|&k| forcing.iter().any(|&f| model.arena.depends_on(f, constraints[k].multiplier)))
        .collect();
    let momentum_symbols = bind_momenta(&mut model);
    // The system is a value from here on: whatever needs new expressions
    // (printing, compiling, the analyses) builds them in a scratch arena.
    model.arena.freeze();
    Ok(System {
        model,
        momenta,
        momentum_symbols,
        mass_matrix,
        forcing,
        energy,
        autonomous: facts.autonomous,
        energy_conserved: facts.energy_conserved,
        cyclic: facts.cyclic,
        constraints,
        force_multipliers,
    })
}

/// Gives each coordinate its momentum symbol `p_<coord>`, bound in the
/// model's scope for commands (`print p_x`, `plot p_theta vs theta`, which
/// evaluate it as ∂L/∂q'), unless the model uses the name for something else.
fn bind_momenta(model: &mut Model) -> Vec<Option<SymbolId>> {
    let mut symbols = Vec::with_capacity(model.coords.len());
    for a in 0..model.coords.len() {
        let (name, span) = (format!("p_{}", model.coords[a].name), model.coords[a].span);
        let existing = model.arena.find_symbol(&name);
        let ours = match model.binding(&name) {
            // A model derived again from a derived one (a Routh reduction) has them already.
            Some(crate::model::Binding::Known(crate::model::Value::Scalar(e))) => {
                existing.is_some_and(|s| *model.arena.node(*e) == crate::symbolic::Node::Sym(s))
            }
            Some(_) => false,
            None => existing.is_none(),
        };
        if !ours {
            symbols.push(None);
            continue;
        }
        let s = model.arena.symbol(&name);
        let e = model.arena.sym(s);
        model.bind_known(&name, crate::model::Value::Scalar(e), span);
        symbols.push(Some(s));
    }
    symbols
}
