//! Cheap rewrites of the derived expressions before they are compiled:
//! they remove arithmetic without adding function calls, and touch only
//! the top levels of each expression, so they cost far less than the
//! readability simplifier (and far less than the compile time they save).
//!
//! The main target is a cancellation the Euler–Lagrange form leaves in F:
//! ∂L/∂q_a holds terms proportional to q_a' that −(∂p_a/∂q_a) q_a' cancels
//! exactly (∂T/∂q_a = ½ Σ ∂_a M_bc q_b' q_c' and ∂p_a/∂q_a q_a' =
//! Σ_c ∂_a M_ac q_c' q_a'). In the derived DAG the two sides differ only in
//! where the factor q_a' sits (`m*(u*v' + w*v')` against `-m*(u + w)*v'`),
//! so taking common factors out of sums and distributing a product over its
//! sum where the pieces meet their negatives lets the canonical sum cancel
//! them. For the planar chain this removes about a third of F.

use std::collections::HashMap;

use crate::symbolic::{ExprArena, ExprId, Node};

/// The rewrites, with the factoring of each sum remembered (a sum such as
/// a velocity `Σ l cos(q_j) q_j'` recurs in many terms).
#[derive(Default)]
pub struct Preparer {
    factored: HashMap<ExprId, ExprId>,
}

impl Preparer {
    /// A preparer with nothing remembered yet.
    pub fn new() -> Preparer {
        Preparer::default()
    }

    /// `e` with like terms of its top-level sum exposed and cancelled (see
    /// the module docs); equal to `e` in value, up to rounding.
    ///
    /// Each term is distributed over its sum factor (when it has exactly
    /// one) only if one of the pieces is a like term of another term (kept
    /// whole or distributed); the others keep their compact factored form.
    pub fn cancel_terms(&mut self, arena: &mut ExprArena, e: ExprId) -> ExprId {
        let Node::Add(terms) = arena.node(e).clone() else { return self.factor_sum_factors(arena, e) };
        let factored: Vec<ExprId> = terms.iter().map(|&t| self.factor_sum_factors(arena, t)).collect();
        let pieces: Vec<Option<Vec<ExprId>>> = terms.iter().map(|&t| self.distributed(arena, t)).collect();
        // Every like-term key a term has, kept or distributed, with the
        // first term that has it and whether another term has it too.
        let mut owners: HashMap<Option<ExprId>, (usize, bool)> = HashMap::new();
        let mut piece_keys: Vec<Vec<Option<ExprId>>> = Vec::with_capacity(terms.len());
        for (i, (&t, ps)) in factored.iter().zip(&pieces).enumerate() {
            let kept = arena.split_coefficient(t).1;
            let ks: Vec<Option<ExprId>> = ps.iter().flatten().map(|&p| arena.split_coefficient(p).1).collect();
            for &k in ks.iter().chain([&kept]) {
                let owner = owners.entry(k).or_insert((i, false));
                if owner.0 != i {
                    owner.1 = true;
                }
            }
            piece_keys.push(ks);
        }
        let mut out = Vec::with_capacity(terms.len());
        for ((&t, ps), ks) in factored.iter().zip(pieces).zip(&piece_keys) {
            match ps {
                Some(ps) if ks.iter().any(|k| owners.get(k).is_some_and(|&(_, shared)| shared)) => out.extend(ps),
                _ => out.push(t),
            }
        }
        arena.add(&out)
    }

    /// A product with the common factors of each of its sum factors taken
    /// out (`c*(a*x + a*y)` → `c*a*(x + y)`), or a sum with its own taken
    /// out.
    pub fn factor_sum_factors(&mut self, arena: &mut ExprArena, t: ExprId) -> ExprId {
        match arena.node(t).clone() {
            Node::Mul(factors) if factors.iter().any(|&f| matches!(arena.node(f), Node::Add(_))) => {
                let factors: Vec<ExprId> = factors.iter().map(|&f| self.factor_sum(arena, f)).collect();
                arena.mul(&factors)
            }
            Node::Add(_) => self.factor_sum(arena, t),
            _ => t,
        }
    }

    /// [`ExprArena::factor_terms`], remembered.
    fn factor_sum(&mut self, arena: &mut ExprArena, e: ExprId) -> ExprId {
        if !matches!(arena.node(e), Node::Add(_)) {
            return e;
        }
        if let Some(&f) = self.factored.get(&e) {
            return f;
        }
        let f = match factor_common_nodes(arena, e) {
            Some(f) => f,
            None if has_common_factor(arena, e) => arena.factor_terms(e),
            None => e,
        };
        self.factored.insert(e, f);
        f
    }

    /// The pieces of `t = r * (s_1 + … + s_k)` with its only sum factor
    /// distributed, each with its own sum factors' common factors taken out.
    fn distributed(&mut self, arena: &mut ExprArena, t: ExprId) -> Option<Vec<ExprId>> {
        let Node::Mul(factors) = arena.node(t).clone() else { return None };
        let mut sums = factors.iter().enumerate().filter(|&(_, &f)| matches!(arena.node(f), Node::Add(_)));
        let (at, &sum) = sums.next()?;
        if sums.next().is_some() {
            return None;
        }
        let Node::Add(parts) = arena.node(sum).clone() else { return None };
        let rest: Vec<ExprId> = factors.iter().enumerate().filter(|&(i, _)| i != at).map(|(_, &f)| f).collect();
        let pieces = parts
            .iter()
            .map(|&part| {
                let mut piece_factors = rest.clone();
                piece_factors.push(part);
                let piece = arena.mul(&piece_factors);
                self.factor_sum_factors(arena, piece)
            })
            .collect();
        Some(pieces)
    }
}

