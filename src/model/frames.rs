//! Moving reference frames (SPEC §10): `frame NAME rotating w about AXIS
//! [at POINT]` and `frame NAME accelerating R`, and particles placed `in`
//! them.
//!
//! A particle `in` a frame has its position r written in the frame's
//! coordinates (its axes are the inertial ones at t = 0), measured from the
//! frame's origin. T is built in the inertial frame, in the frame's
//! components, where it needs no rotation matrix at all:
//! - rotating at ω = w n̂ about the fixed point P: v = r' + ω × r, so
//!   T = ½ m |r' + ω × r|² (w may depend on t);
//! - accelerating, the origin at R(t): v = R' + r'.
//!
//! A uniform `gravity G` (inertial) acts on the inertial position: along
//! the axis of a rotating frame it is G in the frame too; across the axis,
//! the frame must turn at a constant rate w, by the angle w t, and G turns
//! back by it. `gravity G in F` is a field fixed in F (the Earth's, in a
//! laboratory on it), in F's coordinates.
//!
//! [`Frame::fictitious`] gives the generalized fictitious forces each
//! frame's motion puts on a particle — centrifugal −m ω×(ω×r), Coriolis
//! −2m ω×r', Euler −m ω'×r, translational −m R'' — each projected on
//! ∂r/∂q_a: together with the real forces they are what m r''·∂r/∂q_a
//! equals in the frame. A body in a frame feels them at its centre, and
//! its turning feels their counterparts (gyroscopic, centrifugal, Euler)
//! from ω + Rᵀ Ω in its kinetic energy.

use crate::symbolic::identity::{Rng, is_identically_zero};
use crate::symbolic::{ExprArena, ExprId, Func, Number, SymbolId};
use crate::syntax::ast::{Expr, FrameMotion};
use crate::syntax::span::Span;

use super::error::ModelError;
use super::lower::Lowerer;
use super::ty::{cross, dot, padded};

/// The index of a frame in [`super::Model::frames`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FrameId(pub usize);

/// A moving reference frame.
#[derive(Clone, Debug)]
pub struct Frame {
    /// Its name.
    pub name: String,
    /// How it moves.
    pub motion: Motion,
    /// The statement that declares it.
    pub span: Span,
}

/// How a frame moves relative to the inertial one.
#[derive(Clone, Debug)]
pub enum Motion {
    /// Turning at the rate `rate` (a function of t and the parameters)
    /// about the fixed unit axis `axis` through the fixed point `origin`.
    Rotating {
        /// w.
        rate: ExprId,
        /// n̂, of unit length.
        axis: [ExprId; 3],
        /// P.
        origin: [ExprId; 3],
    },
    /// Translating, its origin at `origin` (a function of t).
    Accelerating {
        /// R(t).
        origin: [ExprId; 3],
    },
}

/// The kinds of fictitious force, in the order they are listed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fictitious {
    /// −m ω×(ω×r).
    Centrifugal,
    /// −2m ω×r'.
    Coriolis,
    /// −m ω'×r.
    Euler,
    /// −m R''.
    Translational,
}

impl Fictitious {
    /// The force's name.
    pub fn name(self) -> &'static str {
        match self {
            Fictitious::Centrifugal => "centrifugal",
            Fictitious::Coriolis => "Coriolis",
            Fictitious::Euler => "Euler",
            Fictitious::Translational => "translational",
        }
    }
}

/// k v.
fn scaled(arena: &mut ExprArena, k: ExprId, v: &[ExprId; 3]) -> [ExprId; 3] {
    v.map(|c| arena.mul2(k, c))
}

/// a + b.
fn sum(arena: &mut ExprArena, a: &[ExprId; 3], b: &[ExprId; 3]) -> [ExprId; 3] {
    [0, 1, 2].map(|i| arena.add(&[a[i], b[i]]))
}

/// True when `e` vanishes for all values of its symbols (parameters positive).
fn vanishes(arena: &ExprArena, e: ExprId, params: &[SymbolId]) -> bool {
    let mut rng = Rng::new(0x6672_616d_65);
    let mut sample =
        |s: SymbolId, r: &mut Rng| if params.contains(&s) { r.uniform(0.5, 2.0) } else { r.uniform(-2.0, 2.0) };
    is_identically_zero(arena, e, &mut sample, &mut rng)
}

