//! Lowering of `extremize`: the two ends of the path (the independent
//! variable, then each coordinate's value or `free`), the isoperimetric
//! constraints, and the mesh and tolerance, options in any order, each at
//! most once.

use pest::iterators::Pair;

use super::super::ast::{EndValue, Extremize, IntegralCondition, PathEnd};
use super::{Lower, Lowered, Rule, child, once, parts};

impl Lower {
    /// `extremize_cmd`: `extremize from END to END [options]`.
    pub(super) fn lower_extremize_cmd(&self, pair: Pair<'_, Rule>) -> Lowered<Extremize> {
        let mut children = parts(pair);
        let from = self.lower_path_end(child(&mut children, "grammar: extremize has a first end"))?;
        let to = self.lower_path_end(child(&mut children, "grammar: extremize has a last end"))?;
        let mut extremize = Extremize { from, to, constraints: Vec::new(), mesh: None, tol: None };
        let mut seen = Vec::new();
        for option in children {
            let span = self.span(&option);
            match option.as_rule() {
                Rule::subject_to => {
                    once(&mut seen, &option, span)?;
                    for condition in parts(option) {
                        extremize.constraints.push(self.lower_integral_condition(condition)?);
                    }
                }
                Rule::extremize_mesh => {
                    once(&mut seen, &option, span)?;
                    extremize.mesh = Some(self.lower_single_expr(option)?);
                }
                Rule::extremize_tol => {
                    once(&mut seen, &option, span)?;
                    extremize.tol = Some(self.lower_single_expr(option)?);
                }
                _ => return Err(self.internal(&option)),
            }
        }
        Ok(extremize)
    }

    /// `path_end`: `x = a, y = ya, z free`.
    fn lower_path_end(&self, pair: Pair<'_, Rule>) -> Lowered<PathEnd> {
        let span = self.span(&pair);
        let mut children = parts(pair);
        let variable = self.lower_ident(&child(&mut children, "grammar: an end names the independent variable"));
        let at = self.lower_value(child(&mut children, "grammar: an end has a value of the independent variable"))?;
        let mut values = Vec::new();
        for value in children {
            let span = self.span(&value);
            let mut inner = parts(value);
            let coord = self.lower_ident(&child(&mut inner, "grammar: an end value names a coordinate"));
            let given = child(&mut inner, "grammar: an end value is `free` or `= value`");
            let value = match given.as_rule() {
                Rule::free_end => None,
                _ => Some(self.lower_value(given)?),
            };
            values.push(EndValue { coord, value, span });
        }
        Ok(PathEnd { variable, at, values, span })
    }

    /// `integral_condition`: `integral G = c [as lam]`.
    fn lower_integral_condition(&self, pair: Pair<'_, Rule>) -> Lowered<IntegralCondition> {
        let span = self.span(&pair);
        let mut children = parts(pair);
        let integrand = self.lower_value(child(&mut children, "grammar: an integral condition has an integrand"))?;
        let value = self.lower_value(child(&mut children, "grammar: an integral condition has a value"))?;
        let name = match children.next() {
            Some(name) => Some(self.lower_defined_ident(name)?),
            None => None,
        };
        Ok(IntegralCondition { integrand, value, name, span })
    }
}
