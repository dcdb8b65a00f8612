//! Orientations as unit quaternions (SPEC §9): `body … rotation q`.
//!
//! The quaternion q = (w, x, y, z) = cos(α/2) + sin(α/2) n turns body axes
//! into space axes by α about n. Its four components are coordinates of
//! the model, kept on |q| = 1 by a holonomic constraint (`|q|`, handled by
//! the saddle-point solve and the projection like any other constraint).
//!
//! Every expression here is invariant under q → s q (s ≠ 0), so nothing
//! is singular anywhere off q = 0:
//! - the body-frame angular velocity ω = vec(2 q̄ ⊗ q') / |q|²;
//! - the rotation R(q) / |q|² (entries quadratic in q);
//! - the rate of the norm ρ = 2 q·q' / |q|², which vanishes on every
//!   allowed motion. [`super::RigidBody::kinetic_energy`] adds ½ I₀ ρ²
//!   (I₀ the mean principal moment), which makes the 4 × 4 mass matrix
//!   positive definite without changing the motion: the term and its
//!   first derivatives vanish where q·q' = 0, and the rest of its
//!   Euler–Lagrange force is along q, where the multiplier of |q| = 1 absorbs it.

use crate::symbolic::identity::{Rng, is_identically_zero};
use crate::symbolic::{ExprArena, ExprId, Func, Number, SymbolId};
use crate::syntax::ast::{Expr, ExprKind, Ident};
use crate::syntax::span::Span;

use super::error::ModelError;
use super::lower::{Lowerer, scalar};
use super::matrix::Rows;
use super::ty::Value;

/// The suffixes of a quaternion's coordinates, in order: `q.w`, `q.x`, `q.y`, `q.z`.
pub const COMPONENTS: [&str; 4] = ["w", "x", "y", "z"];

/// The Hamilton product a ⊗ b.
pub fn product(arena: &mut ExprArena, a: [ExprId; 4], b: [ExprId; 4]) -> [ExprId; 4] {
    let [aw, ax, ay, az] = a;
    let [bw, bx, by, bz] = b;
    let term = |arena: &mut ExprArena, parts: [(i64, ExprId, ExprId); 4]| {
        let terms: Vec<ExprId> = parts
            .iter()
            .map(|&(sign, p, q)| {
                let pq = arena.mul2(p, q);
                if sign < 0 { arena.neg(pq) } else { pq }
            })
            .collect();
        arena.add(&terms)
    };
    [
        term(arena, [(1, aw, bw), (-1, ax, bx), (-1, ay, by), (-1, az, bz)]),
        term(arena, [(1, aw, bx), (1, ax, bw), (1, ay, bz), (-1, az, by)]),
        term(arena, [(1, aw, by), (-1, ax, bz), (1, ay, bw), (1, az, bx)]),
        term(arena, [(1, aw, bz), (1, ax, by), (-1, ay, bx), (1, az, bw)]),
    ]
}

/// |q|² = w² + x² + y² + z².
pub fn norm_squared(arena: &mut ExprArena, q: [ExprId; 4]) -> ExprId {
    let squares: Vec<ExprId> = q.iter().map(|&c| arena.powi(c, 2)).collect();
    arena.add(&squares)
}

/// ω in body axes: vec(2 q̄ ⊗ q') / |q|², i.e. 2 (w v' − w' v − v × v') / |q|².
pub fn body_angular_velocity(arena: &mut ExprArena, q: [ExprId; 4], rates: &[(SymbolId, ExprId)]) -> [ExprId; 3] {
    let rate = q.map(|c| arena.chain(c, rates));
    let conjugate = [q[0], arena.neg(q[1]), arena.neg(q[2]), arena.neg(q[3])];
    let p = product(arena, conjugate, rate);
    let n = norm_squared(arena, q);
    let two = arena.num(Number::int(2));
    let scale = arena.div(two, n);
    [p[1], p[2], p[3]].map(|c| arena.mul2(scale, c))
}

/// ρ = 2 q·q' / |q|², zero on every motion that keeps |q| = 1.
pub fn norm_rate(arena: &mut ExprArena, q: [ExprId; 4], rates: &[(SymbolId, ExprId)]) -> ExprId {
    let rate = q.map(|c| arena.chain(c, rates));
    let dot = super::ty::dot(arena, &q, &rate);
    let n = norm_squared(arena, q);
    let two = arena.num(Number::int(2));
    let twice = arena.mul2(two, dot);
    arena.div(twice, n)
}

