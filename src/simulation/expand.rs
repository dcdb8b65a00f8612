//! Expansion of an expression into a sum of monomials, with like terms
//! collected exactly: the form in which the Euler–Lagrange F of a
//! mechanism loses the terms that cancel.
//!
//! The derived F of the planar chain holds products such as
//! `(Σ_k cos q_k q_k') sin q_j q_j'` (a velocity times a partial of a
//! position) that cancel against others only once every product is
//! multiplied out; [`super::prepare::Preparer`] distributes one level,
//! which misses most of them. Here every sum inside a product or an integer
//! power is multiplied out, monomials over the same atoms are merged with
//! exact rational coefficients, and `sin(x)² + cos(x)² = 1` is applied where
//! a pair of monomials differs only by it. For the chain this leaves the
//! closed form (`F_j = −g μ_j sin q_j − Σ_k c_jk (sin q_j cos q_k − cos q_j
//! sin q_k) q_k'²`), under half the arithmetic of the derived one.
//!
//! Expansion can grow without bound (`(a + b)^16`), so it works to a
//! budget and gives up (`None`) on an expression whose expansion is larger
//! than the budget; the caller then keeps its own form.

use std::collections::hash_map::Entry;
use std::hash::{Hash, Hasher};
use std::rc::Rc;

use crate::jit::FastMap;
use crate::symbolic::{ExprArena, ExprId, Func, Node, Number};

/// The most atoms in one monomial; an expression with a longer monomial is
/// not expanded.
const MAX_ATOMS: usize = 12;

/// A monomial: atoms (expressions that are not sums, products or integer
/// powers) with their nonzero integer exponents, sorted by atom, stored
/// inline (no allocation per monomial). Unused entries are zero.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
struct Monomial {
    len: u8,
    atoms: [(u32, i32); MAX_ATOMS],
}

impl Hash for Monomial {
    fn hash<H: Hasher>(&self, state: &mut H) {
        for &(atom, k) in &self.atoms[..usize::from(self.len)] {
            state.write_u64(u64::from(atom) << 32 | u64::from(k as u32));
        }
    }
}

impl Monomial {
    /// The monomial 1.
    const ONE: Monomial = Monomial { len: 0, atoms: [(0, 0); MAX_ATOMS] };

    /// `atom^k`.
    fn power(atom: ExprId, k: i64) -> Option<Monomial> {
        let mut m = Monomial::ONE;
        if k != 0 {
            m.atoms[0] = (atom.0, i32::try_from(k).ok()?);
            m.len = 1;
        }
        Some(m)
    }

    /// The atoms and their exponents.
    fn iter(&self) -> impl Iterator<Item = (ExprId, i64)> + '_ {
        self.atoms[..self.len as usize].iter().map(|&(a, k)| (ExprId(a), i64::from(k)))
    }

    /// `self^k`, `None` if an exponent overflows.
    fn pow(&self, k: i64) -> Option<Monomial> {
        let mut m = *self;
        for entry in &mut m.atoms[..m.len as usize] {
            entry.1 = i32::try_from(i64::from(entry.1) * k).ok()?;
        }
        Some(m)
    }

    /// The product (exponents of a common atom add), `None` beyond
    /// [`MAX_ATOMS`] atoms.
    fn times(&self, other: &Monomial) -> Option<Monomial> {
        let (a, b) = (&self.atoms[..self.len as usize], &other.atoms[..other.len as usize]);
        let mut out = Monomial::ONE;
        let mut n = 0;
        let mut push = |entry: (u32, i32)| {
            if n == MAX_ATOMS {
                return false;
            }
            out.atoms[n] = entry;
            n += 1;
            true
        };
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < b.len() {
            let ok = match a[i].0.cmp(&b[j].0) {
                std::cmp::Ordering::Less => {
                    i += 1;
                    push(a[i - 1])
                }
                std::cmp::Ordering::Greater => {
                    j += 1;
                    push(b[j - 1])
                }
                std::cmp::Ordering::Equal => {
                    let p = a[i].1.checked_add(b[j].1);
                    i += 1;
                    j += 1;
                    match p {
                        Some(0) => true,
                        Some(p) => push((a[i - 1].0, p)),
                        None => false,
                    }
                }
            };
            if !ok {
                return None;
            }
        }
        for &entry in a[i..].iter().chain(&b[j..]) {
            if !push(entry) {
                return None;
            }
        }
        out.len = n as u8;
        Some(out)
    }
}

/// `a · b` of coefficients, without a gcd when both are integers.
fn coefficient_product(a: Number, b: Number) -> Number {
    if let (Number::Rational(x, 1), Number::Rational(y, 1)) = (a, b)
        && let Some(p) = x.checked_mul(y)
    {
        return Number::Rational(p, 1);
    }
    a.mul(b)
}

