//! Rigid bodies: a `body` statement lowered to its kinetic energy and its
//! centre of mass (on which `gravity` acts).
//!
//! - Planar: `body NAME mass M at c inertia I angle phi` gives
//!   T = ½ M |c'|² + ½ I φ'², with I the moment of inertia about the centre
//!   of mass and φ the body's orientation in the plane (any scalar
//!   expression: a coordinate, or a prescribed `omega*t`).
//! - 3-D: `body NAME mass M at c inertia (I1, I2, I3) euler (phi, theta, psi)`
//!   gives T = ½ M |c'|² + ½ Σ I_i ω_i², with I_i the principal moments about
//!   the centre of mass and ω_i the body-frame angular velocity from z-x-z
//!   Euler angles (see [`body_angular_velocity`]); with a full tensor,
//!   `inertia I` for a 3×3 matrix in the body's axes (products of inertia
//!   included), T = ½ M |c'|² + ½ ωᵀ I ω. Whether the tensor is symmetric,
//!   with no negative moment and the triangle inequalities, depends on the
//!   parameters' values: the engine checks it when the model loads.
//! - `euler (a, b, c) order xyz`: any of the 12 Euler and Tait–Bryan
//!   sequences (see [`sequence_angular_velocity`]); z-x-z without `order`.
//! - `rotation q`: a unit quaternion (see [`super::quaternion`]), its four
//!   components coordinates of the model and |q| = 1 a constraint.
//! - `torque on NAME τ`: τ in space axes, whose generalized force uses the
//!   angular velocity in space axes ([`RigidBody::space_angular_velocity`]).
//!   `torque on NAME τ from OTHER` puts −τ on the other body, so its force
//!   uses the difference of the two angular velocities.

use crate::symbolic::{ExprArena, ExprId, Func, Number, SymbolId};
use crate::syntax::ast::{Expr, Ident, Orientation as AstOrientation};
use crate::syntax::span::Span;

use super::error::ModelError;
use super::lower::Lowerer;
use super::matrix::{Rows, mat_mul, mat_vec, transpose};
use super::ty::{Value, cross, dot, padded};

/// How a body's orientation is given.
#[derive(Clone, Debug)]
pub enum Orientation {
    /// A planar body turned by `angle` about the normal to the plane.
    Planar {
        /// The orientation angle φ.
        angle: ExprId,
    },
    /// A 3-D body oriented by three turns about body axes: z-x-z Euler
    /// angles unless another sequence is given.
    Euler {
        /// (φ, θ, ψ): precession, nutation, spin (or the three turns of `order`).
        angles: [ExprId; 3],
        /// The body axes of the three turns (0 = x, 1 = y, 2 = z), in order.
        order: [usize; 3],
    },
    /// A 3-D body oriented by a quaternion (w, x, y, z), each component a coordinate.
    Quaternion {
        /// The components' position symbols, as expressions.
        components: [ExprId; 4],
    },
}

/// What `NAME.omega`, `NAME.L` and `NAME.axis(k)` mean for one body, as
/// expressions of the state.
#[derive(Clone, Debug)]
pub struct BodyView {
    /// ω in body axes (a frame's turning included).
    pub omega: Vec<ExprId>,
    /// The angular momentum about the origin, M c × c' + R I ω, in the axes
    /// the body is given in.
    pub momentum: Vec<ExprId>,
    /// The rotation R from body axes to those axes, by rows: its column k is the body's axis k.
    pub rotation: Rows,
}

/// A rigid body of the model.
#[derive(Clone, Debug)]
pub struct RigidBody {
    /// The body's name.
    pub name: String,
    /// Its mass M.
    pub mass: ExprId,
    /// The position of its centre of mass.
    pub centre: Vec<ExprId>,
    /// The moment of inertia about the centre (planar: one entry), the
    /// three principal moments (I1, I2, I3) about the centre (3-D), or the
    /// nine entries of a full tensor in body axes, row by row.
    pub inertia: Vec<ExprId>,
    /// Where the inertia is written.
    pub inertia_span: Span,
    /// Its orientation.
    pub orientation: Orientation,
    /// The frame its centre and orientation are given in; `None`: inertial.
    pub frame: Option<super::frames::FrameId>,
    /// The statement that declares it.
    pub span: Span,
}

