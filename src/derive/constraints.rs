//! Constraint rows: each constraint of the model becomes one row of
//! G(q, t) q'' = γ(q, q', t), and its multiplier λ adds the generalized
//! constraint force Gᵀλ to the equations of motion:
//!
//! ```text
//! M q'' = F + Gᵀ λ,    G q'' = γ        i.e.  [M Gᵀ; G 0] [q''; −λ] = [F; γ]
//! ```
//!
//! - A holonomic constraint g(q, t) = 0 (written `lhs = rhs`, g = lhs − rhs)
//!   has the row ∂g/∂q (its Jacobian). Differentiating twice,
//!   ġ = G q' + ∂g/∂t and γ = −(Σ_b ∂ġ/∂q_b q_b' + ∂ġ/∂t).
//! - A velocity constraint c(q, q', t) = A(q, t) q' + b(q, t) = 0 must be
//!   linear in q'; its row is A = ∂c/∂q' and, differentiating once,
//!   γ = −(Σ_b ∂c/∂q_b q_b' + ∂c/∂t).
//!
//! Both kinds share the *velocity form* v (ġ or c), which vanishes on every
//! allowed motion, with row ∂v/∂q' and γ from the same formula. Rows that are
//! linearly dependent at every state (redundant or contradictory
//! constraints) are found here by random evaluation, like the other
//! identities of this stage.

use nalgebra::DMatrix;

use crate::model::Model;
use crate::symbolic::identity::{Rng, is_identically_zero};
use crate::symbolic::{ExprId, SymbolId};
use crate::syntax::span::Span;

use super::conservation::{Facts, sampler};
use super::error::DeriveError;

/// Whether a constraint restricts positions or only velocities.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConstraintKind {
    /// g(q, t) = 0: differentiated twice.
    Holonomic,
    /// A(q, t) q' + b(q, t) = 0: differentiated once.
    Velocity,
}

/// One constraint as a row of G q'' = γ, with its multiplier.
#[derive(Clone, Debug)]
pub struct ConstraintRow {
    /// The multiplier's name (the constraint's name, or `lambdaK`).
    pub name: String,
    /// The multiplier's symbol; the generalized constraint force on q_a is
    /// Σ_k G_ka λ_k.
    pub multiplier: SymbolId,
    /// Holonomic or velocity constraint.
    pub kind: ConstraintKind,
    /// g(q, t) (holonomic) or c(q, q', t) (velocity): `lhs − rhs`.
    pub function: ExprId,
    /// ġ (holonomic) or c (velocity): zero on every allowed motion, linear in q'.
    pub velocity_form: ExprId,
    /// G_k·, one entry per coordinate: ∂g/∂q_a (holonomic) or ∂c/∂q_a' (velocity).
    pub row: Vec<ExprId>,
    /// γ_k: the row's right-hand side in G q'' = γ.
    pub gamma: ExprId,
    /// The constraint statement.
    pub span: Span,
}

/// The rows of every constraint of `model`, checked: each must involve the
/// coordinates, velocity constraints must be linear in the velocities, and
/// the rows must be independent at a generic state.
pub fn derive_constraints(model: &mut Model) -> Result<Vec<ConstraintRow>, DeriveError> {
    let qs: Vec<SymbolId> = model.coords.iter().map(|c| c.q).collect();
    let vs: Vec<SymbolId> = model.coords.iter().map(|c| c.velocity).collect();
    let time = model.time;
    let mut rows = Vec::with_capacity(model.constraints.len());
    for c in model.constraints.clone() {
        let arena = &mut model.arena;
        let kind =
            if arena.depends_on_any(c.function, &vs) { ConstraintKind::Velocity } else { ConstraintKind::Holonomic };
        let (velocity_form, row) = match kind {
            ConstraintKind::Holonomic => {
                let row: Vec<ExprId> = qs.iter().map(|&q| arena.diff(c.function, q)).collect();
                let mut terms: Vec<ExprId> = Vec::with_capacity(qs.len() + 1);
                for (&g_a, &v) in row.iter().zip(&vs) {
                    let v = arena.sym(v);
                    terms.push(arena.mul2(g_a, v));
                }
                terms.push(arena.diff(c.function, time));
                (arena.add(&terms), row)
            }
            ConstraintKind::Velocity => {
                let row: Vec<ExprId> = vs.iter().map(|&v| arena.diff(c.function, v)).collect();
                (c.function, row)
            }
        };
        if kind == ConstraintKind::Velocity {
            let mut second = Vec::with_capacity(row.len() * vs.len());
            for &a in &row {
                for &v in &vs {
                    second.push(arena.diff(a, v));
                }
            }
            if !second.iter().all(|&d| zero(model, d, 11)) {
                return Err(DeriveError::NonlinearVelocityConstraint { name: c.name.clone(), span: c.span });
            }
        }
        if row.iter().all(|&g| zero(model, g, 12)) {
            return Err(DeriveError::ConstraintWithoutCoordinates { name: c.name.clone(), span: c.span });
        }
        let arena = &mut model.arena;
        let mut terms: Vec<ExprId> = Vec::with_capacity(qs.len() + 1);
        for (&q, &v) in qs.iter().zip(&vs) {
            let d = arena.diff(velocity_form, q);
            let v = arena.sym(v);
            terms.push(arena.mul2(d, v));
        }
        terms.push(arena.diff(velocity_form, time));
        let sum = arena.add(&terms);
        let gamma = arena.neg(sum);
        rows.push(ConstraintRow {
            name: c.name.clone(),
            multiplier: c.multiplier,
            kind,
            function: c.function,
            velocity_form,
            row,
            gamma,
            span: c.span,
        });
    }
    check_independent(model, &rows)?;
    Ok(rows)
}

