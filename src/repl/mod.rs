//! The interactive front end (`mech`, `mech repl [FILE]`): a rustyline loop
//! over a [`Session`] in interactive mode. Each input becomes a source named
//! `<repl:N>` so errors point at it; an error is printed and leaves the
//! session as it was. Lines that start with `:` are the REPL's own commands
//! (`:load`, `:reload`, `:help`, `:quit`, see [`help::ENTRIES`]).
//!
//! [`Repl::handle`] does all the work for one input and writes to any
//! `Write`, so the session behaviour is tested without a terminal; [`run`]
//! adds the line editor, the history file and Ctrl-C.

pub mod help;
pub mod helper;
pub mod progress;

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use rustyline::error::ReadlineError;
use rustyline::history::FileHistory;
use rustyline::{CompletionType, Config, Editor};

use crate::CancelToken;
use crate::session::output::text;
use crate::session::{Mode, Report, Session};
use crate::syntax::diagnostic::{Diagnostic, Diagnostics};
use crate::syntax::render::render;
use crate::syntax::span::Span;

use help::{ReplCommand, Style};
use helper::MechHelper;

/// Whether the REPL goes on after an input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Flow {
    /// Read the next input.
    Continue,
    /// `:quit` was given.
    Quit,
}

/// Where colour is used: reports on stdout, diagnostics on stderr.
#[derive(Clone, Copy, Debug, Default)]
pub struct Colours {
    /// Colour in what goes to `out` (headings, feedback).
    pub out: bool,
    /// Colour in diagnostics written to `err`.
    pub err: bool,
}

/// The REPL's state: the session, the input count and the file to reload.
pub struct Repl {
    /// The session the inputs run in (replaced whole by `:load`).
    session: Session,
    /// Inputs read so far; the next one is `<repl:{inputs + 1}>`.
    inputs: usize,
    /// The file of the last `:load` (also when it failed), for `:reload`.
    file: Option<PathBuf>,
    /// Where colour is used.
    colours: Colours,
    /// How many inputs ended in an error.
    errors: usize,
    /// Cancels the running input's long computations (shared by every
    /// session `:load` starts, so Ctrl-C reaches the current one).
    cancel: CancelToken,
}

impl Repl {
    /// An empty interactive session.
    pub fn new(colours: Colours) -> Repl {
        let cancel = CancelToken::new();
        let session = Repl::new_session(&cancel);
        Repl { session, inputs: 0, file: None, colours, errors: 0, cancel }
    }

    /// A fresh interactive session watched by `cancel`, with a progress line.
    fn new_session(cancel: &CancelToken) -> Session {
        let mut session = Session::new(Mode::Interactive);
        session.set_cancel_token(cancel.clone());
        session.set_progress(Box::new(progress::TerminalProgress::on_stderr()));
        session
    }

    /// The token that stops the running input's long computations.
    pub fn cancel_token(&self) -> CancelToken {
        self.cancel.clone()
    }

    /// The current session.
    pub fn session(&self) -> &Session {
        &self.session
    }

    /// How many inputs so far ended in an error.
    pub fn errors(&self) -> usize {
        self.errors
    }

    /// Runs one input (one line, or several joined by the validator):
    /// reports go to `out`, diagnostics to `err`.
    pub fn handle(&mut self, input: &str, out: &mut dyn Write, err: &mut dyn Write) -> Flow {
        if input.trim().is_empty() {
            return Flow::Continue;
        }
        self.inputs += 1;
        let id = self.session.add_source(format!("<repl:{}>", self.inputs), input);
        let result = if input.trim_start().starts_with(':') {
            match self.repl_command(input, id, out, err) {
                Ok(Flow::Quit) => return Flow::Quit,
                Ok(Flow::Continue) => Ok(()),
                Err(d) => Err(d),
            }
        } else {
            let style = Style { colour: self.colours.out };
            self.session.run_source(id, &mut |session, report| write_report(session, &report, &style, out))
        };
        if let Err(d) = result {
            self.errors += 1;
            let _ = write!(err, "{}", render(self.session.sources(), &d, self.colours.err));
        }
        let _ = out.flush();
        Flow::Continue
    }

    /// Starts afresh from a file (`:load FILE`, `mech repl FILE`): its
    /// statements and commands run in a new session, which replaces the
    /// current one only if the whole file ran without error.
    pub fn load(&mut self, path: &Path, out: &mut dyn Write, err: &mut dyn Write) -> bool {
        self.file = Some(path.to_path_buf());
        match self.load_into_new_session(path, out) {
            Ok(summary) => {
                let _ = writeln!(out, "{}", Style { colour: self.colours.out }.dim(&summary));
                true
            }
            Err((sources_of, d)) => {
                self.errors += 1;
                let sources = match &sources_of {
                    Some(fresh) => fresh.sources(),
                    None => self.session.sources(),
                };
                let _ = write!(err, "{}", render(sources, &d, self.colours.err));
                let _ = writeln!(err, "the session is unchanged; fix the file and `:reload`");
                false
            }
        }
    }

