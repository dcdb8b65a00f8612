//! Lowering of units as written (`m/s^2`, `kg*m^2`, `(kg*m)/s^2`, the
//! `: m` of a coordinate): quotients and parentheses folded into integer
//! powers, so a [`UnitExpr`] is a flat list of named units with powers.

use pest::iterators::Pair;

use super::super::ast::{UnitExpr, UnitFactor};
use super::super::diagnostic::Diagnostic;
use super::{Lower, Lowered, Rule, child, parts};

/// The largest power a unit may carry once folded (`m^12` is plenty).
pub const MAX_UNIT_POWER: i32 = 12;

impl Lower {
    /// `coord_unit`: `angle` (an angle without a unit), or a unit. The pair
    /// is `(angle, unit)`; `rad` and `deg` are angles too, which `model`
    /// decides from the unit table.
    pub(super) fn lower_coord_unit(&self, pair: Pair<'_, Rule>) -> Lowered<(bool, Option<UnitExpr>)> {
        let unit = self.lower_unit(child(&mut parts(pair), "grammar: coord_unit holds a unit"))?;
        match unit.factors.as_slice() {
            [only] if only.name.name == "angle" && only.power == 1 => Ok((true, None)),
            _ => Ok((false, Some(unit))),
        }
    }

    /// `unit`: named units joined by `*`, `·` and `/`, left to right.
    pub(super) fn lower_unit(&self, pair: Pair<'_, Rule>) -> Lowered<UnitExpr> {
        let span = self.span(&pair);
        let mut factors = Vec::new();
        self.fold_unit(pair, 1, &mut factors)?;
        Ok(UnitExpr { factors, span })
    }

    /// Appends the factors of the `unit` pair, each power multiplied by `outer`.
    fn fold_unit(&self, pair: Pair<'_, Rule>, outer: i32, factors: &mut Vec<UnitFactor>) -> Lowered<()> {
        let mut sign = 1;
        for part in parts(pair) {
            match part.as_rule() {
                Rule::unit_op => sign = if part.as_str() == "/" { -1 } else { 1 },
                Rule::unit_power => self.fold_unit_power(part, outer * sign, factors)?,
                _ => return Err(self.internal(&part)),
            }
        }
        Ok(())
    }

    /// `unit_power`: a named or parenthesised unit and its optional power.
    fn fold_unit_power(&self, pair: Pair<'_, Rule>, outer: i32, factors: &mut Vec<UnitFactor>) -> Lowered<()> {
        let span = self.span(&pair);
        let mut inner = parts(pair);
        let base = child(&mut inner, "grammar: a unit power has a base");
        let power = match inner.next() {
            Some(exponent) => exponent.as_str().parse::<i32>().ok().filter(|p| p.abs() <= MAX_UNIT_POWER),
            None => Some(1),
        };
        let Some(power) = power.map(|p| p * outer).filter(|p| p.abs() <= MAX_UNIT_POWER) else {
            return Err(Diagnostic::error(span, "the power of this unit is too large")
                .with_hint(format!("powers of units go up to {MAX_UNIT_POWER}")));
        };
        match base.as_rule() {
            Rule::unit_name => factors.push(UnitFactor { name: self.lower_ident(&base), power }),
            Rule::unit => self.fold_unit(base, power, factors)?,
            _ => return Err(self.internal(&base)),
        }
        Ok(())
    }
}