impl Frame {
    /// Lowers a `frame` statement. `moving` are the symbols a frame's motion
    /// may not depend on (coordinates, velocities, accelerations,
    /// multipliers); `time` it may depend on except for its axis and fixed
    /// point; `params` are the parameters (sampled positive when the axis
    /// is tested for zero length).
    pub fn lower(
        lw: &mut Lowerer<'_>,
        name: &str,
        motion: &FrameMotion,
        span: Span,
        moving: &[SymbolId],
        params: &[SymbolId],
    ) -> Result<Frame, ModelError> {
        let time = lw.time;
        let constant =
            |lw: &mut Lowerer<'_>, e: &Expr, what: &str, allow_time: bool| -> Result<Vec<ExprId>, ModelError> {
                let v = lw.lower(e)?.components();
                let time_too = [time];
                let forbidden = moving.iter().chain(if allow_time { &[][..] } else { &time_too[..] });
                for &c in &v {
                    if let Some(&s) = forbidden.clone().find(|&&s| lw.arena.depends_on(c, s)) {
                        return Err(ModelError::NotConstant {
                            what: format!("{what} of frame `{name}`"),
                            name: lw.arena.symbol_name(s).to_string(),
                            span: e.span,
                        });
                    }
                }
                Ok(v)
            };
        let vector = |v: Vec<ExprId>, e: &Expr, what: &str| -> Result<Vec<ExprId>, ModelError> {
            if (2..=3).contains(&v.len()) {
                Ok(v)
            } else {
                Err(ModelError::FrameVector { what: what.to_string(), span: e.span })
            }
        };
        let motion = match motion {
            FrameMotion::Rotating { rate, axis, at } => {
                let w = constant(lw, rate, "the rate", true)?;
                let &[w] = &w[..] else {
                    let found = if w.len() == 2 { super::ty::Ty::Vec2 } else { super::ty::Ty::Vec3 };
                    return Err(ModelError::TypeMismatch {
                        expected: "a scalar rate (the axis comes after `about`)".into(),
                        found,
                        span: rate.span,
                    });
                };
                let a = constant(lw, axis, "the axis", false)?;
                if a.len() != 3 {
                    return Err(ModelError::FrameAxis { span: axis.span, zero: false });
                }
                let length2 = dot(lw.arena, &a, &a);
                if vanishes(lw.arena, length2, params) {
                    return Err(ModelError::FrameAxis { span: axis.span, zero: true });
                }
                let length = lw.arena.sqrt(length2);
                let axis = [a[0], a[1], a[2]].map(|c| lw.arena.div(c, length));
                let origin = match at {
                    None => [lw.arena.zero(); 3],
                    Some(p)
                        if matches!(&p.kind, crate::syntax::ast::ExprKind::Name(n) if n == "origin")
                            && lw.scope.get("origin").is_none() =>
                    {
                        [lw.arena.zero(); 3]
                    }
                    Some(p) => {
                        let v = vector(constant(lw, p, "the fixed point", false)?, p, "the fixed point")?;
                        padded(lw.arena, &v)
                    }
                };
                Motion::Rotating { rate: w, axis, origin }
            }
            FrameMotion::Accelerating(r) => {
                let v = vector(constant(lw, r, "the origin", true)?, r, "the origin")?;
                Motion::Accelerating { origin: padded(lw.arena, &v) }
            }
        };
        Ok(Frame { name: name.to_string(), motion, span })
    }

    /// The frame's angular velocity ω = w n̂ (in its own axes, the same as
    /// the inertial ones for a fixed axis); `None` for a translating frame.
    pub fn angular_velocity(&self, arena: &mut ExprArena) -> Option<[ExprId; 3]> {
        match &self.motion {
            Motion::Rotating { rate, axis, .. } => Some(scaled(arena, *rate, axis)),
            Motion::Accelerating { .. } => None,
        }
    }

    /// The inertial velocity, in the frame's components, of the point at
    /// `r` (frame coordinates): r' + ω × r, or R' + r'.
    pub fn velocity(&self, arena: &mut ExprArena, r: &[ExprId], rates: &[(SymbolId, ExprId)]) -> [ExprId; 3] {
        let r = padded(arena, r);
        let relative = r.map(|c| arena.chain(c, rates));
        match &self.motion {
            Motion::Rotating { rate, axis, .. } => {
                let omega = scaled(arena, *rate, axis);
                let turning = cross(arena, &omega, &r);
                sum(arena, &relative, &turning)
            }
            Motion::Accelerating { origin } => {
                let drift = origin.map(|c| arena.chain(c, rates));
                sum(arena, &drift, &relative)
            }
        }
    }

    /// G · (inertial position) for a uniform inertial field G and the point
    /// at `r` in the frame; `None` when the frame turns across G at a rate
    /// that changes in time (the angle turned is then not known in closed form).
    pub fn field_potential(
        &self,
        arena: &mut ExprArena,
        field: &[ExprId],
        r: &[ExprId],
        time: SymbolId,
        params: &[SymbolId],
    ) -> Option<ExprId> {
        let g = padded(arena, field);
        let r = padded(arena, r);
        match &self.motion {
            Motion::Accelerating { origin } => {
                let position = sum(arena, origin, &r);
                Some(dot(arena, &g, &position))
            }
            Motion::Rotating { rate, axis, origin } => {
                let at_origin = dot(arena, &g, origin);
                let across = cross(arena, axis, &g);
                if across.iter().all(|&c| vanishes(arena, c, params)) {
                    let along = dot(arena, &g, &r);
                    return Some(arena.add(&[at_origin, along]));
                }
                if arena.depends_on(*rate, time) {
                    return None;
                }
                // G seen from the frame turned back by φ = w t (Rodrigues):
                // G cos φ − (n̂ × G) sin φ + n̂ (n̂·G)(1 − cos φ).
                let t = arena.sym(time);
                let phi = arena.mul2(*rate, t);
                let (cos, sin) = (arena.call(Func::Cos, &[phi]), arena.call(Func::Sin, &[phi]));
                let one = arena.one();
                let versine = arena.sub(one, cos);
                let ng = dot(arena, axis, &g);
                let k = arena.mul2(ng, versine);
                let minus_sin = arena.neg(sin);
                let turned = [0, 1, 2].map(|i| {
                    let a = arena.mul2(g[i], cos);
                    let b = arena.mul2(across[i], minus_sin);
                    let c = arena.mul2(axis[i], k);
                    arena.add(&[a, b, c])
                });
                let along = dot(arena, &turned, &r);
                Some(arena.add(&[at_origin, along]))
            }
        }
    }

    /// The fictitious forces on a particle of mass `m` at `r` in the frame,
    /// as vectors in the frame's components (zero ones left out).
    pub fn fictitious(
        &self,
        arena: &mut ExprArena,
        m: ExprId,
        r: &[ExprId],
        rates: &[(SymbolId, ExprId)],
    ) -> Vec<(Fictitious, [ExprId; 3])> {
        let r = padded(arena, r);
        let minus_m = arena.neg(m);
        match &self.motion {
            Motion::Rotating { rate, axis, .. } => {
                let omega = scaled(arena, *rate, axis);
                let spin = cross(arena, &omega, &r);
                let centrifugal = cross(arena, &omega, &spin);
                let relative = r.map(|c| arena.chain(c, rates));
                let coriolis = cross(arena, &omega, &relative);
                let two = arena.num(Number::int(2));
                let minus_2m = arena.mul2(two, minus_m);
                let rate_dot = arena.chain(*rate, rates);
                let omega_dot = scaled(arena, rate_dot, axis);
                let euler = cross(arena, &omega_dot, &r);
                vec![
                    (Fictitious::Centrifugal, scaled(arena, minus_m, &centrifugal)),
                    (Fictitious::Coriolis, scaled(arena, minus_2m, &coriolis)),
                    (Fictitious::Euler, scaled(arena, minus_m, &euler)),
                ]
            }
            Motion::Accelerating { origin } => {
                let velocity = origin.map(|c| arena.chain(c, rates));
                let acceleration = velocity.map(|c| arena.chain(c, rates));
                vec![(Fictitious::Translational, scaled(arena, minus_m, &acceleration))]
            }
        }
    }
}

