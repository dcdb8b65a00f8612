//! The expression arena: hash-consed nodes behind [`ExprId`]s, and the
//! interned symbols.
//!
//! Invariants: a node is stored once (the memo finds each canonical
//! [`Node`]'s id by its hash); children precede parents (`child.0 < parent.0`). Nodes are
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
use std::hash::{BuildHasher, BuildHasherDefault, Hasher};
use std::sync::Arc;

use super::node::{ExprId, Node};
use super::simplify::SimplifyMemo;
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
    /// The hash-consing memo, without a second copy of each node: per node
    /// hash, the last node of this layer with that hash (its index in
    /// `nodes`); earlier ones with the same hash follow `same_hash`.
    memo: FastMap<u64, u32>,
    /// Per node of this layer, the previous node with the same hash
    /// (`NO_NODE` for none).
    same_hash: Vec<u32>,
    symbol_names: Vec<String>,
    symbol_memo: HashMap<String, SymbolId>,
    /// The symbols each node of this layer depends on, as bit sets laid end
    /// to end: node `i`'s words are `free_words[free_start[i]..free_start[i + 1]]`
    /// (one allocation for all nodes instead of one per node).
    free_words: Vec<u64>,
    /// Where each node's words start in `free_words`, with one more entry
    /// for the end of the last (empty until the first node is stored).
    free_start: Vec<u32>,
    /// Derivatives found so far, one table per symbol (indexed by the
    /// symbol's id): one differentiation looks up one symbol only, so its
    /// lookups stay in a table a fraction of the size of all of them.
    diff_memo: Vec<FastMap<ExprId, ExprId>>,
    /// The simplifier's per-node results for this layer (a cache).
    pub(super) simplify_memo: SimplifyMemo,
}

/// Marks the end of a `same_hash` chain.
const NO_NODE: u32 = u32::MAX;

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

    /// The frozen arena this layer extends, if any (read only: a layer never
    /// changes its base, its own memos included).
    pub(super) fn base(&self) -> Option<&ExprArena> {
        self.base.as_deref()
    }

    /// True when this layer holds nothing of its own (all is in the base).
    fn layer_is_empty(&self) -> bool {
        self.nodes.is_empty() && self.symbol_names.is_empty() && self.diff_memo.iter().all(|m| m.is_empty())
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

    /// The id of a node equal to `node` with hash `hash`, if one is stored
    /// (here or in the base).
    fn lookup(&self, node: &Node, hash: u64) -> Option<ExprId> {
        if let Some(id) = self.base.as_ref().and_then(|b| b.lookup(node, hash)) {
            return Some(id);
        }
        let mut local = self.memo.get(&hash).copied().unwrap_or(NO_NODE);
        while local != NO_NODE {
            if self.nodes[local as usize] == *node {
                return Some(ExprId(self.base_nodes + local));
            }
            local = self.same_hash[local as usize];
        }
        None
    }

    /// Stores a node that is already canonical (see [`Node`]) and returns its
    /// id; an equal node stored before keeps its id. Builders in `build.rs`
    /// are the only callers that construct compound nodes.
    pub fn intern(&mut self, node: Node) -> ExprId {
        let hash = BuildHasherDefault::<FxHasher>::default().hash_one(&node);
        if let Some(id) = self.lookup(&node, hash) {
            return id;
        }
        let len = self.len();
        debug_assert!(node.children().iter().all(|c| c.index() < len));
        let id = ExprId(len as u32);
        if self.free_start.is_empty() {
            self.free_start.push(0);
        }
        match &node {
            Node::Num(_) => {}
            Node::Sym(s) => {
                let at = self.free_words.len();
                self.free_words.resize(at + s.index() / 64 + 1, 0);
                self.free_words[at + s.index() / 64] |= 1 << (s.index() % 64);
            }
            _ => {
                // The union of the children's sets: a child of this layer
                // has its words earlier in `free_words`, a base node in the base.
                let at = self.free_words.len();
                for &c in node.children() {
                    match self.local_free_range(c) {
                        Some((start, words)) => {
                            if at + words > self.free_words.len() {
                                self.free_words.resize(at + words, 0);
                            }
                            for k in 0..words {
                                self.free_words[at + k] |= self.free_words[start + k];
                            }
                        }
                        None => {
                            let Some(base) = &self.base else { continue };
                            let bits = base.free_of(c);
                            if at + bits.len() > self.free_words.len() {
                                self.free_words.resize(at + bits.len(), 0);
                            }
                            for (w, b) in self.free_words[at..].iter_mut().zip(bits) {
                                *w |= b;
                            }
                        }
                    }
                }
            }
        }
        self.free_start.push(self.free_words.len() as u32);
        let local = self.nodes.len() as u32;
        let previous = self.memo.insert(hash, local).unwrap_or(NO_NODE);
        self.same_hash.push(previous);
        self.nodes.push(node);
        id
    }

    /// Where a node of this layer keeps its free-symbol words in
    /// `free_words` (start, count); `None` for a base node.
    fn local_free_range(&self, id: ExprId) -> Option<(usize, usize)> {
        let local = id.0.checked_sub(self.base_nodes)? as usize;
        let (start, end) = (self.free_start[local] as usize, self.free_start[local + 1] as usize);
        Some((start, end - start))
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
        match self.local_free_range(id) {
            Some((start, words)) => &self.free_words[start..start + words],
            None => self.base.as_ref().map_or(&[], |base| base.free_of(id)),
        }
    }

    /// ∂e/∂s if it was computed before (memoised by `diff`).
    pub(super) fn known_derivative(&self, e: ExprId, s: SymbolId) -> Option<ExprId> {
        match self.diff_memo.get(s.index()).and_then(|m| m.get(&e)) {
            Some(&d) => Some(d),
            None => self.base.as_ref().and_then(|b| b.known_derivative(e, s)),
        }
    }

    /// Remembers ∂e/∂s = d.
    pub(super) fn remember_derivative(&mut self, e: ExprId, s: SymbolId, d: ExprId) {
        if self.diff_memo.len() <= s.index() {
            self.diff_memo.resize_with(s.index() + 1, FastMap::default);
        }
        self.diff_memo[s.index()].insert(e, d);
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
        let mut order: Vec<ExprId> = Vec::new();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.index()], true) {
                continue;
            }
            order.push(id);
            stack.extend(self.node(id).children().iter().copied().filter(|c| !seen[c.index()]));
        }
        // Children are interned before their parents, so ascending ids are a
        // topological order; sorting what was reached costs its own size,
        // not the arena's (a small expression in a large arena).
        order.sort_unstable();
        order
    }
}
