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
    pub fn add(&mut self, terms: &[ExprId]) -> ExprId {
        let mut flat = Vec::with_capacity(terms.len());
        for &t in terms {
            match self.node(t) {
                Node::Add(xs) => flat.extend_from_slice(xs),
                _ => flat.push(t),
            }
        }
        let mut constant = Number::ZERO;
        let mut groups: BTreeMap<ExprId, Number> = BTreeMap::new();
        for t in flat {
            match self.split_coefficient(t) {
                (c, None) => constant = constant.add(c),
                (c, Some(rest)) => {
                    let e = groups.entry(rest).or_insert(Number::ZERO);
                    *e = e.add(c);
                }
            }
        }
        let mut out: Vec<ExprId> = Vec::with_capacity(groups.len() + 1);
        for (rest, c) in groups {
            if c.is_zero() {
                continue;
            }
            out.push(self.scale(c, rest));
        }
        out.sort();
        if !constant.is_zero() || out.is_empty() {
            out.insert(0, self.num(constant));
        }
        if out.len() == 1 { out[0] } else { self.intern(Node::Add(out.into())) }
    }

    /// `c * rest` where `rest` has no numeric coefficient of its own.
    fn scale(&mut self, c: Number, rest: ExprId) -> ExprId {
        if c.is_one() {
            return rest;
        }
        let cid = self.num(c);
        let mut fs = vec![cid];
        match self.node(rest) {
            Node::Mul(xs) => fs.extend_from_slice(xs),
            _ => fs.push(rest),
        }
        self.intern(Node::Mul(fs.into()))
    }

    /// The canonical product of `factors`.
    pub fn mul(&mut self, factors: &[ExprId]) -> ExprId {
        let mut pending: Vec<ExprId> = factors.to_vec();
        let mut coefficient = Number::ONE;
        let mut groups: BTreeMap<ExprId, Vec<ExprId>> = BTreeMap::new();
        // Factors rebuilt from a group can themselves be numbers or products
        // (`sqrt(2)^2`, `sqrt(x*y)^2`); they go back through the loop.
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
                // A number times one sum distributes (`-(a - b) = b - a`), so
                // that negation and subtraction of sums stay canonical.
                if out.len() == 1 && !coefficient.is_one() {
                    if let Node::Add(ts) = self.node(out[0]).clone() {
                        let c = self.num(coefficient);
                        let scaled: Vec<ExprId> = ts.iter().map(|&t| self.mul(&[c, t])).collect();
                        return self.add(&scaled);
                    }
                }
                out.sort();
                if !coefficient.is_one() || out.is_empty() {
                    out.insert(0, self.num(coefficient));
                }
                return if out.len() == 1 { out[0] } else { self.intern(Node::Mul(out.into())) };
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
