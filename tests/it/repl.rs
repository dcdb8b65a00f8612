//! The REPL: its session behaviour (statements and commands typed one at a
//! time, errors that leave the state alone, redefinitions, `:load` and
//! `:reload`), its completion and multi-line validation, piped input, and
//! one run through a real terminal (tmux).

use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use mech::repl::helper::MechHelper;
use mech::repl::{Colours, Flow, Repl, help};
use mech::session::{Mode, Report, Session};
use mech::symbolic::SymbolId;

use crate::support::assert_close;

/// The pendulum of length 2 typed line by line: ω = sqrt(g/l) = 2.2147.
const PENDULUM: &[&str] = &[
    "param m = 1, l = 2, g = 9.81",
    "coord theta: angle",
    "L = 1/2*m*l^2*theta'^2 + m*g*l*cos(theta)",
    "init theta = 0.3",
];

/// Types one input; returns what went to stdout and to stderr.
fn type_line(repl: &mut Repl, line: &str) -> (String, String) {
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let flow = repl.handle(line, &mut out, &mut err);
    assert_eq!(flow, Flow::Continue, "`{line}` quit the REPL");
    (String::from_utf8_lossy(&out).into_owned(), String::from_utf8_lossy(&err).into_owned())
}

/// Types every line, asserting that none fails.
fn type_all(repl: &mut Repl, lines: &[&str]) -> String {
    let mut all = String::new();
    for line in lines {
        let (out, err) = type_line(repl, line);
        assert!(err.is_empty(), "`{line}` failed:\n{err}");
        all.push_str(&out);
    }
    all
}

/// Runs one line in an interactive session and returns its reports.
fn reports(session: &mut Session, n: usize, line: &str) -> Result<Vec<Report>, String> {
    let id = session.add_source(format!("<repl:{n}>"), line);
    let mut out = Vec::new();
    session
        .run_source(id, &mut |_, r| out.push(r))
        .map_err(|d| mech::syntax::render::render(session.sources(), &d, false))?;
    Ok(out)
}

/// F_0 (the generalized force on the first coordinate) at q = `q`, q' = 0,
/// with the session's current parameter values.
fn forcing_at(session: &Session, q: f64) -> f64 {
    let system = session.system().expect("a complete model");
    let model = &system.model;
    let params = session.parameter_values();
    mech::symbolic::eval::eval(&model.arena, system.forcing[0], &mut |s: SymbolId| {
        if let Some(i) = model.params.iter().position(|p| p.symbol == s) {
            return params[i];
        }
        if s == model.coords[0].q { q } else { 0.0 }
    })
}

/// The value a `print` report carries.
fn printed(reports: &[Report]) -> f64 {
    match reports {
        [Report::Print(mech::session::report::PrintReport { value: Some(v), .. })] => v[0],
        other => panic!("expected one printed value, got {other:?}"),
    }
}

#[test]
fn statements_then_commands_give_the_expected_reports_and_state() {
    let mut session = Session::new(Mode::Interactive);
    for (i, line) in PENDULUM.iter().enumerate() {
        let r = reports(&mut session, i + 1, line).expect("statement accepted");
        assert!(matches!(r.as_slice(), [Report::Defined(_)]), "{line}: {r:?}");
    }
    let system = session.system().expect("complete after L");
    assert_eq!(system.model.coords.iter().map(|c| c.name.as_str()).collect::<Vec<_>>(), ["theta"]);
    assert_eq!(session.parameter_values(), vec![1.0, 2.0, 9.81]);
    assert_eq!(session.initial_state(), Some((vec![0.3], vec![0.0])));
    // F = -m g l sin(theta).
    assert_close(forcing_at(&session, 0.3), -9.81 * 2.0 * 0.3f64.sin(), 1e-12, "F");
    let eom = reports(&mut session, 5, "eom").expect("eom");
    let [Report::Eom(e)] = eom.as_slice() else { panic!("{eom:?}") };
    assert_eq!(e.rows[0].solved.as_deref(), Some("-g*sin(theta)/l"));
    let omega = printed(&reports(&mut session, 6, "print sqrt(g/l)").expect("print"));
    assert_close(omega, (9.81f64 / 2.0).sqrt(), 1e-12, "sqrt(g/l)");
    // `set` changes a value; the next command sees it.
    reports(&mut session, 7, "set g = 1.62").expect("set");
    let omega = printed(&reports(&mut session, 8, "print sqrt(g/l)").expect("print"));
    assert_close(omega, (1.62f64 / 2.0).sqrt(), 1e-12, "sqrt(g/l) on the Moon");
}

