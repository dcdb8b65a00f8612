//! Readability rewrites for printed equations: expansion of small products
//! of sums, `c·X·sin²u + c·X·cos²u = c·X`, and `cos a cos b ± sin a sin b =
//! cos(a ∓ b)`. Every rewrite preserves value; none is used to decide an
//! identity (that is `identity.rs`'s job).

use std::hash::{Hash, Hasher};

use super::arena::{ExprArena, FastMap, FxHasher};
use super::func::Func;
use super::node::{ExprId, Node};
use super::rational::Number;

/// Largest number of terms an expansion may produce.
const MAX_EXPANDED_TERMS: usize = 48;
/// Largest integer power of a sum that is expanded.
const MAX_EXPANDED_POWER: i64 = 4;

/// The simplifier's results per node, kept in the arena so that printing
/// many expressions that share subexpressions (the rows of M q'' = F share
/// most of theirs) simplifies each shared node once. A node's simplified
/// forms never change once found: the builders are deterministic, and
/// building again what was built before stores nothing new.
///
/// Each layer of an arena has its own: a scratch layer reads the forms its
/// frozen base found (their ids are valid in it) and keeps the forms it
/// finds itself, so the shared base never changes.
#[derive(Clone, Debug, Default)]
pub(super) struct SimplifyMemo {
    /// Children simplified, then the trigonometric rules applied.
    tidy: FastMap<ExprId, ExprId>,
    /// Expanded (within the size limits), then the trigonometric rules applied.
    expanded: FastMap<ExprId, ExprId>,
    /// Size written out as a tree.
    sizes: FastMap<ExprId, usize>,
    /// A sum with the trigonometric rules applied.
    trig: FastMap<ExprId, ExprId>,
    /// Where each term's entry in `term_infos` is.
    term_index: FastMap<ExprId, u32>,
    /// What the trigonometric rules need of a term.
    term_infos: Vec<TermInfo>,
    /// Failed attempts of a rule on a term whose nodes were built (building
    /// them again would find them).
    replayed: FastMap<(ExprId, Rule), ()>,
}

/// What the trigonometric rules need of one term: its coefficient and
/// other factors, and the keys it offers as holder and as partner of each
/// rule (with the positions of the factors the rule replaces).
#[derive(Clone, Debug)]
struct TermInfo {
    part: (Number, Vec<ExprId>),
    holder: Vec<(TrigKey, (usize, usize))>,
    partner: Vec<(TrigKey, (usize, usize))>,
    /// Per rule (in [`Rule`] order): the term has the factors the rule
    /// starts from when it is the holder.
    material: [bool; 3],
}

/// Which of the simplifier's per-node forms.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Form {
    Tidy,
    Expanded,
}

impl SimplifyMemo {
    fn get(&self, form: Form, id: ExprId) -> Option<ExprId> {
        match form {
            Form::Tidy => self.tidy.get(&id).copied(),
            Form::Expanded => self.expanded.get(&id).copied(),
        }
    }

    fn insert(&mut self, form: Form, id: ExprId, value: ExprId) {
        match form {
            Form::Tidy => self.tidy.insert(id, value),
            Form::Expanded => self.expanded.insert(id, value),
        };
    }
}

impl ExprArena {
    /// A more readable equal expression: the smaller (as a tree) of the
    /// expression with the trigonometric rules applied as it stands, and
    /// the fully expanded one with them applied. So `(k - m*w^2)^2` stays
    /// as it is, while `(a cos θ)^2 + (a sin θ)^2` collapses to `a^2`.
    ///
    /// Each node's forms are computed once per arena and remembered, so
    /// simplifying many expressions costs the size of their union.
    pub fn simplify(&mut self, e: ExprId) -> ExprId {
        let kept = self.rewrite_bottom_up(e, Form::Tidy);
        let expanded = self.expand(e);
        let best = if self.tree_size(expanded) < self.tree_size(kept) { expanded } else { kept };
        self.radicals_combined(best)
    }

    /// The `form` of a node if known, in this layer or a base below it
    /// (entries made here stay here: the base is never changed).
    fn known_form(&self, form: Form, id: ExprId) -> Option<ExprId> {
        self.simplify_memo.get(form, id).or_else(|| self.base()?.known_form(form, id))
    }

