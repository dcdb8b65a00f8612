//! The node type of the expression DAG.

use super::func::Func;
use super::rational::Number;
use super::symbol::SymbolId;

/// Handle of a node in an [`super::ExprArena`]. Structurally equal nodes have
/// equal ids (hash-consing), and a node's children always have smaller ids
/// than the node itself, so increasing id order is a topological order.
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ExprId(pub u32);

impl std::fmt::Debug for ExprId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "e{}", self.0)
    }
}

impl ExprId {
    /// The index into the arena.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// One node. Canonical forms, established by the builders in `build.rs`:
/// - `Add` and `Mul` have at least two operands, none of them itself an
///   `Add` (resp. `Mul`), sorted by id, with at most one `Num`, which is then
///   the first operand (ids of numbers are not special: sorting puts the
///   number wherever its id falls, so builders move it to the front);
/// - like terms are collected: no two operands of an `Add` differ only in
///   their numeric coefficient, no two factors of a `Mul` share a base;
/// - `Pow` never has exponent 0 or 1, and a numeric base with an integer
///   exponent is folded to a number;
/// - `Num` is never a non-finite float.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    /// A numeric constant.
    Num(Number),
    /// A symbol (coordinate, velocity, parameter, time, …).
    Sym(SymbolId),
    /// Sum of the operands.
    Add(Box<[ExprId]>),
    /// Product of the operands.
    Mul(Box<[ExprId]>),
    /// `[base, exponent]`: `base ^ exponent`; `x^(1/2)` is the square root.
    Pow([ExprId; 2]),
    /// A function from the table in `func.rs` applied to its arguments.
    Call(Func, Box<[ExprId]>),
}

impl Node {
    /// The children, in order (`Pow`: base then exponent).
    pub fn children(&self) -> &[ExprId] {
        match self {
            Node::Num(_) | Node::Sym(_) => &[],
            Node::Add(xs) | Node::Mul(xs) | Node::Call(_, xs) => xs,
            Node::Pow(be) => be,
        }
    }
}