impl RigidBody {
    /// The body-frame angular velocity: `[φ']` for a planar body, `[ω1, ω2,
    /// ω3]` for a 3-D body. `rates` are the `(symbol, rate)` pairs of d/dt.
    pub fn angular_velocity(&self, arena: &mut ExprArena, rates: &[(SymbolId, ExprId)]) -> Vec<ExprId> {
        match &self.orientation {
            Orientation::Planar { angle } => vec![arena.chain(*angle, rates)],
            Orientation::Euler { angles, order: ZXZ } => body_angular_velocity(arena, *angles, rates).to_vec(),
            Orientation::Euler { angles, order } => sequence_angular_velocity(arena, *angles, *order, rates).to_vec(),
            Orientation::Quaternion { components } => {
                super::quaternion::body_angular_velocity(arena, *components, rates).to_vec()
            }
        }
    }

    /// The tensor in body axes by rows, when the body has a full tensor.
    pub fn tensor(&self) -> Option<[[ExprId; 3]; 3]> {
        (self.inertia.len() == 9).then(|| {
            let e = &self.inertia;
            [[e[0], e[1], e[2]], [e[3], e[4], e[5]], [e[6], e[7], e[8]]]
        })
    }

    /// The angular velocity in space axes: (0, 0, φ') for a planar body,
    /// R ω for a 3-D body turned by R.
    pub fn space_angular_velocity(&self, arena: &mut ExprArena, rates: &[(SymbolId, ExprId)]) -> Vec<ExprId> {
        match &self.orientation {
            Orientation::Planar { angle } => {
                let zero = arena.zero();
                vec![zero, zero, arena.chain(*angle, rates)]
            }
            Orientation::Euler { .. } | Orientation::Quaternion { .. } => {
                let omega = self.angular_velocity(arena, rates);
                let r = self.rotation_matrix(arena).unwrap_or_default();
                mat_vec(arena, &r, &omega)
            }
        }
    }

    /// The rotation R from body axes to the axes the body is given in
    /// (`None` for a planar body).
    fn rotation_matrix(&self, arena: &mut ExprArena) -> Option<Rows> {
        match &self.orientation {
            Orientation::Planar { .. } => None,
            Orientation::Euler { angles, order } => {
                let r0 = rotation(arena, order[0], angles[0]);
                let r1 = rotation(arena, order[1], angles[1]);
                let r2 = rotation(arena, order[2], angles[2]);
                let r01 = mat_mul(arena, &r0, &r1);
                Some(mat_mul(arena, &r01, &r2))
            }
            Orientation::Quaternion { components } => Some(super::quaternion::rotation(arena, *components)),
        }
    }

    /// The inertial velocity of the centre of mass, in the axes the body is given in.
    fn centre_velocity(
        &self,
        arena: &mut ExprArena,
        rates: &[(SymbolId, ExprId)],
        frame: Option<&super::frames::Frame>,
    ) -> Vec<ExprId> {
        match frame {
            None => self.centre.iter().map(|&c| arena.chain(c, rates)).collect(),
            Some(f) => f.velocity(arena, &self.centre, rates).to_vec(),
        }
    }

    /// The inertial angular velocity in body axes: the body's own plus its
    /// frame's turning, Rᵀ Ω (a planar body in a frame turning about z adds Ω to φ').
    fn inertial_angular_velocity(
        &self,
        arena: &mut ExprArena,
        rates: &[(SymbolId, ExprId)],
        frame: Option<&super::frames::Frame>,
    ) -> Result<Vec<ExprId>, ModelError> {
        let mut omega = self.angular_velocity(arena, rates);
        if let Some(spin) = frame.and_then(|f| f.angular_velocity(arena)) {
            let in_body = self.in_body_axes(arena, &spin)?;
            omega = omega.iter().zip(&in_body).map(|(&w, &s)| arena.add2(w, s)).collect();
        }
        Ok(omega)
    }

    /// A frame's angular velocity `spin` in the body's axes, as its own
    /// angular velocity is written: Rᵀ Ω for a 3-D body, Ω's z component
    /// for a planar one.
    ///
    /// # Errors
    ///
    /// [`ModelError::NotSupported`] for a planar body and a `spin` with a
    /// component across z.
    pub(super) fn in_body_axes(&self, arena: &mut ExprArena, spin: &[ExprId; 3]) -> Result<Vec<ExprId>, ModelError> {
        match self.rotation_matrix(arena) {
            Some(r) => Ok(mat_vec(arena, &transpose(&r), spin)),
            None => {
                let is_zero = |e: ExprId| arena.as_number(e).is_some_and(|n| n.is_zero());
                if !(is_zero(spin[0]) && is_zero(spin[1])) {
                    return Err(ModelError::NotSupported {
                        what: "a planar body in a frame turning about another axis than z".into(),
                        span: self.span,
                    });
                }
                Ok(vec![spin[2]])
            }
        }
    }

