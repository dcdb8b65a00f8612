//! The `syntax` stage: source text → [`ast::Ast`], plus the spans, sources
//! and diagnostics every later stage uses.
//!
//! `parse(&Sources, SourceId) -> Result<Ast, Diagnostics>` is the stage's
//! one entry point: it reads no files, never panics on any input, and reports
//! one located error per bad statement. The language is defined (and
//! documented) in `grammar/mech.pest`; [`render`] is the only place that turns
//! diagnostics into text. Nothing here knows about models, symbols or numbers
//! beyond their literal text.

pub mod ast;
pub mod diagnostic;
pub mod parser;
pub mod render;
pub mod source;
pub mod span;

pub use parser::parse;

#[cfg(test)]
mod tests;
