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
    bind_momenta(&mut model, &momenta);
    // The system is a value from here on: whatever needs new expressions
    // (printing, compiling, the analyses) builds them in a scratch arena.
    model.arena.freeze();
    Ok(System {
        model,
        momenta,
        mass_matrix,
        forcing,
        energy,
        autonomous: facts.autonomous,
        energy_conserved: facts.energy_conserved,
        cyclic: facts.cyclic,
        constraints,
    })
}

/// Makes `p_<coord>` name the momentum ∂L/∂q' of each coordinate in
/// commands (`print p_x`, `plot p_theta vs theta`), unless the model uses
/// the name for something else.
fn bind_momenta(model: &mut Model, momenta: &[ExprId]) {
    for (a, &p) in momenta.iter().enumerate() {
        let coord = &model.coords[a];
        let name = format!("p_{}", coord.name);
        if model.binding(&name).is_none() {
            let span = coord.span;
            model.bind_known(&name, crate::model::Value::Scalar(p), span);
        }
    }
}
