//! Codebase rules checked by a test: every source file starts with a `//!`
//! doc comment, stages depend only on earlier stages, and no test is
//! ignored or expected to panic.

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
    ("model", &["syntax", "symbolic"]),
    ("derive", &["model", "symbolic", "syntax"]),
    ("jit", &["derive", "symbolic"]),
    ("analysis", &["numeric", "jit", "derive", "symbolic", "model", "syntax"]),
    ("simulation", &["numeric", "jit", "derive", "symbolic", "model", "syntax"]),
    ("plot", &["numeric"]),
    ("repl", &["session", "syntax"]),
];

#[test]
fn stages_depend_only_on_earlier_stages() {
    let stages = [
        "syntax",
        "symbolic",
        "numeric",
        "model",
        "derive",
        "jit",
        "analysis",
        "simulation",
        "plot",
        "session",
        "repl",
    ];
    for (stage, allowed) in ALLOWED {
        let dir = Path::new("src").join(stage);
        if !dir.exists() {
            continue;
        }
        let mut files = Vec::new();
        rust_files(&dir, &mut files);
        for f in files {
            let text = std::fs::read_to_string(&f).expect("utf-8");
            for other in stages {
                if other == *stage || allowed.contains(&other) {
                    continue;
                }
                assert!(
                    !text.contains(&format!("crate::{other}")),
                    "{} (stage `{stage}`) uses `crate::{other}`",
                    f.display()
                );
            }
        }
    }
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