#[test]
fn an_error_mid_sequence_leaves_the_state_intact() {
    let mut repl = Repl::new(Colours::default());
    type_all(&mut repl, PENDULUM);
    let before = forcing_at(repl.session(), 0.7);
    // An unknown name, a type error, a parse error and a command error in turn.
    for (bad, message) in [
        ("L = 1/2*m*l^2*theta'^2 - k*theta^2", "unknown name `k`"),
        ("L = (1, 2)", "vector"),
        ("param g = (", "unclosed `(`"),
        ("simulate -1", "negative"),
    ] {
        let (_, err) = type_line(&mut repl, bad);
        assert!(err.contains(message), "`{bad}`: expected `{message}` in:\n{err}");
        assert!(err.contains("<repl:"), "the error names the REPL line:\n{err}");
    }
    assert_eq!(repl.errors(), 4);
    // The model before the bad lines still answers, unchanged.
    assert_close(forcing_at(repl.session(), 0.7), before, 0.0, "F after errors");
    let (out, err) = type_line(&mut repl, "eom");
    assert!(err.is_empty(), "{err}");
    assert!(out.contains("theta'' = -g*sin(theta)/l"), "{out}");
}

#[test]
fn redefining_a_parameter_or_the_lagrangian_replaces_the_old_one() {
    let mut repl = Repl::new(Colours::default());
    type_all(&mut repl, PENDULUM);
    type_all(&mut repl, &["param g = 1.62"]);
    let model = &repl.session().system().expect("model").model;
    assert_eq!(model.params.iter().filter(|p| p.name == "g").count(), 1);
    assert_close(forcing_at(repl.session(), 0.3), -1.62 * 2.0 * 0.3f64.sin(), 1e-12, "F with the new g");
    // A `set` value gives way to a later definition of the parameter.
    type_all(&mut repl, &["set g = 5", "param g = 3"]);
    assert_close(forcing_at(repl.session(), 0.3), -3.0 * 2.0 * 0.3f64.sin(), 1e-12, "F after param g = 3");
    // A new L replaces the old one: a harmonic oscillator, F = -k theta.
    type_all(&mut repl, &["param k = 4", "L = 1/2*m*theta'^2 - 1/2*k*theta^2"]);
    assert_close(forcing_at(repl.session(), 0.3), -4.0 * 0.3, 1e-12, "F of the new L");
    let system = repl.session().system().expect("model");
    assert_eq!(system.mass_matrix.len(), 1);
    let (out, _) = type_line(&mut repl, "eom");
    assert!(out.contains("theta'' = -k*theta/m"), "{out}");
}

#[test]
fn an_init_of_a_body_s_omega_replaces_the_values_set_before() {
    // `set top.omega` gives the quaternion's rates; a later `init top.omega`
    // in the REPL takes over, as a later definition of a parameter does.
    let mut repl = Repl::new(Colours::default());
    type_all(&mut repl, &["body top mass 1 at (0, 0, 0) inertia (1, 1, 2) rotation q", "set top.omega = (0, 0, 4)"]);
    let rate = |repl: &Repl| {
        let (q, v) = repl.session().engine().initial_state().expect("a model");
        (q[0], v[3])
    };
    assert_eq!(rate(&repl), (1.0, 2.0), "q' = ½ q ⊗ (0, ω): q.z' = ω₃/2");
    type_all(&mut repl, &["init top.omega = (0, 0, 1)"]);
    assert_eq!(rate(&repl), (1.0, 0.5), "the init's ω");
}

#[test]
fn a_model_typed_line_by_line_is_incomplete_until_it_has_a_lagrangian() {
    let mut repl = Repl::new(Colours::default());
    let out = type_all(&mut repl, &PENDULUM[..2]);
    assert!(out.contains("not a complete model yet"), "{out}");
    assert!(repl.session().system().is_none());
    assert!(repl.session().names().contains(&"theta".to_string()));
    let (_, err) = type_line(&mut repl, "eom");
    assert!(err.contains("the model is not complete yet"), "{err}");
    type_all(&mut repl, &PENDULUM[2..]);
    assert!(repl.session().system().is_some() && repl.session().incomplete().is_none());
}

