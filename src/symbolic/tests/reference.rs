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
            Func::Min | Func::Max => {
                let difference = self.ref_sub(args[0], args[1]);
                let switch = self.ref_call(Func::Sign, &[difference]);
                let towards_a = (i == 0) == (f == Func::Max);
                let signed = if towards_a { switch } else { self.ref_neg(switch) };
                let one = self.one();
                let sum = self.ref_add(&[one, signed]);
                let half = self.num(Number::ratio(1, 2));
                self.ref_mul(&[half, sum])
            }
        }
    }
}

/// The simplifier as it was before its results were remembered per node and
/// its pairs of terms found by hashing (a verbatim copy, renamed `ref_*`; it
/// uses the current builders, which the test above compares on their own).
const MAX_EXPANDED_TERMS: usize = 48;
const MAX_EXPANDED_POWER: i64 = 4;

#[allow(dead_code)]
impl Reference {
    /// A more readable equal expression: the smaller (as a tree) of the
    /// expression with the trigonometric rules applied as it stands, and
    /// the fully expanded one with them applied. So `(k - m*w^2)^2` stays
    /// as it is, while `(a cos θ)^2 + (a sin θ)^2` collapses to `a^2`.
    fn ref_simplify(&mut self, e: ExprId) -> ExprId {
        let mut memo: HashMap<ExprId, ExprId> = HashMap::new();
        for id in self.topological_order(&[e]) {
            let rebuilt = self.rebuild(id, &|c| memo.get(&c).copied().unwrap_or(c), &HashMap::new());
            let tidy = self.ref_trig_rewrite(rebuilt);
            memo.insert(id, tidy);
        }
        let kept = memo.get(&e).copied().unwrap_or(e);
        let expanded = self.ref_expand(e);
        let mut sizes = HashMap::new();
        let best = if self.ref_tree_size(expanded, &mut sizes) < self.ref_tree_size(kept, &mut sizes) {
            expanded
        } else {
            kept
        };
        // Square roots combined afterwards (`radicals.rs`), added after the
        // simplifier was made fast: the same step on both.
        self.arena.radicals_combined(best)
    }

    /// Expands products of sums everywhere (within the size limits) and
    /// applies the trigonometric rules: the form to take common factors
    /// out of (`factor_terms`).
    fn ref_expand(&mut self, e: ExprId) -> ExprId {
        let mut memo: HashMap<ExprId, ExprId> = HashMap::new();
        for id in self.topological_order(&[e]) {
            let rebuilt = self.rebuild(id, &|c| memo.get(&c).copied().unwrap_or(c), &HashMap::new());
            let expanded = self.ref_expand_once(rebuilt);
            let tidy = self.ref_trig_rewrite(expanded);
            memo.insert(id, tidy);
        }
        memo.get(&e).copied().unwrap_or(e)
    }

    /// Size of the expression written out as a tree (shared nodes counted
    /// each time they appear), memoised in `sizes`.
    fn ref_tree_size(&self, e: ExprId, sizes: &mut HashMap<ExprId, usize>) -> usize {
        for id in self.topological_order(&[e]) {
            if sizes.contains_key(&id) {
                continue;
            }
            let s = 1 + self.node(id).children().iter().map(|c| sizes.get(c).copied().unwrap_or(1)).sum::<usize>();
            sizes.insert(id, s);
        }
        sizes.get(&e).copied().unwrap_or(1)
    }

    /// Distributes a product over sums in its factors (and small integer
    /// powers of sums), when the result stays small.
    fn ref_expand_once(&mut self, e: ExprId) -> ExprId {
        match self.node(e).clone() {
            Node::Pow([b, x]) => {
                let k = self.as_number(x).and_then(Number::as_integer);
                match (k, self.node(b)) {
                    (Some(k), Node::Add(ts))
                        if (2..=MAX_EXPANDED_POWER).contains(&k) && ts.len().pow(k as u32) <= MAX_EXPANDED_TERMS =>
                    {
                        let mut acc = b;
                        for _ in 1..k {
                            acc = self.ref_distribute(acc, b).unwrap_or(acc);
                        }
                        acc
                    }
                    _ => e,
                }
            }
            Node::Mul(fs) => {
                // Denominators stay aside: `(a + b)/c` is not split into `a/c + b/c`.
                let (denominators, numerators): (Vec<ExprId>, Vec<ExprId>) =
                    fs.iter().partition(|&&f| self.ref_is_denominator(f));
                let Some((&first, rest)) = numerators.split_first() else { return e };
                let mut acc = first;
                for &f in rest {
                    match self.ref_distribute(acc, f) {
                        Some(p) => acc = p,
                        None => return e,
                    }
                }
                if denominators.is_empty() {
                    return acc;
                }
                let mut all = denominators;
                all.push(acc);
                self.mul(&all)
            }
            _ => e,
        }
    }

