//! Readability: a sum whose every term holds a half-integer power of one
//! base B, as the Beltrami integral of the brachistochrone does,
//! `sqrt(Q) - y'^2/(2*g*sqrt(Q)*(h - y))`, is written B^p times the sum of
//! the terms divided by B^p, p the least of the powers, the quotients
//! integer powers of B, expanded: here `1/(2*g*(h - y)*sqrt(Q))`. Taken only
//! when it is smaller. It preserves value wherever B > 0 (where the square
//! roots are real, B^a B^b = B^(a+b) exactly).

use super::arena::ExprArena;
use super::node::{ExprId, Node};
use super::rational::Number;

/// How deep below the top sums are rewritten: the sum itself, the sums
/// among its terms' factors (`M q''` rows: the entry of M times q''; a
/// denominator), and those two levels further.
const DEPTH: usize = 4;

impl ExprArena {
    /// `e` with each sum near its top over its terms' common square root
    /// where that is smaller (see the module documentation), then what
    /// that left multiplied out if that is smaller still
    /// (`4g²(h-y)²·(…)/(8g²(h-y)³)`): the last step of `simplify`.
    pub(super) fn radicals_combined(&mut self, e: ExprId) -> ExprId {
        let combined = self.radicals_within(e, DEPTH);
        if combined == e {
            return e;
        }
        let expanded = self.multiplied_out(combined);
        if self.tree_size(expanded) < self.tree_size(combined) { expanded } else { combined }
    }

    fn radicals_within(&mut self, e: ExprId, depth: usize) -> ExprId {
        if depth == 0 {
            return e;
        }
        match self.node(e).clone() {
            Node::Add(terms) => {
                let inner: Vec<ExprId> = terms.iter().map(|&t| self.radicals_within(t, depth - 1)).collect();
                let rebuilt = if inner[..] == terms[..] { e } else { self.add(&inner) };
                self.over_common_radical(rebuilt)
            }
            Node::Mul(factors) => {
                let inner: Vec<ExprId> = factors.iter().map(|&f| self.radicals_within(f, depth - 1)).collect();
                if inner[..] == factors[..] { e } else { self.mul(&inner) }
            }
            // A quotient: its denominator's sums too (Cramer's a = F/M).
            Node::Pow([base, exponent]) => {
                let inner = self.radicals_within(base, depth - 1);
                if inner == base { e } else { self.pow(inner, exponent) }
            }
            _ => e,
        }
    }

    /// The sum `e` over its terms' common square root, when that is
    /// smaller; `e` itself otherwise (and for anything but a sum).
    fn over_common_radical(&mut self, e: ExprId) -> ExprId {
        let Node::Add(terms) = self.node(e).clone() else { return e };
        // Most sums have no square root in their first term: nothing to do.
        let bases = self.half_powers(terms[0]);
        if bases.is_empty() {
            return e;
        }
        let mut best = e;
        let mut best_size = self.tree_size(e);
        for (base, _) in bases {
            let powers: Option<Vec<Number>> = terms
                .iter()
                .map(|&t| self.half_powers(t).into_iter().find(|(b, _)| *b == base).map(|(_, p)| p))
                .collect();
            let Some(powers) = powers else { continue };
            let Some(least) =
                powers.iter().copied().min_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal))
            else {
                continue;
            };
            let exponent = self.num(least.neg());
            let divisor = self.pow(base, exponent);
            let mut quotients = Vec::with_capacity(terms.len());
            for &t in terms.iter() {
                let q = self.mul(&[t, divisor]);
                let q = self.expand(q);
                quotients.extend(self.distributed(q));
            }
            let inner = self.add(&quotients);
            let inner = self.expand(inner);
            let exponent = self.num(least);
            let common = self.pow(base, exponent);
            let combined = self.mul(&[common, inner]);
            let size = self.tree_size(combined);
            if size < best_size {
                (best, best_size) = (combined, size);
            }
        }
        best
    }

    /// A product with one sum among its factors as the sum of its terms
    /// each multiplied by the other factors (see [`Self::distributed`]).
    fn multiplied_out(&mut self, e: ExprId) -> ExprId {
        let terms = self.distributed(e);
        if terms.len() == 1 { terms[0] } else { self.add(&terms) }
    }

    /// A product with one sum among its factors as the terms of that sum
    /// each multiplied by the other factors (negative powers too, which
    /// expansion leaves alone), so that terms over one denominator cancel;
    /// anything else as it is.
    fn distributed(&mut self, e: ExprId) -> Vec<ExprId> {
        let Node::Mul(factors) = self.node(e).clone() else { return vec![e] };
        let sums: Vec<usize> = (0..factors.len()).filter(|&i| matches!(self.node(factors[i]), Node::Add(_))).collect();
        let [at] = sums[..] else { return vec![e] };
        let Node::Add(terms) = self.node(factors[at]).clone() else { return vec![e] };
        let others: Vec<ExprId> = factors.iter().enumerate().filter(|&(i, _)| i != at).map(|(_, &f)| f).collect();
        terms
            .iter()
            .map(|&t| {
                let mut parts = others.clone();
                parts.push(t);
                self.mul(&parts)
            })
            .collect()
    }

    /// The factors B^p of a term with p an odd multiple of ½.
    fn half_powers(&self, term: ExprId) -> Vec<(ExprId, Number)> {
        let factors: Vec<ExprId> = match self.node(term) {
            Node::Mul(fs) => fs.to_vec(),
            _ => vec![term],
        };
        factors
            .into_iter()
            .filter_map(|f| match self.node(f) {
                Node::Pow([b, p]) => {
                    let p = self.as_number(*p)?;
                    let twice = p.mul(Number::int(2)).as_integer()?;
                    (twice % 2 != 0).then_some((*b, p))
                }
                _ => None,
            })
            .collect()
    }
}