    /// The remembered tree size of a node, in this layer or a base below it.
    fn known_size(&self, id: ExprId) -> Option<usize> {
        self.simplify_memo.sizes.get(&id).copied().or_else(|| self.base()?.known_size(id))
    }

    /// The remembered trigonometric rewrite of a sum, here or in a base.
    fn known_trig(&self, id: ExprId) -> Option<ExprId> {
        self.simplify_memo.trig.get(&id).copied().or_else(|| self.base()?.known_trig(id))
    }

    /// Expands products of sums everywhere (within the size limits) and
    /// applies the trigonometric rules: the form to take common factors
    /// out of (`factor_terms`).
    pub fn expand(&mut self, e: ExprId) -> ExprId {
        self.rewrite_bottom_up(e, Form::Expanded)
    }

    /// The form of `e`: every node below it not seen before is rebuilt
    /// from its children's forms, in increasing id order (children first),
    /// then expanded (for [`Form::Expanded`]) and tidied by the
    /// trigonometric rules.
    fn rewrite_bottom_up(&mut self, e: ExprId, form: Form) -> ExprId {
        if let Some(done) = self.known_form(form, e) {
            return done;
        }
        let mut children: Vec<ExprId> = Vec::new();
        for id in self.not_yet_rewritten(e, form) {
            children.clear();
            children.extend(self.node(id).children().iter().map(|&c| self.known_form(form, c).unwrap_or(c)));
            // A node rebuilt from its own children is itself (and building it
            // again stores nothing), so only changed nodes are rebuilt.
            let unchanged = children.iter().eq(self.node(id).children());
            let rebuilt = if unchanged { id } else { self.rebuild_with(id, &children) };
            let rewritten = if form == Form::Expanded { self.expand_once(rebuilt) } else { rebuilt };
            let tidy = self.trig_rewrite(rewritten);
            self.simplify_memo.insert(form, id, tidy);
        }
        self.known_form(form, e).unwrap_or(e)
    }

    /// The nodes below `e` (itself included) whose `form` is not known yet,
    /// in increasing id order; the walk stops at nodes whose form is known.
    fn not_yet_rewritten(&self, e: ExprId, form: Form) -> Vec<ExprId> {
        let mut seen: FastMap<ExprId, ()> = FastMap::default();
        let mut stack = vec![e];
        let mut out = Vec::new();
        while let Some(id) = stack.pop() {
            if seen.insert(id, ()).is_some() || self.known_form(form, id).is_some() {
                continue;
            }
            out.push(id);
            stack.extend(self.node(id).children().iter().copied().filter(|c| !seen.contains_key(c)));
        }
        out.sort_unstable();
        out
    }

    /// Node `id` rebuilt through the canonical builders from new children
    /// (in the node's order).
    fn rebuild_with(&mut self, id: ExprId, children: &[ExprId]) -> ExprId {
        match self.node(id) {
            Node::Num(_) | Node::Sym(_) => id,
            Node::Add(_) => self.add(children),
            Node::Mul(_) => self.mul(children),
            Node::Pow(_) => self.pow(children[0], children[1]),
            &Node::Call(f, _) => self.call(f, children),
        }
    }

    /// Size of the expression written out as a tree (shared nodes counted
    /// each time they appear, saturating), remembered per node.
    pub(super) fn tree_size(&mut self, e: ExprId) -> usize {
        if let Some(s) = self.known_size(e) {
            return s;
        }
        let mut seen: FastMap<ExprId, ()> = FastMap::default();
        let mut stack = vec![e];
        let mut todo = Vec::new();
        while let Some(id) = stack.pop() {
            if seen.insert(id, ()).is_some() || self.known_size(id).is_some() {
                continue;
            }
            todo.push(id);
            stack.extend(self.node(id).children().iter().copied().filter(|c| !seen.contains_key(c)));
        }
        todo.sort_unstable();
        for id in todo {
            let s = self
                .node(id)
                .children()
                .iter()
                .fold(1usize, |acc, &c| acc.saturating_add(self.known_size(c).unwrap_or(1)));
            self.simplify_memo.sizes.insert(id, s);
        }
        self.known_size(e).unwrap_or(1)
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
        if !matches!(self.node(e), Node::Add(_)) {
            return e;
        }
        if let Some(done) = self.known_trig(e) {
            return done;
        }
        let tidy = self.trig_rewrite_rounds(e);
        self.simplify_memo.trig.insert(e, tidy);
        tidy
    }

