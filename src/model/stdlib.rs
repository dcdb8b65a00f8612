//! The standard library: `.mech` files embedded in the binary, so `use
//! "stdlib/coords"` works wherever mech is installed.

/// `(path without extension, text)` of every stdlib file.
pub static STDLIB: &[(&str, &str)] = &[
    ("stdlib/coords", include_str!("../../stdlib/coords.mech")),
    ("stdlib/bodies", include_str!("../../stdlib/bodies.mech")),
    ("stdlib/rotations", include_str!("../../stdlib/rotations.mech")),
    ("stdlib/constants", include_str!("../../stdlib/constants.mech")),
];

/// The embedded text of a stdlib path (`stdlib/coords` or `stdlib/coords.mech`).
pub fn embedded(path: &str) -> Option<(&'static str, &'static str)> {
    let stem = path.strip_suffix(".mech").unwrap_or(path);
    STDLIB.iter().find(|(name, _)| *name == stem).map(|(name, text)| (*name, *text))
}
