//! `extremize`: the ends and constraints as written, checked against the
//! model (the independent variable, every coordinate at each end, once),
//! evaluated, and handed to the engine; what it refuses is put at the part
//! at fault.

use crate::Error;
use crate::engine::{EngineError, ExtremizeError, ExtremizeSettings, IntegralSetting, PathEndSetting};
use crate::syntax::ast::{Extremize, PathEnd};
use crate::syntax::diagnostic::Diagnostics;
use crate::syntax::span::Span;

use super::Session;
use super::commands::at;
use super::error::CommandError;
use super::report::Report;

impl Session {
    /// `mech extremize FILE`: every `extremize` command of source `id`, in
    /// order, on the model already loaded from it (`load_model_only`, then
    /// any `--set`); the file's other commands are not run.
    ///
    /// # Errors
    ///
    /// The first command's error, or [`CommandError::NoExtremize`] for a
    /// file without one.
    pub fn extremize_commands(&mut self, id: crate::syntax::source::SourceId) -> Result<Vec<Report>, Diagnostics> {
        let ast = crate::syntax::parse(self.sources(), id)?;
        let mut reports = Vec::new();
        for stmt in &ast.stmts {
            if let crate::syntax::ast::Stmt::Command(cmd) = stmt
                && matches!(cmd.kind, crate::syntax::ast::CommandKind::Extremize(_))
            {
                reports.push(self.execute(cmd)?);
            }
        }
        if reports.is_empty() {
            let name = self.sources().get(id).name.clone();
            return Err(CommandError::NoExtremize { name }.at(Span::new(id, 0, 0)).into());
        }
        Ok(reports)
    }

    /// `extremize from … to … [subject to …] [mesh N] [tol T]`.
    pub(super) fn extremize(&mut self, x: &Extremize, span: Span) -> Result<Report, Diagnostics> {
        let from = self.path_end(&x.from)?;
        let to = self.path_end(&x.to)?;
        let mut constraints = Vec::with_capacity(x.constraints.len());
        for (k, c) in x.constraints.iter().enumerate() {
            let name = c.name.as_ref().map_or_else(|| format!("lambda{}", k + 1), |n| n.name.clone());
            let value = self.constant(&c.value, "the value of an integral")?;
            constraints.push(IntegralSetting { name, integrand: c.integrand.clone(), value });
        }
        let mesh = match &x.mesh {
            None => None,
            Some(e) => {
                let count = self.constant(e, "`mesh`")?;
                if !(count >= 2.0 && count.fract() == 0.0 && count <= 1e6) {
                    return Err(CommandError::NotAMesh { count }.at(e.span).into());
                }
                Some(count as usize)
            }
        };
        let tol = match &x.tol {
            None => None,
            Some(e) => {
                let tol = self.constant(e, "`tol`")?;
                if !(tol > 0.0) {
                    return Err(CommandError::NotPositive { what: "`tol`".into() }.at(e.span).into());
                }
                Some(tol)
            }
        };
        let settings = ExtremizeSettings { from, to, constraints, mesh, tol };
        self.engine.extremize(&settings).map(Report::Extremal).map_err(|e| {
            let place = match &e {
                Error::Engine(EngineError::Extremize(
                    ExtremizeError::NameTaken { name }
                    | ExtremizeError::BadIntegrand { name }
                    | ExtremizeError::ConstraintUnreachable { name, .. },
                )) => x
                    .constraints
                    .iter()
                    .enumerate()
                    .find(|(k, c)| {
                        c.name.as_ref().map_or_else(|| format!("lambda{}", k + 1), |n| n.name.clone()) == *name
                    })
                    .map(|(_, c)| c.span),
                Error::Engine(EngineError::Extremize(ExtremizeError::NotIncreasing { .. })) => Some(x.to.at.span),
                Error::Engine(EngineError::Extremize(ExtremizeError::FreeAtBothEnds { coord })) => {
                    x.to.values.iter().find(|v| v.coord.name == *coord).map(|v| v.span)
                }
                _ => None,
            };
            at(e, place.unwrap_or(span))
        })
    }

    /// One end: the independent variable's value, and every coordinate's once.
    fn path_end(&self, end: &PathEnd) -> Result<PathEndSetting, Diagnostics> {
        let Some(system) = self.engine.system() else { return Err(at(EngineError::NoModel.into(), end.span)) };
        let model = &system.model;
        let expected = model.independent().to_string();
        if end.variable.name != expected {
            let found = end.variable.name.clone();
            return Err(CommandError::WrongIndependent { expected, found }.at(end.variable.span).into());
        }
        let coordinates: Vec<String> = model.coords.iter().map(|c| c.name.clone()).collect();
        let at_value = self.constant(&end.at, "the value at an end")?;
        let mut values: Vec<Option<Option<f64>>> = vec![None; coordinates.len()];
        for v in &end.values {
            let Some(index) = coordinates.iter().position(|c| *c == v.coord.name) else {
                let error = CommandError::EndNotCoordinate { name: v.coord.name.clone(), coordinates };
                return Err(error.at(v.coord.span).into());
            };
            if values[index].is_some() {
                return Err(CommandError::EndGivenTwice { name: v.coord.name.clone() }.at(v.span).into());
            }
            let value = match &v.value {
                Some(e) => Some(self.constant(e, "the value at an end")?),
                None => None,
            };
            values[index] = Some(value);
        }
        let mut out = Vec::with_capacity(values.len());
        for (value, name) in values.into_iter().zip(&coordinates) {
            match value {
                Some(v) => out.push(v),
                None => return Err(CommandError::EndMissing { name: name.clone() }.at(end.span).into()),
            }
        }
        Ok(PathEndSetting { at: at_value, values: out })
    }
}