/// `a + b` of coefficients, without a gcd when both are integers.
fn coefficient_sum(a: Number, b: Number) -> Number {
    if let (Number::Rational(x, 1), Number::Rational(y, 1)) = (a, b)
        && let Some(s) = x.checked_add(y)
    {
        return Number::Rational(s, 1);
    }
    a.add(b)
}

/// A sum of monomials with nonzero coefficients, no monomial twice, in the
/// order they first appeared (deterministic).
type Poly = Vec<(Monomial, Number)>;

/// The most terms of one polynomial, intermediate or final.
const MAX_TERMS: usize = 1 << 15;

/// The most monomial products of one [`Expander::expand`] call.
const MAX_WORK: usize = 1 << 22;

/// The largest integer power of a sum that is multiplied out.
const MAX_POWER: i64 = 8;

/// Flat sums of at least this many terms are kept whole in the first pass.
const BIG_SUM: usize = 4;

/// Expands expressions, remembering the expansion of every node it met
/// (the partial sums of a velocity recur in many entries of F).
///
/// The work is done in two passes with the same result. The first keeps
/// every sum of four or more terms (`BIG_SUM`) that is a factor whole, as an
/// atom: the products of a velocity `Σ_k cos q_k q_k'` by the partials of a
/// position cancel as wholes there, at a cost proportional to their number
/// rather than to their number times the length of the sum. The second
/// multiplies out the big sums left in the monomials that survive.
#[derive(Default)]
pub struct Expander {
    /// The first-pass expansion of each node met, `None` if it was over
    /// budget.
    memo: FastMap<ExprId, Option<Rc<Poly>>>,
    /// The full expansion of each big sum met.
    full: FastMap<ExprId, Option<Rc<Poly>>>,
    /// The result of each [`Expander::expand`] call so far (`M` is
    /// symmetric: each entry off the diagonal comes twice).
    results: FastMap<ExprId, Option<ExprId>>,
    /// Whether each sum met is a big flat sum.
    big: FastMap<ExprId, bool>,
}

impl Expander {
    /// An expander with nothing remembered yet.
    pub fn new() -> Expander {
        Expander::default()
    }

    /// `e` as a sum of monomials, or `None` when that takes more than the
    /// budget. Equal to `e` in value, up to rounding.
    pub fn expand(&mut self, arena: &mut ExprArena, e: ExprId) -> Option<ExprId> {
        if let Some(&result) = self.results.get(&e) {
            return result;
        }
        let result = self.expand_once(arena, e);
        self.results.insert(e, result);
        result
    }

    /// [`Expander::expand`] without the memo of results.
    fn expand_once(&mut self, arena: &mut ExprArena, e: ExprId) -> Option<ExprId> {
        let mut work = 0;
        let first = self.poly(arena, e, true, &mut work)?;
        // Second pass: multiply out the big sums the first one kept.
        let mut terms: Poly = Vec::new();
        for (monomial, c) in first.iter() {
            let mut product: Poly = vec![(Monomial::ONE, *c)];
            for (a, k) in monomial.iter() {
                let factor = if k > 0 && self.is_big_sum(arena, a) {
                    let sum = self.poly(arena, a, false, &mut work)?;
                    let mut power: Poly = vec![(Monomial::ONE, Number::ONE)];
                    for _ in 0..k {
                        power = multiply(&power, &sum, &mut work)?;
                    }
                    power
                } else {
                    vec![(Monomial::power(a, k)?, Number::ONE)]
                };
                product = multiply(&product, &factor, &mut work)?;
            }
            terms.extend(product);
            if terms.len() > 4 * MAX_TERMS {
                return None;
            }
        }
        let poly = collect(terms)?;
        let poly = pythagoras(arena, &poly);
        Some(build(arena, &poly))
    }

    /// The expansion of `e`, computed children first with an explicit
    /// stack; in the first pass (`keep_big_sums`) a big sum that is a factor
    /// or a base is an atom.
    fn poly(&mut self, arena: &ExprArena, e: ExprId, keep_big_sums: bool, work: &mut usize) -> Option<Rc<Poly>> {
        // `(id, false)`: visit the children; `(id, true)`: they are done.
        let mut stack = vec![(e, false)];
        while let Some((id, children_done)) = stack.pop() {
            if self.table(keep_big_sums).contains_key(&id) {
                continue;
            }
            if children_done {
                let poly = self.combine(arena, id, keep_big_sums, work).map(Rc::new);
                self.table_mut(keep_big_sums).insert(id, poly);
                continue;
            }
            stack.push((id, true));
            let children: &[ExprId] = match arena.node(id) {
                Node::Add(xs) | Node::Mul(xs) => xs,
                Node::Pow([base, exponent]) if integer_power(arena, *exponent).is_some_and(|k| k != 0) => {
                    std::slice::from_ref(base)
                }
                _ => &[],
            };
            let sum = matches!(arena.node(id), Node::Add(_));
            for &child in children {
                // Below a product or a power, a big sum is an atom in the
                // first pass and needs no expansion.
                if !self.table(keep_big_sums).contains_key(&child)
                    && (sum || !keep_big_sums || !self.is_big_sum(arena, child))
                {
                    stack.push((child, false));
                }
            }
        }
        self.table(keep_big_sums).get(&e).cloned().flatten()
    }

