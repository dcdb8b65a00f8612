//! The expression arena: hash-consed nodes behind [`ExprId`]s, and the
//! interned symbols.
//!
//! Invariants: a node is stored once (the memo maps each canonical [`Node`]
//! to its id); children precede parents (`child.0 < parent.0`). Nodes are
//! never removed or changed, so ids stay valid for the arena's lifetime.
//!
//! **Layers.** An arena may extend a frozen *base* shared behind an [`Arc`]
//! ([`ExprArena::freeze`], [`ExprArena::scratch`]): ids and symbols below the
//! base's counts are the base's, new ones are stored in this arena only, and
//! interning looks in the base first, so the invariants above hold across
//! the layers (an expression already in the base is never stored again).
//! A derived system is frozen once; printing, compiling and the analyses
//! build what they need in a scratch arena laid over it, and the system
//! itself never grows.

use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::hash::{BuildHasherDefault, Hasher};
use std::sync::Arc;

use super::node::{ExprId, Node};
use super::symbol::SymbolId;

/// Owns every expression node and symbol of one model (or, over a frozen
/// base, the nodes and symbols added to it).
#[derive(Debug, Clone, Default)]
pub struct ExprArena {
    /// The frozen arena this one extends, if any.
    base: Option<Arc<ExprArena>>,
    /// The number of nodes in `base` (the id of this arena's first node).
    base_nodes: u32,
    /// The number of symbols in `base`.
    base_symbols: u32,
    /// This layer's nodes: node `base_nodes + i` is `nodes[i]`.
    nodes: Vec<Node>,
    memo: FastMap<Node, ExprId>,
    symbol_names: Vec<String>,
    symbol_memo: HashMap<String, SymbolId>,
    /// Per node of this layer, the set of symbols it depends on, as a bit set.
    free: Vec<Box<[u64]>>,
    diff_memo: FastMap<(ExprId, SymbolId), ExprId>,
}

/// A hash map for the arena's memos, keyed by nodes and ids that mech
/// builds itself (no untrusted keys, so no need for SipHash's resistance to
/// collisions chosen by an attacker; hashing was a quarter of deriving).
pub(super) type FastMap<K, V> = HashMap<K, V, BuildHasherDefault<FxHasher>>;

/// The multiply-rotate hash of rustc's `FxHasher`: a few cycles per word.
#[derive(Clone, Copy, Default)]
pub(super) struct FxHasher {
    hash: u64,
}

impl FxHasher {
    const SEED: u64 = 0x51_7c_c1_b7_27_22_0a_95;

    fn add(&mut self, word: u64) {
        self.hash = (self.hash.rotate_left(5) ^ word).wrapping_mul(Self::SEED);
    }
}

impl Hasher for FxHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.add(u64::from_le_bytes(word));
        }
    }

    fn write_u8(&mut self, i: u8) {
        self.add(u64::from(i));
    }

    fn write_u32(&mut self, i: u32) {
        self.add(u64::from(i));
    }

    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }

    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }

    fn finish(&self) -> u64 {
        self.hash
    }
}

impl ExprArena {
    /// An empty arena.
    pub fn new() -> ExprArena {
        ExprArena::default()
    }

    /// An empty layer over a frozen base: every id and symbol of `base` is
    /// valid here, and new nodes go into this layer only.
    pub fn over(base: Arc<ExprArena>) -> ExprArena {
        let (base_nodes, base_symbols) = (base.len() as u32, base.n_symbols() as u32);
        ExprArena { base: Some(base), base_nodes, base_symbols, ..ExprArena::default() }
    }

    /// Freezes what this arena holds into a shared base, so that
    /// [`ExprArena::scratch`] is cheap: ids and symbols stay what they were.
    pub fn freeze(&mut self) {
        if self.layer_is_empty() {
            return;
        }
        let layer = std::mem::take(self);
        *self = ExprArena::over(Arc::new(layer));
    }

    /// An arena to build in that leaves this one as it is: a new layer over
    /// this arena's frozen base when nothing was added since
    /// [`ExprArena::freeze`] (no copy), a copy otherwise. Every id and symbol
    /// of `self` is valid in it.
    pub fn scratch(&self) -> ExprArena {
        match &self.base {
            Some(base) if self.layer_is_empty() => ExprArena::over(Arc::clone(base)),
            _ => self.clone(),
        }
    }

    /// True when this layer holds nothing of its own (all is in the base).
    fn layer_is_empty(&self) -> bool {
        self.nodes.is_empty() && self.symbol_names.is_empty() && self.diff_memo.is_empty()
    }

    /// The symbol with this name, interned (one name, one symbol).
    pub fn symbol(&mut self, name: &str) -> SymbolId {
        if let Some(id) = self.find_symbol(name) {
            return id;
        }
        let id = SymbolId(self.base_symbols + self.symbol_names.len() as u32);
        self.symbol_names.push(name.to_string());
        self.symbol_memo.insert(name.to_string(), id);
        id
    }

    /// The symbol with this name, if it exists.
    pub fn find_symbol(&self, name: &str) -> Option<SymbolId> {
        match self.symbol_memo.get(name) {
            Some(&id) => Some(id),
            None => self.base.as_ref().and_then(|b| b.find_symbol(name)),
        }
    }