/// A fresh directory under the system's temporary directory.
fn temp_dir(tag: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    let dir = std::env::temp_dir().join(format!("mech-repl-{tag}-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn load_and_reload_read_the_file_again() {
    let dir = temp_dir("load");
    let file = dir.join("pendulum.mech");
    std::fs::write(&file, PENDULUM.join("\n") + "\nprint sqrt(g/l)\n").expect("write");
    let mut repl = Repl::new(Colours::default());
    let (out, err) = type_line(&mut repl, &format!(":load {}", file.display()));
    assert!(err.is_empty(), "{err}");
    assert!(out.contains("sqrt(g/l) = 2.214723"), "the file's commands run: {out}");
    assert!(out.contains("coordinate theta; parameters m, l, g"), "{out}");
    assert_eq!(repl.session().loaded, vec![file.clone()]);
    // Typed statements are forgotten by `:reload`, which reads the new text.
    type_all(&mut repl, &["param k = 1"]);
    std::fs::write(&file, PENDULUM.join("\n").replace("l = 2", "l = 4") + "\n").expect("rewrite");
    type_all(&mut repl, &[":reload"]);
    assert_eq!(repl.session().parameter_values(), vec![1.0, 4.0, 9.81]);
    assert!(!repl.session().names().contains(&"k".to_string()));
    // A broken file leaves the session as it was; fixing it and `:reload` works.
    std::fs::write(&file, "coord theta\nL = theta'^2 - q\n").expect("break");
    let (_, err) = type_line(&mut repl, ":reload");
    assert!(err.contains("unknown name `q`") && err.contains("pendulum.mech:2:"), "{err}");
    assert_eq!(repl.session().parameter_values(), vec![1.0, 4.0, 9.81]);
    std::fs::write(&file, "coord x\nL = x'^2/2 - x^2\n").expect("fix");
    type_all(&mut repl, &[":reload"]);
    assert_close(forcing_at(repl.session(), 0.5), -1.0, 1e-12, "F of the fixed file");
    let (_, err) = type_line(&mut repl, &format!(":load {}", dir.join("missing.mech").display()));
    assert!(err.contains("cannot read"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn repl_commands_quit_help_and_reject_unknown_ones() {
    let mut repl = Repl::new(Colours::default());
    let (mut out, mut err) = (Vec::new(), Vec::new());
    assert_eq!(repl.handle(":quit", &mut out, &mut err), Flow::Quit);
    assert_eq!(repl.handle("  :q  ", &mut out, &mut err), Flow::Quit);
    let (out, err) = type_line(&mut repl, ":frobnicate");
    assert!(out.is_empty() && err.contains("not a REPL command") && err.contains(":load"), "{err}");
    let (out, _) = type_line(&mut repl, ":help");
    for e in help::ENTRIES {
        assert!(out.contains(e.name), "`:help` lists `{}`", e.name);
    }
    let (out, _) = type_line(&mut repl, ":help load");
    assert!(out.contains(":load FILE") && out.contains("example:"), "{out}");
    let (_, err) = type_line(&mut repl, ":help frobnicate");
    assert!(err.contains("no help on `frobnicate`"), "{err}");
    let (_, err) = type_line(&mut repl, ":help simulat");
    assert!(err.contains("did you mean `simulate`?"), "{err}");
}

#[test]
fn help_covers_every_keyword_and_its_examples_parse() {
    use mech::syntax::parser::{COMMAND_KEYWORDS, STATEMENT_KEYWORDS};
    for keyword in STATEMENT_KEYWORDS.iter().chain(COMMAND_KEYWORDS).chain(&["T", "V", "L"]) {
        assert!(help::find(keyword).is_some(), "`:help {keyword}` has no entry");
    }
    for entry in help::ENTRIES.iter().filter(|e| !e.name.starts_with(':')) {
        let mut sources = mech::syntax::source::Sources::new();
        let id = sources.add("example", entry.example);
        let ast = mech::syntax::parse(&sources, id);
        let ast = ast.unwrap_or_else(|d| {
            panic!("example of `{}`:\n{}", entry.name, mech::syntax::render::render(&sources, &d, false))
        });
        assert_eq!(ast.stmts.len(), 1, "the example of `{}` is one statement", entry.name);
    }
}

#[test]
fn completion_offers_commands_keywords_and_the_models_names() {
    use rustyline::completion::Completer;
    let mut repl = Repl::new(Colours::default());
    type_all(&mut repl, &PENDULUM[..2]);
    let mut helper = MechHelper::new(false);
    helper.set_names(repl.session().names());
    let history = rustyline::history::DefaultHistory::new();
    let ctx = rustyline::Context::new(&history);
    let (start, pairs) = helper.complete("print the", 9, &ctx).expect("completes");
    assert_eq!(start, 6);
    assert_eq!(pairs.iter().map(|p| p.replacement.as_str()).collect::<Vec<_>>(), ["theta"]);
    let words = |line: &str| helper.candidates(line, line.len()).1;
    assert_eq!(words("sim"), ["simulate"]);
    assert_eq!(words(":rel"), [":reload"]);
    assert!(words("L = 1/2*m*").contains(&"theta".to_string()));
    assert!(words("print s").contains(&"sqrt".to_string()) && words("print s").contains(&"sin".to_string()));
    assert_eq!(words("simulate 10 method rk"), ["rk4", "rk45"]);
    assert_eq!(words(":help mo"), ["modes", "momenta"]);
    assert!(words("print zz").is_empty());
    // Hints: the rest of a command's form after its name, the rest of a unique keyword.
    use rustyline::hint::{Hint, Hinter};
    let hint = |line: &str| helper.hint(line, line.len(), &ctx).map(|h| h.display().to_string());
    assert_eq!(
        hint("simulate ").as_deref(),
        Some(
            "T [dt DT] [method dop853|rk45|rk4|verlet|gauss4|taylor] [rtol R] [atol A] [with INPUT = EXPR, …] [until EXPR = C [rising|falling]]"
        )
    );
    assert_eq!(hint("lagr").as_deref(), Some("angian"));
    assert_eq!(hint("print th"), None);
}

#[test]
fn unfinished_statements_continue_on_the_next_line() {
    use mech::syntax::parser::ends_inside_statement as open;
    for text in ["let r = (a,", "L = x'^2 +", "param a = 1,", "let r = l*(sin(theta),\n  -cos(theta)", "L = x + # note"]
    {
        assert!(open(text), "`{text}` should ask for more");
    }
    for text in ["let r = (a, b)", "L = x'^2", "print \"(\"", "let r = (a,\n b)", "let r = (a\nlet s = 1", "eom"] {
        assert!(!open(text), "`{text}` is complete");
    }
    // What the validator joins, the parser reads as one statement.
    let mut repl = Repl::new(Colours::default());
    type_all(&mut repl, PENDULUM);
    let out = type_all(&mut repl, &["let r = l*(sin(theta),\n        -cos(theta))", "print |r|"]);
    assert!(out.contains("= 2\n"), "|r| = l = 2: {out}");
}

/// Runs `mech` with `input` on a pipe; returns (status, stdout, stderr).
fn piped(input: &str) -> (i32, String, String) {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_mech"))
        .env("NO_COLOR", "1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("mech starts");
    child.stdin.take().expect("stdin").write_all(input.as_bytes()).expect("write stdin");
    let out = child.wait_with_output().expect("mech finishes");
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (out.status.code().unwrap_or(-1), text(&out.stdout), text(&out.stderr))
}

/// The REPL with input from a pipe: no prompt, reports on stdout, errors
/// on stderr, exit status 1 if any input failed.
fn check_piped_session() {
    let mut input = PENDULUM.join("\n");
    input.push_str("\nlet r = l*(sin(theta),\n  -cos(theta))\nprint sqrt(g/l)\n:quit\nprint 1\n");
    let (code, out, err) = piped(&input);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("sqrt(g/l) = 2.214723"), "{out}");
    assert!(!out.contains("mech>") && !out.contains("print 1 ="), "no prompt, nothing after :quit: {out}");
    let (code, out, err) = piped("coord x\nL = x'^2 - y\nprint 2*3\n");
    assert_eq!(code, 1);
    assert!(err.contains("<repl:2>:1:") && err.contains("unknown name `y`"), "{err}");
    assert!(out.contains("defined coordinate x"), "{out}");
}

#[test]
fn piped_input_runs_line_by_line() {
    check_piped_session();
}

/// A tmux server of our own (its own socket), running `mech` in one pane.
struct Tmux {
    socket: String,
}

impl Tmux {
    fn run(&self, args: &[&str]) -> std::process::Output {
        Command::new("tmux").arg("-L").arg(&self.socket).args(args).output().expect("tmux runs")
    }

    fn keys(&self, keys: &[&str]) {
        let mut args = vec!["send-keys", "-t", "T"];
        args.extend(keys);
        self.run(&args);
    }

    fn text(&self, text: &str) {
        self.run(&["send-keys", "-t", "T", "-l", text]);
    }

    fn screen(&self) -> String {
        let out = self.run(&["capture-pane", "-p", "-J", "-t", "T", "-S", "-200"]);
        String::from_utf8_lossy(&out.stdout).lines().map(str::trim_end).collect::<Vec<_>>().join("\n")
    }

    /// Waits (up to 10 s) until the screen satisfies `ok`.
    fn wait_for(&self, what: &str, ok: impl Fn(&str) -> bool) -> String {
        let start = Instant::now();
        loop {
            let screen = self.screen();
            if ok(&screen) {
                return screen;
            }
            assert!(start.elapsed() < Duration::from_secs(10), "timed out waiting for {what}; screen:\n{screen}");
            std::thread::sleep(Duration::from_millis(30));
        }
    }

    fn wait_for_text(&self, text: &str) -> String {
        self.wait_for(&format!("`{text}`"), |s| s.contains(text))
    }

    /// Waits until `text` is on the screen and a fresh prompt follows it
    /// (keys that arrive together with the Ctrl-C or Enter that ends a
    /// line may be dropped with it, so the next line waits for the prompt).
    fn wait_for_prompt_after(&self, text: &str) -> String {
        self.wait_for(&format!("`{text}` and a prompt"), |s| {
            let last = s.lines().rev().find(|l| !l.is_empty()).unwrap_or("");
            s.contains(text) && last == "mech>"
        })
    }

    /// Types a line, presses Enter and waits for `answer` and the next prompt.
    fn enter(&self, line: &str, answer: &str) -> String {
        self.text(line);
        self.keys(&["Enter"]);
        self.wait_for_prompt_after(answer)
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        self.run(&["kill-server"]);
    }
}

fn tmux_available() -> bool {
    Command::new("tmux").arg("-V").output().is_ok_and(|o| o.status.success())
}

#[test]
fn a_session_through_a_real_terminal() {
    if !tmux_available() {
        // CI installs tmux (.ci/run); without it, test the same session through a pipe.
        eprintln!("tmux is not installed: testing the REPL through a pipe instead");
        check_piped_session();
        return;
    }
    let dir = temp_dir("tty");
    let history = dir.join("history");
    let tmux = Tmux { socket: format!("mech-test-{}", std::process::id()) };
    let command =
        format!("env MECH_HISTORY='{}' '{}'; echo EXITED $?; sleep 5", history.display(), env!("CARGO_BIN_EXE_mech"));
    let started = tmux.run(&["new-session", "-d", "-s", "T", "-x", "120", "-y", "50", &command]);
    assert!(started.status.success(), "tmux new-session: {}", String::from_utf8_lossy(&started.stderr));
    tmux.wait_for_prompt_after("mech");
    tmux.enter(PENDULUM[0], "defined parameter m");
    tmux.enter(PENDULUM[1], "defined coordinate theta");
    // Tab completes `the` to the coordinate's name.
    tmux.text("L = 1/2*m*l^2*the");
    tmux.keys(&["Tab"]);
    tmux.wait_for_text("mech> L = 1/2*m*l^2*theta");
    tmux.enter("'^2 + m*g*l*cos(theta)", "defined L");
    tmux.enter(PENDULUM[3], "defined initial state");
    // Ctrl-C cancels a half-typed line.
    tmux.text("print nonsense_name");
    tmux.keys(&["C-c"]);
    tmux.wait_for_prompt_after("mech> print nonsense_name");
    let screen = tmux.enter("print sqrt(g/l)", "sqrt(g/l) = 2.214723");
    assert!(!screen.contains("unknown name `nonsense_name`"), "the cancelled line ran:\n{screen}");
    // A line with an open bracket continues on the next one.
    tmux.text("print (sqrt(g/l),");
    tmux.keys(&["Enter"]);
    tmux.enter("2*pi*sqrt(l/g))", "= (2.214723, 2.837007)");
    // Ctrl-C stops a long simulation, which keeps what it computed.
    tmux.text("simulate 1e9");
    tmux.keys(&["Enter"]);
    std::thread::sleep(Duration::from_millis(200));
    tmux.keys(&["C-c"]);
    tmux.wait_for_prompt_after("interrupted at t = ");
    let csv = dir.join("run.csv");
    tmux.enter(&format!("export \"{}\"", csv.display()), "samples)");
    let rows = std::fs::read_to_string(&csv).expect("the kept trajectory is exported").lines().count();
    assert!(rows > 100, "the interrupted run kept its samples ({rows} rows)");
    tmux.text(":quit");
    tmux.keys(&["Enter"]);
    tmux.wait_for_text("EXITED 0");
    let saved = std::fs::read_to_string(&history).expect("the history file is written");
    assert!(saved.contains("L = 1/2*m*l^2*theta'^2 + m*g*l*cos(theta)"), "{saved}");
    assert!(saved.contains("print sqrt(g/l)") && saved.contains(":quit"), "{saved}");
    assert!(!saved.contains("nonsense_name"), "a cancelled line is not history: {saved}");
    drop(tmux);
    let _ = std::fs::remove_dir_all(&dir);
}