/// The generalized fictitious forces of a model's frames: for each
/// coordinate a and kind, Σ over the particles in moving frames of
/// F·∂r/∂q_a, and over the bodies in them of the same for a particle of
/// the body's mass at its centre plus the forces on its turning (see
/// `turning_forces`), in `arena` (a layer over the model's), zero ones
/// left out, in coordinate order then the order of [`Fictitious`].
pub fn generalized_fictitious_forces(model: &super::Model, arena: &mut ExprArena) -> Vec<(usize, Fictitious, ExprId)> {
    let rates = super::time_rates(arena, model.time, &model.coords);
    let params: Vec<SymbolId> = model.params.iter().map(|p| p.symbol).collect();
    let mut forces: Vec<(usize, Fictitious, Vec<ExprId>)> = Vec::new();
    let mut add =
        |a: usize, kind: Fictitious, q: ExprId| match forces.iter_mut().find(|(b, k, _)| *b == a && *k == kind) {
            Some((_, _, terms)) => terms.push(q),
            None => forces.push((a, kind, vec![q])),
        };
    let points = model.points.iter().filter_map(|p| Some((p.frame?, p.mass, &p.position)));
    let centres = model.bodies.iter().filter_map(|b| Some((b.frame?, b.mass, &b.centre)));
    for (frame, mass, position) in points.chain(centres) {
        let r = padded(arena, position);
        for (kind, force) in model.frames[frame.0].fictitious(arena, mass, &r, &rates) {
            for (a, coord) in model.coords.iter().enumerate() {
                let dr: Vec<ExprId> = r.iter().map(|&c| arena.diff(c, coord.q)).collect();
                add(a, kind, dot(arena, &force, &dr));
            }
        }
    }
    for body in &model.bodies {
        let Some(frame) = body.frame else { continue };
        let Motion::Rotating { rate, axis, .. } = &model.frames[frame.0].motion else { continue };
        for (a, kind, q) in turning_forces(arena, body, *rate, axis, &model.coords, &rates) {
            add(a, kind, q);
        }
    }
    forces.sort_by_key(|(a, kind, _)| (*a, *kind as usize));
    let mut nonzero = Vec::with_capacity(forces.len());
    for (a, kind, terms) in forces {
        let q = arena.add(&terms);
        if !vanishes(arena, q, &params) {
            nonzero.push((a, kind, q));
        }
    }
    nonzero
}

