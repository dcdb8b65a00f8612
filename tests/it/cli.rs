//! The command line: exit statuses 0, 1 and 2, messages on stderr with
//! file:line:column, JSON on stdout.

use std::process::Command;

fn mech(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mech")).args(args).env("NO_COLOR", "1").output().expect("runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn temp_file(name: &str, contents: &[u8]) -> String {
    let dir = std::env::temp_dir().join(format!("mech-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(name);
    std::fs::write(&path, contents).expect("write");
    path.display().to_string()
}

#[test]
fn check_succeeds_on_an_example() {
    let (code, _, err) = mech(&["check", "examples/pendulum.mech"]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn eom_json_follows_the_spec() {
    let (code, out, err) = mech(&["eom", "examples/double_pendulum.mech", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("one JSON document");
    assert_eq!(v["coordinates"], serde_json::json!(["theta1", "theta2"]));
    assert_eq!(v["parameters"]["g"], serde_json::json!(9.81));
    assert_eq!(v["mass_matrix"].as_array().map(Vec::len), Some(2));
    assert_eq!(v["forcing"].as_array().map(Vec::len), Some(2));
    assert_eq!(v["autonomous"], serde_json::json!(true));
    assert_eq!(v["cyclic"], serde_json::json!([]));
    assert!(v["constraints"].is_array());
}

#[test]
fn eom_latex_is_an_aligned_block() {
    let (code, out, _) = mech(&["eom", "examples/pendulum.mech", "--latex"]);
    assert_eq!(code, 0);
    assert!(out.contains("\\begin{aligned}") && out.contains("\\ddot{\\theta}"), "{out}");
}

#[test]
fn a_model_error_exits_1_with_a_location() {
    let path = temp_file("bad.mech", b"coord x\nL = 1/2*x'^2 - y\n");
    let (code, _, err) = mech(&["check", &path]);
    assert_eq!(code, 1);
    assert!(err.contains(&format!("{path}:2:16")), "{err}");
    assert!(err.contains("unknown name `y`"), "{err}");
}

#[test]
fn invalid_utf8_exits_1_with_a_location() {
    let path = temp_file("latin1.mech", b"coord x\nL = 1/2*x'^2 # caf\xe9\n");
    let (code, _, err) = mech(&["check", &path]);
    assert_eq!(code, 1);
    assert!(err.contains("UTF-8") && err.contains(&format!("{path}:2:")), "{err}");
}

#[test]
fn an_empty_file_exits_1() {
    let path = temp_file("empty.mech", b"");
    let (code, _, err) = mech(&["check", &path]);
    assert_eq!(code, 1, "{err}");
}

#[test]
fn a_file_of_constants_runs_and_the_motion_subcommands_refuse_it() {
    let path = temp_file("constants.mech", b"param M = 2, a = 0.5\ninertia cube mass M size a\nprint M*a^2/6\n");
    let (code, out, err) = mech(&["run", &path]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("M*a^2/6 = 0.083333"), "{out}");
    for sub in [&["eom"][..], &["equilibria"], &["modes"], &["simulate", "--t-end", "1"]] {
        let (code, _, err) = mech(&[sub, &[path.as_str()]].concat());
        assert_eq!(code, 1, "{sub:?}: {err}");
        assert!(err.contains("needs coordinates") && err.contains(&format!("{path}:1:1")), "{sub:?}: {err}");
    }
}

#[test]
fn bad_usage_exits_2() {
    let (code, _, _) = mech(&["eom"]);
    assert_eq!(code, 2);
    let (code, _, _) = mech(&["frobnicate"]);
    assert_eq!(code, 2);
}

#[test]
fn missing_file_exits_1() {
    let (code, _, err) = mech(&["check", "no/such/file.mech"]);
    assert_eq!(code, 1);
    assert!(err.contains("cannot read"), "{err}");
}

#[test]
fn run_executes_commands_in_order_and_set_overrides() {
    let (code, out, err) = mech(&["run", "examples/pendulum.mech", "--set", "l=2"]);
    assert_eq!(code, 0, "{err}");
    let l_pos = out.find("L = ").expect("lagrangian printed");
    let eom_pos = out.find("equations of motion").expect("eom printed");
    assert!(l_pos < eom_pos);
    let (code, _, err) = mech(&["run", "examples/pendulum.mech", "--set", "nosuch=2"]);
    assert_eq!(code, 1, "{err}");
}

#[test]
fn help_lists_subcommands_and_the_repl_table() {
    let (code, out, err) = mech(&["help"]);
    assert_eq!(code, 0, "{err}");
    for name in ["run", "simulate", "body", "constraint", "conserved", ":load", "expressions"] {
        assert!(out.lines().any(|l| l.trim_start().starts_with(name)), "`mech help` lists `{name}`:\n{out}");
    }
    for e in mech::repl::help::ENTRIES {
        assert!(out.contains(e.name), "`mech help` lists `{}`", e.name);
    }
}

#[test]
fn help_on_a_topic_prints_the_repl_entry() {
    let (code, out, _) = mech(&["help", "body"]);
    assert_eq!(code, 0);
    let entry = mech::repl::help::find("body").expect("an entry");
    assert!(out.contains(entry.usage) && out.contains(entry.example), "{out}");
    // A command that is also a subcommand shows both forms.
    let (code, out, _) = mech(&["help", "simulate"]);
    assert_eq!(code, 0);
    assert!(out.contains("simulate T [dt DT]") && out.contains("mech simulate [OPTIONS] --t-end <T> <FILE>"), "{out}");
    // A subcommand with no entry prints its long help.
    let (code, out, _) = mech(&["help", "run"]);
    assert_eq!(code, 0);
    assert!(out.contains("Usage: mech run") && out.contains("--set"), "{out}");
}

#[test]
fn help_on_an_unknown_topic_exits_2_with_suggestions() {
    let (code, out, err) = mech(&["help", "simulat"]);
    assert_eq!(code, 2);
    assert!(out.is_empty(), "{out}");
    assert!(err.contains("no help on `simulat`") && err.contains("did you mean `simulate`"), "{err}");
    let (code, _, err) = mech(&["help", "equilibrium"]);
    assert_eq!(code, 2);
    assert!(err.contains("`equilibria`"), "{err}");
    let (code, _, err) = mech(&["help", "frobnicate"]);
    assert_eq!(code, 2);
    assert!(err.contains("no help on `frobnicate`") && !err.contains("did you mean"), "{err}");
}

#[test]
fn clap_help_flags_still_work() {
    let (code, out, _) = mech(&["--help"]);
    assert_eq!(code, 0);
    assert!(out.contains("Usage: mech") && out.contains("help"), "{out}");
    let (code, out, _) = mech(&["simulate", "--help"]);
    assert_eq!(code, 0);
    assert!(out.contains("--t-end") && out.contains("--method"), "{out}");
    let (code, out, _) = mech(&["--version"]);
    assert_eq!(code, 0);
    assert!(out.starts_with("mech "), "{out}");
}

/// Every `mech …` line under "Examples:" in `mech --help` and each
/// subcommand's `--help` runs as written (from a scratch folder, with
/// `examples/` pointing at the repository's), so the help text cannot rot.
#[test]
fn every_example_in_the_help_text_runs() {
    let (_, top, _) = mech(&["--help"]);
    let subcommands: Vec<String> = top
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .collect();
    assert!(subcommands.len() >= 8, "{top}");
    let scratch = std::env::temp_dir().join(format!("mech-cli-help-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).expect("scratch dir");
    let examples = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut ran = 0;
    for sub in std::iter::once(None).chain(subcommands.iter().map(Some)) {
        let args: Vec<&str> = sub.iter().map(|s| s.as_str()).chain(["--help"]).collect();
        let (_, help, _) = mech(&args);
        let lines = help.lines().skip_while(|l| !l.starts_with("Example")).skip(1).take_while(|l| l.starts_with("  "));
        for line in lines {
            // The command ends where a pipe, redirect or two-space comment starts.
            let command = line.trim().split("  ").next().unwrap_or("");
            let command = command.split(['|', '>', '&']).next().unwrap_or("").trim();
            let words: Vec<String> = command
                .split_whitespace()
                .map(|w| match w.strip_prefix("examples/") {
                    Some(file) => examples.join(file).display().to_string(),
                    None => w.to_string(),
                })
                .collect();
            if words.first().map(String::as_str) != Some("mech") || words.len() < 2 || command.contains("model.mech") {
                continue;
            }
            let out = Command::new(env!("CARGO_BIN_EXE_mech"))
                .args(&words[1..])
                .current_dir(&scratch)
                .env("NO_COLOR", "1")
                .stdin(std::process::Stdio::null())
                .output()
                .expect("runs");
            assert!(out.status.success(), "`{command}` failed:\n{}", String::from_utf8_lossy(&out.stderr));
            ran += 1;
        }
    }
    assert!(ran >= 15, "only {ran} examples found");
    let _ = std::fs::remove_dir_all(&scratch);
}

#[test]
fn poincare_and_lyapunov_json_give_every_point_the_exponents_and_the_timing() {
    let (code, out, err) = mech(&["run", "examples/henon_heiles.mech", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("one JSON document");
    let outputs = v["outputs"].as_array().expect("outputs");
    let section = outputs.iter().find(|o| o.get("points").is_some()).expect("the section");
    assert_eq!(section["count"], serde_json::json!(300));
    assert_eq!(section["points"].as_array().map(Vec::len), Some(300));
    assert_eq!(section["section"]["direction"], serde_json::json!("rising"));
    assert!(section["points"][0]["state"]["y'"].is_number());
    assert!(section["energy"]["max_deviation"].as_f64().is_some_and(|d| d < 1e-10));
    for stage in ["parse", "derive", "compile", "integrate"] {
        assert!(section["timing"][stage].is_number(), "timing.{stage}");
    }
    let exponents = outputs.iter().find(|o| o.get("exponents").is_some()).expect("the exponents");
    assert_eq!(exponents["exponents"].as_array().map(Vec::len), Some(4));
    assert_eq!(exponents["history"].as_array().map(Vec::len), Some(1000));
    assert!(exponents["sum"].as_f64().is_some_and(|s| s.abs() < 1e-6));
}
