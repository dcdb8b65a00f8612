//! Hamiltonian mechanics: the Legendre transform of a derived [`System`].
//!
//! The momenta p_a = ∂L/∂q_a' are the symbols `p_<coord>` the derivation
//! created ([`System::momentum_symbols`]); every expression of the
//! transform is interned in the Hamiltonian's own arena, a scratch layer
//! over the (frozen) system's, so the system is not changed. For a
//! Lagrangian quadratic in the velocities,
//!
//! ```text
//! L = ½ q'ᵀ M(q, t) q' + b(q, t)ᵀ q' − V_eff(q, t),
//! ```
//!
//! the velocity map p = M q' + b is linear in q', and the Legendre transform
//! is exact:
//!
//! ```text
//! H(q, p, t) = Σ p_a q_a' − L = ½ (p − b)ᵀ M⁻¹ (p − b) + V_eff.
//! ```
//!
//! Here M is the mass matrix, b_a = ∂L/∂q_a' at q' = 0 and V_eff = −L at
//! q' = 0. That L has this form is checked by random evaluation (the
//! identity L − ½ q'ᵀMq' − bᵀq' + V_eff ≡ 0); a Lagrangian that is not
//! quadratic in the velocities is a located [`DeriveError::NotQuadratic`].
//!
//! **The rule for the exact form.** Coordinates are coupled when their
//! off-diagonal mass-matrix entry is not identically zero (decided by random
//! evaluation); the blocks are the connected groups of coupled coordinates.
//! When every block has at most [`MAX_EXACT_BLOCK`] (three) coordinates,
//! M⁻¹ is formed symbolically block by block, by cofactors over the block's
//! determinant, and H is an explicit expression in (q, p, t): the
//! [`HamiltonianForm::Exact`] form, whose Hamilton's equations are the
//! symbolic derivatives q' = ∂H/∂p, p' = −∂H/∂q. Otherwise H stays in the
//! [`HamiltonianForm::Structured`] form: M, b and V_eff are given, and q' is
//! found by solving M q' = p − b numerically (at each right-hand side), after
//! which p' = ∂L/∂q (at that q') — the same equations, never inverted one
//! coordinate at a time.
//!
//! Generalized forces Q_a and Rayleigh dissipation R enter as
//! p_a' += Q_a − ∂R/∂q_a', with q' expressed through p.
//!
//! H is **separable**, H = T(p) + V(q, t), when M and b are constant (no
//! dependence on q or t): then q' = M⁻¹(p − b) depends on p alone and
//! Störmer–Verlet applies, provided the forces do not depend on velocities.

use std::collections::HashMap;

use crate::symbolic::{ExprArena, ExprId, Number, SymbolId};

use super::System;
use super::conservation::zero;
use super::error::DeriveError;

/// The largest block of coupled coordinates whose mass matrix is inverted
/// symbolically (the rule of the exact form, see the module docs).
pub const MAX_EXACT_BLOCK: usize = 3;

/// Choices of the Legendre transform.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TransformOptions {
    /// Blocks of at most this many coupled coordinates are inverted
    /// symbolically; a larger block selects the structured form. Zero
    /// always selects the structured form.
    pub max_exact_block: usize,
}

impl Default for TransformOptions {
    /// Exact up to [`MAX_EXACT_BLOCK`] coupled coordinates.
    fn default() -> Self {
        TransformOptions { max_exact_block: MAX_EXACT_BLOCK }
    }
}