/// The rotation from body axes to space axes, R(q) / |q|².
pub fn rotation(arena: &mut ExprArena, q: [ExprId; 4]) -> Rows {
    let [w, x, y, z] = q;
    let n = norm_squared(arena, q);
    let two = arena.num(Number::int(2));
    let sq = |arena: &mut ExprArena, c: ExprId| arena.powi(c, 2);
    let (w2, x2, y2, z2) = (sq(arena, w), sq(arena, x), sq(arena, y), sq(arena, z));
    let diagonal = |arena: &mut ExprArena, plus: [ExprId; 2], minus: [ExprId; 2]| {
        let m0 = arena.neg(minus[0]);
        let m1 = arena.neg(minus[1]);
        arena.add(&[plus[0], plus[1], m0, m1])
    };
    let off = |arena: &mut ExprArena, a: (ExprId, ExprId), b: (ExprId, ExprId), sign: i64| {
        let p = arena.mul2(a.0, a.1);
        let q = arena.mul2(b.0, b.1);
        let s = if sign < 0 { arena.sub(p, q) } else { arena.add2(p, q) };
        arena.mul2(two, s)
    };
    let entries = [
        [diagonal(arena, [w2, x2], [y2, z2]), off(arena, (x, y), (w, z), -1), off(arena, (x, z), (w, y), 1)],
        [off(arena, (x, y), (w, z), 1), diagonal(arena, [w2, y2], [x2, z2]), off(arena, (y, z), (w, x), -1)],
        [off(arena, (x, z), (w, y), -1), off(arena, (y, z), (w, x), 1), diagonal(arena, [w2, z2], [x2, y2])],
    ];
    entries.iter().map(|row| row.iter().map(|&e| arena.div(e, n)).collect()).collect()
}

/// The turn of z-x-z Euler angles, qz(φ) ⊗ qx(θ) ⊗ qz(ψ):
/// (cos θ/2 cos (φ+ψ)/2, sin θ/2 cos (φ−ψ)/2, sin θ/2 sin (φ−ψ)/2, cos θ/2 sin (φ+ψ)/2).
pub fn from_euler_zxz(arena: &mut ExprArena, [phi, theta, psi]: [ExprId; 3]) -> [ExprId; 4] {
    let half = arena.num(Number::ratio(1, 2));
    let sum = arena.add2(phi, psi);
    let difference = arena.sub(phi, psi);
    let half_sum = arena.mul2(half, sum);
    let half_difference = arena.mul2(half, difference);
    let half_theta = arena.mul2(half, theta);
    let (ct, st) = (arena.call(Func::Cos, &[half_theta]), arena.call(Func::Sin, &[half_theta]));
    let (cs, ss) = (arena.call(Func::Cos, &[half_sum]), arena.call(Func::Sin, &[half_sum]));
    let (cd, sd) = (arena.call(Func::Cos, &[half_difference]), arena.call(Func::Sin, &[half_difference]));
    [arena.mul2(ct, cs), arena.mul2(st, cd), arena.mul2(st, sd), arena.mul2(ct, ss)]
}

/// q' = ½ q ⊗ (0, ω) for ω in body axes.
pub fn rate_from_omega(arena: &mut ExprArena, q: [ExprId; 4], omega: [ExprId; 3]) -> [ExprId; 4] {
    let zero = arena.zero();
    let p = product(arena, q, [zero, omega[0], omega[1], omega[2]]);
    let half = arena.num(Number::ratio(1, 2));
    p.map(|c| arena.mul2(half, c))
}

/// True when `e` vanishes for all values of its symbols (parameters positive).
fn vanishes(arena: &ExprArena, e: ExprId, params: &[SymbolId]) -> bool {
    let mut rng = Rng::new(0x7175_6174);
    let mut sample =
        |s: SymbolId, r: &mut Rng| if params.contains(&s) { r.uniform(0.5, 2.0) } else { r.uniform(-2.0, 2.0) };
    is_identically_zero(arena, e, &mut sample, &mut rng)
}