/// Corrects the conservation facts for constraint forces: a constraint that
/// depends on t makes the system non-autonomous; constraint forces do work
/// (so h is not conserved) unless the velocity form vanishes at q' = 0; a
/// coordinate on which a constraint force acts is not cyclic.
pub fn adjust_facts(model: &mut Model, rows: &[ConstraintRow], facts: &mut Facts) {
    let vs: Vec<SymbolId> = model.coords.iter().map(|c| c.velocity).collect();
    for r in rows {
        let dt = model.arena.diff(r.function, model.time);
        if !zero(model, dt, 13) {
            facts.autonomous = false;
            facts.energy_conserved = false;
        }
        // The power of the constraint forces is λ·(G q') = −λ·(v − G q').
        let at_rest: std::collections::HashMap<SymbolId, ExprId> =
            vs.iter().map(|&v| (v, model.arena.zero())).collect();
        let rest = model.arena.substitute(r.velocity_form, &at_rest);
        if !zero(model, rest, 14) {
            facts.energy_conserved = false;
        }
        for (a, &g) in r.row.iter().enumerate() {
            if !zero(model, g, 15 + a as u64) {
                facts.cyclic[a] = false;
            }
        }
    }
}

fn zero(model: &Model, e: ExprId, seed: u64) -> bool {
    let mut rng = Rng::new(seed);
    let mut sample = sampler(model);
    is_identically_zero(&model.arena, e, &mut sample, &mut rng)
}

/// Fails when the rows are linearly dependent at every sampled state,
/// naming the constraints involved and saying whether they contradict each
/// other (the dependent combination of the constraints is not zero) or are
/// merely redundant.
fn check_independent(model: &Model, rows: &[ConstraintRow]) -> Result<(), DeriveError> {
    let (m, n) = (rows.len(), model.coords.len());
    if m == 0 {
        return Ok(());
    }
    let entries: Vec<ExprId> = rows.iter().flat_map(|r| r.row.iter().copied()).collect();
    let mut rng = Rng::new(77);
    let mut sample = sampler(model);
    let mut last: Option<(Vec<f64>, Vec<f64>, Vec<f64>)> = None;
    for _ in 0..4 {
        let mut values = std::collections::HashMap::new();
        let mut value_of = |s: SymbolId| *values.entry(s).or_insert_with(|| sample(s, &mut rng));
        let g = crate::symbolic::eval::eval_many(&model.arena, &entries, &mut value_of);
        if g.iter().any(|x| !x.is_finite()) {
            return Ok(());
        }
        // Gᵀ (n×m): its null space holds the dependent combinations of rows.
        let gt = DMatrix::from_fn(n, m, |a, k| g[k * n + a]);
        let svd = gt.svd(false, true);
        let sv = &svd.singular_values;
        let smax = sv.iter().fold(0.0f64, |a, &x| a.max(x));
        // A tall Gᵀ (m > n) always has a null vector; SVD returns only min(n, m) of them.
        let (weights, smallest) = if m > n {
            (null_vector_wide(&g, m, n), 0.0)
        } else {
            let i = sv.imin();
            let w = svd.v_t.as_ref().map(|vt| vt.row(i).iter().copied().collect()).unwrap_or_else(|| vec![1.0; m]);
            (w, sv[i])
        };
        if smallest > 1e-9 * smax.max(f64::MIN_POSITIVE) {
            return Ok(());
        }
        let forms: Vec<ExprId> = rows.iter().map(|r| r.velocity_form).collect();
        let functions: Vec<ExprId> = rows.iter().map(|r| r.function).collect();
        let forms = crate::symbolic::eval::eval_many(&model.arena, &forms, &mut value_of);
        let functions = crate::symbolic::eval::eval_many(&model.arena, &functions, &mut value_of);
        last = Some((weights, forms, functions));
    }
    let Some((weights, forms, functions)) = last else { return Ok(()) };
    let wmax = weights.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let involved: Vec<usize> = (0..m).filter(|&k| weights[k].abs() > 1e-6 * wmax).collect();
    let combination = |values: &[f64]| {
        let sum: f64 = involved.iter().map(|&k| weights[k] * values[k]).sum();
        let scale: f64 = involved.iter().map(|&k| (weights[k] * values[k]).abs()).sum();
        sum.abs() > 1e-8 * scale.max(f64::MIN_POSITIVE) && sum.abs() > 1e-12
    };
    let all_holonomic = involved.iter().all(|&k| rows[k].kind == ConstraintKind::Holonomic);
    let contradictory = combination(&forms) || (all_holonomic && combination(&functions));
    let last_k = involved.last().copied().unwrap_or(m - 1);
    Err(DeriveError::DependentConstraints {
        names: involved.iter().map(|&k| rows[k].name.clone()).collect(),
        contradictory,
        span: rows[last_k].span,
        others: involved.iter().filter(|&&k| k != last_k).map(|&k| rows[k].span).collect(),
    })
}

/// A vector w ≠ 0 with Gᵀ w = 0 for G with more rows (m) than columns (n):
/// the last right-singular vector of the square m×m matrix G Gᵀ.
fn null_vector_wide(g: &[f64], m: usize, n: usize) -> Vec<f64> {
    let gm = DMatrix::from_row_slice(m, n, g);
    let ggt = &gm * gm.transpose();
    let eig = ggt.symmetric_eigen();
    let i = eig.eigenvalues.imin();
    eig.eigenvectors.column(i).iter().copied().collect()
}
