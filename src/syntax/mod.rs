//! TEMPORARY stub until the parser lands.
#![allow(missing_docs)]
pub mod ast;
pub mod diagnostic;
pub mod source;
pub mod span;
pub fn parse(_: &source::Sources, _: source::SourceId) -> Result<ast::Ast, diagnostic::Diagnostics> { Ok(ast::Ast { stmts: vec![] }) }