/// Lowers the value of `init NAME.orientation = …` to a unit quaternion:
/// `euler_zxz(φ, θ, ψ)`, `quaternion(w, x, y, z)` (normalized) or
/// `axis_angle(n, α)` (n normalized).
///
/// # Errors
///
/// [`ModelError::OrientationForm`] for any other expression,
/// [`ModelError::Arity`] or a type error for wrong arguments, and
/// [`ModelError::ZeroQuaternion`] for a quaternion or axis that is zero.
pub(super) fn lower_orientation(
    lw: &mut Lowerer<'_>,
    e: &Expr,
    params: &[SymbolId],
) -> Result<[ExprId; 4], ModelError> {
    let ExprKind::Call { func, args } = &e.kind else { return Err(ModelError::OrientationForm { span: e.span }) };
    let arity = |expected: usize| {
        if args.len() == expected {
            Ok(())
        } else {
            Err(ModelError::Arity { name: func.name.clone(), expected, found: args.len(), span: e.span })
        }
    };
    match func.name.as_str() {
        "euler_zxz" => {
            arity(3)?;
            let mut angles = [lw.arena.zero(); 3];
            for (slot, a) in angles.iter_mut().zip(args) {
                *slot = lw.lower_scalar(a)?;
            }
            Ok(from_euler_zxz(lw.arena, angles))
        }
        "quaternion" => {
            arity(4)?;
            let mut q = [lw.arena.zero(); 4];
            for (slot, a) in q.iter_mut().zip(args) {
                *slot = lw.lower_scalar(a)?;
            }
            let n = norm_squared(lw.arena, q);
            if vanishes(lw.arena, n, params) {
                return Err(ModelError::ZeroQuaternion { span: e.span });
            }
            let length = lw.arena.sqrt(n);
            Ok(q.map(|c| lw.arena.div(c, length)))
        }
        "axis_angle" => {
            arity(2)?;
            let axis = match lw.lower(&args[0])? {
                Value::Vector(v) if v.len() == 3 => [v[0], v[1], v[2]],
                other => {
                    return Err(ModelError::TypeMismatch {
                        expected: "a 3-vector (the axis of the turn)".into(),
                        found: other.ty(),
                        span: args[0].span,
                    });
                }
            };
            let angle = lw.lower(&args[1])?;
            let angle = scalar(&angle, args[1].span)?;
            let n = super::ty::dot(lw.arena, &axis, &axis);
            if vanishes(lw.arena, n, params) {
                return Err(ModelError::ZeroQuaternion { span: args[0].span });
            }
            let length = lw.arena.sqrt(n);
            let half = lw.arena.num(Number::ratio(1, 2));
            let half_angle = lw.arena.mul2(half, angle);
            let (c, s) = (lw.arena.call(Func::Cos, &[half_angle]), lw.arena.call(Func::Sin, &[half_angle]));
            let k = lw.arena.div(s, length);
            Ok([c, lw.arena.mul2(k, axis[0]), lw.arena.mul2(k, axis[1]), lw.arena.mul2(k, axis[2])])
        }
        _ => Err(ModelError::OrientationForm { span: e.span }),
    }
}

/// The initial orientation and angular velocity of one `rotation` body as
/// written in `init` (`None` where not given), for `set NAME.omega` and
/// `set NAME.orientation` to replace one and keep the other.
#[derive(Clone, Debug)]
pub struct RotationInit {
    /// The body's name.
    pub body: String,
    /// The indices of its quaternion's four coordinates.
    pub coords: [usize; 4],
    /// The frame the body is in.
    pub frame: Option<super::frames::FrameId>,
    /// `init NAME.orientation = …`.
    pub orientation: Option<Expr>,
    /// `init NAME.omega = …`.
    pub omega: Option<Expr>,
}

/// The names a body's initial value may name: the `rotation` bodies (in
/// the order of the model's quaternions) and every body.
pub(super) struct RotationNames<'a> {
    /// The `rotation` bodies.
    pub rotations: Vec<&'a str>,
    /// All bodies.
    pub bodies: Vec<&'a str>,
}

/// The index among the `rotation` bodies of the one `body` names.
///
/// # Errors
///
/// [`ModelError::NotARotationBody`] for a body without `rotation`,
/// [`ModelError::UnknownBody`] for a name that is no body.
pub(super) fn rotation_index(names: &RotationNames<'_>, body: &Ident) -> Result<usize, ModelError> {
    if let Some(at) = names.rotations.iter().position(|&b| b == body.name) {
        return Ok(at);
    }
    if names.bodies.contains(&body.name.as_str()) {
        return Err(ModelError::NotARotationBody { body: body.name.clone(), span: body.span });
    }
    Err(ModelError::UnknownBody {
        name: body.name.clone(),
        span: body.span,
        suggestion: super::error::suggest(&body.name, names.bodies.iter().copied()),
    })
}

/// Which initial value `NAME.member` gives: 0 the orientation, 1 ω.
///
/// # Errors
///
/// [`ModelError::BodyInitTarget`] for any other word.
pub(super) fn member_slot(body: &Ident, member: &Ident) -> Result<usize, ModelError> {
    match member.name.as_str() {
        "orientation" => Ok(0),
        "omega" => Ok(1),
        _ => {
            Err(ModelError::BodyInitTarget { body: body.name.clone(), member: member.name.clone(), span: member.span })
        }
    }
}