    /// [`ExprArena::trig_rewrite`] itself: one pair of terms at a time, at
    /// most 16 times.
    fn trig_rewrite_rounds(&mut self, e: ExprId) -> ExprId {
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

    /// Finds two terms `i < j` of a sum that combine into one, and the
    /// result: the first such pair in the order `(i, j)`, as trying
    /// [`ExprArena::combine`] on every pair in that order would find it.
    ///
    /// The pairs that combine are found by sorting the keys each term
    /// offers (see [`TrigKey`]), not by trying every pair. The attempts the
    /// pairwise search made before that pair built nodes even when they
    /// failed (`cos(u)^2` for a term with `sin(u)^2`, ...); those are built
    /// here too, in the same order (see [`ExprArena::replay_attempt`]), so
    /// which nodes exist, and the order sums print in, do not change.
    fn find_trig_pair(&mut self, ts: &[ExprId]) -> Option<(usize, usize, ExprId)> {
        let infos: Vec<u32> = ts.iter().map(|&t| self.term_info(t)).collect();
        let memo = &self.simplify_memo;
        let info = |k: usize| &memo.term_infos[infos[k] as usize];
        // Without a term that a rule could start from, no pair combines and
        // no attempt is made.
        if !(0..ts.len()).any(|k| info(k).material.iter().any(|&m| m)) {
            return None;
        }
        let first = first_combining_pair(ts.len(), &info);
        // Terms by (number of factors, coefficient): a failing attempt of a
        // rule builds nodes only for a partner alike in these.
        let class_of = |len: usize, c: Number| {
            let mut h = FxHasher::default();
            len.hash(&mut h);
            c.hash(&mut h);
            h.finish()
        };
        let mut classes: Vec<(u64, usize)> =
            (0..ts.len()).map(|k| (class_of(info(k).part.1.len(), info(k).part.0), k)).collect();
        classes.sort_unstable();
        let first_other = |len: usize, c: Number, k: usize| -> Option<usize> {
            let h = class_of(len, c);
            let from = classes.partition_point(|&(g, _)| g < h);
            classes[from..]
                .iter()
                .take_while(|&&(g, _)| g == h)
                .map(|&(_, q)| q)
                .find(|&q| q != k && info(q).part.1.len() == len && info(q).part.0 == c)
        };
        // The first attempt of each term in each role, by (pair, place in `combine`).
        let mut attempts: Vec<((usize, usize, usize), usize, Rule)> = Vec::new();
        for k in 0..ts.len() {
            let TermInfo { part, material, .. } = info(k);
            if !material.iter().any(|&m| m) {
                continue;
            }
            let len = part.1.len();
            let same = first_other(len, part.0, k);
            let opposite = first_other(len, part.0.neg(), k);
            let either = match (same, opposite) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            };
            let rules = [Rule::Pythagoras, Rule::CosineOfSum, Rule::SineOfDifference];
            for ((rule, partner), &has_material) in rules.into_iter().zip([same, either, opposite]).zip(material) {
                let Some(q) = partner.filter(|_| has_material) else { continue };
                let (lo, hi) = (k.min(q), k.max(q));
                let before_first = first.is_none_or(|f| (lo, hi) < f);
                if before_first && !memo.replayed.contains_key(&(ts[k], rule)) {
                    let place = 2 * rule as usize + usize::from(k == hi);
                    attempts.push(((lo, hi, place), k, rule));
                }
            }
        }
        attempts.sort_unstable_by_key(|a| a.0);
        for &(_, k, rule) in &attempts {
            self.simplify_memo.replayed.insert((ts[k], rule), ());
            let fs = self.simplify_memo.term_infos[infos[k] as usize].part.1.clone();
            self.replay_attempt(&fs, rule);
        }
        let (i, j) = first?;
        let (pi, pj) = (
            self.simplify_memo.term_infos[infos[i] as usize].part.clone(),
            self.simplify_memo.term_infos[infos[j] as usize].part.clone(),
        );
        let combined = self.combine(&pi, &pj);
        debug_assert!(combined.is_some(), "terms {i} and {j} were found to combine");
        combined.map(|r| (i, j, r))
    }

