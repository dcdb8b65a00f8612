//! Codebase rules checked by a test: every source file starts with a `//!`
//! doc comment, stages depend only on earlier stages (inside the crate as
//! `crate::…`, in the binary as `mech::…`), the session does no numerics,
//! and no test is ignored or expected to panic.

use std::path::Path;

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable").flatten() {
        let p = entry.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn every_file_starts_with_a_doc_comment() {
    let mut files = Vec::new();
    for dir in ["src", "tests", "benches"] {
        if Path::new(dir).exists() {
            rust_files(Path::new(dir), &mut files);
        }
    }
    for f in files {
        let text = std::fs::read_to_string(&f).expect("utf-8");
        assert!(text.trim_start().starts_with("//!"), "{} does not start with `//!`", f.display());
    }
}

/// Which stages each stage may use (ARCHITECTURE.md, "Who may use whom").
const ALLOWED: &[(&str, &[&str])] = &[
    ("syntax", &[]),
    ("symbolic", &[]),
    ("numeric", &[]),
    ("units", &["syntax", "symbolic"]),
    ("model", &["syntax", "symbolic", "units"]),
    ("derive", &["model", "symbolic", "syntax"]),
    ("jit", &["derive", "symbolic"]),
    ("analysis", &["numeric", "jit", "derive", "symbolic", "model", "syntax"]),
    ("simulation", &["numeric", "jit", "derive", "symbolic", "model", "syntax"]),
    ("plot", &["numeric"]),
    ("engine", &["syntax", "symbolic", "numeric", "units", "model", "derive", "jit", "analysis", "simulation", "plot"]),
    (
        "session",
        &["engine", "syntax", "symbolic", "numeric", "units", "model", "derive", "analysis", "simulation", "plot"],
    ),
    ("repl", &["session", "syntax"]),
];

/// The stages (and the binary's name for the crate root's items).
const STAGES: &[&str] = &[
    "syntax",
    "symbolic",
    "numeric",
    "units",
    "model",
    "derive",
    "jit",
    "analysis",
    "simulation",
    "plot",
    "engine",
    "session",
    "repl",
];

/// The stage paths `text` uses that `allowed` does not include, as written with `prefix` (`crate::`, `mech::`).
fn forbidden_uses(text: &str, stage: &str, allowed: &[&str], prefix: &str) -> Vec<String> {
    STAGES
        .iter()
        .filter(|&&other| other != stage && !allowed.contains(&other))
        .filter(|other| text.contains(&format!("{prefix}{other}")))
        .map(|other| format!("{prefix}{other}"))
        .collect()
}

#[test]
fn stages_depend_only_on_earlier_stages() {
    for (stage, allowed) in ALLOWED {
        let dir = Path::new("src").join(stage);
        assert!(dir.exists(), "the stage `{stage}` has a folder");
        let mut files = Vec::new();
        rust_files(&dir, &mut files);
        for f in files {
            let text = std::fs::read_to_string(&f).expect("utf-8");
            let used = forbidden_uses(&text, stage, allowed, "crate::");
            assert!(used.is_empty(), "{} (stage `{stage}`) uses {used:?}", f.display());
        }
    }
}

#[test]
fn the_binary_is_arguments_and_printing_only() {
    // `main.rs` reaches the library through its root re-exports, the
    // session, the REPL and the renderer of diagnostics; never a stage.
    let text = std::fs::read_to_string("src/main.rs").expect("utf-8");
    let used = forbidden_uses(&text, "main", &["session", "repl", "syntax", "engine"], "mech::");
    assert!(used.is_empty(), "src/main.rs uses {used:?}");
    for numerics in ["nalgebra", "mech::numeric", "mech::analysis", "mech::simulation"] {
        assert!(!text.contains(numerics), "src/main.rs uses {numerics}");
    }
}

#[test]
fn the_session_does_no_numerics() {
    // The session parses commands and calls the engine: no root finding,
    // interpolation, linear algebra or evaluation of expressions lives there.
    let mut files = Vec::new();
    rust_files(Path::new("src/session"), &mut files);
    let mut lines = 0;
    for f in files {
        let text = std::fs::read_to_string(&f).expect("utf-8");
        lines += text.lines().count();
        for numerics in [
            "nalgebra",
            "numeric::roots",
            "numeric::linalg",
            "numeric::eigen",
            "numeric::newton",
            "bisect",
            "golden_section",
            "interpolate(",
            "symbolic::eval",
            "solve_in_place",
        ] {
            assert!(!text.contains(numerics), "{} does numerics: it uses `{numerics}`", f.display());
        }
    }
    // The bound grows with the commands (events, period and linearize added
    // about 400 lines of arguments and text, poincare, lyapunov and plot
    // lyapunov about 360 with their text, JSON and figures, sweep about 450:
    // its arguments, its text, JSON and CSV, and its figures, plot poincare
    // about 110, fictitious and the Jacobi label about 40, inertia and
    // principal about 150 with their text and JSON, extremize about 330:
    // its ends checked against the model, its text and JSON, `mech
    // extremize`), showing coordinates in their declared units about 100:
    // it catches a stage's work moving in, not new commands.
    assert!(lines < 4850, "src/session has {lines} lines; move what is not the command language to its stage");
}

#[test]
fn no_ignored_or_should_panic_tests() {
    let mut files = Vec::new();
    rust_files(Path::new("src"), &mut files);
    rust_files(Path::new("tests"), &mut files);
    for f in files {
        let text = std::fs::read_to_string(&f).expect("utf-8");
        for banned in ["#[ignore", "#[should_panic"] {
            let needle = banned.to_string();
            // This file names the attributes in strings; split so it does not match itself.
            if f.ends_with("tidy.rs") {
                continue;
            }
            assert!(!text.contains(&needle), "{} uses {banned}", f.display());
        }
    }
}
