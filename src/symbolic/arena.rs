//! The expression arena: hash-consed nodes behind [`ExprId`]s, and the
//! interned symbols.
//!
//! Invariants: a node is stored once (the memo maps each canonical [`Node`]
//! to its id); children precede parents (`child.0 < parent.0`). Nodes are
//! never removed or changed, so ids stay valid for the arena's lifetime.

use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::hash::{BuildHasherDefault, Hasher};

use super::node::{ExprId, Node};
use super::symbol::SymbolId;

/// Owns every expression node and symbol of one model.
#[derive(Debug, Clone, Default)]
pub struct ExprArena {
    nodes: Vec<Node>,
    memo: FastMap<Node, ExprId>,
    symbol_names: Vec<String>,
    symbol_memo: HashMap<String, SymbolId>,
    /// Per node, the set of symbols it depends on, as a bit set.
    free: Vec<Box<[u64]>>,
    pub(super) diff_memo: FastMap<(ExprId, SymbolId), ExprId>,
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

    /// The symbol with this name, interned (one name, one symbol).
    pub fn symbol(&mut self, name: &str) -> SymbolId {
        if let Some(&id) = self.symbol_memo.get(name) {
            return id;
        }
        let id = SymbolId(self.symbol_names.len() as u32);
        self.symbol_names.push(name.to_string());
        self.symbol_memo.insert(name.to_string(), id);
        id
    }

    /// The symbol with this name, if it exists.
    pub fn find_symbol(&self, name: &str) -> Option<SymbolId> {
        self.symbol_memo.get(name).copied()
    }

    /// The name of a symbol, as printed.
    pub fn symbol_name(&self, id: SymbolId) -> &str {
        &self.symbol_names[id.index()]
    }

    /// Number of symbols.
    pub fn n_symbols(&self) -> usize {
        self.symbol_names.len()
    }

    /// Stores a node that is already canonical (see [`Node`]) and returns its
    /// id; an equal node stored before keeps its id. Builders in `build.rs`
    /// are the only callers that construct compound nodes.
    pub fn intern(&mut self, node: Node) -> ExprId {
        let slot = match self.memo.entry(node) {
            Entry::Occupied(entry) => return *entry.get(),
            Entry::Vacant(slot) => slot,
        };
        let node = slot.key();
        debug_assert!(node.children().iter().all(|c| c.index() < self.nodes.len()));
        let id = ExprId(self.nodes.len() as u32);
        let free = match &node {
            Node::Num(_) => Box::default(),
            Node::Sym(s) => {
                let mut bits = vec![0u64; s.index() / 64 + 1];
                bits[s.index() / 64] |= 1 << (s.index() % 64);
                bits.into_boxed_slice()
            }
            _ => {
                let children = node.children();
                let words = children.iter().map(|c| self.free[c.index()].len()).max().unwrap_or(0);
                let mut bits = vec![0u64; words];
                for c in children {
                    for (w, b) in bits.iter_mut().zip(self.free[c.index()].iter()) {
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
        &self.nodes[id.index()]
    }

    /// True when the expression contains the symbol.
    pub fn depends_on(&self, id: ExprId, s: SymbolId) -> bool {
        self.free[id.index()].get(s.index() / 64).is_some_and(|w| w & (1 << (s.index() % 64)) != 0)
    }

    /// True when the expression contains any of the symbols.
    pub fn depends_on_any(&self, id: ExprId, symbols: &[SymbolId]) -> bool {
        symbols.iter().any(|&s| self.depends_on(id, s))
    }

    /// The symbols an expression contains, in id order.
    pub fn free_symbols(&self, id: ExprId) -> Vec<SymbolId> {
        let bits = &self.free[id.index()];
        (0..bits.len() * 64).filter(|&i| bits[i / 64] & (1 << (i % 64)) != 0).map(|i| SymbolId(i as u32)).collect()
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// True when no node has been stored.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Every node reachable from `roots`, in increasing id order (children
    /// first): the order in which the evaluator and the JIT compute them.
    pub fn topological_order(&self, roots: &[ExprId]) -> Vec<ExprId> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack: Vec<ExprId> = roots.to_vec();
        while let Some(id) = stack.pop() {
            if std::mem::replace(&mut seen[id.index()], true) {
                continue;
            }
            stack.extend(self.node(id).children().iter().copied().filter(|c| !seen[c.index()]));
        }
        (0..self.nodes.len() as u32).map(ExprId).filter(|id| seen[id.index()]).collect()
    }
}