    /// The index of what the trigonometric rules need of term `t` in the
    /// memo's `term_infos`, found on first use.
    fn term_info(&mut self, t: ExprId) -> u32 {
        if let Some(&k) = self.simplify_memo.term_index.get(&t) {
            return k;
        }
        let part = self.factors_of(t);
        let shape = self.trig_shape(&part.1);
        let holder = offers(&part, &shape, true);
        let partner = offers(&part, &shape, false);
        let material = [!shape.sin2.is_empty(), shape.cos1.len() >= 2, shape.has_sine_cosine_pair()];
        let k = self.simplify_memo.term_infos.len() as u32;
        self.simplify_memo.term_infos.push(TermInfo { part, holder, partner, material });
        self.simplify_memo.term_index.insert(t, k);
        k
    }

    /// Where a term's trigonometric factors are: the factors `combine`
    /// looks for, with their arguments.
    fn trig_shape(&self, fs: &[ExprId]) -> TrigShape {
        let find = |func: Func, power: i64| -> Vec<(usize, ExprId)> {
            fs.iter().enumerate().filter_map(|(i, &f)| self.trig_arg(f, func, power).map(|u| (i, u))).collect()
        };
        TrigShape {
            sin2: find(Func::Sin, 2),
            cos2: find(Func::Cos, 2),
            sin1: find(Func::Sin, 1),
            cos1: find(Func::Cos, 1),
        }
    }

    /// The nodes one failing attempt of `combine` builds, with `fs` the
    /// factors of the term whose factors it walks, in the order it builds
    /// them.
    fn replay_attempt(&mut self, fs: &[ExprId], rule: Rule) {
        let shape = self.trig_shape(fs);
        match rule {
            Rule::Pythagoras => {
                for &(_, u) in &shape.sin2 {
                    let c = self.call(Func::Cos, &[u]);
                    self.powi(c, 2);
                }
            }
            Rule::CosineOfSum => {
                for p in 0..shape.cos1.len() {
                    for q in p + 1..shape.cos1.len() {
                        self.call(Func::Sin, &[shape.cos1[p].1]);
                        self.call(Func::Sin, &[shape.cos1[q].1]);
                    }
                }
            }
            Rule::SineOfDifference => {
                for &(_, ua) in &shape.sin1 {
                    for &(_, ub) in &shape.cos1 {
                        if ub != ua {
                            self.call(Func::Cos, &[ua]);
                            self.call(Func::Sin, &[ub]);
                        }
                    }
                }
            }
        }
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

/// The three rules of [`ExprArena::combine`], in the order it tries them.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug)]
enum Rule {
    /// `c·X·sin²u + c·X·cos²u = c·X`.
    Pythagoras = 0,
    /// `c·X·cos a·cos b ± c·X·sin a·sin b = c·X·cos(a ∓ b)`.
    CosineOfSum = 1,
    /// `c·X·sin a·cos b − c·X·cos a·sin b = c·X·sin(a − b)`.
    SineOfDifference = 2,
}

/// A term's trigonometric factors as (position, argument): `sin(u)^2`,
/// `cos(u)^2`, `sin(u)` and `cos(u)`.
#[derive(Clone, Debug)]
struct TrigShape {
    sin2: Vec<(usize, ExprId)>,
    cos2: Vec<(usize, ExprId)>,
    sin1: Vec<(usize, ExprId)>,
    cos1: Vec<(usize, ExprId)>,
}

impl TrigShape {
    /// A `sin(a)` and a `cos(b)` with `a ≠ b`.
    fn has_sine_cosine_pair(&self) -> bool {
        self.sin1.iter().any(|&(_, a)| self.cos1.iter().any(|&(_, b)| a != b))
    }
}

/// What a rule of `combine` asks of two terms, as one value per term: two
/// terms combine by a rule exactly when one's "holder" key equals the
/// other's "partner" key and their other factors (all but the one or two
/// the rule replaces) are equal. The key holds the rule, the coefficient as
/// the rule compares it, the arguments of the replaced factors, and a hash
/// of the other factors (equal keys are then checked factor by factor).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct TrigKey {
    rule: Rule,
    coefficient: Number,
    args: (ExprId, ExprId),
    others: u64,
}

/// The factors of `fs` but those at the positions `skip`.
fn others(fs: &[ExprId], skip: (usize, usize)) -> impl Iterator<Item = ExprId> + '_ {
    fs.iter().enumerate().filter(move |&(i, _)| i != skip.0 && i != skip.1).map(|(_, &f)| f)
}

