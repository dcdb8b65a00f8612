//! Steady motions (relative equilibria) by Routh reduction.
//!
//! A coordinate q_c is cyclic when L does not depend on it and nothing acts
//! on it; its momentum p_c = ∂L/∂q_c' is then conserved. Holding every
//! cyclic momentum at a value, the motion of the other coordinates r obeys
//! Lagrange's equations of the **Routhian**
//!
//! R(r, r') = L − Σ_c p_c q_c',
//!
//! with the cyclic velocities q_c' eliminated by solving p_c = ∂L/∂q_c' for
//! them. For a Lagrangian quadratic in the velocities p_c is linear in the
//! q_c': p_c = p_c⁰ + Σ_d M_cd q_d' with p_c⁰ the momentum at q_c' = 0, so
//! q_c' = M_cc⁻¹ (p − p⁰), solved symbolically here. An equilibrium of the
//! reduced system (r constant) is a steady motion of the full one: r fixed,
//! each cyclic coordinate turning at the constant rate q_c' (the conical
//! pendulum, a circular orbit). Its stability and frequencies are those of
//! the reduced system.
//!
//! The reduced system is an ordinary derived [`System`] (the model with the
//! cyclic coordinates removed and L replaced by R), so its mass matrix and
//! forcing, gyroscopic terms included, come from the same derivation as any
//! model's. The held momenta enter R as numbers, so a momentum of exactly 0
//! cancels exactly (the spherical pendulum with p_φ = 0 reduces to the
//! plane pendulum, with no 0/0 at the pole).

use std::collections::HashMap;

use crate::derive::{DeriveError, StateValues, System, Valuation};
use crate::symbolic::identity::{Rng, is_identically_zero};
use crate::symbolic::{ExprArena, ExprId, Number, SymbolId};

/// A model reduced by its cyclic coordinates, with their momenta held fixed.
#[derive(Clone, Debug)]
pub struct Reduction {
    /// The reduced system over the kept coordinates (its Lagrangian is the
    /// Routhian); `None` when every coordinate is cyclic (the steady motion
    /// is then uniform motion of all of them).
    pub system: Option<System>,
    /// Indices (in the full model) of the coordinates kept, in order.
    pub kept: Vec<usize>,
    /// Indices (in the full model) of the cyclic coordinates reduced away, in order.
    pub cyclic: Vec<usize>,
    /// The momentum held for each cyclic coordinate, in the order of `cyclic`.
    pub momenta: Vec<f64>,
    /// The arena holding `velocities` when there is no reduced system (whose arena holds them otherwise).
    arena: Option<ExprArena>,
    /// Each cyclic velocity q_c' as an expression of the kept coordinates, their
    /// velocities, the parameters and t.
    velocities: Vec<ExprId>,
    /// The symbols the velocity expressions read: kept q, kept q', parameters, t.
    inputs: VelocityInputs,
}

/// The symbols the cyclic-velocity expressions depend on.
#[derive(Clone, Debug)]
struct VelocityInputs {
    /// Kept coordinates.
    q: Vec<SymbolId>,
    /// Kept velocities.
    velocity: Vec<SymbolId>,
    /// Parameters, in declaration order.
    params: Vec<SymbolId>,
    /// Time.
    time: SymbolId,
}

/// Why a model cannot be reduced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReductionError {
    /// The cyclic momenta are not linear in the cyclic velocities.
    #[error("the momentum of the cyclic coordinate `{coord}` is not linear in the cyclic velocities")]
    NotLinear {
        /// The coordinate.
        coord: String,
    },
    /// The cyclic block of the mass matrix is singular at every state.
    #[error("the cyclic velocities cannot be solved for: their block of the mass matrix is singular")]
    Singular,
    /// The reduced system cannot be derived.
    #[error(transparent)]
    Derive(#[from] DeriveError),
}