/// The generalized fictitious forces on the turning of a body in a frame
/// turning at Ω = w n̂, per coordinate. With ω the body's angular velocity
/// relative to the frame and n̂ in body axes, its kinetic energy of turning
/// is that in the frame plus K + C, K = w ω·I n̂ and C = ½ w² n̂·I n̂, and
/// the forces are what K and C add to the equations of motion, moved to
/// the other side, −(d/dt ∂/∂q_a' − ∂/∂q_a)(K + C):
/// - Coriolis (gyroscopic) −w (d/dt ∂K̂/∂q_a' − ∂K̂/∂q_a), K̂ = ω·I n̂,
///   from the cross term with the rate held;
/// - Euler −w' ∂K̂/∂q_a', from the change of the rate;
/// - centrifugal ∂C/∂q_a.
///
/// In space axes these are the torques −Ω×(Jω) − ω×(JΩ) + J(ω×Ω), −JΩ'
/// and −Ω×(JΩ) (J the tensor in the frame's axes) projected on ∂ω/∂q_a'.
/// A planar body (whose frame turns about z, as its model checks) has
/// only the Euler force −I w' ∂φ/∂q_a.
fn turning_forces(
    arena: &mut ExprArena,
    body: &super::RigidBody,
    rate: ExprId,
    axis: &[ExprId; 3],
    coords: &[super::Coord],
    rates: &[(SymbolId, ExprId)],
) -> Vec<(usize, Fictitious, ExprId)> {
    // The model has built, so a planar body's frame turns about z.
    let Ok(unit) = body.in_body_axes(arena, axis) else { return Vec::new() };
    let omega = body.angular_velocity(arena, rates);
    let moment = body.spin_momentum(arena, &unit);
    let cross_term = dot(arena, &omega, &moment);
    let along = dot(arena, &unit, &moment);
    let half = arena.num(Number::ratio(1, 2));
    let w2 = arena.powi(rate, 2);
    let centrifugal_energy = arena.mul(&[half, w2, along]);
    let rate_dot = arena.chain(rate, rates);
    let minus_rate_dot = arena.neg(rate_dot);
    let mut forces = Vec::with_capacity(3 * coords.len());
    for (a, coord) in coords.iter().enumerate() {
        let momentum = arena.diff(cross_term, coord.velocity);
        let change = arena.chain(momentum, rates);
        let slope = arena.diff(cross_term, coord.q);
        let held = arena.sub(slope, change);
        forces.push((a, Fictitious::Centrifugal, arena.diff(centrifugal_energy, coord.q)));
        forces.push((a, Fictitious::Coriolis, arena.mul2(rate, held)));
        forces.push((a, Fictitious::Euler, arena.mul2(minus_rate_dot, momentum)));
    }
    forces
}
