//! Coordinates' physical domains (`coord r in 0..inf`) evaluated with the
//! current parameter values.

use crate::analysis::Domain;
use crate::derive::System;

use super::error::EngineError;

/// The domain of each coordinate of `system` (`None` where none is
/// declared), its ends evaluated with `params`.
///
/// # Errors
///
/// [`EngineError::EmptyDomain`] when a domain is empty (or an end is not a
/// number) with these parameter values.
pub(crate) fn coordinate_domains(system: &System, params: &[f64]) -> Result<Vec<Option<Domain>>, EngineError> {
    let model = &system.model;
    model
        .coords
        .iter()
        .map(|coord| {
            let Some(declared) = &coord.domain else { return Ok(None) };
            let end = |e: Option<_>, unbounded: f64| e.map_or(unbounded, |e| model.eval_constant(e, params));
            let domain = Domain { lo: end(declared.lo, f64::NEG_INFINITY), hi: end(declared.hi, f64::INFINITY) };
            if !domain.is_valid() {
                return Err(EngineError::EmptyDomain {
                    name: coord.name.clone(),
                    lo: domain.lo,
                    hi: domain.hi,
                    range_given: false,
                    span: declared.span,
                });
            }
            Ok(Some(domain))
        })
        .collect()
}
