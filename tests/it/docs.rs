//! Docs that cannot rot: every ```mech block in README.md and docs/*.md
//! runs as a script without error, the README's tour prints the output it
//! shows, and every example file runs as written.

use std::path::Path;

use super::support::run;

/// The ```mech blocks of a markdown file.
fn mech_blocks(text: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut current: Option<String> = None;
    for line in text.lines() {
        match (&mut current, line.trim_start()) {
            (None, l) if l.starts_with("```mech") => current = Some(String::new()),
            (Some(_), l) if l.starts_with("```") => blocks.extend(current.take()),
            (Some(b), _) => {
                b.push_str(line);
                b.push('\n');
            }
            (None, _) => {}
        }
    }
    blocks
}

#[test]
fn every_mech_snippet_in_the_docs_runs() {
    let mut files = vec![Path::new("README.md").to_path_buf()];
    if let Ok(dir) = std::fs::read_dir("docs") {
        files.extend(dir.flatten().map(|e| e.path()).filter(|p| p.extension().is_some_and(|e| e == "md")));
    }
    let mut count = 0;
    for f in files {
        let text = std::fs::read_to_string(&f).expect("readable");
        for block in mech_blocks(&text) {
            count += 1;
            if let Err(e) = run(&block) {
                panic!("a snippet in {} fails:\n{block}\n{e}", f.display());
            }
        }
    }
    assert!(count >= 3, "expected mech snippets in the docs, found {count}");
}

#[test]
fn every_example_runs_as_written() {
    let mut n = 0;
    for entry in std::fs::read_dir("examples").expect("examples/").flatten() {
        let path = entry.path();
        if path.extension().is_none_or(|e| e != "mech") {
            continue;
        }
        n += 1;
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_mech")).arg("run").arg(&path).output().expect("runs");
        assert!(out.status.success(), "{} failed:\n{}", path.display(), String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(!text.trim().is_empty(), "{} printed nothing", path.display());
        // `..inf` is the language's unbounded end of a domain (`r in 0..inf`), not a number.
        let numbers = text.replace("..inf", "..");
        assert!(
            !numbers.contains("NaN") && !numbers.contains("inf"),
            "{} printed a non-finite number:\n{text}",
            path.display()
        );
    }
    assert!(n >= 2);
}

/// The README's 30-second tour shows real output: its ```mech block, run
/// with `mech run`, prints its ```text block (timings aside).
#[test]
fn the_readme_tour_prints_what_the_readme_shows() {
    let readme = std::fs::read_to_string("README.md").expect("README.md");
    let tour = &readme[readme.find("## A 30-second tour").expect("a tour section")..];
    let block = |fence: &str| -> String {
        let start = tour.find(fence).expect("a fenced block") + fence.len();
        let body = &tour[start..];
        let body = &body[body.find('\n').map_or(0, |i| i + 1)..];
        body[..body.find("```").expect("a closing fence")].to_string()
    };
    let (source, shown) = (block("```mech"), block("```text"));
    let dir = std::env::temp_dir().join(format!("mech-tour-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("tour.mech");
    std::fs::write(&path, &source).expect("write");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mech")).arg("run").arg(&path).output().expect("runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // Wall-clock times differ from run to run: compare them as `N ms`.
    let mask = |text: &str| -> String {
        text.lines()
            .map(|line| match line.rfind(", ") {
                Some(i) if line.ends_with(" ms") => format!("{}, N ms", &line[..i]),
                _ => line.to_string(),
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(mask(&String::from_utf8_lossy(&out.stdout)).trim_end(), mask(&shown).trim_end());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `examples/embed.rs`, which `cargo test` builds beside this test binary,
/// runs as docs/library.md says: it simulates, changes g without
/// recompiling, reads equilibria and modes, reports a refused name, and
/// cancels a long run from another thread.
#[test]
fn the_embedding_example_runs() {
    let deps = std::env::current_exe().expect("the test binary").parent().map(Path::to_path_buf).expect("its folder");
    let example = deps.join("../examples/embed").with_extension(std::env::consts::EXE_EXTENSION);
    let out = std::process::Command::new(&example).output().unwrap_or_else(|e| panic!("{}: {e}", example.display()));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}\n{text}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("(compiled in 0 s)"), "no recompilation for a new g:\n{text}");
    assert!(text.contains("ω = 1.272792 rad/s (sqrt(g/l) = 1.272792)"), "{text}");
    assert!(text.contains("refused: `lenght` is neither a parameter nor a coordinate"), "{text}");
    assert!(text.contains("cancelled at t = "), "{text}");
}