/// The coordinates that can be reduced away: cyclic (∂L/∂q_c ≡ 0, no force
/// on q_c), with no dissipation through q_c', and with no force or
/// dissipation anywhere depending on q_c (so that the reduced system does
/// not depend on it). Decided by random evaluation. None when the model has
/// constraints.
pub fn reducible_coordinates(system: &System) -> Vec<usize> {
    let model = &system.model;
    if system.n_constraints() > 0 {
        // The reduced system would lose the constraints; a constrained model is
        // analyzed on its constraint manifold instead.
        return Vec::new();
    }
    let candidates: Vec<usize> = (0..model.coords.len()).filter(|&c| system.cyclic[c]).collect();
    if candidates.is_empty() {
        return Vec::new();
    }
    let mut arena = model.arena.clone();
    let params: Vec<SymbolId> = model.params.iter().map(|p| p.symbol).collect();
    let mut result = Vec::new();
    for c in candidates {
        let coord = &model.coords[c];
        let mut rates: Vec<ExprId> = model.forces.iter().map(|&f| arena.diff(f, coord.q)).collect();
        rates.push(arena.diff(model.dissipation, coord.q));
        rates.push(arena.diff(model.dissipation, coord.velocity));
        if rates.iter().all(|&e| vanishes(&arena, e, &params, 11 + c as u64)) {
            result.push(c);
        }
    }
    result
}

/// Reduces `system` by the coordinates `cyclic` (indices, from
/// [`reducible_coordinates`]) with their momenta held at `momenta`.
///
/// # Errors
///
/// [`ReductionError::NotLinear`] when a cyclic momentum is not linear in the
/// cyclic velocities (a Lagrangian not quadratic in them),
/// [`ReductionError::Singular`] when they cannot be solved for, and
/// [`ReductionError::Derive`] when the reduced system has no equations of
/// motion.
pub fn reduce(system: &System, cyclic: &[usize], momenta: &[f64]) -> Result<Reduction, ReductionError> {
    let mut model = system.model.clone();
    let n = model.coords.len();
    let kept: Vec<usize> = (0..n).filter(|a| !cyclic.contains(a)).collect();
    let params: Vec<SymbolId> = model.params.iter().map(|p| p.symbol).collect();
    let cyclic_velocities: Vec<SymbolId> = cyclic.iter().map(|&c| model.coords[c].velocity).collect();
    let arena = &mut model.arena;

    // p_c = p_c⁰ + Σ_d M_cd q_d' over the cyclic block, checked to be linear.
    let block: Vec<Vec<ExprId>> = cyclic.iter().map(|&c| cyclic.iter().map(|&d| system.mass(c, d)).collect()).collect();
    for (i, row) in block.iter().enumerate() {
        for &entry in row {
            for &v in &cyclic_velocities {
                let rate = arena.diff(entry, v);
                if !vanishes(arena, rate, &params, 31 + i as u64) {
                    return Err(ReductionError::NotLinear { coord: model.coords[cyclic[i]].name.clone() });
                }
            }
        }
    }
    let zero = arena.zero();
    let cyclic_at_rest: HashMap<SymbolId, ExprId> = cyclic_velocities.iter().map(|&v| (v, zero)).collect();
    let rhs: Vec<ExprId> = cyclic
        .iter()
        .zip(momenta)
        .map(|(&c, &p)| {
            let p0 = arena.substitute(system.momenta[c], &cyclic_at_rest);
            let held = arena.num(Number::float(p));
            arena.sub(held, p0)
        })
        .collect();
    let velocities = solve_linear(arena, block, rhs, &params).ok_or(ReductionError::Singular)?;

    // R = L − Σ p_c q_c', then the cyclic velocities eliminated everywhere. The cyclic
    // coordinates themselves may still appear as written (sin²φ + cos²φ) although
    // nothing depends on them, so they are set to 0.
    let cyclic_positions: HashMap<SymbolId, ExprId> = cyclic.iter().map(|&c| (model.coords[c].q, zero)).collect();
    let velocities: Vec<ExprId> = velocities.iter().map(|&v| arena.substitute(v, &cyclic_positions)).collect();
    let mut elimination: HashMap<SymbolId, ExprId> =
        cyclic_velocities.iter().copied().zip(velocities.iter().copied()).collect();
    elimination.extend(cyclic_positions);
    let mut terms = vec![model.lagrangian];
    for (&v, &p) in cyclic_velocities.iter().zip(momenta) {
        let held = arena.num(Number::float(p));
        let velocity = arena.sym(v);
        let product = arena.mul2(held, velocity);
        terms.push(arena.neg(product));
    }
    let routhian = arena.add(&terms);
    let routhian = arena.substitute(routhian, &elimination);
    let forces: Vec<ExprId> = kept.iter().map(|&a| arena.substitute(model.forces[a], &elimination)).collect();
    let dissipation = arena.substitute(model.dissipation, &elimination);

    let inputs = VelocityInputs {
        q: kept.iter().map(|&a| model.coords[a].q).collect(),
        velocity: kept.iter().map(|&a| model.coords[a].velocity).collect(),
        params,
        time: model.time,
    };
    if kept.is_empty() {
        return Ok(Reduction {
            system: None,
            kept,
            cyclic: cyclic.to_vec(),
            momenta: momenta.to_vec(),
            arena: Some(model.arena),
            velocities,
            inputs,
        });
    }
    model.coords = kept.iter().map(|&a| model.coords[a].clone()).collect();
    model.init = kept.iter().map(|&a| model.init[a].clone()).collect();
    model.forces = forces;
    model.dissipation = dissipation;
    model.lagrangian = routhian;
    model.kinetic = None;
    model.potential = None;
    let reduced = System::derive(model)?;
    Ok(Reduction {
        arena: None,
        system: Some(reduced),
        kept,
        cyclic: cyclic.to_vec(),
        momenta: momenta.to_vec(),
        velocities,
        inputs,
    })
}

