//! The embedded font. plotters' `ab_glyph` backend draws text only with
//! fonts registered by family name, and fails with `FontUnavailable`
//! otherwise (STACK.md §6), so every entry point calls [`ensure_registered`]
//! before drawing.

use std::sync::OnceLock;

use plotters::style::{FontStyle, register_font};

use super::PlotError;

/// The family name every piece of text in mech's figures uses.
pub const FAMILY: &str = "sans-serif";

/// Registers DejaVu Sans (embedded in the binary) under the generic family
/// names plotters uses, once per process.
pub fn ensure_registered() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        let mut ok = true;
        for family in ["sans-serif", "serif", "monospace"] {
            ok &= register_font(family, FontStyle::Normal, dejavu::sans::regular()).is_ok();
            ok &= register_font(family, FontStyle::Bold, dejavu::sans::bold()).is_ok();
        }
        ok
    });
    if ok { Ok(()) } else { Err(PlotError::Draw("the embedded DejaVu font could not be loaded".into())) }
}
