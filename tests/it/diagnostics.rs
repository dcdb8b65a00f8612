//! Every kind of bad input yields a located error in plain words, with the
//! source underlined — never a panic. Each case gives the source, the
//! 1-based line:column the error must point at, and words its message
//! must contain.

use super::support::errors;

/// (source, "line:col", words in the message)
const CASES: &[(&str, &str, &str)] = &[
    ("coord x\nL = 1/2*x'^2 +\n", "2:15", "expected an expression after `+`"),
    ("coord x\nL = 1/2*x'^2 + (\n", "2:", ""),
    ("param m = 1\ncoord x\nL = 1/2*m*x'^2 - lenght\n", "3:18", "unknown name `lenght`"),
    ("coord x, x\nL = x'^2\n", "1:10", "defined twice"),
    ("param m = 1, m = 2\ncoord x\nL = x'^2\n", "1:14", "defined twice"),
    ("coord x\nlet r = (x, 1)\nL = 1/2*r'^2\n", "3:9", "scalar"),
    ("coord x\nL = 1/2*x'^2 + (x, 1)\n", "2:16", "scalar"),
    ("coord x\nL = 1/2*x'^2 - sinn(x)\n", "2:16", "unknown function `sinn`"),
    ("coord x\nL = 1/2*x'^2\nT = 1/2*x'^2\n", "2:1", "`L` is given together with"),
    ("coord x\nL = 1/2*x'^2 - x''\n", "2:5", "accelerations"),
    ("param m = 1\nL = 1/2*m\n", "1:1", "no coordinates"),
    ("", "", "no model"),
    ("param m = 1\ncoord x, y\nL = 1/2*m*x'^2 - y^2\n", "3:1", "singular"),
    ("param m = 1\ncoord x, y\nL = 1/2*m*(x' + y')^2\n", "3:1", "combination"),
    ("coord x\nL = 1/2*x'^2 - 1e999*x\n", "2:16", "1e999"),
    ("coord x\nL = 1/2*x'^2\ninit y = 1\n", "3:6", "not a coordinate"),
    ("coord x\nL = 1/2*x'^2 - sin(x, x)\n", "2:16", "argument"),
    ("coord x\nlet a = b\nlet b = a\nL = 1/2*x'^2 + a\n", "", "itself"),
    ("coord x\nfn f(u) = f(u)\nL = 1/2*x'^2 + f(x)\n", "", "itself"),
    ("param t = 1\ncoord x\nL = x'^2\n", "1:7", "reserved"),
    ("coord x\nL = 1/2*x'^2\nsimulate 1 method rk99\n", "3:", "rk99"),
    ("coord x\nparam k = x\nL = 1/2*x'^2\n", "2:11", "constant"),
    ("use \"stdlib/nonexistent\"\ncoord x\nL = x'^2\n", "1:5", "cannot load"),
];

#[test]
fn every_bad_input_is_a_located_error() {
    for &(src, at, words) in CASES {
        let (diagnostics, text) = errors(src);
        assert!(diagnostics.has_errors(), "no error for {src:?}");
        if !at.is_empty() {
            assert!(
                text.contains(&format!("bad.mech:{at}")),
                "for {src:?} expected location bad.mech:{at} in:\n{text}"
            );
        }
        assert!(text.contains(words), "for {src:?} expected `{words}` in:\n{text}");
        if !at.is_empty() {
            // The offending source line is shown.
            let line: usize = at.split(':').next().and_then(|l| l.parse().ok()).unwrap_or(1);
            if let Some(src_line) = src.lines().nth(line - 1).filter(|l| !l.trim().is_empty()) {
                assert!(text.contains(src_line.trim()), "source line not shown for {src:?}:\n{text}");
            }
        }
    }
}

#[test]
fn all_errors_are_reported_not_only_the_first() {
    let (d, text) = errors("coord x\nL = 1/2*x'^2 - aa - bb\nlet c = (1, 2) + 3\n");
    assert!(d.0.len() >= 2, "expected several errors, got:\n{text}");
    assert!(text.contains("`aa`"));
}

#[test]
fn a_suggestion_is_offered_for_a_misspelt_name() {
    let (_, text) = errors("param length = 1\ncoord x\nL = 1/2*x'^2 - lenght*x\n");
    assert!(text.contains("did you mean `length`?"), "{text}");
}
