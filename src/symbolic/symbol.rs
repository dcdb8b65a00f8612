//! Interned symbols: the leaves of expressions that are not numbers.
//!
//! `symbolic` gives symbols no meaning beyond a name; `model` decides which
//! are coordinates, velocities, parameters or time.

/// Handle of an interned symbol in an [`super::ExprArena`].
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SymbolId(pub u32);

impl std::fmt::Debug for SymbolId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "s{}", self.0)
    }
}

impl SymbolId {
    /// The index, for tables keyed by symbol.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}
