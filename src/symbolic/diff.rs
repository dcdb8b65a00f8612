//! Differentiation: partial derivatives memoised per (node, symbol), and
//! the total time derivative by the chain rule.

use std::collections::HashMap;

use super::arena::{ExprArena, FastMap};
use super::func::Func;
use super::node::{ExprId, Node};
use super::rational::Number;
use super::symbol::SymbolId;

/// What one differentiation has built, to skip building it again: the
/// product rule meets the same operands over and over (∂(X_i cos a)/∂q_b is
/// one product for every sum X_i with the same derivative), and a builder
/// given operands it was given before returns the node it returned then and
/// stores nothing, so skipping the call changes nothing but the time.
#[derive(Default)]
struct Seen {
    /// Products by their operands.
    products: FastMap<Box<[ExprId]>, ExprId>,
    /// Terms whose one-term sum was built (it is the term itself).
    single_sums: FastMap<ExprId, ()>,
}

impl ExprArena {
    /// ∂e/∂s. Subexpressions that do not contain `s` are skipped at once
    /// (free-symbol sets), and results are memoised, so differentiating a
    /// DAG costs about its size.
    ///
    /// Products and symbols are not memoised: a product's operands are never
    /// products, so differentiating it again costs one memo hit per operand
    /// (the cost stays linear in the DAG's edges), while most products are
    /// terms of one sum only, and remembering them all made the memo the
    /// largest and slowest table of a derivation. Rebuilding a product's
    /// derivative stores no new node: the builders find every node made the
    /// first time.
    pub fn diff(&mut self, e: ExprId, s: SymbolId) -> ExprId {
        self.diff_with(e, s, &mut Seen::default())
    }

    fn diff_with(&mut self, e: ExprId, s: SymbolId, seen: &mut Seen) -> ExprId {
        if !self.depends_on(e, s) {
            return self.zero();
        }
        let memoised = !matches!(self.node(e), Node::Mul(_) | Node::Sym(_));
        if memoised {
            if let Some(d) = self.known_derivative(e, s) {
                return d;
            }
        }
        let d = match self.node(e) {
            Node::Num(_) => self.zero(),
            &Node::Sym(x) => {
                if x == s {
                    self.one()
                } else {
                    self.zero()
                }
            }
            Node::Add(ts) => {
                // Terms free of `s` contribute nothing; the others are read
                // by index, so the node is not copied.
                let mut ds = Vec::with_capacity(ts.len());
                for i in 0..ts.len() {
                    let t = self.node(e).children()[i];
                    if self.depends_on(t, s) {
                        ds.push(self.diff_with(t, s, seen));
                    }
                }
                self.add(&ds)
            }
            Node::Mul(fs) => {
                // Products are short: their operands are copied to the stack.
                let (mut inline, mut spilled) = ([ExprId(0); 8], Vec::new());
                let parts: &mut [ExprId] = if fs.len() <= inline.len() {
                    inline[..fs.len()].copy_from_slice(fs);
                    &mut inline[..fs.len()]
                } else {
                    spilled.extend_from_slice(fs);
                    &mut spilled
                };
                let mut terms = Vec::with_capacity(1);
                for i in 0..parts.len() {
                    let f = parts[i];
                    if !self.depends_on(f, s) {
                        continue;
                    }
                    parts[i] = self.diff_with(f, s, seen);
                    let term = match seen.products.get(&parts[..]) {
                        Some(&p) => p,
                        None => {
                            let p = self.mul(parts);
                            seen.products.insert((&*parts).into(), p);
                            p
                        }
                    };
                    terms.push(term);
                    parts[i] = f;
                }
                match terms[..] {
                    [t] if seen.single_sums.contains_key(&t) => t,
                    [t] => {
                        let d = self.add(&terms);
                        seen.single_sums.insert(t, ());
                        d
                    }
                    _ => self.add(&terms),
                }
            }
            &Node::Pow([b, x]) => self.diff_pow(b, x, s, seen),
            Node::Call(f, args) => {
                let (f, args) = (*f, args.clone());
                let mut terms = Vec::new();
                for (i, &a) in args.iter().enumerate() {
                    if !self.depends_on(a, s) {
                        continue;
                    }
                    let outer = self.partial_of_call(f, &args, i);
                    let inner = self.diff_with(a, s, seen);
                    terms.push(self.mul(&[outer, inner]));
                }
                self.add(&terms)
            }
        };
        if memoised {
            self.remember_derivative(e, s, d);
        }
        d
    }

    fn diff_pow(&mut self, b: ExprId, x: ExprId, s: SymbolId, seen: &mut Seen) -> ExprId {
        let db = self.diff_with(b, s, seen);
        if let Some(n) = self.as_number(x) {
            // d(b^n) = n b^(n-1) db
            let nm1 = self.num(n.add(Number::MINUS_ONE));
            let p = self.pow(b, nm1);
            return self.mul(&[x, p, db]);
        }
        // d(b^x) = b^x (dx log b + x db / b)
        let dx = self.diff_with(x, s, seen);
        let bx = self.pow(b, x);
        let log_b = self.call(Func::Log, &[b]);
        let t1 = self.mul(&[dx, log_b]);
        let inv_b = self.powi(b, -1);
        let t2 = self.mul(&[x, db, inv_b]);
        let inner = self.add(&[t1, t2]);
        self.mul(&[bx, inner])
    }

