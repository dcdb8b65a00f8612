//! Canonicalising constructors. Every compound node enters the arena
//! through these, so the forms documented on [`Node`] hold: sums and products
//! are flat and sorted, numbers are folded, like terms are collected, and
//! trivial powers disappear.

use std::collections::BTreeMap;

use super::arena::ExprArena;
use super::func::Func;
use super::node::{ExprId, Node};
use super::rational::{Number, pi_multiple};
use super::symbol::SymbolId;

impl ExprArena {
    /// A numeric constant (non-finite floats are not allowed: callers check).
    pub fn num(&mut self, n: Number) -> ExprId {
        debug_assert!(n.to_f64().is_finite(), "non-finite constant");
        self.intern(Node::Num(n))
    }

    /// An integer constant.
    pub fn int(&mut self, n: i64) -> ExprId {
        self.num(Number::int(n))
    }

    /// Zero.
    pub fn zero(&mut self) -> ExprId {
        self.int(0)
    }

    /// One.
    pub fn one(&mut self) -> ExprId {
        self.int(1)
    }

    /// A symbol leaf.
    pub fn sym(&mut self, s: SymbolId) -> ExprId {
        self.intern(Node::Sym(s))
    }

    /// The number behind `id`, if it is a constant.
    pub fn as_number(&self, id: ExprId) -> Option<Number> {
        match self.node(id) {
            Node::Num(n) => Some(*n),
            _ => None,
        }
    }

    /// True when `id` is the constant zero.
    pub fn is_zero(&self, id: ExprId) -> bool {
        self.as_number(id).is_some_and(Number::is_zero)
    }

    /// Splits a term into its numeric coefficient and the rest
    /// (`None` when the term is a plain number).
    pub fn split_coefficient(&mut self, id: ExprId) -> (Number, Option<ExprId>) {
        match self.node(id) {
            Node::Num(n) => (*n, None),
            Node::Mul(fs) => match self.node(fs[0]) {
                Node::Num(c) => {
                    let c = *c;
                    let rest: Vec<ExprId> = fs[1..].to_vec();
                    let rest = if rest.len() == 1 { rest[0] } else { self.intern(Node::Mul(rest.into())) };
                    (c, Some(rest))
                }
                _ => (Number::ONE, Some(id)),
            },
            _ => (Number::ONE, Some(id)),
        }
    }

    fn split_power(&mut self, id: ExprId) -> (ExprId, ExprId) {
        match self.node(id) {
            Node::Pow([b, e]) => (*b, *e),
            _ => (id, self.one()),
        }
    }