    fn ref_is_denominator(&self, f: ExprId) -> bool {
        matches!(self.node(f), Node::Pow([_, e]) if self.as_number(*e).is_some_and(Number::is_negative))
    }

    /// A sum with the factors common to all its terms taken out:
    /// `a*b*x + a*b*y = a*b*(x + y)` (numeric coefficients stay inside).
    fn ref_factor_terms(&mut self, e: ExprId) -> ExprId {
        let Node::Add(ts) = self.node(e).clone() else { return e };
        let parts: Vec<(Number, Vec<ExprId>)> = ts.iter().map(|&t| self.ref_factors_of(t)).collect();
        // Common bases with the smallest integer exponent among the terms.
        let mut common: Vec<(ExprId, i64)> = Vec::new();
        for &f in &parts[0].1 {
            let (base, k) = self.ref_base_and_integer_exponent(f);
            if k <= 0 {
                continue;
            }
            let mut min_k = k;
            let in_all = parts[1..].iter().all(|(_, fs)| {
                fs.iter().any(|&g| {
                    let (b, kk) = self.ref_base_and_integer_exponent(g);
                    if b == base && kk > 0 {
                        min_k = min_k.min(kk);
                        true
                    } else {
                        false
                    }
                })
            });
            if in_all {
                common.push((base, min_k));
            }
        }
        if common.is_empty() {
            return e;
        }
        let factor_parts: Vec<ExprId> = common.iter().map(|&(b, k)| self.powi(b, k)).collect();
        let factor = self.mul(&factor_parts);
        let inverse = self.powi(factor, -1);
        let reduced: Vec<ExprId> = ts.iter().map(|&t| self.mul(&[t, inverse])).collect();
        let inner = self.add(&reduced);
        self.ref_intern_product_of_sum(factor, inner)
    }

    fn ref_base_and_integer_exponent(&self, f: ExprId) -> (ExprId, i64) {
        match self.node(f) {
            Node::Pow([b, e]) => (*b, self.as_number(*e).and_then(Number::as_integer).unwrap_or(0)),
            _ => (f, 1),
        }
    }

    /// `factor * sum` without distributing a numeric factor over the sum.
    fn ref_intern_product_of_sum(&mut self, factor: ExprId, sum: ExprId) -> ExprId {
        if self.as_number(factor).is_some() {
            return self.mul(&[factor, sum]);
        }
        self.mul(&[factor, sum])
    }

    /// `a * b` with both expanded as sums, or `None` if that is too large.
    fn ref_distribute(&mut self, a: ExprId, b: ExprId) -> Option<ExprId> {
        let terms = |arena: &ExprArena, x: ExprId| match arena.node(x) {
            Node::Add(ts) => ts.to_vec(),
            _ => vec![x],
        };
        let (ta, tb) = (terms(self, a), terms(self, b));
        if ta.len() * tb.len() > MAX_EXPANDED_TERMS {
            return None;
        }
        let mut products = Vec::with_capacity(ta.len() * tb.len());
        for &x in &ta {
            for &y in &tb {
                products.push(self.mul(&[x, y]));
            }
        }
        Some(self.add(&products))
    }

    /// Applies the trigonometric pair rules inside one sum until none fits.
    fn ref_trig_rewrite(&mut self, e: ExprId) -> ExprId {
        let mut current = e;
        for _ in 0..16 {
            let Node::Add(ts) = self.node(current).clone() else { return current };
            if ts.len() > 2 * MAX_EXPANDED_TERMS {
                return current;
            }
            match self.ref_find_trig_pair(&ts) {
                Some((i, j, replacement)) => {
                    let mut rest: Vec<ExprId> = ts.to_vec();
                    rest[i] = replacement;
                    rest.remove(j);
                    current = self.add(&rest);
                }
                None => return current,
            }
        }
        current
    }