    /// ∂f(args)/∂args[i] as an expression in the arguments.
    fn partial_of_call(&mut self, f: Func, args: &[ExprId], i: usize) -> ExprId {
        let u = args[0];
        match f {
            Func::Sin => self.call(Func::Cos, &[u]),
            Func::Cos => {
                let s = self.call(Func::Sin, &[u]);
                self.neg(s)
            }
            Func::Tan => {
                let t = self.call(Func::Tan, &[u]);
                let t2 = self.powi(t, 2);
                let one = self.one();
                self.add(&[one, t2])
            }
            Func::Asin | Func::Acos => {
                let u2 = self.powi(u, 2);
                let one = self.one();
                let r = self.sub(one, u2);
                let mhalf = self.num(Number::ratio(-1, 2));
                let d = self.pow(r, mhalf);
                if f == Func::Asin { d } else { self.neg(d) }
            }
            Func::Atan => {
                let u2 = self.powi(u, 2);
                let one = self.one();
                let r = self.add(&[one, u2]);
                self.powi(r, -1)
            }
            Func::Atan2 => {
                let (y, x) = (args[0], args[1]);
                let y2 = self.powi(y, 2);
                let x2 = self.powi(x, 2);
                let r2 = self.add(&[x2, y2]);
                let inv = self.powi(r2, -1);
                if i == 0 {
                    self.mul(&[x, inv])
                } else {
                    let m = self.mul(&[y, inv]);
                    self.neg(m)
                }
            }
            Func::Sinh => self.call(Func::Cosh, &[u]),
            Func::Cosh => self.call(Func::Sinh, &[u]),
            Func::Tanh => {
                let t = self.call(Func::Tanh, &[u]);
                let t2 = self.powi(t, 2);
                let one = self.one();
                self.sub(one, t2)
            }
            Func::Exp => self.call(Func::Exp, &[u]),
            Func::Log => self.powi(u, -1),
            Func::Abs => self.call(Func::Sign, &[u]),
            Func::Sign => self.zero(),
            // ∂min(a, b)/∂a = (1 − sign(a − b))/2, ∂min/∂b = (1 + sign(a − b))/2
            // (1/2 each where a = b); max the other way round.
            Func::Min | Func::Max => {
                let difference = self.sub(args[0], args[1]);
                let switch = self.call(Func::Sign, &[difference]);
                let towards_a = (i == 0) == (f == Func::Max);
                let signed = if towards_a { switch } else { self.neg(switch) };
                let one = self.one();
                let sum = self.add(&[one, signed]);
                let half = self.num(Number::ratio(1, 2));
                self.mul(&[half, sum])
            }
        }
    }

    /// The chain rule: Σ ∂e/∂s_i · rate_i, e.g. the total time derivative
    /// with `rates = [(t, 1), (q, q'), (q', q'')]`.
    pub fn chain(&mut self, e: ExprId, rates: &[(SymbolId, ExprId)]) -> ExprId {
        let mut terms = Vec::with_capacity(rates.len());
        let mut seen = Seen::default();
        for &(s, rate) in rates {
            if !self.depends_on(e, s) {
                continue;
            }
            let d = self.diff_with(e, s, &mut seen);
            terms.push(self.mul(&[d, rate]));
        }
        self.add(&terms)
    }

    /// Replaces symbols by expressions everywhere in `e`.
    pub fn substitute(&mut self, e: ExprId, map: &HashMap<SymbolId, ExprId>) -> ExprId {
        self.substitute_many(&[e], map)[0]
    }

    /// [`ExprArena::substitute`] of each of `es`, with the subexpressions
    /// they share rebuilt once (the entries of a mass matrix or a force
    /// vector share most of theirs).
    pub fn substitute_many(&mut self, es: &[ExprId], map: &HashMap<SymbolId, ExprId>) -> Vec<ExprId> {
        let keys: Vec<SymbolId> = map.keys().copied().collect();
        let mut memo: HashMap<ExprId, ExprId> = HashMap::new();
        for id in self.topological_order(es) {
            if !self.depends_on_any(id, &keys) {
                continue;
            }
            let new = self.rebuild(id, &|c| memo.get(&c).copied().unwrap_or(c), map);
            memo.insert(id, new);
        }
        es.iter().map(|e| memo.get(e).copied().unwrap_or(*e)).collect()
    }

    /// Rebuilds node `id` through the canonical builders with its children
    /// mapped by `child`, and symbols replaced from `map`.
    pub(super) fn rebuild(
        &mut self,
        id: ExprId,
        child: &dyn Fn(ExprId) -> ExprId,
        map: &HashMap<SymbolId, ExprId>,
    ) -> ExprId {
        match self.node(id).clone() {
            Node::Num(_) => id,
            Node::Sym(s) => map.get(&s).copied().unwrap_or(id),
            Node::Add(ts) => {
                let ts: Vec<ExprId> = ts.iter().map(|&t| child(t)).collect();
                self.add(&ts)
            }
            Node::Mul(fs) => {
                let fs: Vec<ExprId> = fs.iter().map(|&f| child(f)).collect();
                self.mul(&fs)
            }
            Node::Pow([b, e]) => {
                let (b, e) = (child(b), child(e));
                self.pow(b, e)
            }
            Node::Call(f, args) => {
                let args: Vec<ExprId> = args.iter().map(|&a| child(a)).collect();
                self.call(f, &args)
            }
        }
    }
}