    /// The canonical sum of `terms`.
    ///
    /// Like terms are found by sorting the terms on their coefficient-free
    /// part (the factors after the number), so a term that meets no like
    /// term is kept as the node it is; only merged groups build new terms.
    pub fn add(&mut self, terms: &[ExprId]) -> ExprId {
        let mut flat = Vec::with_capacity(terms.len());
        let mut constant = Number::ZERO;
        for &t in terms {
            match self.node(t) {
                Node::Add(xs) => {
                    for &x in xs.iter() {
                        match self.node(x) {
                            Node::Num(n) => constant = constant.add(*n),
                            _ => flat.push(x),
                        }
                    }
                }
                Node::Num(n) => constant = constant.add(*n),
                _ => flat.push(t),
            }
        }
        if flat.len() == 1 && constant.is_zero() {
            self.store_coefficient_free_part(flat[0]);
            return flat[0];
        }
        // Equal terms meet first: sorted by (id, position), with no look at
        // the nodes (sums from differentiation repeat a few terms many times).
        let mut by_id: Vec<(ExprId, u32)> = flat.iter().enumerate().map(|(k, &t)| (t, k as u32)).collect();
        by_id.sort_unstable();
        // Each distinct term: (its coefficient-free part, first position, term, range in `by_id`).
        let mut distinct: Vec<(&[ExprId], u32, ExprId, (usize, usize))> = Vec::new();
        let mut i = 0;
        while i < by_id.len() {
            let j = i + by_id[i..].iter().take_while(|e| e.0 == by_id[i].0).count();
            distinct.push((self.coefficient_free(&flat[by_id[i].1 as usize]), by_id[i].1, by_id[i].0, (i, j)));
            i = j;
        }
        // Like terms meet next: sorted on the coefficient-free parts, each
        // group in the order its terms were given.
        distinct.sort_by(|x, y| x.0.cmp(y.0).then(x.1.cmp(&y.1)));
        // One entry per group of like terms: (first position, a member with
        // a coefficient if there is one, summed coefficient, group size).
        let mut groups: Vec<(u32, ExprId, Number, usize)> = Vec::new();
        let mut i = 0;
        while i < distinct.len() {
            let j = i + distinct[i..].iter().take_while(|d| d.0 == distinct[i].0).count();
            let run = &distinct[i..j];
            let size: usize = run.iter().map(|d| d.3.1 - d.3.0).sum();
            let with_coefficient = run.iter().map(|d| d.2).find(|&t| !self.coefficient_of(t).is_one());
            let mut c = Number::ZERO;
            if size > 1 {
                // The coefficients are added in the order the terms were given.
                let mut members: Vec<(u32, Number)> = run
                    .iter()
                    .flat_map(|d| by_id[d.3.0..d.3.1].iter().map(|&(t, k)| (k, self.coefficient_of(t))))
                    .collect();
                if run.len() > 1 {
                    members.sort_unstable_by_key(|m| m.0);
                }
                for (_, m) in members {
                    c = c.add(m);
                }
            }
            groups.push((run[0].1, with_coefficient.unwrap_or(run[0].2), c, size));
            i = j;
        }
        // The previous collection stored the coefficient-free part of every
        // term, in the order given; a part's later stores found it, so one
        // store per group, in the order of the groups' first terms, stores
        // the same nodes in the same order (see `store_coefficient_free_part`).
        groups.sort_by_key(|g| g.0);
        for g in &groups {
            self.store_coefficient_free_part(g.1);
        }
        let mut out: Vec<ExprId> = Vec::with_capacity(groups.len() + 1);
        let mut rebuilt: Vec<(ExprId, Number)> = Vec::new();
        for &(_, t, c, size) in &groups {
            if size == 1 {
                out.push(t);
            } else if !c.is_zero() {
                let rest = self.split_coefficient(t).1.unwrap_or(t);
                rebuilt.push((rest, c));
            }
        }
        // Merged terms are built in the order of their parts' ids.
        rebuilt.sort_by_key(|&(rest, _)| rest);
        for (rest, c) in rebuilt {
            out.push(self.scale(c, rest));
        }
        out.sort();
        if !constant.is_zero() || out.is_empty() {
            let c = self.num(constant);
            if out.is_empty() {
                return c;
            }
            let mut terms = Vec::with_capacity(out.len() + 1);
            terms.push(c);
            terms.extend_from_slice(&out);
            return self.intern(Node::Add(terms.into()));
        }
        if out.len() == 1 { out[0] } else { self.intern(Node::Add(out.into())) }
    }

    /// Stores the coefficient-free part of a term with a coefficient (most
    /// exist already), as the collection of like terms always has for
    /// every term: which nodes exist, and so the ids of nodes built later
    /// and the order sums print in, stay what they were.
    fn store_coefficient_free_part(&mut self, t: ExprId) {
        if let Node::Mul(fs) = self.node(t) {
            if fs.len() > 2 && matches!(self.node(fs[0]), Node::Num(_)) {
                let rest: Box<[ExprId]> = fs[1..].into();
                self.intern(Node::Mul(rest));
            }
        }
    }

    /// The factors of a term other than its numeric coefficient (`term`
    /// itself when it is no product): like terms have equal such parts.
    fn coefficient_free<'a>(&'a self, term: &'a ExprId) -> &'a [ExprId] {
        match self.node(*term) {
            Node::Mul(fs) if matches!(self.node(fs[0]), Node::Num(_)) => &fs[1..],
            Node::Mul(fs) => fs,
            _ => std::slice::from_ref(term),
        }
    }