    /// Runs `path` in a new session and swaps it in; on error returns the
    /// diagnostics with the session whose sources they point into.
    fn load_into_new_session(
        &mut self,
        path: &Path,
        out: &mut dyn Write,
    ) -> Result<String, (Option<Box<Session>>, Diagnostics)> {
        let name = path.display().to_string();
        let unreadable = |why: String| (None, Diagnostics::from(Diagnostic::error_unlocated(why)));
        let bytes = std::fs::read(path).map_err(|e| unreadable(format!("cannot read `{name}`: {e}")))?;
        let text = String::from_utf8(bytes).map_err(|_| unreadable(format!("`{name}` is not valid UTF-8")))?;
        let mut fresh = Repl::new_session(&self.cancel);
        let id = fresh.add_source(name.clone(), text);
        let style = Style { colour: self.colours.out };
        let result = fresh.run_source(id, &mut |session, report| {
            // The summary below replaces the list of everything defined.
            if !matches!(report, Report::Defined(_)) {
                write_report(session, &report, &style, out);
            }
        });
        if let Err(d) = result {
            return Err((Some(Box::new(fresh)), d));
        }
        fresh.loaded = vec![path.to_path_buf()];
        let summary = load_summary(&fresh, &name);
        self.session = fresh;
        Ok(summary)
    }

    /// Runs a `:` command written in source `id`.
    fn repl_command(
        &mut self,
        input: &str,
        id: crate::syntax::source::SourceId,
        out: &mut dyn Write,
        err: &mut dyn Write,
    ) -> Result<Flow, Diagnostics> {
        let offset = input.len() - input.trim_start().len();
        let trimmed = input.trim();
        let word = trimmed.split_whitespace().next().unwrap_or(trimmed);
        let argument = trimmed[word.len()..].trim();
        let argument_start = offset + trimmed.len() - trimmed[word.len()..].trim_start().len();
        let word_span = Span::new(id, offset, offset + word.len());
        let argument_span = Span::new(id, argument_start, argument_start + argument.len());
        let style = Style { colour: self.colours.out };
        let Some(command) = help::repl_command(word) else {
            let known: Vec<String> = help::repl_command_names().map(|n| format!("`{n}`")).collect();
            return Err(Diagnostic::error(word_span, format!("`{word}` is not a REPL command"))
                .with_hint(format!("the REPL commands are {}; `:help` lists everything", known.join(", ")))
                .into());
        };
        let no_argument = |what: &str| {
            Diagnostics::from(
                Diagnostic::error(argument_span, format!("`{what}` takes no argument"))
                    .with_hint("`:load FILE` loads another file"),
            )
        };
        match command {
            ReplCommand::Quit if argument.is_empty() => return Ok(Flow::Quit),
            ReplCommand::Quit => return Err(no_argument(":quit")),
            ReplCommand::Help if argument.is_empty() => {
                let _ = write!(out, "{}", help::overview(&style));
            }
            ReplCommand::Help => match help::find(argument) {
                Some(entry) => {
                    let _ = write!(out, "{}", help::detail(entry, &style));
                }
                None => {
                    let near = help::suggestions(argument, &[]);
                    let hint = if near.is_empty() {
                        "`:help` lists every statement, command and topic".to_string()
                    } else {
                        format!(
                            "did you mean {}? `:help` lists every statement, command and topic",
                            help::or_list(&near)
                        )
                    };
                    return Err(Diagnostic::error(argument_span, format!("there is no help on `{argument}`"))
                        .with_hint(hint)
                        .into());
                }
            },
            ReplCommand::Load if argument.is_empty() => {
                return Err(Diagnostic::error(word_span, "`:load` needs a file")
                    .with_hint("e.g. `:load examples/pendulum.mech`")
                    .into());
            }
            ReplCommand::Load => {
                let path = PathBuf::from(argument.trim_matches('"'));
                self.load(&path, out, err);
            }
            ReplCommand::Reload if !argument.is_empty() => return Err(no_argument(":reload")),
            ReplCommand::Reload => match self.file.clone() {
                Some(path) => {
                    self.load(&path, out, err);
                }
                None => {
                    return Err(Diagnostic::error(word_span, "no file was loaded, so there is nothing to reload")
                        .with_hint("`:load FILE` first")
                        .into());
                }
            },
        }
        Ok(Flow::Continue)
    }
}

/// Writes one report: rendered as text, feedback on statements dimmed, with
/// a note while the model is not complete yet.
fn write_report(session: &Session, report: &Report, style: &Style, out: &mut dyn Write) {
    match report {
        Report::Defined(_) => {
            let _ = write!(out, "{}", style.dim(&text::render(report)));
            if let Some(why) = session.incomplete().and_then(|d| d.0.first()) {
                let _ = writeln!(out, "{}", style.dim(&format!("  (not a complete model yet: {})", why.message)));
            }
        }
        _ => {
            let _ = write!(out, "{}", text::render(report));
        }
    }
}