impl Reduction {
    /// The cyclic velocities q_c' (in the order of `cyclic`) at rest in the
    /// reduced coordinates `q` (kept order), with parameter values `params`.
    pub fn velocities_at(&self, q: &[f64], params: &[f64]) -> Vec<f64> {
        let inputs = &self.inputs;
        let Some(arena) = self.system.as_ref().map(|s| &s.model.arena).or(self.arena.as_ref()) else {
            return vec![f64::NAN; self.velocities.len()];
        };
        crate::symbolic::eval::eval_many(arena, &self.velocities, &mut |s| {
            if let Some(i) = inputs.q.iter().position(|&x| x == s) {
                return q.get(i).copied().unwrap_or(f64::NAN);
            }
            if inputs.velocity.contains(&s) || s == inputs.time {
                return 0.0;
            }
            inputs.params.iter().position(|&x| x == s).and_then(|i| params.get(i).copied()).unwrap_or(f64::NAN)
        })
    }
}

impl Reduction {
    /// Whether a steady motion of the reduced system at `kept_q`, with cyclic
    /// velocities `velocities`, carries the held momenta in the full
    /// `system` (the one reduced). It does not where the coordinates are
    /// singular (z-x-z Euler angles at θ = 0, where φ and ψ turn about one
    /// axis): the cyclic velocities are then not determined by the momenta,
    /// and what the reduction gives for them does not reproduce them.
    pub fn carries_momenta(&self, system: &System, params: &[f64], kept_q: &[f64], velocities: &[f64]) -> bool {
        let n = system.n_coords();
        let (mut q, mut v) = (vec![0.0; n], vec![0.0; n]);
        for (&a, &x) in self.kept.iter().zip(kept_q) {
            q[a] = x;
        }
        for (&c, &w) in self.cyclic.iter().zip(velocities) {
            v[c] = w;
        }
        let valuation = Valuation::of(system);
        let at = StateValues { t: 0.0, params, q: &q, v: &v, acc: None, multipliers: None };
        let largest = self.momenta.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        self.cyclic.iter().zip(&self.momenta).all(|(&c, &held)| {
            let p = valuation.eval(&system.model.arena, system.momenta[c], &at);
            let size = held.abs().max(largest);
            p.is_finite() && (p - held).abs() <= MOMENTUM_TOLERANCE * size.max(f64::MIN_POSITIVE)
        })
    }
}