    /// The numeric coefficient of a term that is not a number.
    fn coefficient_of(&self, term: ExprId) -> Number {
        match self.node(term) {
            Node::Mul(fs) => self.as_number(fs[0]).unwrap_or(Number::ONE),
            _ => Number::ONE,
        }
    }

    /// `c * rest` where `rest` has no numeric coefficient of its own.
    fn scale(&mut self, c: Number, rest: ExprId) -> ExprId {
        if c.is_one() {
            return rest;
        }
        let cid = self.num(c);
        let fs: Box<[ExprId]> = match self.node(rest) {
            Node::Mul(xs) => std::iter::once(cid).chain(xs.iter().copied()).collect(),
            _ => Box::new([cid, rest]),
        };
        self.intern(Node::Mul(fs))
    }

    /// The canonical product of `factors`.
    ///
    /// Factors are sorted on their base; a factor whose base occurs once is
    /// kept as the node it is, and only bases that occur more than once are
    /// raised to their summed exponent.
    pub fn mul(&mut self, factors: &[ExprId]) -> ExprId {
        if let &[a, b] = factors {
            if let Some(p) = self.mul_one_more(a, b) {
                return p;
            }
        }
        let mut coefficient = Number::ONE;
        let mut flat: Vec<ExprId> = Vec::with_capacity(factors.len() + 2);
        for &f in factors {
            match self.node(f) {
                Node::Mul(xs) => {
                    for &x in xs.iter() {
                        match self.node(x) {
                            Node::Num(n) => coefficient = coefficient.mul(*n),
                            _ => flat.push(x),
                        }
                    }
                }
                Node::Num(n) => coefficient = coefficient.mul(*n),
                _ => flat.push(f),
            }
        }
        if coefficient.is_zero() {
            return self.zero();
        }
        // A stable sort: the exponents of one base are added in the order given.
        flat.sort_by_key(|&f| self.base_of(f));
        let mut out: Vec<ExprId> = Vec::with_capacity(flat.len());
        let mut pending: Vec<ExprId> = Vec::new();
        let mut i = 0;
        while i < flat.len() {
            let base = self.base_of(flat[i]);
            let mut j = i + 1;
            while j < flat.len() && self.base_of(flat[j]) == base {
                j += 1;
            }
            if j == i + 1 {
                out.push(flat[i]);
            } else {
                let exps: Vec<ExprId> = flat[i..j].iter().map(|&f| self.split_power(f).1).collect();
                let e = self.add(&exps);
                let p = self.pow(base, e);
                match self.node(p) {
                    Node::Num(_) | Node::Mul(_) => pending.push(p),
                    _ => out.push(p),
                }
            }
            i = j;
        }
        if !pending.is_empty() {
            pending.extend(out);
            return self.mul_regrouped(pending, coefficient);
        }
        self.finish_product(out, coefficient)
    }

    /// `a * b` when one is a product (or a single factor) and the other a
    /// single factor whose base is new to it: the factor goes in its place
    /// among the others (what the general path gives, without its sorting).
    fn mul_one_more(&mut self, a: ExprId, b: ExprId) -> Option<ExprId> {
        let single = |arena: &ExprArena, x: ExprId| !matches!(arena.node(x), Node::Num(_) | Node::Mul(_));
        let (product, factor) = if single(self, b) {
            (a, b)
        } else if single(self, a) {
            (b, a)
        } else {
            return None;
        };
        let fs: &[ExprId] = match self.node(product) {
            Node::Mul(fs) => fs,
            Node::Num(_) => return None,
            _ => std::slice::from_ref(&product),
        };
        let base = self.base_of(factor);
        if fs.iter().any(|&f| self.base_of(f) == base) {
            return None;
        }
        let numbered = usize::from(matches!(self.node(fs[0]), Node::Num(_)));
        let at = numbered + fs[numbered..].partition_point(|&f| f < factor);
        let mut out: Vec<ExprId> = Vec::with_capacity(fs.len() + 1);
        out.extend_from_slice(&fs[..at]);
        out.push(factor);
        out.extend_from_slice(&fs[at..]);
        Some(self.intern(Node::Mul(out.into())))
    }

