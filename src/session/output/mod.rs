//! Rendering reports: human-readable text and LaTeX (`text`), JSON (SPEC
//! §6, `json`), CSV (`csv`) and figures (`figure`). All wording of command
//! results lives here.

pub mod csv;
pub mod figure;
pub mod inertia;
pub mod json;
pub mod shown;
pub mod sweep;
pub mod text;
