//! The potential along one coordinate, as `plot potential` draws it: which
//! potential a model has ([`static_potential`]: V, V − T₀ in a frame turned
//! at a given rate, or −L at rest), the effective potential of a
//! Routh-reduced system ([`effective_potential`]), and the curve sampled
//! along a coordinate with its stationary points ([`sample_along`]).
//!
//! Stationary points are the sign changes of ∂V/∂q between samples, refined
//! by bisection; a sign change through a pole (where ∂V/∂q passes through
//! infinity, as the effective potential does where M_cc vanishes) is not
//! one. A minimum is stable along this coordinate, a maximum unstable.
//! Non-finite samples are left out of the curve, which is broken there.

use std::collections::HashMap;

use crate::derive::{StateValues, System, Valuation};
use crate::model::Model;
use crate::numeric::roots::bisect;
use crate::symbolic::identity::{Rng, is_identically_zero};
use crate::symbolic::{ExprArena, ExprId};

/// Samples along a coordinate (for potentials and the equilibria of phase portraits).
pub const LINE_SAMPLES: usize = 801;

/// Which potential is drawn along a coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PotentialKind {
    /// The potential energy V.
    Potential,
    /// V − T₀ = −L at rest, when the kinetic energy has a part T₀ without
    /// velocities (the centrifugal potential of a frame turned at a given
    /// rate, as for the bead on a spinning hoop): its stationary points are
    /// the equilibria.
    RotatingFrame,
    /// −L at zero velocities, for a model that gives L directly.
    LagrangianAtRest,
    /// The effective potential V_eff = −R at rest of the Routh-reduced system.
    Effective,
}

impl PotentialKind {
    /// The potential's symbol, as plots label it: `V`, `V − T₀`, `−L at rest`, `V_eff`.
    pub fn symbol(self) -> &'static str {
        match self {
            PotentialKind::Potential => "V",
            PotentialKind::RotatingFrame => "V − T₀",
            PotentialKind::LagrangianAtRest => "−L at rest",
            PotentialKind::Effective => "V_eff",
        }
    }
}

/// What a stationary point is along the coordinate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StationaryKind {
    /// A minimum: stable along this coordinate.
    Minimum,
    /// A maximum: unstable along this coordinate.
    Maximum,
    /// Flat without a sign change of the slope (an inflection).
    Inflection,
}

/// A stationary point of a potential along one coordinate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StationaryPoint {
    /// Where it is.
    pub q: f64,
    /// The potential there.
    pub value: f64,
    /// Minimum, maximum or inflection.
    pub kind: StationaryKind,
}

/// A potential sampled along a coordinate.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledPotential {
    /// The curve as polylines of (q, value), broken where the value is not finite.
    pub pieces: Vec<Vec<(f64, f64)>>,
    /// The stationary points, in increasing q.
    pub stationary: Vec<StationaryPoint>,
}

/// The potential of a model without cyclic coordinates, in `arena` (a
/// scratch over the model's): V, or V − T₀ when that differs from V, or −L
/// at rest when the model gives L directly.
pub fn static_potential(model: &Model, arena: &mut ExprArena) -> (ExprId, PotentialKind) {
    let at_rest = minus_at_rest(model, arena, model.lagrangian);
    match (model.potential, model.kinetic) {
        (Some(v), _) if differs(arena, v, at_rest) => (at_rest, PotentialKind::RotatingFrame),
        (Some(v), _) => (v, PotentialKind::Potential),
        (None, Some(_)) => (arena.zero(), PotentialKind::Potential),
        (None, None) => (at_rest, PotentialKind::LagrangianAtRest),
    }
}

/// The effective potential −R at rest of a Routh-reduced system (whose
/// Lagrangian is the Routhian R), in `arena` (a scratch over its model's).
pub fn effective_potential(reduced: &System, arena: &mut ExprArena) -> ExprId {
    minus_at_rest(&reduced.model, arena, reduced.model.lagrangian)
}

