//! [`Error`]: the one error type of the library's facade ([`crate::Engine`],
//! [`crate::Session`]). Each stage keeps its own typed error; this enum
//! wraps them (`#[from]`), implements `std::error::Error` and `Display`, and
//! turns into located [`Diagnostics`] at the edge ([`Error::to_diagnostics`]),
//! each with a stable [`Code`]. Decisions are made on the variants and
//! codes, never on message text.

use crate::analysis::{AnalysisError, ReductionError};
use crate::derive::DeriveError;
use crate::engine::EngineError;
use crate::jit::JitError;
use crate::syntax::diagnostic::{Code, Diagnostic, Diagnostics};
use crate::syntax::span::Span;

/// Why the library could not do what was asked.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The source is not a valid model (syntax, names, types): every error
    /// found, located in the source, with the rendered text (`file:line:col`,
    /// the source underlined) that `Display` shows.
    #[error("{}", .rendered.trim_end())]
    Invalid {
        /// The diagnostics, located.
        diagnostics: Diagnostics,
        /// The diagnostics rendered against their sources, without colour.
        rendered: String,
    },
    /// The equations cannot be derived (a singular mass matrix, a
    /// Lagrangian the Legendre transform cannot invert, …).
    #[error(transparent)]
    Derive(#[from] DeriveError),
    /// The engine cannot answer (no trajectory yet, an unknown name, a
    /// model that depends on time, …).
    #[error(transparent)]
    Engine(#[from] EngineError),
    /// The kernels could not be compiled (a bug in mech or an unsupported machine).
    #[error(transparent)]
    Jit(#[from] JitError),
    /// An analysis failed on the model (a mass matrix that is not positive
    /// definite, an eigenproblem that did not converge, …).
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// The Routh reduction for steady motions is not possible.
    #[error(transparent)]
    Reduction(#[from] ReductionError),
}

impl Error {
    /// The stable code of this error (of its first diagnostic for [`Error::Invalid`]).
    pub fn code(&self) -> Code {
        match self {
            Error::Invalid { diagnostics, .. } => {
                diagnostics.0.first().and_then(|d| d.code).unwrap_or(Code("invalid-model"))
            }
            Error::Derive(e) => e.code(),
            Error::Engine(e) => e.code(),
            Error::Jit(_) => Code("internal"),
            Error::Analysis(_) => Code("analysis-failed"),
            Error::Reduction(ReductionError::Derive(e)) => e.code(),
            Error::Reduction(_) => Code("not-reducible"),
        }
    }

    /// The error as diagnostics; those without a place in the source are put
    /// at `at` (the command that failed) when given.
    pub fn to_diagnostics(&self, at: Option<Span>) -> Diagnostics {
        let located = |message: String| match at {
            Some(s) => Diagnostic::error(s, message),
            None => Diagnostic::error_unlocated(message),
        };
        let d = match self {
            Error::Invalid { diagnostics, .. } => return diagnostics.clone(),
            Error::Derive(e) => e.to_diagnostic(),
            Error::Reduction(ReductionError::Derive(e)) => e.to_diagnostic(),
            Error::Engine(e) => e.to_diagnostic(at),
            Error::Reduction(e) => {
                located(e.to_string()).with_hint("steady motions need a Lagrangian quadratic in the cyclic velocities")
            }
            Error::Jit(e) => located(e.to_string()),
            Error::Analysis(e) => located(e.to_string()),
        };
        Diagnostics::from(d.with_code(self.code()))
    }
}
