//! Lowering of Poincaré sections: `poincare EXPR = c …` (one orbit) and
//! `plot poincare EXPR = c …` (a grid of orbits at one energy, overlaid);
//! their options come in any order, each at most once.

use pest::iterators::Pair;

use super::super::ast::{Overlay, Section};
use super::super::diagnostic::Diagnostic;
use super::{Lower, Lowered, Rule, child, once, parts};

impl Lower {
    /// `poincare_cmd`: `poincare EXPR = c [rising|falling]` and its options.
    pub(super) fn lower_poincare_cmd(&self, pair: Pair<'_, Rule>) -> Lowered<Section> {
        let mut options = parts(pair);
        let condition = self.lower_event_condition(child(&mut options, "grammar: poincare has a surface"))?;
        let mut section = Section { condition, count: None, plot: None, to: None };
        let mut seen = Vec::new();
        for option in options {
            once(&mut seen, &option, self.span(&option))?;
            match option.as_rule() {
                Rule::section_count => section.count = Some(self.lower_single_expr(option)?),
                Rule::section_plot => section.plot = Some(self.lower_axes(option)?),
                Rule::plot_file => section.to = Some(self.lower_plot_file(option)),
                _ => return Err(self.internal(&option)),
            }
        }
        Ok(section)
    }

    /// `plot_poincare`: `poincare EXPR = c [rising|falling]` and the options of an overlay.
    pub(super) fn lower_plot_poincare(&self, pair: Pair<'_, Rule>) -> Lowered<Overlay> {
        let mut options = parts(pair);
        let condition = self.lower_event_condition(child(&mut options, "grammar: poincare has a surface"))?;
        let mut overlay = Overlay { condition, axes: None, energy: None, grid: None, count: None };
        let mut seen = Vec::new();
        for option in options {
            let span = self.span(&option);
            match option.as_rule() {
                Rule::overlay_axes if overlay.axes.is_some() => {
                    return Err(Diagnostic::error(span, "the axes are given twice")
                        .with_hint("write one `A vs B`: the ordinate, then the abscissa"));
                }
                Rule::overlay_axes => overlay.axes = Some(self.lower_axes(option)?),
                Rule::section_count => {
                    once(&mut seen, &option, span)?;
                    overlay.count = Some(self.lower_single_expr(option)?);
                }
                Rule::overlay_energy => {
                    once(&mut seen, &option, span)?;
                    overlay.energy = Some(self.lower_single_expr(option)?);
                }
                Rule::overlay_grid => {
                    once(&mut seen, &option, span)?;
                    overlay.grid = Some(self.lower_single_expr(option)?);
                }
                _ => return Err(self.internal(&option)),
            }
        }
        Ok(overlay)
    }

    /// `A vs B` (in `section_plot` or `overlay_axes`): the ordinate and the abscissa.
    fn lower_axes(&self, pair: Pair<'_, Rule>) -> Lowered<(super::super::ast::Expr, super::super::ast::Expr)> {
        let mut axes = parts(pair);
        let y = self.lower_value(child(&mut axes, "grammar: an axis pair has an ordinate"))?;
        let x = self.lower_value(child(&mut axes, "grammar: an axis pair has an abscissa"))?;
        Ok((y, x))
    }
}