    /// I ω for ω in body axes (3-D), or I φ' (planar).
    pub(super) fn spin_momentum(&self, arena: &mut ExprArena, omega: &[ExprId]) -> Vec<ExprId> {
        match self.tensor() {
            Some(tensor) => {
                let rows: Rows = tensor.iter().map(|r| r.to_vec()).collect();
                mat_vec(arena, &rows, omega)
            }
            None => self.inertia.iter().zip(omega).map(|(&i, &w)| arena.mul2(i, w)).collect(),
        }
    }

    /// `NAME.omega`, `NAME.L` and `NAME.axis(k)` of this body.
    ///
    /// # Errors
    ///
    /// As [`RigidBody::kinetic_energy`].
    pub fn view(
        &self,
        arena: &mut ExprArena,
        rates: &[(SymbolId, ExprId)],
        frame: Option<&super::frames::Frame>,
    ) -> Result<BodyView, ModelError> {
        let velocity = self.centre_velocity(arena, rates, frame);
        let omega = self.inertial_angular_velocity(arena, rates, frame)?;
        let zero = arena.zero();
        let (omega, spin, rotation) = match (self.rotation_matrix(arena), &self.orientation) {
            (Some(r), _) => {
                let body = self.spin_momentum(arena, &omega);
                let spin = mat_vec(arena, &r, &body);
                (omega, spin, r)
            }
            (None, Orientation::Planar { angle }) => {
                let body = self.spin_momentum(arena, &omega);
                let r = rotation(arena, 2, *angle);
                (vec![zero, zero, omega[0]], vec![zero, zero, body[0]], r)
            }
            (None, _) => (omega.clone(), omega, Vec::new()),
        };
        let c = padded(arena, &self.centre);
        let v = padded(arena, &velocity);
        let orbital = cross(arena, &c, &v);
        let momentum = (0..3)
            .map(|i| {
                let m = arena.mul2(self.mass, orbital[i]);
                arena.add2(m, spin[i])
            })
            .collect();
        Ok(BodyView { omega, momentum, rotation })
    }

    /// T = ½ M |c'|² + ½ Σ I_i ω_i² (principal moments) or ½ M |c'|² + ½ Σ ω_i I_ij ω_j.
    /// In a moving `frame` (the body's own), c' is the centre's inertial
    /// velocity and ω adds the frame's angular velocity, in body axes
    /// (Rᵀ Ω; a planar body in a frame turning about z adds Ω to φ').
    ///
    /// # Errors
    ///
    /// [`ModelError::NotSupported`] for a planar body in a frame turning
    /// about another axis than z.
    pub fn kinetic_energy(
        &self,
        arena: &mut ExprArena,
        rates: &[(SymbolId, ExprId)],
        frame: Option<&super::frames::Frame>,
    ) -> Result<ExprId, ModelError> {
        let velocity = self.centre_velocity(arena, rates, frame);
        let speed2 = dot(arena, &velocity, &velocity);
        let omega = self.inertial_angular_velocity(arena, rates, frame)?;
        let mut terms = vec![arena.mul2(self.mass, speed2)];
        if let Some(tensor) = self.tensor() {
            for (i, row) in tensor.iter().enumerate() {
                for (j, &entry) in row.iter().enumerate() {
                    terms.push(arena.mul(&[omega[i], entry, omega[j]]));
                }
            }
        } else {
            for (&moment, &w) in self.inertia.iter().zip(&omega) {
                let w2 = arena.powi(w, 2);
                terms.push(arena.mul2(moment, w2));
            }
        }
        if let Orientation::Quaternion { components } = &self.orientation {
            // ½ I₀ ρ², zero on the motion, so that M is positive definite (see `quaternion`).
            let rho = super::quaternion::norm_rate(arena, *components, rates);
            let rho2 = arena.powi(rho, 2);
            let moments: Vec<ExprId> = match self.tensor() {
                Some(t) => vec![t[0][0], t[1][1], t[2][2]],
                None => self.inertia.clone(),
            };
            let sum = arena.add(&moments);
            let third = arena.num(Number::ratio(1, 3));
            terms.push(arena.mul(&[third, sum, rho2]));
        }
        let twice = arena.add(&terms);
        let half = arena.num(Number::ratio(1, 2));
        Ok(arena.mul2(half, twice))
    }
}

