//! Inertia tensors asked for in commands (`inertia …`, `principal I`): the
//! tensor lowered in the model's scope, evaluated at the parameters'
//! values, and its principal axes found by `analysis::principal`.

use crate::Error;
use crate::analysis::principal::{check_physical, principal_axes};
use crate::model::{Model, Value};
use crate::symbolic::{ExprId, SymbolId};
use crate::syntax::ast::{Expr, Inertia};

use super::Engine;
use super::error::EngineError;
use super::report::{InertiaReport, PrincipalReport};

impl Engine {
    /// `inertia …`: the tensor about its point, the tensor about the centre
    /// of mass and the parallel-axis shift between them, with the principal
    /// moments and axes.
    ///
    /// # Errors
    ///
    /// As [`Engine::constant`] for any part (a type error, a part that
    /// depends on the motion or is not finite); [`EngineError::BadTensor`]
    /// if the eigenproblem fails.
    pub fn inertia(&self, inertia: &Inertia) -> Result<InertiaReport, Error> {
        let mut model = self.loaded()?.system.model.clone();
        let parts = model.lower_inertia(inertia).map_err(|err| self.invalid(err.to_diagnostic().into()))?;
        let vector = |v: &[ExprId]| -> Result<[f64; 3], Error> {
            let x = self.constants(&model, v, "an inertia tensor")?;
            Ok([x[0], x[1], x[2]])
        };
        let tensor = |rows: &[Vec<ExprId>]| -> Result<[[f64; 3]; 3], Error> {
            let entries: Vec<ExprId> = rows.iter().flatten().copied().collect();
            let x = self.constants(&model, &entries, "an inertia tensor")?;
            Ok([[x[0], x[1], x[2]], [x[3], x[4], x[5]], [x[6], x[7], x[8]]])
        };
        let mass = self.constants(&model, &[parts.mass], "a mass")?[0];
        let (centre, point) = (vector(&parts.centre)?, vector(&parts.point)?);
        let (about_centre, shift, tensor) =
            (tensor(&parts.about_centre)?, tensor(&parts.shift)?, tensor(&parts.tensor)?);
        let principal = principal_axes(&tensor).map_err(EngineError::BadTensor)?;
        Ok(InertiaReport { mass, centre, point, about_centre, shift, tensor, principal })
    }

    /// `principal I`: the principal moments, ascending, and axes of a
    /// symmetric 3 × 3 tensor.
    ///
    /// # Errors
    ///
    /// [`EngineError::NotATensor`] for anything but a 3 × 3 matrix,
    /// [`EngineError::BadTensor`] for one that is not symmetric; as
    /// [`Engine::constant`] for an entry that is not a constant.
    pub fn principal(&self, e: &Expr) -> Result<PrincipalReport, Error> {
        let tensor = self.constant_tensor(e)?;
        let principal = principal_axes(&tensor).map_err(EngineError::BadTensor)?;
        Ok(PrincipalReport { tensor, principal })
    }

    /// The value of a constant 3 × 3 matrix written in a command.
    ///
    /// # Errors
    ///
    /// As [`Engine::principal`].
    pub fn constant_tensor(&self, e: &Expr) -> Result<[[f64; 3]; 3], Error> {
        let mut model = self.loaded()?.system.model.clone();
        let value = model.lower_expression(e).map_err(|err| self.invalid(err.to_diagnostic().into()))?;
        let rows = match value {
            Value::Matrix(rows) if rows.len() == 3 && rows[0].len() == 3 => rows,
            other => return Err(EngineError::NotATensor { found: other.ty().to_string() }.into()),
        };
        let entries: Vec<ExprId> = rows.iter().flatten().copied().collect();
        let x = self.constants(&model, &entries, "a tensor")?;
        Ok([[x[0], x[1], x[2]], [x[3], x[4], x[5]], [x[6], x[7], x[8]]])
    }

    /// Checks that every 3-D body's inertia is one a body can have at the
    /// parameters' values: a symmetric tensor with no negative principal
    /// moment, none larger than the sum of the other two. Inertias that
    /// depend on the motion are left alone.
    ///
    /// # Errors
    ///
    /// [`EngineError::BadTensor`], located at the body's inertia.
    pub(super) fn check_body_tensors(&self, model: &Model, params: &[f64]) -> Result<(), Error> {
        let dynamic = dynamic_symbols(model);
        for body in &model.bodies {
            if body.inertia.len() < 3 || body.inertia.iter().any(|&e| model.arena.depends_on_any(e, &dynamic)) {
                continue;
            }
            let x: Vec<f64> = body.inertia.iter().map(|&e| model.eval_constant(e, params)).collect();
            let tensor = match x[..] {
                [a, b, c] => [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]],
                _ => [[x[0], x[1], x[2]], [x[3], x[4], x[5]], [x[6], x[7], x[8]]],
            };
            if tensor.iter().flatten().any(|v| !v.is_finite()) {
                continue;
            }
            if let Err(reason) = check_physical(&tensor) {
                let error = Error::from(EngineError::BadTensor(reason));
                return Err(self.invalid(error.to_diagnostics(Some(body.inertia_span))));
            }
        }
        Ok(())
    }

    /// The values of expressions of the parameters at their current values.
    ///
    /// # Errors
    ///
    /// [`EngineError::NotConstant`] for one that depends on t or the
    /// state, [`EngineError::NotFiniteConstant`] for NaN or an infinity.
    fn constants(&self, model: &Model, es: &[ExprId], what: &str) -> Result<Vec<f64>, Error> {
        let dynamic = dynamic_symbols(model);
        let params = self.parameter_values();
        es.iter()
            .map(|&e| {
                if model.arena.depends_on_any(e, &dynamic) {
                    return Err(EngineError::NotConstant { what: what.to_string() }.into());
                }
                let x = model.eval_constant(e, &params);
                if x.is_finite() {
                    Ok(x)
                } else {
                    Err(EngineError::NotFiniteConstant { what: what.to_string() }.into())
                }
            })
            .collect()
    }
}

/// Time, the coordinates and their derivatives: what a constant does not depend on.
fn dynamic_symbols(model: &Model) -> Vec<SymbolId> {
    std::iter::once(model.time).chain(model.coords.iter().flat_map(|c| [c.q, c.velocity, c.acceleration])).collect()
}
