//! Deciding identities by evaluation at random points (Schwartz–Zippel
//! style). The simplifier is never trusted to decide whether something is
//! zero: `∂L/∂t ≡ 0`, a cyclic coordinate, a zero mass-matrix entry are all
//! decided here.

use super::arena::{ExprArena, FastMap};
use super::eval::{PowPlan, pow_plan, pow_value};
use super::func::Func;
use super::node::{ExprId, Node};
use super::symbol::SymbolId;

/// A small deterministic generator (SplitMix64), so identity checks are
/// reproducible.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    /// Next raw 64 bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// Number of random points an identity must hold at.
const TRIALS: usize = 6;
/// Number of points for an expression with `abs`, `sign`, `min` or `max`:
/// a piecewise expression can vanish on a whole region without vanishing
/// identically (max(x², y) − x² where x² > y), so one point proves less;
/// with 64, a difference on a fifth of the sampled box is missed with
/// probability 0.8⁶⁴ ≈ 6·10⁻⁷.
const NON_SMOOTH_TRIALS: usize = 64;
/// Relative tolerance against the magnitude of the terms that cancel.
const RELATIVE_TOLERANCE: f64 = 1e-9;

/// True when `e` vanishes at several random points, up to rounding relative
/// to the size of the terms it is made of. Symbols take values from
/// `sample` (so callers can keep parameters positive and lengths away from
/// zero); points where the expression is not finite are skipped.
///
/// The cost is the size of `e`'s own DAG per point, whatever the size of
/// the arena it lives in (derivations test one expression per coordinate
/// in arenas that grow with the cube of the number of coordinates).
pub fn is_identically_zero(
    arena: &ExprArena,
    e: ExprId,
    sample: &mut dyn FnMut(SymbolId, &mut Rng) -> f64,
    rng: &mut Rng,
) -> bool {
    if let Some(n) = arena.as_number(e) {
        return n.is_zero();
    }
    let dag = Dag::of(arena, e);
    let symbols = arena.free_symbols(e);
    let mut values = std::collections::HashMap::new();
    let mut plain = vec![0.0; dag.order.len()];
    let mut magnitude = vec![0.0; dag.order.len()];
    let mut finite_trials = 0;
    let non_smooth = dag
        .order
        .iter()
        .any(|&id| matches!(arena.node(id), Node::Call(Func::Abs | Func::Sign | Func::Min | Func::Max, _)));
    let trials = if non_smooth { NON_SMOOTH_TRIALS } else { TRIALS };
    for _ in 0..trials * 3 {
        values.clear();
        for &s in &symbols {
            values.insert(s, sample(s, rng));
        }
        dag.evaluate(arena, &mut |s| values.get(&s).copied().unwrap_or(0.5), &mut plain, &mut magnitude);
        let (v, scale) = (plain[dag.order.len() - 1], magnitude[dag.order.len() - 1]);
        if !v.is_finite() || !scale.is_finite() {
            continue;
        }
        if v.abs() > RELATIVE_TOLERANCE * scale.max(f64::MIN_POSITIVE) {
            return false;
        }
        finite_trials += 1;
        if finite_trials == trials {
            return true;
        }
    }
    finite_trials > 0
}

/// The nodes of one expression in increasing id order (children first),
/// with each node's children given as positions in that order.
struct Dag {
    order: Vec<ExprId>,
    /// `children[starts[k]..starts[k + 1]]` are the positions of node k's children.
    starts: Vec<u32>,
    children: Vec<u32>,
}

impl Dag {
    fn of(arena: &ExprArena, root: ExprId) -> Dag {
        let mut seen: FastMap<ExprId, ()> = FastMap::default();
        let mut stack = vec![root];
        let mut order = Vec::new();
        while let Some(id) = stack.pop() {
            if seen.insert(id, ()).is_some() {
                continue;
            }
            order.push(id);
            stack.extend(arena.node(id).children().iter().copied().filter(|c| !seen.contains_key(c)));
        }
        order.sort_unstable();
        let position = |c: &ExprId| order.binary_search(c).map_or(0, |k| k as u32);
        let mut starts = Vec::with_capacity(order.len() + 1);
        let mut children = Vec::new();
        for &id in &order {
            starts.push(children.len() as u32);
            children.extend(arena.node(id).children().iter().map(position));
        }
        starts.push(children.len() as u32);
        Dag { order, starts, children }
    }

    /// Every node's value at one point by the evaluator's rules (see
    /// `eval.rs`), and an upper bound on the size of the terms it is made
    /// of: sums add the magnitudes of their terms, so cancellation does not
    /// hide their size.
    fn evaluate(
        &self,
        arena: &ExprArena,
        value_of: &mut dyn FnMut(SymbolId) -> f64,
        plain: &mut [f64],
        magnitude: &mut [f64],
    ) {
        for (k, &id) in self.order.iter().enumerate() {
            let cs = &self.children[self.starts[k] as usize..self.starts[k + 1] as usize];
            let v = |i: usize| plain[cs[i] as usize];
            let value = match arena.node(id) {
                Node::Num(n) => n.to_f64(),
                Node::Sym(s) => value_of(*s),
                Node::Add(_) => cs[1..].iter().fold(v(0), |acc, &c| acc + plain[c as usize]),
                Node::Mul(_) => cs[1..].iter().fold(v(0), |acc, &c| acc * plain[c as usize]),
                Node::Pow([_, e]) => {
                    let plan = match arena.node(*e) {
                        Node::Num(n) => pow_plan(*n),
                        _ => PowPlan::General,
                    };
                    pow_value(v(0), v(1), plan)
                }
                Node::Call(f, _) => match cs.len() {
                    2 => f.apply(&[v(0), v(1)]),
                    _ => f.apply(&[v(0)]),
                },
            };
            plain[k] = value;
            magnitude[k] = match arena.node(id) {
                Node::Add(_) => cs.iter().map(|&c| magnitude[c as usize]).sum(),
                Node::Mul(_) => cs.iter().map(|&c| magnitude[c as usize]).product(),
                _ => value.abs(),
            };
        }
    }
}