    /// The memo of the first pass or of full expansions.
    fn table(&self, keep_big_sums: bool) -> &FastMap<ExprId, Option<Rc<Poly>>> {
        if keep_big_sums { &self.memo } else { &self.full }
    }

    /// [`Expander::table`], to insert into.
    fn table_mut(&mut self, keep_big_sums: bool) -> &mut FastMap<ExprId, Option<Rc<Poly>>> {
        if keep_big_sums { &mut self.memo } else { &mut self.full }
    }

    /// Whether `id` is a big flat sum: at least [`BIG_SUM`] terms, none with
    /// a sum inside (a velocity `Σ_k cos q_k q_k'`, not a sum of products of
    /// velocities and partials, which the first pass must open).
    fn is_big_sum(&mut self, arena: &ExprArena, id: ExprId) -> bool {
        if !matches!(arena.node(id), Node::Add(terms) if terms.len() >= BIG_SUM) {
            return false;
        }
        *self.big.entry(id).or_insert_with(|| big_flat_sum(arena, id))
    }

    /// The expansion of `id` from those of its children.
    fn combine(&self, arena: &ExprArena, id: ExprId, keep_big_sums: bool, work: &mut usize) -> Option<Poly> {
        let memo = self.table(keep_big_sums);
        let below = !matches!(arena.node(id), Node::Add(_));
        let child = |c: &ExprId| {
            // `poly` decided (and remembered) which children are big sums.
            if keep_big_sums && below && self.big.get(c).copied().unwrap_or_else(|| big_flat_sum(arena, *c)) {
                Some(Rc::new(atom(*c)))
            } else {
                memo.get(c).cloned().flatten()
            }
        };
        match arena.node(id) {
            Node::Num(n) => Some(if n.is_zero() { Vec::new() } else { vec![(Monomial::ONE, *n)] }),
            Node::Add(terms) => {
                let mut all: Poly = Vec::new();
                for t in terms.iter() {
                    all.extend(child(t)?.iter().cloned());
                }
                *work += all.len();
                collect(all)
            }
            Node::Mul(factors) => {
                let mut product: Poly = vec![(Monomial::ONE, Number::ONE)];
                for f in factors.iter() {
                    product = multiply(&product, &*child(f)?, work)?;
                }
                Some(product)
            }
            Node::Pow([base, exponent]) => match integer_power(arena, *exponent) {
                Some(k) if k > 0 && (k <= MAX_POWER || !matches!(arena.node(*base), Node::Add(_))) => {
                    let base = child(base)?;
                    let mut power: Poly = vec![(Monomial::ONE, Number::ONE)];
                    for _ in 0..k {
                        power = multiply(&power, &base, work)?;
                    }
                    Some(power)
                }
                Some(k) if k < 0 => {
                    // A monomial's reciprocal is a monomial; anything else
                    // stays an atom, with its power.
                    let base_poly = child(base)?;
                    match base_poly.as_slice() {
                        [(monomial, c)] if !c.is_zero() => {
                            let inverse = c.recip().pow_exact(Number::int(-k))?;
                            Some(vec![(monomial.pow(k)?, inverse)])
                        }
                        _ => Some(vec![(Monomial::power(*base, k)?, Number::ONE)]),
                    }
                }
                _ => Some(atom(id)),
            },
            Node::Sym(_) | Node::Call(..) => Some(atom(id)),
        }
    }
}

/// Whether `id` is a big flat sum (see [`Expander::is_big_sum`]).
fn big_flat_sum(arena: &ExprArena, id: ExprId) -> bool {
    let Node::Add(terms) = arena.node(id) else { return false };
    let no_sum = |x: &ExprId| match arena.node(*x) {
        Node::Add(_) => false,
        Node::Pow([base, _]) => !matches!(arena.node(*base), Node::Add(_)),
        _ => true,
    };
    terms.len() >= BIG_SUM
        && terms.iter().all(|t| match arena.node(*t) {
            Node::Mul(factors) => factors.iter().all(no_sum),
            _ => no_sum(t),
        })
}

/// The exponent as an integer, if it is one.
fn integer_power(arena: &ExprArena, exponent: ExprId) -> Option<i64> {
    match arena.node(exponent) {
        Node::Num(n) => n.as_integer(),
        _ => None,
    }
}