/// `loaded FILE: coordinates …; parameters …` after a `:load`.
fn load_summary(session: &Session, name: &str) -> String {
    let Some(system) = session.system() else {
        return match session.incomplete().and_then(|d| d.0.first()) {
            Some(why) => format!("loaded {name} (not a complete model yet: {})", why.message),
            None => format!("loaded {name} (no model statements)"),
        };
    };
    let list = |what: &str, names: Vec<&str>| match names.len() {
        0 => None,
        1 => Some(format!("{what} {}", names[0])),
        _ => Some(format!("{what}s {}", names.join(", "))),
    };
    let model = &system.model;
    let parts: Vec<String> = [
        list("coordinate", model.coords.iter().map(|c| c.name.as_str()).collect()),
        list("parameter", model.params.iter().map(|p| p.name.as_str()).collect()),
    ]
    .into_iter()
    .flatten()
    .collect();
    format!("loaded {name}: {}", parts.join("; "))
}

/// Installs the Ctrl-C handler (once per process, for this REPL). While
/// an input runs (`running`), the first Ctrl-C cancels its long
/// computations, which stop and keep what they computed, and a second one
/// quits. At the prompt the line editor reads Ctrl-C itself, as a key; a
/// Ctrl-C that still arrives as a signal there (input from a pipe) ends
/// mech as it would without a handler.
fn install_interrupt_handler(running: Arc<AtomicBool>, cancel: CancelToken) {
    let _ = ctrlc::set_handler(move || {
        if running.load(Ordering::SeqCst) && !cancel.is_cancelled() {
            cancel.cancel();
        } else {
            std::process::exit(130);
        }
    });
}

/// Runs the REPL on the terminal (or on piped input) until `:quit` or
/// end of input. Exit status 1 when input came from a pipe and some of it
/// failed, else 0.
pub fn run(file: Option<PathBuf>) -> ExitCode {
    let no_colour = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
    let colours = Colours {
        out: std::io::stdout().is_terminal() && !no_colour,
        err: std::io::stderr().is_terminal() && !no_colour,
    };
    let interactive = std::io::stdin().is_terminal();
    let mut repl = Repl::new(colours);
    let mut editor = match new_editor(colours.out) {
        Ok(editor) => editor,
        Err(e) => {
            eprintln!("error: cannot start the line editor: {e}");
            return ExitCode::from(1);
        }
    };
    let running = Arc::new(AtomicBool::new(false));
    install_interrupt_handler(Arc::clone(&running), repl.cancel_token());
    // Marks an input as running (Ctrl-C then cancels it) with a fresh token.
    let start_input = |repl: &Repl| {
        repl.cancel.reset();
        running.store(true, Ordering::SeqCst);
    };
    let history = if interactive { helper::history_path() } else { None };
    if let Some(path) = &history {
        if let Some(dir) = path.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        let _ = editor.load_history(path);
    }
    let (mut stdout, mut stderr) = (std::io::stdout(), std::io::stderr());
    if interactive {
        let style = Style { colour: colours.out };
        let _ = writeln!(
            stdout,
            "{} — `:help` lists the commands, Tab completes, `:quit` or Ctrl-D leaves",
            style.bold(&format!("mech {}", env!("CARGO_PKG_VERSION")))
        );
    }
    if let Some(file) = file {
        start_input(&repl);
        repl.load(&file, &mut stdout, &mut stderr);
        running.store(false, Ordering::SeqCst);
    }
    let mut history_warned = false;
    let prompt = ("mech> ", "\x1b[1;36mmech>\x1b[0m ");
    loop {
        if let Some(helper) = editor.helper_mut() {
            helper.set_names(repl.session().names());
        }
        match editor.readline(&prompt) {
            Ok(line) => {
                if let Some(path) = history.as_ref().filter(|_| !line.trim().is_empty()) {
                    let _ = editor.add_history_entry(line.as_str());
                    if let Err(e) = editor.append_history(path) {
                        if !history_warned {
                            eprintln!("note: the history cannot be saved to {}: {e}", path.display());
                            history_warned = true;
                        }
                    }
                }
                start_input(&repl);
                let flow = repl.handle(&line, &mut stdout, &mut stderr);
                running.store(false, Ordering::SeqCst);
                if flow == Flow::Quit {
                    break;
                }
            }
            Err(ReadlineError::Interrupted) => continue,
            Err(ReadlineError::Eof) => break,
            Err(e) => {
                eprintln!("error: cannot read the input: {e}");
                return ExitCode::from(1);
            }
        }
    }
    if !interactive && repl.errors() > 0 { ExitCode::from(1) } else { ExitCode::SUCCESS }
}

/// The line editor with mech's helper: list completion, 1000 lines of
/// history without repeats, lines starting with a space not recorded.
fn new_editor(colour: bool) -> rustyline::Result<Editor<MechHelper, FileHistory>> {
    let config = Config::builder()
        .completion_type(CompletionType::List)
        .max_history_size(1000)?
        .history_ignore_dups(true)?
        .history_ignore_space(true)
        .auto_add_history(false)
        .build();
    let mut editor = Editor::with_config(config)?;
    editor.set_helper(Some(MechHelper::new(colour)));
    Ok(editor)
}