/// The Hamiltonian of a system: the velocity map p = M q' + b, H, and
/// Hamilton's equations. Every expression lives in [`Hamiltonian::arena`].
#[derive(Clone, Debug)]
pub struct Hamiltonian {
    /// The arena of the expressions below: the system's, with the momentum
    /// symbols and the transform's expressions added in a layer of its own
    /// (every id of the system is valid in it).
    pub arena: ExprArena,
    /// The momentum symbols `p_<coord>`, one per coordinate.
    pub momenta: Vec<SymbolId>,
    /// M(q, t), row-major n×n, symmetric (simplified for reading).
    pub mass_matrix: Vec<ExprId>,
    /// b(q, t) = ∂L/∂q' at q' = 0, per coordinate.
    pub offset: Vec<ExprId>,
    /// V_eff(q, t) = −L at q' = 0.
    pub effective_potential: ExprId,
    /// The blocks of coupled coordinates (indices, ascending; blocks ordered
    /// by their first coordinate).
    pub blocks: Vec<Vec<usize>>,
    /// Explicit H, or the structured form.
    pub form: HamiltonianForm,
    /// p_a' as a function of (q, q', t): ∂L/∂q_a + Q_a − ∂R/∂q_a'. Hamilton's
    /// equations in either form equal this at q' = M⁻¹(p − b).
    pub momentum_rates_at_velocities: Vec<ExprId>,
    /// M and b do not depend on q or t, so H = T(p) + V(q, t).
    pub separable: bool,
    /// Generalized forces and dissipation do not depend on the velocities.
    pub forces_velocity_free: bool,
    /// H is conserved (the system's energy function is).
    pub energy_conserved: bool,
}

/// How H is given.
#[derive(Clone, Debug)]
pub enum HamiltonianForm {
    /// H as an explicit expression in (q, p, t).
    Exact(ExactHamiltonian),
    /// H = ½ (p − b)ᵀ M⁻¹ (p − b) + V_eff with M⁻¹ applied numerically.
    Structured {
        /// The size of the largest block of coupled coordinates.
        largest_block: usize,
    },
}

/// The exact form: H and Hamilton's equations as expressions in (q, p, t).
#[derive(Clone, Debug)]
pub struct ExactHamiltonian {
    /// H(q, p, t).
    pub h: ExprId,
    /// q'(q, p, t) = M⁻¹(p − b), from the symbolic inverse.
    pub velocities: Vec<ExprId>,
    /// q_a' = ∂H/∂p_a (as ∂H/∂p_a or as the cofactor form of q'(q, p, t),
    /// whichever reads shorter: they are identical).
    pub coordinate_rates: Vec<ExprId>,
    /// p_a' = −∂H/∂q_a + Q_a − ∂R/∂q_a' with q' = q'(q, p, t).
    pub momentum_rates: Vec<ExprId>,
}

impl Hamiltonian {
    /// The Legendre transform of `system` with the default rule (exact up to
    /// [`MAX_EXACT_BLOCK`] coupled coordinates).
    pub fn derive(system: &System) -> Result<Hamiltonian, DeriveError> {
        Hamiltonian::derive_with(system, TransformOptions::default())
    }

    /// As [`Hamiltonian::derive`], with explicit options.
    pub fn derive_with(system: &System, options: TransformOptions) -> Result<Hamiltonian, DeriveError> {
        // The transform builds in a scratch copy; the system stays as it is.
        let system = &mut system.clone();
        let momenta = momentum_symbols(system)?;
        let n = system.n_coords();
        let model = &mut system.model;
        let vs: Vec<SymbolId> = model.coords.iter().map(|c| c.velocity).collect();
        let qs: Vec<SymbolId> = model.coords.iter().map(|c| c.q).collect();
        let at_rest: HashMap<SymbolId, ExprId> = {
            let z = model.arena.zero();
            vs.iter().map(|&v| (v, z)).collect()
        };

        // The velocity map p = M q' + b and V_eff, all at q' = 0.
        let mut mass_matrix = Vec::with_capacity(n * n);
        for &m in &system.mass_matrix {
            let m0 = model.arena.substitute(m, &at_rest);
            mass_matrix.push(readable(&mut model.arena, m0));
        }
        let offset: Vec<ExprId> = system
            .momenta
            .iter()
            .map(|&p| {
                let b = model.arena.substitute(p, &at_rest);
                readable(&mut model.arena, b)
            })
            .collect();
        let l0 = model.arena.substitute(model.lagrangian, &at_rest);
        let v_eff = model.arena.neg(l0);
        let effective_potential = readable(&mut model.arena, v_eff);
        check_quadratic(system, &mass_matrix, &offset, effective_potential)?;
        let model = &mut system.model;

        // p' at (q, q', t): ∂L/∂q + Q − ∂R/∂q'.
        let mut momentum_rates_at_velocities = Vec::with_capacity(n);
        for a in 0..n {
            let dl = model.arena.diff(model.lagrangian, qs[a]);
            let dr = model.arena.diff(model.dissipation, vs[a]);
            let ndr = model.arena.neg(dr);
            momentum_rates_at_velocities.push(model.arena.add(&[dl, model.forces[a], ndr]));
        }

        let blocks = coupled_blocks(system, &mass_matrix);
        let largest_block = blocks.iter().map(Vec::len).max().unwrap_or(0);
        let form = if largest_block <= options.max_exact_block {
            HamiltonianForm::Exact(exact_form(system, &momenta, &mass_matrix, &offset, effective_potential, &blocks))
        } else {
            HamiltonianForm::Structured { largest_block }
        };
        let separable = is_separable(system, &mass_matrix, &offset);
        let forces_velocity_free = forces_velocity_free(system);
        Ok(Hamiltonian {
            arena: std::mem::take(&mut system.model.arena),
            momenta,
            mass_matrix,
            offset,
            effective_potential,
            blocks,
            form,
            momentum_rates_at_velocities,
            separable,
            forces_velocity_free,
            energy_conserved: system.energy_conserved,
        })
    }

