//! Expressions written in commands (`print`, `plot`, `export`, constant
//! arguments): lowered in the model's scope into a scratch copy of the
//! model, so that the frozen system never grows, and evaluated through the
//! system's [`Valuation`](crate::derive::Valuation).

use crate::Error;
use crate::model::{Model, Value};
use crate::symbolic::{ExprArena, ExprId, SymbolId};
use crate::syntax::ast::Expr;

use super::Engine;
use super::error::EngineError;

/// Expressions lowered in the model's scope, in a scratch arena of their
/// own (a layer over the system's).
#[derive(Clone, Debug)]
pub struct Expressions {
    /// The arena the expressions live in.
    pub arena: ExprArena,
    /// Each expression's components: one for a scalar, two or three for a
    /// vector, a matrix's entries row by row.
    pub values: Vec<Vec<ExprId>>,
    /// For each expression that is a matrix, its entries per row.
    pub columns: Vec<Option<usize>>,
}

impl Expressions {
    /// Whether expression `i` is a scalar.
    pub fn is_scalar(&self, i: usize) -> bool {
        self.values.get(i).is_some_and(|v| v.len() == 1)
    }

    /// The scalar expression `i`, if it is one.
    pub fn scalar(&self, i: usize) -> Option<ExprId> {
        self.values.get(i).filter(|v| v.len() == 1).map(|v| v[0])
    }
}

impl Engine {
    /// Lowers expressions written in commands in the model's scope (its
    /// parameters, coordinates and their derivatives, `let`s, `fn`s,
    /// multipliers and the momenta `p_<coord>`).
    ///
    /// # Errors
    ///
    /// [`Error::Invalid`] for an unknown name, a type error or, in a model
    /// with units, a dimension mismatch (located in the expression),
    /// [`EngineError::NoModel`].
    pub fn expressions(&self, exprs: &[&Expr]) -> Result<Expressions, Error> {
        let mut lowered = self.model_expressions(exprs)?;
        let driven_by = &self.loaded()?.derived.driven_by;
        if driven_by.is_empty() {
            return Ok(lowered);
        }
        // The run's equations were derived with each input replaced by its
        // expression of t; read the expressions the same way.
        let mut model = self.scratch_model()?;
        model.arena = lowered.arena;
        let mut substitution = std::collections::HashMap::new();
        for (name, e) in driven_by {
            let Some(symbol) = model.params.iter().find(|p| p.input && p.name == *name).map(|p| p.symbol) else {
                continue;
            };
            if let Ok(Value::Scalar(s)) = model.lower_expression(e) {
                substitution.insert(symbol, s);
            }
        }
        for components in &mut lowered.values {
            for c in components.iter_mut() {
                *c = model.arena.substitute(*c, &substitution);
            }
        }
        lowered.arena = model.arena;
        Ok(lowered)
    }

    /// As [`Engine::expressions`], with the inputs read as the constants
    /// the model gives them, whatever the last run was driven by (for
    /// states of the model itself: its equilibria).
    ///
    /// # Errors
    ///
    /// As [`Engine::expressions`].
    pub(super) fn model_expressions(&self, exprs: &[&Expr]) -> Result<Expressions, Error> {
        let mut model = self.scratch_model()?;
        let (mut values, mut columns) = (Vec::with_capacity(exprs.len()), Vec::with_capacity(exprs.len()));
        for e in exprs {
            let value = model.lower_expression(e).map_err(|err| self.invalid(err.to_diagnostic().into()))?;
            // In a model with units, a command's expression is checked as the model's are.
            if let Some(dimensions) = &model.dimensions {
                dimensions.of_expression(e).map_err(|err| self.invalid(err.to_diagnostic().into()))?;
            }
            values.push(value.components());
            columns.push(value.columns());
        }
        Ok(Expressions { arena: model.arena, values, columns })
    }

    /// The value of a constant written in a command (`simulate 10`, `dt
    /// 0.01`, `set g = 1.62`): numbers, parameters, `pi`, functions.
    /// `what` names the argument for the error messages.
    ///
    /// # Errors
    ///
    /// As [`Engine::expressions`]; [`EngineError::NotANumber`] for a vector,
    /// [`EngineError::NotConstant`] for an expression of t or the state,
    /// [`EngineError::NotFiniteConstant`] for NaN or an infinity.
    pub fn constant(&self, e: &Expr, what: &str) -> Result<f64, Error> {
        let mut model = self.scratch_model()?;
        let value = model.lower_expression(e).map_err(|err| self.invalid(err.to_diagnostic().into()))?;
        let Value::Scalar(s) = value else {
            return Err(EngineError::NotANumber { what: what.to_string() }.into());
        };
        let dynamic: Vec<SymbolId> = std::iter::once(model.time)
            .chain(model.coords.iter().flat_map(|c| [c.q, c.velocity, c.acceleration]))
            .collect();
        if model.arena.depends_on_any(s, &dynamic) {
            return Err(EngineError::NotConstant { what: what.to_string() }.into());
        }
        let x = model.eval_constant(s, &self.parameter_values());
        if !x.is_finite() {
            return Err(EngineError::NotFiniteConstant { what: what.to_string() }.into());
        }
        Ok(x)
    }

    /// A scratch copy of the model: its scope, with an arena laid over the
    /// frozen system's.
    pub(super) fn scratch_model(&self) -> Result<Model, EngineError> {
        Ok(self.loaded()?.system.model.clone())
    }
}