    /// Finds two terms `i < j` of a sum that combine into one, and the result.
    fn ref_find_trig_pair(&mut self, ts: &[ExprId]) -> Option<(usize, usize, ExprId)> {
        let parts: Vec<(Number, Vec<ExprId>)> = ts.iter().map(|&t| self.ref_factors_of(t)).collect();
        for i in 0..ts.len() {
            for j in i + 1..ts.len() {
                if let Some(r) = self.ref_combine(&parts[i], &parts[j]) {
                    return Some((i, j, r));
                }
            }
        }
        None
    }

    fn ref_factors_of(&mut self, t: ExprId) -> (Number, Vec<ExprId>) {
        let (c, rest) = self.split_coefficient(t);
        let fs = match rest {
            None => Vec::new(),
            Some(r) => match self.node(r) {
                Node::Mul(fs) => fs.to_vec(),
                _ => vec![r],
            },
        };
        (c, fs)
    }

    fn ref_trig_arg(&self, f: ExprId, func: Func, power: i64) -> Option<ExprId> {
        let (base, k) = match self.node(f) {
            Node::Pow([b, e]) => (*b, self.as_number(*e).and_then(Number::as_integer)?),
            _ => (f, 1),
        };
        match self.node(base) {
            Node::Call(g, args) if *g == func && k == power => Some(args[0]),
            _ => None,
        }
    }

    fn ref_combine(&mut self, a: &(Number, Vec<ExprId>), b: &(Number, Vec<ExprId>)) -> Option<ExprId> {
        // c·X·sin²u + c·X·cos²u = c·X
        for (x, y) in [(a, b), (b, a)] {
            if x.0 != y.0 || x.1.len() != y.1.len() {
                continue;
            }
            for (i, &f) in x.1.iter().enumerate() {
                let Some(u) = self.ref_trig_arg(f, Func::Sin, 2) else { continue };
                let cos2 = {
                    let c = self.call(Func::Cos, &[u]);
                    self.powi(c, 2)
                };
                let mut xr = x.1.clone();
                xr.remove(i);
                if let Some(k) = y.1.iter().position(|&g| g == cos2) {
                    let mut yr = y.1.clone();
                    yr.remove(k);
                    if xr == yr {
                        let c = self.num(x.0);
                        xr.push(c);
                        return Some(self.mul(&xr));
                    }
                }
            }
        }
        // c·X·cos a·cos b ± c·X·sin a·sin b = c·X·cos(a ∓ b)
        for (x, y) in [(a, b), (b, a)] {
            let same = x.0 == y.0;
            let opposite = x.0 == y.0.neg();
            if !(same || opposite) || x.1.len() != y.1.len() {
                continue;
            }
            let cosines: Vec<(usize, ExprId)> =
                x.1.iter()
                    .enumerate()
                    .filter_map(|(i, &f)| self.ref_trig_arg(f, Func::Cos, 1).map(|u| (i, u)))
                    .collect();
            for p in 0..cosines.len() {
                for q in p + 1..cosines.len() {
                    let (ia, ua) = cosines[p];
                    let (ib, ub) = cosines[q];
                    let sa = self.call(Func::Sin, &[ua]);
                    let sb = self.call(Func::Sin, &[ub]);
                    let mut xr = x.1.clone();
                    xr.ref_retain_indices(&[ia, ib]);
                    let mut yr = y.1.clone();
                    let (Some(ka), Some(kb)) = (yr.iter().position(|&g| g == sa), yr.iter().position(|&g| g == sb))
                    else {
                        continue;
                    };
                    yr.ref_retain_indices(&[ka, kb]);
                    if xr != yr {
                        continue;
                    }
                    let arg = if same { self.sub(ua, ub) } else { self.add(&[ua, ub]) };
                    let cos = self.call(Func::Cos, &[arg]);
                    let c = self.num(x.0);
                    xr.push(c);
                    xr.push(cos);
                    return Some(self.mul(&xr));
                }
            }
        }
        // c·X·sin a·cos b − c·X·cos a·sin b = c·X·sin(a − b)
        for (x, y) in [(a, b), (b, a)] {
            if x.0 != y.0.neg() || x.1.len() != y.1.len() {
                continue;
            }
            let sines: Vec<(usize, ExprId)> =
                x.1.iter()
                    .enumerate()
                    .filter_map(|(i, &f)| self.ref_trig_arg(f, Func::Sin, 1).map(|u| (i, u)))
                    .collect();
            for &(i_sa, ua) in &sines {
                for (i_cb, &g) in x.1.iter().enumerate() {
                    let Some(ub) = self.ref_trig_arg(g, Func::Cos, 1) else { continue };
                    if ub == ua {
                        continue;
                    }
                    let ca = self.call(Func::Cos, &[ua]);
                    let sb = self.call(Func::Sin, &[ub]);
                    let mut xr = x.1.clone();
                    xr.ref_retain_indices(&[i_sa, i_cb]);
                    let mut yr = y.1.clone();
                    let (Some(ka), Some(kb)) = (yr.iter().position(|&h| h == ca), yr.iter().position(|&h| h == sb))
                    else {
                        continue;
                    };
                    yr.ref_retain_indices(&[ka, kb]);
                    if xr != yr {
                        continue;
                    }
                    let arg = self.sub(ua, ub);
                    let sin = self.call(Func::Sin, &[arg]);
                    let c = self.num(x.0);
                    xr.push(c);
                    xr.push(sin);
                    return Some(self.mul(&xr));
                }
            }
        }
        None
    }
}