fn key(rule: Rule, coefficient: Number, args: (ExprId, ExprId), fs: &[ExprId], skip: (usize, usize)) -> TrigKey {
    let mut h = FxHasher::default();
    for f in others(fs, skip) {
        h.write_u32(f.0);
    }
    TrigKey { rule, coefficient, args, others: h.finish() }
}

/// The coefficient up to sign (the rule for `cos(a ∓ b)` takes either).
fn magnitude(c: Number) -> Number {
    if c.is_negative() { c.neg() } else { c }
}

/// The keys a term offers, as the holder (`holder`) or the partner of each
/// rule, with the positions of the factors they replace.
fn offers(part: &(Number, Vec<ExprId>), shape: &TrigShape, holder: bool) -> Vec<(TrigKey, (usize, usize))> {
    let (c, fs) = (part.0, &part.1);
    let mut keys = Vec::new();
    // Pythagoras: holder sin²u, partner cos²u, equal coefficients.
    for &(p, u) in if holder { &shape.sin2 } else { &shape.cos2 } {
        keys.push((key(Rule::Pythagoras, c, (u, u), fs, (p, p)), (p, p)));
    }
    // cos(a ∓ b): holder cos a·cos b, partner sin a·sin b, coefficients up to sign.
    let pairs = if holder { &shape.cos1 } else { &shape.sin1 };
    for (k, &(p, a)) in pairs.iter().enumerate() {
        for &(q, b) in &pairs[k + 1..] {
            let args = (a.min(b), a.max(b));
            keys.push((key(Rule::CosineOfSum, magnitude(c), args, fs, (p, q)), (p, q)));
        }
    }
    // sin(a − b): holder sin a·cos b, partner cos a·sin b, opposite coefficients.
    let (firsts, seconds, coefficient) =
        if holder { (&shape.sin1, &shape.cos1, c) } else { (&shape.cos1, &shape.sin1, c.neg()) };
    for &(p, a) in firsts {
        for &(q, b) in seconds.iter().filter(|&&(_, b)| b != a) {
            keys.push((key(Rule::SineOfDifference, coefficient, (a, b), fs, (p, q)), (p, q)));
        }
    }
    keys
}

/// The first pair `(i, j)`, `i < j`, of the `n` terms (`info(k)` for term
/// k) that some rule combines: the keys offered as holder and as partner,
/// sorted, meet in runs.
fn first_combining_pair<'a>(n: usize, info: &dyn Fn(usize) -> &'a TermInfo) -> Option<(usize, usize)> {
    let hash_of = |key: &TrigKey| {
        let mut h = FxHasher::default();
        key.hash(&mut h);
        h.finish()
    };
    // (key hash, is a partner, term, offer): holders first within a run.
    let mut offers: Vec<(u64, bool, usize, usize)> = Vec::new();
    for k in 0..n {
        let i = info(k);
        offers.extend(i.holder.iter().enumerate().map(|(o, (key, _))| (hash_of(key), false, k, o)));
        offers.extend(i.partner.iter().enumerate().map(|(o, (key, _))| (hash_of(key), true, k, o)));
    }
    if !offers.iter().any(|o| !o.1) {
        return None;
    }
    offers.sort_unstable();
    let mut first: Option<(usize, usize)> = None;
    let mut run = 0;
    while run < offers.len() {
        let end = run + offers[run..].iter().take_while(|o| o.0 == offers[run].0).count();
        let split = run + offers[run..end].iter().take_while(|o| !o.1).count();
        for &(_, _, k, o) in &offers[run..split] {
            let (key, replaced) = &info(k).holder[o];
            for &(_, _, q, p) in &offers[split..end] {
                let (their_key, their_replaced) = &info(q).partner[p];
                if q != k
                    && key == their_key
                    && others(&info(k).part.1, *replaced).eq(others(&info(q).part.1, *their_replaced))
                {
                    let pair = (k.min(q), k.max(q));
                    first = Some(first.map_or(pair, |f| f.min(pair)));
                }
            }
        }
        run = end;
    }
    first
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
