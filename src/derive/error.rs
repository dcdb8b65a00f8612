//! Errors of the derivation stage.

use crate::syntax::diagnostic::{Code, Diagnostic};
use crate::syntax::span::Span;

/// A model whose equations of motion cannot be formed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DeriveError {
    /// The mass matrix ∂²L/∂q'∂q' is singular at every state.
    #[error("the mass matrix is singular at every state: {detail}")]
    SingularMassMatrix {
        /// Which coordinates (or combination) lack kinetic energy.
        detail: String,
        /// The coordinates involved.
        coords: Vec<String>,
        /// The statement defining L (or the first energy).
        span: Span,
    },
    /// The integrand of a functional `along s` is unchanged by
    /// reparametrizing the path (homogeneous of degree one in the
    /// derivatives, like the length √(x'² + y'²)): its M is singular at
    /// every point, and the Euler–Lagrange equations cannot fix the
    /// parameter along the path.
    #[error("the integrand does not depend on how the path is parametrized, so M = ∂²L/∂q'∂q' is singular everywhere")]
    ReparametrizationInvariant {
        /// The independent variable (`s`).
        independent: String,
        /// The coordinates.
        coords: Vec<String>,
        /// The statement defining L.
        span: Span,
    },
    /// L is not quadratic in the velocities, so p = ∂L/∂q' is not linear in
    /// q' and the Legendre transform is not a linear solve.
    #[error("the Lagrangian is not quadratic in the velocities ({}), so the momenta cannot be solved for them", velocities.join(", "))]
    NotQuadratic {
        /// The velocities that appear beyond second order.
        velocities: Vec<String>,
        /// The statement defining L (or the first energy).
        span: Span,
    },
    /// A momentum name `p_<coord>` is already used by the model.
    #[error("`{name}` already names something else, but the Hamiltonian needs it for the momentum of `{coord}`")]
    MomentumNameTaken {
        /// The momentum name.
        name: String,
        /// The coordinate it belongs to.
        coord: String,
        /// Where the name is defined.
        span: Span,
        /// Where the coordinate is declared.
        coord_span: Span,
    },
    /// A constraint whose row ∂g/∂q (or ∂c/∂q') vanishes identically.
    #[error("the constraint `{name}` does not involve the coordinates")]
    ConstraintWithoutCoordinates {
        /// The multiplier's name.
        name: String,
        /// The constraint statement.
        span: Span,
    },
    /// A constraint with velocities that is not linear in them.
    #[error("the constraint `{name}` is not linear in the velocities")]
    NonlinearVelocityConstraint {
        /// The multiplier's name.
        name: String,
        /// The constraint statement.
        span: Span,
    },
    /// Constraints whose rows are linearly dependent at every state.
    #[error(
        "the constraints {} {} at every state",
        list(names),
        if *contradictory { "contradict each other" } else { "are redundant: their rows are linearly dependent" }
    )]
    DependentConstraints {
        /// The constraints involved.
        names: Vec<String>,
        /// True when they cannot hold together; false when one follows from the others.
        contradictory: bool,
        /// The last of them.
        span: Span,
        /// The others.
        others: Vec<Span>,
    },
}

/// `a`, `` `a` and `b` ``, `` `a`, `b` and `c` ``.
fn list(names: &[String]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    match quoted.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
    }
}

impl DeriveError {
    /// The stable code of this kind of error.
    pub fn code(&self) -> Code {
        Code(match self {
            DeriveError::SingularMassMatrix { .. } => "singular-mass-matrix",
            DeriveError::ReparametrizationInvariant { .. } => "reparametrization-invariant",
            DeriveError::NotQuadratic { .. } => "not-quadratic",
            DeriveError::MomentumNameTaken { .. } => "momentum-name-taken",
            DeriveError::ConstraintWithoutCoordinates { .. } => "constraint-without-coordinates",
            DeriveError::NonlinearVelocityConstraint { .. } => "nonlinear-velocity-constraint",
            DeriveError::DependentConstraints { .. } => "dependent-constraints",
        })
    }

    /// The diagnostic for this error.
    pub fn to_diagnostic(&self) -> Diagnostic {
        self.diagnostic().with_code(self.code())
    }

    fn diagnostic(&self) -> Diagnostic {
        match self {
            DeriveError::SingularMassMatrix { span, coords, .. } => {
                let hint = if coords.len() == 1 {
                    format!(
                        "give `{}` a kinetic term (e.g. a particle that moves with it), or make it a parameter or a `let`",
                        coords[0]
                    )
                } else {
                    "these velocities appear only in a combination; use that combination as one coordinate".to_string()
                };
                Diagnostic::error(*span, self.to_string()).with_hint(hint)
            }
            DeriveError::ReparametrizationInvariant { independent, coords, span } => {
                let squares: Vec<String> = coords.iter().map(|c| format!("{c}'^2")).collect();
                Diagnostic::error(*span, self.to_string())
                    .with_hint(format!(
                        "L(λ q') = λ L(q') for every λ > 0: a path and the same path traced at another speed in \
                         `{independent}` give the same value, so the equations cannot fix where along the path each \
                         `{independent}` is, and the {0}×{0} M has a null direction along q'",
                        coords.len()
                    ))
                    .with_hint(format!(
                        "write the curve as a graph (`along {}` with `coord {}`, L = sqrt(1 + {}'^2)), or, for \
                         geodesics, use the energy L = 1/2*({}): its extremals are the same curves at constant speed",
                        coords.first().map_or("x", String::as_str),
                        coords.get(1).map_or("y", String::as_str),
                        coords.get(1).map_or("y", String::as_str),
                        squares.join(" + ")
                    ))
            }
            DeriveError::NotQuadratic { span, .. } => Diagnostic::error(*span, self.to_string()).with_hint(
                "`hamiltonian` and `simulate … canonical` need L = 1/2 q'·M(q) q' + b(q)·q' - V(q); \
                 `eom` and `simulate` without `canonical` still work",
            ),
            DeriveError::MomentumNameTaken { name, coord, span, coord_span } => {
                let mut d = Diagnostic::error(*span, self.to_string())
                    .with_hint(format!("rename `{name}`: `p_{coord}` is the momentum conjugate to `{coord}`"));
                if coord_span != span {
                    d = d.with_label(*coord_span, format!("the coordinate `{coord}` is declared here"));
                }
                d
            }
            DeriveError::ConstraintWithoutCoordinates { span, .. } => Diagnostic::error(*span, self.to_string())
                .with_hint("a constraint relates coordinates (`x^2 + y^2 = l^2`); a fixed value belongs in `param`"),
            DeriveError::NonlinearVelocityConstraint { span, .. } => Diagnostic::error(*span, self.to_string())
                .with_hint("velocity constraints must have the form A(q, t)·q' + b(q, t) = 0 (e.g. `x' = r*phi'`)"),
            DeriveError::DependentConstraints { span, others, contradictory, .. } => {
                let mut d = Diagnostic::error(*span, self.to_string());
                for &o in others {
                    d = d.with_label(o, "this constraint restricts the same direction");
                }
                d.with_hint(if *contradictory {
                    "constraints on the same direction must agree; correct or remove one of them"
                } else {
                    "one of these follows from the others; remove it"
                })
            }
        }
    }
}