trait RefRemoveIndices {
    fn ref_retain_indices(&mut self, remove: &[usize]);
}

impl RefRemoveIndices for Vec<ExprId> {
    fn ref_retain_indices(&mut self, remove: &[usize]) {
        let mut i = 0;
        self.retain(|_| {
            let keep = !remove.contains(&i);
            i += 1;
            keep
        });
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

/// Sums of products of sines and cosines of a few arguments, the shape of
/// the equations of motion of linked pendulums: every rule of the
/// simplifier meets partners here, and so do the attempts that fail.
#[derive(Debug, Clone)]
struct TrigSum(Vec<(i8, Vec<(u8, u8, u8)>)>);

fn trig_sum() -> impl Strategy<Value = TrigSum> {
    // (function 0..3: sin, cos, x, y; argument 0..4: x, y, x - y, x + y; power 1..3)
    let factor = (0u8..4, 0u8..4, 1u8..3);
    let term = (-3i8..4, prop::collection::vec(factor, 0..4));
    prop::collection::vec(term, 1..9).prop_map(TrigSum)
}

fn build_trig_sum(a: &mut ExprArena, t: &TrigSum, x: ExprId, y: ExprId) -> ExprId {
    let diff = a.sub(x, y);
    let sum = a.add2(x, y);
    let args = [x, y, diff, sum];
    let mut terms = Vec::new();
    for (c, factors) in &t.0 {
        let mut fs = vec![a.int(i64::from(*c))];
        for &(f, arg, power) in factors {
            let base = match f {
                0 => a.call(Func::Sin, &[args[arg as usize]]),
                1 => a.call(Func::Cos, &[args[arg as usize]]),
                2 => x,
                _ => y,
            };
            fs.push(a.powi(base, i64::from(power)));
        }
        terms.push(a.mul(&fs));
    }
    a.add(&terms)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    /// Simplifying and expanding several expressions in one arena (so that
    /// remembered results are reused) stores the nodes, and gives the
    /// results, that the previous simplifier did.
    #[test]
    fn simplify_stores_the_nodes_the_reference_stores(
        gs in prop::collection::vec(gen_expr(), 1..4),
        ts in prop::collection::vec(trig_sum(), 1..4),
    ) {
        let mut fast = ExprArena::new();
        let (x, y, sx, _) = start(&mut fast);
        let mut reference = Reference::default();
        let (rx, ry, rsx, _) = start(&mut reference);
        let mut got = Vec::new();
        let mut want = Vec::new();
        for g in &gs {
            let (e, re) = (build(&mut fast, g, x, y), build(&mut reference, g, rx, ry));
            let (d, rd) = (fast.diff(e, sx), reference.diff(re, rsx));
            for (e, re) in [(e, re), (d, rd), (e, re)] {
                got.push(fast.simplify(e));
                want.push(reference.ref_simplify(re));
                got.push(fast.expand(e));
                want.push(reference.ref_expand(re));
            }
        }
        for t in &ts {
            let (e, re) = (build_trig_sum(&mut fast, t, x, y), build_trig_sum(&mut reference, t, rx, ry));
            got.push(fast.simplify(e));
            want.push(reference.ref_simplify(re));
        }
        prop_assert_eq!(&got, &want);
        prop_assert_eq!(fast.len(), reference.len());
        for i in 0..fast.len() as u32 {
            prop_assert_eq!(fast.node(ExprId(i)), reference.node(ExprId(i)), "node {} differs", i);
        }
    }
}
