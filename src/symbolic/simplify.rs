//! Readability rewrites for printed equations: expansion of small products
//! of sums, `c·X·sin²u + c·X·cos²u = c·X`, and `cos a cos b ± sin a sin b =
//! cos(a ∓ b)`. Every rewrite preserves value; none is used to decide an
//! identity (that is `identity.rs`'s job).

use std::collections::HashMap;

use super::arena::ExprArena;
use super::func::Func;
use super::node::{ExprId, Node};
use super::rational::Number;

/// Largest number of terms an expansion may produce.
const MAX_EXPANDED_TERMS: usize = 48;
/// Largest integer power of a sum that is expanded.
const MAX_EXPANDED_POWER: i64 = 4;

impl ExprArena {
    /// A more readable equal expression: the smaller (as a tree) of the
    /// expression with the trigonometric rules applied as it stands, and
    /// the fully expanded one with them applied. So `(k - m*w^2)^2` stays
    /// as it is, while `(a cos θ)^2 + (a sin θ)^2` collapses to `a^2`.
    pub fn simplify(&mut self, e: ExprId) -> ExprId {
        let mut memo: HashMap<ExprId, ExprId> = HashMap::new();
        for id in self.topological_order(&[e]) {
            let rebuilt = self.rebuild(id, &|c| memo.get(&c).copied().unwrap_or(c), &HashMap::new());
            let tidy = self.trig_rewrite(rebuilt);
            memo.insert(id, tidy);
        }
        let kept = memo.get(&e).copied().unwrap_or(e);
        let expanded = self.expand(e);
        let mut sizes = HashMap::new();
        if self.tree_size(expanded, &mut sizes) < self.tree_size(kept, &mut sizes) { expanded } else { kept }
    }

    /// Expands products of sums everywhere (within the size limits) and
    /// applies the trigonometric rules: the form to take common factors
    /// out of (`factor_terms`).
    pub fn expand(&mut self, e: ExprId) -> ExprId {
        let mut memo: HashMap<ExprId, ExprId> = HashMap::new();
        for id in self.topological_order(&[e]) {
            let rebuilt = self.rebuild(id, &|c| memo.get(&c).copied().unwrap_or(c), &HashMap::new());
            let expanded = self.expand_once(rebuilt);
            let tidy = self.trig_rewrite(expanded);
            memo.insert(id, tidy);
        }
        memo.get(&e).copied().unwrap_or(e)
    }

