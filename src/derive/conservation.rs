//! Conservation facts decided by random evaluation: autonomy (∂L/∂t ≡ 0),
//! cyclic coordinates (∂L/∂q_a ≡ 0), and whether the mass matrix is
//! singular at every state.

use nalgebra::DMatrix;

use crate::model::Model;
use crate::symbolic::identity::{Rng, is_identically_zero};
use crate::symbolic::{ExprArena, ExprId, SymbolId};

use super::error::DeriveError;

/// What is conserved.
pub struct Facts {
    /// ∂L/∂t ≡ 0 and forces do not depend on t.
    pub autonomous: bool,
    /// h is conserved.
    pub energy_conserved: bool,
    /// Cyclic coordinates.
    pub cyclic: Vec<bool>,
}

/// Random values for symbols: parameters positive (lengths, masses), the
/// rest of either sign.
pub(super) fn sampler(model: &Model) -> impl FnMut(SymbolId, &mut Rng) -> f64 + '_ {
    move |s, rng| {
        if model.params.iter().any(|p| p.symbol == s) {
            rng.uniform(0.5, 2.0)
        } else if s == model.time {
            rng.uniform(0.0, 3.0)
        } else {
            rng.uniform(-2.0, 2.0)
        }
    }
}

/// True when `e` vanishes at random states (parameters positive).
pub(super) fn zero(model: &Model, e: ExprId, seed: u64) -> bool {
    let mut rng = Rng::new(seed);
    let mut sample = sampler(model);
    is_identically_zero(&model.arena, e, &mut sample, &mut rng)
}

/// Decides autonomy, energy conservation and cyclic coordinates.
pub fn facts(model: &mut Model) -> Facts {
    let l = model.lagrangian;
    let dl_dt = model.arena.diff(l, model.time);
    let forces_zero = model.forces.iter().all(|&q| zero(model, q, 7)) && zero(model, model.dissipation, 8);
    let time = model.time;
    let force_rates: Vec<ExprId> = model.forces.clone().into_iter().map(|q| model.arena.diff(q, time)).collect();
    let forces_timeless = force_rates.iter().all(|&d| zero(model, d, 9));
    let autonomous = zero(model, dl_dt, 1) && forces_timeless;
    let mut cyclic = Vec::with_capacity(model.coords.len());
    for a in 0..model.coords.len() {
        let q = model.coords[a].q;
        let d = model.arena.diff(l, q);
        let dr = model.arena.diff(model.dissipation, q);
        cyclic.push(zero(model, d, 2 + a as u64) && zero(model, model.forces[a], 3) && zero(model, dr, 4));
    }
    Facts { autonomous, energy_conserved: autonomous && forces_zero, cyclic }
}

/// Fails when M is singular at every sampled state, naming the
/// coordinates in its null space.
pub fn check_mass_matrix(model: &Model, mass: &[ExprId]) -> Result<(), DeriveError> {
    let n = model.coords.len();
    if n == 0 {
        return Ok(());
    }
    let mut rng = Rng::new(42);
    let mut sample = sampler(model);
    let mut null_vector: Option<Vec<f64>> = None;
    for _ in 0..4 {
        let m = evaluate_matrix(&model.arena, mass, n, &mut |s| sample(s, &mut rng));
        if m.iter().any(|x| !x.is_finite()) {
            return Ok(());
        }
        let svd = m.svd(false, true);
        let sv = &svd.singular_values;
        let (imax, imin) = (sv.imax(), sv.imin());
        if sv[imin] > 1e-10 * sv[imax].max(1e-300) {
            return Ok(());
        }
        if let Some(vt) = &svd.v_t {
            null_vector = Some(vt.row(imin).iter().copied().collect());
        }
    }
    if model.is_path() && homogeneous_of_degree_one(model) {
        return Err(DeriveError::ReparametrizationInvariant {
            independent: model.independent().to_string(),
            coords: model.coords.iter().map(|c| c.name.clone()).collect(),
            span: model.lagrangian_span,
        });
    }
    let v = null_vector.unwrap_or_else(|| vec![1.0; n]);
    let vmax = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let coords: Vec<String> =
        model.coords.iter().zip(&v).filter(|(_, x)| x.abs() > 1e-6 * vmax).map(|(c, _)| c.name.clone()).collect();
    let detail = if coords.len() == 1 {
        format!("`{}` has no kinetic energy", coords[0])
    } else {
        let list: Vec<String> = coords.iter().map(|c| format!("`{c}'`")).collect();
        format!("the velocities {} appear only in a combination", list.join(", "))
    };
    Err(DeriveError::SingularMassMatrix { detail, coords, span: model.lagrangian_span })
}