    /// The name of a symbol, as printed.
    pub fn symbol_name(&self, id: SymbolId) -> &str {
        match &self.base {
            Some(base) if id.0 < self.base_symbols => base.symbol_name(id),
            _ => &self.symbol_names[(id.0 - self.base_symbols) as usize],
        }
    }

    /// Number of symbols.
    pub fn n_symbols(&self) -> usize {
        self.base_symbols as usize + self.symbol_names.len()
    }

    /// The id of a node equal to `node`, if one is stored (here or in the base).
    fn lookup(&self, node: &Node) -> Option<ExprId> {
        match self.memo.get(node) {
            Some(&id) => Some(id),
            None => self.base.as_ref().and_then(|b| b.lookup(node)),
        }
    }

    /// Stores a node that is already canonical (see [`Node`]) and returns its
    /// id; an equal node stored before keeps its id. Builders in `build.rs`
    /// are the only callers that construct compound nodes.
    pub fn intern(&mut self, node: Node) -> ExprId {
        if let Some(id) = self.base.as_ref().and_then(|b| b.lookup(&node)) {
            return id;
        }
        let len = self.len();
        let slot = match self.memo.entry(node) {
            Entry::Occupied(entry) => return *entry.get(),
            Entry::Vacant(slot) => slot,
        };
        let node = slot.key();
        debug_assert!(node.children().iter().all(|c| c.index() < len));
        let id = ExprId(len as u32);
        let free = match &node {
            Node::Num(_) => Box::default(),
            Node::Sym(s) => {
                let mut bits = vec![0u64; s.index() / 64 + 1];
                bits[s.index() / 64] |= 1 << (s.index() % 64);
                bits.into_boxed_slice()
            }
            _ => {
                let children = node.children();
                let words = children.iter().map(|&c| free_bits(&self.base, self.base_nodes, &self.free, c).len());
                let mut bits = vec![0u64; words.max().unwrap_or(0)];
                for &c in children {
                    for (w, b) in bits.iter_mut().zip(free_bits(&self.base, self.base_nodes, &self.free, c).iter()) {
                        *w |= b;
                    }
                }
                bits.into_boxed_slice()
            }
        };
        self.free.push(free);
        self.nodes.push(node.clone());
        slot.insert(id);
        id
    }

    /// The node behind an id.
    pub fn node(&self, id: ExprId) -> &Node {
        match &self.base {
            Some(base) if id.0 < self.base_nodes => base.node(id),
            _ => &self.nodes[(id.0 - self.base_nodes) as usize],
        }
    }

    /// The free-symbol bit set of a node.
    fn free_of(&self, id: ExprId) -> &[u64] {
        free_bits(&self.base, self.base_nodes, &self.free, id)
    }

    /// ∂e/∂s if it was computed before (memoised by `diff`).
    pub(super) fn known_derivative(&self, e: ExprId, s: SymbolId) -> Option<ExprId> {
        match self.diff_memo.get(&(e, s)) {
            Some(&d) => Some(d),
            None => self.base.as_ref().and_then(|b| b.known_derivative(e, s)),
        }
    }

    /// Remembers ∂e/∂s = d.
    pub(super) fn remember_derivative(&mut self, e: ExprId, s: SymbolId, d: ExprId) {
        self.diff_memo.insert((e, s), d);
    }

    /// True when the expression contains the symbol.
    pub fn depends_on(&self, id: ExprId, s: SymbolId) -> bool {
        self.free_of(id).get(s.index() / 64).is_some_and(|w| w & (1 << (s.index() % 64)) != 0)
    }

    /// True when the expression contains any of the symbols.
    pub fn depends_on_any(&self, id: ExprId, symbols: &[SymbolId]) -> bool {
        symbols.iter().any(|&s| self.depends_on(id, s))
    }

    /// The symbols an expression contains, in id order.
    pub fn free_symbols(&self, id: ExprId) -> Vec<SymbolId> {
        let bits = self.free_of(id);
        (0..bits.len() * 64).filter(|&i| bits[i / 64] & (1 << (i % 64)) != 0).map(|i| SymbolId(i as u32)).collect()
    }

    /// Number of nodes (the base's included).
    pub fn len(&self) -> usize {
        self.base_nodes as usize + self.nodes.len()
    }

    /// True when no node has been stored.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Every node reachable from `roots`, in increasing id order (children
    /// first): the order in which the evaluator and the JIT compute them.
    pub fn topological_order(&self, roots: &[ExprId]) -> Vec<ExprId> {
        let mut seen = vec![false; self.len()];
        let mut stack: Vec<ExprId> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.index()], true) {
                continue;
            }
            stack.extend(self.node(id).children().iter().copied().filter(|c| !seen[c.index()]));
        }
        (0..self.len() as u32).map(ExprId).filter(|id| seen[id.index()]).collect()
    }
}

/// The free-symbol bit set of node `id`, in the base or in this layer's
/// `free` (a function of the fields, so `intern` can call it while it
/// holds the memo's entry).
fn free_bits<'a>(base: &'a Option<Arc<ExprArena>>, base_nodes: u32, free: &'a [Box<[u64]>], id: ExprId) -> &'a [u64] {
    match base {
        Some(base) if id.0 < base_nodes => base.free_of(id),
        _ => &free[(id.0 - base_nodes) as usize],
    }
}
