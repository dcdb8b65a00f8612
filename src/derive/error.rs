//! Errors of the derivation stage.

use crate::syntax::diagnostic::Diagnostic;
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
}

impl DeriveError {
    /// The diagnostic for this error.
    pub fn to_diagnostic(&self) -> Diagnostic {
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
        }
    }
}
