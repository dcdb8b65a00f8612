//! Lowering of moving frames (SPEC §10): `frame NAME rotating w about AXIS
//! [at POINT]`, `frame NAME accelerating R`, and the `in FRAME` that places a
//! particle's position or a field in one.

use pest::iterators::Pair;

use super::super::ast::{FrameMotion, Ident, ItemKind};
use super::{Lower, Lowered, Rule, child, parts};

impl Lower {
    /// `frame_stmt`.
    pub(super) fn lower_frame_stmt(&self, pair: Pair<'_, Rule>) -> Lowered<ItemKind> {
        let mut parts = parts(pair);
        let name = self.lower_defined_ident(child(&mut parts, "grammar: frame has a name"))?;
        let form = child(&mut parts, "grammar: frame is rotating or accelerating");
        let motion = match form.as_rule() {
            Rule::frame_rotating => {
                let mut parts = super::parts(form);
                let rate = self.lower_value(child(&mut parts, "grammar: rotating has a rate"))?;
                let axis = self.lower_value(child(&mut parts, "grammar: rotating has an axis"))?;
                let at = parts.next().map(|p| self.lower_value(p)).transpose()?;
                FrameMotion::Rotating { rate, axis, at }
            }
            Rule::frame_accelerating => FrameMotion::Accelerating(self.lower_single_expr(form)?),
            _ => return Err(self.internal(&form)),
        };
        Ok(ItemKind::Frame { name, motion })
    }

    /// An optional `frame_ref` (`in spin`) among a statement's remaining parts.
    pub(super) fn lower_frame_ref(&self, pair: Option<Pair<'_, Rule>>) -> Lowered<Option<Ident>> {
        let Some(pair) = pair else { return Ok(None) };
        if pair.as_rule() != Rule::frame_ref {
            return Err(self.internal(&pair));
        }
        Ok(Some(self.lower_ident(&child(&mut parts(pair), "grammar: in names a frame"))))
    }
}