    /// The base of a factor (`b` of `b^e`, else the factor itself).
    fn base_of(&self, f: ExprId) -> ExprId {
        match self.node(f) {
            Node::Pow([b, _]) => *b,
            _ => f,
        }
    }

    /// The product of the numeric `coefficient` and `out`, canonical factors
    /// with distinct bases.
    fn finish_product(&mut self, mut out: Vec<ExprId>, coefficient: Number) -> ExprId {
        // A number times one sum distributes (`-(a - b) = b - a`), so
        // that negation and subtraction of sums stay canonical.
        if out.len() == 1 && !coefficient.is_one() {
            if let Node::Add(ts) = self.node(out[0]) {
                let ts = ts.to_vec();
                let c = self.num(coefficient);
                let scaled: Vec<ExprId> = ts.iter().map(|&t| self.mul(&[c, t])).collect();
                return self.add(&scaled);
            }
        }
        out.sort();
        if !coefficient.is_one() || out.is_empty() {
            let c = self.num(coefficient);
            if out.is_empty() {
                return c;
            }
            let mut factors = Vec::with_capacity(out.len() + 1);
            factors.push(c);
            factors.extend_from_slice(&out);
            return self.intern(Node::Mul(factors.into()));
        }
        if out.len() == 1 { out[0] } else { self.intern(Node::Mul(out.into())) }
    }

    /// The rest of [`ExprArena::mul`] when raising a base to its summed
    /// exponent gave a number or a product (`sqrt(2)^2`, `sqrt(x*y)^2`):
    /// those go back through the grouping until it settles.
    fn mul_regrouped(&mut self, mut pending: Vec<ExprId>, mut coefficient: Number) -> ExprId {
        let mut groups: BTreeMap<ExprId, Vec<ExprId>> = BTreeMap::new();
        for _round in 0..8 {
            let mut flat = Vec::with_capacity(pending.len());
            for &f in &pending {
                match self.node(f) {
                    Node::Mul(xs) => flat.extend_from_slice(xs),
                    _ => flat.push(f),
                }
            }
            for f in flat {
                if let Some(n) = self.as_number(f) {
                    coefficient = coefficient.mul(n);
                    continue;
                }
                let (b, e) = self.split_power(f);
                groups.entry(b).or_default().push(e);
            }
            if coefficient.is_zero() {
                return self.zero();
            }
            pending.clear();
            let mut out = Vec::with_capacity(groups.len());
            for (base, exps) in std::mem::take(&mut groups) {
                let e = if exps.len() == 1 { exps[0] } else { self.add(&exps) };
                let p = self.pow(base, e);
                match self.node(p) {
                    Node::Num(_) | Node::Mul(_) => pending.push(p),
                    _ => out.push(p),
                }
            }
            if pending.is_empty() {
                return self.finish_product(out, coefficient);
            }
            pending.extend(out);
        }
        // Unreachable in practice: eight rounds of re-grouping always settle.
        pending.sort();
        let c = self.num(coefficient);
        pending.insert(0, c);
        self.intern(Node::Mul(pending.into()))
    }

    /// `base ^ exponent`, canonical.
    pub fn pow(&mut self, base: ExprId, exponent: ExprId) -> ExprId {
        let e_num = self.as_number(exponent);
        if e_num.is_some_and(Number::is_zero) {
            return self.one();
        }
        if e_num.is_some_and(Number::is_one) {
            return base;
        }
        if let Some(b) = self.as_number(base) {
            if b.is_one() {
                return self.one();
            }
            if let Some(e) = e_num {
                if b.is_zero() && !e.is_negative() {
                    return self.zero();
                }
                if let Some(v) = b.pow_exact(e) {
                    return self.num(v);
                }
            }
        }
        if let Some(e) = e_num {
            if e.as_integer().is_some() {
                match self.node(base).clone() {
                    Node::Pow([bb, be]) => {
                        let ne = self.mul(&[be, exponent]);
                        return self.pow(bb, ne);
                    }
                    Node::Mul(fs) => {
                        let parts: Vec<ExprId> = fs.iter().map(|&f| self.pow(f, exponent)).collect();
                        return self.mul(&parts);
                    }
                    _ => {}
                }
            }
        }
        self.intern(Node::Pow([base, exponent]))
    }