/// The sum `e` with the factors that appear, as the same node, in every
/// one of its terms taken out by removing them from each term's factor
/// list (no division and no exponent arithmetic, unlike
/// [`ExprArena::factor_terms`]); `None` when there is no such factor.
fn factor_common_nodes(arena: &mut ExprArena, e: ExprId) -> Option<ExprId> {
    let Node::Add(terms) = arena.node(e).clone() else { return None };
    let factors_of = |arena: &ExprArena, t: ExprId| -> Vec<ExprId> {
        match arena.node(t) {
            Node::Mul(factors) => factors.to_vec(),
            _ => vec![t],
        }
    };
    let mut common: Vec<ExprId> = factors_of(arena, terms[0]);
    common.retain(|&f| !matches!(arena.node(f), Node::Num(_)));
    for &t in &terms[1..] {
        if common.is_empty() {
            return None;
        }
        let factors = factors_of(arena, t);
        common.retain(|f| factors.contains(f));
    }
    if common.is_empty() {
        return None;
    }
    let reduced: Vec<ExprId> = terms
        .iter()
        .map(|&t| {
            let mut rest = factors_of(arena, t);
            for f in &common {
                if let Some(i) = rest.iter().position(|g| g == f) {
                    rest.remove(i);
                }
            }
            match rest.len() {
                0 => arena.one(),
                1 => rest[0],
                _ => arena.mul(&rest),
            }
        })
        .collect();
    let inner = arena.add(&reduced);
    common.push(inner);
    Some(arena.mul(&common))
}

/// Whether some non-numeric base appears with a positive integer power in
/// every term of the sum `e` (what [`ExprArena::factor_terms`] takes out),
/// decided without building any node.
fn has_common_factor(arena: &ExprArena, e: ExprId) -> bool {
    let Node::Add(terms) = arena.node(e) else { return false };
    let bases_of = |t: &ExprId| -> Vec<ExprId> {
        let factors = match arena.node(*t) {
            Node::Mul(factors) => &factors[..],
            _ => std::slice::from_ref(t),
        };
        factors
            .iter()
            .filter_map(|&f| match arena.node(f) {
                Node::Num(_) => None,
                Node::Pow([base, exponent]) => match arena.node(*exponent) {
                    Node::Num(k) if k.as_integer().is_some_and(|k| k > 0) => Some(*base),
                    _ => None,
                },
                _ => Some(f),
            })
            .collect()
    };
    let mut common = bases_of(&terms[0]);
    for t in &terms[1..] {
        if common.is_empty() {
            return false;
        }
        let bases = bases_of(t);
        common.retain(|b| bases.contains(b));
    }
    !common.is_empty()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::symbolic::Func;

    #[test]
    fn a_distributed_factor_meets_its_negative_and_cancels() {
        // m*(u*v + w*v)/2 - m*(u + w)*v/2 + g*sin(x) = g*sin(x), with u, w
        // themselves products, as the Euler–Lagrange form leaves them.
        let mut arena = ExprArena::new();
        let [m, v, g, x, a, b] = ["m", "v", "g", "x", "a", "b"].map(|name| {
            let s = arena.symbol(name);
            arena.sym(s)
        });
        let sin_x = arena.call(Func::Sin, &[x]);
        let cos_x = arena.call(Func::Cos, &[x]);
        let u = arena.mul(&[a, sin_x]);
        let w = arena.mul(&[b, cos_x]);
        let half = arena.num(crate::symbolic::Number::ratio(1, 2));
        let uv = arena.mul(&[u, v]);
        let wv = arena.mul(&[w, v]);
        let inner = arena.add(&[uv, wv]);
        let first = arena.mul(&[half, m, inner]);
        let sum = arena.add(&[u, w]);
        let minus_half = arena.num(crate::symbolic::Number::ratio(-1, 2));
        let second = arena.mul(&[minus_half, m, sum, v]);
        let gravity = arena.mul(&[g, sin_x]);
        let e = arena.add(&[first, second, gravity]);
        assert_ne!(e, gravity, "the builders alone do not see the cancellation");
        assert_eq!(Preparer::new().cancel_terms(&mut arena, e), gravity);
    }

    #[test]
    fn terms_with_nothing_to_meet_keep_their_factored_form() {
        let mut arena = ExprArena::new();
        let [l, p, q] = ["l", "p", "q"].map(|name| {
            let s = arena.symbol(name);
            arena.sym(s)
        });
        let lp = arena.mul(&[l, p]);
        let lq = arena.mul(&[l, q]);
        let sum = arena.add(&[lp, lq]);
        let e = arena.add(&[sum, l]);
        let prepared = Preparer::new().cancel_terms(&mut arena, e);
        // l*p + l*q + l is one sum; its terms share `l`, but it is the
        // top level, whose terms are only factored, never merged.
        assert_eq!(prepared, e);
        let pq = arena.add(&[p, q]);
        let factored = arena.mul(&[l, pq]);
        assert_eq!(Preparer::new().factor_sum_factors(&mut arena, sum), factored);
    }
}