/// The body-frame angular velocity of z-x-z Euler angles (φ, θ, ψ):
/// ω1 = φ' sinθ sinψ + θ' cosψ, ω2 = φ' sinθ cosψ − θ' sinψ,
/// ω3 = φ' cosθ + ψ'. The map is singular where sin θ = 0.
pub fn body_angular_velocity(
    arena: &mut ExprArena,
    [phi, theta, psi]: [ExprId; 3],
    rates: &[(SymbolId, ExprId)],
) -> [ExprId; 3] {
    let dphi = arena.chain(phi, rates);
    let dtheta = arena.chain(theta, rates);
    let dpsi = arena.chain(psi, rates);
    let (sin_theta, cos_theta) = (arena.call(Func::Sin, &[theta]), arena.call(Func::Cos, &[theta]));
    let (sin_psi, cos_psi) = (arena.call(Func::Sin, &[psi]), arena.call(Func::Cos, &[psi]));
    let a = arena.mul(&[dphi, sin_theta, sin_psi]);
    let b = arena.mul2(dtheta, cos_psi);
    let w1 = arena.add2(a, b);
    let a = arena.mul(&[dphi, sin_theta, cos_psi]);
    let b = arena.mul2(dtheta, sin_psi);
    let w2 = arena.sub(a, b);
    let a = arena.mul2(dphi, cos_theta);
    let w3 = arena.add2(a, dpsi);
    [w1, w2, w3]
}

/// The z-x-z sequence of classical Euler angles.
pub const ZXZ: [usize; 3] = [2, 0, 2];

/// The 12 sequences `order` accepts: six Tait–Bryan, six proper Euler.
pub const SEQUENCES: &[&str] = &["xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz"];

/// The body-frame angular velocity of turns (a, b, c) about body axes
/// `order` = (i, j, k): the orientation is R_i(a) R_j(b) R_k(c), and
/// ω = c' e_k + b' R_k(c)ᵀ e_j + a' (R_j(b) R_k(c))ᵀ e_i.
pub fn sequence_angular_velocity(
    arena: &mut ExprArena,
    angles: [ExprId; 3],
    order: [usize; 3],
    rates: &[(SymbolId, ExprId)],
) -> [ExprId; 3] {
    let [a, b, c] = angles.map(|x| arena.chain(x, rates));
    let unit = |arena: &mut ExprArena, k: usize| {
        let mut e = vec![arena.zero(); 3];
        e[k] = arena.one();
        e
    };
    let rk = rotation(arena, order[2], angles[2]);
    let rj = rotation(arena, order[1], angles[1]);
    let rjk = mat_mul(arena, &rj, &rk);
    let ek = unit(arena, order[2]);
    let ej = unit(arena, order[1]);
    let ei = unit(arena, order[0]);
    let along_j = mat_vec(arena, &transpose(&rk), &ej);
    let along_i = mat_vec(arena, &transpose(&rjk), &ei);
    let mut omega = [arena.zero(); 3];
    for (m, slot) in omega.iter_mut().enumerate() {
        let terms = [arena.mul2(c, ek[m]), arena.mul2(b, along_j[m]), arena.mul2(a, along_i[m])];
        *slot = arena.add(&terms);
    }
    omega
}

/// The rotation by `angle` about coordinate axis `axis` (0 = x, 1 = y, 2 = z).
fn rotation(arena: &mut ExprArena, axis: usize, angle: ExprId) -> Rows {
    let (s, c) = (arena.call(Func::Sin, &[angle]), arena.call(Func::Cos, &[angle]));
    let minus_s = arena.neg(s);
    let (zero, one) = (arena.zero(), arena.one());
    let (p, q) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut r = vec![vec![zero; 3]; 3];
    r[axis][axis] = one;
    (r[p][p], r[p][q], r[q][p], r[q][q]) = (c, minus_s, s, c);
    r
}

/// The axes of `order xyz` as written, or an error naming the 12 sequences.
fn euler_order(order: &Ident) -> Result<[usize; 3], ModelError> {
    let bad = || ModelError::EulerOrder { found: order.name.clone(), span: order.span };
    if !SEQUENCES.contains(&order.name.as_str()) {
        return Err(bad());
    }
    let mut axes = [0; 3];
    for (slot, ch) in axes.iter_mut().zip(order.name.chars()) {
        *slot = match ch {
            'x' => 0,
            'y' => 1,
            _ => 2,
        };
    }
    Ok(axes)
}