    /// The exact form, if H is explicit.
    pub fn exact(&self) -> Option<&ExactHamiltonian> {
        match &self.form {
            HamiltonianForm::Exact(e) => Some(e),
            HamiltonianForm::Structured { .. } => None,
        }
    }

    /// Störmer–Verlet applies: H is separable and no force depends on the
    /// velocities (so p' depends on q and t only).
    pub fn verlet_applies(&self) -> bool {
        self.separable && self.forces_velocity_free
    }

    /// Number of coordinates.
    pub fn n_coords(&self) -> usize {
        self.momenta.len()
    }
}

/// The momentum symbols `p_<coord>`, refusing a name the model already uses
/// for something else (a parameter or `let` named `p_x` would otherwise be
/// confused with the momentum of `x`).
fn momentum_symbols(system: &mut System) -> Result<Vec<SymbolId>, DeriveError> {
    let model = &mut system.model;
    let mut out = Vec::with_capacity(model.coords.len());
    for (c, &symbol) in model.coords.clone().iter().zip(&system.momentum_symbols) {
        // Derivation gave each coordinate its momentum symbol `p_<coord>`
        // unless the model uses the name for something else.
        let Some(symbol) = symbol else {
            let name = format!("p_{}", c.name);
            let span = model.binding_span(&name).unwrap_or(c.span);
            return Err(DeriveError::MomentumNameTaken { name, coord: c.name.clone(), span, coord_span: c.span });
        };
        out.push(symbol);
    }
    Ok(out)
}

/// The shorter of an expression and its simplified form, as printed.
fn readable(arena: &mut ExprArena, e: ExprId) -> ExprId {
    let s = arena.simplify(e);
    if arena.to_text(s).len() <= arena.to_text(e).len() { s } else { e }
}

/// Fails unless L ≡ ½ q'ᵀMq' + bᵀq' − V_eff, naming the velocities that
/// appear otherwise.
fn check_quadratic(
    system: &mut System,
    mass: &[ExprId],
    offset: &[ExprId],
    effective_potential: ExprId,
) -> Result<(), DeriveError> {
    let n = system.n_coords();
    let model = &mut system.model;
    let ar = &mut model.arena;
    let vs: Vec<ExprId> = model.coords.iter().map(|c| ar.sym(c.velocity)).collect();
    let half = ar.num(Number::ratio(1, 2));
    let mut terms = vec![model.lagrangian, effective_potential];
    for a in 0..n {
        let bv = ar.mul(&[offset[a], vs[a]]);
        terms.push(ar.neg(bv));
        for b in 0..n {
            let t = ar.mul(&[half, mass[a * n + b], vs[a], vs[b]]);
            terms.push(ar.neg(t));
        }
    }
    let residual = ar.add(&terms);
    if zero(model, residual, 21) {
        return Ok(());
    }
    let mut named = Vec::new();
    for c in model.coords.clone() {
        let d = model.arena.diff(residual, c.velocity);
        if !zero(model, d, 22) {
            named.push(format!("{}'", c.name));
        }
    }
    if named.is_empty() {
        named = model.coords.iter().map(|c| format!("{}'", c.name)).collect();
    }
    Err(DeriveError::NotQuadratic { velocities: named, span: model.lagrangian_span })
}