    /// Size of the expression written out as a tree (shared nodes counted
    /// each time they appear), memoised in `sizes`.
    fn tree_size(&self, e: ExprId, sizes: &mut HashMap<ExprId, usize>) -> usize {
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
    fn expand_once(&mut self, e: ExprId) -> ExprId {
        match self.node(e).clone() {
            Node::Pow([b, x]) => {
                let k = self.as_number(x).and_then(Number::as_integer);
                match (k, self.node(b)) {
                    (Some(k), Node::Add(ts))
                        if (2..=MAX_EXPANDED_POWER).contains(&k) && ts.len().pow(k as u32) <= MAX_EXPANDED_TERMS =>
                    {
                        let mut acc = b;
                        for _ in 1..k {
                            acc = self.distribute(acc, b).unwrap_or(acc);
                        }
                        acc
                    }
                    _ => e,
                }
            }
            Node::Mul(fs) => {
                // Denominators stay aside: `(a + b)/c` is not split into `a/c + b/c`.
                let (denominators, numerators): (Vec<ExprId>, Vec<ExprId>) =
                    fs.iter().partition(|&&f| self.is_denominator(f));
                let Some((&first, rest)) = numerators.split_first() else { return e };
                let mut acc = first;
                for &f in rest {
                    match self.distribute(acc, f) {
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

    fn is_denominator(&self, f: ExprId) -> bool {
        matches!(self.node(f), Node::Pow([_, e]) if self.as_number(*e).is_some_and(Number::is_negative))
    }

    /// A sum with the factors common to all its terms taken out:
    /// `a*b*x + a*b*y = a*b*(x + y)` (numeric coefficients stay inside).
    pub fn factor_terms(&mut self, e: ExprId) -> ExprId {
        let Node::Add(ts) = self.node(e).clone() else { return e };
        let parts: Vec<(Number, Vec<ExprId>)> = ts.iter().map(|&t| self.factors_of(t)).collect();
        // Common bases with the smallest integer exponent among the terms.
        let mut common: Vec<(ExprId, i64)> = Vec::new();
        for &f in &parts[0].1 {
            let (base, k) = self.base_and_integer_exponent(f);
            if k <= 0 {
                continue;
            }
            let mut min_k = k;
            let in_all = parts[1..].iter().all(|(_, fs)| {
                fs.iter().any(|&g| {
                    let (b, kk) = self.base_and_integer_exponent(g);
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
        self.intern_product_of_sum(factor, inner)
    }

    fn base_and_integer_exponent(&self, f: ExprId) -> (ExprId, i64) {
        match self.node(f) {
            Node::Pow([b, e]) => (*b, self.as_number(*e).and_then(Number::as_integer).unwrap_or(0)),
            _ => (f, 1),
        }
    }

    /// `factor * sum` without distributing a numeric factor over the sum.
    fn intern_product_of_sum(&mut self, factor: ExprId, sum: ExprId) -> ExprId {
        if self.as_number(factor).is_some() {
            return self.mul(&[factor, sum]);
        }
        self.mul(&[factor, sum])
    }

    /// `a * b` with both expanded as sums, or `None` if that is too large.
    fn distribute(&mut self, a: ExprId, b: ExprId) -> Option<ExprId> {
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
    fn trig_rewrite(&mut self, e: ExprId) -> ExprId {
        let mut current = e;
        for _ in 0..16 {
            let Node::Add(ts) = self.node(current).clone() else { return current };
            if ts.len() > 2 * MAX_EXPANDED_TERMS {
                return current;
            }
            match self.find_trig_pair(&ts) {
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
    fn find_trig_pair(&mut self, ts: &[ExprId]) -> Option<(usize, usize, ExprId)> {
        let parts: Vec<(Number, Vec<ExprId>)> = ts.iter().map(|&t| self.factors_of(t)).collect();
        for i in 0..ts.len() {
            for j in i + 1..ts.len() {
                if let Some(r) = self.combine(&parts[i], &parts[j]) {
                    return Some((i, j, r));
                }
            }
        }
        None
    }

    fn factors_of(&mut self, t: ExprId) -> (Number, Vec<ExprId>) {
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

    fn trig_arg(&self, f: ExprId, func: Func, power: i64) -> Option<ExprId> {
        let (base, k) = match self.node(f) {
            Node::Pow([b, e]) => (*b, self.as_number(*e).and_then(Number::as_integer)?),
            _ => (f, 1),
        };
        match self.node(base) {
            Node::Call(g, args) if *g == func && k == power => Some(args[0]),
            _ => None,
        }
    }

    fn combine(&mut self, a: &(Number, Vec<ExprId>), b: &(Number, Vec<ExprId>)) -> Option<ExprId> {
        // c·X·sin²u + c·X·cos²u = c·X
        for (x, y) in [(a, b), (b, a)] {
            if x.0 != y.0 || x.1.len() != y.1.len() {
                continue;
            }
            for (i, &f) in x.1.iter().enumerate() {
                let Some(u) = self.trig_arg(f, Func::Sin, 2) else { continue };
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
                x.1.iter().enumerate().filter_map(|(i, &f)| self.trig_arg(f, Func::Cos, 1).map(|u| (i, u))).collect();
            for p in 0..cosines.len() {
                for q in p + 1..cosines.len() {
                    let (ia, ua) = cosines[p];
                    let (ib, ub) = cosines[q];
                    let sa = self.call(Func::Sin, &[ua]);
                    let sb = self.call(Func::Sin, &[ub]);
                    let mut xr = x.1.clone();
                    xr.retain_indices(&[ia, ib]);
                    let mut yr = y.1.clone();
                    let (Some(ka), Some(kb)) = (yr.iter().position(|&g| g == sa), yr.iter().position(|&g| g == sb))
                    else {
                        continue;
                    };
                    yr.retain_indices(&[ka, kb]);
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
                x.1.iter().enumerate().filter_map(|(i, &f)| self.trig_arg(f, Func::Sin, 1).map(|u| (i, u))).collect();
            for &(i_sa, ua) in &sines {
                for (i_cb, &g) in x.1.iter().enumerate() {
                    let Some(ub) = self.trig_arg(g, Func::Cos, 1) else { continue };
                    if ub == ua {
                        continue;
                    }
                    let ca = self.call(Func::Cos, &[ua]);
                    let sb = self.call(Func::Sin, &[ub]);
                    let mut xr = x.1.clone();
                    xr.retain_indices(&[i_sa, i_cb]);
                    let mut yr = y.1.clone();
                    let (Some(ka), Some(kb)) = (yr.iter().position(|&h| h == ca), yr.iter().position(|&h| h == sb))
                    else {
                        continue;
                    };
                    yr.retain_indices(&[ka, kb]);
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

trait RemoveIndices {
    fn retain_indices(&mut self, remove: &[usize]);
}

impl RemoveIndices for Vec<ExprId> {
    /// Removes the elements at the given (distinct) indices.
    fn retain_indices(&mut self, remove: &[usize]) {
        let mut i = 0;
        self.retain(|_| {
            let keep = !remove.contains(&i);
            i += 1;
            keep
        });
    }
}