/// Samples `v` along coordinate `c` of `system` over `range`, the other
/// coordinates (and velocities, and t) as in `state` = (q, q'): the finite
/// pieces of the curve and its stationary points; `None` when `v` is
/// nowhere finite there.
pub fn sample_along(
    system: &System,
    arena: &mut ExprArena,
    v: ExprId,
    c: usize,
    state: &[f64],
    params: &[f64],
    (lo, hi): (f64, f64),
) -> Option<SampledPotential> {
    let q_symbol = system.model.coords[c].q;
    let dv = arena.diff(v, q_symbol);
    let d2v = arena.diff(dv, q_symbol);
    let valuation = Valuation::of(system);
    let n = state.len() / 2;
    let mut state = state.to_vec();
    let arena = &*arena;
    let mut at = |e: ExprId, q: f64| {
        state[c] = q;
        let values = StateValues { t: 0.0, params, q: &state[..n], v: &state[n..], acc: None, multipliers: None };
        valuation.eval(arena, e, &values)
    };
    let qs: Vec<f64> = (0..LINE_SAMPLES).map(|k| lo + (hi - lo) * k as f64 / (LINE_SAMPLES - 1) as f64).collect();
    let vs: Vec<f64> = qs.iter().map(|&q| at(v, q)).collect();
    if vs.iter().all(|v| !v.is_finite()) {
        return None;
    }
    let mut pieces: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut broken = true;
    for (&q, &value) in qs.iter().zip(&vs) {
        if !value.is_finite() {
            broken = true;
            continue;
        }
        if broken {
            pieces.push(Vec::new());
            broken = false;
        }
        if let Some(piece) = pieces.last_mut() {
            piece.push((q, value));
        }
    }
    let ds: Vec<f64> = qs.iter().map(|&q| at(dv, q)).collect();
    let mut slopes: Vec<f64> = ds.iter().map(|d| d.abs()).filter(|d| d.is_finite()).collect();
    slopes.sort_by(f64::total_cmp);
    let slope_scale = slopes.get(slopes.len() / 2).copied().unwrap_or(0.0);
    let mut stationary = Vec::new();
    let mut zeros = 0;
    for k in 0..LINE_SAMPLES - 1 {
        let (a, b) = (ds[k], ds[k + 1]);
        let (q, kind) = if a == 0.0 {
            zeros += 1;
            let left = if k > 0 { ds[k - 1] } else { f64::NAN };
            let curvature = at(d2v, qs[k]);
            (qs[k], classify(left, b, curvature))
        } else if a * b < 0.0 {
            let root = bisect(&mut |q| at(dv, q), qs[k], qs[k + 1]);
            // Through a pole ∂V/∂q changes sign via infinity: it does not shrink as
            // bisection closes in, and is not small on the scale of the curve's slopes.
            let slope = at(dv, root).abs();
            if !(slope < 1e-3 * a.abs().min(b.abs()) || slope <= 1e-6 * slope_scale) {
                continue;
            }
            (root, if a < 0.0 { StationaryKind::Minimum } else { StationaryKind::Maximum })
        } else {
            continue;
        };
        let value = at(v, q);
        if value.is_finite() {
            stationary.push(StationaryPoint { q, value, kind });
        }
    }
    if zeros > 10 {
        // ∂V/∂q vanishes on a whole stretch: no isolated stationary points to mark.
        stationary.clear();
    }
    Some(SampledPotential { pieces, stationary })
}

/// The kind of a stationary point at a sample where ∂V/∂q is exactly 0,
/// from the slopes at the neighbouring samples, or else the curvature.
fn classify(left: f64, right: f64, curvature: f64) -> StationaryKind {
    let usable = |s: f64| s.is_finite() && s != 0.0;
    if usable(left) && usable(right) {
        return match (left < 0.0, right < 0.0) {
            (true, false) => StationaryKind::Minimum,
            (false, true) => StationaryKind::Maximum,
            _ => StationaryKind::Inflection,
        };
    }
    if curvature > 0.0 {
        StationaryKind::Minimum
    } else if curvature < 0.0 {
        StationaryKind::Maximum
    } else {
        StationaryKind::Inflection
    }
}

/// Whether `a` and `b` differ somewhere (decided by random evaluation).
fn differs(arena: &mut ExprArena, a: ExprId, b: ExprId) -> bool {
    let difference = arena.sub(a, b);
    let mut rng = Rng::new(31);
    !is_identically_zero(arena, difference, &mut |_, r| r.uniform(0.5, 2.0), &mut rng)
}

/// −e at zero velocities: −L at rest, or −R at rest (the effective potential).
fn minus_at_rest(model: &Model, arena: &mut ExprArena, e: ExprId) -> ExprId {
    let zero = arena.zero();
    let rest: HashMap<_, _> = model.coords.iter().map(|co| (co.velocity, zero)).collect();
    let e = arena.substitute(e, &rest);
    arena.neg(e)
}