/// The moments `(I1, I2, I3)` or the nine entries of a 3×3 tensor of a 3-D body.
fn spatial_inertia(inertia: &Value, span: Span) -> Result<Vec<ExprId>, ModelError> {
    match inertia {
        Value::Vector(v) if v.len() == 3 => Ok(v.clone()),
        Value::Matrix(rows) if rows.len() == 3 && rows[0].len() == 3 => Ok(rows.concat()),
        other => Err(ModelError::TypeMismatch {
            expected: "three principal moments of inertia `(I1, I2, I3)` or a 3×3 tensor".into(),
            found: other.ty(),
            span,
        }),
    }
}

/// The parts of a `body` statement, as written.
pub(super) struct BodyStmt<'a> {
    /// Its name.
    pub name: &'a Ident,
    /// `mass M`.
    pub mass: &'a Expr,
    /// `at c`.
    pub position: &'a Expr,
    /// `inertia I`, `inertia (I1, I2, I3)` or a full tensor.
    pub inertia: &'a Expr,
    /// `angle phi` or `euler (phi, theta, psi)`.
    pub orientation: &'a AstOrientation,
    /// The whole statement.
    pub span: Span,
}

/// Lowers a `body` statement, checking that the inertia has the shape the
/// orientation needs and that nothing depends on accelerations.
pub(super) fn lower_body(
    lw: &mut Lowerer<'_>,
    stmt: &BodyStmt<'_>,
    accelerations: &[SymbolId],
) -> Result<RigidBody, ModelError> {
    let no_acceleration = |arena: &ExprArena, es: &[ExprId], place: &str, span: Span| {
        if es.iter().any(|&e| arena.depends_on_any(e, accelerations)) {
            Err(ModelError::Acceleration { place: place.to_string(), span })
        } else {
            Ok(())
        }
    };
    let mass = lw.lower_scalar(stmt.mass)?;
    no_acceleration(lw.arena, &[mass], "a mass", stmt.mass.span)?;
    let inertia_value = lw.lower(stmt.inertia)?;
    let (inertia, orientation) = match stmt.orientation {
        AstOrientation::Angle(angle) => {
            let Value::Scalar(moment) = inertia_value else {
                return Err(ModelError::TypeMismatch {
                    expected: "a scalar moment of inertia (a planar body turns about one axis)".into(),
                    found: inertia_value.ty(),
                    span: stmt.inertia.span,
                });
            };
            let angle_expr = lw.lower_scalar(angle)?;
            no_acceleration(lw.arena, &[angle_expr], "an orientation angle", angle.span)?;
            (vec![moment], Orientation::Planar { angle: angle_expr })
        }
        AstOrientation::Euler(angles, order) => {
            let order = order.as_ref().map_or(Ok(ZXZ), euler_order)?;
            let moments = spatial_inertia(&inertia_value, stmt.inertia.span)?;
            let mut lowered = [lw.arena.zero(); 3];
            for (slot, angle) in lowered.iter_mut().zip(angles.iter()) {
                *slot = lw.lower_scalar(angle)?;
                no_acceleration(lw.arena, &[*slot], "an orientation angle", angle.span)?;
            }
            (moments, Orientation::Euler { angles: lowered, order })
        }
        AstOrientation::Rotation(q) => {
            let moments = spatial_inertia(&inertia_value, stmt.inertia.span)?;
            let Some(super::lower::Binding::Quaternion { components }) = lw.scope.get(&q.name).cloned() else {
                return Err(ModelError::NotSupported {
                    what: "a quaternion that was not declared (a bug in mech)".into(),
                    span: q.span,
                });
            };
            let components = components.map(|c| lw.arena.sym(c));
            (moments, Orientation::Quaternion { components })
        }
    };
    no_acceleration(lw.arena, &inertia, "a moment of inertia", stmt.inertia.span)?;
    let mut body = RigidBody {
        name: stmt.name.name.clone(),
        mass,
        centre: Vec::new(),
        inertia,
        inertia_span: stmt.inertia.span,
        orientation,
        frame: None,
        span: stmt.span,
    };
    // The centre may be written with the body's own axes (`at l*top.axis(3)`).
    if let Some(rotation) = body.rotation_matrix(lw.arena) {
        lw.scope.bind_body(stmt.name, BodyView { omega: Vec::new(), momentum: Vec::new(), rotation });
    }
    body.centre = lw.lower_point(stmt.position)?;
    no_acceleration(lw.arena, &body.centre, "a position", stmt.position.span)?;
    Ok(body)
}