/// Whether L(q, λ q', t) = λ L(q, q', t) at random states for λ = 1.7: an
/// integrand that a reparametrization of the path leaves unchanged.
fn homogeneous_of_degree_one(model: &Model) -> bool {
    let mut rng = Rng::new(5);
    let mut sample = sampler(model);
    let lambda = 1.7;
    let velocities: Vec<SymbolId> = model.coords.iter().map(|c| c.velocity).collect();
    (0..4).all(|_| {
        let mut values = std::collections::HashMap::new();
        let mut value = |s: SymbolId| *values.entry(s).or_insert_with(|| sample(s, &mut rng));
        let plain = crate::symbolic::eval::eval(&model.arena, model.lagrangian, &mut value);
        let scaled = crate::symbolic::eval::eval(&model.arena, model.lagrangian, &mut |s| {
            let v = value(s);
            if velocities.contains(&s) { lambda * v } else { v }
        });
        plain.is_finite() && (scaled - lambda * plain).abs() <= 1e-9 * (1.0 + scaled.abs())
    })
}

fn evaluate_matrix(
    arena: &ExprArena,
    entries: &[ExprId],
    n: usize,
    value_of: &mut dyn FnMut(SymbolId) -> f64,
) -> DMatrix<f64> {
    let mut cache = std::collections::HashMap::new();
    let values =
        crate::symbolic::eval::eval_many(arena, entries, &mut |s| *cache.entry(s).or_insert_with(|| value_of(s)));
    DMatrix::from_row_slice(n, n, &values)
}

/// Whether Störmer–Verlet applies to the equations of motion: M constant
/// (free of q, q' and t) and F free of the velocities and t. Decided by
/// random evaluation in a scratch arena; the system is not changed.
pub fn separable(system: &super::System) -> bool {
    let model = &system.model;
    let mut arena = model.arena.scratch();
    let mut moving: Vec<SymbolId> = model.coords.iter().flat_map(|c| [c.q, c.velocity]).collect();
    moving.push(model.time);
    let velocities: Vec<SymbolId> = model.coords.iter().map(|c| c.velocity).collect();
    let mut rng = Rng::new(3);
    let mut vanishes = |arena: &mut ExprArena, e, s| {
        let d = arena.diff(e, s);
        is_identically_zero(arena, d, &mut |_, r| r.uniform(-2.0, 2.0), &mut rng)
    };
    let mass_constant = system.mass_matrix.iter().all(|&m| moving.iter().all(|&s| vanishes(&mut arena, m, s)));
    mass_constant && system.forcing.iter().all(|&f| velocities.iter().all(|&s| vanishes(&mut arena, f, s)))
}

/// What makes a non-autonomous system depend on time: L, else the first
/// constraint that moves with t (by index), else a force. `None` for an
/// autonomous system.
pub fn time_dependence(system: &super::System) -> Option<TimeDependent> {
    if system.autonomous {
        return None;
    }
    let model = &system.model;
    let mut arena = model.arena.scratch();
    let mut rng = Rng::new(17);
    let rate = arena.diff(model.lagrangian, model.time);
    if !is_identically_zero(&arena, rate, &mut |_, r| r.uniform(0.5, 2.0), &mut rng) {
        return Some(TimeDependent::Lagrangian);
    }
    for (k, c) in system.constraints.iter().enumerate() {
        let rate = arena.diff(c.function, model.time);
        if !is_identically_zero(&arena, rate, &mut |_, r| r.uniform(0.5, 2.0), &mut rng) {
            return Some(TimeDependent::Constraint(k));
        }
    }
    Some(TimeDependent::Force)
}

/// What in a model depends on time explicitly.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimeDependent {
    /// L depends on t.
    Lagrangian,
    /// Constraint `k` moves with t.
    Constraint(usize),
    /// A generalized force depends on t.
    Force,
}

/// What the energy function h of a model is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EnergyForm {
    /// The energy: h = T + V (this expression, in the arena given), as for
    /// T quadratic in the velocities (particles and bodies on fixed constraints).
    TPlusV(ExprId),
    /// The Jacobi integral T₂ − T₀ + V: T has parts T₁ and T₀ (a prescribed
    /// motion, a rotating frame), so h is not T + V.
    Jacobi,
    /// Only h is known: the model gives L alone, or is a path `along x`.
    EnergyFunction,
}

/// Which [`EnergyForm`] the energy function `energy` of `model` has (T + V
/// built in `arena`).
pub fn energy_form(model: &Model, energy: ExprId, arena: &mut ExprArena) -> EnergyForm {
    let (Some(kinetic), Some(potential)) = (model.kinetic, model.potential) else { return EnergyForm::EnergyFunction };
    if model.is_path() {
        return EnergyForm::EnergyFunction;
    }
    let total = arena.add2(kinetic, potential);
    let difference = arena.sub(energy, total);
    let mut rng = Rng::new(0x0e1e_4617);
    if is_identically_zero(arena, difference, &mut |_, rng| rng.uniform(-2.0, 2.0), &mut rng) {
        EnergyForm::TPlusV(total)
    } else {
        EnergyForm::Jacobi
    }
}
