//! The builders and differentiation as they were before they were made
//! fast (a verbatim copy, renamed `ref_*`), kept to test that the fast ones
//! store the same nodes in the same order: ids decide the order sums print
//! in, so equal results are not enough.

use std::collections::{BTreeMap, HashMap};
use std::ops::{Deref, DerefMut};

use proptest::prelude::*;

use super::super::rational::pi_multiple;
use super::*;

/// An arena built by the reference builders, with their own derivative memo.
#[derive(Default)]
pub(super) struct Reference {
    arena: ExprArena,
    memo: HashMap<(ExprId, SymbolId), ExprId>,
}

impl Deref for Reference {
    type Target = ExprArena;
    fn deref(&self) -> &ExprArena {
        &self.arena
    }
}

impl DerefMut for Reference {
    fn deref_mut(&mut self) -> &mut ExprArena {
        &mut self.arena
    }
}

#[allow(dead_code)]
impl Reference {
    fn ref_split_power(&mut self, id: ExprId) -> (ExprId, ExprId) {
        match self.node(id) {
            Node::Pow([b, e]) => (*b, *e),
            _ => (id, self.one()),
        }
    }

    /// The canonical sum of `terms`.
    fn ref_add(&mut self, terms: &[ExprId]) -> ExprId {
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
            out.push(self.ref_scale(c, rest));
        }
        out.sort();
        if !constant.is_zero() || out.is_empty() {
            out.insert(0, self.num(constant));
        }
        if out.len() == 1 { out[0] } else { self.intern(Node::Add(out.into())) }
    }

    /// `c * rest` where `rest` has no numeric coefficient of its own.
    fn ref_scale(&mut self, c: Number, rest: ExprId) -> ExprId {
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
    fn ref_mul(&mut self, factors: &[ExprId]) -> ExprId {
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
                let (b, e) = self.ref_split_power(f);
                groups.entry(b).or_default().push(e);
            }
            if coefficient.is_zero() {
                return self.zero();
            }
            pending.clear();
            let mut out = Vec::with_capacity(groups.len());
            for (base, exps) in std::mem::take(&mut groups) {
                let e = if exps.len() == 1 { exps[0] } else { self.ref_add(&exps) };
                let p = self.ref_pow(base, e);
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
                        let scaled: Vec<ExprId> = ts.iter().map(|&t| self.ref_mul(&[c, t])).collect();
                        return self.ref_add(&scaled);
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
    fn ref_pow(&mut self, base: ExprId, exponent: ExprId) -> ExprId {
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
                        let ne = self.ref_mul(&[be, exponent]);
                        return self.ref_pow(bb, ne);
                    }
                    Node::Mul(fs) => {
                        let parts: Vec<ExprId> = fs.iter().map(|&f| self.ref_pow(f, exponent)).collect();
                        return self.ref_mul(&parts);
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
    fn ref_call(&mut self, func: Func, args: &[ExprId]) -> ExprId {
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
            if let Some(minus_u) = self.ref_negative_form(u) {
                match func {
                    Func::Sin | Func::Tan | Func::Asin | Func::Atan | Func::Sinh | Func::Tanh | Func::Sign => {
                        let f = self.ref_call(func, &[minus_u]);
                        return self.ref_neg(f);
                    }
                    Func::Cos | Func::Cosh | Func::Abs => return self.ref_call(func, &[minus_u]),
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
    fn ref_negative_form(&mut self, u: ExprId) -> Option<ExprId> {
        match self.node(u).clone() {
            Node::Num(n) => n.is_negative().then(|| self.num(n.neg())),
            Node::Mul(fs) => {
                let negative = self.as_number(fs[0]).is_some_and(Number::is_negative);
                negative.then(|| self.ref_neg(u))
            }
            Node::Add(_) => {
                let m = self.ref_neg(u);
                (m < u).then_some(m)
            }
            _ => None,
        }
    }

    /// `-x`.
    fn ref_neg(&mut self, x: ExprId) -> ExprId {
        let m = self.int(-1);
        self.ref_mul(&[m, x])
    }

    /// `a - b`.
    fn ref_sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let nb = self.ref_neg(b);
        self.ref_add(&[a, nb])
    }

    /// `a / b`.
    fn ref_div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let m = self.int(-1);
        let inv = self.ref_pow(b, m);
        self.ref_mul(&[a, inv])
    }

    /// `x ^ n` for an integer `n`.
    fn ref_powi(&mut self, x: ExprId, n: i64) -> ExprId {
        let e = self.int(n);
        self.ref_pow(x, e)
    }

    /// `sqrt(x)`, stored as `x^(1/2)`.
    fn ref_sqrt(&mut self, x: ExprId) -> ExprId {
        let half = self.num(Number::ratio(1, 2));
        self.ref_pow(x, half)
    }

    /// `a + b`.
    fn ref_add2(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.ref_add(&[a, b])
    }

    /// `a * b`.
    fn ref_mul2(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.ref_mul(&[a, b])
    }

    /// ∂e/∂s. Subexpressions that do not contain `s` are skipped at once
    /// (free-symbol sets), and results are memoised, so differentiating a
    /// DAG costs about its size.
    fn ref_diff(&mut self, e: ExprId, s: SymbolId) -> ExprId {
        if !self.depends_on(e, s) {
            return self.zero();
        }
        if let Some(&d) = self.memo.get(&(e, s)) {
            return d;
        }
        let d = match self.node(e).clone() {
            Node::Num(_) => self.zero(),
            Node::Sym(x) => {
                if x == s {
                    self.one()
                } else {
                    self.zero()
                }
            }
            Node::Add(ts) => {
                let ds: Vec<ExprId> = ts.iter().map(|&t| self.ref_diff(t, s)).collect();
                self.ref_add(&ds)
            }
            Node::Mul(fs) => {
                let mut terms = Vec::new();
                for i in 0..fs.len() {
                    if !self.depends_on(fs[i], s) {
                        continue;
                    }
                    let di = self.ref_diff(fs[i], s);
                    let mut parts: Vec<ExprId> = fs.to_vec();
                    parts[i] = di;
                    terms.push(self.ref_mul(&parts));
                }
                self.ref_add(&terms)
            }
            Node::Pow([b, x]) => self.ref_diff_pow(b, x, s),
            Node::Call(f, args) => {
                let mut terms = Vec::new();
                for (i, &a) in args.iter().enumerate() {
                    if !self.depends_on(a, s) {
                        continue;
                    }
                    let outer = self.ref_partial_of_call(f, &args, i);
                    let inner = self.ref_diff(a, s);
                    terms.push(self.ref_mul(&[outer, inner]));
                }
                self.ref_add(&terms)
            }
        };
        self.memo.insert((e, s), d);
        d
    }

    fn ref_diff_pow(&mut self, b: ExprId, x: ExprId, s: SymbolId) -> ExprId {
        let db = self.ref_diff(b, s);
        if let Some(n) = self.as_number(x) {
            // d(b^n) = n b^(n-1) db
            let nm1 = self.num(n.add(Number::MINUS_ONE));
            let p = self.ref_pow(b, nm1);
            return self.ref_mul(&[x, p, db]);
        }
        // d(b^x) = b^x (dx log b + x db / b)
        let dx = self.ref_diff(x, s);
        let bx = self.ref_pow(b, x);
        let log_b = self.ref_call(Func::Log, &[b]);
        let t1 = self.ref_mul(&[dx, log_b]);
        let inv_b = self.ref_powi(b, -1);
        let t2 = self.ref_mul(&[x, db, inv_b]);
        let inner = self.ref_add(&[t1, t2]);
        self.ref_mul(&[bx, inner])
    }

    /// ∂f(args)/∂args[i] as an expression in the arguments.
    fn ref_partial_of_call(&mut self, f: Func, args: &[ExprId], i: usize) -> ExprId {
        let u = args[0];
        match f {
            Func::Sin => self.ref_call(Func::Cos, &[u]),
            Func::Cos => {
                let s = self.ref_call(Func::Sin, &[u]);
                self.ref_neg(s)
            }
            Func::Tan => {
                let t = self.ref_call(Func::Tan, &[u]);
                let t2 = self.ref_powi(t, 2);
                let one = self.one();
                self.ref_add(&[one, t2])
            }
            Func::Asin | Func::Acos => {
                let u2 = self.ref_powi(u, 2);
                let one = self.one();
                let r = self.ref_sub(one, u2);
                let mhalf = self.num(Number::ratio(-1, 2));
                let d = self.ref_pow(r, mhalf);
                if f == Func::Asin { d } else { self.ref_neg(d) }
            }
            Func::Atan => {
                let u2 = self.ref_powi(u, 2);
                let one = self.one();
                let r = self.ref_add(&[one, u2]);
                self.ref_powi(r, -1)
            }
            Func::Atan2 => {
                let (y, x) = (args[0], args[1]);
                let y2 = self.ref_powi(y, 2);
                let x2 = self.ref_powi(x, 2);
                let r2 = self.ref_add(&[x2, y2]);
                let inv = self.ref_powi(r2, -1);
                if i == 0 {
                    self.ref_mul(&[x, inv])
                } else {
                    let m = self.ref_mul(&[y, inv]);
                    self.ref_neg(m)
                }
            }
            Func::Sinh => self.ref_call(Func::Cosh, &[u]),
            Func::Cosh => self.ref_call(Func::Sinh, &[u]),
            Func::Tanh => {
                let t = self.ref_call(Func::Tanh, &[u]);
                let t2 = self.ref_powi(t, 2);
                let one = self.one();
                self.ref_sub(one, t2)
            }
            Func::Exp => self.ref_call(Func::Exp, &[u]),
            Func::Log => self.ref_powi(u, -1),
            Func::Abs => self.ref_call(Func::Sign, &[u]),
            Func::Sign => self.zero(),
        }
    }

}

/// What the random expressions are built with: the builders under test, or
/// the reference ones.
trait Builders {
    fn arena(&self) -> &ExprArena;
    fn constant(&mut self, n: Number) -> ExprId;
    fn sum(&mut self, a: ExprId, b: ExprId) -> ExprId;
    fn product(&mut self, a: ExprId, b: ExprId) -> ExprId;
    fn difference(&mut self, a: ExprId, b: ExprId) -> ExprId;
    fn quotient(&mut self, a: ExprId, b: ExprId) -> ExprId;
    fn power(&mut self, a: ExprId, k: i64) -> ExprId;
    fn root(&mut self, a: ExprId) -> ExprId;
    fn apply(&mut self, f: Func, a: ExprId) -> ExprId;
    fn derivative(&mut self, e: ExprId, s: SymbolId) -> ExprId;
}

impl Builders for ExprArena {
    fn arena(&self) -> &ExprArena {
        self
    }
    fn constant(&mut self, n: Number) -> ExprId {
        self.num(n)
    }
    fn sum(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.add2(a, b)
    }
    fn product(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.mul2(a, b)
    }
    fn difference(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.sub(a, b)
    }
    fn quotient(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.div(a, b)
    }
    fn power(&mut self, a: ExprId, k: i64) -> ExprId {
        self.powi(a, k)
    }
    fn root(&mut self, a: ExprId) -> ExprId {
        self.sqrt(a)
    }
    fn apply(&mut self, f: Func, a: ExprId) -> ExprId {
        self.call(f, &[a])
    }
    fn derivative(&mut self, e: ExprId, s: SymbolId) -> ExprId {
        self.diff(e, s)
    }
}

impl Builders for Reference {
    fn arena(&self) -> &ExprArena {
        &self.arena
    }
    fn constant(&mut self, n: Number) -> ExprId {
        self.num(n)
    }
    fn sum(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.ref_add2(a, b)
    }
    fn product(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.ref_mul2(a, b)
    }
    fn difference(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.ref_sub(a, b)
    }
    fn quotient(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.ref_div(a, b)
    }
    fn power(&mut self, a: ExprId, k: i64) -> ExprId {
        self.ref_powi(a, k)
    }
    fn root(&mut self, a: ExprId) -> ExprId {
        self.ref_sqrt(a)
    }
    fn apply(&mut self, f: Func, a: ExprId) -> ExprId {
        self.ref_call(f, &[a])
    }
    fn derivative(&mut self, e: ExprId, s: SymbolId) -> ExprId {
        self.ref_diff(e, s)
    }
}

/// `g` built with `b`, the way `tests::build` builds it.
fn build_with(b: &mut dyn Builders, g: &Gen, x: ExprId, y: ExprId) -> ExprId {
    match g {
        Gen::X => x,
        Gen::Y => y,
        Gen::Const(n, d) => b.constant(Number::ratio(*n as i64, *d as i64)),
        Gen::Add(p, q) => {
            let (p, q) = (build_with(b, p, x, y), build_with(b, q, x, y));
            b.sum(p, q)
        }
        Gen::Mul(p, q) => {
            let (p, q) = (build_with(b, p, x, y), build_with(b, q, x, y));
            b.product(p, q)
        }
        Gen::Sub(p, q) => {
            let (p, q) = (build_with(b, p, x, y), build_with(b, q, x, y));
            b.difference(p, q)
        }
        Gen::Div(p, q) => {
            let (p, q) = (build_with(b, p, x, y), build_with(b, q, x, y));
            b.quotient(p, q)
        }
        Gen::Pow(p, k) => {
            let p = build_with(b, p, x, y);
            b.power(p, *k as i64)
        }
        Gen::Half(p) => {
            let p = build_with(b, p, x, y);
            let sq = b.product(p, p);
            let one = b.constant(Number::ONE);
            let pos = b.sum(sq, one);
            b.root(pos)
        }
        Gen::Call(f, p) => {
            let p = build_with(b, p, x, y);
            let f = [Func::Sin, Func::Cos, Func::Atan, Func::Exp, Func::Tanh, Func::Sinh, Func::Sin, Func::Cos]
                [*f as usize];
            let p = if matches!(f, Func::Exp | Func::Sinh) { b.apply(Func::Sin, p) } else { p };
            b.apply(f, p)
        }
    }
}

/// Builds every expression of `gs` into one arena, then their first and
/// second derivatives, and returns the arena's nodes in id order.
fn nodes_after(b: &mut dyn Builders, gs: &[Gen], x: ExprId, y: ExprId, sx: SymbolId, sy: SymbolId) -> Vec<Node> {
    let es: Vec<ExprId> = gs.iter().map(|g| build_with(b, g, x, y)).collect();
    for &e in &es {
        let dx = b.derivative(e, sx);
        let dy = b.derivative(e, sy);
        b.derivative(dx, sy);
        b.derivative(dy, sy);
        // Sums of the expressions meet like terms and common factors.
        let s = b.sum(e, dx);
        b.product(s, dy);
    }
    let a = b.arena();
    (0..a.len() as u32).map(|i| a.node(ExprId(i)).clone()).collect()
}

/// Symbols x and y, and the constants 0 and 1 stored first: the reference
/// builders store 1 on their first product, the others when they need it.
fn start(a: &mut ExprArena) -> (ExprId, ExprId, SymbolId, SymbolId) {
    a.zero();
    a.one();
    let (sx, sy) = (a.symbol("x"), a.symbol("y"));
    (a.sym(sx), a.sym(sy), sx, sy)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn builders_and_derivatives_store_the_nodes_the_reference_stores(gs in prop::collection::vec(gen_expr(), 1..5)) {
        let mut fast = ExprArena::new();
        let (x, y, sx, sy) = start(&mut fast);
        let mut reference = Reference::default();
        let (rx, ry, rsx, rsy) = start(&mut reference);
        let got = nodes_after(&mut fast, &gs, x, y, sx, sy);
        let want = nodes_after(&mut reference, &gs, rx, ry, rsx, rsy);
        prop_assert_eq!(got.len(), want.len());
        for (i, (g, w)) in got.iter().zip(&want).enumerate() {
            prop_assert_eq!(g, w, "node {} differs", i);
        }
    }
}