impl Reduction {
    /// Whether the kept coordinates `kept_q` are a coordinate singularity of
    /// the full model: there the block M_cc of the mass matrix that turns the
    /// cyclic velocities into momenta is singular (to [`SINGULAR_RATIO`] of its
    /// size), so the cyclic velocities of a "steady motion" are arbitrary or
    /// without bound (z-x-z Euler angles at θ = 0, where φ and ψ turn about
    /// the same axis) and it is no motion at all.
    pub fn at_singularity(&self, system: &System, params: &[f64], kept_q: &[f64]) -> bool {
        let n = system.n_coords();
        let mut q = vec![0.0; n];
        for (&a, &x) in self.kept.iter().zip(kept_q) {
            q[a] = x;
        }
        let v = vec![0.0; n];
        let valuation = Valuation::of(system);
        let at = StateValues { t: 0.0, params, q: &q, v: &v, acc: None, multipliers: None };
        let k = self.cyclic.len();
        let block = nalgebra::DMatrix::from_fn(k, k, |i, j| {
            valuation.eval(&system.model.arena, system.mass_matrix[self.cyclic[i] * n + self.cyclic[j]], &at)
        });
        if block.iter().any(|x| !x.is_finite()) {
            return true;
        }
        let eigenvalues = nalgebra::SymmetricEigen::new(block).eigenvalues;
        let largest = eigenvalues.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let smallest = eigenvalues.iter().fold(f64::INFINITY, |m, x| m.min(x.abs()));
        largest > 0.0 && smallest <= SINGULAR_RATIO * largest
    }
}

/// The ratio of the smallest to the largest eigenvalue of the cyclic block of
/// the mass matrix below which it counts as singular (a coordinate singularity).
pub const SINGULAR_RATIO: f64 = 1e-12;

/// The relative mismatch of a held momentum above which a steady motion does not carry it.
const MOMENTUM_TOLERANCE: f64 = 1e-6;

/// Whether `e` vanishes identically (random evaluation, parameters positive).
fn vanishes(arena: &ExprArena, e: ExprId, params: &[SymbolId], seed: u64) -> bool {
    let mut rng = Rng::new(seed);
    let mut sample =
        |s: SymbolId, rng: &mut Rng| if params.contains(&s) { rng.uniform(0.5, 2.0) } else { rng.uniform(-2.0, 2.0) };
    is_identically_zero(arena, e, &mut sample, &mut rng)
}

/// Solves A x = b symbolically by Gaussian elimination, pivoting on the first
/// entry of the column that does not vanish identically; `None` when A is
/// singular at every state.
fn solve_linear(
    arena: &mut ExprArena,
    mut a: Vec<Vec<ExprId>>,
    mut b: Vec<ExprId>,
    params: &[SymbolId],
) -> Option<Vec<ExprId>> {
    let k = b.len();
    for column in 0..k {
        let pivot = (column..k).find(|&row| !vanishes(arena, a[row][column], params, 41 + column as u64))?;
        a.swap(column, pivot);
        b.swap(column, pivot);
        for row in column + 1..k {
            if arena.is_zero(a[row][column]) {
                continue;
            }
            let factor = arena.div(a[row][column], a[column][column]);
            for j in column..k {
                let scaled = arena.mul2(factor, a[column][j]);
                a[row][j] = arena.sub(a[row][j], scaled);
            }
            let scaled = arena.mul2(factor, b[column]);
            b[row] = arena.sub(b[row], scaled);
        }
    }
    let mut x = vec![arena.zero(); k];
    for row in (0..k).rev() {
        let mut terms = vec![b[row]];
        for j in row + 1..k {
            let product = arena.mul2(a[row][j], x[j]);
            terms.push(arena.neg(product));
        }
        let numerator = arena.add(&terms);
        x[row] = arena.div(numerator, a[row][row]);
    }
    Some(x)
}