/// The connected groups of coordinates coupled through M.
fn coupled_blocks(system: &System, mass: &[ExprId]) -> Vec<Vec<usize>> {
    let n = system.n_coords();
    let mut root: Vec<usize> = (0..n).collect();
    fn find(root: &mut [usize], mut i: usize) -> usize {
        while root[i] != i {
            root[i] = root[root[i]];
            i = root[i];
        }
        i
    }
    for a in 0..n {
        for b in a + 1..n {
            if !zero(&system.model, mass[a * n + b], 23 + (a * n + b) as u64) {
                let (ra, rb) = (find(&mut root, a), find(&mut root, b));
                root[ra.max(rb)] = ra.min(rb);
            }
        }
    }
    let mut blocks: Vec<Vec<usize>> = Vec::new();
    let mut block_of: HashMap<usize, usize> = HashMap::new();
    for a in 0..n {
        let r = find(&mut root, a);
        match block_of.get(&r) {
            Some(&k) => blocks[k].push(a),
            None => {
                block_of.insert(r, blocks.len());
                blocks.push(vec![a]);
            }
        }
    }
    blocks
}

/// M⁻¹ of one block by cofactors: (adjugate, determinant), with the
/// adjugate row-major k×k.
fn cofactor_inverse(arena: &mut ExprArena, m: &[ExprId], k: usize) -> (Vec<ExprId>, ExprId) {
    let at = |i: usize, j: usize| m[i * k + j];
    let det2 = |ar: &mut ExprArena, a: ExprId, b: ExprId, c: ExprId, d: ExprId| {
        let ad = ar.mul2(a, d);
        let bc = ar.mul2(b, c);
        ar.sub(ad, bc)
    };
    let (adjugate, det) = match k {
        1 => (vec![arena.one()], m[0]),
        2 => {
            let (b, c) = (arena.neg(at(0, 1)), arena.neg(at(1, 0)));
            let det = det2(arena, at(0, 0), at(0, 1), at(1, 0), at(1, 1));
            (vec![at(1, 1), b, c, at(0, 0)], det)
        }
        _ => {
            debug_assert_eq!(k, 3, "blocks above three coordinates use the structured form");
            // Cofactor C_ij = (−1)^(i+j) × the minor without row i and column j.
            let mut cof = vec![arena.zero(); 9];
            for i in 0..3 {
                for j in 0..3 {
                    let rows: Vec<usize> = (0..3).filter(|&r| r != i).collect();
                    let cols: Vec<usize> = (0..3).filter(|&c| c != j).collect();
                    let minor = det2(
                        arena,
                        at(rows[0], cols[0]),
                        at(rows[0], cols[1]),
                        at(rows[1], cols[0]),
                        at(rows[1], cols[1]),
                    );
                    cof[i * 3 + j] = if (i + j) % 2 == 0 { minor } else { arena.neg(minor) };
                }
            }
            let expansion: Vec<ExprId> = (0..3).map(|j| arena.mul2(at(0, j), cof[j])).collect();
            let det = arena.add(&expansion);
            let adjugate = (0..9).map(|ij| cof[(ij % 3) * 3 + ij / 3]).collect();
            (adjugate, det)
        }
    };
    let det = arena.simplify(det);
    let det = arena.factor_terms(det);
    let adjugate = adjugate.into_iter().map(|e| readable(arena, e)).collect();
    (adjugate, det)
}