/// The initial q and q' of a `rotation` body from its orientation (the
/// unturned body when `None`) and its angular velocity ω in body axes (at
/// rest in its frame when `None`): q' = ½ q ⊗ (0, ω − Rᵀ Ω), the frame's
/// turning `spin` Ω taken off, since ω is the body's whole angular velocity.
///
/// # Errors
///
/// As [`lower_orientation`], a type error for an ω that is not a 3-vector,
/// and [`ModelError::NotConstant`] for values that depend on any of `dynamic`.
pub(super) fn initial_values(
    lw: &mut Lowerer<'_>,
    orientation: Option<&Expr>,
    omega: Option<&Expr>,
    spin: Option<[ExprId; 3]>,
    params: &[SymbolId],
    dynamic: &[SymbolId],
) -> Result<([ExprId; 4], [ExprId; 4]), ModelError> {
    let constant = |lw: &Lowerer<'_>, cs: &[ExprId], what: &str, span: Span| match cs
        .iter()
        .find_map(|&c| super::non_constant(lw.arena, c, dynamic))
    {
        Some(name) => Err(ModelError::NotConstant { what: what.into(), name, span }),
        None => Ok(()),
    };
    let orientation = match orientation {
        Some(value) => {
            let q = lower_orientation(lw, value, params)?;
            constant(lw, &q, "an initial orientation", value.span)?;
            q
        }
        None => [lw.arena.one(), lw.arena.zero(), lw.arena.zero(), lw.arena.zero()],
    };
    let rate = match omega {
        Some(value) => {
            let omega = match lw.lower(value)? {
                Value::Vector(v) if v.len() == 3 => [v[0], v[1], v[2]],
                other => {
                    return Err(ModelError::TypeMismatch {
                        expected: "a 3-vector (the angular velocity in body axes)".into(),
                        found: other.ty(),
                        span: value.span,
                    });
                }
            };
            let omega = match spin {
                Some(spin) => {
                    let r = rotation(lw.arena, orientation);
                    let in_body = super::matrix::mat_vec(lw.arena, &super::matrix::transpose(&r), &spin);
                    [0, 1, 2].map(|i| lw.arena.sub(omega[i], in_body[i]))
                }
                None => omega,
            };
            constant(lw, &omega, "an initial angular velocity", value.span)?;
            rate_from_omega(lw.arena, orientation, omega)
        }
        None => [lw.arena.zero(); 4],
    };
    Ok((orientation, rate))
}

impl super::Model {
    /// The initial q and q' (as constant expressions of the parameters) of
    /// the `rotation` body `body` with `member` (`orientation` or `omega`)
    /// given as `value`, and the other one as given before (`previous`,
    /// from an earlier `set`) or in `init`: what `set NAME.member = value`
    /// gives its quaternion's coordinates, with their indices. Lowered in
    /// this model's arena (a scratch copy's, in the engine).
    ///
    /// # Errors
    ///
    /// As `rotation_index`, `member_slot` and `initial_values` (below).
    pub fn rotation_set(
        &mut self,
        body: &Ident,
        member: &Ident,
        value: &Expr,
        previous: &[Option<Expr>; 2],
    ) -> Result<RotationSet, ModelError> {
        let names = RotationNames {
            rotations: self.rotations.iter().map(|r| r.body.as_str()).collect(),
            bodies: self.bodies.iter().map(|b| b.name.as_str()).collect(),
        };
        let index = rotation_index(&names, body)?;
        let slot = member_slot(body, member)?;
        let init = &self.rotations[index];
        let mut given = [
            previous[0].clone().or_else(|| init.orientation.clone()),
            previous[1].clone().or_else(|| init.omega.clone()),
        ];
        given[slot] = Some(value.clone());
        let (coords, frame) = (init.coords, init.frame);
        let params: Vec<SymbolId> = self.params.iter().map(|p| p.symbol).collect();
        let dynamic: Vec<SymbolId> = std::iter::once(self.time)
            .chain(self.coords.iter().flat_map(|c| [c.q, c.velocity, c.acceleration]))
            .chain(self.constraints.iter().map(|c| c.multiplier))
            .collect();
        let spin = frame.and_then(|f| self.frames[f.0].angular_velocity(&mut self.arena));
        let rates = super::time_rates(&mut self.arena, self.time, &self.coords);
        let mut lw = Lowerer::new(&mut self.arena, &mut self.scope, self.time, rates);
        let (position, rate) = initial_values(&mut lw, given[0].as_ref(), given[1].as_ref(), spin, &params, &dynamic)?;
        Ok(RotationSet { index, slot, coords, position, rate })
    }
}

/// What `set NAME.omega` or `set NAME.orientation` gives a `rotation` body.
#[derive(Clone, Copy, Debug)]
pub struct RotationSet {
    /// The body's index in [`super::Model::rotations`].
    pub index: usize,
    /// 0 for the orientation, 1 for ω.
    pub slot: usize,
    /// Its quaternion's coordinates.
    pub coords: [usize; 4],
    /// q, constant expressions of the parameters.
    pub position: [ExprId; 4],
    /// q', constant expressions of the parameters.
    pub rate: [ExprId; 4],
}