/// The polynomial of one atom.
fn atom(id: ExprId) -> Poly {
    vec![(
        Monomial {
            len: 1,
            atoms: {
                let mut atoms = [(0, 0); MAX_ATOMS];
                atoms[0] = (id.0, 1);
                atoms
            },
        },
        Number::ONE,
    )]
}

/// Sorts terms by monomial and merges equal monomials, dropping zeros.
fn collect(terms: Poly) -> Option<Poly> {
    let mut out: Poly = Vec::with_capacity(terms.len());
    if terms.len() <= 1 {
        out = terms;
    } else {
        let mut index: FastMap<Monomial, usize> = FastMap::default();
        index.reserve(terms.len());
        for (monomial, c) in terms {
            match index.entry(monomial) {
                Entry::Occupied(entry) => {
                    let sum = &mut out[*entry.get()].1;
                    *sum = coefficient_sum(*sum, c);
                }
                Entry::Vacant(entry) => {
                    entry.insert(out.len());
                    out.push((monomial, c));
                }
            }
        }
    }
    out.retain(|(_, c)| !c.is_zero());
    (out.len() <= MAX_TERMS).then_some(out)
}

/// The product of two polynomials.
fn multiply(a: &Poly, b: &Poly, work: &mut usize) -> Option<Poly> {
    *work += a.len() * b.len();
    if *work > MAX_WORK || a.len() * b.len() > 4 * MAX_TERMS {
        return None;
    }
    let mut terms = Vec::with_capacity(a.len() * b.len());
    for (ma, ca) in a {
        for (mb, cb) in b {
            terms.push((ma.times(mb)?, coefficient_product(*ca, *cb)));
        }
    }
    collect(terms)
}

/// Applies `sin(x)² + cos(x)² = 1` to every pair of terms `c·m·sin(x)^a`
/// and `c·m·sin(x)^(a−2)·cos(x)²` (same coefficient, same rest), until none
/// is left.
fn pythagoras(arena: &ExprArena, poly: &Poly) -> Poly {
    // The cosine atom of each sine atom's argument, among the atoms present.
    let mut cosines: FastMap<ExprId, ExprId> = FastMap::default();
    for (monomial, _) in poly {
        for (a, _) in monomial.iter() {
            if let Node::Call(Func::Cos, args) = arena.node(a) {
                cosines.insert(args[0], a);
            }
        }
    }
    let mut poly = poly.clone();
    if cosines.is_empty() {
        return poly;
    }
    loop {
        let index: FastMap<&Monomial, usize> = poly.iter().enumerate().map(|(i, (m, _))| (m, i)).collect();
        let mut used = vec![false; poly.len()];
        let mut merged: Vec<(usize, usize, Monomial)> = Vec::new();
        for (i, (monomial, c)) in poly.iter().enumerate() {
            if used[i] {
                continue;
            }
            for (s, a) in monomial.iter() {
                let Node::Call(Func::Sin, args) = arena.node(s) else { continue };
                let Some(&cos) = cosines.get(&args[0]) else { continue };
                if a < 2 {
                    continue;
                }
                let Some(partner) = Monomial::power(s, -2)
                    .and_then(|m| monomial.times(&m))
                    .and_then(|reduced| Monomial::power(cos, 2).and_then(|m| reduced.times(&m)).map(|p| (reduced, p)))
                else {
                    continue;
                };
                let (reduced, partner) = partner;
                if let Some(&j) = index.get(&partner)
                    && !used[j]
                    && j != i
                    && poly[j].1 == *c
                {
                    used[i] = true;
                    used[j] = true;
                    merged.push((i, j, reduced));
                    break;
                }
            }
        }
        if merged.is_empty() {
            return poly;
        }
        let mut next: Poly = poly.iter().enumerate().filter(|(i, _)| !used[*i]).map(|(_, t)| *t).collect();
        next.extend(merged.into_iter().map(|(i, _, reduced)| (reduced, poly[i].1)));
        poly = collect(next).unwrap_or_default();
    }
}

/// The sum of the monomials, built in the arena.
fn build(arena: &mut ExprArena, poly: &Poly) -> ExprId {
    let terms: Vec<ExprId> = poly
        .iter()
        .map(|(monomial, c)| {
            let mut factors = Vec::with_capacity(usize::from(monomial.len) + 1);
            if !c.is_one() {
                factors.push(arena.num(*c));
            }
            for (a, k) in monomial.iter() {
                factors.push(if k == 1 { a } else { arena.powi(a, k) });
            }
            match factors.len() {
                0 => arena.one(),
                1 => factors[0],
                _ => arena.mul(&factors),
            }
        })
        .collect();
    match terms.len() {
        0 => arena.zero(),
        1 => terms[0],
        _ => arena.add(&terms),
    }
}
