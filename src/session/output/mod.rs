//! Rendering reports: human-readable text, JSON (SPEC §6) and LaTeX. All
//! formatting of command results lives here.

pub mod json;
pub mod text;
