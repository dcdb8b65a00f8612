//! The symbolic core: a hash-consed expression DAG with exact rational
//! coefficients ([`ExprArena`], [`ExprId`], [`Node`]), canonicalising
//! builders, memoised differentiation, substitution, a readability
//! simplifier, identity testing by random evaluation, printing (mech syntax
//! and LaTeX), the reference evaluator and Taylor series of expressions
//! ([`series`]).
//!
//! What the DAG guarantees: structurally equal expressions are one node;
//! children precede parents; sums and products are flat, sorted and have
//! like terms collected (see [`Node`]). What it does not: it does not
//! expand products or apply trigonometric identities on its own, so two
//! equal expressions may be different nodes — decide equality with
//! [`identity::is_identically_zero`], never by comparing ids.
//!
//! `symbolic` knows nothing about source spans, names in source, or what a
//! symbol means physically.

pub mod arena;
pub mod build;
pub mod diff;
pub mod double;
pub mod eval;
pub mod func;
pub mod identity;
pub mod node;
pub mod print;
mod radicals;
pub mod rational;
pub mod series;
pub mod simplify;
pub mod symbol;
#[cfg(test)]
mod tests;

pub use arena::ExprArena;
pub use func::Func;
pub use node::{ExprId, Node};
pub use rational::Number;
pub use symbol::SymbolId;