    /// A function applied to arguments, with odd/even symmetries made
    /// canonical (`sin(-x) = -sin(x)`, `cos(-x) = cos(x)`) and exact values
    /// at zero folded.
    pub fn call(&mut self, func: Func, args: &[ExprId]) -> ExprId {
        debug_assert_eq!(args.len(), func.info().arity());
        if args.len() == 1 {
            let u = args[0];
            if self.is_zero(u) {
                match func {
                    Func::Sin
                    | Func::Tan
                    | Func::Asin
                    | Func::Atan
                    | Func::Sinh
                    | Func::Tanh
                    | Func::Abs
                    | Func::Sign => return self.zero(),
                    Func::Cos | Func::Cosh | Func::Exp => return self.one(),
                    _ => {}
                }
            }
            if let (Func::Sin | Func::Cos, Some(Number::Float(x))) = (func, self.as_number(u)) {
                // sin and cos of a multiple of π/2 are exact: cos(pi/2) is 0, not 6.1e-17.
                if let Some((p, q @ (1 | 2))) = pi_multiple(x.abs()) {
                    let quarter_turns = (p * (2 / q)).rem_euclid(4) as usize;
                    let sine = [0, 1, 0, -1][quarter_turns] * if x < 0.0 { -1 } else { 1 };
                    let cosine = [1, 0, -1, 0][quarter_turns];
                    let value = if func == Func::Sin { sine } else { cosine };
                    return self.num(Number::Rational(value, 1));
                }
            }
            if let Some(minus_u) = self.negative_form(u) {
                match func {
                    Func::Sin | Func::Tan | Func::Asin | Func::Atan | Func::Sinh | Func::Tanh | Func::Sign => {
                        let f = self.call(func, &[minus_u]);
                        return self.neg(f);
                    }
                    Func::Cos | Func::Cosh | Func::Abs => return self.call(func, &[minus_u]),
                    _ => {}
                }
            }
        }
        if let (Func::Min | Func::Max, &[a, b]) = (func, args) {
            // Symmetric: one order of the arguments, and min(a, a) = a.
            if a == b {
                return a;
            }
            if b < a {
                return self.intern(Node::Call(func, Box::new([b, a])));
            }
        }
        self.intern(Node::Call(func, args.into()))
    }

    /// `Some(-u)` when `-u` is the canonical one of the pair `{u, -u}`:
    /// for numbers and products the one with a positive coefficient, for
    /// sums the one stored first (a choice that never changes, so `cos(a-b)`
    /// and `cos(b-a)` are one node).
    fn negative_form(&mut self, u: ExprId) -> Option<ExprId> {
        match self.node(u).clone() {
            Node::Num(n) => n.is_negative().then(|| self.num(n.neg())),
            Node::Mul(fs) => {
                let negative = self.as_number(fs[0]).is_some_and(Number::is_negative);
                negative.then(|| self.neg(u))
            }
            Node::Add(_) => {
                let m = self.neg(u);
                (m < u).then_some(m)
            }
            _ => None,
        }
    }

    /// `-x`.
    pub fn neg(&mut self, x: ExprId) -> ExprId {
        let m = self.int(-1);
        self.mul(&[m, x])
    }

    /// `a - b`.
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let nb = self.neg(b);
        self.add(&[a, nb])
    }

    /// `a / b`.
    pub fn div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let m = self.int(-1);
        let inv = self.pow(b, m);
        self.mul(&[a, inv])
    }

    /// `x ^ n` for an integer `n`.
    pub fn powi(&mut self, x: ExprId, n: i64) -> ExprId {
        let e = self.int(n);
        self.pow(x, e)
    }

    /// `sqrt(x)`, stored as `x^(1/2)`.
    pub fn sqrt(&mut self, x: ExprId) -> ExprId {
        let half = self.num(Number::ratio(1, 2));
        self.pow(x, half)
    }

    /// `a + b`.
    pub fn add2(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.add(&[a, b])
    }

    /// `a * b`.
    pub fn mul2(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.mul(&[a, b])
    }
}
