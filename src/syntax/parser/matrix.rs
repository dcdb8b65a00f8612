//! Lowering of matrix literals (`[[a, b], [c, d]]`, every row as long) and
//! of `inertia` expressions (SPEC §9): a shape or point masses, with
//! `rotated` and `about` each given at most once.

use pest::iterators::Pair;

use super::super::ast::{ExprKind, Inertia, InertiaSource};
use super::super::diagnostic::Diagnostic;
use super::expr::{Deep, node};
use super::{Lower, Lowered, Rule, child, once, parts};

impl Lower {
    /// `matrix`: rows of expressions, all of one length.
    pub(super) fn lower_matrix(&self, pair: Pair<'_, Rule>) -> Lowered<Deep> {
        let span = self.span(&pair);
        let (mut rows, mut depth) = (Vec::new(), 1);
        let mut first_len = None;
        for row in parts(pair) {
            let row_span = self.span(&row);
            let mut entries = Vec::new();
            for entry in parts(row) {
                let entry = self.lower_expr(entry)?;
                depth = depth.max(entry.depth + 1);
                entries.push(entry.expr);
            }
            match first_len {
                None => first_len = Some(entries.len()),
                Some(n) if n != entries.len() => {
                    return Err(Diagnostic::error(
                        row_span,
                        format!("this row has {} entries, the first row has {n}", entries.len()),
                    )
                    .with_hint("every row of a matrix is as long: `[[a, b], [c, d]]`"));
                }
                Some(_) => {}
            }
            rows.push(entries);
        }
        node(ExprKind::Matrix(rows), span, depth)
    }

    /// `inertia_expr`: `inertia SHAPE mass M … [rotated R] [about P]` or
    /// `inertia of particles [(m, P), …] [about P]`.
    pub(super) fn lower_inertia_expr(&self, pair: Pair<'_, Rule>) -> Lowered<Deep> {
        let inertia = self.lower_inertia(pair)?;
        let span = inertia.span;
        node(ExprKind::Inertia(Box::new(inertia)), span, 2)
    }

    /// The parts of an `inertia_expr`.
    pub(super) fn lower_inertia(&self, pair: Pair<'_, Rule>) -> Lowered<Inertia> {
        let span = self.span(&pair);
        let mut children = parts(pair);
        let what = child(&mut children, "grammar: inertia names a shape or particles");
        let source = match what.as_rule() {
            Rule::inertia_shape => {
                let mut shape_parts = parts(what);
                let shape = self.lower_ident(&child(&mut shape_parts, "grammar: a shape has a name"));
                let mass = self.lower_value(child(&mut shape_parts, "grammar: a shape has a mass"))?;
                let mut sizes = Vec::new();
                for size in shape_parts {
                    let mut size_parts = parts(size);
                    let word = self.lower_ident(&child(&mut size_parts, "grammar: a size starts with its word"));
                    let value = self.lower_value(child(&mut size_parts, "grammar: a size has a value"))?;
                    sizes.push((word, value));
                }
                InertiaSource::Shape { shape, mass, sizes }
            }
            Rule::inertia_particles => {
                let mut points = Vec::new();
                for point in parts(what) {
                    let mut point_parts = parts(point);
                    let mass = self.lower_value(child(&mut point_parts, "grammar: a point mass has a mass"))?;
                    let at = self.lower_value(child(&mut point_parts, "grammar: a point mass has a position"))?;
                    points.push((mass, at));
                }
                InertiaSource::Particles(points)
            }
            _ => return Err(self.internal(&what)),
        };
        let (mut rotated, mut about) = (None, None);
        let mut seen = Vec::new();
        for option in children {
            once(&mut seen, &option, self.span(&option))?;
            let rule = option.as_rule();
            let value = self.lower_single_expr(option)?;
            match rule {
                Rule::inertia_rotated => rotated = Some(value),
                _ => about = Some(value),
            }
        }
        Ok(Inertia { source, rotated, about, span })
    }
}