/// H, q'(q, p) and Hamilton's equations with M⁻¹ formed block by block.
fn exact_form(
    system: &mut System,
    momenta: &[SymbolId],
    mass: &[ExprId],
    offset: &[ExprId],
    effective_potential: ExprId,
    blocks: &[Vec<usize>],
) -> ExactHamiltonian {
    let n = system.n_coords();
    let model = &mut system.model;
    let ar = &mut model.arena;
    let half = ar.num(Number::ratio(1, 2));
    // w = p − b.
    let w: Vec<ExprId> = (0..n)
        .map(|a| {
            let p = ar.sym(momenta[a]);
            ar.sub(p, offset[a])
        })
        .collect();
    let mut velocities = vec![ar.zero(); n];
    let mut h_terms = vec![effective_potential];
    for block in blocks {
        let k = block.len();
        let sub: Vec<ExprId> =
            block.iter().flat_map(|&a| block.iter().map(move |&b| (a, b))).map(|(a, b)| mass[a * n + b]).collect();
        let (adj, det) = cofactor_inverse(ar, &sub, k);
        let inv_det = ar.powi(det, -1);
        // ½ wᵀ adj w / det, cross terms once with a factor 2.
        let mut quadratic = Vec::with_capacity(k * k);
        for i in 0..k {
            for j in i..k {
                let c = if i == j { ar.one() } else { ar.int(2) };
                quadratic.push(ar.mul(&[c, adj[i * k + j], w[block[i]], w[block[j]]]));
            }
        }
        let numerator = ar.add(&quadratic);
        h_terms.push(ar.mul(&[half, numerator, inv_det]));
        for i in 0..k {
            let row: Vec<ExprId> = (0..k).map(|j| ar.mul2(adj[i * k + j], w[block[j]])).collect();
            let sum = ar.add(&row);
            velocities[block[i]] = ar.mul2(sum, inv_det);
        }
    }
    let h = ar.add(&h_terms);

    let to_momenta: HashMap<SymbolId, ExprId> =
        model.coords.iter().zip(&velocities).map(|(c, &v)| (c.velocity, v)).collect();
    let mut coordinate_rates = Vec::with_capacity(n);
    let mut momentum_rates = Vec::with_capacity(n);
    for a in 0..n {
        // ∂H/∂p_a equals the cofactor form of q_a' identically (M⁻¹ is
        // symmetric); the shorter of the two is kept.
        let dh_dp = model.arena.diff(h, momenta[a]);
        let dh_dp = readable(&mut model.arena, dh_dp);
        let shorter = if model.arena.to_text(velocities[a]).len() < model.arena.to_text(dh_dp).len() {
            velocities[a]
        } else {
            dh_dp
        };
        coordinate_rates.push(shorter);
        let q = model.coords[a].q;
        let dh_dq = model.arena.diff(h, q);
        let dr = model.arena.diff(model.dissipation, model.coords[a].velocity);
        let generalized = model.arena.sub(model.forces[a], dr);
        let generalized = model.arena.substitute(generalized, &to_momenta);
        let rate = model.arena.sub(generalized, dh_dq);
        momentum_rates.push(readable(&mut model.arena, rate));
    }
    ExactHamiltonian { h, velocities, coordinate_rates, momentum_rates }
}

/// M and b free of q and t.
fn is_separable(system: &mut System, mass: &[ExprId], offset: &[ExprId]) -> bool {
    let model = &mut system.model;
    let mut moving: Vec<SymbolId> = model.coords.iter().map(|c| c.q).collect();
    moving.push(model.time);
    for (k, &e) in mass.iter().chain(offset).enumerate() {
        for &s in &moving {
            let d = model.arena.diff(e, s);
            if !zero(model, d, 40 + k as u64) {
                return false;
            }
        }
    }
    true
}

/// Q_a and ∂R/∂q_a' free of the velocities.
fn forces_velocity_free(system: &mut System) -> bool {
    let model = &mut system.model;
    let vs: Vec<SymbolId> = model.coords.iter().map(|c| c.velocity).collect();
    let mut exprs = model.forces.clone();
    for &v in &vs {
        exprs.push(model.arena.diff(model.dissipation, v));
    }
    for (k, &e) in exprs.iter().enumerate() {
        for &v in &vs {
            let d = model.arena.diff(e, v);
            if !zero(model, d, 60 + k as u64) {
                return false;
            }
        }
    }
    true
}
