//! Deciding identities by evaluation at random points (Schwartz–Zippel
//! style). The simplifier is never trusted to decide whether something is
//! zero: `∂L/∂t ≡ 0`, a cyclic coordinate, a zero mass-matrix entry are all
//! decided here.

use super::arena::ExprArena;
use super::eval::eval_many;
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
/// Relative tolerance against the magnitude of the terms that cancel.
const RELATIVE_TOLERANCE: f64 = 1e-9;

/// True when `e` vanishes at several random points, up to rounding relative
/// to the size of the terms it is made of. Symbols take values from
/// `sample` (so callers can keep parameters positive and lengths away from
/// zero); points where the expression is not finite are skipped.
pub fn is_identically_zero(
    arena: &ExprArena,
    e: ExprId,
    sample: &mut dyn FnMut(SymbolId, &mut Rng) -> f64,
    rng: &mut Rng,
) -> bool {
    if let Some(n) = arena.as_number(e) {
        return n.is_zero();
    }
    let order = arena.topological_order(&[e]);
    let mut finite_trials = 0;
    for _ in 0..TRIALS * 3 {
        let mut values = std::collections::HashMap::new();
        for s in arena.free_symbols(e) {
            values.insert(s, sample(s, rng));
        }
        let scale = magnitude(arena, &order, e, &values);
        let v = eval_many(arena, &[e], &mut |s| values.get(&s).copied().unwrap_or(0.5))[0];
        if !v.is_finite() || !scale.is_finite() {
            continue;
        }
        if v.abs() > RELATIVE_TOLERANCE * scale.max(f64::MIN_POSITIVE) {
            return false;
        }
        finite_trials += 1;
        if finite_trials == TRIALS {
            return true;
        }
    }
    finite_trials > 0
}

/// An upper bound on the size of the terms of `root` at a point: sums add
/// the magnitudes of their terms, so cancellation does not hide their size.
fn magnitude(
    arena: &ExprArena,
    order: &[ExprId],
    root: ExprId,
    values: &std::collections::HashMap<SymbolId, f64>,
) -> f64 {
    let plain = eval_many(arena, order, &mut |s| values.get(&s).copied().unwrap_or(0.5));
    let mut mag = vec![0.0; root.index() + 1];
    for (&id, v) in order.iter().zip(plain) {
        mag[id.index()] = match arena.node(id) {
            Node::Add(ts) => ts.iter().map(|t| mag[t.index()]).sum(),
            Node::Mul(fs) => fs.iter().map(|f| mag[f.index()]).product(),
            _ => v.abs(),
        };
    }
    mag[root.index()]
}
